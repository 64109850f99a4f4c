//! FMI binding of the powertrain: maps `Values` (generated handles of
//! modelDescription/Powertrain.xml) to [`Powertrain`] and back.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Inputs, Powertrain, PowertrainParams, StepReport};
use crate::engine_map::EngineMap;
use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, StepSettings,
};
use crate::fmi2::uri;
use crate::generated::powertrain::DESCRIPTION;

/// The Powertrain FMU.
#[derive(Debug, Serialize, Deserialize)]
pub struct PowertrainFmu {
    /// The FMU's unpacked `resources/` folder, if the importer gave one: the instance's, not
    /// part of an FMU state (`Model::restore_context`).
    #[serde(skip)]
    resource_dir: Option<PathBuf>,
    /// `None` until the first `initialize`.
    powertrain: Option<Powertrain>,
    /// The clutch events of the last step: a buffer reserved at instantiation and reused, so
    /// that a step with events does not allocate (its contents are not state: not serialized).
    #[serde(skip)]
    report: StepReport,
}
crate::clone_reuse::clone_reusing_buffers!(PowertrainFmu { resource_dir, powertrain, report });

impl PowertrainFmu {
    pub fn powertrain(&self) -> Option<&Powertrain> {
        self.powertrain.as_ref()
    }
}

/// Parameters from `values` (the preset decides I_T and K_T unless it is `custom`).
pub fn read_params(values: &Values) -> Result<PowertrainParams, String> {
    let mut p = PowertrainParams::from_values(values);
    p.apply_preset();
    p.validate()?;
    Ok(p)
}

/// The engine map named by the `engine_map_file` parameter: empty → `resource_dir/engine_map.csv`
/// (or the embedded default when no resource folder is known); otherwise a path or `file:` URI.
pub fn load_engine_map(spec: &str, resource_dir: Option<&Path>) -> Result<EngineMap, String> {
    let spec = spec.trim();
    if spec.is_empty() {
        return match resource_dir {
            Some(dir) => EngineMap::from_file(&dir.join("engine_map.csv")),
            None => Ok(EngineMap::default_map()),
        };
    }
    EngineMap::from_file(&path_from_spec(spec)?)
}

/// A plain path, or a `file:` URI (the FMI layer's parser, `fmi2::uri`).
fn path_from_spec(spec: &str) -> Result<PathBuf, String> {
    if !uri::is_file_uri(spec) {
        return Ok(PathBuf::from(spec));
    }
    uri::path_from_file_uri(spec).map_err(|e| format!("engine_map_file {e}"))
}

impl Model for PowertrainFmu {
    fn reference_scenario(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
        super::scenario::reference(start)
    }

    /// Its integrator gives up after 10^6 internal steps (≈ 2000 s of simulated time).
    fn discard_step() -> Option<f64> {
        Some(1e4)
    }

    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new(context: &InstanceContext) -> ModelResult<Self> {
        // A step rarely has more than 2 clutch events; more only reallocate.
        let report = StepReport { events: Vec::with_capacity(8) };
        Ok(PowertrainFmu { resource_dir: context.resource_dir.clone(), powertrain: None, report })
    }

    fn restore_context(&mut self, context: &InstanceContext) {
        self.resource_dir.clone_from(&context.resource_dir);
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64, log: &mut dyn ModelLog) -> ModelResult {
        let params = read_params(values).map_err(ModelError::Error)?;
        let map = load_engine_map(&params.engine_map_file, self.resource_dir.as_deref()).map_err(ModelError::Error)?;
        params.calculated().write_to(values);
        let mut pt = Powertrain::new(params, map).map_err(ModelError::Error)?;
        let u = Inputs::from_values(values);
        if let Some(warning) = pt.initialize(&u, start_time) {
            log.log(LogCategory::Warning, &warning);
        }
        pt.outputs(&u).write_to(values);
        self.powertrain = Some(pt);
        Ok(())
    }

    fn update_outputs(&mut self, values: &mut Values) {
        if let Some(pt) = &self.powertrain {
            pt.outputs(&Inputs::from_values(values)).write_to(values);
        }
    }

    fn check_state(&self, _time: f64) -> Result<(), String> {
        self.powertrain.as_ref().map_or(Ok(()), Powertrain::check)
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult {
        let PowertrainFmu { powertrain, report, .. } = self;
        let pt = powertrain
            .as_mut()
            .ok_or_else(|| ModelError::Error("do_step before the powertrain was initialized".into()))?;
        let held = pt.hold(&Inputs::from_values(values));
        pt.step_held(&held, time, step, settings.tolerance, report).map_err(ModelError::Discard)?;
        if log.enabled(LogCategory::Events) {
            for event in &report.events {
                log.log(LogCategory::Events, &event.to_string());
            }
        }
        // Consumed: empty, the FMI layer's rollback copy of it (capacity 0) need not grow.
        report.events.clear();
        pt.outputs_held(&held).write_to(values);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generated::powertrain::var;
    use crate::powertrain::ParameterPreset;

    struct Collect(Vec<(LogCategory, String)>);
    impl ModelLog for Collect {
        fn log(&mut self, category: LogCategory, message: &str) {
            self.0.push((category, message.to_string()));
        }
    }

    fn resources() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("resources/Powertrain")
    }

    fn instance(resource_dir: Option<PathBuf>) -> (PowertrainFmu, Values) {
        let ctx = InstanceContext { instance_name: "pt".into(), resource_dir };
        (PowertrainFmu::new(&ctx).unwrap(), Values::from_start(PowertrainFmu::description()))
    }

    #[test]
    fn initial_outputs_and_calculated_parameters() {
        let (mut m, mut v) = instance(Some(resources()));
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        assert!((v.real(var::CLUTCH_EFFECTIVE_RADIUS) - 0.0880952).abs() < 1e-6);
        assert_eq!(v.real(var::EFFECTIVE_TRANSMISSION_INERTIA), 0.28);
        assert!((v.real(var::ENGINE_SPEED) - 4.443 * 22.222_222_222_222_22 / 0.32).abs() < 1e-9);
        assert!(v.boolean(var::CLUTCH1_LOCKED) && !v.boolean(var::CLUTCH2_LOCKED));
        assert_eq!(v.integer(var::ENGAGED_GEAR), 3);
        // ≈ 205 N.m at ≈ 2950 rpm, throttle 0.3 (docs/MODEL.md §4).
        assert!((v.real(var::ENGINE_TORQUE) - 207.2).abs() < 1.0, "{}", v.real(var::ENGINE_TORQUE));
        assert!((v.real(var::CLUTCH1_CAPACITY) - 1000.0).abs() < 0.1);
    }

    #[test]
    fn preset_table2_fit_and_custom() {
        let (mut m, mut v) = instance(None);
        v.set_integer(var::PARAMETER_PRESET, ParameterPreset::Table2Fit.item());
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        assert_eq!(v.real(var::EFFECTIVE_TRANSMISSION_INERTIA), 2.47);
        assert_eq!(v.real(var::EFFECTIVE_DRIVESHAFT_STIFFNESS), 1.17e5);
        v.set_integer(var::PARAMETER_PRESET, ParameterPreset::Custom.item());
        v.set_real(var::TRANSMISSION_INERTIA, 1.5);
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        assert_eq!(v.real(var::EFFECTIVE_TRANSMISSION_INERTIA), 1.5);
        v.set_real(var::CLUTCH_INNER_RADIUS, 0.2);
        let e = m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap_err();
        assert!(matches!(&e, ModelError::Error(s) if s.contains("clutch_inner_radius")), "{e:?}");
    }

    #[test]
    fn engine_map_resolution() {
        // No resource folder → embedded default.
        assert_eq!(load_engine_map("", None).unwrap(), EngineMap::default_map());
        assert_eq!(load_engine_map("", Some(&resources())).unwrap(), EngineMap::default_map());
        // Resource folder without the file → error naming the file.
        let e = load_engine_map("", Some(Path::new("/no/such/res"))).unwrap_err();
        let expected = Path::new("/no/such/res").join("engine_map.csv").display().to_string();
        assert!(e.contains(&expected), "{e}");
        // Path and file: URIs (with a %-escaped space).
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("my map.csv");
        std::fs::write(&f, "throttle_percent,1000,2000\n0,10,20\n100,30,oops\n").unwrap();
        let e = load_engine_map(f.to_str().unwrap(), None).unwrap_err();
        assert!(e.contains("my map.csv") && e.contains("line 3"), "{e}");
        std::fs::write(&f, "throttle_percent,1000,2000\n0,10,20\n100,30,40\n").unwrap();
        // As an importer writes it: file:///tmp/x on Unix, file:///C:/x on Windows (RFC 8089).
        let absolute = f.to_str().unwrap().replace('\\', "/").replace(' ', "%20");
        let absolute = if absolute.starts_with('/') { absolute } else { format!("/{absolute}") };
        let uri = format!("file://{absolute}");
        let m = load_engine_map(&uri, None).unwrap();
        assert_eq!(m.torque(1.0, 2000.0 * std::f64::consts::PI / 30.0), 40.0);
        let uri = format!("file:{absolute}");
        assert_eq!(load_engine_map(&uri, None).unwrap(), m);
        let remote = load_engine_map("file://server/x.csv", None);
        #[cfg(unix)]
        assert!(remote.unwrap_err().contains("is not this machine"));
        #[cfg(not(unix))]
        assert!(remote.is_err());
    }

    #[test]
    fn bad_map_fails_initialize_with_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("engine_map.csv");
        std::fs::write(&f, "# header\nthrottle_percent,1000,2000\n0,10\n").unwrap();
        let (mut m, mut v) = instance(Some(dir.path().to_path_buf()));
        let e = m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap_err();
        assert!(matches!(&e, ModelError::Error(s) if s.contains("engine_map.csv") && s.contains("line 3")), "{e:?}");
    }

    #[test]
    fn steps_log_events_and_serialize() {
        let (mut m, mut v) = instance(Some(resources()));
        let mut log = Collect(vec![]);
        m.initialize(&mut v, 0.0, &mut log).unwrap();
        let p = PowertrainParams::table1();
        let settings = StepSettings { tolerance: 1e-7 };
        let h = 1e-3;
        let mut snapshot = None;
        for i in 0..700 {
            let t = i as f64 * h;
            let r = ((t - 0.1) / 0.05).clamp(0.0, 1.0);
            v.set_real(var::CLUTCH1_CLAMP_FORCE, 10135.0 * (1.0 - r));
            v.set_real(var::CLUTCH2_CLAMP_FORCE, r * p.force_for_kinetic_torque(300.0));
            m.update_outputs(&mut v);
            if i == 300 {
                snapshot = Some((postcard::to_allocvec(&m).unwrap(), v.clone()));
            }
            m.do_step(&mut v, t, h, &settings, &mut log).unwrap();
        }
        let locks: Vec<_> =
            log.0.iter().filter(|(c, s)| *c == LogCategory::Events && s.contains("clutch 2 locked at t=")).collect();
        assert!(!locks.is_empty(), "{:?}", log.0);
        assert!(v.integer(var::SOLVER_STEPS) > 700 && v.integer(var::SOLVER_RHS_EVALUATIONS) > 7 * 700);
        assert!(v.integer(var::CLUTCH_EVENTS) >= 2);

        // Restore at step 300 and replay: same values bit for bit.
        let (bytes, mut v2) = snapshot.unwrap();
        let mut m2: PowertrainFmu = postcard::from_bytes(&bytes).unwrap();
        for i in 300..700 {
            let t = i as f64 * h;
            let r = ((t - 0.1) / 0.05).clamp(0.0, 1.0);
            v2.set_real(var::CLUTCH1_CLAMP_FORCE, 10135.0 * (1.0 - r));
            v2.set_real(var::CLUTCH2_CLAMP_FORCE, r * p.force_for_kinetic_torque(300.0));
            m2.update_outputs(&mut v2);
            m2.do_step(&mut v2, t, h, &settings, &mut Collect(vec![])).unwrap();
        }
        assert_eq!(v2, v);
    }

    /// The FMI layer's rollback: a copy refreshed with `clone_from` before a step, copied back
    /// after it. The model continues exactly as if the step had not been made (the engine map
    /// is shared, the integrator's work vectors are no part of the model).
    #[test]
    fn rollback_copy_restores_exactly() {
        let (mut m, mut v) = instance(None);
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        let s = StepSettings { tolerance: 1e-7 };
        let h = 1e-3;
        let mut backup = m.clone();
        for i in 0..20 {
            m.do_step(&mut v, i as f64 * h, h, &s, &mut Collect(vec![])).unwrap();
        }
        let t = 20.0 * h;
        let reference: PowertrainFmu = postcard::from_bytes(&postcard::to_allocvec(&m).unwrap()).unwrap();
        let v_before = v.clone();
        backup.clone_from(&m);
        // A step into a shift (clutch 1 released, clutch 2 clamped), then rolled back.
        v.set_real(var::CLUTCH1_CLAMP_FORCE, 0.0);
        v.set_real(var::CLUTCH2_CLAMP_FORCE, 8000.0);
        m.do_step(&mut v, t, 5.0 * h, &s, &mut Collect(vec![])).unwrap();
        assert_ne!(m.powertrain(), reference.powertrain());
        m.clone_from(&backup);
        assert_eq!(m.powertrain(), reference.powertrain());
        let (mut a, mut b) = (m, reference);
        let (mut va, mut vb) = (v_before.clone(), v_before);
        for i in 0..30 {
            let ti = t + i as f64 * h;
            a.do_step(&mut va, ti, h, &s, &mut Collect(vec![])).unwrap();
            b.do_step(&mut vb, ti, h, &s, &mut Collect(vec![])).unwrap();
        }
        assert_eq!(va, vb);
        assert_eq!(a.powertrain(), b.powertrain());
    }

    #[test]
    fn solver_failure_is_a_discard_that_keeps_the_state() {
        let (mut m, mut v) = instance(None);
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        let before = m.powertrain().unwrap().clone();
        v.set_real(var::THROTTLE, f64::NAN);
        let e = m.do_step(&mut v, 0.0, 1e-3, &StepSettings { tolerance: 1e-6 }, &mut Collect(vec![])).unwrap_err();
        assert!(matches!(&e, ModelError::Discard(s) if s.contains("not finite")), "{e:?}");
        let after = m.powertrain().unwrap();
        assert_eq!((after.state(), after.modes(), after.time()), (before.state(), before.modes(), before.time()));
        assert_eq!(after.solver_stats(), before.solver_stats());
    }

    #[test]
    fn feedthrough_follows_modelstructure() {
        // Clutch 1 locked; its clamp force is dropped at a communication point. The clutch
        // torque (declared dependent on the inputs) shows the new mode at once; the locked flag
        // (declared without dependencies) changes with the next step, whose event is at t.
        let (mut m, mut v) = instance(None);
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        let s = StepSettings { tolerance: 1e-7 };
        m.do_step(&mut v, 0.0, 1e-3, &s, &mut Collect(vec![])).unwrap();
        let speed = v.real(var::DRUM_SPEED);
        assert!(v.real(var::CLUTCH1_TORQUE) > 150.0);
        v.set_real(var::CLUTCH1_CLAMP_FORCE, 0.0);
        m.update_outputs(&mut v);
        assert_eq!(v.real(var::CLUTCH1_TORQUE), 0.0);
        assert_eq!(v.real(var::CLUTCH1_TORQUE_ESTIMATE), 0.0);
        assert_eq!(v.real(var::CLUTCH1_CAPACITY), 0.0);
        assert!(v.boolean(var::CLUTCH1_LOCKED));
        assert_eq!(v.real(var::DRUM_SPEED), speed);
        let mut log = Collect(vec![]);
        m.do_step(&mut v, 1e-3, 1e-3, &s, &mut log).unwrap();
        assert!(!v.boolean(var::CLUTCH1_LOCKED));
        assert_eq!(v.integer(var::ENGAGED_GEAR), 0);
        assert!(log.0.iter().any(|(_, m)| m.starts_with("clutch 1 broke away at t=0.001000 s")), "{:?}", log.0);
    }

    #[test]
    fn engine_torque_lag() {
        let (mut m, mut v) = instance(None);
        v.set_real(var::ENGINE_TORQUE_LAG, 0.05);
        m.initialize(&mut v, 0.0, &mut Collect(vec![])).unwrap();
        let t0 = v.real(var::ENGINE_TORQUE);
        v.set_real(var::THROTTLE, 0.6);
        m.update_outputs(&mut v);
        assert_eq!(v.real(var::ENGINE_TORQUE), t0, "a lagged torque does not jump with the throttle");
        let s = StepSettings { tolerance: 1e-8 };
        for i in 0..50 {
            m.do_step(&mut v, i as f64 * 1e-3, 1e-3, &s, &mut Collect(vec![])).unwrap();
        }
        let map = EngineMap::default_map();
        let target = map.torque(0.6, v.real(var::ENGINE_SPEED));
        // After one time constant: 1 - 1/e of the way (the target drifts a little with speed).
        let frac = (v.real(var::ENGINE_TORQUE) - t0) / (target - t0);
        assert!((frac - (1.0 - (-1.0f64).exp())).abs() < 0.01, "{frac}");
    }

    #[test]
    fn do_step_before_initialize_is_an_error() {
        let (mut m, mut v) = instance(None);
        let e = m.do_step(&mut v, 0.0, 1e-3, &StepSettings { tolerance: 1e-6 }, &mut Collect(vec![])).unwrap_err();
        assert!(matches!(e, ModelError::Error(_)));
    }
}
