//! The two-point analyzer against the exact statements of ch7 §C: full-torus sum rules and
//! parity on random configurations, Poisson and Maxwellian moments, the free-streaming flux and
//! geometric terms, Galilean invariance, and the per-realization closure of the weak-form
//! budgets on a DEM run of the cohesive cooling gas (second order in Δt).

use arrow::array::{Array, Float64Array, RecordBatch, UInt64Array};
use grains_analyzers::analyzer::{Analyzer, FrameCtx, Output, RunInfo};
use grains_analyzers::analyzers::twopoint::inputs::PairInputs;
use grains_analyzers::analyzers::twopoint::torus::torus;
use grains_analyzers::analyzers::twopoint::{TwoPoint, TwoPointOptions};
use grains_core::domain::PeriodicBox;
use grains_core::rng::Rng;
use grains_core::scene::Scene;
use grains_core::step::{KindForces, World};
use grains_core::Vec3;
use grains_stream::header::Header;
use grains_stream::schema::particles::Frame;
use grains_stream::schema::run_start::{Param, RunStart};
use std::f64::consts::PI;

const M_R: f64 = PI / 12.0; // reduced mass of two unit spheres of unit density
const L_REF: f64 = 1.0;

fn run_info(l: f64, params: Vec<Param>) -> RunInfo {
    let p = |n: &str, v: f64| Param {
        name: n.into(),
        value: v,
        unit: String::new(),
        note: String::new(),
    };
    let mut params = params;
    if !params.iter().any(|q| q.name == "m_r") {
        params.extend([p("m_r", M_R), p("l_ref", L_REF), p("D", 1.0)]);
    }
    RunInfo::new(RunStart {
        run_id: "tp".into(),
        name: "tp".into(),
        kind: "cooling".into(),
        scene: String::new(),
        seed: 1,
        code_version: String::new(),
        n_particles: 0,
        box_l: [l; 3],
        dt: 1.0,
        dt_limited_by: String::new(),
        steps: 0,
        output_every: 1,
        params,
        warnings: Vec::new(),
    })
    .unwrap()
}

/// N unit spheres at uniform random positions with Maxwellian velocities (T per component) and
/// random accelerations that sum to zero (momentum conserving).
fn random_frame(n: usize, l: f64, t: f64, seed: u64) -> Frame {
    let mut rng = Rng::new(seed);
    let v3 =
        |s: f64, rng: &mut Rng| Vec3::new(rng.normal() * s, rng.normal() * s, rng.normal() * s);
    let pos = (0..n)
        .map(|_| Vec3::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
        .collect();
    let vel = (0..n).map(|_| v3(t.sqrt(), &mut rng)).collect();
    let mut kinds: Vec<Vec<Vec3>> = (0..5)
        .map(|_| (0..n).map(|_| v3(1.0, &mut rng)).collect())
        .collect();
    for k in kinds.iter_mut() {
        let mean: Vec3 = k.iter().sum::<Vec3>() / n as f64;
        for f in k.iter_mut() {
            *f -= mean;
        }
    }
    Frame {
        id: (0..n as u64).collect(),
        species: vec![0; n],
        radius: vec![0.5; n],
        pos,
        vel,
        omega: vec![Vec3::zeros(); n],
        forces: Some(KindForces {
            contact: kinds[0].clone(),
            cohesion: kinds[1].clone(),
            friction: kinds[2].clone(),
            body: kinds[3].clone(),
            hydro: kinds[4].clone(),
        }),
        pairs: None,
        stress: None,
        hydro: None,
    }
}

fn header(seq: u64, time: f64) -> Header {
    Header {
        run_id: "tp".into(),
        stream: "frame/particles".into(),
        seq,
        step: seq,
        time,
        wall_time: 0.0,
    }
}

fn col(o: &[Output], table: &str, name: &str) -> Vec<f64> {
    let b: &RecordBatch = &o.iter().find(|x| x.name == table).unwrap().batch;
    let c = b
        .column_by_name(name)
        .unwrap_or_else(|| panic!("{table}.{name}"));
    if let Some(f) = c.as_any().downcast_ref::<Float64Array>() {
        f.values().to_vec()
    } else {
        let u = c.as_any().downcast_ref::<UInt64Array>().unwrap();
        u.values().iter().map(|&v| v as f64).collect()
    }
}

fn options(r_max: f64) -> TwoPointOptions {
    TwoPointOptions {
        r_max,
        dr: 0.1,
        node_width: 0.25,
        source_sink: true,
        torus_cells: 0,
        axis: None,
        infer: None,
    }
}

fn analyse(a: &mut TwoPoint, run: &RunInfo, f: &Frame, seq: u64, t: f64) -> Vec<Output> {
    let h = header(seq, t);
    a.compute(&FrameCtx {
        header: &h,
        frame: f,
        run,
    })
    .unwrap()
}

#[test]
fn torus_sum_rules_and_parity_are_exact() {
    let (n, l) = (300, 9.0);
    let f = random_frame(n, l, 1.7, 11);
    let domain = PeriodicBox::cube(l).unwrap();
    let inp = PairInputs::new(&f, &f.vel, M_R, L_REF).unwrap();
    let tor = torus(&inp, &domain, 6);
    let tot = tor.total();
    let nf = n as f64;
    // Σ 1 = N(N−1) ordered pairs: the torus average of g is 1.
    assert_eq!(tot[0], nf * (nf - 1.0));
    // Σ w = 0; Σ w_i w_j = 2N² C_ij; Σ v/(N(N−1)) = ū; Σ A·w/(3N²) = (2/3N) Σ u'·a.
    let mean_u: Vec3 = f.vel.iter().sum::<Vec3>() / nf;
    let scale = f.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for i in 0..3 {
        assert!(
            tot[1 + i].abs() < 1e-9 * scale * nf * nf,
            "Σw_{i} = {}",
            tot[1 + i]
        );
        for j in 0..3 {
            let c: f64 = f
                .vel
                .iter()
                .map(|v| (v[i] - mean_u[i]) * (v[j] - mean_u[j]))
                .sum::<f64>()
                / nf;
            let want = 2.0 * nf * nf * c;
            assert!(
                (tot[4 + 3 * i + j] - want).abs() < 1e-10 * want.abs().max(nf * nf),
                "C_{i}{j}"
            );
        }
        let v = tot[13 + i] / (nf * (nf - 1.0));
        assert!(
            (v - mean_u[i]).abs() < 1e-12 * scale,
            "ū_{i}: {v} vs {}",
            mean_u[i]
        );
    }
    let a_w: f64 = (0..n)
        .map(|i| {
            let a: Vec3 = inp.acc.iter().map(|k| k[i]).sum();
            (f.vel[i] - mean_u).dot(&a)
        })
        .sum();
    let dtdt = 2.0 / (3.0 * nf) * a_w;
    let from_pairs = tot[19] / (3.0 * nf * nf);
    assert!(
        (from_pairs - dtdt).abs() < 1e-10 * dtdt.abs().max(1.0),
        "{from_pairs} vs {dtdt}"
    );
    // Parity: n, ⟨v⟩, ⟨ww⟩ even, ⟨w⟩, ⟨A⟩ odd under r → −r, cell by cell, exactly.
    for c in 0..tor.sums.len() {
        let (a, b) = (&tor.sums[c], &tor.sums[tor.mirror(c)]);
        assert_eq!(a[0], b[0], "count in cell {c}");
        for k in 0..3 {
            assert!(
                (a[1 + k] + b[1 + k]).abs() <= 1e-12 * a[1 + k].abs().max(1.0),
                "w odd"
            );
            assert!(
                (a[16 + k] + b[16 + k]).abs() <= 1e-12 * a[16 + k].abs().max(1.0),
                "A odd"
            );
            assert!(
                (a[13 + k] - b[13 + k]).abs() <= 1e-12 * a[13 + k].abs().max(1.0),
                "v even"
            );
        }
    }
}

#[test]
fn poisson_maxwellian_gas_has_g_one_and_the_uncorrelated_moments() {
    let (n, l, t) = (4000, 30.0, 0.8);
    let f = random_frame(n, l, t, 5);
    let run = run_info(l, Vec::new());
    let mut a = TwoPoint::new(TwoPointOptions {
        dr: 0.5,
        ..options(8.0)
    })
    .unwrap();
    a.start(&run).unwrap();
    let o = analyse(&mut a, &run, &f, 0, 0.0);
    let (count, g) = (col(&o, "twopoint", "count"), col(&o, "twopoint", "g"));
    let t_frame = grains_core::state::equal_mass_temperature(&f.vel);
    let mut worst = 0.0f64;
    for k in 2..count.len() {
        // Counting error of g: g/√h.
        let z = (g[k] - 1.0) / (1.0 / count[k].sqrt());
        worst = worst.max(z.abs());
        let wr2 = col(&o, "twopoint", "w_r2")[k] / (2.0 * t_frame);
        let wp2 = col(&o, "twopoint", "w_perp2")[k] / (4.0 * t_frame);
        let wr3 = col(&o, "twopoint", "w_r3")[k] / (2.0 * t_frame).powf(1.5);
        // ⟨w_r²⟩ has variance 2(2T)² per pair: relative error √(2/h).
        let e = (2.0 / count[k]).sqrt();
        assert!((wr2 - 1.0).abs() < 5.0 * e, "shell {k}: <w_r^2>/2T = {wr2}");
        assert!(
            (wp2 - 1.0).abs() < 5.0 * e,
            "shell {k}: <w_perp^2>/4T = {wp2}"
        );
        assert!(
            wr3.abs() < 5.0 * (15.0 / count[k]).sqrt(),
            "shell {k}: <w_r^3> = {wr3}"
        );
    }
    assert!(worst < 4.5, "largest |g − 1| is {worst} counting errors");
}

#[test]
fn free_streaming_flux_and_geometric_terms_cancel_at_4nt_over_r() {
    let (n, l, t) = (4000, 30.0, 1.3);
    let f = random_frame(n, l, t, 9);
    let run = run_info(l, Vec::new());
    let mut a = TwoPoint::new(options(8.0)).unwrap();
    a.start(&run).unwrap();
    let o = analyse(&mut a, &run, &f, 0, 0.0);
    let moment = col(&o, "twopoint/budget", "moment");
    let r_node = col(&o, "twopoint/budget", "r_node");
    let flux = col(&o, "twopoint/budget", "flux_rate");
    let geom = col(&o, "twopoint/budget", "geometric_rate");
    let t_frame = grains_core::state::equal_mass_temperature(&f.vel);
    let nf = n as f64;
    let h = 0.25;
    let mut checked = 0;
    for k in 0..moment.len() {
        if moment[k] != 1.0 || r_node[k] < 2.0 {
            continue;
        }
        // E[Σ φ w_⊥²/r] = ½ N(N−1)/V ∫ φ 4T/r d³r = ½ N(N−1)/V 16πT ∫ φ r dr, ∫φ r dr = h r_k.
        let want = 0.5 * nf * (nf - 1.0) / l.powi(3) * 16.0 * PI * t_frame * h * r_node[k];
        // Spread of the sums over the P pairs in the support (2h wide): the geometric sum has
        // relative spread ~ 1/√P·√(⟨φ²⟩⟨w_⊥⁴⟩)/⟨φ w_⊥²⟩; the flux sum Σφ'w_r² has standard
        // deviation √(P ⟨φ'²⟩ ⟨w_r⁴⟩) with ⟨φ'²⟩ = (π/2h)²/2 and ⟨w_r⁴⟩ = 12T².
        let pairs = 0.5 * nf * (nf - 1.0) / l.powi(3) * 4.0 * PI * r_node[k].powi(2) * 2.0 * h;
        let geom_sd = want * (2.0 / pairs).sqrt() * 2.0;
        let flux_sd = (pairs * (PI / (2.0 * h)).powi(2) / 2.0 * 12.0 * t_frame * t_frame).sqrt();
        assert!(
            (geom[k] - want).abs() < 5.0 * geom_sd,
            "node {}: geometric {} vs +4nT/r {want} (sd {geom_sd})",
            r_node[k],
            geom[k]
        );
        assert!(
            (flux[k] + want).abs() < 5.0 * flux_sd,
            "node {}: flux {} vs −4nT/r {} (sd {flux_sd})",
            r_node[k],
            flux[k],
            -want
        );
        checked += 1;
    }
    assert!(checked > 10);
}

#[test]
fn galilean_boost_leaves_w_and_a_moments_and_shifts_v() {
    let (n, l) = (1500, 14.0);
    let f = random_frame(n, l, 1.0, 3);
    let mut g = f.clone();
    let u = Vec3::new(3.0, -1.5, 0.25);
    for v in g.vel.iter_mut() {
        *v += u;
    }
    let run = run_info(l, Vec::new());
    let mut a = TwoPoint::new(options(6.0)).unwrap();
    a.start(&run).unwrap();
    let o1 = analyse(&mut a, &run, &f, 0, 0.0);
    let mut b = TwoPoint::new(options(6.0)).unwrap();
    b.start(&run).unwrap();
    let o2 = analyse(&mut b, &run, &g, 0, 0.0);
    for c in [
        "g",
        "w_r",
        "w_r2",
        "w_perp2",
        "w_r3",
        "A_r_contact_indirect",
        "A_r_w_r_cohesion_indirect",
        "S_par",
        "Gamma_perp",
    ] {
        let (x, y) = (col(&o1, "twopoint", c), col(&o2, "twopoint", c));
        for (p, q) in x.iter().zip(&y) {
            if p.is_finite() {
                assert!((p - q).abs() <= 1e-9 * p.abs().max(1e-3), "{c}: {p} vs {q}");
            }
        }
    }
    for (axis, c) in ["v_x", "v_y", "v_z"].iter().enumerate() {
        let (x, y) = (col(&o1, "twopoint", c), col(&o2, "twopoint", c));
        for (p, q) in x.iter().zip(&y) {
            if p.is_finite() {
                assert!(
                    (q - p - u[axis]).abs() < 1e-9,
                    "{c}: {p} + {} vs {q}",
                    u[axis]
                );
            }
        }
    }
}

#[test]
fn sharp_bin_divergence_telescopes_to_the_outer_face() {
    // Σ_k ΔV_k div_k = 4π r_K² F_K: the sharp-bin pair-transport term conserves pairs inside
    // the shells except for what crosses the outer face (ch7 §7.5).
    let (n, l) = (2000, 16.0);
    let f = random_frame(n, l, 1.0, 21);
    let run = run_info(l, Vec::new());
    let mut a = TwoPoint::new(options(6.0)).unwrap();
    a.start(&run).unwrap();
    let o = analyse(&mut a, &run, &f, 0, 0.0);
    let (r, moment, flux) = (
        col(&o, "twopoint/sharp", "r"),
        col(&o, "twopoint/sharp", "moment"),
        col(&o, "twopoint/sharp", "flux_rate"),
    );
    let dr = 0.1;
    let vol = |rc: f64| 4.0 / 3.0 * PI * ((rc + 0.5 * dr).powi(3) - (rc - 0.5 * dr).powi(3));
    let total: f64 = (0..r.len())
        .filter(|&k| moment[k] == 0.0)
        .map(|k| vol(r[k]) * flux[k])
        .sum();
    let (count, w_r, r_hi) = (
        col(&o, "twopoint", "count"),
        col(&o, "twopoint", "w_r"),
        col(&o, "twopoint", "r_hi"),
    );
    let last = count.len() - 1;
    let f_outer = 2.0 * count[last] * w_r[last] / vol(r_hi[last] - 0.5 * dr);
    let want = -4.0 * PI * r_hi[last].powi(2) * f_outer;
    assert!(
        (total - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{total} vs {want}"
    );
}

fn cooling_scene(steps_per_contact: f64, duration: f64) -> String {
    format!(
        r#"
seed = 4
[domain]
solid_fraction = 0.2
[particles]
count = 400
diameter = 1.0
density = 1.0
[initial]
temperature = 1.0
[effects.contact]
model = "lsd"
stiffness = 1e5
restitution = 0.7
[effects.cohesion]
model = "vdw_well"
ha0 = 0.5
d0_ratio = 100.0
[time]
duration = {duration}
steps_per_contact = {steps_per_contact}
steps_per_well = {steps_per_contact}
[output]
forces = true
"#
    )
}

fn frame_of(w: &World, b: &grains_core::scene::Built) -> Frame {
    Frame::of(
        &w.particles,
        b.stepper.forces().by_kind.clone(),
        b.stepper.pair_forces(),
    )
}

/// Max |residual| / max |ΔB| per moment after `duration` seconds, frames every step.
fn closure(steps_per_contact: f64, duration: f64) -> Vec<f64> {
    let mut b = Scene::parse("tp.toml", &cooling_scene(steps_per_contact, duration))
        .unwrap()
        .build()
        .unwrap();
    let steps = b.steps;
    let params: Vec<Param> = b.table.rows.iter().map(Param::from).collect();
    let run = run_info(b.world.domain.lengths().x, params);
    let mut a = TwoPoint::new(TwoPointOptions {
        source_sink: false,
        ..options(3.0)
    })
    .unwrap();
    a.start(&run).unwrap();
    b.stepper.ensure_primed(&b.world);
    let mut last = Vec::new();
    for s in 0..=steps {
        if s > 0 {
            b.stepper.step(&mut b.world, &mut ()).unwrap();
        }
        let f = frame_of(&b.world, &b);
        assert!(f.pairs.is_some() && f.forces.is_some());
        last = analyse(&mut a, &run, &f, s, b.world.time);
    }
    ["1", "w_r", "w_r2", "w_perp2", "w2"]
        .iter()
        .map(|q| col(&last, "twopoint/summary", &format!("rel_residual_{q}"))[0])
        .collect()
}

#[test]
fn weak_form_budgets_close_per_realization_at_second_order() {
    // The same span of time (20 contact times) at 50 and 100 steps per contact and per well
    // crossing (so Δt halves whichever limits it).
    let coarse = closure(50.0, 0.1);
    let fine = closure(100.0, 0.1);
    println!("relative residual at 50 steps/contact:  {coarse:?}");
    println!("relative residual at 100 steps/contact: {fine:?}");
    for (m, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        assert!(*f <= 1e-4, "moment {m}: residual/|change| = {f:e}");
        let ratio = c / f;
        assert!(
            (3.0..5.5).contains(&ratio),
            "moment {m}: halving Δt divides the residual by {ratio}"
        );
    }
}

#[test]
#[ignore]
fn closure_trend_over_four_time_steps() {
    for spc in [25.0, 50.0, 100.0, 200.0] {
        let r = closure(spc, 0.03);
        println!("spc {spc}: {r:?}");
    }
}

fn write_run(dir: &std::path::Path, outputs: &[Vec<Output>]) {
    std::fs::create_dir_all(dir).unwrap();
    for (table, file) in [
        ("twopoint", "analysis_twopoint.arrow"),
        ("twopoint/budget", "analysis_twopoint_budget.arrow"),
    ] {
        let batches: Vec<&RecordBatch> = outputs
            .iter()
            .map(|o| &o.iter().find(|x| x.name == table).unwrap().batch)
            .collect();
        let f = std::fs::File::create(dir.join(file)).unwrap();
        let mut w = arrow::ipc::writer::FileWriter::try_new(f, &batches[0].schema()).unwrap();
        for b in batches {
            w.write(b).unwrap();
        }
        w.finish().unwrap();
    }
}

fn read_file(path: &std::path::Path, name: &str) -> Vec<f64> {
    let r =
        arrow::ipc::reader::FileReader::try_new(std::fs::File::open(path).unwrap(), None).unwrap();
    let mut v = Vec::new();
    for b in r {
        let b = b.unwrap();
        let o = vec![Output {
            name: "t".into(),
            batch: b,
        }];
        v.extend(col(&o, "t", name));
    }
    v
}

#[test]
fn ensembles_pool_pair_sums_not_ratios() {
    let (n, l) = (800, 12.0);
    let run = run_info(l, Vec::new());
    // Two realizations, two frames each (steps 0 and 1).
    let outputs = |seed: u64| -> Vec<Vec<Output>> {
        let mut a = TwoPoint::new(options(5.0)).unwrap();
        a.start(&run).unwrap();
        (0..2)
            .map(|s| {
                analyse(
                    &mut a,
                    &run,
                    &random_frame(n, l, 1.0 + s as f64, seed + s),
                    s,
                    s as f64,
                )
            })
            .collect()
    };
    let (oa, ob) = (outputs(1), outputs(50));
    let d = std::env::temp_dir().join(format!("grains-pool-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    write_run(&d.join("a"), &oa);
    write_run(&d.join("b"), &ob);
    let report = grains_analyzers::analyzers::twopoint::pool::pool_dirs(
        &[d.join("a"), d.join("b")],
        &d.join("pooled"),
    )
    .unwrap();
    assert_eq!(
        report,
        vec![
            ("twopoint".to_string(), 2),
            ("twopoint/budget".to_string(), 2)
        ]
    );
    let pooled = d.join("pooled/analysis_twopoint.arrow");
    let (count, w_r2, g) = (
        read_file(&pooled, "count"),
        read_file(&pooled, "w_r2"),
        read_file(&pooled, "g"),
    );
    let nb = col(&oa[0], "twopoint", "count").len();
    for s in 0..2 {
        let (ca, cb) = (
            col(&oa[s], "twopoint", "count"),
            col(&ob[s], "twopoint", "count"),
        );
        let (ma, mb) = (
            col(&oa[s], "twopoint", "w_r2"),
            col(&ob[s], "twopoint", "w_r2"),
        );
        let (ga, gb) = (col(&oa[s], "twopoint", "g"), col(&ob[s], "twopoint", "g"));
        for k in 0..nb {
            let i = s * nb + k;
            assert_eq!(count[i], ca[k] + cb[k]);
            if ca[k] + cb[k] > 0.0 {
                // Ratio of the summed pair sums S = h⟨Q⟩.
                let part = |c: f64, m: f64| if c > 0.0 { c * m } else { 0.0 };
                let want = (part(ca[k], ma[k]) + part(cb[k], mb[k])) / (ca[k] + cb[k]);
                assert!((w_r2[i] - want).abs() <= 1e-12 * want.abs(), "shell {k}");
            }
            assert!((g[i] - 0.5 * (ga[k] + gb[k])).abs() <= 1e-12 * g[i].abs().max(1.0));
        }
    }
    // Budget node sums add.
    let b = read_file(&d.join("pooled/analysis_twopoint_budget.arrow"), "B");
    let (ba, bb) = (
        col(&oa[1], "twopoint/budget", "B"),
        col(&ob[1], "twopoint/budget", "B"),
    );
    let rows = ba.len();
    for k in 0..rows {
        assert!((b[rows + k] - ba[k] - bb[k]).abs() <= 1e-12 * b[rows + k].abs().max(1.0));
    }
    // Runs with different shells are refused.
    let mut other = TwoPoint::new(TwoPointOptions {
        dr: 0.2,
        ..options(5.0)
    })
    .unwrap();
    other.start(&run).unwrap();
    let oc: Vec<Vec<Output>> = (0..2)
        .map(|s| {
            analyse(
                &mut other,
                &run,
                &random_frame(n, l, 1.0, 9 + s),
                s,
                s as f64,
            )
        })
        .collect();
    write_run(&d.join("c"), &oc);
    let e = grains_analyzers::analyzers::twopoint::pool::pool_dirs(
        &[d.join("a"), d.join("c")],
        &d.join("bad"),
    );
    assert!(e.is_err());
}
