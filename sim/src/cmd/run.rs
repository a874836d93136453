//! `grains run [SCENE]`: resolve a scene, publish it live on the bus while it runs, and report
//! energy, contacts and speed. Exit code says how the run ended.

use crate::cli::RunArgs;
use crate::runner::new_run_id;
use std::process::ExitCode;

/// Runs the scene.
pub fn exec(args: RunArgs) -> anyhow::Result<ExitCode> {
    let scene = match super::load_scene(args.scene.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let mut b = match scene.build() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let steps = args.steps.unwrap_or(b.steps);
    let every = args.every.unwrap_or(b.output_every).max(1);
    let run_id = args
        .publish
        .run_id
        .clone()
        .unwrap_or_else(|| new_run_id(&b.name));
    println!(
        "scene {} ({}), seed {}, {} particles, {} steps, kernel {}, run id {run_id}, bus {}",
        b.name,
        b.kind,
        b.seed,
        b.world.particles.len(),
        steps,
        b.stepper.kernel().name(),
        args.publish.bus.bus
    );
    if let Some(d) = &b.description {
        println!("{d}");
    }
    if b.equilibration_collisions > 0.0 {
        println!(
            "equilibrated elastically for {:.2} collisions per particle",
            b.equilibration_collisions
        );
    }
    print!("{}", b.table);
    crate::runner::publish_and_run(
        &mut b,
        &args.publish,
        run_id,
        scene.text.clone(),
        steps,
        every,
    )
}
