//! Transports: one file each. `memory` for unit tests, `iox2` (shared memory, one host, no
//! daemon) and `zenoh` (across processes and hosts, and to non-Rust clients).

pub mod iox2;
pub mod memory;
pub mod zenoh;
