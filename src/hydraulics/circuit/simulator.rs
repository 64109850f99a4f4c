//! The circuit as the stiff solver sees it (one mode, fixed inputs), its discrete events, and
//! the `Simulator` that integrates it across communication steps, locating every event.

use super::*;

/// The circuit in one mode with fixed inputs, as the solver sees it.
struct ModeSystem<'a> {
    circuit: &'a Circuit,
    inputs: Inputs,
    mode: Mode,
}

impl StiffSystem<N, NE> for ModeSystem<'_> {
    fn rhs(&self, y: &State, f: &mut State) {
        self.circuit.rhs(y, &self.inputs, &self.mode, f);
    }
    fn jacobian(&self, y: &State, j: &mut SMatrix<f64, N, N>) {
        self.circuit.jacobian(y, &self.inputs, &self.mode, j);
    }
    fn events(&self, y: &State, g: &mut SVector<f64, NE>) {
        self.circuit.events(y, &self.inputs, &self.mode, g);
    }
    fn nominal(&self) -> State {
        self.circuit.nominal()
    }
    fn project(&self, y: &mut State) {
        self.circuit.project(y);
    }
    fn structure(&self) -> Option<&'static stiff::Structure<N>> {
        Some(&JACOBIAN_STRUCTURE)
    }
}

/// Which states each row of [`Circuit::jacobian`] may depend on, in any mode.
const fn jacobian_pattern() -> [u64; N] {
    const fn row(cols: &[usize]) -> u64 {
        let mut bits = 0u64;
        let mut i = 0;
        while i < cols.len() {
            bits |= 1 << cols[i];
            i += 1;
        }
        bits
    }
    let mut p = [0u64; N];
    p[PS] = row(&[PS, PC, X]);
    p[PC] = row(&[PS, PC, PE, PF1, PF2, PO, X]);
    p[PE] = row(&[PC, PE, X]);
    p[PF1] = row(&[PC, PF1, X, V]);
    p[PF2] = row(&[PC, PF2, X, V]);
    p[PO] = row(&[PC, PO, PK]);
    p[PK] = row(&[PO, PK, XP, VP]);
    p[X] = row(&[V]);
    p[V] = row(&[X, V, PF1, PF2, I]);
    p[XP] = row(&[VP]);
    p[VP] = row(&[PK, XP, VP]);
    p[I] = row(&[I]);
    p[VIN] = row(&[PO, PK]);
    p
}

/// The pattern with its elimination order for the sparse factorisation of the iteration matrix
/// (src/solver/lu.rs): a minimum-fill (Markowitz-type) order that eliminates the coil current,
/// the inflow volume and the piston first and the control gallery and the spool velocity last:
/// 22 multiply–adds and 17 divisions per factorisation (natural order: 85 and 28; dense: ≈ 650).
/// The static order was accepted (no partial pivoting needed) at every factorisation of every
/// case measured, largest row growth 5e2 (tests/hydraulics.rs checks it along the fast fill).
pub static JACOBIAN_STRUCTURE: stiff::Structure<N> =
    stiff::Structure::new([I, VIN, XP, VP, PK, PO, PS, PE, X, PF1, PF2, PC, V], jacobian_pattern());

/// A discrete event of the circuit ([`Circuit::apply_event`]); Display gives the log message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// The spool reached an end stop (`side`) at `velocity`; `held` if the force presses it there.
    SpoolAtStop {
        side: &'static str,
        velocity: f64,
        held: bool,
    },
    SpoolLeavesStop {
        side: &'static str,
    },
    /// The piston returned to its end stop at `velocity`; `held` if the force presses it there.
    PistonAtStop {
        velocity: f64,
        held: bool,
    },
    PistonLeavesStop,
    /// The piston reached the plate pack at `velocity`.
    Contact {
        velocity: f64,
    },
    Separation,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Event::SpoolAtStop { side, velocity, held } => write!(
                f,
                "spool hit its {side} end stop at {velocity:.4e} m/s (inelastic){}",
                if held { ", held" } else { ", rebounds with zero velocity" }
            ),
            Event::SpoolLeavesStop { side } => write!(f, "spool leaves its {side} end stop"),
            Event::PistonAtStop { velocity, held } => {
                write!(
                    f,
                    "piston returned to its end stop at {velocity:.4e} m/s (inelastic){}",
                    if held { ", held" } else { "" }
                )
            }
            Event::PistonLeavesStop => f.write_str("piston leaves its end stop (stroke begins)"),
            Event::Contact { velocity } => {
                write!(f, "piston contacts the plate pack (x_p = X_0) at {velocity:.4e} m/s")
            }
            Event::Separation => f.write_str("piston separates from the plate pack (clamp force 0)"),
        }
    }
}

/// Everything needed to continue a simulation bit-identically: state, mode, step-size hint,
/// counters and the Jacobian with its factorisation carried to the next step (the solver is
/// one-step: it keeps no other history).
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulator {
    #[serde(with = "state_serde")]
    pub y: State,
    pub mode: Mode,
    /// Step-size hint carried across communication points (0: let the solver choose).
    pub h: f64,
    pub stats: SolverStats,
    /// The solver's Jacobian and factorisation carried across communication points
    /// (src/solver/stiff.rs), made in `mode` with line pressure `kept_supply_pressure`: cleared
    /// when either changes. ∂f/∂y depends on the inputs through the line pressure only (the
    /// inlet orifice, [`Circuit::jacobian`]); a new current changes f, not ∂f/∂y, and the kept
    /// Jacobian was made at (nearly) the state the next step starts from, so it stays.
    #[serde(with = "kept_serde")]
    kept: Kept<N>,
    kept_supply_pressure: Option<f64>,
}

// Field-wise `clone_from`: the rollback copies keep the (boxed) matrices' storage.
clone_reusing_buffers!(Simulator { y, mode, h, stats, kept, kept_supply_pressure });

/// (De)serialize what a [`Kept`] is, its origin (the matrices are derived from it).
mod kept_serde {
    use super::{Kept, State, N};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(kept: &Kept<N>, s: S) -> Result<S::Ok, S::Error> {
        kept.origin().map(|(y, h)| (<[f64; N]>::from(y), h)).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Kept<N>, D::Error> {
        let origin = Option::<([f64; N], f64)>::deserialize(d)?;
        Ok(Kept::from_origin(origin.map(|(y, h)| (State::from(y), h))))
    }
}

/// (De)serialize the state vector as a plain array (nalgebra's serde feature is not enabled).
mod state_serde {
    use super::{State, N};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(y: &State, s: S) -> Result<S::Ok, S::Error> {
        let a: [f64; N] = (*y).into();
        a.serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<State, D::Error> {
        let a = <[f64; N]>::deserialize(d)?;
        Ok(State::from(a))
    }
}

/// Events per communication step before the step is given up as chattering.
const MAX_EVENTS_PER_STEP: usize = 1000;

impl Simulator {
    pub fn new(y: State, mode: Mode) -> Self {
        Simulator { y, mode, h: 0.0, stats: SolverStats::default(), kept: Kept::new(), kept_supply_pressure: None }
    }

    /// Integrate from `t` to `t_end` with constant `inputs`, locating and applying events;
    /// `on_event(time, event)` is called for each.
    pub fn advance(
        &mut self,
        circuit: &Circuit,
        inputs: &Inputs,
        t: f64,
        t_end: f64,
        rtol: f64,
        on_event: &mut dyn FnMut(f64, &Event),
    ) -> Result<(), String> {
        let inputs = circuit.clamp_inputs(*inputs);
        if circuit.params.coil_time_constant <= 0.0 {
            self.y[I] = inputs.solenoid_current;
        }
        let mut settings = Settings::new(rtol);
        settings.h_max = (t_end - t).max(1e-2);
        let mut time = t;
        let mut events = 0usize;
        if self.kept_supply_pressure != Some(inputs.supply_pressure) {
            self.kept.clear();
            self.kept_supply_pressure = Some(inputs.supply_pressure);
        }
        while time < t_end {
            let system = ModeSystem { circuit, inputs, mode: self.mode };
            let outcome = stiff::integrate(
                &system,
                &mut time,
                &mut self.y,
                t_end,
                &mut self.h,
                &settings,
                &mut self.stats,
                &mut self.kept,
            )
            .map_err(|e| format!("hydraulics solver failed: {e}"))?;
            match outcome {
                Outcome::Reached => break,
                Outcome::Event { index, time: te } => {
                    events += 1;
                    if events > MAX_EVENTS_PER_STEP {
                        return Err(format!(
                            "more than {MAX_EVENTS_PER_STEP} events in one step at t = {te} s (chattering)"
                        ));
                    }
                    let event = circuit.apply_event(index, &mut self.y, &inputs, &mut self.mode);
                    self.kept.clear(); // another mode: another Jacobian
                    on_event(te, &event);
                }
            }
        }
        Ok(())
    }
}
