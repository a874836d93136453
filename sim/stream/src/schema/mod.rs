//! Arrow schemas, one file per topic, and helpers shared by them. Each topic's batch is built from
//! and read back into a plain Rust type; the header travels in the schema metadata.

pub mod analysis;
pub mod checkpoint;
pub mod checkpoint_fluid;
pub mod contacts;
pub mod fluid;
pub mod frame_hydro;
pub mod frame_pairs;
pub mod frame_stress;
pub mod log;
pub mod particles;
pub mod run_end;
pub mod run_start;

use arrow::array::{
    Array, ArrayRef, Float32Array, Float64Array, RecordBatch, StringArray, UInt32Array,
    UInt64Array, UInt8Array,
};
use arrow::datatypes::{DataType, Field, Schema};
use std::collections::HashMap;
use std::sync::Arc;

/// A batch that does not have the columns its topic needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("topic {topic}: {message}")]
pub struct SchemaError {
    /// Topic stream.
    pub topic: &'static str,
    /// What is missing or wrong.
    pub message: String,
}

pub(crate) fn f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, false)
}

pub(crate) fn batch(
    topic: &'static str,
    cols: Vec<(Field, ArrayRef)>,
    meta: HashMap<String, String>,
) -> Result<RecordBatch, SchemaError> {
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = cols.into_iter().unzip();
    let schema = Arc::new(Schema::new_with_metadata(fields, meta));
    RecordBatch::try_new(schema, arrays).map_err(|e| SchemaError {
        topic,
        message: e.to_string(),
    })
}

pub(crate) fn col<'a, T: 'static>(
    b: &'a RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<&'a T, SchemaError> {
    b.column_by_name(name)
        .ok_or_else(|| SchemaError {
            topic,
            message: format!("column '{name}' missing"),
        })?
        .as_any()
        .downcast_ref::<T>()
        .ok_or_else(|| SchemaError {
            topic,
            message: format!("column '{name}' has the wrong type"),
        })
}

pub(crate) fn f64s(
    b: &RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<Vec<f64>, SchemaError> {
    Ok(col::<Float64Array>(b, topic, name)?.values().to_vec())
}

pub(crate) fn u64s(
    b: &RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<Vec<u64>, SchemaError> {
    Ok(col::<UInt64Array>(b, topic, name)?.values().to_vec())
}

pub(crate) fn u32s(
    b: &RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<Vec<u32>, SchemaError> {
    Ok(col::<UInt32Array>(b, topic, name)?.values().to_vec())
}

pub(crate) fn u8s(
    b: &RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<Vec<u8>, SchemaError> {
    Ok(col::<UInt8Array>(b, topic, name)?.values().to_vec())
}

pub(crate) fn strings(
    b: &RecordBatch,
    topic: &'static str,
    name: &str,
) -> Result<Vec<String>, SchemaError> {
    let a = col::<StringArray>(b, topic, name)?;
    Ok((0..a.len()).map(|k| a.value(k).to_string()).collect())
}

pub(crate) fn meta<'a>(
    b: &'a RecordBatch,
    topic: &'static str,
    key: &str,
) -> Result<&'a str, SchemaError> {
    b.schema_ref()
        .metadata()
        .get(key)
        .map(String::as_str)
        .ok_or_else(|| SchemaError {
            topic,
            message: format!("metadata '{key}' missing"),
        })
}

pub(crate) fn arr_f64(v: Vec<f64>) -> ArrayRef {
    Arc::new(Float64Array::from(v))
}

pub(crate) fn arr_f32(v: Vec<f32>) -> ArrayRef {
    Arc::new(Float32Array::from(v))
}
