"""The generated step loop (python/dct/cosim/steploop.py) on its own, with Python functions in place of
the FMI calls: what it hands to each fmi2Set*, when it leaves a set out, and what it records,
against a reference computed here step by step from the writers' values.

* check_period never leaves out a check that could see a change (brute force over small orders
  and rates), and does leave some out (hydraulics behind a controller at rate 10).
* Gathers: several inputs read in one struct unpack, out of bus order and with a source read
  twice; Booleans passed as 0/1; a change of the sign bit alone (-0.0) or of a NaN payload is a
  change; an unchanged value is not set again.
* Each result row is the buses after its step.
"""

import ctypes
import itertools
import math
import struct
import sys
from ctypes import byref, c_double, c_int, c_uint
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.cosim.steploop import InputGroup, Stepped, check_period, common_names, compile_loop, size_arg  # noqa: E402


def _events(order_rates, k_end):
    """(k, position) of every step of every instance, in execution order."""
    return [(k, p) for k in range(k_end) for p, r in enumerate(order_rates) if k % r == 0]


@pytest.mark.parametrize("n_inst", [2, 3])
def test_check_period_never_leaves_out_a_check_that_could_see_a_change(n_inst):
    choices = [1, 2, 3, 5, 10]
    left_out = 0
    for rates in itertools.product(choices, repeat=n_inst):
        k_end = 2 * math.lcm(*rates) + 1
        events = _events(rates, k_end)
        for pos in range(n_inst):
            for size in (1, 2):
                for writers in itertools.combinations(range(n_inst), size):
                    m = check_period(pos, rates[pos], list(writers), list(rates))
                    assert m % rates[pos] == 0, "checks only at the instance's own steps"
                    previous = None  # index in events of the previous check
                    for e, (k, p) in enumerate(events):
                        if p != pos:
                            continue
                        wrote = previous is None or any(q in writers for _, q in events[previous + 1 : e])
                        if wrote:
                            assert k % m == 0, (rates, pos, writers, m, k)
                        if k % m == 0:
                            previous = e
                        else:
                            left_out += 1
    assert left_out > 0
    assert check_period(1, 1, [0], [10, 1, 1, 1]) == 10  # the hydraulics behind the controller at rate 10
    assert check_period(0, 10, [3], [10, 1, 1, 1]) == 10  # the controller reading the powertrain: every own step
    assert check_period(1, 1, [2], [1, 1, 10]) == 1  # a writer after the reader: every step


class _Inst:
    def __init__(self, name):
        self.name = name

    def fail(self, what, status, t):
        raise AssertionError(f"{self.name}: {what} returned {status} at {t}")


REAL_VALUES = [
    1.5,
    1.5,
    -0.0,
    0.0,
    0.0,
    float("nan"),
    struct.unpack("<d", struct.pack("<q", 0x7FF8000000000001))[0],
    2.25,
    2.25,
    -7.0,
]
INT_VALUES = [0, 2, 2, 1, 0, 0, 5, 1, 1, 0]


def _bits(x):
    return struct.unpack("<q", struct.pack("<d", x))[0]


@pytest.mark.parametrize("skip", [True, False])
def test_generated_loop_sets_gathers_and_records_what_the_writers_wrote(skip):
    """Long on purpose: one hand-built loop, then its checks step by step against what each writer
    wrote. Order: writer A (rate 3: 3 Reals, 3 ints on the buses), reader R (rate 1), writer B
    (rate 2: 1 Real) after it. R reads A's Reals out of bus order with one read twice (a gather,
    checked only at A's steps), B's Real alone (a pointer into the bus, checked every step since B
    comes after R) and three of A's ints as Booleans."""
    n_r, n_i, n_steps = 4, 3, 40
    buses = (ctypes.c_char * (8 * n_r + 4 * n_i))()
    rbus = (c_double * n_r).from_buffer(buses)
    ibus = (c_int * n_i).from_buffer(buses, 8 * n_r)
    records = (type(buses) * (n_steps + 1))()
    records[0] = buses
    writes = {"A": 0, "B": 0}

    def writer(name, reals, ints):
        def do_step(c, t, h, flag):
            j = writes[name]
            for idx in reals:
                rbus[idx] = REAL_VALUES[(j + idx) % len(REAL_VALUES)]
            for idx in ints:
                ibus[idx] = INT_VALUES[(j + idx) % len(INT_VALUES)]
            writes[name] += 1
            return 0

        return do_step

    sets = {"gather": [], "single": [], "bools": []}
    real_buf, bool_buf = (c_double * 4)(), (c_int * 3)()
    single_sources, gather_sources, bool_sources = [3], [2, 0, 2, 1], [1, 0, 2]

    def recorder(key, read):
        def set_fn(c, vr, n, values):
            sets[key].append(read())
            return 0

        return set_fn

    r_groups = [
        InputGroup(
            "Real",
            recorder("gather", lambda: tuple(_bits(x) for x in real_buf)),
            byref((c_uint * 4)()),
            size_arg(4),
            byref(real_buf),
            gather_sources,
            [8 * s for s in gather_sources],
            (ctypes.c_int64 * 4).from_buffer(real_buf),
            writers=[0],
        ),
        InputGroup(
            "Real",
            recorder("single", lambda: _bits(rbus[3])),
            byref((c_uint * 1)()),
            size_arg(1),
            byref(rbus, 8 * 3),
            single_sources,
            [24],
            None,
            writers=[2],
        ),
        InputGroup(
            "Boolean",
            recorder("bools", lambda: tuple(bool_buf)),
            byref((c_uint * 3)()),
            size_arg(3),
            byref(bool_buf),
            bool_sources,
            [8 * n_r + 4 * s for s in bool_sources],
            bool_buf,
            writers=[0],
        ),
    ]
    stepped = [
        Stepped(_Inst("A"), 3, c_double(3e-3), object(), writer("A", [0, 1, 2], [0, 1, 2])),
        Stepped(_Inst("R"), 1, c_double(1e-3), object(), lambda *a: 0, r_groups),
        Stepped(_Inst("B"), 2, c_double(2e-3), object(), writer("B", [3], [])),
    ]
    run = compile_loop(stepped, skip, 6, common_names(0.0, 1e-3, buses, rbus, ibus, records))
    # A's own steps, and with skip the checks of R's two groups that read A only
    assert run.source.count("if not phase % 3:") == (3 if skip else 1)
    calls = run([(n_steps, [])])

    # the reference: the buses as the writers leave them, replayed in the same order
    ref_r, ref_i = [0.0] * n_r, [0] * n_i
    expected = {"gather": [], "single": [], "bools": []}
    last = {}
    for k in range(n_steps):
        if k % 3 == 0:
            j = k // 3
            for idx in range(3):
                ref_r[idx] = REAL_VALUES[(j + idx) % len(REAL_VALUES)]
                ref_i[idx] = INT_VALUES[(j + idx) % len(INT_VALUES)]
        for key, value in (
            ("gather", tuple(_bits(ref_r[s]) for s in gather_sources)),
            ("single", _bits(ref_r[3])),
            ("bools", tuple(1 if ref_i[s] else 0 for s in bool_sources)),
        ):
            if not skip or last.get(key) != value:
                expected[key].append(value)
                last[key] = value
        if k % 2 == 0:
            ref_r[3] = REAL_VALUES[(k // 2 + 3) % len(REAL_VALUES)]
        row = records[k + 1]
        assert list(struct.unpack_from(f"<{n_r}q", row)) == [_bits(x) for x in ref_r], f"row {k + 1}"
        assert list(struct.unpack_from(f"<{n_i}i", row, 8 * n_r)) == ref_i, f"row {k + 1}"
    assert sets == expected
    assert calls == {"R": sum(len(v) for v in expected.values())}
    if skip:  # the values do repeat, so some sets are left out
        assert len(sets["gather"]) < n_steps and len(sets["single"]) < n_steps
