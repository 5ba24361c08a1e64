"""``fsikit validate``: run the validation cases, write their netCDF files and the report."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from fsikit.commands import add_command
from fsikit.exitcodes import EXIT_OK, EXIT_VALIDATION_FAILED

QUICK_BUDGET_SECONDS = 300   # `make validate` is meant to take under 5 minutes on 2 cores


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(sub, "validate", "run the validation cases and write the report",
                    "Run validation cases (the repository's validation/ folder and those "
                    "plugins ship), write one netCDF per case, OUT/summary.nc and "
                    "OUT/report.md. Exit code 1 when any case misses its tolerance.",
                    ["fsikit validate --quick",
                     "fsikit validate --case squeeze-7x7 --out results/squeeze",
                     "fsikit validate --jobs 2 --out results/validation-full"])
    p.add_argument("--case", dest="cases", action="extend", nargs="+", default=[],
                   metavar="NAME", help="run only these cases (repeatable)")
    p.add_argument("--quick", action="store_true",
                   help="cheap settings (all cases in a few minutes)")
    p.add_argument("--out", default="results/validation", metavar="DIR",
                   help="output folder (default: results/validation)")
    p.add_argument("--cases-dir", dest="case_dirs", action="append", type=Path,
                   metavar="DIR", help="read case files from DIR instead of the "
                   "repository's validation/ folder (repeatable)")
    p.add_argument("--list", action="store_true", help="list the cases and stop")
    p.add_argument("--docs", type=Path, metavar="FILE.md", help="also write the report "
                   "as a documentation page, copying its figures to figures/validation/ "
                   "next to it (e.g. docs/validation.md)")
    p.add_argument("--jobs", type=_job_count, default=1, metavar="N",
                   help="run N cases at a time, each in its own process (default 1; "
                        "the results do not depend on it; a case's own worker pools, "
                        "such as a stability map's, come on top)")
    p.set_defaults(handler=run)


def _job_count(text: str) -> int:
    """``--jobs``: a whole number >= 1 (argparse reports anything else as bad input)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def run(args: argparse.Namespace) -> int:
    from fsikit import api

    if args.list:
        from fsikit.plugins import make_plugin_manager
        from fsikit.validation.discovery import discover_cases, select_cases

        pm, _ = make_plugin_manager()
        for case in select_cases(discover_cases(pm, args.case_dirs), args.cases):
            print(f"{case.name:<28} {case.description}")
        return EXIT_OK
    out = Path(args.out)
    started = time.perf_counter()
    summary = api.validate(args.cases, quick=args.quick, out=out, case_dirs=args.case_dirs,
                           docs=args.docs, jobs=args.jobs,
                           progress=lambda line: print(line, flush=True))
    if summary.sizes["case"] == 0:
        print("fsikit validate: no validation cases found (see validation/README.md)")
    if args.docs:
        print(f"documentation page: {args.docs}")
    names = [str(name) for name in summary["case"].values]
    failed = [name for name, ok in zip(names, summary["passed"].values) if not ok]
    seconds = summary["wall_seconds"].values
    total = float(seconds.sum())
    elapsed = time.perf_counter() - started
    timing = (f"{total:.0f} s" if args.jobs == 1 else
              f"{elapsed:.0f} s ({total:.0f} s of cases, {args.jobs} at a time)")
    print(f"{len(names) - len(failed)} of {len(names)} cases passed in {timing}"
          + (f"; failed: {', '.join(failed)}" if failed else ""))
    if args.quick and elapsed > QUICK_BUDGET_SECONDS:
        slowest = sorted(zip(seconds, names), reverse=True)[:3]
        print(f"warning: --quick took {elapsed:.0f} s, over its budget of "
              f"{QUICK_BUDGET_SECONDS} s; the slowest cases: "
              + ", ".join(f"{name} ({s:.0f} s)" for s, name in slowest))
    print(f"summary: {out / 'summary.nc'}")
    print(f"report: {out / 'report.md'} (also report.html)")
    return EXIT_VALIDATION_FAILED if failed else EXIT_OK
