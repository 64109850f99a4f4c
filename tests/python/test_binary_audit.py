"""The binaries the FMUs ship, as shipped: each `binaries/<platform>/<model>.<ext>` read out of
fmus/*.fmu and audited by scripts/inspect_binaries.py (the audit scripts/binaries runs on what it
builds): architecture, stripped, exactly the 34 FMI 2.0 co-simulation exports, only system
libraries as dependencies, glibc <= 2.17 on Linux, no MinGW runtime on Windows, a universal
x86_64 (macOS >= 10.12) + arm64 (macOS >= 11.0) dylib with a relative install name and a valid
ad-hoc signature on macOS. docs/CONFORMANCE.md §5 states each binary's dependencies and
requirement; this test keeps those lines true."""

import importlib.util
import os
import re
import sys
import zipfile

import pytest

from conftest import EXTENSIONS, REPO, target_dir

ALL_PLATFORMS = ["linux64", "aarch64-linux", "win64", "darwin64"]


def _load_inspector():
    spec = importlib.util.spec_from_file_location("inspect_binaries", REPO / "scripts" / "inspect_binaries.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


inspector = _load_inspector()


def shipped(fmu_path, model, tmp_path):
    """{platform: path of its binary, extracted from the FMU}."""
    out = {}
    with zipfile.ZipFile(fmu_path) as z:
        for platform in ALL_PLATFORMS:
            member = f"binaries/{platform}/{model}.{EXTENSIONS[platform]}"
            if member in z.namelist():
                out[platform] = tmp_path / platform / f"dct_fmu.{EXTENSIONS[platform]}"
                out[platform].parent.mkdir()
                out[platform].write_bytes(z.read(member))
    return out


@pytest.fixture(autouse=True)
def shipped_build():
    if not (target_dir() / "fmu-binaries").is_dir():
        pytest.skip(
            "the FMUs hold the native development build (no target/fmu-binaries): "
            "scripts/package builds the shipped binaries"
        )


@pytest.fixture
def reports(fmu_path, model, tmp_path):
    return [r for p, path in shipped(fmu_path, model, tmp_path).items() for r in inspector.inspect(p, path)]


def test_every_platform_is_shipped(fmu_path, model, tmp_path):
    wanted = os.environ.get("DCT_PLATFORMS", " ".join(ALL_PLATFORMS)).split()
    assert sorted(shipped(fmu_path, model, tmp_path)) == sorted(wanted)


def test_shipped_binaries_pass_the_audit(reports):
    problems = [f"{r.platform} {r.arch}: {p}" for r in reports for p in r.problems]
    assert not problems, "\n".join(problems)
    # A universal Mach-O file reports its slices, each with its own exports.
    assert all(r.exports == 34 for r in reports if r.arch != "universal")


def audit_line(report):
    """The report as a row of the table in docs/CONFORMANCE.md §5 (less the PE time stamp, a hash
    of the DLL's contents that changes with every code change)."""
    deps = ", ".join(sorted((os.path.basename(d) for d in report.deps), key=str.lower)) or "-"
    requires = re.sub(r",? *PE time stamp 0x[0-9a-f]+", "", report.requires)
    return f"| {report.platform} | {report.arch} | {deps} | {requires} |"


def test_conformance_doc_states_each_binary(reports):
    doc = (REPO / "docs" / "CONFORMANCE.md").read_text()
    missing = [line for line in map(audit_line, reports) if line not in doc]
    assert not missing, "docs/CONFORMANCE.md §5 should list:\n" + "\n".join(missing)
