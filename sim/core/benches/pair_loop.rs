//! Criterion bench of the composed pair loop: `pair_loop/<effects>/<N>`, with the cohesion
//! effect absent beside present on the same configuration, so one run gives the ratio.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use grains_core::scene::Scene;

fn scene(n: usize, cohesion: bool) -> String {
    let coh = if cohesion {
        "[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 0.24\nd0_ratio = 1e4\n"
    } else {
        ""
    };
    format!(
        "seed = 3\n[domain]\nsolid_fraction = 0.0827\n[particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n[effects.contact]\nmodel = \"lsd\"\nstiffness = 1e5\ndamping = 88.0\n\
         {coh}[time]\ndt = 1e-4\nsteps = 1\nskin = 0.2\n"
    )
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("pair_loop");
    for n in [19_683usize] {
        for (label, coh) in [("lsd", false), ("lsd+vdw", true)] {
            let s = Scene::parse("bench.toml", &scene(n, coh)).expect("bench scene parses");
            let mut b = s.build().expect("bench scene builds");
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(label, n), &n, |bch, _| {
                bch.iter(|| b.stepper.step(&mut b.world, &mut ()).expect("stable"))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
