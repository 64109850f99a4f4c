#!/usr/bin/env python3
"""Open-loop clutch-to-clutch handover of the Powertrain FMU, run through fmpy.

The car runs at 80 km/h in 3rd gear (clutch 1 locked) at throttle 0.3. At t = 1.0 s the clamp
force of clutch 1 ramps from its start value to 0 over 50 ms while the clamp force of clutch 2
ramps from 0 to the force that gives 300 N.m of kinetic torque, n mu_D R_eff F = 300 (n, mu_D
and R_eff are read from the FMU; R_eff is its calculated parameter clutch_effective_radius).
Nothing closes the loop: this is the plant alone, as W2011's open-loop shift. The run goes on to
3 s and writes every output of the FMU to results/powertrain_open_loop.csv and a plot to
results/powertrain_open_loop.png.

Usage: python python/demo_open_loop.py [--fmu fmus/Powertrain.fmu] [--out results] [--step H]
"""

import argparse
import csv
import ctypes
import os
import shutil
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def handover_forces(t, f1_start, f2_target, t_shift=1.0, ramp=0.05):
    """Clamp forces (clutch 1, clutch 2) at time t: linear ramps over [t_shift, t_shift + ramp]."""
    s = min(max((t - t_shift) / ramp, 0.0), 1.0)
    return f1_start * (1.0 - s), f2_target * s


def check_binary(unzipdir, model_identifier):
    """Fail with a clear message when the FMU's shared library cannot run yet."""
    from fmpy import platform, sharedLibraryExtension

    library = os.path.join(unzipdir, "binaries", platform, model_identifier + sharedLibraryExtension)
    if not os.path.isfile(library):
        raise SystemExit(f"demo: the FMU has no binary for {platform} ({library})")
    handle = ctypes.CDLL(library)
    missing = [f for f in ("fmi2Instantiate", "fmi2DoStep", "fmi2GetReal") if not hasattr(handle, f)]
    if missing:
        raise SystemExit(
            f"demo: {model_identifier}{sharedLibraryExtension} exports no {', '.join(missing)}: "
            "the FMI 2.0 layer of the library is not built yet"
        )


def simulate(
    fmu_path,
    stop_time=3.0,
    step=None,
    throttle=0.3,
    speed_kmh=80.0,
    t_shift=1.0,
    ramp=0.05,
    handover_torque=300.0,
    slave_class=None,
    unzipdir=None,
):
    """Runs the handover and returns (columns, info): columns maps name -> numpy array (time, the
    inputs and every output); info holds the parameters the plot needs. Long on purpose: a demo
    of plain fmpy, read top to bottom as the FMI 2.0 call sequence of one co-simulation."""
    from fmpy import extract, read_model_description

    md = read_model_description(fmu_path)
    model_identifier = md.coSimulation.modelIdentifier
    variables = {v.name: v for v in md.modelVariables}
    vr = {name: v.valueReference for name, v in variables.items()}
    if step is None:
        step = float(md.defaultExperiment.stepSize) if md.defaultExperiment and md.defaultExperiment.stepSize else 1e-3
    f1_start = float(variables["clutch1_clamp_force"].start)

    own_unzipdir = unzipdir is None
    if own_unzipdir:
        unzipdir = extract(fmu_path)
    if slave_class is None:
        from fmpy.fmi2 import FMU2Slave as slave_class

        check_binary(unzipdir, model_identifier)

    outputs = [v for v in md.modelVariables if v.causality == "output"]
    by_type = {t: [v for v in outputs if v.type == t] for t in ("Real", "Integer", "Enumeration", "Boolean")}
    fmu = slave_class(
        guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=model_identifier, instanceName="powertrain"
    )
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        fmu.setReal([vr["initial_vehicle_speed"]], [speed_kmh / 3.6])
        fmu.setInteger([vr["initial_gear"]], [3])
        fmu.setReal(
            [vr["throttle"], vr["clutch1_clamp_force"], vr["clutch2_clamp_force"], vr["road_grade"]],
            [throttle, f1_start, 0.0, 0.0],
        )
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        r_eff, mu_d, gamma1, gamma2 = fmu.getReal(
            [
                vr["clutch_effective_radius"],
                vr["kinetic_friction_coefficient"],
                vr["clutch1_gear_ratio"],
                vr["clutch2_gear_ratio"],
            ]
        )
        (n_surfaces,) = fmu.getInteger([vr["friction_surfaces"]])
        f2_target = handover_torque / (n_surfaces * mu_d * r_eff)

        n_steps = int(round(stop_time / step))
        rows = []

        def record(t, f1, f2):
            row = [t, throttle, f1, f2]
            if by_type["Real"]:
                row += list(fmu.getReal([v.valueReference for v in by_type["Real"]]))
            integers = by_type["Integer"] + by_type["Enumeration"]
            if integers:
                row += list(fmu.getInteger([v.valueReference for v in integers]))
            if by_type["Boolean"]:
                row += [float(b) for b in fmu.getBoolean([v.valueReference for v in by_type["Boolean"]])]
            rows.append(row)

        f1, f2 = handover_forces(0.0, f1_start, f2_target, t_shift, ramp)
        record(0.0, f1, f2)
        for k in range(n_steps):
            t = k * step
            f1, f2 = handover_forces(t, f1_start, f2_target, t_shift, ramp)
            fmu.setReal([vr["clutch1_clamp_force"], vr["clutch2_clamp_force"]], [f1, f2])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            record((k + 1) * step, f1, f2)
        fmu.terminate()
    finally:
        fmu.freeInstance()
        if own_unzipdir:
            shutil.rmtree(unzipdir, ignore_errors=True)

    names = ["time", "throttle", "clutch1_clamp_force", "clutch2_clamp_force"]
    names += [v.name for v in by_type["Real"] + by_type["Integer"] + by_type["Enumeration"] + by_type["Boolean"]]
    data = np.array(rows, dtype=float)
    columns = {name: data[:, i] for i, name in enumerate(names)}
    info = dict(
        r_eff=r_eff,
        mu_d=mu_d,
        n_surfaces=n_surfaces,
        f1_start=f1_start,
        f2_target=f2_target,
        gamma1=gamma1,
        gamma2=gamma2,
        t_shift=t_shift,
        ramp=ramp,
        step=step,
        throttle=throttle,
        handover_torque=handover_torque,
    )
    return columns, info


def write_csv(path, columns):
    names = list(columns)
    data = np.column_stack([columns[n] for n in names])
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for row in data:
            writer.writerow([repr(float(x)) for x in row])


def plot(path, columns, info):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rpm = 30.0 / np.pi
    t = columns["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True, gridspec_kw=dict(height_ratios=[3, 2, 2, 1]))
    for ax in axes:
        ax.axvspan(info["t_shift"], info["t_shift"] + info["ramp"], color="0.9", zorder=0)
        ax.grid(True, alpha=0.3)

    ax = axes[0]
    ax.plot(t, columns["engine_speed"] * rpm, label="engine $\\omega_E$")
    ax.plot(t, columns["drum_speed"] * rpm, label="drum $\\omega_D$")
    ax.plot(t, info["gamma1"] * columns["transmission_speed"] * rpm, "--", label="$\\gamma_1\\omega_T$ (3rd)")
    ax.plot(t, info["gamma2"] * columns["transmission_speed"] * rpm, "--", label="$\\gamma_2\\omega_T$ (4th)")
    ax.set_ylabel("speed [rpm]")
    ax.legend(loc="best", fontsize=9)
    ax.set_title(
        f"Powertrain FMU, open-loop clutch-to-clutch handover at t = {info['t_shift']:g} s "
        f"(throttle {info['throttle']:g}, clutch 2 to {info['handover_torque']:g} N·m kinetic)"
    )

    ax = axes[1]
    ax.plot(t, columns["vehicle_acceleration"], color="C4")
    ax.set_ylabel("vehicle acceleration [m/s²]")

    ax = axes[2]
    ax.plot(t, columns["clutch1_torque"], label="clutch 1 $T_{C1}$")
    ax.plot(t, columns["clutch2_torque"], label="clutch 2 $T_{C2}$")
    ax.plot(t, columns["engine_torque"], ":", color="0.3", label="engine $T_E$")
    ax.set_ylabel("torque [N·m]")
    ax.legend(loc="best", fontsize=9)

    ax = axes[3]
    ax.step(t, columns["clutch1_locked"] + 1.1, where="post", label="clutch 1 locked")
    ax.step(t, columns["clutch2_locked"], where="post", label="clutch 2 locked")
    ax.set_yticks([0, 1, 1.1, 2.1], ["open", "locked", "open", "locked"], fontsize=8)
    ax.set_ylabel("lock flags")
    ax.legend(loc="center right", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_xlim(t[0], t[-1])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", default=os.path.join(REPO, "fmus", "Powertrain.fmu"))
    parser.add_argument("--out", default=os.path.join(REPO, "results"), help="folder for the CSV and the PNG")
    parser.add_argument(
        "--step",
        type=float,
        default=None,
        help="communication step [s] (default: the FMU's DefaultExperiment stepSize)",
    )
    parser.add_argument("--stop-time", type=float, default=3.0)
    args = parser.parse_args(argv)
    if not os.path.isfile(args.fmu):
        raise SystemExit(f"demo: {args.fmu} does not exist; build it with `cargo run --release --bin package`")

    columns, info = simulate(args.fmu, stop_time=args.stop_time, step=args.step)
    os.makedirs(args.out, exist_ok=True)
    csv_path = os.path.join(args.out, "powertrain_open_loop.csv")
    png_path = os.path.join(args.out, "powertrain_open_loop.png")
    write_csv(csv_path, columns)
    plot(png_path, columns, info)
    end = {k: v[-1] for k, v in columns.items()}
    print(
        f"open-loop handover: R_eff = {info['r_eff'] * 1000:.2f} mm, clutch 2 force {info['f2_target']:.0f} N; "
        f"at t = {end['time']:g} s clutch1_locked = {bool(end['clutch1_locked'])}, "
        f"clutch2_locked = {bool(end['clutch2_locked'])}, engine {end['engine_speed'] * 30 / np.pi:.0f} rpm"
    )
    print(f"wrote {os.path.relpath(csv_path)} and {os.path.relpath(png_path)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
