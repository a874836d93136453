//! Criterion bench of the contact-dominated step: `shear_step/<N>`, dense frictional simple
//! shear as `grains bench --scene shear` sets it up (φ = 0.55, LSD k_n = 1e5 with the LAMMPS
//! γ_n = 88, µ_f = 0.5, k_t = 2/7 k_n, γ̇ = 1, Δt = 1e-4, skin 0.2 d), timed after strain 1
//! from a hot fcc start so the lattice has melted and the contact histories are populated.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use grains_core::scene::Scene;

const WARMUP_STEPS: u64 = 10_000;

fn scene(n_side: usize) -> String {
    let n = n_side.pow(3);
    format!(
        "seed = 11\nkind = \"shear\"\n[domain]\nsolid_fraction = 0.55\n[particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"fcc\"\ntemperature = 25.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 44.0\n\
         [effects.friction]\nmodel = \"tangential_spring\"\nmu = 0.5\n\
         [shear]\nrate = 1.0\n[output]\nstress = false\n\
         [time]\ndt = 1e-4\nsteps = {WARMUP_STEPS}\nskin = 0.2\ndashpot_velocity = \"half_step\"\n"
    )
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
