"""Writes the SSP 1.0 system files from the one definition in dct/system/definition.py:

    fmus/DualClutchTransmission.ssp        controller, clutch1/2_hydraulics, powertrain
    fmus/DualClutchTransmission_ideal.ssp  controller, powertrain (force commands to the plant)

Each archive holds SystemStructure.ssd (components with source resources/<Model>.fmu, their
connectors, the connections of docs/INTERFACES.md, a DefaultExperiment 0..3 s), the FMUs under
resources/, and one parameter set per case of docs/MODEL.md §4 that uses the system
(resources/<case>.ssv). The system's ParameterBinding points at the first case's set (hydraulic
resp. ideal); pick another with e.g. fmpy.ssp.ssd.read_ssv(ssp, resource="resources/balanced.ssv").

Parameter names in the SSVs are hierarchical (`controller.torque_estimate_gain`, SSP 1.0
§ParameterBinding). Enumeration values are written as ssv:Integer (the item's value) because
fmpy converts every Integer/Enumeration value with int(); SSP readers accept an Integer value
for an enumeration variable. Each SSV also carries the start values of the connected inputs
that the runner's initialization iteration finds (e.g. clutch1_hydraulics.solenoid_current), so
a master that does not iterate in initialization mode (fmpy.ssp) still starts from the
consistent steady state.

OMSimulator (3.0) needs, besides SSP 1.0, its own annotations (SSP allows tool annotations; fmpy
and other readers ignore them): on the root system an `oms:SimulationInformation` with a
fixed-step master at COMMUNICATION_STEP (without it OMSimulator cannot create the system:
"[NewSystem] internal error"), and on the DefaultExperiment its result settings (without them it
warns of "wrong/deprecated content"). Enumeration connectors are typed `<ssc:Enumeration
name="T"/>`, T defined with the FMU's items in the SSD's `ssd:Enumerations` (OMSimulator refuses
an untyped connector). OMSimulator applies the system's ParameterBinding (the .ssv) by itself,
enumeration values as ssv:Integer included; fmpy.ssp needs the set passed (read_ssv(...,
resource=...)). OMSimulator's command line always sets the stop time (default 1 s): run it with
--stopTime=3 --stepSize=1e-4. It initializes along the FMUs' ModelStructure/InitialUnknowns; an
initial unknown without `dependencies` depends on every input, and a loop of such dependencies
through the Boolean clutchK_locked connections stops its (Real-only) loop solver:
`[getReal] Unknown signal "...powertrain.clutch2_locked"` (tests/python/test_interop.py).

Usage: python -m dct.ssp [--fmu-dir fmus] [--out fmus]   (main below, run by __main__.py)
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import zipfile
from xml.sax.saxutils import quoteattr

from fmpy import read_model_description

from ..system.definition import CASES, FMU_DIR, SYSTEMS, SystemDef, case_parameters, fmu_path

NS = (
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
)
OMS_NS = 'xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"'

START_TIME, STOP_TIME = 0.0, 3.0  # s: the SSD's DefaultExperiment
COMMUNICATION_STEP = 1e-4  # s: the runner's default, and the step the tests run fmpy.ssp with

_DATE = (2011, 1, 1, 0, 0, 0)  # fixed timestamps: deterministic archives


def _type_element(var):
    if var.type == "Real":
        return "<ssc:Real/>"
    if var.type == "Integer":
        return "<ssc:Integer/>"
    if var.type == "Boolean":
        return "<ssc:Boolean/>"
    if var.type == "String":
        return "<ssc:String/>"
    if var.type == "Enumeration":  # the type is defined in the SSD's ssd:Enumerations (_enumerations)
        return f"<ssc:Enumeration name={quoteattr(var.declaredType.name)}/>"
    raise SystemExit(f"ssp: variable {var.name} has the unsupported type {var.type}")


def _enumerations(variables) -> list[str]:
    """ssd:Enumerations: the declared type (items and values as in the FMU) of every enumeration
    connector, once per type name; two FMUs declaring one name with different items are refused."""
    types = {}
    for var in variables:
        if var.type == "Enumeration":
            items = [(i.name, int(i.value)) for i in var.declaredType.items]
            if types.setdefault(var.declaredType.name, items) != items:
                raise SystemExit(f"ssp: enumeration {var.declaredType.name} is declared with different items")
    if not types:
        return []
    out = ["  <ssd:Enumerations>"]
    for name, items in types.items():
        out.append(f"    <ssc:Enumeration name={quoteattr(name)}>")
        out += [f'      <ssc:Item name={quoteattr(item)} value="{value}"/>' for item, value in items]
        out.append("    </ssc:Enumeration>")
    return [*out, "  </ssd:Enumerations>"]


def _oms_annotation(indent: str, body: list[str]) -> list[str]:
    """An OMSimulator tool annotation (ssd:Annotations) holding the lines `body`."""
    return [
        f"{indent}<ssd:Annotations>",
        f'{indent}  <ssc:Annotation type="org.openmodelica">',
        f"{indent}    <oms:Annotations>",
        *(f"{indent}      {line}" for line in body),
        f"{indent}    </oms:Annotations>",
        f"{indent}  </ssc:Annotation>",
        f"{indent}</ssd:Annotations>",
    ]


def _system_annotation() -> list[str]:
    """OMSimulator's master of the root system: its fixed-step weakly coupled master ("oms-ma",
    Jacobi like fmpy.ssp) at the communication step fmpy.ssp and the runner use."""
    return _oms_annotation(
        "    ",
        [
            "<oms:SimulationInformation>",
            (
                f'  <oms:FixedStepMaster description="oms-ma" stepSize="{COMMUNICATION_STEP!r}" '
                'absoluteTolerance="0.0001" relativeTolerance="0.0001"/>'
            ),
            "</oms:SimulationInformation>",
        ],
    )


def _default_experiment(system_name: str) -> list[str]:
    """ssd:DefaultExperiment, with OMSimulator's result settings (every communication step)."""
    info = (
        f"<oms:SimulationInformation resultFile={quoteattr(system_name + '_res.mat')} "
        f'loggingInterval="{COMMUNICATION_STEP!r}" bufferSize="10" signalFilter=".*"/>'
    )
    return [
        f'  <ssd:DefaultExperiment startTime="{START_TIME!r}" stopTime="{STOP_TIME!r}">',
        *_oms_annotation("    ", [info]),
        "  </ssd:DefaultExperiment>",
    ]


def _ssv_value(var, value):
    from ..cosim.values import enum_value, parse_bool

    if var.type == "Real":
        return f'<ssv:Real value="{float(value)!r}"/>'
    if var.type in ("Integer", "Enumeration"):
        return f'<ssv:Integer value="{enum_value(var, value)}"/>'
    if var.type == "Boolean":
        return f'<ssv:Boolean value="{"true" if parse_bool(value) else "false"}"/>'
    return f"<ssv:String value={quoteattr(str(value))}/>"


def _cases_of(system: SystemDef):
    return [c for c in CASES.values() if SYSTEMS[c.system] is system]


def parameter_set(system: SystemDef, case, descriptions, initial_inputs=None) -> str:
    params = case_parameters(case)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssv:ParameterSet {NS} version="1.0" name={quoteattr(case.name)}>',
        "  <ssv:Parameters>",
    ]
    for key, value in list(params.items()) + list((initial_inputs or {}).items()):
        inst, _, name = key.partition(".")
        var = descriptions[system.instances[inst]][name]
        lines.append(f"    <ssv:Parameter name={quoteattr(key)}>{_ssv_value(var, value)}</ssv:Parameter>")
    lines += ["  </ssv:Parameters>", "</ssv:ParameterSet>", ""]
    return "\n".join(lines)


def system_structure(system: SystemDef, descriptions, default_set: str) -> str:
    """SystemStructure.ssd: connectors are exactly the connected variables (inputs, outputs) and
    the parameters that the SSVs set (kind parameter)."""
    used = {inst: {} for inst in system.instances}
    for src, sv, dst, dv in system.connections:
        used[src][sv] = "output"
        used[dst][dv] = "input"
    for case in _cases_of(system):
        for key in case_parameters(case):
            inst, _, name = key.partition(".")
            used[inst].setdefault(name, "parameter")
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription {NS} {OMS_NS} version="1.0" name={quoteattr(system.name)}>',
        f"  <ssd:System name={quoteattr(system.name)} description="
        + quoteattr(f"W2011 dual-clutch transmission, {system.actuation} actuation (dct-fmu)")
        + ">",
        "    <ssd:ParameterBindings>",
        f'      <ssd:ParameterBinding type="application/x-ssp-parameter-set" source="resources/{default_set}.ssv"/>',
        "    </ssd:ParameterBindings>",
        "    <ssd:Elements>",
    ]
    connector_vars = []
    for inst, model in system.instances.items():
        out.append(
            f'      <ssd:Component name="{inst}" type="application/x-fmu-sharedlibrary" source="resources/{model}.fmu">'
        )
        out.append("        <ssd:Connectors>")
        md = descriptions[model]
        for name, kind in used[inst].items():
            var = md.get(name)
            if var is None:
                raise SystemExit(f"ssp: {inst} ({model}) has no variable '{name}'")
            connector_vars.append(var)
            out.append(f'          <ssd:Connector name="{name}" kind="{kind}">{_type_element(var)}</ssd:Connector>')
        out.append("        </ssd:Connectors>")
        out.append("      </ssd:Component>")
    out.append("    </ssd:Elements>")
    out.append("    <ssd:Connections>")
    for src, sv, dst, dv in system.connections:
        out.append(
            f'      <ssd:Connection startElement="{src}" startConnector="{sv}" endElement="{dst}" endConnector="{dv}"/>'
        )
    out.append("    </ssd:Connections>")
    out += _system_annotation()
    out.append("  </ssd:System>")
    out += _enumerations(connector_vars)
    out += _default_experiment(system.name)
    out += ["</ssd:SystemStructureDescription>", ""]
    return "\n".join(out)


def initial_inputs(system: SystemDef, case, fmu_dir) -> dict:
    """The consistent initial values of every connected input, from the runner's initialization."""
    from ..cosim.runner import Runner

    with Runner(system, fmu_dir=fmu_dir) as r:
        res = r.run(case_parameters(case), stop_time=1e-4, step=1e-4)
    values = {}
    for src, sv, dst, dv in system.connections:
        values[f"{dst}.{dv}"] = res[f"{src}.{sv}"][0]
    return values


def write_ssp(system: SystemDef, fmu_dir=None, out_dir=None, with_initial_inputs=True) -> pathlib.Path:
    fmu_dir = pathlib.Path(fmu_dir or FMU_DIR)
    out_dir = pathlib.Path(out_dir or fmu_dir)
    models = sorted(set(system.instances.values()))
    descriptions = {}
    for m in models:
        md = read_model_description(str(fmu_path(m, fmu_dir)))
        descriptions[m] = {v.name: v for v in md.modelVariables}
    cases = _cases_of(system)
    files = {"SystemStructure.ssd": system_structure(system, descriptions, cases[0].name)}
    for case in cases:
        init = initial_inputs(system, case, fmu_dir) if with_initial_inputs else {}
        for key in list(init):
            # Real inputs only: fmpy turns every SSV Boolean, "false" included, into True
            # (value != 0.0 on the string), which would tell the controller clutch 2 is locked.
            inst, _, name = key.partition(".")
            if descriptions[system.instances[inst]][name].type != "Real":
                del init[key]
        files[f"resources/{case.name}.ssv"] = parameter_set(system, case, descriptions, init)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{system.name}.ssp"
    tmp = path.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, text in files.items():
            z.writestr(zipfile.ZipInfo(name, _DATE), text.encode("utf-8"))
        for m in models:
            info = zipfile.ZipInfo(f"resources/{m}.fmu", _DATE)
            info.compress_type = zipfile.ZIP_STORED  # an FMU is a zip already
            z.writestr(info, fmu_path(m, fmu_dir).read_bytes())
    tmp.replace(path)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m dct.ssp", description="Write fmus/DualClutchTransmission*.ssp from the FMUs in --fmu-dir"
    )
    parser.add_argument("--fmu-dir", default=str(FMU_DIR))
    parser.add_argument("--out", default=None, help="output folder (default: --fmu-dir)")
    args = parser.parse_args(argv)
    for system in SYSTEMS.values():
        missing = [m for m in set(system.instances.values()) if not fmu_path(m, args.fmu_dir).is_file()]
        if missing:
            print(
                f"ssp: {system.name}.ssp not written: {', '.join(sorted(missing))}.fmu missing in {args.fmu_dir}",
                file=sys.stderr,
            )
            return 1
        p = write_ssp(system, args.fmu_dir, args.out)
        print(f"wrote {p}")
    return 0
