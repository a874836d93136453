//! grains-analyzers: the [`analyzer::Analyzer`] trait, the [`harness::Harness`] that feeds
//! analyzers from the live bus or a recorded MCAP file with the same code, the registry, and one
//! file per analyzer (`cooling`, `clusters`, `pairs`). It depends on grains-core (theory,
//! geometry) and grains-stream (ARCHITECTURE "Workspace layout"); the bin `grains-analyze` runs
//! analyzers as their own process.
//!
//! ```
//! use grains_analyzers::analyzers::clusters::find_clusters;
//! use grains_core::domain::PeriodicBox;
//! use grains_core::Vec3;
//! // Two touching spheres across the periodic boundary form one dimer.
//! let pos = [Vec3::new(0.2, 1.0, 1.0), Vec3::new(9.2, 1.0, 1.0)];
//! let st = find_clusters(&pos, &[0.5, 0.5], &PeriodicBox::cube(10.0).unwrap(), 1e-9);
//! assert_eq!(st.sizes, vec![2]);
//! ```

#![warn(missing_docs)]

pub mod analyzer;
pub mod analyzers;
pub mod harness;
pub mod registry;
pub mod source;
pub mod table;
