//! The phase machine: the transitions of a sample (0 steady → 1 preparation → 2 torque phase →
//! 3 inertia phase → 4 lock-up → 0 in the new gear).

use super::super::params::ControllerParams;
use super::{Controller, Inputs, Message, Phase, Shift};

impl Controller {
    /// Phase transitions (several may happen at one sample when a duration is 0).
    pub(super) fn advance_phases(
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
            let slip = u.drum_speed - p.gear_ratio(s.on) * u.transmission_speed;
            let handed_over = self.phase == Phase::TorquePhase && self.handed_over(since, u, eps);
            match self.phase {
                Phase::Preparation if since >= p.preparation_time - eps => {
                    self.out.torque_phase_start_time = t;
                    self.enter(Phase::TorquePhase, t, log);
                }
                Phase::TorquePhase if handed_over => self.start_inertia_phase(p, t, u, &s, slip, log),
                Phase::InertiaPhase => {
                    let synchronised = u.locked(s.on) || slip.abs() < p.lockup_slip_threshold || slip <= 0.0;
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
                    self.lock_up(t, u, &s, log);
                }
                Phase::LockUp if since >= p.lockup_time - eps => {
                    self.enter(Phase::Steady, t, log);
                }
                _ => break,
            }
        }
    }

    /// Torque phase → inertia phase: the handover torque and the slip reference's start.
    fn start_inertia_phase(
        &mut self,
        p: &ControllerParams,
        t: f64,
        u: &Inputs,
        s: &Shift,
        slip: f64,
        log: &mut dyn FnMut(Message<'_>),
    ) {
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

    /// Inertia phase → lock-up: the new gear, the shift's times, the torque restoration's start.
    pub(super) fn lock_up(&mut self, t: f64, u: &Inputs, s: &Shift, log: &mut dyn FnMut(Message<'_>)) {
        self.gear = s.to_gear;
        self.engaged_torque = None;
        self.out.lockup_start_time = t;
        self.out.shift_duration = t - s.command_time;
        self.out.shift_count += 1;
        self.torque_restoration = Some((t, self.map.torque(self.out.throttle, u.engine_speed)));
        self.enter(Phase::LockUp, t, log);
    }

    /// Has the off-going clutch handed its torque over? Its torque estimate has fallen to
    /// `offgoing_release_torque`, or the ramps are done (it is released by its pressure).
    fn handed_over(&self, since: f64, u: &Inputs, eps: f64) -> bool {
        let p = &self.params;
        let s = self.shift.as_ref().unwrap();
        let carried = u.torque_estimate(s.off);
        (since > eps && carried <= p.offgoing_release_torque) || since >= p.torque_phase_time - eps
    }
}
