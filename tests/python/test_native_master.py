"""The native master (examples/native_master.rs, driven by benches/native_master.py) against the fmpy runner,
and the allocation count of fmi2DoStep.

* Both masters make the same FMI calls with the same values in the same order (Gauss-Seidel,
  dct/cosim/runner.py), so the recorded outputs must be bit-identical, whether the master dlopens the
  packaged FMU binaries or links the same code; in the plain scheme and in the runner's default
  (controller at its sample period, unchanged inputs not set: the same fmi2Set* counts).
* Linked, the master's counting global allocator sees every heap allocation of the FMUs: none in
  the steady phase; during the shift none in the ClutchHydraulics and the Powertrain (event
  messages are formatted only when logged, the Powertrain's event list is a reused buffer), and
  in the controller only on the few sampling steps with a phase change (its message).

The master is built by `cargo test --release` (scripts/test) or
`cargo build --release --example native_master`.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
sys.path.insert(0, str(REPO / "benches"))

from dct.cosim.runner import Runner, simulate_case  # noqa: E402
from native_master import MASTER, simulate_native  # noqa: E402

# The shift early, so that a short window holds a steady phase and the whole eventful part.
SHIFT_AT = 0.05
WINDOW = 0.8
OVERRIDES = {"controller.shift_start_time": SHIFT_AT}


@pytest.fixture(scope="module")
def runner():
    if not MASTER.is_file():
        pytest.fail(f"{MASTER.relative_to(REPO)} missing: cargo build --release --example native_master")
    with Runner("hydraulic") as r:
        yield r


SCHEMES = {"default": {}, "plain": dict(rates={}, skip_unchanged=False)}


@pytest.fixture(scope="module")
def fmpy_results(runner):
    return {
        name: simulate_case("balanced", overrides=OVERRIDES, stop_time=WINDOW, step=1e-4, runner=runner, **kw)
        for name, kw in SCHEMES.items()
    }


@pytest.fixture(scope="module")
def fmpy_result(fmpy_results):
    return fmpy_results["default"]


def _identical(a, b):
    assert a.names == b.names
    assert a.data.shape == b.data.shape
    same = (a.data == b.data) | (np.isnan(a.data) & np.isnan(b.data))
    if not same.all():
        row, col = np.argwhere(~same)[0]
        pytest.fail(
            f"first difference at t = {a.data[row, 0]}: {a.names[col]} fmpy {a.data[row, col]!r} "
            f"native {b.data[row, col]!r}"
        )


def test_the_shift_happens_in_the_window(fmpy_result):
    phase = fmpy_result["controller.shift_phase"]
    assert phase[0] == 0 and phase.max() >= 3, "the window must cover the shift up to the inertia phase"
    assert fmpy_result["controller.current_gear"][-1] == 4, "the shift must complete within the window"


@pytest.mark.parametrize("scheme", list(SCHEMES))
@pytest.mark.parametrize("linked", [False, True], ids=["dlopen", "linked"])
def test_native_master_is_bit_identical_to_fmpy(runner, fmpy_results, linked, scheme):
    native = simulate_native(
        "balanced", overrides=OVERRIDES, stop_time=WINDOW, step=1e-4, runner=runner, linked=linked, **SCHEMES[scheme]
    )
    _identical(fmpy_results[scheme], native)
    assert native.info["set_calls"] == fmpy_results[scheme].info["set_calls"]


def test_do_step_never_allocates_through_the_shift(runner):
    """Steady phase, fill, torque and inertia phase, lock-up: no fmi2DoStep allocates (the
    controller's phase-change messages are formatted only when logEvents is on; the native master
    runs with logging off)."""
    native = simulate_native("balanced", overrides=OVERRIDES, stop_time=WINDOW, step=1e-4, runner=runner, linked=True)
    calls = native.info["allocating_do_steps"]
    first = native.info["first_allocating_times"]
    assert set(calls) == {"controller", "clutch1_hydraulics", "clutch2_hydraulics", "powertrain"}
    n_steps = native.data.shape[0] - 1
    assert native.data[-1, native.names.index("controller.shift_count")] == 1, "the window holds a whole shift"
    for inst, n in calls.items():
        assert n == 0, f"{inst}: {n} of {n_steps} fmi2DoStep calls allocated (first at t = {first[inst]})"


def test_steady_do_step_never_allocates(runner):
    native = simulate_native("balanced", stop_time=0.2, step=1e-3, runner=runner, linked=True)
    assert native.info["do_step_allocations"] == {
        "controller": 0,
        "clutch1_hydraulics": 0,
        "clutch2_hydraulics": 0,
        "powertrain": 0,
    }


def test_native_master_takes_the_same_short_last_controller_step(runner):
    """1235 steps: the controller (every 10th step) ends with a 5-step step in both masters."""
    fmpy = simulate_case("balanced", overrides=OVERRIDES, stop_time=0.1235, step=1e-4, runner=runner)
    assert fmpy.info["rates"]["controller"] == 10
    native = simulate_native("balanced", overrides=OVERRIDES, stop_time=0.1235, step=1e-4, runner=runner)
    _identical(fmpy, native)
    assert native.info["set_calls"] == fmpy.info["set_calls"]
