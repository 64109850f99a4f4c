"""Plots in the style of W2011 Figs. 10-13: speeds (engine, drum, clutch-2 hub gamma2*omega_T,
clutch-1 hub gamma1*omega_T) in rpm, vehicle acceleration (and wheel acceleration on the right
axis, with the post-lock-up window of the p-p metric shaded), clutch pressures (or static
capacities with ideal actuation), clutch and engine torques, shift phase. Legends sit outside the
axes, the title is wrapped to the figure width."""

from __future__ import annotations

import textwrap

import numpy as np

from .metrics import WINDOW

RPM = 30.0 / np.pi


def plot_case(path, res, metrics=None, title=None, window=(1.9, 3.0)):
    """The W2011 Figs. 10-13 style figure of a run. Long on purpose: five panels, one short block
    each, top to bottom as they appear in the figure, sharing the same few locals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res["time"]
    p = res.info.get("parameters", {})
    g1 = p.get("powertrain.clutch1_gear_ratio", 4.443)
    g2 = p.get("powertrain.clutch2_gear_ratio", 3.3912)
    r_w = p.get("powertrain.wheel_radius", 0.32)
    fig, axes = plt.subplots(5, 1, figsize=(11, 13), sharex=True, gridspec_kw=dict(height_ratios=[3, 2, 2, 2, 1]))
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if metrics:
            ax.axvline(metrics["t_command"], color="0.5", lw=0.8, ls=":")
            if np.isfinite(metrics.get("t_lockup", np.nan)):
                ax.axvline(metrics["t_lockup"], color="0.5", lw=0.8, ls="--")

    ax = axes[0]
    ax.plot(t, res["powertrain.engine_speed"] * RPM, label="engine")
    ax.plot(t, res["powertrain.drum_speed"] * RPM, label="clutch drum")
    ax.plot(t, g2 * res["powertrain.transmission_speed"] * RPM, label="clutch 2 hub $\\gamma_2\\omega_T$")
    ax.plot(t, g1 * res["powertrain.transmission_speed"] * RPM, ":", label="clutch 1 hub $\\gamma_1\\omega_T$")
    ax.set_ylabel("speed [rpm]")
    _legend(ax)

    ax = axes[1]
    ax.plot(t, res["powertrain.vehicle_acceleration"], color="C4", label="vehicle")
    ax.set_ylabel("vehicle accel. [m/s²]")
    wheel = ax.secondary_yaxis("right", functions=(lambda a: a / r_w, lambda w: w * r_w))
    wheel.set_ylabel("wheel accel. [rad/s²]")
    if metrics and np.isfinite(metrics.get("t_lockup", np.nan)):
        t_lock = metrics["t_lockup"]
        ax.axvspan(t_lock, t_lock + WINDOW, color="C4", alpha=0.08)
        ax.text(
            t_lock + 0.005,
            0.9,
            f"post-lock-up p-p {metrics['post_lockup_pp_wheel']:.1f} rad/s² "
            f"({metrics['post_lockup_pp_vehicle']:.2f} m/s²) in {1e3 * WINDOW:.0f} ms",
            transform=ax.get_xaxis_transform(),
            fontsize=8,
            color="C4",
        )

    ax = axes[2]
    if "clutch1_hydraulics.clutch_pressure" in res:
        for k in (1, 2):
            ax.plot(t, res[f"clutch{k}_hydraulics.clutch_pressure"] / 1e5, label=f"clutch {k}")
        ax.set_ylabel("clutch pressure [bar]")
    else:
        for k in (1, 2):
            ax.plot(
                t,
                res[f"powertrain.clutch{k}_capacity"]
                if f"powertrain.clutch{k}_capacity" in res
                else res[f"controller.clutch{k}_force_command"],
                label=f"clutch {k}",
            )
        ax.set_ylabel("static capacity [N·m]" if "powertrain.clutch1_capacity" in res else "force cmd [N]")
    _legend(ax)

    ax = axes[3]
    ax.plot(t, res["powertrain.clutch1_torque"], label="clutch 1 $T_{C1}$")
    ax.plot(t, res["powertrain.clutch2_torque"], label="clutch 2 $T_{C2}$")
    ax.plot(t, res["powertrain.engine_torque"], ":", color="0.3", label="engine $T_E$")
    if "controller.target_clutch_torque" in res:
        ax.plot(t, res["controller.target_clutch_torque"], "--", color="C3", lw=0.8, label="target")
    ax.set_ylabel("torque [N·m]")
    _legend(ax)

    ax = axes[4]
    if "controller.shift_phase" in res:
        ax.step(t, res["controller.shift_phase"], where="post", color="k")
    ax.set_yticks([0, 1, 2, 3, 4], ["steady", "prep.", "torque", "inertia", "lock-up"], fontsize=8)
    ax.set_ylabel("shift phase")
    ax.set_xlabel("time [s]")
    lo, hi = window
    ax.set_xlim(max(lo, t[0]), min(hi, t[-1]))
    if title is None:
        title = f"{res.info.get('case', '')}: {res.info.get('system', '')}, step {res.info.get('step', 0):g} s"
    title = textwrap.fill(title, 100)
    if metrics:
        title += (
            f"\nshift {1e3 * metrics['shift_duration']:.0f} ms, torque hole {metrics['torque_hole_pct']:.0f} %, "
            f"post-lock-up p-p {metrics['post_lockup_pp_wheel']:.1f} rad/s²"
        )
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _legend(ax):
    ax.legend(loc="upper left", bbox_to_anchor=(1.07, 1.0), fontsize=8, borderaxespad=0.0)


def plot_drive(path, res, shifts):
    """The whole drive (dct/simulate/drive.py): vehicle speed and pedal, engine and synchronous
    speeds, the gears and shift phases, the clutch and engine torques; a dotted line at every
    shift command."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res["time"]
    p = res.info.get("parameters", {})
    g1 = p.get("powertrain.clutch1_gear_ratio", 4.443)
    g2 = p.get("powertrain.clutch2_gear_ratio", 3.3912)
    fig, axes = plt.subplots(4, 1, figsize=(12, 11), sharex=True, gridspec_kw=dict(height_ratios=[2, 2, 1, 2]))
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for m in shifts:
            ax.axvline(m["t_command"], color="0.5", lw=0.8, ls=":")

    ax = axes[0]
    ax.plot(t, 3.6 * res["powertrain.vehicle_speed"], color="C0", label="vehicle speed")
    ax.set_ylabel("vehicle speed [km/h]")
    pedal = ax.twinx()
    pedal.plot(
        t,
        res["controller.accelerator_pedal"]
        if "controller.accelerator_pedal" in res
        else res["driver.accelerator_pedal"],
        color="C1",
        lw=0.9,
    )
    pedal.set_ylabel("pedal [-]", color="C1")
    pedal.set_ylim(-0.05, 1.05)
    for k, m in enumerate(shifts, 1):
        ax.annotate(
            f"{k}: {m['from_gear']}→{m['to_gear']}",
            (m["t_command"], 0.95),
            xycoords=("data", "axes fraction"),
            fontsize=8,
        )

    ax = axes[1]
    ax.plot(t, res["powertrain.engine_speed"] * RPM, label="engine")
    ax.plot(t, g1 * res["powertrain.transmission_speed"] * RPM, ":", label="3rd synchronous $\\gamma_1\\omega_T$")
    ax.plot(t, g2 * res["powertrain.transmission_speed"] * RPM, ":", label="4th synchronous $\\gamma_2\\omega_T$")
    ax.set_ylabel("speed [rpm]")
    _legend(ax)

    ax = axes[2]
    ax.step(t, res["driver.requested_gear"], where="post", color="C2", label="requested gear")
    ax.step(t, res["controller.current_gear"], where="post", color="k", lw=0.9, label="current gear")
    ax.step(
        t, 2.5 + 0.1 * res["controller.shift_phase"], where="post", color="C3", lw=0.8, label="shift phase (×0.1 + 2.5)"
    )
    ax.set_ylabel("gear")
    _legend(ax)

    ax = axes[3]
    ax.plot(t, res["powertrain.clutch1_torque"], label="clutch 1 $T_{C1}$")
    ax.plot(t, res["powertrain.clutch2_torque"], label="clutch 2 $T_{C2}$")
    ax.plot(t, res["powertrain.engine_torque"], ":", color="0.3", label="engine $T_E$")
    ax.set_ylabel("torque [N·m]")
    ax.set_xlabel("time [s]")
    _legend(ax)
    fig.suptitle("drive: 40 km/h in 3rd, upshifts, a kickdown and a coast downshift (hydraulic system)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
