//! `grains resume CHECKPOINT`: rebuild the scene stored in a checkpoint, restore particles, the
//! forces of the last evaluation, every contact's history and, in gas-solid runs, the fluid's
//! state, and continue bit-identically.

use crate::cli::ResumeArgs;
use crate::runner::new_run_id;
use anyhow::Context;
use grains_core::scene::Scene;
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
    let mut cp = match checkpoint::decode(&msg.batch) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {}: {e}", args.from.display());
            return Ok(ExitCode::from(2));
        }
    };
    let path = format!("{} (scene stored in the checkpoint)", args.from.display());
    // The checkpoint's state replaces the scene's: no elastic pre-run.
    let mut b = match Scene::parse(&path, &cp.scene).and_then(|s| s.resolve()) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    b.world.particles = cp.particles.clone();
    b.world.step = cp.step;
    b.world.time = cp.time;
    // Sliding images sit where the clock puts them (ch4 §1.5).
    b.world.domain.set_time(cp.time);
    b.stepper
        .kernel_mut()
        .restore_history(&b.world.particles, &b.world.domain, &cp.history);
    b.stepper.set_forces(cp.force.clone(), cp.torque.clone());
    // A gas-solid run continues with its fluid exactly as it was; a checkpoint without the
    // fluid's state (or one for another grid) would silently restart it, so it is refused.
    match (b.stepper.fluid_mut(), cp.fluid.take()) {
        (None, None) => {}
        (Some(f), Some(state)) => {
            if let Err(e) = f.restore(&b.world.particles, state) {
                eprintln!("error: {}: {e}", args.from.display());
                return Ok(ExitCode::from(2));
            }
        }
        (Some(_), None) => {
            eprintln!(
                "error: {}: the scene has [effects.fluid] but the checkpoint holds no fluid state (written by an older grains); start the scene again",
                args.from.display()
            );
            return Ok(ExitCode::from(2));
        }
        (None, Some(_)) => {
            eprintln!(
                "error: {}: the checkpoint holds a fluid state but its scene has no [effects.fluid]",
                args.from.display()
            );
            return Ok(ExitCode::from(2));
        }
    }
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
    crate::runner::publish_and_run(
        &mut b,
        &args.publish,
        run_id,
        cp.scene.clone(),
        steps,
        every,
    )
}
