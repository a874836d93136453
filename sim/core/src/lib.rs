//! grains-core: the physics of grains.
//!
//! Particle state (structure of arrays, f64), the periodic domain, neighbour search (linked
//! cells + Verlet list), the effects (one file per law, composed per scene), the velocity-Verlet
//! step with guards, the time-step policy, scenes and initial conditions, and the binary-collision
//! references and driver. No I/O beyond reading a scene file, no transport.
//! It may depend on nalgebra, rayon, serde (ARCHITECTURE "Workspace layout").
//!
//! ```
//! use grains_core::collision::driver::{collide, CollisionSpec};
//! // A non-cohesive LSD collision at the policy time step (t_c/50, ch2 §5.8).
//! let r = collide(&CollisionSpec { restitution: 0.9, ..Default::default() }).unwrap();
//! let eps = r.eps_c.unwrap();
//! assert!((eps - 0.9).abs() < 0.9 * 0.015);
//! ```

#![warn(missing_docs)]

pub mod collision;
pub mod domain;
pub mod effects;
pub mod fluid;
pub mod init;
pub mod neighbours;
pub mod par;
pub mod permutation;
pub mod rng;
pub mod scene;
pub mod state;
pub mod stats;
pub mod step;
pub mod theory;
pub mod timestep;

pub use state::{Particles, Vec3};
