//! Hard cases that must stay numerically stable (issue "what accuracy costs", ch2 §6, ch3 §6).
//! Each test states the property it guards and fails when it breaks.

use grains_core::collision::driver::{collide, setup, CollisionSpec, Sticking};
use grains_core::collision::lsd_exact;
use grains_core::scene::{Built, Scene};
use grains_core::step::InstabilityKind;
use grains_core::Vec3;

fn lsd(eps: f64) -> CollisionSpec {
    CollisionSpec {
        restitution: eps,
        ..Default::default()
    }
}

fn build(text: &str) -> Built {
    Scene::parse("hard.toml", text).unwrap().build().unwrap()
}

fn energy(b: &Built) -> (f64, f64) {
    let p = &b.world.particles;
    let k = p.kinetic_translational() + p.kinetic_rotational();
    (b.stepper.energy(&b.world), k)
}

/// Realistically stiff contact (k* = 1e13) at the policy Δt: ε within 1 % of exact, with and
/// without a (weak) well.
#[test]
fn stiff_contact_k13_restitution_within_1_percent() {
    for eps in [0.5, 0.9] {
        let r = collide(&CollisionSpec {
            k_star: Some(1e13),
            ..lsd(eps)
        })
        .unwrap();
        let e = r.eps_c.unwrap();
        println!(
            "k* = 1e13, eps {eps}: eps_c {e:.5} ({:.0} steps per contact)",
            r.steps_per_contact
        );
        assert!((e / r.exact.eps_c - 1.0).abs() < 0.01);
    }
    let r = collide(&CollisionSpec {
        k_star: Some(1e13),
        ha0: 1.0,
        d0_ratio: 1e4,
        max_contacts: 1,
        ..lsd(0.9)
    })
    .unwrap();
    let e = r.eps_c.unwrap();
    println!(
        "k* = 1e13 with Ha0 = 1: eps_c {e:.5} vs exact {:.5} (Pi/Pi_crit {:.2e})",
        r.exact.eps_c,
        r.exact.pi / r.exact.pi_crit
    );
    assert!((e / r.exact.eps_c - 1.0).abs() < 0.01);
}

/// Deep well (Ha0 = 1e3): the bound pair never gains energy from one contact to the next, settles
/// at the resting overlap Bo* l_ref, and has no NaN over 1e6 steps.
#[test]
fn deep_well_bound_pair_settles_without_energy_gain() {
    let bond = 1e-4;
    let s = setup(&CollisionSpec {
        bond: Some(bond),
        ha0: 1e3,
        d0_ratio: 1e3,
        ..lsd(0.7)
    })
    .unwrap();
    let (mut world, mut st) = (s.world, s.stepper);
    st.prime(&world);
    let mut onsets = Vec::new();
    let mut in_contact = false;
    for _ in 0..1_000_000 {
        st.step(&mut world, &mut ()).unwrap();
        let p = &world.particles;
        let gap = world.domain.min_image(p.pos[0] - p.pos[1]).norm() - 1.0;
        if gap < 0.0 && !in_contact {
            onsets.push(st.energy(&world));
        }
        in_contact = gap < 0.0;
    }
    let p = &world.particles;
    assert!(p
        .pos
        .iter()
        .chain(&p.vel)
        .all(|v| v.iter().all(|x| x.is_finite())));
    let worst = onsets
        .windows(2)
        .map(|w| (w[1] - w[0]) / w[0].abs())
        .fold(f64::NEG_INFINITY, f64::max);
    let overlap = 1.0 - world.domain.min_image(p.pos[0] - p.pos[1]).norm();
    println!(
        "Ha0 = 1e3: {} contacts, largest rise of E between onsets {worst:.2e} (relative), resting overlap / Bo* {:.6}",
        onsets.len(),
        overlap / bond
    );
    assert!(onsets.len() >= 2);
    assert!(worst <= 1e-9, "energy rose between contacts");
    assert!((overlap / bond - 1.0).abs() < 0.01);
}

/// Near-critical sticking groups: Π = 0.98 Π_crit rebounds, 1.02 Π_crit sticks in contact; an
/// impact just above the kinematic threshold (Ha0 = 1.02 Ha0,crit) is trapped, just below
/// (0.98) escapes.
#[test]
fn near_critical_pi_and_impact_speed_give_the_right_outcome() {
    let eps = 0.9;
    let pc = lsd_exact::pi_crit(eps);
    for (frac, sticks) in [(0.98, false), (1.02, true)] {
        let ha0 = 0.5;
        let d0_ratio = 1e3;
        let bond = frac * pc * (1.0 + ha0 * 0.99) / (ha0 * d0_ratio);
        let r = collide(&CollisionSpec {
            bond: Some(bond),
            ha0,
            d0_ratio,
            max_contacts: 2,
            ..lsd(eps)
        })
        .unwrap();
        println!(
            "Pi/Pi_crit {:.4}: sticking {:?}",
            r.exact.pi / r.exact.pi_crit,
            r.sticking
        );
        assert_eq!(r.sticking == Some(Sticking::Contact), sticks, "frac {frac}");
    }
    // Kinematic threshold with the exact ε_c of a stiff, weakly cohesive contact.
    let base = CollisionSpec {
        k_star: Some(1e8),
        d0_ratio: 1e4,
        max_contacts: 20,
        ..lsd(eps)
    };
    // Threshold of the exact references (exact ε_c at the impact speed, kinematic law), found
    // by bisection on Ha0 without running the DEM.
    let exact_eps_eff = |ha0: f64| {
        setup(&CollisionSpec {
            ha0,
            ..base.clone()
        })
        .unwrap()
        .exact
        .eps_eff
    };
    let (mut lo, mut hi): (f64, f64) = (0.1, 100.0);
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if exact_eps_eff(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let ha_crit = 0.5 * (lo + hi);
    println!("exact kinematic threshold Ha0,crit = {ha_crit:.5}");
    for (frac, trapped) in [(0.98, false), (1.02, true)] {
        let r = collide(&CollisionSpec {
            ha0: frac * ha_crit,
            ..base.clone()
        })
        .unwrap();
        println!(
            "Ha0/Ha0,crit {frac}: eps_eff {:.4} (kinematic law with the exact eps_c: {:.4}), sticking {:?}",
            r.eps_eff, r.exact.eps_eff, r.sticking
        );
        assert_eq!(r.sticking.is_some(), trapped, "frac {frac}");
    }
}

fn gas(eps: f64) -> String {
    format!(
        "seed = 3\n[domain]\nsolid_fraction = 0.3\n[particles]\ncount = 1000\ndiameter = 1.0\ndensity = 1.0\n\
         [initial]\nplacement = \"random\"\ntemperature = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = {eps}\n[time]\nsteps = 4000\n"
    )
}

/// ε = 0 (critical damping) and ε = 0.99 in a dense gas (φ = 0.3): the run stays stable and the
/// total energy never rises above its running minimum by more than 1e-4 of the kinetic energy.
#[test]
fn critical_damping_and_nearly_elastic_dense_gas_never_gain_energy() {
    for eps in [0.0, 0.99] {
        let mut b = build(&gas(eps));
        b.stepper.prime(&b.world);
        let (mut e_min, mut worst) = (energy(&b).0, 0.0f64);
        let e0 = e_min;
        for k in 0..4000 {
            b.stepper.step(&mut b.world, &mut ()).unwrap();
            if k % 10 == 0 {
                let (e, kin) = energy(&b);
                worst = worst.max((e - e_min) / kin);
                e_min = e_min.min(e);
            }
        }
        println!(
            "eps {eps}: E/E0 = {:.5}, largest rise above the running minimum {worst:.2e} K",
            e_min / e0
        );
        assert!(worst < 1e-4, "eps {eps}");
        assert!(e_min < e0);
    }
}

/// A particle launched at 10× the reference speed: either the run integrates it correctly or a
/// guard stops it with a diagnosis, never garbage. Soft contacts: the overlap guard fires; stiff
/// contacts: the collision is resolved and ε is the one asked for.
#[test]
fn ten_times_the_reference_speed_is_resolved_or_stopped() {
    for (k_star, expect_stop) in [(3e2, true), (1e6, false)] {
        let s = setup(&CollisionSpec {
            k_star: Some(k_star),
            ..lsd(0.8)
        })
        .unwrap();
        let (mut world, mut st) = (s.world, s.stepper);
        for v in world.particles.vel.iter_mut() {
            *v *= 10.0;
        }
        st.prime(&world);
        let v_in = (world.particles.vel[0] - world.particles.vel[1]).norm();
        // Step until the first contact has begun and ended (the periodic box would bring the
        // pair back for more).
        let mut out = Ok(());
        let mut began = false;
        for _ in 0..200_000 {
            match st.step(&mut world, &mut ()) {
                Err(e) => {
                    out = Err(e);
                    break;
                }
                Ok(r) if r.pairs.contacts > 0 => began = true,
                Ok(_) if began => break,
                Ok(_) => {}
            }
        }
        match out {
            Err(e) => {
                println!("k* {k_star}: stopped: {e}");
                assert!(expect_stop);
                assert!(matches!(e.kind, InstabilityKind::Overlap { .. }));
            }
            Ok(()) => {
                let p = &world.particles;
                let v_out = (p.vel[0] - p.vel[1]).norm();
                println!("k* {k_star}: resolved, restitution {:.4}", v_out / v_in);
                assert!(!expect_stop);
                assert!((v_out / v_in / 0.8 - 1.0).abs() < 0.02);
            }
        }
    }
}

fn cohesive_gas(skin: f64) -> String {
    format!(
        "seed = 5\n[domain]\nsolid_fraction = 0.15\n[particles]\ncount = 1500\ndiameter = 1.0\ndensity = 1.0\n\
         [initial]\nplacement = \"random\"\ntemperature = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.6\n\
         [effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 3.0\nd0_ratio = 100.0\ncutoff = 10.0\n\
         [time]\nsteps = 3000\nskin = {skin}\n"
    )
}

/// The number of cohesive contacts and the trajectory do not depend on the neighbour skin: pairs
/// inside the well are never lost at a list rebuild.
#[test]
fn cohesive_contacts_do_not_depend_on_the_skin() {
    let run = |skin: f64| {
        let mut b = build(&cohesive_gas(skin));
        let mut contacts = 0;
        for _ in 0..3000 {
            contacts = b
                .stepper
                .step(&mut b.world, &mut ())
                .unwrap()
                .pairs
                .contacts;
        }
        (
            b.world.particles.pos.clone(),
            contacts,
            b.stepper.timers().rebuilds,
        )
    };
    let (a, ca, ra) = run(0.02);
    let (b, cb, rb) = run(0.5);
    let dmax = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    println!("skin 0.02 vs 0.5 D: contacts {ca} vs {cb}, list rebuilds {ra} vs {rb}, largest position difference {dmax:.2e}");
    assert_eq!(ca, cb);
    assert!(ra > rb, "the thin skin rebuilds more often");
    assert!(dmax < 1e-8);
}

/// An oblique frictional impact at grazing angles never gains kinetic energy (translational +
/// rotational), for impact parameters up to b/D = 0.999.
#[test]
fn grazing_frictional_impacts_never_gain_energy() {
    let text = "seed = 1\n[domain]\nbox = [10.0, 10.0, 10.0]\n[particles]\ncount = 2\ndiameter = 1.0\ndensity = 1.0\n\
        [initial]\nplacement = \"lattice\"\ntemperature = 0.0\n[reference]\nspeed = 1.0\n\
        [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n\
        [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n[time]\nsteps = 1\n";
    for b_over_d in [0.5, 0.9, 0.99, 0.999] {
        let mut b = build(text);
        let p = &mut b.world.particles;
        p.pos[0] = Vec3::new(4.0, 5.0, 5.0);
        p.pos[1] = Vec3::new(5.2, 5.0 + b_over_d, 5.0);
        p.vel[0] = Vec3::new(1.0, 0.0, 0.0);
        p.vel[1] = Vec3::new(-1.0, 0.0, 0.0);
        p.omega[0] = Vec3::zeros();
        p.omega[1] = Vec3::zeros();
        b.stepper.prime(&b.world);
        let (_, k0) = energy(&b);
        let mut kmax: f64 = 0.0;
        let mut touched = false;
        for _ in 0..20_000 {
            let r = b.stepper.step(&mut b.world, &mut ()).unwrap();
            touched |= r.pairs.contacts > 0;
            if r.pairs.contacts == 0 {
                kmax = kmax.max(energy(&b).1);
            }
        }
        println!(
            "b/D {b_over_d}: touched {touched}, largest free-flight K/K0 {:.6}",
            kmax / k0
        );
        assert!(touched);
        assert!(kmax <= k0 * (1.0 + 1e-9), "b/D {b_over_d} gained energy");
    }
}

/// Polydisperse LSD: every pair type gets its damping from (ε, t_c) with its own reduced mass, so
/// small-small, large-large and small-large impacts all rebound with the restitution asked for.
#[test]
fn polydisperse_pairs_each_get_the_restitution_asked_for() {
    for (d1, d2) in [(1.0, 1.0), (2.0, 2.0), (1.0, 2.0)] {
        let text = format!(
            "seed = 1\n[domain]\nbox = [20.0, 20.0, 20.0]\n[particles]\ncount = 2\n\
             [[particles.species]]\ndiameter = {d1:?}\ndensity = 1.0\nfraction = 0.5\n\
             [[particles.species]]\ndiameter = {d2:?}\ndensity = 1.0\nfraction = 0.5\n\
             [initial]\nplacement = \"lattice\"\ntemperature = 0.0\n[reference]\nspeed = 1.0\n\
             [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 0.7\n[time]\nsteps = 1\n"
        );
        let mut b = build(&text);
        let p = &mut b.world.particles;
        let (r0, r1) = (p.radius[0], p.radius[1]);
        p.pos[0] = Vec3::new(5.0, 10.0, 10.0);
        p.pos[1] = Vec3::new(5.0 + r0 + r1 + 0.05, 10.0, 10.0);
        p.vel[0] = Vec3::new(0.5, 0.0, 0.0);
        p.vel[1] = Vec3::new(-0.5, 0.0, 0.0);
        b.stepper.prime(&b.world);
        let mut began = false;
        for _ in 0..100_000 {
            let r = b.stepper.step(&mut b.world, &mut ()).unwrap();
            if r.pairs.contacts > 0 {
                began = true;
            } else if began {
                break;
            }
        }
        let p = &b.world.particles;
        let eps = (p.vel[1].x - p.vel[0].x) / 1.0;
        println!("diameters {d1} + {d2}: restitution {eps:.5}");
        assert!(began);
        assert!(
            (eps / 0.7 - 1.0).abs() < 0.015,
            "diameters {d1} + {d2}: {eps}"
        );
    }
}

/// A long elastic run (1e6 steps, 2000 spheres, φ = 0.1): the energy error stays a bounded random
/// walk, with no secular drift between the first and the second half.
#[test]
fn long_elastic_run_has_no_secular_energy_drift() {
    let text = "seed = 9\n[domain]\nsolid_fraction = 0.1\n[particles]\ncount = 2000\ndiameter = 1.0\ndensity = 1.0\n\
        [initial]\nplacement = \"random\"\ntemperature = 1.0\n\
        [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\nrestitution = 1.0\n[time]\nsteps = 1000000\n";
    let mut b = build(text);
    b.stepper.prime(&b.world);
    let e0 = b.stepper.energy(&b.world);
    let steps = 1_000_000u64;
    let (mut dev_first, mut dev_second) = (0.0f64, 0.0f64);
    let mut mean = [0.0f64; 2];
    for k in 1..=steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        if k % 1000 == 0 {
            let d = b.stepper.energy(&b.world) / e0 - 1.0;
            let half = (k > steps / 2) as usize;
            mean[half] += d / 500.0;
            if half == 0 {
                dev_first = dev_first.max(d.abs());
            } else {
                dev_second = dev_second.max(d.abs());
            }
        }
    }
    println!(
        "1e6 elastic steps: max |E/E0 - 1| first half {dev_first:.2e}, second half {dev_second:.2e}; mean {:.2e} then {:.2e}",
        mean[0], mean[1]
    );
    assert!(dev_first.max(dev_second) < 1e-3);
    // A secular drift would move the mean by as much again in the second half.
    assert!((mean[1] - mean[0]).abs() < 2e-4);
}

/// Dense frictional shear at φ = 0.6 (µ_f = 0.1, ε = 0.7, k* = 4e5, Lees-Edwards, strain 10):
/// once the fcc start has melted (strain 1; the lattice planes forced to slide jam briefly, up to
/// 2.3 % of D at this stiffness), the largest overlap stays below 1 % of D at every step (1.4 %
/// at k* = 1e5: the softer contact fails it), and the contact part of
/// the stress the step reports equals an independent sum of r ⊗ F over its per-pair records.
/// (At µ_f = 0.5, φ = 0.6 lies above the frictional jamming fraction and the overlaps are set by
/// geometry, about 5 % at any stiffness: not a numerical failure, so not this case.)
#[test]
#[allow(clippy::needless_range_loop)] // tensor components read best by index
fn dense_frictional_shear_keeps_overlaps_below_one_percent() {
    let text = r#"
seed = 5
[domain]
solid_fraction = 0.6
[particles]
count = 500
diameter = 1.0
density = 1.0
[initial]
placement = "fcc"
temperature = 0.01
[effects.contact]
model = "lsd"
stiffness = 4.0e5
restitution = 0.7
[effects.friction]
model = "tangential_spring"
mu = 0.1
[shear]
rate = 1.0
strain = 10.0
[output]
stress = true
"#;
    let mut b = build(text);
    let (mut worst, mut start_up): (f64, f64) = (0.0, 0.0);
    let mut checked = 0;
    for s in 0..b.steps {
        let r = b.stepper.step(&mut b.world, &mut ()).unwrap();
        if b.world.time < 1.0 {
            start_up = start_up.max(r.pairs.max_overlap);
        } else {
            worst = worst.max(r.pairs.max_overlap);
        }
        if s % 10_000 == 0 {
            let st = b.stepper.stress(&b.world).unwrap();
            let v = b.world.domain.volume();
            let mut sum = [[0.0; 3]; 3];
            for d in b.stepper.kernel().diagnostics() {
                let f = d.f_normal + d.f_tangential;
                for a in 0..3 {
                    for c in 0..3 {
                        sum[a][c] += d.r[a] * f[c] / v;
                    }
                }
            }
            for a in 0..3 {
                for c in 0..3 {
                    let want = st.normal[a][c] + st.tangential[a][c];
                    assert!(
                        (sum[a][c] - want).abs() <= 1e-12 * want.abs().max(1e-9),
                        "contact stress {a}{c}: {} vs {want}",
                        sum[a][c]
                    );
                }
            }
            checked += 1;
        }
    }
    println!(
        "phi 0.6 frictional shear to strain {:.1}: max overlap {worst:.3e} D after strain 1 ({start_up:.3e} D during the start-up), stress checked {checked}x",
        b.world.time
    );
    assert!(worst < 0.01, "max overlap {worst}");
    assert!(b.world.time >= 10.0);
}
