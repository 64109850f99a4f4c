//! The initial (state, mode) of the circuit: the empty circuit at rest, or the steady state for
//! constant inputs (pseudo-transient integration, then a Newton polish).

use super::*;

impl Circuit {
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
        let pc = ((p.solenoid_force_gain * inputs.solenoid_current - p.spool_spring_preload)
            / p.feedback_area_difference)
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
        y[I] = inputs.solenoid_current;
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
            inputs.solenoid_current, inputs.supply_pressure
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
