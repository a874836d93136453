//! Lees-Edwards homogeneous shear (ch4 §1.5): image geometry in the step, conservation, the
//! energy budget and the stress the step publishes.

use grains_core::scene::Scene;
use grains_core::state::Vec3;
use grains_core::step::World;

fn scene(n: usize, phi: f64, rate: f64, strain: f64, extra: &str) -> String {
    format!(
        r#"
seed = 7
[domain]
solid_fraction = {phi}
[particles]
count = {n}
diameter = 1.0
density = 1.0
[initial]
placement = "fcc"
temperature = 0.01
[effects.contact]
model = "lsd"
stiffness = 1.0e5
restitution = 0.7
{extra}
[shear]
rate = {rate}
strain = {strain}
[output]
stress = true
"#
    )
}

/// Friction and cohesion for [`scene`]'s `extra`: every part of the stress and every counter at
/// work.
const FRICTIONAL_COHESIVE: &str = r#"
[effects.friction]
model = "tangential_spring"
mu = 0.5
[effects.cohesion]
model = "vdw_well"
well = "offset"
ha0 = 1.0
d0_ratio = 100.0
cutoff = 10.0
"#;

fn peculiar_momentum(w: &World) -> Vec3 {
    let p = &w.particles;
    p.pos
        .iter()
        .zip(&p.vel)
        .zip(&p.mass)
        .map(|((x, v), m)| w.domain.peculiar(x, v) * *m)
        .sum()
}

#[test]
fn a_lone_particle_crossing_the_sliding_boundary_keeps_its_peculiar_velocity() {
    let text = r#"
[domain]
box = [6.0, 6.0, 6.0]
[particles]
count = 1
diameter = 1.0
density = 1.0
[initial]
temperature = 0.0
[reference]
speed = 1.0
[effects.contact]
model = "lsd"
stiffness = 1.0e4
restitution = 0.9
[shear]
rate = 0.5
strain = 10.0
profile = false
[output]
stress = false
"#;
    let mut b = Scene::parse("lone.toml", text).unwrap().build().unwrap();
    let w = &mut b.world;
    w.particles.pos[0] = Vec3::new(3.0, 5.5, 3.0);
    w.particles.vel[0] = Vec3::new(0.3 + w.domain.streaming(5.5), 2.0, -0.1);
    let dt = b.stepper.dt;
    let rate = w.domain.shear_rate();
    let l_y = w.domain.lengths().y;
    let mut crossings = 0;
    for _ in 0..b.steps {
        let (y0, v0) = (w.particles.pos[0].y, w.particles.vel[0]);
        let c0 = w.domain.peculiar(&w.particles.pos[0], &v0);
        b.stepper.step(w, &mut ()).unwrap();
        let (x, v) = (w.particles.pos[0], w.particles.vel[0]);
        let crossed = x.y < y0;
        crossings += crossed as usize;
        // The lab v_x jumps by −γ̇ L_y on crossing and is constant otherwise; the peculiar
        // velocity changes only by the free-flight term −γ̇ v_y Δt, crossing or not.
        let jump = if crossed { -rate * l_y } else { 0.0 };
        assert!((v.x - v0.x - jump).abs() < 1e-12, "v_x {} -> {}", v0.x, v.x);
        let c = w.domain.peculiar(&x, &v);
        assert!(
            (c.x - c0.x + rate * v.y * dt).abs() < 1e-12 && c.y == c0.y && c.z == c0.z,
            "peculiar velocity {c0:?} -> {c:?} (crossed: {crossed})"
        );
        let l = w.domain.lengths();
        assert!((0.0..l.x).contains(&x.x) && (0.0..l.y).contains(&x.y));
    }
    assert!(crossings >= 3, "crossed {crossings} times");
}

#[test]
fn dense_shear_conserves_peculiar_momentum_and_every_particle_over_strain_100() {
    let text = scene(400, 0.45, 1.0, 100.0, "").replace("stiffness = 1.0e5", "stiffness = 1.0e4");
    let mut b = Scene::parse("dense.toml", &text).unwrap().build().unwrap();
    let p0 = peculiar_momentum(&b.world);
    let scale: f64 = b.world.particles.mass.iter().sum::<f64>() * b.world.domain.lengths().y * 1.0;
    let n = b.world.particles.len();
    let mut worst: f64 = 0.0;
    for s in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        if s % 1000 == 0 {
            worst = worst.max((peculiar_momentum(&b.world) - p0).norm() / scale);
        }
    }
    let w = &b.world;
    assert!(worst < 1e-12, "peculiar momentum drift {worst:e} of M γ̇ L");
    let l = w.domain.lengths();
    assert_eq!(w.particles.len(), n);
    let mut ids = w.particles.id.clone();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n, "ids unique");
    for x in &w.particles.pos {
        assert!(
            (0.0..l.x).contains(&x.x) && (0.0..l.y).contains(&x.y) && (0.0..l.z).contains(&x.z)
        );
    }
    let strain = w.time * w.domain.shear_rate();
    println!("strain {strain:.2}, peculiar momentum drift {worst:.2e} M γ̇ L");
    assert!(strain >= 100.0);
}

#[test]
fn energy_counters_close_the_budget_with_friction_and_cohesion() {
    let text = scene(500, 0.5, 1.0, 4.0, FRICTIONAL_COHESIVE);
    let mut b = Scene::parse("budget.toml", &text).unwrap().build().unwrap();
    b.stepper.ensure_primed(&b.world);
    let e0 = b.stepper.energy(&b.world);
    let f0 = fluctuation_energy(&b);
    let t_u = b
        .stepper
        .kernel()
        .energy(&b.world.particles, &b.world.domain)
        .tangential;
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
    }
    let e1 = b.stepper.energy(&b.world);
    let c = *b.stepper.counters().unwrap();
    let t_u1 = b
        .stepper
        .kernel()
        .energy(&b.world.particles, &b.world.domain)
        .tangential;
    let friction = -c.tangential_work - (t_u1 - t_u);
    let residual = (e1 - e0) - (c.shear_work - c.dashpot - friction);
    println!(
        "dE {:.5e}, W {:.5e}, D_dashpot {:.5e}, D_friction {:.5e}, residual {:.3e} ({:.2e} of W)",
        e1 - e0,
        c.shear_work,
        c.dashpot,
        friction,
        residual,
        residual / c.shear_work
    );
    assert!(c.shear_work > 0.0 && c.dashpot > 0.0 && friction > 0.0);
    assert!(
        residual.abs() < 2e-3 * c.shear_work,
        "budget residual {residual:e}"
    );
    // The peculiar energy K' + U is heated by τ_yx γ̇ V, not by the boundary work; the
    // difference W − H is the energy of the mean flow, which moves with every boundary crossing.
    let f1 = fluctuation_energy(&b);
    let peculiar = (f1 - f0) - (c.heating - c.dashpot - friction);
    println!(
        "d(K'+U) {:.5e}, H {:.5e}, W - H {:.3e}, peculiar residual {peculiar:.3e} ({:.2e} of H)",
        f1 - f0,
        c.heating,
        c.shear_work - c.heating,
        peculiar / c.heating
    );
    assert!(c.heating > 0.0);
    assert!(
        peculiar.abs() < 2e-3 * c.heating,
        "peculiar budget residual {peculiar:e}"
    );
}

#[test]
fn the_stress_impulse_sums_the_stress_of_every_step() {
    // A cohesive frictional packing melting under shear: every part of the stress is at work.
    // The impulse counted inside the step equals the stress the step publishes after each step
    // times Δt, summed; frames far apart see only their own states.
    let text = scene(500, 0.55, 1.0, 0.5, FRICTIONAL_COHESIVE);
    let mut b = Scene::parse("impulse.toml", &text)
        .unwrap()
        .build()
        .unwrap();
    let dt = b.stepper.dt;
    let mut summed = [[0.0f64; 3]; 3];
    let (mut p_min, mut p_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        let s = b.stepper.stress(&b.world).unwrap().total();
        for a in 0..3 {
            for c in 0..3 {
                summed[a][c] += s[a][c] * dt;
            }
        }
        let p = (s[0][0] + s[1][1] + s[2][2]) / 3.0;
        (p_min, p_max) = (p_min.min(p), p_max.max(p));
    }
    let counted = b.stepper.counters().unwrap().stress_impulse;
    let scale = summed.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = (0..9).fold(0.0f64, |m, k| {
        let (a, c) = (k / 3, k % 3);
        m.max((counted[a][c] - summed[a][c]).abs())
    });
    println!(
        "{} steps: impulse xy {:.6e} vs summed {:.6e}, largest difference {:.2e} of the largest \
         component; P ranged {p_min:.3e} .. {p_max:.3e}",
        b.steps,
        counted[0][1],
        summed[0][1],
        worst / scale
    );
    assert!(scale > 0.0 && p_max > p_min);
    assert!(worst <= 1e-10 * scale, "impulse differs by {worst:e}");
}

#[test]
fn the_peculiar_energy_budget_closes_with_the_viscous_heating_in_an_agitated_flow() {
    // Smooth, elastic-ish and moderately dense: the kinetic stress carries a large part of τ,
    // and particles cross the sliding boundary often.
    let text = scene(500, 0.3, 1.0, 3.0, "")
        .replace("restitution = 0.7", "restitution = 0.9")
        .replace("temperature = 0.01", "temperature = 1.0");
    let mut b = Scene::parse("agitated.toml", &text)
        .unwrap()
        .build()
        .unwrap();
    b.stepper.ensure_primed(&b.world);
    let (e0, f0) = (b.stepper.energy(&b.world), fluctuation_energy(&b));
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
    }
    let (e1, f1) = (b.stepper.energy(&b.world), fluctuation_energy(&b));
    let c = *b.stepper.counters().unwrap();
    let lab = (e1 - e0) - (c.shear_work - c.dashpot);
    let peculiar = (f1 - f0) - (c.heating - c.dashpot);
    let kinetic_share = {
        let s = b.stepper.stress(&b.world).unwrap();
        s.kinetic[0][1] / s.total()[0][1]
    };
    println!(
        "W {:.5e}, H {:.5e}, D {:.5e}, W - H {:.3e}; lab residual {:.2e} of W, peculiar residual {:.2e} of H; kinetic share of P_xy {kinetic_share:.2}",
        c.shear_work,
        c.heating,
        c.dashpot,
        c.shear_work - c.heating,
        lab / c.shear_work,
        peculiar / c.heating
    );
    // Both residuals are the integration error of 50 steps per contact (a binary LSD collision
    // at ε = 0.9 books about 1.4e-3 of its dissipation too much at that step).
    assert!(lab.abs() < 3e-3 * c.shear_work, "lab residual {lab:e}");
    assert!(
        peculiar.abs() < 3e-3 * c.heating,
        "peculiar residual {peculiar:e}"
    );
    assert!(kinetic_share > 0.1, "the kinetic stress is exercised");
}

/// Peculiar kinetic energy (translation with v − γ̇ (y − L_y/2) x̂, plus rotation) and the pair
/// energies [J].
fn fluctuation_energy(b: &grains_core::scene::Built) -> f64 {
    let (w, p) = (&b.world, &b.world.particles);
    w.domain.kinetic_peculiar(p)
        + p.kinetic_rotational()
        + b.stepper.kernel().energy(p, &w.domain).total()
}

/// Steady averages of a smooth non-cohesive shear run and their standard errors (from 10
/// blocks): (τ/(ρD²γ̇²), T/(γ̇D)², P/(ρD²γ̇²)) with τ = −P_xy, after `warm` strain.
fn bagnold_run(n: usize, rate: f64, k: f64, warm: f64, strain: f64, seed: u64) -> [(f64, f64); 3] {
    let text = scene(n, 0.5, rate, strain, "")
        .replace("stiffness = 1.0e5", &format!("stiffness = {k:e}"))
        .replace("seed = 7", &format!("seed = {seed}"));
    steady_stress(&text, rate, warm)
}

/// (strain, [τ/(ρD²γ̇²), T/(γ̇D)², P/(ρD²γ̇²)]) (D = 1) every 0.05 strain from the start of the
/// scene `text`.
fn scaled_samples(text: &str, rate: f64) -> Vec<(f64, [f64; 3])> {
    let mut b = Scene::parse("steady.toml", text).unwrap().build().unwrap();
    let every = ((0.05 / (rate * b.stepper.dt)) as u64).max(1);
    let rho = b.world.particles.mass[0] / (std::f64::consts::PI / 6.0);
    let s2 = rho * rate * rate;
    let mut samples = Vec::new();
    for s in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).unwrap();
        if s % every == 0 {
            let st = b.stepper.stress(&b.world).unwrap().total();
            let w = &b.world;
            let t = w
                .particles
                .pos
                .iter()
                .zip(&w.particles.vel)
                .map(|(x, v)| w.domain.peculiar(x, v).norm_squared())
                .sum::<f64>()
                / (3.0 * w.particles.len() as f64);
            samples.push((
                w.time * rate,
                [
                    -st[0][1] / s2,
                    t / (rate * rate),
                    (st[0][0] + st[1][1] + st[2][2]) / 3.0 / s2,
                ],
            ));
        }
    }
    samples
}

/// τ/(ρD²γ̇²), T/(γ̇D)², P/(ρD²γ̇²) averaged from strain `warm` to the end of the scene `text`,
/// each with its standard error from 10 block means.
fn steady_stress(text: &str, rate: f64, warm: f64) -> [(f64, f64); 3] {
    block_means(&scaled_samples(text, rate), warm)
}

/// The means of [`scaled_samples`] from strain `warm` on, each with its standard error from 10
/// block means.
fn block_means(samples: &[(f64, [f64; 3])], warm: f64) -> [(f64, f64); 3] {
    let samples: Vec<[f64; 3]> = samples
        .iter()
        .filter(|(strain, _)| *strain >= warm)
        .map(|(_, x)| *x)
        .collect();
    let blocks = 10;
    let per = samples.len() / blocks;
    std::array::from_fn(|k| {
        let means: Vec<f64> = samples
            .chunks(per)
            .take(blocks)
            .map(|c| c.iter().map(|x| x[k]).sum::<f64>() / c.len() as f64)
            .collect();
        let m = means.iter().sum::<f64>() / blocks as f64;
        let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (blocks - 1) as f64;
        (m, (var / blocks as f64).sqrt())
    })
}

#[test]
fn bagnold_scaling_holds_between_shear_rates_a_factor_4_apart() {
    // Fixed stiffness, γ̇ and γ̇/4: k* = k/(ρ D³ γ̇²) = 1e5 and 1.6e6 (stiff limit, ch4 §2.1).
    // One 500-sphere run over strain 20 scatters by up to 10 % in τ* between seeds and
    // summation orders, so this small version averages two seeds per rate and asserts
    // agreement within 3 standard errors (block averages) and at most 10 %; the 5 % criterion
    // is checked at full size (README, `grains sweep`).
    let two_seeds = |rate: f64| -> [(f64, f64); 3] {
        let (a, b) = (
            bagnold_run(500, rate, 1e5, 5.0, 25.0, 3),
            bagnold_run(500, rate, 1e5, 5.0, 25.0, 4),
        );
        std::array::from_fn(|k| {
            let ((x, sx), (y, sy)) = (a[k], b[k]);
            (0.5 * (x + y), 0.5 * (sx * sx + sy * sy).sqrt())
        })
    };
    let fast = two_seeds(1.0);
    let slow = two_seeds(0.25);
    println!("tau*, T*, P* (mean, s.e.): fast {fast:?}, slow {slow:?}");
    for k in 0..3 {
        let ((a, sa), (b, sb)) = (fast[k], slow[k]);
        let d = (a - b).abs();
        assert!(
            d < 3.0 * (sa * sa + sb * sb).sqrt() && d < 0.1 * b,
            "quantity {k}: {a} ± {sa} vs {b} ± {sb}"
        );
    }
}

#[test]
fn the_ch2_s7_invariance_holds_gamma_dot_over_100_with_a_and_k_over_1e4() {
    // ch2 §7: the dimensionless groups of a cohesive shear (Ha_γ̇ ∝ A/γ̇², k* ∝ k/γ̇², ε, D/d0)
    // are unchanged when γ̇ → γ̇/100, A → A/1e4, k → k/1e4, so the scaled stress and temperature
    // must be the same. Given dimensionally (hamaker, stiffness), not through
    // ha0 or k_star, so the scene resolves each run on its own.
    let cohesive = |rate: f64, a: f64, k: f64| {
        scene(
            500,
            0.5,
            rate,
            15.0,
            &format!(
                "[effects.cohesion]\nmodel = \"vdw_well\"\nwell = \"offset\"\nhamaker = {a:e}\nd0_ratio = 100.0\ncutoff = 10.0\n"
            ),
        )
        .replace("stiffness = 1.0e5", &format!("stiffness = {k:e}"))
    };
    // Hamaker constant of Ha_γ̇ = 1 at γ̇ = 1 (ch4 §1.3), read from a scene given by ha0.
    let probe = scene(
        500,
        0.5,
        1.0,
        15.0,
        "[effects.cohesion]\nmodel = \"vdw_well\"\nwell = \"offset\"\nha0 = 1.0\nd0_ratio = 100.0\ncutoff = 10.0\n",
    );
    let built = Scene::parse("probe.toml", &probe).unwrap().build().unwrap();
    let a = built.table.get("A").expect("resolved Hamaker constant A");
    let fast_text = cohesive(1.0, a, 1e5);
    // The initial thermal velocities scale with γ̇ too.
    let slow_text =
        cohesive(0.01, a * 1e-4, 10.0).replace("temperature = 0.01", "temperature = 1e-6");
    assert!(slow_text.contains("temperature = 1e-6"));
    let (fs, ss) = (
        scaled_samples(&fast_text, 1.0),
        scaled_samples(&slow_text, 0.01),
    );
    assert_eq!(fs.len(), ss.len());
    // In exact arithmetic the two runs are one trajectory in scaled units, so the scaled stress
    // and temperature agree sample by sample until the chaos of the collisions has grown the
    // rounding differences (about 1e-16 at the start, 1e-11 at strain 0.35, of order one by
    // strain 1). Up to strain 0.35 the lattice has collapsed into a contact network (τ* up to
    // 180 at strain 0.3), so every law and every scaled constant has entered: a constant that
    // did not scale shows far above the rounding (A scaled by 1.01e-4 instead of 1e-4 differs
    // by 1 % in τ* at strain 0.10).
    let mut checked = 0;
    for ((g, x), (h, y)) in fs.iter().zip(&ss) {
        if *g > 0.35 {
            break;
        }
        assert!((g - h).abs() < 1e-9, "sample strains {g} and {h}");
        for k in 0..3 {
            let scale = x[k].abs().max(y[k].abs());
            assert!(
                (x[k] - y[k]).abs() <= 1e-9 * scale + 1e-15,
                "strain {g:.2}, quantity {k}: {} vs {}",
                x[k],
                y[k]
            );
        }
        checked += 1;
    }
    assert!(checked >= 7, "{checked} samples up to strain 0.35");
    assert!(fs.iter().take(checked).any(|(_, x)| x[0] > 100.0));
    // The steady windows (strain 5-15) are printed, not asserted: beyond strain 1 the two runs
    // are independent realisations, and 10 block means of one 500-sphere run underestimate the
    // run-to-run spread (T* 0.203-0.227 over four summation orders of the same scene against
    // block errors of 0.002-0.003).
    let (fast, slow) = (block_means(&fs, 5.0), block_means(&ss, 5.0));
    println!(
        "A = {a:e}; up to strain 0.35 equal to 1e-9 ({checked} samples); steady tau*, T*, P* (mean, block s.e.): gamma_dot = 1 {fast:?}, gamma_dot = 0.01 {slow:?}"
    );
}
