//! `grains-replay FILE.mcap`: re-publishes a recorded run on the bus with its original headers,
//! so any analyzer or viewer attaches to a past run exactly as to a live one.

use clap::Parser;
use grains_recorder::replay::{replay, ReplayOptions};
use grains_stream::args::{BusArgs, Role};
use grains_stream::topic::TopicPattern;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Replays a grains recording.
#[derive(Parser)]
#[command(name = "grains-replay", version, about)]
struct Cli {
    /// The recording (`DIR/<run_id>/run.mcap`).
    file: PathBuf,
    /// Pace relative to the original wall clock (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, conflicts_with = "max")]
    speed: f64,
    /// As fast as possible.
    #[arg(long)]
    max: bool,
    /// Only messages with simulation time ≥ T [s].
    #[arg(long, value_name = "T")]
    from: Option<f64>,
    /// Only messages with simulation time ≤ T [s].
    #[arg(long, value_name = "T")]
    to: Option<f64>,
    /// Only these topics or patterns (repeatable; e.g. 'grains/*/frame/particles').
    #[arg(long)]
    topics: Vec<String>,
    /// Wait for this many subscribers on every replayed topic first.
    #[arg(long, default_value_t = 0)]
    wait_subscribers: usize,
    /// Seconds to wait for them.
    #[arg(long, default_value_t = 30.0)]
    wait_timeout: f64,
    #[command(flatten)]
    bus: BusArgs,
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let c = Cli::parse();
    if !(c.speed > 0.0 && c.speed.is_finite()) {
        eprintln!(
            "grains-replay: --speed {} is out of range; allowed: > 0",
            c.speed
        );
        return ExitCode::from(2);
    }
    let o = ReplayOptions {
        speed: (!c.max).then_some(c.speed),
        from: c.from,
        to: c.to,
        topics: c.topics.iter().map(|t| TopicPattern::new(t)).collect(),
        wait_subscribers: c.wait_subscribers,
        wait_timeout: Duration::from_secs_f64(c.wait_timeout),
    };
    let run = || -> anyhow::Result<(usize, f64)> {
        let bus = c.bus.open(Role::Publisher)?;
        replay(&c.file, &*bus, &o)
    };
    match run() {
        Ok((n, secs)) => {
            println!(
                "replayed {n} messages from {} in {secs:.3} s of sending ({:.1} messages/s)",
                c.file.display(),
                n as f64 / secs.max(1e-9)
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("grains-replay: error: {e:#}");
            ExitCode::from(1)
        }
    }
}
