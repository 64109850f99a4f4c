//! Reference results in the layout of the FMI cross-check rules (modelica/fmi-cross-check:
//! `<Model>_ref.csv`, `<Model>_in.csv`, `<Model>_ref.opt`), computed by running the model through
//! the library's own exports (`dct_fmu::FUNCTIONS`, with the `fmi2-host` importer) exactly the
//! way fmpy's `simulate_fmu` drives a
//! co-simulation FMU: fmi2SetupExperiment with the tolerance of the .opt file, the inputs at the
//! start time applied in initialization mode, then at every communication point t_k = k·StepSize
//! the inputs of the input file (continuous inputs linearly interpolated, discrete ones held),
//! one fmi2DoStep, and every output recorded. The packager writes the files into each FMU's
//! `documentation/` folder; tests/python/test_reference_results.py simulates the packaged FMU
//! with fmpy from the same files and compares.
//!
//! One short scenario per model, chosen to cross events: the Powertrain a clutch handover
//! (clutch 2 locks), the ClutchHydraulics a fast fill then a holding current (the spool hits its
//! stops, the piston touches the plates), the ShiftController an upshift request with steady
//! plant signals (it runs through its shift phases).

use std::fmt::Write as _;

use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variability, Variable};
use dct_fmu::fmi2::model::{Scenario, Signal};
use fmi2_ffi::fmi2Status::{self, *};
use fmi2_host::{Instance, Instantiation};

/// Experiment settings of the `_ref.opt` file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub rel_tol: f64,
}

/// The three files.
pub struct Reference {
    pub ref_csv: String,
    /// None for a model without inputs.
    pub in_csv: Option<String>,
    pub opt: String,
}

/// A running instance of the library's own exports (the reference run must not fail; a failing
/// call is reported with its status and what the FMU logged).
struct Run {
    fmu: Instance<'static>,
    md: &'static ModelDescription,
}

impl Run {
    /// Instantiated, the experiment set up with `tolerance`, in initialization mode.
    fn new(md: &'static ModelDescription, resource_uri: Option<&str>, tolerance: f64) -> Result<Run, String> {
        let how = Instantiation::new("reference", md.guid).resources(resource_uri);
        let fmu = Instance::new(&dct_fmu::FUNCTIONS, &how)
            .map_err(|records| format!("{}: fmi2Instantiate failed: {records:?}", md.model_name))?;
        let run = Run { fmu, md };
        run.check(run.fmu.setup_experiment(Some(tolerance), 0.0, None), "fmi2SetupExperiment")?;
        run.check(run.fmu.enter(), "fmi2EnterInitializationMode")?;
        Ok(run)
    }

    fn check(&self, status: fmi2Status, what: &str) -> Result<(), String> {
        if status <= fmi2Warning {
            Ok(())
        } else {
            Err(format!("{what} returned {}: {:?}", status.name(), self.fmu.errors()))
        }
    }

    fn var(&self, name: &str) -> Result<&'static Variable, String> {
        self.md.by_name(name).ok_or_else(|| format!("{} has no variable {name}", self.md.model_name))
    }

    fn get(&self, name: &str) -> Result<f64, String> {
        let v = self.var(name)?;
        let vr = v.value_reference;
        let (status, value) = match v.var_type {
            VarType::Real => self.fmu.get_real(vr),
            VarType::Integer => {
                let (status, x) = self.fmu.get_integer(vr);
                (status, f64::from(x))
            }
            VarType::Boolean => {
                let (status, x) = self.fmu.get_boolean(vr);
                (status, f64::from(x != 0))
            }
            VarType::String => return Err(format!("{name} is a String")),
        };
        self.check(status, name)?;
        Ok(value)
    }

    fn set(&self, name: &str, x: f64) -> Result<(), String> {
        let v = self.var(name)?;
        let vr = v.value_reference;
        let status = match v.var_type {
            VarType::Real => self.fmu.set_real(vr, x),
            VarType::Integer => self.fmu.set_integer(vr, x as i32),
            VarType::Boolean => self.fmu.set_boolean(vr, x != 0.0),
            VarType::String => return Err(format!("{name} is a String")),
        };
        self.check(status, name)
    }
}

/// The value of `signal` at `t` as fmpy's `Input.interpolate` computes it (after an event).
pub fn input_at(signal: &Signal, discrete: bool, t: f64) -> f64 {
    let p = &signal.points;
    let i0 = p.partition_point(|(ti, _)| *ti < t);
    if i0 == 0 {
        return p[0].1;
    }
    if i0 == p.len() {
        return p[p.len() - 1].1;
    }
    if discrete {
        let mut i = i0 - 1;
        while i + 1 < p.len() && (p[i + 1].0 < t || is_close(t, p[i + 1].0)) {
            i += 1;
        }
        return p[i].1;
    }
    let ((t0, v0), (t1, v1)) = (p[i0 - 1], p[i0]);
    let w0 = (t1 - t) / (t1 - t0);
    let w1 = 1.0 - w0;
    w0 * v0 + w1 * v1
}

/// Python's math.isclose with its defaults (rel_tol 1e-9), as fmpy uses it.
fn is_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The scenario of a model (`Model::reference_scenario`, in the model's folder): options and
/// input signals, from the model's own parameters read in initialization mode of a probe
/// instance.
pub fn scenario(md: &'static ModelDescription, resource_uri: Option<&str>) -> Result<(Options, Vec<Signal>), String> {
    let entry = dct_fmu::fmi2::registry::find(dct_fmu::MODELS, md.guid)
        .ok_or_else(|| format!("{} is not a model of this library", md.model_name))?;
    let rel_tol = 1e-6;
    let probe = Run::new(md, resource_uri, rel_tol)?;
    let Scenario { stop_time, signals } = (entry.reference_scenario)(&|name| probe.get(name))?;
    Ok((Options { start_time: 0.0, stop_time, step_size: 1e-3, rel_tol }, signals))
}

fn number(x: f64) -> String {
    format!("{x}")
}

/// Simulate the scenario and render the three files.
pub fn generate(md: &'static ModelDescription, resource_uri: Option<&str>) -> Result<Reference, String> {
    let (options, scenario_signals) = scenario(md, resource_uri)?;
    let discrete: Vec<bool> = scenario_signals
        .iter()
        .map(|s| {
            md.by_name(s.name).is_some_and(|v| matches!(v.variability, Variability::Discrete | Variability::Tunable))
        })
        .collect();
    // The input file's table: one row per breakpoint time of any signal and the stop time, every
    // signal evaluated there. The run is driven from this table, not from the scenario's own
    // breakpoints, so that it interpolates between exactly the points fmpy reads from the file:
    // a hold segment that ends at a breakpoint of another signal (or the stop time) is
    // interpolated between two equal values, which can be 1 ulp off the value itself
    // (w0·v + (1 − w0)·v), and fmpy sees that ulp too.
    let mut times: Vec<f64> = scenario_signals.iter().flat_map(|s| s.points.iter().map(|p| p.0)).collect();
    times.push(options.stop_time);
    times.sort_by(f64::total_cmp);
    times.dedup();
    let signals: Vec<Signal> = scenario_signals
        .iter()
        .zip(&discrete)
        .map(|(s, d)| Signal { name: s.name, points: times.iter().map(|&t| (t, input_at(s, *d, t))).collect() })
        .collect();
    let outputs: Vec<&'static str> = md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type != VarType::String)
        .map(|v| v.name)
        .collect();
    let run = Run::new(md, resource_uri, options.rel_tol)?;
    let apply = |t: f64| -> Result<(), String> {
        for (s, d) in signals.iter().zip(&discrete) {
            run.set(s.name, input_at(s, *d, t))?;
        }
        Ok(())
    };
    let mut csv = String::from("\"time\"");
    for name in &outputs {
        write!(csv, ",\"{name}\"").unwrap();
    }
    csv.push('\n');
    let record = |csv: &mut String, t: f64| -> Result<(), String> {
        csv.push_str(&number(t));
        for name in &outputs {
            csv.push(',');
            csv.push_str(&number(run.get(name)?));
        }
        csv.push('\n');
        Ok(())
    };
    apply(options.start_time)?;
    run.check(run.fmu.exit(), "fmi2ExitInitializationMode")?;
    record(&mut csv, options.start_time)?;
    let n = ((options.stop_time - options.start_time) / options.step_size).round() as usize;
    let mut t = options.start_time;
    for k in 0..n {
        apply(t)?;
        let next = options.start_time + (k + 1) as f64 * options.step_size;
        run.check(run.fmu.step(t, next - t), &format!("fmi2DoStep at t = {t}"))?;
        t = next;
        record(&mut csv, t)?;
    }
    let in_csv = input_file(&signals, &times);
    let opt = options_file(&options);
    Ok(Reference { ref_csv: csv, in_csv, opt })
}

/// The input file (`_in.csv`): every signal at every breakpoint time; None without inputs.
fn input_file(signals: &[Signal], times: &[f64]) -> Option<String> {
    (!signals.is_empty()).then(|| {
        let mut text = String::from("\"time\"");
        for s in signals {
            write!(text, ",\"{}\"", s.name).unwrap();
        }
        text.push('\n');
        for (row, t) in times.iter().enumerate() {
            text.push_str(&number(*t));
            for s in signals {
                text.push(',');
                text.push_str(&number(s.points[row].1));
            }
            text.push('\n');
        }
        text
    })
}

/// The options file (`_ref.opt`) of the cross-check layout.
fn options_file(options: &Options) -> String {
    format!(
        "StartTime, {}\nStopTime, {}\nStepSize, {}\nRelTol, {}\n",
        number(options.start_time),
        number(options.stop_time),
        number(options.step_size),
        number(options.rel_tol)
    )
}
