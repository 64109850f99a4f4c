"""`dct study`: the shipped sweep studies (docs/SWEEPS.md), run like any sweep (serial, LocalCluster
or a running Dask cluster):

gain        W2011 Fig. 13 as a curve: the `balanced` case over the inertia-phase target torque
            gain (gain.py).
findings    W2011 Figs. 10-13 as distributions: every case over a Monte Carlo of the lock instant and
            the hydraulic tolerances, medians and quartiles, box plots, the findings checked
            (findings.py).
hydraulics  W2011 Fig. 7 through the whole system: each ClutchHydraulics parameter -10 % and +10 %
            on both clutch circuits at once, in the `hydraulic` case (hydraulics.py).

python -m dct study gain|hydraulics|findings [--serial | --scheduler ADDRESS | --workers N] [--out DIR]
writes DIR/{journal.jsonl, results.csv, <study>.png, <study>.md} (default results/studies/<study>;
findings: one folder per case under DIR). This module: the arguments and the run of a study.
"""

from __future__ import annotations

import pathlib
import shutil
import sys

from ..sweep.cli import add_execution_arguments, run_sweep, summary
from ..sweep.design import ParameterSpace
from ..sweep.sweep import Sweep
from ..system.definition import CASES, REPO
from . import findings
from .docs import SWEEPS, write_block
from .gain import gain_points, gain_report
from .hydraulics import hydraulic_points, hydraulic_report


def add_arguments(p):
    """The arguments of `dct study`."""
    p.add_argument("study", choices=("gain", "hydraulics", "findings"))
    p.add_argument("--case", default=None, help="case (default: balanced for gain, hydraulic for hydraulics)")
    p.add_argument("--gain-range", default="0.90:1.10:21", metavar="A:B:N", help="gain study: N gains from A to B")
    p.add_argument("--delta", type=float, default=0.10, help="hydraulics study: relative variation (default 0.10)")
    p.add_argument("--samples", type=int, default=40, help="findings study: Monte Carlo samples per case (default 40)")
    p.add_argument("--seed", type=int, default=1, help="findings study: Monte Carlo seed (default 1)")
    p.add_argument(
        "--preset",
        choices=("table2-fit",),
        default=None,
        help="findings study: Powertrain parameter preset (default table1)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="INST.PARAM=VALUE",
        help="findings study: an override for every case (a variant), repeatable",
    )
    p.add_argument(
        "--update-docs",
        action="store_true",
        help="write the study's tables into the docs: findings into docs/VALIDATION.md, gain and hydraulics "
        "into docs/SWEEPS.md (between their markers)",
    )
    p.add_argument("--stop", type=float, default=3.0, help="stop time [s] (default 3)")
    p.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    p.add_argument("--out", default=None, help="output folder (default results/studies/<study>)")
    add_execution_arguments(p)


def main(args) -> int:
    if args.study == "findings":
        return findings.main(args)
    case = args.case or ("balanced" if args.study == "gain" else "hydraulic")
    out = pathlib.Path(args.out or REPO / "results" / "studies" / args.study)
    try:
        if args.study == "gain":
            a, b, n = args.gain_range.split(":")
            points = gain_points(float(a), float(b), int(n))
        else:
            points = hydraulic_points(ParameterSpace(CASES[case].system, args.fmu_dir), case, args.delta)
        sweep = Sweep(case, points, out, stop_time=args.stop, step=args.step, fmu_dir=args.fmu_dir)
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"dct study: {e}", file=sys.stderr)
        return 2
    rows = run_sweep(sweep, args)
    if args.study == "gain":
        gain_report(rows, out / "gain.md", out / "gain.png")
    else:
        hydraulic_report(rows, sweep.space, case, args.delta, out / "hydraulics.md", out / "hydraulics.png")
    print(summary(sweep, rows))
    print(f"wrote {out}/{args.study}.md and {out}/{args.study}.png")
    if args.update_docs:
        write_block(SWEEPS, f"study:{args.study}", (out / f"{args.study}.md").read_text(encoding="utf-8"))
        shutil.copyfile(out / f"{args.study}.png", SWEEPS.parent / "img" / f"sweep_{args.study}.png")
        print(f"updated {SWEEPS} and docs/img/sweep_{args.study}.png")
    return 0
