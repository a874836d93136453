//! `grains-view`: logs a live run (`--run ID`) or a recorded one (`--from FILE.mcap`) to Rerun,
//! with the blueprint of the scene kind. A lossy subscriber: a slow or closed viewer never holds
//! the run back.

use anyhow::{bail, Context};
use clap::{ArgGroup, Parser};
use grains_stream::args::{BusArgs, Role};
use grains_stream::bus::{Delivery, Inlet, Received};
use grains_stream::recorded::read_mcap;
use grains_stream::topic::{streams, TopicPattern};
use grains_viewer::blueprint;
use grains_viewer::bridge::{Bridge, ViewOptions};
use grains_viewer::colour::ColourBy;
use grains_viewer::decimate::Subset;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Watch a grains run in Rerun, live or from its recording.
#[derive(Parser, Debug)]
#[command(name = "grains-view", version)]
#[command(group(ArgGroup::new("sink").args(["spawn", "connect", "save"])))]
struct Args {
    /// Run id to follow on the bus, or `*` for the first run that starts.
    #[arg(long, default_value = "*")]
    run: String,
    /// Show a recorded run (MCAP file written by grains-record) instead of the live bus.
    #[arg(long, value_name = "FILE.mcap")]
    from: Option<PathBuf>,
    /// Start a local Rerun viewer (the `rerun` executable on PATH) and stream to it.
    #[arg(long)]
    spawn: bool,
    /// Stream to a running viewer at this URL (e.g. rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL")]
    connect: Option<String>,
    /// Write the recording to this .rrd file (open it later with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd")]
    save: Option<PathBuf>,
    /// Field the particles are coloured by.
    #[arg(long, value_enum, default_value = "speed")]
    colour_by: ColourBy,
    /// Fixed colour range LO,HI for speed or coordination (default: 0 to the frame's maximum).
    #[arg(long, value_name = "LO,HI", value_delimiter = ',', num_args = 2)]
    colour_range: Option<Vec<f64>>,
    /// Draw at most this many frames per second of the run's publication clock (0: every frame).
    #[arg(long, default_value_t = 10.0)]
    max_hz: f64,
    /// Draw at most this many particles (every k-th above it).
    #[arg(long, default_value_t = 50_000)]
    max_points: usize,
    /// Draw only a slab |z − L_z/2| ≤ FRAC·L_z instead of a subsample (FRAC in (0, 0.5]).
    #[arg(long, value_name = "FRAC")]
    slab: Option<f64>,
    /// Draw touching pairs as line segments.
    #[arg(long)]
    contacts: bool,
    /// Do not send the scene kind's blueprint (keep the viewer's own layout).
    #[arg(long)]
    no_blueprint: bool,
    /// Write the blueprint of every scene kind as DIR/<kind>.rbl and exit.
    #[arg(long, value_name = "DIR")]
    write_blueprints: Option<PathBuf>,
    /// Live: give up when no message arrives for this many seconds (default: wait forever).
    #[arg(long)]
    idle_timeout: Option<f64>,
    /// Live: seconds to keep drawing after run/end (frames still in flight).
    #[arg(long, default_value_t = 1.0)]
    grace: f64,
    #[command(flatten)]
    bus: BusArgs,
}

fn options(a: &Args) -> anyhow::Result<ViewOptions> {
    let subset = match a.slab {
        Some(w) if w > 0.0 && w <= 0.5 => Subset::Slab { half_width: w },
        Some(w) => bail!("--slab {w} is out of range; allowed: 0 < FRAC ≤ 0.5"),
        None if a.max_points == 0 => bail!("--max-points 0 is out of range; allowed: ≥ 1"),
        None => Subset::Stride {
            max_points: a.max_points,
        },
    };
    if !(a.max_hz >= 0.0 && a.max_hz.is_finite()) {
        bail!(
            "--max-hz {} is out of range; allowed: ≥ 0 (0: every frame)",
            a.max_hz
        );
    }
    let colour_range = match a.colour_range.as_deref() {
        Some([lo, hi]) if hi > lo => Some((*lo, *hi)),
        Some(r) => bail!("--colour-range {r:?} is out of range; allowed: LO,HI with HI > LO"),
        None => None,
    };
    Ok(ViewOptions {
        colour_by: a.colour_by,
        colour_range,
        max_hz: a.max_hz,
        subset,
        contacts: a.contacts,
        blueprint: !a.no_blueprint,
    })
}

fn recording(a: &Args) -> anyhow::Result<rerun::RecordingStream> {
    let b = rerun::RecordingStreamBuilder::new("grains");
    Ok(if let Some(p) = &a.save {
        b.save(p)
            .with_context(|| format!("creating {}", p.display()))?
    } else if let Some(url) = &a.connect {
        b.connect_grpc_opts(url.as_str())
            .with_context(|| format!("connecting to the viewer at {url}"))?
    } else if a.spawn {
        // The viewer's gRPC server listens on loopback only.
        let opts = rerun::SpawnOptions {
            extra_args: vec!["--bind".into(), "127.0.0.1".into()],
            ..Default::default()
        };
        b.spawn_opts(&opts).context(
            "starting the Rerun viewer (is `rerun` on PATH? pip install rerun-sdk==0.36.3)",
        )?
    } else {
        bail!("say where the recording goes: --spawn, --connect URL or --save FILE.rrd")
    })
}

fn live(a: &Args, bridge: &mut Bridge) -> anyhow::Result<()> {
    let bus = a.bus.open(Role::Consumer)?;
    let sub = bus.subscriber(&TopicPattern::run_stream(&a.run, "**"), Delivery::Lossy)?;
    let mut inlet = Inlet::new(sub);
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::SeqCst)).context("installing Ctrl-C")?;
    let mut last = Instant::now();
    let mut ended: Option<Instant> = None;
    tracing::info!(run = %a.run, "grains-view following the bus");
    while !stop.load(Ordering::SeqCst) {
        if ended.is_some_and(|t| t.elapsed().as_secs_f64() > a.grace) {
            break;
        }
        if a.idle_timeout
            .is_some_and(|t| last.elapsed().as_secs_f64() > t)
        {
            tracing::warn!("no message for {:?} s; stopping", a.idle_timeout);
            break;
        }
        match inlet.recv_timeout(Duration::from_millis(100))? {
            Some(Received::Message(m, _)) => {
                last = Instant::now();
                let mine = bridge.run_id().is_none_or(|id| id == m.header.run_id);
                let first = bridge.run_id().is_none();
                bridge.handle(&m)?;
                if first {
                    if let Some(id) = bridge.run_id() {
                        tracing::info!(run = %id, "drawing run");
                    }
                }
                if mine && m.header.stream == streams::RUN_END {
                    ended = Some(Instant::now());
                }
            }
            Some(Received::Gap { topic, missed }) => {
                tracing::debug!(%topic, missed, "frames skipped by the bus (lossy)")
            }
            Some(Received::Malformed { topic, error }) => {
                tracing::warn!(%topic, %error, "malformed message ignored")
            }
            None => {}
        }
    }
    let missed: u64 = inlet.missed.values().sum();
    if missed > 0 {
        tracing::info!("{missed} messages skipped by the lossy subscription");
    }
    Ok(())
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("grains-view: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(a: Args) -> anyhow::Result<()> {
    if let Some(dir) = &a.write_blueprints {
        blueprint::write_all(dir)?;
        println!(
            "wrote {} blueprints into {}",
            blueprint::KINDS.len(),
            dir.display()
        );
        return Ok(());
    }
    let opts = options(&a)?;
    let rec = recording(&a)?;
    let mut bridge = Bridge::new(rec, opts);
    if let Some(path) = &a.from {
        for m in read_mcap(path)? {
            if a.run == "*" || a.run == m.header.run_id {
                bridge.handle(&m)?;
            }
        }
    } else {
        live(&a, &mut bridge)?;
    }
    bridge.recording().flush_blocking()?;
    let c = &bridge.counts;
    println!(
        "grains-view: run {}: {} frames, {} drawn, {} analysis messages",
        bridge.run_id().unwrap_or("(none started)"),
        c.frames,
        c.frames_drawn,
        c.analysis
    );
    Ok(())
}
