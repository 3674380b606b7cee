"""The campaign tools (emlog_ins_tools.campaign): Dask's LocalCluster gives the serial run's
numbers bit for bit in any chunking, a killed worker loses nothing, failed runs are recorded
and counted, an interrupted campaign resumes, and the trade study places the paper's
trajectory. Small campaigns (seconds); the documented ones are in docs/campaigns.md."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from emlog_ins_tools.campaign import engine, plan, report, stats
from emlog_ins_tools.campaign.spec import Campaign, chunk_path, parse_value

DEG = math.pi / 180


@pytest.fixture(autouse=True)
def native(tools_bin, monkeypatch):
    """The campaign's native code is this tree's binary (the workers inherit it)."""
    monkeypatch.setenv("EMLOG_INS_TOOLS", str(tools_bin))


def small(chunk_size: int, **kw) -> Campaign:
    base = dict(runs=6, seed=5, duration=600.0, record_every=60.0, chunk_size=chunk_size, grid=[("turn.rate", [DEG, 2 * DEG])], sideslip=0.02)
    base.update(kw)
    return Campaign(**base)


def records(campaign: Campaign, out: Path) -> dict[int, np.ndarray]:
    """Per cell, every record of every run as uint64 bits (rows in run and time order)."""
    out_cells = {}
    for c in range(len(campaign.cells())):
        tables = [pq.read_table(chunk_path(out, c, f)) for f, _ in campaign.chunks()]
        arr = np.concatenate([np.column_stack([t.column(n).to_numpy().astype("float64") for n in t.column_names]) for t in tables])
        out_cells[c] = arr.view(np.uint64)
    return out_cells


def cells_report(campaign: Campaign, out: Path) -> list:
    return report.build(campaign, out, {"cli_version": "test"})["cells"]


def test_two_workers_give_the_serial_numbers_bit_for_bit_in_any_chunking(tmp_path):
    serial, dask = small(4), small(3)
    engine.execute(serial, tmp_path / "serial", serial=True, quiet=True)
    outcome = engine.execute(dask, tmp_path / "dask", workers=2, quiet=True)
    assert outcome.workers == 2 and outcome.runs_done == 12 and outcome.runs_failed == 0
    a, b = records(serial, tmp_path / "serial"), records(dask, tmp_path / "dask")
    for c in a:
        assert a[c].shape == (6 * 11, 43)
        assert np.array_equal(a[c], b[c]), f"cell {c}"
    # The cells differ (the grid reaches the native code), and so do the reports' numbers.
    assert not np.array_equal(a[0], a[1])
    ra, rb = cells_report(serial, tmp_path / "serial"), cells_report(dask, tmp_path / "dask")
    assert ra == rb
    assert ra[0]["consistency"]["runs"] == 6
    assert [p["percentile"] for p in ra[0]["percentiles"]["heading_abs"]["at_s"]["600"]] == [50, 90, 99, 99.9]


def test_a_worker_killed_mid_chunk_loses_nothing(tmp_path):
    campaign = small(4, runs=8)
    engine.execute(campaign, tmp_path / "serial", serial=True, quiet=True)
    killed = {}

    def kill_one_busy_worker(client):
        pids = client.run(os.getpid)

        def killer():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                busy = [w for w, keys in client.processing().items() if keys]
                if busy:
                    killed["worker"], killed["pid"] = busy[0], pids[busy[0]]
                    killed["keys"] = list(client.processing()[busy[0]])
                    os.kill(pids[busy[0]], signal.SIGKILL)
                    return
                time.sleep(0.02)

        threading.Thread(target=killer, daemon=True).start()

    outcome = engine.execute(campaign, tmp_path / "dask", workers=2, quiet=True, cluster_hook=kill_one_busy_worker)
    assert killed.get("keys"), "no worker was killed while it had a chunk"
    assert outcome.runs_done == 16 and outcome.runs_failed == 0
    assert outcome.workers == 2
    a, b = records(campaign, tmp_path / "serial"), records(campaign, tmp_path / "dask")
    for c in a:
        assert np.array_equal(a[c], b[c]), f"cell {c}"


def test_failed_runs_are_recorded_with_their_error_and_counted(tmp_path):
    # The second cell's gyro limit (0.01 rad/s) is below the turn's 1 deg/s: its runs fail.
    campaign = small(4, runs=5, duration=240.0, grid=[("imu.max_gyro", [10.0, 0.01])])
    outcome = engine.execute(campaign, tmp_path, serial=True, quiet=True)
    assert (outcome.runs_done, outcome.runs_failed) == (5, 5)
    doc = report.build(campaign, tmp_path, {"cli_version": "test"})
    assert doc["runs_failed"] == 5
    ok, bad = doc["cells"]
    assert (ok["runs_done"], ok["runs_failed"], bad["runs_done"], bad["runs_failed"]) == (5, 0, 0, 5)
    assert [f["run"] for f in bad["failed"]] == [0, 1, 2, 3, 4]
    assert all(f["error"].startswith("panicked:") for f in bad["failed"])
    assert "5 failed" in (tmp_path / "report.md").read_text()


def test_an_interrupted_campaign_resumes_from_the_chunks_written(tmp_path):
    campaign = small(2, grid=[("turn.rate", [DEG, 2 * DEG]), ("turn.start", [100.0])])
    engine.execute(campaign, tmp_path / "ref", serial=True, quiet=True)
    out = tmp_path / "resumed"
    engine.execute(campaign, out, serial=True, quiet=True)
    # An interruption: one chunk never written, one written half (not renamed: a temporary),
    # one damaged.
    chunk_path(out, 0, 2).unlink()
    (chunk_path(out, 1, 0).parent / ".chunk-000000004.parquet.x.tmp").write_bytes(b"PAR1")
    chunk_path(out, 1, 4).unlink()
    chunk_path(out, 1, 2).write_bytes(chunk_path(out, 1, 2).read_bytes()[:100])
    engine.clean_temporaries(out)
    outcome = engine.execute(campaign, out, serial=True, quiet=True)
    assert outcome.runs_resumed == 12 - 6 and outcome.runs_done == 6
    assert not list(out.glob("records/*/.*.tmp"))
    a, b = records(campaign, tmp_path / "ref"), records(campaign, out)
    for c in a:
        assert np.array_equal(a[c], b[c])
    # Over a 2-D grid the report has its heat map.
    doc = report.build(campaign, out, {"cli_version": "test"})
    assert "figures/heatmap_heading_p99.9_600s.png" in doc["figures"]
    assert (out / "figures" / "heatmap_heading_p99.9_600s.png").is_file()


def test_a_resume_with_another_build_is_refused(tmp_path):
    """A resume first runs the first written run again: records that this build does not
    reproduce bit for bit (here: a value of run 0 changed in its file, as another build of
    the same version would write) are refused, naming the run; unchanged ones resume."""
    import pyarrow as pa

    campaign = small(3, runs=6, grid=[])
    out = tmp_path / "c"
    engine.execute(campaign, out, serial=True, quiet=True)
    assert engine.check_build_reproduces(campaign, out) == 0
    path = chunk_path(out, 0, 0)
    table = pq.read_table(path)
    heading = table.column("err_heading").to_numpy().copy()
    heading[0] = np.nextafter(heading[0], np.inf)
    changed = table.set_column(table.column_names.index("err_heading"), "err_heading", pa.array(heading))
    pq.write_table(changed.replace_schema_metadata(table.schema.metadata), path)
    with pytest.raises(ValueError, match="does not reproduce run 0"):
        engine.check_build_reproduces(campaign, out)


def test_an_interrupt_stops_the_campaign_at_once_and_it_resumes(tmp_path, tools_bin):
    """SIGINT (Ctrl-C) to a campaign on a 2-worker LocalCluster: it ends within 15 s with
    status 130 and says how to resume, the chunks written are whole, and the same command
    completes it with the serial run's numbers."""
    campaign = small(1, runs=120, grid=[], duration=3000.0)
    out = tmp_path / "c"
    cmd = [
        sys.executable, "-m", "emlog_ins_tools.campaign", "montecarlo", "--runs", "120", "--seed", "5",
        "--duration", "3000", "--record-every", "60", "--chunk-size", "1", "--sideslip", "0.02",
        "--workers", "2", "--quiet", "--no-report", "--out", str(out),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(out.glob("records/cell-0000/chunk-*.parquet")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, stderr = proc.communicate(timeout=60)
    assert time.monotonic() - sent < 15, f"took {time.monotonic() - sent:.1f} s"
    assert proc.returncode == 130, stderr
    assert "the same command resumes" in stderr
    written = list(out.glob("records/cell-0000/chunk-*.parquet"))
    assert 0 < len(written) < 120
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    engine.execute(campaign, tmp_path / "serial", serial=True, quiet=True)
    assert np.array_equal(records(campaign, tmp_path / "serial")[0], records(campaign, out)[0])


def test_an_existing_cluster_by_its_address(tmp_path):
    from distributed import LocalCluster

    campaign = small(3, runs=4, grid=[])
    engine.execute(campaign, tmp_path / "serial", serial=True, quiet=True)
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0") as cluster:
        outcome = engine.execute(campaign, tmp_path / "remote", scheduler=cluster.scheduler_address, quiet=True)
    assert outcome.workers == 1 and outcome.runs_done == 4
    assert np.array_equal(records(campaign, tmp_path / "serial")[0], records(campaign, tmp_path / "remote")[0])


def test_order_statistic_intervals():
    assert stats.order_ranks(100, 0.5)[:2] == (40, 61)
    for n, p in [(100, 0.5), (1000, 0.99), (100_000, 0.999), (20, 0.999)]:
        lo, hi, cov = stats.order_ranks(n, p)
        assert cov >= 0.95 and 0 <= lo <= hi <= n + 1
    # Too few runs for the tail: no upper bound.
    assert stats.percentile(np.arange(20.0), 99.9).upper is None
    rng = np.random.default_rng(0)
    x = np.abs(rng.normal(size=20_000))
    pc = stats.percentile(x, 99.0)
    assert pc.lower < 2.5758 < pc.upper  # the true 99 % point of |N(0, 1)|


def test_units():
    assert parse_value("20arcmin") == pytest.approx(20 * DEG / 60)
    assert parse_value("1.5deg/s") == pytest.approx(1.5 * DEG)
    assert parse_value("180") == 180.0
    with pytest.raises(ValueError):
        parse_value("3 furlongs")


def test_the_trade_study_places_the_papers_trajectory(tmp_path):
    doc = plan.run(
        target=parse_value("2.5deg"),
        grid=[("turn.rate", [0.5 * DEG, DEG, 2 * DEG]), ("turn.start", [60.0, 180.0])],
        sets=[],
        duration=500.0,
        out=tmp_path,
        serial=True,
        quiet=True,
    )
    times = {(c["parameters"]["turn.rate"], c["parameters"]["turn.start"]): c["time_to_target_s"] for c in doc["cells"]}
    # The paper's trajectory is the cell (1 deg/s, 180 s), the same analysis.
    assert doc["paper_trajectory"]["time_to_target_s"] == times[(DEG, 180.0)]
    best = doc["best"]
    assert best["time_to_target_s"] == min(t for t in times.values() if t is not None)
    assert (tmp_path / "figures" / "heatmap_time_to_target.png").is_file()
    assert json.loads((tmp_path / "plan.json").read_text())["best"] == best


def test_the_worker_wheel_carries_the_package_and_the_same_native_code(tmp_path, tools_bin):
    root = Path(__file__).resolve().parents[2]
    built = subprocess.run([str(root / "tools" / "build-wheel")], capture_output=True, text=True, check=True)
    wheel = built.stdout.strip().splitlines()[-1]
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", "--target", str(site), wheel], check=True)
    exe = site / "bin" / "emlog-ins-tools"
    assert (site / "emlog_ins_tools" / "campaign" / "engine.py").is_file()
    args = ["chunk", "--seed", "4", "--first", "2", "--count", "2", "--duration", "120", "--set", "turn.start=30"]
    ours = subprocess.run([str(tools_bin), *args], capture_output=True, check=True).stdout
    theirs = subprocess.run([str(exe), *args], capture_output=True, check=True).stdout
    assert ours == theirs
    # Installed, the package finds the wheel's binary on its own (no EMLOG_INS_TOOLS).
    env = {k: v for k, v in os.environ.items() if k != "EMLOG_INS_TOOLS"}
    env["PATH"] = f"{site / 'bin'}:{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(site)
    found = subprocess.run(
        [sys.executable, "-c", "from emlog_ins_tools.campaign import native; print(native.cli_path())"],
        capture_output=True, text=True, check=True, env=env, cwd=tmp_path,
    )  # fmt: skip
    assert Path(found.stdout.strip()) == exe
