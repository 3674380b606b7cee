"""``out/fuzz/summary.json`` and the table of a ``tools/fuzz`` run (standard library only).

    python3 -m emlog_ins_tools.fuzz_summary SECONDS SANITIZER ROWS.txt SUMMARY.json

ROWS.txt has one line per target, as tools/fuzz writes it: ``target runs crashes wall_s
corpus_entries artifact1,artifact2,...`` (the last field may be empty). The environment's
``EMLOG_INS_FUZZ_ALLOW_NONFINITE=1`` is recorded as ``allow_nonfinite``, ``FUZZ_RUNS`` (the
executions limit per target, -1 for none) as ``max_runs``.

Each target's row carries its own budget (``seconds``, ``max_runs``), sanitizer, checks and
finishing date, and SUMMARY.json keeps the rows of targets this run did not run (a target
rerun longer replaces only its own row); the top-level ``seconds_per_target``, ``sanitizer``
and ``allow_nonfinite`` are those of the latest run. Prints the table.
"""

from __future__ import annotations

import json
import os
import sys
from datetime import datetime, timezone


def read_rows(rows_file: str) -> list[dict]:
    rows = []
    with open(rows_file) as f:
        for line in f:
            parts = line.rstrip("\n").split(" ", 5)
            t, runs, crashes, wall, corpus = parts[:5]
            files = [a for a in (parts[5] if len(parts) > 5 else "").split(",") if a]
            rows.append({"target": t, "runs": int(runs), "crashes": int(crashes),
                         "wall_s": int(wall), "corpus_entries": int(corpus), "artifacts": files})  # fmt: skip
    return rows


def summarize(seconds: str, sanitizer: str, rows: list[dict], previous: dict | None = None) -> dict:
    allow = os.environ.get("EMLOG_INS_FUZZ_ALLOW_NONFINITE") == "1"
    max_runs = int(os.environ.get("FUZZ_RUNS", "-1") or "-1")
    finished = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    new = [dict(r, seconds=int(seconds), max_runs=max_runs, sanitizer=sanitizer,
                allow_nonfinite=allow, finished=finished) for r in rows]  # fmt: skip
    ran = {r["target"] for r in new}
    kept = [r for r in (previous or {}).get("targets", []) if r["target"] not in ran]
    targets = sorted(kept + new, key=lambda r: r["target"])
    return {
        "seconds_per_target": int(seconds),
        "sanitizer": sanitizer,
        "allow_nonfinite": allow,
        "targets": targets,
        "total_runs": sum(r["runs"] for r in targets),
        "total_crashes": sum(r["crashes"] for r in targets),
    }


def table(summary: dict) -> str:
    lines = [f"{'target':<24}{'runs':>12}{'crashes':>9}{'wall s':>8}{'corpus':>8}  finished"]
    for r in summary["targets"]:
        lines.append(f"{r['target']:<24}{r['runs']:>12}{r['crashes']:>9}{r['wall_s']:>8}{r['corpus_entries']:>8}  {r.get('finished', '')}")  # fmt: skip
        lines.extend(f"    {a}" for a in r["artifacts"])
    lines.append(f"{'total':<24}{summary['total_runs']:>12}{summary['total_crashes']:>9}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 4:
        print("usage: python3 -m emlog_ins_tools.fuzz_summary SECONDS SANITIZER ROWS.txt SUMMARY.json", file=sys.stderr)
        return 2
    seconds, sanitizer, rows_file, summary_file = args
    previous = None
    try:
        with open(summary_file) as f:
            previous = json.load(f)
    except (OSError, ValueError):
        pass
    summary = summarize(seconds, sanitizer, read_rows(rows_file), previous)
    tmp = f"{summary_file}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=2)
    os.replace(tmp, summary_file)
    print(table(summary), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
