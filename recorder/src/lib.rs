//! grains-recorder: the lossless MCAP writer and reader, Parquet export, replay and recovery.
//! It may depend on grains-stream, mcap and parquet (ARCHITECTURE "Workspace layout").
//!
//! A recording is a directory `DIR/<run_id>/` holding `run.mcap` (every message verbatim, one
//! channel per topic, zstd chunks, summary and index; log time = simulation time, publish time =
//! wall time), `particles.parquet` (one row per particle per frame, one row group per frame),
//! `contacts.parquet`, one `analysis_<name>.parquet` per analyzer topic, and `run.toml` (scene
//! and resolved parameters).

#![warn(missing_docs)]

pub mod mcap_file;
pub mod parquet_out;
pub mod recording;
pub mod recover;
pub mod replay;
