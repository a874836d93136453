//! In-process bus for unit tests: bounded channels, pattern matching in the publisher.

use crate::bus::{Bus, BusError, Delivery, Publisher, Subscriber};
use crate::topic::{Topic, TopicPattern};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

type Entry = (TopicPattern, Delivery, SyncSender<(String, Vec<u8>)>);

/// An in-memory bus; clones share the same subscribers.
#[derive(Clone, Default)]
pub struct MemoryBus {
    subs: Arc<Mutex<Vec<Entry>>>,
    /// Queue length of each subscriber.
    pub capacity: usize,
}

impl MemoryBus {
    /// A bus whose subscribers queue `capacity` messages.
    pub fn new(capacity: usize) -> Self {
        Self {
            subs: Arc::default(),
            capacity: capacity.max(1),
        }
    }
}

struct MemPub {
    key: String,
    subs: Arc<Mutex<Vec<Entry>>>,
}

impl Publisher for MemPub {
    fn send(&mut self, bytes: &[u8]) -> Result<(), BusError> {
        let mut subs = self.subs.lock().map_err(|_| BusError::Send {
            transport: "memory",
            topic: self.key.clone(),
            message: "poisoned".into(),
        })?;
        subs.retain(|(pat, delivery, tx)| {
            if !pat.matches(&self.key) {
                return true;
            }
            let item = (self.key.clone(), bytes.to_vec());
            match delivery {
                Delivery::Lossless => tx.send(item).is_ok(),
                Delivery::Lossy => !matches!(tx.try_send(item), Err(TrySendError::Disconnected(_))),
            }
        });
        Ok(())
    }

    fn subscribers(&self) -> usize {
        self.subs
            .lock()
            .map_or(0, |s| s.iter().filter(|e| e.0.matches(&self.key)).count())
    }

    fn lossless_subscribers(&self) -> usize {
        self.subs.lock().map_or(0, |s| {
            s.iter()
                .filter(|e| e.0.matches(&self.key) && e.1 == Delivery::Lossless)
                .count()
        })
    }
}

struct MemSub {
    rx: Receiver<(String, Vec<u8>)>,
}

impl Subscriber for MemSub {
    fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<(String, Vec<u8>)>, BusError> {
        match self.rx.recv_timeout(timeout) {
            Ok(m) => Ok(Some(m)),
            Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => Ok(None),
        }
    }
}

impl Bus for MemoryBus {
    fn name(&self) -> &'static str {
        "memory"
    }

    fn publisher(&self, topic: &Topic) -> Result<Box<dyn Publisher>, BusError> {
        Ok(Box::new(MemPub {
            key: topic.key(),
            subs: self.subs.clone(),
        }))
    }

    fn subscriber(
        &self,
        pattern: &TopicPattern,
        delivery: Delivery,
    ) -> Result<Box<dyn Subscriber>, BusError> {
        let (tx, rx) = sync_channel(self.capacity.max(1));
        self.subs
            .lock()
            .map_err(|_| BusError::Port {
                transport: "memory",
                topic: pattern.as_str().into(),
                message: "poisoned".into(),
            })?
            .push((pattern.clone(), delivery, tx));
        Ok(Box::new(MemSub { rx }))
    }
}
