//! The clutch circuit of docs/MODEL.md §2: seven pressure volumes, the spool and the piston (11
//! physical states), plus the coil current (the optional lag τ_i, 12th state) and the volume
//! that has flowed into the clutch (a quadrature state for diagnostics and the conservation
//! check), as one 13-vector; the hybrid parts (end stops, plate contact) as a [`Mode`].
//!
//! Hybrid handling:
//! * spool end stops ±x_max and the piston end stop x_p = 0 are located events with a stuck/free
//!   mode: while stuck, position is fixed at the stop and velocity 0 (both derivatives 0) until
//!   the net force pulls away (a located event on the force); impacts are inelastic (velocity
//!   set to 0, then stuck if the force presses into the stop, free otherwise);
//! * plate contact x_p = X_0 is located (the pack force has a kink there) and held as a flag,
//!   so that the right-hand side is smooth inside every integration step;
//! * vapour limit: pressures are gauge and may not fall below `vapour_pressure` (−1 bar). The
//!   flows and forces see max(P, p_vap) and after every accepted step each pressure state is
//!   projected onto P ≥ p_vap. Physically, an outflow from a volume at the vapour limit is
//!   cavitation (the vapour volume is not tracked: the liquid volume deficit is forgotten).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::orifice::{circle_area, edge_area, flow_coefficient, orifice_flow, root_law};
use super::params::{InitialState, Params};
use crate::clone_reuse::clone_reusing_buffers;
use crate::solver::stiff::{self, Kept, Settings, StiffSystem};
use crate::solver::{Outcome, SolverStats};

/// Length of the state vector.
pub const N: usize = 13;
/// Number of event functions.
pub const NE: usize = 4;

/// State indices.
pub mod ix {
    /// Supply gallery pressure P_s
    pub const PS: usize = 0;
    /// Control gallery pressure P_c
    pub const PC: usize = 1;
    /// Exhaust gallery pressure P_e
    pub const PE: usize = 2;
    /// Feedback chamber 1 (closing end, A₁) pressure P_f1
    pub const PF1: usize = 3;
    /// Feedback chamber 2 (opening end, A₂) pressure P_f2
    pub const PF2: usize = 4;
    /// Outlet line pressure P_o
    pub const PO: usize = 5;
    /// Clutch chamber pressure P_k
    pub const PK: usize = 6;
    /// Spool position x (+ opens supply → control)
    pub const X: usize = 7;
    /// Spool velocity
    pub const V: usize = 8;
    /// Piston position x_p
    pub const XP: usize = 9;
    /// Piston velocity
    pub const VP: usize = 10;
    /// Coil current (state only when coil_time_constant > 0)
    pub const I: usize = 11;
    /// Volume that has entered the clutch chamber, ∫ Q_l dt
    pub const VIN: usize = 12;
}
use ix::*;

pub type State = SVector<f64, N>;

/// Spool mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpoolMode {
    Free,
    /// Stuck at −x_max (exhaust edge fully open).
    AtExhaustStop,
    /// Stuck at +x_max (supply edge fully open).
    AtSupplyStop,
}

/// Piston mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PistonMode {
    Free,
    /// Stuck on its end stop x_p = 0.
    AtStop,
}

/// The discrete part of the hybrid state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mode {
    pub spool: SpoolMode,
    pub piston: PistonMode,
    /// Piston on the plate pack (x_p ≥ X_0 side).
    pub contact: bool,
}

impl Default for Mode {
    fn default() -> Self {
        Mode { spool: SpoolMode::Free, piston: PistonMode::AtStop, contact: false }
    }
}

/// The inputs (modelDescription/ClutchHydraulics.xml), constant over a communication step: the
/// solenoid current command (A, clamped to [0, max_current]) and the line pressure P_L (Pa gauge).
pub use crate::generated::clutch_hydraulics::Inputs;
/// Every output of modelDescription/ClutchHydraulics.xml ([`Circuit::outputs`]).
pub use crate::generated::clutch_hydraulics::Outputs;

/// Parameters with their derived constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Circuit {
    pub params: Params,
    a1: f64,
    a2: f64,
    /// C_d √(2/ρ): times an area gives an orifice flow coefficient.
    kc: f64,
    k_in: f64,
    k_ex: f64,
    k_f: f64,
    k_o: f64,
    k_l: f64,
}

impl Circuit {
    pub fn new(params: Params) -> Result<Self, String> {
        params.validate()?;
        let kc = flow_coefficient(params.discharge_coefficient, 1.0, params.fluid_density);
        let k = |d: f64| kc * circle_area(d);
        Ok(Circuit {
            a1: params.closing_feedback_area(),
            a2: params.opening_feedback_area(),
            kc,
            k_in: k(params.inlet_orifice_diameter),
            k_ex: k(params.exhaust_orifice_diameter),
            k_f: k(params.damping_orifice_diameter),
            k_o: k(params.outlet_orifice_diameter),
            k_l: k(params.feed_orifice_diameter),
            params,
        })
    }

    /// Clamp an input to its physical range.
    pub fn clamp_inputs(&self, inputs: Inputs) -> Inputs {
        Inputs {
            solenoid_current: inputs.solenoid_current.clamp(0.0, self.params.max_current),
            supply_pressure: inputs.supply_pressure.max(0.0),
        }
    }

    /// The effective solenoid current: the coil state with a lag, the command without.
    #[inline]
    fn current(&self, y: &State, inputs: &Inputs) -> f64 {
        if self.params.coil_time_constant > 0.0 {
            y[I]
        } else {
            inputs.solenoid_current
        }
    }

    #[inline]
    fn clamp_p(&self, p: f64) -> f64 {
        p.max(self.params.vapour_pressure)
    }

    /// Net spool force (without end-stop reaction).
    pub fn spool_force(&self, y: &State, inputs: &Inputs) -> f64 {
        let p = &self.params;
        p.solenoid_force_gain * self.current(y, inputs)
            - p.spool_spring_preload
            - p.spool_spring_stiffness * y[X]
            - p.spool_damping * y[V]
            - self.clamp_p(y[PF1]) * self.a1
            + self.clamp_p(y[PF2]) * self.a2
    }

    /// Plate-pack force F_pack (= the clamp force F_A) in `mode`.
    pub fn pack_force(&self, y: &State, mode: &Mode) -> f64 {
        if mode.contact {
            let p = &self.params;
            (p.plate_pack_stiffness * (y[XP] - p.contact_travel) + p.plate_pack_damping * y[VP]).max(0.0)
        } else {
            0.0
        }
    }

    /// Net piston force (without end-stop reaction).
    pub fn piston_force(&self, y: &State, mode: &Mode) -> f64 {
        let p = &self.params;
        self.clamp_p(y[PK]) * p.piston_area
            - p.return_spring_preload
            - p.return_spring_stiffness * y[XP]
            - p.piston_damping * y[VP]
            - self.pack_force(y, mode)
    }

    /// dy/dt in `mode`.
    pub fn rhs(&self, y: &State, inputs: &Inputs, mode: &Mode, f: &mut State) {
        let p = &self.params;
        let beta = p.bulk_modulus;
        let ptr = p.laminar_transition_pressure;
        let (ps, pc, pe) = (self.clamp_p(y[PS]), self.clamp_p(y[PC]), self.clamp_p(y[PE]));
        let (pf1, pf2, po, pk) = (self.clamp_p(y[PF1]), self.clamp_p(y[PF2]), self.clamp_p(y[PO]), self.clamp_p(y[PK]));
        let x = y[X];
        let q_in = orifice_flow(self.k_in, inputs.supply_pressure - ps, ptr).0;
        let q_sup = self.kc * edge_area(p.spool_diameter, x, p.radial_clearance).0 * root_law(ps - pc, ptr).0;
        let q_exh = self.kc * edge_area(p.spool_diameter, -x, p.radial_clearance).0 * root_law(pc - pe, ptr).0;
        let q_ex = orifice_flow(self.k_ex, pe, ptr).0;
        let q_f1 = orifice_flow(self.k_f, pc - pf1, ptr).0;
        let q_f2 = orifice_flow(self.k_f, pc - pf2, ptr).0;
        let q_o = orifice_flow(self.k_o, pc - po, ptr).0;
        let q_l = orifice_flow(self.k_l, po - pk, ptr).0;
        let v1 = p.feedback_chamber_volume - self.a1 * x;
        let v2 = p.feedback_chamber_volume + self.a2 * x;
        let vk = p.clutch_dead_volume + p.piston_area * y[XP];
        f[PS] = beta / p.supply_gallery_volume * (q_in - q_sup);
        f[PC] = beta / p.control_gallery_volume * (q_sup - q_exh - q_f1 - q_f2 - q_o);
        f[PE] = beta / p.exhaust_gallery_volume * (q_exh - q_ex);
        f[PF1] = beta / v1 * (q_f1 + self.a1 * y[V]);
        f[PF2] = beta / v2 * (q_f2 - self.a2 * y[V]);
        f[PO] = beta / p.outlet_line_volume * (q_o - q_l);
        f[PK] = beta / vk * (q_l - p.piston_area * y[VP]);
        if mode.spool == SpoolMode::Free {
            f[X] = y[V];
            f[V] = self.spool_force(y, inputs) / p.spool_mass;
        } else {
            f[X] = 0.0;
            f[V] = 0.0;
        }
        if mode.piston == PistonMode::Free {
            f[XP] = y[VP];
            f[VP] = self.piston_force(y, mode) / p.piston_mass;
        } else {
            f[XP] = 0.0;
            f[VP] = 0.0;
        }
        f[I] = if p.coil_time_constant > 0.0 { (inputs.solenoid_current - y[I]) / p.coil_time_constant } else { 0.0 };
        f[VIN] = q_l;
    }

    /// Event functions in `mode`, non-negative while the mode holds (an event occurs when one
    /// falls below 0): 0 spool at/into +x_max, 1 spool at/into −x_max, 2 piston at/off its stop,
    /// 3 plate contact.
    pub fn events(&self, y: &State, inputs: &Inputs, mode: &Mode, g: &mut SVector<f64, NE>) {
        let p = &self.params;
        let xm = p.spool_travel;
        match mode.spool {
            SpoolMode::Free => {
                g[0] = (xm - y[X]) / xm;
                g[1] = (y[X] + xm) / xm;
            }
            SpoolMode::AtSupplyStop => {
                g[0] = self.spool_force(y, inputs);
                g[1] = 1.0;
            }
            SpoolMode::AtExhaustStop => {
                g[0] = 1.0;
                g[1] = -self.spool_force(y, inputs);
            }
        }
        g[2] = match mode.piston {
            PistonMode::Free => y[XP] / p.contact_travel,
            PistonMode::AtStop => -self.piston_force(y, mode),
        };
        let d = (y[XP] - p.contact_travel) / p.contact_travel;
        g[3] = if mode.contact { d } else { -d };
    }

    /// Apply event `index` (located by the solver) to the state and mode; returns what happened
    /// (its Display is the log message, formatted only if someone logs it).
    pub fn apply_event(&self, index: usize, y: &mut State, inputs: &Inputs, mode: &mut Mode) -> Event {
        let p = &self.params;
        let xm = p.spool_travel;
        match index {
            0 | 1 => {
                let (stop, stuck, name) = if index == 0 {
                    (xm, SpoolMode::AtSupplyStop, "supply-side (+x_max)")
                } else {
                    (-xm, SpoolMode::AtExhaustStop, "exhaust-side (-x_max)")
                };
                if mode.spool == SpoolMode::Free {
                    let v = y[V];
                    y[X] = stop;
                    y[V] = 0.0;
                    let force = self.spool_force(y, inputs);
                    let presses = if index == 0 { force > 0.0 } else { force < 0.0 };
                    mode.spool = if presses { stuck } else { SpoolMode::Free };
                    Event::SpoolAtStop { side: name, velocity: v, held: presses }
                } else {
                    mode.spool = SpoolMode::Free;
                    Event::SpoolLeavesStop { side: name }
                }
            }
            2 => {
                if mode.piston == PistonMode::Free {
                    let v = y[VP];
                    y[XP] = 0.0;
                    y[VP] = 0.0;
                    let presses = self.piston_force(y, mode) <= 0.0;
                    mode.piston = if presses { PistonMode::AtStop } else { PistonMode::Free };
                    Event::PistonAtStop { velocity: v, held: presses }
                } else {
                    mode.piston = PistonMode::Free;
                    Event::PistonLeavesStop
                }
            }
            _ => {
                mode.contact = !mode.contact;
                if mode.contact {
                    Event::Contact { velocity: y[VP] }
                } else {
                    Event::Separation
                }
            }
        }
    }

    /// Make (state, mode) consistent: positions inside the stops, stuck where the force presses
    /// into a stop, contact flag from the position.
    pub fn settle(&self, y: &mut State, inputs: &Inputs, mode: &mut Mode) {
        let p = &self.params;
        let xm = p.spool_travel;
        if y[X] >= xm || (mode.spool == SpoolMode::AtSupplyStop) {
            y[X] = xm;
            y[V] = y[V].min(0.0);
            mode.spool = if y[V] == 0.0 && self.spool_force(y, inputs) > 0.0 {
                SpoolMode::AtSupplyStop
            } else {
                SpoolMode::Free
            };
        } else if y[X] <= -xm || mode.spool == SpoolMode::AtExhaustStop {
            y[X] = -xm;
            y[V] = y[V].max(0.0);
            mode.spool = if y[V] == 0.0 && self.spool_force(y, inputs) < 0.0 {
                SpoolMode::AtExhaustStop
            } else {
                SpoolMode::Free
            };
        } else {
            mode.spool = SpoolMode::Free;
        }
        if mode.spool != SpoolMode::Free {
            y[V] = 0.0;
        }
        mode.contact = y[XP] > p.contact_travel;
        if y[XP] <= 0.0 || mode.piston == PistonMode::AtStop {
            y[XP] = 0.0;
            y[VP] = y[VP].max(0.0);
            mode.piston =
                if y[VP] == 0.0 && self.piston_force(y, mode) <= 0.0 { PistonMode::AtStop } else { PistonMode::Free };
        } else {
            mode.piston = PistonMode::Free;
        }
        if p.coil_time_constant <= 0.0 {
            y[I] = inputs.solenoid_current;
        }
        self.project(y);
    }

    /// Vapour clamp of the pressure states.
    pub fn project(&self, y: &mut State) {
        for k in PS..=PK {
            y[k] = y[k].max(self.params.vapour_pressure);
        }
    }

    /// Nominal state magnitudes (absolute tolerance = rtol · nominal).
    pub fn nominal(&self) -> State {
        let mut n = State::zeros();
        for k in PS..=PK {
            n[k] = 1e5;
        }
        n[X] = 0.25 * self.params.spool_travel;
        n[V] = 1e-2;
        n[XP] = self.params.contact_travel;
        n[VP] = 1e-2;
        n[I] = self.params.max_current;
        n[VIN] = self.params.piston_area * self.params.contact_travel;
        n
    }

    pub fn outputs(&self, y: &State, inputs: &Inputs, mode: &Mode, stats: &SolverStats) -> Outputs {
        let p = &self.params;
        let ptr = p.laminar_transition_pressure;
        let po = self.clamp_p(y[PO]);
        let pk = self.clamp_p(y[PK]);
        let i = self.current(y, inputs);
        let count = |n: u64| i32::try_from(n).unwrap_or(i32::MAX);
        Outputs {
            clutch_pressure: pk,
            control_pressure: self.clamp_p(y[PC]),
            piston_position: y[XP],
            spool_position: y[X],
            clamp_force: self.pack_force(y, mode),
            flow_to_clutch: orifice_flow(self.k_l, po - pk, ptr).0,
            supply_gallery_pressure: self.clamp_p(y[PS]),
            exhaust_gallery_pressure: self.clamp_p(y[PE]),
            feedback1_pressure: self.clamp_p(y[PF1]),
            feedback2_pressure: self.clamp_p(y[PF2]),
            outlet_pressure: po,
            spool_velocity: y[V],
            piston_velocity: y[VP],
            coil_current: i,
            solenoid_force: p.solenoid_force_gain * i,
            supply_flow: orifice_flow(self.k_in, inputs.supply_pressure - self.clamp_p(y[PS]), ptr).0,
            clutch_inflow_volume: y[VIN],
            piston_contact: mode.contact,
            piston_at_stop: mode.piston == PistonMode::AtStop,
            spool_at_stop: match mode.spool {
                SpoolMode::Free => 0,
                SpoolMode::AtSupplyStop => 1,
                SpoolMode::AtExhaustStop => -1,
            },
            solver_steps: count(stats.steps),
            solver_rejected_steps: count(stats.rejected_steps),
            solver_rhs_evaluations: count(stats.rhs_evaluations),
            solver_jacobian_evaluations: count(stats.jacobian_evaluations),
            solver_events: count(stats.events),
        }
    }

    /// max_k |f_k| / nominal_k (1/s) over the physical states: 0 in a steady state.
    pub fn residual(&self, y: &State, inputs: &Inputs, mode: &Mode) -> f64 {
        let mut f = State::zeros();
        self.rhs(y, inputs, mode, &mut f);
        let n = self.nominal();
        (PS..=VP).map(|k| (f[k] / n[k]).abs()).fold(0.0, f64::max)
    }
}

// The analytic Jacobian ∂f/∂y.
mod jacobian;
// The initial state: the empty circuit at rest or the steady state for the inputs.
mod initial;
// The solver-facing system, the events and the simulator that runs the circuit through them.
mod simulator;
pub use simulator::{Event, Simulator, JACOBIAN_STRUCTURE};
