"""A trivial Python stand-in for the ShiftController FMU (development only: the shipped system
tests use the real FMU). Open-loop currents as functions of time, with lock-up on the
powertrain's clutch2_locked flag. Same interface to the runner as instances.FmuInstance."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

_IN = [
    ("engine_speed", "Real"),
    ("drum_speed", "Real"),
    ("transmission_speed", "Real"),
    ("clutch1_torque_estimate", "Real"),
    ("clutch2_torque_estimate", "Real"),
    ("engine_torque", "Real"),
    ("clutch1_pressure", "Real"),
    ("clutch2_pressure", "Real"),
    ("clutch1_locked", "Boolean"),
    ("clutch2_locked", "Boolean"),
]
_OUT_R = [
    "clutch1_solenoid_current",
    "clutch2_solenoid_current",
    "clutch1_force_command",
    "clutch2_force_command",
    "throttle",
    "target_clutch_torque",
]
_OUT_I = ["shift_phase", "current_gear"]


def stand_in_var(name, type_, causality, vr):
    """A variable of a Python stand-in, shaped like fmpy's ScalarVariable for the runner."""
    return SimpleNamespace(name=name, type=type_, causality=causality, valueReference=vr, declaredType=None)


class StandInInstance:
    """The lifecycle calls of the runner's instance interface (instances.FmuInstance) that a Python
    stand-in takes as no-ops; a stand-in adds bind, set_inputs, do_step and get_outputs."""

    kind = "python"

    def setup(self, start, stop):
        pass

    def enter_init(self):
        pass

    def exit_init(self):
        pass

    def free(self):
        pass

    def terminate(self):
        pass


class StandInController:
    """Factory (the runner calls new_instance(name))."""

    def __init__(self, t_shift=2.0, pedal=0.3, i_kiss=0.2, i_target=0.42, f_full=10135.0, f_target=3547.0):
        self.cfg = dict(
            t_shift=t_shift, pedal=pedal, i_kiss=i_kiss, i_target=i_target, f_full=f_full, f_target=f_target
        )

    def new_instance(self, name):
        return _Instance(name, self.cfg)


class _Model:
    def __init__(self):
        self.identifier = "StandInController"
        self.variables = {n: stand_in_var(n, t, "input", i) for i, (n, t) in enumerate(_IN)}

    def variable(self, name, instance="?"):
        if name not in self.variables:
            raise KeyError(f"{instance} (stand-in) has no input '{name}'")
        return self.variables[name]


class _Instance(StandInInstance):
    def __init__(self, name, cfg):
        self.name, self.cfg = name, cfg
        self.model = _Model()
        self.out_real = [stand_in_var(n, "Real", "output", 100 + i) for i, n in enumerate(_OUT_R)]
        self.out_int = [stand_in_var(n, "Integer", "output", 200 + i) for i, n in enumerate(_OUT_I)]
        self.out_bool = []
        self.phase, self.gear, self.t_lock = 0, 3, None
        self.u = dict(clutch2_locked=0)
        self._compute(0.0)

    def set_value(self, name, value):
        self.cfg[name] = float(value)

    def bind(self, rbus, ibus, r_off, i_off, inputs):
        self.rnp_out = np.ctypeslib.as_array(rbus)[r_off : r_off + len(self.out_real)]
        self.inp_out = np.ctypeslib.as_array(ibus)[i_off : i_off + len(self.out_int)]
        self.inputs = [(v.name, bus, idx) for v, bus, idx in inputs]

    def set_inputs(self, rnp, inp, t):
        for name, bus, idx in self.inputs:
            self.u[name] = rnp[idx] if bus == "r" else inp[idx]

    def do_step(self, t, h):
        self._compute(t + h)

    def _compute(self, t):
        c = self.cfg
        ts = c["t_shift"]
        i1 = 1.0
        i2 = 0.0
        f1, f2 = c["f_full"], 0.0
        thr = c["pedal"]
        if self.t_lock is None and t >= ts and self.u.get("clutch2_locked", 0):
            self.t_lock = t
        if t < ts:
            self.phase = 0
        elif self.t_lock is not None:
            self.phase, self.gear = (4 if t < self.t_lock + 0.05 else 0), 4
            i1, i2, f1, f2 = 0.0, 1.0, 0.0, c["f_full"]
        elif t < ts + 0.1:
            self.phase = 1
            i1 = 0.45
            i2 = 1.0 if t < ts + 0.025 else c["i_kiss"]
            f1 = 0.5 * c["f_full"]
        elif t < ts + 0.15:
            self.phase = 2
            s = (t - ts - 0.1) / 0.05
            i1 = 0.45 * (1 - s)
            i2 = c["i_target"]
            f1, f2 = 0.5 * c["f_full"] * (1 - s), c["f_target"] * s
        else:
            self.phase = 3
            i1, i2, f1, f2 = 0.0, c["i_target"], 0.0, c["f_target"]
            thr = 0.1
        self.vals = [i1, i2, f1, f2, thr, 300.0]

    def get_outputs(self, t):
        self.rnp_out[:] = self.vals
        self.inp_out[:] = (self.phase, self.gear)
