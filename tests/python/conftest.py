"""Shared fixtures of the Python tests. The FMUs are built before pytest runs (scripts/test runs
scripts/package); these fixtures only find them."""

import os
import subprocess
from pathlib import Path

import pytest
from fmpy import platform

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "fmus"
# One FMU per modelDescription/<modelIdentifier>.xml; new models are picked up automatically.
MODELS = sorted(p.stem for p in (REPO / "modelDescription").glob("*.xml"))


def pytest_generate_tests(metafunc):
    if "model" in metafunc.fixturenames:
        metafunc.parametrize("model", MODELS)


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def fmu_paths():
    """modelIdentifier -> path of its packaged FMU in fmus/."""
    paths = {model: FMU_DIR / f"{model}.fmu" for model in MODELS}
    missing = [str(p.relative_to(REPO)) for p in paths.values() if not p.is_file()]
    if missing:
        pytest.fail(f"{', '.join(missing)} missing: run `cargo run --release --bin package` first (scripts/test does)")
    return paths


@pytest.fixture
def fmu_path(model, fmu_paths):
    """The FMU of the parametrized `model`."""
    return fmu_paths[model]


@pytest.fixture(scope="session")
def powertrain_fmu(fmu_paths):
    return fmu_paths["Powertrain"]


EXTENSIONS = {"linux64": "so", "aarch64-linux": "so", "win64": "dll", "darwin64": "dylib"}


def target_dir():
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target if target.is_absolute() else REPO / target


@pytest.fixture(scope="session")
def binaries():
    """{platform folder: library} of the binaries scripts/package shipped (target/fmu-binaries,
    built by scripts/binaries); without that folder, the native release cdylib the packager
    takes by default."""
    folder = target_dir() / "fmu-binaries"
    if not folder.is_dir():
        return {platform: target_dir() / "release" / "libdct_fmu.so"}
    return {p.name: p / f"dct_fmu.{EXTENSIONS[p.name]}" for p in sorted(folder.iterdir()) if p.is_dir()}


@pytest.fixture(scope="session")
def package(binaries):
    """package(out_dir) runs the packager into out_dir, with the binaries fmus/ was packaged
    with, and returns its stdout. The packager is the one that packaged fmus/ ($DCT_PACKAGER, as
    scripts/test sets it), else `cargo run --release --bin package`."""
    folder = target_dir() / "fmu-binaries"
    extra = ["--binaries", str(folder)] if folder.is_dir() else []
    packager = os.environ.get("DCT_PACKAGER")
    command = [packager] if packager else ["cargo", "run", "--release", "--quiet", "--bin", "package", "--"]

    def run(out_dir):
        result = subprocess.run(
            [*command, "--out", str(out_dir), *extra],
            cwd=REPO,
            check=False,
            capture_output=True,
            text=True,
        )
        assert result.returncode == 0, result.stderr
        return result.stdout

    return run


@pytest.fixture(scope="session")
def installed(tmp_path_factory):
    """A fresh venv outside the checkout with the Python side installed the way a user or a
    worker image does it: `pip install <source>[sweep,parquet]` (not editable) from a copy of
    pyproject.toml, README.md and python/dct, so that nothing in it points back into the checkout.
    Returns (venv folder, its bin folder)."""
    import shutil
    import sys

    base = tmp_path_factory.mktemp("installed")
    source = base / "source"
    shutil.copytree(REPO / "python" / "dct", source / "python" / "dct", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    result = subprocess.run(
        [
            str(venv / "bin" / "python"),
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-input",
            "--disable-pip-version-check",
            f"{source}[sweep,parquet]",
        ],
        check=False,
        capture_output=True,
        text=True,
        env=clean_env(),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    shutil.rmtree(source)  # the installed copy must not need its source either
    return venv, venv / "bin"


def clean_env(**extra):
    """This process's environment without what would make a child find the checkout's package
    (PYTHONPATH, the venv's activation), plus `extra`."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep) if str(REPO) not in p)
    env.update(extra)
    return env
