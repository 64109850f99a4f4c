"""The runner's step loop, generated for one run as straight-line Python (runner.Runner.run).

Why generated: at 1e-4 s the loop runs 30 000 times, and around its ~14 ctypes calls per step
every attribute lookup, tuple unpacking and inner loop of a generic loop costs. The generated
function has each instance's calls written out with its buffers as local variables, the way
`collections.namedtuple` and `dataclasses` generate their methods; its text is kept (`source`)
and registered with linecache, so a traceback shows it. Measured (callgrind, instructions per
step of the whole process, FMUs included, `balanced` steady phase): in the plain scheme 164k
against 183k for the same loop written generically over per-instance tuples; in the default
scheme (multi-rate controller, skipped sets) both ≈ 118k–120k, within the run-to-run scatter,
because there the ctypes calls themselves dominate (≈ 5k instructions each: libffi and argument
conversion, whatever the loop around them). In wall time it does pay in the default scheme too:
a generic loop over per-instance tuples tried later (one `for` over the instances, the inputs'
last values and call counts in small lists) took 0.69–0.75 s against 0.57–0.59 s for the
`balanced` case at 1e-4 s, alternating in one session (1.2×), so the generated loop was kept.

What it does, per base step k (runner.py docstring: Gauss-Seidel order, multi-rate, skipped sets):

    t = start_time + k * step
    for each instance due at k (k % rate == 0), in order:
        for each input kind: gather the values from the bus; unless skipped as unchanged,
                             store them in the set buffer and fmi2Set* them
        fmi2DoStep(t, rate * step); for each output kind: fmi2Get* into the bus
    records[k + 1] = buses (one copy of the buffer that holds both buses)
"""

from __future__ import annotations

import linecache
from dataclasses import dataclass, field


@dataclass
class InputGroup:
    """The inputs of one kind of one instance: one fmi2Set* call."""

    kind: str             # "Real" | "Integer" | "Boolean"
    set: object           # the raw fmi2Set* function
    vr: object            # ctypes array of value references
    n: object             # c_size_t count
    values: object        # what the call passes: a buffer, or a pointer into the bus (one Real/Integer input)
    sources: list         # bus index of each input
    view: object = None   # what the gathered values are stored into (the buffer as int64 bits for Reals); None: nothing to store


@dataclass
class Stepped:
    """One instance in the step loop."""

    inst: object                                  # FmuInstance (fail() reports errors) or a Python stand-in
    rate: int                                     # stepped every `rate` base steps
    h: object                                     # c_double: its communication step (shortened for a last partial step)
    c: object = None                              # fmi2Component (c_void_p); None for a Python stand-in
    do_step: object = None
    inputs: list = field(default_factory=list)    # InputGroup
    outputs: list = field(default_factory=list)   # (kind, fmi2Get*, vr, n, pointer into the bus)


def generate(stepped, skip_unchanged, period):
    """(source, namespace) of `run_steps(segments)` for the instances `stepped` in Gauss-Seidel
    order. segments: [(k_end, [(c_double, new value), ...])]: run the steps up to k_end, then set
    those step sizes (the shorter last step of a multi-rate instance). It returns the fmi2Set*
    calls made per instance name."""
    ns, bind, body, groups = {}, [], [], []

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
        if s.c is None:  # a Python stand-in: its own methods (runner.FmuInstance's interface)
            py = local(f"py{i}", s.inst)
            body += [f"{ind}{py}.set_inputs(rnp, inp, t)", f"{ind}{py}.do_step(t, {h}.value)",
                     f"{ind}{py}.get_outputs(t + {h}.value)"]
            continue
        c, fail, do = local(f"c{i}", s.c), local(f"fail{i}", s.inst.fail), local(f"do{i}", s.do_step)
        for j, g in enumerate(s.inputs):
            name = f"{i}_{j}"
            groups.append((name, s.inst.name))
            f, vr, n, val = (local(f"{p}{name}", o) for p, o in
                             (("set", g.set), ("vr", g.vr), ("n", g.n), ("val", g.values)))
            bus = "rbits" if g.kind == "Real" else "ibus"
            items = [f"{bus}[{src}]" for src in g.sources]
            inner = ind
            if skip_unchanged or g.view is not None:
                body.append(f"{ind}v = " + (items[0] if len(items) == 1 else f"({', '.join(items)})"))
            if skip_unchanged:
                body += [f"{ind}if v != last{name}:", f"{ind}    last{name} = v"]
                inner += "    "
            if g.view is not None:
                view = local(f"view{name}", g.view)
                one = len(items) == 1
                for idx in range(len(items)):
                    item = "v" if one else f"v[{idx}]"
                    body.append(f"{inner}{view}[{idx}] = " + (f"1 if {item} else 0" if g.kind == "Boolean" else item))
            body += [f"{inner}calls{name} += 1",
                     f"{inner}st = {f}({c}, {vr}, {n}, {val})",
                     f"{inner}if st > 1:",
                     f"{inner}    {fail}('fmi2Set{g.kind} (inputs)', st, t)"]
        body += [f"{ind}st = {do}({c}, tc, {h}, c_true)",
                 f"{ind}if st > 1:",
                 f"{ind}    {fail}(f'fmi2DoStep({{t:.6g}}, {{{h}.value:g}})', st, t)"]
        for j, (kind, f, vr, n, p) in enumerate(s.outputs):
            name = f"{i}_{j}"
            f, vr, n, p = (local(f"{q}{name}", o) for q, o in (("get", f), ("ovr", vr), ("on", n), ("out", p)))
            body += [f"{ind}st = {f}({c}, {vr}, {n}, {p})",
                     f"{ind}if st > 1:",
                     f"{ind}    {fail}('fmi2Get{kind} (outputs)', st, t + {h}.value)"]
    common = ["start_time", "step", "tc", "c_true", "rbits", "ibus", "rnp", "inp", "records", "buses"]
    lines = ["def run_steps(NS, segments):"]
    lines += [f"    {name} = NS[{name!r}]" for name in common] + bind
    lines += [f"    last{name} = None" for name, _ in groups] + [f"    calls{name} = 0" for name, _ in groups]
    lines += ["    k0 = 0",
              "    for k1, changes in segments:",
              "        for k in range(k0, k1):",
              "            t = start_time + k * step",
              "            tc.value = t"]
    if period > 1:
        lines.append(f"            phase = k % {period}")
    lines += body
    lines += ["            records[k + 1] = buses",
              "        for hc, value in changes:",
              "            hc.value = value",
              "        k0 = k1",
              "    calls = {}"]
    lines += [f"    calls[{inst!r}] = calls.get({inst!r}, 0) + calls{name}" for name, inst in groups]
    lines.append("    return calls")
    return "\n".join(lines) + "\n", ns


def compile_loop(stepped, skip_unchanged, period, common):
    """The generated run_steps bound to its namespace (plus `common`: start_time, step, tc,
    c_true, the buses and their views, `records`: a ctypes array of copies of `buses`, the one
    buffer holding both), and its source."""
    source, ns = generate(stepped, skip_unchanged, period)
    ns.update(common)
    filename = f"<dct.steploop run_steps {id(ns):x}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)  # for tracebacks
    code = compile(source, filename, "exec")
    scope = {}
    exec(code, scope)  # noqa: S102 (our own generated text, see generate())
    run_steps = scope["run_steps"]

    def run(segments):
        return run_steps(ns, segments)

    run.source = source
    return run
