//! The run loop of `grains run` and `grains resume`: step the world, publish `run/start`, frames
//! at the scene's cadence, contact events, checkpoints and `run/end` through an [`Outlet`], stop
//! on Ctrl-C, on a guard, or when a lossless subscriber is lost.

use anyhow::Context;
use grains_core::scene::Built;
use grains_core::step::{ContactEvent, StepSink};
use grains_core::Vec3;
use grains_stream::bus::Outlet;
use grains_stream::schema::checkpoint::Checkpoint;
use grains_stream::schema::frame_hydro::FrameHydro;
use grains_stream::schema::frame_stress::{FrameEnergy, FrameStress};
use grains_stream::schema::run_end::{RunEnd, Status};
use grains_stream::schema::run_start::{Param, RunStart};
use grains_stream::schema::{checkpoint, contacts, fluid, log, particles, run_end, run_start};
use grains_stream::topic::streams;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Collects contact events between frames.
#[derive(Default)]
struct Events {
    on: bool,
    list: Vec<contacts::Event>,
    began: u64,
    /// Largest normal speed at the start of a contact [m/s], and its step.
    max_impact: (f64, u64),
    /// The same over the second half of the run (from step `late_from`).
    max_impact_late: f64,
    late_from: u64,
}

impl StepSink for Events {
    fn wants_contacts(&self) -> bool {
        self.on
    }
    fn contact(&mut self, step: u64, e: &ContactEvent) {
        self.began += e.began as u64;
        if e.began {
            let v = e.v_n.abs();
            if v > self.max_impact.0 {
                self.max_impact = (v, step);
            }
            if step >= self.late_from {
                self.max_impact_late = self.max_impact_late.max(v);
            }
        }
        self.list.push(contacts::Event {
            step,
            began: e.began,
            id_i: e.id_i,
            id_j: e.id_j,
            v_n: e.v_n,
        });
    }
}

/// What to do besides stepping.
pub struct RunOptions {
    /// Run id (topic segment).
    pub run_id: String,
    /// Scene text (for run/start and checkpoints).
    pub scene_text: String,
    /// Steps to take from the current state.
    pub steps: u64,
    /// Steps between frames.
    pub every: u64,
    /// Steps between checkpoints on the bus (0: only at the end).
    pub checkpoint_every: u64,
    /// Write the final checkpoint to this file.
    pub checkpoint_file: Option<PathBuf>,
    /// Set by Ctrl-C.
    pub stop: Arc<AtomicBool>,
    /// Print a table row at every frame.
    pub print: bool,
}

fn params(b: &Built) -> Vec<Param> {
    b.table.rows.iter().map(Param::from).collect()
}

fn checkpoint_of(b: &Built, o: &RunOptions) -> Checkpoint {
    let f = b.stepper.forces();
    Checkpoint {
        scene: o.scene_text.clone(),
        run_id: o.run_id.clone(),
        step: b.world.step,
        time: b.world.time,
        particles: b.world.particles.clone(),
        force: f.force.clone(),
        torque: f.torque.clone(),
        history: b.stepper.kernel().history(&b.world.particles),
        fluid: b.stepper.fluid().map(|f| f.state()),
    }
}

/// Runs `b` for `o.steps` steps, publishing on `out`. Returns the final status.
pub fn run(b: &mut Built, out: &mut Outlet<'_>, o: &RunOptions) -> anyhow::Result<Status> {
    let wall = Instant::now();
    let start = RunStart {
        run_id: o.run_id.clone(),
        name: b.name.clone(),
        kind: b.kind.clone(),
        scene: o.scene_text.clone(),
        seed: b.seed,
        code_version: env!("CARGO_PKG_VERSION").into(),
        n_particles: b.world.particles.len() as u64,
        box_l: b.world.domain.lengths().into(),
        dt: b.stepper.dt,
        dt_limited_by: b.timestep.limited_by.into(),
        steps: o.steps,
        output_every: o.every,
        params: params(b),
        warnings: b.table.warnings.clone(),
    };
    let (step0, time0) = (b.world.step, b.world.time);
    out.send(
        streams::RUN_START,
        step0,
        time0,
        &run_start::encode(&start)?,
    )?;
    let lines: Vec<(String, String)> = b
        .table
        .warnings
        .iter()
        .map(|w| ("warn".to_string(), w.clone()))
        .collect();
    if !lines.is_empty() {
        out.send(streams::LOG, step0, time0, &log::encode(&lines)?)?;
    }
    b.stepper.ensure_primed(&b.world);
    let e0 = b.stepper.energy(&b.world);
    // Tangential spring energy at the start: frictional dissipation is the tangential work
    // minus what the springs hold now beyond it.
    let tangential0 = b
        .stepper
        .kernel()
        .energy(&b.world.particles, &b.world.domain)
        .tangential;
    let t0 = b.world.particles.temperature();
    out.send(
        streams::PARTICLES,
        step0,
        time0,
        &frame_batch(b, tangential0)?,
    )?;
    if let Some(batch) = fluid_batch(b)? {
        out.send(streams::FLUID, step0, time0, &batch)?;
    }

    let mut sink = Events {
        on: true,
        late_from: step0 + o.steps / 2,
        ..Default::default()
    };
    let bar = if crate::cmd::interactive() {
        let pb = ProgressBar::new(o.steps);
        pb.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} steps {per_sec} eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    } else {
        ProgressBar::hidden()
    };
    if o.print {
        println!(
            "{:>10} {:>12} {:>12} {:>14} {:>14} {:>9}",
            "step", "time", "T/T0", "E_kin", "E_pair", "contacts"
        );
    }
    let mut status = Status::Completed;
    let mut message = String::new();
    // A lossless subscriber (the recorder) that goes away ends the run: it must not run on
    // unrecorded.
    let mut lossless = out.lossless_subscribers(streams::PARTICLES);
    // The steps up to the next frame, checkpoint or end run in one call: nothing reads the
    // state between them (the stepper then carries each second half-kick into the next step).
    // At most 256 at a time, so that an interrupt and the progress bar are seen promptly.
    let due = |k: u64, every: u64| k.checked_div(every).map_or(u64::MAX, |m| (m + 1) * every);
    let mut k = 0;
    while k < o.steps {
        if o.stop.load(Ordering::Relaxed) {
            status = Status::Interrupted;
            message = format!("interrupted at step {}", b.world.step);
            break;
        }
        let until = due(k, o.every)
            .min(due(k, o.checkpoint_every))
            .min(k + 256)
            .min(o.steps);
        let n = until - k;
        k = until;
        match b.stepper.steps(&mut b.world, n, &mut sink) {
            Ok(r) => {
                if k % o.every == 0 || k == o.steps {
                    let (w, step, time) = (&b.world, b.world.step, b.world.time);
                    let fluid_due = (k / o.every).is_multiple_of(b.fluid_every.max(1));
                    if let Err(e) =
                        publish_frame(out, b, &mut sink, step, time, tangential0, fluid_due)
                    {
                        status = Status::Failed;
                        message = format!("publishing failed at step {step}: {e:#}");
                        break;
                    }
                    let now = out.lossless_subscribers(streams::PARTICLES);
                    if now < lossless {
                        status = Status::Failed;
                        message = format!("a lossless subscriber (recorder) went away at step {step}; stopping rather than run unrecorded");
                        tracing::error!("{message}");
                        break;
                    }
                    lossless = lossless.max(now);
                    if o.print {
                        let p = &w.particles;
                        let ek = p.kinetic_translational() + p.kinetic_rotational();
                        let ep = b.stepper.kernel().energy(p, &w.domain).total();
                        let t = p.temperature();
                        bar.suspend(|| {
                            println!(
                                "{:>10} {:>12.5e} {:>12.6} {:>14.6e} {:>14.6e} {:>9}",
                                step,
                                time,
                                if t0 > 0.0 { t / t0 } else { t },
                                ek,
                                ep,
                                r.pairs.contacts
                            )
                        });
                    }
                }
                if o.checkpoint_every > 0 && k % o.checkpoint_every == 0 && k != o.steps {
                    out.send(
                        streams::CHECKPOINT,
                        b.world.step,
                        b.world.time,
                        &checkpoint::encode(checkpoint_of(b, o))?,
                    )?;
                }
            }
            Err(e) => {
                status = Status::Unstable;
                message = e.to_string();
                tracing::error!("{message}");
                break;
            }
        }
        bar.inc(n);
    }
    bar.finish_and_clear();
    let cp_batch = checkpoint::encode(checkpoint_of(b, o))?;
    if let Err(e) = out.send(streams::CHECKPOINT, b.world.step, b.world.time, &cp_batch) {
        status = Status::Failed;
        message = format!("final checkpoint not published: {e}");
    }
    if let Some(path) = &o.checkpoint_file {
        let header = grains_stream::header::Header {
            run_id: o.run_id.clone(),
            stream: streams::CHECKPOINT.into(),
            seq: 0,
            step: b.world.step,
            time: b.world.time,
            wall_time: grains_stream::header::wall_clock(),
        };
        let bytes = grains_stream::bus::encode_message(&header, &cp_batch)?;
        std::fs::write(path, bytes)
            .with_context(|| format!("writing checkpoint {}", path.display()))?;
    }
    let secs = wall.elapsed().as_secs_f64();
    let end = RunEnd {
        status,
        message: message.clone(),
        steps: b.world.step - step0,
        wall_seconds: secs,
        counts: out.counts(),
    };
    out.send(
        streams::RUN_END,
        b.world.step,
        b.world.time,
        &run_end::encode(&end)?,
    )?;

    // Shared-memory samples live in this process: stay until lossless subscribers (the recorder)
    // have taken everything and left, so nothing they were promised is lost when we exit.
    let t_wait = Instant::now();
    while out.lossless_subscribers(streams::RUN_END) > 0
        && t_wait.elapsed() < Duration::from_secs(120)
    {
        out.refresh();
        std::thread::sleep(Duration::from_millis(10));
    }
    // Lossy subscribers that keep up get a moment to take run/end before its memory goes.
    if out.subscribers(streams::RUN_END) > 0 {
        std::thread::sleep(Duration::from_millis(500));
    }
    let n = b.world.particles.len() as f64;
    let e1 = b.stepper.energy(&b.world);
    let tm = b.stepper.timers();
    println!(
        "run {} {}{}",
        o.run_id,
        status.name(),
        if message.is_empty() {
            String::new()
        } else {
            format!(": {message}")
        }
    );
    if let Some(w) = impact_warning(&b.table, sink.max_impact.0) {
        // A start-up transient (a melting lattice) is told apart from the flow itself.
        let late = impact_warning(&b.table, sink.max_impact_late).map_or(
            "the second half of the run stayed within it".to_string(),
            |_| {
                format!(
                    "in the second half of the run up to {:.3e} m/s",
                    sink.max_impact_late
                )
            },
        );
        println!(
            "warning: {w} (fastest at step {}; {late})",
            sink.max_impact.1
        );
    }
    println!(
        "energy E/E0 = {:.6}, collisions per particle {:.3}",
        e1 / e0,
        2.0 * sink.began as f64 / n
    );
    let share = |d: Duration| 100.0 * d.as_secs_f64() / tm.total().as_secs_f64().max(1e-12);
    println!(
        "wall {secs:.3} s, {:.3e} particle-steps/s, {} list rebuilds, {} sorts into cell order; stage shares: kick+drift {:.1}% forces {:.1}% kick2 {:.1}% guard+events {:.1}% sort {:.1}%",
        n * (b.world.step - step0) as f64 / secs.max(1e-12),
        tm.rebuilds,
        tm.sorts,
        share(tm.kick_drift),
        share(tm.forces),
        share(tm.kick2),
        share(tm.guard),
        share(tm.sort)
    );
    for (s, c) in out.counts() {
        tracing::debug!(stream = %s, messages = c, "published");
    }
    Ok(status)
}

/// Streams a run publishes besides the fixed ones: `frame/fluid` when the scene has a fluid.
pub fn extra_streams(b: &Built) -> Vec<&'static str> {
    if b.stepper.fluid().is_some() {
        vec![streams::FLUID]
    } else {
        Vec::new()
    }
}

/// The fluid's state and exchanges of the current step (None without a fluid).
fn frame_hydro(b: &Built) -> Option<FrameHydro> {
    let f = b.stepper.fluid()?;
    let c = f.counters();
    let drag: Vec3 = f.drag().iter().sum();
    Some(FrameHydro {
        mean_u: f.mean_velocity().into(),
        energy: f.energy(),
        momentum: (f.momentum() + f.pending_momentum()).into(),
        drag: drag.into(),
        drive: f.acceleration().into(),
        drag_on_particles: c.drag_on_particles,
        drag_on_fluid: c.drag_on_fluid,
        viscous: c.viscous,
        drive_on_particles: c.drive_on_particles,
        drive_on_fluid: c.drive_on_fluid,
        fluid_steps: c.fluid_steps as f64,
        pair_energy: b
            .stepper
            .kernel()
            .energy(&b.world.particles, &b.world.domain)
            .total(),
    })
}

/// The `frame/fluid` batch: the grid velocity as f32.
fn fluid_batch(b: &Built) -> anyhow::Result<Option<arrow::array::RecordBatch>> {
    let Some(f) = b.stepper.fluid() else {
        return Ok(None);
    };
    let n = f.fluid().n();
    let h = f.fluid().l / n as f64;
    let u = f.velocity();
    let frame = fluid::FluidFrame {
        n: [n; 3],
        spacing: [h; 3],
        u: std::array::from_fn(|a| u[a].iter().map(|&x| x as f32).collect()),
    };
    Ok(Some(fluid::encode(&frame)?))
}

/// The `frame/particles` batch of the current state: the per-kind forces and the contact list
/// when the run publishes them, and the step's stress and energies when the scene asked.
fn frame_batch(b: &Built, tangential0: f64) -> anyhow::Result<arrow::array::RecordBatch> {
    let forces = b
        .forces
        .then(|| b.stepper.forces().by_kind.as_ref())
        .flatten();
    let pairs = b.contacts.then(|| b.stepper.pair_forces()).flatten();
    Ok(particles::encode_with(
        &b.world.particles,
        forces,
        pairs.as_deref(),
        frame_stress(b, tangential0).as_ref(),
        frame_hydro(b).as_ref(),
    )?)
}

/// The step's stress and energies of the current state (None unless the scene asked).
fn frame_stress(b: &Built, tangential0: f64) -> Option<FrameStress> {
    let stress = b.stepper.stress(&b.world)?;
    let c = b.stepper.counters()?;
    let w = &b.world;
    let p = &w.particles;
    let e = b.stepper.kernel().energy(p, &w.domain);
    let kinetic_peculiar = w.domain.kinetic_peculiar(p) + p.kinetic_rotational();
    Some(FrameStress {
        stress,
        energy: FrameEnergy {
            kinetic_peculiar,
            elastic: e.elastic,
            cohesive: e.cohesive,
            tangential: e.tangential,
            shear_work: c.shear_work,
            dashpot: c.dashpot,
            friction: -c.tangential_work - (e.tangential - tangential0),
            heating: c.heating,
        },
        impulse: c.stress_impulse,
    })
}

fn publish_frame(
    out: &mut Outlet<'_>,
    b: &Built,
    sink: &mut Events,
    step: u64,
    time: f64,
    tangential0: f64,
    fluid_due: bool,
) -> anyhow::Result<()> {
    out.send(
        streams::CONTACTS,
        step,
        time,
        &contacts::encode(&sink.list)?,
    )?;
    sink.list.clear();
    out.send(
        streams::PARTICLES,
        step,
        time,
        &frame_batch(b, tangential0)?,
    )?;
    if fluid_due {
        if let Some(batch) = fluid_batch(b)? {
            out.send(streams::FLUID, step, time, &batch)?;
        }
    }
    Ok(())
}

/// Installs the Ctrl-C / SIGTERM handler and returns its flag.
pub fn stop_flag() -> Arc<AtomicBool> {
    let f = Arc::new(AtomicBool::new(false));
    let g = f.clone();
    if let Err(e) = ctrlc::set_handler(move || g.store(true, Ordering::Relaxed)) {
        tracing::warn!("no Ctrl-C handler: {e}");
    }
    f
}

/// The check after a run that its impacts stayed within the speed the time step was resolved
/// for (ch2 §5.8: the well step is t̃_a,fit d0/(n |v_f|max), so a faster free approach crosses
/// the well in proportionally fewer steps). `v_c` is the largest normal speed at the start of a
/// contact; its free speed follows from v_c² = v_f² + (v_c,max² − v_f,max²) (ch2 eq. 2.4).
/// None without a well, or when every impact was within v_c,max.
pub fn impact_warning(table: &grains_core::scene::ResolvedTable, v_c: f64) -> Option<String> {
    let (vf_max, vc_max) = (table.get("v_f_max")?, table.get("v_c_max")?);
    let steps = table.get("steps_per_well")?;
    if v_c.is_nan() || v_c <= vc_max {
        return None;
    }
    let vf = (v_c * v_c - (vc_max * vc_max - vf_max * vf_max))
        .max(0.0)
        .sqrt();
    Some(format!(
        "impacts reached {v_c:.3e} m/s at contact (free approach {vf:.3e} m/s, {:.2} x the v_f_max = {vf_max:.3e} m/s the time step was set for, ch2 §5.8): the fastest crossed the well in about {:.0} steps instead of {steps:.0}; set [reference] max_speed = {vf:.2e} to resolve them",
        vf / vf_max,
        steps * vf_max / vf.max(vf_max)
    ))
}

/// A run id from the scene name, the time and the process id.
pub fn new_run_id(name: &str) -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    // Runs started in the same second by one process (a sweep's `--jobs`) differ by a count.
    static STARTED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    match STARTED.fetch_add(1, Ordering::Relaxed) {
        0 => format!("{clean}-{secs}-{}", std::process::id()),
        k => format!("{clean}-{secs}-{}-{k}", std::process::id()),
    }
}

/// Opens the bus, starts the requested children, runs, and lets the children end: the common
/// tail of `grains run` and `grains resume`. The exit code says how the run ended.
pub fn publish_and_run(
    b: &mut Built,
    publish: &crate::cli::PublishArgs,
    run_id: String,
    scene_text: String,
    steps: u64,
    every: u64,
) -> anyhow::Result<std::process::ExitCode> {
    if publish.forces || crate::cmd::children::analyzers_need_forces(&publish.analyze)? {
        b.publish_forces();
    }
    let bus = publish.bus.open(grains_stream::args::Role::Publisher)?;
    let mut out = Outlet::new(&*bus, &run_id);
    out.declare_run_streams(&crate::runner::extra_streams(b))?;
    let mut kids = match crate::cmd::children::launch(publish, &run_id, &mut out) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e:#}");
            return Ok(std::process::ExitCode::from(2));
        }
    };
    let opts = RunOptions {
        run_id,
        scene_text,
        steps,
        every,
        checkpoint_every: publish.checkpoint_every,
        checkpoint_file: publish.checkpoint.clone(),
        stop: stop_flag(),
        print: true,
    };
    let status = run(b, &mut out, &opts)?;
    kids.finish();
    Ok(std::process::ExitCode::from(status.exit_code()))
}

#[cfg(test)]
mod tests {
    use super::impact_warning;
    use grains_core::effects::Resolved;
    use grains_core::scene::ResolvedTable;

    #[test]
    fn impacts_beyond_the_resolved_speed_are_reported() {
        // v_f,max = 2, v_c,max = sqrt(4 + 5) = 3: a contact at 5 m/s came from a free approach of
        // sqrt(25 - 5) = 4.47 m/s, so the well was crossed in 100 * 2 / 4.47 = 45 steps.
        let rows = [
            ("v_f_max", 2.0),
            ("v_c_max", 3.0),
            ("steps_per_well", 100.0),
        ]
        .map(|(n, v)| Resolved::new(n, v, "m/s", "ch2 §5.8"))
        .to_vec();
        let t = ResolvedTable {
            rows: rows.clone(),
            warnings: Vec::new(),
        };
        assert_eq!(impact_warning(&t, 2.9), None);
        let w = impact_warning(&t, 5.0).unwrap();
        assert!(w.contains("4.472e0") && w.contains("about 45 steps"), "{w}");
        let dry = ResolvedTable {
            rows: rows[..2].to_vec(),
            warnings: Vec::new(),
        };
        assert_eq!(
            impact_warning(&dry, 5.0),
            None,
            "no well, nothing to resolve"
        );
    }
}
