//! The header every message carries, inside its Arrow payload (schema metadata), so iceoryx2,
//! zenoh and MCAP carry the same bytes and pyarrow alone can read it.

use std::collections::HashMap;

/// Message format version; bumped when a schema changes incompatibly.
pub const SCHEMA_VERSION: u32 = 1;

/// Header of one message.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Run id.
    pub run_id: String,
    /// Stream part of the topic (`frame/particles`).
    pub stream: String,
    /// Per-topic sequence number, gapless from 0.
    pub seq: u64,
    /// Simulation step.
    pub step: u64,
    /// Simulation time [s].
    pub time: f64,
    /// Wall-clock time of publication [s since the Unix epoch].
    pub wall_time: f64,
}

/// Metadata keys of the header.
pub mod keys {
    /// Run id.
    pub const RUN_ID: &str = "grains.run_id";
    /// Stream.
    pub const STREAM: &str = "grains.stream";
    /// Sequence number.
    pub const SEQ: &str = "grains.seq";
    /// Step.
    pub const STEP: &str = "grains.step";
    /// Simulation time.
    pub const TIME: &str = "grains.time";
    /// Wall time.
    pub const WALL_TIME: &str = "grains.wall_time";
    /// Schema version.
    pub const VERSION: &str = "grains.version";
}

/// Seconds since the Unix epoch now.
pub fn wall_clock() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

impl Header {
    /// Writes the header into schema metadata. Floats are written with `{:?}` (shortest
    /// round-trip form), so decoding gives the same bits.
    pub fn to_metadata(&self, m: &mut HashMap<String, String>) {
        m.insert(keys::RUN_ID.into(), self.run_id.clone());
        m.insert(keys::STREAM.into(), self.stream.clone());
        m.insert(keys::SEQ.into(), self.seq.to_string());
        m.insert(keys::STEP.into(), self.step.to_string());
        m.insert(keys::TIME.into(), format!("{:?}", self.time));
        m.insert(keys::WALL_TIME.into(), format!("{:?}", self.wall_time));
        m.insert(keys::VERSION.into(), SCHEMA_VERSION.to_string());
    }

    /// Reads the header back; `None` names the missing or malformed key.
    pub fn from_metadata(m: &HashMap<String, String>) -> Result<Self, String> {
        let get = |k: &str| m.get(k).ok_or_else(|| format!("header key {k} missing"));
        let num = |k: &str| -> Result<u64, String> {
            get(k)?
                .parse()
                .map_err(|_| format!("header key {k} is not an integer"))
        };
        let flt = |k: &str| -> Result<f64, String> {
            get(k)?
                .parse()
                .map_err(|_| format!("header key {k} is not a number"))
        };
        let v = num(keys::VERSION)?;
        if v != SCHEMA_VERSION as u64 {
            return Err(format!(
                "schema version {v}, this build reads {SCHEMA_VERSION}"
            ));
        }
        Ok(Self {
            run_id: get(keys::RUN_ID)?.clone(),
            stream: get(keys::STREAM)?.clone(),
            seq: num(keys::SEQ)?,
            step: num(keys::STEP)?,
            time: flt(keys::TIME)?,
            wall_time: flt(keys::WALL_TIME)?,
        })
    }
}
