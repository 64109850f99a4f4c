"""`dct sweep`: its arguments (add_arguments; the execution arguments, add_execution_arguments,
are the studies' too), the points they describe, and the sweeps run the way they say (serially,
on a LocalCluster or on a running cluster), with sweep.png and a summary line.
"""

from __future__ import annotations

import sys

from ..system.definition import CASES, REPO
from .design import design_grid, design_list, design_monte_carlo, parse_axis, read_points_csv
from .execution import dask_client
from .plot import PLOT_METRICS, plot
from .sweep import Sweep
from .task import close_runners


def add_execution_arguments(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    g.add_argument("--scheduler", metavar="ADDRESS", help="use a running Dask cluster (e.g. tcp://host:8786)")
    g.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: the cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--retry-failed", action="store_true", help="run the points that failed before again")
    p.add_argument("--fmu-dir", default=None, help="folder of the FMUs (default fmus/)")


def add_arguments(p):
    p.add_argument("case", choices=list(CASES))
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="a sweep axis, repeatable: NAME is instance.variable (or a+b linked: one axis setting both); "
        "SPEC is A:B:N (N values from A to B), v1,v2,... (a list, enumeration item names allowed), "
        "or uniform:A:B / normal:MEAN:SD with --design mc",
    )
    p.add_argument(
        "--design",
        choices=("grid", "list", "mc"),
        default="grid",
        help="grid: full factorial (default); list: the value lists zipped; mc: Monte Carlo",
    )
    p.add_argument("--points", metavar="CSV", help="a list design from a CSV file (header: parameter names)")
    p.add_argument("--samples", type=int, default=100, help="Monte Carlo samples (default 100)")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="INST.PARAM=VALUE",
        help="a fixed override for every point (as in simulate), repeatable",
    )
    p.add_argument("--stop", type=float, default=3.0, help="stop time [s] (default 3)")
    p.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    p.add_argument("--out", default=str(REPO / "results" / "sweep"), help="output folder (default results/sweep)")
    p.add_argument("--metrics", default=",".join(PLOT_METRICS), help="metrics to plot, comma-separated")
    p.add_argument("--no-plot", action="store_true")
    add_execution_arguments(p)


def points_from_args(args) -> list[dict]:
    if args.points:
        if args.param:
            raise ValueError("give either --points or --param")
        return read_points_csv(args.points)
    axes = {}
    for item in args.param:
        name, sep, spec = item.partition("=")
        if not sep or "." not in name:
            raise ValueError(f"--param expects instance.variable=SPEC, got {item!r}")
        axes[name.strip()] = parse_axis(spec.strip())
    if not axes:
        raise ValueError("no sweep axis: give --param NAME=SPEC (or --points CSV)")
    dist = {n: a for n, a in axes.items() if isinstance(a, tuple)}
    if args.design == "mc":
        if len(dist) != len(axes):
            raise ValueError("--design mc needs every --param as uniform:A:B or normal:MEAN:SD")
        return design_monte_carlo(dist, args.samples, args.seed)
    if dist:
        raise ValueError(f"{', '.join(dist)}: a distribution needs --design mc")
    return (design_grid if args.design == "grid" else design_list)(axes)


def run_sweep(sweep: Sweep, args):
    """Runs `sweep` the way the execution arguments say; returns its rows."""
    return run_sweeps([sweep], args)[0]


def run_sweeps(sweeps: list, args) -> list:
    """Runs the sweeps one after the other on one Dask client (or serially) the way the execution
    arguments say; returns the rows of each."""
    progress = not args.no_progress
    if args.serial:
        try:
            return [s.run(None, progress=progress, retry_failed=args.retry_failed) for s in sweeps]
        finally:
            close_runners()
    if not any(s.pending(args.retry_failed) for s in sweeps):  # nothing to run: no cluster to start
        return [s.run(None, progress=False) for s in sweeps]
    with dask_client(args.scheduler, args.workers) as client:
        return [s.run(client, progress=progress, retry_failed=args.retry_failed) for s in sweeps]


def summary(sweep, rows):
    failed = sum(r["status"] == "error" for r in rows)
    lost = sum(r["status"] == "lost" for r in rows)
    return (
        f"sweep {sweep.case}: {len(rows)} of {len(sweep.tasks)} points in {sweep.out}/results.csv "
        f"({sweep.computed} computed now, {len(rows) - sweep.computed} from before, {failed} failed"
        + (f", {lost} lost by the cluster: they run again next time)" if lost else ")")
    )


def main(args) -> int:
    from ..cosim.values import parse_set  # here: fmpy is not needed to parse the command line

    try:
        sweep = Sweep(
            args.case,
            points_from_args(args),
            args.out,
            fixed=parse_set(args.set),
            stop_time=args.stop,
            step=args.step,
            fmu_dir=args.fmu_dir,
        )
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"dct sweep: {e}", file=sys.stderr)
        return 2
    rows = run_sweep(sweep, args)
    if not args.no_plot and rows:
        plot(
            sweep.out / "sweep.png",
            rows,
            sweep.columns,
            [m for m in args.metrics.split(",") if m],
            title=f"{args.case}: {len(rows)} points",
        )
    print(summary(sweep, rows))
    return 0
