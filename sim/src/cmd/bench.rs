//! `grains bench`: grains beside LAMMPS and LIGGGHTS on the same initial state, in one command.
//! The scene is the peers' standard dilute granular gas: frictionless LSD, d = 1, m = 1,
//! k_n = 1e5, γ_n = 88 (LAMMPS: damping force m_eff γ_n v_n), Δt = 1e-4 (t_c/70), skin 0.2 d,
//! simple-cubic start at spacing 1.85 d (φ = 0.0827), T0 = 1. grains runs with the LAMMPS
//! half-step dashpot velocity so both integrate the same scheme. For every thread/rank count it
//! prints particle-steps per second, the peers' own timing tables, a line `ratio: X` (grains over
//! the better peer at the largest count) and checks that T at the end agrees within its
//! statistical error, so speed is compared at equal physics.

use crate::cli::{BenchArgs, Peer};
use crate::peers::{lammps, liggghts, PeerResult, PeerScene};
use anyhow::Context;
use grains_core::scene::Scene;
use std::process::ExitCode;
use std::time::Instant;

fn scene_text(n_side: usize, s: &PeerScene) -> String {
    format!(
        "name = \"bench-dilute\"\nkind = \"cooling\"\nseed = 11\n[domain]\nbox = [{l:?}, {l:?}, {l:?}]\n\
         [particles]\ncount = {n}\ndiameter = 1.0\nmass = 1.0\n\
         [initial]\nplacement = \"lattice\"\ntemperature = 1.0\n\
         [effects.contact]\nmodel = \"lsd\"\nstiffness = {k:?}\ndamping = {b:?}\n\
         [time]\ndt = {dt:?}\nsteps = {steps}\nskin = {skin:?}\ndashpot_velocity = \"half_step\"\n",
        l = s.box_l,
        n = n_side * n_side * n_side,
        k = s.k_n,
        // LAMMPS' γ_n multiplies the reduced mass (m/2 for equal spheres); grains' damping is b_n.
        b = 0.5 * s.gamma_n,
        dt = s.dt,
        steps = s.steps,
        skin = s.skin,
    )
}

/// Runs the benchmark.
pub fn exec(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let s = PeerScene {
        box_l: a.n_side as f64 * 1.85,
        k_n: 1e5,
        gamma_n: 88.0,
        dt: 1e-4,
        skin: 0.2,
        steps: a.steps,
    };
    let text = scene_text(a.n_side, &s);
    let built = Scene::parse("bench-dilute.toml", &text)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .build()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let n = built.world.particles.len();
    let state = built.world.particles.clone();
    let t0 = state.temperature();
    println!(
        "scene: {n} spheres, box {:.3} d, phi {:.4}, LSD k_n {} gamma_n {} (eps {:.4}), dt {} (t_c/{:.0}), skin {} d, {} steps",
        s.box_l,
        n as f64 * std::f64::consts::PI / 6.0 / s.box_l.powi(3),
        s.k_n,
        s.gamma_n,
        built.table.get("eps").unwrap_or(f64::NAN),
        s.dt,
        built.table.get("steps_per_contact").unwrap_or(f64::NAN),
        s.skin,
        s.steps
    );
    let mut rows: Vec<(String, usize, f64, f64)> = Vec::new();
    for &threads in &a.threads_list {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("building the thread pool")?;
        let mut b = Scene::parse("bench-dilute.toml", &text)
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .build()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let secs = pool.install(|| -> anyhow::Result<f64> {
            b.stepper.ensure_primed(&b.world);
            let w = Instant::now();
            for _ in 0..s.steps {
                b.stepper.step(&mut b.world, &mut ())?;
            }
            Ok(w.elapsed().as_secs_f64())
        })?;
        let t = b.world.particles.temperature();
        let tm = b.stepper.timers();
        let share =
            |d: std::time::Duration| 100.0 * d.as_secs_f64() / tm.total().as_secs_f64().max(1e-12);
        println!(
            "grains, {threads} thread(s): {:.3} s, {:.3e} particle-steps/s; kick {:.1}% drift {:.1}% forces {:.1}% kick2 {:.1}% guard {:.1}%, {} list rebuilds",
            secs,
            n as f64 * s.steps as f64 / secs,
            share(tm.kick),
            share(tm.drift),
            share(tm.forces),
            share(tm.kick2),
            share(tm.guard),
            tm.rebuilds
        );
        if threads == a.threads_list[0] {
            let (pb, sb) = (b.world.particles.heap_bytes(), b.stepper.heap_bytes());
            println!(
                "grains memory: {:.0} bytes per particle (particles {:.0}, forces, neighbour list and pair scratch {:.0})",
                (pb + sb) as f64 / n as f64,
                pb as f64 / n as f64,
                sb as f64 / n as f64
            );
        }
        rows.push((format!("grains, {threads} thread(s)"), threads, secs, t));
    }
    let dir = a.work_dir.clone();
    let mut peers: Vec<(PeerResult, usize)> = Vec::new();
    let want = |p: Peer| a.peer == p || a.peer == Peer::Both;
    for &ranks in &a.threads_list {
        if want(Peer::Lammps) {
            let r = lammps::CODE.run(&dir.join(format!("lammps-{ranks}")), &s, &state, ranks)?;
            peers.push((r, ranks));
        }
        if want(Peer::Liggghts) {
            let r =
                liggghts::CODE.run(&dir.join(format!("liggghts-{ranks}")), &s, &state, ranks)?;
            peers.push((r, ranks));
        }
    }
    for (r, ranks) in &peers {
        println!(
            "{}: {:.3} s, {:.3e} particle-steps/s\n{}",
            r.label,
            r.loop_seconds,
            n as f64 * s.steps as f64 / r.loop_seconds,
            r.breakdown.trim_end()
        );
        rows.push((
            r.label.clone(),
            *ranks,
            r.loop_seconds,
            r.t_end * (3 * n - 3) as f64 / (3 * n) as f64,
        ));
    }
    println!(
        "\n{:<40} {:>6} {:>14} {:>10}",
        "code", "cores", "p-steps/s", "T_end/T0"
    );
    for (label, cores, secs, t) in &rows {
        println!(
            "{label:<40} {cores:>6} {:>14.4e} {:>10.6}",
            n as f64 * s.steps as f64 / secs,
            t / t0
        );
    }
    // Equal physics: the temperature decay over the window, 1 − T_end/T0, of every code within
    // 3 sigma of grains' (sigma = sqrt(2/(3N)) per T, doubled for a difference); the codes start
    // from the same state, so they agree far closer when they integrate the same scheme.
    let decay = |t: f64| 1.0 - t / t0;
    let d_ref = decay(rows[0].3);
    let sigma = 2.0 * (2.0 / (3.0 * n as f64)).sqrt();
    let mut ok = true;
    for (label, _, _, t) in &rows {
        let d = decay(*t);
        let agree = (d - d_ref).abs() <= 3.0 * sigma;
        println!(
            "{label:<40} decay 1 - T_end/T0 = {d:.6e} ({:+.2e} from grains){}",
            d - d_ref,
            if agree { "" } else { "  DIFFERS" }
        );
        ok &= agree;
    }
    println!(
        "physics {}: every decay within 3 sigma = {:.2e} of grains'",
        if ok { "agrees" } else { "differs" },
        3.0 * sigma
    );
    let top = *a.threads_list.iter().max().unwrap_or(&1);
    let g = rows
        .iter()
        .filter(|r| r.0.starts_with("grains") && r.1 == top)
        .map(|r| r.2)
        .next();
    let best_peer = peers
        .iter()
        .filter(|(_, k)| *k == top)
        .map(|(r, _)| r.loop_seconds)
        .fold(f64::INFINITY, f64::min);
    if let (Some(g), true) = (g, best_peer.is_finite()) {
        println!(
            "ratio: {:.3} (grains over the better peer, {top} cores)",
            best_peer / g
        );
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
