//! grains-stream: message schemas (Arrow), the header, topic names, encode/decode and the `Bus`
//! trait with its iceoryx2, zenoh and in-memory transports (ARCHITECTURE "The stream is the
//! product"). It may depend on grains-core, arrow, iceoryx2 and zenoh.
//!
//! Not built yet: the crate exists so the workspace has its final shape; the stream issue
//! fills it.
