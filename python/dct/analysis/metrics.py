"""Shift-quality metrics of docs/MODEL.md §5 from a runner Result (columns `instance.variable`), for
upshifts and downshifts alike (`shift_metrics`), and per shift of a run with several
(`every_shift`).

Definitions (t_cmd = shift command, t_lock = first lock of the on-coming clutch after it: clutch 2
in a 3→4 upshift, clutch 1 in a 4→3 downshift; "off-going" is the other one):
* shift duration t_lock - t_cmd; the command is the first sample with controller.shift_phase != 0
  (the controller's shift_start_time when it never leaves 0);
* phase durations: time spent in shift_phase = 1, 2, 3, 4 after the command;
* torque hole: pre-shift output-shaft torque (mean over the 50 ms before t_cmd) minus its
  minimum in [t_cmd, t_lock], in % of the pre-shift value;
* max |jerk|: max |d a_vehicle / dt| in [t_cmd, t_lock + 0.3 s] (backward difference);
* post-lock-up p-p: max - min of the wheel acceleration (rad/s2) and the vehicle acceleration
  (m/s2) in [t_lock, t_lock + 0.3 s] (W2011's metric);
* friction energy per clutch: clutchK_friction_energy at the end minus at t_cmd (J);
* off-going slip before the torque phase: the off-going clutch unlocked at any sample in [t_cmd,
  start of phase 2) (with the largest |slip| there; a power-on downshift slips it on purpose);
* chatter: lock-flag changes after t_lock (the on-coming clutch unlocking/relocking, the off-going
  one relocking);
* flare (downshifts): the largest engine speed above the new gear's synchronous speed (its ratio
  times the wheel speed, free of the transmission's 38 Hz ripple) in [t_cmd, t_lock], in rpm (0
  when it never gets above);
* tie-up torque: the largest torque with which the clutches work against each other beyond the
  handover, min(|T1|, |T2|) at the samples where T1 and T2 have opposite signs, from the end of
  the torque phase to t_lock + 0.3 s (N·m);
* inertia-phase ripple: peak-to-peak of the part above 20 Hz (zero-phase 2nd-order Butterworth
  high-pass, run forward and backward) of the engine torque (engine-torque chatter) and of the
  on-coming slip (the 38 Hz transmission-vehicle mode), over the inertia phase (shift_phase = 3)
  less its first and last 50 ms (one period at 20 Hz: the filter's settling and the phase-change
  steps are not an oscillation).
"""

from __future__ import annotations

import math

import numpy as np

WINDOW = 0.3
RIPPLE_CUTOFF = 20.0  # Hz
RIPPLE_MARGIN = 0.05  # s, left out at both ends of the inertia phase


def _biquad(x, b, a):
    """Direct form II transposed second-order section, initial state for a start at rest at x[0]'s level."""
    y = np.empty_like(x)
    z1 = z2 = 0.0
    for i, xi in enumerate(x):
        yi = b[0] * xi + z1
        z1 = b[1] * xi - a[1] * yi + z2
        z2 = b[2] * xi - a[2] * yi
        y[i] = yi
    return y


def highpass(x, h, cutoff=RIPPLE_CUTOFF):
    """Zero-phase high-pass of samples `x` (spacing `h`): a 2nd-order Butterworth section (bilinear
    transform, pre-warped) run forward and backward; the first sample is subtracted first so that a
    constant level passes as 0."""
    x = np.asarray(x, float)
    if x.size < 3:
        return np.zeros_like(x)
    k = math.tan(math.pi * cutoff * h)
    q = 1.0 / math.sqrt(2.0)
    norm = 1.0 / (1.0 + k / q + k * k)
    b = (norm, -2.0 * norm, norm)
    a = (1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm)
    y = _biquad(x - x[0], b, a)
    y = _biquad((y - y[-1])[::-1], b, a)[::-1]
    return y


def ripple_pp(x, h, mask, margin=RIPPLE_MARGIN):
    """Peak-to-peak of the part of x above RIPPLE_CUTOFF over the first contiguous run of `mask`,
    `margin` left out at both ends; nan when nothing is left."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return math.nan
    start = idx[0]
    stop = start + int(np.argmax(np.diff(np.r_[idx, idx[-1] + 2]) > 1)) + 1  # end of the first run
    n = int(round(margin / h))
    if stop - start <= 2 * n + 2:
        return math.nan
    y = highpass(x[start:stop], h)[n : stop - start - n]
    return float(np.ptp(y))


def _first(mask):
    idx = np.flatnonzero(mask)
    return int(idx[0]) if idx.size else None


class Window:
    """Rows [lo, hi) of a Result, with its interface (columns by name, `in`, info, data)."""

    def __init__(self, res, lo, hi):
        self.res, self.lo, self.hi = res, lo, hi
        self.info = res.info
        self.data = res.data[lo:hi]

    def __getitem__(self, name):
        return self.res[name][self.lo : self.hi]

    def __contains__(self, name):
        return name in self.res


def _gears(res, i_cmd):
    """(from gear, to gear) of the shift commanded at row i_cmd."""
    start = int(res["controller.current_gear"][i_cmd]) if "controller.current_gear" in res else 3
    if "controller.target_gear" in res:
        return start, int(res["controller.target_gear"][i_cmd])
    return start, 4 if start == 3 else 3


def shift_metrics(res) -> dict:
    """The metrics of the first shift of `res` (a Result or a Window of one)."""
    t = res["time"]
    h = float(t[1] - t[0])
    phase = res["controller.shift_phase"] if "controller.shift_phase" in res else np.zeros_like(t)
    i_cmd = _first(phase != 0)
    if i_cmd is None:
        ts = res.info.get("parameters", {}).get("controller.shift_start_time", 2.0)
        i_cmd = int(min(max(round((ts - t[0]) / h), 0), len(t) - 1))
    from_gear, to_gear = _gears(res, i_cmd)
    on, off = (2, 1) if to_gear == 4 else (1, 2)
    c_on = res[f"powertrain.clutch{on}_locked"] > 0.5
    c_off = res[f"powertrain.clutch{off}_locked"] > 0.5
    t_cmd = float(t[i_cmd])
    i_lock = _first(c_on & (np.arange(len(t)) >= i_cmd))
    m = dict(t_command=t_cmd, from_gear=from_gear, to_gear=to_gear)
    if "controller.shift_type" in res:
        m["shift_type"] = int(np.max(res["controller.shift_type"][i_cmd : (i_lock or len(t) - 1) + 1]))
    m["t_lockup"] = float(t[i_lock]) if i_lock is not None else math.nan
    m["shift_duration"] = m["t_lockup"] - t_cmd
    i_end = _first((phase == 0) & (np.arange(len(t)) > i_cmd))
    after = phase[i_cmd : i_end if i_end is not None else len(t)]
    for p, name in ((1, "preparation"), (2, "torque_phase"), (3, "inertia_phase"), (4, "lockup_phase")):
        m[f"{name}_duration"] = float(np.count_nonzero(after == p)) * h
    end_shift = i_lock if i_lock is not None else len(t) - 1

    tq = res["powertrain.output_shaft_torque"]
    i_pre = max(0, i_cmd - int(round(0.05 / h)))
    t_pre = float(np.mean(tq[i_pre : i_cmd + 1]))
    t_min = float(np.min(tq[i_cmd : end_shift + 1]))
    m["output_torque_pre"] = t_pre
    m["output_torque_min"] = t_min
    m["torque_hole_pct"] = 100.0 * (t_pre - t_min) / t_pre if t_pre > 0 else math.nan

    a = res["powertrain.vehicle_acceleration"]
    jerk = np.diff(a) / h
    i_win = min(len(t) - 1, end_shift + int(round(WINDOW / h)))
    m["max_abs_jerk"] = float(np.max(np.abs(jerk[i_cmd:i_win]))) if i_win > i_cmd else math.nan

    if i_lock is not None:
        w = res["powertrain.wheel_acceleration"][i_lock : i_win + 1]
        v = a[i_lock : i_win + 1]
        m["post_lockup_pp_wheel"] = float(np.ptp(w))
        m["post_lockup_pp_vehicle"] = float(np.ptp(v))
        m["post_lockup_window"] = float(t[i_win] - t[i_lock])
    else:
        m["post_lockup_pp_wheel"] = m["post_lockup_pp_vehicle"] = m["post_lockup_window"] = math.nan

    for k in (1, 2):
        e = res[f"powertrain.clutch{k}_friction_energy"]
        m[f"clutch{k}_friction_energy"] = float(e[-1] - e[i_cmd])

    i_tp = _first((phase == 2) & (np.arange(len(t)) >= i_cmd))
    i_tp = i_tp if i_tp is not None else end_shift
    pre = slice(i_cmd, i_tp)
    m["offgoing_slip_before_torque_phase"] = bool(np.any(~c_off[pre])) if i_tp > i_cmd else False
    s_off = res[f"powertrain.clutch{off}_slip_speed"][pre]
    m["offgoing_max_slip_before_torque_phase"] = float(np.max(np.abs(s_off))) if s_off.size else 0.0

    if i_lock is not None:
        after_on = c_on[i_lock:].astype(int)
        after_off = c_off[i_lock:].astype(int)
        m["lock_chatter"] = int(np.count_nonzero(np.diff(after_on))) + int(np.count_nonzero(np.diff(after_off) > 0))
    else:
        m["lock_chatter"] = -1
    shift = slice(i_cmd, end_shift + 1)
    if to_gear < from_gear:
        # The new gear's synchronous speed from the wheel speed (the transmission speed carries the
        # 38 Hz transmission-vehicle ripple, which is not a flare of the engine).
        hub = res["powertrain.drum_speed"][shift] - res[f"powertrain.clutch{on}_slip_speed"][shift]
        ratio = float(np.median(hub / res["powertrain.transmission_speed"][shift]))
        sync = ratio * res["powertrain.wheel_speed"][shift]
        flare = float(np.max(res["powertrain.engine_speed"][shift] - sync, initial=0.0))
        m["flare_rpm"] = max(flare, 0.0) * 30.0 / math.pi
    else:
        m["flare_rpm"] = math.nan
    # Beyond the handover: after the last sample of the torque phase (during it both carry torque).
    torque_phase = np.flatnonzero(phase[i_cmd : i_win + 1] == 2)
    i_handed = i_cmd + (int(torque_phase[-1]) + 1 if torque_phase.size else 0)
    t1 = res["powertrain.clutch1_torque"][i_handed : i_win + 1]
    t2 = res["powertrain.clutch2_torque"][i_handed : i_win + 1]
    fight = np.where(t1 * t2 < 0.0, np.minimum(np.abs(t1), np.abs(t2)), 0.0)
    m["tie_up_torque"] = float(np.max(fight, initial=0.0))
    inertia = phase == 3
    m["engine_torque_ripple_inertia"] = ripple_pp(res["powertrain.engine_torque"], h, inertia)
    m["slip_ripple_inertia"] = ripple_pp(res[f"powertrain.clutch{on}_slip_speed"], h, inertia)
    # end state
    m["end_clutch2_locked"] = bool(res["powertrain.clutch2_locked"][-1] > 0.5)
    m["end_clutch1_locked"] = bool(res["powertrain.clutch1_locked"][-1] > 0.5)
    m["end_clutch1_torque"] = float(res["powertrain.clutch1_torque"][-1])
    m["end_clutch2_torque"] = float(res["powertrain.clutch2_torque"][-1])
    m["end_gear"] = int(res["controller.current_gear"][-1]) if "controller.current_gear" in res else -1
    m["end_engaged_gear"] = int(res["powertrain.engaged_gear"][-1])
    m["has_nan"] = bool(np.isnan(res.data).any())
    m["real_time_factor"] = res.info.get("real_time_factor", math.nan)
    m["wall_time"] = res.info.get("wall_time", math.nan)
    return m


def every_shift(res) -> list[dict]:
    """shift_metrics of each shift of `res`: the rows from 50 ms before a shift command to 50 ms
    before the next one (or the end)."""
    phase = res["controller.shift_phase"]
    starts = np.flatnonzero((phase[1:] != 0) & (phase[:-1] == 0)) + 1
    h = float(res["time"][1] - res["time"][0])
    pre = int(round(0.05 / h))
    bounds = [max(0, int(i) - pre) for i in starts] + [len(phase)]
    return [shift_metrics(Window(res, lo, hi)) for lo, hi in zip(bounds, bounds[1:])]


# (key, header, format)
TABLE = [
    ("shift_duration", "shift [ms]", lambda x: f"{1e3 * x:.0f}"),
    ("preparation_duration", "prep. [ms]", lambda x: f"{1e3 * x:.0f}"),
    ("torque_phase_duration", "torque ph. [ms]", lambda x: f"{1e3 * x:.0f}"),
    ("inertia_phase_duration", "inertia ph. [ms]", lambda x: f"{1e3 * x:.0f}"),
    ("lockup_phase_duration", "lock-up ph. [ms]", lambda x: f"{1e3 * x:.0f}"),
    ("torque_hole_pct", "torque hole [%]", lambda x: f"{x:.1f}"),
    ("max_abs_jerk", "max abs jerk [m/s³]", lambda x: f"{x:.1f}"),
    ("post_lockup_pp_wheel", "p-p wheel acc. 0.3 s [rad/s²]", lambda x: f"{x:.2f}"),
    ("post_lockup_pp_vehicle", "p-p vehicle acc. 0.3 s [m/s²]", lambda x: f"{x:.3f}"),
    ("clutch1_friction_energy", "E_fric C1 [J]", lambda x: f"{x:.0f}"),
    ("clutch2_friction_energy", "E_fric C2 [J]", lambda x: f"{x:.0f}"),
    ("offgoing_slip_before_torque_phase", "C1 slip before torque ph.", lambda x: "yes" if x else "no"),
    ("lock_chatter", "lock chatter", lambda x: f"{x}"),
    ("flare_rpm", "flare [rpm]", lambda x: f"{x:.0f}"),
    ("tie_up_torque", "tie-up [N·m]", lambda x: f"{x:.1f}"),
    ("engine_torque_ripple_inertia", "T_E ripple > 20 Hz, inertia ph. [N·m p-p]", lambda x: f"{x:.1f}"),
    ("slip_ripple_inertia", "slip ripple > 20 Hz, inertia ph. [rad/s p-p]", lambda x: f"{x:.2f}"),
    ("wall_time", "wall [s]", lambda x: f"{x:.2f}"),
    ("real_time_factor", "× real time", lambda x: f"{x:.1f}"),
]


def markdown_table(metrics_by_case: dict, step=None) -> str:
    head = "| case | " + " | ".join(h for _, h, _ in TABLE) + " |"
    sep = "|---" * (len(TABLE) + 1) + "|"
    rows = []
    for case, m in metrics_by_case.items():
        cells = []
        for key, _, fmt in TABLE:
            x = m.get(key)
            cells.append("–" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt(x))
        rows.append(f"| {case} | " + " | ".join(cells) + " |")
    title = "# Shift-quality metrics (docs/MODEL.md §5)\n\n"
    if step:
        title += f"Communication step {step:g} s; definitions in python/dct/analysis/metrics.py.\n\n"
    return title + "\n".join([head, sep, *rows]) + "\n"
