//! Ensemble pooling of `twopoint` tables across independent realizations (ch7 §7.4): ratio of
//! sums, not mean of ratios. For every frame step present in all runs, row by row:
//! - shells (`analysis_twopoint`): pair counts add; each conditional mean ⟨Q⟩ pools as
//!   Σ_runs h ⟨Q⟩ / Σ_runs h (= ΣS/Σh); g averages over runs (its normalisation N(N−1)/V must be
//!   the same in every run: runs of one scene; the shell edges and nodes are checked to agree);
//! - budgets (`analysis_twopoint_budget`): B, its change, every rate, integral and the residual
//!   are pair sums and add.
//!
//! `grains-analyze --pool DIR...` reads `DIR/analysis_twopoint*.arrow` of each run directory and
//! writes the pooled tables into `--out`.

use anyhow::{bail, Context};
use arrow::array::{Array, ArrayRef, Float64Array, RecordBatch, UInt64Array};
use arrow::ipc::reader::FileReader;
use arrow::ipc::writer::FileWriter;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// Columns that identify a row (must agree across runs) rather than carry statistics.
const KEYS: [&str; 8] = [
    "source_seq",
    "source_step",
    "r_lo",
    "r_hi",
    "r",
    "r_node",
    "volume",
    "moment",
];

fn read(path: &Path) -> anyhow::Result<BTreeMap<u64, RecordBatch>> {
    let f = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let r = FileReader::try_new(f, None).with_context(|| format!("reading {}", path.display()))?;
    let mut by_step = BTreeMap::new();
    for b in r {
        let b = b.with_context(|| format!("reading {}", path.display()))?;
        let step = b
            .column_by_name("source_step")
            .and_then(|c| c.as_any().downcast_ref::<UInt64Array>().map(|a| a.value(0)))
            .with_context(|| format!("{}: no source_step", path.display()))?;
        by_step.insert(step, b);
    }
    Ok(by_step)
}

fn f64s(b: &RecordBatch, name: &str) -> Option<Vec<f64>> {
    let c = b.column_by_name(name)?;
    if let Some(a) = c.as_any().downcast_ref::<Float64Array>() {
        Some(a.values().to_vec())
    } else {
        c.as_any()
            .downcast_ref::<UInt64Array>()
            .map(|a| a.values().iter().map(|&v| v as f64).collect())
    }
}

/// How one statistics column pools.
fn rule(table: &str, col: &str) -> Rule {
    match (table, col) {
        (_, "count") => Rule::Sum,
        ("twopoint", "g") => Rule::Mean,
        ("twopoint", _) => Rule::CountWeighted,
        _ => Rule::Sum,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Rule {
    Sum,
    Mean,
    CountWeighted,
}

/// Pools one table of several runs at one step.
pub fn pool_batches(table: &str, runs: &[&RecordBatch]) -> anyhow::Result<RecordBatch> {
    let first = runs[0];
    let rows = first.num_rows();
    for b in runs {
        if b.num_rows() != rows || b.schema() != first.schema() {
            bail!("{table}: runs differ in rows or columns (different options or box)");
        }
        for k in KEYS.iter().filter(|k| !k.starts_with("source")) {
            if f64s(b, k) != f64s(first, k) {
                bail!("{table}: runs differ in {k}");
            }
        }
    }
    let counts: Vec<Vec<f64>> = runs
        .iter()
        .map(|b| f64s(b, "count").unwrap_or_else(|| vec![1.0; rows]))
        .collect();
    let mut cols: Vec<ArrayRef> = Vec::new();
    for (k, field) in first.schema().fields().iter().enumerate() {
        let name = field.name().as_str();
        if KEYS.contains(&name) || f64s(first, name).is_none() {
            cols.push(first.column(k).clone());
            continue;
        }
        let vals: Vec<Vec<f64>> = runs
            .iter()
            .map(|b| f64s(b, name).unwrap_or_default())
            .collect();
        let pooled: Vec<f64> = (0..rows)
            .map(|i| match rule(table, name) {
                Rule::Sum => vals.iter().map(|v| v[i]).sum(),
                Rule::Mean => vals.iter().map(|v| v[i]).sum::<f64>() / runs.len() as f64,
                Rule::CountWeighted => {
                    let (mut s, mut h) = (0.0, 0.0);
                    for (v, c) in vals.iter().zip(&counts) {
                        if c[i] > 0.0 && v[i].is_finite() {
                            s += c[i] * v[i];
                            h += c[i];
                        }
                    }
                    if h > 0.0 {
                        s / h
                    } else {
                        f64::NAN
                    }
                }
            })
            .collect();
        if field.data_type() == &arrow::datatypes::DataType::UInt64 {
            cols.push(Arc::new(UInt64Array::from(
                pooled.iter().map(|&v| v as u64).collect::<Vec<_>>(),
            )));
        } else {
            cols.push(Arc::new(Float64Array::from(pooled)));
        }
    }
    Ok(RecordBatch::try_new(first.schema(), cols)?)
}

/// Pools the `twopoint` shell and budget tables of the run directories `dirs` into `out`;
/// returns the number of steps pooled per table.
pub fn pool_dirs(dirs: &[impl AsRef<Path>], out: &Path) -> anyhow::Result<Vec<(String, usize)>> {
    if dirs.len() < 2 {
        bail!("--pool needs at least two run directories");
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut report = Vec::new();
    for (table, file) in [
        ("twopoint", "analysis_twopoint.arrow"),
        ("twopoint/budget", "analysis_twopoint_budget.arrow"),
    ] {
        let runs: Vec<BTreeMap<u64, RecordBatch>> = dirs
            .iter()
            .map(|d| read(&d.as_ref().join(file)))
            .collect::<anyhow::Result<_>>()?;
        let steps: Vec<u64> = runs[0]
            .keys()
            .copied()
            .filter(|s| runs.iter().all(|r| r.contains_key(s)))
            .collect();
        let path = out.join(file);
        let w =
            std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let schema = runs[0]
            .values()
            .next()
            .with_context(|| format!("{file}: empty"))?
            .schema();
        let mut writer = FileWriter::try_new(w, &schema)?;
        for s in &steps {
            let at: Vec<&RecordBatch> = runs.iter().map(|r| &r[s]).collect();
            writer.write(&pool_batches(table, &at)?)?;
        }
        writer.finish()?;
        report.push((table.to_string(), steps.len()));
    }
    Ok(report)
}
