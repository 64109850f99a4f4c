"""The packaged ClutchHydraulics FMU, driven through fmpy: static accuracy against the analytic
valve and piston balances, steady initialization, convergence of the fast-fill + step case in the
tolerance and the communication step (contact time measured from outside), and the solver
statistics outputs. The FMI behaviour (instances, rollback, serialization, reset, bad values) is
in test_fmi_behaviour.py."""

import re

import pytest

from fmu_harness import Fmu, run
from scenarios import fast_fill_inputs

STATIC = ("control_pressure", "clutch_pressure", "spool_position", "piston_position", "clamp_force")
PARAMS = (
    "solenoid_force_gain",
    "spool_spring_preload",
    "spool_spring_stiffness",
    "feedback_area_difference",
    "piston_area",
    "return_spring_preload",
    "return_spring_stiffness",
    "contact_travel",
    "kiss_point_pressure",
    "kiss_point_current",
    "max_current",
)


@pytest.fixture(scope="module")
def fmu(fmu_paths):
    f = Fmu(fmu_paths["ClutchHydraulics"])
    yield f
    f.cleanup()


def settle(fmu, current, stop=0.6, h=1e-3):
    """Exhausted start (steady at 0 A), then `current` held: the trajectory of STATIC."""
    inst = fmu.instance("static")
    inst.initialize()
    p = inst.get_all(PARAMS)
    r = run(inst, stop, h, {"solenoid_current": lambda t: current}, record=(*STATIC, "piston_contact"))
    inst.free()
    return p, r


@pytest.mark.parametrize("current", [0.2, 0.35, 0.5, 0.65, 0.8, 0.95])
def test_static_valve_and_piston_balance(fmu, current):
    p, r = settle(fmu, current)
    last = {n: r[n][-1] for n in STATIC}
    # settled: nothing moves over the last 100 ms
    for n in ("control_pressure", "clutch_pressure", "clamp_force"):
        assert abs(r[n][-1] - r[n][-101]) <= 1e-6 * abs(r[n][-1]), n
    x = last["spool_position"]
    assert abs(x) < 0.05e-3, "the spool regulates near null"
    balance = (p["solenoid_force_gain"] * current - p["spool_spring_preload"] - p["spool_spring_stiffness"] * x) / p[
        "feedback_area_difference"
    ]
    assert last["control_pressure"] == pytest.approx(balance, rel=0.01)
    assert last["clutch_pressure"] == pytest.approx(last["control_pressure"], rel=1e-3), (
        "no flow, no drop to the clutch"
    )
    assert last["clutch_pressure"] > p["kiss_point_pressure"]
    f_a = (
        last["clutch_pressure"] * p["piston_area"]
        - p["return_spring_preload"]
        - p["return_spring_stiffness"] * last["piston_position"]
    )
    assert last["clamp_force"] == pytest.approx(f_a, rel=0.005)
    assert last["clamp_force"] > 0 and r["piston_contact"][-1]
    assert last["piston_position"] > p["contact_travel"]


@pytest.mark.parametrize("fraction", [0.0, 0.6, 0.9, 0.97])
def test_no_clamp_force_below_the_kiss_point(fmu, fraction):
    """Currents below the kiss-point current: the steady pressure stays below the kiss-point
    pressure, the piston never reaches the plates, F_A = 0 throughout."""
    inst = fmu.instance("kiss")
    inst.initialize()
    p = inst.get_all(PARAMS)
    inst.free()
    current = fraction * p["kiss_point_current"]
    _, r = settle(fmu, current, stop=0.4)
    assert all(f == 0.0 for f in r["clamp_force"])
    assert not any(r["piston_contact"])
    assert max(r["piston_position"]) < p["contact_travel"]
    assert max(r["clutch_pressure"]) < p["kiss_point_pressure"]


@pytest.mark.parametrize("current, locked", [(0.6, True), (0.0, False)])
def test_steady_initialization_has_no_transient(fmu, current, locked):
    inst = fmu.instance("steady")
    inst.initialize(solenoid_current=current)
    names = (*STATIC, "control_pressure", "flow_to_clutch", "piston_velocity")
    start = inst.get_all(names)
    assert inst.get("piston_contact") == locked
    assert inst.get("piston_at_stop") == (not locked)
    if locked:
        assert start["clamp_force"] > 1000.0
    else:
        assert start["clamp_force"] == 0.0 and start["piston_position"] == 0.0
        # exhausted: only the back-pressure of the supply-edge leakage through the exhaust
        # orifice (≈ 0.04 bar), far below what lifts the piston off its stop
        assert 0.0 <= start["clutch_pressure"] < 5e3
    r = run(inst, 0.2, 1e-3, {"solenoid_current": lambda t: current}, record=names)
    inst.free()
    for n in ("clutch_pressure", "control_pressure", "clamp_force"):
        scale = max(abs(start[n]), 1e3 if "pressure" in n else 1.0)
        assert max(abs(v - start[n]) for v in r[n]) <= 1e-6 * scale, n
    for n in ("spool_position", "piston_position"):
        assert max(abs(v - start[n]) for v in r[n]) <= 1e-9, n
    assert max(abs(v) for v in r["flow_to_clutch"]) < 1e-9


def test_empty_initial_state_starts_from_rest(fmu):
    """initial_state = empty (docs/MODEL.md §2.4): every pressure 0, piston on its stop, spool on its
    exhaust stop x = -x_max (the spring preload holds it there: F_v0/k_v > x_max), at rest."""
    inst = fmu.instance("empty")
    inst.initialize(initial_state=2, solenoid_current=0.6)
    for n in (
        "clutch_pressure",
        "control_pressure",
        "outlet_pressure",
        "feedback1_pressure",
        "feedback2_pressure",
        "supply_gallery_pressure",
        "exhaust_gallery_pressure",
        "spool_velocity",
        "piston_position",
        "piston_velocity",
        "clamp_force",
        "clutch_inflow_volume",
    ):
        assert inst.get(n) == 0.0, n
    assert inst.get("spool_position") == -inst.get("spool_travel")
    assert inst.get("spool_spring_preload") / inst.get("spool_spring_stiffness") > inst.get("spool_travel")
    assert not inst.get("piston_contact") and inst.get("piston_at_stop")
    r = run(inst, 0.3, 1e-3, {"solenoid_current": lambda t: 0.6}, record=("clutch_pressure", "piston_contact"))
    inst.free()
    assert r["clutch_pressure"][1] > 0.0, "fills from empty"
    assert r["piston_contact"][-1]


def test_empty_circuit_without_current_stays_at_rest(fmu):
    """The empty state is a rest state: with no current the spool stays on its exhaust stop and the
    piston on its stop (only the supply gallery fills from the line, and the closed edges leak a
    little into the control gallery)."""
    inst = fmu.instance("rest")
    inst.initialize(initial_state=2, solenoid_current=0.0)
    x_max = inst.get("spool_travel")
    kiss = inst.get("kiss_point_pressure")
    r = run(
        inst,
        0.2,
        1e-3,
        {"solenoid_current": lambda t: 0.0},
        record=("spool_position", "spool_at_stop", "piston_position", "piston_at_stop", "clutch_pressure"),
    )
    inst.free()
    assert all(x == -x_max for x in r["spool_position"]) and all(r["spool_at_stop"])
    assert all(x == 0.0 for x in r["piston_position"]) and all(r["piston_at_stop"])
    assert max(r["clutch_pressure"]) < 0.1 * kiss


def test_fast_fill_from_empty_matches_the_exhausted_steady_start(fmu):
    """An empty circuit and one started steady at 0 A differ only by the pressure in the supply
    gallery and the leakage into the control gallery: a fast fill reaches the plates at the same
    time (to 0.1 ms) and the same pressure (an independent check of the rest state: a spool
    started at x = 0 instead of on its stop makes the plates touch 3.6 ms early here)."""

    def contact(initial_state):
        inst = fmu.instance(f"fill{initial_state}")
        inst.initialize(initial_state=initial_state, solenoid_current=0.0)
        r = run(inst, 0.15, 1e-4, fast_fill_inputs(inst), record=("piston_contact", "clutch_pressure"))
        inst.free()
        k = r["piston_contact"].index(True)
        return r["time"][k], r["clutch_pressure"][-1]

    (t_steady, p_steady), (t_empty, p_empty) = contact(1), contact(2)
    assert abs(t_empty - t_steady) <= 1e-4, (t_empty, t_steady)
    assert p_empty == pytest.approx(p_steady, rel=1e-3)


# ------------------------------------------------------------------------------------------
# Convergence of the fast-fill + step case
# ------------------------------------------------------------------------------------------


def fast_fill(fmu, h, tolerance=None, stop=0.15):
    inst = fmu.instance("fill", logging=True)
    inst.initialize(tolerance=tolerance)
    inst.slave.setDebugLogging(True, ["logEvents"])
    x0 = inst.get("contact_travel")
    r = run(
        inst,
        stop,
        h,
        fast_fill_inputs(inst),
        record=(
            "piston_contact",
            "piston_position",
            "piston_velocity",
            "clutch_pressure",
            "solver_steps",
            "solver_rejected_steps",
            "solver_rhs_evaluations",
            "solver_jacobian_evaluations",
            "solver_events",
        ),
    )
    located = [
        float(m.group(1)) for m in (re.search(r"t = ([0-9.eE+-]+) s: piston contacts", s) for s in inst.messages()) if m
    ]
    inst.free()
    return r, x0, located


def contact_time(r, x0):
    """First contact from the samples: bracketed by the piston_contact flag (the last free
    sample and the first in contact), refined by the root of x_p - X_0 on the quadratic through
    the last free sample (position, velocity, and the acceleration from the velocity of the
    sample before). The root must fall inside the bracket. (Interpolating towards the sample in
    contact would be wrong: the pack stops the piston within the step.)"""
    t, x, v, flag = r["time"], r["piston_position"], r["piston_velocity"], r["piston_contact"]
    n = next(i for i, c in enumerate(flag) if c)
    assert n >= 2 and not flag[n - 1]
    h = t[n] - t[n - 1]
    a = (v[n - 1] - v[n - 2]) / (t[n - 1] - t[n - 2])
    gap = x0 - x[n - 1]
    assert gap > 0 and v[n - 1] > 0
    tau = gap / v[n - 1]
    for _ in range(20):  # Newton on x + v tau + a tau^2/2 = X_0
        tau -= (v[n - 1] * tau + 0.5 * a * tau * tau - gap) / (v[n - 1] + a * tau)
    assert -1e-12 <= tau <= h * (1 + 1e-9), (tau, h)
    return t[n - 1] + tau


def test_fast_fill_converges_in_tolerance_and_communication_step(fmu):
    base, x0, located = fast_fill(fmu, 1e-3)
    tight, _, _ = fast_fill(fmu, 1e-3, tolerance=1e-8)  # default 1e-6, 100x tighter
    fine, _, located_fine = fast_fill(fmu, 1e-5)
    tc = {k: contact_time(r, x0) for k, r in (("base", base), ("tight", tight), ("fine", fine))}
    pk = {k: r["clutch_pressure"][-1] for k, r in (("base", base), ("tight", tight), ("fine", fine))}
    assert 0.03 < tc["base"] < 0.15, "contact after the 25 ms pulse, within the shift preparation"
    for k in ("tight", "fine"):
        assert abs(tc[k] - tc["base"]) < 0.005 * tc["base"], (k, tc)
        assert abs(pk[k] - pk["base"]) < 0.005 * pk["base"], (k, pk)
    assert pk["base"] == pytest.approx(6.7e5, rel=0.01), "holds the commanded ~6.7 bar at 150 ms"
    # The extrapolated contact agrees with the event the FMU located inside its step.
    assert len(located) == 1 and abs(located[0] - tc["base"]) < 0.02 * 1e-3
    assert abs(located_fine[0] - tc["fine"]) < 1e-7


def test_solver_statistics_increase_and_are_plausible(fmu):
    r, _, _ = fast_fill(fmu, 1e-3, stop=0.5)
    names = (
        "solver_steps",
        "solver_rejected_steps",
        "solver_rhs_evaluations",
        "solver_jacobian_evaluations",
        "solver_events",
    )
    for n in names:
        assert all(b >= a for a, b in zip(r[n], r[n][1:])), f"{n} decreases"
    steps = r["solver_steps"]
    assert all(b > a for a, b in zip(steps, steps[1:])), "at least one accepted step per communication step"
    s, rej, rhs, jac, ev = (r[n][-1] for n in names)
    attempts = s + rej
    assert 3 * attempts <= rhs <= 8 * attempts, (rhs, attempts)  # 4 stages, FSAL, event location
    assert 1 <= jac <= attempts + ev + len(steps)
    assert rej < 0.5 * s
    assert 2 <= ev < 50, "spool stop(s) and the plate contact, not chatter"
    # the fill transient needs many internal steps per communication step; the settled hold few
    fill = steps[60] - steps[0]
    hold = steps[-1] - steps[-101]
    assert fill > 3 * 60 and hold <= 2 * 100, (fill, hold)
    # tighter tolerance: more steps
    tight, _, _ = fast_fill(fmu, 1e-3, tolerance=1e-8, stop=0.15)
    assert tight["solver_steps"][-1] > r["solver_steps"][150]
