//! Triply periodic cuboid box [0, L_x) × [0, L_y) × [0, L_z).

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    l: Vec3,
    inv_l: Vec3,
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
    #[inline(always)]
    pub fn min_image(&self, d: Vec3) -> Vec3 {
        Vec3::new(
            d.x - self.l.x * (d.x * self.inv_l.x).round(),
            d.y - self.l.y * (d.y * self.inv_l.y).round(),
            d.z - self.l.z * (d.z * self.inv_l.z).round(),
        )
    }

    /// Maps a position back into the primary box.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vec3) {
        for k in 0..3 {
            let w = x[k] - self.l[k] * (x[k] * self.inv_l[k]).floor();
            // floor can round up to L for tiny negative inputs; keep [0, L).
            x[k] = if w >= self.l[k] { 0.0 } else { w };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
