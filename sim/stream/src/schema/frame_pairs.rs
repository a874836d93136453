//! The contact list of a frame: the interacting pairs of the step's last force evaluation and
//! the forces on the first particle of each pair by kind, stored row-aligned with the particles
//! as list columns (CSR: row i lists the partners j > i). Columns `pair_j` (list<u32>) and
//! `pair_fn_{x,y,z}`, `pair_ft_{x,y,z}`, `pair_fc_{x,y,z}` (list<f64>: normal, tangential,
//! cohesive force on i). pyarrow reads them as ordinary list arrays.

use super::SchemaError;
use arrow::array::{Array, ArrayRef, Float64Array, ListArray, RecordBatch, UInt32Array};
use arrow::buffer::OffsetBuffer;
use arrow::datatypes::{DataType, Field};
use grains_core::step::PairForce;
use grains_core::Vec3;
use std::sync::Arc;

const T: &str = "frame/particles";
const VECS: [&str; 3] = ["pair_fn", "pair_ft", "pair_fc"];
const AXES: [&str; 3] = ["x", "y", "z"];

fn list(item: DataType, offsets: &OffsetBuffer<i32>, values: ArrayRef) -> ArrayRef {
    let field = Arc::new(Field::new("item", item, false));
    Arc::new(ListArray::new(field, offsets.clone(), values, None))
}

fn list_field(name: &str, item: DataType) -> Field {
    Field::new(
        name,
        DataType::List(Arc::new(Field::new("item", item, false))),
        false,
    )
}

/// Appends the contact-list columns for `n` particles; `pairs` must be sorted by (i, j).
pub fn encode(n: usize, pairs: &[PairForce], cols: &mut Vec<(Field, ArrayRef)>) {
    let mut counts = vec![0usize; n];
    for p in pairs {
        counts[p.i as usize] += 1;
    }
    let offsets = OffsetBuffer::<i32>::from_lengths(counts);
    cols.push((
        list_field("pair_j", DataType::UInt32),
        list(
            DataType::UInt32,
            &offsets,
            Arc::new(UInt32Array::from(
                pairs.iter().map(|p| p.j).collect::<Vec<_>>(),
            )),
        ),
    ));
    for (v, name) in VECS.iter().enumerate() {
        for (k, ax) in AXES.iter().enumerate() {
            let vals: Vec<f64> = pairs
                .iter()
                .map(|p| [p.normal, p.tangential, p.cohesion][v][k])
                .collect();
            cols.push((
                list_field(&format!("{name}_{ax}"), DataType::Float64),
                list(
                    DataType::Float64,
                    &offsets,
                    Arc::new(Float64Array::from(vals)),
                ),
            ));
        }
    }
}

fn values<A: Array + Clone + 'static>(
    b: &RecordBatch,
    name: &str,
) -> Result<(Vec<usize>, A), SchemaError> {
    let bad = |m: String| SchemaError {
        topic: T,
        message: m,
    };
    let c = b
        .column_by_name(name)
        .ok_or_else(|| bad(format!("missing column {name}")))?;
    let l = c
        .as_any()
        .downcast_ref::<ListArray>()
        .ok_or_else(|| bad(format!("column {name} is not a list")))?;
    let owner: Vec<usize> = (0..l.len())
        .flat_map(|i| std::iter::repeat_n(i, l.value_length(i) as usize))
        .collect();
    let first = l.value_offsets()[0] as usize;
    let v = l.values().slice(first, owner.len());
    let v = v
        .as_any()
        .downcast_ref::<A>()
        .ok_or_else(|| bad(format!("column {name} has the wrong item type")))?
        .clone();
    Ok((owner, v))
}

/// The contact list of a frame batch (None when the frame carries none).
pub fn decode(b: &RecordBatch) -> Result<Option<Vec<PairForce>>, SchemaError> {
    if b.column_by_name("pair_j").is_none() {
        return Ok(None);
    }
    let (owner, j) = values::<UInt32Array>(b, "pair_j")?;
    let mut f = Vec::with_capacity(9);
    for name in VECS {
        for ax in AXES {
            let (o, v) = values::<Float64Array>(b, &format!("{name}_{ax}"))?;
            if o != owner {
                return Err(SchemaError {
                    topic: T,
                    message: format!("{name}_{ax} is not aligned with pair_j"),
                });
            }
            f.push(v);
        }
    }
    let vec = |v: usize, k: usize| {
        Vec3::new(
            f[3 * v].value(k),
            f[3 * v + 1].value(k),
            f[3 * v + 2].value(k),
        )
    };
    Ok(Some(
        (0..owner.len())
            .map(|k| PairForce {
                i: owner[k] as u32,
                j: j.value(k),
                normal: vec(0, k),
                tangential: vec(1, k),
                cohesion: vec(2, k),
            })
            .collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow::datatypes::Schema;

    #[test]
    fn contact_list_round_trips_bit_for_bit() {
        let p = |i, j, s: f64| PairForce {
            i,
            j,
            normal: Vec3::new(s, -s, 0.1 * s),
            tangential: Vec3::new(1e-300, s / 3.0, -0.0),
            cohesion: Vec3::new(-s, 2.0 * s, std::f64::consts::PI),
        };
        let pairs = vec![p(0, 3, 1.5), p(0, 4, -2.25), p(2, 3, 7.0)];
        let mut cols = Vec::new();
        encode(5, &pairs, &mut cols);
        let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = cols.into_iter().unzip();
        let b = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).unwrap();
        assert_eq!(b.num_rows(), 5);
        assert_eq!(decode(&b).unwrap().unwrap(), pairs);
        // Through the IPC encoding the messages use.
        let h = crate::header::Header {
            run_id: "r".into(),
            stream: T.into(),
            seq: 0,
            step: 0,
            time: 0.0,
            wall_time: 0.0,
        };
        let m = crate::codec::decode(&crate::codec::encode(&h, &b).unwrap()).unwrap();
        assert_eq!(decode(&m.batch).unwrap().unwrap(), pairs);
        let none = RecordBatch::try_new(
            Arc::new(Schema::new(vec![Field::new("x", DataType::UInt32, false)])),
            vec![Arc::new(UInt32Array::from(vec![1u32]))],
        )
        .unwrap();
        assert_eq!(decode(&none).unwrap(), None);
    }
}
