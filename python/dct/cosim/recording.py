"""What a run records: the Result (a column per `instance.variable`), the columns a run's
`outputs` ask for, the result table from the step loop's records, and the parameter values the
instances ended with."""

from __future__ import annotations

import pathlib

import numpy as np

from .wiring import Buses

ALL_KINDS = ("Real", "Integer", "Boolean")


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


def recorded(system, order, names, outputs):
    """(result columns or None for all, {instance: output kinds the step loop reads}) for
    Runner.run's `outputs`: a kind is read when one of its outputs is recorded or connected."""
    kinds = {}
    for inst in order:
        for kind, group in (("Real", inst.out_real), ("Integer", inst.out_int), ("Boolean", inst.out_bool)):
            for v in group:
                kinds[f"{inst.name}.{v.name}"] = kind
    if outputs is None:
        return None, {inst.name: ALL_KINDS for inst in order}
    outputs = list(outputs)
    unknown = [n for n in outputs if n not in kinds]
    if unknown:
        raise ValueError(
            f"outputs: no output {', '.join(unknown)} in {system.name} "
            "(names are instance.variable, as the Result's columns)"
        )
    needed = set(outputs) | {f"{src}.{sv}" for src, sv, _, _ in system.connections}
    read = {
        inst.name: tuple({kinds[n] for n in needed if n in kinds and n.partition(".")[0] == inst.name})
        for inst in order
    }
    return [0] + [j for j, n in enumerate(names) if n in set(outputs)], read


def result_table(records, buses: Buses, n_steps, start_time, step):
    """The records of the step loop (row k: a copy of both buses after step k) as one float
    array: time, then the Real outputs, then the Integer/Boolean outputs (the columns of
    buses.names)."""
    nr, ni = buses.nr, buses.ni
    rows = np.frombuffer(records, np.dtype([("r", np.float64, (buses.n_r,)), ("i", np.int32, (buses.n_i,))]))
    data = np.empty((n_steps + 1, nr + ni + 1))
    data[:, 0] = start_time + np.arange(n_steps + 1) * step  # start_time + k * step, as t in the loop
    data[:, 1 : nr + 1] = rows["r"][:, :nr]
    data[:, nr + 1 :] = rows["i"][:, :ni]
    return data


def parameter_values(order):
    """{instance.variable: value} of every non-String parameter of the FMU instances, read back
    from the instances at the end of a run."""
    params = {}
    for inst in order:
        if inst.kind == "fmu":
            for v in inst.model.md.modelVariables:
                if v.causality in ("parameter", "calculatedParameter") and v.type != "String":
                    params[f"{inst.name}.{v.name}"] = inst.get_value(v.name)
    return params
