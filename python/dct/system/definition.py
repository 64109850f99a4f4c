"""The one definition of the DualClutchTransmission systems (docs/INTERFACES.md, "Connections of
DualClutchTransmission.ssp") and of the reference cases (docs/MODEL.md §4), and where the FMUs are.

Both the runner (dct/cosim/runner.py) and the SSP writer (dct/ssp/writer.py) read these tables, so
the SSP files and the Python master cannot drift apart.
"""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field

_SOURCE_ROOT = pathlib.Path(__file__).resolve().parents[3]  # python/dct/system/definition.py
#: The dct-fmu checkout this package runs from (PYTHONPATH=python or an editable install), else
#: None: an installed copy (`pip install .`), e.g. on a sweep worker.
CHECKOUT = (
    _SOURCE_ROOT if (_SOURCE_ROOT / "Cargo.toml").is_file() and (_SOURCE_ROOT / "modelDescription").is_dir() else None
)
#: Where fmus/ and results/ are by default: the checkout, else the working directory.
REPO = CHECKOUT or pathlib.Path.cwd()
#: The default FMU folder: $DCT_FMU_DIR, else REPO/fmus (--fmu-dir overrides both).
FMU_DIR = pathlib.Path(os.environ.get("DCT_FMU_DIR") or REPO / "fmus")

# Instances in Gauss-Seidel order (dct/cosim/runner.py's docstring says why this order).
HYDRAULIC_INSTANCES = {
    "controller": "ShiftController",
    "clutch1_hydraulics": "ClutchHydraulics",
    "clutch2_hydraulics": "ClutchHydraulics",
    "powertrain": "Powertrain",
}
IDEAL_INSTANCES = {
    "controller": "ShiftController",
    "powertrain": "Powertrain",
}

# Powertrain signals the controller measures (same names on both sides).
_SENSED = [
    "engine_speed",
    "drum_speed",
    "transmission_speed",
    "clutch1_torque_estimate",
    "clutch2_torque_estimate",
    "engine_torque",
    "clutch1_locked",
    "clutch2_locked",
]


def connections_of(actuation: str) -> list[tuple[str, str, str, str]]:
    """(source instance, source variable, destination instance, destination variable)."""
    c = []
    for k in (1, 2):
        if actuation == "hydraulic":
            c.append(("controller", f"clutch{k}_solenoid_current", f"clutch{k}_hydraulics", "solenoid_current"))
            c.append((f"clutch{k}_hydraulics", "clamp_force", "powertrain", f"clutch{k}_clamp_force"))
            c.append((f"clutch{k}_hydraulics", "clutch_pressure", "controller", f"clutch{k}_pressure"))
        else:
            c.append(("controller", f"clutch{k}_force_command", "powertrain", f"clutch{k}_clamp_force"))
    c.append(("controller", "throttle", "powertrain", "throttle"))
    for name in _SENSED:
        c.append(("powertrain", name, "controller", name))
    return c


@dataclass(frozen=True)
class SystemDef:
    name: str  # SSP file stem
    actuation: str  # "hydraulic" | "ideal"
    instances: dict  # instance -> modelIdentifier, in Gauss-Seidel order
    connections: list = field(default_factory=list)

    @property
    def ssp_path(self) -> pathlib.Path:
        return FMU_DIR / f"{self.name}.ssp"


SYSTEMS = {
    "hydraulic": SystemDef("DualClutchTransmission", "hydraulic", HYDRAULIC_INSTANCES, connections_of("hydraulic")),
    "ideal": SystemDef("DualClutchTransmission_ideal", "ideal", IDEAL_INSTANCES, connections_of("ideal")),
}


# ---- the reference cases, docs/MODEL.md §4 ------------------------------------------------------------
# Parameters by `instance.variable`; enumeration values by item name (the runner and the SSV writer
# translate them). Common scenario: 80 km/h in 3rd, pedal 0.3, shift command at 2.0 s, stop 3.0 s.
COMMON = {
    "powertrain.initial_vehicle_speed": 80.0 / 3.6,
    "powertrain.initial_gear": 3,
    "controller.initial_gear": 3,
    "controller.shift_start_time": 2.0,
}


@dataclass(frozen=True)
class Case:
    name: str
    system: str  # key of SYSTEMS
    parameters: dict
    description: str
    w2011: str


# The ShiftController's defaults are the hydraulic case (docs/MODEL.md §3 "Defaults"): a tool that
# ignores the SSV files, or a user wiring the FMUs by hand, runs the documented case. A case lists
# only what differs from it.
CASES = {
    "ideal": Case(
        "ideal",
        "ideal",
        {
            "controller.actuation": "ideal",
            "controller.target_torque_mode": "fixed",
            "controller.fixed_target_torque": 300.0,
            # W2011 §3.1: ideal actuators. No fill to wait for (no preparation), and the engine torque
            # steps back to the driver's demand at lock-up.
            "controller.preparation_time": 0.0,
            "controller.torque_restoration_rate": 0.0,
        },
        "ideal actuation, speed strategy, 300 N.m fixed target, 50 ms handover",
        "Fig. 10: ~350 ms transient, post-lock-up p-p wheel acceleration ~10 rad/s2",
    ),
    "hydraulic": Case(
        "hydraulic",
        "hydraulic",
        {},
        "hydraulic actuation, speed strategy, estimate x1.0, 50 ms ramp handover",
        "Fig. 11: ~100 ms preparation, torque phase < 50 ms, ~350 ms transient",
    ),
    "balanced": Case(
        "balanced",
        "hydraulic",
        {
            "controller.strategy": "speed_torque",
        },
        "hydraulic actuation, speed+torque strategy (torque balancing), estimate x1.0",
        "Fig. 12: > 400 ms, smallest post-lock-up oscillation",
    ),
    "overestimate": Case(
        "overestimate",
        "hydraulic",
        {
            "controller.strategy": "speed_torque",
            "controller.torque_estimate_gain": 1.1,
        },
        "hydraulic actuation, speed+torque strategy, estimate x1.1",
        "Fig. 13: larger vibration in inertia phase and after lock-up",
    ),
    # Downshifts 4->3 (docs/MODEL.md §3, "Downshifts"), beyond W2011: the shift command at 2.0 s from 4th.
    "downshift": Case(
        "downshift",
        "hydraulic",
        {
            "powertrain.initial_gear": 4,
            "controller.initial_gear": 4,
            "powertrain.initial_vehicle_speed": 50.0 / 3.6,
            "controller.accelerator_pedal": 0.8,
        },
        "hydraulic actuation, power-on (kickdown) downshift 4->3 at pedal 0.8, ~77 km/h at the command",
        "not in W2011: inertia phase first, then the torque phase at synchronism",
    ),
    "coast_downshift": Case(
        "coast_downshift",
        "hydraulic",
        {
            "powertrain.initial_gear": 4,
            "controller.initial_gear": 4,
            "powertrain.initial_vehicle_speed": 60.0 / 3.6,
            "controller.accelerator_pedal": 0.0,
        },
        "hydraulic actuation, coast downshift 4->3 at pedal 0 (engine dragged), ~52 km/h at the command",
        "not in W2011: torque phase first, then the on-coming clutch pulls the engine up",
    ),
}


def case_parameters(case: Case) -> dict:
    """COMMON overlaid by the case's own parameters."""
    p = dict(COMMON)
    p.update(case.parameters)
    return p


def did_you_mean(name: str, candidates) -> str:
    """' (did you mean 'x'?)' for the candidate nearest to a mistyped name, else ''."""
    import difflib

    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def fmu_path(model: str, fmu_dir=None) -> pathlib.Path:
    return pathlib.Path(fmu_dir or FMU_DIR) / f"{model}.fmu"


def own_model_description(model: str, fmu_dir=None) -> pathlib.Path:
    """Our modelDescription/<model>.xml in the checkout, else the FMU that holds it verbatim (an
    installed copy has no checkout); fmpy's read_model_description reads either."""
    xml = REPO / "modelDescription" / f"{model}.xml"
    return xml if xml.is_file() else fmu_path(model, fmu_dir)
