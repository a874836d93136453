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
    /// Convert an Arrow IPC table (`grains-analyze --out`, `grains study`) into Parquet.
    Parquet {
        /// The Arrow IPC file.
        file: PathBuf,
        /// The Parquet file to write.
        out: PathBuf,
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
        Some(Cmd::Parquet { file, out }) => {
            grains_recorder::parquet_out::arrow_file_to_parquet(&file, &out).map(|n| {
                println!("wrote {n} rows into {}", out.display());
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
    // When each run's last message arrived: a complete run is closed only after a quiet spell,
    // so the analyzers' last tables (published after they read the final frame, which can be
    // after run/end) are stored too.
    let mut last_msg: HashMap<String, std::time::Instant> = HashMap::new();
    let stop = {
        let f = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let g = f.clone();
        if let Err(e) =
            ctrlc::set_handler(move || g.store(true, std::sync::atomic::Ordering::Relaxed))
        {
            tracing::warn!("no Ctrl-C handler: {e}");
        }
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
                last_msg.insert(run.clone(), std::time::Instant::now());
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
                let quiet = last_msg
                    .get(*id)
                    .is_none_or(|t| t.elapsed() > Duration::from_millis(1500));
                (quiet && runs.get(*id).is_none_or(|r| r.complete(end)))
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
            let frames = rec.counts().get("frame/particles").copied().unwrap_or(0);
            let (bytes, since) = (rec.bytes, rec.first);
            rec.close(&end)?;
            let secs = since.elapsed().as_secs_f64().max(1e-9);
            println!(
                "recorded {run}: {n} messages, status {}, into {}",
                end.status.name(),
                dir.display()
            );
            println!(
                "throughput: {:.1} MB in {secs:.2} s = {:.1} MB/s, {:.1} frames/s (MCAP + Parquet); raw disk write here: {:.1} MB/s",
                bytes as f64 / 1e6,
                bytes as f64 / 1e6 / secs,
                frames as f64 / secs,
                raw_disk_speed(&dir, bytes)
            );
            if single || !a.keep_going {
                return Ok(ExitCode::SUCCESS);
            }
        }
    }
}

/// Writes and syncs a scratch file of `bytes` (1 MB to 256 MB) beside the recording: the raw disk
/// speed to compare the recorder with, measured in the same run.
fn raw_disk_speed(dir: &std::path::Path, bytes: u64) -> f64 {
    use std::io::Write;
    let n = bytes.clamp(1 << 20, 256 << 20) as usize;
    let buf = vec![0x5au8; n];
    let p = dir.join(".disk-speed-probe");
    let t0 = std::time::Instant::now();
    let ok = std::fs::File::create(&p).and_then(|mut f| {
        f.write_all(&buf)?;
        f.sync_all()
    });
    let secs = t0.elapsed().as_secs_f64().max(1e-9);
    let _ = std::fs::remove_file(&p);
    if ok.is_ok() {
        n as f64 / 1e6 / secs
    } else {
        f64::NAN
    }
}
