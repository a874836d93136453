//! grains-analyzers: the `Analyzer` trait, the harness that runs an analyzer as its own process
//! on the live bus or over an MCAP file, and one file per analyzer. It may depend on grains-core
//! (theory, geometry) and grains-stream.
//!
//! Not built yet: the analyzer issue fills it.
