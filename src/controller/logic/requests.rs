//! The inputs of a sample and the shift requests: sanitising, the engaged clutch's torque
//! estimate, the time trigger and `requested_gear`, and the start of an upshift.

use super::super::params::TargetTorqueMode;
use super::{Controller, Inputs, Message, Phase, Shift};

impl Controller {
    /// Replace non-finite inputs by the last good value (warn once); clamp the pedal.
    pub(super) fn sanitize(&mut self, u: &Inputs, log: &mut dyn FnMut(Message<'_>), may_warn: bool) -> Inputs {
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

    /// One sample of the first-order low-pass of the engaged clutch's torque estimate (started at
    /// the first sample in the gear; a non-finite estimate leaves it unchanged).
    pub(super) fn filter_engaged_torque(&mut self, u: &Inputs) {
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
    pub(super) fn requests(&mut self, t: f64, u: &Inputs, eps: f64, log: &mut dyn FnMut(Message<'_>)) {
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
}
