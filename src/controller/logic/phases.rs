//! The commands of each shift phase: clutch commands, throttle and the diagnostics outputs.

use super::super::params::{Actuation, ControllerParams, ShiftType, TorquePhaseMode};
use super::clutch::ClutchCommand;
use super::engine::{least_squares_line, throttle_for_torque};
use super::{history_len, Controller, Inputs, Phase, Shift};

/// On-coming torque command in the inertia phase, `since` its start: from the handover torque to
/// the target along a raised-cosine ramp of `ramp_time` (a smooth rise leaves little of the 38 Hz
/// transmission-vehicle mode behind: its residual falls as 1/(f T)² against 1/(f T) of a linear ramp).
fn oncoming_torque(s: &Shift, since: f64, ramp_time: f64) -> f64 {
    let x = if ramp_time > 0.0 { (since / ramp_time).clamp(0.0, 1.0) } else { 1.0 };
    let w = 0.5 - 0.5 * libm::cos(std::f64::consts::PI * x);
    s.handover + w * (s.target - s.handover)
}

impl Controller {
    /// Commands of the shift's (new) phase, after this sample's transitions.
    pub(super) fn shift_commands(&mut self, p: &ControllerParams, t: f64, u: &Inputs, s: &Shift, eps: f64) {
        let ts = p.sample_period;
        // Transmission-speed history of the shift (from its command on, so that the inertia
        // phase starts with a full least-squares window).
        self.history.push(u.transmission_speed);
        if self.history.len() > history_len(p) {
            self.history.remove(0);
        }
        let slip = u.drum_speed - p.gear_ratio(s.on) * u.transmission_speed;
        let since = t - s.phase_start;
        self.out.engine_speed_reference = u.engine_speed;
        self.out.engine_torque_demand = self.map.torque(u.accelerator_pedal, u.engine_speed);
        self.out.torque_balancing_active = false;
        self.out.oncoming_slip_speed = if self.phase == Phase::Steady { 0.0 } else { slip };
        let throttle = match self.phase {
            Phase::Steady | Phase::LockUp => self.engaged_commands(p, t, u),
            Phase::Preparation => {
                self.preparation_commands(p, s, since, eps);
                u.accelerator_pedal
            }
            _ if s.kind != ShiftType::Upshift => self.downshift_commands(p, u, since),
            Phase::TorquePhase => {
                self.torque_phase_commands(p, u, s, since, ts);
                u.accelerator_pedal
            }
            Phase::InertiaPhase => self.inertia_phase_commands(p, u, s, slip, since, ts),
        };
        self.out.throttle = throttle.clamp(0.0, 1.0);
        self.out.shift_phase = self.phase as i32;
        self.out.current_gear = self.gear;
    }

    /// Steady or lock-up (of a shift): the engaged clutch full, the other open, and the torque
    /// restoration after lock-up. Returns the throttle.
    fn engaged_commands(&mut self, p: &ControllerParams, t: f64, u: &Inputs) -> f64 {
        let mut throttle = u.accelerator_pedal;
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
        throttle
    }

    /// Preparation: the off-going clutch held just above its torque, the on-coming one filled
    /// (fast fill, then the kiss point plus its margin; the bare kiss point for a power-on downshift, whose on-coming
    /// clutch must not drag before synchronism).
    fn preparation_commands(&mut self, p: &ControllerParams, s: &Shift, since: f64, eps: f64) {
        let hold = ClutchCommand { pressure: s.hold_pressure, current: None, torque: s.hold_torque };
        self.apply(s.off, hold);
        let fill = if since < p.fast_fill_time - eps && p.actuation == Actuation::Hydraulic {
            ClutchCommand { pressure: 0.0, current: Some(p.fast_fill_current), torque: 0.0 }
        } else if s.kind == ShiftType::PowerOnDownshift {
            self.at_kiss_point()
        } else {
            ClutchCommand { pressure: p.kiss_point_pressure() + p.kiss_point_margin, current: None, torque: 0.0 }
        };
        self.apply(s.on, fill);
    }

    /// Torque phase: the on-coming torque ramps up while the off-going clutch's ramps down.
    pub(super) fn torque_phase_commands(&mut self, p: &ControllerParams, u: &Inputs, s: &Shift, since: f64, ts: f64) {
        let r = self.handover_fraction(since);
        let command = self.oncoming_torque_phase_command(u, ts);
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

    /// Inertia phase: engine speed control, the on-coming clutch along its ramp (with the optional
    /// active damping), the off-going clutch open. Returns the throttle.
    fn inertia_phase_commands(
        &mut self,
        p: &ControllerParams,
        u: &Inputs,
        s: &Shift,
        slip: f64,
        since: f64,
        ts: f64,
    ) -> f64 {
        let throttle = self.speed_control(u, slip, ts);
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
        let on = self
            .kinetic((oncoming_torque(s, since, p.target_ramp_time) - p.oncoming_damping_gain * deviation).max(0.0));
        self.apply(s.on, on);
        self.apply(s.off, Self::open());
        throttle
    }

    /// Fraction of the torque-phase ramps done `since` the torque-phase start (1 in step mode).
    pub(super) fn handover_fraction(&self, since: f64) -> f64 {
        let p = &self.params;
        match p.torque_phase_mode {
            TorquePhaseMode::Ramp if p.torque_phase_time > 0.0 => (since / p.torque_phase_time).clamp(0.0, 1.0),
            _ => 1.0,
        }
    }

    /// Torque phase: the on-coming torque command of this sample. It ramps towards `ramp_end` in
    /// `torque_phase_time`, but never faster than the off-going clutch's remaining torque divided
    /// by `handover_tracking_time`: the off-going torque then decays smoothly to zero instead of
    /// being cut while it still carries load (which would ring the 38 Hz mode). (The torque
    /// estimate is a magnitude, W2011 Eqs. 11-13: the same for a coast downshift.)
    pub(super) fn oncoming_torque_phase_command(&mut self, u: &Inputs, ts: f64) -> f64 {
        let p = &self.params;
        let s = self.shift.as_mut().unwrap();
        if p.torque_phase_mode == TorquePhaseMode::Step || p.torque_phase_time <= 0.0 {
            s.oncoming_command = s.ramp_end;
            return s.oncoming_command;
        }
        let ramp_rate = s.ramp_end / p.torque_phase_time;
        let carried = if u.locked(s.off) { u.torque_estimate(s.off).max(0.0) } else { 0.0 };
        let rate =
            if p.handover_tracking_time > 0.0 { ramp_rate.min(carried / p.handover_tracking_time) } else { ramp_rate };
        s.oncoming_command = (s.oncoming_command + rate * ts).min(s.ramp_end);
        s.oncoming_command
    }
}
