//! One file per analyzer. Each holds a pure compute function (testable without a stream) and
//! the adapter that implements [`crate::analyzer::Analyzer`].

pub mod anisotropy;
pub mod clusters;
pub mod cooling;
pub mod entropy;
pub mod fluid;
pub mod gas_solid;
pub mod local_potential;
pub mod pairs;
pub mod stress;
pub mod temperature;
pub mod twopoint;
