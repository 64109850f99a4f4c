"""The runner's step loop, generated for one run as straight-line Python (runner.Runner.run).

Why generated: at 1e-4 s the loop runs 30 000 times, and around its ~14 ctypes calls per step
every attribute lookup, tuple unpacking and inner loop of a generic loop costs. The generated
function has each instance's calls written out with its buffers as local variables, the way
`collections.namedtuple` and `dataclasses` generate their methods; its text is kept (`source`)
and registered with linecache, so a traceback shows it. A generic loop over per-instance tuples
(one `for` over the instances, the inputs' last values and call counts in small lists) took
more wall time, in the plain and in the default scheme (docs/PERFORMANCE.md has the figures), so
the generated loop was kept.

What it does, per base step k (runner.py docstring: Gauss-Seidel order, multi-rate, skipped sets):

    t = start_time + k * step
    for each instance due at k (k % rate == 0), in order:
        for each input kind: unless no writer of these inputs was stepped since the last check
                             (check_period), gather the values from the bus; unless skipped as
                             unchanged, store them in the set buffer and fmi2Set* them
        fmi2DoStep(t, rate * step); for each output kind: fmi2Get* into the bus
    rows[(k + 1) * size : (k + 2) * size] = bus (one copy of the buffer that holds both buses)

Arguments: ctypes passes a ctypes object (c_void_p, an array, c_size_t) by building a new
argument object for it in every call (its `paramfunc`), but passes an argument object it is
given (what `byref()` and `c_void_p/c_size_t/c_double.from_param(value)` return) as it is. So
every argument but t is built once per run: the component and the counts with from_param, the
value references, buffers and bus slices with byref (which keeps its array alive), h with
from_param again whenever it changes; t is one c_double set per step (cheaper than rebuilding an
argument for it per step) and fmi2Boolean true a plain 1 (a Python int is passed as a C int). A
Python float cannot be passed without argtypes ("Don't know how to convert parameter"), and
argtypes would call a from_param per argument per call. The FMI functions stay CDLL functions,
which release the GIL during the call (a Dask sweep may run threads).

Copies and gathers: a result row is written by one memoryview slice assignment of the buffer that
holds both buses (not ctypes' item assignment of a whole array); several inputs of one kind are
read from the buses with one struct unpack and stored into their set buffer with one pack_into;
and the unchanged-set check of an input group runs only at the steps where one of its writers may
have changed it (check_period). What remains per step is the ctypes calls themselves: ctypes
prepares the libffi call per call, whatever the argument objects. scripts/bench_loop measures the
loop (instructions per base step with --callgrind).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import linecache
import math
import struct
from ctypes import c_double, c_int64, c_size_t, c_void_p
from dataclasses import dataclass, field

import numpy as np


def pointer_arg(pointer):
    """A c_void_p's value as a ready-made ctypes argument (docstring: "Arguments")."""
    return c_void_p.from_param(pointer.value)


def size_arg(n):
    """A size_t count as a ready-made ctypes argument."""
    return c_size_t.from_param(n)


@dataclass
class InputGroup:
    """The inputs of one kind of one instance: one fmi2Set* call."""

    kind: str  # "Real" | "Integer" | "Boolean"
    set: object  # the raw fmi2Set* function
    vr: object  # value references (argument: byref of a c_uint array)
    n: object  # count (argument: size_arg)
    values: object  # what the call passes: byref of the set buffer, or of the bus entry (one Real/Integer input)
    sources: list  # bus index of each input (rbits for Reals, ibus otherwise)
    offsets: list  # byte offset of each input in the buffer holding both buses
    view: object = (
        None  # the set buffer the gathered values are stored into (int64 bits for Reals); None: nothing to store
    )
    writers: list = field(default_factory=list)  # positions in the step order of the instances whose outputs it reads


@dataclass
class Stepped:
    """One instance in the step loop."""

    inst: object  # FmuInstance (fail() reports errors) or a Python stand-in
    rate: int  # stepped every `rate` base steps
    h: object  # c_double: its communication step (shortened for a last partial step)
    c: object = None  # fmi2Component (argument: pointer_arg); None for a Python stand-in
    do_step: object = None
    inputs: list = field(default_factory=list)  # InputGroup
    outputs: list = field(default_factory=list)  # (kind, fmi2Get*, vr, n, byref of its slice of the bus)


def check_period(position, rate, writers, rates):
    """Every how many base steps the unchanged-set check of an input group must run, for the
    instance at `position` in the step order, stepped every `rate` steps, whose inputs are the
    outputs of the instances at `writers` (stepped every rates[w] steps); `rate` when it must run
    at every step of its instance. A bus entry changes only in its writer's turn (its fmi2Get*),
    so a check can only find a change when a writer was stepped since the previous check. When
    every writer precedes the instance in the order and m = gcd(their rates) is a multiple of
    `rate`, they are stepped only at steps k with k % m == 0 (k = 0 included), before the check of
    step k, and the checks at the other steps would compare equal: they are left out. Otherwise
    (a writer after it, itself, a rate not a multiple) every check runs."""
    if not writers or any(w >= position for w in writers):
        return rate
    m = math.gcd(*(rates[w] for w in writers))
    return m if m % rate == 0 else rate


def _gather(offsets, code):
    """struct functions reading the values at the byte `offsets` from the buses in one call (in
    increasing offset order, each distinct offset once) and the order they come in."""
    distinct = sorted(set(offsets))
    fmt, pos = "=", 0
    for off in distinct:
        fmt += f"{off - pos}x{code}" if off > pos else code
        pos = off + struct.calcsize("=" + code)
    return struct.Struct(fmt).unpack_from, distinct


def generate(stepped, skip_unchanged, period):
    """(source, namespace) of `run_steps(segments)` for the instances `stepped` in Gauss-Seidel
    order. Long on purpose: it writes the one generated loop top to bottom, in the order the lines
    of that loop come, so the template reads as the code it makes.
    segments: [(k_end, [(c_double, new value), ...])]: run the steps up to k_end, then set
    those step sizes (the shorter last step of a multi-rate instance). It returns the fmi2Set*
    calls made per instance name."""
    ns, bind, body, groups, rebind = {}, [], [], [], []
    rates = [s.rate for s in stepped]

    def local(name, obj):
        ns[name] = obj
        bind.append(f"    {name} = NS[{name!r}]")
        return name

    for i, s in enumerate(stepped):
        ind = " " * 12
        body.append(f"{ind}# {s.inst.name}" + (f": every {s.rate} steps" if s.rate > 1 else ""))
        if s.rate > 1:
            body.append(f"{ind}if not phase:" if s.rate == period else f"{ind}if not phase % {s.rate}:")
            ind += "    "
        h = local(f"h{i}", s.h)
        if s.c is None:  # a Python stand-in: its own methods (instances.FmuInstance's interface)
            py = local(f"py{i}", s.inst)
            body += [
                f"{ind}{py}.set_inputs(rnp, inp, t)",
                f"{ind}{py}.do_step(t, {h}.value)",
                f"{ind}{py}.get_outputs(t + {h}.value)",
            ]
            continue
        c, fail, do = local(f"c{i}", s.c), local(f"fail{i}", s.inst.fail), local(f"do{i}", s.do_step)
        ha = f"ha{i}"  # h as a ready-made argument, rebuilt when h changes
        rebind.append(f"{ha} = double_arg({h}.value)")
        for j, g in enumerate(s.inputs):
            name = f"{i}_{j}"
            groups.append((name, s.inst.name))
            f, vr, n, val = (
                local(f"{p}{name}", o) for p, o in (("set", g.set), ("vr", g.vr), ("n", g.n), ("val", g.values))
            )
            gind = ind
            every = check_period(i, s.rate, g.writers, rates) if skip_unchanged else s.rate
            if every != s.rate:
                body.append(f"{ind}if not phase:" if every == period else f"{ind}if not phase % {every}:")
                gind += "    "
            inner = gind
            one = len(g.sources) == 1
            if one:  # one value: read it from the bus (rbits: the Real bus as int64 bits)
                item = f"{'rbits' if g.kind == 'Real' else 'ibus'}[{g.sources[0]}]"
                items = ["v"]
                if skip_unchanged or g.view is not None:
                    body.append(f"{gind}v = {item}")
            else:  # several: one struct unpack of the buses
                unpack, distinct = _gather(g.offsets, "q" if g.kind == "Real" else "i")
                items = [f"v[{distinct.index(off)}]" for off in g.offsets]
                body.append(f"{gind}v = {local(f'gather{name}', unpack)}(bus)")
            if skip_unchanged:
                body += [f"{gind}if v != last{name}:", f"{gind}    last{name} = v"]
                inner += "    "
            if g.view is not None:
                if g.kind == "Boolean":
                    items = [f"1 if {item} else 0" for item in items]
                if one:
                    body.append(f"{inner}{local(f'view{name}', g.view)}[0] = {items[0]}")
                else:
                    pack = struct.Struct("=" + ("q" if g.kind == "Real" else "i") * len(items)).pack_into
                    body.append(
                        f"{inner}{local(f'store{name}', pack)}({local(f'view{name}', g.view)}, 0, "
                        + ", ".join(f"({x})" if " " in x else x for x in items)
                        + ")"
                    )
            body += [
                f"{inner}calls{name} += 1",
                f"{inner}st = {f}({c}, {vr}, {n}, {val})",
                f"{inner}if st > 1:",
                f"{inner}    {fail}('fmi2Set{g.kind} (inputs)', st, t)",
            ]
        body += [
            f"{ind}st = {do}({c}, tc, {ha}, 1)",
            f"{ind}if st > 1:",
            f"{ind}    {fail}(f'fmi2DoStep({{t:.6g}}, {{{h}.value:g}})', st, t)",
        ]
        for j, (kind, f, vr, n, p) in enumerate(s.outputs):
            name = f"{i}_{j}"
            f, vr, n, p = (local(f"{q}{name}", o) for q, o in (("get", f), ("ovr", vr), ("on", n), ("out", p)))
            body += [
                f"{ind}st = {f}({c}, {vr}, {n}, {p})",
                f"{ind}if st > 1:",
                f"{ind}    {fail}('fmi2Get{kind} (outputs)', st, t + {h}.value)",
            ]
    common = ["start_time", "step", "tc", "double_arg", "rbits", "ibus", "bus", "rnp", "inp", "rows", "row_size"]
    lines = ["def run_steps(NS, segments):"]
    lines += [f"    {name} = NS[{name!r}]" for name in common] + bind
    lines += [f"    last{name} = None" for name, _ in groups] + [f"    calls{name} = 0" for name, _ in groups]
    lines += [f"    {line}" for line in rebind]
    lines += [
        "    k0 = 0",
        "    a = row_size   # rows[a:b]: row k + 1",
        "    for k1, changes in segments:",
        "        for k in range(k0, k1):",
        "            t = start_time + k * step",
        "            tc.value = t",
    ]
    if period > 1:
        lines.append(f"            phase = k % {period}")
    lines += body
    lines += [
        "            b = a + row_size",
        "            rows[a:b] = bus",
        "            a = b",
        "        for hc, value in changes:",
        "            hc.value = value",
    ]
    lines += [f"        {line}" for line in rebind]
    lines += ["        k0 = k1", "    calls = {}"]
    lines += [f"    calls[{inst!r}] = calls.get({inst!r}, 0) + calls{name}" for name, inst in groups]
    lines.append("    return calls")
    return "\n".join(lines) + "\n", ns


def common_names(start_time, step, buses, rbus, ibus, records):
    """The names every generated loop reads (`common` in generate): `buses` is the one ctypes
    buffer holding the Real bus `rbus` (c_double array at offset 0) and the Integer/Boolean bus
    `ibus` (c_int array after it); `records` an array of copies of it, row k + 1 written after
    step k (row 0 is the caller's)."""
    return dict(
        start_time=start_time,
        step=step,
        tc=c_double(),
        double_arg=c_double.from_param,
        rbits=(c_int64 * len(rbus)).from_buffer(rbus),
        ibus=ibus,
        bus=memoryview(buses).cast("B"),
        rnp=np.ctypeslib.as_array(rbus),
        inp=np.ctypeslib.as_array(ibus),
        rows=memoryview(records).cast("B"),
        row_size=ctypes.sizeof(buses),
    )


@functools.lru_cache(maxsize=64)
def _compiled(source):
    """run_steps compiled from `source`, registered with linecache (for tracebacks) under a name
    made from the text itself. A run of the same system and scheme generates the same text (the
    buffers are in the namespace, not in the text), so a worker that runs thousands of points
    compiles a handful of loops and keeps a handful of linecache entries (a name per run would
    keep every run's text in linecache for the life of the process)."""
    filename = f"<dct.cosim.steploop run_steps {hashlib.sha1(source.encode()).hexdigest()[:12]}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    scope = {}
    exec(compile(source, filename, "exec"), scope)
    return scope["run_steps"]


def compile_loop(stepped, skip_unchanged, period, common):
    """The generated run_steps bound to its namespace (plus `common`: common_names()), and its
    source."""
    source, ns = generate(stepped, skip_unchanged, period)
    ns.update(common)
    run_steps = _compiled(source)

    def run(segments):
        return run_steps(ns, segments)

    run.source = source
    return run
