//! Building an output table column by column, with `source_seq` and `source_step` prepended.

use crate::analyzer::{AnalyzerError, Output};
use arrow::array::{ArrayRef, Float64Array, UInt64Array, UInt8Array};
use arrow::datatypes::{DataType, Field};
use grains_stream::header::Header;
use grains_stream::schema::analysis::with_source;
use std::sync::Arc;

/// Columns of one output table.
#[derive(Default)]
pub struct Table {
    cols: Vec<(Field, ArrayRef)>,
}

impl Table {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a float column.
    pub fn f64(mut self, name: &str, v: Vec<f64>) -> Self {
        self.cols.push((
            Field::new(name, DataType::Float64, false),
            Arc::new(Float64Array::from(v)),
        ));
        self
    }

    /// Adds an unsigned column.
    pub fn u64(mut self, name: &str, v: Vec<u64>) -> Self {
        self.cols.push((
            Field::new(name, DataType::UInt64, false),
            Arc::new(UInt64Array::from(v)),
        ));
        self
    }

    /// Adds a flag column (0/1).
    pub fn flag(mut self, name: &str, v: Vec<bool>) -> Self {
        self.cols.push((
            Field::new(name, DataType::UInt8, false),
            Arc::new(UInt8Array::from(
                v.into_iter().map(u8::from).collect::<Vec<_>>(),
            )),
        ));
        self
    }

    /// The output `name` for the frame of `header`.
    pub fn output(self, name: &str, header: &Header) -> Result<Output, AnalyzerError> {
        Ok(Output {
            name: name.to_string(),
            batch: with_source(header.seq, header.step, self.cols)?,
        })
    }
}
