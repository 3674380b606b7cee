"""tools/snapshot-outputs --compare (emlog_ins_tools.snapshot) on tiny synthetic snapshots: a
new column or a new file is allowed, a changed cell, a lost or reordered column, a changed
byte elsewhere or a missing file is refused; the exempt fields are masked. No FMU, no build."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from emlog_ins_tools import snapshot
from helpers import ROOT

RUNS = "run,t_s,err_v_north,sigma_v_north\n0,0,1e-3,2e-1\n0,10,-5e-4,1.5e-1\n"
CONSISTENCY = '{\n  "runs": 12,\n  "seed": 7,\n  "wall_time_s": 0.502520793\n}\n'
STDOUT = "Monte Carlo: 12 runs of 1500 s, seed 7, 0.5 s wall\nconsistency: ok\n"


def make(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


@pytest.fixture
def before(tmp_path) -> Path:
    return make(
        tmp_path / "before",
        {
            "SNAPSHOT.txt": "commit: aaaa\ndate: 2026-01-01T00:00:00Z\n",
            "montecarlo/log-only/runs.csv": RUNS,
            "montecarlo/log-only/consistency.json": CONSISTENCY,
            "montecarlo/log-only/stdout.txt": STDOUT,
            "paper/paper_table.txt": "heading 53.3 81.3\n",
        },
    )


def after_of(before: Path, tmp_path: Path, files: dict[str, str]) -> Path:
    """A copy of ``before`` with ``files`` (relative path: text) written over it."""
    after = tmp_path / "after"
    shutil.copytree(before, after)
    return make(after, files)


def by_rel(rep: snapshot.Report) -> dict[str, snapshot.FileResult]:
    return {f.rel: f for f in rep.files}


def test_identical_snapshots_pass_and_the_exempt_fields_are_masked(before, tmp_path):
    after = after_of(
        before,
        tmp_path,
        {
            "SNAPSHOT.txt": "commit: bbbb\ndate: 2026-02-02T00:00:00Z\n",
            "montecarlo/log-only/consistency.json": CONSISTENCY.replace("0.502520793", "1.25"),
            "montecarlo/log-only/stdout.txt": STDOUT.replace("0.5 s wall", "12.3 s wall"),
        },
    )
    rep = snapshot.compare_dirs(before, after)
    assert rep.ok, rep
    files = by_rel(rep)
    assert files["SNAPSHOT.txt"].status == "exempt"
    for rel in ("montecarlo/log-only/consistency.json", "montecarlo/log-only/stdout.txt"):
        assert files[rel].status == "equal"
        assert files[rel].details == ["equal with the exempt fields masked"]
    assert files["paper/paper_table.txt"].details == []
    assert snapshot.main(["compare", str(before), str(after)]) == 0


def test_a_new_column_and_a_new_file_are_allowed(before, tmp_path):
    # A new output inserted in the middle and one appended; the old columns keep their order
    # and their text.
    runs = "run,t_s,err_v_north,err_new,sigma_v_north,sigma_new\n0,0,1e-3,7,2e-1,8\n0,10,-5e-4,7,1.5e-1,8\n"
    after = after_of(before, tmp_path, {"montecarlo/log-only/runs.csv": runs, "fmu2/new_output.csv": "time,x\n0,1\n"})
    rep = snapshot.compare_dirs(before, after)
    assert rep.ok
    f = by_rel(rep)["montecarlo/log-only/runs.csv"]
    assert f.status == "equal-with-new-columns"
    assert f.new_columns == ["err_new", "sigma_new"]
    assert rep.new == ["fmu2/new_output.csv"]


@pytest.mark.parametrize(
    "runs, detail",
    [
        # one cell's text changed (the same number, written differently, is a change too)
        (RUNS.replace("1.5e-1", "1.50e-1"), "line 3, column sigma_v_north: 1.5e-1 -> 1.50e-1"),
        (RUNS.replace("-5e-4", "-5.000000000000001e-4"), "line 3, column err_v_north"),
        # a changed cell next to a new column
        (
            "run,t_s,err_v_north,sigma_v_north,new\n0,0,1e-3,2e-1,1\n0,10,-5e-4,1.6e-1,1\n",
            "line 3, column sigma_v_north: 1.5e-1 -> 1.6e-1",
        ),
        ("run,t_s,sigma_v_north\n0,0,2e-1\n0,10,1.5e-1\n", "columns missing in AFTER: err_v_north"),
        ("run,t_s,sigma_v_north,err_v_north\n0,0,2e-1,1e-3\n0,10,1.5e-1,-5e-4\n", "another order"),
        (RUNS + "0,20,1e-4,1e-1\n", "2 lines after the header in BEFORE, 3 in AFTER"),
    ],
)
def test_a_changed_csv_is_refused(before, tmp_path, runs, detail):
    after = after_of(before, tmp_path, {"montecarlo/log-only/runs.csv": runs})
    rep = snapshot.compare_dirs(before, after)
    assert not rep.ok
    f = by_rel(rep)["montecarlo/log-only/runs.csv"]
    assert f.status == "different"
    assert any(detail in d for d in f.details), f.details
    assert snapshot.main(["compare", str(before), str(after)]) == 1


def test_other_files_must_be_byte_identical_and_present(before, tmp_path, capsys):
    # A changed field next to the exempt one is still a change.
    changed = {
        "paper/paper_table.txt": "heading 53.3 81.4\n",
        "montecarlo/log-only/consistency.json": CONSISTENCY.replace('"seed": 7', '"seed": 8'),
    }
    after = after_of(before, tmp_path, changed)
    (after / "montecarlo/log-only/stdout.txt").unlink()
    rep = snapshot.compare_dirs(before, after)
    assert {f.rel for f in rep.different} == {"paper/paper_table.txt", "montecarlo/log-only/consistency.json"}
    assert rep.missing == ["montecarlo/log-only/stdout.txt"]
    assert snapshot.main(["compare", str(before), str(after)]) == 1
    text = capsys.readouterr().out
    assert "DIFFERENT  paper/paper_table.txt" in text
    assert "line 1: heading 53.3 81.3 -> heading 53.3 81.4" in text
    assert "MISSING    montecarlo/log-only/stdout.txt" in text
    assert "FAILED" in text


def test_the_script_compares(before, tmp_path):
    after = after_of(before, tmp_path, {})
    script = ROOT / "tools" / "snapshot-outputs"
    ok = subprocess.run([script, "--compare", before, after], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "OK: no result change" in ok.stdout
    (after / "montecarlo/log-only/runs.csv").write_text(RUNS.replace("2e-1", "3e-1"))
    bad = subprocess.run([script, "--compare", before, after], capture_output=True, text=True)
    assert bad.returncode == 1
    assert "DIFFERENT  montecarlo/log-only/runs.csv" in bad.stdout
    usage = subprocess.run([script, "--compare", before], capture_output=True, text=True)
    assert usage.returncode == 2


def test_new_json_keys_and_new_names_are_allowed_a_changed_value_is_not(before, tmp_path):
    params = "# parameters\ninit.latitude 0.6\nkf.gate 13.8\n"
    base = make(before, {"capi/params.txt": params})
    more = CONSISTENCY.replace('"seed": 7,', '"seed": 7,\n  "new.parameter": true,')
    after = after_of(
        base,
        tmp_path,
        {
            "montecarlo/log-only/consistency.json": more,
            "capi/params.txt": params + "align.heading_sigma 0.017\n",
        },
    )
    rep = snapshot.compare_dirs(base, after)
    assert rep.ok, [(f.rel, f.details) for f in rep.different]
    f = by_rel(rep)
    assert f["montecarlo/log-only/consistency.json"].new_columns == ["new.parameter"]
    assert f["capi/params.txt"].new_columns == ["align.heading_sigma"]
    changed = after_of(base, tmp_path / "2", {"capi/params.txt": params.replace("13.8", "13.9")})
    rep = snapshot.compare_dirs(base, changed)
    assert {g.rel for g in rep.different} == {"capi/params.txt"}
