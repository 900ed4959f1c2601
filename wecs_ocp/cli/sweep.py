"""``wecs-ocp sweep FILE.toml``: run a sweep description on dask (or in this process), resumably."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from ..batch import Case, load_sweep, run_sweep
from ..errors import ParameterError
from .common import add_json, emit_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a sweep of cases (trims, simulations) on dask, resuming where it stopped",
                       description="Run the cases of a sweep description (TOML: kinds, grids, seeds; see docs/batch.md) "
                                   "on a local dask cluster or an existing scheduler. One JSON result per case and a "
                                   "manifest are written to the results folder; finished cases are skipped when the "
                                   "sweep is started again.")
    p.add_argument("file", metavar="FILE.toml", help="the sweep description")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of a local dask cluster (default: the CPU count); 0 runs the cases "
                            "in this process without dask")
    where.add_argument("--scheduler", default=None, metavar="ADDR",
                       help="address of a running dask scheduler, tcp://HOST:PORT")
    p.add_argument("--results", default=None, metavar="DIR",
                   help="results folder (default: the file's results_dir, or FILE.results beside it)")
    p.add_argument("--retries", type=int, default=None, metavar="K",
                   help="extra attempts per case after a worker death or an unexpected error (default: the file's, 2)")
    p.add_argument("--dry-run", action="store_true", help="validate the file and count the cases; run nothing")
    add_json(p)
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    if args.workers is not None and args.workers < 0:
        raise ParameterError(f"--workers {args.workers}: expected 0 (in this process) or more worker processes")
    if args.retries is not None and args.retries < 0:
        raise ParameterError(f"--retries {args.retries}: expected a whole number >= 0")
    if args.scheduler is not None and "://" not in args.scheduler:
        raise ParameterError(f"--scheduler {args.scheduler}: expected an address tcp://HOST:PORT")
    sweep = load_sweep(args.file, args.results)
    if args.dry_run:
        kinds: dict[str, int] = {}
        for c in sweep.cases:
            kinds[c.kind] = kinds.get(c.kind, 0) + 1
        if args.json:
            emit_json({"cases_total": len(sweep.cases), "kinds": kinds, "results_dir": str(sweep.results_dir)})
        else:
            print(f"sweep '{sweep.name}': {len(sweep.cases)} cases ({', '.join(f'{n} {k}' for k, n in kinds.items())}), "
                  f"results in {sweep.results_dir}")
        return 0
    from tqdm import tqdm

    bar: Any = None

    def progress(done: int, total: int, case: Case | None, state: str) -> None:
        nonlocal bar
        if case is None:
            bar = tqdm(total=total, desc=f"sweep {sweep.name}", unit="case", file=sys.stderr, leave=False)
            return
        bar.update(1)
        if state == "failed":
            bar.set_postfix_str(f"failed: {case.kind} {case.case_id}")

    try:
        summary = run_sweep(sweep, workers=args.workers, scheduler=args.scheduler, retries=args.retries,
                            progress=progress)
    finally:
        if bar is not None:
            bar.close()
    out = summary.to_dict()
    if args.json:
        emit_json(out)
        return 0
    print(f"sweep '{sweep.name}': {out['cases_total']} cases: {out['cases_done']} done now, {out['cases_skipped']} "
          f"skipped (done before), {out['cases_failed']} failed; {out['wall_time_s']:.1f} s")
    print(f"  results and manifest in {out['results_dir']}")
    if out["cases_failed"]:
        print("  failed cases and their errors are listed in the manifest (state \"failed\")")
    return 0
