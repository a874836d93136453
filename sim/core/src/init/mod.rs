//! Initial conditions: placement (hard-core random or lattice) and Maxwellian velocities.
//!
//! ch3 §0.1 item 2: a hard-core point process with exactly N non-overlapping spheres, i.i.d.
//! Maxwellian velocities with per-component variance T0, mean removed (zero total momentum).

mod placement;
mod velocities;

pub use placement::{place, Placement, PlacementError};
pub use velocities::{maxwellian, rescale};
