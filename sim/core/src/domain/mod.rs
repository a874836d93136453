//! The simulation domain: a periodic cuboid with minimum-image geometry, optionally with
//! Lees-Edwards sliding images for homogeneous shear (ch4 §1.5).

mod lees_edwards;
mod periodic;

pub use periodic::{DomainError, Images2, PeriodicBox};
