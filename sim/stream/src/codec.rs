//! Encoding: one message = one Arrow IPC stream (schema with the header in its metadata, one
//! record batch, end-of-stream), decodable with `pyarrow.ipc.open_stream` alone.

use crate::header::Header;
use arrow::array::RecordBatch;
use arrow::datatypes::Schema;
use arrow::ipc::reader::StreamReader;
use arrow::ipc::writer::StreamWriter;
use std::sync::Arc;

/// A decoded message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Header.
    pub header: Header,
    /// Payload.
    pub batch: RecordBatch,
}

impl Message {
    /// The message a subscriber decodes when `batch` is published on `stream` of run `run_id`
    /// as message `seq` at `step` (simulation time `step × dt`, publication time `wall_time`):
    /// the bytes go through the same encoder and decoder as on the bus. For synthetic streams
    /// in tests.
    pub fn synthetic(
        run_id: &str,
        stream: &str,
        (seq, step): (u64, u64),
        dt: f64,
        wall_time: f64,
        batch: &RecordBatch,
    ) -> Result<Self, EncodeError> {
        let header = Header {
            run_id: run_id.into(),
            stream: stream.into(),
            seq,
            step,
            time: step as f64 * dt,
            wall_time,
        };
        decode(&encode(&header, batch)?).map_err(|e| EncodeError(e.to_string()))
    }
}

/// A payload that is not a grains message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// Not an Arrow IPC stream.
    #[error("not an Arrow IPC stream: {0}")]
    Arrow(String),
    /// No record batch in the stream.
    #[error("Arrow IPC stream holds no record batch")]
    Empty,
    /// Header missing or malformed.
    #[error("bad header: {0}")]
    Header(String),
}

/// An encoding failure (a schema that does not match its columns).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot encode message: {0}")]
pub struct EncodeError(pub String);

/// Encodes `batch` with `header` into Arrow IPC stream bytes, appended to `out`.
pub fn encode_into(
    header: &Header,
    batch: &RecordBatch,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    let mut meta = batch.schema().metadata().clone();
    header.to_metadata(&mut meta);
    let schema = Arc::new(Schema::new_with_metadata(
        batch.schema().fields().clone(),
        meta,
    ));
    let batch = batch
        .clone()
        .with_schema(schema.clone())
        .map_err(|e| EncodeError(e.to_string()))?;
    let mut w = StreamWriter::try_new(out, &schema).map_err(|e| EncodeError(e.to_string()))?;
    w.write(&batch).map_err(|e| EncodeError(e.to_string()))?;
    w.finish().map_err(|e| EncodeError(e.to_string()))?;
    Ok(())
}

/// Encodes into a new buffer.
pub fn encode(header: &Header, batch: &RecordBatch) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::with_capacity(batch.get_array_memory_size() + 1024);
    encode_into(header, batch, &mut out)?;
    Ok(out)
}

/// Decodes message bytes.
pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
    let mut r = StreamReader::try_new(std::io::Cursor::new(bytes), None)
        .map_err(|e| DecodeError::Arrow(e.to_string()))?;
    let header = Header::from_metadata(r.schema().metadata()).map_err(DecodeError::Header)?;
    let batch = r
        .next()
        .ok_or(DecodeError::Empty)?
        .map_err(|e| DecodeError::Arrow(e.to_string()))?;
    Ok(Message { header, batch })
}
