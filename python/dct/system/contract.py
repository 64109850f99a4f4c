"""The controller contract (docs/INTERFACES.md "ShiftController"; docs/CONTROLLER_CONTRACT.md): the
ShiftController variables a replacement controller FMU must provide, the optional outputs the
metrics use and the recommended parameters. Causality, type and unit come from
modelDescription/ShiftController.xml (dct/check_controller/checks.py reads them from there; a test
checks that every name below exists in it). The connected ones are the connections of
definition.py.
"""

from __future__ import annotations

from .definition import own_model_description

CONTROLLER_MODEL_DESCRIPTION = own_model_description("ShiftController")
CONTROLLER_CONTRACT = {
    # name: the actuations that need it ("both" = hydraulic and ideal)
    "accelerator_pedal": "both",
    "requested_gear": "both",
    "engine_speed": "both",
    "drum_speed": "both",
    "transmission_speed": "both",
    "clutch1_pressure": "hydraulic",
    "clutch2_pressure": "hydraulic",
    "clutch1_torque_estimate": "both",
    "clutch2_torque_estimate": "both",
    "engine_torque": "both",
    "clutch1_locked": "both",
    "clutch2_locked": "both",
    "clutch1_solenoid_current": "hydraulic",
    "clutch2_solenoid_current": "hydraulic",
    "clutch1_force_command": "ideal",
    "clutch2_force_command": "ideal",
    "throttle": "both",
    "shift_phase": "both",
    "current_gear": "both",
    "target_clutch_torque": "both",
}
# Outputs the metrics use when a controller has them (python/dct/analysis/metrics.py); a missing one is
# reported as information, a mismatching one as a warning.
CONTROLLER_CONTRACT_OPTIONAL = {
    "target_gear": "the metrics assume the other gear as the shift's target",
    "shift_type": "the per-shift metrics report no shift type",
}
# Parameters of the contract: recommended, not required (a missing one is a warning; the runner
# skips case parameters an external controller lacks).
CONTROLLER_CONTRACT_PARAMETERS = ["shift_start_time", "strategy", "actuation", "torque_estimate_gain", "sample_period"]


def controller_contract(actuation: str) -> list[str]:
    """Names the controller must provide for `actuation` ("hydraulic" | "ideal")."""
    if actuation not in ("hydraulic", "ideal"):
        raise ValueError(f"actuation must be hydraulic or ideal, not {actuation!r}")
    return [n for n, a in CONTROLLER_CONTRACT.items() if a in ("both", actuation)]
