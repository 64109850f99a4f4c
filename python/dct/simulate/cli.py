"""`dct simulate`: its arguments, and the run they ask for: reference cases (cases.py) or the drive
(drive.py).

Writes <out>/<case>.csv (time and every output of every instance, columns `instance.variable`),
<out>/<case>.png (W2011 Figs. 10-13 style) and <out>/metrics.md (one table, every case run); the
drive writes <out>/drive.csv, drive.md, drive.png and drive_shift<k>.png.
"""

from __future__ import annotations

import pathlib
import sys

from ..system.definition import CASES, REPO


def add_arguments(sim):
    """The arguments of `dct simulate`."""
    sim.add_argument(
        "case",
        nargs="?",
        default="all",
        choices=[*list(CASES), "all", "drive"],
        help="a case of docs/MODEL.md §4, all of them, or drive (~30 s with several shifts; dct/simulate/drive.py)",
    )
    sim.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    sim.add_argument("--stop", type=float, default=3.0, help="stop time [s] (default 3)")
    sim.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="INST.PARAM=VALUE",
        help="override any FMU parameter (or input start value), repeatable; enumerations by item name",
    )
    sim.add_argument("--out", default=str(REPO / "results"), help="output folder (default results/)")
    sim.add_argument("--fmu-dir", default=None, help="folder of the FMUs (default fmus/)")
    sim.add_argument(
        "--controller",
        default=None,
        metavar="FMU",
        help="an external controller FMU replacing fmus/ShiftController.fmu (docs/CONTROLLER_CONTRACT.md; "
        "check it first: python -m dct.check_controller FMU --actuation ...)",
    )
    sim.add_argument(
        "--rate",
        action="append",
        default=[],
        metavar="INST=M",
        help="step INST every M base steps (an integer, or auto = its sample_period / step), repeatable; "
        "instances not named take every step. Default: our own controller at its sample period "
        "(bit-identical to every step); an external controller only when asked (dct/cosim/rates.py)",
    )
    sim.add_argument(
        "--plain",
        action="store_true",
        help="the reference scheme: every instance every step, every input set every step (same results, slower)",
    )
    sim.add_argument("--no-plot", action="store_true")
    sim.add_argument("--verbose", "-v", action="store_true", help="show the FMUs' log messages")


def main(args, parser):
    """`dct simulate`: the --set and --rate items read, then the cases or the drive run; returns the
    exit status."""
    from ..cosim.rates import parse_rates
    from ..cosim.values import parse_set

    try:
        overrides = parse_set(args.set)
        rates = parse_rates(args.rate)
    except ValueError as e:
        parser.error(str(e))
    if args.plain and rates is not None:
        parser.error("--plain and --rate exclude each other")
    if args.plain:
        rates = {}
    if args.case == "drive":
        return simulate_drive(args, overrides)
    from .cases import simulate_cases

    return simulate_cases(list(CASES) if args.case == "all" else [args.case], args, overrides, rates)


def simulate_drive(args, overrides):
    """`dct simulate drive`: the drive of drive.py (its own stop time); returns the exit status."""
    from ..cosim.instances import SimulationError
    from . import drive

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        res = drive.simulate_drive(overrides, step=args.step, fmu_dir=args.fmu_dir, controller=args.controller)
    except (SimulationError, KeyError, ValueError, FileNotFoundError) as e:
        print(f"dct: the drive failed: {e}", file=sys.stderr)
        return 1
    shifts = drive.report(res, out, plot=not args.no_plot)
    for k, m in enumerate(shifts, 1):
        print(
            f"shift {k}: {drive.SHIFT_NAMES.get(m.get('shift_type', 0), 'shift')} {m['from_gear']}->{m['to_gear']} "
            f"at {m['t_command']:.2f} s, {1e3 * m['shift_duration']:.0f} ms, flare {m['flare_rpm']:.0f} rpm, "
            f"tie-up {m['tie_up_torque']:.1f} N.m, post-lock-up p-p {m['post_lockup_pp_wheel']:.2f} rad/s²"
        )
    print(f"wrote {out}/drive.csv, drive.md, drive.png and drive_shift1..{len(shifts)}.png")
    return 0
