//! Criterion bench of the gas-solid step's parts (ch8-9 §7 cost knobs), on this machine:
//! `fluid_step/<n>` one spectral fluid step with forcing on n³ cells (n = 16, 64, 128),
//! `coupling/<n>` the drag evaluation and exchange of one particle step for the hcgsf particles
//! (N = 10313) against an n³ grid, `self_field/<n>` the unsteady correction's fluid-step work
//! for the same particles (n = 8, 16), and `particle_step/{dem,dem+fluid}` a whole particle step of
//! hcgsf without and with its fluid (16³, the fluid step amortised over its substeps), and with
//! the fluid but without its unsteady undisturbed-velocity correction, so one run gives the
//! ratios the README quotes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use grains_core::fluid::drag::Closure;
use grains_core::fluid::effect::{FluidEffect, FractionSource};
use grains_core::fluid::self_field::SelfField;
use grains_core::fluid::spectral::SpectralFluid;
use grains_core::par::Team;
use grains_core::rng::Rng;
use grains_core::scene::Scene;
use std::time::Duration;

const HCGSF: &str = include_str!("../../scenes/hcgsf.toml");

fn random_field(n: usize, rng: &mut Rng) -> [Vec<f64>; 3] {
    std::array::from_fn(|_| (0..n * n * n).map(|_| rng.normal()).collect())
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng::new(5);
    // The threads a stepper's team would hold on this machine.
    let team = Team::new(std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut g = c.benchmark_group("fluid_step");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for n in [16usize, 64, 128] {
        let l = 30.0;
        let mut f = SpectralFluid::new(n, l, 1.0 / 3.0, random_field(n, &mut rng));
        let force = random_field(n, &mut rng);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| f.step_forced(1e-3, &force, &team))
        });
    }
    g.finish();

    let scene = Scene::parse("hcgsf.toml", HCGSF).expect("hcgsf parses");
    let mut g = c.benchmark_group("coupling");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for n in [16usize, 64, 128] {
        let built = scene.build().expect("hcgsf builds");
        let p = built.world.particles.clone();
        let l = built.world.domain.lengths().x;
        let z = vec![0.0; n * n * n];
        let fluid = SpectralFluid::new(n, l, 1.0 / 3.0, [z.clone(), z.clone(), z]);
        // Substeps beyond the bench's reach: the exchange only books, the fluid never steps.
        let mut e = FluidEffect::new(
            fluid,
            1e-3,
            Closure::Tenneti,
            None,
            FractionSource::Mean,
            u64::MAX,
            None,
            None,
        );
        let dt = built.stepper.dt;
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                e.evaluate(&p, &team);
                e.exchange(&p, dt, &team);
            })
        });
    }
    g.finish();

    // The unsteady correction's work per fluid step: every particle's modes advanced and read.
    let mut g = c.benchmark_group("self_field");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for n in [8usize, 16] {
        let built = scene.build().expect("hcgsf builds");
        let p = &built.world.particles;
        let l = built.world.domain.lengths().x;
        let z = vec![0.0; n * n * n];
        let fluid = SpectralFluid::new(n, l, 1.0 / 3.0, [z.clone(), z.clone(), z]);
        let mut sf = SelfField::new(&fluid, 1e-3, p.len());
        let impulse: Vec<_> = p.vel.iter().map(|v| v * 1e-6).collect();
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| sf.step(&p.pos, &impulse, 2e-2, 6.0, &team))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("particle_step");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    let dem = HCGSF.replace("[effects.fluid]", "[unused]");
    let dem = dem
        .split("[unused]")
        .next()
        .map(|head| format!("{head}[time]\nduration = 50.0\n"))
        .expect("scene text");
    let uncorrected = HCGSF.replace("correction = \"unsteady\"", "correction = false");
    for (label, text) in [
        ("dem", dem.as_str()),
        ("dem+fluid", HCGSF),
        ("dem+fluid-uncorrected", uncorrected.as_str()),
    ] {
        let mut b = Scene::parse("hcgsf.toml", text)
            .expect("parses")
            .build()
            .expect("builds");
        g.bench_function(label, |bch| {
            bch.iter(|| b.stepper.step(&mut b.world, &mut ()).expect("stable"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
