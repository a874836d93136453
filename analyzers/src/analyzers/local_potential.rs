//! The average local cohesive potential ⟨Φ_loc⟩/Φ_vdW (ch4 §2.6, Markutsya et al. 2014): for
//! each particle the sum of |Φ(δ_ij)| over every neighbour within the well's cutoff, divided by
//! the contact value Φ_vdW, averaged over particles. The full per-particle sum is used (each
//! pair counts for both partners, unlike LAMMPS `compute pe/atom`), so that a contact counts
//! ≈ 1 and the value compares with the coordination number (isostatic Z = 6 for smooth
//! spheres, ch4 V15). Φ is the unshifted well, saturated at Φ_vdW in contact (the linear
//! in-contact term is negligible, ch4 §2.6); polydisperse pairs weigh by a_r/a_r,ref.

use grains_core::domain::PeriodicBox;
use grains_core::effects::vdw_well::WellKind;
use grains_core::neighbours::fold_pairs_within;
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

/// ⟨Φ_loc⟩/Φ_vdW of particles at `pos` with radii `radius`, the reference effective radius
/// being `r_eff_ref` [m]. None for a well without depth (`none`).
pub fn local_potential(
    pos: &[Vec3],
    radius: &[f64],
    domain: &PeriodicBox,
    well: &Well,
    r_eff_ref: f64,
) -> Option<f64> {
    if well.kind == WellKind::None || pos.is_empty() {
        return None;
    }
    let r_big = radius.iter().cloned().fold(0.0, f64::max);
    let reach = 2.0 * r_big + well.x_cut;
    let sum = fold_pairs_within(
        pos,
        domain,
        reach * (1.0 + 1e-12),
        (
            || 0.0,
            |acc: &mut f64, i, j, d: Vec3| {
                let (ri, rj) = (radius[i], radius[j]);
                let gap = d.norm() - ri - rj;
                *acc += well.ratio(gap, ri * rj / (ri + rj) / r_eff_ref);
            },
            |a, b| a + b,
        ),
    );
    // Each pair adds to both partners' sums.
    Some(2.0 * sum / pos.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let phi = local_potential(&pos, &[0.5; 6], &b, &w, 0.25).unwrap();
        let want = 2.0 * (1.0 + 1.0 + 1.0 / 9.0) / 6.0;
        assert!((phi - want).abs() < 1e-9, "{phi} vs {want}");
        // Beyond the cutoff (99 d0) nothing counts.
        let far = vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(2.995, 1.0, 1.0)];
        assert_eq!(local_potential(&far, &[0.5; 2], &b, &w, 0.25), Some(0.0));
        // Across the periodic boundary the pair is found.
        let wrap = vec![Vec3::new(0.2, 3.0, 3.0), Vec3::new(9.2, 3.0, 3.0)];
        let phi = local_potential(&wrap, &[0.5; 2], &b, &w, 0.25).unwrap();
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
        assert_eq!(local_potential(&pos, &[0.5; 2], &b, &w, 0.25), None);
    }
}
