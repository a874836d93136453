//! Lees-Edwards sliding images for homogeneous simple shear u_x = γ̇ (y − L_y/2): the image of
//! the box above is shifted along x by the accumulated offset s(t) = γ̇ L_y t (mod L_x) and moves
//! at +γ̇ L_y, so a particle leaving through y = L_y re-enters at y − L_y with x − s and
//! v_x − γ̇ L_y, and a pair separated across the boundary sees the image shift and the
//! streaming-velocity jump.
//!
//! Note: ch4 §1.5 (triclinic deforming box, equivalent to Lees & Edwards 1972), ch4 §7 hard
//! cases (image shifts, remaps, history keyed by ids). Flow x, gradient y, vorticity z.
//! Parameters: box sides L [m], shear rate γ̇ [1/s]. Validity: any accumulated strain (the offset
//! is kept in [0, L_x)); one box crossing per step. The neighbour skin must cover the image
//! motion between rebuilds (γ̇ L_y Δt per step). References: Lees & Edwards 1972; Allen &
//! Tildesley 2017 §5.7.

use super::{DomainError, PeriodicBox};
use crate::state::Vec3;

/// A sheared periodic box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeesEdwards {
    base: PeriodicBox,
    /// Shear rate γ̇ [1/s].
    pub shear_rate: f64,
    /// Image offset s along x of the box above [m], in [0, L_x).
    pub offset: f64,
}

impl LeesEdwards {
    /// A box with sides `l` [m] sheared at `shear_rate` [1/s], offset 0.
    pub fn new(l: Vec3, shear_rate: f64) -> Result<Self, DomainError> {
        Ok(Self {
            base: PeriodicBox::new(l)?,
            shear_rate,
            offset: 0.0,
        })
    }

    /// Side lengths [m].
    pub fn lengths(&self) -> Vec3 {
        self.base.lengths()
    }

    /// Advances the image offset by one step Δt: s += γ̇ L_y Δt (mod L_x).
    pub fn advance(&mut self, dt: f64) {
        let l = self.base.lengths();
        self.offset = (self.offset + self.shear_rate * l.y * dt).rem_euclid(l.x);
    }

    /// Streaming velocity at height y, γ̇ (y − L_y/2) along x [m/s].
    pub fn streaming(&self, y: f64) -> f64 {
        self.shear_rate * (y - 0.5 * self.base.lengths().y)
    }

    /// Nearest image of the separation d = x_i − x_j, and the number of boxes k the image of j
    /// was shifted by in y (the relative velocity of that image is v_i − v_j − k γ̇ L_y x̂).
    pub fn min_image(&self, d: Vec3) -> (Vec3, i32) {
        let l = self.base.lengths();
        let k = (d.y / l.y).round();
        let mut r = Vec3::new(d.x - k * self.offset, d.y - k * l.y, d.z);
        r.x -= l.x * (r.x / l.x).round();
        r.z -= l.z * (r.z / l.z).round();
        (r, k as i32)
    }

    /// Relative velocity of i and the image of j found by [`Self::min_image`] with shift `k`.
    pub fn relative_velocity(&self, vi: Vec3, vj: Vec3, k: i32) -> Vec3 {
        let jump = k as f64 * self.shear_rate * self.base.lengths().y;
        Vec3::new(vi.x - vj.x - jump, vi.y - vj.y, vi.z - vj.z)
    }

    /// Maps a particle back into the box; crossing y shifts x by ∓s and v_x by ∓γ̇ L_y.
    pub fn wrap(&self, x: &mut Vec3, v: &mut Vec3) {
        let l = self.base.lengths();
        let k = (x.y / l.y).floor();
        if k != 0.0 {
            x.y -= k * l.y;
            x.x -= k * self.offset;
            v.x -= k * self.shear_rate * l.y;
            if x.y >= l.y {
                x.y = 0.0;
            }
        }
        let mut p = *x;
        self.base.wrap(&mut p);
        x.x = p.x;
        x.z = p.z;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn sheared(rate: f64, t: f64) -> LeesEdwards {
        let mut b = LeesEdwards::new(Vec3::new(10.0, 8.0, 6.0), rate).unwrap();
        for _ in 0..1000 {
            b.advance(t / 1000.0);
        }
        b
    }

    #[test]
    fn without_shear_it_is_the_periodic_box() {
        let b = LeesEdwards::new(Vec3::new(10.0, 8.0, 6.0), 0.0).unwrap();
        let p = PeriodicBox::new(Vec3::new(10.0, 8.0, 6.0)).unwrap();
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let d = Vec3::new(rng.normal() * 9.0, rng.normal() * 9.0, rng.normal() * 9.0);
            let (r, _) = b.min_image(d);
            assert!((r - p.min_image(d)).norm() < 1e-12);
        }
    }

    #[test]
    fn offset_grows_with_strain_and_stays_in_the_box() {
        let b = sheared(0.3, 7.0);
        // s = γ̇ L_y t = 0.3 · 8 · 7 = 16.8 → 6.8 (mod 10).
        assert!((b.offset - 6.8).abs() < 1e-9, "{}", b.offset);
    }

    #[test]
    fn separations_and_relative_velocities_do_not_change_when_a_particle_is_wrapped() {
        let b = sheared(0.5, 3.3);
        let mut rng = Rng::new(9);
        let l = b.lengths();
        for _ in 0..2000 {
            let xi = Vec3::new(
                rng.uniform() * l.x,
                rng.uniform() * l.y,
                rng.uniform() * l.z,
            );
            let vi = Vec3::new(rng.normal(), rng.normal(), rng.normal());
            // j just left the box through y = L_y or y = 0 (up to one box away).
            let mut xj = Vec3::new(
                rng.uniform() * l.x,
                l.y * (rng.uniform() * 3.0 - 1.0),
                rng.uniform() * l.z,
            );
            let mut vj = Vec3::new(rng.normal(), rng.normal(), rng.normal());
            let (r0, k0) = b.min_image(xi - xj);
            let w0 = b.relative_velocity(vi, vj, k0);
            b.wrap(&mut xj, &mut vj);
            assert!(xj.y >= 0.0 && xj.y < l.y && xj.x >= 0.0 && xj.x < l.x);
            let (r1, k1) = b.min_image(xi - xj);
            let w1 = b.relative_velocity(vi, vj, k1);
            assert!((r1 - r0).norm() < 1e-9, "separation {r0:?} -> {r1:?}");
            assert!(
                (w1 - w0).norm() < 1e-9,
                "relative velocity {w0:?} -> {w1:?}"
            );
        }
    }

    #[test]
    fn affine_motion_is_a_fixed_point_of_the_relative_velocity() {
        // Two particles moving with the streaming profile have zero relative velocity through
        // any image: the jump γ̇ L_y exactly compensates the profile across the boundary.
        let b = sheared(0.7, 1.9);
        let l = b.lengths();
        let xi = Vec3::new(2.0, 0.3, 1.0);
        let xj = Vec3::new(2.5, l.y - 0.4, 1.2);
        let vi = Vec3::new(b.streaming(xi.y), 0.0, 0.0);
        let vj = Vec3::new(b.streaming(xj.y), 0.0, 0.0);
        let (r, k) = b.min_image(xi - xj);
        assert_eq!(k, -1, "the image of j lies below the box");
        let w = b.relative_velocity(vi, vj, k);
        // Affine flow: w = γ̇ r_y x̂.
        assert!(
            (w.x - b.shear_rate * r.y).abs() < 1e-12 && w.y == 0.0 && w.z == 0.0,
            "{w:?}"
        );
    }
}
