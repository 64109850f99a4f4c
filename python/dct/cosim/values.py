"""Values as users give them: enumeration items by name, booleans as words, the `--set` items of
the command line, and enumeration item names for a plain Integer of an external FMU (translated
with our own modelDescription/<Model>.xml). The `--rate` items are rates.py's."""

from __future__ import annotations

import numpy as np
from fmpy import read_model_description

from ..system.definition import own_model_description

_OWN_ENUMS = {}


def external_value(model, variable, name, value):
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


def parse_set(items):
    """['inst.var=value', ...] -> {'inst.var': 'value'}."""
    out = {}
    for item in items or []:
        if "=" not in item or "." not in item.split("=", 1)[0]:
            raise ValueError(f"--set expects instance.variable=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out
