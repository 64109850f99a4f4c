//! The hybrid powertrain: continuous state, the per-clutch stick–slip state machine
//! (docs/MODEL.md §1.4), the steady initial state (§1.10) and the step with located events.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::dynamics::*;
use super::params::PowertrainParams;
use crate::clone_reuse::Shared;
use crate::engine_map::EngineMap;
use crate::solver::dopri5::Workspace;
use crate::solver::{Dopri5, OdeSystem, Outcome, SolverStats};

/// Most events handled inside one `step` before it gives up (a sign of chattering).
const MAX_EVENTS_PER_STEP: usize = 1000;

/// Nominal magnitudes of the states: absolute tolerance = tolerance × nominal.
const NOMINAL: [f64; N_STATES] = [1e-3, 1e-3, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];

/// What happened to a clutch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClutchEventKind {
    /// Slipping → locked.
    Locked,
    /// Locked → slipping (break-away: the constraint torque exceeded the static capacity).
    BrokeAway,
    /// A slipping clutch reversed its slip direction (slip crossed zero without locking).
    SlipReversed,
}

/// A discrete event of one clutch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClutchEvent {
    pub time: f64,
    /// 1 or 2.
    pub clutch: usize,
    pub kind: ClutchEventKind,
    /// Torque the clutch carries (locked) or would have to carry (N·m).
    pub torque: f64,
    /// Static capacity at the event (N·m).
    pub capacity: f64,
}

impl fmt::Display for ClutchEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            ClutchEventKind::Locked => "locked",
            ClutchEventKind::BrokeAway => "broke away",
            ClutchEventKind::SlipReversed => "reversed its slip",
        };
        write!(
            f,
            "clutch {} {what} at t={:.6} s (torque {:.1} N.m, static capacity {:.1} N.m)",
            self.clutch, self.time, self.torque, self.capacity
        )
    }
}

/// What one `step` did.
#[derive(Debug, Default, PartialEq)]
pub struct StepReport {
    /// Clutch events in time order (this vector allocates only when an event happens; reused
    /// by [`Powertrain::step_into`]).
    pub events: Vec<ClutchEvent>,
}
crate::clone_reuse::clone_reusing_buffers!(StepReport { events });

/// Every output of modelDescription/Powertrain.xml, SI units ([`Powertrain::outputs`]).
pub use crate::generated::powertrain::Outputs;

/// The powertrain model. `Clone + Serialize + Deserialize` hold everything needed to continue
/// bit-identically (state, modes, integrator step size and controller memory, counters). The
/// engine map never changes after construction: copies share it.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Powertrain {
    params: PowertrainParams,
    map: Shared<EngineMap>,
    x: [f64; N_STATES],
    modes: [ClutchMode; 2],
    time: f64,
    clutch_events: u64,
    solver: Dopri5,
}
crate::clone_reuse::clone_reusing_buffers!(Powertrain { params, map, x, modes, time, clutch_events, solver });

/// Inputs held over a step with their [`Forcing`] ([`Powertrain::hold`]).
#[derive(Debug, Clone)]
pub struct HeldInputs {
    u: Inputs,
    forcing: Forcing,
}

/// The ODE system seen by the integrator: the model with fixed inputs and modes.
struct Sys<'a> {
    p: &'a PowertrainParams,
    map: &'a EngineMap,
    u: &'a Inputs,
    forcing: &'a Forcing,
    modes: [ClutchMode; 2],
}

impl Sys<'_> {
    fn evaluate(&self, x: &[f64]) -> Eval {
        evaluate_with(self.p, self.map, self.forcing, self.modes, x)
    }

    /// Per clutch: locked → T_S − |T_C| (break-away when < 0); slipping → sign · Δω (slip
    /// reversal when < 0); slipping without clamp force → inactive.
    fn event_values(&self, e: &Eval, g: &mut [f64]) {
        for (k, gk) in g.iter_mut().enumerate() {
            *gk = match self.modes[k] {
                ClutchMode::Locked => e.capacity[k] - e.t_c[k].abs(),
                ClutchMode::Slipping(dir) if self.u.clamp_forces()[k] > 0.0 => dir.sign() * e.slip[k],
                ClutchMode::Slipping(_) => 1.0,
            };
        }
    }
}

impl OdeSystem for Sys<'_> {
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx.copy_from_slice(&self.evaluate(x).dx);
    }

    fn events(&self, _t: f64, x: &[f64], g: &mut [f64]) {
        self.event_values(&self.evaluate(x), g);
    }

    /// One evaluation for both (the event functions are by-products of the model).
    fn rhs_and_events(&self, _t: f64, x: &[f64], dx: &mut [f64], g: &mut [f64]) {
        let e = self.evaluate(x);
        dx.copy_from_slice(&e.dx);
        self.event_values(&e, g);
    }
}

impl Powertrain {
    /// Can the powertrain (e.g. decoded from a saved state) be continued? Parameters valid, map
    /// well-formed, state and time finite, integrator for this system.
    pub fn check(&self) -> Result<(), String> {
        self.params.validate()?;
        self.map.check()?;
        if !self.time.is_finite() || self.x.iter().any(|x| !x.is_finite()) {
            return Err("powertrain state or time is not finite".to_owned());
        }
        self.solver.check(N_STATES)
    }

    /// A powertrain with validated parameters, in the steady initial state for default inputs.
    pub fn new(params: PowertrainParams, map: EngineMap) -> Result<Self, String> {
        params.validate()?;
        let mut pt = Powertrain {
            params,
            map: Shared::new(map),
            x: [0.0; N_STATES],
            modes: [ClutchMode::Locked, ClutchMode::Slipping(SlipDir::Positive)],
            time: 0.0,
            clutch_events: 0,
            solver: Dopri5::new(N_STATES),
        };
        pt.initialize(&Inputs::default(), 0.0);
        Ok(pt)
    }

    pub fn params(&self) -> &PowertrainParams {
        &self.params
    }
    pub fn map(&self) -> &EngineMap {
        &self.map
    }
    pub fn state(&self) -> &[f64; N_STATES] {
        &self.x
    }
    pub fn modes(&self) -> [ClutchMode; 2] {
        self.modes
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn solver_stats(&self) -> SolverStats {
        self.solver.stats()
    }

    /// Steady start (docs/MODEL.md §1.10) at `t0`: the initial gear's clutch locked, the other one
    /// slipping (open when its clamp force is 0), speeds kinematically consistent and twists
    /// at the quasi-static values of the rigid-body acceleration. Resets energies, counters and
    /// the integrator. Returns a warning when the engaged clutch cannot hold the required torque
    /// with the given clamp force and therefore starts slipping.
    pub fn initialize(&mut self, u: &Inputs, t0: f64) -> Option<String> {
        let p = &self.params;
        let k = if p.initial_gear == 4 { 1 } else { 0 };
        let j = 1 - k;
        let (gk, gj) = (p.gear_ratio(k), p.gear_ratio(j));
        let w_v = p.initial_vehicle_speed / p.wheel_radius;
        let w_d = gk * w_v;
        let t_e = self.map.torque(u.throttle, w_d);
        let t_v = road_load(p, w_v, u.road_grade);
        let slip_j = w_d - gj * w_v;
        let t_cj = SlipDir::of(slip_j).sign() * p.kinetic_torque(u.clamp_forces()[j]);
        // Rigid-body acceleration of the wheel with clutch k locked and clutch j slipping.
        let alpha = (gk * t_e - t_v - (gk - gj) * t_cj)
            / ((p.engine_inertia + p.drum_inertia) * gk * gk + p.transmission_inertia + p.vehicle_inertia);
        let mut x = [0.0; N_STATES];
        x[X_W_E] = w_d;
        x[X_W_D] = w_d;
        x[X_W_T] = w_v;
        x[X_W_V] = w_v;
        x[X_TWIST_D] = (t_e - p.engine_inertia * gk * alpha) / p.damper_stiffness;
        x[X_TWIST_T] = (p.vehicle_inertia * alpha + t_v) / p.driveshaft_stiffness;
        x[X_T_LAG] = t_e;
        self.x = x;
        self.modes[k] = ClutchMode::Locked;
        self.modes[j] = ClutchMode::Slipping(SlipDir::of(slip_j));
        self.time = t0;
        self.clutch_events = 0;
        self.solver = Dopri5::new(N_STATES);

        let e = evaluate(p, &self.map, u, self.modes, &self.x);
        if e.t_c[k].abs() > e.capacity[k] {
            self.modes[k] = ClutchMode::Slipping(SlipDir::of(e.t_c[k]));
            return Some(format!(
                "clutch {} cannot hold the initial gear {}: it must carry {:.1} N.m but its static capacity is {:.1} N.m \
                 (clamp force {:.1} N); it starts slipping",
                k + 1,
                p.initial_gear,
                e.t_c[k],
                e.capacity[k],
                u.clamp_forces()[k]
            ));
        }
        None
    }

    /// Integrate over [t, t + h] with the inputs held constant, locating every clutch event.
    /// `tol` is the relative tolerance. On error the powertrain keeps its state at t.
    pub fn step(&mut self, u: &Inputs, t: f64, h: f64, tol: f64) -> Result<StepReport, String> {
        let mut report = StepReport::default();
        self.step_into(u, t, h, tol, &mut report)?;
        Ok(report)
    }

    /// [`Powertrain::step`] writing into `report` (cleared first): its buffer is reused, so a
    /// step with clutch events does not allocate once the buffer has the capacity.
    pub fn step_into(&mut self, u: &Inputs, t: f64, h: f64, tol: f64, report: &mut StepReport) -> Result<(), String> {
        let held = self.hold(u);
        self.step_held(&held, t, h, tol, report)
    }

    /// Inputs `u` with the terms of the equations that depend on them alone (for this
    /// powertrain's parameters and map), for [`Powertrain::step_held`] and
    /// [`Powertrain::outputs_held`]: a step and the outputs after it compute them once.
    pub fn hold(&self, u: &Inputs) -> HeldInputs {
        HeldInputs { u: *u, forcing: Forcing::new(&self.params, &self.map, u) }
    }

    /// [`Powertrain::step_into`] with inputs from [`Powertrain::hold`].
    pub fn step_held(
        &mut self,
        held: &HeldInputs,
        t: f64,
        h: f64,
        tol: f64,
        report: &mut StepReport,
    ) -> Result<(), String> {
        let (u, forcing) = (&held.u, &held.forcing);
        report.events.clear();
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("step size {h} must be positive and finite"));
        }
        let mut atol = NOMINAL;
        for a in &mut atol {
            *a *= tol;
        }
        let (p, map, solver) = (&self.params, &*self.map, &mut self.solver);
        let mut work = Workspace::<N_STATES, 2>::default();
        let carried = solver.checkpoint();
        solver.set_tolerances(tol, &atol);
        solver.h_max = 0.01;
        let t_end = t + h;
        let mut tc = t;
        let mut x = self.x;
        let mut modes = self.modes;
        let mut push = |ev: ClutchEvent| report.events.push(ev);

        // Inputs may have jumped at t: re-check both clutches before integrating.
        let mut known = resolve(p, map, forcing, tc, &mut x, &mut modes, None, None, &mut push);
        let mut n_events = 0;
        let result = loop {
            let sys = Sys { p, map, u, forcing, modes };
            // The state machine's evaluation at (x, modes) is the integrator's first one.
            if let Some(e) = &known {
                let mut g = [0.0; 2];
                sys.event_values(e, &mut g);
                work.set_start(&e.dx, &g);
            }
            match solver.integrate(&sys, &mut tc, &mut x, t_end, &mut work) {
                Err(e) => break Err(e),
                Ok(Outcome::Reached) => break Ok(()),
                Ok(Outcome::Event { index, .. }) => {
                    n_events += 1;
                    if n_events > MAX_EVENTS_PER_STEP {
                        break Err(format!("more than {MAX_EVENTS_PER_STEP} clutch events in one step at t = {tc}"));
                    }
                    known = resolve(p, map, forcing, tc, &mut x, &mut modes, Some(index), None, &mut push);
                }
            }
        };
        if let Err(e) = result {
            solver.restore(carried);
            return Err(format!("powertrain integration failed in [{t}, {t_end}]: {e}"));
        }
        self.x = x;
        self.modes = modes;
        self.time = t_end;
        self.clutch_events += report.events.iter().filter(|e| e.kind != ClutchEventKind::SlipReversed).count() as u64;
        Ok(())
    }

    /// All outputs at the current time with inputs `u`, honouring ModelStructure: outputs
    /// declared without input dependencies (speeds, slips, flags, gear, energies, counters)
    /// come from the state as the last step left it; the direct-feedthrough ones (clutch
    /// torques and their estimates) are evaluated with `u` after re-checking the clutch modes
    /// with `u`, exactly as the next step will start. The accelerations see `u` only through
    /// the road grade (they do not depend on the clutch modes).
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        self.outputs_held(&self.hold(u))
    }

    /// [`Powertrain::outputs`] with inputs from [`Powertrain::hold`].
    pub fn outputs_held(&self, held: &HeldInputs) -> Outputs {
        let (p, forcing) = (&self.params, &held.forcing);
        let x = &self.x;
        let e0 = evaluate_with(p, &self.map, forcing, self.modes, x);
        let (mut xr, mut modes_r) = (self.x, self.modes);
        // The re-check starts from e0 (the same state, modes and inputs) and returns the
        // evaluation at the modes it settles on: no evaluation is made twice.
        let e = resolve(p, &self.map, forcing, self.time, &mut xr, &mut modes_r, None, Some(e0), &mut |_| {})
            .unwrap_or_else(|| evaluate_with(p, &self.map, forcing, modes_r, &xr));
        let locked = [self.modes[0] == ClutchMode::Locked, self.modes[1] == ClutchMode::Locked];
        let count = |n: u64| i32::try_from(n).unwrap_or(i32::MAX);
        let solver = self.solver.stats();
        Outputs {
            engine_speed: x[X_W_E],
            drum_speed: x[X_W_D],
            transmission_speed: x[X_W_T],
            wheel_speed: x[X_W_V],
            vehicle_speed: x[X_W_V] * p.wheel_radius,
            vehicle_acceleration: e0.dx[X_W_V] * p.wheel_radius,
            wheel_acceleration: e0.dx[X_W_V],
            clutch1_slip_speed: e0.slip[0],
            clutch2_slip_speed: e0.slip[1],
            clutch1_torque: e.t_c[0],
            clutch2_torque: e.t_c[1],
            clutch1_torque_estimate: torque_estimate(p, &e, 0),
            clutch2_torque_estimate: torque_estimate(p, &e, 1),
            engine_torque: e0.t_e,
            output_shaft_torque: e0.t_s,
            clutch1_friction_energy: x[X_FRICTION[0]],
            clutch2_friction_energy: x[X_FRICTION[1]],
            engine_work: x[X_ENGINE_WORK],
            road_load_work: x[X_ROAD_WORK],
            damper_energy: x[X_DAMPER],
            kinetic_energy: kinetic_energy(p, x),
            spring_energy: spring_energy(p, x),
            road_load_torque: e0.t_v,
            clutch1_capacity: e0.capacity[0],
            clutch2_capacity: e0.capacity[1],
            clutch1_locked: locked[0],
            clutch2_locked: locked[1],
            // 3 or 4 while that gear's clutch is locked, 0 while both slip.
            engaged_gear: match locked {
                [true, _] => 3,
                [_, true] => 4,
                _ => 0,
            },
            clutch_events: count(self.clutch_events),
            solver_steps: count(solver.steps),
            solver_rhs_evaluations: count(solver.rhs_evaluations),
        }
    }
}

/// The stick–slip state machine (docs/MODEL.md §1.4), applied at the start of every step and after
/// every located event. `forced` is the index of the event function that just fired: a locked
/// clutch whose break-away was located breaks away even if round-off puts |T_C| a hair below
/// T_S, and a slipping clutch whose slip reversal was located counts as synchronous.
/// `known` is the evaluation at (`x`, `modes`) if the caller has it; returns the evaluation at
/// the final (`x`, `modes`) if one was made. The model is evaluated once per change of them,
/// not once per question.
#[allow(clippy::too_many_arguments)]
fn resolve(
    p: &PowertrainParams,
    map: &EngineMap,
    forcing: &Forcing,
    t: f64,
    x: &mut [f64; N_STATES],
    modes: &mut [ClutchMode; 2],
    mut forced: Option<usize>,
    known: Option<Eval>,
    on_event: &mut dyn FnMut(ClutchEvent),
) -> Option<Eval> {
    let event = |k: usize, kind, torque, capacity| ClutchEvent { time: t, clutch: k + 1, kind, torque, capacity };
    // The evaluation at the current (x, modes); None after they changed.
    let mut current = known;
    let at = |x: &[f64; N_STATES], modes: [ClutchMode; 2], current: &mut Option<Eval>| -> Eval {
        *current.get_or_insert_with(|| evaluate_with(p, map, forcing, modes, x))
    };
    for _pass in 0..4 {
        let mut changed = false;
        // Locked → slipping when the constraint torque exceeds the static capacity.
        for k in 0..2 {
            if modes[k] == ClutchMode::Locked {
                let e = at(x, *modes, &mut current);
                if e.t_c[k].abs() > e.capacity[k] || forced == Some(k) {
                    modes[k] = ClutchMode::Slipping(SlipDir::of(e.t_c[k]));
                    current = None;
                    on_event(event(k, ClutchEventKind::BrokeAway, e.t_c[k], e.capacity[k]));
                    changed = true;
                }
            }
        }
        // Slipping: lock when synchronous and able to hold, else slip the way the torque drives.
        for k in 0..2 {
            let ClutchMode::Slipping(dir) = modes[k] else { continue };
            let e = at(x, *modes, &mut current);
            let slip = e.slip[k];
            let synchronous = slip.abs() < p.lock_speed_tolerance || forced == Some(k);
            // Never both locked (γ₁ ≠ γ₂: both synchronous only at ω_T = 0).
            let other_locked = modes[1 - k] == ClutchMode::Locked;
            if synchronous && e.capacity[k] > 0.0 && !other_locked {
                let mut trial = *modes;
                trial[k] = ClutchMode::Locked;
                let mut xt = *x;
                project_lock(p, k, &mut xt);
                let et = evaluate_with(p, map, forcing, trial, &xt);
                let t_req = et.t_c[k];
                if t_req.abs() <= et.capacity[k] {
                    *x = xt;
                    *modes = trial;
                    current = Some(et);
                    on_event(event(k, ClutchEventKind::Locked, t_req, et.capacity[k]));
                    changed = true;
                } else if SlipDir::of(t_req) != dir {
                    modes[k] = ClutchMode::Slipping(SlipDir::of(t_req));
                    current = None;
                    on_event(event(k, ClutchEventKind::SlipReversed, t_req, et.capacity[k]));
                    changed = true;
                }
            } else if !synchronous && SlipDir::of(slip) != dir {
                // The slip direction of a clutch without clamp force is free to drift; put it
                // back in line with the slip before the clutch can carry torque.
                modes[k] = ClutchMode::Slipping(SlipDir::of(slip));
                current = None;
                changed = true;
            }
        }
        forced = None;
        if !changed {
            break;
        }
    }
    current
}
