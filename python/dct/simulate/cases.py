"""The reference cases of `dct simulate` (docs/MODEL.md §4): one Runner per system, the --set
names checked against them, each case run, written (CSV, plot) and reported (metrics.md).
"""

from __future__ import annotations

import pathlib
import sys

from ..analysis.metrics import markdown_table, shift_metrics
from ..analysis.plots import plot_case
from ..cosim.instances import SimulationError
from ..cosim.runner import Runner, simulate_case
from ..system.definition import CASES


def simulate_cases(cases, args, overrides, rates):
    """Runs `cases` (names of CASES), writes <out>/<case>.csv/.png and <out>/metrics.md; returns
    the exit status."""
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


def open_runners(cases, args, overrides, runners):
    """Adds one Runner per system of `cases` to `runners` and checks the --set names against them;
    returns 0, else the exit status after printing the error (the caller closes `runners`)."""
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
        source = f" (W2011 {case.w2011.split(':')[0]})" if case.w2011.startswith("Fig") else ""
        plot_case(out / f"{name}.png", res, m, title=f"{name}: {case.description}{source}")
    print(
        f"{name}: shift {1e3 * m['shift_duration']:.0f} ms, torque hole {m['torque_hole_pct']:.1f} %, "
        f"post-lock-up p-p {m['post_lockup_pp_wheel']:.2f} rad/s², {m['wall_time']:.2f} s wall "
        f"({m['real_time_factor']:.1f}x real time)"
    )
    return m
