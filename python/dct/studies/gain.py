"""The gain study (`dct study gain`): W2011 Fig. 13 as a curve, the `balanced` case with the
inertia-phase target torque gain controller.torque_estimate_gain from 0.90 to 1.10 (the paper
shows 1.0 and 1.1); its table (gain.md) and plot (gain.png).
"""

from __future__ import annotations

import numpy as np

from ..sweep.design import design_grid
from ..sweep.plot import plot
from .units import column_header, format_value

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


def gain_points(lo=0.90, hi=1.10, n=21):
    """The design: n gains from lo to hi."""
    return design_grid({GAIN: [float(x) for x in np.linspace(lo, hi, n)]})


def gain_report(rows, path_md, path_png):
    """Writes the table (a row per gain, the failed points below it) and the plot of the metrics
    against the gain."""
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: r["point"][GAIN])
    lines = [
        "| gain | " + " | ".join(column_header(m) for m in GAIN_METRICS) + " |",
        "|---:" * (len(GAIN_METRICS) + 1) + "|",
    ]
    for r in ok:
        lines.append(
            f"| {r['point'][GAIN]:.2f} | "
            + " | ".join(format_value(m, r["metrics"].get(m)) for m in GAIN_METRICS)
            + " |"
        )
    failed = [r for r in rows if r["status"] != "ok"]
    lines += [f"\nfailed: {r['point']}: {r['error'].splitlines()[0]}" for r in failed]
    path_md.write_text("\n".join(lines) + "\n")
    plot(
        path_png,
        rows,
        [GAIN],
        GAIN_METRICS,
        title="balanced case: metrics vs torque-estimate gain (W2011 Fig. 13 at 1.0 and 1.1)",
    )
