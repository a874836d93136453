//! The positions of the last list build, kept for the skin test in as few bytes as it needs.
//!
//! The test asks whether some particle has moved more than skin/2 since the build; a
//! displacement read to a small fraction of the skin is enough, so the positions are kept to
//! 16-bit fractions of the box (6 bytes a particle, 2 % of a dense shear's memory) wherever
//! that resolves one to 1/64 of skin/2, and to f32 (12 bytes) in larger boxes. What the
//! rounding can hide is taken off the skin by the test.

use crate::domain::PeriodicBox;
use crate::par::{light_parts, pieces, Team};
use crate::state::Vec3;

/// Steps of a 16-bit fraction of a box length.
const STEPS: f64 = 65536.0;

/// Positions at the build, compressed.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum AtBuild {
    /// Each coordinate as a 16-bit fraction of its box length: x ≈ k `step`.
    Fixed { x: Vec<[u16; 3]>, step: [f64; 3] },
    /// Each coordinate rounded to f32.
    Float(Vec<[f32; 3]>),
}

impl Default for AtBuild {
    fn default() -> Self {
        Self::Float(Vec::new())
    }
}

impl AtBuild {
    /// Number of positions kept.
    pub fn len(&self) -> usize {
        match self {
            Self::Fixed { x, .. } => x.len(),
            Self::Float(x) => x.len(),
        }
    }

    /// Heap memory [bytes].
    pub fn heap_bytes(&self) -> usize {
        match self {
            Self::Fixed { x, .. } => x.capacity() * std::mem::size_of::<[u16; 3]>(),
            Self::Float(x) => x.capacity() * std::mem::size_of::<[f32; 3]>(),
        }
    }

    /// Keeps `pos` (in the box `domain`) for a skin test of half-skin `half` [m], and returns
    /// what the rounding can hide of a displacement [m]: |x − x̃| per coordinate, summed in
    /// quadrature, twice for the strain term of a sheared scan (γ̇ Δt < 1 whenever it runs).
    pub fn record(&mut self, pos: &[Vec3], domain: &PeriodicBox, half: f64) -> f64 {
        let l = domain.lengths();
        let step = [l.x / STEPS, l.y / STEPS, l.z / STEPS];
        // Rounding to the nearest step: half a step per coordinate (and a margin for the
        // products' own rounding).
        let fixed = 2.0 * 3f64.sqrt() * 0.5 * l.max() / STEPS * 1.01;
        if fixed <= half / 64.0 {
            let mut x = match std::mem::take(self) {
                Self::Fixed { x, .. } => x,
                Self::Float(_) => Vec::new(),
            };
            x.clear();
            let per = [0, 1, 2].map(|c| STEPS / [l.x, l.y, l.z][c]);
            let offset = domain.offset();
            x.extend(pos.iter().map(|p| {
                // The nearest step, modulo the box (through i64, whose low 16 bits are the
                // step modulo 2¹⁶ for either sign): a position at the box edge is the edge at
                // 0, one outside the box its periodic image. No f64 remainder: fmod was a
                // tenth of a dilute gas's rebuild.
                let k = |v: f64, c: usize| ((v * per[c]).round() as i64) as u16;
                // A y rounded onto the edge at L_y (or from below 0) is kept as the image
                // across the sliding boundary, x shifted by the offset as a crossing
                // particle's is; otherwise the scan's nearest image of x − x̃ would carry the
                // offset (0 without shear: x unchanged).
                let ky = (p.y * per[1]).round() as i64;
                let wraps = ky.div_euclid(1 << 16);
                [k(p.x - wraps as f64 * offset, 0), ky as u16, k(p.z, 2)]
            }));
            *self = Self::Fixed { x, step };
            fixed
        } else {
            let mut x = match std::mem::take(self) {
                Self::Float(x) => x,
                Self::Fixed { .. } => Vec::new(),
            };
            x.clear();
            let mut far = 0.0f64;
            x.extend(pos.iter().map(|p| {
                far = far.max(p.amax());
                [p.x as f32, p.y as f32, p.z as f32]
            }));
            *self = Self::Float(x);
            // |x − f32(x)| ≤ 2⁻²⁴ |x| per coordinate.
            2.0 * 3f64.sqrt() * far * f64::from(f32::EPSILON) * 0.5 * 1.01
        }
    }

    /// Largest squared displacement of `pos` from the kept positions [m²], piece by piece
    /// across `team`: the nearest image of x − x̃ with, in a sheared box, the streaming of the
    /// strain `strain` since the build taken off (−strain (ỹ − L_y/2) x̂).
    pub fn max_moved2(&self, team: &Team, pos: &[Vec3], domain: &PeriodicBox, strain: f64) -> f64 {
        match self {
            Self::Fixed { x, step } => {
                let s = *step;
                scan(team, pos, x, domain, strain, |k: &[u16; 3]| {
                    Vec3::new(
                        f64::from(k[0]) * s[0],
                        f64::from(k[1]) * s[1],
                        f64::from(k[2]) * s[2],
                    )
                })
            }
            Self::Float(x) => scan(team, pos, x, domain, strain, |k: &[f32; 3]| {
                Vec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]))
            }),
        }
    }
}

/// [`AtBuild::max_moved2`] over kept positions of one kind, read by `at`.
fn scan<K: Sync>(
    team: &Team,
    pos: &[Vec3],
    kept: &[K],
    domain: &PeriodicBox,
    strain: f64,
    at: impl Fn(&K) -> Vec3 + Sync,
) -> f64 {
    let mid = 0.5 * domain.lengths().y;
    let n = pos.len();
    let mut d2 = 0.0f64;
    team.scatter(
        pieces((pos, kept), n, light_parts(team, n)),
        |(xs, x0s)| {
            xs.iter().zip(x0s).fold(0.0f64, |m, (x, x0)| {
                let x0 = at(x0);
                let mut d = domain.min_image(x - x0);
                d.x -= strain * (x0.y - mid);
                m.max(d.norm_squared())
            })
        },
        |m| d2 = d2.max(m),
    );
    d2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kept positions read back within the bound `record` returns (half of it: the other
    /// half is the sheared strain term's), in either kind, at the box edges and just outside,
    /// with and without sliding images (a y kept across the sliding boundary takes the offset
    /// with it: without that, the edge's particle read as moved by the offset).
    #[test]
    fn kept_positions_are_within_the_rounding_bound() {
        let team = Team::default();
        for (l, kind, rate) in [
            (14.756, "fixed", 0.0),
            (600.0, "float", 0.0),
            (14.756, "fixed", 1.0),
            (600.0, "float", 1.0),
        ] {
            let mut domain = PeriodicBox::sheared(Vec3::new(l, l, l), rate).unwrap();
            domain.set_time(0.37);
            assert_eq!(domain.offset() > 1.0, rate > 0.0);
            let mut rng = crate::rng::Rng::new(9);
            let mut pos: Vec<Vec3> = (0..2000)
                .map(|_| Vec3::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
                .collect();
            // The edges: 0, just below L (rounds to the step at L, which is 0).
            pos.push(Vec3::zeros());
            pos.push(Vec3::new(l * (1.0 - 1e-12), l - 1e-9, 0.5 * l));
            // Just outside the box, either side: kept as the periodic image.
            pos.push(Vec3::new(-1e-3, l + 2e-3, 0.25 * l));
            let mut kept = AtBuild::default();
            let bound = kept.record(&pos, &domain, 0.1);
            assert_eq!(matches!(kept, AtBuild::Fixed { .. }), kind == "fixed");
            assert_eq!(kept.len(), pos.len());
            let moved = kept.max_moved2(&team, &pos, &domain, 0.0).sqrt();
            assert!(
                moved <= 0.5 * bound,
                "{kind} {rate}: {moved} > {}",
                0.5 * bound
            );
            assert!(moved > 0.05 * bound, "{kind} {rate}: {moved} vs {bound}");
            // A displacement of 0.05 is read as 0.05 to within the bound.
            let shifted: Vec<Vec3> = pos.iter().map(|x| x + Vec3::new(0.0, 0.05, 0.0)).collect();
            let seen = kept.max_moved2(&team, &shifted, &domain, 0.0).sqrt();
            assert!((seen - 0.05).abs() <= 0.5 * bound, "{kind} {rate}: {seen}");
        }
    }
}
