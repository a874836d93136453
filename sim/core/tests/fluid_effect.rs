//! The fluid as an effect of the particle step (ch8-9 §3), through the scene path: momentum
//! exchange between the phases, the Stokes terminal velocity with the carried weight, the
//! mean-slip drive, and the coupling filter (momentum and the fluid's energy budget).

use grains_core::scene::Scene;
use grains_core::state::Vec3;
use grains_core::step::World;

fn build(text: &str) -> grains_core::scene::Built {
    let scene = Scene::parse("test.toml", text).expect("scene parses");
    scene.build().unwrap_or_else(|e| panic!("{e}"))
}

fn particle_momentum(w: &World) -> Vec3 {
    let p = &w.particles;
    p.vel.iter().zip(&p.mass).map(|(v, m)| v * *m).sum()
}

const GAS: &str = r#"
seed = 3
[domain]
solid_fraction = 0.2
[particles]
count = 300
diameter = 1.0
density = 1.0
[initial]
placement = "random"
temperature = 1.0
[effects.contact]
model = "lsd"
k_star = 1.0e4
restitution = 0.8
[effects.fluid]
model = "spectral"
cells = 8
density_ratio = 10.0
re_t = 3.0
[time]
steps = 4000
"#;

/// Drift of P_p + P_f + owed impulses + F_n Δt/2 over 4000 steps of `text`, against Σm|v|, and
/// the largest fluid momentum on the way: (drift, scale, exchanged, fluid steps).
fn momentum_drift(text: &str) -> (f64, f64, f64, u64) {
    let mut b = build(text);
    b.stepper.ensure_primed(&b.world);
    let dt = b.stepper.dt;
    let drag_sum = |b: &grains_core::scene::Built| -> Vec3 {
        b.stepper.fluid().expect("fluid").drag().iter().sum()
    };
    // Velocity Verlet gives the particles (F_0 + F_n)/2 dt at the ends, the fluid F_k dt
    // per step: P_p + P_f + pending + F_n dt/2 is invariant.
    let total = |b: &grains_core::scene::Built| -> Vec3 {
        let f = b.stepper.fluid().expect("fluid");
        particle_momentum(&b.world) + f.momentum() + f.pending_momentum() + drag_sum(b) * dt / 2.0
    };
    let p0 = total(&b);
    let scale: f64 = b
        .world
        .particles
        .vel
        .iter()
        .zip(&b.world.particles.mass)
        .map(|(v, m)| v.norm() * m)
        .sum();
    let mut exchanged = 0.0f64;
    for _ in 0..4000 {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
        exchanged = exchanged.max(b.stepper.fluid().unwrap().momentum().norm());
    }
    let drift = (total(&b) - p0).norm();
    let steps = b.stepper.fluid().unwrap().counters().fluid_steps;
    (drift, scale, exchanged, steps)
}

#[test]
fn fluid_and_particles_exchange_momentum_to_round_off() {
    // A light fluid (ρ_s/ρ_f = 10) so the exchange is large; inelastic collisions.
    let (drift, scale, exchanged, steps) = momentum_drift(GAS);
    println!(
        "momentum drift {drift:.3e} of Σm|v| = {scale:.3e}; largest fluid momentum {exchanged:.3e}; {steps} fluid steps"
    );
    assert!(steps > 10, "the fluid stepped {steps} times");
    assert!(exchanged > 1e-3 * scale, "the phases exchanged little");
    assert!(drift < 1e-12 * scale, "drift {drift:e}");
}

/// One sphere of diameter `d` and density 1000 settling under gravity `g` in an 8³ fluid of
/// side 8 (ρ_f = 1, ν = 1) with the `[effects.fluid]` keys `fluid` added, its weight carried by
/// the mean pressure gradient, so the fluid far from it is at rest in the frame of zero total
/// momentum (ch8-9 §1.4): its fall speed relative to the mean fluid over Stokes, less 1, after
/// `duration` at step `dt` (`speed`: the expected speed, for the fluid step's CFL).
fn lone_settling(d: f64, g: f64, speed: f64, dt: f64, duration: f64, fluid: &str) -> f64 {
    let text = lone_scene(d, g, speed, dt, duration, fluid);
    let mut b = build(&text);
    let p = &b.world.particles;
    let m = p.mass[0];
    let v_t = m * g / (3.0 * std::f64::consts::PI * d);
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
    }
    let f = b.stepper.fluid().unwrap();
    let fall = f.mean_velocity().z - b.world.particles.vel[0].z;
    println!(
        "d = {d}, {}: fall speed {fall:.6e} vs Stokes {v_t:.6e} ({:+.4} %)",
        fluid.replace('\n', ", "),
        (fall / v_t - 1.0) * 100.0
    );
    fall / v_t - 1.0
}

/// The scene of [`lone_settling`].
fn lone_scene(d: f64, g: f64, speed: f64, dt: f64, duration: f64, fluid: &str) -> String {
    format!(
        r#"
[domain]
box = [8.0, 8.0, 8.0]
[particles]
count = 1
diameter = {d}
density = 1000.0
[initial]
temperature = 0.0
[reference]
speed = {speed}
max_speed = {}
[effects.contact]
model = "lsd"
stiffness = 10.0
restitution = 1.0
[effects.gravity]
g = [0.0, 0.0, -{g}]
[effects.fluid]
model = "spectral"
cells = 8
density = 1.0
viscosity = 1.0
{fluid}
[time]
dt = {dt}
duration = {duration}
"#,
        10.0 * speed
    )
}

#[test]
fn a_settling_particle_reaches_the_stokes_velocity_with_its_weight_carried() {
    // One sphere, d = 0.05 of a cell, the steady correction.
    let rel = lone_settling(
        0.05,
        0.0152788745,
        1e-3,
        6.9e-3,
        20.0,
        "closure = \"stokes\"\ncorrection = true",
    );
    assert!(rel.abs() < 0.02, "terminal velocity off by {rel:e}");
}

/// [`lone_settling`] of a sphere as large as a cell (d = Δx, c M = 1.6) with `correction`, the
/// drag `closure` and the solid `fraction` the closure sees.
fn cell_sized_settling_with(correction: &str, closure: &str, fraction: &str) -> f64 {
    lone_settling(
        1.0,
        1.8e-4,
        1e-2,
        0.5,
        300.0,
        &format!("closure = \"{closure}\"\nfraction = \"{fraction}\"\ncorrection = {correction}"),
    )
}

/// [`cell_sized_settling_with`] with Stokes drag at the mean fraction.
fn cell_sized_settling(correction: &str) -> f64 {
    cell_sized_settling_with(correction, "stokes", "mean")
}

#[test]
fn a_sphere_as_large_as_a_cell_settles_at_the_stokes_velocity_with_the_unsteady_correction() {
    // The particle's own disturbance, tracked on the grid's modes, is taken out of the velocity
    // its drag sees (ch8-9 §3); the steady correction refuses this size (c M > 0.5).
    let corrected = cell_sized_settling("\"unsteady\"");
    assert!(corrected.abs() < 5e-3, "off by {corrected:e}");
    // Without it the sphere is carried by its own wake and falls far too fast.
    let raw = cell_sized_settling("false");
    assert!(
        raw > 0.5,
        "uncorrected fall speed only {raw:+e} above Stokes"
    );
}

#[test]
fn a_lone_sphere_reads_no_solid_fraction_of_its_own_with_the_unsteady_correction() {
    // Wen-Yu, F = (1 + 0.15 Re^0.687)(1 − φ)^−3.65: the local fraction spread from the sphere
    // itself is V Σw²/Δx³ ≈ 0.15 here, which would slow it by (1 − φ)^2.65. The correction takes
    // its own volume out with its own disturbance, so it settles as an isolated sphere
    // (Re_m = 0.01: F = 1.006 at φ → 0).
    let corrected = cell_sized_settling_with("\"unsteady\"", "wen_yu", "local");
    let isolated = 1.0 / (1.0 + 0.15 * 0.01f64.powf(0.687)) - 1.0;
    assert!(
        (corrected - isolated).abs() < 5e-3,
        "{corrected:+e} against an isolated sphere's {isolated:+e}"
    );
    // With the mean fraction (φ = π/6 / 512) the same.
    let mean = cell_sized_settling_with("\"unsteady\"", "wen_yu", "mean");
    assert!(
        (corrected - mean).abs() < 5e-3,
        "{corrected:+e} vs {mean:+e}"
    );
}

#[test]
fn the_drive_holds_the_mean_slip_at_its_target() {
    let text = GAS
        .replace(
            "re_t = 3.0",
            "drive_re = 10.0\ndrive_slip = 1.0\ndrive_relax_steps = 5.0",
        )
        .replace("restitution = 0.8", "restitution = 1.0")
        .replace("steps = 4000", "steps = 6000");
    let mut b = build(&text);
    let w_target = b.table.get("W_slip").expect("W_slip row");
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
    }
    let p = &b.world.particles;
    let m: f64 = p.mass.iter().sum();
    let v = particle_momentum(&b.world) / m;
    let f = b.stepper.fluid().unwrap();
    // The fluid's mean with what it is owed since its last step, as the drive balances it.
    let m_f = f.density() * b.world.domain.volume();
    let w = v.x - f.mean_velocity().x - f.pending_momentum().x / m_f;
    println!(
        "slip {w:.6} vs target {w_target:.6}; fluid momentum {:.3e}, particles {:.3e}",
        f.momentum().x,
        m * v.x
    );
    assert!((w / w_target - 1.0).abs() < 1e-3, "slip {w} vs {w_target}");
    // The drive moves momentum between the phases only: the total stays at zero.
    let total = m * v.x + f.momentum().x + f.pending_momentum().x;
    assert!(
        total.abs() < 1e-3 * m * w_target,
        "total momentum {total:e}"
    );
}

/// Fluid energy change against the work of the drag reaction minus viscous dissipation, over
/// `steps` particle steps of `text` [J]: (ΔE_f, W_f − D_visc, W_f).
fn fluid_budget(text: &str, steps: usize) -> (f64, f64, f64) {
    let mut b = build(text);
    b.stepper.ensure_primed(&b.world);
    let f = b.stepper.fluid().expect("fluid");
    let (e0, c0) = (f.energy(), *f.counters());
    for _ in 0..steps {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
    }
    let f = b.stepper.fluid().expect("fluid");
    let c = f.counters();
    let work = c.drag_on_fluid - c0.drag_on_fluid;
    (f.energy() - e0, work - (c.viscous - c0.viscous), work)
}

#[test]
fn a_filtered_coupling_keeps_momentum_and_closes_the_fluid_energy_budget() {
    // The same gas with a Gaussian filter of width 3 D between the phases (ch8-9 §7 knob): the
    // forcing is filtered with the kernel the particles see the fluid through, so the work the
    // reaction does on the fluid is what the counters book from the filtered velocity.
    let filtered = GAS.replace("re_t = 3.0", "re_t = 3.0\nfilter_width = 3.0");
    let table = build(&filtered).table;
    assert_eq!(table.get("filter_width/D"), Some(3.0));
    assert_eq!(table.get("correction"), Some(0.0));
    for (name, text) in [("unfiltered", GAS), ("filtered", filtered.as_str())] {
        let (de, booked, work) = fluid_budget(text, 2000);
        println!("{name}: dE_f {de:.6e}, W_f - D_visc {booked:.6e}, W_f {work:.6e}");
        assert!(work > 0.0, "{name}: the drag did no work on the fluid");
        assert!(
            (de - booked).abs() < 2e-3 * work,
            "{name}: fluid budget off by {:.3e} of the work",
            (de - booked).abs() / work
        );
    }
    let (drift, scale, exchanged, _) = momentum_drift(&filtered);
    println!(
        "filtered: momentum drift {drift:.3e} of {scale:.3e}, fluid momentum up to {exchanged:.3e}"
    );
    assert!(
        exchanged > 1e-3 * scale && drift < 1e-12 * scale,
        "drift {drift:e}"
    );
    // The filter changes what the particles see.
    let (a, b) = (fluid_budget(GAS, 400).2, fluid_budget(&filtered, 400).2);
    assert!((a - b).abs() > 1e-3 * a, "work {a:e} vs {b:e}");
}

#[test]
fn a_one_way_fluid_stays_at_rest_while_the_koch_sangani_drag_cools_at_the_mean_field_rate() {
    // two_way = false: the reaction is not spread, so the fluid keeps its initial rest; the
    // drag alone (elastic spheres, no collisional loss) then brakes the particles at
    // −dT/dt = (B* + A*√T) T of ch8 §4.1 for the Koch-Sangani closure. Over t* = 0.4 the
    // energy the drag takes must match the mean field's to the statistical spread of ⟨|v|³⟩
    // over 300 spheres (a few %); Tenneti's 8 % lower rate at Re_T0 = 3 does not (7 % off).
    // ρ_s/ρ_f = 100 makes the drag ten times the ch8 case's, so the window holds a 20 % loss.
    let text = GAS
        .replace("restitution = 0.8", "restitution = 1.0")
        .replace("k_star = 1.0e4", "k_star = 1.0e5")
        .replace("density_ratio = 10.0", "density_ratio = 100.0")
        .replace(
            "re_t = 3.0",
            "re_t = 3.0\nclosure = \"koch_sangani\"\ntwo_way = false",
        )
        .replace("steps = 4000", "duration = 0.4");
    let mut b = build(&text);
    let t0 = b.world.particles.temperature();
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
    }
    let f = b.stepper.fluid().unwrap();
    let fluid_speed = f.mean_velocity().norm();
    let counters = f.counters();
    assert_eq!(counters.drag_on_fluid, 0.0, "the fluid took work");
    assert!(counters.fluid_steps > 0);
    assert!(fluid_speed == 0.0, "fluid moved: {fluid_speed:e}");
    // The energy the drag took from the particles against the mean field's loss 1 − T(t*)/T0.
    let p = &b.world.particles;
    let m_total: f64 = p.mass.iter().sum();
    let t_star = b.world.time * t0.sqrt(); // D = 1
    let got = -counters.drag_on_particles / (1.5 * m_total) / t0;
    let (a, bb) = grains_core::fluid::drag::mean_field(0.2, 1.0, 100.0, 3.0);
    let want = 1.0 - grains_core::fluid::drag::mean_field_temperature(a, bb, t_star);
    println!("one-way drag to t* = {t_star:.3}: lost {got:.5} of T0, mean field {want:.5}");
    assert!((got / want - 1.0).abs() < 0.03, "{got} vs {want}");
}

/// T/T0 at t* = 5 of hcgsf-small (ch8 Table 8.1 at L/D = 12, elastic, two-way) with the
/// `correction` given, and eq. 8.2's value.
fn hcgsf_small_at_5(correction: &str) -> (f64, f64) {
    let text = include_str!("../../scenes/hcgsf-small.toml")
        .replace(
            "correction = \"unsteady\"",
            &format!("correction = {correction}"),
        )
        .replace("duration = 20.0", "duration = 5.0");
    let mut b = build(&text);
    let t0 = b.world.particles.temperature();
    for _ in 0..b.steps {
        b.stepper.step(&mut b.world, &mut ()).expect("stable");
    }
    let t_star = b.world.time * t0.sqrt();
    let (a, bb) = grains_core::fluid::drag::mean_field(0.2, 1.0, 1000.0, 3.0);
    let ode = grains_core::fluid::drag::mean_field_temperature(a, bb, t_star);
    let t = b.world.particles.temperature() / t0;
    println!("correction = {correction}: T/T0 = {t:.5} at t* = {t_star:.3}, eq. 8.2 {ode:.5}");
    (t, ode)
}

#[test]
fn the_unsteady_correction_brings_the_coupled_cooling_gas_toward_the_mean_field() {
    // The two-way gas cools more slowly than eq. 8.2 when each particle's drag sees its own
    // disturbance of the fluid (+2.7 % at t* = 5 over five seeds, README); taking it out leaves
    // +0.9 % (the fluid following the particles' resolved collective motion); without the
    // others' screening the tracked disturbance is too large and the gas cools faster than
    // eq. 8.2 (−1.3 %). One seed has a spread of about 0.2 %.
    let (off, ode) = hcgsf_small_at_5("false");
    let (on, _) = hcgsf_small_at_5("\"unsteady\"");
    let (off, on) = (off / ode - 1.0, on / ode - 1.0);
    assert!(off > 0.015, "uncorrected {off:+e}");
    assert!(
        on < 0.6 * off,
        "corrected {on:+e} against uncorrected {off:+e}"
    );
    assert!(on > -0.006, "over-corrected: {on:+e}");
}

#[test]
fn a_sphere_three_cells_wide_settles_at_the_stokes_velocity_with_the_unsteady_correction() {
    // A hard case for a point particle: d = 3 Δx (c M ≈ 5), its reaction spread on far fewer
    // nodes than its size; the tracked disturbance is still that of the scheme's own modes.
    let rel = lone_settling(
        3.0,
        2.0e-5,
        1e-2,
        0.5,
        300.0,
        "closure = \"stokes\"\ncorrection = \"unsteady\"",
    );
    assert!(rel.abs() < 0.02, "off by {rel:e}");
    // Uncorrected, its drag feeds on its own wake by 0.64 per fluid step at this particle step
    // (run anyway, the state turned non-finite within 90 steps): the scene is refused at load.
    let text = lone_scene(
        3.0,
        2.0e-5,
        1e-2,
        0.5,
        300.0,
        "closure = \"stokes\"\ncorrection = false",
    );
    let err = match Scene::parse("test.toml", &text).expect("parses").build() {
        Ok(_) => panic!("the uncorrected three-cell sphere was accepted"),
        Err(e) => e.to_string(),
    };
    println!("{err}");
    for want in ["effects.fluid.correction", "would diverge", "\"unsteady\""] {
        assert!(err.contains(want), "{err}");
    }
}
