"""python/hydraulic_sensitivity.py (W2011 §2.5, Fig. 7) on a few points, through the FMU.

Tolerance: the torque -> current map and the FMU's steady state satisfy the same static balances
(valve, piston, plate pack), so the resulting torque should equal the commanded one up to the
settling criterion (1e-7 of the clamp force per 50 ms) and the integrator's tolerance; measured
≈ 3e-9 relative. The physical effect the map has to get right, the spool's null offset (k_v x,
a few µm), is worth 0.3-0.7 % of the torque (the near-null map, checked below to be off by more
than 0.2 %). 0.05 % sits well between: 10^5 times the numerical residual, robust to other
platforms, and 5 times below the smallest modelling error it must detect."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import hydraulic_sensitivity as hs
from fmu_harness import Fmu

TOLERANCE_PERCENT = 0.05


@pytest.fixture(scope="module")
def hyd(fmu_paths):
    h = hs.Hydraulics(str(fmu_paths["ClutchHydraulics"]))
    yield h
    h.cleanup()


def test_clutch_law_constants_are_the_powertrain_defaults(fmu_paths):
    f = Fmu(fmu_paths["Powertrain"])
    inst = f.instance("defaults")
    inst.initialize()
    assert inst.get("friction_surfaces") == hs.FRICTION_SURFACES
    assert inst.get("kinetic_friction_coefficient") == pytest.approx(hs.MU_D)
    assert inst.get("clutch_effective_radius") == pytest.approx(hs.R_EFF, rel=1e-3)
    inst.free()
    f.cleanup()


def test_map_inverts_the_clutch_law(hyd):
    """Independent check of the map's algebra: the piston balance at the mapped pressure gives
    back the clamp force, and the clamp force gives back the torque."""
    p = hyd.params
    for torque in (100.0, 250.0, 385.0):
        _current, clamp, pressure, x = hs.torque_to_current(p, torque)
        x_p = p["contact_travel"] + clamp / p["plate_pack_stiffness"]
        f_s0 = p["kiss_point_pressure"] * p["piston_area"] - p["return_spring_stiffness"] * p["contact_travel"]
        assert pressure * p["piston_area"] - f_s0 - p["return_spring_stiffness"] * x_p == pytest.approx(
            clamp, rel=1e-12
        )
        assert hs.clamp_to_torque(clamp) == pytest.approx(torque, rel=1e-12)
        assert -20e-6 < x < 0.0, "the spool sits slightly on the exhaust side at these pressures"


def test_resulting_torque_follows_the_commanded_torque(hyd):
    rows = hs.study(hyd, nominal_torques=(250.0, 350.0), errors_percent=(-10, 0, 10))
    for r in rows:
        assert abs(r["torque_error_percent"]) < TOLERANCE_PERCENT, r
        # the map's spool offset is the one the FMU settles at
        assert r["spool_position"] == pytest.approx(r["map_spool_position"], rel=1e-3)
        # dropping the spool term is a detectable error: the test can tell the maps apart
        assert r["near_null_error_percent"] > 0.2, r
    # near-linear: the resulting torque over the commanded one is the same at both ends
    for t_nom in (250.0, 350.0):
        sel = [r for r in rows if r["nominal_torque"] == t_nom]
        gains = [r["resulting_torque"] / r["commanded_torque"] for r in sel]
        assert max(gains) - min(gains) < 1e-3
