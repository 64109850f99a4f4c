"""The runner's fast path (dct/cosim/rates.py, and dct/cosim/runner.py's docstring, "Skipped sets") against the plain
Gauss-Seidel scheme (every instance stepped, every input set, every step).

* Multi-rate: the ShiftController stepped once per sample period (or every 5th or 2nd step:
  any rate whose step divides the sample period) gives the plain results bit for bit, over a
  span holding the steady phase, the whole shift and a last step shorter than the rate. A rate
  whose step does not divide the sample period is refused, and forced past the check it does
  change the results (so the identity is not true of any rate).
* Skipped sets: bit-identical, and they do leave out calls (the set-call counts); a master that
  passed a stale solenoid current would differ.
* Bad rate options are refused with a clear message; an external controller is not stepped at a
  rate unless asked.
"""

import ctypes
import dataclasses
import functools
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.cosim import runner as runner_module  # noqa: E402
from dct.cosim.instances import SimulationError  # noqa: E402
from dct.cosim.rates import parse_rates, step_rates  # noqa: E402
from dct.cosim.runner import Runner, simulate_case  # noqa: E402
from dct.cosim.standin import StandInController  # noqa: E402
from dct.system.definition import FMU_DIR  # noqa: E402

# The shift early (as test_native_master.py): the window holds a steady phase, the fill, torque
# and inertia phases and the lock-up. 0.6005 s: 6005 steps, so a controller at rate 10 ends with
# a 5-step step.
SHIFT_AT = 0.05
WINDOW = 0.6005
OVERRIDES = {"controller.shift_start_time": SHIFT_AT}
N_STEPS = 6005


@pytest.fixture(scope="module")
def runner():
    with Runner("hydraulic") as r:
        yield r


def rates_of(runner, *args):
    """The rates `runner` runs with: rates.step_rates(parameters, step, n_steps[, rates]) for its
    system and FMUs."""
    return step_rates(runner.system, runner.instance_models, runner.external, *args)


def _run(runner, **kw):
    return simulate_case("balanced", overrides=OVERRIDES, stop_time=WINDOW, step=1e-4, runner=runner, **kw)


@pytest.fixture(scope="module")
def plain(runner):
    res = _run(runner, rates={}, skip_unchanged=False)
    phase = res["controller.shift_phase"]
    assert phase[0] == 0 and phase.max() >= 3 and res["controller.current_gear"][-1] == 4, (
        "the window must hold the whole shift"
    )
    return res


def _first_difference(a, b):
    assert a.names == b.names and a.data.shape == b.data.shape
    same = (a.data == b.data) | (np.isnan(a.data) & np.isnan(b.data))
    if same.all():
        return None
    row, col = np.argwhere(~same)[0]
    return f"t = {a.data[row, 0]}: {a.names[col]} {a.data[row, col]!r} vs {b.data[row, col]!r}"


@pytest.mark.parametrize(
    "kw",
    [
        dict(rates={}),  # skipped sets only
        dict(rates={"controller": 10}, skip_unchanged=False),  # multi-rate only
        dict(),  # the default: controller at its sample period + skip
        dict(rates={"controller": 5}),
        dict(rates={"controller": 2}),
        dict(rates={"controller": "auto"}),
    ],
    ids=["skip", "rate10", "default", "rate5", "rate2", "auto"],
)
def test_fast_path_is_bit_identical_to_plain(runner, plain, kw):
    res = _run(runner, **kw)
    diff = _first_difference(plain, res)
    assert diff is None, f"{kw}: first difference at {diff}"


def test_default_steps_the_controller_per_sample_and_skips_sets(runner):
    res = _run(runner)
    assert res.info["rates"] == {"controller": 10, "clutch1_hydraulics": 1, "clutch2_hydraulics": 1, "powertrain": 1}
    calls = res.info["set_calls"]
    # the controller: 601 steps (the last a short one), at most its Real and Boolean input sets each
    assert calls["controller"] <= 2 * 601
    # the hydraulics' solenoid current changes only at some of the 601 controller samples
    for inst in ("clutch1_hydraulics", "clutch2_hydraulics"):
        assert 0 < calls[inst] <= 601, f"{inst}: {calls[inst]} fmi2SetReal calls in {N_STEPS} steps"
    assert calls["powertrain"] <= N_STEPS
    plain_calls = _run(runner, rates={}, skip_unchanged=False).info["set_calls"]
    assert plain_calls == {
        "controller": 2 * N_STEPS,
        "clutch1_hydraulics": N_STEPS,
        "clutch2_hydraulics": N_STEPS,
        "powertrain": N_STEPS,
    }


def test_a_rate_that_does_not_divide_the_sample_period_differs(runner, plain, monkeypatch):
    """Rate 3 (0.3 ms steps against the 1 ms sample period) is refused; forced past the check, a
    sample that falls inside a rate step sees inputs up to two steps old: the results differ."""
    with pytest.raises(ValueError, match="do not divide its sample_period"):
        _run(runner, rates={"controller": 3})
    with pytest.raises(ValueError, match="do not divide its sample_period"):
        _run(runner, rates={"controller": 20})
    monkeypatch.setattr(runner_module, "step_rates", lambda *a: {**step_rates(*a), "controller": 3})
    forced = _run(runner)
    assert forced.info["rates"]["controller"] == 3
    assert _first_difference(plain, forced) is not None, "a misaligned controller rate must change the results"


def test_a_stale_input_would_differ(runner, plain, monkeypatch):
    """The bit-identity above can fail: the hydraulics' solenoid current does change, so a master
    that skipped a changed input (here: one that passes the value of the first step in every
    later fmi2SetReal) gives other results."""
    original = runner_module.FmuInstance.step_plan

    def stale_hydraulics(self, *args):
        stepped = original(self, *args)
        if self.name.endswith("_hydraulics"):
            (group,) = stepped.inputs
            frozen = (ctypes.c_double * 1)(self.rbus[group.sources[0]])
            stepped.inputs = [dataclasses.replace(group, values=frozen)]
        return stepped

    monkeypatch.setattr(runner_module.FmuInstance, "step_plan", stale_hydraulics)
    stale = _run(runner, rates={})
    assert stale.info["set_calls"]["clutch1_hydraulics"] > 1, "the current changes during the shift"
    assert _first_difference(plain, stale) is not None


@pytest.mark.parametrize(
    "rates, message",
    [
        ({"controller": 0}, "integer >= 1"),
        ({"controller": -10}, "integer >= 1"),
        ({"controller": 2.5}, "integer >= 1"),
        ({"controller": True}, "integer >= 1"),
        ({"controller": "fast"}, "integer >= 1"),
        ({"powertrain": 2}, "continuous-time model"),
        ({"clutch1_hydraulics": 10}, "continuous-time model"),
        ({"clutch1_hydraulics": "auto"}, "no sample_period"),
        ({"gearbox": 2}, "no instance 'gearbox'"),
    ],
)
def test_bad_rates_are_refused(runner, rates, message):
    with pytest.raises(ValueError, match=message):
        _run(runner, rates=rates)


def test_rates_follow_the_sample_period(runner):
    """The default takes the case's sample_period; one that is not a whole number of steps
    leaves the controller at every step."""
    sr = functools.partial(rates_of, runner)
    assert sr({"controller.sample_period": 2e-3}, 1e-4, 100)["controller"] == 20
    assert sr({"controller.sample_period": 2.5e-4}, 1e-4, 100)["controller"] == 1
    assert sr({}, 1e-3, 100)["controller"] == 1
    assert sr({"controller.sample_period": "0.002"}, 1e-4, 100, {"controller": 20})["controller"] == 20
    with pytest.raises(ValueError, match="do not divide"):
        sr({"controller.sample_period": 2e-3}, 1e-4, 100, {"controller": 30})


def test_an_external_controller_takes_every_step_unless_asked(plain):
    """Our ShiftController.fmu loaded as an *external* FMU: the runner cannot know how a foreign
    FMU samples, so by default it is stepped every step; asked, its rate is checked against its
    sample_period and the results are the same."""
    with Runner("hydraulic", controller=FMU_DIR / "ShiftController.fmu") as ext:
        assert rates_of(ext, {}, 1e-4, 100)["controller"] == 1
        with pytest.raises(ValueError, match="do not divide"):
            rates_of(ext, {}, 1e-4, 100, {"controller": 4})
        res = _run(ext, rates={"controller": 10})
    assert res.info["rates"]["controller"] == 10
    assert _first_difference(plain, res) is None


def test_parse_rates():
    assert parse_rates([]) is None
    assert parse_rates(["controller=10", "powertrain = 1", "controller=auto"]) == {
        "controller": "auto",
        "powertrain": 1,
    }
    for bad in ("controller", "controller=", "=3", "controller=1.5", "controller=-2"):
        with pytest.raises(ValueError, match="--rate expects"):
            parse_rates([bad])


def test_an_fmu_error_in_the_loop_names_instance_call_and_time(runner, monkeypatch):
    """The generated loop checks every status: a refused fmi2DoStep (a negative step size forced
    onto the powertrain) stops the run with a SimulationError that names it."""
    original = runner_module.FmuInstance.step_plan

    def negative_step(self, *args):
        stepped = original(self, *args)
        if self.name == "powertrain":
            stepped.h = ctypes.c_double(-1e-4)
        return stepped

    monkeypatch.setattr(runner_module.FmuInstance, "step_plan", negative_step)
    with pytest.raises(SimulationError, match=r"powertrain at t = 0 s: fmi2DoStep\(0, -0.0001\) returned error"):
        _run(runner)


def test_a_python_stand_in_controller_runs_in_the_loop_at_every_step():
    """A Python stand-in (components=) is never given a rate by default; the FMUs around it
    still skip unchanged sets, with the same results as the plain scheme."""
    stand_in = {"controller": StandInController(t_shift=0.01)}
    with Runner("hydraulic", components=stand_in) as r:
        assert rates_of(r, {}, 1e-4, 100)["controller"] == 1
        fast = simulate_case("hydraulic", stop_time=0.05, runner=r, components=stand_in)
        plain = simulate_case(
            "hydraulic", stop_time=0.05, runner=r, components=stand_in, rates={}, skip_unchanged=False
        )
    assert fast.info["set_calls"]["clutch2_hydraulics"] < 50 < plain.info["set_calls"]["clutch2_hydraulics"]
    assert fast["clutch2_hydraulics.clutch_pressure"].max() > 1e5, "the stand-in's fill current must act"
    assert _first_difference(plain, fast) is None


def test_recording_a_subset_of_outputs_changes_no_value(runner, plain):
    """outputs=: only those columns are recorded, and the step loop leaves out the fmi2Get* of
    an instance's kind nobody records or reads (here the hydraulics' Integer and Boolean outputs
    and the Powertrain's Integer ones); the recorded values are those of the full plain run."""
    wanted = [
        "powertrain.engine_speed",
        "controller.shift_phase",
        "clutch2_hydraulics.clutch_pressure",
        "powertrain.clutch2_locked",
    ]
    sub = _run(runner, outputs=wanted)
    assert sub.names == [
        "time",
        "clutch2_hydraulics.clutch_pressure",
        "powertrain.engine_speed",
        "controller.shift_phase",
        "powertrain.clutch2_locked",
    ]
    for name in sub.names:
        assert np.array_equal(sub[name], plain[name]), name
    with pytest.raises(ValueError, match=r"no output powertrain\.nothing"):
        _run(runner, outputs=["powertrain.nothing"])
