//! Anisotropic statistics on the separation torus (ch7 §7.2): Cartesian cells covering
//! [−L/2, L/2)³, every ordered pair in exactly one cell (all pairs, O(N²)), each unordered pair
//! counted at +r with (w, A, v) and at −r with (−w, −A, v), so the parity of §C 10 holds
//! exactly; and cylindrical (r_∥, r_⊥) bins about one axis (mean slip, sedimentation; ch9).
//! The full-torus sums give the exact sum rules of ch7 §C 2.

use super::inputs::PairInputs;
use grains_core::domain::PeriodicBox;
use grains_core::Vec3;
use rayon::prelude::*;

/// Sums per cell: ordered-pair count, Σw (3), Σw_iw_j (9), Σv (3), ΣA (3), ΣA·w.
pub const CELL: usize = 20;

/// One torus accumulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Torus {
    /// Cells per side.
    pub m: usize,
    /// Sums, cell index (x fastest) × [`CELL`].
    pub sums: Vec<[f64; CELL]>,
}

fn cell_of(r: &Vec3, l: &Vec3, m: usize) -> usize {
    let c = |a: usize| ((((r[a] / l[a]) + 0.5) * m as f64) as usize).min(m - 1);
    c(0) + m * (c(1) + m * c(2))
}

fn add(s: &mut [f64; CELL], w: &Vec3, v: &Vec3, a: &Vec3) {
    s[0] += 1.0;
    for i in 0..3 {
        s[1 + i] += w[i];
        for j in 0..3 {
            s[4 + 3 * i + j] += w[i] * w[j];
        }
        s[13 + i] += v[i];
        s[16 + i] += a[i];
    }
    s[19] += a.dot(w);
}

/// Accumulates all ordered pairs into `m`³ cells (velocities as given: pass peculiar ones in
/// sheared runs).
pub fn torus(inp: &PairInputs<'_>, domain: &PeriodicBox, m: usize) -> Torus {
    let n = inp.pos.len();
    let l = domain.lengths();
    let chunk = (n / (8 * rayon::current_num_threads()).max(1)).clamp(16, 1024);
    let idx: Vec<usize> = (0..n).collect();
    let parts: Vec<Vec<[f64; CELL]>> = idx
        .par_chunks(chunk)
        .map(|rows| {
            let mut s = vec![[0.0; CELL]; m * m * m];
            for &i in rows {
                for j in i + 1..n {
                    let d = domain.min_image(inp.pos[i] - inp.pos[j]);
                    let p = inp.pair(i, j, d);
                    let a = p.a_total();
                    add(&mut s[cell_of(&d, &l, m)], &p.w, &p.v, &a);
                    add(&mut s[cell_of(&-d, &l, m)], &-p.w, &p.v, &-a);
                }
            }
            s
        })
        .collect();
    let mut sums = vec![[0.0; CELL]; m * m * m];
    for p in parts {
        for (a, b) in sums.iter_mut().zip(p) {
            for k in 0..CELL {
                a[k] += b[k];
            }
        }
    }
    Torus { m, sums }
}

impl Torus {
    /// Sum over all cells.
    pub fn total(&self) -> [f64; CELL] {
        let mut t = [0.0; CELL];
        for s in &self.sums {
            for k in 0..CELL {
                t[k] += s[k];
            }
        }
        t
    }

    /// The cell holding −r of cell `c`.
    pub fn mirror(&self, c: usize) -> usize {
        let m = self.m;
        let (x, y, z) = (c % m, (c / m) % m, c / (m * m));
        (m - 1 - x) + m * ((m - 1 - y) + m * (m - 1 - z))
    }

    /// Centre of cell `c` in separation space [m].
    pub fn centre(&self, c: usize, l: &Vec3) -> Vec3 {
        let m = self.m;
        let f = |k: usize, a: usize| (k as f64 + 0.5) / m as f64 * l[a] - 0.5 * l[a];
        Vec3::new(f(c % m, 0), f((c / m) % m, 1), f(c / (m * m), 2))
    }
}

/// Cylindrical bins about `axis`: (|r_∥| bins of `dz`, r_⊥ bins of `dr`) up to `r_max`;
/// per bin: unordered-pair count, Σw_∥ sign(r_∥) (the component along the axis, oriented
/// with the separation), Σw_∥², Σ|w_⊥|², ΣA_∥ sign(r_∥).
pub fn axial(
    inp: &PairInputs<'_>,
    domain: &PeriodicBox,
    axis: usize,
    dz: f64,
    dr: f64,
    r_max: f64,
) -> (usize, usize, Vec<[f64; 5]>) {
    let nz = (r_max / dz).floor().max(1.0) as usize;
    let nr = (r_max / dr).floor().max(1.0) as usize;
    let sums = grains_core::neighbours::fold_pairs_within(
        inp.pos,
        domain,
        r_max,
        (
            || vec![[0.0; 5]; nz * nr],
            |acc: &mut Vec<[f64; 5]>, i, j, d: Vec3| {
                let z = d[axis];
                let rp = (d.norm_squared() - z * z).max(0.0).sqrt();
                let (kz, kr) = ((z.abs() / dz) as usize, (rp / dr) as usize);
                if kz >= nz || kr >= nr {
                    return;
                }
                let p = inp.pair(i, j, d);
                let sgn = if z >= 0.0 { 1.0 } else { -1.0 };
                let wz = p.w[axis];
                let s = &mut acc[kz * nr + kr];
                s[0] += 1.0;
                s[1] += sgn * wz;
                s[2] += wz * wz;
                s[3] += p.w.norm_squared() - wz * wz;
                s[4] += sgn * p.a_total()[axis];
            },
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    for k in 0..5 {
                        x[k] += y[k];
                    }
                }
                a
            },
        ),
    );
    (nz, nr, sums)
}
