"""The hydraulics study (`dct study hydraulics`): W2011 Fig. 7 through the whole system, each
ClutchHydraulics parameter of HYDRAULIC_PARAMETERS -10 % and +10 % on both clutch circuits at once
(one at a time, the others nominal), in the `hydraulic` case; its table of changes from the
nominal run (hydraulics.md) and tornado plots (hydraulics.png). Only the plant changes: the
controller keeps its own copy of the hydraulic parameters (its current map), so each point is a
hardware tolerance the calibration does not know about.
"""

from __future__ import annotations

import math

import numpy as np

from ..sweep.design import ParameterSpace
from .units import UNITS, column_header, format_value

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


def hydraulic_points(space: ParameterSpace, case, delta=0.10):
    """The nominal point, then each parameter at (1 - delta) and (1 + delta) of its nominal value
    on both clutches."""
    points = [{}]
    for p in HYDRAULIC_PARAMETERS:
        for f in (1 - delta, 1 + delta):
            points.append({f"{c}.{p}": f * space.numeric_nominal(f"{c}.{p}", case) for c in CLUTCHES})
    return points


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
        + " | ".join(f"{column_header(m)} −{pct} / +{pct}" for m in HYDRAULIC_METRICS)
        + " |",
        "|---" + "|---:" * len(HYDRAULIC_METRICS) + "|",
        "| nominal | " + " | ".join(format_value(m, nominal["metrics"].get(m)) for m in HYDRAULIC_METRICS) + " |",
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
                pair.append(("+" if d >= 0 else "−") + format_value(m, abs(d)))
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
        ax.set_title(f"Δ {column_header(m)} (nominal {format_value(m, nominal['metrics'][m])})", fontsize=8)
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
