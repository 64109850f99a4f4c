"""The controller contract (docs/CONTROLLER_CONTRACT.md): the ShiftController variables a
replacement controller FMU must provide, the optional outputs the metrics use and the recommended
parameters. The required ones are the controller's ends of the connections of definition.py (per
actuation), the inputs the master sets and the outputs the metrics read; causality, type and unit
come from modelDescription/ShiftController.xml (dct/check_controller/checks.py reads them from
there), whose order the contract keeps.
"""

from __future__ import annotations

from fmpy import read_model_description

from .definition import connections_of, own_model_description

CONTROLLER_MODEL_DESCRIPTION = own_model_description("ShiftController")
# Inputs no connection drives: the master (or the user) sets them.
MASTER_INPUTS = ("accelerator_pedal", "requested_gear")
# Outputs the metrics need of every controller (python/dct/analysis/metrics.py).
METRIC_OUTPUTS = ("shift_phase", "current_gear", "target_clutch_torque")


def _connected(actuation: str) -> set[str]:
    """The controller's variables that the connections of `actuation` join."""
    ends = set()
    for source, source_var, destination, destination_var in connections_of(actuation):
        if source == "controller":
            ends.add(source_var)
        if destination == "controller":
            ends.add(destination_var)
    return ends


def _needs() -> dict[str, str]:
    """name -> the actuations that need it ("both", "hydraulic" or "ideal"), in the XML's order."""
    hydraulic = _connected("hydraulic") | set(MASTER_INPUTS) | set(METRIC_OUTPUTS)
    ideal = _connected("ideal") | set(MASTER_INPUTS) | set(METRIC_OUTPUTS)
    names = [v.name for v in read_model_description(str(CONTROLLER_MODEL_DESCRIPTION)).modelVariables]
    return {
        n: "both" if n in hydraulic and n in ideal else "hydraulic" if n in hydraulic else "ideal"
        for n in names
        if n in hydraulic or n in ideal
    }


CONTROLLER_CONTRACT = _needs()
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
