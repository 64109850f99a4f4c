//! The sampled shift controller: phase machine, clutch commands, engine control (docs/MODEL.md §3).
//!
//! [`Controller::sample`] runs one sample at time t with the inputs of that sample and updates
//! the held outputs; the caller (the FMU binding, or a test loop) decides the sample instants.

use crate::clone_reuse::{CapacityVec, Shared};
use serde::{Deserialize, Serialize};

use super::params::{ControllerParams, ShiftType};
use crate::engine_map::EngineMap;

mod clutch;
mod downshift;
mod engine;
mod phases;
mod requests;
#[cfg(test)]
mod tests;
mod transitions;

pub use engine::throttle_for_torque;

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

/// The inputs of one sample (modelDescription/ShiftController.xml, SI units).
pub use crate::generated::shift_controller::Inputs;
/// The held outputs (every output and diagnostic of modelDescription/ShiftController.xml).
pub use crate::generated::shift_controller::Outputs;

impl Inputs {
    /// The torque estimate of clutch `k` (0 or 1), N·m.
    pub fn torque_estimate(&self, k: usize) -> f64 {
        [self.clutch1_torque_estimate, self.clutch2_torque_estimate][k]
    }
    /// Is clutch `k` (0 or 1) locked?
    pub fn locked(&self, k: usize) -> bool {
        [self.clutch1_locked, self.clutch2_locked][k]
    }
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

/// Memory of the shift in progress (or of the last one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Shift {
    kind: ShiftType,
    /// The gear the shift goes to.
    to_gear: i32,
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
    /// Power-on downshift, inertia phase: the off-going clutch's torque command.
    offgoing_command: f64,
    /// Downshift inertia phase: the rate of the predicted synchronous speed (`sync_speed` is its
    /// value at the phase start).
    sync_rate: f64,
    /// Downshift inertia phase: the slow correction of the prediction (`downshift.rs`).
    sync_correction: f64,
    /// A request logged as queued during this shift (one message per shift).
    queue_logged: bool,
}

/// What a shift is commanded with (the rest of `Shift` starts at zero).
struct ShiftCommand {
    kind: ShiftType,
    to_gear: i32,
    t_avg_off: f64,
    t_req: f64,
    target: f64,
    ramp_end: f64,
    /// The off-going clutch's hold pressure in the preparation.
    hold_pressure: f64,
}

impl Shift {
    /// Downshift inertia phase: the new gear's synchronous speed predicted `since` the phase start.
    fn predicted_sync(&self, since: f64) -> f64 {
        self.sync_speed + self.sync_rate * since
    }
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
    /// A gear requested during a shift, shifted to when it has ended.
    queued_gear: Option<i32>,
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
    queued_gear,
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
            queued_gear: None,
            time_trigger_done: false,
            samples: 0,
            torque_restoration: None,
            last_good: Inputs { requested_gear: gear, ..Inputs::default() },
            warned: Warned::default(),
            out: Outputs {
                clutch1_solenoid_current: 0.0,
                clutch2_solenoid_current: 0.0,
                clutch1_force_command: 0.0,
                clutch2_force_command: 0.0,
                throttle: 0.0,
                shift_phase: Phase::Steady as i32,
                current_gear: gear,
                target_clutch_torque: 0.0,
                clutch1_pressure_command: 0.0,
                clutch2_pressure_command: 0.0,
                clutch1_torque_command: 0.0,
                clutch2_torque_command: 0.0,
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
                shift_type: ShiftType::NoShift,
                target_gear: gear,
                queued_gear: 0,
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
        let gear = |g: i32| g == 3 || g == 4;
        let shift_ok = self.shift.is_none_or(|s| gear(s.to_gear) && s.off < 2 && s.on < 2 && s.off != s.on);
        if !(gear(self.gear) && self.queued_gear.is_none_or(gear) && shift_ok) {
            return Err(format!(
                "the controller's gears are not 3 or 4 (gear {}, queued {:?}, shift to {:?})",
                self.gear,
                self.queued_gear,
                self.shift.map(|s| s.to_gear)
            ));
        }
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

    /// Initial outputs (before the first sample) for the inputs at initialization. The
    /// `requested_gear` there is the reference a request changes from (an unconnected input at
    /// its start value 3 requests nothing of a controller started in 4th).
    pub fn initial_outputs(&mut self, inputs: &Inputs) {
        self.last_requested_gear = inputs.requested_gear;
        let mut sink = |_: Message<'_>| {};
        let u = self.sanitize(inputs, &mut sink, false);
        self.steady_outputs(&u);
    }

    /// The shift-type, target and queue outputs after this sample's transitions.
    fn shift_outputs(&mut self) {
        let shifting = self.phase != Phase::Steady;
        let shift = self.shift.filter(|_| shifting);
        self.out.shift_type = shift.map_or(ShiftType::NoShift, |s| s.kind);
        self.out.target_gear = shift.map_or(self.gear, |s| s.to_gear);
        self.out.queued_gear = self.queued_gear.unwrap_or(0);
    }

    /// Clutch index (0: clutch 1, 3rd; 1: clutch 2, 4th) of `gear`.
    fn clutch_of(gear: i32) -> usize {
        if gear == 4 {
            1
        } else {
            0
        }
    }

    /// Gear of clutch `k` (the inverse of `clutch_of`).
    fn gear_of(k: usize) -> i32 {
        if k == 1 {
            4
        } else {
            3
        }
    }

    fn warn(&mut self, log: &mut dyn FnMut(Message<'_>), message: std::fmt::Arguments<'_>) {
        self.out.warning_count = self.out.warning_count.saturating_add(1);
        log(Message::Warning(message));
    }

    /// A shift from the engaged gear commanded at sample time `t`: its memory, the shift's
    /// history cleared, the torque restoration ended and the shift's outputs reset.
    fn begin_shift(&mut self, c: ShiftCommand, t: f64) {
        let p = &self.params;
        let off = Self::clutch_of(self.gear);
        self.shift = Some(Shift {
            kind: c.kind,
            to_gear: c.to_gear,
            off,
            on: 1 - off,
            command_time: t,
            phase_start: t,
            t_avg_off: c.t_avg_off,
            t_req: c.t_req,
            target: c.target,
            ramp_end: c.ramp_end,
            oncoming_command: 0.0,
            handover: 0.0,
            hold_pressure: c.hold_pressure,
            hold_torque: p.torque_for_pressure(c.hold_pressure, p.static_friction_coefficient),
            slip_start: 0.0,
            slip_reference: 0.0,
            sync_speed: 0.0,
            integral: 0.0,
            balancing: false,
            offgoing_command: 0.0,
            sync_rate: 0.0,
            sync_correction: 0.0,
            queue_logged: false,
        });
        self.history.clear();
        self.torque_restoration = None;
        self.out.shift_command_time = t;
        self.out.torque_phase_start_time = -1.0;
        self.out.inertia_phase_start_time = -1.0;
        self.out.lockup_start_time = -1.0;
        self.out.shift_duration = -1.0;
        self.out.sampled_offgoing_torque = c.t_avg_off;
        self.out.required_torque = c.t_req;
        self.out.target_clutch_torque = c.target;
    }

    fn enter(&mut self, phase: Phase, t: f64, log: &mut dyn FnMut(Message<'_>)) {
        self.phase = phase;
        if let Some(s) = &mut self.shift {
            s.phase_start = t;
        }
        log(Message::Event(format_args!("phase {} ({}) at t={t:.3} s", phase as i32, phase.name())));
    }

    /// One sample at time `t` with inputs `inputs`.
    pub fn sample(&mut self, t: f64, inputs: &Inputs, log: &mut dyn FnMut(Message<'_>)) {
        let p = self.params;
        let eps = 1e-6 * p.sample_period;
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
        match self.shift.map(|s| s.kind) {
            Some(ShiftType::PowerOnDownshift | ShiftType::CoastDownshift) => {
                self.advance_downshift_phases(&p, t, &u, eps, log)
            }
            _ => self.advance_phases(&p, t, &u, eps, log),
        }
        self.shift_outputs();

        // Commands of the (new) phase.
        let Some(s) = self.shift else {
            self.steady_outputs(&u);
            return;
        };
        self.shift_commands(&p, t, &u, &s, eps);
    }
}
