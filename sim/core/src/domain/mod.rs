//! The simulation domain: a periodic cuboid with minimum-image geometry.
//!
//! Lees-Edwards (sliding) images for homogeneous shear extend this type (ch4 §1.5); the pair
//! loop and the neighbour search only ever call [`PeriodicBox::min_image`] and
//! [`PeriodicBox::wrap`].

mod periodic;

pub use periodic::{DomainError, PeriodicBox};
