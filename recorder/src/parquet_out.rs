//! Parquet files written straight from the decoded record batches: `particles.parquet` with
//! `seq`, `step`, `time` columns prepended and one row group per frame (a frame is read by
//! reading one row group), `contacts.parquet`, and one file per `analysis/<name>` topic.

use anyhow::{Context, Result};
use arrow::array::{ArrayRef, Float64Array, RecordBatch, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use grains_stream::codec::Message;
use grains_stream::topic::streams;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The Parquet files of one run.
pub struct ParquetSinks {
    dir: PathBuf,
    writers: HashMap<String, ArrowWriter<File>>,
}

/// Parquet file name of a stream, or None when the stream is not exported.
pub fn file_of(stream: &str) -> Option<String> {
    match stream {
        streams::PARTICLES => Some("particles.parquet".into()),
        streams::CONTACTS => Some("contacts.parquet".into()),
        s if s.starts_with("analysis/") => Some(format!(
            "analysis_{}.parquet",
            s.trim_start_matches("analysis/").replace('/', "_")
        )),
        _ => None,
    }
}

/// The batch with the header's `seq`, `step`, `time` prepended, without schema metadata (it
/// varies per message). A header column whose name the batch uses too (an analyzer's own
/// `time`) is written as `header_<name>`, so every column name stays unique.
fn with_header(m: &Message) -> Result<RecordBatch> {
    let n = m.batch.num_rows();
    let schema = m.batch.schema();
    let name = |h: &str| {
        if schema.column_with_name(h).is_some() {
            format!("header_{h}")
        } else {
            h.to_string()
        }
    };
    let mut fields = vec![
        Field::new(name("seq"), DataType::UInt64, false),
        Field::new(name("step"), DataType::UInt64, false),
        Field::new(name("time"), DataType::Float64, false),
    ];
    let mut cols: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from(vec![m.header.seq; n])),
        Arc::new(UInt64Array::from(vec![m.header.step; n])),
        Arc::new(Float64Array::from(vec![m.header.time; n])),
    ];
    for (f, c) in m.batch.schema().fields().iter().zip(m.batch.columns()) {
        fields.push(f.as_ref().clone());
        cols.push(c.clone());
    }
    Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), cols)?)
}

impl ParquetSinks {
    /// Parquet output into `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            writers: HashMap::new(),
        }
    }

    /// Appends a message to its stream's file (ignored for streams without a file).
    pub fn write(&mut self, m: &Message) -> Result<()> {
        let Some(name) = file_of(&m.header.stream) else {
            return Ok(());
        };
        let batch = with_header(m)?;
        if !self.writers.contains_key(&name) {
            let path = self.dir.join(&name);
            let f =
                File::create(&path).with_context(|| format!("cannot create {}", path.display()))?;
            let props = WriterProperties::builder()
                .set_compression(Compression::ZSTD(ZstdLevel::default()))
                .build();
            let w = ArrowWriter::try_new(f, batch.schema(), Some(props))
                .with_context(|| format!("starting {}", path.display()))?;
            self.writers.insert(name.clone(), w);
        }
        let w = self.writers.get_mut(&name).expect("inserted above");
        w.write(&batch).with_context(|| format!("writing {name}"))?;
        if m.header.stream == streams::PARTICLES {
            // One row group per frame.
            w.flush().with_context(|| format!("writing {name}"))?;
        }
        Ok(())
    }

    /// Ends the open row group of every file and pushes the bytes to the file system, so data
    /// reaches the disk (and a full disk is noticed) within one flush interval, not at the end.
    pub fn sync(&mut self) -> Result<()> {
        for (name, w) in self.writers.iter_mut() {
            w.flush().with_context(|| format!("writing {name}"))?;
            w.sync().with_context(|| format!("writing {name}"))?;
        }
        Ok(())
    }

    /// Closes every file.
    pub fn finish(self) -> Result<()> {
        for (name, w) in self.writers {
            w.close().with_context(|| format!("closing {name}"))?;
        }
        Ok(())
    }
}

/// Converts an Arrow IPC file (a table written by `grains-analyze --out` or `grains study`) into
/// a Parquet file, one row group per batch. Returns the rows written.
pub fn arrow_file_to_parquet(src: &Path, dst: &Path) -> Result<usize> {
    let f = File::open(src).with_context(|| format!("opening {}", src.display()))?;
    let r = arrow::ipc::reader::FileReader::try_new(f, None)
        .with_context(|| format!("{} is not an Arrow IPC file", src.display()))?;
    let schema = r.schema();
    let out = File::create(dst).with_context(|| format!("creating {}", dst.display()))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .build();
    let mut w = ArrowWriter::try_new(out, schema, Some(props))
        .with_context(|| format!("writing {}", dst.display()))?;
    let mut rows = 0;
    for b in r {
        let b = b.with_context(|| format!("reading {}", src.display()))?;
        rows += b.num_rows();
        w.write(&b)
            .with_context(|| format!("writing {}", dst.display()))?;
        w.flush()
            .with_context(|| format!("writing {}", dst.display()))?;
    }
    w.close()
        .with_context(|| format!("closing {}", dst.display()))?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grains_stream::header::Header;

    #[test]
    fn header_columns_never_repeat_a_batch_column() {
        let batch = RecordBatch::try_new(
            Arc::new(Schema::new(vec![
                Field::new("time", DataType::Float64, false),
                Field::new("T", DataType::Float64, false),
            ])),
            vec![
                Arc::new(Float64Array::from(vec![2.5])),
                Arc::new(Float64Array::from(vec![0.3])),
            ],
        )
        .unwrap();
        let m = Message {
            header: Header {
                run_id: "r".into(),
                stream: "analysis/temperature".into(),
                seq: 4,
                step: 100,
                time: 2.5,
                wall_time: 0.0,
            },
            batch,
        };
        let out = with_header(&m).unwrap();
        let names: Vec<String> = out
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        assert_eq!(names, ["seq", "step", "header_time", "time", "T"]);
    }
}
