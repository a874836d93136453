//! Linked-cell binning on the periodic box, with the neighbour-cell stencil deduplicated for
//! boxes only one or two cells wide.

use crate::domain::PeriodicBox;
use crate::state::Vec3;

/// Particles binned into a grid of cells at least `min_cell` wide.
pub(crate) struct CellGrid {
    nc: [usize; 3],
    /// start[c]..start[c+1] indexes `members` for cell c.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Cell of each particle.
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// Bins `pos` into cells no narrower than `min_cell`, with at most about 2 cells per particle
    /// (coarser cells are always correct, only slower).
    pub fn build(pos: &[Vec3], domain: &PeriodicBox, min_cell: f64) -> Self {
        let l = domain.lengths();
        let mut nc = [0usize; 3];
        for k in 0..3 {
            nc[k] = ((l[k] / min_cell).floor() as usize).max(1);
        }
        let cap = (2 * pos.len()).max(27);
        while nc[0] * nc[1] * nc[2] > cap {
            for n in nc.iter_mut() {
                *n = (*n * 4 / 5).max(1);
            }
        }
        let ncell = nc[0] * nc[1] * nc[2];
        let cell_of: Vec<u32> = pos
            .iter()
            .map(|x| {
                let mut c = [0usize; 3];
                for k in 0..3 {
                    c[k] = ((x[k] / l[k] * nc[k] as f64) as usize).min(nc[k] - 1);
                }
                ((c[2] * nc[1] + c[1]) * nc[0] + c[0]) as u32
            })
            .collect();
        let mut start = vec![0u32; ncell + 1];
        for &c in &cell_of {
            start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; pos.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            members[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        Self {
            nc,
            start,
            members,
            cell_of,
        }
    }

    /// Calls `f(j)` for every particle in the cells around particle `i`'s cell, each cell once.
    pub fn for_each_near(&self, i: usize, mut f: impl FnMut(u32)) {
        let c = self.cell_of[i] as usize;
        let cx = c % self.nc[0];
        let cy = (c / self.nc[0]) % self.nc[1];
        let cz = c / (self.nc[0] * self.nc[1]);
        let offs = |n: usize| -> &'static [isize] {
            match n {
                1 => &[0],
                2 => &[0, 1],
                _ => &[-1, 0, 1],
            }
        };
        let wrap =
            |a: usize, d: isize, n: usize| ((a as isize + d).rem_euclid(n as isize)) as usize;
        for &dz in offs(self.nc[2]) {
            let z = wrap(cz, dz, self.nc[2]);
            for &dy in offs(self.nc[1]) {
                let y = wrap(cy, dy, self.nc[1]);
                for &dx in offs(self.nc[0]) {
                    let x = wrap(cx, dx, self.nc[0]);
                    let cell = (z * self.nc[1] + y) * self.nc[0] + x;
                    let (a, b) = (self.start[cell] as usize, self.start[cell + 1] as usize);
                    for &j in &self.members[a..b] {
                        f(j);
                    }
                }
            }
        }
    }
}
