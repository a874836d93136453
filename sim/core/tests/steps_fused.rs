//! `Stepper::steps` carries the second half-kick of v into the next step's kick and drift where
//! nothing reads the full-step velocities; the result must be the per-step one bit for bit.

mod common;

use common::assert_same_state;
use grains_core::scene::Scene;
use grains_core::step::World;

fn dilute(dashpot: &str) -> String {
    format!(
        "seed = 5\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 512\ndiameter = 1.0\nmass = 1.0\n\
     [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n\
     [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 44.0\n\
     [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\ndashpot_velocity = \"{dashpot}\"\n"
    )
}

fn frictional_shear(dashpot: &str) -> String {
    format!(
        "seed = 7\n[domain]\nsolid_fraction = 0.55\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n\
         [initial]\nplacement = \"fcc\"\ntemperature = 25.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
         [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n\
         [shear]\nrate = 1.0\n[output]\nstress = false\n\
         [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\ndashpot_velocity = \"{dashpot}\"\n"
    )
}

/// Runs `total` steps one at a time and in calls of `k` steps; returns both worlds and the
/// number of carried kicks.
fn both(text: &str, total: u64, k: u64) -> (World, World, u64) {
    let s = Scene::parse("fused.toml", text).expect("scene parses");
    let mut one = s.build().expect("scene builds");
    let mut many = s.build().expect("scene builds");
    for _ in 0..total {
        one.stepper.step(&mut one.world, &mut ()).expect("stable");
    }
    let mut done = 0;
    while done < total {
        let n = k.min(total - done);
        many.stepper
            .steps(&mut many.world, n, &mut ())
            .expect("stable");
        done += n;
    }
    (one.world, many.world, many.stepper.timers().carried)
}

#[test]
fn carried_kicks_give_the_per_step_state_bit_for_bit() {
    // A colliding gas (frictionless) and a frictional Lees-Edwards shear (torques, sliding
    // boundary), with either dashpot velocity, in calls of 7 and 64 steps; the guard scans
    // every 10th step, where the kick is not carried.
    for (name, text, total) in [
        ("dilute", dilute("half_step"), 3000),
        ("dilute, predicted dashpot", dilute("predicted"), 3000),
        ("frictional shear", frictional_shear("half_step"), 600),
        (
            "frictional shear, predicted dashpot",
            frictional_shear("predicted"),
            600,
        ),
    ] {
        for k in [7, 64] {
            let (one, many, carried) = both(&text, total, k);
            assert_same_state(&one, &many, &format!("{name}, calls of {k}"));
            // Kicks are carried except at the last step of a call and at the guard's scans.
            let calls = total.div_ceil(k);
            assert!(
                carried > total - calls - total / 10 - 1 && carried < total - calls + 1,
                "{name}, calls of {k}: {carried} kicks carried in {total} steps"
            );
        }
    }
}

#[test]
fn an_unstable_step_inside_a_call_reports_the_per_step_state() {
    // The overlap guard stops the frictional shear part-way through a call; the owed kick is
    // settled first, so the stopped state is the one of stepping one at a time. Several
    // bounds, so that some stop falls where the kick was carried (not at a call's last step).
    let mut carried_stop = false;
    for (bound, dashpot) in [
        (0.004, "half_step"),
        (0.005, "predicted"),
        (0.006, "half_step"),
        (0.007, "predicted"),
        (0.008, "half_step"),
        (0.009, "predicted"),
    ] {
        let text = frictional_shear(dashpot) + &format!("[guard]\nmax_overlap = {bound}\n");
        let s = Scene::parse("fused.toml", &text).expect("scene parses");
        let (mut one, mut many) = (s.build().expect("builds"), s.build().expect("builds"));
        let e1 = (0..5000)
            .find_map(|_| one.stepper.step(&mut one.world, &mut ()).err())
            .expect("the guard stops the per-step run");
        let e2 = (0..100)
            .find_map(|_| many.stepper.steps(&mut many.world, 64, &mut ()).err())
            .expect("the guard stops the run in calls");
        assert_eq!(e1.step, e2.step, "bound {bound}, {dashpot}");
        assert_same_state(
            &one.world,
            &many.world,
            &format!("bound {bound}, {dashpot}"),
        );
        carried_stop |= e1.step % 64 != 0;
    }
    assert!(carried_stop, "no stop where a kick was carried");
}
