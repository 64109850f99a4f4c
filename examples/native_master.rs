//! A native (compiled) Gauss–Seidel co-simulation master: the same fixed-step scheme, order,
//! connections and initialization as python/dct/cosim/runner.py, with no Python in the step loop.
//! Not a test and not part of the FMUs: a measuring tool and the reference for "what a compiled
//! importer gets".
//!
//! It executes a *plan* written by benches/native_master.py (which reads python/dct/system/
//! definition.py, the cases and the packaged FMUs' modelDescriptions), so that the system
//! definition exists once:
//!
//! ```text
//! time <start> <stop> <step>
//! instance <name> <shared library> <guid> <resource URI>      (in Gauss–Seidel order)
//! param <instance index> r|i|b <value reference> <value>      (set in instantiated mode)
//! out <instance index> r|i|b <value reference> <bus index>    (r: real bus; i, b: integer bus)
//! in <instance index> r|i|b <value reference> <bus index>
//! rate <instance index> <m>           (optional, default 1: stepped every m base steps)
//! skip 0|1                             (optional, default 0: 1 = leave out unchanged fmi2Set*)
//! ```
//!
//! `rate` and `skip` are the runner's multi-rate steps and skipped sets (python/dct/cosim/rates.py):
//! an instance with rate m is set, stepped over m h (the last step shorter when m does not divide
//! the number of steps) and read only at the base steps k = 0, m, 2m, ...; with skip, an fmi2Set*
//! whose values (Reals compared bitwise, Booleans as the raw bus integers) all equal those of the
//! instance's last call of that kind is left out. So the master makes the runner's calls exactly.
//!
//! Usage: `native_master PLAN [--linked] [--result FILE] [--latency FILE] [--repeat N]`
//! * default: every instance's shared library (binaries/linux64/<Model>.so of the extracted FMU)
//!   is loaded with dlopen (libloading) and called through its C ABI;
//! * `--linked`: the same C entry points, linked into this binary (dct_fmu's rlib) instead of
//!   dlopen'd, so that the counting global allocator below sees the FMUs' allocations: the
//!   report gives the number of heap allocations made inside fmi2DoStep (per instance);
//! * `--result FILE`: the recorded rows (time, real bus, integer bus as f64; little endian), as
//!   runner.py's Result.data;
//! * `--latency FILE`: the wall time and the thread CPU time of every fmi2DoStep call, f64
//!   seconds, one row per communication step, two columns (wall, CPU) per instance
//!   (Instant::now and clock_gettime(CLOCK_THREAD_CPUTIME_ID) around each call);
//! * `--repeat N`: the whole run N times (new instances each time), the best wall time reported.
//!
//! Prints one line of `key=value` figures (wall time of the step loop, real-time factor,
//! allocations inside fmi2DoStep, fmi2Set* calls of the step loop per instance) for
//! benches/native_master.py.
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use fmi2_ffi::*;
use fmi2_host::{Instance, Instantiation, Library, Logger};

/// Counts heap allocations (alloc, alloc_zeroed, realloc) of this process.
struct CountingAllocator;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc_zeroed(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> u64 {
    ALLOCATIONS.load(Ordering::Relaxed)
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Real,
    Integer,
    Boolean,
}

fn kind(s: &str) -> Result<Kind, String> {
    match s {
        "r" => Ok(Kind::Real),
        "i" => Ok(Kind::Integer),
        "b" => Ok(Kind::Boolean),
        _ => Err(format!("unknown variable kind '{s}' (r, i or b)")),
    }
}

/// Value references of one kind of one instance and their places on the bus, in plan order.
#[derive(Default, Clone)]
struct Group {
    vr: Vec<fmi2ValueReference>,
    bus: Vec<usize>,
}

#[derive(Default, Clone)]
struct InstancePlan {
    name: String,
    library: String,
    guid: String,
    resources: String,
    params: Vec<(Kind, fmi2ValueReference, String)>,
    outputs: [Group; 3],
    inputs: [Group; 3],
    /// Communication step in base steps (runner.py `rates`).
    rate: usize,
}

struct Plan {
    start: f64,
    stop: f64,
    step: f64,
    instances: Vec<InstancePlan>,
    n_real: usize,
    n_int: usize,
    /// Leave out an fmi2Set* whose values were all set already (runner.py `skip_unchanged`).
    skip_unchanged: bool,
}

#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(step > 0.0)` refuses a NaN step too
fn parse_plan(text: &str) -> Result<Plan, String> {
    let mut plan =
        Plan { start: 0.0, stop: 0.0, step: 0.0, instances: Vec::new(), n_real: 0, n_int: 0, skip_unchanged: false };
    for (n, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split('\t').collect();
        let bad = |what: &str| format!("plan line {}: {what}: {line:?}", n + 1);
        let num = |s: &str| s.parse::<f64>().map_err(|_| bad("not a number"));
        let index = |s: &str| s.parse::<usize>().map_err(|_| bad("not an index"));
        match f.as_slice() {
            [] | [""] => {}
            ["time", start, stop, step] => {
                (plan.start, plan.stop, plan.step) = (num(start)?, num(stop)?, num(step)?);
            }
            ["instance", name, library, guid, resources] => plan.instances.push(InstancePlan {
                name: name.to_string(),
                library: library.to_string(),
                guid: guid.to_string(),
                resources: resources.to_string(),
                rate: 1,
                ..Default::default()
            }),
            ["rate", inst, m] => {
                let m = index(m)?;
                if m < 1 {
                    return Err(bad("a rate is an integer >= 1"));
                }
                plan.instances.get_mut(index(inst)?).ok_or_else(|| bad("no such instance"))?.rate = m;
            }
            ["skip", flag @ ("0" | "1")] => plan.skip_unchanged = *flag == "1",
            [what @ ("param" | "out" | "in"), inst, k, vr, rest] => {
                let i = index(inst)?;
                let k = kind(k).map_err(|e| bad(&e))?;
                let vr = vr.parse::<u32>().map_err(|_| bad("not a value reference"))?;
                let inst = plan.instances.get_mut(i).ok_or_else(|| bad("no such instance"))?;
                match *what {
                    "param" => inst.params.push((k, vr, rest.to_string())),
                    _ => {
                        let bus = index(rest)?;
                        let group =
                            if *what == "out" { &mut inst.outputs[k as usize] } else { &mut inst.inputs[k as usize] };
                        group.vr.push(vr);
                        group.bus.push(bus);
                        if *what == "out" {
                            if k == Kind::Real {
                                plan.n_real = plan.n_real.max(bus + 1);
                            } else {
                                plan.n_int = plan.n_int.max(bus + 1);
                            }
                        }
                    }
                }
            }
            _ => return Err(bad("unknown line")),
        }
    }
    for inst in &plan.instances {
        for g in &inst.outputs {
            // one fmi2Get* per group writes straight into its slice of the bus (as runner.py)
            if g.bus.windows(2).any(|w| w[1] != w[0] + 1) {
                return Err(format!("{}: the outputs of one kind must be contiguous on the bus", inst.name));
            }
        }
    }
    if !(plan.step > 0.0) || plan.instances.is_empty() {
        return Err("the plan needs a `time` line with a step > 0 and at least one instance".into());
    }
    Ok(plan)
}

/// One instantiated FMU of the plan with its input buffers.
struct Member<'f> {
    name: String,
    instance: Instance<'f>,
    plan: InstancePlan,
    real_in: Vec<f64>,
    int_in: Vec<i32>,
    bool_in: Vec<i32>,
    /// Per kind (Real, Integer, Boolean): the values of the last fmi2Set* of the inputs (Reals as
    /// bit patterns, Booleans as the raw bus integers, as runner.py compares them), None before it.
    last_set: [Option<Vec<u64>>; 3],
    /// fmi2Set* calls of the inputs made in the step loop (runner.py Result.info["set_calls"]).
    set_calls: u64,
}

fn check(status: fmi2Status, inst: &str, what: &str, t: f64) -> Result<(), String> {
    if (status as i32) > (fmi2Status::fmi2Warning as i32) {
        Err(format!("{inst} at t = {t}: {what} returned {status:?}"))
    } else {
        Ok(())
    }
}

impl<'f> Member<'f> {
    fn new(functions: &'f Functions, plan: &InstancePlan) -> Result<Member<'f>, String> {
        // No logger (as fmpy's default): nothing logged can allocate inside the measured calls.
        let how = Instantiation::new(&plan.name, &plan.guid).resources(Some(&plan.resources)).logger(Logger::Null);
        let instance =
            Instance::new(functions, &how).map_err(|_| format!("{}: fmi2Instantiate returned NULL", plan.name))?;
        let n = |k: Kind| plan.inputs[k as usize].vr.len();
        Ok(Member {
            name: plan.name.clone(),
            instance,
            plan: plan.clone(),
            real_in: vec![0.0; n(Kind::Real)],
            int_in: vec![0; n(Kind::Integer)],
            bool_in: vec![0; n(Kind::Boolean)],
            last_set: [None, None, None],
            set_calls: 0,
        })
    }

    fn set_parameters(&mut self) -> Result<(), String> {
        for (k, vr, value) in &self.plan.params {
            let what = format!("setting parameter vr {vr} = {value}");
            let status = match k {
                Kind::Real => self.instance.set_real(*vr, value.parse().map_err(|_| what.clone())?),
                Kind::Integer => self.instance.set_integer(*vr, value.parse().map_err(|_| what.clone())?),
                Kind::Boolean => self.instance.set_booleans(&[*vr], &[value.parse().map_err(|_| what.clone())?]),
            };
            check(status, &self.name, &what, 0.0)?;
        }
        Ok(())
    }

    /// Inputs gathered from the buses, one fmi2Set* per kind (runner.py's step loop); with
    /// `skip`, a kind whose gathered values equal those of its last fmi2Set* is not set.
    #[inline]
    fn set_inputs(&mut self, rbus: &[f64], ibus: &[i32], t: f64, skip: bool) -> Result<(), String> {
        let [r, i, b] = &self.plan.inputs;
        let unchanged = |last: &mut Option<Vec<u64>>, now: &mut dyn Iterator<Item = u64>| -> bool {
            if !skip {
                return false;
            }
            match last {
                Some(v) => {
                    let mut same = true;
                    for (old, new) in v.iter_mut().zip(now) {
                        same &= *old == new;
                        *old = new;
                    }
                    same
                }
                _ => {
                    *last = Some(now.collect());
                    false
                }
            }
        };
        if !r.vr.is_empty() && !unchanged(&mut self.last_set[0], &mut r.bus.iter().map(|&s| rbus[s].to_bits())) {
            for (dst, &src) in self.real_in.iter_mut().zip(&r.bus) {
                *dst = rbus[src];
            }
            self.set_calls += 1;
            check(self.instance.set_reals(&r.vr, &self.real_in), &self.name, "fmi2SetReal", t)?;
        }
        if !i.vr.is_empty() && !unchanged(&mut self.last_set[1], &mut i.bus.iter().map(|&s| ibus[s] as u32 as u64)) {
            for (dst, &src) in self.int_in.iter_mut().zip(&i.bus) {
                *dst = ibus[src];
            }
            self.set_calls += 1;
            check(self.instance.set_integers(&i.vr, &self.int_in), &self.name, "fmi2SetInteger", t)?;
        }
        if !b.vr.is_empty() && !unchanged(&mut self.last_set[2], &mut b.bus.iter().map(|&s| ibus[s] as u32 as u64)) {
            for (dst, &src) in self.bool_in.iter_mut().zip(&b.bus) {
                *dst = (ibus[src] != 0) as i32;
            }
            self.set_calls += 1;
            check(self.instance.set_booleans(&b.vr, &self.bool_in), &self.name, "fmi2SetBoolean", t)?;
        }
        Ok(())
    }

    /// Outputs straight into their slices of the buses.
    #[inline]
    fn get_outputs(&mut self, rbus: &mut [f64], ibus: &mut [i32], t: f64) -> Result<(), String> {
        let [r, i, b] = &self.plan.outputs;
        if let Some(&at) = r.bus.first() {
            let n = r.vr.len();
            check(self.instance.get_reals(&r.vr, &mut rbus[at..at + n]), &self.name, "fmi2GetReal", t)?;
        }
        if let Some(&at) = i.bus.first() {
            let n = i.vr.len();
            check(self.instance.get_integers(&i.vr, &mut ibus[at..at + n]), &self.name, "fmi2GetInteger", t)?;
        }
        if let Some(&at) = b.bus.first() {
            let n = b.vr.len();
            check(self.instance.get_booleans(&b.vr, &mut ibus[at..at + n]), &self.name, "fmi2GetBoolean", t)?;
        }
        Ok(())
    }
}

struct Outcome {
    wall: f64,
    rows: Vec<f64>,
    latency: Vec<f64>,
    step_allocations: Vec<u64>,
    set_calls: Vec<u64>,
    /// Per instance: the fmi2DoStep calls that allocated, and the first few of their times.
    allocating_steps: Vec<(u64, Vec<f64>)>,
}

/// One run of the plan: runner.py's Runner.run, operation for operation.
fn run(plan: &Plan, tables: &[&Functions], record_latency: bool) -> Result<Outcome, String> {
    let (t0, h) = (plan.start, plan.step);
    let n_steps = ((plan.stop - plan.start) / h).round() as usize;
    let mut insts = Vec::new();
    for (p, functions) in plan.instances.iter().zip(tables) {
        insts.push(Member::new(functions, p)?);
    }
    let mut rbus = vec![0.0; plan.n_real];
    let mut ibus = vec![0i32; plan.n_int];
    for inst in &insts {
        check(inst.instance.setup_experiment(None, t0, Some(plan.stop)), &inst.name, "fmi2SetupExperiment", t0)?;
    }
    for inst in &mut insts {
        inst.set_parameters()?;
    }
    for inst in &insts {
        check(inst.instance.enter(), &inst.name, "fmi2EnterInitializationMode", t0)?;
    }
    for inst in &mut insts {
        inst.get_outputs(&mut rbus, &mut ibus, t0)?;
    }
    let mut previous: Option<(Vec<f64>, Vec<i32>)> = None;
    let mut converged = false;
    for _ in 0..10 {
        for inst in &mut insts {
            inst.set_inputs(&rbus, &ibus, t0, false)?;
            inst.get_outputs(&mut rbus, &mut ibus, t0)?;
        }
        // runner.py compares with np.array_equal(equal_nan=True): NaN equals NaN
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x == y || (x.is_nan() && y.is_nan()));
        if let Some((r, i)) = &previous {
            if same(r, &rbus) && *i == ibus {
                converged = true;
                break;
            }
        }
        previous = Some((rbus.clone(), ibus.clone()));
    }
    if !converged {
        return Err("initialization did not converge in 10 passes".into());
    }
    for inst in &insts {
        check(inst.instance.exit(), &inst.name, "fmi2ExitInitializationMode", t0)?;
    }
    for inst in &mut insts {
        inst.get_outputs(&mut rbus, &mut ibus, t0)?;
        // runner.py's step loop starts with no last set: the first step sets every input
        inst.last_set = [None, None, None];
        inst.set_calls = 0;
    }

    let width = 1 + plan.n_real + plan.n_int;
    let mut rows = vec![0.0; (n_steps + 1) * width];
    let record = |row: &mut [f64], t: f64, rbus: &[f64], ibus: &[i32]| {
        row[0] = t;
        row[1..1 + rbus.len()].copy_from_slice(rbus);
        for (dst, &v) in row[1 + rbus.len()..].iter_mut().zip(ibus) {
            *dst = v as f64;
        }
    };
    record(&mut rows[..width], t0, &rbus, &ibus);
    // per step and instance: (wall time, CPU time of this thread); NaN where it is not stepped
    let mut latency = if record_latency { vec![f64::NAN; 2 * n_steps * insts.len()] } else { Vec::new() };
    let mut step_allocations = vec![0u64; insts.len()];
    let mut allocating_steps = vec![(0u64, Vec::with_capacity(5)); insts.len()];
    let wall = Instant::now();
    for k in 0..n_steps {
        let t = t0 + k as f64 * h;
        for (j, inst) in insts.iter_mut().enumerate() {
            let m = inst.plan.rate;
            if k % m != 0 {
                continue; // a multi-rate instance between its steps: outputs held on the bus
            }
            // m h, or what is left of the run for the last step (runner.py: (n_steps % m) * step)
            let h = if k + m > n_steps { (n_steps % m) as f64 * h } else { m as f64 * h };
            inst.set_inputs(&rbus, &ibus, t, plan.skip_unchanged)?;
            let before = allocations();
            let status = if record_latency {
                let cpu = thread_cpu_time();
                let start = Instant::now();
                let s = inst.instance.step(t, h);
                let wall = start.elapsed().as_secs_f64();
                let at = 2 * (k * step_allocations.len() + j);
                latency[at] = wall;
                latency[at + 1] = thread_cpu_time() - cpu;
                s
            } else {
                inst.instance.step(t, h)
            };
            let allocated = allocations() - before;
            if allocated > 0 {
                step_allocations[j] += allocated;
                let (n, times) = &mut allocating_steps[j];
                *n += 1;
                if times.len() < 400 {
                    times.push(t);
                }
            }
            check(status, &inst.name, "fmi2DoStep", t)?;
            inst.get_outputs(&mut rbus, &mut ibus, t + h)?;
        }
        record(&mut rows[(k + 1) * width..(k + 2) * width], t0 + (k + 1) as f64 * h, &rbus, &ibus);
    }
    let wall = wall.elapsed().as_secs_f64();
    for inst in &insts {
        check(inst.instance.terminate(), &inst.name, "fmi2Terminate", plan.stop)?;
    }
    let set_calls = insts.iter().map(|inst| inst.set_calls).collect();
    Ok(Outcome { wall, rows, latency, step_allocations, set_calls, allocating_steps })
}

/// CPU time of the calling thread (s): unlike the wall time it does not count the time the thread
/// was preempted, which on a shared machine dominates the largest wall-clock latencies.
fn thread_cpu_time() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid out pointer; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn write_f64(path: &str, data: &[f64]) -> Result<(), String> {
    let mut bytes = Vec::with_capacity(data.len() * 8);
    for v in data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::File::create(path).and_then(|mut f| f.write_all(&bytes)).map_err(|e| format!("{path}: {e}"))
}

fn main_inner() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: native_master PLAN [--linked] [--result FILE] [--latency FILE] [--repeat N]";
    let plan_path = args.first().ok_or(usage)?;
    let (mut linked, mut result, mut latency, mut repeat) = (false, None, None, 1usize);
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--linked" => linked = true,
            "--result" => result = Some(it.next().ok_or(usage)?.clone()),
            "--latency" => latency = Some(it.next().ok_or(usage)?.clone()),
            "--repeat" => repeat = it.next().and_then(|s| s.parse().ok()).filter(|&n| n >= 1).ok_or(usage)?,
            _ => return Err(usage.into()),
        }
    }
    let text = std::fs::read_to_string(plan_path).map_err(|e| format!("{plan_path}: {e}"))?;
    let plan = parse_plan(&text)?;
    // The exports linked into this binary, or each instance's shared library, loaded once and
    // kept until the end of main.
    let libraries = if linked {
        Vec::new()
    } else {
        plan.instances.iter().map(|inst| Library::load(Path::new(&inst.library))).collect::<Result<Vec<_>, _>>()?
    };
    let tables: Vec<&Functions> = if linked {
        plan.instances.iter().map(|_| &dct_fmu::FUNCTIONS).collect()
    } else {
        libraries.iter().map(Library::functions).collect()
    };
    let mut best: Option<Outcome> = None;
    for _ in 0..repeat {
        let outcome = run(&plan, &tables, latency.is_some())?;
        if best.as_ref().is_none_or(|b| outcome.wall < b.wall) {
            best = Some(outcome);
        }
    }
    let best = best.expect("repeat >= 1");
    if let Some(path) = &result {
        write_f64(path, &best.rows)?;
    }
    if let Some(path) = &latency {
        write_f64(path, &best.latency)?;
    }
    // instance:allocations:calls that allocated:first times (s, '/'-separated)
    let allocs: Vec<String> = plan
        .instances
        .iter()
        .zip(best.step_allocations.iter().zip(&best.allocating_steps))
        .map(|(p, (n, (calls, times)))| {
            let times: Vec<String> = times.iter().map(|t| format!("{t}")).collect();
            format!("{}:{n}:{calls}:{}", p.name, times.join("/"))
        })
        .collect();
    let set_calls: Vec<String> =
        plan.instances.iter().zip(&best.set_calls).map(|(p, n)| format!("{}:{n}", p.name)).collect();
    println!(
        "wall={:.6e} real_time_factor={:.6e} linked={linked} do_step_allocations={} set_calls={}",
        best.wall,
        (plan.stop - plan.start) / best.wall,
        if linked { allocs.join(",") } else { "unknown".into() },
        set_calls.join(",")
    );
    Ok(())
}

fn main() {
    if let Err(e) = main_inner() {
        eprintln!("native_master: {e}");
        std::process::exit(1);
    }
}
