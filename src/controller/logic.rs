//! The sampled shift controller: phase machine, clutch commands, engine control (docs/MODEL.md §3).
//!
//! [`Controller::sample`] runs one sample at time t with the inputs of that sample and updates
//! the held outputs; the caller (the FMU binding, or a test loop) decides the sample instants.

use crate::clone_reuse::{CapacityVec, Shared};
use serde::{Deserialize, Serialize};

use super::params::{Actuation, ControllerParams, Strategy, TargetTorqueMode, TorquePhaseMode};
use crate::powertrain::EngineMap;

/// Shift phase, as output in `shift_phase`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Steady = 0,
    Preparation = 1,
    TorquePhase = 2,
    InertiaPhase = 3,
    LockUp = 4,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Steady => "steady",
            Phase::Preparation => "preparation",
            Phase::TorquePhase => "torque phase",
            Phase::InertiaPhase => "inertia phase",
            Phase::LockUp => "lock-up",
        }
    }
}

/// Inputs of one sample (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub accelerator_pedal: f64,
    pub requested_gear: i32,
    pub engine_speed: f64,
    pub drum_speed: f64,
    pub transmission_speed: f64,
    pub clutch_pressure: [f64; 2],
    pub torque_estimate: [f64; 2],
    pub engine_torque: f64,
    pub locked: [bool; 2],
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            accelerator_pedal: 0.3,
            requested_gear: 3,
            engine_speed: 0.0,
            drum_speed: 0.0,
            transmission_speed: 0.0,
            clutch_pressure: [0.0; 2],
            torque_estimate: [0.0; 2],
            engine_torque: 0.0,
            locked: [false; 2],
        }
    }
}

/// Held outputs (every output and diagnostic of the FMU).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    pub solenoid_current: [f64; 2],
    pub force_command: [f64; 2],
    pub throttle: f64,
    pub phase: Phase,
    pub current_gear: i32,
    pub target_clutch_torque: f64,
    pub pressure_command: [f64; 2],
    pub torque_command: [f64; 2],
    pub required_torque: f64,
    pub sampled_offgoing_torque: f64,
    pub oncoming_slip_speed: f64,
    pub engine_speed_reference: f64,
    pub engine_torque_demand: f64,
    pub shift_command_time: f64,
    pub torque_phase_start_time: f64,
    pub inertia_phase_start_time: f64,
    pub lockup_start_time: f64,
    pub shift_duration: f64,
    pub torque_balancing_active: bool,
    pub shift_count: i32,
    pub warning_count: i32,
}

/// What a sample reports besides its outputs, formatted by the receiver only if it delivers it
/// (no allocation inside a step with logging off).
#[derive(Debug, Clone, Copy)]
pub enum Message<'a> {
    /// A phase change ("phase 2 (torque phase) at t=2.100 s").
    Event(std::fmt::Arguments<'a>),
    /// Something the user should know (bad inputs, refused requests, timeouts).
    Warning(std::fmt::Arguments<'a>),
}

/// Clutch command of one sample: a pressure (Pa) and, for the fast fill, a current override.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ClutchCommand {
    pressure: f64,
    current: Option<f64>,
    torque: f64,
}

/// Memory of the shift in progress (or of the last one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Shift {
    /// Clutch index (0 or 1) of the off-going and the on-coming clutch.
    off: usize,
    on: usize,
    command_time: f64,
    phase_start: f64,
    /// T_avg,off sampled at the command.
    t_avg_off: f64,
    t_req: f64,
    target: f64,
    /// Torque phase: the end value of the on-coming ramp, and the on-coming torque command.
    ramp_end: f64,
    oncoming_command: f64,
    /// On-coming torque command at the release of the off-going clutch (the handover).
    handover: f64,
    /// Off-going hold pressure of the preparation and its static capacity.
    hold_pressure: f64,
    hold_torque: f64,
    /// Inertia phase: slip at its start, slip reference, filtered synchronous speed, integral.
    slip_start: f64,
    slip_reference: f64,
    sync_speed: f64,
    integral: f64,
    balancing: bool,
}

/// Warnings logged at most once.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct Warned {
    non_finite: bool,
    zero_inputs: bool,
    bad_gear: bool,
}

/// The controller.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    params: ControllerParams,
    /// Never changed after construction: copies (the FMI layer's rollback copy) share it.
    map: Shared<EngineMap>,
    gear: i32,
    phase: Phase,
    shift: Option<Shift>,
    last_requested_gear: i32,
    time_trigger_done: bool,
    samples: u64,
    /// Torque restoration after lock-up: (lock-up time, engine torque of the throttle at lock-up).
    torque_restoration: Option<(f64, f64)>,
    last_good: Inputs,
    warned: Warned,
    out: Outputs,
    /// Transmission-speed samples of the shift in progress over the last `acceleration_window`
    /// (oldest first), for the least-squares acceleration estimate. Kept here rather than in
    /// `Shift` so that `Shift` is `Copy` and the buffer, reserved once, is never reallocated
    /// inside fmi2DoStep.
    history: CapacityVec<f64>,
    /// `params.pressure_for_current(params.max_current)`, a function of the parameters only:
    /// computed once (an 80-step bisection that every sample needed twice, ≈ 87 % of a sample's
    /// cost). [`Self::check`] verifies it against the parameters.
    full_current_pressure: f64,
    /// The engaged clutch's torque estimate, low-pass filtered (`torque_estimate_filter_time`)
    /// while steady: T_avg,off of the next shift, free of the driveline's ringing. None until
    /// the first steady sample in a gear.
    engaged_torque: Option<f64>,
}
crate::clone_reuse::clone_reusing_buffers!(Controller {
    params,
    map,
    gear,
    phase,
    shift,
    last_requested_gear,
    time_trigger_done,
    samples,
    torque_restoration,
    last_good,
    warned,
    out,
    history,
    full_current_pressure,
    engaged_torque
});

/// Samples in the least-squares acceleration window.
fn history_len(p: &ControllerParams) -> usize {
    ((p.acceleration_window / p.sample_period).round() as usize).max(2)
}

/// Largest throttle (0..1) whose map torque at `omega` does not exceed `torque` (bisection;
/// the map is non-decreasing in throttle).
pub fn throttle_for_torque(map: &EngineMap, torque: f64, omega: f64) -> f64 {
    if torque <= map.torque(0.0, omega) {
        return 0.0;
    }
    if torque >= map.torque(1.0, omega) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if map.torque(mid, omega) < torque {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// On-coming torque command in the inertia phase, `since` its start: from the handover torque to
/// the target along a raised-cosine ramp of `ramp_time` (a smooth rise leaves little of the 38 Hz
/// transmission-vehicle mode behind: its residual falls as 1/(f T)² against 1/(f T) of a linear ramp).
fn oncoming_torque(s: &Shift, since: f64, ramp_time: f64) -> f64 {
    let x = if ramp_time > 0.0 { (since / ramp_time).clamp(0.0, 1.0) } else { 1.0 };
    let w = 0.5 - 0.5 * libm::cos(std::f64::consts::PI * x);
    s.handover + w * (s.target - s.handover)
}

/// Least-squares slope of equally spaced samples `y` (spacing `dt`); 0 for fewer than 2.
fn least_squares_slope(y: &[f64], dt: f64) -> f64 {
    least_squares_line(y, dt).0
}

/// Least-squares line through equally spaced samples `y`: (slope, value at the last sample);
/// (0, last or 0) for fewer than 2.
fn least_squares_line(y: &[f64], dt: f64) -> (f64, f64) {
    let n = y.len();
    if n < 2 {
        return (0.0, y.last().copied().unwrap_or(0.0));
    }
    let mean_i = (n as f64 - 1.0) / 2.0;
    let mean_y = y.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &v) in y.iter().enumerate() {
        let di = i as f64 - mean_i;
        sxy += di * (v - mean_y);
        sxx += di * di;
    }
    let slope_per_sample = sxy / sxx;
    (slope_per_sample / dt, mean_y + slope_per_sample * mean_i)
}

impl Controller {
    /// A controller with validated parameters, steady in `initial_gear`, with the engine torque
    /// model `map` (the default map of the Powertrain unless told otherwise).
    pub fn new(params: ControllerParams, map: EngineMap) -> Result<Self, String> {
        params.validate()?;
        let gear = params.initial_gear;
        let mut c = Controller {
            map: Shared::new(map),
            gear,
            phase: Phase::Steady,
            shift: None,
            last_requested_gear: gear,
            time_trigger_done: false,
            samples: 0,
            torque_restoration: None,
            last_good: Inputs { requested_gear: gear, ..Inputs::default() },
            warned: Warned::default(),
            out: Outputs {
                solenoid_current: [0.0; 2],
                force_command: [0.0; 2],
                throttle: 0.0,
                phase: Phase::Steady,
                current_gear: gear,
                target_clutch_torque: 0.0,
                pressure_command: [0.0; 2],
                torque_command: [0.0; 2],
                required_torque: 0.0,
                sampled_offgoing_torque: 0.0,
                oncoming_slip_speed: 0.0,
                engine_speed_reference: 0.0,
                engine_torque_demand: 0.0,
                shift_command_time: -1.0,
                torque_phase_start_time: -1.0,
                inertia_phase_start_time: -1.0,
                lockup_start_time: -1.0,
                shift_duration: -1.0,
                torque_balancing_active: false,
                shift_count: 0,
                warning_count: 0,
            },
            history: CapacityVec(Vec::with_capacity(history_len(&params) + 1)),
            full_current_pressure: params.pressure_for_current(params.max_current),
            engaged_torque: None,
            params,
        };
        c.steady_outputs(&Inputs::default());
        Ok(c)
    }

    /// Can the controller (e.g. decoded from a saved state) be continued? Parameters and map valid.
    pub fn check(&self) -> Result<(), String> {
        self.params.validate()?;
        if self.full_current_pressure.to_bits() != self.params.pressure_for_current(self.params.max_current).to_bits() {
            return Err("the controller's full-current pressure does not match its parameters".to_owned());
        }
        self.map.check()
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }
    pub fn outputs(&self) -> &Outputs {
        &self.out
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn gear(&self) -> i32 {
        self.gear
    }
    /// Samples taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Initial outputs (before the first sample) for the inputs at initialization.
    pub fn initial_outputs(&mut self, inputs: &Inputs) {
        let mut sink = |_: Message<'_>| {};
        let u = self.sanitize(inputs, &mut sink, false);
        self.steady_outputs(&u);
    }

    /// Clutch index (0: clutch 1, 3rd; 1: clutch 2, 4th) of `gear`.
    fn clutch_of(gear: i32) -> usize {
        if gear == 4 {
            1
        } else {
            0
        }
    }

    fn warn(&mut self, log: &mut dyn FnMut(Message<'_>), message: std::fmt::Arguments<'_>) {
        self.out.warning_count = self.out.warning_count.saturating_add(1);
        log(Message::Warning(message));
    }

    /// Replace non-finite inputs by the last good value (warn once); clamp the pedal.
    fn sanitize(&mut self, u: &Inputs, log: &mut dyn FnMut(Message<'_>), may_warn: bool) -> Inputs {
        let g = self.last_good;
        let mut bad = Vec::new();
        let mut fix = |name: &'static str, x: f64, good: f64| {
            if x.is_finite() {
                x
            } else {
                bad.push(name);
                good
            }
        };
        let v = Inputs {
            accelerator_pedal: fix("accelerator_pedal", u.accelerator_pedal, g.accelerator_pedal).clamp(0.0, 1.0),
            requested_gear: u.requested_gear,
            engine_speed: fix("engine_speed", u.engine_speed, g.engine_speed),
            drum_speed: fix("drum_speed", u.drum_speed, g.drum_speed),
            transmission_speed: fix("transmission_speed", u.transmission_speed, g.transmission_speed),
            clutch_pressure: [
                fix("clutch1_pressure", u.clutch_pressure[0], g.clutch_pressure[0]),
                fix("clutch2_pressure", u.clutch_pressure[1], g.clutch_pressure[1]),
            ],
            torque_estimate: [
                fix("clutch1_torque_estimate", u.torque_estimate[0], g.torque_estimate[0]),
                fix("clutch2_torque_estimate", u.torque_estimate[1], g.torque_estimate[1]),
            ],
            engine_torque: fix("engine_torque", u.engine_torque, g.engine_torque),
            locked: u.locked,
        };
        if !bad.is_empty() && may_warn && !self.warned.non_finite {
            self.warned.non_finite = true;
            self.warn(
                log,
                format_args!(
                    "non-finite input(s) {} replaced by their last finite value (warned once)",
                    bad.join(", ")
                ),
            );
        }
        self.last_good = v;
        v
    }

    /// Pressure, current and force of a clutch command under the actuation mode.
    fn apply(&mut self, k: usize, c: ClutchCommand) {
        let p = &self.params;
        let (current, pressure) = match c.current {
            Some(i) => (i.clamp(0.0, p.max_current), self.pressure_for_current(i).max(0.0)),
            None => (p.current_for_pressure(c.pressure), c.pressure.max(0.0)),
        };
        self.out.pressure_command[k] = pressure;
        self.out.solenoid_current[k] = current;
        self.out.force_command[k] = p.force_for_pressure(pressure);
        self.out.torque_command[k] = c.torque;
    }

    /// `params.pressure_for_current(current)`, with the full current's value cached (bit for bit
    /// the same: the same function of the same numbers).
    fn pressure_for_current(&self, current: f64) -> f64 {
        if current.to_bits() == self.params.max_current.to_bits() {
            self.full_current_pressure
        } else {
            self.params.pressure_for_current(current)
        }
    }

    fn full(&self) -> ClutchCommand {
        let p = &self.params;
        match p.actuation {
            Actuation::Hydraulic => {
                let pressure = self.full_current_pressure;
                ClutchCommand {
                    pressure,
                    current: Some(p.max_current),
                    torque: p.torque_for_pressure(pressure, p.static_friction_coefficient),
                }
            }
            Actuation::Ideal => ClutchCommand {
                pressure: p.pressure_for_force(p.ideal_lock_force()),
                current: None,
                torque: p.ideal_lock_capacity,
            },
        }
    }

    fn open() -> ClutchCommand {
        ClutchCommand { pressure: 0.0, current: Some(0.0), torque: 0.0 }
    }

    /// Kinetic-torque command (a slipping clutch).
    fn kinetic(&self, torque: f64) -> ClutchCommand {
        let p = &self.params;
        let floor = p.kiss_point_pressure() + p.kiss_point_margin;
        ClutchCommand {
            pressure: p.pressure_for_torque(torque, p.kinetic_friction_coefficient).max(floor),
            current: None,
            torque,
        }
    }

    /// Steady in `self.gear`: engaged clutch full, the other open, throttle from the pedal.
    fn steady_outputs(&mut self, u: &Inputs) {
        let k = Self::clutch_of(self.gear);
        let full = self.full();
        self.apply(k, full);
        self.apply(1 - k, Self::open());
        self.out.throttle = u.accelerator_pedal;
        self.out.engine_speed_reference = u.engine_speed;
        self.out.engine_torque_demand = self.map.torque(u.accelerator_pedal, u.engine_speed);
        self.out.torque_balancing_active = false;
        self.out.phase = self.phase;
        self.out.current_gear = self.gear;
    }

    fn enter(&mut self, phase: Phase, t: f64, log: &mut dyn FnMut(Message<'_>)) {
        self.phase = phase;
        if let Some(s) = &mut self.shift {
            s.phase_start = t;
        }
        log(Message::Event(format_args!("phase {} ({}) at t={t:.3} s", phase as i32, phase.name())));
    }

    /// One sample of the first-order low-pass of the engaged clutch's torque estimate (started at
    /// the first sample in the gear; a non-finite estimate leaves it unchanged).
    fn filter_engaged_torque(&mut self, u: &Inputs) {
        let p = &self.params;
        let x = u.torque_estimate[Self::clutch_of(self.gear)];
        if !x.is_finite() {
            return;
        }
        let a = if p.torque_estimate_filter_time > 0.0 {
            p.sample_period / (p.torque_estimate_filter_time + p.sample_period)
        } else {
            1.0
        };
        self.engaged_torque = Some(match self.engaged_torque {
            Some(y) => y + a * (x - y),
            None => x,
        });
    }

    /// Start a 3→4 upshift at sample time `t`.
    fn start_upshift(&mut self, t: f64, u: &Inputs, reason: &str, log: &mut dyn FnMut(Message<'_>)) {
        let p = self.params.clone();
        let off = Self::clutch_of(self.gear);
        let on = 1 - off;
        let ratio = p.gear_ratio(off) / p.gear_ratio(on);
        let estimate = self.engaged_torque.unwrap_or(u.torque_estimate[off]);
        let t_avg_off = if estimate.is_finite() && estimate > 1.0 {
            estimate
        } else if u.engine_torque.is_finite() && u.engine_torque > 1.0 {
            self.warn(log, format_args!(
                "shift at t={t:.3} s: the off-going torque estimate is {estimate} N.m (not connected?); using the engine torque {:.1} N.m",
                u.engine_torque
            ));
            u.engine_torque
        } else {
            let fallback = p.fixed_target_torque / ratio;
            self.warn(log, format_args!(
                "shift at t={t:.3} s: neither the torque estimate ({estimate}) nor the engine torque ({}) is usable; assuming {fallback:.1} N.m",
                u.engine_torque
            ));
            fallback
        };
        let slip = (u.drum_speed - p.gear_ratio(on) * u.transmission_speed).max(0.0);
        let extra =
            if p.deceleration_torque_time > 0.0 { p.input_inertia() * slip / p.deceleration_torque_time } else { 0.0 };
        let t_req = ratio * t_avg_off + extra;
        let target = match p.target_torque_mode {
            TargetTorqueMode::Estimate => p.torque_estimate_gain * t_req,
            TargetTorqueMode::Fixed => p.fixed_target_torque,
        };
        let ramp_end = p.handover_torque_ratio * p.torque_estimate_gain * t_avg_off;
        let hold_pressure =
            p.pressure_for_torque(t_avg_off, p.static_friction_coefficient) + p.offgoing_pressure_margin;
        let hold_torque = p.torque_for_pressure(hold_pressure, p.static_friction_coefficient);
        self.shift = Some(Shift {
            off,
            on,
            command_time: t,
            phase_start: t,
            t_avg_off,
            t_req,
            target,
            ramp_end,
            oncoming_command: 0.0,
            handover: 0.0,
            hold_pressure,
            hold_torque,
            slip_start: 0.0,
            slip_reference: 0.0,
            sync_speed: 0.0,
            integral: 0.0,
            balancing: false,
        });
        self.history.clear();
        self.torque_restoration = None;
        self.out.shift_command_time = t;
        self.out.torque_phase_start_time = -1.0;
        self.out.inertia_phase_start_time = -1.0;
        self.out.lockup_start_time = -1.0;
        self.out.shift_duration = -1.0;
        self.out.sampled_offgoing_torque = t_avg_off;
        self.out.required_torque = t_req;
        self.out.target_clutch_torque = target;
        log(Message::Event(format_args!(
            "{reason}: upshift {}->{} at t={t:.3} s (T_avg,off = {t_avg_off:.1} N.m, T_req = {t_req:.1} N.m, target {target:.1} N.m)",
            self.gear,
            self.gear + 1
        )));
        self.enter(Phase::Preparation, t, log);
    }

    /// Shift requests of this sample: the time trigger and changes of `requested_gear`.
    fn requests(&mut self, t: f64, u: &Inputs, eps: f64, log: &mut dyn FnMut(Message<'_>)) {
        let p = &self.params;
        if p.shift_start_time >= 0.0 && !self.time_trigger_done && t >= p.shift_start_time - eps {
            self.time_trigger_done = true;
            if self.phase == Phase::Steady && self.gear == 3 {
                self.start_upshift(t, u, "shift_start_time", log);
            } else {
                let (start, gear, phase) = (p.shift_start_time, self.gear, self.phase as i32);
                self.warn(
                    log,
                    format_args!("shift_start_time = {start} s: no 3->4 upshift (gear {gear}, phase {phase})"),
                );
            }
        }
        let r = u.requested_gear;
        if r == self.last_requested_gear {
            return;
        }
        self.last_requested_gear = r;
        let target = if self.phase == Phase::Steady { self.gear } else { self.gear + 1 };
        if r == target {
            return;
        }
        if r != 3 && r != 4 {
            if !self.warned.bad_gear {
                self.warned.bad_gear = true;
                self.warn(log, format_args!("requested_gear = {r} at t={t:.3} s is not a gear of this transmission (3 or 4): ignored (warned once)"));
            }
        } else if self.phase != Phase::Steady {
            self.warn(log, format_args!("requested_gear = {r} at t={t:.3} s during a shift: ignored"));
        } else if r == self.gear + 1 {
            self.start_upshift(t, u, "requested_gear", log);
        } else {
            self.warn(
                log,
                format_args!("requested_gear = {r} at t={t:.3} s: downshifts are not implemented; request refused"),
            );
        }
    }

    /// One sample at time `t` with inputs `inputs`.
    pub fn sample(&mut self, t: f64, inputs: &Inputs, log: &mut dyn FnMut(Message<'_>)) {
        let p = self.params.clone();
        let eps = 1e-6 * p.sample_period;
        let ts = p.sample_period;
        let u = self.sanitize(inputs, log, true);
        if self.samples == 0
            && u.engine_speed == 0.0
            && u.drum_speed == 0.0
            && u.transmission_speed == 0.0
            && !self.warned.zero_inputs
        {
            self.warned.zero_inputs = true;
            self.warn(log, format_args!("t={t:.3} s: engine, drum and transmission speeds are all 0 (inputs not connected or not yet valid?)"));
        }
        self.samples += 1;
        if self.phase == Phase::Steady {
            self.filter_engaged_torque(&u);
        }
        self.requests(t, &u, eps, log);

        // Phase transitions (several may happen at one sample when a duration is 0).
        for _ in 0..5 {
            let Some(s) = self.shift else { break };
            let since = t - s.phase_start;
            let slip = u.drum_speed - p.gear_ratio(s.on) * u.transmission_speed;
            let handed_over = self.phase == Phase::TorquePhase && self.handed_over(since, &u, eps);
            match self.phase {
                Phase::Preparation if since >= p.preparation_time - eps => {
                    self.out.torque_phase_start_time = t;
                    self.enter(Phase::TorquePhase, t, log);
                }
                Phase::TorquePhase if handed_over => {
                    self.out.inertia_phase_start_time = t;
                    let sh = self.shift.as_mut().unwrap();
                    sh.handover = sh.oncoming_command.min(sh.target);
                    sh.slip_start = slip.max(0.0);
                    sh.slip_reference = sh.slip_start;
                    sh.sync_speed = p.gear_ratio(s.on) * u.transmission_speed;
                    sh.integral = 0.0;
                    sh.balancing = false;
                    self.enter(Phase::InertiaPhase, t, log);
                }
                Phase::InertiaPhase => {
                    let synchronised = u.locked[s.on] || slip.abs() < p.lockup_slip_threshold || slip <= 0.0;
                    let timeout = since > p.max_inertia_phase_time + eps;
                    if !(synchronised || timeout) {
                        break;
                    }
                    if timeout && !synchronised {
                        self.warn(log, format_args!(
                            "inertia phase longer than max_inertia_phase_time = {} s (slip {slip:.2} rad/s): lock-up forced at t={t:.3} s",
                            p.max_inertia_phase_time
                        ));
                    }
                    self.gear += 1;
                    self.engaged_torque = None;
                    self.out.lockup_start_time = t;
                    self.out.shift_duration = t - s.command_time;
                    self.out.shift_count += 1;
                    self.torque_restoration = Some((t, self.map.torque(self.out.throttle, u.engine_speed)));
                    self.enter(Phase::LockUp, t, log);
                }
                Phase::LockUp if since >= p.lockup_time - eps => {
                    self.enter(Phase::Steady, t, log);
                }
                _ => break,
            }
        }

        // Commands of the (new) phase.
        let Some(s) = self.shift else {
            self.steady_outputs(&u);
            return;
        };
        // Transmission-speed history of the shift (from its command on, so that the inertia
        // phase starts with a full least-squares window).
        self.history.push(u.transmission_speed);
        if self.history.len() > history_len(&p) {
            self.history.remove(0);
        }
        let slip = u.drum_speed - p.gear_ratio(s.on) * u.transmission_speed;
        let since = t - s.phase_start;
        let mut throttle = u.accelerator_pedal;
        self.out.engine_speed_reference = u.engine_speed;
        self.out.engine_torque_demand = self.map.torque(u.accelerator_pedal, u.engine_speed);
        self.out.torque_balancing_active = false;
        self.out.oncoming_slip_speed = if self.phase == Phase::Steady { 0.0 } else { slip };
        match self.phase {
            Phase::Steady | Phase::LockUp => {
                let k = Self::clutch_of(self.gear);
                let full = self.full();
                self.apply(k, full);
                self.apply(1 - k, Self::open());
                if let Some((t4, torque4)) = self.torque_restoration {
                    // Torque restoration: the engine torque moves from its value at lock-up to
                    // the driver's at no more than torque_restoration_rate (0: at once).
                    let driver = self.map.torque(u.accelerator_pedal, u.engine_speed);
                    let step = p.torque_restoration_rate * (t - t4);
                    if p.torque_restoration_rate <= 0.0 || (driver - torque4).abs() <= step {
                        self.torque_restoration = None;
                    } else {
                        let torque = torque4 + step.copysign(driver - torque4);
                        throttle = throttle_for_torque(&self.map, torque, u.engine_speed);
                        self.out.engine_torque_demand = torque;
                    }
                }
            }
            Phase::Preparation => {
                let hold = ClutchCommand { pressure: s.hold_pressure, current: None, torque: s.hold_torque };
                self.apply(s.off, hold);
                let fill = if since < p.fast_fill_time - eps && p.actuation == Actuation::Hydraulic {
                    ClutchCommand { pressure: 0.0, current: Some(p.fast_fill_current), torque: 0.0 }
                } else {
                    ClutchCommand {
                        pressure: p.kiss_point_pressure() + p.kiss_point_margin,
                        current: None,
                        torque: 0.0,
                    }
                };
                self.apply(s.on, fill);
            }
            Phase::TorquePhase => {
                let r = self.handover_fraction(since);
                let command = self.oncoming_torque_phase_command(&u, ts);
                let on = self.kinetic(command);
                self.apply(s.on, on);
                let off = if r >= 1.0 {
                    Self::open()
                } else {
                    let torque = (1.0 - r) * s.hold_torque;
                    ClutchCommand {
                        pressure: p.pressure_for_torque(torque, p.static_friction_coefficient),
                        current: None,
                        torque,
                    }
                };
                self.apply(s.off, off);
            }
            Phase::InertiaPhase => {
                throttle = self.speed_control(&u, slip, ts);
                // Optional active damping of the transmission-vehicle mode: the on-coming torque
                // is modulated against the deviation of the hub speed from its least-squares line.
                let history = &self.history;
                let (_, fit_end) = least_squares_line(history, ts);
                // Ideal actuation only: through the valve and piston lag the modulation destabilises the mode.
                let deviation = if history.len() >= 2 && p.actuation == Actuation::Ideal {
                    p.gear_ratio(s.on) * (u.transmission_speed - fit_end)
                } else {
                    0.0
                };
                let on = self.kinetic(
                    (oncoming_torque(&s, since, p.target_ramp_time) - p.oncoming_damping_gain * deviation).max(0.0),
                );
                self.apply(s.on, on);
                self.apply(s.off, Self::open());
            }
        }
        self.out.throttle = throttle.clamp(0.0, 1.0);
        self.out.phase = self.phase;
        self.out.current_gear = self.gear;
    }

    /// Fraction of the torque-phase ramps done `since` the torque-phase start (1 in step mode).
    fn handover_fraction(&self, since: f64) -> f64 {
        let p = &self.params;
        match p.torque_phase_mode {
            TorquePhaseMode::Ramp if p.torque_phase_time > 0.0 => (since / p.torque_phase_time).clamp(0.0, 1.0),
            _ => 1.0,
        }
    }

    /// Has the off-going clutch handed its torque over? Its torque estimate has fallen to
    /// `offgoing_release_torque`, or the ramps are done (it is released by its pressure).
    fn handed_over(&self, since: f64, u: &Inputs, eps: f64) -> bool {
        let p = &self.params;
        let s = self.shift.as_ref().unwrap();
        let carried = u.torque_estimate[s.off];
        (since > eps && carried <= p.offgoing_release_torque) || since >= p.torque_phase_time - eps
    }

    /// Torque phase: the on-coming torque command of this sample. It ramps towards `ramp_end` in
    /// `torque_phase_time`, but never faster than the off-going clutch's remaining torque divided
    /// by `handover_tracking_time`: the off-going torque then decays smoothly to zero instead of
    /// being cut while it still carries load (which would ring the 38 Hz mode).
    fn oncoming_torque_phase_command(&mut self, u: &Inputs, ts: f64) -> f64 {
        let p = &self.params;
        let s = self.shift.as_mut().unwrap();
        if p.torque_phase_mode == TorquePhaseMode::Step || p.torque_phase_time <= 0.0 {
            s.oncoming_command = s.ramp_end;
            return s.oncoming_command;
        }
        let ramp_rate = s.ramp_end / p.torque_phase_time;
        let carried = if u.locked[s.off] { u.torque_estimate[s.off].max(0.0) } else { 0.0 };
        let rate =
            if p.handover_tracking_time > 0.0 { ramp_rate.min(carried / p.handover_tracking_time) } else { ramp_rate };
        s.oncoming_command = (s.oncoming_command + rate * ts).min(s.ramp_end);
        s.oncoming_command
    }

    /// Inertia-phase engine control: PI on the engine speed around a reference that ramps the
    /// slip to 0 in `inertia_phase_time`, with feed-forward of the clutch torque and the
    /// reference deceleration; `speed_torque` tapers the slip-reference rate inside the balancing
    /// window, which drives the engine torque to the clutch torque before lock-up.
    fn speed_control(&mut self, u: &Inputs, slip: f64, ts: f64) -> f64 {
        let p = self.params.clone();
        let map: &EngineMap = &self.map;
        let s = self.shift.as_mut().unwrap();
        // Transmission acceleration: least-squares slope over the window (averages out the
        // 38 Hz transmission-vehicle ripple that a difference quotient would amplify).
        let alpha_t = least_squares_slope(&self.history, ts);
        let sync_raw = p.gear_ratio(s.on) * u.transmission_speed;
        let a = if p.sync_speed_filter_time > 0.0 { ts / (p.sync_speed_filter_time + ts) } else { 1.0 };
        s.sync_speed += a * (sync_raw - s.sync_speed);
        let ramp_rate = s.slip_start / p.inertia_phase_time;
        if p.strategy == Strategy::SpeedTorque && slip < p.balancing_slip_threshold {
            s.balancing = true;
        }
        let rate = if s.balancing && p.balancing_slip_threshold > 0.0 {
            // Smoothstep from ramp_rate at the threshold down to the floor at zero slip: the
            // engine torque rises to the clutch torque without a kink at either end.
            let y = (s.slip_reference / p.balancing_slip_threshold).min(1.0);
            let g = y * y * (3.0 - 2.0 * y);
            let floor = p.balancing_min_slip_rate.min(ramp_rate);
            floor + (ramp_rate - floor) * g
        } else {
            ramp_rate
        };
        // Past the end of the reference the planned deceleration stays in the feed-forward while
        // the clutch still slips (an engine held back by its drag torque lags the reference):
        // dropping it there would step the engine torque up by (I_E + I_D) x rate before lock-up.
        let rate = if s.slip_reference > 0.0 || slip > p.lockup_slip_threshold { rate } else { 0.0 };
        let reference = s.sync_speed + s.slip_reference;
        let error = reference - u.engine_speed;
        // Clutch torque the engine works against: the on-coming clutch's torque estimate (W2011
        // Eqs. 11-13, from the plant), which holds whatever the hydraulic tolerances.
        let clutch_torque = u.torque_estimate[s.on];
        let feed_forward = clutch_torque + p.input_inertia() * (p.gear_ratio(s.on) * alpha_t - rate);
        let unclamped = feed_forward + p.speed_controller_gain * error + p.speed_controller_integral_gain * s.integral;
        let throttle = throttle_for_torque(map, unclamped, u.engine_speed);
        // Anti-windup: integrate only while the throttle is not saturated against the error.
        let saturated = (throttle <= 0.0 && error < 0.0) || (throttle >= 1.0 && error > 0.0);
        if !saturated {
            s.integral += error * ts;
        }
        s.slip_reference = (s.slip_reference - rate * ts).max(0.0);
        self.out.engine_speed_reference = reference;
        self.out.engine_torque_demand = unclamped;
        self.out.torque_balancing_active = s.balancing;
        throttle
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::fmu::read_params;
    use crate::fmi2::description::Values;
    use crate::generated::shift_controller::DESCRIPTION;

    /// The cached full-current pressure is the bisection's value bit for bit, and a controller
    /// whose cache disagrees with its parameters (e.g. an edited saved state) is refused.
    #[test]
    fn full_current_pressure_is_the_parameters_value() {
        let params = read_params(&Values::from_start(&DESCRIPTION)).unwrap();
        let exact = params.pressure_for_current(params.max_current);
        let c = Controller::new(params, EngineMap::default_map()).unwrap();
        assert_eq!(c.pressure_for_current(c.params.max_current).to_bits(), exact.to_bits());
        assert!(exact > 1e5, "the full current gives a pressure of bars, not {exact} Pa");
        assert_eq!(c.check(), Ok(()));
        let mut edited = c.clone();
        edited.full_current_pressure = f64::from_bits(exact.to_bits() + 1);
        assert!(edited.check().unwrap_err().contains("full-current pressure"));
    }
}
