//! Recovery and export: read a (possibly truncated) `run.mcap` and rewrite it with a summary, or
//! rebuild the Parquet files from it.

use crate::mcap_file::{read_all, McapSink};
use crate::parquet_out::ParquetSinks;
use anyhow::{Context, Result};
use grains_stream::codec::decode;
use std::path::Path;

/// Rewrites `src` (truncated by a crash) into `dst` with every message up to the last complete
/// chunk. Returns the number of messages kept and why reading stopped, if it did.
pub fn recover(src: &Path, dst: &Path) -> Result<(usize, Option<String>)> {
    let (msgs, stop) = read_all(src, true)?;
    let mut sink = McapSink::create(dst)?;
    for m in &msgs {
        let d = decode(&m.data)
            .with_context(|| format!("message on {} is not a grains message", m.topic))?;
        sink.write(&m.topic, &d, &m.data)?;
    }
    sink.finish()?;
    Ok((msgs.len(), stop))
}

/// Rebuilds the Parquet files of a recording into `dir`.
pub fn export(src: &Path, dir: &Path) -> Result<usize> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (msgs, _) = read_all(src, false)?;
    let mut pq = ParquetSinks::new(dir);
    for m in &msgs {
        let d = decode(&m.data)
            .with_context(|| format!("message on {} is not a grains message", m.topic))?;
        pq.write(&d)?;
    }
    pq.finish()?;
    Ok(msgs.len())
}
