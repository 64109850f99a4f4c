//! The inputs of a sample and the shift requests: sanitising, the engaged clutch's torque
//! estimate, the time trigger and `requested_gear`, and the start of an upshift.

use super::super::params::{ShiftType, TargetTorqueMode};
use super::{Controller, Inputs, Message, Phase, ShiftCommand};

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
            clutch1_pressure: fix("clutch1_pressure", u.clutch1_pressure, g.clutch1_pressure),
            clutch2_pressure: fix("clutch2_pressure", u.clutch2_pressure, g.clutch2_pressure),
            clutch1_torque_estimate: fix(
                "clutch1_torque_estimate",
                u.clutch1_torque_estimate,
                g.clutch1_torque_estimate,
            ),
            clutch2_torque_estimate: fix(
                "clutch2_torque_estimate",
                u.clutch2_torque_estimate,
                g.clutch2_torque_estimate,
            ),
            engine_torque: fix("engine_torque", u.engine_torque, g.engine_torque),
            clutch1_locked: u.clutch1_locked,
            clutch2_locked: u.clutch2_locked,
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
        let x = u.torque_estimate(Self::clutch_of(self.gear));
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
        let p = self.params;
        let off = Self::clutch_of(self.gear);
        let on = 1 - off;
        let ratio = p.gear_ratio(off) / p.gear_ratio(on);
        let estimate = self.engaged_torque.unwrap_or(u.torque_estimate(off));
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
        let to_gear = self.gear + 1;
        self.begin_shift(
            ShiftCommand { kind: ShiftType::Upshift, to_gear, t_avg_off, t_req, target, ramp_end, hold_pressure },
            t,
        );
        log(Message::Event(format_args!(
            "{reason}: upshift {}->{} at t={t:.3} s (T_avg,off = {t_avg_off:.1} N.m, T_req = {t_req:.1} N.m, target {target:.1} N.m)",
            self.gear,
            self.gear + 1
        )));
        self.enter(Phase::Preparation, t, log);
    }

    /// Start a shift from the engaged gear to `to_gear` (the other gear) at sample time `t`.
    fn start_shift(&mut self, t: f64, u: &Inputs, to_gear: i32, reason: &str, log: &mut dyn FnMut(Message<'_>)) {
        if to_gear > self.gear {
            self.start_upshift(t, u, reason, log);
        } else {
            self.start_downshift(t, u, reason, log);
        }
    }

    /// Shift requests of this sample: the time trigger, a request queued during the last shift,
    /// and changes of `requested_gear`. A change during a shift is queued (one message per
    /// shift): a shift is never reversed half-way, and the queued gear is shifted to at the first
    /// steady sample after it.
    pub(super) fn requests(&mut self, t: f64, u: &Inputs, eps: f64, log: &mut dyn FnMut(Message<'_>)) {
        let p = &self.params;
        if p.shift_start_time >= 0.0 && !self.time_trigger_done && t >= p.shift_start_time - eps {
            self.time_trigger_done = true;
            if self.phase == Phase::Steady {
                let other = if self.gear == 3 { 4 } else { 3 };
                self.start_shift(t, u, other, "shift_start_time", log);
            } else {
                let (start, gear, phase) = (p.shift_start_time, self.gear, self.phase as i32);
                self.warn(
                    log,
                    format_args!(
                        "shift_start_time = {start} s: no shift (gear {gear}, phase {phase}: a shift is in progress)"
                    ),
                );
            }
        }
        if self.phase == Phase::Steady {
            if let Some(queued) = self.queued_gear.take() {
                if queued != self.gear {
                    self.start_shift(t, u, queued, "queued requested_gear", log);
                }
            }
        }
        let r = u.requested_gear;
        if r != 3 && r != 4 {
            if !self.warned.bad_gear {
                self.warned.bad_gear = true;
                self.warn(log, format_args!("requested_gear = {r} at t={t:.3} s is not a gear of this transmission (3 or 4): ignored (warned once)"));
            }
            self.last_requested_gear = r;
            return;
        }
        if r == self.last_requested_gear {
            return;
        }
        // A change from a value that was no gear (an input not yet connected) makes the input
        // valid: it is the reference the next change requests from, not a request.
        let was_valid = matches!(self.last_requested_gear, 3 | 4);
        self.last_requested_gear = r;
        if !was_valid {
            return;
        }
        let shifting = if self.phase == Phase::Steady { None } else { self.shift };
        let Some(s) = shifting else {
            if r != self.gear {
                self.start_shift(t, u, r, "requested_gear", log);
            }
            return;
        };
        if r == s.to_gear {
            self.queued_gear = None;
            return;
        }
        self.queued_gear = Some(r);
        if !s.queue_logged {
            self.shift.as_mut().unwrap().queue_logged = true;
            log(Message::Event(format_args!(
                "requested_gear = {r} at t={t:.3} s during the {}->{} shift (phase {} ({})): queued; the shift to {r} starts when this one has ended",
                Self::gear_of(s.off),
                s.to_gear,
                self.phase as i32,
                self.phase.name()
            )));
        }
    }
}
