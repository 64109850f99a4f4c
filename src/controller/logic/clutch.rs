//! Clutch commands: pressure, solenoid current, piston force and torque of a clutch under the
//! actuation mode (the maps of [`ControllerParams`](super::super::params::ControllerParams)).

use super::super::params::Actuation;
use super::{Controller, Inputs};

/// Clutch command of one sample: a pressure (Pa) and, for the fast fill, a current override.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ClutchCommand {
    pub(super) pressure: f64,
    pub(super) current: Option<f64>,
    pub(super) torque: f64,
}

impl Controller {
    /// Pressure, current and force of a clutch command under the actuation mode.
    pub(super) fn apply(&mut self, k: usize, c: ClutchCommand) {
        let p = &self.params;
        let (current, pressure) = match c.current {
            Some(i) => (i.clamp(0.0, p.max_current), self.pressure_for_current(i).max(0.0)),
            None => (p.current_for_pressure(c.pressure), c.pressure.max(0.0)),
        };
        let force = p.force_for_pressure(pressure);
        let o = &mut self.out;
        let [pressure_command, solenoid_current, force_command, torque_command] = match k {
            0 => [
                &mut o.clutch1_pressure_command,
                &mut o.clutch1_solenoid_current,
                &mut o.clutch1_force_command,
                &mut o.clutch1_torque_command,
            ],
            _ => [
                &mut o.clutch2_pressure_command,
                &mut o.clutch2_solenoid_current,
                &mut o.clutch2_force_command,
                &mut o.clutch2_torque_command,
            ],
        };
        *pressure_command = pressure;
        *solenoid_current = current;
        *force_command = force;
        *torque_command = c.torque;
    }

    /// `params.pressure_for_current(current)`, with the full current's value cached (bit for bit
    /// the same: the same function of the same numbers).
    pub(super) fn pressure_for_current(&self, current: f64) -> f64 {
        if current.to_bits() == self.params.max_current.to_bits() {
            self.full_current_pressure
        } else {
            self.params.pressure_for_current(current)
        }
    }

    pub(super) fn full(&self) -> ClutchCommand {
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

    pub(super) fn open() -> ClutchCommand {
        ClutchCommand { pressure: 0.0, current: Some(0.0), torque: 0.0 }
    }

    /// Kinetic-torque command (a slipping clutch).
    pub(super) fn kinetic(&self, torque: f64) -> ClutchCommand {
        let p = &self.params;
        let floor = p.kiss_point_pressure() + p.kiss_point_margin;
        ClutchCommand {
            pressure: p.pressure_for_torque(torque, p.kinetic_friction_coefficient).max(floor),
            current: None,
            torque,
        }
    }

    /// Steady in `self.gear`: engaged clutch full, the other open, throttle from the pedal.
    pub(super) fn steady_outputs(&mut self, u: &Inputs) {
        let k = Self::clutch_of(self.gear);
        let full = self.full();
        self.apply(k, full);
        self.apply(1 - k, Self::open());
        self.out.throttle = u.accelerator_pedal;
        self.out.engine_speed_reference = u.engine_speed;
        self.out.engine_torque_demand = self.map.torque(u.accelerator_pedal, u.engine_speed);
        self.out.torque_balancing_active = false;
        self.out.shift_phase = self.phase as i32;
        self.out.current_gear = self.gear;
    }
}
