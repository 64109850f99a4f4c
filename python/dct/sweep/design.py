"""A sweep's parameters and designs (sweep.py docstring, "Keys and resume", "Designs"): the
settable variables of a system's FMUs and the canonical form of a value for each
(ParameterSpace), and the designs that make the points: full factorial, explicit points (the
value lists zipped or a CSV file) and seeded Monte Carlo."""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..system.definition import CASES, SYSTEMS, case_parameters, did_you_mean, fmu_path
from .fmustore import FmuShipment

SIGNIFICANT_DIGITS = 12


class ParameterSpace:
    """The settable variables of a system's FMUs (parameters and input start values), read from the
    FMU files' model descriptions, and the canonical form of a value for each."""

    def __init__(self, system: str, fmu_dir=None):
        from fmpy import read_model_description

        self.system = SYSTEMS[system]
        self.files = {model: fmu_path(model, fmu_dir) for model in set(self.system.instances.values())}
        self.variables = {}
        for inst, model in self.system.instances.items():
            if not self.files[model].is_file():
                raise FileNotFoundError(
                    f"{self.files[model]} does not exist (build it: cargo run --release --bin package)"
                )
            md = read_model_description(str(self.files[model]))
            for v in md.modelVariables:
                if v.causality in ("parameter", "input"):
                    self.variables[f"{inst}.{v.name}"] = v

    def shipment(self) -> FmuShipment:
        """The FMU files' bytes and SHA-256, read once (what a sweep hashes and ships)."""
        if not hasattr(self, "_shipment"):
            self._shipment = FmuShipment.read(self.files)
        return self._shipment

    def fmu_digest(self) -> str:
        return self.shipment().fmus.digest

    def variable(self, name):
        try:
            return self.variables[name]
        except KeyError:
            inst, _, var = name.partition(".")
            if inst not in self.system.instances:
                known = self.system.instances
                raise KeyError(
                    f"'{name}': no instance '{inst}' in {self.system.name} (instances: "
                    f"{', '.join(known)}){did_you_mean(inst, known)}"
                ) from None
            own = [n.partition(".")[2] for n in self.variables if n.partition(".")[0] == inst]
            raise KeyError(
                f"'{name}' is not a parameter or input of {inst} ({self.system.instances[inst]})"
                f"{did_you_mean(var, own)}"
            ) from None

    def canonical(self, name, value):
        """The value as it is keyed and stored. Range checks are left to the FMU (a value outside
        [min, max] is a failed run, recorded like any other)."""
        from ..cosim.values import enum_value, parse_bool

        v = self.variable(name)
        if v.type == "Real":
            x = float(value)
            return float(f"{x:.{SIGNIFICANT_DIGITS}g}") if math.isfinite(x) else x
        if v.type == "Integer":
            return enum_value(v, value)
        if v.type == "Enumeration":
            number = enum_value(v, value)
            names = {int(i.value): i.name for i in v.declaredType.items}
            return names.get(number, number)  # an unknown number stays a number: the FMU rejects it
        if v.type == "Boolean":
            return parse_bool(value)
        return str(value)

    def numeric_nominal(self, name, case):
        """The value `name` has in `case` (its case parameter, else the FMU's start value)."""
        params = case_parameters(CASES[case])
        if name in params:
            return float(params[name])
        return float(self.variable(name).start)


def _expand(name):
    """'a.x+b.x' (linked: one axis, the same value for both) -> ['a.x', 'b.x']."""
    return [n.strip() for n in name.split("+") if n.strip()]


def design_grid(axes: dict) -> list[dict]:
    """Full factorial: {name: [values]} -> every combination (the last axis varies fastest)."""
    names = list(axes)
    return [
        {n: v for name, v in zip(names, combo) for n in _expand(name)}
        for combo in itertools.product(*(axes[n] for n in names))
    ]


def design_list(axes: dict) -> list[dict]:
    """Explicit points: the value lists zipped (all the same length)."""
    lengths = {len(v) for v in axes.values()}
    if len(lengths) > 1:
        raise ValueError(f"a list design needs value lists of one length, got {sorted(lengths)}")
    names = list(axes)
    return [{n: v for name, v in zip(names, row) for n in _expand(name)} for row in zip(*(axes[n] for n in names))]


def design_monte_carlo(distributions: dict, samples: int, seed: int) -> list[dict]:
    """Seeded Monte Carlo: {name: ("uniform", lo, hi) | ("normal", mean, sd)}; numpy's PCG64 with
    `seed`, one draw per axis per sample in axis order, so the same seed gives the same points."""
    rng = np.random.Generator(np.random.PCG64(seed))
    draws = {}
    for name, (kind, a, b) in distributions.items():
        if kind == "uniform":
            draws[name] = rng.uniform(a, b, samples)
        elif kind == "normal":
            draws[name] = rng.normal(a, b, samples)
        else:
            raise ValueError(f"{name}: unknown distribution '{kind}' (uniform, normal)")
    return [{n: float(draws[name][i]) for name in distributions for n in _expand(name)} for i in range(samples)]


def parse_axis(spec: str):
    """'a:b:n' -> n values from a to b (linspace); 'v1,v2,...' -> the list (numbers or enumeration
    item names); 'uniform:lo:hi' / 'normal:mean:sd' -> a Monte Carlo distribution."""
    parts = spec.split(":")
    if parts[0] in ("uniform", "normal"):
        if len(parts) != 3:
            raise ValueError(f"'{spec}': expected {parts[0]}:A:B")
        return (parts[0], float(parts[1]), float(parts[2]))
    if len(parts) == 3:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        if n < 1:
            raise ValueError(f"'{spec}': the count must be at least 1")
        return [float(x) for x in np.linspace(a, b, n)]
    if len(parts) != 1:
        raise ValueError(f"'{spec}': expected A:B:N, a comma-separated list, uniform:A:B or normal:MEAN:SD")
    return [s.strip() for s in spec.split(",") if s.strip()]


def read_points_csv(path) -> list[dict]:
    """A list design from a CSV file: the header names the parameters, each row is a point, a blank
    cell leaves that parameter at the case's value."""
    import csv

    with open(path, newline="") as f:
        return [
            {n: v for name, v in row.items() if v not in ("", None) for n in _expand(name)} for row in csv.DictReader(f)
        ]
