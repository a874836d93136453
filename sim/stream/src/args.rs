//! `BusArgs`: the bus flags every grains binary that joins the bus flattens into its CLI
//! (as zenoh's `CommonArgs`): `--bus`, `--zenoh-listen`, `--zenoh-connect`, `--zenoh-config`.
//! Defaults stay on loopback with multicast scouting off.

use crate::bus::{Bus, BusError, Delivery, Publisher, Subscriber};
use crate::topic::{Topic, TopicPattern};
use crate::transport::iox2::Iox2Bus;
use crate::transport::memory::MemoryBus;
use crate::transport::zenoh::{ZenohBus, ZenohEndpoints};
use std::path::PathBuf;
use std::time::Duration;

/// Default zenoh endpoint of a publishing run.
pub const DEFAULT_ZENOH: &str = "tcp/127.0.0.1:7447";

/// Which side of the bus a process is on; decides the zenoh defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// `grains run`: listens on `tcp/127.0.0.1:7447` by default.
    Publisher,
    /// Consumers: connect to `tcp/127.0.0.1:7447` by default.
    Consumer,
}

/// Bus flags.
#[derive(Debug, Clone, clap::Args)]
pub struct BusArgs {
    /// Transport: iox2 (shared memory, this host), zenoh (processes, hosts, Python), iox2+zenoh
    /// (publish on both; subscribe on iox2), or memory (in-process, tests only).
    #[arg(long, default_value = "iox2", value_parser = ["iox2", "zenoh", "iox2+zenoh", "memory"])]
    pub bus: String,
    /// zenoh endpoint to listen on (repeatable). Default for `grains run`: tcp/127.0.0.1:7447.
    #[arg(long = "zenoh-listen", value_name = "ENDPOINT")]
    pub zenoh_listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable). Default for consumers: tcp/127.0.0.1:7447.
    #[arg(long = "zenoh-connect", value_name = "ENDPOINT")]
    pub zenoh_connect: Vec<String>,
    /// zenoh JSON5 configuration file (applied before the flags above).
    #[arg(long = "zenoh-config", value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
}

impl BusArgs {
    /// Opens the selected bus for a process in role `role`.
    pub fn open(&self, role: Role) -> Result<Box<dyn Bus>, BusError> {
        let ep = || {
            let mut e = ZenohEndpoints {
                listen: self.zenoh_listen.clone(),
                connect: self.zenoh_connect.clone(),
                config_file: self.zenoh_config.clone(),
            };
            if e.config_file.is_none() && e.listen.is_empty() && e.connect.is_empty() {
                match role {
                    Role::Publisher => e.listen.push(DEFAULT_ZENOH.into()),
                    Role::Consumer => e.connect.push(DEFAULT_ZENOH.into()),
                }
            }
            e
        };
        Ok(match self.bus.as_str() {
            "iox2" => Box::new(Iox2Bus::open()?),
            "zenoh" => Box::new(ZenohBus::open(&ep())?),
            "iox2+zenoh" => Box::new(Both {
                iox2: Iox2Bus::open()?,
                zenoh: ZenohBus::open(&ep())?,
            }),
            "memory" => Box::new(MemoryBus::new(64)),
            other => {
                return Err(BusError::Open {
                    transport: "bus",
                    message: format!(
                        "unknown bus '{other}'; known: iox2, zenoh, iox2+zenoh, memory"
                    ),
                })
            }
        })
    }

    /// The flags as command-line arguments, for launching child processes on the same bus.
    pub fn to_args(&self, role: Role) -> Vec<String> {
        let mut v = vec!["--bus".to_string(), self.bus.clone()];
        if let Some(c) = &self.zenoh_config {
            v.extend(["--zenoh-config".into(), c.display().to_string()]);
        }
        // Children connect to where the publisher listens.
        let targets = if role == Role::Consumer && !self.zenoh_listen.is_empty() {
            &self.zenoh_listen
        } else {
            &self.zenoh_connect
        };
        for c in targets {
            v.extend(["--zenoh-connect".into(), c.clone()]);
        }
        v
    }
}

/// Publishes on both transports, subscribes on iceoryx2.
struct Both {
    iox2: Iox2Bus,
    zenoh: ZenohBus,
}

struct BothPub(Box<dyn Publisher>, Box<dyn Publisher>);

impl Publisher for BothPub {
    fn send(&mut self, bytes: &[u8]) -> Result<(), BusError> {
        self.0.send(bytes)?;
        self.1.send(bytes)
    }
    fn subscribers(&self) -> usize {
        self.0.subscribers() + self.1.subscribers()
    }
    fn lossless_subscribers(&self) -> usize {
        self.0.lossless_subscribers()
    }
}

impl Bus for Both {
    fn name(&self) -> &'static str {
        "iox2+zenoh"
    }
    fn publisher(&self, topic: &Topic) -> Result<Box<dyn Publisher>, BusError> {
        Ok(Box::new(BothPub(
            self.iox2.publisher(topic)?,
            self.zenoh.publisher(topic)?,
        )))
    }
    fn subscriber(
        &self,
        pattern: &TopicPattern,
        delivery: Delivery,
    ) -> Result<Box<dyn Subscriber>, BusError> {
        self.iox2.subscriber(pattern, delivery)
    }
}

/// Poll interval consumers use when they have nothing else to do.
pub const POLL: Duration = Duration::from_millis(50);
