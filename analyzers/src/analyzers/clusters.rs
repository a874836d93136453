//! `clusters`: connected components of the contact graph (pairs with r ≤ R_i + R_j + δ_tol),
//! unwrapped across the periodic boundary: coordination number ⟨Z⟩ = 2 N_contacts/N, the
//! cluster-size distribution, the largest cluster, monomer/dimer/trimer counts, the cluster
//! length ⟨ξ_i⟩ = (1/N) Σ_l N_l ξ_i^l with ξ_i^l half the extent of cluster l along axis i
//! (ch4 eq. 4.4), the cluster-count mean (1/N_c) Σ_l ξ_i^l, and a percolation flag per axis.
//!
//! Note: ch3 §4 items 3 and 5; ch4 §2.4–2.5. Parameter: δ_tol [m] (default d0 when the run has
//! cohesion, so that bonded pairs oscillating in the well stay counted, else 0). A cluster
//! wraps along i when a bond closes a loop with a net image shift along i; its extent is then
//! L_i (ξ = L_i/2), and every extent is capped at L_i. In a sheared box the loop's net shift is
//! read in the lattice of the sliding images, so crossing the moving boundary is a winding
//! along y only (ch4 §2.5). With cohesion each row also carries the average local cohesive
//! potential ⟨Φ_loc⟩/Φ_vdW (ch4 §2.6, `local_potential`), and the summary the fraction of
//! frames percolated along each axis. Outputs `clusters` (one row per frame) and
//! `clusters/sizes` (one row per cluster size present).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::analyzers::local_potential::{local_potential, Well};
use crate::table::Table;
use grains_core::domain::PeriodicBox;
use grains_core::effects::vdw_well::WellKind;
use grains_core::neighbours::fold_pairs_within;
use grains_core::Vec3;
use std::collections::{BTreeMap, VecDeque};

/// Cluster statistics of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterStats {
    /// Contacts (pairs within the tolerance).
    pub contacts: usize,
    /// ⟨Z⟩ = 2 contacts / N.
    pub z_mean: f64,
    /// Size of each cluster, sorted descending.
    pub sizes: Vec<usize>,
    /// ⟨ξ_i⟩, particle-weighted (ch4 eq. 4.4) [m].
    pub xi: [f64; 3],
    /// (1/N_c) Σ_l ξ_i^l [m].
    pub xi_per_cluster: [f64; 3],
    /// Some cluster wraps along axis i.
    pub percolates: [bool; 3],
    /// Cluster label of each particle (0 = largest).
    pub label: Vec<u32>,
}

impl ClusterStats {
    /// Number of clusters of exactly `s` particles.
    pub fn count_of(&self, s: usize) -> usize {
        self.sizes.iter().filter(|&&k| k == s).count()
    }
}

/// The winding numbers (n_x, n_y, n_z) of a closed loop whose unwrapped end is `r` away from
/// its start: r = n_x (L_x, 0, 0) + n_y (s, L_y, 0) + n_z (0, 0, L_z) in the lattice of the
/// Lees-Edwards images with offset `s` (s = 0 for a plain box).
fn winding(r: Vec3, l: Vec3, s: f64) -> [f64; 3] {
    let ny = (r.y / l.y).round();
    [((r.x - ny * s) / l.x).round(), ny, (r.z / l.z).round()]
}

/// Every pair (i < j, sorted) of particles at `pos` with radii `radius` in `domain` whose gap
/// r − R_i − R_j is at most `gap`, with its minimum-image separation d = x_i − x_j.
pub fn pairs_within(
    pos: &[Vec3],
    radius: &[f64],
    domain: &PeriodicBox,
    gap: f64,
) -> Vec<(u32, u32, Vec3)> {
    let r_big = radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_big + gap;
    let mut pairs: Vec<(u32, u32, Vec3)> = fold_pairs_within(
        pos,
        domain,
        reach * (1.0 + 1e-12),
        (
            Vec::new,
            |acc: &mut Vec<(u32, u32, Vec3)>, i, j, d: Vec3| {
                if d.norm() <= radius[i] + radius[j] + gap {
                    acc.push((i as u32, j as u32, d));
                }
            },
            |mut a, b| {
                a.extend(b);
                a
            },
        ),
    );
    pairs.sort_by_key(|p| (p.0, p.1));
    pairs
}

/// Finds the clusters of particles at `pos` with radii `radius` in `domain`, a contact being a
/// pair with r ≤ R_i + R_j + `tol`.
pub fn find_clusters(pos: &[Vec3], radius: &[f64], domain: &PeriodicBox, tol: f64) -> ClusterStats {
    clusters_of(pos, &pairs_within(pos, radius, domain, tol), domain)
}

/// The clusters of the contact graph whose bonds are `pairs` (sorted, from [`pairs_within`]).
pub fn clusters_of(pos: &[Vec3], pairs: &[(u32, u32, Vec3)], domain: &PeriodicBox) -> ClusterStats {
    let n = pos.len();
    // Adjacency (CSR) with the bond vector d = x_i − x_j (minimum image) seen from i.
    let mut deg = vec![0u32; n + 1];
    for &(i, j, _) in pairs {
        deg[i as usize + 1] += 1;
        deg[j as usize + 1] += 1;
    }
    for k in 0..n {
        deg[k + 1] += deg[k];
    }
    let mut fill = deg.clone();
    let mut adj = vec![(0u32, Vec3::zeros()); 2 * pairs.len()];
    for &(i, j, d) in pairs {
        adj[fill[i as usize] as usize] = (j, d);
        fill[i as usize] += 1;
        adj[fill[j as usize] as usize] = (i, -d);
        fill[j as usize] += 1;
    }
    let l = domain.lengths();
    // The sliding image offset as the smallest shift, in [−L_x/2, L_x/2): the lattice vector
    // of the box above is (s, L_y, 0), defined only up to whole L_x; the smallest s makes a
    // strand that merely crosses the sliding boundary wind along y alone (ch4 §2.5).
    let s = domain.offset() - l.x * (domain.offset() / l.x).round();
    let mut unwrapped = vec![Vec3::zeros(); n];
    let mut seen = vec![false; n];
    let mut comp = vec![u32::MAX; n];
    struct Cl {
        size: usize,
        lo: Vec3,
        hi: Vec3,
        wraps: [bool; 3],
    }
    let mut clusters: Vec<Cl> = Vec::new();
    let mut queue = VecDeque::new();
    for root in 0..n {
        if seen[root] {
            continue;
        }
        let id = clusters.len() as u32;
        seen[root] = true;
        comp[root] = id;
        unwrapped[root] = pos[root];
        let mut c = Cl {
            size: 0,
            lo: pos[root],
            hi: pos[root],
            wraps: [false; 3],
        };
        queue.push_back(root);
        while let Some(a) = queue.pop_front() {
            c.size += 1;
            c.lo = c.lo.inf(&unwrapped[a]);
            c.hi = c.hi.sup(&unwrapped[a]);
            for &(b, d) in &adj[deg[a] as usize..deg[a + 1] as usize] {
                let b = b as usize;
                // d = x_a − x_b, so x_b = x_a − d in the unwrapped frame.
                let ub = unwrapped[a] - d;
                if !seen[b] {
                    seen[b] = true;
                    comp[b] = id;
                    unwrapped[b] = ub;
                    queue.push_back(b);
                } else {
                    let n = winding(ub - unwrapped[b], l, s);
                    for (w, nk) in c.wraps.iter_mut().zip(n) {
                        *w |= nk != 0.0;
                    }
                }
            }
        }
        clusters.push(c);
    }
    let mut xi = [0.0; 3];
    let mut xi_c = [0.0; 3];
    let mut perc = [false; 3];
    for c in &clusters {
        for k in 0..3 {
            let ext = if c.wraps[k] {
                l[k]
            } else {
                (c.hi[k] - c.lo[k]).min(l[k])
            };
            xi[k] += c.size as f64 * 0.5 * ext;
            xi_c[k] += 0.5 * ext;
            perc[k] |= c.wraps[k];
        }
    }
    let nc = clusters.len().max(1) as f64;
    for k in 0..3 {
        xi[k] /= n.max(1) as f64;
        xi_c[k] /= nc;
    }
    // Labels by decreasing size (ties by first particle) so label 0 is the largest cluster.
    let mut order: Vec<usize> = (0..clusters.len()).collect();
    order.sort_by(|&a, &b| clusters[b].size.cmp(&clusters[a].size).then(a.cmp(&b)));
    let mut rank = vec![0u32; clusters.len()];
    for (r, &c) in order.iter().enumerate() {
        rank[c] = r as u32;
    }
    ClusterStats {
        contacts: pairs.len(),
        z_mean: 2.0 * pairs.len() as f64 / n.max(1) as f64,
        sizes: order.iter().map(|&c| clusters[c].size).collect(),
        xi,
        xi_per_cluster: xi_c,
        percolates: perc,
        label: comp.iter().map(|&c| rank[c as usize]).collect(),
    }
}

/// The clusters analyzer.
pub struct Clusters {
    tol_d: Option<f64>,
    tol: f64,
    /// The run's well, when it has cohesion with a depth.
    well: Option<Well>,
    /// Reference effective radius D/4 [m] of Φ_vdW.
    r_eff_ref: f64,
    /// Frames seen, and frames with a cluster percolating along each axis.
    frames: u64,
    percolated: [u64; 3],
    last: Option<String>,
}

impl Clusters {
    /// `tol_d`: contact tolerance δ_tol in diameters (None: d0 with cohesion, else 0).
    pub fn new(tol_d: Option<f64>) -> Result<Self, AnalyzerError> {
        if let Some(t) = tol_d {
            if !(0.0..1.0).contains(&t) {
                return Err(AnalyzerError::Option {
                    analyzer: "clusters",
                    option: "--contact-tol",
                    value: t,
                    allowed: "[0, 1) diameters".into(),
                });
            }
        }
        Ok(Self {
            tol_d,
            tol: 0.0,
            well: None,
            r_eff_ref: 0.0,
            frames: 0,
            percolated: [0; 3],
            last: None,
        })
    }
}

impl Analyzer for Clusters {
    fn name(&self) -> &'static str {
        "clusters"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        let d = run.diameter();
        self.tol = match self.tol_d {
            Some(t) => t * d,
            None => run.param("d0").unwrap_or(0.0),
        };
        self.r_eff_ref = 0.25 * d;
        self.well = match run.param("well_shape") {
            None => None,
            Some(code) => {
                let kind = WellKind::from_code(code).ok_or_else(|| AnalyzerError::Frame {
                    analyzer: "clusters",
                    message: format!(
                        "run/start well_shape = {code} is not a known well code (0, 1, 2)"
                    ),
                })?;
                Some(Well {
                    kind,
                    d0: run.require("clusters", "d0")?,
                    x_cut: run.require("clusters", "x_cut")?,
                })
            }
        };
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let domain = ctx.domain();
        // One pair search serves the contact graph and the well (its cutoff is usually the
        // longer reach); the contacts are the pairs within the tolerance.
        let reach = self.well.map_or(self.tol, |w| w.x_cut.max(self.tol));
        let pairs = pairs_within(&f.pos, &f.radius, &domain, reach);
        let phi_loc = self
            .well
            .and_then(|w| local_potential(&pairs, &f.radius, &w, self.r_eff_ref))
            .unwrap_or(f64::NAN);
        let (r, tol) = (&f.radius, self.tol);
        let contacts: Vec<(u32, u32, Vec3)> = if reach > tol {
            pairs
                .into_iter()
                .filter(|&(i, j, d)| d.norm() <= r[i as usize] + r[j as usize] + tol)
                .collect()
        } else {
            pairs
        };
        let st = clusters_of(&f.pos, &contacts, &domain);
        self.frames += 1;
        for k in 0..3 {
            self.percolated[k] += u64::from(st.percolates[k]);
        }
        let mut hist: BTreeMap<usize, u64> = BTreeMap::new();
        for &s in &st.sizes {
            *hist.entry(s).or_default() += 1;
        }
        let largest = st.sizes.first().copied().unwrap_or(0);
        self.last = Some(format!(
            "<Z> {:.4}, {} clusters, largest {largest}, monomers {}, dimers {}, xi {:.3} {:.3} {:.3}, <Phi_loc>/Phi_vdW {phi_loc:.3}, percolated in {:.0}/{:.0}/{:.0} % of {} frames",
            st.z_mean,
            st.sizes.len(),
            st.count_of(1),
            st.count_of(2),
            st.xi[0],
            st.xi[1],
            st.xi[2],
            100.0 * self.percolated[0] as f64 / self.frames as f64,
            100.0 * self.percolated[1] as f64 / self.frames as f64,
            100.0 * self.percolated[2] as f64 / self.frames as f64,
            self.frames
        ));
        let row = Table::new()
            .f64("time", vec![ctx.header.time])
            .u64("contacts", vec![st.contacts as u64])
            .f64("z_mean", vec![st.z_mean])
            .u64("clusters", vec![st.sizes.len() as u64])
            .u64("largest", vec![largest as u64])
            .u64("monomers", vec![st.count_of(1) as u64])
            .u64("dimers", vec![st.count_of(2) as u64])
            .u64("trimers", vec![st.count_of(3) as u64])
            .f64("xi_x", vec![st.xi[0]])
            .f64("xi_y", vec![st.xi[1]])
            .f64("xi_z", vec![st.xi[2]])
            .f64("xi_cluster_x", vec![st.xi_per_cluster[0]])
            .f64("xi_cluster_y", vec![st.xi_per_cluster[1]])
            .f64("xi_cluster_z", vec![st.xi_per_cluster[2]])
            .flag("percolates_x", vec![st.percolates[0]])
            .flag("percolates_y", vec![st.percolates[1]])
            .flag("percolates_z", vec![st.percolates[2]])
            .f64("phi_loc", vec![phi_loc])
            .f64("contact_tol", vec![self.tol])
            .output("clusters", ctx.header)?;
        let sizes = Table::new()
            .u64("size", hist.keys().map(|&k| k as u64).collect())
            .u64("count", hist.values().copied().collect())
            .output("clusters/sizes", ctx.header)?;
        Ok(vec![row, sizes])
    }

    fn summary(&self) -> Option<String> {
        self.last.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(l: f64) -> PeriodicBox {
        PeriodicBox::cube(l).unwrap()
    }

    #[test]
    fn isolated_monomers() {
        let pos: Vec<Vec3> = (0..27)
            .map(|k| {
                Vec3::new(
                    (k % 3) as f64 * 3.0 + 1.0,
                    ((k / 3) % 3) as f64 * 3.0 + 1.0,
                    (k / 9) as f64 * 3.0 + 1.0,
                )
            })
            .collect();
        let st = find_clusters(&pos, &[0.5; 27], &cube(9.0), 0.0);
        assert_eq!(st.contacts, 0);
        assert_eq!(st.sizes, vec![1; 27]);
        assert_eq!(st.z_mean, 0.0);
        assert_eq!(st.xi, [0.0; 3]);
        assert_eq!(st.percolates, [false; 3]);
    }

    #[test]
    fn dimer_chain_across_the_boundary() {
        // A chain of 4 touching spheres along x that crosses x = 0 (box 20), plus two monomers.
        let l = 20.0;
        let xs = [18.6, 19.6, 0.6, 1.6];
        let mut pos: Vec<Vec3> = xs.iter().map(|&x| Vec3::new(x, 5.0, 5.0)).collect();
        pos.push(Vec3::new(10.0, 10.0, 10.0));
        pos.push(Vec3::new(10.0, 15.0, 3.0));
        let st = find_clusters(&pos, &[0.5; 6], &cube(l), 1e-9);
        assert_eq!(st.contacts, 3);
        assert_eq!(st.sizes, vec![4, 1, 1]);
        assert!((st.z_mean - 1.0).abs() < 1e-12);
        // Extent of the chain along x: 3 D, so ξ = 1.5 for 4 of 6 particles.
        assert!((st.xi[0] - 4.0 * 1.5 / 6.0).abs() < 1e-9, "xi {:?}", st.xi);
        assert_eq!(st.xi[1], 0.0);
        assert_eq!(st.percolates, [false; 3]);
        assert_eq!(st.label[0], 0);
        // A dimer across the boundary in y.
        let pos = vec![Vec3::new(3.0, 19.7, 3.0), Vec3::new(3.0, 0.7, 3.0)];
        let st = find_clusters(&pos, &[0.5, 0.5], &cube(l), 1e-9);
        assert_eq!(st.sizes, vec![2]);
        assert!((st.xi[1] - 0.5).abs() < 1e-9);
        assert_eq!(st.count_of(2), 1);
    }

    #[test]
    fn isotropic_dimers_give_a_quarter_diameter_per_contact() {
        // ch4 V14: with monomers and isotropically oriented dimers only, <xi_i>/<Z> = D/4 on
        // every axis (a dimer spans D|n_i|, ξ = D|n_i|/2, and <|n_i|> = 1/2). Dimers on every
        // other site of a lattice 4 D apart never touch a neighbour; monomers fill the rest.
        use grains_core::rng::Rng;
        let (d, a, m) = (1.0, 4.0, 14);
        let mut rng = Rng::new(11);
        let mut pos = Vec::new();
        let mut dimers = 0usize;
        for k in 0..m * m * m {
            let c = Vec3::new((k % m) as f64, ((k / m) % m) as f64, (k / (m * m)) as f64) * a
                + Vec3::repeat(0.5 * a);
            if k % 2 == 0 {
                let n = Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                pos.push(c + n * (0.5 * d));
                pos.push(c - n * (0.5 * d));
                dimers += 1;
            } else {
                pos.push(c);
            }
        }
        let st = find_clusters(&pos, &vec![0.5 * d; pos.len()], &cube(a * m as f64), 1e-9);
        assert_eq!(st.count_of(2), dimers);
        assert_eq!(st.contacts, dimers);
        // The standard error of the mean of D|n_i|/2 over the dimers: sd(|n_i|) = sqrt(1/12).
        let se = 0.5 * d * (1.0f64 / 12.0).sqrt() / (dimers as f64).sqrt();
        for i in 0..3 {
            let ratio = st.xi[i] / st.z_mean;
            assert!(
                (ratio - 0.25 * d).abs() < 4.0 * se,
                "axis {i}: <xi>/<Z> = {ratio:.4} against D/4 (s.e. {se:.4})"
            );
        }
    }

    #[test]
    fn percolating_lattice_strand() {
        // 10 touching spheres spanning a box of side 10 along z: the strand closes on itself.
        let pos: Vec<Vec3> = (0..10)
            .map(|k| Vec3::new(2.0, 3.0, k as f64 + 0.5))
            .collect();
        let st = find_clusters(&pos, &[0.5; 10], &cube(10.0), 1e-9);
        assert_eq!(st.sizes, vec![10]);
        assert_eq!(st.contacts, 10);
        assert_eq!(st.percolates, [false, false, true]);
        assert!((st.xi[2] - 5.0).abs() < 1e-12);
        assert_eq!(st.xi[0], 0.0);
        // Remove one sphere: the strand no longer wraps; extent is 8 D.
        let st = find_clusters(&pos[..9], &[0.5; 9], &cube(10.0), 1e-9);
        assert_eq!(st.percolates, [false; 3]);
        assert!((st.xi[2] - 4.0).abs() < 1e-12);
    }

    /// A box of side 10 sheared so that the image above is offset by `s`.
    fn sheared(s: f64) -> PeriodicBox {
        let mut b = PeriodicBox::sheared(Vec3::new(10.0, 10.0, 10.0), 1.0).unwrap();
        // s = γ̇ L_y t.
        b.set_time(s / 10.0);
        assert!((b.offset() - s).abs() < 1e-12);
        b
    }

    /// `n` touching spheres stepping by `step` from `start`, wrapped into the box.
    fn strand(b: &PeriodicBox, start: Vec3, step: Vec3, n: usize) -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let mut x = start + step * k as f64;
                let mut v = Vec3::zeros();
                b.wrap_moving(&mut x, &mut v);
                x
            })
            .collect()
    }

    #[test]
    fn lees_edwards_strands_wind_along_the_gradient_only() {
        // A strand climbing one box in y and drifting by the image offset s closes on the image
        // of its first sphere: it winds along y alone, at s = 3 and at s = 7 (≡ −3, drift −3).
        for (s, drift) in [(3.0, 3.0), (7.0, -3.0)] {
            let b = sheared(s);
            let pos = strand(
                &b,
                Vec3::new(4.0, 0.4, 5.0),
                Vec3::new(drift / 12.0, 10.0 / 12.0, 0.0),
                12,
            );
            let st = find_clusters(&pos, &[0.5; 12], &b, 1e-9);
            assert_eq!(st.sizes, vec![12], "s = {s}");
            assert_eq!(st.contacts, 12, "s = {s}");
            assert_eq!(st.percolates, [false, true, false], "s = {s}");
            assert!((st.xi[1] - 5.0).abs() < 1e-12);
            assert!(
                (st.xi[0] - 0.5 * 11.0 * 3.0 / 12.0).abs() < 1e-9,
                "{:?}",
                st.xi
            );
        }
        // Twice up in y (drift 2s along x) and once along z: the loop's x shift 2s = 6 exceeds
        // L_x/2, but in the lattice of the images it winds along y and z, not x.
        let b = sheared(3.0);
        let pos = strand(
            &b,
            Vec3::new(2.0, 0.4, 1.0),
            Vec3::new(0.25, 10.0 / 12.0, 5.0 / 12.0),
            24,
        );
        let st = find_clusters(&pos, &[0.5; 24], &b, 1e-9);
        assert_eq!(st.sizes, vec![24]);
        assert_eq!(st.contacts, 24);
        assert_eq!(st.percolates, [false, true, true]);
        // Cut the loop: a strand across the sliding boundary that does not wind, extent 22 steps.
        let st = find_clusters(&pos[..23], &[0.5; 23], &b, 1e-9);
        assert_eq!(st.percolates, [false; 3]);
        assert!((st.xi[0] - 0.5 * 22.0 * 0.25).abs() < 1e-9, "{:?}", st.xi);
        assert!(
            (st.xi[1] - 5.0).abs() < 1e-12,
            "capped at L_y/2: {:?}",
            st.xi
        );
        // A dimer bonded only through the sliding image: particle b sits under a's image.
        let b = sheared(3.0);
        let pos = vec![Vec3::new(3.0, 9.7, 3.0), Vec3::new(0.0, 0.7, 3.0)];
        let st = find_clusters(&pos, &[0.5; 2], &b, 1e-9);
        assert_eq!(st.sizes, vec![2]);
        assert!(
            (st.xi[1] - 0.5).abs() < 1e-9 && st.xi[0].abs() < 1e-9,
            "{:?}",
            st.xi
        );
    }

    #[test]
    fn tolerance_counts_nearly_touching_pairs() {
        let pos = vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(2.001, 1.0, 1.0)];
        assert_eq!(
            find_clusters(&pos, &[0.5, 0.5], &cube(10.0), 0.0).contacts,
            0
        );
        assert_eq!(
            find_clusters(&pos, &[0.5, 0.5], &cube(10.0), 0.002).contacts,
            1
        );
    }
}
