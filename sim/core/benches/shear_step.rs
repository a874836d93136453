//! Criterion bench of the contact-dominated step: `shear_step/<N>`, the dense frictional simple
//! shear of `grains bench --scene shear` (`scene::bench::shear`: φ = 0.55, LSD k_n = 1e5 with
//! the LAMMPS γ_n = 88, µ_f = 0.5, k_t = 2/7 k_n, γ̇ = 1, Δt = 1e-4, skin 0.2 d), timed after
//! strain 1 from a hot fcc start so the lattice has melted and the contact histories are
//! populated.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use grains_core::scene::bench::{self, BenchRun, GAMMA_N};
use grains_core::scene::Scene;

const WARMUP_STEPS: u64 = 10_000;

fn scene(n_side: usize) -> String {
    let run = BenchRun {
        n_side,
        steps: WARMUP_STEPS,
        gamma_n: GAMMA_N,
        sort_every: None,
    };
    bench::shear(&run, 0.5, 1.0)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("shear_step");
    g.sample_size(30);
    for n_side in [15usize] {
        let s = Scene::parse("shear_step.toml", &scene(n_side)).expect("bench scene parses");
        let mut b = s.build().expect("bench scene builds");
        for _ in 0..WARMUP_STEPS {
            b.stepper.step(&mut b.world, &mut ()).expect("stable");
        }
        let n = n_side.pow(3);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| b.stepper.step(&mut b.world, &mut ()).expect("stable"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
