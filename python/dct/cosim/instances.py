"""One FMU file (Model) and one FMU instance of it (FmuInstance): fmpy's FMU2Slave with a
recording logger and the raw-ctypes calls of the step loop (runner.py docstring, "Per-step loop").

SimulationError is what any failing FMU call raises: the instance, the call, the time and the
FMU's last log messages. PooledFmuInstance is the instance ReusingRunner keeps between runs.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import pathlib
import shutil
import tempfile
import weakref
from ctypes import POINTER, byref, c_double, c_int, c_int64, c_size_t, c_uint, c_void_p

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .fmilog import Callbacks
from .steploop import InputGroup, Stepped, pointer_arg, size_arg
from .values import enum_value, parse_bool

log = logging.getLogger("dct")

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


class SimulationError(RuntimeError):
    def __init__(self, instance, message, time=None, log_messages=()):
        self.instance = instance
        self.time = time
        self.log_messages = list(log_messages)
        where = f" at t = {time:.6g} s" if time is not None else ""
        text = f"{instance}{where}: {message}"
        if self.log_messages:
            text += "\n  FMU log:\n    " + "\n    ".join(self.log_messages[-10:])
        super().__init__(text)


class Model:
    """One FMU file, extracted once; every instance of it shares the extraction.

    The extraction is a temporary folder removed by cleanup(), else when the Model is garbage
    collected or at interpreter exit (weakref.finalize), so that a Runner nobody closed does not
    leave its FMUs in /tmp. extract_dir: extract under this folder instead and leave it there
    (the caller owns it: for a native-master plan file that outlives this process)."""

    def __init__(self, path, extract_dir=None):
        self.path = pathlib.Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path} does not exist (build it: cargo run --release --bin package)")
        self.md = read_model_description(str(self.path))
        self.identifier = self.md.coSimulation.modelIdentifier
        self._tmp = tempfile.mkdtemp(prefix=f"dct_{self.identifier}_", dir=extract_dir)
        self._remove = (
            weakref.finalize(self, shutil.rmtree, self._tmp, ignore_errors=True)
            if extract_dir is None
            else lambda: None
        )
        self.unzipdir = extract(str(self.path), unzipdir=self._tmp)
        self.variables = {v.name: v for v in self.md.modelVariables}

    def variable(self, name, instance="?"):
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{instance} ({self.identifier}) has no variable '{name}'") from None

    def cleanup(self):
        self._remove()


def _raw(dll, name, argtypes):
    """A fresh function pointer (not fmpy's status-checking wrapper). No argtypes: the fast path
    passes ready-made ctypes objects only (the step loop: argument objects, steploop docstring),
    and ctypes' per-argument from_param conversion of POINTER argtypes would run in every call."""
    f = dll[name]
    f.argtypes = None
    f.restype = c_int
    return f


def output_variables(md):
    """The outputs of a model description as (Real, Integer/Enumeration, Boolean) lists, each in
    modelDescription order: the layout of an instance's outputs on the buses."""
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    return (
        [v for v in outputs if v.type == "Real"],
        [v for v in outputs if v.type in ("Integer", "Enumeration")],
        [v for v in outputs if v.type == "Boolean"],
    )


class FmuInstance:
    """An FMU2Slave with a recording logger and the fast raw-ctypes step path."""

    kind = "fmu"

    def __init__(self, name, model: Model, logging_on=False):
        self.name = name
        self.model = model
        self.messages: list[str] = []
        self.slave = FMU2Slave(
            guid=model.md.guid, unzipDirectory=model.unzipdir, modelIdentifier=model.identifier, instanceName=name
        )

        def logger(instance, status, cat, text):
            self.messages.append(f"[{STATUS[status] if 0 <= status < len(STATUS) else status}] {cat}: {text}")
            level = logging.ERROR if status >= 3 else logging.WARNING if status >= 1 else logging.DEBUG
            log.log(level, "%s: [%s] %s", name, cat, text)

        self._callbacks = Callbacks(logger)
        self._call(
            "fmi2Instantiate", lambda: self.slave.instantiate(callbacks=self._callbacks.struct, loggingOn=logging_on)
        )
        self.out_real, self.out_int, self.out_bool = output_variables(model.md)
        self.outputs = [v for v in model.md.modelVariables if v.causality == "output"]
        dll = self.slave.dll
        vp = POINTER(c_uint)
        self._f_set_real = _raw(dll, "fmi2SetReal", [c_void_p, vp, c_size_t, POINTER(c_double)])
        self._f_get_real = _raw(dll, "fmi2GetReal", [c_void_p, vp, c_size_t, POINTER(c_double)])
        self._f_set_int = _raw(dll, "fmi2SetInteger", [c_void_p, vp, c_size_t, POINTER(c_int)])
        self._f_get_int = _raw(dll, "fmi2GetInteger", [c_void_p, vp, c_size_t, POINTER(c_int)])
        self._f_set_bool = _raw(dll, "fmi2SetBoolean", [c_void_p, vp, c_size_t, POINTER(c_int)])
        self._f_get_bool = _raw(dll, "fmi2GetBoolean", [c_void_p, vp, c_size_t, POINTER(c_int)])
        self._f_do_step = _raw(dll, "fmi2DoStep", [c_void_p, c_double, c_double, c_int])

    # ---- helpers ----------------------------------------------------------------------------
    def _call(self, what, fn, t=None):
        from fmpy.fmi1 import FMICallException

        try:
            return fn()
        except FMICallException as e:
            raise SimulationError(self.name, f"{what} returned {STATUS[e.status]}", t, self.messages) from None
        except Exception as e:
            raise SimulationError(self.name, f"{what} failed: {e}", t, self.messages) from None

    def fail(self, what, status, t):
        raise SimulationError(
            self.name, f"{what} returned {STATUS[status] if status < len(STATUS) else status}", t, self.messages
        )

    def set_value(self, name, value):
        """Sets a variable by name; enumeration values may be given by item name, booleans as
        true/false/1/0."""
        v = self.model.variable(name, self.name)
        vr = [v.valueReference]
        if v.type == "Real":
            fn = lambda: self.slave.setReal(vr, [float(value)])  # noqa: E731
        elif v.type in ("Integer", "Enumeration"):
            fn = lambda: self.slave.setInteger(vr, [enum_value(v, value)])  # noqa: E731
        elif v.type == "Boolean":
            fn = lambda: self.slave.setBoolean(vr, [parse_bool(value)])  # noqa: E731
        else:
            fn = lambda: self.slave.setString(vr, [str(value)])  # noqa: E731
        self._call(f"setting {name} = {value!r}", fn)

    def get_value(self, name):
        v = self.model.variable(name, self.name)
        vr = [v.valueReference]
        if v.type == "Real":
            return self.slave.getReal(vr)[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger(vr)[0]
        if v.type == "Boolean":
            return bool(self.slave.getBoolean(vr)[0])
        return self.slave.getString(vr)[0].decode()

    # ---- lifecycle ------------------------------------------------------------------------------
    def setup(self, start, stop):
        self._call("fmi2SetupExperiment", lambda: self.slave.setupExperiment(startTime=start, stopTime=stop))

    def enter_init(self):
        self._call("fmi2EnterInitializationMode", self.slave.enterInitializationMode)

    def exit_init(self):
        self._call("fmi2ExitInitializationMode", self.slave.exitInitializationMode)

    def terminate(self):
        self._call("fmi2Terminate", self.slave.terminate)
        self.terminated = True

    def free(self):
        if not getattr(self, "terminated", False):
            with contextlib.suppress(Exception):
                self.slave.terminate()
        with contextlib.suppress(Exception):
            self.slave.freeInstance()
        # The process-wide logger's routing table (fmilog) holds this instance's sink, a closure
        # over self: without this every instance ever run (its buffers, its FMU2Slave) would stay
        # in memory for the life of the process.
        self._callbacks.release()

    # ---- the fast path ------------------------------------------------------------------------
    def bind(self, rbus, ibus, r_off, i_off, inputs):
        """Precomputes the step: outputs written into rbus[r_off:], ibus[i_off:] (ctypes arrays);
        inputs = [(variable, 'r'|'i', bus index)] gathered from the buses."""
        self.c = c_void_p(self.slave.component)
        self.r_off, self.i_off = r_off, i_off
        self.n_or, self.n_oi, self.n_ob = len(self.out_real), len(self.out_int), len(self.out_bool)
        self.vr_or = (c_uint * max(self.n_or, 1))(*[v.valueReference for v in self.out_real])
        self.vr_oi = (c_uint * max(self.n_oi, 1))(*[v.valueReference for v in self.out_int])
        self.vr_ob = (c_uint * max(self.n_ob, 1))(*[v.valueReference for v in self.out_bool])
        self.p_or = ctypes.cast(ctypes.byref(rbus, 8 * r_off), POINTER(c_double))
        self.p_oi = ctypes.cast(ctypes.byref(ibus, 4 * i_off), POINTER(c_int))
        self.p_ob = ctypes.cast(ctypes.byref(ibus, 4 * (i_off + self.n_oi)), POINTER(c_int))
        groups = {"Real": [], "Integer": [], "Boolean": []}
        for var, bus, idx in inputs:
            t = "Integer" if var.type == "Enumeration" else var.type
            if (t == "Real") != (bus == "r"):
                raise SimulationError(
                    self.name, f"input {var.name} ({var.type}) is connected to a source of another type"
                )
            groups[t].append((var.valueReference, idx))
        self.inputs = groups
        self.n_ir, self.n_ii, self.n_ib = (len(groups[k]) for k in ("Real", "Integer", "Boolean"))
        self.vr_ir = (c_uint * max(self.n_ir, 1))(*[vr for vr, _ in groups["Real"]])
        self.vr_ii = (c_uint * max(self.n_ii, 1))(*[vr for vr, _ in groups["Integer"]])
        self.vr_ib = (c_uint * max(self.n_ib, 1))(*[vr for vr, _ in groups["Boolean"]])
        self.src_ir = np.array([i for _, i in groups["Real"]], dtype=np.intp)
        self.src_ii = np.array([i for _, i in groups["Integer"]], dtype=np.intp)
        self.src_ib = np.array([i for _, i in groups["Boolean"]], dtype=np.intp)
        self.buf_ir = (c_double * max(self.n_ir, 1))()
        self.buf_ii = (c_int * max(self.n_ii, 1))()
        self.buf_ib = (c_int * max(self.n_ib, 1))()
        self.np_ir = np.ctypeslib.as_array(self.buf_ir)[: self.n_ir]
        self.cn_ir, self.cn_ii, self.cn_ib = c_size_t(self.n_ir), c_size_t(self.n_ii), c_size_t(self.n_ib)
        self.cn_or, self.cn_oi, self.cn_ob = c_size_t(self.n_or), c_size_t(self.n_oi), c_size_t(self.n_ob)
        self.rbus, self.ibus = rbus, ibus
        self.pairs_ir = [(j, int(i)) for j, i in enumerate(self.src_ir)]
        self.pairs_ii = [(j, int(i)) for j, i in enumerate(self.src_ii)]
        self.pairs_ib = [(j, int(i)) for j, i in enumerate(self.src_ib)]
        self.np_ii = np.ctypeslib.as_array(self.buf_ii)[: self.n_ii]
        self.np_ib = np.ctypeslib.as_array(self.buf_ib)[: self.n_ib]

    def set_inputs(self, rnp, inp, t):
        # Plain ctypes indexing: for the handful of inputs an instance has it is cheaper than a
        # numpy fancy index.
        if self.n_ir:
            buf, bus = self.buf_ir, self.rbus
            for j, s in self.pairs_ir:
                buf[j] = bus[s]
            st = self._f_set_real(self.c, self.vr_ir, self.cn_ir, buf)
            if st > 1:
                self.fail("fmi2SetReal (inputs)", st, t)
        if self.n_ii:
            buf, bus = self.buf_ii, self.ibus
            for j, s in self.pairs_ii:
                buf[j] = bus[s]
            st = self._f_set_int(self.c, self.vr_ii, self.cn_ii, buf)
            if st > 1:
                self.fail("fmi2SetInteger (inputs)", st, t)
        if self.n_ib:
            buf, bus = self.buf_ib, self.ibus
            for j, s in self.pairs_ib:
                buf[j] = 1 if bus[s] else 0
            st = self._f_set_bool(self.c, self.vr_ib, self.cn_ib, buf)
            if st > 1:
                self.fail("fmi2SetBoolean (inputs)", st, t)

    def get_outputs(self, t):
        if self.n_or:
            st = self._f_get_real(self.c, self.vr_or, self.cn_or, self.p_or)
            if st > 1:
                self.fail("fmi2GetReal (outputs)", st, t)
        if self.n_oi:
            st = self._f_get_int(self.c, self.vr_oi, self.cn_oi, self.p_oi)
            if st > 1:
                self.fail("fmi2GetInteger (outputs)", st, t)
        if self.n_ob:
            st = self._f_get_bool(self.c, self.vr_ob, self.cn_ob, self.p_ob)
            if st > 1:
                self.fail("fmi2GetBoolean (outputs)", st, t)

    def step_plan(self, rate, step, output_kinds=("Real", "Integer", "Boolean")):
        """This instance in the generated step loop (steploop.Stepped), stepped every `rate`
        base steps of `step` s, reading the outputs of `output_kinds` after each step. A single
        Real or Integer input is passed to its fmi2Set* as a pointer into the bus; several are
        gathered into the set buffer. Every argument but t and h is a ready-made ctypes argument
        object (steploop docstring, "Arguments")."""
        sets = []
        i_base = ctypes.addressof(self.ibus) - ctypes.addressof(self.rbus)  # both buses in one buffer, Reals first
        for kind, f, n, vr, buf, pairs in (
            ("Real", self._f_set_real, self.n_ir, self.vr_ir, self.buf_ir, self.pairs_ir),
            ("Integer", self._f_set_int, self.n_ii, self.vr_ii, self.buf_ii, self.pairs_ii),
            ("Boolean", self._f_set_bool, self.n_ib, self.vr_ib, self.buf_ib, self.pairs_ib),
        ):
            if not n:
                continue
            sources = [s for _, s in pairs]
            offsets = [8 * s for s in sources] if kind == "Real" else [i_base + 4 * s for s in sources]
            view = buf  # Integer/Boolean values are stored as they are (Booleans as 0/1)
            if kind != "Boolean" and n == 1:
                bus, size = (self.rbus, 8) if kind == "Real" else (self.ibus, 4)
                values, view = byref(bus, size * sources[0]), None
            else:
                values = byref(buf)
                if kind == "Real":
                    view = (c_int64 * n).from_buffer(buf)  # the gathered bit patterns
            sets.append(InputGroup(kind, f, byref(vr), size_arg(n), values, sources, offsets, view))
        gets = [
            (kind, f, byref(vr), size_arg(n), byref(bus, offset))
            for kind, f, n, vr, bus, offset in (
                ("Real", self._f_get_real, self.n_or, self.vr_or, self.rbus, 8 * self.r_off),
                ("Integer", self._f_get_int, self.n_oi, self.vr_oi, self.ibus, 4 * self.i_off),
                ("Boolean", self._f_get_bool, self.n_ob, self.vr_ob, self.ibus, 4 * (self.i_off + self.n_oi)),
            )
            if n and kind in output_kinds
        ]
        return Stepped(self, rate, c_double(rate * step), pointer_arg(self.c), self._f_do_step, sets, gets)


class PooledFmuInstance(FmuInstance):
    """An FmuInstance that ReusingRunner keeps between runs. At the end of Runner.run(), free()
    does fmi2Reset instead of fmi2FreeInstance: the instance is back in the instantiated state with
    every variable at its start value (FMI 2.0 §4.2.4), ready for the next run's parameters.
    release() frees it for good. When the reset fails (an FMU in fmi2Fatal), `broken` is set and
    the runner replaces the instance."""

    broken = False

    def free(self):
        try:
            self.slave.reset()
        except Exception:
            self.broken = True
        self.terminated = False
        self.messages.clear()

    def release(self):
        self.terminated = True  # reset or terminated: fmi2FreeInstance is allowed without terminate
        FmuInstance.free(self)
