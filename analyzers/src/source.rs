//! Where messages come from: the live bus (one lossy or lossless subscription per stream the
//! analyzers read) or a recorded MCAP file (read in file order, up to its last complete chunk).

use anyhow::Context;
use grains_stream::bus::{Bus, BusError, Delivery, Inlet, Received};
use grains_stream::codec::{decode, Message};
use grains_stream::topic::{streams, TopicPattern};
use std::path::Path;
use std::time::Duration;

/// Subscriptions to the streams of `run` (an id or `*`).
pub struct LiveSource {
    inlets: Vec<Inlet>,
    next: usize,
}

impl LiveSource {
    /// Subscribes to run/start, frames, run/end and (when `contacts`) contact events.
    pub fn open(
        bus: &dyn Bus,
        run: &str,
        contacts: bool,
        delivery: Delivery,
    ) -> Result<Self, BusError> {
        let mut list = vec![streams::RUN_START, streams::PARTICLES, streams::RUN_END];
        if contacts {
            list.push(streams::CONTACTS);
        }
        let inlets = list
            .into_iter()
            .map(|s| {
                Ok(Inlet::new(
                    bus.subscriber(&TopicPattern::run_stream(run, s), delivery)?,
                ))
            })
            .collect::<Result<Vec<_>, BusError>>()?;
        Ok(Self { inlets, next: 0 })
    }

    /// Next event from any stream within `timeout`.
    pub fn recv(&mut self, timeout: Duration) -> Result<Option<Received>, BusError> {
        let t0 = std::time::Instant::now();
        loop {
            let n = self.inlets.len();
            for k in 0..n {
                let i = (self.next + k) % n;
                if let Some(r) = self.inlets[i].recv_timeout(Duration::ZERO)? {
                    self.next = (i + 1) % n;
                    return Ok(Some(r));
                }
            }
            if t0.elapsed() >= timeout {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

/// Every grains message of an MCAP file, in file order (a file without summary is read up to
/// its last complete chunk, as a crashed recording is).
pub fn read_mcap(path: &Path) -> anyhow::Result<Vec<Message>> {
    let buf = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    let stream = mcap::MessageStream::new_with_options(&buf, opts)
        .with_context(|| format!("{} is not an MCAP file", path.display()))?;
    let mut out = Vec::new();
    for m in stream {
        match m {
            Ok(m) => {
                out.push(decode(&m.data).with_context(|| {
                    format!("{}: message on {}", path.display(), m.channel.topic)
                })?)
            }
            Err(e) => {
                tracing::warn!("{}: stopped at {e} (truncated recording?)", path.display());
                break;
            }
        }
    }
    Ok(out)
}
