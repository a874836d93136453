//! MCAP writing and reading of grains messages: one channel per topic key, the topic's Arrow
//! schema in the schema record, the message bytes verbatim.

use anyhow::{Context, Result};
use grains_stream::codec::Message;
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Message encoding of grains channels: one Arrow IPC stream per message.
pub const MESSAGE_ENCODING: &str = "arrow.ipc.stream";
/// Schema encoding: the Arrow IPC schema message (an IPC stream without batches).
pub const SCHEMA_ENCODING: &str = "arrow.ipc.schema";

/// Writes one run's messages.
pub struct McapSink {
    path: PathBuf,
    w: Writer<BufWriter<File>>,
    channels: HashMap<String, u16>,
    /// Messages stored per stream.
    pub counts: BTreeMap<String, u64>,
}

fn schema_bytes(m: &Message) -> Result<Vec<u8>> {
    let schema = m.batch.schema();
    let mut out = Vec::new();
    let mut w = arrow::ipc::writer::StreamWriter::try_new(&mut out, &schema)?;
    w.finish()?;
    drop(w);
    Ok(out)
}

impl McapSink {
    /// Creates `path` (fails at once if the directory is not writable).
    pub fn create(path: &Path) -> Result<Self> {
        let f = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let w = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(4 << 20))
            .create(BufWriter::new(f))
            .with_context(|| format!("cannot start MCAP file {}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            w,
            channels: HashMap::new(),
            counts: BTreeMap::new(),
        })
    }

    /// Stores one message verbatim; `m` is its decoded form (for the header and schema).
    pub fn write(&mut self, key: &str, m: &Message, raw: &[u8]) -> Result<()> {
        let id = match self.channels.get(key) {
            Some(&id) => id,
            None => {
                let sid =
                    self.w
                        .add_schema(&m.header.stream, SCHEMA_ENCODING, &schema_bytes(m)?)?;
                let mut meta = BTreeMap::new();
                meta.insert("run_id".to_string(), m.header.run_id.clone());
                let id = self.w.add_channel(sid, key, MESSAGE_ENCODING, &meta)?;
                self.channels.insert(key.to_string(), id);
                id
            }
        };
        let header = MessageHeader {
            channel_id: id,
            sequence: m.header.seq as u32,
            log_time: (m.header.time * 1e9).round().max(0.0) as u64,
            publish_time: (m.header.wall_time * 1e9).round().max(0.0) as u64,
        };
        self.w
            .write_to_known_channel(&header, raw)
            .with_context(|| format!("writing {}", self.path.display()))?;
        *self.counts.entry(m.header.stream.clone()).or_default() += 1;
        Ok(())
    }

    /// Ends the current chunk, so everything so far survives a crash.
    pub fn flush(&mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("flushing {}", self.path.display()))?;
        Ok(())
    }

    /// Writes the summary and index and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.w
            .finish()
            .with_context(|| format!("finishing {}", self.path.display()))?;
        Ok(())
    }
}

/// One stored message.
pub struct Stored {
    /// Topic key.
    pub topic: String,
    /// Log time [ns] (simulation time).
    pub log_time: u64,
    /// Payload, verbatim.
    pub data: Vec<u8>,
}

/// Reads every message of an MCAP file in file order. With `truncated`, a file without summary
/// (a crashed recorder) is read up to its last complete chunk.
pub fn read_all(path: &Path, truncated: bool) -> Result<(Vec<Stored>, Option<String>)> {
    let buf = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let opts = if truncated {
        enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic)
    } else {
        enumset::EnumSet::empty()
    };
    let stream = mcap::MessageStream::new_with_options(&buf, opts)
        .with_context(|| format!("{} is not an MCAP file", path.display()))?;
    let mut out = Vec::new();
    let mut stop = None;
    for m in stream {
        match m {
            Ok(m) => out.push(Stored {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                data: m.data.into_owned(),
            }),
            Err(e) if truncated => {
                stop = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }
    Ok((out, stop))
}
