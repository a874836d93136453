//! grains-viewer: the bridge that logs a run to Rerun (bin `grains-view`) and the blueprints for
//! each scene kind (ARCHITECTURE: rerun lives only here).
//!
//! The bridge turns the run's messages into Rerun entities on a `sim_time` timeline and a `step`
//! sequence:
//!
//! | entity | from | archetype |
//! |---|---|---|
//! | `particles` | `frame/particles` (decimated, [`decimate`]) | Points3D, true radii, colour by field |
//! | `box` | `run/start` | LineStrips3D |
//! | `contacts` | touching pairs of the frame (`--contacts`) | LineStrips3D |
//! | `frame/temperature` | every frame | Scalars |
//! | `analysis/<name>/<column>` | one-row `analysis/*` tables | Scalars |
//! | `profiles/<name>/<column>` | many-row tables (g(r), cluster sizes, budgets) | BarChart |
//! | `fluid/slice` | `frame/fluid` | Image (mid-plane speed) |
//! | `run/start`, `legend`, `viewer` | run/start, colouring, decimation | TextDocument |
//! | `log` | `log`, `run/end`, warnings | TextLog |

#![warn(missing_docs)]

pub mod analysis;
pub mod blueprint;
pub mod bridge;
pub mod colour;
pub mod contacts;
pub mod decimate;
pub mod fluid;
