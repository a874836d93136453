//! The simulation domain: a periodic cuboid with minimum-image geometry.
//!
//! Lees-Edwards (sliding) images for homogeneous shear are [`LeesEdwards`] (ch4 §1.5): its
//! geometry (image shift, velocity jump, wrap) is built and tested; the step, the neighbour
//! search and the scenes still use [`PeriodicBox`] only, so sheared scenes are not runnable yet.

mod lees_edwards;
mod periodic;

pub use lees_edwards::LeesEdwards;
pub use periodic::{DomainError, PeriodicBox};
