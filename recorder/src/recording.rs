//! One run being recorded: `run.mcap`, the Parquet files and `run.toml`; at `run/end` the stored
//! message counts are checked against the counts the run reports (a mismatch is an error).

use crate::mcap_file::McapSink;
use crate::parquet_out::ParquetSinks;
use anyhow::{bail, Context, Result};
use grains_stream::codec::Message;
use grains_stream::schema::run_end::{self, RunEnd};
use grains_stream::schema::run_start;
use grains_stream::topic::streams;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How often the MCAP chunk is closed, so a crash loses at most this much.
pub const FLUSH_EVERY: Duration = Duration::from_millis(500);

/// The files of one run.
pub struct RunRecording {
    /// `DIR/<run_id>`.
    pub dir: PathBuf,
    mcap: McapSink,
    parquet: ParquetSinks,
    last_flush: Instant,
    /// When the first message arrived, bytes stored since, and frames among them.
    pub first: Instant,
    /// Payload bytes stored.
    pub bytes: u64,
}

impl RunRecording {
    /// Creates `root/<run_id>/` and `run.mcap` in it; fails at once if it cannot.
    pub fn create(root: &Path, run_id: &str) -> Result<Self> {
        let dir = root.join(run_id);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create the recording directory {}", dir.display()))?;
        let mcap = McapSink::create(&dir.join("run.mcap"))?;
        Ok(Self {
            parquet: ParquetSinks::new(&dir),
            mcap,
            dir,
            last_flush: Instant::now(),
            first: Instant::now(),
            bytes: 0,
        })
    }

    /// Stores one message. Returns the run's end record when this was `run/end`.
    pub fn store(&mut self, key: &str, m: &Message, raw: &[u8]) -> Result<Option<RunEnd>> {
        if self.bytes == 0 {
            self.first = Instant::now();
        }
        self.bytes += raw.len() as u64;
        self.mcap.write(key, m, raw)?;
        self.parquet.write(m)?;
        match m.header.stream.as_str() {
            streams::RUN_START => {
                let r = run_start::decode(&m.header.run_id, &m.batch)?;
                write_run_toml(&self.dir.join("run.toml"), &r)?;
            }
            streams::RUN_END => return Ok(Some(run_end::decode(&m.batch)?)),
            _ => {}
        }
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.mcap.flush()?;
            self.parquet.sync()?;
            self.last_flush = Instant::now();
        }
        Ok(None)
    }

    /// Messages stored per stream so far.
    pub fn counts(&self) -> &std::collections::BTreeMap<String, u64> {
        &self.mcap.counts
    }

    /// True when every message `end` reports as sent has been stored (messages of different
    /// topics may arrive out of order, so `run/end` can come before the last checkpoint).
    pub fn complete(&self, end: &RunEnd) -> bool {
        end.counts.iter().all(|(s, n)| {
            s == streams::RUN_END || self.mcap.counts.get(s).copied().unwrap_or(0) >= *n
        })
    }

    /// Closes the files with a complete summary and checks the counts of `end`.
    pub fn close(self, end: &RunEnd) -> Result<()> {
        let mut missing = Vec::new();
        for (stream, sent) in &end.counts {
            if stream == streams::RUN_END {
                // run/end counts what was sent before it.
                continue;
            }
            let got = self.mcap.counts.get(stream).copied().unwrap_or(0);
            if got != *sent {
                missing.push(format!("{stream}: run sent {sent}, stored {got}"));
            }
        }
        let dir = self.dir.clone();
        self.mcap.finish()?;
        self.parquet.finish()?;
        if !missing.is_empty() {
            bail!(
                "recording {} is incomplete: {}",
                dir.display(),
                missing.join("; ")
            );
        }
        Ok(())
    }
}

/// `run.toml`: the run description, the resolved parameters and the scene text.
pub fn write_run_toml(path: &Path, r: &run_start::RunStart) -> Result<()> {
    let mut run = toml::Table::new();
    run.insert("id".into(), r.run_id.clone().into());
    run.insert("name".into(), r.name.clone().into());
    run.insert("kind".into(), r.kind.clone().into());
    run.insert("seed".into(), (r.seed as i64).into());
    run.insert("code_version".into(), r.code_version.clone().into());
    run.insert("particles".into(), (r.n_particles as i64).into());
    run.insert("dt".into(), r.dt.into());
    run.insert("dt_limited_by".into(), r.dt_limited_by.clone().into());
    run.insert("steps".into(), (r.steps as i64).into());
    run.insert("output_every".into(), (r.output_every as i64).into());
    run.insert(
        "warnings".into(),
        toml::Value::Array(r.warnings.iter().map(|w| w.clone().into()).collect()),
    );
    let mut resolved = toml::Table::new();
    for p in &r.params {
        let mut row = toml::Table::new();
        row.insert("value".into(), p.value.into());
        row.insert("unit".into(), p.unit.clone().into());
        row.insert("note".into(), p.note.clone().into());
        resolved.insert(p.name.clone(), row.into());
    }
    let mut top = toml::Table::new();
    top.insert("run".into(), run.into());
    top.insert("resolved".into(), resolved.into());
    let mut scene = toml::Table::new();
    scene.insert("toml".into(), r.scene.clone().into());
    top.insert("scene".into(), scene.into());
    let text = toml::to_string(&top).context("serialising run.toml")?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
