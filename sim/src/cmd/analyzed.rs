//! One scene run on the bus with `grains-analyze` attached (lossless, so no frame is skipped,
//! and `--no-publish`: the tables go to Arrow IPC files only), as `grains validate` and
//! `grains sweep` use it: the same path a user's run and analyzer take. Also the reader of the
//! tables the analyzers wrote.

use crate::cli::AnalyzedArgs;
use crate::cmd::children::{sibling, wait_subscribed};
use crate::runner::{new_run_id, run, RunOptions};
use anyhow::Context;
use arrow::array::{Array, Float64Array, UInt64Array, UInt8Array};
use arrow::ipc::reader::FileReader;
use grains_core::scene::Scene;
use grains_stream::args::Role;
use grains_stream::bus::Outlet;
use grains_stream::schema::run_end::Status;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How a scene is run for analysis.
pub struct AnalyzedRun<'a> {
    /// Bus, frame cadence and subscription timeout.
    pub args: &'a AnalyzedArgs,
    /// Analyzers, comma-separated.
    pub analyzers: &'a str,
    /// Further `grains-analyze` options (e.g. `--contact-tol 1e-4`).
    pub options: &'a [String],
    /// Where `grains-analyze --out` writes (`<tables>/<run_id>/analysis_<name>.arrow`).
    pub tables: &'a Path,
    /// Ctrl-C flag.
    pub stop: Arc<AtomicBool>,
}

impl AnalyzedRun<'_> {
    /// Runs `scene`, printing its summary first; returns (scene name, run id, status).
    pub fn run(&self, scene: &Scene) -> anyhow::Result<(String, String, Status)> {
        let mut b = scene.build().map_err(|e| anyhow::anyhow!("{e}"))?;
        let run_id = new_run_id(&b.name);
        println!(
            "\n== {} ({} particles, {} steps, dt {:.4e} s limited by {}), run {run_id}",
            b.name,
            b.world.particles.len(),
            b.steps,
            b.stepper.dt,
            b.timestep.limited_by
        );
        if let Some(d) = &b.description {
            println!("   {d}");
        }
        for w in &b.table.warnings {
            println!("   warning: {w}");
        }
        let bus = self.args.bus.open(Role::Publisher)?;
        let mut out = Outlet::new(&*bus, &run_id);
        out.declare_run_streams(&crate::runner::extra_streams(&b))?;
        let mut cmd = Command::new(sibling("grains-analyze")?);
        cmd.args([
            self.analyzers,
            "--run",
            &run_id,
            "--lossless",
            "--no-publish",
            "--out",
        ])
        .arg(self.tables)
        .args(self.options)
        .args(self.args.bus.to_args(Role::Consumer))
        .stdout(std::process::Stdio::null());
        let child = cmd.spawn().context("starting grains-analyze")?;
        let mut kids = wait_subscribed(
            vec![("grains-analyze".into(), child)],
            1,
            &mut out,
            self.args.wait_timeout,
        )?;
        let opts = RunOptions {
            run_id: run_id.clone(),
            scene_text: scene.text.clone(),
            steps: b.steps,
            every: self.args.every.unwrap_or(b.output_every).max(1),
            checkpoint_every: 0,
            checkpoint_file: None,
            stop: self.stop.clone(),
            print: false,
        };
        let status = run(&mut b, &mut out, &opts)?;
        kids.finish();
        Ok((b.name, run_id, status))
    }
}

/// Numeric columns (float, unsigned, flag) of an Arrow IPC file written by `grains-analyze --out`.
pub fn read_columns(path: &Path) -> anyhow::Result<HashMap<String, Vec<f64>>> {
    let f = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let r = FileReader::try_new(f, None).with_context(|| format!("reading {}", path.display()))?;
    let mut cols: HashMap<String, Vec<f64>> = HashMap::new();
    for b in r {
        let b = b.with_context(|| format!("reading {}", path.display()))?;
        for (k, field) in b.schema().fields().iter().enumerate() {
            let col = b.column(k);
            let v: Vec<f64> = if let Some(a) = col.as_any().downcast_ref::<Float64Array>() {
                a.values().to_vec()
            } else if let Some(a) = col.as_any().downcast_ref::<UInt64Array>() {
                a.values().iter().map(|&x| x as f64).collect()
            } else if let Some(a) = col.as_any().downcast_ref::<UInt8Array>() {
                a.values().iter().map(|&x| f64::from(x)).collect()
            } else {
                continue;
            };
            cols.entry(field.name().clone()).or_default().extend(v);
        }
    }
    Ok(cols)
}
