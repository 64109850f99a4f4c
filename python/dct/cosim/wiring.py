"""The buses and the connections of a run (runner.py docstring, "Per-step loop").

All Real outputs of all instances live in one contiguous buffer (the Real bus), all
Integer/Boolean outputs in another, both in one allocation (Reals first), so that one copy of it
records a step. Each instance's outputs take a slice of its bus, in instance order and, inside an
instance, in modelDescription order (instances.output_variables); a connection makes an input
read the bus index of its source output.
"""

from __future__ import annotations

import ctypes
from ctypes import c_double, c_int
from dataclasses import dataclass

import numpy as np

from .instances import SimulationError


@dataclass
class Buses:
    """The two buses of a run and where each instance's outputs sit on them."""

    r_off: dict  # instance name -> its first index on the Real bus
    i_off: dict  # instance name -> its first index on the Integer/Boolean bus
    nr: int  # Real outputs in all
    ni: int  # Integer and Boolean outputs in all
    n_r: int  # the Real bus's length (at least 1)
    n_i: int  # the Integer/Boolean bus's length (at least 1)
    buffer: ctypes.Array  # both buses, one allocation: what a result row copies
    rbus: ctypes.Array  # the Real bus (c_double), a view of buffer
    ibus: ctypes.Array  # the Integer/Boolean bus (c_int), a view of buffer after the Reals
    rnp: np.ndarray  # rbus as a numpy array
    inp: np.ndarray  # ibus as a numpy array
    names: list  # "time", then every output as instance.variable, in bus order (Reals first)


def allocate(order) -> Buses:
    """The buses for the instances `order` (their outputs' slices, in that order)."""
    r_off, i_off = {}, {}
    nr = ni = 0
    for inst in order:
        r_off[inst.name] = nr
        nr += len(inst.out_real)
    for inst in order:
        i_off[inst.name] = ni
        ni += len(inst.out_int) + len(inst.out_bool)
    # Both buses in one buffer, so that one copy records a step (steploop).
    n_r, n_i = max(nr, 1), max(ni, 1)
    buffer = (ctypes.c_char * (8 * n_r + 4 * n_i))()
    rbus = (c_double * n_r).from_buffer(buffer)
    ibus = (c_int * n_i).from_buffer(buffer, 8 * n_r)
    names = (
        ["time"]
        + [f"{i.name}.{v.name}" for i in order for v in i.out_real]
        + [f"{i.name}.{v.name}" for i in order for v in i.out_int + i.out_bool]
    )
    return Buses(
        r_off,
        i_off,
        nr,
        ni,
        n_r,
        n_i,
        buffer,
        rbus,
        ibus,
        np.ctypeslib.as_array(rbus),
        np.ctypeslib.as_array(ibus),
        names,
    )


def connect(order, insts, connections, buses: Buses) -> dict:
    """{instance name: [(input variable, 'r'|'i', bus index)]}: what each input reads, from the
    system's connections (src, src variable, dst, dst variable). Raises SimulationError for a
    source that is not an output or a destination that is not an input."""
    where = {}
    for inst in order:
        for j, v in enumerate(inst.out_real):
            where[(inst.name, v.name)] = ("r", buses.r_off[inst.name] + j)
        for j, v in enumerate(inst.out_int + inst.out_bool):
            where[(inst.name, v.name)] = ("i", buses.i_off[inst.name] + j)
    inputs = {inst.name: [] for inst in order}
    for src, sv, dst, dv in connections:
        if (src, sv) not in where:
            raise SimulationError(src, f"has no output '{sv}' (connection to {dst}.{dv})")
        bus, idx = where[(src, sv)]
        var = insts[dst].model.variable(dv, dst)
        if var.causality != "input":
            raise SimulationError(dst, f"'{dv}' is not an input (connection from {src}.{sv})")
        inputs[dst].append((var, bus, idx))
    return inputs


def wire(order, insts, connections) -> Buses:
    """Allocates the buses, checks the connections and binds every instance to its outputs' slices
    and its inputs' sources (FmuInstance.bind)."""
    buses = allocate(order)
    inputs = connect(order, insts, connections, buses)
    for inst in order:
        inst.bind(buses.rbus, buses.ibus, buses.r_off[inst.name], buses.i_off[inst.name], inputs[inst.name])
    return buses


def assign_writers(stepped, order, buses: Buses):
    """Sets each input group's `writers` (steploop.InputGroup): the positions in `order` of the
    instances whose outputs it reads."""
    writer = {("Real", buses.r_off[i.name] + j): n for n, i in enumerate(order) for j in range(len(i.out_real))}
    writer.update(
        {
            (kind, buses.i_off[i.name] + j): n
            for n, i in enumerate(order)
            for j in range(len(i.out_int) + len(i.out_bool))
            for kind in ("Integer", "Boolean")
        }
    )
    for plan in stepped:
        for g in plan.inputs:
            g.writers = sorted({writer[(g.kind, src)] for src in g.sources})
