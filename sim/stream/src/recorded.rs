//! Reading a recorded run: every grains message of an MCAP file in file order, up to its last
//! complete chunk (a crashed recording is read as far as it goes). The recorder owns writing;
//! analyzers (`--from`) and the viewer (`grains-view --from`) read through here.

use crate::codec::{decode, DecodeError, Message};
use std::path::{Path, PathBuf};

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordedError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not an MCAP file.
    #[error("{path} is not an MCAP file: {message}")]
    NotMcap {
        /// File.
        path: PathBuf,
        /// What the reader said.
        message: String,
    },
    /// A message that is not a grains message.
    #[error("{path}: message on {topic}: {source}")]
    Message {
        /// File.
        path: PathBuf,
        /// Channel topic.
        topic: String,
        /// Cause.
        source: DecodeError,
    },
}

/// Every grains message of `path`, in file order.
pub fn read_mcap(path: &Path) -> Result<Vec<Message>, RecordedError> {
    let buf = std::fs::read(path).map_err(|source| RecordedError::Io {
        path: path.into(),
        source,
    })?;
    let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    let stream =
        mcap::MessageStream::new_with_options(&buf, opts).map_err(|e| RecordedError::NotMcap {
            path: path.into(),
            message: e.to_string(),
        })?;
    let mut out = Vec::new();
    for m in stream {
        match m {
            Ok(m) => out.push(decode(&m.data).map_err(|source| RecordedError::Message {
                path: path.into(),
                topic: m.channel.topic.clone(),
                source,
            })?),
            Err(e) => {
                tracing::warn!("{}: stopped at {e} (truncated recording?)", path.display());
                break;
            }
        }
    }
    Ok(out)
}
