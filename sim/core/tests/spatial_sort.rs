//! Reordering the particles into cell order (`[time] sort_every`) renames them; it must not
//! change the physics. A dense, sheared, frictional and cohesive flow started from a random
//! order and sorted every few steps follows, particle by particle (by id), the trajectory of the
//! same flow never sorted, up to the rounding of sums taken in another order: contact history
//! survives every reorder, including that of pairs now listed the other way round. A gas-solid
//! flow does the same with its fluid: the coupling state goes with the particles.

use grains_core::rng::Rng;
use grains_core::scene::{Built, Scene};
use std::collections::HashMap;

/// Dense (φ = 0.45, hot so that contacts form at once), sheared, frictional, cohesive.
fn dense(sort_every: u64) -> String {
    format!(
        "seed = 5\n[domain]\nsolid_fraction = 0.45\n[particles]\ncount = 1000\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 4.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 20.0\n\
         [effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.5\nd0_ratio = 1e4\n\
         [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n\
         [shear]\nrate = 1.0\n[output]\nstress = false\n\
         [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\nsort_every = {sort_every}\n"
    )
}

fn build(text: &str) -> Built {
    Scene::parse("sort.toml", text)
        .expect("scene parses")
        .build()
        .expect("scene builds")
}

/// Puts the particles of `b` in a random order (seed `seed`), as a long run leaves them.
fn scramble(b: &mut Built, seed: u64) {
    let perm = Rng::new(seed).permutation(b.world.particles.len());
    b.world
        .particles
        .permute(&grains_core::permutation::Permutation::from_order(&perm));
}

/// Mean index distance |i − j| of the listed pairs, over N.
fn spread(b: &Built) -> f64 {
    let l = b.stepper.kernel().list();
    let s: f64 = l.pairs().map(|(i, j)| (j - i) as f64).sum();
    s / l.len().max(1) as f64 / b.world.particles.len() as f64
}

#[test]
fn a_sorted_flow_follows_the_unsorted_one_particle_by_particle() {
    let steps = 400;
    let mut plain = build(&dense(0));
    let mut sorted = build(&dense(7));
    scramble(&mut sorted, 3);
    let scrambled = {
        let mut b = build(&dense(0));
        scramble(&mut b, 3);
        b.stepper.ensure_primed(&b.world);
        spread(&b)
    };
    plain
        .stepper
        .steps(&mut plain.world, steps, &mut ())
        .expect("stable");
    for _ in 0..steps / 10 {
        sorted
            .stepper
            .steps(&mut sorted.world, 10, &mut ())
            .expect("stable");
    }
    assert_eq!(
        sorted.stepper.timers().sorts,
        steps.div_ceil(7),
        "a reorder at every multiple of 7 steps"
    );
    // Cell order brings a pair's particles near in the arrays: a random order has them a
    // third of the set apart on average.
    let (near, far) = (spread(&sorted), scrambled);
    assert!(far > 0.25, "random order: mean |i - j| / N = {far:.3}");
    assert!(
        near < 0.5 * far,
        "cell order {near:.3} against random {far:.3}"
    );

    let (a, b) = (&plain.world.particles, &sorted.world.particles);
    let at: HashMap<u64, usize> = b.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    assert_eq!(at.len(), a.len(), "every particle once");
    let d = plain.world.domain;
    let v_scale = a.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let w_scale = a.omega.iter().map(|w| w.norm()).fold(0.0, f64::max);
    assert!(w_scale > 0.0, "friction spun the particles");
    let (mut dx, mut dv, mut dw) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..a.len() {
        let m = at[&a.id[k]];
        assert_eq!(a.species[k], b.species[m]);
        dx = dx.max(d.min_image(a.pos[k] - b.pos[m]).norm());
        dv = dv.max((a.vel[k] - b.vel[m]).norm() / v_scale);
        dw = dw.max((a.omega[k] - b.omega[m]).norm() / w_scale);
    }
    // Rounding differences of a dense flow grow over 400 steps from 1e-16 to about 1e-13 of
    // the velocity scale; history kept with the wrong sign for the pairs listed the other way
    // round after a reorder puts them 0.03 d and 0.3 of the velocity scale apart.
    assert!(dx < 1e-9, "positions differ by {dx:e} d");
    assert!(dv < 1e-7, "velocities differ by {dv:e} of the largest");
    assert!(dw < 1e-7, "spins differ by {dw:e} of the largest");
}

#[test]
fn sorted_runs_are_the_same_for_any_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let mut b = build(&dense(5));
            scramble(&mut b, 8);
            b.stepper.steps(&mut b.world, 120, &mut ()).expect("stable");
            b.world
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.particles.id, two.particles.id, "the same order");
    assert_eq!(one.particles.pos, two.particles.pos);
    assert_eq!(one.particles.vel, two.particles.vel);
    assert_eq!(one.particles.omega, two.particles.omega);
}

/// A gas-solid flow: the two-way coupled fluid with the unsteady correction (each particle's
/// own disturbance on every mode) and the local solid fraction, the fluid stepped every few
/// particle steps so that drag impulses are owed across reorders.
fn gas_solid(count: usize, sort_every: Option<u64>) -> String {
    let sort = sort_every.map_or(String::new(), |k| format!("sort_every = {k}\n"));
    format!(
        "seed = 3\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = {count}\ndiameter = 1.0\ndensity = 1.0\n\
         [initial]\nplacement = \"random\"\ntemperature = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nk_star = 1.0e4\nrestitution = 0.8\n\
         [effects.fluid]\nmodel = \"spectral\"\ncells = 8\ndensity_ratio = 10.0\nre_t = 3.0\n\
         correction = \"unsteady\"\nfraction = \"local\"\n\
         [time]\nsteps = 10\n{sort}"
    )
}

#[test]
fn sort_every_defaults_by_size_and_is_asked_for_with_a_fluid() {
    let small = build(&dense(0).replace("sort_every = 0\n", ""));
    assert_eq!(small.stepper.sort_every(), 0, "1,000 particles: no reorder");
    assert_eq!(small.table.get("sort_every"), Some(0.0));
    let large = build(
        &dense(0)
            .replace("sort_every = 0\n", "")
            .replace("count = 1000", "count = 4096"),
    );
    assert_eq!(
        large.stepper.sort_every(),
        1000,
        "4,096 particles: every 1000 steps"
    );
    let fluid = build(&gas_solid(4096, None));
    assert_eq!(fluid.stepper.sort_every(), 0, "not by default with a fluid");
    assert_eq!(fluid.table.get("sort_every"), Some(0.0));
    let asked = build(&gas_solid(4096, Some(500)));
    assert_eq!(
        asked.stepper.sort_every(),
        500,
        "a fluid sorts when asked to"
    );
}

#[test]
fn a_sorted_gas_solid_flow_follows_the_unsorted_one_with_its_fluid() {
    let steps = 240;
    let mut plain = build(&gas_solid(300, Some(0)));
    let mut sorted = build(&gas_solid(300, Some(11)));
    scramble(&mut sorted, 4);
    scramble(&mut plain, 4);
    let substeps = plain.table.get("fluid_substeps").unwrap_or(1.0);
    assert!(
        substeps > 1.0 && 11.0 % substeps != 0.0,
        "the fluid steps between reorders, with impulses owed across them ({substeps})"
    );
    for b in [&mut plain, &mut sorted] {
        b.stepper
            .steps(&mut b.world, steps, &mut ())
            .expect("stable");
    }
    assert_eq!(sorted.stepper.timers().sorts, steps.div_ceil(11));
    assert_eq!(plain.stepper.timers().sorts, 0);

    let (a, b) = (&plain.world.particles, &sorted.world.particles);
    assert_ne!(a.id, b.id, "the reorders moved the particles");
    let at: HashMap<u64, usize> = b.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let d = plain.world.domain;
    let v_scale = a.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let (mut dx, mut dv, mut ds) = (0.0f64, 0.0f64, 0.0f64);
    let (fa, fb) = (
        plain.stepper.fluid().expect("fluid"),
        sorted.stepper.fluid().expect("fluid"),
    );
    let s_scale = (0..a.len())
        .map(|k| fa.self_velocity(k).expect("unsteady").norm())
        .fold(0.0, f64::max);
    assert!(s_scale > 0.0, "the particles disturb the fluid");
    for k in 0..a.len() {
        let m = at[&a.id[k]];
        dx = dx.max(d.min_image(a.pos[k] - b.pos[m]).norm());
        dv = dv.max((a.vel[k] - b.vel[m]).norm() / v_scale);
        let (sa, sb) = (fa.self_velocity(k), fb.self_velocity(m));
        ds = ds.max((sa.expect("unsteady") - sb.expect("unsteady")).norm() / s_scale);
    }
    let (ua, ub) = (fa.velocity(), fb.velocity());
    let u_scale = ua.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let du = ua
        .iter()
        .flatten()
        .zip(ub.iter().flatten())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / u_scale;
    println!(
        "fluid every {substeps} steps: dx {dx:e} d, dv {dv:e}, own {ds:e}, fluid {du:e} of the largest"
    );
    // Sums into the fluid's grid and over the pairs are taken in another order: rounding,
    // 1e-16 growing to about 1e-13 over this window. Drag, owed impulses or own disturbances
    // left in the old order drive particles with another's fluid force: 1e-2 and more.
    assert!(dx < 1e-9, "positions differ by {dx:e} d");
    assert!(dv < 1e-8, "velocities differ by {dv:e} of the largest");
    assert!(
        ds < 1e-8,
        "own disturbances differ by {ds:e} of the largest"
    );
    assert!(
        du < 1e-8,
        "fluid velocities differ by {du:e} of the largest"
    );
}

#[test]
fn a_run_resumed_from_a_checkpoint_sorts_at_the_same_steps_bit_for_bit() {
    // What `grains resume` restores: particles in their order, clock, contact history by id,
    // last forces; the reorders count steps from 0, so both runs reorder at 35, 42, ...
    let mut whole = build(&dense(7));
    scramble(&mut whole, 6);
    let mut first = build(&dense(7));
    scramble(&mut first, 6);
    whole
        .stepper
        .steps(&mut whole.world, 60, &mut ())
        .expect("stable");
    first
        .stepper
        .steps(&mut first.world, 31, &mut ())
        .expect("stable");
    let mut resumed = build(&dense(7));
    resumed.world = first.world.clone();
    let history = first.stepper.kernel().history(&first.world.particles);
    resumed.stepper.kernel_mut().restore_history(
        &resumed.world.particles,
        &resumed.world.domain,
        &history,
    );
    let f = first.stepper.forces();
    resumed
        .stepper
        .set_forces(f.force.clone(), f.torque.clone());
    resumed
        .stepper
        .steps(&mut resumed.world, 29, &mut ())
        .expect("stable");
    assert!(
        resumed.stepper.timers().sorts >= 4,
        "the resumed run reordered"
    );
    assert_eq!(whole.world.particles.id, resumed.world.particles.id);
    assert_eq!(whole.world.particles.pos, resumed.world.particles.pos);
    assert_eq!(whole.world.particles.vel, resumed.world.particles.vel);
    assert_eq!(whole.world.particles.omega, resumed.world.particles.omega);
}
