//! Neighbour search: linked cells feeding a Verlet half list with a skin.
//!
//! A pair (i < j) is listed when its surface gap is below `reach + skin`, where `reach` is the
//! largest interaction range beyond contact of the active effects (0 for pure contact, the vdW
//! cutoff of up to 100 d0 with cohesion). The list is rebuilt when some particle has moved more
//! than skin/2 since the last build, so no interacting pair is ever missing; polydisperse radii
//! are handled by sizing cells for the largest pair. The particles can be put in cell order so
//! that neighbours are near in memory ([`VerletList::cell_order`]).

mod at_build;
mod buckets;
mod cells;
mod pairs;
mod verlet;

pub use pairs::fold_pairs_within;
pub use verlet::{Carried, VerletList, SWAPPED};
