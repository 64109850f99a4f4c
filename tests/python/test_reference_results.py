"""The reference results inside each FMU (FMI cross-check layout in documentation/:
<Model>_ref.csv, <Model>_in.csv, <Model>_ref.opt, written by the packager from an in-process run,
src/reference.rs) against a fresh fmpy simulation of the packaged FMU with the input file and the
.opt settings. The comparison is a band like the cross-check compliance checker's: every sample
must lie within the range of the reference over its neighbouring samples (one sample of time
shift), widened by a relative tolerance of 1e-3 of the signal's magnitude."""

import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv

REL = 1e-3


def reference_files(fmu_path, model, tmp_path):
    files = {}
    with zipfile.ZipFile(fmu_path) as z:
        for kind in ("ref.csv", "in.csv", "ref.opt"):
            name = f"documentation/{model}_{kind}"
            if name in z.namelist():
                files[kind] = tmp_path / f"{model}_{kind}"
                files[kind].write_bytes(z.read(name))
    return files


def read_options(path):
    options = {}
    for line in path.read_text().splitlines():
        if line.strip():
            key, value = line.split(",")
            options[key.strip()] = float(value)
    return options


def band_outliers(y, y_ref):
    """Indices where y leaves the band around y_ref (one sample either way, REL of the scale)."""
    y, y_ref = np.asarray(y, dtype=float), np.asarray(y_ref, dtype=float)
    lo = np.minimum(np.minimum(y_ref, np.roll(y_ref, 1)), np.roll(y_ref, -1))
    hi = np.maximum(np.maximum(y_ref, np.roll(y_ref, 1)), np.roll(y_ref, -1))
    lo[0], hi[0] = min(y_ref[0], y_ref[1]), max(y_ref[0], y_ref[1])
    lo[-1], hi[-1] = min(y_ref[-1], y_ref[-2]), max(y_ref[-1], y_ref[-2])
    tol = REL * max(np.max(np.abs(y_ref)), 1e-12)
    return np.flatnonzero((y < lo - tol) | (y > hi + tol))


def test_reference_files_follow_the_cross_check_layout(model, fmu_path, tmp_path):
    files = reference_files(fmu_path, model, tmp_path)
    md = read_model_description(str(fmu_path))
    has_inputs = any(v.causality == "input" for v in md.modelVariables)
    assert {"ref.csv", "ref.opt"} <= files.keys()
    assert ("in.csv" in files) == has_inputs
    options = read_options(files["ref.opt"])
    assert set(options) == {"StartTime", "StopTime", "StepSize", "RelTol"}
    ref = read_csv(files["ref.csv"])
    assert ref.dtype.names[0] == "time"
    assert set(ref.dtype.names[1:]) == {
        v.name for v in md.modelVariables if v.causality == "output" and v.type != "String"
    }
    assert ref["time"][0] == options["StartTime"] and ref["time"][-1] == pytest.approx(options["StopTime"])
    # The scenario crosses events: some discrete output changes.
    discrete = [
        v.name for v in md.modelVariables if v.causality == "output" and v.type in ("Integer", "Boolean", "Enumeration")
    ]
    assert any(np.any(np.diff(ref[n]) != 0) for n in discrete), "the reference crosses no event"
    if has_inputs:
        inputs = read_csv(files["in.csv"])
        assert set(inputs.dtype.names[1:]) <= {v.name for v in md.modelVariables if v.causality == "input"}


def test_fresh_fmpy_simulation_matches_the_reference(model, fmu_path, tmp_path):
    files = reference_files(fmu_path, model, tmp_path)
    options = read_options(files["ref.opt"])
    ref = read_csv(files["ref.csv"])
    inputs = read_csv(files["in.csv"]) if "in.csv" in files else None
    result = simulate_fmu(
        str(fmu_path),
        start_time=options["StartTime"],
        stop_time=options["StopTime"],
        output_interval=options["StepSize"],
        relative_tolerance=options["RelTol"],
        input=inputs,
        output=list(ref.dtype.names[1:]),
    )
    assert len(result) == len(ref)
    np.testing.assert_allclose(result["time"], ref["time"], rtol=0, atol=1e-12)
    bad = {name: band_outliers(result[name], ref[name]) for name in ref.dtype.names[1:]}
    bad = {name: idx for name, idx in bad.items() if idx.size}
    assert not bad, {
        name: (ref["time"][idx[:3]], result[name][idx[:3]], ref[name][idx[:3]]) for name, idx in bad.items()
    }
