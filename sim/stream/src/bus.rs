//! The `Bus` trait: publish raw message bytes on a topic, subscribe by key pattern. Transports
//! implement it (`transport/{memory,iox2,zenoh}.rs`). [`Outlet`] and [`Inlet`] sit on top: the
//! outlet stamps the gapless per-topic sequence number into each header and counts messages for
//! `run/end`; the inlet decodes, detects gaps and rejects malformed payloads without stopping.

use crate::codec::{decode, encode, DecodeError, Message};
use crate::header::{wall_clock, Header};
use crate::topic::{Topic, TopicPattern};
use arrow::array::RecordBatch;
use std::collections::{BTreeMap, HashMap};
use std::time::{Duration, Instant};

/// How a subscriber takes messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Never drop: the publisher waits for this subscriber (the recorder).
    Lossless,
    /// Drop when behind: the publisher never waits (analyzers, viewer); gaps are reported.
    Lossy,
}

/// A transport failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BusError {
    /// The transport could not be opened or configured.
    #[error("{transport}: cannot open: {message}")]
    Open {
        /// Transport name.
        transport: &'static str,
        /// What it said.
        message: String,
    },
    /// A publisher or subscriber could not be created.
    #[error("{transport}: topic {topic}: {message}")]
    Port {
        /// Transport name.
        transport: &'static str,
        /// Topic key or pattern.
        topic: String,
        /// What it said.
        message: String,
    },
    /// Sending failed.
    #[error("{transport}: sending on {topic} failed: {message}")]
    Send {
        /// Transport name.
        transport: &'static str,
        /// Topic key.
        topic: String,
        /// What it said.
        message: String,
    },
    /// Receiving failed.
    #[error("{transport}: receiving on {topic} failed: {message}")]
    Receive {
        /// Transport name.
        transport: &'static str,
        /// Pattern.
        topic: String,
        /// What it said.
        message: String,
    },
    /// A message could not be encoded.
    #[error("encoding a message for {topic} failed: {message}")]
    Encode {
        /// Topic key.
        topic: String,
        /// What failed.
        message: String,
    },
}

/// Sends raw message bytes on one topic.
pub trait Publisher {
    /// Sends one payload.
    fn send(&mut self, bytes: &[u8]) -> Result<(), BusError>;
    /// Subscribers currently connected (as far as the transport can tell).
    fn subscribers(&self) -> usize;
    /// Lossless subscribers currently connected (0 when the transport cannot tell them apart).
    fn lossless_subscribers(&self) -> usize {
        0
    }
    /// Lets the transport catch up with subscribers that joined (iceoryx2 delivers the kept
    /// history then). Called by the outlet before each send.
    fn refresh(&mut self) {}
}

/// Receives raw payloads from every topic matching a pattern.
pub trait Subscriber {
    /// Waits up to `timeout` for the next payload, with its topic key.
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<(String, Vec<u8>)>, BusError>;

    /// Waits up to `timeout` and lends the next payload to `f` without copying it where the
    /// transport allows (iceoryx2 lends the shared-memory sample). True when one was received.
    fn recv_with(
        &mut self,
        timeout: Duration,
        f: &mut dyn FnMut(&str, &[u8]),
    ) -> Result<bool, BusError> {
        Ok(match self.recv_timeout(timeout)? {
            Some((k, b)) => {
                f(&k, &b);
                true
            }
            None => false,
        })
    }
}

/// A message transport.
pub trait Bus {
    /// Transport name (`iox2`, `zenoh`, `memory`).
    fn name(&self) -> &'static str;
    /// A publisher for one topic. Lossless means: wait for lossless subscribers.
    fn publisher(&self, topic: &Topic) -> Result<Box<dyn Publisher>, BusError>;
    /// A subscriber for a pattern.
    fn subscriber(
        &self,
        pattern: &TopicPattern,
        delivery: Delivery,
    ) -> Result<Box<dyn Subscriber>, BusError>;
}

/// Publishes messages of one run: per-topic publishers, gapless sequence numbers, counts.
pub struct Outlet<'b> {
    bus: &'b dyn Bus,
    run_id: String,
    pubs: HashMap<String, (Box<dyn Publisher>, u64)>,
    buf: Vec<u8>,
}

impl<'b> Outlet<'b> {
    /// An outlet for run `run_id` on `bus`.
    pub fn new(bus: &'b dyn Bus, run_id: &str) -> Self {
        Self {
            bus,
            run_id: run_id.to_string(),
            pubs: HashMap::new(),
            buf: Vec::new(),
        }
    }

    /// Run id.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// Creates the publisher of `stream` now (so subscribers can find it before the first send).
    pub fn declare(&mut self, stream: &str) -> Result<(), BusError> {
        if !self.pubs.contains_key(stream) {
            let topic = Topic::new(&self.run_id, stream).map_err(|e| BusError::Port {
                transport: self.bus.name(),
                topic: stream.into(),
                message: e.to_string(),
            })?;
            let p = self.bus.publisher(&topic)?;
            self.pubs.insert(stream.to_string(), (p, 0));
        }
        Ok(())
    }

    /// Encodes and sends `batch` on `stream`, stamping the next sequence number.
    pub fn send(
        &mut self,
        stream: &str,
        step: u64,
        time: f64,
        batch: &RecordBatch,
    ) -> Result<u64, BusError> {
        self.declare(stream)?;
        let run_id = self.run_id.clone();
        let seq = self.pubs.get(stream).expect("declared above").1;
        let header = Header {
            run_id,
            stream: stream.to_string(),
            seq,
            step,
            time,
            wall_time: wall_clock(),
        };
        self.buf.clear();
        for (_, (p, _)) in self.pubs.iter_mut() {
            p.refresh();
        }
        let entry = self.pubs.get_mut(stream).expect("declared above");
        crate::codec::encode_into(&header, batch, &mut self.buf).map_err(|e| BusError::Encode {
            topic: stream.into(),
            message: e.0,
        })?;
        entry.0.send(&self.buf)?;
        entry.1 += 1;
        Ok(header.seq)
    }

    /// Subscribers of `stream` now.
    pub fn subscribers(&self, stream: &str) -> usize {
        self.pubs.get(stream).map_or(0, |p| p.0.subscribers())
    }

    /// Lets every publisher catch up with joining and departed subscribers.
    pub fn refresh(&mut self) {
        for (_, (p, _)) in self.pubs.iter_mut() {
            p.refresh();
        }
    }

    /// Lossless subscribers of `stream` now (where the transport can tell).
    pub fn lossless_subscribers(&self, stream: &str) -> usize {
        self.pubs
            .get(stream)
            .map_or(0, |p| p.0.lossless_subscribers())
    }

    /// Messages sent per stream, sorted by name.
    pub fn counts(&self) -> Vec<(String, u64)> {
        let m: BTreeMap<&String, u64> = self.pubs.iter().map(|(k, v)| (k, v.1)).collect();
        m.into_iter().map(|(k, v)| (k.clone(), v)).collect()
    }

    /// Declares every stream a run publishes (the fixed ones and `extra`, e.g. `frame/fluid`),
    /// so subscribers can find them all before the first message.
    pub fn declare_run_streams(&mut self, extra: &[&str]) -> Result<(), BusError> {
        use crate::topic::streams::*;
        // run/end last: a subscriber that has found it has found every other stream too.
        for s in [RUN_START, LOG, CONTACTS, CHECKPOINT, PARTICLES]
            .iter()
            .chain(extra)
            .chain(&[RUN_END])
        {
            self.declare(s)?;
        }
        Ok(())
    }

    /// Waits until every stream in `streams` has at least `n` subscribers, or `timeout` passes.
    pub fn wait_for_subscribers(
        &mut self,
        streams: &[&str],
        n: usize,
        timeout: Duration,
    ) -> Result<bool, BusError> {
        for s in streams {
            self.declare(s)?;
        }
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            for (_, (p, _)) in self.pubs.iter_mut() {
                p.refresh();
            }
            if streams.iter().all(|s| self.subscribers(s) >= n) {
                return Ok(true);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(false)
    }
}

/// What an [`Inlet`] yields.
#[derive(Debug, Clone, PartialEq)]
pub enum Received {
    /// A decoded message, with its raw bytes (for recording verbatim).
    Message(Box<Message>, Vec<u8>),
    /// Messages of `topic` that were skipped (sequence gap) before the next one.
    Gap {
        /// Topic key.
        topic: String,
        /// How many were missed.
        missed: u64,
    },
    /// A payload that is not a grains message.
    Malformed {
        /// Topic key.
        topic: String,
        /// Why.
        error: DecodeError,
    },
}

/// Receives, decodes and checks messages from a subscriber.
pub struct Inlet {
    sub: Box<dyn Subscriber>,
    next_seq: HashMap<String, u64>,
    pending: Option<(Box<Message>, Vec<u8>)>,
    /// Messages missed so far, per topic key.
    pub missed: HashMap<String, u64>,
}

impl Inlet {
    /// Wraps a transport subscriber.
    pub fn new(sub: Box<dyn Subscriber>) -> Self {
        Self {
            sub,
            next_seq: HashMap::new(),
            pending: None,
            missed: HashMap::new(),
        }
    }

    /// Next event within `timeout` (None on timeout).
    pub fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<Received>, BusError> {
        if let Some((m, raw)) = self.pending.take() {
            return Ok(Some(Received::Message(m, raw)));
        }
        let Some((key, raw)) = self.sub.recv_timeout(timeout)? else {
            return Ok(None);
        };
        let msg = match decode(&raw) {
            Ok(m) => m,
            Err(error) => {
                tracing::error!(topic = %key, %error, "malformed message rejected");
                return Ok(Some(Received::Malformed { topic: key, error }));
            }
        };
        let expect = self.next_seq.get(&key).copied();
        if expect.is_some_and(|e| msg.header.seq < e) {
            // Already seen (a run/start fetched on request and then received live).
            tracing::debug!(topic = %key, seq = msg.header.seq, "duplicate dropped");
            return Ok(None);
        }
        self.next_seq.insert(key.clone(), msg.header.seq + 1);
        if let Some(e) = expect {
            if msg.header.seq > e {
                let missed = msg.header.seq - e;
                *self.missed.entry(key.clone()).or_default() += missed;
                self.pending = Some((Box::new(msg), raw));
                return Ok(Some(Received::Gap { topic: key, missed }));
            }
        }
        Ok(Some(Received::Message(Box::new(msg), raw)))
    }
}

/// Encodes one message outside an outlet (tests, replay).
pub fn encode_message(header: &Header, batch: &RecordBatch) -> Result<Vec<u8>, BusError> {
    encode(header, batch).map_err(|e| BusError::Encode {
        topic: header.stream.clone(),
        message: e.0,
    })
}
