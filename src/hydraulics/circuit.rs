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
use crate::solver::stiff::{self, Kept, Outcome, Settings, SolverStats, StiffSystem};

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

/// Inputs, constant over a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Solenoid current command (A), clamped to [0, max_current].
    pub current: f64,
    /// Line pressure P_L (Pa gauge).
    pub supply_pressure: f64,
}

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

/// Every derived quantity the outputs report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    pub supply_gallery_pressure: f64,
    pub control_pressure: f64,
    pub exhaust_gallery_pressure: f64,
    pub feedback1_pressure: f64,
    pub feedback2_pressure: f64,
    pub outlet_pressure: f64,
    pub clutch_pressure: f64,
    pub spool_position: f64,
    pub spool_velocity: f64,
    pub piston_position: f64,
    pub piston_velocity: f64,
    pub coil_current: f64,
    pub solenoid_force: f64,
    pub clamp_force: f64,
    pub flow_to_clutch: f64,
    pub supply_flow: f64,
    pub clutch_inflow_volume: f64,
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
            current: inputs.current.clamp(0.0, self.params.max_current),
            supply_pressure: inputs.supply_pressure.max(0.0),
        }
    }

    /// The effective solenoid current: the coil state with a lag, the command without.
    #[inline]
    fn current(&self, y: &State, inputs: &Inputs) -> f64 {
        if self.params.coil_time_constant > 0.0 {
            y[I]
        } else {
            inputs.current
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
        f[I] = if p.coil_time_constant > 0.0 { (inputs.current - y[I]) / p.coil_time_constant } else { 0.0 };
        f[VIN] = q_l;
    }

    /// Analytic ∂f/∂y in `mode`. The vapour clamp contributes zero slope at and below the
    /// limit (the slope from below: a cavitating volume stays clamped while it is drained; the
    /// slope from above there made the fill phase 3× more expensive, measured).
    ///
    /// Long because a table: every structural non-zero of ∂f/∂y, grouped by state equation.
    pub fn jacobian(&self, y: &State, inputs: &Inputs, mode: &Mode, j: &mut SMatrix<f64, N, N>) {
        let p = &self.params;
        let beta = p.bulk_modulus;
        let ptr = p.laminar_transition_pressure;
        // Not `j.fill(0.0)`: nalgebra's generic element iterator costs ~40 instructions per entry.
        *j = SMatrix::zeros();
        let s = |k: usize| if y[k] > p.vapour_pressure { 1.0 } else { 0.0 };
        let (ps, pc, pe) = (self.clamp_p(y[PS]), self.clamp_p(y[PC]), self.clamp_p(y[PE]));
        let (pf1, pf2, po, pk) = (self.clamp_p(y[PF1]), self.clamp_p(y[PF2]), self.clamp_p(y[PO]), self.clamp_p(y[PK]));
        let (s_ps, s_pc, s_pe, s_pf1, s_pf2, s_po, s_pk) = (s(PS), s(PC), s(PE), s(PF1), s(PF2), s(PO), s(PK));
        let x = y[X];
        let dq_in = orifice_flow(self.k_in, inputs.supply_pressure - ps, ptr).1;
        let (a_sup, da_sup) = edge_area(p.spool_diameter, x, p.radial_clearance);
        let (r_sup, dr_sup) = root_law(ps - pc, ptr);
        let (a_exh, da_exh) = edge_area(p.spool_diameter, -x, p.radial_clearance);
        let (r_exh, dr_exh) = root_law(pc - pe, ptr);
        let g_sup = self.kc * a_sup * dr_sup; // ∂q_sup/∂(ps − pc)
        let g_exh = self.kc * a_exh * dr_exh; // ∂q_exh/∂(pc − pe)
        let dsup_dx = self.kc * da_sup * r_sup;
        let dexh_dx = -self.kc * da_exh * r_exh;
        let dq_ex = orifice_flow(self.k_ex, pe, ptr).1;
        let (q_f1, dq_f1) = orifice_flow(self.k_f, pc - pf1, ptr);
        let (q_f2, dq_f2) = orifice_flow(self.k_f, pc - pf2, ptr);
        let dq_o = orifice_flow(self.k_o, pc - po, ptr).1;
        let (q_l, dq_l) = orifice_flow(self.k_l, po - pk, ptr);

        let c = beta / p.supply_gallery_volume;
        j[(PS, PS)] = c * (-dq_in - g_sup) * s_ps;
        j[(PS, PC)] = c * g_sup * s_pc;
        j[(PS, X)] = -c * dsup_dx;

        let c = beta / p.control_gallery_volume;
        j[(PC, PS)] = c * g_sup * s_ps;
        j[(PC, PC)] = c * (-g_sup - g_exh - dq_f1 - dq_f2 - dq_o) * s_pc;
        j[(PC, PE)] = c * g_exh * s_pe;
        j[(PC, PF1)] = c * dq_f1 * s_pf1;
        j[(PC, PF2)] = c * dq_f2 * s_pf2;
        j[(PC, PO)] = c * dq_o * s_po;
        j[(PC, X)] = c * (dsup_dx - dexh_dx);

        let c = beta / p.exhaust_gallery_volume;
        j[(PE, PC)] = c * g_exh * s_pc;
        j[(PE, PE)] = c * (-g_exh - dq_ex) * s_pe;
        j[(PE, X)] = c * dexh_dx;

        let v1 = p.feedback_chamber_volume - self.a1 * x;
        let g1 = beta / v1;
        let f1 = g1 * (q_f1 + self.a1 * y[V]);
        j[(PF1, PC)] = g1 * dq_f1 * s_pc;
        j[(PF1, PF1)] = -g1 * dq_f1 * s_pf1;
        j[(PF1, X)] = f1 * self.a1 / v1;
        j[(PF1, V)] = g1 * self.a1;

        let v2 = p.feedback_chamber_volume + self.a2 * x;
        let g2 = beta / v2;
        let f2 = g2 * (q_f2 - self.a2 * y[V]);
        j[(PF2, PC)] = g2 * dq_f2 * s_pc;
        j[(PF2, PF2)] = -g2 * dq_f2 * s_pf2;
        j[(PF2, X)] = -f2 * self.a2 / v2;
        j[(PF2, V)] = -g2 * self.a2;

        let c = beta / p.outlet_line_volume;
        j[(PO, PC)] = c * dq_o * s_pc;
        j[(PO, PO)] = c * (-dq_o - dq_l) * s_po;
        j[(PO, PK)] = c * dq_l * s_pk;

        let vk = p.clutch_dead_volume + p.piston_area * y[XP];
        let gk = beta / vk;
        let fk = gk * (q_l - p.piston_area * y[VP]);
        j[(PK, PO)] = gk * dq_l * s_po;
        j[(PK, PK)] = -gk * dq_l * s_pk;
        j[(PK, XP)] = -fk * p.piston_area / vk;
        j[(PK, VP)] = -gk * p.piston_area;

        if mode.spool == SpoolMode::Free {
            let m = p.spool_mass;
            j[(X, V)] = 1.0;
            j[(V, X)] = -p.spool_spring_stiffness / m;
            j[(V, V)] = -p.spool_damping / m;
            j[(V, PF1)] = -self.a1 * s_pf1 / m;
            j[(V, PF2)] = self.a2 * s_pf2 / m;
            if p.coil_time_constant > 0.0 {
                j[(V, I)] = p.solenoid_force_gain / m;
            }
        }
        if mode.piston == PistonMode::Free {
            let m = p.piston_mass;
            let pack_active = mode.contact
                && p.plate_pack_stiffness * (y[XP] - p.contact_travel) + p.plate_pack_damping * y[VP] > 0.0;
            let (kp, cp) = if pack_active { (p.plate_pack_stiffness, p.plate_pack_damping) } else { (0.0, 0.0) };
            j[(XP, VP)] = 1.0;
            j[(VP, PK)] = p.piston_area * s_pk / m;
            j[(VP, XP)] = -(p.return_spring_stiffness + kp) / m;
            j[(VP, VP)] = -(p.piston_damping + cp) / m;
        }
        if p.coil_time_constant > 0.0 {
            j[(I, I)] = -1.0 / p.coil_time_constant;
        }
        j[(VIN, PO)] = dq_l * s_po;
        j[(VIN, PK)] = -dq_l * s_pk;
    }

    /// Event functions in `mode` (an event occurs when one rises above 0):
    /// 0 spool at/into +x_max, 1 spool at/into −x_max, 2 piston at/off its stop, 3 plate contact.
    pub fn events(&self, y: &State, inputs: &Inputs, mode: &Mode, g: &mut SVector<f64, NE>) {
        let p = &self.params;
        let xm = p.spool_travel;
        match mode.spool {
            SpoolMode::Free => {
                g[0] = (y[X] - xm) / xm;
                g[1] = (-xm - y[X]) / xm;
            }
            SpoolMode::AtSupplyStop => {
                g[0] = -self.spool_force(y, inputs);
                g[1] = -1.0;
            }
            SpoolMode::AtExhaustStop => {
                g[0] = -1.0;
                g[1] = self.spool_force(y, inputs);
            }
        }
        g[2] = match mode.piston {
            PistonMode::Free => -y[XP] / p.contact_travel,
            PistonMode::AtStop => self.piston_force(y, mode),
        };
        let d = (y[XP] - p.contact_travel) / p.contact_travel;
        g[3] = if mode.contact { -d } else { d };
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
            y[I] = inputs.current;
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

    pub fn outputs(&self, y: &State, inputs: &Inputs, mode: &Mode) -> Outputs {
        let p = &self.params;
        let ptr = p.laminar_transition_pressure;
        let po = self.clamp_p(y[PO]);
        let pk = self.clamp_p(y[PK]);
        let i = self.current(y, inputs);
        Outputs {
            supply_gallery_pressure: self.clamp_p(y[PS]),
            control_pressure: self.clamp_p(y[PC]),
            exhaust_gallery_pressure: self.clamp_p(y[PE]),
            feedback1_pressure: self.clamp_p(y[PF1]),
            feedback2_pressure: self.clamp_p(y[PF2]),
            outlet_pressure: po,
            clutch_pressure: pk,
            spool_position: y[X],
            spool_velocity: y[V],
            piston_position: y[XP],
            piston_velocity: y[VP],
            coil_current: i,
            solenoid_force: p.solenoid_force_gain * i,
            clamp_force: self.pack_force(y, mode),
            flow_to_clutch: orifice_flow(self.k_l, po - pk, ptr).0,
            supply_flow: orifice_flow(self.k_in, inputs.supply_pressure - self.clamp_p(y[PS]), ptr).0,
            clutch_inflow_volume: y[VIN],
        }
    }

    /// max_k |f_k| / nominal_k (1/s) over the physical states: 0 in a steady state.
    pub fn residual(&self, y: &State, inputs: &Inputs, mode: &Mode) -> f64 {
        let mut f = State::zeros();
        self.rhs(y, inputs, mode, &mut f);
        let n = self.nominal();
        (PS..=VP).map(|k| (f[k] / n[k]).abs()).fold(0.0, f64::max)
    }

    /// The empty circuit at rest (docs/MODEL.md §2.4): every pressure 0, piston on its stop, spool on
    /// its exhaust stop x = −x_max. With no pressure the spool spring's preload F_v0 holds it
    /// there (F_v0/k_v > x_max), so x = 0 is not a rest position; a current that overcomes the
    /// preload moves it off the stop from the first step.
    pub fn empty_state(&self, inputs: &Inputs) -> (State, Mode) {
        let mut y = State::zeros();
        y[X] = -self.params.spool_travel;
        let mut mode = Mode { spool: SpoolMode::AtExhaustStop, ..Mode::default() };
        self.settle(&mut y, inputs, &mut mode);
        (y, mode)
    }

    /// The steady state for constant `inputs`: an analytic guess, pseudo-transient integration
    /// with the stiff solver until the residual is small, then a Newton polish in the final mode.
    pub fn steady_state(&self, inputs: &Inputs) -> Result<(State, Mode), String> {
        let p = &self.params;
        let inputs = self.clamp_inputs(*inputs);
        // Guess: control pressure from the near-null valve balance, clutch at that pressure.
        let pc = ((p.solenoid_force_gain * inputs.current - p.spool_spring_preload) / p.feedback_area_difference)
            .clamp(0.0, inputs.supply_pressure);
        let mut y = State::zeros();
        y[PS] = inputs.supply_pressure;
        for k in [PC, PF1, PF2, PO, PK] {
            y[k] = pc;
        }
        let force = pc * p.piston_area - p.return_spring_preload;
        y[XP] = if force <= 0.0 {
            0.0
        } else if force <= p.return_spring_stiffness * p.contact_travel {
            force / p.return_spring_stiffness
        } else {
            p.contact_travel
                + (force - p.return_spring_stiffness * p.contact_travel)
                    / (p.return_spring_stiffness + p.plate_pack_stiffness)
        };
        y[I] = inputs.current;
        let mut mode = Mode {
            spool: SpoolMode::Free,
            piston: if y[XP] > 0.0 { PistonMode::Free } else { PistonMode::AtStop },
            contact: false,
        };
        self.settle(&mut y, &inputs, &mut mode);

        let mut sim = Simulator::new(y, mode);
        let mut t = 0.0;
        let chunk = 0.02;
        let mut best_error = String::new();
        for _ in 0..250 {
            sim.advance(self, &inputs, t, t + chunk, 1e-8, &mut |_, _| {})?;
            t += chunk;
            if self.residual(&sim.y, &inputs, &sim.mode) < 1e-2 {
                match self.newton_polish(&sim.y, &inputs, &sim.mode) {
                    Ok(y) => {
                        let mut y = y;
                        let mut mode = sim.mode;
                        self.settle(&mut y, &inputs, &mut mode);
                        let r = self.residual(&y, &inputs, &mode);
                        if mode == sim.mode && r < 1e-6 {
                            y[VIN] = 0.0;
                            return Ok((y, mode));
                        }
                        best_error = format!("Newton polish ended with residual {r:e} in mode {mode:?}");
                    }
                    Err(e) => best_error = e,
                }
            }
        }
        Err(format!(
            "no steady state found for solenoid_current = {} A, supply_pressure = {} Pa ({best_error})",
            inputs.current, inputs.supply_pressure
        ))
    }

    /// Newton iteration on f(y) = 0 over the free states of `mode`.
    fn newton_polish(&self, y0: &State, inputs: &Inputs, mode: &Mode) -> Result<State, String> {
        let n = self.nominal();
        let mut active = [true; N];
        active[I] = false;
        active[VIN] = false;
        if mode.spool != SpoolMode::Free {
            active[X] = false;
            active[V] = false;
        }
        if mode.piston != PistonMode::Free {
            active[XP] = false;
            active[VP] = false;
        }
        let mut y = *y0;
        let mut f = State::zeros();
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for _ in 0..40 {
            self.rhs(&y, inputs, mode, &mut f);
            self.jacobian(&y, inputs, mode, &mut jac);
            for k in 0..N {
                if !active[k] {
                    f[k] = 0.0;
                    for c in 0..N {
                        jac[(k, c)] = 0.0;
                    }
                    jac[(k, k)] = 1.0;
                }
            }
            let delta = crate::solver::stiff::Lu::new(jac)
                .ok_or_else(|| "singular Jacobian in the steady-state Newton iteration".to_owned())?
                .solve(&(-f));
            let step_norm = (0..N).map(|k| (delta[k] / n[k]).abs()).fold(0.0, f64::max);
            // Damped: never move a state by more than its nominal value at once.
            let scale = if step_norm > 1.0 { 1.0 / step_norm } else { 1.0 };
            y += delta * scale;
            self.project(&mut y);
            if step_norm < 1e-13 {
                break;
            }
        }
        if y.iter().all(|v| v.is_finite()) {
            Ok(y)
        } else {
            Err("the steady-state Newton iteration diverged".to_owned())
        }
    }

    /// The initial (state, mode) as selected by `initial_state`.
    pub fn initial(&self, inputs: &Inputs) -> Result<(State, Mode), String> {
        let inputs = self.clamp_inputs(*inputs);
        match self.params.initial_state {
            InitialState::Steady => self.steady_state(&inputs),
            InitialState::Empty => Ok(self.empty_state(&inputs)),
        }
    }
}

// The solver-facing system, the events and the simulator that runs the circuit through them.
mod simulator;
pub use simulator::{Event, Simulator, JACOBIAN_STRUCTURE};
