//! Analyzer cost per frame for the ch3 moderately dilute box at full size (N = 20146, φ = 0.0844,
//! softened to k* = 3e5 as the small scenes are) beside the simulation's cost per frame
//! interval (500 steps, the small scenes' cadence), all in one process so one run gives the
//! ratios: `analyzer_cost/<what>`. `twopoint` runs on the same frame with its per-kind forces
//! and contact list, at r_max = 8 D and L/2, beside `pairs` (the pair count and g(r) to 8 D).

use criterion::{criterion_group, criterion_main, Criterion};
use grains_analyzers::analyzer::{Analyzer, FrameCtx, RunInfo};
use grains_analyzers::registry::{build, Options};
use grains_core::scene::Scene;
use grains_stream::header::Header;
use grains_stream::schema::particles::Frame;
use grains_stream::schema::run_start::{Param, RunStart};

const SCENE: &str = "name = \"bench\"\nkind = \"cooling\"\nseed = 1\n[domain]\nbox = [50.0, 50.0, 50.0]\n\
[particles]\ncount = 20146\ndiameter = 1.0\ndensity = 1.0\n[initial]\ntemperature = 1.0\n\
[effects.contact]\nmodel = \"lsd\"\nstiffness = 3e5\nrestitution = 0.7\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 2.4\nd0_ratio = 100.0\ncutoff = 10.0\n[time]\nsteps = 500\n";

fn bench(c: &mut Criterion) {
    let mut b = Scene::parse("bench.toml", SCENE).unwrap().build().unwrap();
    let start = RunStart {
        run_id: "bench".into(),
        name: b.name.clone(),
        kind: b.kind.clone(),
        scene: SCENE.into(),
        seed: 1,
        code_version: "bench".into(),
        n_particles: b.world.particles.len() as u64,
        box_l: b.world.domain.lengths().into(),
        dt: b.stepper.dt,
        dt_limited_by: b.timestep.limited_by.into(),
        steps: 500,
        output_every: 500,
        params: b.table.rows.iter().map(Param::from).collect(),
        warnings: vec![],
    };
    let info = RunInfo::new(start).unwrap();
    let mut g = c.benchmark_group("analyzer_cost");
    g.sample_size(10);
    g.bench_function("simulation_500_steps", |bch| {
        bch.iter(|| {
            for _ in 0..500 {
                b.stepper.step(&mut b.world, &mut ()).unwrap();
            }
        })
    });
    // The frame with its forces by kind and contact list, as a run publishes it for twopoint.
    b.publish_forces();
    b.stepper.step(&mut b.world, &mut ()).unwrap();
    let frame = Frame::of(
        &b.world.particles,
        b.stepper.forces().by_kind.clone(),
        b.stepper.pair_forces(),
    );
    let header = Header {
        run_id: "bench".into(),
        stream: "frame/particles".into(),
        seq: 1,
        step: b.world.step,
        time: b.world.time,
        wall_time: 0.0,
    };
    let half = Options {
        r_max: 25.0,
        dr: 0.1,
        ..Options::default()
    };
    let r8 = Options {
        dr: 0.1,
        ..Options::default()
    };
    for (label, name, o) in [
        ("cooling", "cooling", Options::default()),
        ("clusters", "clusters", Options::default()),
        ("pairs", "pairs", Options::default()),
        ("twopoint_r8", "twopoint", r8),
        ("twopoint_half_box", "twopoint", half),
    ] {
        let mut a: Box<dyn Analyzer> = build(name, &o).unwrap().remove(0);
        a.start(&info).unwrap();
        let ctx = FrameCtx {
            header: &header,
            frame: &frame,
            run: &info,
        };
        g.bench_function(label, |bch| bch.iter(|| a.compute(&ctx).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
