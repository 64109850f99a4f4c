"""Command line:
    python -m dct simulate [CASE|all] [--step 1e-4] [--stop 3] [--set inst.param=value ...]
        [--out results/] [--controller other.fmu] [--rate inst=M ...] [--plain]
    python -m dct sweep CASE --param inst.param=SPEC ...    (sweep.py)
    python -m dct study gain|hydraulics|findings             (studies.py)

Writes <out>/<case>.csv (time and every output of every instance, columns `instance.variable`),
<out>/<case>.png (W2011 Figs. 10-13 style) and <out>/metrics.md (one table, every case run).
`dct` is this module's console script (pyproject.toml).
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import sys

from .system import CASES, REPO


def check_overrides(overrides, runners):
    """Every --set name must exist in one of the systems run (an instance another system lacks,
    e.g. clutch1_hydraulics in the ideal case, is left out there); raises ValueError naming the
    first that does not, with the nearest valid name (Runner.check_parameters)."""
    runners = list(runners)
    for key in overrides:
        inst = key.partition(".")[0]
        having = [r for r in runners if inst in r.system.instances]
        if not having:  # the error of the first system names its instances and the nearest one
            runners[0].check_parameters([key])
        for r in having:
            r.check_parameters([key])


def _version():
    """The installed distribution's version (pyproject.toml), or "source" for python/ on PYTHONPATH."""
    from importlib import metadata

    try:
        return metadata.version("dct-fmu")
    except metadata.PackageNotFoundError:
        return "source"


def build_parser(prog):
    """The parser of `dct`: simulate (here), sweep (sweep.py) and study (studies.py)."""
    parser = argparse.ArgumentParser(prog=prog, description="DCT co-simulation (W2011)")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    add_simulate_arguments(sub.add_parser("simulate", help="run reference cases (docs/MODEL.md §4)"))
    from . import studies, sweep

    sweep.add_arguments(
        sub.add_parser("sweep", help="a parameter sweep of one case, serial or on Dask (docs/SWEEPS.md)")
    )
    studies.add_arguments(sub.add_parser("study", help="the shipped sweep studies (docs/SWEEPS.md)"))
    return parser


def add_simulate_arguments(sim):
    sim.add_argument(
        "case",
        nargs="?",
        default="all",
        choices=[*list(CASES), "all", "drive"],
        help="a case of docs/MODEL.md §4, all of them, or drive (~30 s with several shifts; dct/drive.py)",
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
        "(bit-identical to every step); an external controller only when asked (runner.py docstring)",
    )
    sim.add_argument(
        "--plain",
        action="store_true",
        help="the reference scheme: every instance every step, every input set every step (same results, slower)",
    )
    sim.add_argument("--no-plot", action="store_true")
    sim.add_argument("--verbose", "-v", action="store_true", help="show the FMUs' log messages")


def main(argv=None):
    prog = "dct" if pathlib.Path(sys.argv[0]).name == "dct" else "python -m dct"
    parser = build_parser(prog)
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if getattr(args, "verbose", False) else logging.WARNING, format="%(name)s: %(message)s"
    )
    from . import studies, sweep

    try:
        if args.command == "sweep":
            return sweep.main(args)
        if args.command == "study":
            return studies.main(args)
    except sweep.DaskMissing as e:
        print(f"dct {args.command}: {e}", file=sys.stderr)
        return 2
    return simulate(args, parser)


def simulate(args, parser):
    """`dct simulate`: runs the cases, writes <out>/<case>.csv/.png and <out>/metrics.md; returns
    the exit status."""
    from .metrics import markdown_table
    from .runner import parse_rates, parse_set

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
    cases = list(CASES) if args.case == "all" else [args.case]
    out = pathlib.Path(args.out)
    table = {}
    runners = {}
    try:
        status = open_runners(cases, args, overrides, runners)
        if status:
            return status
        out.mkdir(parents=True, exist_ok=True)
        for name in cases:
            m = simulate_one(name, args, overrides, rates, runners, out)
            if m is None:
                return 1
            table[name] = m
    finally:
        for r in runners.values():
            r.close()
    (out / "metrics.md").write_text(markdown_table(table, args.step))
    print(f"wrote {out}/{{{','.join(cases)}}}.csv/.png and {out}/metrics.md")
    return 0


def simulate_drive(args, overrides):
    """`dct simulate drive`: the drive of dct/drive.py (its own stop time); returns the exit status."""
    from . import drive
    from .runner import SimulationError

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


def open_runners(cases, args, overrides, runners):
    """Adds one Runner per system of `cases` to `runners` and checks the --set names against them;
    returns 0, else the exit status after printing the error (the caller closes `runners`)."""
    from .runner import Runner

    for name in cases:
        system = CASES[name].system
        if system not in runners:
            try:
                runners[system] = Runner(system, fmu_dir=args.fmu_dir, controller=args.controller)
            except (FileNotFoundError, ValueError) as e:
                print(f"dct: {e}", file=sys.stderr)
                return 1
    try:
        check_overrides(overrides, runners.values())
    except ValueError as e:
        print(f"dct simulate: --set {e}", file=sys.stderr)
        return 2
    return 0


def simulate_one(name, args, overrides, rates, runners, out):
    """Runs case `name`, writes its CSV (and plot), prints its line; returns its metrics, or None
    after printing why it failed."""
    from .metrics import shift_metrics
    from .runner import SimulationError, simulate_case

    case = CASES[name]
    # an override for an instance this system lacks (e.g. hydraulics in the ideal case) is skipped
    inst = set(runners[case.system].system.instances)
    ov = {k: v for k, v in overrides.items() if k.partition(".")[0] in inst}
    case_rates = None if rates is None else {k: m for k, m in rates.items() if k in inst}
    try:
        res = simulate_case(
            case,
            ov,
            stop_time=args.stop,
            step=args.step,
            runner=runners[case.system],
            rates=case_rates,
            skip_unchanged=not args.plain,
        )
    except (SimulationError, KeyError, ValueError) as e:
        print(f"dct: case {name} failed: {e}", file=sys.stderr)
        return None
    m = shift_metrics(res)
    res.write_csv(out / f"{name}.csv")
    if not args.no_plot:
        from .plots import plot_case

        source = f" (W2011 {case.w2011.split(':')[0]})" if case.w2011.startswith("Fig") else ""
        plot_case(out / f"{name}.png", res, m, title=f"{name}: {case.description}{source}")
    print(
        f"{name}: shift {1e3 * m['shift_duration']:.0f} ms, torque hole {m['torque_hole_pct']:.1f} %, "
        f"post-lock-up p-p {m['post_lockup_pp_wheel']:.2f} rad/s², {m['wall_time']:.2f} s wall "
        f"({m['real_time_factor']:.1f}x real time)"
    )
    return m
