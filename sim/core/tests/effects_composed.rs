//! Composition checks: gravity integrates exactly, the per-kind force split sums to the total,
//! the well variants behave as ch2 §2.2 says, and elastic equilibration does what it is asked.

use grains_core::collision::driver::{collide, CollisionSpec};
use grains_core::collision::{kinematic, lsd_exact};
use grains_core::scene::Scene;
use grains_core::Vec3;

/// Under constant gravity velocity Verlet is exact: x = x0 + v0 t + g t²/2.
#[test]
fn gravity_free_fall_is_exact() {
    let text = "[domain]\nbox = [50.0, 50.0, 50.0]\n[particles]\ncount = 1\ndiameter = 1.0\nmass = 2.0\n[initial]\nplacement = \"lattice\"\ntemperature = 0.0\n\
        [reference]\nspeed = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e4\n[effects.gravity]\ng = [0.0, 0.0, -9.81]\n[time]\nsteps = 1000\n";
    let mut b = Scene::parse("g.toml", text).unwrap().build().unwrap();
    let x0 = b.world.particles.pos[0];
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
    }
    let t = b.world.time;
    let mut want = x0 + Vec3::new(0.0, 0.0, -0.5 * 9.81 * t * t);
    b.world.domain.wrap(&mut want);
    let got = b.world.particles.pos[0];
    println!(
        "free fall over t = {t:.4}: z {:.12} vs {:.12}",
        got.z, want.z
    );
    assert!((got - want).norm() < 1e-9);
    assert!((b.world.particles.vel[0].z + 9.81 * t).abs() < 1e-10);
}

/// With the split on, contact + cohesion + friction + body equals the total force of every
/// particle, and each part is nonzero somewhere.
#[test]
fn per_kind_forces_sum_to_the_total() {
    let text = "seed = 3\n[domain]\nsolid_fraction = 0.3\n[particles]\ncount = 600\ndiameter = 1.0\ndensity = 1.0\n[initial]\ntemperature = 1.0\n\
        [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 1.0\nd0_ratio = 100.0\n\
        [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.4\n[effects.gravity]\ng = [0.0, -1.0, 0.0]\n[time]\nsteps = 300\n";
    let mut b = Scene::parse("k.toml", text).unwrap().build().unwrap();
    b.stepper.split_forces(true);
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
    }
    let f = b.stepper.forces();
    let k = f.by_kind.as_ref().unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..f.force.len() {
        let sum = k.contact[i] + k.cohesion[i] + k.friction[i] + k.body[i] + k.hydro[i];
        worst = worst.max((sum - f.force[i]).norm() / f.force[i].norm().max(1.0));
    }
    let any = |v: &[Vec3]| v.iter().any(|x| x.norm() > 0.0);
    println!("kind split: worst |sum - total| {worst:.2e}");
    assert!(worst < 1e-12);
    assert!(any(&k.contact) && any(&k.cohesion) && any(&k.friction) && any(&k.body));
}

/// Well variants (ch2 §2.2), each against its exact reference. At equal Ha0 the saturated well
/// has half the Hamaker constant of the offset one (its contact potential per A is doubled), so
/// half the contact pull F_c and, at fixed Bo*, half the stiffness and half Π. With no well
/// (`none`) the outcome is ε_c(Π) alone.
#[test]
fn well_variants_follow_their_references() {
    let base = CollisionSpec {
        restitution: 0.9,
        bond: Some(1e-6),
        ha0: 1.0,
        d0_ratio: 1e4,
        max_contacts: 4,
        ..Default::default()
    };
    let off = collide(&base).unwrap();
    let sat = collide(&CollisionSpec {
        well: "saturated".into(),
        ..base.clone()
    })
    .unwrap();
    let none = collide(&CollisionSpec {
        well: "none".into(),
        ..base.clone()
    })
    .unwrap();
    println!(
        "offset: Pi {:.3e} eps_eff {:.4} (exact {:.4}); saturated: Pi {:.3e} eps_eff {:.4} (exact {:.4}); none: eps_eff {:.4} vs eps_c exact {:.4}",
        off.exact.pi, off.eps_eff, off.exact.eps_eff, sat.exact.pi, sat.eps_eff, sat.exact.eps_eff, none.eps_eff, none.exact.eps_c
    );
    assert!(
        (sat.exact.pi / off.exact.pi - 0.5).abs() < 0.01,
        "Pi ratio {}",
        sat.exact.pi / off.exact.pi
    );
    assert!((off.eps_eff / off.exact.eps_eff - 1.0).abs() < 0.03);
    assert!((sat.eps_eff / sat.exact.eps_eff - 1.0).abs() < 0.03);
    assert_eq!(none.exact.ha_eff, 0.0);
    // No well: the outcome is the contact restitution at Π (first order in Δt: force jump).
    let pi = none.exact.pi;
    let want = lsd_exact::contact(0.9, pi).epsilon;
    assert!(
        (none.eps_eff / want - 1.0).abs() < 0.03,
        "{} vs {want}",
        none.eps_eff
    );
    assert_eq!(kinematic::eps_eff(want, 0.0), want);
}

/// `equilibrate_collisions` runs elastically until that many collisions per particle happened,
/// then restores T0 and resets the clock.
#[test]
fn elastic_equilibration() {
    let text = "seed = 8\n[domain]\nsolid_fraction = 0.2\n[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n[initial]\ntemperature = 2.0\nequilibrate_collisions = 3.0\n\
        [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.5\n[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 2.0\nd0_ratio = 100.0\n[time]\nsteps = 10\n";
    let b = Scene::parse("e.toml", text).unwrap().build().unwrap();
    println!(
        "equilibration: {:.3} collisions per particle, T = {}",
        b.equilibration_collisions,
        b.world.particles.temperature()
    );
    assert!(b.equilibration_collisions >= 3.0 && b.equilibration_collisions < 3.1);
    assert!((b.world.particles.temperature() - 2.0).abs() < 1e-12);
    assert_eq!((b.world.step, b.world.time), (0, 0.0));
    assert!(b.world.particles.momentum().norm() < 1e-10);
    // Without the pre-run: the same table, the placed state, no collisions.
    let r = Scene::parse("e.toml", text).unwrap().resolve().unwrap();
    assert_eq!(r.equilibration_collisions, 0.0);
    assert_eq!(format!("{}", r.table), format!("{}", b.table));
    assert_ne!(r.world.particles.pos, b.world.particles.pos);
    assert!((r.world.particles.temperature() - 2.0).abs() < 1e-12);
}
