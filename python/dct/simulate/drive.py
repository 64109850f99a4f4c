"""The drive scenario: `python -m dct simulate drive` (docs/MODEL.md §4, "Drive").

About 30 s on a level road with the hydraulic system, from 40 km/h in 3rd: a pedal profile and a
shift schedule that give upshifts, a kickdown (power-on 4→3 downshift) and a coast downshift. It
writes <out>/drive.csv, drive.png (the whole drive), drive_shift<k>.png (one per shift) and
drive.md (the metrics of every shift, metrics.every_shift).

Design: the shift schedule is a block of the master, not part of the ShiftController. It is the
layer above the clutch-to-clutch controller: it turns the driver's pedal and the vehicle speed
into `requested_gear`, the public input every controller gets (docs/CONTROLLER_CONTRACT.md), so an
external controller is benchmarked on the same requests. The `driver` instance (a Python
stand-in, first in the Gauss-Seidel order) outputs the pedal (`accelerator_pedal`) and the request
(`requested_gear`), and reads the Powertrain's `vehicle_speed` of the previous step.

Schedule (km/h, pedal p in 0..1): 3→4 above UP + UP_SLOPE·p; 4→3 below DOWN + DOWN_SLOPE·p
(part load; 15-40 km/h of hysteresis), when p ≥ KICKDOWN_PEDAL below KICKDOWN_SPEED (kickdown),
or with the pedal released below COAST_SPEED (coast, 2 km/h below the upshift at p = 0). After each
request the schedule holds it for MIN_DWELL, so a shift is never requested again before the last
one has settled.
"""

from __future__ import annotations

import numpy as np

from ..cosim.standin import StandInInstance, stand_in_var
from ..system.definition import HYDRAULIC_INSTANCES, SystemDef, connections_of

UP, UP_SLOPE = 62.0, 45.0  # km/h, km/h per unit pedal: 3->4 above UP + UP_SLOPE p
DOWN, DOWN_SLOPE = 45.0, 20.0  # 4->3 below DOWN + DOWN_SLOPE p (part load)
KICKDOWN_PEDAL, KICKDOWN_SPEED = 0.7, 85.0  # 4->3 at p >= KICKDOWN_PEDAL below KICKDOWN_SPEED
COAST_PEDAL, COAST_SPEED = 0.02, 60.0  # 4->3 with the pedal released (p < COAST_PEDAL) below COAST_SPEED
MIN_DWELL = 1.0  # s

#: (time s, pedal) breakpoints, linear in between: launch-free, from 40 km/h in 3rd.
PEDAL = [
    (0.0, 0.3),  # accelerate in 3rd: the first upshift near 75 km/h
    (3.0, 0.3),
    (3.3, 0.05),  # cruise in 4th near 78 km/h
    (6.0, 0.05),
    (6.1, 0.8),  # kickdown: power-on downshift, 3rd up to 96 km/h: the second upshift
    (8.0, 0.8),
    (8.3, 0.0),  # coast in 4th: the coast downshift at 60 km/h
    (24.0, 0.0),
    (24.3, 0.3),  # accelerate in 3rd: the third upshift
    (27.0, 0.3),
    (27.3, 0.05),
    (30.0, 0.05),
]
STOP_TIME = 30.0
START = {
    "powertrain.initial_gear": 3,
    "controller.initial_gear": 3,
    "powertrain.initial_vehicle_speed": 40.0 / 3.6,
    "controller.shift_start_time": -1.0,
}


def pedal_at(t: float) -> float:
    times, values = zip(*PEDAL)
    return float(np.interp(t, times, values))


class ShiftSchedule:
    """The schedule's rule: the gear to request at vehicle speed `v` (km/h) and pedal `p`, in
    `gear`."""

    @staticmethod
    def request(gear: int, v: float, p: float) -> int:
        if gear == 3 and v > UP + UP_SLOPE * p:
            return 4
        kickdown = p >= KICKDOWN_PEDAL and v < KICKDOWN_SPEED
        coast = p < COAST_PEDAL and v < COAST_SPEED
        if gear == 4 and (v < DOWN + DOWN_SLOPE * p or kickdown or coast):
            return 3
        return gear


class _DriverModel:
    identifier = "Driver"

    def __init__(self):
        self.variables = {"vehicle_speed": stand_in_var("vehicle_speed", "Real", "input", 0)}

    def variable(self, name, instance="?"):
        if name not in self.variables:
            raise KeyError(f"{instance} (driver) has no input '{name}'")
        return self.variables[name]


class _Driver(StandInInstance):
    """The driver instance: pedal profile and shift schedule (the runner's stand-in interface,
    dct/cosim/standin.py)."""

    def __init__(self, name, gear):
        self.name = name
        self.model = _DriverModel()
        self.out_real = [stand_in_var("accelerator_pedal", "Real", "output", 100)]
        self.out_int = [stand_in_var("requested_gear", "Integer", "output", 200)]
        self.out_bool = []
        self.gear, self.last_request, self.speed = gear, -MIN_DWELL, 40.0 / 3.6
        self.pedal = pedal_at(0.0)

    def set_value(self, name, value):
        raise KeyError(f"{self.name} (driver) has no parameter '{name}'")

    def bind(self, rbus, ibus, r_off, i_off, inputs):
        self.rnp_out = np.ctypeslib.as_array(rbus)[r_off : r_off + 1]
        self.inp_out = np.ctypeslib.as_array(ibus)[i_off : i_off + 1]
        self.inputs = [(bus, idx) for _v, bus, idx in inputs]

    def set_inputs(self, rnp, inp, t):
        for bus, idx in self.inputs:
            self.speed = float(rnp[idx] if bus == "r" else inp[idx])

    def do_step(self, t, h):
        self.pedal = pedal_at(t + h)
        if t + h - self.last_request >= MIN_DWELL:
            gear = ShiftSchedule.request(self.gear, 3.6 * self.speed, self.pedal)
            if gear != self.gear:
                self.gear, self.last_request = gear, t + h

    def get_outputs(self, t):
        self.rnp_out[0] = self.pedal
        self.inp_out[0] = self.gear


class Driver:
    """Factory of the driver instance (Runner components)."""

    def __init__(self, gear=3):
        self.gear = gear

    def new_instance(self, name):
        return _Driver(name, self.gear)


#: The hydraulic system with the driver in front.
DRIVE_SYSTEM = SystemDef(
    "DualClutchTransmission_drive",
    "hydraulic",
    {"driver": "Driver", **HYDRAULIC_INSTANCES},
    [
        ("driver", "accelerator_pedal", "controller", "accelerator_pedal"),
        ("driver", "requested_gear", "controller", "requested_gear"),
        ("powertrain", "vehicle_speed", "driver", "vehicle_speed"),
        *connections_of("hydraulic"),
    ],
)


def simulate_drive(overrides=None, step=1e-4, fmu_dir=None, controller=None, stop_time=STOP_TIME):
    """The drive as a runner Result. The driver acts every 1 ms (a pedal and a request change no
    faster); our own controller at its sample period (dct/cosim/rates.py), an external one every
    step."""
    from ..cosim.runner import Runner

    params = dict(START)
    params.update(overrides or {})
    rates = {"driver": max(1, int(round(1e-3 / step)))}
    if controller is None:
        rates["controller"] = "auto"
    with Runner(DRIVE_SYSTEM, fmu_dir=fmu_dir, components={"driver": Driver()}, controller=controller) as runner:
        res = runner.run(params, stop_time=stop_time, step=step, rates=rates)
    res.info["case"] = "drive"
    return res


SHIFT_NAMES = {1: "upshift", 2: "kickdown (power-on downshift)", 3: "coast downshift"}


def report(res, out, plot=True) -> list[dict]:
    """Writes <out>/drive.csv, drive.md and the plots; returns the metrics of every shift."""
    from ..analysis.metrics import every_shift, markdown_table

    shifts = every_shift(res)
    res.write_csv(out / "drive.csv")
    rows = {}
    for k, m in enumerate(shifts, 1):
        kind = SHIFT_NAMES.get(m.get("shift_type", 0), "shift")
        rows[f"{k}: {kind} {m['from_gear']}->{m['to_gear']} at {m['t_command']:.2f} s"] = m
    (out / "drive.md").write_text(
        markdown_table(rows, res.info.get("step")).replace(
            "Shift-quality metrics", "Drive: the metrics of every shift", 1
        )
    )
    if plot:
        from ..analysis.plots import plot_case, plot_drive

        plot_drive(out / "drive.png", res, shifts)
        for k, m in enumerate(shifts, 1):
            t0 = m["t_command"]
            title = (
                f"drive, shift {k}: {SHIFT_NAMES.get(m.get('shift_type', 0), 'shift')} {m['from_gear']}->{m['to_gear']}"
            )
            plot_case(out / f"drive_shift{k}.png", res, m, title=title, window=(t0 - 0.1, t0 + 1.1))
    return shifts
