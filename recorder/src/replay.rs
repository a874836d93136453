//! Replay: re-publish the messages of a recording on the bus with their original bytes (headers
//! and sequence numbers included), in file order, at the original pace scaled by `speed` or as
//! fast as possible.

use crate::mcap_file::read_all;
use anyhow::{Context, Result};
use grains_stream::bus::{Bus, Publisher};
use grains_stream::codec::decode;
use grains_stream::topic::{Topic, TopicPattern};
use std::collections::HashMap;
use std::path::Path;
use std::time::{Duration, Instant};

/// What to replay and how fast.
pub struct ReplayOptions {
    /// Pace relative to the original wall clock; None: as fast as possible.
    pub speed: Option<f64>,
    /// Only messages with simulation time ≥ this [s].
    pub from: Option<f64>,
    /// Only messages with simulation time ≤ this [s].
    pub to: Option<f64>,
    /// Only these topic patterns (empty: all).
    pub topics: Vec<TopicPattern>,
    /// Wait for this many subscribers on every replayed topic before the first message.
    pub wait_subscribers: usize,
    /// How long to wait for them.
    pub wait_timeout: Duration,
}

/// Replays `file` on `bus`; returns the number of messages sent and the seconds the sending took
/// (from the first message to the last, reading and draining excluded).
pub fn replay(file: &Path, bus: &dyn Bus, o: &ReplayOptions) -> Result<(usize, f64)> {
    let (msgs, _) = read_all(file, false)?;
    let keep = |topic: &str, t_ns: u64| {
        let t = t_ns as f64 * 1e-9;
        (o.topics.is_empty() || o.topics.iter().any(|p| p.matches(topic)))
            && o.from.is_none_or(|f| t >= f - 1e-15)
            && o.to.is_none_or(|e| t <= e + 1e-15)
    };
    let mut pubs: HashMap<String, Box<dyn Publisher>> = HashMap::new();
    for m in msgs.iter().filter(|m| keep(&m.topic, m.log_time)) {
        if !pubs.contains_key(&m.topic) {
            let t =
                Topic::parse(&m.topic).with_context(|| format!("recorded topic {}", m.topic))?;
            pubs.insert(m.topic.clone(), bus.publisher(&t)?);
        }
    }
    if o.wait_subscribers > 0 {
        let t0 = Instant::now();
        while pubs.values().any(|p| p.subscribers() < o.wait_subscribers) {
            if t0.elapsed() > o.wait_timeout {
                anyhow::bail!(
                    "fewer than {} subscribers after {:?}",
                    o.wait_subscribers,
                    o.wait_timeout
                );
            }
            for p in pubs.values_mut() {
                p.refresh();
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
    let start = Instant::now();
    let mut wall0 = None;
    let mut sent = 0;
    for m in msgs.iter().filter(|m| keep(&m.topic, m.log_time)) {
        if let Some(speed) = o.speed {
            let w = decode(&m.data).map(|d| d.header.wall_time).unwrap_or(0.0);
            let w0 = *wall0.get_or_insert(w);
            let due = Duration::from_secs_f64(((w - w0) / speed).max(0.0));
            if let Some(rest) = due.checked_sub(start.elapsed()) {
                std::thread::sleep(rest);
            }
        }
        let p = pubs.get_mut(&m.topic).expect("created above");
        p.refresh();
        p.send(&m.data)?;
        sent += 1;
    }
    let send_secs = start.elapsed().as_secs_f64();
    // Shared-memory samples live in this process: give subscribers time to take the last ones
    // before it exits (lossless ones that leave end the wait early).
    let t_end = Instant::now();
    while t_end.elapsed() < Duration::from_secs(2)
        && pubs.values().any(|p| p.lossless_subscribers() > 0)
    {
        for p in pubs.values_mut() {
            p.refresh();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ok((sent, send_secs))
}
