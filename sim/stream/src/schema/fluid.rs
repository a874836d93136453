//! `frame/fluid`: the fluid velocity on the periodic grid, f32, one row per cell in x-fastest
//! order, with the grid size and spacing in the metadata. Filled by the gas-solid effect.

use super::{arr_f32, batch, meta, SchemaError};
use arrow::array::{Float32Array, RecordBatch};
use arrow::datatypes::{DataType, Field};
use std::collections::HashMap;

const T: &str = "frame/fluid";

/// A fluid frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidFrame {
    /// Cells per axis.
    pub n: [usize; 3],
    /// Grid spacing [m].
    pub spacing: [f64; 3],
    /// Velocity components, x-fastest [m/s].
    pub u: [Vec<f32>; 3],
}

/// Encodes a fluid frame.
pub fn encode(f: &FluidFrame) -> Result<RecordBatch, SchemaError> {
    let mut m = HashMap::new();
    m.insert(
        "grains.grid".into(),
        format!("{} {} {}", f.n[0], f.n[1], f.n[2]),
    );
    m.insert(
        "grains.spacing".into(),
        format!("{:?} {:?} {:?}", f.spacing[0], f.spacing[1], f.spacing[2]),
    );
    let cols = ["u_x", "u_y", "u_z"]
        .iter()
        .zip(&f.u)
        .map(|(n, v)| (Field::new(*n, DataType::Float32, false), arr_f32(v.clone())))
        .collect();
    batch(T, cols, m)
}

/// Decodes a fluid frame.
pub fn decode(b: &RecordBatch) -> Result<FluidFrame, SchemaError> {
    let bad = |m: &str| SchemaError {
        topic: T,
        message: m.to_string(),
    };
    let n: Vec<usize> = meta(b, T, "grains.grid")?
        .split_whitespace()
        .map(|s| s.parse().map_err(|_| bad("bad grid")))
        .collect::<Result<_, _>>()?;
    let s: Vec<f64> = meta(b, T, "grains.spacing")?
        .split_whitespace()
        .map(|s| s.parse().map_err(|_| bad("bad spacing")))
        .collect::<Result<_, _>>()?;
    if n.len() != 3 || s.len() != 3 {
        return Err(bad("grid and spacing need three values"));
    }
    let get = |c: &str| -> Result<Vec<f32>, SchemaError> {
        Ok(super::col::<Float32Array>(b, T, c)?.values().to_vec())
    };
    Ok(FluidFrame {
        n: [n[0], n[1], n[2]],
        spacing: [s[0], s[1], s[2]],
        u: [get("u_x")?, get("u_y")?, get("u_z")?],
    })
}
