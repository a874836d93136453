//! `entropy`: the clustering entropies of ch4 App. J. The excess two-body entropy S2(r), the
//! running integral −2πn ∫_0^r r'²[g ln g − (g − 1)] dr' of the frame's g(r) (eq. J.4: 0 for the
//! ideal gas, −2πnR³/3 for a hard core; it depends on the shell width at sharp contact peaks,
//! so the width is reported), and the sub-volume count entropy S_N(V_m): random cubic test
//! volumes of side ℓ placed on a periodic grid (a summed-volume table makes each count O(1)),
//! the plug-in entropy of the count histogram with its Miller-Madow correction, beside the
//! Poisson (eq. J.7) and binomial (eq. J.8) references of independent particles and the change
//! ΔS_N = (S_N − S_N,first)/S_N,first since the first frame. S_N grows as particles cluster.
//!
//! Parameters: r_max [D] and Δr [D] of g(r) (shared with `pairs`), the grid (cells per side,
//! default 64), test volumes per size (default 2500, ch4 V15: converged), origins drawn with a
//! seed from the frame's seq, so outputs are reproducible. Outputs `entropy` (one row),
//! `entropy/s2` (per shell) and `entropy/counts` (per test-volume size).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::analyzers::pairs::shells;
use crate::table::Table;
use grains_core::rng::Rng;
use grains_core::theory::entropy::{
    binomial_count_entropy, count_entropy, excess_entropy_running, poisson_count_entropy,
};
use grains_core::Vec3;

/// Test-volume sides in grid cells (V_m/V up to ≈ 0.48 on the default 64-cell grid).
const SIDES_64: [usize; 12] = [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50];

/// Periodic summed-volume table of particle counts on a G³ grid.
pub struct CountGrid {
    g: usize,
    prefix: Vec<u64>,
}

impl CountGrid {
    /// Bins the particle centres of a box of sides `l` into `g`³ cells.
    pub fn new(pos: &[Vec3], l: Vec3, g: usize) -> Self {
        let mut cells = vec![0u64; g * g * g];
        for x in pos {
            let c = |a: usize| {
                let f = (x[a] / l[a]).rem_euclid(1.0);
                ((f * g as f64) as usize).min(g - 1)
            };
            cells[c(0) + g * (c(1) + g * c(2))] += 1;
        }
        let s = g + 1;
        let mut prefix = vec![0u64; s * s * s];
        for k in 0..g {
            for j in 0..g {
                for i in 0..g {
                    let at = |i: usize, j: usize, k: usize| i + s * (j + s * k);
                    prefix[at(i + 1, j + 1, k + 1)] = cells[i + g * (j + g * k)]
                        + prefix[at(i, j + 1, k + 1)]
                        + prefix[at(i + 1, j, k + 1)]
                        + prefix[at(i + 1, j + 1, k)]
                        - prefix[at(i, j, k + 1)]
                        - prefix[at(i, j + 1, k)]
                        - prefix[at(i + 1, j, k)]
                        + prefix[at(i, j, k)];
                }
            }
        }
        Self { g, prefix }
    }

    fn block(&self, lo: [usize; 3], hi: [usize; 3]) -> u64 {
        let s = self.g + 1;
        let p = |i: usize, j: usize, k: usize| self.prefix[i + s * (j + s * k)];
        let ([a0, b0, c0], [a1, b1, c1]) = (lo, hi);
        (p(a1, b1, c1) + p(a0, b0, c1) + p(a0, b1, c0) + p(a1, b0, c0))
            - (p(a0, b1, c1) + p(a1, b0, c1) + p(a1, b1, c0) + p(a0, b0, c0))
    }

    /// Particles in the periodic cube of `side` cells starting at cell `o`.
    pub fn cube(&self, o: [usize; 3], side: usize) -> u64 {
        let g = self.g;
        // Each axis: one range, or two when the cube wraps.
        let ranges = |a: usize| -> Vec<(usize, usize)> {
            let (s, e) = (o[a], o[a] + side);
            if e <= g {
                vec![(s, e)]
            } else {
                vec![(s, g), (0, e - g)]
            }
        };
        let (rx, ry, rz) = (ranges(0), ranges(1), ranges(2));
        let mut n = 0;
        for &(x0, x1) in &rx {
            for &(y0, y1) in &ry {
                for &(z0, z1) in &rz {
                    n += self.block([x0, y0, z0], [x1, y1, z1]);
                }
            }
        }
        n
    }
}

/// Count statistics of one test-volume size.
#[derive(Debug, Clone, PartialEq)]
pub struct CountStats {
    /// Side in grid cells.
    pub side: usize,
    /// V_m/V.
    pub v_frac: f64,
    /// Mean count.
    pub mean: f64,
    /// Count variance.
    pub variance: f64,
    /// Plug-in entropy and its Miller-Madow correction.
    pub entropy: (f64, f64),
}

/// Sub-volume count statistics of `pos` for every side in `sides`, `m` test volumes each.
pub fn count_stats(
    pos: &[Vec3],
    l: Vec3,
    g: usize,
    sides: &[usize],
    m: usize,
    seed: u64,
) -> Vec<CountStats> {
    let grid = CountGrid::new(pos, l, g);
    let mut rng = Rng::new(seed);
    sides
        .iter()
        .map(|&side| {
            let mut hist: Vec<u64> = Vec::new();
            let (mut s1, mut s2) = (0.0, 0.0);
            for _ in 0..m {
                let mut o = [0usize; 3];
                for x in o.iter_mut() {
                    *x = ((rng.uniform() * g as f64) as usize).min(g - 1);
                }
                let k = grid.cube(o, side) as usize;
                if hist.len() <= k {
                    hist.resize(k + 1, 0);
                }
                hist[k] += 1;
                s1 += k as f64;
                s2 += (k * k) as f64;
            }
            let mf = m as f64;
            let mean = s1 / mf;
            CountStats {
                side,
                v_frac: (side as f64 / g as f64).powi(3),
                mean,
                variance: s2 / mf - mean * mean,
                entropy: count_entropy(&hist),
            }
        })
        .collect()
}

/// The analyzer.
pub struct Entropy {
    r_max: f64,
    dr: f64,
    grid: usize,
    test_volumes: usize,
    first: Option<Vec<f64>>,
}

impl Entropy {
    /// An entropy analyzer; options validated here.
    pub fn new(r_max: f64, dr: f64, test_volumes: usize) -> Result<Self, AnalyzerError> {
        if test_volumes < 100 {
            return Err(AnalyzerError::Option {
                analyzer: "entropy",
                option: "--test-volumes",
                value: test_volumes as f64,
                allowed: ">= 100 (2500 converged, ch4 V15)".into(),
            });
        }
        Ok(Self {
            r_max,
            dr,
            grid: 64,
            test_volumes,
            first: None,
        })
    }
}

impl Analyzer for Entropy {
    fn name(&self) -> &'static str {
        "entropy"
    }

    fn start(&mut self, _run: &RunInfo) -> Result<(), AnalyzerError> {
        self.first = None;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let domain = ctx.domain();
        let d = ctx.run.diameter();
        let l = domain.lengths();
        let r_max = (self.r_max * d).min(0.5 * l.min());
        let sh = shells(&f.pos, &f.vel, &domain, r_max, self.dr * d);
        let n_density = f.pos.len() as f64 / domain.volume();
        let s2 = excess_entropy_running(&sh.edges, &sh.g, n_density);
        let nb = sh.g.len();
        let stats = count_stats(
            &f.pos,
            l,
            self.grid,
            &SIDES_64,
            self.test_volumes,
            ctx.header.seq,
        );
        let s_now: Vec<f64> = stats.iter().map(|s| s.entropy.1).collect();
        let first = self.first.get_or_insert_with(|| s_now.clone()).clone();
        let n = f.pos.len() as u64;
        let mid: Vec<f64> = (0..nb)
            .map(|k| 0.5 * (sh.edges[k] + sh.edges[k + 1]))
            .collect();
        Ok(vec![
            Table::new()
                .f64("time", vec![ctx.header.time])
                .f64("S2", vec![s2.last().copied().unwrap_or(0.0)])
                .f64("r_max", vec![r_max])
                .f64("dr", vec![self.dr * d])
                .f64("n", vec![n_density])
                .output("entropy", ctx.header)?,
            Table::new()
                .f64("r", mid)
                .f64("g", sh.g.clone())
                .f64("S2_running", s2)
                .output("entropy/s2", ctx.header)?,
            Table::new()
                .f64(
                    "side",
                    stats
                        .iter()
                        .map(|s| s.side as f64 / self.grid as f64 * l.x)
                        .collect(),
                )
                .f64("v_frac", stats.iter().map(|s| s.v_frac).collect())
                .f64("mean", stats.iter().map(|s| s.mean).collect())
                .f64("variance", stats.iter().map(|s| s.variance).collect())
                .f64("S_N", stats.iter().map(|s| s.entropy.0).collect())
                .f64("S_N_miller_madow", s_now.clone())
                .f64(
                    "S_poisson",
                    stats
                        .iter()
                        .map(|s| poisson_count_entropy(n as f64 * s.v_frac))
                        .collect(),
                )
                .f64(
                    "S_binomial",
                    stats
                        .iter()
                        .map(|s| binomial_count_entropy(n, s.v_frac))
                        .collect(),
                )
                .f64(
                    "delta_S_N",
                    s_now
                        .iter()
                        .zip(&first)
                        .map(|(s, s0)| (s - s0) / s0)
                        .collect(),
                )
                .output("entropy/counts", ctx.header)?,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: usize, l: f64, seed: u64) -> Vec<Vec3> {
        let mut r = Rng::new(seed);
        (0..n)
            .map(|_| Vec3::new(r.uniform() * l, r.uniform() * l, r.uniform() * l))
            .collect()
    }

    #[test]
    fn summed_volume_counts_match_brute_force_with_wrapping() {
        let l = Vec3::new(10.0, 10.0, 10.0);
        let pos = uniform(3000, 10.0, 2);
        let g = 16;
        let grid = CountGrid::new(&pos, l, g);
        for (o, side) in [
            ([0, 0, 0], 16),
            ([3, 14, 9], 5),
            ([15, 15, 15], 2),
            ([7, 0, 12], 9),
        ] {
            let brute = pos
                .iter()
                .filter(|x| {
                    (0..3).all(|a| {
                        let c = ((x[a] / l[a] * g as f64) as usize).min(g - 1);
                        (c + g - o[a]) % g < side
                    })
                })
                .count() as u64;
            assert_eq!(grid.cube(o, side), brute, "cube at {o:?} side {side}");
        }
    }

    #[test]
    fn independent_particles_meet_the_binomial_reference_and_clumps_broaden_large_volumes() {
        let (n, l) = (3500usize, 20.0);
        let lv = Vec3::new(l, l, l);
        let pos = uniform(n, l, 9);
        let stats = count_stats(&pos, lv, 64, &SIDES_64, 2500, 1);
        for s in &stats {
            let want = binomial_count_entropy(n as u64, s.v_frac);
            // Sampling error of the plug-in entropy with 2500 volumes: a few 1e-2 nats.
            assert!(
                (s.entropy.1 - want).abs() < 0.08,
                "side {}: {} vs {want}",
                s.side,
                s.entropy.1
            );
            let var = n as f64 * s.v_frac * (1.0 - s.v_frac);
            assert!(
                (s.variance / var - 1.0).abs() < 0.2,
                "variance {} vs {var}",
                s.variance
            );
        }
        // The same particles gathered into 35 tight clumps of 100: test volumes that hold
        // several clumps see broader counts (larger entropy, ch4 App. J); volumes far below
        // the clump spacing are mostly empty (smaller entropy). The crossover is the cluster
        // scale, where ΔS_N changes slope.
        let centres = uniform(35, l, 4);
        let mut r = Rng::new(5);
        let clumped: Vec<Vec3> = (0..n)
            .map(|i| centres[i % 35] + Vec3::new(r.normal(), r.normal(), r.normal()) * 0.3)
            .collect();
        let c = count_stats(&clumped, lv, 64, &SIDES_64, 2500, 1);
        for (s, u) in c.iter().zip(&stats) {
            if s.mean >= 50.0 {
                assert!(
                    s.entropy.1 > u.entropy.1 + 0.5,
                    "side {}: clumped {} vs uniform {}",
                    s.side,
                    s.entropy.1,
                    u.entropy.1
                );
            }
            if s.mean <= 1.0 {
                assert!(
                    s.entropy.1 < u.entropy.1,
                    "side {}: clumped {} vs uniform {}",
                    s.side,
                    s.entropy.1,
                    u.entropy.1
                );
            }
        }
    }
}
