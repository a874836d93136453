//! Criterion bench of the composed pair loop: `pair_loop/<effects>/<N>`, with the cohesion
//! effect absent beside present on the same configuration, so one run gives the ratio.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use grains_core::scene::bench::{self, BenchRun, GAMMA_N};
use grains_core::scene::Scene;

/// The dilute gas of `grains bench` (one step a call; the criterion loop steps on from the
/// lattice through its melting), with or without a van der Waals well.
fn scene(n_side: usize, cohesion: bool) -> String {
    let coh = if cohesion { bench::DILUTE_WELL } else { "" };
    let run = BenchRun {
        n_side,
        steps: 1,
        gamma_n: GAMMA_N,
        sort_every: None,
    };
    bench::dilute(&run, coh)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("pair_loop");
    for n_side in [27usize] {
        let n = n_side.pow(3);
        // Without grains-core's `cohesion` feature only the scene without the well builds.
        let cases: &[(&str, bool)] = if cfg!(feature = "cohesion") {
            &[("lsd", false), ("lsd+vdw", true)]
        } else {
            &[("lsd", false)]
        };
        for &(label, coh) in cases {
            let s = Scene::parse("bench.toml", &scene(n_side, coh)).expect("bench scene parses");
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
