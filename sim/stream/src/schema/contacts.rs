//! `events/contacts`: one row per contact that began or ended during the steps since the last
//! message: step, kind (1 began, 0 ended), the pair's ids, normal relative velocity.

use super::{arr_f64, batch, f64_field, f64s, u64s, u8s, SchemaError};
use arrow::array::{ArrayRef, RecordBatch, UInt64Array, UInt8Array};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

const T: &str = "events/contacts";

/// One event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Step at which it happened.
    pub step: u64,
    /// True when the contact began.
    pub began: bool,
    /// First particle id.
    pub id_i: u64,
    /// Second particle id.
    pub id_j: u64,
    /// Normal relative velocity [m/s] (impact velocity when it began).
    pub v_n: f64,
}

/// Encodes a list of events.
pub fn encode(ev: &[Event]) -> Result<RecordBatch, SchemaError> {
    let cols: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("step", DataType::UInt64, false),
            Arc::new(UInt64Array::from(
                ev.iter().map(|e| e.step).collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("began", DataType::UInt8, false),
            Arc::new(UInt8Array::from(
                ev.iter().map(|e| e.began as u8).collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("id_i", DataType::UInt64, false),
            Arc::new(UInt64Array::from(
                ev.iter().map(|e| e.id_i).collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("id_j", DataType::UInt64, false),
            Arc::new(UInt64Array::from(
                ev.iter().map(|e| e.id_j).collect::<Vec<_>>(),
            )),
        ),
        (
            f64_field("v_n"),
            arr_f64(ev.iter().map(|e| e.v_n).collect()),
        ),
    ];
    batch(T, cols, HashMap::new())
}

/// Decodes events.
pub fn decode(b: &RecordBatch) -> Result<Vec<Event>, SchemaError> {
    let (s, k, i, j, v) = (
        u64s(b, T, "step")?,
        u8s(b, T, "began")?,
        u64s(b, T, "id_i")?,
        u64s(b, T, "id_j")?,
        f64s(b, T, "v_n")?,
    );
    Ok((0..s.len())
        .map(|n| Event {
            step: s[n],
            began: k[n] == 1,
            id_i: i[n],
            id_j: j[n],
            v_n: v[n],
        })
        .collect())
}
