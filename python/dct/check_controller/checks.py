"""Checks a candidate controller FMU against the ShiftController contract (docs/CONTROLLER_CONTRACT.md).

    PYTHONPATH=python python -m dct.check_controller path/to/controller.fmu [--actuation hydraulic|ideal]

runs main below (__main__.py). The contract is the list of names in dct/system/contract.py
(CONTROLLER_CONTRACT: the docs/INTERFACES.md ShiftController rows), with causality, type and unit
taken from modelDescription/ShiftController.xml. Exit code 0 when the candidate fits (warnings
allowed), 1 when it does not (any error), 2 on a usage error.

Rules (level):
  * fmiVersion not 2.0, no <CoSimulation>                                       error
  * a variable the actuation needs is missing / has another causality / type    error
  * a Real with a different unit name                                           error
  * a Real without a unit (ours has one)                                        warning
  * Integer vs Enumeration (either way): accepted, both travel as fmi2Integer   info
  * an output that depends directly on an input (ModelStructure; an absent
    dependencies attribute means "depends on everything")                       warning
  * a variable of the other actuation missing or mismatching                    warning
  * a contract parameter missing (the runner skips it) or mismatching          warning
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from ..system.contract import (
    CONTROLLER_CONTRACT,
    CONTROLLER_CONTRACT_OPTIONAL,
    CONTROLLER_CONTRACT_PARAMETERS,
    CONTROLLER_MODEL_DESCRIPTION,
    controller_contract,
)

ERROR, WARNING, INFO = "error", "warning", "info"
_INTEGER_LIKE = ("Integer", "Enumeration")


@dataclass(frozen=True)
class Finding:
    level: str  # error | warning | info
    variable: str  # "" for FMU-level findings
    kind: str  # missing | causality | type | unit | feedthrough | fmi_version | cosimulation | unreadable
    message: str

    def __str__(self):
        where = f"{self.variable}: " if self.variable else ""
        return f"{self.level.upper():7s} {where}{self.message}"


def _reference():
    from fmpy import read_model_description

    md = read_model_description(str(CONTROLLER_MODEL_DESCRIPTION), validate=False)
    return {v.name: v for v in md.modelVariables}


def _compare(name, ref, cand, level):
    """Findings for one present variable; `level` for mismatches (error or warning)."""
    out = []
    if cand.causality != ref.causality:
        out.append(Finding(level, name, "causality", f"causality {cand.causality}, the contract says {ref.causality}"))
    if cand.type != ref.type:
        if cand.type in _INTEGER_LIKE and ref.type in _INTEGER_LIKE:
            out.append(
                Finding(
                    INFO,
                    name,
                    "type",
                    f"type {cand.type}, the contract says {ref.type} (accepted: both are fmi2Integer)",
                )
            )
        else:
            out.append(Finding(level, name, "type", f"type {cand.type}, the contract says {ref.type}"))
    elif ref.type == "Real" and ref.unit:
        unit = cand.unit or (cand.declaredType.unit if cand.declaredType is not None else None)
        if not unit:
            out.append(Finding(WARNING, name, "unit", f"no unit, the contract says '{ref.unit}'"))
        elif unit != ref.unit:
            out.append(Finding(level, name, "unit", f"unit '{unit}', the contract says '{ref.unit}'"))
    return out


def check_model_description(md, actuation="hydraulic"):
    """Findings (a list of Finding) for an fmpy ModelDescription against the contract."""
    ref = _reference()
    required = set(controller_contract(actuation))
    findings = []
    if md.fmiVersion != "2.0":
        findings.append(Finding(ERROR, "", "fmi_version", f"fmiVersion is {md.fmiVersion!r}, the contract needs '2.0'"))
    if md.coSimulation is None:
        findings.append(Finding(ERROR, "", "cosimulation", "the FMU has no CoSimulation interface"))
    cand = {v.name: v for v in md.modelVariables}
    for name in list(CONTROLLER_CONTRACT) + CONTROLLER_CONTRACT_PARAMETERS:
        r = ref[name]
        needed = name in required
        level = ERROR if needed else WARNING
        if name not in cand:
            if needed:
                findings.append(
                    Finding(ERROR, name, "missing", f"missing {r.causality} {r.type} ({_role(name, actuation)})")
                )
            elif name in CONTROLLER_CONTRACT_PARAMETERS:
                findings.append(
                    Finding(
                        WARNING, name, "missing", f"missing parameter {r.type} (case parameters for it are skipped)"
                    )
                )
            continue
        findings += _compare(name, r, cand[name], level)
    for name, use in CONTROLLER_CONTRACT_OPTIONAL.items():
        if name not in cand:
            findings.append(Finding(INFO, name, "optional", f"no output {name}: {use}"))
        else:
            findings += _compare(name, ref[name], cand[name], WARNING)
    # direct feedthrough: outputs of the contract that depend on inputs
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    for u in md.outputs:
        v = u.variable
        if v.name not in CONTROLLER_CONTRACT:
            continue
        deps = u.dependencies  # None: no dependencies attribute (fmpy)
        if deps is None:
            findings.append(
                Finding(
                    WARNING,
                    v.name,
                    "feedthrough",
                    "ModelStructure declares no dependencies attribute, i.e. it may depend on every "
                    'input (possible algebraic loop; declare dependencies="" for a sampled output)',
                )
            )
            continue
        direct = [d.name for d in deps if d.name in inputs]
        if direct:
            findings.append(
                Finding(
                    WARNING,
                    v.name,
                    "feedthrough",
                    f"depends directly on input(s) {', '.join(direct)} (possible algebraic loop)",
                )
            )
    return findings


def _role(name, actuation):
    need = CONTROLLER_CONTRACT.get(name)
    return f"needed for {actuation} actuation" if need == actuation else "needed for both actuations"


def check_controller(path, actuation="hydraulic"):
    """Findings for a controller FMU file (or a modelDescription.xml)."""
    from fmpy import read_model_description

    try:
        md = read_model_description(str(path), validate=False)
    except Exception as e:
        return [Finding(ERROR, "", "unreadable", f"cannot read the model description: {e}")]
    return check_model_description(md, actuation)


def fits(findings):
    return not any(f.level == ERROR for f in findings)


def report(path, actuation, findings):
    lines = [f"{path}: controller contract, {actuation} actuation"]
    order = {ERROR: 0, WARNING: 1, INFO: 2}
    for f in sorted(findings, key=lambda f: order[f.level]):
        lines.append("  " + str(f))
    n_e = sum(f.level == ERROR for f in findings)
    n_w = sum(f.level == WARNING for f in findings)
    verdict = "FITS" if n_e == 0 else "DOES NOT FIT"
    lines.append(f"{verdict}: {n_e} error(s), {n_w} warning(s)")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="python -m dct.check_controller", description="check a controller FMU against the ShiftController contract"
    )
    p.add_argument("fmu", help="the candidate controller FMU")
    p.add_argument(
        "--actuation",
        choices=["hydraulic", "ideal"],
        default="hydraulic",
        help="which system it is for (default hydraulic)",
    )
    args = p.parse_args(argv)
    findings = check_controller(args.fmu, args.actuation)
    print(report(args.fmu, args.actuation, findings))
    return 0 if fits(findings) else 1
