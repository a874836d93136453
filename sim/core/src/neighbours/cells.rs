//! Linked-cell binning on the periodic box, with the neighbour-cell stencil deduplicated for
//! boxes only one or two cells wide. In a sheared box the rows across the sliding boundary are
//! searched at the x shifted by the image offset (four cells wide, since the offset is not a
//! whole number of cells; ch4 §6 "the skin must cover Lees-Edwards image shifts").

use super::buckets::sort_into_buckets;
use crate::domain::PeriodicBox;
use crate::state::Vec3;

/// Particles binned into a grid of cells at least `min_cell` wide. The buffers are kept from
/// one binning to the next ([`Self::rebin`]), so a rebuild of the neighbour list allocates
/// nothing once they have their size.
#[derive(Debug, Clone, Default)]
pub(crate) struct CellGrid {
    nc: [usize; 3],
    /// Image offset of the box above in cells (0 without shear), and whether the box slides.
    shift: f64,
    sheared: bool,
    /// start[c]..start[c+1] indexes `members` for cell c.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Cells per metre along each axis, n_k / L_k [1/m]: a particle's cell is computed from
    /// its position ([`cell_at`]) rather than kept.
    scale: [f64; 3],
}

/// The cell of a particle at `x` in a grid of `nc` cells, `scale` cells per metre (cells
/// numbered x fastest). A product, not a division: the binning asks it twice per particle and
/// the search once, and three divisions each were a tenth of a dilute gas's rebuild.
#[inline]
fn cell_at(nc: [usize; 3], scale: [f64; 3], x: &Vec3) -> usize {
    let c = coords_at(nc, scale, x);
    (c[2] * nc[1] + c[1]) * nc[0] + c[0]
}

/// The cell coordinates (x, y, z) of [`cell_at`]: the search starts from them, without
/// taking a cell number apart by integer division.
#[inline]
fn coords_at(nc: [usize; 3], scale: [f64; 3], x: &Vec3) -> [usize; 3] {
    [0, 1, 2].map(|k| ((x[k] * scale[k]) as usize).min(nc[k] - 1))
}

/// Most cells a sheared stencil visits when the box is at least three cells high: three
/// planes of three rows, of which the two across the sliding boundary span four cells.
const SHEARED_STENCIL: usize = 3 * (3 + 4 + 4);

impl CellGrid {
    /// Bins `pos` into cells no narrower than `min_cell` (see [`Self::rebin`]).
    pub fn build(pos: &[Vec3], domain: &PeriodicBox, min_cell: f64) -> Self {
        let mut g = Self::default();
        g.rebin(pos, domain, min_cell);
        g
    }

    /// Bins `pos` into cells no narrower than `min_cell`, with at most about 4 cells per
    /// particle (coarser cells are always correct, only slower), in the buffers of the last
    /// binning. In a dilute gas the cap binds: at 2 cells per particle the 19,683-sphere bench
    /// gas had cells 1.56 d wide for a range of 1.2 d and 16 candidates per particle; at 4,
    /// 1.22 d and 8, and a colliding-gas step 7–13 % faster (the rebuilds were a fifth of it).
    pub fn rebin(&mut self, pos: &[Vec3], domain: &PeriodicBox, min_cell: f64) {
        let l = domain.lengths();
        let mut nc = [0usize; 3];
        for k in 0..3 {
            nc[k] = ((l[k] / min_cell).floor() as usize).max(1);
        }
        let cap = (4 * pos.len()).max(27);
        while nc[0] * nc[1] * nc[2] > cap {
            for n in nc.iter_mut() {
                *n = (*n * 4 / 5).max(1);
            }
        }
        let ncell = nc[0] * nc[1] * nc[2];
        self.nc = nc;
        self.scale = [0, 1, 2].map(|k| nc[k] as f64 / l[k]);
        let scale = self.scale;
        let key = |i: usize| cell_at(nc, scale, &pos[i]) as u32;
        sort_into_buckets(pos.len(), key, ncell, &mut self.start, &mut self.members);
        self.shift = domain.offset() / l.x * nc[0] as f64;
        self.sheared = domain.is_sheared();
    }

    /// Heap memory of the grid [bytes].
    pub fn heap_bytes(&self) -> usize {
        (self.start.capacity() + self.members.capacity()) * std::mem::size_of::<u32>()
    }

    /// The particles cell by cell (cells numbered x fastest), each cell's in index order.
    pub fn members(&self) -> &[u32] {
        &self.members
    }

    /// Calls `f(j)` for every particle in the cells around the cell of `x` (a binned
    /// particle's position, which gives its own cell), each cell once.
    pub fn for_each_near(&self, x: &Vec3, f: impl FnMut(u32)) {
        let c = coords_at(self.nc, self.scale, x);
        if self.sheared {
            self.for_each_near_sheared(c, f)
        } else {
            self.for_each_near_periodic(c, f)
        }
    }

    fn for_each_near_sheared(&self, [cx, cy, cz]: [usize; 3], mut f: impl FnMut(u32)) {
        let [nx, ny, nz] = self.nc;
        // The planes (each once: a box one or two cells deep has fewer than three).
        let mut zs = [0usize; 3];
        let mut planes = 0;
        let dz: &[isize] = if nz < 3 { &[0, 1] } else { &[-1, 0, 1] };
        for &d in dz {
            let z = (cz as isize + d).rem_euclid(nz as isize) as usize;
            if !zs[..planes].contains(&z) {
                zs[planes] = z;
                planes += 1;
            }
        }
        zs[..planes].sort_unstable();
        let mut visit = |cell: usize| {
            let (a, b) = (self.start[cell] as usize, self.start[cell + 1] as usize);
            for &j in &self.members[a..b] {
                f(j);
            }
        };
        if ny < 3 {
            // Every row is both a direct and a sliding neighbour: search the whole planes.
            for &z in &zs[..planes] {
                for cell in z * ny * nx..(z + 1) * ny * nx {
                    visit(cell);
                }
            }
            return;
        }
        // The cells of the stencil, sorted and each once, on the stack.
        let mut cells = [0usize; SHEARED_STENCIL];
        let mut k = 0;
        for &z in &zs[..planes] {
            for dy in [-1isize, 0, 1] {
                let yy = cy as isize + dy;
                let y = yy.rem_euclid(ny as isize) as usize;
                let row = (z * ny + y) * nx;
                let centre = if yy >= ny as isize {
                    // The row above is the image box, moved by +s: look at x − s.
                    Some((cx as f64 - self.shift).floor())
                } else if yy < 0 {
                    Some((cx as f64 + self.shift).floor())
                } else {
                    None
                };
                let mut push = |cell: usize| {
                    cells[k] = cell;
                    k += 1;
                };
                match centre {
                    None if nx < 3 => (0..nx).for_each(|x| push(row + x)),
                    None => [-1isize, 0, 1].iter().for_each(|&dx| {
                        push(row + (cx as isize + dx).rem_euclid(nx as isize) as usize)
                    }),
                    Some(_) if nx <= 4 => (0..nx).for_each(|x| push(row + x)),
                    Some(m) => (-1..=2).for_each(|dx| {
                        push(row + (m as isize + dx).rem_euclid(nx as isize) as usize)
                    }),
                }
            }
        }
        let cells = &mut cells[..k];
        cells.sort_unstable();
        let mut last = usize::MAX;
        for &cell in cells.iter() {
            if cell != last {
                visit(cell);
                last = cell;
            }
        }
    }

    fn for_each_near_periodic(&self, [cx, cy, cz]: [usize; 3], mut f: impl FnMut(u32)) {
        let offs = |n: usize| -> &'static [isize] {
            match n {
                1 => &[0],
                2 => &[0, 1],
                _ => &[-1, 0, 1],
            }
        };
        // a + d is within [−1, n], so one conditional shift wraps it (an integer remainder
        // here, 39 per particle, was most of the rebuild).
        let wrap = |a: usize, d: isize, n: usize| {
            let v = a as isize + d;
            (if v < 0 {
                v + n as isize
            } else if v >= n as isize {
                v - n as isize
            } else {
                v
            }) as usize
        };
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
