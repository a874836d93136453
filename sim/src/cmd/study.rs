//! `grains study accuracy --case collision|cooling|shear`: what accuracy costs in time. Sweeps the
//! knobs a user turns (steps per contact time, stiffness k* over four decades at fixed physical
//! cohesion and over six with the cohesion rescaled so Π is held, steps per well crossing; for the cooling gas steps per contact, k* and the neighbour skin), measures for
//! every point the error against a reference and the cost (steps and wall-clock seconds per unit
//! simulated time, in this process), and writes a table (stdout, CSV, Arrow IPC, and Parquet through
//! `grains-record parquet` when it is installed) and a log-log PNG
//! of error against cost with the Pareto front and the ch2 §8 law error × cost = C.
//!
//! ch2 §8: at fixed physical A, d0 and v, Π ∝ 1/k, the softening error in ε_c ∝ Π^{1/2} ∝ k^{-1/2}
//! and the steps per unit time ∝ k^{1/2}, so error × cost ≈ constant along the stiffness sweep.

use crate::cli::{StudyArgs, StudyCase};
use crate::plot::{png, Mark, Panel, Series};
use anyhow::Context;
use arrow::array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Schema};
use grains_core::collision::driver::{collide, CollisionSpec};
use grains_core::collision::lsd_exact;
use grains_core::scene::Scene;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

/// One point of a sweep.
#[derive(Debug, Clone)]
struct Point {
    sweep: &'static str,
    knob: String,
    value: f64,
    error: f64,
    cost: Cost,
}

/// What a point costs per unit simulated time.
#[derive(Debug, Clone, Copy)]
struct Cost {
    steps_per_time: f64,
    wall_per_time: f64,
}

fn base(eps: f64) -> CollisionSpec {
    CollisionSpec {
        restitution: eps,
        max_contacts: 1,
        ..Default::default()
    }
}

/// Bo* that gives Π = `frac` Π_crit for the cut offset well (ch2 eq. 2.9).
fn bond_for(eps: f64, frac: f64, ha0: f64, d0_ratio: f64) -> f64 {
    frac * lsd_exact::pi_crit(eps) * (1.0 + ha0 * 0.99) / (ha0 * d0_ratio)
}

/// Runs one collision and measures its cost in this process.
fn timed(
    spec: &CollisionSpec,
) -> anyhow::Result<(grains_core::collision::driver::CollisionReport, Cost)> {
    let t0 = Instant::now();
    let r = collide(spec).map_err(|e| anyhow::anyhow!(e))?;
    let wall = t0.elapsed().as_secs_f64();
    let cost = Cost {
        steps_per_time: 1.0 / r.dt,
        wall_per_time: wall / (r.steps as f64 * r.dt),
    };
    Ok((r, cost))
}

fn collision_points() -> anyhow::Result<Vec<Point>> {
    let eps = 0.9;
    let (ha0, d0_ratio) = (1.0, 1e3);
    let mut out = Vec::new();
    // 1. Steps per contact at a stiff contact (Π = 1e-3 Π_crit): error against the exact ε_c.
    for spc in [10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0] {
        let spec = CollisionSpec {
            bond: Some(bond_for(eps, 1e-3, ha0, d0_ratio)),
            ha0,
            d0_ratio,
            steps_per_contact: spc,
            ..base(eps)
        };
        let (r, cost) = timed(&spec)?;
        let e = r.eps_c.context("the contact did not end")?;
        out.push(Point {
            sweep: "steps_per_contact",
            knob: "steps per contact".into(),
            value: spc,
            error: (e / r.exact.eps_c - 1.0).abs(),
            cost,
        });
    }
    // 2. Stiffness at fixed physical cohesion (A, d0, v): Π ∝ 1/k from 0.5 Π_crit at the softest;
    //    the truth is the stiff physical particle, whose ε_c → ε (Π → 0).
    let soft = bond_for(eps, 0.5, ha0, d0_ratio);
    let truth = {
        let spec = CollisionSpec {
            bond: Some(soft * 1e-6),
            ha0,
            d0_ratio,
            ..base(eps)
        };
        grains_core::collision::driver::setup(&spec)
            .map_err(|e| anyhow::anyhow!(e))?
            .exact
            .eps_c
    };
    for f in [1.0, 10.0, 100.0, 1e3, 1e4] {
        let spec = CollisionSpec {
            bond: Some(soft / f),
            ha0,
            d0_ratio,
            ..base(eps)
        };
        let (r, cost) = timed(&spec)?;
        let e = r.eps_c.context("the contact did not end")?;
        out.push(Point {
            sweep: "stiffness",
            knob: "k* (at v_c)".into(),
            value: r.exact.k_star,
            error: (e / truth - 1.0).abs(),
            cost,
        });
    }
    // 3. Stiffness with the cohesion rescaled so Π is held (ch2 §8 method 3): Ha0 fixed, d0 and
    //    Bo* changed together (k ∝ (l_ref/d0)²); the physics (ε_c(Π)) stays, only the cost moves.
    for d0r in [1e2, 1e3, 1e4, 1e5] {
        let spec = CollisionSpec {
            bond: Some(bond_for(eps, 0.5, ha0, d0r)),
            ha0,
            d0_ratio: d0r,
            ..base(eps)
        };
        let (r, cost) = timed(&spec)?;
        let e = r.eps_c.context("the contact did not end")?;
        out.push(Point {
            sweep: "stiffness_pi_held",
            knob: "k* (at v_c), Π = 0.5 Π_crit held".into(),
            value: r.exact.k_star,
            error: (e / r.exact.eps_c - 1.0).abs(),
            cost,
        });
    }
    // 4. Steps per well crossing for a fast, weakly cohesive impact (the well limits Δt):
    //    error of ε_eff against the kinematic law with the exact ε_c.
    for spw in [10.0, 20.0, 50.0, 100.0, 300.0] {
        let spec = CollisionSpec {
            k_star: Some(1e6),
            ha0: 0.05,
            d0_ratio: 1e4,
            steps_per_well: spw,
            max_contacts: 20,
            ..base(eps)
        };
        let (r, cost) = timed(&spec)?;
        out.push(Point {
            sweep: "steps_per_well",
            knob: "steps per well crossing".into(),
            value: spw,
            error: (r.eps_eff / r.exact.eps_eff - 1.0).abs(),
            cost,
        });
    }
    Ok(out)
}

/// The cohesive cooling gas of the study (ε = 0.7, |Ha0| = 2.4, N = 2000, to t = 2.5 ≈ 0.3
/// τ_Haff). The well policy is relaxed to its floor (10 steps per crossing) so the contact
/// limits Δt at every point and the swept knobs are the ones that set the cost.
const COOLING: &str = "name = \"study-cooling\"\nkind = \"cooling\"\nseed = 7\n[domain]\nsolid_fraction = 0.0844\n\
[particles]\ncount = 2000\ndiameter = 1.0\ndensity = 1.0\n[initial]\nplacement = \"random\"\ntemperature = 1.0\n\
[effects.contact]\nmodel = \"lsd\"\nstiffness = STIFF\nrestitution = 0.7\n\
[effects.cohesion]\nmodel = \"vdw_well\"\nha0 = 2.4\nd0_ratio = 100.0\ncutoff = 10.0\n\
[time]\nduration = 2.5\nsteps_per_contact = SPC\nsteps_per_well = 10.0\nskin = SKIN\n";

/// A study scene from its template: stiffness k* (STIFF), steps per contact (SPC), skin (SKIN).
fn study_scene(
    name: &str,
    template: &str,
    k: f64,
    spc: f64,
    skin: Option<f64>,
) -> anyhow::Result<grains_core::scene::Built> {
    let mut text = template
        .replace("STIFF", &format!("{k:e}"))
        .replace("SPC", &format!("{spc:?}"));
    if let Some(skin) = skin {
        text = text.replace("SKIN", &format!("{skin:?}"));
    }
    Scene::parse(name, &text)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .build()
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// T(t) and ⟨Z⟩(t) at 50 sample times of a cooling run, with its cost.
fn cooling_run(k: f64, spc: f64, skin: f64) -> anyhow::Result<(Vec<f64>, Vec<f64>, Cost)> {
    let mut b = study_scene("study-cooling.toml", COOLING, k, spc, Some(skin))?;
    let (n, t_end, dt) = (b.world.particles.len() as f64, 2.5, b.stepper.dt);
    let mut temp = Vec::new();
    let mut z = Vec::new();
    let t0 = b.world.particles.temperature();
    let wall = Instant::now();
    let mut next = 0usize;
    while b.world.time < t_end - 0.5 * dt {
        let r = b.stepper.step(&mut b.world, &mut ())?;
        let sample = (b.world.time / t_end * 50.0).floor() as usize;
        if sample > next {
            next = sample;
            temp.push(b.world.particles.temperature() / t0);
            z.push(2.0 * r.pairs.contacts as f64 / n);
        }
    }
    let cost = Cost {
        steps_per_time: 1.0 / dt,
        wall_per_time: wall.elapsed().as_secs_f64() / b.world.time,
    };
    Ok((temp, z, cost))
}

fn cooling_points() -> anyhow::Result<Vec<Point>> {
    // Reference: the stiffest, finest run of the same seed.
    let (t_ref, z_ref, _) = cooling_run(1e6, 100.0, 0.1)?;
    let err = |t: &[f64], z: &[f64]| {
        let m = t.len().min(t_ref.len());
        let et = (0..m).map(|i| (t[i] / t_ref[i] - 1.0).powi(2)).sum::<f64>() / m as f64;
        let ez = (0..m).map(|i| (z[i] - z_ref[i]).powi(2)).sum::<f64>() / m as f64;
        (et.sqrt(), ez.sqrt())
    };
    let mut out = Vec::new();
    let mut add = |sweep, knob: &str, value, k, spc, skin| -> anyhow::Result<()> {
        let (t, z, cost) = cooling_run(k, spc, skin)?;
        let (et, ez) = err(&t, &z);
        println!("  cooling {knob} = {value}: rms T error {et:.3e}, rms <Z> error {ez:.3e}");
        out.push(Point {
            sweep,
            knob: knob.into(),
            value,
            error: et,
            cost,
        });
        Ok(())
    };
    for spc in [10.0, 20.0, 50.0] {
        add(
            "steps_per_contact",
            "steps per contact (k* = 1e5)",
            spc,
            1e5,
            spc,
            0.1,
        )?;
    }
    for k in [1e4, 1e5, 3e5] {
        add("stiffness", "k* (50 steps per contact)", k, k, 50.0, 0.1)?;
    }
    // The neighbour skin changes only the cost: beyond-contact pairs are never lost at a
    // rebuild, so the error is that of its (k*, Δt) point.
    for skin in [0.02, 0.3, 1.0] {
        add(
            "skin",
            "neighbour skin [D] (k* = 1e5, 50 steps per contact)",
            skin,
            1e5,
            50.0,
            skin,
        )?;
    }
    Ok(out)
}

const SHEAR: &str = "name = \"study-shear\"\nkind = \"shear\"\nseed = 5\n[domain]\nsolid_fraction = 0.5\n\
[particles]\ncount = 500\ndiameter = 1.0\ndensity = 1.0\n[initial]\nplacement = \"fcc\"\ntemperature = 0.01\n\
[effects.contact]\nmodel = \"lsd\"\nstiffness = STIFF\nrestitution = 0.7\n\
[shear]\nrate = 1.0\nstrain = 25.0\n[time]\nsteps_per_contact = SPC\n[output]\nstress = true\n";

/// Steady shear stress τ/(ρD²γ̇²) of a smooth sheared packing (mean over strain 3..25, every
/// 50 steps; standard error of 5 blocks), with its cost (ch4 §2.1, the stress the step keeps).
fn shear_run(k: f64, spc: f64) -> anyhow::Result<(f64, f64, Cost)> {
    let mut b = study_scene("study-shear.toml", SHEAR, k, spc, None)?;
    let dt = b.stepper.dt;
    let (strain0, strain1) = (3.0, 25.0);
    let wall = Instant::now();
    let mut tau = Vec::new();
    let mut n = 0u64;
    while b.world.time < strain1 - 0.5 * dt {
        b.stepper.step(&mut b.world, &mut ())?;
        n += 1;
        if b.world.time >= strain0 && n.is_multiple_of(50) {
            let st = b
                .stepper
                .stress(&b.world)
                .context("stress diagnostics are off")?;
            tau.push(-st.total()[0][1]);
        }
    }
    let cost = Cost {
        steps_per_time: 1.0 / dt,
        wall_per_time: wall.elapsed().as_secs_f64() / b.world.time,
    };
    let nb = 5;
    let size = tau.len() / nb;
    let blocks: Vec<f64> = (0..nb)
        .map(|i| tau[i * size..(i + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let mean = blocks.iter().sum::<f64>() / nb as f64;
    let var = blocks.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nb - 1) as f64;
    Ok((mean, (var / nb as f64).sqrt(), cost))
}

fn shear_points() -> anyhow::Result<Vec<Point>> {
    // Reference: the stiffest run (k* = 1e6) at the policy's 50 steps per contact.
    let (t_ref, se_ref, _) = shear_run(1e6, 50.0)?;
    println!("  shear reference k* = 1e6: tau/(rho D^2 gdot^2) = {t_ref:.4} ± {se_ref:.4}");
    let mut out = Vec::new();
    let mut add = |sweep, knob: &str, value, k, spc| -> anyhow::Result<()> {
        let (t, se, cost) = shear_run(k, spc)?;
        let error = (t / t_ref - 1.0).abs();
        println!(
            "  shear {knob} = {value}: tau = {t:.4} ± {se:.4}, |tau/tau_ref - 1| = {error:.3e} (noise {:.1e})",
            (se * se + se_ref * se_ref).sqrt() / t_ref
        );
        out.push(Point {
            sweep,
            knob: knob.into(),
            value,
            error,
            cost,
        });
        Ok(())
    };
    for k in [1e4, 3e4, 1e5, 3e5] {
        add("stiffness", "k* (50 steps per contact)", k, k, 50.0)?;
    }
    for spc in [20.0, 100.0] {
        add(
            "steps_per_contact",
            "steps per contact (k* = 1e5)",
            spc,
            1e5,
            spc,
        )?;
    }
    Ok(out)
}

/// Points not dominated by another with lower cost and lower error.
fn pareto(points: &[Point]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .cost
            .steps_per_time
            .total_cmp(&points[b].cost.steps_per_time)
    });
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if points[i].error < best {
            best = points[i].error;
            front.push(i);
        }
    }
    front
}

fn write_tables(dir: &Path, case: &str, p: &[Point], front: &[usize]) -> anyhow::Result<()> {
    let csv = dir.join(format!("accuracy_{case}.csv"));
    let mut f =
        std::fs::File::create(&csv).with_context(|| format!("creating {}", csv.display()))?;
    writeln!(
        f,
        "sweep,knob,value,error,steps_per_time,wall_s_per_time,pareto"
    )?;
    for (i, q) in p.iter().enumerate() {
        writeln!(
            f,
            "{},{},{:e},{:e},{:e},{:e},{}",
            q.sweep,
            q.knob,
            q.value,
            q.error,
            q.cost.steps_per_time,
            q.cost.wall_per_time,
            front.contains(&i) as u8
        )?;
    }
    let f64c = |name: &str, v: Vec<f64>| -> (Field, ArrayRef) {
        (
            Field::new(name, DataType::Float64, false),
            Arc::new(Float64Array::from(v)),
        )
    };
    let cols = vec![
        (
            Field::new("sweep", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(p.iter().map(|q| q.sweep))) as ArrayRef,
        ),
        f64c("value", p.iter().map(|q| q.value).collect()),
        f64c("error", p.iter().map(|q| q.error).collect()),
        f64c(
            "steps_per_time",
            p.iter().map(|q| q.cost.steps_per_time).collect(),
        ),
        f64c(
            "wall_s_per_time",
            p.iter().map(|q| q.cost.wall_per_time).collect(),
        ),
        f64c(
            "pareto",
            (0..p.len())
                .map(|i| front.contains(&i) as u8 as f64)
                .collect(),
        ),
    ];
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = cols.into_iter().unzip();
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?;
    let path = dir.join(format!("accuracy_{case}.arrow"));
    let file =
        std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = arrow::ipc::writer::FileWriter::try_new(file, &batch.schema())?;
    w.write(&batch)?;
    w.finish()?;
    println!("tables: {} and {}", csv.display(), path.display());
    // Parquet stays in the recorder: its converter writes the same table.
    match crate::cmd::children::sibling("grains-record") {
        Ok(rec) => {
            let pq = dir.join(format!("accuracy_{case}.parquet"));
            let st = std::process::Command::new(rec)
                .arg("parquet")
                .arg(&path)
                .arg(&pq)
                .status()
                .context("running grains-record parquet")?;
            anyhow::ensure!(
                st.success(),
                "grains-record parquet {} failed",
                path.display()
            );
            println!("        {}", pq.display());
        }
        Err(e) => eprintln!("no Parquet table: {e}"),
    }
    Ok(())
}

/// Runs the study.
pub fn exec(a: StudyArgs) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let t0 = Instant::now();
    let (name, points) = match a.case {
        StudyCase::Collision => ("collision", collision_points()?),
        StudyCase::Cooling => ("cooling", cooling_points()?),
        StudyCase::Shear => ("shear", shear_points()?),
    };
    let front = pareto(&points);
    println!(
        "{:<18} {:>12} {:>11} {:>14} {:>14} {:>10} front",
        "sweep", "value", "error", "steps/time", "wall s/time", "err*steps"
    );
    for (i, q) in points.iter().enumerate() {
        println!(
            "{:<18} {:>12.4e} {:>11.3e} {:>14.4e} {:>14.4e} {:>10.3e} {}",
            q.sweep,
            q.value,
            q.error,
            q.cost.steps_per_time,
            q.cost.wall_per_time,
            q.error * q.cost.steps_per_time,
            if front.contains(&i) { "*" } else { "" }
        );
    }
    // ch2 §8 law through the stiffness sweep: C = median of error × steps per unit time.
    let mut c: Vec<f64> = points
        .iter()
        .filter(|q| q.sweep == "stiffness")
        .map(|q| q.error * q.cost.steps_per_time)
        .collect();
    c.sort_by(f64::total_cmp);
    let law = c.get(c.len() / 2).copied().unwrap_or(f64::NAN);
    let stiff: Vec<&Point> = points.iter().filter(|q| q.sweep == "stiffness").collect();
    // Slope over the contact-limited points (steps per unit time rising with k*); where the
    // well limits Δt, softening no longer buys speed (ch2 §8).
    let limited: Vec<&&Point> = stiff
        .iter()
        .enumerate()
        .filter(|(k, q)| *k > 0 && q.cost.steps_per_time > 2.0 * stiff[k - 1].cost.steps_per_time)
        .map(|(_, q)| q)
        .collect();
    if limited.len() >= 2 {
        let xy: Vec<(f64, f64)> = limited
            .iter()
            .map(|q| (q.cost.steps_per_time.ln(), q.error.ln()))
            .collect();
        let n = xy.len() as f64;
        let (mx, my) = (
            xy.iter().map(|p| p.0).sum::<f64>() / n,
            xy.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let slope = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / xy.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        println!(
            "stiffness sweep, {} contact-limited points: log-log slope of error against steps per unit time {slope:.3} (ch2 §8 law: -1); C = {law:.3e}",
            limited.len()
        );
    }
    write_tables(&a.out, name, &points, &front)?;
    let sweeps = [
        "steps_per_contact",
        "stiffness",
        "steps_per_well",
        "stiffness_pi_held",
    ];
    let mut series: Vec<Series> = sweeps
        .iter()
        .enumerate()
        .filter(|(_, s)| points.iter().any(|q| q.sweep == **s))
        .map(|(k, s)| Series {
            name: s.replace('_', " "),
            points: points
                .iter()
                .filter(|q| q.sweep == *s)
                .map(|q| (q.cost.steps_per_time, q.error))
                .collect(),
            mark: Mark::Points,
            colour: k + 1,
        })
        .collect();
    let mut fp: Vec<(f64, f64)> = front
        .iter()
        .map(|&i| (points[i].cost.steps_per_time, points[i].error))
        .collect();
    fp.sort_by(|a, b| a.0.total_cmp(&b.0));
    series.push(Series {
        name: "Pareto front".into(),
        points: fp,
        mark: Mark::Line,
        colour: 0,
    });
    if law.is_finite() {
        let xs: Vec<f64> = points.iter().map(|q| q.cost.steps_per_time).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
        series.push(Series {
            name: "ch2 §8: error x cost = C".into(),
            points: (0..20)
                .map(|k| {
                    let x = lo * (hi / lo).powf(k as f64 / 19.0);
                    (x, law / x)
                })
                .collect(),
            mark: Mark::Dashed,
            colour: 5,
        });
    }
    let file = a.out.join(format!("accuracy_{name}.png"));
    png(
        &file,
        &[Panel {
            title: format!("accuracy against cost: {name}"),
            x_label: "steps per unit simulated time".into(),
            y_label: "relative error".into(),
            log: (true, true),
            series,
        }],
    )?;
    println!(
        "figure: {}; study took {:.1} s",
        file.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
