//! Downshifts 4→3 (docs/MODEL.md §3, "Downshifts").
//!
//! * **Power-on** (kickdown: the engaged clutch carries engine torque): the inertia phase comes
//!   first. The off-going clutch 2 is slipped, its torque set so that the engine, at the driver's
//!   throttle, rises along a raised-cosine reference to a small positive slip above 3rd's
//!   synchronous speed; clutch 1 waits at its kiss point (no drag against the rising
//!   engine). At synchronism the torque phase hands the engine torque from clutch 2 to clutch 1,
//!   which engages with a small positive slip (no negative torque, no tie-up).
//! * **Coast** (the engaged clutch drags the engine, T_avg,off ≤ 0): the torque phase comes first,
//!   as in an upshift (the torque flows from the wheels): clutch 1 takes the drag torque over
//!   while clutch 2 ramps off. Then clutch 1 pulls the engine up to 3rd's speed along the same
//!   reference, optionally helped by a throttle blip (`downshift_blip_fraction`).
//!
//! Phases: 0 → 1 preparation → 3 inertia → 2 torque → 4 lock-up → 0 (power-on), and
//! 0 → 1 → 2 → 3 → 4 → 0 (coast), so `shift_phase` keeps its meaning.

use super::super::params::{ControllerParams, ShiftType};
use super::clutch::ClutchCommand;
use super::engine::{least_squares_line, throttle_for_torque};
use super::{Controller, Inputs, Message, Phase, ShiftCommand};

/// Time constant of the correction of the predicted synchronous speed (s).
const SYNC_CORRECTION_TIME: f64 = 0.1;

/// The raised cosine from 0 to 1 over [0, `duration`] at `since`: (value, rate per second).
/// Zero rate at both ends: the engine speed reference starts and arrives without a kink.
fn raised_cosine(since: f64, duration: f64) -> (f64, f64) {
    if duration <= 0.0 || since >= duration {
        return (1.0, 0.0);
    }
    let angle = std::f64::consts::PI * (since / duration).max(0.0);
    (0.5 - 0.5 * libm::cos(angle), 0.5 * std::f64::consts::PI / duration * libm::sin(angle))
}

impl Controller {
    /// Start a 4→3 downshift at sample time `t`: power-on when the engine drives (a positive
    /// engine torque), coast when it is dragged. The torque estimate gives the size of the torque the
    /// off-going clutch carries (W2011 Eqs. 11-13 estimate |T_C|), the engine torque its sign.
    pub(super) fn start_downshift(&mut self, t: f64, u: &Inputs, reason: &str, log: &mut dyn FnMut(Message<'_>)) {
        let p = self.params;
        let off = Self::clutch_of(self.gear);
        let estimate = self.engaged_torque.unwrap_or(u.torque_estimate(off));
        let t_avg_off = if estimate.is_finite() {
            estimate
        } else if u.engine_torque.is_finite() {
            let engine = u.engine_torque;
            self.warn(log, format_args!("shift at t={t:.3} s: the off-going torque estimate is {estimate} N.m; using the engine torque {engine:.1} N.m"));
            engine
        } else {
            self.warn(log, format_args!("shift at t={t:.3} s: neither the torque estimate nor the engine torque is finite; assuming 0 N.m (a coast downshift)"));
            0.0
        };
        let power_on = u.engine_torque > 0.0;
        let kind = if power_on { ShiftType::PowerOnDownshift } else { ShiftType::CoastDownshift };
        let magnitude = t_avg_off.abs();
        let t_avg_off = if power_on { magnitude } else { -magnitude };
        let hold_pressure =
            p.pressure_for_torque(magnitude, p.static_friction_coefficient) + p.offgoing_pressure_margin;
        // The drum-side torque the on-coming clutch takes over (coast: in the torque phase; power-on:
        // at synchronism, updated to the engine torque then).
        let t_req = p.torque_estimate_gain * magnitude;
        let to_gear = self.gear - 1;
        let ramp_end = p.handover_torque_ratio * t_req;
        self.begin_shift(ShiftCommand { kind, to_gear, t_avg_off, t_req, target: t_req, ramp_end, hold_pressure }, t);
        let (from, name) = (self.gear, kind.name().replace('_', " "));
        log(Message::Event(format_args!(
            "{reason}: {name} {from}->{} at t={t:.3} s (T_avg,off = {t_avg_off:.1} N.m)",
            from - 1
        )));
        self.enter(Phase::Preparation, t, log);
    }

    /// The phase transitions of a downshift (several may happen at one sample).
    pub(super) fn advance_downshift_phases(
        &mut self,
        p: &ControllerParams,
        t: f64,
        u: &Inputs,
        eps: f64,
        log: &mut dyn FnMut(Message<'_>),
    ) {
        for _ in 0..5 {
            let Some(s) = self.shift else { break };
            let since = t - s.phase_start;
            // Negative before synchronism: the drum is slower than 3rd's input shaft.
            let slip = u.drum_speed - p.gear_ratio(s.on) * u.transmission_speed;
            let power_on = s.kind == ShiftType::PowerOnDownshift;
            let timeout = since > p.max_inertia_phase_time + eps;
            match self.phase {
                Phase::Preparation if since >= p.preparation_time - eps => {
                    if power_on {
                        self.start_downshift_inertia_phase(p, t, u, log);
                    } else {
                        self.out.torque_phase_start_time = t;
                        self.enter(Phase::TorquePhase, t, log);
                    }
                }
                Phase::InertiaPhase => {
                    // The slip against the predicted synchronous speed of the reference (the raw
                    // one swings by tens of rad/s with the 38 Hz mode).
                    let smooth = u.drum_speed - s.predicted_sync(since) - s.sync_correction;
                    let target = if power_on { 0.0 } else { -p.lockup_slip_threshold };
                    // Coast: the plant's lock of the on-coming clutch is synchronism too (the vehicle
                    // decelerates harder than predicted once that clutch brakes it).
                    let synchronised = smooth >= target || (!power_on && u.locked(s.on));
                    if !(synchronised || timeout) {
                        break;
                    }
                    if !synchronised {
                        self.warn_timeout("inertia", t, slip, log);
                    }
                    if power_on {
                        self.start_downshift_torque_phase(p, t, u, log);
                    } else {
                        self.lock_up(t, u, &s, log);
                    }
                }
                Phase::TorquePhase if power_on => {
                    let holds = u.locked(s.on) || slip.abs() < p.lockup_slip_threshold;
                    let released = u.torque_estimate(s.off) <= p.offgoing_release_torque;
                    let done = since >= p.downshift_torque_phase_time - eps && holds && released;
                    if !(done || timeout) {
                        break;
                    }
                    if !done {
                        self.warn_timeout("torque", t, slip, log);
                    }
                    self.lock_up(t, u, &s, log);
                }
                Phase::TorquePhase => {
                    // Coast: the off-going clutch has handed its torque over (the estimate is a
                    // magnitude), or the ramps are done.
                    let carried = u.torque_estimate(s.off);
                    if !((since > eps && carried <= p.offgoing_release_torque) || since >= p.torque_phase_time - eps) {
                        break;
                    }
                    self.start_downshift_inertia_phase(p, t, u, log);
                }
                Phase::LockUp if since >= p.lockup_time - eps => self.enter(Phase::Steady, t, log),
                _ => break,
            }
        }
    }

    fn warn_timeout(&mut self, phase: &str, t: f64, slip: f64, log: &mut dyn FnMut(Message<'_>)) {
        let limit = self.params.max_inertia_phase_time;
        self.warn(log, format_args!(
            "downshift {phase} phase longer than max_inertia_phase_time = {limit} s (on-coming slip {slip:.2} rad/s): next phase forced at t={t:.3} s"
        ));
    }

    /// The inertia phase's start: the synchronous speed predicted from the least-squares line of
    /// the transmission speed, and the slip reference from the on-coming clutch's slip against it.
    fn start_downshift_inertia_phase(
        &mut self,
        p: &ControllerParams,
        t: f64,
        u: &Inputs,
        log: &mut dyn FnMut(Message<'_>),
    ) {
        self.out.inertia_phase_start_time = t;
        let (alpha_t, fit_end) = if self.history.len() >= 2 {
            least_squares_line(&self.history, p.sample_period)
        } else {
            (0.0, u.transmission_speed)
        };
        let sh = self.shift.as_mut().unwrap();
        let ratio = p.gear_ratio(sh.on);
        sh.sync_speed = ratio * fit_end;
        sh.sync_rate = ratio * alpha_t;
        sh.sync_correction = 0.0;
        sh.slip_start = (u.drum_speed - sh.sync_speed).min(0.0);
        sh.integral = 0.0;
        self.enter(Phase::InertiaPhase, t, log);
    }

    /// Power-on: the torque phase at synchronism, the on-coming clutch ramping to the engine
    /// torque while the off-going one ramps from its last command to 0.
    fn start_downshift_torque_phase(
        &mut self,
        p: &ControllerParams,
        t: f64,
        u: &Inputs,
        log: &mut dyn FnMut(Message<'_>),
    ) {
        self.out.torque_phase_start_time = t;
        let sh = self.shift.as_mut().unwrap();
        sh.handover = sh.offgoing_command;
        sh.target = p.torque_estimate_gain * u.engine_torque.max(0.0);
        sh.ramp_end = p.handover_torque_ratio * sh.target;
        sh.oncoming_command = 0.0;
        self.out.required_torque = sh.target;
        self.out.target_clutch_torque = sh.target;
        self.enter(Phase::TorquePhase, t, log);
    }

    /// Commands of a downshift's torque or inertia phase. Returns the throttle.
    pub(super) fn downshift_commands(&mut self, p: &ControllerParams, u: &Inputs, since: f64) -> f64 {
        let s = self.shift.unwrap();
        let ts = p.sample_period;
        match (s.kind, self.phase) {
            (ShiftType::PowerOnDownshift, Phase::InertiaPhase) => {
                let torque = self.offgoing_speed_control(u, since, ts);
                // While it still sticks, the torque is its static capacity (μ_S): it breaks away
                // when the command falls below what it carries, and slips on with the same torque.
                let off = if u.locked(s.off) {
                    let pressure = p.pressure_for_torque(torque, p.static_friction_coefficient);
                    let floor = p.kiss_point_pressure() + p.kiss_point_margin;
                    ClutchCommand { pressure: pressure.max(floor), current: None, torque }
                } else {
                    self.kinetic(torque)
                };
                self.apply(s.off, off);
                self.apply(s.on, self.at_kiss_point());
                u.accelerator_pedal
            }
            (ShiftType::PowerOnDownshift, Phase::TorquePhase) => {
                let (r, _) = raised_cosine(since, p.downshift_torque_phase_time);
                let on = self.kinetic(r * s.ramp_end);
                self.apply(s.on, on);
                // The off-going clutch gives up what the on-coming one has taken (its estimate), so
                // that the two hold the engine at synchronism; once the on-coming clutch has locked
                // (it then carries whatever is left) it ramps off in the rest of
                // downshift_torque_phase_time.
                let rest = if u.locked(s.on) {
                    (1.0 - r) * s.handover
                } else {
                    (s.handover - u.torque_estimate(s.on)).max(0.0)
                };
                let off = if rest <= p.offgoing_release_torque { Self::open() } else { self.kinetic(rest) };
                self.apply(s.off, off);
                u.accelerator_pedal
            }
            (_, Phase::TorquePhase) => {
                // Coast: the upshift's handover (the torque flows from the wheels).
                self.torque_phase_commands(p, u, &s, since, ts);
                u.accelerator_pedal
            }
            _ => {
                let (torque, throttle) = self.oncoming_speed_control(u, since, ts);
                let on = self.kinetic(torque);
                self.apply(s.on, on);
                self.apply(s.off, Self::open());
                throttle
            }
        }
    }

    /// The on-coming clutch of a power-on downshift before synchronism: filled to its kiss point
    /// (the piston on the plates, no clamp force), so that it is ready but does not drag against
    /// the rising engine.
    pub(super) fn at_kiss_point(&self) -> ClutchCommand {
        ClutchCommand { pressure: self.params.kiss_point_pressure(), current: None, torque: 0.0 }
    }

    /// The slip reference of a downshift's inertia phase, from its start slip to `end` along the
    /// raised cosine of `downshift_inertia_phase_time`: (engine speed reference, its rate of
    /// change). The synchronous speed is the one predicted at the phase start: the new gear's
    /// ratio times the least-squares line of the transmission speed (start value and slope,
    /// `start_downshift_inertia_phase`). No measured transmission speed enters the clutch
    /// command: its 38 Hz ripple, fed back through the hydraulic lag, would pump that mode up.
    fn downshift_reference(&mut self, since: f64, end: f64) -> (f64, f64) {
        let p = &self.params;
        let ts = p.sample_period;
        let (_, fit_end) = least_squares_line(&self.history, ts);
        let s = self.shift.as_mut().unwrap();
        // The prediction drifts when the vehicle's acceleration changes in the phase (the
        // power-on torque sag): a slow correction towards the least-squares line (time constant
        // SYNC_CORRECTION_TIME, 25 times longer than the 38 Hz period) follows the drift.
        let a = ts / (SYNC_CORRECTION_TIME + ts);
        let measured = p.gear_ratio(s.on) * fit_end - s.predicted_sync(since);
        s.sync_correction += a * (measured - s.sync_correction);
        let (w, rate_w) = raised_cosine(since, p.downshift_inertia_phase_time);
        let span = end - s.slip_start;
        let reference = s.predicted_sync(since) + s.sync_correction + s.slip_start + w * span;
        self.out.engine_speed_reference = reference;
        (reference, s.sync_rate + rate_w * span)
    }

    /// Power-on inertia phase: the off-going clutch torque that lets the engine, at the driver's
    /// throttle, follow the reference up to `lockup_slip_threshold` above 3rd's synchronous speed.
    /// Drum balance (I_E + I_D) dω_E/dt = T_E − T_off, with PI on the engine speed error.
    fn offgoing_speed_control(&mut self, u: &Inputs, since: f64, ts: f64) -> f64 {
        let end = self.params.lockup_slip_threshold;
        let (reference, rate) = self.downshift_reference(since, end);
        let p = &self.params;
        let s = self.shift.as_mut().unwrap();
        let error = reference - u.engine_speed;
        let feed_forward = u.engine_torque - p.input_inertia() * rate;
        let unclamped = feed_forward - p.speed_controller_gain * error - p.speed_controller_integral_gain * s.integral;
        let torque = unclamped.clamp(0.0, s.hold_torque);
        // Anti-windup: integrate only while the torque is not saturated against the error.
        let saturated = (torque <= 0.0 && error > 0.0) || (torque >= s.hold_torque && error < 0.0);
        if !saturated {
            s.integral += error * ts;
        }
        s.offgoing_command = torque;
        self.out.engine_torque_demand = self.map.torque(u.accelerator_pedal, u.engine_speed);
        torque
    }

    /// Coast inertia phase: the on-coming clutch torque that pulls the engine up along the
    /// reference to 3rd's synchronous speed, (I_E + I_D) dω_E/dt = T_E + T_on, with PI on the
    /// engine speed error; a share `downshift_blip_fraction` of the speed-up torque comes from a
    /// throttle blip. Returns (clutch torque, throttle).
    fn oncoming_speed_control(&mut self, u: &Inputs, since: f64, ts: f64) -> (f64, f64) {
        let (reference, rate) = self.downshift_reference(since, 0.0);
        let p = self.params;
        let speed_up = p.input_inertia() * rate;
        let driver = self.map.torque(u.accelerator_pedal, u.engine_speed);
        let blip = p.downshift_blip_fraction * speed_up.max(0.0);
        let throttle = if blip > 0.0 {
            throttle_for_torque(&self.map, driver + blip, u.engine_speed)
        } else {
            u.accelerator_pedal
        };
        let s = self.shift.as_mut().unwrap();
        let error = reference - u.engine_speed;
        let unclamped = speed_up - u.engine_torque
            + p.speed_controller_gain * error
            + p.speed_controller_integral_gain * s.integral;
        let torque = unclamped.max(0.0);
        if !(torque <= 0.0 && error < 0.0) {
            s.integral += error * ts;
        }
        self.out.engine_torque_demand = driver + blip;
        (torque, throttle)
    }
}
