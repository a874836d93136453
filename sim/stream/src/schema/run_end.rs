//! `run/end`: how the run ended (completed | interrupted | unstable | failed), with a message,
//! the steps taken, the wall time, and one row per topic with the number of messages sent.

use super::{batch, meta, strings, u64s, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, StringArray, UInt64Array};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "run/end";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Ran all its steps.
    Completed,
    /// Stopped by Ctrl-C or SIGTERM.
    Interrupted,
    /// Stopped by a guard.
    Unstable,
    /// Stopped by an error (I/O, a lost lossless subscriber).
    Failed,
}

impl Status {
    /// One-word name.
    pub fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Interrupted => "interrupted",
            Status::Unstable => "unstable",
            Status::Failed => "failed",
        }
    }

    /// Exit code of `grains run` for this status (STYLE §2.9).
    pub fn exit_code(self) -> u8 {
        match self {
            Status::Completed => 0,
            Status::Failed => 1,
            Status::Unstable => 3,
            Status::Interrupted => 130,
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [
            Status::Completed,
            Status::Interrupted,
            Status::Unstable,
            Status::Failed,
        ]
        .into_iter()
        .find(|x| x.name() == s)
    }
}

/// The end of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEnd {
    /// Status.
    pub status: Status,
    /// Diagnosis or note.
    pub message: String,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the run [s].
    pub wall_seconds: f64,
    /// Messages sent per topic stream (this message excluded).
    pub counts: Vec<(String, u64)>,
}

/// Encodes the end record.
pub fn encode(r: &RunEnd) -> Result<RecordBatch, SchemaError> {
    let mut m = HashMap::new();
    m.insert("grains.status".into(), r.status.name().into());
    m.insert("grains.message".into(), r.message.clone());
    m.insert("grains.steps".into(), r.steps.to_string());
    m.insert(
        "grains.wall_seconds".into(),
        format!("{:?}", r.wall_seconds),
    );
    let cols: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("stream", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(
                r.counts.iter().map(|c| c.0.as_str()),
            )),
        ),
        (
            Field::new("messages", DataType::UInt64, false),
            Arc::new(UInt64Array::from(
                r.counts.iter().map(|c| c.1).collect::<Vec<_>>(),
            )),
        ),
    ];
    batch(T, cols, m)
}

/// Decodes the end record.
pub fn decode(b: &RecordBatch) -> Result<RunEnd, SchemaError> {
    let bad = |k: &str| SchemaError {
        topic: T,
        message: format!("metadata '{k}' malformed"),
    };
    Ok(RunEnd {
        status: Status::parse(meta(b, T, "grains.status")?).ok_or_else(|| bad("grains.status"))?,
        message: meta(b, T, "grains.message")?.to_string(),
        steps: meta(b, T, "grains.steps")?
            .parse()
            .map_err(|_| bad("grains.steps"))?,
        wall_seconds: meta(b, T, "grains.wall_seconds")?
            .parse()
            .map_err(|_| bad("grains.wall_seconds"))?,
        counts: strings(b, T, "stream")?
            .into_iter()
            .zip(u64s(b, T, "messages")?)
            .collect(),
    })
}
