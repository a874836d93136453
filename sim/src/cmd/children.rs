//! Child processes started by `grains run --analyze/--record/--view` on the same bus. They are
//! separate binaries found next to `grains`; the run waits until they subscribe before the first
//! frame and lets them end on `run/end`.

use crate::cli::PublishArgs;
use anyhow::{bail, Context};
use grains_stream::args::Role;
use grains_stream::bus::Outlet;
use grains_stream::topic::streams;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// The started children.
pub struct Children(Vec<(String, Child)>);

/// A grains binary installed next to `grains`.
pub fn sibling(name: &str) -> anyhow::Result<std::path::PathBuf> {
    let exe = std::env::current_exe().context("locating the grains executable")?;
    let p = exe.with_file_name(name);
    if !p.exists() {
        bail!("{name} is not installed next to {} (build it with `cargo build --release --workspace`)", exe.display());
    }
    Ok(p)
}

/// Whether any of the analyzers `names` needs per-kind forces in the frames (asked of
/// `grains-analyze --needs`, so the launcher knows no analyzer by name).
pub fn analyzers_need_forces(names: &[String]) -> anyhow::Result<bool> {
    if names.is_empty() {
        return Ok(false);
    }
    let out = Command::new(sibling("grains-analyze")?)
        .arg(names.join(","))
        .arg("--needs")
        .output()
        .context("asking grains-analyze what its analyzers need")?;
    if !out.status.success() {
        bail!(
            "grains-analyze {}: {}",
            names.join(","),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .any(|w| w == "forces"))
}

/// Starts the requested children and waits for them (and for `--wait-subscribers`) to subscribe.
pub fn launch(a: &PublishArgs, run_id: &str, out: &mut Outlet<'_>) -> anyhow::Result<Children> {
    let mut kids = Vec::new();
    let bus = a.bus.to_args(Role::Consumer);
    for name in &a.analyze {
        let c = Command::new(sibling("grains-analyze")?)
            .arg(name)
            .args(["--run", run_id])
            .args(&bus)
            .spawn()?;
        kids.push((format!("grains-analyze {name}"), c));
    }
    if let Some(dir) = &a.record {
        let c = Command::new(sibling("grains-record")?)
            .args(["--run", run_id, "--dir"])
            .arg(dir)
            .args(&bus)
            .spawn()?;
        kids.push(("grains-record".to_string(), c));
    }
    let sink: Option<Vec<std::ffi::OsString>> = match (&a.view_save, &a.view_connect) {
        (Some(f), _) => Some(vec!["--save".into(), f.into()]),
        (None, Some(url)) => Some(vec!["--connect".into(), url.into()]),
        (None, None) => a.view.then(|| vec!["--spawn".into()]),
    };
    if let Some(sink) = sink {
        let c = Command::new(sibling("grains-view")?)
            .args(["--run", run_id])
            .args(sink)
            .args(&bus)
            .spawn()?;
        kids.push(("grains-view".to_string(), c));
    }
    let want = a.wait_subscribers.max(kids.len());
    wait_subscribed(kids, want, out, a.wait_timeout)
}

/// Waits until `want` subscribers are on the run's frames and `run/end`; fails when a child
/// exits first or after `timeout` seconds.
pub fn wait_subscribed(
    mut kids: Vec<(String, Child)>,
    want: usize,
    out: &mut Outlet<'_>,
    timeout: f64,
) -> anyhow::Result<Children> {
    let t0 = Instant::now();
    while want > 0
        && !out.wait_for_subscribers(
            &[streams::PARTICLES, streams::RUN_END],
            want,
            Duration::from_millis(100),
        )?
    {
        for (name, c) in &mut kids {
            if let Ok(Some(s)) = c.try_wait() {
                bail!("{name} exited ({s}) before subscribing");
            }
        }
        if t0.elapsed().as_secs_f64() > timeout {
            for (_, c) in &mut kids {
                let _ = c.kill();
            }
            bail!("fewer than {want} subscribers on frame/particles after {timeout} s");
        }
    }
    Ok(Children(kids))
}

impl Children {
    /// Waits up to 30 s for the children to end after `run/end`, then stops the rest.
    pub fn finish(&mut self) {
        let t0 = Instant::now();
        for (name, c) in &mut self.0 {
            loop {
                match c.try_wait() {
                    Ok(Some(s)) => {
                        if !s.success() {
                            tracing::warn!("{name} exited with {s}");
                        }
                        break;
                    }
                    Ok(None) if t0.elapsed() < Duration::from_secs(30) => {
                        std::thread::sleep(Duration::from_millis(20))
                    }
                    _ => {
                        tracing::warn!("{name} did not end after run/end; stopping it");
                        let _ = c.kill();
                        let _ = c.wait();
                        break;
                    }
                }
            }
        }
    }
}
