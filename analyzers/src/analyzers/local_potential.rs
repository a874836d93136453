//! The average local cohesive potential ⟨Φ_loc⟩/Φ_vdW (ch4 §2.6, Markutsya et al. 2014): for
//! each particle the sum of |Φ(δ_ij)| over every neighbour within the well's cutoff, divided by
//! the contact value Φ_vdW, averaged over particles. The full per-particle sum is used (each
//! pair counts for both partners, unlike LAMMPS `compute pe/atom`), so that a contact counts
//! ≈ 1 and the value compares with the coordination number (isostatic Z = 6 for smooth
//! spheres, ch4 V15). Φ is the unshifted well, saturated at Φ_vdW in contact (the linear
//! in-contact term is negligible, ch4 §2.6); polydisperse pairs weigh by a_r/a_r,ref.

use grains_core::effects::vdw_well::WellKind;
use grains_core::Vec3;

/// The well a run used, from its run/start constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Well {
    /// Shape (ch2 Fig. 2.1).
    pub kind: WellKind,
    /// Interatomic distance d0 [m].
    pub d0: f64,
    /// Gap beyond which the well is cut [m].
    pub x_cut: f64,
}

impl Well {
    /// |Φ(gap)|/Φ_vdW for a pair of effective radius a_r over the reference a_r,ref; 0 at or
    /// beyond the cutoff.
    pub fn ratio(&self, gap: f64, r_ratio: f64) -> f64 {
        if gap >= self.x_cut {
            return 0.0;
        }
        let at = |x: f64| self.kind.potential_scaled(x, self.d0);
        r_ratio * at(gap.max(0.0)) / at(0.0)
    }
}

/// ⟨Φ_loc⟩/Φ_vdW of particles with radii `radius` from their `pairs` (i, j, separation) that
/// reach at least to the well's cutoff (`clusters::pairs_within` with gap ≥ x_cut), the
/// reference effective radius being `r_eff_ref` [m]. None for a well without depth (`none`).
pub fn local_potential(
    pairs: &[(u32, u32, Vec3)],
    radius: &[f64],
    well: &Well,
    r_eff_ref: f64,
) -> Option<f64> {
    if well.kind == WellKind::None || radius.is_empty() {
        return None;
    }
    let sum: f64 = pairs
        .iter()
        .map(|&(i, j, d)| {
            let (ri, rj) = (radius[i as usize], radius[j as usize]);
            well.ratio(d.norm() - ri - rj, ri * rj / (ri + rj) / r_eff_ref)
        })
        .sum();
    // Each pair adds to both partners' sums.
    Some(2.0 * sum / radius.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyzers::clusters::pairs_within;
    use grains_core::domain::PeriodicBox;

    /// ⟨Φ_loc⟩/Φ_vdW of monodisperse spheres of radius 0.5 (a_r,ref = 0.25) in the box `b`.
    fn phi_loc(pos: &[Vec3], b: &PeriodicBox, w: &Well) -> Option<f64> {
        let r = vec![0.5; pos.len()];
        local_potential(&pairs_within(pos, &r, b, w.x_cut), &r, w, 0.25)
    }

    fn offset(d0: f64, cutoff: f64) -> Well {
        Well {
            kind: WellKind::Offset,
            d0,
            x_cut: (cutoff - 1.0) * d0,
        }
    }

    #[test]
    fn contacts_count_one_and_the_well_decays_as_d0_over_gap_plus_d0() {
        let b = PeriodicBox::cube(10.0).unwrap();
        let w = offset(0.01, 100.0);
        // A touching pair, an overlapping pair, and a pair at gap 8 d0, where the offset well
        // is Φ_vdW d0/(8 d0 + d0) = Φ_vdW/9 (ch2 §2.2).
        let pos = vec![
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(5.0, 5.0, 5.0),
            Vec3::new(5.999, 5.0, 5.0),
            Vec3::new(1.0, 8.0, 1.0),
            Vec3::new(2.08, 8.0, 1.0),
        ];
        let phi = phi_loc(&pos, &b, &w).unwrap();
        let want = 2.0 * (1.0 + 1.0 + 1.0 / 9.0) / 6.0;
        assert!((phi - want).abs() < 1e-9, "{phi} vs {want}");
        // Beyond the cutoff (99 d0) nothing counts.
        let far = vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(2.995, 1.0, 1.0)];
        assert_eq!(phi_loc(&far, &b, &w), Some(0.0));
        // Across the periodic boundary the pair is found.
        let wrap = vec![Vec3::new(0.2, 3.0, 3.0), Vec3::new(9.2, 3.0, 3.0)];
        let phi = phi_loc(&wrap, &b, &w).unwrap();
        assert!((phi - 1.0).abs() < 1e-9, "{phi}");
    }

    #[test]
    fn a_well_without_depth_has_no_local_potential() {
        let b = PeriodicBox::cube(10.0).unwrap();
        let w = Well {
            kind: WellKind::None,
            d0: 0.01,
            x_cut: 0.0,
        };
        let pos = vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(2.0, 1.0, 1.0)];
        assert_eq!(phi_loc(&pos, &b, &w), None);
    }
}
