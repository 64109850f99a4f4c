//! The equations of motion (docs/MODEL.md §1.2–1.6): road load, clutch friction, the open 4-DOF
//! model, the locked 3-DOF model with its constraint torque, and the energy quadratures.
//!
//! State vector (twist coordinates, not absolute angles, so that nothing grows without bound):
//! see the `X_*` indices. The same vector serves every mode; while clutch k is locked the
//! drum speed is carried along with ω̇_D = γ_k ω̇_T, so ω_D = γ_k ω_T holds to round-off.

use serde::{Deserialize, Serialize};

use super::params::PowertrainParams;
use crate::engine_map::{EngineMap, ThrottleCell};

/// θ_E − θ_D (rad).
pub const X_TWIST_D: usize = 0;
/// θ_T − θ_V (rad).
pub const X_TWIST_T: usize = 1;
/// ω_E, ω_D, ω_T, ω_V (rad/s).
pub const X_W_E: usize = 2;
pub const X_W_D: usize = 3;
pub const X_W_T: usize = 4;
pub const X_W_V: usize = 5;
/// ∫ T_C1 Δω_1 dt, ∫ T_C2 Δω_2 dt (J).
pub const X_FRICTION: [usize; 2] = [6, 7];
/// ∫ T_E ω_E dt (J).
pub const X_ENGINE_WORK: usize = 8;
/// ∫ T_V ω_V dt (J).
pub const X_ROAD_WORK: usize = 9;
/// ∫ (C_D (ω_E − ω_D)² + C_T (ω_T − ω_V)²) dt (J).
pub const X_DAMPER: usize = 10;
/// Lagged engine torque (N·m), used only when τ_E > 0.
pub const X_T_LAG: usize = 11;
/// Number of states.
pub const N_STATES: usize = 12;

/// Direction of slip of a slipping clutch (the sign of its kinetic friction torque).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SlipDir {
    Positive,
    Negative,
}

impl SlipDir {
    pub fn of(x: f64) -> Self {
        if x < 0.0 {
            SlipDir::Negative
        } else {
            SlipDir::Positive
        }
    }
    pub fn sign(self) -> f64 {
        match self {
            SlipDir::Positive => 1.0,
            SlipDir::Negative => -1.0,
        }
    }
}

/// Discrete state of one clutch. An open clutch is a slipping one with zero clamp force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClutchMode {
    Slipping(SlipDir),
    Locked,
}

/// The inputs of modelDescription/Powertrain.xml: throttle 0..1, the clamp forces F_A1, F_A2 (N,
/// negative values count as 0) and the road grade φ (rad, positive uphill).
pub use crate::generated::powertrain::Inputs;

impl Inputs {
    /// The clamp forces [F_A1, F_A2] (N).
    pub fn clamp_forces(&self) -> [f64; 2] {
        [self.clutch1_clamp_force, self.clutch2_clamp_force]
    }
}

/// Vehicle resistance at the wheel T_V (W2011 Eqs. 14–15; aero with sign(v)·v²).
pub fn road_load(p: &PowertrainParams, omega_v: f64, grade: f64) -> f64 {
    Grade::new(p, grade).road_load(p, omega_v)
}

/// The grade forces of the road load: M_v g sin φ and M_v g C_r cos φ (N), fixed while the grade
/// input is (one sin/cos per step instead of one per evaluation).
#[derive(Debug, Clone, Copy)]
struct Grade {
    climbing: f64,
    rolling: f64,
}

impl Grade {
    fn new(p: &PowertrainParams, grade: f64) -> Self {
        Grade {
            climbing: p.vehicle_mass * p.gravity * libm::sin(grade),
            rolling: p.vehicle_mass * p.gravity * p.rolling_resistance_coefficient * libm::cos(grade),
        }
    }

    /// T_V at ω_V, the terms added in the order of the formula (bit-identical to it).
    fn road_load(self, p: &PowertrainParams, omega_v: f64) -> f64 {
        let v = omega_v * p.wheel_radius;
        let aero = 0.5 * p.air_density * p.frontal_area * p.drag_coefficient * v * v.abs();
        (self.climbing + aero + self.rolling) * p.wheel_radius
    }
}

/// Everything of the equations that depends on the parameters and the inputs only, computed
/// once for the inputs held over a step: the clutch torques of the clamp forces, the grade
/// forces and the throttle cell of the engine map. [`evaluate_with`] with it gives exactly
/// (bit for bit) what [`evaluate`] gives.
#[derive(Debug, Clone)]
pub struct Forcing {
    /// Kinetic friction torques n μ_D R_eff F_k (N·m).
    pub kinetic: [f64; 2],
    /// Static capacities T_S,k.
    pub capacity: [f64; 2],
    grade: Grade,
    throttle: ThrottleCell,
}

impl Forcing {
    pub fn new(p: &PowertrainParams, map: &EngineMap, u: &Inputs) -> Self {
        let [f1, f2] = u.clamp_forces();
        Forcing {
            kinetic: [p.kinetic_torque(f1), p.kinetic_torque(f2)],
            capacity: [p.static_capacity(f1), p.static_capacity(f2)],
            grade: Grade::new(p, u.road_grade),
            throttle: map.throttle_cell(u.throttle),
        }
    }
}

/// Everything the equations give at one (state, inputs, modes).
#[derive(Debug, Clone, Copy)]
pub struct Eval {
    pub dx: [f64; N_STATES],
    /// Engine torque T_E (after the lag, if any).
    pub t_e: f64,
    /// Torque of the engine–drum spring-damper on the drum, K_D(θ_E − θ_D) + C_D(ω_E − ω_D).
    pub t_d: f64,
    /// Drive-shaft torque K_T(θ_T − θ_V) + C_T(ω_T − ω_V).
    pub t_s: f64,
    /// Road load T_V.
    pub t_v: f64,
    /// Clutch torques (kinetic friction, or the constraint torque of a locked clutch).
    pub t_c: [f64; 2],
    /// Slip speeds Δω_k = ω_D − γ_k ω_T.
    pub slip: [f64; 2],
    /// Static capacities T_S,k.
    pub capacity: [f64; 2],
}

/// Evaluate the model. `modes` must not have both clutches locked (the state machine never
/// produces that; if it is passed anyway, clutch 2 is treated as slipping with its slip sign).
pub fn evaluate(p: &PowertrainParams, map: &EngineMap, u: &Inputs, modes: [ClutchMode; 2], x: &[f64]) -> Eval {
    evaluate_with(p, map, &Forcing::new(p, map, u), modes, x)
}

/// [`evaluate`] with the input-dependent terms computed once ([`Forcing::new`] of the inputs).
pub fn evaluate_with(p: &PowertrainParams, map: &EngineMap, f: &Forcing, modes: [ClutchMode; 2], x: &[f64]) -> Eval {
    let [g1, g2] = p.gear_ratios();
    let x: &[f64; N_STATES] = x.try_into().expect("a state vector of N_STATES values");
    let (w_e, w_d, w_t, w_v) = (x[X_W_E], x[X_W_D], x[X_W_T], x[X_W_V]);
    let t_map = map.torque_at(&f.throttle, w_e);
    let t_e = if p.engine_torque_lag > 0.0 { x[X_T_LAG] } else { t_map };
    let t_d = p.damper_stiffness * x[X_TWIST_D] + p.damper_damping * (w_e - w_d);
    let t_s = p.driveshaft_stiffness * x[X_TWIST_T] + p.driveshaft_damping * (w_t - w_v);
    let t_v = f.grade.road_load(p, w_v);
    let slip = [w_d - g1 * w_t, w_d - g2 * w_t];
    let capacity = f.capacity;

    let mut modes = modes;
    if modes == [ClutchMode::Locked, ClutchMode::Locked] {
        modes[1] = ClutchMode::Slipping(SlipDir::of(slip[1]));
    }
    let mut t_c = [0.0; 2];
    for k in 0..2 {
        if let ClutchMode::Slipping(dir) = modes[k] {
            t_c[k] = dir.sign() * f.kinetic[k];
        }
    }
    let dw_e = (t_e - t_d) / p.engine_inertia;
    let dw_v = (t_s - t_v) / p.vehicle_inertia;
    let (dw_d, dw_t);
    match modes.iter().position(|m| *m == ClutchMode::Locked) {
        None => {
            // Both slipping: W2011 Eqs. 1–4 (Eq. 3's C_D term dropped).
            dw_d = (t_d - t_c[0] - t_c[1]) / p.drum_inertia;
            dw_t = (-t_s + g1 * t_c[0] + g2 * t_c[1]) / p.transmission_inertia;
        }
        Some(k) => {
            // Clutch k locked, j slipping: docs/MODEL.md §1.3.
            let j = 1 - k;
            let (gk, gj) = (p.gear_ratio(k), p.gear_ratio(j));
            dw_t = (gk * (t_d - t_c[j]) + gj * t_c[j] - t_s) / (gk * gk * p.drum_inertia + p.transmission_inertia);
            dw_d = gk * dw_t;
            t_c[k] = t_d - t_c[j] - gk * p.drum_inertia * dw_t;
        }
    }
    let mut dx = [0.0; N_STATES];
    dx[X_TWIST_D] = w_e - w_d;
    dx[X_TWIST_T] = w_t - w_v;
    dx[X_W_E] = dw_e;
    dx[X_W_D] = dw_d;
    dx[X_W_T] = dw_t;
    dx[X_W_V] = dw_v;
    // Friction power T_C Δω of a slipping clutch: equal to |T_C Δω| because the slip direction
    // is kept consistent by the located slip-reversal events; the signed form makes the energy
    // balance exact. A locked clutch dissipates exactly nothing (its slip is 0 up to round-off,
    // which must not be integrated: docs/MODEL.md §1.4).
    for k in 0..2 {
        dx[X_FRICTION[k]] = if modes[k] == ClutchMode::Locked { 0.0 } else { t_c[k] * slip[k] };
    }
    dx[X_ENGINE_WORK] = t_e * w_e;
    dx[X_ROAD_WORK] = t_v * w_v;
    dx[X_DAMPER] = p.damper_damping * (w_e - w_d).powi(2) + p.driveshaft_damping * (w_t - w_v).powi(2);
    dx[X_T_LAG] = if p.engine_torque_lag > 0.0 { (t_map - x[X_T_LAG]) / p.engine_torque_lag } else { 0.0 };
    Eval { dx, t_e, t_d, t_s, t_v, t_c, slip, capacity }
}

/// W2011 Eqs. 11–13 as docs/MODEL.md §1.5 writes them, from the state and its derivative.
/// Equals |T_Ck| when `e.dx` is the exact derivative, in every mode.
pub fn torque_estimate(p: &PowertrainParams, e: &Eval, k: usize) -> f64 {
    let j = 1 - k;
    let t_cd = -p.drum_inertia * e.dx[X_W_D] + e.t_d - e.t_c[j];
    let t_ct = (p.transmission_inertia * e.dx[X_W_T] + e.t_s - p.gear_ratio(j) * e.t_c[j]) / p.gear_ratio(k);
    0.5 * (t_cd.abs() + t_ct.abs())
}

/// Kinetic energy of the four inertias (J).
pub fn kinetic_energy(p: &PowertrainParams, x: &[f64]) -> f64 {
    0.5 * (p.engine_inertia * x[X_W_E].powi(2)
        + p.drum_inertia * x[X_W_D].powi(2)
        + p.transmission_inertia * x[X_W_T].powi(2)
        + p.vehicle_inertia * x[X_W_V].powi(2))
}

/// Potential energy of the springs K_D and K_T (J).
pub fn spring_energy(p: &PowertrainParams, x: &[f64]) -> f64 {
    0.5 * (p.damper_stiffness * x[X_TWIST_D].powi(2) + p.driveshaft_stiffness * x[X_TWIST_T].powi(2))
}

/// Lock clutch k: project ω_D, ω_T onto ω_D = γ_k ω_T conserving the generalized momentum
/// γ_k I_D ω_D + I_T ω_T. The kinetic energy lost, ½ I_D I_T Δω²/(γ² I_D + I_T) with
/// Δω = ω_D − γ_k ω_T (tiny: |Δω| < ω_lock or ≈ 0 at a located crossing), is booked to the
/// clutch's friction energy so the energy balance stays exact; it is computed from the formula,
/// not as the difference of two kinetic energies, so it is never negative by round-off.
pub fn project_lock(p: &PowertrainParams, k: usize, x: &mut [f64]) {
    let g = p.gear_ratio(k);
    let dw = x[X_W_D] - g * x[X_W_T];
    let w_t = (g * p.drum_inertia * x[X_W_D] + p.transmission_inertia * x[X_W_T])
        / (g * g * p.drum_inertia + p.transmission_inertia);
    x[X_W_T] = w_t;
    x[X_W_D] = g * w_t;
    x[X_FRICTION[k]] +=
        0.5 * p.drum_inertia * p.transmission_inertia * dw * dw / (g * g * p.drum_inertia + p.transmission_inertia);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_load_values_and_sign() {
        let p = PowertrainParams::table1();
        let w = 22.222_222_222_222_22 / p.wheel_radius;
        // aero 0.5*1.2*2.2*0.3*v^2 + rolling 672*9.81*0.015, times R_W.
        let v: f64 = 22.222_222_222_222_22;
        let want = (0.5 * 1.2 * 2.2 * 0.3 * v * v + 672.0 * 9.81 * 0.015) * 0.32;
        assert!((road_load(&p, w, 0.0) - want).abs() < 1e-9);
        // Aero opposes motion when reversing: T_V(-w) = -aero + rolling.
        let aero = 0.5 * 1.2 * 2.2 * 0.3 * v * v * 0.32;
        assert!((road_load(&p, -w, 0.0) - (-aero + 672.0 * 9.81 * 0.015 * 0.32)).abs() < 1e-9);
        // Grade: M g sin(phi) R_W extra.
        let phi: f64 = 0.05;
        let d = road_load(&p, 0.0, phi) - 672.0 * 9.81 * (phi.sin() + 0.015 * phi.cos()) * 0.32;
        assert!(d.abs() < 1e-9);
    }

    /// The grade forces computed once per step give the formula's value to the bit.
    #[test]
    fn split_road_load_is_the_formula() {
        let p = PowertrainParams::table1();
        for (w, phi) in [(69.4, 0.0), (-12.5, 0.07), (250.0, -0.12), (0.0, 0.3)] {
            let v: f64 = w * p.wheel_radius;
            let formula = (p.vehicle_mass * p.gravity * f64::sin(phi)
                + 0.5 * p.air_density * p.frontal_area * p.drag_coefficient * v * v.abs()
                + p.vehicle_mass * p.gravity * p.rolling_resistance_coefficient * f64::cos(phi))
                * p.wheel_radius;
            assert_eq!(road_load(&p, w, phi).to_bits(), formula.to_bits(), "{w} {phi}");
        }
    }

    #[test]
    fn locked_equations_match_open_equations_with_constraint_torque() {
        // With clutch 1 locked, the open equations driven by the constraint torque must give
        // the same accelerations (and ω̇_D = γ₁ ω̇_T).
        let p = PowertrainParams::table1();
        let map = EngineMap::default_map();
        let u = Inputs { throttle: 0.4, clutch1_clamp_force: 9000.0, clutch2_clamp_force: 2000.0, road_grade: 0.02 };
        let mut x = [0.0; N_STATES];
        x[X_TWIST_D] = 3e-3;
        x[X_TWIST_T] = 0.04;
        x[X_W_T] = 60.0;
        x[X_W_D] = p.clutch1_gear_ratio * 60.0;
        x[X_W_E] = x[X_W_D] + 0.7;
        x[X_W_V] = 60.3;
        let e = evaluate(&p, &map, &u, [ClutchMode::Locked, ClutchMode::Slipping(SlipDir::Positive)], &x);
        let (t1, t2) = (e.t_c[0], e.t_c[1]);
        assert!((t2 - p.kinetic_torque(2000.0)).abs() < 1e-12);
        let dw_d = (e.t_d - t1 - t2) / p.drum_inertia;
        let dw_t = (-e.t_s + p.clutch1_gear_ratio * t1 + p.clutch2_gear_ratio * t2) / p.transmission_inertia;
        assert!((dw_d - e.dx[X_W_D]).abs() < 1e-9 * dw_d.abs().max(1.0));
        assert!((dw_t - e.dx[X_W_T]).abs() < 1e-9 * dw_t.abs().max(1.0));
        assert!((e.dx[X_W_D] - p.clutch1_gear_ratio * e.dx[X_W_T]).abs() < 1e-9);
    }

    #[test]
    fn lock_projection_conserves_momentum() {
        let p = PowertrainParams::table1();
        let mut x = [0.0; N_STATES];
        x[X_W_D] = 300.0;
        x[X_W_T] = 300.0 / p.clutch2_gear_ratio - 0.01;
        let mom = p.clutch2_gear_ratio * p.drum_inertia * x[X_W_D] + p.transmission_inertia * x[X_W_T];
        let ke = kinetic_energy(&p, &x);
        project_lock(&p, 1, &mut x);
        assert!((x[X_W_D] - p.clutch2_gear_ratio * x[X_W_T]).abs() < 1e-12);
        assert!(
            (p.clutch2_gear_ratio * p.drum_inertia * x[X_W_D] + p.transmission_inertia * x[X_W_T] - mom).abs() < 1e-10
        );
        // The booked loss is the closed form ½ I_D I_T Δω²/(γ² I_D + I_T) of the slip before the
        // projection, and equals the kinetic energy lost up to the round-off of the energies.
        let dw = 300.0 - p.clutch2_gear_ratio * (300.0 / p.clutch2_gear_ratio - 0.01);
        let closed_form = 0.5 * p.drum_inertia * p.transmission_inertia * dw * dw
            / (p.clutch2_gear_ratio * p.clutch2_gear_ratio * p.drum_inertia + p.transmission_inertia);
        assert!((x[X_FRICTION[1]] - closed_form).abs() <= 1e-15 * closed_form);
        let lost = ke - kinetic_energy(&p, &x);
        assert!(lost > 0.0 && (x[X_FRICTION[1]] - lost).abs() <= 4.0 * f64::EPSILON * ke);
    }
}
