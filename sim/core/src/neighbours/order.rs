//! Spatial order of the particles (the periodic sort of LAMMPS' `atom_modify sort`): particles
//! listed cell by cell, so that the neighbours a pair loop reads lie near each other in memory.
//!
//! A long run mixes the particles: from a lattice start the neighbours of a particle are a few
//! rows away in the arrays, after many collision times anywhere. A step of the dilute bench gas
//! in a random order costs 2.2–2.4 times one in cell order at 1e6 spheres, 1.1–1.25 times at
//! 1e5 (README "Performance"); listing the particles cell by cell brings it back.

use super::cells::CellGrid;
use crate::domain::PeriodicBox;
use crate::state::Vec3;

/// The particles in cell order, cells of at least `cell` [m] (the list's range, so that one
/// cell's neighbours are the cells next to it) numbered x fastest; within a cell in their
/// current order. Entry k is the index of the particle that goes to place k.
pub fn spatial_order(pos: &[Vec3], domain: &PeriodicBox, cell: f64) -> Vec<u32> {
    CellGrid::build(pos, domain, cell).members().to_vec()
}

/// The inverse of the order `perm`: entry k is the new place of particle k.
pub fn inverse(perm: &[u32]) -> Vec<u32> {
    let mut inv = vec![0u32; perm.len()];
    for (place, &k) in perm.iter().enumerate() {
        inv[k as usize] = place as u32;
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_by_cell_and_is_a_permutation() {
        let domain = PeriodicBox::cube(4.0).unwrap();
        // Four particles in the cells (x, y, z) = (1,1,1), (0,0,0), (1,0,0), (0,0,0) of 2-wide
        // cells: cell order 0, 1 (x), then the (1,1,1) cell.
        let pos = [
            Vec3::new(3.0, 3.0, 3.0),
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(2.5, 0.5, 0.5),
            Vec3::new(1.5, 1.5, 1.5),
        ];
        let perm = spatial_order(&pos, &domain, 2.0);
        assert_eq!(perm, vec![1, 3, 2, 0]);
        let inv = inverse(&perm);
        for (place, &k) in perm.iter().enumerate() {
            assert_eq!(inv[k as usize] as usize, place);
        }
    }
}
