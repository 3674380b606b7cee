"""Small steps of ``tools/bench`` between its programs (standard library only).

    python -m emlog_ins_tools.bench.prepare params SCENARIO.json PARAMS.txt
        the filter configuration of a scenario.json as the "name value" lines (SI) that the
        C hosts (tools/bench-hosts/bench_common.h) and the fmpy loop read;
    python -m emlog_ins_tools.bench.prepare unzip FMU DIR
        extracts an FMU into DIR (the C host and the fmpy loop load it from there);
    python -m emlog_ins_tools.bench.prepare alloc ALLOC.log PASSED ALLOC.json
        the BENCH_MEMORY line of tests/alloc.rs' output, the test's verdict (PASSED is
        "true" or "false") and its "test result" line, as JSON for the report.
"""

from __future__ import annotations

import json
import re
import sys
import zipfile


def write_params(scenario_path: str, params_path: str) -> None:
    with open(scenario_path) as f:
        params = json.load(f)["parameters"]
    with open(params_path, "w") as f:
        f.write("# filter configuration of %s (name value, SI)\n" % scenario_path)
        for name, value in params.items():
            f.write("%s %r\n" % (name, float(value)))


def unzip(fmu_path: str, out_dir: str) -> None:
    zipfile.ZipFile(fmu_path).extractall(out_dir)


def alloc_summary(log_path: str, passed: str, json_path: str) -> None:
    with open(log_path) as f:
        text = f.read()
    m = re.search(r"BENCH_MEMORY (\{.*\})", text)
    r = json.loads(m.group(1)) if m else {}
    r["test_passed"] = passed == "true"
    r["summary"] = (re.findall(r"test result: .*", text) or ["(no test result)"])[-1]
    with open(json_path, "w") as f:
        json.dump(r, f)


COMMANDS = {"params": (write_params, 2), "unzip": (unzip, 2), "alloc": (alloc_summary, 3)}


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not args or args[0] not in COMMANDS or len(args) - 1 != COMMANDS[args[0]][1]:
        print(__doc__, file=sys.stderr)
        return 2
    COMMANDS[args[0]][0](*args[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main())
