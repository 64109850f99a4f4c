"""The two shipped sweep studies (docs/SWEEPS.md), run like any sweep (serial, LocalCluster or a
running Dask cluster):

gain        W2011 Fig. 13 as a curve: the `balanced` case with the inertia-phase target torque
            gain controller.torque_estimate_gain from 0.90 to 1.10 (the paper shows 1.0 and 1.1).
findings    W2011 Figs. 10-13 as distributions: every case over a Monte Carlo of the lock instant and
            the hydraulic tolerances, medians and quartiles, box plots, the findings checked
            (findings.py).
hydraulics  W2011 Fig. 7 through the whole system: each ClutchHydraulics parameter of
            HYDRAULIC_PARAMETERS -10 % and +10 % on both clutch circuits at once (one at a time,
            the others nominal), in the `hydraulic` case. Only the plant changes: the controller
            keeps its own copy of the hydraulic parameters (its current map), so each point is a
            hardware tolerance the calibration does not know about.

python -m dct study gain|hydraulics|findings [--serial | --scheduler ADDRESS | --workers N] [--out DIR]
writes DIR/{journal.jsonl, results.csv, <study>.png, <study>.md} (default results/studies/<study>;
findings: one folder per case under DIR).
"""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np

from . import sweep as sw
from .system import REPO

GAIN = "controller.torque_estimate_gain"
GAIN_METRICS = (
    "post_lockup_pp_wheel",
    "post_lockup_pp_vehicle",
    "shift_duration",
    "inertia_phase_duration",
    "clutch2_friction_energy",
    "max_abs_jerk",
    "torque_hole_pct",
    "lock_chatter",
)

# Parameters of both clutch circuits (docs/MODEL.md §2.4): the static balances (valve, piston, pack), the
# fill (dead volume, inlet orifice, compressibility) and the line pressure (an input's start value).
HYDRAULIC_PARAMETERS = (
    "solenoid_force_gain",
    "feedback_area_difference",
    "spool_spring_preload",
    "spool_spring_stiffness",
    "piston_area",
    "return_spring_preload",
    "return_spring_stiffness",
    "contact_travel",
    "plate_pack_stiffness",
    "clutch_dead_volume",
    "inlet_orifice_diameter",
    "bulk_modulus",
    "supply_pressure",
)
HYDRAULIC_METRICS = (
    "shift_duration",
    "inertia_phase_duration",
    "torque_hole_pct",
    "max_abs_jerk",
    "post_lockup_pp_wheel",
    "offgoing_max_slip_before_torque_phase",
    "clutch1_friction_energy",
    "clutch2_friction_energy",
)
CLUTCHES = ("clutch1_hydraulics", "clutch2_hydraulics")

# name: (unit scale, unit, format)
UNITS = {
    "shift_duration": (1e3, "ms", "{:.1f}"),
    "torque_phase_duration": (1e3, "ms", "{:.1f}"),
    "inertia_phase_duration": (1e3, "ms", "{:.1f}"),
    "torque_hole_pct": (1, "%", "{:.2f}"),
    "max_abs_jerk": (1, "m/s³", "{:.1f}"),
    "post_lockup_pp_wheel": (1, "rad/s²", "{:.2f}"),
    "post_lockup_pp_vehicle": (1, "m/s²", "{:.3f}"),
    "clutch1_friction_energy": (1, "J", "{:.0f}"),
    "clutch2_friction_energy": (1, "J", "{:.0f}"),
    "lock_chatter": (1, "", "{:.0f}"),
    "offgoing_max_slip_before_torque_phase": (1, "rad/s", "{:.2f}"),
}


def gain_points(lo=0.90, hi=1.10, n=21):
    return sw.design_grid({GAIN: [float(x) for x in np.linspace(lo, hi, n)]})


def hydraulic_points(space: sw.ParameterSpace, case, delta=0.10):
    """The nominal point, then each parameter at (1 - delta) and (1 + delta) of its nominal value
    on both clutches."""
    points = [{}]
    for p in HYDRAULIC_PARAMETERS:
        for f in (1 - delta, 1 + delta):
            points.append({f"{c}.{p}": f * space.numeric_nominal(f"{c}.{p}", case) for c in CLUTCHES})
    return points


def _fmt(metric, value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    scale, _, fmt = UNITS.get(metric, (1, "", "{:.4g}"))
    return fmt.format(scale * float(value))


def _header(metric):
    unit = UNITS.get(metric, (1, "", ""))[1]
    return f"{metric} [{unit}]" if unit else metric


def gain_report(rows, path_md, path_png):
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: r["point"][GAIN])
    lines = ["| gain | " + " | ".join(_header(m) for m in GAIN_METRICS) + " |", "|---:" * (len(GAIN_METRICS) + 1) + "|"]
    for r in ok:
        lines.append(
            f"| {r['point'][GAIN]:.2f} | " + " | ".join(_fmt(m, r["metrics"].get(m)) for m in GAIN_METRICS) + " |"
        )
    failed = [r for r in rows if r["status"] != "ok"]
    lines += [f"\nfailed: {r['point']}: {r['error'].splitlines()[0]}" for r in failed]
    path_md.write_text("\n".join(lines) + "\n")
    sw.plot(
        path_png,
        rows,
        [GAIN],
        GAIN_METRICS,
        title="balanced case: metrics vs torque-estimate gain (W2011 Fig. 13 at 1.0 and 1.1)",
    )


def _which(point):
    """The hydraulic parameter a point varies and its factor (None, 1.0 for the nominal point)."""
    return next(iter(point)).partition(".")[2] if point else None


def hydraulic_report(rows, space, case, delta, path_md, path_png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nominal = next((r for r in rows if not r["point"]), None)
    if nominal is None or nominal["status"] != "ok":
        path_md.write_text("the nominal run failed or is missing; no sensitivities\n")
        return
    effect = {}  # parameter -> {factor: row}
    for r in rows:
        p = _which(r["point"])
        if p is not None:
            c = f"{CLUTCHES[0]}.{p}"
            factor = r["point"][c] / space.numeric_nominal(c, case)
            effect.setdefault(p, {})[round(factor, 6)] = r
    lo, hi = round(1 - delta, 6), round(1 + delta, 6)
    pct = f"{100 * delta:g} %"
    head = [
        "| parameter (both clutches) | "
        + " | ".join(f"{_header(m)} −{pct} / +{pct}" for m in HYDRAULIC_METRICS)
        + " |",
        "|---" + "|---:" * len(HYDRAULIC_METRICS) + "|",
        "| nominal | " + " | ".join(_fmt(m, nominal["metrics"].get(m)) for m in HYDRAULIC_METRICS) + " |",
    ]
    for p in HYDRAULIC_PARAMETERS:
        if p not in effect:
            continue
        cells = []
        for m in HYDRAULIC_METRICS:
            pair = []
            for f in (lo, hi):
                r = effect[p].get(f)
                if r is None or r["status"] != "ok":
                    pair.append("failed" if r is not None else "–")
                    continue
                d = r["metrics"].get(m) - nominal["metrics"].get(m) if r["metrics"].get(m) is not None else math.nan
                pair.append(("+" if d >= 0 else "−") + _fmt(m, abs(d)))
            cells.append(" / ".join(pair))
        head.append(f"| {p} | " + " | ".join(cells) + " |")
    failed = [r for r in rows if r["status"] != "ok"]
    head += [f"\nfailed: {r['point']}: {r['error'].splitlines()[0]}" for r in failed]
    path_md.write_text("Change from the nominal run (nominal row: absolute values).\n\n" + "\n".join(head) + "\n")

    # tornado plots: change of each metric, -delta (left bar colour) and +delta
    params = [p for p in HYDRAULIC_PARAMETERS if p in effect]
    fig, axes = plt.subplots(2, math.ceil(len(HYDRAULIC_METRICS) / 2), figsize=(16, 7.5), sharey=True)
    y = np.arange(len(params))
    for ax, m in zip(axes.flat, HYDRAULIC_METRICS):
        scale = UNITS.get(m, (1, "", ""))[0]
        for f, colour, off in ((lo, "tab:blue", -0.2), (hi, "tab:red", 0.2)):
            d = []
            for p in params:
                r = effect[p].get(f)
                ok = r is not None and r["status"] == "ok" and r["metrics"].get(m) is not None
                d.append(scale * (r["metrics"][m] - nominal["metrics"][m]) if ok else np.nan)
            ax.barh(y + off, d, height=0.4, color=colour, label=("−" if f < 1 else "+") + pct)
        ax.axvline(0, color="k", lw=0.6)
        ax.set_title(f"Δ {_header(m)} (nominal {_fmt(m, nominal['metrics'][m])})", fontsize=8)
        ax.grid(True, axis="x", alpha=0.3)
        ax.tick_params(labelsize=7)
    axes.flat[0].set_yticks(y, params)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(
        f"{case} case: ±{pct} of each ClutchHydraulics parameter (both clutches), controller unchanged", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path_png, dpi=80)
    plt.close(fig)


def add_arguments(p):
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
        help="findings study: write the tables into docs/VALIDATION.md (between its findings markers)",
    )
    p.add_argument("--stop", type=float, default=3.0, help="stop time [s] (default 3)")
    p.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    p.add_argument("--out", default=None, help="output folder (default results/studies/<study>)")
    sw.add_execution_arguments(p)


def main(args) -> int:
    if args.study == "findings":
        from . import findings

        return findings.main(args)
    case = args.case or ("balanced" if args.study == "gain" else "hydraulic")
    out = pathlib.Path(args.out or REPO / "results" / "studies" / args.study)
    try:
        if args.study == "gain":
            a, b, n = args.gain_range.split(":")
            points = gain_points(float(a), float(b), int(n))
        else:
            points = hydraulic_points(sw.ParameterSpace(sw.CASES[case].system, args.fmu_dir), case, args.delta)
        sweep = sw.Sweep(case, points, out, stop_time=args.stop, step=args.step, fmu_dir=args.fmu_dir)
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"dct study: {e}", file=sys.stderr)
        return 2
    rows = sw.run_sweep(sweep, args)
    if args.study == "gain":
        gain_report(rows, out / "gain.md", out / "gain.png")
    else:
        hydraulic_report(rows, sweep.space, case, args.delta, out / "hydraulics.md", out / "hydraulics.png")
    print(sw.summary(sweep, rows))
    print(f"wrote {out}/{args.study}.md and {out}/{args.study}.png")
    return 0
