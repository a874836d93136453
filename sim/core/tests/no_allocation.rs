//! The step allocates nothing once a run has settled: the neighbour list and its cells, the
//! contact history, the per-chunk scratch and the reorder into cell order keep their buffers
//! from step to step, rebuilds and reorders included. A global allocator counts every
//! allocation (and reallocation) made while the stepper runs, after a warm-up long enough for
//! the flow to settle (its contact count steady within a few per cent) and the buffers to
//! reach the run's high-water mark (a buffer grows only past it: a sheared cohesive flow still
//! agglomerating, 4 % more contacts over the window, grew two history buffers). The scenes:
//! the dilute gas, and the dense sheared frictional cohesive flow sorted every 250 steps, in
//! calls of 1 and of 100 steps, and two gas-solid flows whose fluid steps every few particle
//! steps: the cooling one with the unsteady correction (each particle's own disturbance on every
//! mode), the local solid fraction and a coupling filter, and the driven (sedimenting) one with
//! the mean-slip drive on a grid large enough for the transforms to run on the thread pool.
//!
//! The file has its own `main` (`harness = false`): libtest's coordinating thread allocates
//! while a test runs (its notice of a test past 60 s, on a loaded machine), and the counting
//! allocator counts every thread, so only the stepper's threads may run while it counts.

use grains_core::scene::{Built, Scene};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        trace();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        trace();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Set (`ALLOC_TRACE=1`) to print where each counted allocation was made.
static TRACE: AtomicBool = AtomicBool::new(false);

thread_local!(static TRACING: Cell<bool> = const { Cell::new(false) });

fn trace() {
    if TRACE.load(Ordering::Relaxed) && !TRACING.with(|c| c.replace(true)) {
        let bt = std::backtrace::Backtrace::force_capture().to_string();
        let frames: Vec<&str> = bt
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
            .collect();
        eprintln!("allocation: {}", frames.join(" | "));
        TRACING.with(|c| c.set(false));
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn build(text: &str) -> Built {
    Scene::parse("alloc.toml", text)
        .expect("scene parses")
        .build()
        .expect("scene builds")
}

/// What a measured window saw.
struct Window {
    allocations: usize,
    rebuilds: u64,
    sorts: u64,
    fluid_steps: u64,
    /// Contacts at its start and end.
    contacts: (usize, usize),
}

fn contacts(b: &Built) -> usize {
    b.stepper.kernel().history(&b.world.particles).len()
}

/// Allocations made by `steps` steps of `b` after `warm` steps of warm-up, in calls of `call`.
fn allocations(b: &mut Built, warm: u64, steps: u64, call: u64) -> Window {
    b.stepper
        .steps(&mut b.world, warm, &mut ())
        .expect("stable warm-up");
    let t0 = *b.stepper.timers();
    let fluid_steps = |b: &Built| b.stepper.fluid().map_or(0, |f| f.counters().fluid_steps);
    let f0 = fluid_steps(b);
    let c0 = contacts(b);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    TRACE.store(std::env::var_os("ALLOC_TRACE").is_some(), Ordering::Relaxed);
    for _ in 0..steps / call {
        b.stepper
            .steps(&mut b.world, call, &mut ())
            .expect("stable");
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    TRACE.store(false, Ordering::Relaxed);
    let t1 = b.stepper.timers();
    Window {
        allocations,
        rebuilds: t1.rebuilds - t0.rebuilds,
        sorts: t1.sorts - t0.sorts,
        fluid_steps: fluid_steps(b) - f0,
        contacts: (c0, contacts(b)),
    }
}

const DILUTE: &str = "seed = 2\n[domain]\nsolid_fraction = 0.0827\n[particles]\ncount = 8000\n\
    diameter = 1.0\nmass = 1.0\n[initial]\ntemperature = 1.0\n\
    [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 88.0\n\
    [output]\nstress = false\n[time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\nsort_every = 500\n";

const SHEAR: &str = "seed = 5\n[domain]\nsolid_fraction = 0.5\n[particles]\ncount = 2744\n\
    diameter = 1.0\nmass = 1.0\n[initial]\nplacement = \"lattice\"\ntemperature = 4.0\n\
    [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 20.0\n\
    [effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 1e4\n\
    [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n\
    [shear]\nrate = 1.0\n[output]\nstress = false\n\
    [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\nsort_every = 250\n";

const HCGSF: &str = "kind = \"gas-solid\"\nseed = 1\n[domain]\nsolid_fraction = 0.2\n\
    [particles]\ncount = 660\ndiameter = 1.0\ndensity = 1.0\n\
    [initial]\nplacement = \"random\"\ntemperature = 1.0\n\
    [effects.contact]\nmodel = \"lsd\"\nk_star = 1.0e6\nrestitution = 0.8\n\
    [effects.fluid]\nmodel = \"spectral\"\ncells = 16\ndensity_ratio = 1000.0\nre_t = 3.0\n\
    closure = \"koch_sangani\"\ncorrection = \"unsteady\"\nfraction = \"local\"\n\
    filter_width = 1.5\n[output]\nstress = false\n[time]\nduration = 20.0\n";

const SGSF: &str = "kind = \"gas-solid\"\nseed = 1\n[domain]\nsolid_fraction = 0.2\n\
    [particles]\ncount = 660\ndiameter = 1.0\ndensity = 1.0\n\
    [initial]\nplacement = \"random\"\ntemperature = 0.04\n\
    [reference]\nspeed = 0.3\nmax_speed = 1.0\n\
    [effects.contact]\nmodel = \"lsd\"\nk_star = 1.0e4\nrestitution = 1.0\n\
    [effects.fluid]\nmodel = \"spectral\"\ncells = 32\ndensity_ratio = 100.0\n\
    drive_re = 30.0\ndrive_slip = 1.0\ndrive_axis = \"x\"\nclosure = \"tenneti\"\n\
    [output]\nstress = false\n[time]\nduration = 200.0\n";

const NAME: &str = "settled_runs_step_without_allocating";

/// Runs the one check unless the command line names a filter it does not match (as
/// `cargo test FILTER` passes to every test binary); `--list` lists it.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        println!("{NAME}: test");
        return;
    }
    // libtest's options that take a value in the next argument (`--test-threads 1`).
    const VALUED: [&str; 6] = [
        "--test-threads",
        "--skip",
        "--color",
        "--format",
        "--logfile",
        "-Z",
    ];
    let (mut filters, mut skips, mut it) = (Vec::new(), Vec::new(), args.iter());
    while let Some(a) = it.next() {
        if VALUED.contains(&a.as_str()) {
            if let Some(v) = it.next() {
                if a == "--skip" {
                    skips.push(v.as_str());
                }
            }
        } else if !a.starts_with('-') {
            filters.push(a.as_str());
        }
    }
    let skipped = skips.iter().any(|s| NAME.contains(s));
    if skipped || (!filters.is_empty() && !filters.iter().any(|f| NAME.contains(f))) {
        println!("test result: ok. 0 passed; 0 failed; 1 filtered out");
        return;
    }
    settled_runs_step_without_allocating();
    println!("test {NAME} ... ok\ntest result: ok. 1 passed; 0 failed");
}

fn settled_runs_step_without_allocating() {
    let mut seen = Vec::new();
    for (name, text, call, warm) in [
        ("dilute", DILUTE, 1000, 12000),
        ("shear", SHEAR, 1, 12000),
        ("shear", SHEAR, 100, 12000),
        ("hcgsf", HCGSF, 10, 10000),
        ("sgsf", SGSF, 10, 20000),
    ] {
        let w = allocations(&mut build(text), warm, 2000, call);
        let line = format!(
            "{name} (calls of {call}): {} allocations over 2000 steps, {} rebuilds, {} sorts, \
             {} fluid steps, contacts {} -> {}",
            w.allocations, w.rebuilds, w.sorts, w.fluid_steps, w.contacts.0, w.contacts.1
        );
        println!("{line}");
        seen.push((name, w, line));
    }
    for (name, w, line) in &seen {
        // The premises: the window rebuilds, reorders (the granular scenes; a fluid keeps the
        // order) and steps the fluid (the gas-solid ones), and the flow has settled.
        let gas_solid = name.ends_with("gsf");
        assert!(w.rebuilds > 0, "{line}");
        assert!(gas_solid || w.sorts > 0, "{line}");
        assert!(!gas_solid || w.fluid_steps >= 5, "{line}");
        let (c0, c1) = (w.contacts.0 as f64, w.contacts.1 as f64);
        assert!((c1 - c0).abs() <= 0.03 * c0 + 5.0, "not settled: {line}");
        assert_eq!(w.allocations, 0, "{line}");
    }
}
