//! Where messages come from: the live bus (one lossy or lossless subscription to the run's
//! streams) or a recorded MCAP file (read in file order, up to its last complete chunk).

use grains_stream::bus::{Bus, BusError, Delivery, Inlet, Received};
use grains_stream::codec::Message;
use grains_stream::topic::TopicPattern;
use std::path::Path;
use std::time::Duration;

/// The subscription to the streams of `run` (an id or `*`).
pub struct LiveSource {
    inlet: Inlet,
}

impl LiveSource {
    /// Subscribes to every stream of the run with one subscriber (`grains/<run>/**`); the
    /// harness reads run/start, frames, contact events and run/end and passes over the rest.
    /// One subscriber, because iceoryx2 connects its ports in one scan with `run/end` last: a run
    /// that waits for our `run/end` and frame subscriptions finds the contact events connected
    /// too, so none of the first events is lost.
    pub fn open(bus: &dyn Bus, run: &str, delivery: Delivery) -> Result<Self, BusError> {
        let inlet = Inlet::new(bus.subscriber(&TopicPattern::run_stream(run, "**"), delivery)?);
        Ok(Self { inlet })
    }

    /// Next event within `timeout`.
    pub fn recv(&mut self, timeout: Duration) -> Result<Option<Received>, BusError> {
        self.inlet.recv_timeout(timeout)
    }
}

/// Every grains message of an MCAP file, in file order (see [`grains_stream::recorded`]).
pub fn read_mcap(path: &Path) -> anyhow::Result<Vec<Message>> {
    Ok(grains_stream::recorded::read_mcap(path)?)
}
