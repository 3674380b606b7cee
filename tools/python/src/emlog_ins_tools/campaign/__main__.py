"""``python -m emlog_ins_tools.campaign`` (``tools/campaign``): the campaign commands.

    montecarlo --runs N --seed S --out DIR [--set NAME=VALUE]... [--grid NAME=V1,V2,...]...
               [--duration S] [--record-every S] [--chunk-size K] [--sideslip SIGMA]
               [--fix START:END:PERIOD]... [--fix-sigma S]
               [--scheduler tcp://HOST:PORT | --workers K | --serial] [--quiet]
    report DIR
    plan --target-heading-sigma 20arcmin --grid NAME=V1,...  [--grid ...] --out DIR
         [--set NAME=VALUE]... [--duration S] [--scheduler ... | --workers K | --serial]

Values take SI or a unit: 1deg/s, 20arcmin, 0.5deg, 30s (emlog_ins_tools.campaign.spec).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import engine, native, plan, report
from .spec import Campaign, parse_grid, parse_set, parse_value, read_spec, write_spec


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", dest="sets", action="append", default=[], type=parse_set, metavar="NAME=VALUE",
                   help="a filter or trajectory parameter (SI, or with a unit); repeatable")
    p.add_argument("--grid", action="append", default=[], type=parse_grid, metavar="NAME=V1,V2,...",
                   help="a parameter's values; the campaign runs every combination (cell); repeatable")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler (default: a LocalCluster)")
    g.add_argument("--workers", type=int, metavar="K", help="LocalCluster worker processes (default: one per core)")
    g.add_argument("--serial", action="store_true", help="no Dask: the chunks one after the other in this process")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tools/campaign", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    mc = sub.add_parser("montecarlo", help="a Monte Carlo campaign over a grid of cells")
    mc.add_argument("--runs", type=int, required=True, help="runs per cell (>= 2)")
    mc.add_argument("--seed", type=int, required=True, help="campaign seed (run i draws from (seed, i) only)")
    mc.add_argument("--out", type=Path, required=True)
    mc.add_argument("--duration", type=parse_value, default=1800.0, help="simulated duration of a run [s] (default 1800)")
    mc.add_argument("--record-every", type=parse_value, default=60.0, help="record interval [s] (default 60)")
    mc.add_argument("--chunk-size", type=int, default=100, help="runs per chunk, the unit of work (default 100)")
    mc.add_argument("--sideslip", type=parse_value, default=0.0, help="1-sigma of a white sideslip [m/s]")
    mc.add_argument("--fix", action="append", default=[], metavar="START:END:PERIOD", help="position fixes (repeatable)")
    mc.add_argument("--fix-sigma", type=parse_value, default=None, help="1-sigma of every fix [m]")
    mc.add_argument("--no-report", action="store_true", help="run the chunks only")
    _common(mc)
    rp = sub.add_parser("report", help="(re)write report.json, report.md and the figures of a complete campaign")
    rp.add_argument("out", type=Path)
    rp.add_argument("--partial", action="store_true", help="of the chunks written so far (a campaign still running or interrupted)")
    pl = sub.add_parser("plan", help="the manoeuvre trade study (covariance analysis per cell)")
    pl.add_argument("--target-heading-sigma", type=parse_value, required=True, help="e.g. 20arcmin")
    pl.add_argument("--duration", type=parse_value, default=1800.0, help="duration of the analysis [s] (default 1800)")
    pl.add_argument("--out", type=Path, required=True)
    _common(pl)
    args = ap.parse_args(argv)
    try:
        if args.command == "montecarlo":
            return montecarlo(args)
        if args.command == "report":
            return rebuild_report(args.out, args.partial)
        return run_plan(args)
    except (native.NativeError, ValueError, FileNotFoundError) as e:
        print(f"tools/campaign: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        out = getattr(args, "out", None)
        print(
            f"tools/campaign: interrupted; the chunks written are kept in {out}: the same command resumes"
            if args.command == "montecarlo"
            else "tools/campaign: interrupted",
            file=sys.stderr,
        )
        return 130


def montecarlo(args) -> int:
    if args.runs < 2 or args.chunk_size < 1:
        raise ValueError("--runs must be >= 2 and --chunk-size >= 1")
    campaign = Campaign(
        runs=args.runs, seed=args.seed, duration=args.duration, record_every=args.record_every,
        chunk_size=args.chunk_size, sets=args.sets, grid=args.grid, sideslip=args.sideslip,
        fixes=args.fix, fix_sigma=args.fix_sigma,
    )  # fmt: skip
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    earlier = read_spec(out)
    if earlier is not None and earlier["campaign"] != json.loads(json.dumps(campaign.as_json())):
        raise ValueError(f"{out} holds another campaign (campaign.json differs): use another --out")
    # Every cell's options are checked by the native code before any work is sent out.
    for cell in campaign.cells():
        native.run_cli(["chunk", *campaign.cli_options(cell), "--first", "0", "--count", "0"])
    version = native.cli_version()
    if earlier is not None and earlier.get("cli_version") != version:
        raise ValueError(f"{out} was started with {earlier.get('cli_version')}, this is {version}")
    if earlier is not None:
        engine.check_build_reproduces(campaign, out)
    write_spec(out, campaign, {"cli_version": version})
    engine.clean_temporaries(out)
    outcome = engine.execute(campaign, out, scheduler=args.scheduler, workers=args.workers, serial=args.serial, quiet=args.quiet)
    runs_now = outcome.runs_done + outcome.runs_failed
    rate = runs_now / outcome.compute_s if outcome.compute_s > 0 else float("nan")
    timing = {
        "runs_this_start": runs_now,
        "runs_resumed": outcome.runs_resumed,
        "wall_s": outcome.wall_s,
        "compute_s": outcome.compute_s,
        "workers": outcome.workers,
        "runs_per_s": rate,
        "runs_per_s_per_worker": rate / outcome.workers,
        "scheduler": args.scheduler or ("serial" if args.serial else "LocalCluster"),
    }
    _append_timing(out, timing)
    print(
        f"{runs_now} runs in {outcome.compute_s:.1f} s ({outcome.wall_s:.1f} s with the cluster's start) on "
        f"{outcome.workers} worker(s): {rate:.2f} runs/s "
        f"({rate / outcome.workers:.2f} per worker); {outcome.runs_resumed} resumed, {outcome.runs_failed} failed"
    )
    if not args.no_report:
        return rebuild_report(out)
    return 0


def _append_timing(out: Path, timing: dict) -> None:
    path = out / "timing.json"
    starts = json.loads(path.read_text()) if path.is_file() else []
    starts.append(timing)
    path.write_text(json.dumps(starts, indent=2) + "\n")


def rebuild_report(out: Path, partial: bool = False) -> int:
    spec = read_spec(out)
    if spec is None:
        raise FileNotFoundError(f"{out}/campaign.json: not a campaign directory")
    campaign = Campaign.from_json(spec["campaign"])
    timing = json.loads((out / "timing.json").read_text()) if (out / "timing.json").is_file() else []
    doc = report.build(campaign, out, {"cli_version": spec["cli_version"], "timing": timing}, partial)
    print(f"wrote {out / 'report.md'} and {out / 'report.json'} ({doc['runs_total']} runs, {doc['runs_failed']} failed)")
    return 0


def run_plan(args) -> int:
    if not args.grid:
        raise ValueError("plan needs at least one --grid")
    doc = plan.run(
        target=args.target_heading_sigma, grid=args.grid, sets=args.sets, duration=args.duration, out=args.out,
        scheduler=args.scheduler, workers=args.workers, serial=args.serial, quiet=args.quiet,
    )  # fmt: skip
    sys.stdout.write((args.out / "plan.md").read_text())
    return 0 if doc else 1


if __name__ == "__main__":
    sys.exit(main())
