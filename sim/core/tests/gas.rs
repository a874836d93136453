//! Many-particle sanity (issue acceptance for the core engine): energy conservation of an elastic
//! gas, momentum, angular momentum of a frictional oblique impact, determinism.

use grains_core::scene::Scene;
use grains_core::step::{DashpotVelocity, GuardConfig, Stepper, World};
use grains_core::{Particles, Vec3};

fn elastic_gas(n: usize, steps: u64) -> String {
    format!(
        "seed = 11\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"random\"\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 1.0\n\
         [time]\nsteps = {steps}\n"
    )
}

/// An elastic frictionless gas of 2000 spheres keeps kinetic + spring energy within 1e-3 over
/// 1e5 steps at the policy Δt, with no secular drift; momentum stays at round-off.
#[test]
fn elastic_gas_conserves_energy_without_drift() {
    let scene = Scene::parse("elastic.toml", &elastic_gas(2000, 100_000)).unwrap();
    let mut b = scene.build().unwrap();
    b.stepper.prime(&b.world);
    let e0 = b.stepper.energy(&b.world);
    let p0 = b.world.particles.momentum().norm();
    let mut samples = Vec::new();
    let mut max_dev: f64 = 0.0;
    let mut contacts = 0usize;
    for k in 0..b.steps {
        let r = b.stepper.step(&mut b.world, &mut ()).unwrap();
        contacts += r.pairs.began;
        if k % 100 == 0 {
            let e = b.stepper.energy(&b.world);
            max_dev = max_dev.max((e - e0).abs() / e0);
            samples.push(e / e0 - 1.0);
        }
    }
    let m = samples.len();
    let window = |a: usize, b: usize| samples[a..b].iter().sum::<f64>() / (b - a) as f64;
    let w = m / 10;
    let (s0, s1, s2) = (
        window(0, w),
        window(m / 2 - w / 2, m / 2 + w / 2),
        window(m - w, m),
    );
    let (d1, d2) = ((s1 - s0).abs(), (s2 - s1).abs());
    // The residual energy error is a random walk (each collision adds a small error of either
    // sign, falling as Δt²: 2e-5 at t_c/50, 7e-6 at t_c/100 over this run). A secular drift that
    // matters would reach the 1e-3 band; a tenth of it is the floor under which the two halves
    // are not told apart.
    let noise = 1e-4;
    let dp = b.world.particles.momentum().norm();
    println!(
        "elastic gas: {} steps, {:.1} collisions/particle, max |E/E0 - 1| {max_dev:.3e}, drift 1st half {d1:.2e}, 2nd half {d2:.2e} (noise {noise:.1e}), |P| {p0:.1e} -> {dp:.1e}",
        b.steps,
        2.0 * contacts as f64 / 2000.0
    );
    assert!(max_dev < 1e-3);
    assert!(
        d2 <= d1 + noise,
        "second-half drift {d2} > first-half {d1} + noise {noise}"
    );
    assert!(dp < 1e-10);
}

fn pair_world(friction: bool) -> (World, Stepper) {
    let fr = if friction {
        "[effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n"
    } else {
        ""
    };
    let text = format!(
        "[domain]\nbox = [10.0, 10.0, 10.0]\n[particles]\ncount = 2\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 0.0\n[reference]\nspeed = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.8\n{fr}[time]\nsteps = 1\n"
    );
    let b = Scene::parse("pair.toml", &text).unwrap().build().unwrap();
    let mut w = b.world;
    let p = &mut w.particles;
    p.pos[0] = Vec3::new(4.0, 5.0, 5.0);
    p.pos[1] = Vec3::new(5.05, 5.6, 5.0);
    p.vel[0] = Vec3::new(1.0, 0.3, 0.1);
    p.vel[1] = Vec3::new(-1.0, -0.2, 0.0);
    p.omega[0] = Vec3::new(0.0, 0.0, 3.0);
    p.omega[1] = Vec3::new(1.0, 0.0, -2.0);
    (w, b.stepper)
}

fn angular_momentum(p: &Particles) -> Vec3 {
    let mtot: f64 = p.mass.iter().sum();
    let com = (0..p.len()).fold(Vec3::zeros(), |a, k| a + p.pos[k] * p.mass[k]) / mtot;
    (0..p.len()).fold(Vec3::zeros(), |a, k| {
        a + (p.pos[k] - com).cross(&(p.vel[k] * p.mass[k]))
            + p.omega[k] / grains_core::state::inverse_inertia(p.mass[k], p.radius[k])
    })
}

/// An oblique frictional collision conserves linear momentum and angular momentum about the
/// pair's centre of mass to round-off (torques use lever arms R − δ/2).
#[test]
fn oblique_frictional_pair_conserves_momenta() {
    let (mut w, mut st) = pair_world(true);
    let (p0, l0) = (w.particles.momentum(), angular_momentum(&w.particles));
    let mut touched = 0;
    let mut slid_torque = 0.0f64;
    for _ in 0..4000 {
        let r = st.step(&mut w, &mut ()).unwrap();
        touched += r.pairs.began;
        slid_torque = slid_torque.max(st.forces().torque[0].norm());
    }
    let (p1, l1) = (w.particles.momentum(), angular_momentum(&w.particles));
    println!("frictional pair: contacts {touched}, max torque {slid_torque:.3e}, |dP| {:.2e}, |dL| {:.2e} (|L| {:.3})", (p1 - p0).norm(), (l1 - l0).norm(), l0.norm());
    assert_eq!(touched, 1);
    assert!(slid_torque > 1.0, "friction must act");
    assert!((p1 - p0).norm() < 1e-12);
    // Round-off of positions ~5 times momenta ~1 over 4000 steps is ~1e-12; lever arms R instead
    // of R − δ/2 would leave |dL| ~ δ F_t t_c ~ 1e-4.
    assert!((l1 - l0).norm() < 1e-10);
}

fn run_scene(text: &str, steps: u64, threads: usize) -> Particles {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut b = Scene::parse("det.toml", text).unwrap().build().unwrap();
        for _ in 0..steps {
            b.stepper.step(&mut b.world, &mut ()).unwrap();
        }
        b.world.particles
    })
}

/// Two runs of the same scene give bit-identical final states, for one thread and for two.
#[test]
fn determinism_bit_identical_any_thread_count() {
    let text = "seed = 5\n[domain]\nsolid_fraction = 0.25\n[particles]\ncount = 1500\ndiameter = 1.0\ndensity = 1.0\n\
        [initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
        [effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 1.0\nd0_ratio = 100.0\n\
        [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.3\n[time]\nsteps = 1\n";
    let a = run_scene(text, 3000, 2);
    let b = run_scene(text, 3000, 2);
    let c = run_scene(text, 3000, 1);
    assert!(a == b, "same scene, same threads: states differ");
    assert!(a == c, "one thread vs two: states differ");
    let moved = a
        .pos
        .iter()
        .zip(&run_scene(text, 0, 1).pos)
        .filter(|(x, y)| x != y)
        .count();
    println!("determinism: 1500 particles, 3000 steps, {moved} moved, states bit-identical for 1 and 2 threads");
    assert!(moved > 1000);
}

/// The predicted dashpot velocity and the LAMMPS half-step one both dissipate; neither gains
/// energy in an inelastic gas.
#[test]
fn inelastic_gas_never_gains_energy() {
    for d in [DashpotVelocity::Predicted, DashpotVelocity::HalfStep] {
        let text = "seed = 2\n[domain]\nsolid_fraction = 0.3\n[particles]\ncount = 800\ndiameter = 1.0\nmass = 1.0\n\
            [initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.5\n[time]\nsteps = 1\n";
        let mut b = Scene::parse("inel.toml", text).unwrap().build().unwrap();
        b.stepper.set_dashpot_velocity(d);
        b.stepper.prime(&b.world);
        let mut e_prev = b.stepper.energy(&b.world);
        let e0 = e_prev;
        for k in 0..5000 {
            b.stepper.step(&mut b.world, &mut ()).unwrap();
            if k % 50 == 0 {
                let e = b.stepper.energy(&b.world);
                assert!(
                    e <= e_prev * (1.0 + 1e-6),
                    "{d:?}: energy rose {e_prev} -> {e}"
                );
                e_prev = e;
            }
        }
        println!("{d:?}: E/E0 after 5000 steps {:.4}", e_prev / e0);
        let _ = GuardConfig::default();
    }
}

/// The predicted dashpot velocity keeps the previous forces (24 bytes per particle), and the
/// previous torques only when a law exerts torques: measured as the step's heap beside the same
/// scene on the half-step velocity, after one step from the same state.
#[test]
fn the_predicted_dashpot_keeps_the_previous_torques_only_with_friction() {
    let extra = |friction: &str| {
        let heap = |dashpot: &str| {
            let text = format!(
                "seed = 4\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 500\ndiameter = 1.0\nmass = 1.0\n\
                 [initial]\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
                 {friction}[time]\nsteps = 1\ndashpot_velocity = \"{dashpot}\"\n"
            );
            let mut b = Scene::parse("dashpot.toml", &text)
                .unwrap()
                .build()
                .unwrap();
            b.stepper.step(&mut b.world, &mut ()).unwrap();
            b.stepper.heap_bytes()
        };
        (heap("predicted") - heap("half_step")) / 500
    };
    assert_eq!(extra(""), 24);
    assert_eq!(
        extra("[effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.3\n"),
        48
    );
}
