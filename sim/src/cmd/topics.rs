//! `grains topics`: what is being published, with message rates and sizes, from listening to
//! `grains/**` for a few seconds.

use crate::cli::TopicsArgs;
use grains_stream::args::Role;
use grains_stream::bus::{Delivery, Inlet, Received};
use grains_stream::topic::TopicPattern;
use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Listens and prints one row per topic.
pub fn exec(a: TopicsArgs) -> anyhow::Result<ExitCode> {
    let bus = a.bus.open(Role::Consumer)?;
    let mut inlet = Inlet::new(bus.subscriber(&TopicPattern::new("grains/**"), Delivery::Lossy)?);
    let mut seen: BTreeMap<String, (u64, usize, u64)> = BTreeMap::new();
    let t0 = Instant::now();
    while t0.elapsed().as_secs_f64() < a.seconds {
        match inlet.recv_timeout(Duration::from_millis(50))? {
            Some(Received::Message(m, raw)) => {
                let e = seen
                    .entry(format!("grains/{}/{}", m.header.run_id, m.header.stream))
                    .or_default();
                e.0 += 1;
                e.1 += raw.len();
                e.2 = m.header.seq;
            }
            Some(Received::Gap { topic, missed }) => tracing::debug!(%topic, missed, "gap"),
            _ => {}
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "{:<60} {:>10} {:>12} {:>12} {:>10}",
        "topic", "msgs/s", "MB/s", "bytes/msg", "last seq"
    );
    for (k, (n, bytes, seq)) in &seen {
        println!(
            "{k:<60} {:>10.2} {:>12.3} {:>12} {:>10}",
            *n as f64 / secs,
            *bytes as f64 / secs / 1e6,
            bytes / (*n as usize).max(1),
            seq
        );
    }
    if seen.is_empty() {
        println!("(nothing published on {} in {:.1} s)", a.bus.bus, secs);
    }
    Ok(ExitCode::SUCCESS)
}
