//! `grains-record`: records one run (or, with `--run '*'`, every run) as a lossless subscriber,
//! into `DIR/<run_id>/`; `grains-record recover FILE` and `grains-record export FILE --parquet DIR`.

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use grains_recorder::recording::RunRecording;
use grains_recorder::recover::{export, recover};
use grains_stream::args::{BusArgs, Role};
use grains_stream::bus::{Delivery, Inlet, Received};
use grains_stream::topic::TopicPattern;
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Records grains runs as MCAP + Parquet, losslessly.
#[derive(Parser)]
#[command(name = "grains-record", version, about)]
struct Cli {
    #[command(subcommand)]
    cmd: Option<Cmd>,
    #[command(flatten)]
    rec: RecordArgs,
}

#[derive(Args)]
struct RecordArgs {
    /// Run id to record, or '*' for every run on the bus.
    #[arg(long, default_value = "*")]
    run: String,
    /// Directory that receives one sub-directory per run.
    #[arg(long, default_value = "recordings")]
    dir: PathBuf,
    /// With --run '*': keep recording new runs after one ends.
    #[arg(long)]
    keep_going: bool,
    #[command(flatten)]
    bus: BusArgs,
}

#[derive(Subcommand)]
enum Cmd {
    /// Rewrite an MCAP file cut short by a crash, with a summary (every message up to the last
    /// complete chunk).
    Recover {
        /// The truncated file.
        file: PathBuf,
        /// Output file (default: FILE with `.recovered.mcap`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Rebuild the Parquet files of a recording from its MCAP file.
    Export {
        /// The MCAP file.
        file: PathBuf,
        /// Directory for the Parquet files.
        #[arg(long)]
        parquet: PathBuf,
    },
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "warn,grains_recorder=info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let r = match cli.cmd {
        Some(Cmd::Recover { file, out }) => {
            let out = out.unwrap_or_else(|| file.with_extension("recovered.mcap"));
            recover(&file, &out).map(|(n, stop)| {
                println!(
                    "recovered {n} messages into {}{}",
                    out.display(),
                    stop.map_or(String::new(), |s| format!(" (reading stopped: {s})"))
                );
                ExitCode::SUCCESS
            })
        }
        Some(Cmd::Export { file, parquet }) => export(&file, &parquet).map(|n| {
            println!("exported {n} messages into {}", parquet.display());
            ExitCode::SUCCESS
        }),
        None => record(cli.rec),
    };
    match r {
        Ok(c) => c,
        Err(e) => {
            eprintln!("grains-record: error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn record(a: RecordArgs) -> Result<ExitCode> {
    std::fs::create_dir_all(&a.dir).map_err(|e| {
        anyhow::anyhow!(
            "cannot create the recording directory {}: {e}",
            a.dir.display()
        )
    })?;
    // Fail now, before subscribing, if the directory is not writable.
    let probe = a.dir.join(".grains-record-probe");
    std::fs::write(&probe, b"").map_err(|e| {
        anyhow::anyhow!(
            "the recording directory {} is not writable: {e}",
            a.dir.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    let single = a.run != "*";
    if single {
        // Create the run's files before subscribing, so an unwritable target fails at start.
        std::fs::create_dir_all(a.dir.join(&a.run))?;
    }
    let bus = a.bus.open(Role::Consumer)?;
    let mut inlet =
        Inlet::new(bus.subscriber(&TopicPattern::run_stream(&a.run, "**"), Delivery::Lossless)?);
    let mut runs: HashMap<String, RunRecording> = HashMap::new();
    // Runs whose run/end arrived, waiting for messages of other topics still in flight.
    let mut ending: HashMap<String, (grains_stream::schema::run_end::RunEnd, std::time::Instant)> =
        HashMap::new();
    let stop = {
        let f = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let g = f.clone();
        let _ = ctrlc_like(move || g.store(true, std::sync::atomic::Ordering::Relaxed));
        f
    };
    loop {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            for (id, r) in runs.drain() {
                tracing::warn!("stopped before run/end of {id}; {} stays without summary (use `grains-record recover`)", r.dir.display());
            }
            return Ok(ExitCode::from(130));
        }
        match inlet.recv_timeout(Duration::from_millis(100))? {
            Some(Received::Message(m, raw)) => {
                let run = m.header.run_id.clone();
                if !runs.contains_key(&run) {
                    runs.insert(run.clone(), RunRecording::create(&a.dir, &run)?);
                    tracing::info!("recording {run} into {}", a.dir.join(&run).display());
                }
                let key = format!("grains/{}/{}", m.header.run_id, m.header.stream);
                let rec = runs.get_mut(&run).expect("inserted above");
                if let Some(end) = rec.store(&key, &m, &raw)? {
                    ending.insert(run.clone(), (end, std::time::Instant::now()));
                }
            }
            Some(Received::Gap { topic, missed }) => {
                anyhow::bail!("lost {missed} messages on {topic}: the recording is not lossless")
            }
            Some(Received::Malformed { topic, error }) => {
                tracing::error!("{topic}: malformed message not recorded: {error}")
            }
            None => {}
        }
        let done: Vec<String> = ending
            .iter()
            .filter(|(id, (end, since))| {
                runs.get(*id).is_none_or(|r| r.complete(end))
                    || since.elapsed() > Duration::from_secs(10)
            })
            .map(|(id, _)| id.clone())
            .collect();
        for run in done {
            let (end, _) = ending.remove(&run).expect("listed");
            let Some(rec) = runs.remove(&run) else {
                continue;
            };
            let dir = rec.dir.clone();
            let n: u64 = rec.counts().values().sum();
            rec.close(&end)?;
            println!(
                "recorded {run}: {n} messages, status {}, into {}",
                end.status.name(),
                dir.display()
            );
            if single || !a.keep_going {
                return Ok(ExitCode::SUCCESS);
            }
        }
    }
}

/// SIGINT/SIGTERM handler without an extra dependency in the library.
fn ctrlc_like(f: impl Fn() + Send + 'static) -> Result<()> {
    ctrlc::set_handler(f).map_err(|e| anyhow::anyhow!("{e}"))
}
