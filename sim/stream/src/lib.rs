//! grains-stream: message schemas (Arrow), the header, topic names, encode/decode and the `Bus`
//! trait with its iceoryx2, zenoh and in-memory transports (ARCHITECTURE "The stream is the
//! product"). It may depend on grains-core, arrow, iceoryx2 and zenoh.
//!
//! Every message is one Arrow IPC stream whose schema metadata carries the [`header::Header`];
//! the same bytes travel over every transport and into MCAP.
//!
//! ```
//! use grains_stream::bus::{Bus, Delivery, Inlet, Outlet, Received};
//! use grains_stream::schema::log;
//! use grains_stream::topic::TopicPattern;
//! use grains_stream::transport::memory::MemoryBus;
//! use std::time::Duration;
//!
//! let bus = MemoryBus::new(8);
//! let mut inlet = Inlet::new(bus.subscriber(&TopicPattern::new("grains/*/log"), Delivery::Lossless).unwrap());
//! let mut out = Outlet::new(&bus, "demo");
//! out.send("log", 0, 0.0, &log::encode(&[("info".into(), "hello".into())]).unwrap()).unwrap();
//! match inlet.recv_timeout(Duration::from_millis(100)).unwrap() {
//!     Some(Received::Message(m, _)) => assert_eq!(m.header.seq, 0),
//!     other => panic!("{other:?}"),
//! }
//! ```

#![warn(missing_docs)]

pub mod args;
pub mod bus;
pub mod codec;
pub mod header;
pub mod recorded;
pub mod schema;
pub mod topic;
pub mod transport;
