//! `analysis/<name>`: an analyzer's output. Any columns the analyzer defines, plus `seq` and
//! `step` of the source frame in the first two columns so rows can be joined back to frames.

use super::{batch, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, UInt64Array};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

/// Prepends the source frame's `seq` and `step` to an analyzer's columns (one row per value).
pub fn with_source(
    seq: u64,
    step: u64,
    cols: Vec<(Field, ArrayRef)>,
) -> Result<RecordBatch, SchemaError> {
    let n = cols.first().map_or(1, |c| c.1.len());
    let mut all: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("source_seq", DataType::UInt64, false),
            Arc::new(UInt64Array::from(vec![seq; n])),
        ),
        (
            Field::new("source_step", DataType::UInt64, false),
            Arc::new(UInt64Array::from(vec![step; n])),
        ),
    ];
    all.extend(cols);
    batch("analysis", all, HashMap::new())
}
