//! Gravity: a uniform body acceleration g on every particle.
//!
//! Note: ch2 §0.1 lists body forces beside the pair laws; ch8-9 use a mean pressure gradient the
//! same way. Parameters: `g` = [g_x, g_y, g_z] [m/s²], each component finite.
//! Validity: any. Time step: none.

use super::{check_range, parse_raw, BodyLaw, Effect, ForceKind, ParamError, Resolved};
use crate::state::Vec3;

#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    g: [f64; 3],
}

/// Resolved gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// Acceleration g [m/s²].
    pub g: Vec3,
}

impl Gravity {
    /// Resolves `[effects.gravity]`.
    pub fn resolve(raw: &toml::Table) -> Result<Self, ParamError> {
        let raw: Raw = parse_raw("gravity", raw)?;
        for v in raw.g {
            check_range("gravity", "g", v, v.is_finite(), "finite components")?;
        }
        Ok(Self {
            g: Vec3::from(raw.g),
        })
    }
}

impl Effect for Gravity {
    const NAME: &'static str = "gravity";
    const KIND: ForceKind = ForceKind::Body;
    fn table(&self) -> Vec<Resolved> {
        vec![
            Resolved::new("g_x", self.g.x, "m/s2", "ch2 §0.1"),
            Resolved::new("g_y", self.g.y, "m/s2", "ch2 §0.1"),
            Resolved::new("g_z", self.g.z, "m/s2", "ch2 §0.1"),
        ]
    }
}

impl BodyLaw for Gravity {
    const ACTIVE: bool = true;
    fn acceleration(&self) -> Vec3 {
        self.g
    }
}
