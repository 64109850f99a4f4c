"""An external 3->4 upshift controller built with pythonfmu (not our Rust code), for the controller
swap tests (tests/python/test_controller_swap.py, docs/CONTROLLER_CONTRACT.md).

    pythonfmu build -f controller.py -d <outdir>      ->  <outdir>/ExternalShiftController.fmu

Ideal actuation only, open loop on the engine (throttle = pedal): at shift_start_time the clutch 1
force ramps from the lock force down to 0 and the clutch 2 force up to the force of target_torque
(kinetic) over ramp_time; it holds until clutch2_locked, then clutch 2 gets the lock force. Every
output is computed at the samples k*sample_period inside do_step and held between them, so no
output depends directly on an input (dependencies="" in the ModelStructure, added in to_xml).
pythonfmu 0.7 writes no units; to_xml adds the contract's units and their UnitDefinitions.
"""

from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

INP, OUT, PAR = Fmi2Causality.input, Fmi2Causality.output, Fmi2Causality.parameter
CONT, DISC, FIXED = Fmi2Variability.continuous, Fmi2Variability.discrete, Fmi2Variability.fixed

# clutch geometry of W2011 Table 1 (the Powertrain defaults): R_eff = 2/3 (ro^3 - ri^3)/(ro^2 - ri^2)
_RO, _RI, _N, _MU_D, _MU_S = 0.1, 0.075, 8, 0.12, 0.14
_R_EFF = 2.0 / 3.0 * (_RO**3 - _RI**3) / (_RO**2 - _RI**2)

UNITS = {
    "accelerator_pedal": "1",
    "engine_speed": "rad/s",
    "drum_speed": "rad/s",
    "transmission_speed": "rad/s",
    "clutch1_pressure": "Pa",
    "clutch2_pressure": "Pa",
    "clutch1_torque_estimate": "N.m",
    "clutch2_torque_estimate": "N.m",
    "engine_torque": "N.m",
    "clutch1_solenoid_current": "A",
    "clutch2_solenoid_current": "A",
    "clutch1_force_command": "N",
    "clutch2_force_command": "N",
    "throttle": "1",
    "target_clutch_torque": "N.m",
    "shift_start_time": "s",
    "sample_period": "s",
    "ramp_time": "s",
    "target_torque": "N.m",
    "lock_capacity": "N.m",
}


class ExternalShiftController(Fmi2Slave):
    author = "dct-fmu tests"
    description = "Time-triggered 3-4 upshift with ideal actuation (pythonfmu; controller-swap test)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # inputs (the contract; pressures unused in ideal actuation)
        self.accelerator_pedal = 0.3
        self.requested_gear = 3
        self.engine_speed = self.drum_speed = self.transmission_speed = 0.0
        self.clutch1_pressure = self.clutch2_pressure = 0.0
        self.clutch1_torque_estimate = self.clutch2_torque_estimate = self.engine_torque = 0.0
        self.clutch1_locked = self.clutch2_locked = False
        # parameters
        self.shift_start_time = 2.0
        self.sample_period = 1e-3
        self.ramp_time = 0.05
        self.target_torque = 300.0
        self.lock_capacity = 1000.0
        # outputs
        self.clutch1_solenoid_current = self.clutch2_solenoid_current = 0.0
        self.clutch1_force_command = self._lock_force()
        self.clutch2_force_command = 0.0
        self.throttle = self.accelerator_pedal
        self.shift_phase = 0
        self.current_gear = 3
        self.target_clutch_torque = 0.0
        self._next_sample = 0.0

        for n in (
            "accelerator_pedal",
            "engine_speed",
            "drum_speed",
            "transmission_speed",
            "clutch1_pressure",
            "clutch2_pressure",
            "clutch1_torque_estimate",
            "clutch2_torque_estimate",
            "engine_torque",
        ):
            self.register_variable(Real(n, causality=INP, variability=CONT))
        self.register_variable(Integer("requested_gear", causality=INP, variability=DISC))
        self.register_variable(Boolean("clutch1_locked", causality=INP, variability=DISC))
        self.register_variable(Boolean("clutch2_locked", causality=INP, variability=DISC))
        for n in (
            "clutch1_solenoid_current",
            "clutch2_solenoid_current",
            "clutch1_force_command",
            "clutch2_force_command",
            "throttle",
            "target_clutch_torque",
        ):
            self.register_variable(Real(n, causality=OUT, variability=CONT))
        self.register_variable(Integer("shift_phase", causality=OUT, variability=DISC))
        self.register_variable(Integer("current_gear", causality=OUT, variability=DISC))
        for n in ("shift_start_time", "sample_period", "ramp_time", "target_torque", "lock_capacity"):
            self.register_variable(Real(n, causality=PAR, variability=FIXED))

    def _lock_force(self):
        return self.lock_capacity / (_N * _MU_S * _R_EFF)

    def _update(self, t):
        """One sample at time t."""
        lock = self._lock_force()
        slip_force = self.target_torque / (_N * _MU_D * _R_EFF)
        ts = self.shift_start_time
        self.throttle = min(max(self.accelerator_pedal, 0.0), 1.0)
        if self.shift_phase == 4 or (self.shift_phase >= 2 and self.clutch2_locked):
            self.shift_phase, self.current_gear = 4, 4
            self.clutch1_force_command, self.clutch2_force_command = 0.0, lock
            self.target_clutch_torque = 0.0
        elif ts >= 0 and t >= ts:
            x = min((t - ts) / self.ramp_time, 1.0) if self.ramp_time > 0 else 1.0
            self.shift_phase = 2 if x < 1.0 else 3
            self.clutch1_force_command = (1.0 - x) * lock
            self.clutch2_force_command = x * slip_force
            self.target_clutch_torque = self.target_torque
        else:
            self.shift_phase, self.current_gear = 0, 3
            self.clutch1_force_command, self.clutch2_force_command = lock, 0.0
            self.target_clutch_torque = 0.0

    def exit_initialization_mode(self):
        self._update(0.0)  # the t0 sample: start values of the inputs (hold until the first step)
        self._next_sample = self.sample_period

    def do_step(self, current_time, step_size):
        t_end = current_time + step_size
        while self._next_sample <= t_end + 1e-9 * self.sample_period:
            self._update(self._next_sample)
            self._next_sample += self.sample_period
        return True

    def to_xml(self, model_options=None):
        root = super().to_xml({} if model_options is None else model_options)
        units = Element("UnitDefinitions")
        for u in sorted(set(UNITS.values())):
            SubElement(units, "Unit", attrib={"name": u})
        # UnitDefinitions follows the CoSimulation element (FMI 2.0 schema order)
        pos = [i for i, e in enumerate(root) if e.tag in ("ModelExchange", "CoSimulation")]
        root.insert(pos[-1] + 1 if pos else 0, units)
        for sv in root.iter("ScalarVariable"):
            if sv.get("name") in UNITS:
                for child in sv:
                    if child.tag == "Real":
                        child.set("unit", UNITS[sv.get("name")])
        for outputs in root.iter("Outputs"):
            for u in outputs:
                u.set("dependencies", "")  # sampled: no direct feedthrough
        return root
