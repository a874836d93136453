//! iceoryx2 transport: one publish-subscribe service of `[u8]` per topic, zero copy, no daemon.
//!
//! Each topic has two services: `<key>` for lossy subscribers (safe overflow: a slow reader
//! loses the oldest samples, the publisher never waits) and `<key>!lossless` for lossless ones
//! (no overflow, the publisher retries until delivered). The publisher writes to the lossless
//! service only while it has subscribers. `run/start` keeps a history of one sample, so a
//! subscriber that joins late receives the run description on connecting. Subscribers with a
//! wildcard pattern discover matching services by listing them every 100 ms.

use crate::bus::{Bus, BusError, Delivery, Publisher, Subscriber};
use crate::topic::{streams, Topic, TopicPattern};
use iceoryx2::port::publisher::Publisher as IoxPublisher;
use iceoryx2::port::subscriber::Subscriber as IoxSubscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;
use std::time::{Duration, Instant};

const T: &str = "iox2";
const LOSSLESS: &str = "!lossless";

type Factory = PortFactory<ipc::Service, [u8], ()>;
type Port = IoxSubscriber<ipc::Service, [u8], ()>;

/// The iceoryx2 bus of this process.
pub struct Iox2Bus {
    node: Node<ipc::Service>,
}

impl Iox2Bus {
    /// Creates the process's iceoryx2 node.
    pub fn open() -> Result<Self, BusError> {
        // iceoryx2 warns when no config file exists; the defaults are what grains wants.
        set_log_level_from_env_or(LogLevel::Error);
        Ok(Self { node: new_node()? })
    }

    fn service(&self, name: &str, lossless: bool, history: usize) -> Result<Factory, BusError> {
        let sn: ServiceName = name.try_into().map_err(|e| port_err(name, e))?;
        self.node
            .service_builder(&sn)
            .publish_subscribe::<[u8]>()
            .enable_safe_overflow(!lossless)
            .subscriber_max_buffer_size(if lossless { 64 } else { 8 })
            .history_size(history)
            .max_subscribers(32)
            .max_publishers(4)
            .open_or_create()
            .map_err(|e| port_err(name, e))
    }
}

fn new_node() -> Result<Node<ipc::Service>, BusError> {
    NodeBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| BusError::Open {
            transport: T,
            message: format!("{e:?}"),
        })
}

fn port_err(topic: &str, e: impl std::fmt::Debug) -> BusError {
    BusError::Port {
        transport: T,
        topic: topic.into(),
        message: format!("{e:?}"),
    }
}

struct IoxPub {
    key: String,
    last_clean: Instant,
    lossy: (Factory, IoxPublisher<ipc::Service, [u8], ()>),
    lossless: (Factory, IoxPublisher<ipc::Service, [u8], ()>),
}

/// How long a lossless send waits for a full subscriber before it gives up with an error (the
/// recorder died or hangs): the run then ends as failed instead of blocking forever.
pub const LOSSLESS_PATIENCE: Duration = Duration::from_secs(5);

fn publisher_of(
    f: &Factory,
    key: &str,
    lossless: bool,
) -> Result<IoxPublisher<ipc::Service, [u8], ()>, BusError> {
    let b = f
        .publisher_builder()
        .initial_max_slice_len(1 << 20)
        .allocation_strategy(AllocationStrategy::PowerOfTwo);
    let b = if lossless {
        b.backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .set_backpressure_handler(|info: &iceoryx2::port::BackpressureInfo| {
                if info.elapsed_time < LOSSLESS_PATIENCE {
                    std::thread::sleep(Duration::from_micros(50));
                    iceoryx2::port::BackpressureAction::Retry
                } else {
                    iceoryx2::port::BackpressureAction::DiscardDataAndFail
                }
            })
    } else {
        b.backpressure_strategy(BackpressureStrategy::DiscardData)
    };
    b.create().map_err(|e| port_err(key, e))
}

/// Removes what processes that died (kill -9) left behind, so their subscribers stop counting.
fn clean_dead_nodes() {
    let _ = Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(dead) = state {
            let _ = dead.try_remove_stale_resources();
        }
        CallbackProgression::Continue
    });
}

fn send_on(
    p: &IoxPublisher<ipc::Service, [u8], ()>,
    key: &str,
    bytes: &[u8],
) -> Result<(), BusError> {
    let err = |e: &dyn std::fmt::Debug| BusError::Send {
        transport: T,
        topic: key.into(),
        message: format!("{e:?}"),
    };
    let sample = p.loan_slice_uninit(bytes.len()).map_err(|e| err(&e))?;
    let sample = sample.write_from_slice(bytes);
    sample.send().map_err(|e| err(&e))?;
    Ok(())
}

impl Publisher for IoxPub {
    fn send(&mut self, bytes: &[u8]) -> Result<(), BusError> {
        if self.lossless.0.dynamic_config().number_of_subscribers() > 0 {
            send_on(&self.lossless.1, &self.key, bytes)?;
        }
        send_on(&self.lossy.1, &self.key, bytes)
    }

    fn subscribers(&self) -> usize {
        self.lossy.0.dynamic_config().number_of_subscribers()
            + self.lossless.0.dynamic_config().number_of_subscribers()
    }

    fn lossless_subscribers(&self) -> usize {
        self.lossless.0.dynamic_config().number_of_subscribers()
    }

    fn refresh(&mut self) {
        if self.last_clean.elapsed() > Duration::from_secs(1)
            && self.lossless.0.dynamic_config().number_of_subscribers() > 0
        {
            clean_dead_nodes();
            self.last_clean = Instant::now();
        }
        // Delivers the history (run/start) to subscribers that connected since the last send.
        let _ = self.lossy.1.update_connections();
        let _ = self.lossless.1.update_connections();
    }
}

struct IoxSub {
    pattern: TopicPattern,
    delivery: Delivery,
    bus_node: Node<ipc::Service>,
    ports: Vec<(String, Factory, Port)>,
    last_scan: Option<Instant>,
    next: usize,
}

impl IoxSub {
    fn scan(&mut self) -> Result<(), BusError> {
        if self
            .last_scan
            .is_some_and(|t| t.elapsed() < Duration::from_millis(100))
        {
            return Ok(());
        }
        self.last_scan = Some(Instant::now());
        let mut names = Vec::new();
        ipc::Service::list(Config::global_config(), |s| {
            names.push(s.static_details.name().as_str().to_string());
            CallbackProgression::Continue
        })
        .map_err(|e| BusError::Receive {
            transport: T,
            topic: self.pattern.as_str().into(),
            message: format!("{e:?}"),
        })?;
        // run/end last: whoever counts our run/end subscription finds every other port in place.
        names.sort_by_key(|n| n.trim_end_matches(LOSSLESS).ends_with(streams::RUN_END));
        for name in names {
            let (key, lossless) = match name.strip_suffix(LOSSLESS) {
                Some(k) => (k.to_string(), true),
                None => (name.clone(), false),
            };
            if lossless != (self.delivery == Delivery::Lossless) || !self.pattern.matches(&key) {
                continue;
            }
            if self.ports.iter().any(|p| p.0 == key) {
                continue;
            }
            let Ok(sn) = ServiceName::new(&name) else {
                continue;
            };
            let Ok(f) = self
                .bus_node
                .service_builder(&sn)
                .publish_subscribe::<[u8]>()
                .open()
            else {
                continue;
            };
            match f.subscriber_builder().create() {
                Ok(s) => self.ports.push((key, f, s)),
                Err(e) => tracing::warn!(topic = %key, error = ?e, "cannot subscribe"),
            }
        }
        Ok(())
    }
}

impl Subscriber for IoxSub {
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<(String, Vec<u8>)>, BusError> {
        let mut got = None;
        self.recv_with(timeout, &mut |k, b| got = Some((k.to_string(), b.to_vec())))?;
        Ok(got)
    }

    fn recv_with(
        &mut self,
        timeout: Duration,
        f: &mut dyn FnMut(&str, &[u8]),
    ) -> Result<bool, BusError> {
        let t0 = Instant::now();
        loop {
            self.scan()?;
            let n = self.ports.len();
            for k in 0..n {
                let idx = (self.next + k) % n;
                let (key, _, port) = &self.ports[idx];
                match port.receive() {
                    Ok(Some(sample)) => {
                        self.next = (idx + 1) % n.max(1);
                        f(key, sample.payload());
                        return Ok(true);
                    }
                    Ok(None) => {}
                    Err(e) => {
                        return Err(BusError::Receive {
                            transport: T,
                            topic: key.clone(),
                            message: format!("{e:?}"),
                        })
                    }
                }
            }
            if t0.elapsed() >= timeout {
                return Ok(false);
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
}

impl Bus for Iox2Bus {
    fn name(&self) -> &'static str {
        T
    }

    fn publisher(&self, topic: &Topic) -> Result<Box<dyn Publisher>, BusError> {
        let key = topic.key();
        let history = if topic.stream() == streams::RUN_START {
            1
        } else {
            0
        };
        let lossy = self.service(&key, false, history)?;
        let lossless = self.service(&format!("{key}{LOSSLESS}"), true, history)?;
        let lp = publisher_of(&lossy, &key, false)?;
        let lq = publisher_of(&lossless, &key, true)?;
        Ok(Box::new(IoxPub {
            key,
            last_clean: Instant::now(),
            lossy: (lossy, lp),
            lossless: (lossless, lq),
        }))
    }

    fn subscriber(
        &self,
        pattern: &TopicPattern,
        delivery: Delivery,
    ) -> Result<Box<dyn Subscriber>, BusError> {
        // Each subscriber owns a node, so it can open services on its own while it lives.
        let node = new_node()?;
        Ok(Box::new(IoxSub {
            pattern: pattern.clone(),
            delivery,
            bus_node: node,
            ports: Vec::new(),
            last_scan: None,
            next: 0,
        }))
    }
}
