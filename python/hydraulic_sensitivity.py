#!/usr/bin/env python3
"""Sensitivity study of the clutch hydraulics (docs/MODEL.md §2.6, W2011 §2.5 and Fig. 7), run through
the ClutchHydraulics FMU with fmpy.

For the nominal clutch torques 250 and 350 N.m and torque errors e = -10 % ... +10 % in 1 % steps,
the commanded torque (1 + e) T_nom is turned into a solenoid current by the static map below,
the FMU is driven with that current (25 ms fast fill at max_current first, as a shift controller
does, then the mapped current) until the clamp force has settled, and the resulting clutch torque
T = n mu_D R_eff F_A is compared with the commanded one.

Torque -> current map (steady state, from the FMU's own parameters and calculated parameters):
  clamp force   F_A = T / (n mu_D R_eff)            (Powertrain defaults n = 8, mu_D = 0.12,
                                                     R_eff = 0.0881 m, docs/MODEL.md §1.4)
  piston        x_p = X_0 + F_A / k_pack            (plate pack compressed by F_A)
  pressure      P_k = (F_A + F_s0 + k_s x_p) / A_p  = kiss_point_pressure + F_A (1 + k_s/k_pack) / A_p
                P_c = P_k                            (no flow to a dead-end chamber at rest)
  spool         x: the null offset where the supply-edge leakage equals the exhaust-edge leakage
                (edges pi D_s sqrt(x_open^2 + c_r^2), in series with the inlet and exhaust
                orifices, blended orifice law of docs/MODEL.md §2.1)
  valve balance K_i i = F_v0 + k_v x + P_c (A1 - A2)  (P_f1 = P_f2 = P_c at rest), i.e.
                i = P_c / pressure_per_current + (F_v0 + k_v x) / K_i
The study also runs the "near-null" map that drops the k_v x term (the FMU's kiss_point_current
uses it), to show what the spool offset is worth.

Writes results/hydraulic_sensitivity.csv, results/hydraulic_sensitivity.md and
results/hydraulic_sensitivity.png.

Usage: python python/hydraulic_sensitivity.py [--fmu fmus/ClutchHydraulics.fmu] [--out results]
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import shutil
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Powertrain defaults (docs/MODEL.md §1.4; parameters friction_surfaces, kinetic_friction_coefficient
# and the calculated clutch_effective_radius of the Powertrain FMU).
FRICTION_SURFACES = 8
MU_D = 0.12
R_EFF = 0.0881

NOMINAL_TORQUES = (250.0, 350.0)
ERRORS_PERCENT = tuple(range(-10, 11))

PARAMETERS = (
    "fluid_density",
    "discharge_coefficient",
    "laminar_transition_pressure",
    "spool_diameter",
    "radial_clearance",
    "spool_spring_stiffness",
    "spool_spring_preload",
    "solenoid_force_gain",
    "max_current",
    "inlet_orifice_diameter",
    "exhaust_orifice_diameter",
    "piston_area",
    "return_spring_stiffness",
    "contact_travel",
    "plate_pack_stiffness",
    "pressure_per_current",
    "kiss_point_pressure",
    "supply_pressure",
)


# ------------------------------------------------------------------------------------------
# The static map
# ------------------------------------------------------------------------------------------


def root_law(dp, p_tr):
    """sign(dp) sqrt|dp| with the C1 laminar blend below p_tr (docs/MODEL.md §2.1)."""
    if abs(dp) >= p_tr:
        return math.copysign(math.sqrt(abs(dp)), dp)
    u = dp / p_tr
    return math.sqrt(p_tr) * (5 * u - u**3) / 4


def _bisect(f, lo, hi, n=200):
    flo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo <= 1e-15 * max(1.0, abs(lo)):
            break
    return 0.5 * (lo + hi)


def _series_flow(k_orifice, k_edge, p_high, p_low, p_tr, orifice_upstream):
    """Flow through an orifice and an edge in series between p_high and p_low; returns it."""
    if k_edge == 0.0:
        return 0.0

    def mismatch(p_mid):
        if orifice_upstream:
            return k_orifice * root_law(p_high - p_mid, p_tr) - k_edge * root_law(p_mid - p_low, p_tr)
        return k_edge * root_law(p_high - p_mid, p_tr) - k_orifice * root_law(p_mid - p_low, p_tr)

    p_mid = _bisect(mismatch, p_low, p_high)
    if orifice_upstream:
        return k_orifice * root_law(p_high - p_mid, p_tr)
    return k_orifice * root_law(p_mid - p_low, p_tr)


def spool_offset(p, control_pressure):
    """Spool position at rest: supply-edge leakage (line -> inlet orifice -> supply edge -> P_c)
    equals exhaust-edge leakage (P_c -> exhaust edge -> exhaust orifice -> tank)."""
    kc = p["discharge_coefficient"] * math.sqrt(2.0 / p["fluid_density"])
    k_orifice = lambda d: kc * math.pi * d * d / 4  # noqa: E731
    edge = lambda opening: kc * math.pi * p["spool_diameter"] * math.hypot(max(opening, 0.0), p["radial_clearance"])  # noqa: E731
    p_tr = p["laminar_transition_pressure"]

    def net(x):
        q_sup = _series_flow(
            k_orifice(p["inlet_orifice_diameter"]), edge(x), p["supply_pressure"], control_pressure, p_tr, True
        )
        q_exh = _series_flow(k_orifice(p["exhaust_orifice_diameter"]), edge(-x), control_pressure, 0.0, p_tr, False)
        return q_sup - q_exh

    span = 50 * p["radial_clearance"]
    return _bisect(net, -span, span)


def torque_to_current(p, torque, spool_term=True):
    """(current, clamp force, clutch pressure, spool offset) for the steady clutch torque `torque`."""
    clamp = torque / (FRICTION_SURFACES * MU_D * R_EFF)
    pressure = (
        p["kiss_point_pressure"]
        + clamp * (1.0 + p["return_spring_stiffness"] / p["plate_pack_stiffness"]) / p["piston_area"]
    )
    x = spool_offset(p, pressure) if spool_term else 0.0
    current = (
        pressure / p["pressure_per_current"]
        + (p["spool_spring_preload"] + p["spool_spring_stiffness"] * x) / p["solenoid_force_gain"]
    )
    return current, clamp, pressure, x


def clamp_to_torque(clamp):
    return FRICTION_SURFACES * MU_D * R_EFF * clamp


# ------------------------------------------------------------------------------------------
# The FMU
# ------------------------------------------------------------------------------------------


class Hydraulics:
    """The ClutchHydraulics FMU, unpacked once; `settle(current)` runs one fresh instance."""

    def __init__(self, fmu_path):
        from fmpy import extract, read_model_description

        self.md = read_model_description(fmu_path)
        self._tmp = tempfile.mkdtemp(prefix="hydraulics_")
        self.unzipdir = extract(fmu_path, unzipdir=self._tmp)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        slave = self._instance("parameters")
        self.params = dict(zip(PARAMETERS, slave.getReal([self.vr[n] for n in PARAMETERS])))
        slave.terminate()
        slave.freeInstance()

    def _instance(self, name, current=0.0):
        from fmpy.fmi2 import FMU2Slave

        slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([self.vr["solenoid_current"]], [current])
        slave.exitInitializationMode()
        return slave

    def settle(self, current, h=1e-3, fast_fill=0.025, min_time=0.3, window=0.05, rel=1e-7, max_time=5.0):
        """Start exhausted (steady at 0 A), fast fill, then hold `current` until the clamp force
        changes by less than rel over `window`. Returns (clamp force, clutch pressure, control
        pressure, spool position, settle time)."""
        slave = self._instance("sensitivity")
        i_max = self.params["max_current"]
        vr_i, vr_f = self.vr["solenoid_current"], self.vr["clamp_force"]
        n_window = int(round(window / h))
        t, k, history = 0.0, 0, []
        try:
            while True:
                slave.setReal([vr_i], [i_max if t < fast_fill - 1e-12 else current])
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                k += 1
                t = k * h
                history.append(slave.getReal([vr_f])[0])
                if t >= min_time - 1e-12 and len(history) > n_window:
                    f_now, f_then = history[-1], history[-1 - n_window]
                    if abs(f_now - f_then) <= rel * max(abs(f_now), 1.0):
                        break
                if t > max_time:
                    raise RuntimeError(f"clamp force not settled after {max_time} s at {current} A")
            names = ("clamp_force", "clutch_pressure", "control_pressure", "spool_position")
            values = slave.getReal([self.vr[n] for n in names])
            return (*values, t)
        finally:
            slave.terminate()
            slave.freeInstance()

    def cleanup(self):
        shutil.rmtree(self._tmp, ignore_errors=True)


def study(hyd, nominal_torques=NOMINAL_TORQUES, errors_percent=ERRORS_PERCENT, near_null=True):
    """One row per (nominal torque, error): commanded and resulting torques of both maps."""
    rows = []
    for t_nom in nominal_torques:
        for e in errors_percent:
            commanded = (1.0 + e / 100.0) * t_nom
            current, _clamp, pressure, x = torque_to_current(hyd.params, commanded)
            f_a, p_k, p_c, x_fmu, t_settle = hyd.settle(current)
            resulting = clamp_to_torque(f_a)
            row = {
                "nominal_torque": t_nom,
                "error_percent": e,
                "commanded_torque": commanded,
                "current": current,
                "map_pressure": pressure,
                "map_spool_position": x,
                "clutch_pressure": p_k,
                "control_pressure": p_c,
                "spool_position": x_fmu,
                "clamp_force": f_a,
                "resulting_torque": resulting,
                "torque_error_percent": 100.0 * (resulting - commanded) / commanded,
                "settle_time": t_settle,
            }
            if near_null:
                current0 = torque_to_current(hyd.params, commanded, spool_term=False)[0]
                resulting0 = clamp_to_torque(hyd.settle(current0)[0])
                row.update(
                    near_null_current=current0,
                    near_null_resulting_torque=resulting0,
                    near_null_error_percent=100.0 * (resulting0 - commanded) / commanded,
                )
            rows.append(row)
    return rows


# ------------------------------------------------------------------------------------------
# Output
# ------------------------------------------------------------------------------------------


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})


def markdown_table(rows):
    lines = [
        "| T_nom (N·m) | e (%) | commanded (N·m) | current (A) | P_k (bar) | resulting (N·m) | error (%) "
        "| near-null map: resulting (N·m) | error (%) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['nominal_torque']:.0f} | {r['error_percent']:+d} | {r['commanded_torque']:.1f} | {r['current']:.5f} "
            f"| {r['clutch_pressure'] * 1e-5:.4f} | {r['resulting_torque']:.4f} | {r['torque_error_percent']:+.1e} "
            f"| {r.get('near_null_resulting_torque', float('nan')):.3f} "
            f"| {r.get('near_null_error_percent', float('nan')):+.3f} |"
        )
    return "\n".join(lines) + "\n"


def summary(rows):
    out = []
    for t_nom in sorted({r["nominal_torque"] for r in rows}):
        sel = [r for r in rows if r["nominal_torque"] == t_nom]
        worst = max(abs(r["torque_error_percent"]) for r in sel)
        line = f"T_nom = {t_nom:.0f} N·m: largest |resulting − commanded| = {worst:.1e} % of the commanded torque"
        if "near_null_error_percent" in sel[0]:
            e0 = [r["near_null_error_percent"] for r in sel]
            line += f"; near-null map (k_v x dropped): {min(e0):+.3f} % … {max(e0):+.3f} %"
        out.append(line)
    return out


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for t_nom, color in zip(sorted({r["nominal_torque"] for r in rows}), ("tab:blue", "tab:red")):
        sel = [r for r in rows if r["nominal_torque"] == t_nom]
        e = [r["error_percent"] for r in sel]
        ax1.plot(
            [r["commanded_torque"] for r in sel],
            [r["resulting_torque"] for r in sel],
            "o",
            color=color,
            ms=4,
            label=f"FMU, T_nom = {t_nom:.0f} N·m",
        )
        ax2.plot(
            e, [r["torque_error_percent"] for r in sel], "o-", color=color, ms=4, label=f"{t_nom:.0f} N·m, full map"
        )
        if "near_null_error_percent" in sel[0]:
            ax2.plot(
                e,
                [r["near_null_error_percent"] for r in sel],
                "x--",
                color=color,
                ms=4,
                label=f"{t_nom:.0f} N·m, near-null map (k_v x dropped)",
            )
    lo = min(r["commanded_torque"] for r in rows)
    hi = max(r["commanded_torque"] for r in rows)
    ax1.plot([lo, hi], [lo, hi], "k-", lw=0.8, label="ideal (resulting = commanded)")
    ax1.set_xlabel("commanded torque (1 + e) T_nom (N·m)")
    ax1.set_ylabel("resulting steady clutch torque (N·m)")
    ax1.set_title("Resulting vs commanded torque")
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    ax2.axhline(0.0, color="k", lw=0.8)
    ax2.set_xlabel("torque variance e (%)")
    ax2.set_ylabel("(resulting − commanded)/commanded (%)")
    ax2.set_title("Torque error (W2011 Fig. 7 right: ≈ 2.5 % at ±10 %, 350 N·m)")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=os.path.join(REPO, "fmus", "ClutchHydraulics.fmu"))
    ap.add_argument("--out", default=os.path.join(REPO, "results"))
    args = ap.parse_args(argv)
    if not os.path.isfile(args.fmu):
        raise SystemExit(f"{args.fmu} missing: run `cargo run --release --bin package` first")
    os.makedirs(args.out, exist_ok=True)
    hyd = Hydraulics(args.fmu)
    try:
        rows = study(hyd)
    finally:
        hyd.cleanup()
    write_csv(rows, os.path.join(args.out, "hydraulic_sensitivity.csv"))
    lines = summary(rows)
    with open(os.path.join(args.out, "hydraulic_sensitivity.md"), "w") as f:
        f.write("# Hydraulic sensitivity study (W2011 §2.5, Fig. 7) through the ClutchHydraulics FMU\n\n")
        f.write(f"n = {FRICTION_SURFACES}, mu_D = {MU_D}, R_eff = {R_EFF} m; steady state after a 25 ms fast fill.\n\n")
        f.write(markdown_table(rows))
        f.write("\n" + "\n".join(f"- {s}" for s in lines) + "\n")
    plot(rows, os.path.join(args.out, "hydraulic_sensitivity.png"))
    for s in lines:
        print(s)
    print(f"wrote {args.out}/hydraulic_sensitivity.csv, .md, .png")


if __name__ == "__main__":
    main()
