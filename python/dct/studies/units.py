"""The units and number formats of the metrics in the gain and hydraulics study tables (a metric
not listed: no unit, 4 significant digits)."""

from __future__ import annotations

import math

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


def format_value(metric, value):
    """A metric's value in its table unit and format; "–" for none."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    scale, _, fmt = UNITS.get(metric, (1, "", "{:.4g}"))
    return fmt.format(scale * float(value))


def column_header(metric):
    """A metric's column header with its unit."""
    unit = UNITS.get(metric, (1, "", ""))[1]
    return f"{metric} [{unit}]" if unit else metric
