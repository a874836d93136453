//! `grains-analyze`: runs one or more analyzers as their own process, on a live run (or every
//! run, `--run '*'`) or over a recorded MCAP file (`--from`), publishing `analysis/<name>` and
//! optionally writing each output as an Arrow IPC file.

use anyhow::Context;
use clap::Parser;
use grains_analyzers::harness::{Emitted, Harness, RunReport};
use grains_analyzers::registry::{Options, ANALYZERS};
use grains_analyzers::source::{read_mcap, LiveSource};
use grains_stream::args::{BusArgs, Role};
use grains_stream::bus::{Delivery, Outlet, Received};
use grains_stream::topic::Topic;
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Run analyzers on a live grains run or a recorded one.
#[derive(Parser, Debug)]
#[command(name = "grains-analyze", version)]
struct Args {
    /// Analyzers, comma-separated (e.g. `cooling` or `cooling,clusters,pairs`); `--list` names them.
    #[arg(default_value = "")]
    names: String,
    /// List the analyzers and exit.
    #[arg(long)]
    list: bool,
    /// Pool the `twopoint` tables of these run directories (written by `--out`) into `--out`
    /// (pair sums add; conditional means pool as ratios of sums), and exit.
    #[arg(long, num_args = 2.., value_name = "RUN_DIR")]
    pool: Vec<PathBuf>,
    /// Print what the named analyzers need in the frames besides particles (`contacts`,
    /// `forces`), one word per line, and exit (`grains run --analyze` asks this).
    #[arg(long)]
    needs: bool,
    /// Run id to follow, or `*` for every run on the bus.
    #[arg(long, default_value = "*")]
    run: String,
    /// Analyse a recorded run (MCAP file) instead of the live bus; nothing is published.
    #[arg(long)]
    from: Option<PathBuf>,
    /// Also write each output as `DIR/<run_id>/analysis_<name>.arrow` (Arrow IPC file).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Subscribe losslessly: the run waits for this analyzer instead of letting it skip frames.
    #[arg(long)]
    lossless: bool,
    /// Print each analyzer's summary line at every frame.
    #[arg(long)]
    print: bool,
    /// With `--run '*'`: stop after this many runs have ended (default: run until Ctrl-C).
    #[arg(long)]
    runs: Option<usize>,
    /// Give up when no message arrives for this many seconds (default: wait forever).
    #[arg(long)]
    idle_timeout: Option<f64>,
    /// Seconds to wait after run/end for frames it counts that have not arrived.
    #[arg(long, default_value_t = 2.0)]
    grace: f64,
    /// Do not publish `analysis/<name>` on the bus (live mode).
    #[arg(long)]
    no_publish: bool,
    #[command(flatten)]
    options: Options,
    #[command(flatten)]
    bus: BusArgs,
}

fn print_report(r: &RunReport) {
    println!(
        "run {}: {} frames analysed, {} skipped, {} without contact events, {} contact messages missed, status {}, {:.3} s in analyzers ({:.2} frames/s)",
        r.run_id,
        r.frames,
        r.skipped,
        r.without_contacts,
        r.contacts_missed,
        r.status.as_deref().unwrap_or("unknown (no run/end)"),
        r.compute_seconds,
        r.frames as f64 / r.compute_seconds.max(1e-9)
    );
    for (name, s) in &r.summaries {
        println!("  {name}: {s}");
    }
}

fn offline(a: &Args, h: &mut Harness) -> anyhow::Result<ExitCode> {
    let path = a.from.as_ref().expect("offline mode");
    let msgs = read_mcap(path)?;
    for m in &msgs {
        if a.run == "*" || m.header.run_id == a.run {
            h.feed(m)?;
        }
    }
    let (_, reports) = h.finish_all()?;
    for r in &reports {
        print_report(r);
    }
    anyhow::ensure!(
        !reports.is_empty(),
        "{} holds no run {}",
        path.display(),
        a.run
    );
    Ok(ExitCode::SUCCESS)
}

fn publish<'b>(
    bus: &'b dyn grains_stream::bus::Bus,
    off: bool,
    em: Vec<Emitted>,
    outlets: &mut HashMap<String, Outlet<'b>>,
) -> anyhow::Result<()> {
    if off {
        return Ok(());
    }
    for e in em {
        let o = outlets
            .entry(e.run_id.clone())
            .or_insert_with(|| Outlet::new(bus, &e.run_id));
        let stream = Topic::analysis(&e.run_id, &e.output.name)?
            .stream()
            .to_string();
        o.send(&stream, e.source.step, e.source.time, &e.output.batch)
            .with_context(|| format!("publishing {stream}"))?;
    }
    Ok(())
}

fn live(a: &Args, h: &mut Harness) -> anyhow::Result<ExitCode> {
    let bus = a.bus.open(Role::Consumer)?;
    let delivery = if a.lossless {
        Delivery::Lossless
    } else {
        Delivery::Lossy
    };
    let mut src = LiveSource::open(&*bus, &a.run, delivery)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed)) {
        tracing::warn!("no Ctrl-C handler: {e}");
    }
    let mut outlets: HashMap<String, Outlet<'_>> = HashMap::new();
    let grace = Duration::from_secs_f64(a.grace.max(0.0));
    let mut ended = 0usize;
    let mut last_msg = Instant::now();
    loop {
        if stop.load(Ordering::Relaxed) {
            let (em, reports) = h.finish_all()?;
            publish(&*bus, a.no_publish, em, &mut outlets)?;
            reports.iter().for_each(print_report);
            return Ok(ExitCode::from(130));
        }
        match src.recv(Duration::from_millis(50))? {
            Some(Received::Message(m, _)) => {
                last_msg = Instant::now();
                let em = h.feed(&m)?;
                publish(&*bus, a.no_publish, em, &mut outlets)?;
            }
            Some(Received::Gap { topic, missed }) => {
                if let Ok(t) = Topic::parse(&topic) {
                    h.gap(t.run_id(), t.stream(), missed)?;
                }
            }
            Some(Received::Malformed { topic, error }) => {
                eprintln!("{topic}: malformed message rejected: {error}");
            }
            None => {}
        }
        let (em, reports) = h.finish_ready(grace)?;
        publish(&*bus, a.no_publish, em, &mut outlets)?;
        for r in &reports {
            print_report(r);
            outlets.remove(&r.run_id);
        }
        ended += reports.len();
        let target = a.runs.unwrap_or(if a.run == "*" { usize::MAX } else { 1 });
        if ended >= target {
            return Ok(ExitCode::SUCCESS);
        }
        if let Some(t) = a.idle_timeout {
            if last_msg.elapsed().as_secs_f64() > t {
                let (em, reports) = h.finish_all()?;
                publish(&*bus, a.no_publish, em, &mut outlets)?;
                reports.iter().for_each(print_report);
                eprintln!("no message for {t} s; stopping");
                return Ok(ExitCode::from(1));
            }
        }
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    let a = Args::parse();
    if !a.pool.is_empty() {
        let Some(out) = a.out.as_ref() else {
            eprintln!("error: --pool needs --out DIR");
            return ExitCode::from(2);
        };
        return match grains_analyzers::analyzers::twopoint::pool::pool_dirs(&a.pool, out) {
            Ok(report) => {
                for (table, steps) in report {
                    println!(
                        "pooled {table} of {} runs at {steps} steps into {}",
                        a.pool.len(),
                        out.display()
                    );
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(1)
            }
        };
    }
    if a.list || a.names.is_empty() {
        for e in ANALYZERS {
            println!("{:<10} {}", e.name, e.summary);
        }
        return if a.list {
            ExitCode::SUCCESS
        } else {
            eprintln!("error: name at least one analyzer");
            ExitCode::from(2)
        };
    }
    if a.needs {
        return match grains_analyzers::registry::build(&a.names, &a.options) {
            Ok(list) => {
                let needs = |f: fn(&grains_analyzers::analyzer::Needs) -> bool| {
                    list.iter().any(|x| f(&x.needs()))
                };
                if needs(|n| n.contacts) {
                    println!("contacts");
                }
                if needs(|n| n.forces) {
                    println!("forces");
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        };
    }
    let mut h = match Harness::new(&a.names, a.options.clone(), a.out.clone()) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("error: {e:#}");
            return ExitCode::from(2);
        }
    };
    h.print = a.print;
    // Over a file every contact event can be read, so frames wait for theirs; a lossless live
    // subscription cannot lose them either, so it may wait longer than a lossy one.
    if a.from.is_some() {
        h.hold_frames = usize::MAX;
    } else if a.lossless {
        h.hold_frames = 64;
    }
    let r = if a.from.is_some() {
        offline(&a, &mut h)
    } else {
        live(&a, &mut h)
    };
    match r {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
