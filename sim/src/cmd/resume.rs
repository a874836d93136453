//! `grains resume CHECKPOINT`: rebuild the scene stored in a checkpoint, restore particles, the
//! forces of the last evaluation and every contact's history, and continue bit-identically.

use crate::cli::ResumeArgs;
use crate::runner::{new_run_id, run, stop_flag, RunOptions};
use anyhow::Context;
use grains_core::scene::Scene;
use grains_stream::args::Role;
use grains_stream::bus::Outlet;
use grains_stream::schema::checkpoint;
use std::process::ExitCode;

/// Resumes a run.
pub fn exec(args: ResumeArgs) -> anyhow::Result<ExitCode> {
    let bytes =
        std::fs::read(&args.from).with_context(|| format!("reading {}", args.from.display()))?;
    let msg = match grains_stream::codec::decode(&bytes) {
        Ok(m) => m,
        Err(e) => {
            eprintln!(
                "error: {}: not a grains checkpoint: {e}",
                args.from.display()
            );
            return Ok(ExitCode::from(2));
        }
    };
    let cp = match checkpoint::decode(&msg.batch) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {}: {e}", args.from.display());
            return Ok(ExitCode::from(2));
        }
    };
    let path = format!("{} (scene stored in the checkpoint)", args.from.display());
    let mut b = match Scene::parse(&path, &cp.scene).and_then(|s| s.build()) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    b.world.particles = cp.particles.clone();
    b.world.step = cp.step;
    b.world.time = cp.time;
    b.stepper
        .kernel_mut()
        .restore_history(&b.world.particles, &b.world.domain, &cp.history);
    b.stepper.set_forces(cp.force.clone(), cp.torque.clone());
    let steps = args.steps.unwrap_or(b.steps.saturating_sub(cp.step));
    let every = args.every.unwrap_or(b.output_every).max(1);
    let run_id = args
        .publish
        .run_id
        .clone()
        .unwrap_or_else(|| new_run_id(&format!("{}-resumed", b.name)));
    println!(
        "resuming {} from step {} (t = {:e} s) for {steps} steps, run id {run_id}",
        cp.run_id, cp.step, cp.time
    );
    let bus = args.publish.bus.open(Role::Publisher)?;
    let mut out = Outlet::new(&*bus, &run_id);
    out.declare_run_streams()?;
    let mut kids = match super::children::launch(&args.publish, &run_id, &mut out) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let opts = RunOptions {
        run_id,
        scene_text: cp.scene.clone(),
        steps,
        every,
        checkpoint_every: args.publish.checkpoint_every,
        checkpoint_file: args.publish.checkpoint.clone(),
        stop: stop_flag(),
        print: true,
    };
    let status = run(&mut b, &mut out, &opts)?;
    kids.finish();
    Ok(ExitCode::from(status.exit_code()))
}
