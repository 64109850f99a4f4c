"""Fixed-step co-simulation master for the DualClutchTransmission systems, on fmpy's FMU2Slave.

Scheme: **Gauss-Seidel** (sequential) at a fixed communication step h (default 1e-4 s), in the
order of the system definition:

    controller -> clutch1_hydraulics -> clutch2_hydraulics -> powertrain

Each instance, when its turn comes in the step [t, t+h], is given the freshest outputs of the
instances it reads: the controller reads the powertrain/hydraulics outputs at t; the hydraulics
read the controller's currents the controller has just produced for this step; the powertrain
reads the clamp forces the hydraulics have just produced at t+h. Why this order: it follows the
forward signal path (command -> actuator -> plant), so the only one-step delay sits in the
feedback path (plant -> controller), where it acts as a sensor delay of h = 0.1 ms, ten times
shorter than the controller's 1 ms sample period, i.e. the controller sees what a real TCU sees.
In the reverse order the commands would reach the plant one step late on *every* link (two steps
for controller -> hydraulics -> powertrain), and the powertrain's direct feedthrough of the clamp
forces to the clutch torques (ModelStructure) would see stale forces. The hydraulics outputs are
states (no feedthrough), so the graph is acyclic through states and no iteration is needed inside
a step.

Initialization: setupExperiment, parameters set (instantiated mode), enterInitializationMode,
then outputs are copied to the connected inputs in passes until nothing changes (a few passes:
the graph is acyclic through states), exitInitializationMode, and the outputs once more to the
inputs before the first step. The hydraulics start at the steady state of the currents the
controller outputs at initialization (their `initial_state = steady`).

Multi-rate (`rates`, Runner.step_rates): an instance may take communication steps of m base steps
(m >= 1, an integer). It is stepped only at the base steps k = 0, m, 2m, ... from t_k over m h (the
last one shorter when m does not divide the number of steps), in its Gauss-Seidel turn of step k:
its inputs are set from the bus as it is then, and its outputs, read after its fmi2DoStep, stay on
the bus for the m base steps. In the other base steps it is neither set, stepped nor read; the
other instances' turns are unchanged. For our ShiftController this is the plain runner bit for bit
whenever m h divides its sample_period: it samples at t0 + j sample_period only, with the inputs
set for the step that contains the sample, and holds every output in between
(src/controller/fmu.rs do_step). Each sample then lies at the start of a rate step, i.e. in the
base step whose inputs it was given in the plain runner too, and its outputs, which the plain
runner re-read unchanged in every base step, are the same on the bus. So it is the **default for
our own controller** (m = sample_period / h when that is a whole number, else 1). Rates that break
this are refused (a continuous model of ours, a rate whose m h does not divide the controller's
sample period); an external or Python controller is stepped at its own rate only when asked
(`rates={"controller": m}`, checked against its sample_period when it has one): the runner cannot
know that a foreign FMU samples the same way. tests/python/test_runner_fast_path.py checks the
bit-identity, and that a misaligned rate does differ.

Skipped sets (`skip_unchanged`, default on): an fmi2Set* is left out when every value it would set
is bitwise the value last set on that instance for those references (Reals compared as their bit
patterns, so -0.0 and NaN payloads count as changes). Exact for any FMI-conforming FMU: an input
keeps its value until it is set (FMI 2.0 section 4.2.4). The hydraulics' only input, the solenoid
current, changes only when the controller takes a sample.

Per-step loop: all value references, buffers and bound functions are precomputed per instance
(FmuInstance.step_plan) and the loop is generated for the run as straight-line code, one local
variable per buffer and function, every call argument a ready-made ctypes argument object
(steploop.py, why: its docstring). All Real outputs of all instances live in one contiguous
buffer (the "bus"), all Integer/Boolean outputs in another, both in one allocation; each fmi2Get*
writes straight into its slice, a single input is passed to its fmi2Set* as a pointer into the
bus, several are gathered into a small buffer (one struct unpack), and a result row is one copy of
the allocation holding both buses. Any FMU status above fmi2Warning stops the run with
a SimulationError naming the instance, the call, the time and the FMU's last log messages.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import math
import pathlib
import shutil
import tempfile
import time as _time
import weakref
from ctypes import POINTER, byref, c_double, c_int, c_int64, c_size_t, c_uint, c_void_p

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .fmilog import Callbacks
from .steploop import InputGroup, Stepped, common_names, compile_loop, pointer_arg, size_arg
from .system import CASES, SYSTEMS, Case, SystemDef, case_parameters, did_you_mean, fmu_path, own_model_description

log = logging.getLogger("dct")

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]

INT_TYPES = ("Integer", "Enumeration", "Boolean")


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
    and ctypes' per-argument from_param conversion of POINTER argtypes costs ~1.5 us per call,
    more than the FMU call itself."""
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
        # Plain ctypes indexing: for the handful of inputs an instance has it beats a numpy
        # fancy index (~0.1 us per value against ~2 us per call).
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


_OWN_ENUMS = {}


def _external_value(model, variable, name, value):
    """An enumeration item name (e.g. actuation = "ideal") for a plain Integer of an external FMU:
    the value of that item in our own modelDescription/<model>.xml (the contract's enumeration)."""
    if variable.type != "Integer" or getattr(getattr(variable, "declaredType", None), "items", None):
        return value
    s = str(value).strip()
    try:
        float(s)
        return value
    except ValueError:
        pass
    if model not in _OWN_ENUMS:
        path = own_model_description(model)
        md = read_model_description(str(path), validate=False) if path.is_file() else None
        _OWN_ENUMS[model] = {v.name: v for v in md.modelVariables} if md else {}
    own = _OWN_ENUMS[model].get(name)
    return enum_value(own, s) if own is not None else value


def enum_value(variable, value):
    """An Integer/Enumeration value from an int, a numeric string or an enumeration item name."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    s = str(value).strip()
    try:
        return int(float(s)) if float(s) == int(float(s)) else int(s)
    except ValueError:
        pass
    dt = getattr(variable, "declaredType", None)
    items = getattr(dt, "items", None) or []
    for item in items:
        if item.name == s:
            return int(item.value)
    names = ", ".join(i.name for i in items) or "none"
    raise ValueError(f"{variable.name}: '{s}' is not an integer or an item of its enumeration (items: {names})")


def parse_bool(value):
    if isinstance(value, str):
        s = value.strip().lower()
        if s in ("true", "1", "yes", "on"):
            return True
        if s in ("false", "0", "no", "off"):
            return False
        raise ValueError(f"not a Boolean: {value!r}")
    return bool(value)


def parse_rates(items):
    """['inst=M', ...] (M an integer >= 1 or 'auto') -> {'inst': M}; None when no item is given
    (the runner's default rates)."""
    if not items:
        return None
    out = {}
    for item in items:
        inst, eq, m = item.partition("=")
        m = m.strip()
        if not eq or not inst.strip() or not (m == "auto" or m.isdigit()):
            raise ValueError(f"--rate expects instance=M (M an integer >= 1 or auto), got {item!r}")
        out[inst.strip()] = m if m == "auto" else int(m)
    return out


def parse_set(items):
    """['inst.var=value', ...] -> {'inst.var': 'value'}."""
    out = {}
    for item in items or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ValueError(f"--set expects instance.variable=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


class Result:
    """Recorded outputs: `time` and one column per `instance.variable`; plus run information."""

    def __init__(self, names, data, info):
        self.names = names
        self.data = data
        self.index = {n: i for i, n in enumerate(names)}
        self.info = info

    def __getitem__(self, name):
        return self.data[:, self.index[name]]

    def __contains__(self, name):
        return name in self.index

    def write_csv(self, path):
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, self.data, delimiter=",", header=",".join(self.names), comments="", fmt="%.10g")


class Runner:
    """Loads the FMUs of a system once; run() may be called repeatedly (new instances each run).

    components: optional {instance: object} replacing FMU instances (e.g. a Python stand-in
    controller with the same interface as FmuInstance).
    fmus: optional {instance: path} replacing the FMU file of an instance by another FMU with the
    same connected variables (docs/CONTROLLER_CONTRACT.md); `controller=path` is short for
    fmus={"controller": path}. Parameters the replacement lacks are skipped with a warning (and
    listed in Result.info["skipped_parameters"]); enumeration item names given for a plain Integer
    of the replacement are translated with the enumeration of our own modelDescription/<Model>.xml.
    extract_dir: where the FMUs are extracted and left (Model); default temporary folders that
    close() removes (or garbage collection, or interpreter exit, for a Runner never closed).
    files: optional {modelIdentifier: path} of our own FMUs in place of fmu_dir/<model>.fmu (a
    sweep worker's cache, dct/fmustore.py)."""

    def __init__(
        self,
        system: SystemDef | str = "hydraulic",
        fmu_dir=None,
        components=None,
        logging_on=False,
        fmus=None,
        controller=None,
        extract_dir=None,
        files=None,
    ):
        self.system = SYSTEMS[system] if isinstance(system, str) else system
        self.components = components or {}
        self.logging_on = logging_on
        self.external = dict(fmus or {})
        if controller is not None:
            self.external["controller"] = controller
        for inst in self.external:
            if inst not in self.system.instances:
                raise ValueError(
                    f"no instance '{inst}' in {self.system.name} (instances: {', '.join(self.system.instances)})"
                )
        self.models = {}
        self._model_key = {}
        try:
            for inst, model in self.system.instances.items():
                if inst in self.components:
                    continue
                key = f"{inst}@external" if inst in self.external else model
                self._model_key[inst] = key
                if inst in self.external and not pathlib.Path(self.external[inst]).is_file():
                    raise FileNotFoundError(f"{inst}: the external FMU {self.external[inst]} does not exist")
                if key not in self.models:
                    own = files[model] if files and model in files else fmu_path(model, fmu_dir)
                    self.models[key] = Model(self.external.get(inst, own), extract_dir)
        except Exception:
            self.close()
            raise

    def close(self):
        for m in self.models.values():
            m.cleanup()
        self.models = {}

    def check_parameters(self, names):
        """Raises ValueError naming the first `instance.variable` of `names` that this system
        cannot set: an unknown instance, or a variable that is not a parameter or input of our own
        FMU (an external FMU's missing parameters are skipped at run time instead, with a
        warning), with the nearest valid name."""
        for key in names:
            inst, _, var = key.partition(".")
            if inst not in self.system.instances:
                raise ValueError(
                    f"'{key}': no instance '{inst}' in {self.system.name} (instances: "
                    f"{', '.join(self.system.instances)}){did_you_mean(inst, self.system.instances)}"
                )
            if inst in self.external or inst in self.components:
                continue
            model = self.models[self._model_key[inst]]
            settable = [v.name for v in model.md.modelVariables if v.causality in ("parameter", "input")]
            if var not in settable:
                raise ValueError(
                    f"'{key}': {inst} ({model.identifier}) has no parameter or input '{var}'"
                    f"{did_you_mean(var, settable)}"
                )

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _instances(self):
        out = {}
        try:
            for inst, _model in self.system.instances.items():
                if inst in self.components:
                    out[inst] = self.components[inst].new_instance(inst)
                else:
                    out[inst] = FmuInstance(inst, self.models[self._model_key[inst]], self.logging_on)
        except Exception:
            for i in out.values():
                i.free()
            raise
        return out

    def _sample_period(self, inst, parameters):
        """The sample_period of an FMU instance (the case's value or the modelDescription's start
        value), None when it has no such parameter (or is a Python stand-in)."""
        if inst in self.components:
            return None
        v = self.models[self._model_key[inst]].variables.get("sample_period")
        if v is None or v.causality != "parameter" or v.type != "Real":
            return None
        value = parameters.get(f"{inst}.sample_period", v.start)
        return float(value) if value is not None else None

    def step_rates(self, parameters, step, n_steps, rates=None):
        """{instance: m}: every instance's communication step as a multiple m of the base step
        (module docstring, "Multi-rate"). rates=None: our own ShiftController at its sample period
        when that is a whole number of steps, everything else at 1; a dict: the rates given (an
        int >= 1 or "auto" = sample_period / step), everything else at 1. Raises ValueError for a
        rate that would change the results of one of our own FMUs, or that the instance cannot
        take (an m h that does not divide its sample_period, a shorter last step for an FMU with
        canHandleVariableCommunicationStepSize=false)."""
        out = dict.fromkeys(self.system.instances, 1)

        def own(inst):
            return inst not in self.components and inst not in self.external

        def whole(x):  # x is a whole number >= 1 up to round-off
            return x >= 1 - 1e-9 and abs(x - round(x)) <= 1e-9 * x

        if rates is None:
            for inst, model in self.system.instances.items():
                ts = self._sample_period(inst, parameters) if model == "ShiftController" and own(inst) else None
                if ts is not None and whole(ts / step):
                    out[inst] = int(round(ts / step))
            return out
        for inst, m in rates.items():
            if inst not in out:
                raise ValueError(f"rates: no instance '{inst}' in {self.system.name} (instances: {', '.join(out)})")
            ts = self._sample_period(inst, parameters)
            if m == "auto":
                if ts is None or not whole(ts / step):
                    raise ValueError(
                        f"rates: {inst} has no sample_period that is a whole number of steps {step:g} s "
                        f"(sample_period {ts}); give its rate as an integer"
                    )
                m = int(round(ts / step))
            if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
                raise ValueError(
                    f"rates: the rate of {inst} must be an integer >= 1 (a multiple of the base step) "
                    f"or 'auto', not {m!r}"
                )
            m = int(m)
            if m > 1 and own(inst) and self.system.instances[inst] != "ShiftController":
                raise ValueError(
                    f"rates: {inst} ({self.system.instances[inst]}) is a continuous-time model; stepping it "
                    f"every {m} steps would change its results. Only a sampled instance (the controller) "
                    f"may take a rate > 1"
                )
            if m > 1 and ts is not None and not whole(ts / (m * step)):
                raise ValueError(
                    f"rates: {inst} at rate {m} takes steps of {m * step:g} s, which do not divide its "
                    f"sample_period {ts:g} s: a sample inside a step would see inputs up to {m - 1} base "
                    f"steps old. Use a rate that divides sample_period / step = {ts / step:g}"
                )
            if m > 1 and ts is None:
                log.info(
                    "%s: stepped every %d base steps at the user's request (no sample_period to check it against)",
                    inst,
                    m,
                )
            if m > 1 and n_steps % m and inst not in self.components:
                md = self.models[self._model_key[inst]].md
                if not md.coSimulation.canHandleVariableCommunicationStepSize:
                    raise ValueError(
                        f"rates: {n_steps} steps are not a multiple of {inst}'s rate {m}, and its FMU cannot "
                        f"take the shorter last step (canHandleVariableCommunicationStepSize=false)"
                    )
            out[inst] = m
        return out

    def _recorded(self, order, names, outputs):
        """(result columns or None for all, {instance: output kinds the step loop reads}) for
        Runner.run's `outputs`: a kind is read when one of its outputs is recorded or connected."""
        kinds = {}
        for inst in order:
            for kind, group in (("Real", inst.out_real), ("Integer", inst.out_int), ("Boolean", inst.out_bool)):
                for v in group:
                    kinds[f"{inst.name}.{v.name}"] = kind
        if outputs is None:
            return None, {inst.name: ("Real", "Integer", "Boolean") for inst in order}
        outputs = list(outputs)
        unknown = [n for n in outputs if n not in kinds]
        if unknown:
            raise ValueError(
                f"outputs: no output {', '.join(unknown)} in {self.system.name} "
                "(names are instance.variable, as the Result's columns)"
            )
        needed = set(outputs) | {f"{src}.{sv}" for src, sv, _, _ in self.system.connections}
        read = {
            inst.name: tuple({kinds[n] for n in needed if n in kinds and n.partition(".")[0] == inst.name})
            for inst in order
        }
        return [0] + [j for j, n in enumerate(names) if n in set(outputs)], read

    def run(
        self,
        parameters=None,
        stop_time=3.0,
        step=1e-4,
        start_time=0.0,
        progress=False,
        rates=None,
        skip_unchanged=True,
        outputs=None,
    ):
        """Simulates from start_time to stop_time at the base communication step `step`.
        rates: {instance: m} (step_rates; None = the default: our own controller at its sample
        period); skip_unchanged: leave out fmi2Set* calls that would set the values already set
        (module docstring). Both leave the results bit-identical to rates={}, skip_unchanged=False.
        Result.info gets the rates used, skip_unchanged and set_calls (fmi2Set* calls of the step
        loop per instance). outputs: the `instance.variable` columns to record (None: every output);
        an instance's outputs of one kind (Real, Integer, Boolean) that are neither recorded nor
        connected are then not read in the step loop (one fmi2Get* fewer per step), which changes
        no recorded value."""
        parameters = dict(parameters or {})
        n_steps = int(round((stop_time - start_time) / step))
        if n_steps < 1 or not math.isclose(n_steps * step, stop_time - start_time, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"the stop time {stop_time} is not a whole number of steps {step} from {start_time}")
        rates = self.step_rates(parameters, step, n_steps, rates)
        insts = self._instances()
        order = list(insts.values())
        try:
            # --- the buses and the connections
            r_off, i_off, names = {}, {}, []
            nr = ni = 0
            for inst in order:
                r_off[inst.name] = nr
                nr += len(inst.out_real)
            for inst in order:
                i_off[inst.name] = ni
                ni += len(inst.out_int) + len(inst.out_bool)
            # Both buses in one buffer, so that one copy records a step (steploop).
            n_r, n_i = max(nr, 1), max(ni, 1)
            buses = (ctypes.c_char * (8 * n_r + 4 * n_i))()
            rbus = (c_double * n_r).from_buffer(buses)
            ibus = (c_int * n_i).from_buffer(buses, 8 * n_r)
            rnp = np.ctypeslib.as_array(rbus)
            inp = np.ctypeslib.as_array(ibus)
            where = {}
            for inst in order:
                for j, v in enumerate(inst.out_real):
                    where[(inst.name, v.name)] = ("r", r_off[inst.name] + j)
                for j, v in enumerate(inst.out_int + inst.out_bool):
                    where[(inst.name, v.name)] = ("i", i_off[inst.name] + j)
            inputs = {inst.name: [] for inst in order}
            for src, sv, dst, dv in self.system.connections:
                if (src, sv) not in where:
                    raise SimulationError(src, f"has no output '{sv}' (connection to {dst}.{dv})")
                bus, idx = where[(src, sv)]
                var = insts[dst].model.variable(dv, dst)
                if var.causality != "input":
                    raise SimulationError(dst, f"'{dv}' is not an input (connection from {src}.{sv})")
                inputs[dst].append((var, bus, idx))
            for inst in order:
                inst.bind(rbus, ibus, r_off[inst.name], i_off[inst.name], inputs[inst.name])
            names = (
                ["time"]
                + [f"{i.name}.{v.name}" for i in order for v in i.out_real]
                + [f"{i.name}.{v.name}" for i in order for v in i.out_int + i.out_bool]
            )
            columns, output_kinds = self._recorded(order, names, outputs)

            # --- parameters by instance
            per_inst = {inst.name: {} for inst in order}
            skipped = []
            for key, value in parameters.items():
                inst, _, var = key.partition(".")
                if inst not in per_inst or not var:
                    raise SimulationError(
                        inst, f"unknown instance in parameter '{key}' (instances: {', '.join(per_inst)})"
                    )
                if inst in self.external:
                    model = insts[inst].model
                    if var not in model.variables:
                        log.warning(
                            "%s: the external FMU %s has no variable '%s'; parameter %s = %r skipped",
                            inst,
                            model.path.name,
                            var,
                            key,
                            value,
                        )
                        skipped.append(key)
                        continue
                    value = _external_value(self.system.instances[inst], model.variables[var], var, value)
                per_inst[inst][var] = value

            # --- initialization
            for inst in order:
                inst.setup(start_time, stop_time)
            for inst in order:
                for var, value in per_inst[inst.name].items():
                    inst.set_value(var, value)
            for inst in order:
                inst.enter_init()
            # Outputs at the start values of the inputs first, then Gauss-Seidel passes in the
            # step order (each instance reads the freshest outputs) until nothing changes.
            for inst in order:
                inst.get_outputs(start_time)
            prev = None
            for _ in range(10):
                for inst in order:
                    inst.set_inputs(rnp, inp, start_time)
                    inst.get_outputs(start_time)
                cur = (rnp.copy(), inp.copy())
                if (
                    prev is not None
                    and np.array_equal(prev[0], cur[0], equal_nan=True)
                    and np.array_equal(prev[1], cur[1])
                ):
                    break
                prev = cur
            else:
                raise SimulationError("system", "initialization did not converge in 10 passes (algebraic loop?)")
            for inst in order:
                inst.exit_init()
            for inst in order:
                inst.get_outputs(start_time)

            # --- the step loop (generated: steploop.py; each instance from FmuInstance.step_plan)
            records = (type(buses) * (n_steps + 1))()  # row k: the buses after step k
            records[0] = buses
            stepped = [
                inst.step_plan(rates[inst.name], step, output_kinds[inst.name])
                if inst.kind == "fmu"
                else Stepped(inst, rates[inst.name], c_double(rates[inst.name] * step))
                for inst in order
            ]
            period = math.lcm(*rates.values())
            writer = {("Real", r_off[i.name] + j): n for n, i in enumerate(order) for j in range(len(i.out_real))}
            writer.update(
                {
                    (kind, i_off[i.name] + j): n
                    for n, i in enumerate(order)
                    for j in range(len(i.out_int) + len(i.out_bool))
                    for kind in ("Integer", "Boolean")
                }
            )
            for plan in stepped:
                for g in plan.inputs:
                    g.writers = sorted({writer[(g.kind, src)] for src in g.sources})
            # The last step of an instance whose rate does not divide n_steps is shorter: its step
            # size changes at k_last (run_steps runs in segments between such changes).
            changes = {}
            for s in stepped:
                if n_steps % s.rate:
                    changes.setdefault(n_steps - n_steps % s.rate, []).append((s.h, (n_steps % s.rate) * step))
            segments = [*sorted(changes.items()), (n_steps, [])]
            skip = bool(skip_unchanged)
            run_steps = compile_loop(stepped, skip, period, common_names(start_time, step, buses, rbus, ibus, records))
            wall = _time.perf_counter()
            set_calls = run_steps(segments)
            wall = _time.perf_counter() - wall
            rows = np.frombuffer(records, np.dtype([("r", np.float64, (n_r,)), ("i", np.int32, (n_i,))]))
            data = np.empty((n_steps + 1, nr + ni + 1))
            data[:, 0] = start_time + np.arange(n_steps + 1) * step  # start_time + k * step, as t in the loop
            data[:, 1 : nr + 1] = rows["r"][:, :nr]
            data[:, nr + 1 :] = rows["i"][:, :ni]
            del rows, records
            if columns is not None:
                data, names = data[:, columns], [names[j] for j in columns]
            params = {}
            for inst in order:
                if inst.kind == "fmu":
                    for v in inst.model.md.modelVariables:
                        if v.causality in ("parameter", "calculatedParameter") and v.type != "String":
                            params[f"{inst.name}.{v.name}"] = inst.get_value(v.name)
            set_calls = {inst.name: set_calls.get(inst.name, 0) for inst in order}
            info = dict(
                system=self.system.name,
                actuation=self.system.actuation,
                step=step,
                rates=rates,
                skip_unchanged=skip,
                set_calls=set_calls,
                start_time=start_time,
                stop_time=stop_time,
                wall_time=wall,
                real_time_factor=(stop_time - start_time) / wall if wall > 0 else math.inf,
                parameters=params,
                overrides=parameters,
                skipped_parameters=skipped,
                external={k: str(v) for k, v in self.external.items()},
            )
            for inst in order:
                inst.terminate()
            return Result(names, data, info)
        finally:
            for inst in order:
                inst.free()


def simulate_case(
    case: Case | str,
    overrides=None,
    stop_time=3.0,
    step=1e-4,
    fmu_dir=None,
    components=None,
    runner=None,
    controller=None,
    rates=None,
    skip_unchanged=True,
    outputs=None,
):
    """Runs a case of system.CASES; overrides ({'inst.var': value}) win over the case's parameters.
    controller: path of an external controller FMU replacing ShiftController.fmu (Runner);
    rates, skip_unchanged, outputs: Runner.run."""
    case = CASES[case] if isinstance(case, str) else case
    params = case_parameters(case)
    params.update(overrides or {})
    if components:  # a Python stand-in takes no FMU parameters
        for inst in components:
            params = {k: v for k, v in params.items() if not k.startswith(inst + ".")}
    own = runner is None
    runner = runner or Runner(case.system, fmu_dir=fmu_dir, components=components, controller=controller)
    try:
        res = runner.run(
            params, stop_time=stop_time, step=step, rates=rates, skip_unchanged=skip_unchanged, outputs=outputs
        )
    finally:
        if own:
            runner.close()
    res.info["case"] = case.name
    return res


class _PooledFmuInstance(FmuInstance):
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


class ReusingRunner(Runner):
    """A Runner that creates its FMU instances once and re-runs them after fmi2Reset (fmpy unloads
    the shared library at fmi2FreeInstance, so a fresh instance per run reloads it). Each run sets
    its own parameters on top of the start values fmi2Reset restored, so a run does not depend on
    the runs before it: tests/python/test_sweep.py checks, bit for bit, that run B after run A
    equals run B on fresh instances. Not thread-safe: one ReusingRunner per process or thread
    (the sweep workers keep one per system in a module-level cache, dct/sweep.py)."""

    def __init__(self, *args, **kwargs):
        self._pool = {}
        self.instances_created = 0
        super().__init__(*args, **kwargs)

    def _instances(self):
        out = {}
        for inst in self.system.instances:
            if inst in self.components:  # Python stand-ins are cheap: a new one each run
                out[inst] = self.components[inst].new_instance(inst)
                continue
            pooled = self._pool.get(inst)
            if pooled is None or pooled.broken:
                if pooled is not None:
                    pooled.release()
                pooled = self._pool[inst] = _PooledFmuInstance(
                    inst, self.models[self._model_key[inst]], self.logging_on
                )
                self.instances_created += 1
            out[inst] = pooled
        return out

    def close(self):
        for pooled in self._pool.values():
            pooled.release()
        self._pool = {}
        super().close()
