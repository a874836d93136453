//! Triply periodic cuboid box [0, L_x) × [0, L_y) × [0, L_z), optionally with sliding
//! (Lees-Edwards) images in y for homogeneous shear (the sliding part is in `lees_edwards.rs`).

use crate::state::Vec3;

/// A box side that is not a positive finite length.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("box side {axis} = {value} m must be positive and finite")]
pub struct DomainError {
    /// Axis name (x, y, z).
    pub axis: char,
    /// The offending length.
    pub value: f64,
}

/// Periodic cuboid with side lengths `l` [m].
///
/// With a shear rate γ̇ ≠ 0 the image of the box above is shifted along x by the offset
/// s(t) = γ̇ L_y t (mod L_x) and moves at +γ̇ L_y (ch4 §1.5). With γ̇ = 0 the offset is 0 and
/// every operation reduces exactly to the plain periodic box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    l: Vec3,
    inv_l: Vec3,
    /// Shear rate γ̇ [1/s] of u_x = γ̇ (y − L_y/2); 0 for a plain periodic box.
    pub(super) shear_rate: f64,
    /// Image offset s along x of the box above [m], in [0, L_x).
    pub(super) offset: f64,
}

/// x rounded to the nearest integer, ties to even, for |x| < 2^51: adding and subtracting
/// 1.5 · 2^52 leaves no fraction bits (baseline x86-64 has no rounding instruction, and `round`
/// is a library call there). The result is +0.0 for any x that rounds to zero.
#[inline(always)]
fn round_even(x: f64) -> f64 {
    (x + ROUND_SHIFT) - ROUND_SHIFT
}

/// 1.5 · 2^52 ([`round_even`]).
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;

/// Two nearest images at once ([`PeriodicBox::min_image_jump2`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Images2 {
    /// The nearest-image separations r.
    pub sep: [Vec3; 2],
    /// Their streaming-velocity jumps J.
    pub jump: [f64; 2],
    /// |r|².
    pub r2: [f64; 2],
}

impl PeriodicBox {
    /// A box with sides `l` [m].
    pub fn new(l: Vec3) -> Result<Self, DomainError> {
        for (axis, v) in ['x', 'y', 'z'].into_iter().zip(l.iter()) {
            if !(v.is_finite() && *v > 0.0) {
                return Err(DomainError { axis, value: *v });
            }
        }
        Ok(Self {
            l,
            inv_l: Vec3::new(1.0 / l.x, 1.0 / l.y, 1.0 / l.z),
            shear_rate: 0.0,
            offset: 0.0,
        })
    }

    /// A cube of side `l` [m].
    pub fn cube(l: f64) -> Result<Self, DomainError> {
        Self::new(Vec3::new(l, l, l))
    }

    /// Side lengths [m].
    pub fn lengths(&self) -> Vec3 {
        self.l
    }

    /// Volume [m³].
    pub fn volume(&self) -> f64 {
        self.l.x * self.l.y * self.l.z
    }

    /// Nearest periodic image of a separation vector.
    ///
    /// Branch-free: in a dense packing whether a listed pair crosses a side is close to a coin
    /// toss, and the conditional shifts it replaced made the pair loop's first pass slower
    /// (Performance in the README). Separations of wrapped positions are within one box
    /// length, where d − k L with k = ±1 or 0 is exactly the one subtraction of a conditional
    /// shift; an exact tie at half a box may go to either image.
    #[inline(always)]
    pub fn min_image(&self, d: Vec3) -> Vec3 {
        self.min_image_jump(d).0
    }

    /// Nearest image r of the separation d = x_i − x_j and the streaming-velocity jump J of
    /// that image of j: the relative velocity of i and the image is v_i − v_j − J x̂
    /// (J = k γ̇ L_y for an image k boxes up in y; 0 without shear).
    #[inline(always)]
    pub fn min_image_jump(&self, d: Vec3) -> (Vec3, f64) {
        // k: boxes the image of j was moved up in y.
        let k = round_even(d.y * self.inv_l.y);
        let y = d.y - self.l.y * k;
        let x = Self::nearest(d.x - k * self.offset, self.l.x, self.inv_l.x);
        (
            Vec3::new(x, y, Self::nearest(d.z, self.l.z, self.inv_l.z)),
            k * self.shear_rate * self.l.y,
        )
    }

    /// [`Self::min_image_jump`] of the two separations a[0] − b[0] and a[1] − b[1] at once, with
    /// their squared lengths: the pair loop's first pass takes its listed pairs two by two. The
    /// same operations lane by lane, so the same bits; on x86-64 in the two lanes of SSE2 (part
    /// of its baseline), half the instructions of two calls.
    #[inline(always)]
    pub fn min_image_jump2(&self, a: [Vec3; 2], b: [Vec3; 2]) -> Images2 {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is in the x86-64 baseline, so these intrinsics are always available;
            // none of them touches memory.
            unsafe {
                let lanes = |c: usize| {
                    _mm_sub_pd(_mm_set_pd(a[1][c], a[0][c]), _mm_set_pd(b[1][c], b[0][c]))
                };
                let all = |v: f64| _mm_set1_pd(v);
                let shift = all(ROUND_SHIFT);
                let round = |v: __m128d| _mm_sub_pd(_mm_add_pd(v, shift), shift);
                let (dx, dy, dz) = (lanes(0), lanes(1), lanes(2));
                let k = round(_mm_mul_pd(dy, all(self.inv_l.y)));
                let y = _mm_sub_pd(dy, _mm_mul_pd(all(self.l.y), k));
                let dx = _mm_sub_pd(dx, _mm_mul_pd(k, all(self.offset)));
                let nearest = |d: __m128d, l: f64, inv_l: f64| {
                    _mm_sub_pd(d, _mm_mul_pd(all(l), round(_mm_mul_pd(d, all(inv_l)))))
                };
                let x = nearest(dx, self.l.x, self.inv_l.x);
                let z = nearest(dz, self.l.z, self.inv_l.z);
                let jump = _mm_mul_pd(_mm_mul_pd(k, all(self.shear_rate)), all(self.l.y));
                // (x² + y²) + z², the order of `norm_squared`.
                let r2 = _mm_add_pd(
                    _mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)),
                    _mm_mul_pd(z, z),
                );
                let lo = |v: __m128d| _mm_cvtsd_f64(v);
                let hi = |v: __m128d| _mm_cvtsd_f64(_mm_unpackhi_pd(v, v));
                Images2 {
                    sep: [
                        Vec3::new(lo(x), lo(y), lo(z)),
                        Vec3::new(hi(x), hi(y), hi(z)),
                    ],
                    jump: [lo(jump), hi(jump)],
                    r2: [lo(r2), hi(r2)],
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let ((s0, j0), (s1, j1)) = (
                self.min_image_jump(a[0] - b[0]),
                self.min_image_jump(a[1] - b[1]),
            );
            Images2 {
                sep: [s0, s1],
                jump: [j0, j1],
                r2: [s0.norm_squared(), s1.norm_squared()],
            }
        }
    }

    #[inline(always)]
    fn nearest(d: f64, l: f64, inv_l: f64) -> f64 {
        d - l * round_even(d * inv_l)
    }

    /// Maps a position back into the primary box.
    ///
    /// A particle moves far less than a box length per step, so one conditional shift is exact;
    /// `floor` is kept for positions further out.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vec3) {
        // One branch for the common case, all three inside (non-short-circuit `&`: compares,
        // not jumps); a wrapped coordinate is unchanged by `wrap_axis`, so this is exact.
        let l = self.l;
        let inside =
            (x.x >= 0.0) & (x.x < l.x) & (x.y >= 0.0) & (x.y < l.y) & (x.z >= 0.0) & (x.z < l.z);
        if inside {
            return;
        }
        x.x = Self::wrap_axis(x.x, l.x, self.inv_l.x);
        x.y = Self::wrap_axis(x.y, l.y, self.inv_l.y);
        x.z = Self::wrap_axis(x.z, l.z, self.inv_l.z);
    }

    /// One coordinate into [0, L): one conditional shift, `floor` only when that is not enough.
    #[inline(always)]
    fn wrap_axis(v: f64, l: f64, inv_l: f64) -> f64 {
        let w = if v < 0.0 {
            let s = v + l;
            if s < 0.0 {
                v - l * (v * inv_l).floor()
            } else {
                s
            }
        } else if v >= l {
            let s = v - l;
            if s >= l {
                v - l * (v * inv_l).floor()
            } else {
                s
            }
        } else {
            v
        };
        // A tiny negative input can round up to L; keep [0, L).
        if w >= l {
            0.0
        } else {
            w
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-lane images are those of one call per pair, bit for bit, in a plain and in a
    /// sheared box, for separations of wrapped positions and beyond a box length; and the
    /// branch-free image is the one conditional shift of wrapped positions.
    #[test]
    fn two_lane_images_are_the_single_ones() {
        let mut rng = crate::rng::Rng::new(17);
        for rate in [0.0, 0.7] {
            let mut b = PeriodicBox::sheared(Vec3::new(10.0, 8.0, 6.0), rate).unwrap();
            b.set_time(2.3);
            let l = b.lengths();
            for _ in 0..10_000 {
                let scale = if rng.uniform() < 0.9 { 1.0 } else { 3.0 };
                let mut at = |scale: f64| {
                    Vec3::new(l.x, l.y, l.z).component_mul(&Vec3::new(
                        rng.uniform() * scale,
                        rng.uniform() * scale,
                        rng.uniform() * scale,
                    ))
                };
                let (a, c) = ([at(scale), at(1.0)], [at(1.0), at(scale)]);
                let two = b.min_image_jump2(a, c);
                for k in 0..2 {
                    let (sep, jump) = b.min_image_jump(a[k] - c[k]);
                    assert_eq!((two.sep[k], two.jump[k]), (sep, jump));
                    assert_eq!(two.r2[k], sep.norm_squared());
                }
                if rate == 0.0 && scale == 1.0 {
                    let d = a[0] - c[0];
                    let shift = |v: f64, l: f64| {
                        if v > 0.5 * l {
                            v - l
                        } else if v < -0.5 * l {
                            v + l
                        } else {
                            v
                        }
                    };
                    let want = Vec3::new(shift(d.x, l.x), shift(d.y, l.y), shift(d.z, l.z));
                    assert_eq!(b.min_image(d), want);
                }
            }
        }
    }

    #[test]
    fn min_image_and_wrap() {
        let b = PeriodicBox::new(Vec3::new(10.0, 20.0, 5.0)).unwrap();
        let d = b.min_image(Vec3::new(9.0, -11.0, 2.4));
        assert_eq!(d, Vec3::new(-1.0, 9.0, 2.4));
        let mut x = Vec3::new(-0.5, 41.0, 5.0);
        b.wrap(&mut x);
        assert_eq!(x, Vec3::new(9.5, 1.0, 0.0));
        assert!(PeriodicBox::cube(-1.0).is_err());
    }

    #[test]
    fn shortcuts_agree_with_round_and_floor_far_out() {
        let b = PeriodicBox::new(Vec3::new(10.0, 20.0, 5.0)).unwrap();
        for &v in &[
            -37.3, -12.1, -9.9, -5.2, -0.1, 0.0, 3.3, 5.2, 9.99, 10.0, 14.0, 26.5, 103.7,
        ] {
            let d = b.min_image(Vec3::new(v, v, v));
            for k in 0..3 {
                let l = b.lengths()[k];
                let want = v - l * (v / l).round();
                assert!(
                    (d[k] - want).abs() < 1e-12 || (d[k].abs() - 0.5 * l).abs() < 1e-12,
                    "min_image {v} axis {k}"
                );
            }
            let mut x = Vec3::new(v, v, v);
            b.wrap(&mut x);
            for k in 0..3 {
                let l = b.lengths()[k];
                let want = v - l * (v / l).floor();
                assert!(
                    x[k] >= 0.0 && x[k] < l && ((x[k] - want).abs() < 1e-12 || want >= l),
                    "wrap {v} axis {k}"
                );
            }
        }
    }
}
