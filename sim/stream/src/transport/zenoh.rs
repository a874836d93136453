//! zenoh transport: peer mode over TCP on loopback by default, multicast scouting off.
//!
//! Lossless publishers use `CongestionControl::Block`; lossless subscribers read from a FIFO
//! channel (a full one makes the session, hence the publisher, wait), lossy subscribers from a
//! ring channel (oldest dropped, the publisher never waits). The same payload bytes as on
//! iceoryx2; a Python client needs only eclipse-zenoh and pyarrow. Late joiners get `run/start`
//! on request: its publisher answers queries with the last description, and a new subscriber
//! whose pattern covers `run/start` queries once before reading live samples.

use crate::bus::{Bus, BusError, Delivery, Publisher, Subscriber};
use crate::topic::{streams, Topic, TopicPattern};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::handlers::{FifoChannel, FifoChannelHandler, RingChannel, RingChannelHandler};
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::Wait;

const T: &str = "zenoh";

/// Where a zenoh session listens and connects.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ZenohEndpoints {
    /// Endpoints to listen on (`tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// A zenoh JSON5 configuration file, applied first.
    pub config_file: Option<std::path::PathBuf>,
}

/// One zenoh session.
pub struct ZenohBus {
    session: zenoh::Session,
}

fn open_err(m: impl std::fmt::Display) -> BusError {
    BusError::Open {
        transport: T,
        message: m.to_string(),
    }
}

impl ZenohBus {
    /// Opens a peer session. Multicast scouting is switched off unless the config file turns it
    /// on explicitly; without endpoints nothing is listened on or connected to.
    pub fn open(ep: &ZenohEndpoints) -> Result<Self, BusError> {
        let mut cfg = match &ep.config_file {
            Some(p) => zenoh::Config::from_file(p)
                .map_err(|e| open_err(format!("{}: {e}", p.display())))?,
            None => {
                let mut c = zenoh::Config::default();
                c.insert_json5("scouting/multicast/enabled", "false")
                    .map_err(open_err)?;
                c
            }
        };
        cfg.insert_json5("mode", "\"peer\"").map_err(open_err)?;
        let list = |v: &[String]| serde_json_list(v);
        if !ep.listen.is_empty() || ep.config_file.is_none() {
            cfg.insert_json5("listen/endpoints", &list(&ep.listen))
                .map_err(open_err)?;
        }
        if !ep.connect.is_empty() || ep.config_file.is_none() {
            cfg.insert_json5("connect/endpoints", &list(&ep.connect))
                .map_err(open_err)?;
        }
        let session = zenoh::open(cfg).wait().map_err(open_err)?;
        Ok(Self { session })
    }
}

fn port_err(topic: &str, e: impl std::fmt::Display) -> BusError {
    BusError::Port {
        transport: T,
        topic: topic.into(),
        message: e.to_string(),
    }
}

fn serde_json_list(v: &[String]) -> String {
    let items: Vec<String> = v
        .iter()
        .map(|s| format!("\"{}\"", s.replace('"', "")))
        .collect();
    format!("[{}]", items.join(","))
}

/// The last payload of a topic, shared with the queryable that serves it.
type LastPayload = Arc<Mutex<Option<Vec<u8>>>>;

struct ZPub {
    key: String,
    p: zenoh::pubsub::Publisher<'static>,
    /// For `run/start`: the last payload and the queryable that serves it.
    last: Option<(LastPayload, zenoh::query::Queryable<()>)>,
}

impl Publisher for ZPub {
    fn send(&mut self, bytes: &[u8]) -> Result<(), BusError> {
        if let Some((last, _)) = &self.last {
            if let Ok(mut l) = last.lock() {
                *l = Some(bytes.to_vec());
            }
        }
        self.p
            .put(bytes.to_vec())
            .wait()
            .map_err(|e| BusError::Send {
                transport: T,
                topic: self.key.clone(),
                message: e.to_string(),
            })
    }

    fn subscribers(&self) -> usize {
        self.p
            .matching_status()
            .wait()
            .map_or(0, |m| m.matching() as usize)
    }
}

enum Handler {
    Fifo(zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>),
    Ring(zenoh::pubsub::Subscriber<RingChannelHandler<Sample>>),
}

struct ZSub {
    pattern: String,
    h: Handler,
    /// Replies to the `run/start` query, served first.
    queued: VecDeque<(String, Vec<u8>)>,
}

impl Subscriber for ZSub {
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<(String, Vec<u8>)>, BusError> {
        if let Some(m) = self.queued.pop_front() {
            return Ok(Some(m));
        }
        let r = match &self.h {
            Handler::Fifo(s) => s.handler().recv_timeout(timeout),
            Handler::Ring(s) => s.handler().recv_timeout(timeout),
        };
        match r {
            Ok(Some(s)) => Ok(Some((
                s.key_expr().as_str().to_string(),
                s.payload().to_bytes().into_owned(),
            ))),
            Ok(None) => Ok(None),
            Err(e) => Err(BusError::Receive {
                transport: T,
                topic: self.pattern.clone(),
                message: e.to_string(),
            }),
        }
    }
}

impl Bus for ZenohBus {
    fn name(&self) -> &'static str {
        T
    }

    fn publisher(&self, topic: &Topic) -> Result<Box<dyn Publisher>, BusError> {
        let key = topic.key();
        let p = self
            .session
            .declare_publisher(key.clone())
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(|e| port_err(&key, e))?;
        let last = if topic.stream() == streams::RUN_START {
            let store: LastPayload = Arc::default();
            let serve = store.clone();
            let reply_key = key.clone();
            let q = self
                .session
                .declare_queryable(key.clone())
                .callback(move |query| {
                    let bytes = serve.lock().ok().and_then(|l| l.clone());
                    if let Some(b) = bytes {
                        if let Err(e) = query.reply(reply_key.clone(), b).wait() {
                            tracing::warn!("run/start reply failed: {e}");
                        }
                    }
                })
                .wait()
                .map_err(|e| port_err(&key, e))?;
            Some((store, q))
        } else {
            None
        };
        Ok(Box::new(ZPub { key, p, last }))
    }

    fn subscriber(
        &self,
        pattern: &TopicPattern,
        delivery: Delivery,
    ) -> Result<Box<dyn Subscriber>, BusError> {
        let pat = pattern.as_str().to_string();
        let err = |e: zenoh::Error| port_err(&pat, e);
        let b = self.session.declare_subscriber(pat.clone());
        let h = match delivery {
            Delivery::Lossless => Handler::Fifo(b.with(FifoChannel::new(256)).wait().map_err(err)?),
            Delivery::Lossy => Handler::Ring(b.with(RingChannel::new(8)).wait().map_err(err)?),
        };
        let mut queued = VecDeque::new();
        let probe = format!("{}/{}", "grains/x", streams::RUN_START);
        let covers_start =
            pattern.matches(&probe) || pat.ends_with(streams::RUN_START) || pat.ends_with("**");
        if covers_start {
            if let Ok(replies) = self
                .session
                .get(pat.clone())
                .timeout(Duration::from_millis(500))
                .wait()
            {
                while let Ok(reply) = replies.recv() {
                    if let Ok(sample) = reply.result() {
                        let k = sample.key_expr().as_str().to_string();
                        if k.ends_with(streams::RUN_START) {
                            queued.push_back((k, sample.payload().to_bytes().into_owned()));
                        }
                    }
                }
            }
        }
        Ok(Box::new(ZSub {
            pattern: pat,
            h,
            queued,
        }))
    }
}
