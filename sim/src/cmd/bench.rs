//! `grains bench`: grains beside LAMMPS and LIGGGHTS on the same initial state, in one command.
//!
//! Scenes (`--scene`), both LSD with d = 1, m = 1, k_n = 1e5, γ_n = 88 (LAMMPS: damping force
//! m_eff γ_n v_n; `--restitution` sets another), Δt = 1e-4 (t_c/70), skin 0.2 d, with grains on
//! the LAMMPS half-step dashpot velocity so every code integrates the same scheme:
//! - `dilute`: the peers' standard granular gas, frictionless, simple-cubic start at spacing
//!   1.85 d (φ = 0.0827), T0 = 1; integration-dominated (0.3 neighbours per sphere).
//! - `shear`: dense frictional simple shear, φ = 0.55, µ_f = 0.5 (`--mu`), k_t = 2/7 k_n, γ̇ = 1
//!   (`--rate`; γ̇ t_c = 0.007, k/(ρ d³ γ̇²) = 5.2e4), contact-dominated. grains shears an fcc start for
//!   `--warmup-strain` (untimed); every code then starts from that state with empty contact
//!   histories, the peers in a box tilted by grains' image offset (`fix deform xy erate remap
//!   v`).
//! - `cohesive`: the dilute gas with a van der Waals well (Ha0 = 0.24, D/d0 = 1e4), timed beside
//!   the same gas without it on the same state; the peers run the gas without it (neither has a
//!   van der Waals well), and their decay is checked against grains' run without the well.
//!
//! For every thread/rank count it prints particle-steps per second, the peers' own timing
//! tables and a line `ratio: X` (grains over the better peer at the largest count), and checks
//! that the physics agrees within statistical error (dilute: the temperature decay over the
//! window; shear: the window means of the peculiar temperature, of the stress ratio µ = τ/P and
//! of the pressure), so speed is compared at equal physics. grains' stress comes from one more,
//! untimed run of the window with the per-pair diagnostics on (they cost time; the timed runs
//! go without).

use crate::cli::{BenchArgs, BenchScene, Peer};
use crate::cmd::sweep::block_mean;
use crate::peers::{lammps, liggghts, PeerResult, PeerScene, PeerShear};
use anyhow::Context;
use grains_core::effects::damping_ratio_from_restitution;
use grains_core::scene::bench::{self, BenchRun, DT, GAMMA_N, K_N, M_R, SKIN};
use grains_core::scene::Scene;
use grains_core::state::mass_weighted_temperature;
use grains_core::step::World;
use std::process::ExitCode;
use std::time::Instant;

/// A benchmark scene: grains' scene text and what the peers must reproduce.
struct Case {
    /// Shear rate γ̇ [1/s] (0 at rest).
    rate: f64,
    text: String,
    peer: PeerScene,
    /// Untimed grains steps whose end state every code starts from.
    warmup: u64,
    /// grains' scene with the van der Waals well, timed beside `text` (the cohesive scene).
    well: Option<String>,
}

/// LAMMPS' γ_n [1/s]: 88 unless `--restitution` asks for another ε, then 2 ζ sqrt(k/m_r) with
/// ζ of ch2 §5.1 (b_n = m_r γ_n).
fn gamma_n(a: &BenchArgs) -> anyhow::Result<f64> {
    match a.restitution {
        None => Ok(GAMMA_N),
        Some(e) if e > 0.0 && e < 1.0 => {
            Ok(2.0 * damping_ratio_from_restitution(e) * (K_N / M_R).sqrt())
        }
        Some(e) => anyhow::bail!("--restitution {e}: allowed 0 < restitution < 1"),
    }
}

/// The benchmark window of these arguments at LAMMPS' γ_n `gamma_n`.
fn run_of(a: &BenchArgs, gamma_n: f64) -> BenchRun {
    BenchRun {
        n_side: a.n_side,
        steps: a.steps,
        gamma_n,
        sort_every: a.sort_every,
    }
}

/// The peers' settings: the shared LSD constants with this box, window and shear.
fn peer_scene(
    box_l: f64,
    gamma_n: f64,
    steps: u64,
    sample_every: u64,
    shear: Option<PeerShear>,
) -> PeerScene {
    PeerScene {
        box_l,
        k_n: K_N,
        gamma_n,
        dt: DT,
        skin: SKIN,
        steps,
        sample_every,
        shear,
    }
}

fn dilute(a: &BenchArgs, gamma_n: f64) -> Case {
    Case {
        rate: 0.0,
        text: bench::dilute(&run_of(a, gamma_n), ""),
        peer: peer_scene(
            bench::dilute_box(a.n_side),
            gamma_n,
            a.steps,
            a.steps.max(1),
            None,
        ),
        warmup: 0,
        well: None,
    }
}

fn shear(a: &BenchArgs, gamma_n: f64) -> anyhow::Result<Case> {
    anyhow::ensure!(
        a.mu >= 0.0 && a.mu.is_finite(),
        "--mu {}: allowed mu >= 0",
        a.mu
    );
    // γ̇ Δt ≤ 1e-3 keeps the strain per step small beside the contact step (t_c/70).
    anyhow::ensure!(
        a.rate > 0.0 && a.rate <= 10.0,
        "--rate {}: allowed 0 < rate <= 10 (gamma_dot dt <= 1e-3)",
        a.rate
    );
    let rate = a.rate;
    // µ_f = 0: smooth spheres (no tangential law); the peers keep their history style at xmu 0.
    let text = bench::shear(&run_of(a, gamma_n), a.mu, rate);
    let box_l = bench::shear_box(a.n_side);
    Ok(Case {
        rate,
        text,
        peer: peer_scene(
            box_l,
            gamma_n,
            a.steps,
            (a.steps / 100).max(1),
            Some(PeerShear {
                rate,
                tilt: 0.0,
                boost: 0.5 * rate * box_l,
                mu: a.mu,
                k_t: 2.0 / 7.0 * K_N,
            }),
        ),
        warmup: (a.warmup_strain / (rate * DT)).round() as u64,
        well: None,
    })
}

fn build(text: &str) -> anyhow::Result<grains_core::scene::Built> {
    Scene::parse("bench.toml", text)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .build()
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// Puts the particles in a random order (a fixed seed: every code gets the same one).
fn scramble(p: &mut grains_core::state::Particles) {
    let perm = grains_core::rng::Rng::new(5).permutation(p.len());
    p.permute(&grains_core::permutation::Permutation::from_order(&perm));
}

/// Temperature per mass, Σ m |v' − ⟨v'⟩|² / (3 M), with v' the peculiar velocity when sheared.
fn temperature(w: &World) -> f64 {
    if !w.domain.is_sheared() {
        return w.particles.temperature();
    }
    let mut d = w.domain;
    d.set_time(w.time);
    let p = &w.particles;
    let vp: Vec<_> = p
        .pos
        .iter()
        .zip(&p.vel)
        .map(|(x, v)| d.peculiar(x, v))
        .collect();
    mass_weighted_temperature(&vp, &p.mass)
}

/// One code's timed run.
struct Row {
    label: String,
    cores: usize,
    secs: f64,
    /// Temperature samples from the start, every `sample_every` steps.
    t: Vec<f64>,
    /// Shear stress τ and pressure P at the same samples (empty if not measured).
    stress: Vec<(f64, f64)>,
}

/// τ = −P_xy and P = tr P/3 of grains over the window, every `sample_every` steps from step 0,
/// from one more run of the window with the per-pair diagnostics on (untimed).
fn grains_stress(text: &str, start: &World, s: &PeerScene) -> anyhow::Result<Vec<(f64, f64)>> {
    let mut b = build(text)?;
    b.world = start.clone();
    b.stepper.set_diagnostics(true);
    b.stepper.ensure_primed(&b.world);
    let mut out = Vec::new();
    let mut sample = |b: &grains_core::scene::Built| -> anyhow::Result<()> {
        let p = b
            .stepper
            .stress(&b.world)
            .ok_or_else(|| anyhow::anyhow!("the stress needs the per-pair diagnostics"))?
            .total();
        out.push((-p[0][1], (p[0][0] + p[1][1] + p[2][2]) / 3.0));
        Ok(())
    };
    sample(&b)?;
    for k in 1..=s.steps {
        b.stepper.step(&mut b.world, &mut ())?;
        if k % s.sample_every == 0 {
            sample(&b)?;
        }
    }
    Ok(out)
}

/// Runs the benchmark.
pub fn exec(a: BenchArgs) -> anyhow::Result<ExitCode> {
    let gamma_n = gamma_n(&a)?;
    let mut case = match a.scene {
        BenchScene::Dilute => dilute(&a, gamma_n),
        BenchScene::Shear => shear(&a, gamma_n)?,
        BenchScene::Cohesive => Case {
            well: Some(bench::dilute(&run_of(&a, gamma_n), bench::DILUTE_WELL)),
            ..dilute(&a, gamma_n)
        },
    };
    let mut built = build(&case.text)?;
    if case.warmup > 0 {
        let w = Instant::now();
        built.stepper.ensure_primed(&built.world);
        for _ in 0..case.warmup {
            built.stepper.step(&mut built.world, &mut ())?;
        }
        println!(
            "warm-up: {} steps (strain {:.2}) in {:.1} s, peculiar T {:.4} = {:.4} (gamma_dot d)^2",
            case.warmup,
            case.rate * DT * case.warmup as f64,
            w.elapsed().as_secs_f64(),
            temperature(&built.world),
            temperature(&built.world) / (case.rate * case.rate)
        );
    }
    let mut start = built.world.clone();
    if a.scramble {
        scramble(&mut start.particles);
    }
    if let Some(sh) = case.peer.shear.as_mut() {
        let mut d = start.domain;
        d.set_time(start.time);
        let l = d.lengths().x;
        sh.tilt = if d.offset() >= 0.5 * l {
            d.offset() - l
        } else {
            d.offset()
        };
    }
    let s = case.peer;
    let n = start.particles.len();
    let t0 = temperature(&start);
    println!(
        "scene {}: {n} spheres, box {:.3} d, phi {:.4}, LSD k_n {} gamma_n {:.4} (eps {:.4}), dt {} (t_c/{:.0}), skin {} d, {} steps{}",
        built.name,
        s.box_l,
        n as f64 * std::f64::consts::PI / 6.0 / s.box_l.powi(3),
        s.k_n,
        s.gamma_n,
        built.table.get("eps").unwrap_or(f64::NAN),
        s.dt,
        built.table.get("steps_per_contact").unwrap_or(f64::NAN),
        s.skin,
        s.steps,
        s.shear.map_or(String::new(), |sh| format!(
            ", shear rate {} (strain {:.2}), mu_f {}, k_t {:.4e}, start tilt {:.4}",
            sh.rate,
            sh.rate * s.dt * s.steps as f64,
            sh.mu,
            sh.k_t,
            sh.tilt
        ))
    );
    let mut rows: Vec<Row> = Vec::new();
    let mut well_rows: Vec<Row> = Vec::new();
    for &threads in &a.threads_list {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("building the thread pool")?;
        let first = threads == a.threads_list[0];
        rows.push(timed(
            &case.text, "grains", &start, &s, &pool, threads, first,
        )?);
        if let Some(text) = &case.well {
            let label = "grains + vdw_well";
            well_rows.push(timed(text, label, &start, &s, &pool, threads, first)?);
        }
    }
    let grains_rows = rows.len();
    let dir = a.work_dir.clone();
    let want = |p: Peer| a.peer == p || a.peer == Peer::Both;
    // Debian's LIGGGHTS 3.8.0 loses atoms in a tilted `fix deform` box (3,375 → 3,356 within
    // 300 steps of this scene) and then stalls, so the sheared scene runs beside LAMMPS only.
    const LIGGGHTS_SHEAR: &str = "LIGGGHTS 3.8.0 (Debian) loses atoms in the tilted fix-deform box that the sheared scene needs";
    if s.shear.is_some() && a.peer == Peer::Liggghts {
        anyhow::bail!("--peer liggghts with --scene shear: {LIGGGHTS_SHEAR}; use --peer lammps");
    }
    if s.shear.is_some() && a.peer == Peer::Both {
        println!("liggghts skipped: {LIGGGHTS_SHEAR}");
    }
    // Peers report T over 3N − 3 degrees of freedom; grains' temperature is per 3N.
    let dof = (3 * n - 3) as f64 / (3 * n) as f64;
    for &ranks in &a.threads_list {
        for (peer, code) in [
            (Peer::Lammps, &lammps::CODE),
            (Peer::Liggghts, &liggghts::CODE),
        ] {
            if !want(peer) || (peer == Peer::Liggghts && s.shear.is_some()) {
                continue;
            }
            let r: PeerResult = code.run(
                &dir.join(format!("{}-{ranks}", code.exe)),
                &s,
                &start.particles,
                ranks,
            )?;
            println!(
                "{}: {:.3} s, {:.3e} particle-steps/s\n{}",
                r.label,
                r.loop_seconds,
                n as f64 * s.steps as f64 / r.loop_seconds,
                r.breakdown.trim_end()
            );
            rows.push(Row {
                label: r.label,
                cores: ranks,
                secs: r.loop_seconds,
                t: r.t.iter().map(|t| t * dof).collect(),
                stress: r.stress,
            });
        }
    }
    println!(
        "\n{:<48} {:>6} {:>14} {:>10}",
        "code", "cores", "p-steps/s", "T_end/T0"
    );
    for r in rows.iter().chain(&well_rows) {
        println!(
            "{:<48} {:>6} {:>14.4e} {:>10.6}",
            r.label,
            r.cores,
            n as f64 * s.steps as f64 / r.secs,
            r.t.last().copied().unwrap_or(f64::NAN) / t0
        );
    }
    let ok = if s.shear.is_none() {
        decay_agrees(&rows, t0, n)
    } else {
        let ok_t = mean_agrees(&rows, s.sample_every);
        let g = Row {
            label: "grains (untimed run with diagnostics)".into(),
            cores: 1,
            secs: f64::NAN,
            t: Vec::new(),
            stress: grains_stress(&case.text, &start, &s)?,
        };
        ok_t & stress_agrees(&g, &rows[grains_rows..], case.rate)
    };
    let top = *a.threads_list.iter().max().unwrap_or(&1);
    let g = rows[..grains_rows]
        .iter()
        .find(|r| r.cores == top)
        .map(|r| r.secs);
    let best_peer = rows[grains_rows..]
        .iter()
        .filter(|r| r.cores == top)
        .map(|r| r.secs)
        .fold(f64::INFINITY, f64::min);
    let well = well_rows.iter().find(|r| r.cores == top).map(|r| r.secs);
    // The well's runs were timed beside grains' plain ones, one of each per thread count.
    for (r, p) in well_rows.iter().zip(&rows[..grains_rows]) {
        println!(
            "{:<48} decay 1 - T_end/T0 = {:.6e} (not checked: no peer has the well); cost of the well {:.3}x the step without it",
            r.label,
            1.0 - r.t.last().copied().unwrap_or(f64::NAN) / t0,
            r.secs / p.secs
        );
    }
    match (g, well, best_peer.is_finite()) {
        (Some(g), Some(w), true) => println!(
            "ratio: {:.3} (grains with the van der Waals well over the better peer without one, {top} cores; {:.3} without the well)",
            best_peer / w,
            best_peer / g
        ),
        (Some(g), None, true) => println!(
            "ratio: {:.3} (grains over the better peer, {top} cores)",
            best_peer / g
        ),
        _ => {}
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// One timed grains run of the window from `start` on a pool of `threads`, labelled `code`;
/// prints its figures and step shares, and its memory when `memory`.
fn timed(
    text: &str,
    code: &str,
    start: &World,
    s: &PeerScene,
    pool: &rayon::ThreadPool,
    threads: usize,
    memory: bool,
) -> anyhow::Result<Row> {
    let n = start.particles.len();
    let mut b = build(text)?;
    b.world = start.clone();
    let mut t = vec![temperature(&b.world)];
    let secs = pool.install(|| -> anyhow::Result<f64> {
        b.stepper.ensure_primed(&b.world);
        let w = Instant::now();
        // Between two samples nothing reads the state: the steps run in one call, which
        // carries each second half-kick into the next step's kick and drift.
        let mut done = 0;
        while done < s.steps {
            let k = (s.sample_every - done % s.sample_every).min(s.steps - done);
            b.stepper.steps(&mut b.world, k, &mut ())?;
            done += k;
            if done % s.sample_every == 0 {
                t.push(temperature(&b.world));
            }
        }
        Ok(w.elapsed().as_secs_f64())
    })?;
    let tm = b.stepper.timers();
    let share =
        |d: std::time::Duration| 100.0 * d.as_secs_f64() / tm.total().as_secs_f64().max(1e-12);
    println!(
        "{code}, {threads} thread(s): {:.3} s, {:.3e} particle-steps/s; kick+drift {:.1}% forces {:.1}% kick2 {:.1}% guard {:.1}% sort {:.1}%, {} list rebuilds, {} sorts into cell order, {} second half-kicks carried",
        secs,
        n as f64 * s.steps as f64 / secs,
        share(tm.kick_drift),
        share(tm.forces),
        share(tm.kick2),
        share(tm.guard),
        share(tm.sort),
        tm.rebuilds,
        tm.sorts,
        tm.carried
    );
    if memory {
        let (pb, sb) = (b.world.particles.heap_bytes(), b.stepper.heap_bytes());
        let kernel = b.stepper.kernel();
        let (kb, lb) = (kernel.heap_bytes(), kernel.list().heap_bytes());
        let per = |bytes: usize| bytes as f64 / n as f64;
        println!(
            "{code} memory: {:.1} bytes per particle (particles {:.0}, forces {:.0}, neighbour list {:.0}, contact history and pair scratch {:.0}; {:.2} listed pairs and {:.2} contacts per particle)",
            per(pb + sb),
            per(pb),
            per(sb - kb),
            per(lb),
            per(kb - lb),
            kernel.list().len() as f64 / n as f64,
            kernel.history(&b.world.particles).len() as f64 / n as f64,
        );
    }
    Ok(Row {
        label: format!("{code}, {threads} thread(s)"),
        cores: threads,
        secs,
        t,
        stress: Vec::new(),
    })
}

/// Dilute gas: the temperature decay over the window, 1 − T_end/T0, of every code within 3 σ of
/// grains' (σ = √(2/(3N)) per T, doubled for a difference); the codes start from the same state,
/// so they agree far closer when they integrate the same scheme.
fn decay_agrees(rows: &[Row], t0: f64, n: usize) -> bool {
    let decay = |r: &Row| 1.0 - r.t.last().copied().unwrap_or(f64::NAN) / t0;
    let d_ref = decay(&rows[0]);
    let sigma = 2.0 * (2.0 / (3.0 * n as f64)).sqrt();
    let mut ok = true;
    for r in rows {
        let d = decay(r);
        let agree = (d - d_ref).abs() <= 3.0 * sigma;
        println!(
            "{:<48} decay 1 - T_end/T0 = {d:.6e} ({:+.2e} from grains){}",
            r.label,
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
    ok
}

/// Dense shear: the window means of µ = τ/P and of P/(ρ d² γ̇²) (ρ of the unit sphere), samples
/// after the start with a 5-block standard error, of every peer that reports its pressure tensor
/// within 3 combined standard errors of grains'. ch4 V9 puts µ at ≈ 0.35 in the inertial regime
/// for µ_f ≥ 0.1; this is the same quantity from a trusted code on the same state.
fn stress_agrees(grains: &Row, peers: &[Row], rate: f64) -> bool {
    let rho = 1.0 / (std::f64::consts::PI / 6.0);
    let scale = rho * rate * rate;
    let stats = |r: &Row| {
        let mu: Vec<f64> = r.stress.iter().map(|(t, p)| t / p).collect();
        let p: Vec<f64> = r.stress.iter().map(|(_, p)| p / scale).collect();
        (block_mean(&mu, 1), block_mean(&p, 1))
    };
    let ((mu_g, se_mu_g), (p_g, se_p_g)) = stats(grains);
    println!(
        "{:<48} mu = tau/P {mu_g:.4} +- {se_mu_g:.4}, P/(rho d^2 gamma_dot^2) {p_g:.4} +- {se_p_g:.4}",
        grains.label
    );
    let mut ok = mu_g.is_finite() && p_g.is_finite();
    for r in peers.iter().filter(|r| !r.stress.is_empty()) {
        let ((mu, se_mu), (p, se_p)) = stats(r);
        let (mu_agrees, tol_mu) = within_3_se((mu, se_mu), (mu_g, se_mu_g));
        let (p_agrees, tol_p) = within_3_se((p, se_p), (p_g, se_p_g));
        let agree = mu_agrees && p_agrees;
        println!(
            "{:<48} mu = tau/P {mu:.4} +- {se_mu:.4} ({:+.4} from grains, 3 sigma {tol_mu:.4}), P/(rho d^2 gamma_dot^2) {p:.4} +- {se_p:.4} ({:+.4}, 3 sigma {tol_p:.4}){}",
            r.label,
            mu - mu_g,
            p - p_g,
            if agree { "" } else { "  DIFFERS" }
        );
        ok &= agree;
    }
    if peers.iter().all(|r| r.stress.is_empty()) {
        println!("stress: grains alone, no peer reported its pressure tensor to compare with");
        return ok;
    }
    println!(
        "stress {}: every peer's window mean mu and P within 3 combined standard errors of grains'",
        if ok { "agrees" } else { "differs" }
    );
    ok
}

/// Whether two means with their standard errors, (m, se), lie within 3 combined standard errors
/// of each other; also that tolerance.
fn within_3_se(a: (f64, f64), b: (f64, f64)) -> (bool, f64) {
    let tol = 3.0 * (a.1 * a.1 + b.1 * b.1).sqrt();
    ((a.0 - b.0).abs() <= tol, tol)
}

/// Dense shear: the chaotic trajectories part within a strain of order 0.1, so the window mean
/// of the peculiar temperature (samples after the start, 5-block standard error) of every code
/// must lie within 3 combined standard errors of grains'.
fn mean_agrees(rows: &[Row], every: u64) -> bool {
    let (m_ref, se_ref) = block_mean(&rows[0].t, 1);
    let mut ok = true;
    for r in rows {
        let (m, se) = block_mean(&r.t, 1);
        let (agree, tol) = within_3_se((m, se), (m_ref, se_ref));
        println!(
            "{:<48} window mean T {m:.5e} +- {se:.1e} ({} samples every {every} steps; {:+.2e} from grains, 3 sigma {tol:.1e}){}",
            r.label,
            r.t.len() - 1,
            m - m_ref,
            if agree { "" } else { "  DIFFERS" }
        );
        ok &= agree && m.is_finite();
    }
    println!(
        "physics {}: every window mean within 3 combined standard errors of grains'",
        if ok { "agrees" } else { "differs" }
    );
    ok
}
