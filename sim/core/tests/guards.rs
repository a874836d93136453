//! The non-finite guard reads the fused kick and drift: a NaN or infinite velocity or force
//! stops the very next step with an `Instability` naming the particle, whether the steps are
//! taken one at a time or in calls that carry the second half-kick.

use grains_core::scene::{Built, Scene};
use grains_core::state::Vec3;
use grains_core::step::InstabilityKind;

fn build(text: &str) -> Built {
    Scene::parse("guards.toml", text)
        .expect("scene parses")
        .build()
        .expect("scene builds")
}

fn dilute() -> String {
    "seed = 5\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 512\ndiameter = 1.0\nmass = 1.0\n\
     [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n\
     [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 44.0\n\
     [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\n"
        .to_string()
}

fn frictional_shear() -> String {
    "seed = 7\n[domain]\nsolid_fraction = 0.55\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n\
     [initial]\nplacement = \"fcc\"\ntemperature = 25.0\n\
     [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
     [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n\
     [shear]\nrate = 1.0\n[output]\nstress = false\n\
     [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\n"
        .to_string()
}

/// What the poison is put into.
#[derive(Debug, Clone, Copy)]
enum Poison {
    Velocity(f64),
    Force(f64),
}

/// Runs `text` for 23 steps, poisons particle 17, then steps on (in calls of `call` steps,
/// 1: one at a time) until the guard fires; returns the step it fired at, the ids it named
/// and the step the poison went in at.
fn poisoned(text: &str, poison: Poison, call: u64) -> (u64, Vec<u64>, u64, u64) {
    let mut b = build(text);
    b.stepper
        .steps(&mut b.world, 23, &mut ())
        .expect("stable before the poison");
    let k = 17;
    match poison {
        Poison::Velocity(x) => b.world.particles.vel[k].y = x,
        Poison::Force(x) => {
            let mut f = b.stepper.forces().force.clone();
            let t = b.stepper.forces().torque.clone();
            f[k] = Vec3::new(x, 0.0, 0.0);
            b.stepper.set_forces(f, t);
        }
    }
    let at = b.world.step;
    let err = (0..20)
        .find_map(|_| {
            let r = if call == 1 {
                b.stepper.step(&mut b.world, &mut ())
            } else {
                b.stepper.steps(&mut b.world, call, &mut ())
            };
            r.err()
        })
        .expect("the guard fires");
    assert_eq!(err.kind, InstabilityKind::NonFinite, "{err}");
    (err.step, err.ids, at, b.world.particles.id[k])
}

#[test]
fn a_non_finite_velocity_or_force_stops_the_next_step_naming_the_particle() {
    for (name, text) in [("dilute", dilute()), ("shear", frictional_shear())] {
        for poison in [
            Poison::Velocity(f64::NAN),
            Poison::Velocity(f64::INFINITY),
            Poison::Force(f64::NAN),
            Poison::Force(f64::NEG_INFINITY),
        ] {
            for call in [1, 7, 64] {
                let (step, ids, at, id) = poisoned(&text, poison, call);
                let what = format!("{name}, {poison:?}, calls of {call}");
                assert_eq!(
                    step,
                    at + 1,
                    "{what}: fired at step {step}, poisoned after {at}"
                );
                assert_eq!(ids, vec![id], "{what}");
            }
        }
    }
}
