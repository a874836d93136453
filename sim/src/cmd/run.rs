//! `grains run [SCENE]`: resolve a scene, run it, report energy, contacts and speed.
//! Publishing frames on the bus, recording and viewing attach here (the stream issue).

use crate::cli::RunArgs;
use indicatif::{ProgressBar, ProgressStyle};
use std::process::ExitCode;
use std::time::Instant;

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
    println!(
        "scene {} ({}), seed {}, {} particles, {} steps, kernel {}",
        b.name,
        b.kind,
        b.seed,
        b.world.particles.len(),
        steps,
        b.stepper.kernel().name()
    );
    if b.equilibration_collisions > 0.0 {
        println!(
            "equilibrated elastically for {:.2} collisions per particle",
            b.equilibration_collisions
        );
    }
    print!("{}", b.table);
    b.stepper.prime(&b.world);
    let e0 = b.stepper.energy(&b.world);
    let t0 = b.world.particles.temperature();
    println!(
        "{:>10} {:>12} {:>12} {:>14} {:>14} {:>9}",
        "step", "time", "T/T0", "E_kin", "E_pair", "contacts"
    );
    let bar = if super::interactive() {
        let pb = ProgressBar::new(steps);
        pb.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} steps {per_sec} eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    } else {
        ProgressBar::hidden()
    };
    let wall = Instant::now();
    let mut began = 0u64;
    for k in 1..=steps {
        match b.stepper.step(&mut b.world, &mut ()) {
            Ok(r) => {
                began += r.pairs.began as u64;
                if k % every == 0 || k == steps {
                    let p = &b.world.particles;
                    let ek = p.kinetic_translational() + p.kinetic_rotational();
                    let ep = b.stepper.kernel().energy(p, &b.world.domain).total();
                    let t = p.temperature();
                    bar.suspend(|| {
                        println!(
                            "{:>10} {:>12.5e} {:>12.6} {:>14.6e} {:>14.6e} {:>9}",
                            b.world.step,
                            b.world.time,
                            if t0 > 0.0 { t / t0 } else { t },
                            ek,
                            ep,
                            r.pairs.contacts
                        )
                    });
                }
            }
            Err(e) => {
                bar.finish_and_clear();
                eprintln!("error: {e}");
                return Ok(ExitCode::from(3));
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let secs = wall.elapsed().as_secs_f64();
    let n = b.world.particles.len() as f64;
    let e1 = b.stepper.energy(&b.world);
    let tm = b.stepper.timers();
    println!(
        "energy E/E0 = {:.6}, collisions per particle {:.3}",
        e1 / e0,
        2.0 * began as f64 / n
    );
    println!(
        "wall {secs:.3} s, {:.3e} particle-steps/s, {} list rebuilds; stage shares: kick {:.1}% drift {:.1}% forces {:.1}% kick2 {:.1}% guard {:.1}%",
        n * steps as f64 / secs,
        tm.rebuilds,
        share(tm.kick, tm),
        share(tm.drift, tm),
        share(tm.forces, tm),
        share(tm.kick2, tm),
        share(tm.guard, tm)
    );
    Ok(ExitCode::SUCCESS)
}

fn share(d: std::time::Duration, t: &grains_core::step::StageTimers) -> f64 {
    100.0 * d.as_secs_f64() / t.total().as_secs_f64().max(1e-12)
}
