"""Reads an SSP archive that writer.py wrote back into a system definition, its FMUs and a
parameter set, so that the runner can run an SSP file itself (tests/python/test_system.py).
"""

from __future__ import annotations

import pathlib
import zipfile

from ..system.definition import SystemDef


def load_ssp(path, parameter_set=None):
    """Reads an SSP back: (SystemDef, folder holding its FMUs, {inst.var: value} of the parameter
    set: the system's ParameterBinding, or resources/<parameter_set>.ssv). The caller removes
    the folder (shutil.rmtree(folder.parent)). The runner uses it to run an SSP file itself."""
    import tempfile

    from fmpy.ssp.ssd import read_ssd, read_ssv

    path = pathlib.Path(path)
    ssd = read_ssd(str(path))
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="dct_ssp_"))
    with zipfile.ZipFile(path) as z:
        z.extractall(tmp)
    instances, conns = {}, []
    for comp in ssd.system.elements:
        src = pathlib.PurePosixPath(comp.source)
        if src.parent != pathlib.PurePosixPath("resources"):
            raise ValueError(f"{path.name}: component {comp.name} source {comp.source} is not resources/<Model>.fmu")
        instances[comp.name] = src.stem
    for c in ssd.system.connections:
        conns.append((c.startElement, c.startConnector, c.endElement, c.endConnector))
    actuation = "hydraulic" if any(m == "ClutchHydraulics" for m in instances.values()) else "ideal"
    system = SystemDef(ssd.system.name, actuation, instances, conns)
    if parameter_set is None:
        sources = [b.source for b in ssd.system.parameterBindings if b.source]
        resource = sources[0] if sources else None
    else:
        resource = f"resources/{parameter_set}.ssv"
    params = {}
    if resource:
        for p in read_ssv(str(path), resource=resource).parameters:
            params[p.name] = p.value
    return system, tmp / "resources", params
