//! `analysis/<name>` tables in the viewer. A one-row table is a set of scalars: each numeric
//! column becomes the series `analysis/<name>/<column>`, so theory columns (theta_haff,
//! theta_present, z_present, ...) sit beside the measured ones. A many-row table is a profile:
//! each column against the table's abscissa (`r`, `z`, `size` or the first column) as a bar
//! chart `profiles/<name>/<column>` (g(r), the cluster-size distribution, budget terms).

use arrow::array::{Array, Float64Array, RecordBatch, UInt64Array, UInt8Array};
use arrow::datatypes::DataType;
use rerun::{BarChart, RecordingStream, RecordingStreamResult, Scalars};

/// Abscissa columns, in order of preference.
const ABSCISSA: [&str; 4] = ["r", "z", "size", "r_par"];

/// A column as f64 (float, unsigned and flag columns), or None.
fn numeric(a: &dyn Array) -> Option<Vec<f64>> {
    match a.data_type() {
        DataType::Float64 => a
            .as_any()
            .downcast_ref::<Float64Array>()
            .map(|c| c.values().to_vec()),
        DataType::UInt64 => a
            .as_any()
            .downcast_ref::<UInt64Array>()
            .map(|c| c.values().iter().map(|&v| v as f64).collect()),
        DataType::UInt8 => a
            .as_any()
            .downcast_ref::<UInt8Array>()
            .map(|c| c.values().iter().map(|&v| f64::from(v)).collect()),
        _ => None,
    }
}

/// The numeric columns of an analysis table, without the source columns.
pub fn columns(b: &RecordBatch) -> Vec<(String, Vec<f64>)> {
    b.schema()
        .fields()
        .iter()
        .zip(b.columns())
        .filter(|(f, _)| !f.name().starts_with("source_"))
        .filter_map(|(f, c)| numeric(c.as_ref()).map(|v| (f.name().clone(), v)))
        .collect()
}

/// Logs one analysis table (at the timeline the caller has set).
pub fn log_table(rec: &RecordingStream, name: &str, b: &RecordBatch) -> RecordingStreamResult<()> {
    let cols = columns(b);
    if b.num_rows() == 1 {
        for (col, v) in &cols {
            if v[0].is_finite() {
                rec.log(format!("analysis/{name}/{col}"), &Scalars::single(v[0]))?;
            }
        }
        return Ok(());
    }
    let x_at = ABSCISSA
        .iter()
        .find_map(|a| cols.iter().position(|(c, _)| c == a))
        .unwrap_or(0);
    let Some((x_name, x)) = cols.get(x_at) else {
        return Ok(());
    };
    for (col, y) in cols.iter().filter(|(c, _)| c != x_name && shown(c)) {
        rec.log(
            format!("profiles/{name}/{col}"),
            &BarChart::new(y.clone()).with_abscissa(x.clone()),
        )?;
    }
    Ok(())
}

/// Profile columns worth a chart: not bin edges or error bars (they travel in the table).
fn shown(col: &str) -> bool {
    !(col.ends_with("_lo") || col.ends_with("_hi") || col.ends_with("_err") || col == "samples")
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow::array::ArrayRef;
    use arrow::datatypes::{Field, Schema};
    use std::sync::Arc;

    #[test]
    fn numeric_columns_without_source() {
        let b = RecordBatch::try_new(
            Arc::new(Schema::new(vec![
                Field::new("source_seq", DataType::UInt64, false),
                Field::new("theta", DataType::Float64, false),
                Field::new("clusters", DataType::UInt64, false),
                Field::new("flag", DataType::UInt8, false),
            ])),
            vec![
                Arc::new(UInt64Array::from(vec![3u64])) as ArrayRef,
                Arc::new(Float64Array::from(vec![0.5])),
                Arc::new(UInt64Array::from(vec![7u64])),
                Arc::new(UInt8Array::from(vec![1u8])),
            ],
        )
        .unwrap();
        let c = columns(&b);
        let names: Vec<&str> = c.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["theta", "clusters", "flag"]);
        assert_eq!(c[1].1, vec![7.0]);
    }
}
