//! Lees-Edwards sliding images of a [`PeriodicBox`] for homogeneous simple shear
//! u_x = γ̇ (y − L_y/2): the image of
//! the box above is shifted along x by the accumulated offset s(t) = γ̇ L_y t (mod L_x) and moves
//! at +γ̇ L_y, so a particle leaving through y = L_y re-enters at y − L_y with x − s and
//! v_x − γ̇ L_y, and a pair separated across the boundary sees the image shift and the
//! streaming-velocity jump.
//!
//! Note: ch4 §1.5 (triclinic deforming box, equivalent to Lees & Edwards 1972), ch4 §7 hard
//! cases (image shifts, remaps, history keyed by ids). Flow x, gradient y, vorticity z.
//! Parameters: box sides L [m], shear rate γ̇ [1/s]. Validity: any accumulated strain (the offset
//! is set from the time, s = γ̇ L_y t mod L_x, so a resumed run and an analyzer reading the
//! frame time find the same offset bit for bit); one box crossing per step. The neighbour list
//! counts the image motion since its build against the skin (`neighbours::verlet`), and the cell
//! stencil shifts across the sliding boundary (`neighbours::cells`). References: Lees & Edwards
//! 1972; Allen & Tildesley 2017 §5.7.

use super::{DomainError, PeriodicBox};
use crate::state::{Particles, Vec3};

impl PeriodicBox {
    /// A box with sides `l` [m] sheared at `shear_rate` [1/s], offset 0 (time 0).
    pub fn sheared(l: Vec3, shear_rate: f64) -> Result<Self, DomainError> {
        let mut b = Self::new(l)?;
        if !shear_rate.is_finite() {
            return Err(DomainError {
                axis: 'y',
                value: shear_rate,
            });
        }
        b.shear_rate = shear_rate;
        Ok(b)
    }

    /// Shear rate γ̇ [1/s] (0 for a plain periodic box).
    pub fn shear_rate(&self) -> f64 {
        self.shear_rate
    }

    /// True when the images slide (γ̇ ≠ 0).
    pub fn is_sheared(&self) -> bool {
        self.shear_rate != 0.0
    }

    /// Image offset s of the box above along x [m], in [0, L_x).
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Sets the offset for time `t` [s]: s = γ̇ L_y t (mod L_x). A no-op without shear.
    pub fn set_time(&mut self, t: f64) {
        if self.shear_rate != 0.0 {
            let l = self.lengths();
            let s = (self.shear_rate * l.y * t).rem_euclid(l.x);
            self.offset = if s >= l.x { 0.0 } else { s };
        }
    }

    /// Streaming velocity at height y, γ̇ (y − L_y/2) along x [m/s].
    pub fn streaming(&self, y: f64) -> f64 {
        self.shear_rate * (y - 0.5 * self.lengths().y)
    }

    /// Peculiar velocity v' = v − γ̇ (y − L_y/2) x̂ [m/s] (ch4 §2.3).
    pub fn peculiar(&self, x: &Vec3, v: &Vec3) -> Vec3 {
        Vec3::new(v.x - self.streaming(x.y), v.y, v.z)
    }

    /// Translational kinetic energy with the peculiar velocities, Σ m v'²/2 [J] (the lab-frame
    /// Σ m v²/2 without shear).
    pub fn kinetic_peculiar(&self, p: &Particles) -> f64 {
        p.pos
            .iter()
            .zip(&p.vel)
            .zip(&p.mass)
            .map(|((x, v), m)| 0.5 * m * self.peculiar(x, v).norm_squared())
            .sum()
    }

    /// Maps a particle back into the box. Crossing y = L_y (y = 0) shifts x by −s (+s) and v_x by
    /// −γ̇ L_y (+γ̇ L_y), so its peculiar velocity is unchanged. Returns the jump applied to v_x.
    #[inline(always)]
    pub fn wrap_moving(&self, x: &mut Vec3, v: &mut Vec3) -> f64 {
        let l = self.lengths();
        let mut jump = 0.0;
        if x.y < 0.0 || x.y >= l.y {
            let mut k = (x.y / l.y).floor();
            let mut y = x.y - k * l.y;
            if y >= l.y {
                // A tiny negative y rounded up to L_y: it is the next box, at y = 0.
                k += 1.0;
                y = 0.0;
            }
            x.y = y.max(0.0);
            x.x -= k * self.offset;
            jump = -k * self.shear_rate * l.y;
            v.x += jump;
        }
        self.wrap(x);
        jump
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn sheared(rate: f64, t: f64) -> PeriodicBox {
        let mut b = PeriodicBox::sheared(Vec3::new(10.0, 8.0, 6.0), rate).unwrap();
        b.set_time(t);
        b
    }

    #[test]
    fn without_shear_it_is_the_periodic_box() {
        let mut b = PeriodicBox::sheared(Vec3::new(10.0, 8.0, 6.0), 0.0).unwrap();
        b.set_time(3.0);
        let p = PeriodicBox::new(Vec3::new(10.0, 8.0, 6.0)).unwrap();
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let d = Vec3::new(rng.normal() * 9.0, rng.normal() * 9.0, rng.normal() * 9.0);
            let (r, jump) = b.min_image_jump(d);
            assert_eq!(r, p.min_image(d));
            assert_eq!(jump, 0.0);
            let (mut x, mut v) = (d, Vec3::new(1.0, 2.0, 3.0));
            let mut y = d;
            assert_eq!(b.wrap_moving(&mut x, &mut v), 0.0);
            p.wrap(&mut y);
            assert_eq!((x, v), (y, Vec3::new(1.0, 2.0, 3.0)));
        }
    }

    #[test]
    fn offset_grows_with_strain_and_stays_in_the_box() {
        let b = sheared(0.3, 7.0);
        // s = γ̇ L_y t = 0.3 · 8 · 7 = 16.8 → 6.8 (mod 10).
        assert!((b.offset() - 6.8).abs() < 1e-9, "{}", b.offset());
        let b = sheared(-0.3, 7.0);
        assert!((b.offset() - 3.2).abs() < 1e-9, "{}", b.offset());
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
            let (r0, j0) = b.min_image_jump(xi - xj);
            let w0 = vi - vj - Vec3::x() * j0;
            let p0 = b.peculiar(&xj, &vj);
            b.wrap_moving(&mut xj, &mut vj);
            assert!(xj.y >= 0.0 && xj.y < l.y && xj.x >= 0.0 && xj.x < l.x);
            assert!(
                (b.peculiar(&xj, &vj) - p0).norm() < 1e-12,
                "peculiar velocity kept"
            );
            let (r1, j1) = b.min_image_jump(xi - xj);
            let w1 = vi - vj - Vec3::x() * j1;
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
        let (r, jump) = b.min_image_jump(xi - xj);
        assert_eq!(
            jump,
            -b.shear_rate() * l.y,
            "the image of j lies below the box"
        );
        let w = vi - vj - Vec3::x() * jump;
        // Affine flow: w = γ̇ r_y x̂.
        assert!(
            (w.x - b.shear_rate * r.y).abs() < 1e-12 && w.y == 0.0 && w.z == 0.0,
            "{w:?}"
        );
    }
}
