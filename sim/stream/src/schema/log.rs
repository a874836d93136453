//! `log`: warnings and notes of a run, one row per line: level and text.

use super::{batch, strings, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "log";

/// Encodes `(level, text)` lines.
pub fn encode(lines: &[(String, String)]) -> Result<RecordBatch, SchemaError> {
    let cols: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("level", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(
                lines.iter().map(|l| l.0.as_str()),
            )),
        ),
        (
            Field::new("text", DataType::Utf8, false),
            Arc::new(StringArray::from_iter_values(
                lines.iter().map(|l| l.1.as_str()),
            )),
        ),
    ];
    batch(T, cols, HashMap::new())
}

/// Decodes lines.
pub fn decode(b: &RecordBatch) -> Result<Vec<(String, String)>, SchemaError> {
    Ok(strings(b, T, "level")?
        .into_iter()
        .zip(strings(b, T, "text")?)
        .collect())
}
