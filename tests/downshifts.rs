//! Downshifts and repeated shifts of the ShiftController against the real Powertrain (ideal
//! actuation) in a Rust co-simulation loop: the power-on (kickdown) and the coast 4→3 downshift
//! complete within 0.8 s of the request with a bounded flare and no tie-up; 3→4→3 twice from the
//! same plant state gives the same metrics; a request during a shift is queued; the FMU state
//! taken in a downshift continues bit-identically. The hydraulic actuation of the same shifts is
//! tested through the FMUs (tests/python/test_system.py, test_drive.py). Run with `--nocapture` for the
//! figures.

mod controller_plant;

use controller_plant::{clutch_torques, locked, plant_inputs, set_plant_outputs};
use dct_fmu::controller::fmu::ShiftControllerFmu;
use dct_fmu::controller::ShiftType;
use dct_fmu::engine_map::EngineMap;
use dct_fmu::fmi2::description::Values;
use dct_fmu::fmi2::model::{InstanceContext, LogCategory, Model, ModelLog, StepSettings};
use dct_fmu::generated::shift_controller::{enums, var};
use dct_fmu::powertrain::{Inputs as PtInputs, Outputs as PtOutputs, Powertrain, PowertrainParams};

const SETTINGS: StepSettings = StepSettings { tolerance: 1e-7 };
/// Communication step of the loop (s).
const H: f64 = 1e-4;
/// The flare limit this controller holds in a power-on downshift: the engine at most this far
/// above 3rd's synchronous speed (rad/s; 30 rpm).
const FLARE_LIMIT: f64 = 30.0 * std::f64::consts::PI / 30.0;
/// Tie-up limit: the torque with which the two clutches may work against each other (N·m).
const TIE_UP_LIMIT: f64 = 10.0;

#[derive(Debug, Default)]
struct Collect(Vec<(LogCategory, String)>);
impl ModelLog for Collect {
    fn log(&mut self, category: LogCategory, message: &str) {
        self.0.push((category, message.to_string()));
    }
}

/// What a driver does: the pedal and the requested gear at time t.
type Driver = dyn Fn(f64) -> (f64, i32);

/// One sample of the loop (after the step to `t`).
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    phase: i32,
    shift_type: i32,
    gear: i32,
    plant: PtOutputs,
}

/// The controller (ideal actuation) and the Powertrain, in `gear` at `speed` (m/s).
struct Loop {
    controller: ShiftControllerFmu,
    values: Values,
    powertrain: Powertrain,
    inputs: PtInputs,
    log: Collect,
    /// Steps taken: t = steps·H, as an FMI master computes it (no accumulated round-off).
    steps: u64,
    t: f64,
}

impl Loop {
    fn new(gear: i32, speed: f64, pedal: f64) -> Loop {
        Loop::with(gear, speed, pedal, |_| {})
    }

    /// As `new`, with `configure` applied to the controller's values before initialization.
    fn with(gear: i32, speed: f64, pedal: f64, configure: impl FnOnce(&mut Values)) -> Loop {
        let ctx = InstanceContext { instance_name: "ctrl".into(), resource_dir: None };
        let mut controller = ShiftControllerFmu::new(&ctx).unwrap();
        let mut values = Values::from_start(ShiftControllerFmu::description());
        values.set_integer(var::ACTUATION, enums::actuation::IDEAL);
        values.set_integer(var::INITIAL_GEAR, gear);
        values.set_integer(var::REQUESTED_GEAR, gear);
        values.set_real(var::SHIFT_START_TIME, -1.0);
        values.set_real(var::ACCELERATOR_PEDAL, pedal);
        configure(&mut values);
        let params =
            PowertrainParams { initial_gear: gear, initial_vehicle_speed: speed, ..PowertrainParams::table1() };
        let mut powertrain = Powertrain::new(params, EngineMap::default_map()).unwrap();
        let mut log = Collect::default();
        controller.initialize(&mut values, 0.0, &mut log).unwrap();
        let mut inputs = plant_inputs(&values);
        assert!(powertrain.initialize(&inputs, 0.0).is_none());
        set_plant_outputs(&mut values, &powertrain.outputs(&inputs));
        controller.initialize(&mut values, 0.0, &mut log).unwrap();
        inputs = plant_inputs(&values);
        Loop { controller, values, powertrain, inputs, log, steps: 0, t: 0.0 }
    }

    /// Run to `t_end` with `driver`, returning a sample per step.
    fn run(&mut self, t_end: f64, driver: &Driver) -> Vec<Sample> {
        let mut out = Vec::new();
        while self.t < t_end - 0.5 * H {
            let t = self.t;
            let (pedal, gear) = driver(t);
            set_plant_outputs(&mut self.values, &self.powertrain.outputs(&self.inputs));
            self.values.set_real(var::ACCELERATOR_PEDAL, pedal);
            self.values.set_integer(var::REQUESTED_GEAR, gear);
            self.controller.do_step(&mut self.values, t, H, &SETTINGS, &mut self.log).unwrap();
            self.powertrain.step(&self.inputs, t, H, 1e-7).unwrap();
            self.inputs = plant_inputs(&self.values);
            self.steps += 1;
            self.t = self.steps as f64 * H;
            out.push(Sample {
                t: self.t,
                phase: self.values.integer(var::SHIFT_PHASE),
                shift_type: self.values.integer(var::SHIFT_TYPE),
                gear: self.values.integer(var::CURRENT_GEAR),
                plant: self.powertrain.outputs(&self.inputs),
            });
        }
        out
    }

    fn messages(&self, category: LogCategory) -> Vec<&str> {
        self.log.0.iter().filter(|(c, _)| *c == category).map(|(_, m)| m.as_str()).collect()
    }
}

/// The figures of one shift, from its request at `t_request` (docs/MODEL.md §5, extended).
#[derive(Debug, Clone, Copy)]
struct ShiftFigures {
    /// Request → the on-coming clutch locked in the plant and the off-going one carrying nothing.
    duration: f64,
    /// Largest engine speed above the new gear's synchronous speed (its ratio times the wheel
    /// speed: the transmission speed rings at 38 Hz), before the lock (rad/s).
    flare: f64,
    /// Largest torque with which the clutches work against each other (opposite signs) beyond
    /// the handover, i.e. after the torque phase (N·m).
    tie_up: f64,
    /// Peak-to-peak wheel acceleration over the 0.3 s after the lock (rad/s²).
    pp: f64,
}

fn figures(samples: &[Sample], t_request: f64, to_gear: i32) -> ShiftFigures {
    let (on, off) = if to_gear == 3 { (0, 1) } else { (1, 0) };
    let ratio = PowertrainParams::table1().gear_ratio(on);
    let after: Vec<&Sample> = samples.iter().filter(|s| s.t > t_request).collect();
    let done = after
        .iter()
        .position(|s| locked(&s.plant)[on] && clutch_torques(&s.plant)[off] == 0.0 && s.gear == to_gear && s.phase == 0)
        .expect("the shift completes");
    let t_done = after[done].t;
    let lock = after.iter().position(|s| locked(&s.plant)[on]).unwrap();
    let t_lock = after[lock].t;
    let flare = after[..=lock]
        .iter()
        .map(|s| s.plant.engine_speed - ratio * s.plant.wheel_speed)
        .fold(f64::MIN, f64::max)
        .max(0.0);
    // Beyond the handover: from the end of the torque phase on (during it both clutches carry
    // torque by design).
    let handed_over = after.iter().rposition(|s| s.phase == 2 && s.t <= t_done).map_or(0, |i| i + 1);
    let tie_up = after[handed_over..]
        .iter()
        .take_while(|s| s.t <= t_lock.max(t_done) + 0.3)
        .map(|s| {
            let [a, b] = clutch_torques(&s.plant);
            if a * b < 0.0 {
                a.abs().min(b.abs())
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max);
    let window: Vec<f64> =
        after.iter().filter(|s| s.t > t_lock && s.t <= t_lock + 0.3).map(|s| s.plant.wheel_acceleration).collect();
    let pp = window.iter().cloned().fold(f64::MIN, f64::max) - window.iter().cloned().fold(f64::MAX, f64::min);
    ShiftFigures { duration: t_done - t_request, flare, tie_up, pp }
}

fn check_downshift(name: &str, f: &ShiftFigures) {
    println!(
        "{name}: done {:.0} ms after the request, flare {:.2} rad/s ({:.0} rpm), tie-up {:.1} N.m, p-p {:.2} rad/s2",
        1e3 * f.duration,
        f.flare,
        f.flare * 30.0 / std::f64::consts::PI,
        f.tie_up,
        f.pp
    );
    assert!(f.duration <= 0.8, "{name}: {:.3} s from the request to clutch 1 locked, clutch 2 open", f.duration);
    assert!(f.flare <= FLARE_LIMIT, "{name}: flare {:.2} rad/s", f.flare);
    assert!(f.tie_up <= TIE_UP_LIMIT, "{name}: tie-up {:.1} N.m", f.tie_up);
}

#[test]
fn kickdown_is_a_power_on_downshift_within_0_8_s() {
    // 75 km/h in 4th at pedal 0.3; at 1 s the pedal goes to 0.8 and 3rd is requested.
    let mut l = Loop::new(4, 75.0 / 3.6, 0.3);
    let samples = l.run(2.5, &|t| if t >= 1.0 { (0.8, 3) } else { (0.3, 4) });
    let types: Vec<i32> = samples.iter().map(|s| s.shift_type).filter(|&k| k != 0).collect();
    assert!(types.iter().all(|&k| k == ShiftType::PowerOnDownshift.item()), "{types:?}");
    check_downshift("kickdown", &figures(&samples, 1.0, 3));
    let phases: Vec<i32> = samples.windows(2).filter(|w| w[0].phase != w[1].phase).map(|w| w[1].phase).collect();
    assert_eq!(phases, [1, 3, 2, 4, 0], "inertia phase first");
}

#[test]
fn coast_downshift_within_0_8_s() {
    // 60 km/h in 4th, pedal released: the engine drags; 3rd requested at 1 s.
    let mut l = Loop::new(4, 60.0 / 3.6, 0.0);
    let samples = l.run(2.5, &|t| (0.0, if t >= 1.0 { 3 } else { 4 }));
    assert!(samples.iter().any(|s| s.shift_type == ShiftType::CoastDownshift.item()));
    let before = &samples[(0.99 / H) as usize].plant;
    assert!(before.engine_torque < 0.0 && before.clutch2_torque < 0.0, "the engine drags before the shift: {before:?}");
    check_downshift("coast downshift", &figures(&samples, 1.0, 3));
    let phases: Vec<i32> = samples.windows(2).filter(|w| w[0].phase != w[1].phase).map(|w| w[1].phase).collect();
    assert_eq!(phases, [1, 2, 3, 4, 0], "torque phase first");
}

/// The throttle blip of a coast downshift: the engine gives part of the speed-up torque, so the
/// on-coming clutch brakes the vehicle less, and the shift still completes in time.
#[test]
fn a_coast_downshift_with_a_throttle_blip_brakes_less() {
    let coast = |blip: f64| {
        let mut l = Loop::with(4, 60.0 / 3.6, 0.0, |v| v.set_real(var::DOWNSHIFT_BLIP_FRACTION, blip));
        let samples = l.run(2.5, &|t| (0.0, if t >= 1.0 { 3 } else { 4 }));
        let inertia: Vec<&Sample> = samples.iter().filter(|s| s.phase == 3).collect();
        let braking = inertia.iter().map(|s| -s.plant.clutch1_torque).fold(0.0, f64::max);
        let throttle = inertia.iter().map(|s| s.plant.engine_torque).fold(f64::MIN, f64::max);
        (figures(&samples, 1.0, 3), braking, throttle)
    };
    let (plain, braking, engine) = coast(0.0);
    let (blip, braking_blip, engine_blip) = coast(0.5);
    println!("coast: clutch 1 at most {braking:.0} N.m, engine at most {engine:.0} N.m; with a 0.5 blip {braking_blip:.0} / {engine_blip:.0} N.m, {:.0} ms", 1e3 * blip.duration);
    assert!(engine < 0.0 && engine_blip > 20.0, "the blip opens the throttle: {engine} vs {engine_blip} N.m");
    assert!(braking_blip < 0.8 * braking, "the on-coming clutch brakes less: {braking_blip} vs {braking} N.m");
    check_downshift("coast downshift with blip", &blip);
    assert!(plain.duration <= 0.8);
}

/// 3→4 at 2 s and 4→3 at 3.5 s from the start; at 5 s the plant is put back into its start
/// state and the same pair runs again at 7 s and 8.5 s: the controller, back in phase 0 after
/// each shift, gives the same figures. The plant sees the same 2 s before each pair; only the
/// controller carries over (its torque-estimate filter, 0.2 s, forgets the jump in 2 s).
#[test]
fn a_second_pair_from_the_same_state_gives_the_same_figures() {
    let mut l = Loop::new(3, 70.0 / 3.6, 0.3);
    let start = l.powertrain.clone();
    let pair = |t0: f64| move |t: f64| (0.3, if t >= t0 && t < t0 + 1.5 { 4 } else { 3 });
    let first = l.run(5.0, &pair(2.0));
    l.powertrain = start;
    let second = l.run(10.0, &pair(7.0));
    for (k, (t0, to_gear)) in [(0.0, 4), (1.5, 3)].into_iter().enumerate() {
        let a = figures(&first, 2.0 + t0, to_gear);
        let b = figures(&second, 7.0 + t0, to_gear);
        println!("shift {k}: first {a:?}, second {b:?}");
        for (x, y, what) in [(a.duration, b.duration, "duration"), (a.pp, b.pp, "p-p"), (a.flare, b.flare, "flare")] {
            assert!((x - y).abs() <= 0.01 * x.abs().max(1e-3), "shift {k} {what}: {x} vs {y}");
        }
    }
    assert_eq!(l.values.integer(var::SHIFT_COUNT), 4);
    assert!(l.messages(LogCategory::Warning).is_empty(), "{:?}", l.log.0);
}

#[test]
fn a_request_during_a_shift_is_queued_and_runs_after_it() {
    let mut l = Loop::new(3, 70.0 / 3.6, 0.3);
    // 4th requested at 1.0 s, 3rd already at 1.1 s (during the upshift).
    let samples = l.run(3.0, &|t| (0.3, if (1.0..1.1).contains(&t) { 4 } else { 3 }));
    let queued: Vec<&Sample> = samples.iter().filter(|s| s.t > 1.1 && s.t < 1.2).collect();
    assert!(queued.iter().all(|s| s.phase != 0), "the upshift is still running");
    assert_eq!(l.values.integer(var::CURRENT_GEAR), 3, "back in 3rd");
    assert_eq!(l.values.integer(var::SHIFT_COUNT), 2);
    let events = l.messages(LogCategory::Events);
    assert_eq!(events.iter().filter(|e| e.contains("queued;")).count(), 1, "{events:?}");
    assert!(events.iter().any(|e| e.starts_with("queued requested_gear: power on downshift 4->3")), "{events:?}");
    let up_done = samples.iter().position(|s| s.t > 1.0 && s.gear == 4 && s.phase == 0).unwrap();
    assert_eq!(samples[up_done + 10].phase, 1, "the queued downshift starts at the first steady sample");
}

/// Two runs of the same kickdown are bit-identical, and a copy of the controller taken in the
/// inertia phase (what fmi2GetFMUstate keeps), serialized and restored, continues bit-identically.
#[test]
fn a_downshift_is_deterministic_and_its_state_continues_bit_identically() {
    let kickdown = |t: f64| if t >= 0.5 { (0.8, 3) } else { (0.3, 4) };
    let run = || {
        let mut l = Loop::new(4, 75.0 / 3.6, 0.3);
        l.run(0.8, &kickdown);
        let saved = postcard::to_allocvec(&l.controller).unwrap();
        let rest = l.run(1.6, &kickdown);
        (l, saved, rest)
    };
    let (l, saved, rest) = run();
    assert_eq!(l.values.integer(var::SHIFT_COUNT), 1);
    let (_, saved_again, rest_again) = run();
    assert_eq!(saved, saved_again);
    let bits =
        |s: &[Sample]| -> Vec<u64> { s.iter().flat_map(|x| [x.t.to_bits(), x.plant.engine_speed.to_bits()]).collect() };
    assert_eq!(bits(&rest), bits(&rest_again));
    // The restored controller against a plant replayed from the same start.
    let mut m = Loop::new(4, 75.0 / 3.6, 0.3);
    m.run(0.8, &kickdown);
    m.controller = postcard::from_bytes(&saved).unwrap();
    assert_eq!(bits(&m.run(1.6, &kickdown)), bits(&rest));
}
