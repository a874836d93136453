//! grains-recorder: the lossless MCAP writer and reader, Parquet export, replay and recovery.
//! It may depend on grains-stream, mcap and parquet.
//!
//! Not built yet: the recorder issue fills it.
