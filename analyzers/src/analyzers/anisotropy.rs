//! `anisotropy`: the contact fabric F_ab = ⟨n_a n_b⟩ over touching pairs, its deviator, the
//! ch4 projection u_2^1/u_0^0 = −√15 F_xy (ch4 §2.7; positive when contacts gather along the
//! compression axis of u_x = γ̇ y), the coordination number ⟨Z⟩ = 2 N_c/N, and optionally the
//! angular histogram of contact directions on the 8·4^level triangles of the subdivided
//! octahedron (ch4 §2.7), each normalised by its exact solid angle (Van Oosterom-Strackee).
//!
//! Contacts are pairs with r ≤ R_i + R_j + tol (tol as in `clusters`: d0 of the run's cohesion,
//! or 0), found with the Lees-Edwards nearest image of the frame's time. This reads geometry
//! only; no force is re-derived.

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::domain::PeriodicBox;
use grains_core::neighbours::fold_pairs_within;
use grains_core::Vec3;

/// The fabric of one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fabric {
    /// F_ab = ⟨n_a n_b⟩ (trace 1).
    pub f: [[f64; 3]; 3],
    /// Number of contacts.
    pub contacts: u64,
}

/// Unit normals of all touching pairs (within `tol` of contact).
pub fn contact_normals(pos: &[Vec3], radius: &[f64], domain: &PeriodicBox, tol: f64) -> Vec<Vec3> {
    let r_max = 2.0 * radius.iter().copied().fold(0.0, f64::max) + tol;
    fold_pairs_within(
        pos,
        domain,
        r_max,
        (
            Vec::new,
            |acc: &mut Vec<Vec3>, i, j, d: Vec3| {
                let dist = d.norm();
                if dist <= radius[i] + radius[j] + tol && dist > 0.0 {
                    acc.push(d / dist);
                }
            },
            |mut a, b| {
                a.extend(b);
                a
            },
        ),
    )
}

/// The fabric tensor of a set of contact normals.
pub fn fabric(normals: &[Vec3]) -> Fabric {
    let mut f = [[0.0; 3]; 3];
    let n = normals.len().max(1) as f64;
    for e in normals {
        for a in 0..3 {
            for b in 0..3 {
                f[a][b] += e[a] * e[b] / n;
            }
        }
    }
    Fabric {
        f,
        contacts: normals.len() as u64,
    }
}

/// The spherical triangles of the octahedron subdivided `level` times (8·4^level), vertices on
/// the unit sphere.
pub fn octahedron_bins(level: u32) -> Vec<[Vec3; 3]> {
    let (x, y, z) = (Vec3::x(), Vec3::y(), Vec3::z());
    let mut tris = Vec::new();
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                tris.push([x * sx, y * sy, z * sz]);
            }
        }
    }
    for _ in 0..level {
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let (ab, bc, ca) = (
                (a + b).normalize(),
                (b + c).normalize(),
                (c + a).normalize(),
            );
            next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        tris = next;
    }
    tris
}

/// Solid angle of a spherical triangle (Van Oosterom & Strackee 1983).
pub fn solid_angle(t: &[Vec3; 3]) -> f64 {
    let [a, b, c] = t;
    let num = a.dot(&b.cross(c)).abs();
    let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    2.0 * num.atan2(den)
}

/// Index of the bin that contains direction `e`.
fn bin_of(bins: &[[Vec3; 3]], e: &Vec3) -> usize {
    // Inside a spherical triangle: e on the inner side of the three great-circle planes.
    let mut best = (f64::NEG_INFINITY, 0);
    for (k, [a, b, c]) in bins.iter().enumerate() {
        let s = [a.cross(b).dot(e), b.cross(c).dot(e), c.cross(a).dot(e)];
        let orient = a.cross(b).dot(c).signum();
        let m = s.iter().map(|v| v * orient).fold(f64::INFINITY, f64::min);
        if m > best.0 {
            best = (m, k);
        }
    }
    best.1
}

/// The anisotropy analyzer.
pub struct Anisotropy {
    tol: Option<f64>,
    tol_m: f64,
    bins: Vec<[Vec3; 3]>,
    n: usize,
    last: Option<String>,
}

impl Anisotropy {
    /// A new analyzer; `level` ≥ 0 adds the angular histogram (None: fabric only).
    pub fn new(tol: Option<f64>, level: Option<u32>) -> Result<Self, AnalyzerError> {
        if let Some(l) = level.filter(|&l| l > 5) {
            return Err(AnalyzerError::Option {
                analyzer: "anisotropy",
                option: "octahedron-level",
                value: l as f64,
                allowed: "0..=5 (8 to 8192 bins)".into(),
            });
        }
        Ok(Self {
            tol,
            tol_m: 0.0,
            bins: level.map(octahedron_bins).unwrap_or_default(),
            n: 0,
            last: None,
        })
    }
}

impl Analyzer for Anisotropy {
    fn name(&self) -> &'static str {
        "anisotropy"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        let d = run.diameter();
        self.tol_m = match self.tol {
            Some(t) => t * d,
            None => run.param("d0").unwrap_or(0.0),
        };
        self.n = run.start.n_particles as usize;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let normals = contact_normals(&f.pos, &f.radius, &ctx.domain(), self.tol_m);
        let fab = fabric(&normals);
        let m = fab.f;
        let u21 = -(15.0f64).sqrt() * m[0][1];
        let z = 2.0 * fab.contacts as f64 / f.pos.len().max(1) as f64;
        self.last = Some(format!(
            "<Z> = {z:.4}, u21/u00 = {u21:.4}, F_xx-1/3 = {:.4}, F_yy-1/3 = {:.4}",
            m[0][0] - 1.0 / 3.0,
            m[1][1] - 1.0 / 3.0
        ));
        let third = 1.0 / 3.0;
        let mut out = vec![Table::new()
            .f64("time", vec![ctx.header.time])
            .u64("contacts", vec![fab.contacts])
            .f64("Z", vec![z])
            .f64("F_xx", vec![m[0][0]])
            .f64("F_yy", vec![m[1][1]])
            .f64("F_zz", vec![m[2][2]])
            .f64("F_xy", vec![m[0][1]])
            .f64("F_xz", vec![m[0][2]])
            .f64("F_yz", vec![m[1][2]])
            .f64("dev_xx", vec![m[0][0] - third])
            .f64("dev_yy", vec![m[1][1] - third])
            .f64("dev_zz", vec![m[2][2] - third])
            .f64("u21_over_u00", vec![u21])
            .output("anisotropy", ctx.header)?];
        if !self.bins.is_empty() {
            let mut count = vec![0u64; self.bins.len()];
            for e in &normals {
                // Both orientations of a pair: the angular distribution is symmetric.
                count[bin_of(&self.bins, e)] += 1;
                count[bin_of(&self.bins, &-e)] += 1;
            }
            let total = (2 * normals.len()).max(1) as f64;
            let omega: Vec<f64> = self.bins.iter().map(solid_angle).collect();
            let centre: Vec<Vec3> = self
                .bins
                .iter()
                .map(|[a, b, c]| (a + b + c).normalize())
                .collect();
            // Density per solid angle relative to isotropy (1 everywhere for isotropic contacts).
            let density: Vec<f64> = count
                .iter()
                .zip(&omega)
                .map(|(c, w)| *c as f64 / total * 4.0 * std::f64::consts::PI / w)
                .collect();
            out.push(
                Table::new()
                    .f64("e_x", centre.iter().map(|e| e.x).collect())
                    .f64("e_y", centre.iter().map(|e| e.y).collect())
                    .f64("e_z", centre.iter().map(|e| e.z).collect())
                    .f64("solid_angle", omega)
                    .u64("count", count)
                    .f64("density", density)
                    .output("anisotropy/angular", ctx.header)?,
            );
        }
        Ok(out)
    }

    fn summary(&self) -> Option<String> {
        self.last.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grains_core::rng::Rng;

    #[test]
    fn octahedron_bins_tile_the_sphere() {
        for level in 0..4 {
            let bins = octahedron_bins(level);
            assert_eq!(bins.len(), 8 * 4usize.pow(level));
            let total: f64 = bins.iter().map(solid_angle).sum();
            assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-9, "{total}");
        }
    }

    #[test]
    fn isotropic_normals_give_an_isotropic_fabric_and_flat_histogram() {
        let mut rng = Rng::new(5);
        let normals: Vec<Vec3> = (0..200_000)
            .map(|_| Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize())
            .collect();
        let f = fabric(&normals).f;
        for a in 0..3 {
            assert!((f[a][a] - 1.0 / 3.0).abs() < 0.004);
            assert!(f[a][(a + 1) % 3].abs() < 0.004);
        }
        let bins = octahedron_bins(2);
        let mut count = vec![0.0; bins.len()];
        for e in &normals {
            count[bin_of(&bins, e)] += 1.0;
        }
        for (c, t) in count.iter().zip(&bins) {
            let want = normals.len() as f64 * solid_angle(t) / (4.0 * std::f64::consts::PI);
            assert!((c - want).abs() < 5.0 * want.sqrt(), "{c} vs {want}");
        }
    }

    #[test]
    fn contacts_along_the_compression_axis_give_positive_u21() {
        // n along (1, −1, 0)/√2: the compression axis of u_x = γ̇ y (e_x e_y < 0).
        let e = Vec3::new(1.0, -1.0, 0.0).normalize();
        let f = fabric(&[e, -e]).f;
        let u21 = -(15.0f64).sqrt() * f[0][1];
        assert!((u21 - 15.0f64.sqrt() / 2.0).abs() < 1e-12);
    }
}
