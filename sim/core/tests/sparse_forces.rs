//! In a dilute flow most particles are between collisions: the forces then list the few
//! particles they act on, and the kicks and the force zeroing visit only those. The state must
//! be the one of kicks over every particle, bit for bit.

mod common;

use common::assert_same_state;
use grains_core::scene::Scene;
use grains_core::step::World;

fn gas(phi: f64, dashpot: &str, extra: &str) -> String {
    format!(
        "seed = 11\n[domain]\nsolid_fraction = {phi}\n[particles]\ncount = 1000\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 44.0\n{extra}\
         [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\ndashpot_velocity = \"{dashpot}\"\n"
    )
}

const FRICTION: &str = "[effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n";
const SHEAR: &str = "[shear]\nrate = 2.0\n[output]\nstress = false\n";

/// `total` steps in calls of `k`, with the acting particles listed or not; returns both worlds
/// and in how many calls the last forces came with a list.
fn both(text: &str, total: u64, k: u64) -> (World, World, u64) {
    let s = Scene::parse("sparse.toml", text).expect("scene parses");
    let mut listed = s.build().expect("scene builds");
    let mut full = s.build().expect("scene builds");
    full.stepper.set_sparse_forces(false);
    let (mut done, mut sparse) = (0, 0);
    while done < total {
        let n = k.min(total - done);
        listed
            .stepper
            .steps(&mut listed.world, n, &mut ())
            .expect("stable");
        full.stepper
            .steps(&mut full.world, n, &mut ())
            .expect("stable");
        assert!(full.stepper.forces().acting().is_none());
        sparse += listed.stepper.forces().acting().is_some() as u64;
        done += n;
    }
    (listed.world, full.world, sparse)
}

#[test]
fn listed_forces_give_the_state_of_kicks_over_every_particle_bit_for_bit() {
    // A colliding gas with either dashpot velocity (the predicted one also copies the old
    // forces and corrects over both lists), and a sheared frictional gas (torques, the sliding
    // boundary changing v in a pass that only drifts), in calls of 1 and 64 steps.
    for (name, text, total) in [
        ("gas", gas(0.2, "half_step", ""), 2500),
        ("gas, predicted dashpot", gas(0.2, "predicted", ""), 2500),
        (
            "sheared frictional gas",
            gas(0.15, "half_step", &format!("{FRICTION}{SHEAR}")),
            2500,
        ),
        (
            "sheared frictional gas, predicted dashpot",
            gas(0.15, "predicted", &format!("{FRICTION}{SHEAR}")),
            2500,
        ),
    ] {
        for k in [1, 64] {
            let (listed, full, sparse) = both(&text, total, k);
            assert_same_state(&listed, &full, &format!("{name}, calls of {k}"));
            let calls = total.div_ceil(k);
            assert!(
                2 * sparse > calls,
                "{name}, calls of {k}: only {sparse} of {calls} calls ended with listed forces"
            );
        }
    }
}

#[test]
fn a_dense_packing_kicks_every_particle() {
    // φ = 0.55 sheared: once the lattice has melted most particles touch, too many to list.
    let text = format!(
        "seed = 7\n[domain]\nsolid_fraction = 0.55\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n\
         [initial]\nplacement = \"fcc\"\ntemperature = 25.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n{FRICTION}\
         [shear]\nrate = 1.0\n[output]\nstress = false\n\
         [time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\n"
    );
    let (listed, full, sparse) = both(&text, 3000, 100);
    assert_same_state(&listed, &full, "dense shear");
    assert!(
        sparse < 10,
        "a dense packing listed its acting particles in {sparse} of 30 calls"
    );
}
