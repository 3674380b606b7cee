"""The Python half of ``tools/snapshot-outputs``: the FMU runs of a snapshot, the C example's
parameter file, and the comparison of two snapshots.

A snapshot is a directory of the project's result files (the ``paper`` table, Monte Carlo
files, ``simulate``/``replay`` outputs, the FMUs' outputs through fmpy, the C example's
solution), written deterministically by ``tools/snapshot-outputs OUTDIR``; two snapshots of
the same results are byte-identical apart from the exempt fields below. The comparison
(``tools/snapshot-outputs --compare BEFORE AFTER``) is the "no result change" check of a
refactor: new outputs are allowed, nothing else may change.

Comparison rules (:func:`compare_dirs`), file by file:

* a file of BEFORE missing in AFTER is a difference; a file only in AFTER is listed as new
  (a new output), not a difference;
* a file byte-identical after masking the exempt fields (:data:`EXEMPT`) is equal;
* a ``.csv`` file (header line, then rows of comma-separated cells, no quoting) may have NEW
  columns in AFTER: the columns present in both are compared cell by cell as text (byte for
  byte, per row), the new ones are listed; a column of BEFORE missing in AFTER, a change in
  the relative order of the columns of BEFORE, a different number of rows or any differing
  cell is a difference;
* a ``.json`` file may have NEW keys in AFTER (a new parameter or output): every key of
  BEFORE must be in AFTER with the same value (parsed, numbers compared exactly), the new key
  paths are listed; a key missing or a different value is a difference;
* a ``name value`` text file (every line that is not empty or a ``#`` comment has two
  fields: the C example's output and parameter files) may have NEW names in AFTER: every name
  of BEFORE must be in AFTER with the same value text;
* any other file must be byte-identical (after masking).

Exempt fields (:data:`EXEMPT`), the ones found to differ between two runs of the same sources
(two snapshots taken one after the other) and so masked on both sides before comparing:

* ``SNAPSHOT.txt`` as a whole: the snapshot's own record (git commit, date, host, tool
  versions), written for the reader and never compared;
* ``montecarlo/*/consistency.json``, the value of ``"wall_time_s"``: the campaign's wall-clock
  time;
* ``montecarlo/*/stdout.txt``, the wall-clock time of the first line (``..., seed 7, 0.5 s
  wall``).

Nothing else differs: the CLI writes no version, date or absolute path into its files (the
"wrote ..." lines of the stdout files name the relative paths the snapshot passes, the same in
every snapshot), the FMUs' log messages hold no pointers or times, and the temporary
directories of the FMU runs are not recorded.

The module imports only the standard library at the top; the FMU runs import fmpy and numpy
(.venv) when called, so the comparison runs with any Python >= 3.11.

Usage::

    python -m emlog_ins_tools.snapshot fmu --fmi 2 --fmu EmLogIns.fmu --scenario DIR --duration 300 --out DIR
    python -m emlog_ins_tools.snapshot params-txt scenario.json PARAMS.txt
    python -m emlog_ins_tools.snapshot compare BEFORE AFTER
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

# ---------------------------------------------------------------------------------------
# Exempt fields.


@dataclass(frozen=True)
class Exempt:
    """A field that legitimately differs between two runs of the same sources: in the files
    matching ``pattern`` (a glob on the path relative to the snapshot, ``/``-separated), the
    text matching ``regex`` is replaced by ``<exempt>`` on both sides before comparing; no
    ``regex`` exempts the whole file."""

    pattern: str
    regex: str | None
    why: str


#: Every exempt field (see the module documentation).
EXEMPT: tuple[Exempt, ...] = (
    Exempt("SNAPSHOT.txt", None, "the snapshot's record: commit, date, host, tool versions"),
    Exempt(
        "montecarlo/*/consistency.json",
        r'(?<="wall_time_s": )[^,\n}]*',
        'the value of "wall_time_s", the campaign\'s wall-clock time',
    ),
    Exempt(
        "montecarlo/*/stdout.txt",
        r"(?<=, )[0-9.]+(?= s wall$)",
        'the N.N of "N.N s wall", the campaign\'s wall-clock time',
    ),
)

MASK = b"<exempt>"

#: The detail of a file equal only once its exempt fields are masked.
MASKED_NOTE = "equal with the exempt fields masked"


def _exemptions(rel: str) -> list[Exempt]:
    return [e for e in EXEMPT if fnmatch.fnmatchcase(rel, e.pattern)]


def masked(rel: str, data: bytes) -> bytes | None:
    """``data`` (the file ``rel`` of a snapshot) with its exempt fields masked; None if the
    whole file is exempt."""
    for e in _exemptions(rel):
        if e.regex is None:
            return None
        # (In a JSON file the mask is a JSON string, so that the file still parses.)
        mask = b'"' + MASK + b'"' if rel.endswith(".json") else MASK
        data = re.sub(e.regex.encode(), mask, data, flags=re.MULTILINE)
    return data


# ---------------------------------------------------------------------------------------
# Comparison.


@dataclass
class FileResult:
    """The comparison of one file present in both snapshots."""

    rel: str
    status: str  # "equal", "exempt", "equal-with-new-columns", "different"
    new_columns: list[str] = field(default_factory=list)
    details: list[str] = field(default_factory=list)


@dataclass
class Report:
    """The comparison of two snapshots."""

    files: list[FileResult] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # in BEFORE, not in AFTER
    new: list[str] = field(default_factory=list)  # in AFTER, not in BEFORE

    @property
    def different(self) -> list[FileResult]:
        return [f for f in self.files if f.status == "different"]

    @property
    def ok(self) -> bool:
        return not self.missing and not self.different


def _files(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}


#: How many differing cells (or lines) are shown per file.
SHOWN = 5


def _lines(data: bytes) -> list[bytes]:
    """The lines of a text file (a final newline ends the last line, it starts no new one)."""
    lines = data.split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()
    return lines or [b""]


def compare_csv(rel: str, before: bytes, after: bytes) -> FileResult:
    """Two versions of a CSV file (already masked): the columns of ``before`` compared cell by
    cell (as text) with the same columns of ``after``, which may have more."""
    b_lines = _lines(before)
    a_lines = _lines(after)
    b_head = b_lines[0].decode().split(",")
    a_head = a_lines[0].decode().split(",")
    res = FileResult(rel, "different")
    for what, head in (("BEFORE", b_head), ("AFTER", a_head)):
        dup = sorted({c for c in head if head.count(c) > 1})
        if dup:
            res.details.append(f"repeated column names in {what}: {', '.join(dup)}")
            return res
    a_index = {c: i for i, c in enumerate(a_head)}
    gone = [c for c in b_head if c not in a_index]
    if gone:
        res.details.append(f"columns missing in AFTER: {', '.join(gone)}")
        return res
    cols = [a_index[c] for c in b_head]
    if cols != sorted(cols):
        res.details.append("the columns of BEFORE are in another order in AFTER")
        return res
    res.new_columns = [c for c in a_head if c not in set(b_head)]
    if before.endswith(b"\n") != after.endswith(b"\n"):
        res.details.append("the last line ends with a newline in one of them only")
        return res
    if len(b_lines) != len(a_lines):
        res.details.append(f"{len(b_lines) - 1} lines after the header in BEFORE, {len(a_lines) - 1} in AFTER")
        return res
    n_diff = 0
    for k, (bl, al) in enumerate(zip(b_lines[1:], a_lines[1:]), start=2):
        if not res.new_columns and bl == al:
            continue
        b_cells = bl.split(b",")
        a_cells = al.split(b",")
        if len(b_cells) != len(b_head) or len(a_cells) != len(a_head):
            n_diff += 1
            if n_diff <= SHOWN:
                res.details.append(
                    f"line {k}: {len(b_cells)} cells in BEFORE ({len(b_head)} columns), "
                    f"{len(a_cells)} in AFTER ({len(a_head)} columns)"
                )
            continue
        for name, bc, j in zip(b_head, b_cells, cols):
            if bc != a_cells[j]:
                n_diff += 1
                if n_diff <= SHOWN:
                    res.details.append(f"line {k}, column {name}: {bc.decode()} -> {a_cells[j].decode()}")
    if n_diff:
        if n_diff > SHOWN:
            res.details.append(f"... {n_diff} differing cells in all")
        return res
    res.status = "equal-with-new-columns" if res.new_columns else "equal"
    return res


def compare_bytes(rel: str, before: bytes, after: bytes) -> FileResult:
    """Two versions of a non-CSV file (already masked): equal or not, with the first
    differing lines."""
    if before == after:
        return FileResult(rel, "equal")
    res = FileResult(rel, "different")
    b_lines = before.split(b"\n")
    a_lines = after.split(b"\n")
    n_diff = 0
    for k in range(max(len(b_lines), len(a_lines))):
        bl = b_lines[k] if k < len(b_lines) else None
        al = a_lines[k] if k < len(a_lines) else None
        if bl != al:
            n_diff += 1
            if n_diff <= SHOWN:
                show = lambda x: "(none)" if x is None else x.decode(errors="replace")[:200]  # noqa: E731
                res.details.append(f"line {k + 1}: {show(bl)} -> {show(al)}")
    if n_diff > SHOWN:
        res.details.append(f"... {n_diff} differing lines in all")
    if not res.details:
        res.details.append(f"{len(before)} bytes in BEFORE, {len(after)} in AFTER")
    return res


def _new_json_keys(b, a, path: str, new: list[str], diff: list[str]) -> None:
    """Collects into ``new`` the key paths of ``a`` not in ``b`` and into ``diff`` the paths
    whose values differ (dicts key by key, lists element by element)."""
    if isinstance(b, dict) and isinstance(a, dict):
        for k, v in b.items():
            if k not in a:
                diff.append(f"{path}{k}: missing in AFTER")
            else:
                _new_json_keys(v, a[k], f"{path}{k}.", new, diff)
        new.extend(f"{path}{k}" for k in a if k not in b)
    elif isinstance(b, list) and isinstance(a, list) and len(b) == len(a):
        for i, (x, y) in enumerate(zip(b, a)):
            _new_json_keys(x, y, f"{path}{i}.", new, diff)
    elif b != a or type(b) is not type(a):
        diff.append(f"{path.rstrip('.')}: {b!r} -> {a!r}"[:200])


def compare_json(rel: str, before: bytes, after: bytes) -> FileResult:
    """Two versions of a JSON file: the same values at every key of BEFORE; new keys listed."""
    try:
        b, a = json.loads(before), json.loads(after)
    except ValueError:
        return compare_bytes(rel, before, after)
    new: list[str] = []
    diff: list[str] = []
    _new_json_keys(b, a, "", new, diff)
    if diff:
        res = FileResult(rel, "different", details=diff[:SHOWN])
        if len(diff) > SHOWN:
            res.details.append(f"... {len(diff)} differing values in all")
        return res
    return FileResult(rel, "equal-with-new-columns" if new else "equal", new_columns=new)


def _name_values(data: bytes) -> dict[str, str] | None:
    """The ``name value`` lines of a text file, or ``None`` if it is not one."""
    out = {}
    for line in data.decode(errors="replace").splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 2 or parts[0] in out:
            return None
        out[parts[0]] = parts[1]
    return out or None


def compare_name_values(rel: str, before: bytes, after: bytes) -> FileResult:
    """Two versions of a ``name value`` file: the same value for every name of BEFORE; new
    names listed (a file of another shape: byte for byte)."""
    b, a = _name_values(before), _name_values(after)
    if b is None or a is None:
        return compare_bytes(rel, before, after)
    diff = [f"{k}: {v} -> {a.get(k, '(missing)')}" for k, v in b.items() if a.get(k) != v]
    if diff:
        res = FileResult(rel, "different", details=diff[:SHOWN])
        if len(diff) > SHOWN:
            res.details.append(f"... {len(diff)} differing values in all")
        return res
    new = [k for k in a if k not in b]
    return FileResult(rel, "equal-with-new-columns" if new else "equal", new_columns=new)


def compare_file(rel: str, before: Path, after: Path) -> FileResult:
    b = masked(rel, before.read_bytes())
    a = masked(rel, after.read_bytes())
    if b is None or a is None:
        return FileResult(rel, "exempt")
    if b == a:
        res = FileResult(rel, "equal")
        if b != before.read_bytes() or a != after.read_bytes():
            res.details.append(MASKED_NOTE)
        return res
    if rel.endswith(".csv"):
        return compare_csv(rel, b, a)
    if rel.endswith(".json"):
        return compare_json(rel, b, a)
    if rel.endswith(".txt"):
        return compare_name_values(rel, b, a)
    return compare_bytes(rel, b, a)


def compare_dirs(before: Path, after: Path) -> Report:
    """Compares two snapshot directories (module documentation: the rules)."""
    for d in (before, after):
        if not d.is_dir():
            raise FileNotFoundError(f"{d}: not a directory")
    b_files, a_files = _files(before), _files(after)
    rep = Report(missing=sorted(b_files - a_files), new=sorted(a_files - b_files))
    for rel in sorted(b_files & a_files):
        rep.files.append(compare_file(rel, before / rel, after / rel))
    return rep


def print_report(rep: Report, before: Path, after: Path, out=None) -> None:
    out = sys.stdout if out is None else out
    p = lambda *a: print(*a, file=out)  # noqa: E731
    p(f"snapshot comparison: BEFORE {before}  AFTER {after}")
    for f in rep.files:
        tag = {
            "equal": "same      ",
            "exempt": "exempt    ",
            "equal-with-new-columns": "same+new  ",
            "different": "DIFFERENT ",
        }[f.status]
        if f.details == [MASKED_NOTE]:
            p(f"  {tag} {f.rel} ({MASKED_NOTE})")
            continue
        p(f"  {tag} {f.rel}")
        if f.new_columns:
            what = "new columns" if f.rel.endswith(".csv") else "new keys"
            p(f"             {what} ({len(f.new_columns)}): {', '.join(f.new_columns)}")
        for d in f.details:
            p(f"             {d}")
    for rel in rep.missing:
        p(f"  MISSING    {rel} (in BEFORE, not in AFTER)")
    for rel in rep.new:
        p(f"  new file   {rel} (in AFTER only)")
    statuses = ("equal", "equal-with-new-columns", "exempt", "different")
    counts = {s: sum(f.status == s for f in rep.files) for s in statuses}
    p(
        f"{len(rep.files)} files in both: {counts['equal']} identical, {counts['equal-with-new-columns']} identical "
        f"with new columns or keys, {counts['exempt']} exempt, {counts['different']} different; "
        f"{len(rep.missing)} missing in AFTER, {len(rep.new)} new in AFTER"
    )
    if rep.ok:
        p("OK: no result change")
    else:
        p("FAILED: results changed")
    if EXEMPT:
        p("exempt fields: " + "; ".join(f"{e.pattern}: {e.why}" for e in EXEMPT))


# ---------------------------------------------------------------------------------------
# Writing a snapshot's files.


def fmt(x) -> str:
    """A value as text that reads back exactly: ``repr`` of a float (the shortest string of
    the same double), an integer as such."""
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def write_csv(path: Path, names: Sequence[str], rows: Iterable[Sequence]) -> None:
    with path.open("w", newline="\n") as f:
        f.write(",".join(names) + "\n")
        for row in rows:
            f.write(",".join(fmt(v) for v in row) + "\n")


def params_txt(scenario: Path, out: Path) -> None:
    """The ``name value`` parameter file of the C example (capi/examples/paper.c) from a
    scenario.json's parameters (values as ``repr``: exact)."""
    params = json.loads(scenario.read_text())["parameters"]
    with out.open("w", newline="\n") as f:
        f.write(f"# the parameters of {scenario.name}, SI units\n")
        for name, value in params.items():
            f.write(f"{name} {fmt(value)}\n")


def _columns(result, names: Sequence[str]) -> list[list]:
    """The columns ``names`` of a structured array as Python values (float, int, bool)."""
    return [result[n].tolist() for n in names]


def run_fmu(fmi: int, fmu: Path, scenario: Path, duration: float, out: Path) -> None:
    """Runs the FMU (FMI ``fmi`` = 2 or 3) on the scenario directory ``scenario`` (inputs.csv,
    scenario.json of ``emlog-ins-tools simulate``) over its rows with time < ``duration``,
    twice, and writes into ``out``:

    * ``simulate_fmu.csv``: fmpy's own master (``fmpy.simulate_fmu``, validated) with the
      rows as input table (:func:`emlog_ins_tools.fmpy_input.input_table`, the fix columns
      included), output_interval = step_size = the IMU period, the scenario's parameters as
      start values: ``time`` and every output at every communication point;
    * ``instance.csv``: the package's wrapper (:class:`emlog_ins_tools.fmu.Instance` or
      :class:`emlog_ins_tools.fmu3.Instance3`, :func:`emlog_ins_tools.fmu.run_inputs`), each
      row's inputs set and ``doStep(time, dt)``: ``time`` (the end of the step) and every
      output after every step;
    * ``log.txt``: the FMU's log messages of both runs.
    """
    import tempfile

    import fmpy

    from . import fmu as emlog_fmu
    from .fmpy_input import imu_period, input_table

    out.mkdir(parents=True, exist_ok=True)
    sc = emlog_fmu.read_scenario(scenario / "scenario.json")
    params = sc["parameters"]
    with tempfile.TemporaryDirectory(prefix="emlog-snapshot-") as tmp:
        if fmi == 2:
            package = emlog_fmu.Package(fmu, unzipdir=Path(tmp) / "fmu")
        else:
            from .fmu3 import Package3

            package = Package3(fmu, unzipdir=Path(tmp) / "fmu")
        inputs = emlog_fmu.read_inputs(scenario / "inputs.csv", package.input_columns)
        rows = inputs[inputs[:, 0] < duration]
        k0 = len(emlog_fmu.TIME_COLUMNS)
        input_names = package.input_columns[k0:]
        table = input_table(rows[:, 0], {n: rows[:, k0 + i] for i, n in enumerate(input_names)})
        dt = imu_period(rows[:, 0])
        log: list[str] = []

        def logger(*args):
            # fmpy's logger: (component, instanceName, status, category, message) in FMI 2.0;
            # (instanceEnvironment, status, category, message) in FMI 3.0; the first argument is a
            # pointer, not recorded.
            log.append("simulate_fmu " + " ".join(_text(a) for a in args[1:]))

        result = fmpy.simulate_fmu(
            str(fmu),
            validate=True,
            start_time=0.0,
            stop_time=float(rows[-1, 0] + rows[-1, 1]),
            step_size=dt,
            output_interval=dt,
            start_values=params,
            input=table,
            output=package.outputs,
            logger=logger,
        )
        names = ["time", *package.outputs]
        write_csv(out / "simulate_fmu.csv", names, zip(*_columns(result, names)))

        if fmi == 2:
            inst = emlog_fmu.Instance(package, instance_name="snapshot")
        else:
            from .fmu3 import Instance3

            inst = Instance3(package, instance_name="snapshot")
        with inst:
            inst.initialize(params, start=0.0, stop=float(rows[-1, 0] + rows[-1, 1]))
            outs = emlog_fmu.run_inputs(inst, rows)
            log += [f"instance {r}" for r in inst.log]
        ints = {i for i, n in enumerate(package.outputs) if package.var(n).type in ("Integer", "Int32", "Boolean")}
        t_end = (rows[:, 0] + rows[:, 1]).tolist()

        def instance_rows():
            for t, o in zip(t_end, outs.tolist()):
                yield [t] + [int(v) if i in ints else v for i, v in enumerate(o)]

        write_csv(out / "instance.csv", names, instance_rows())
    (out / "log.txt").write_text("".join(m + "\n" for m in log))


def _text(x) -> str:
    if isinstance(x, bytes):
        return x.decode(errors="replace")
    return str(x)


# ---------------------------------------------------------------------------------------
# Command line.


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m emlog_ins_tools.snapshot", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("fmu", help="an FMU's runs of a snapshot (simulate_fmu.csv, instance.csv, log.txt)")
    f.add_argument("--fmi", type=int, choices=(2, 3), required=True)
    f.add_argument("--fmu", type=Path, required=True)
    f.add_argument("--scenario", type=Path, required=True, help="a directory of emlog-ins-tools simulate")
    f.add_argument("--duration", type=float, default=300.0, help="the rows with time < this [s]")
    f.add_argument("--out", type=Path, required=True)
    p = sub.add_parser("params-txt", help="the C example's parameter file of a scenario.json")
    p.add_argument("scenario", type=Path)
    p.add_argument("out", type=Path)
    c = sub.add_parser("compare", help="compares two snapshots; exit status 1 on a difference")
    c.add_argument("before", type=Path)
    c.add_argument("after", type=Path)
    a = ap.parse_args(argv)
    if a.cmd == "fmu":
        run_fmu(a.fmi, a.fmu, a.scenario, a.duration, a.out)
        return 0
    if a.cmd == "params-txt":
        params_txt(a.scenario, a.out)
        return 0
    try:
        rep = compare_dirs(a.before, a.after)
    except FileNotFoundError as e:
        print(f"snapshot compare: {e}", file=sys.stderr)
        return 2
    print_report(rep, a.before, a.after)
    return 0 if rep.ok else 1


if __name__ == "__main__":
    sys.exit(main())
