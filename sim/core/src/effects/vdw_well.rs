//! Van der Waals cohesion: the sphere-sphere well outside contact and the constant DMT-like
//! attraction F_c = A a_r/(6 d0²) in contact.
//!
//! Note: ch2 §2.2 (eq. 2.2 and the three well variants of Fig. 2.1), §2.3 (eq. 2.5, additive law),
//! §3 (Ha0, Bo*), ch4 §1.1. Three shapes, chosen by `well`:
//! - `offset` (default, the thesis's): F = A a_r/(6 (x + d0)²) for 0 < x < x_cut; V(0) = −A a_r/(6 d0);
//! - `saturated` (Aarons & Sundaresan 2006): F = A a_r/(6 x²) for x > d0, F_c below; V(0) doubled;
//! - `none` (Kobayashi 2013): attraction only in contact; Ha0 = 0.
//!
//! Parameters: Hamaker constant A [J] (or Ha0 at the reference free speed), d0 [m] (or
//! `d0_ratio` = l_ref/d0), `cutoff` = effective distance of the outer cutoff in d0 (default 100:
//! 99 % of the well recovered, ch2 §2.2). The force is truncated there and the potential shifted
//! so the pair energy is continuous. Validity: a_r ≫ d0 and Tabor µ_T ≪ 1 (DMT limit, ch2 §5.9).
//! Time step: Δt_a = t̃_a,fit d0/(100 |v_f|max), t̃_a,fit = sqrt(2000/(40 + Ha0)) (ch2 §5.8),
//! applied by the time-step policy. References: Hamaker 1937; Derjaguin et al. 1975.

use super::{
    check_range, parse_raw, CohesionLaw, Effect, ForceKind, Materials, PairGeom, ParamError,
    Resolved,
};
use std::fmt::Debug;

/// Raw `[effects.cohesion]` keys.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    /// Read by [`well_kind`] before the type is chosen; kept here so the key is accepted.
    #[allow(dead_code)]
    well: Option<String>,
    hamaker: Option<f64>,
    ha0: Option<f64>,
    d0: Option<f64>,
    d0_ratio: Option<f64>,
    cutoff: Option<f64>,
}

/// The shape of the well: how the force depends on the gap outside contact (ch2 Fig. 2.1).
pub trait WellShape: Copy + Debug + Send + Sync + 'static {
    /// Scene name of the shape.
    const NAME: &'static str;
    /// The shape's kind, published as the `well_shape` row of run/start.
    const KIND: WellKind;
    /// Attractive force divided by (A a_r/6) at gap x > 0 inside the cutoff.
    fn force_scaled(x: f64, d0: f64) -> f64;
    /// Potential divided by (A a_r/6) at gap x ≥ 0 (negative; unshifted).
    fn potential_scaled(x: f64, d0: f64) -> f64;
    /// Gap at which the well is cut for an effective distance `cutoff` d0.
    fn cutoff_gap(cutoff: f64, d0: f64) -> f64;
}

/// Offset well, the thesis's choice (ch2 eq. 2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset;
/// Saturated inner cut-off (ch2 §2.2 variant b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturated;
/// No well: attraction only in contact (ch2 §2.2 variant c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOnly;

impl WellShape for Offset {
    const NAME: &'static str = "offset";
    const KIND: WellKind = WellKind::Offset;
    #[inline(always)]
    fn force_scaled(x: f64, d0: f64) -> f64 {
        let s = x + d0;
        1.0 / (s * s)
    }
    fn potential_scaled(x: f64, d0: f64) -> f64 {
        -1.0 / (x + d0)
    }
    fn cutoff_gap(cutoff: f64, d0: f64) -> f64 {
        (cutoff - 1.0) * d0
    }
}

impl WellShape for Saturated {
    const NAME: &'static str = "saturated";
    const KIND: WellKind = WellKind::Saturated;
    #[inline(always)]
    fn force_scaled(x: f64, d0: f64) -> f64 {
        let s = x.max(d0);
        1.0 / (s * s)
    }
    fn potential_scaled(x: f64, d0: f64) -> f64 {
        if x >= d0 {
            -1.0 / x
        } else {
            -1.0 / d0 - (d0 - x) / (d0 * d0)
        }
    }
    fn cutoff_gap(cutoff: f64, d0: f64) -> f64 {
        cutoff * d0
    }
}

impl WellShape for ContactOnly {
    const NAME: &'static str = "none";
    const KIND: WellKind = WellKind::None;
    #[inline(always)]
    fn force_scaled(_: f64, _: f64) -> f64 {
        0.0
    }
    fn potential_scaled(_: f64, _: f64) -> f64 {
        0.0
    }
    fn cutoff_gap(_: f64, _: f64) -> f64 {
        0.0
    }
}

/// Resolved van der Waals cohesion with well shape `S`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VdwWell<S: WellShape> {
    /// Hamaker constant A [J].
    pub hamaker: f64,
    /// Interatomic distance d0 [m].
    pub d0: f64,
    /// Outer cutoff as effective distance in units of d0.
    pub cutoff: f64,
    a6: f64,
    x_cut: f64,
    shape: S,
}

/// The well shape a scene asked for, before the registry picks the type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WellKind {
    /// [`Offset`].
    Offset,
    /// [`Saturated`].
    Saturated,
    /// [`ContactOnly`].
    None,
}

impl WellKind {
    /// The code of the `well_shape` row in run/start (0 offset, 1 saturated, 2 none).
    pub fn code(self) -> f64 {
        match self {
            Self::Offset => 0.0,
            Self::Saturated => 1.0,
            Self::None => 2.0,
        }
    }

    /// The kind a `well_shape` code names.
    pub fn from_code(code: f64) -> Option<Self> {
        [Self::Offset, Self::Saturated, Self::None]
            .into_iter()
            .find(|k| k.code() == code)
    }

    /// The unshifted potential divided by (A a_r/6) at gap x ≥ 0 (ch2 §2.2), so analyzers
    /// evaluate the well a run used from its published constants.
    pub fn potential_scaled(self, x: f64, d0: f64) -> f64 {
        match self {
            Self::Offset => Offset::potential_scaled(x, d0),
            Self::Saturated => Saturated::potential_scaled(x, d0),
            Self::None => ContactOnly::potential_scaled(x, d0),
        }
    }
}

/// Reads the `well` key alone (the registry needs it to pick the type).
pub fn well_kind(raw: &toml::Table) -> Result<WellKind, ParamError> {
    match raw.get("well").map(|v| v.as_str()) {
        None | Some(Some("offset")) => Ok(WellKind::Offset),
        Some(Some("saturated")) => Ok(WellKind::Saturated),
        Some(Some("none")) => Ok(WellKind::None),
        Some(other) => Err(ParamError::Malformed {
            section: "cohesion",
            message: format!(
                "well = {:?} is not a well shape; known: offset, saturated, none",
                other.unwrap_or("?")
            ),
        }),
    }
}

impl<S: WellShape> VdwWell<S> {
    /// A well with Hamaker constant `hamaker`, interatomic distance `d0` and cutoff in d0.
    pub fn new(shape: S, hamaker: f64, d0: f64, cutoff: f64) -> Self {
        Self {
            hamaker,
            d0,
            cutoff,
            a6: hamaker / 6.0,
            x_cut: S::cutoff_gap(cutoff, d0),
            shape,
        }
    }

    /// Resolves `[effects.cohesion] model = "vdw_well"` with this shape.
    pub fn resolve(shape: S, raw: &toml::Table, m: &Materials) -> Result<Self, ParamError> {
        const SEC: &str = "cohesion";
        let raw: Raw = parse_raw(SEC, raw)?;
        let d0 = match (raw.d0, raw.d0_ratio) {
            (Some(d0), None) => {
                check_range(SEC, "d0", d0, d0 > 0.0 && d0 < m.r_eff, "0 < d0 < a_r")?
            }
            (None, Some(r)) => {
                m.l_ref / check_range(SEC, "d0_ratio", r, r > 4.0, "d0_ratio > 4 (a_r ≫ d0)")?
            }
            (None, None) => {
                return Err(ParamError::Missing {
                    section: SEC,
                    alternatives: "d0 or d0_ratio",
                })
            }
            (Some(_), Some(_)) => {
                return Err(ParamError::Conflict {
                    section: SEC,
                    a: "d0",
                    b: "d0_ratio",
                })
            }
        };
        let cutoff = raw.cutoff.unwrap_or(100.0);
        check_range(
            SEC,
            "cutoff",
            cutoff,
            cutoff > 1.0,
            "cutoff > 1 (in units of d0; the well must reach past d0)",
        )?;
        // Unit-A potential at contact, so Ha0 maps to A (ch2 §3: Ha0 = |V(0)|/(m_r v_f²/2)).
        let v0_per_a = -S::potential_scaled(0.0, d0) * m.r_eff / 6.0;
        let hamaker = match (raw.hamaker, raw.ha0) {
            (Some(a), None) => check_range(SEC, "hamaker", a, a > 0.0, "hamaker > 0")?,
            (None, Some(ha0)) => {
                check_range(SEC, "ha0", ha0, ha0 > 0.0, "ha0 > 0")?;
                if v0_per_a == 0.0 {
                    return Err(ParamError::Malformed {
                        section: SEC,
                        message: "well = \"none\" has no well depth (Ha0 = 0); give hamaker instead of ha0".into(),
                    });
                }
                ha0 * 0.5 * m.m_eff * m.v_free * m.v_free / v0_per_a
            }
            (None, None) => {
                return Err(ParamError::Missing {
                    section: SEC,
                    alternatives: "hamaker or ha0",
                })
            }
            (Some(_), Some(_)) => {
                return Err(ParamError::Conflict {
                    section: SEC,
                    a: "hamaker",
                    b: "ha0",
                })
            }
        };
        Ok(Self::new(shape, hamaker, d0, cutoff))
    }

    /// Potential at gap x ≥ 0, shifted to vanish at the cutoff [J].
    fn potential(&self, r_eff: f64, x: f64) -> f64 {
        if x >= self.x_cut {
            return 0.0;
        }
        let shift = if self.x_cut > 0.0 {
            S::potential_scaled(self.x_cut, self.d0)
        } else {
            0.0
        };
        self.a6 * r_eff * (S::potential_scaled(x, self.d0) - shift)
    }

    /// Gap beyond which the well is cut [m].
    pub fn cutoff_gap(&self) -> f64 {
        self.x_cut
    }

    /// The shape value (zero-sized).
    pub fn shape(&self) -> S {
        self.shape
    }
}

impl<S: WellShape> Effect for VdwWell<S> {
    const NAME: &'static str = "vdw_well";
    const KIND: ForceKind = ForceKind::Cohesion;
    fn table(&self) -> Vec<Resolved> {
        vec![
            Resolved::new("A", self.hamaker, "J", "ch2 §2.2"),
            Resolved::new("d0", self.d0, "m", "ch2 §2.2"),
            Resolved::new("cutoff_d0", self.cutoff, "-", "ch2 §2.2"),
            Resolved::new("x_cut", self.x_cut, "m", "ch2 §2.2"),
            Resolved::new(
                "well_shape",
                S::KIND.code(),
                "-",
                "ch2 Fig. 2.1: 0 offset, 1 saturated, 2 none",
            ),
        ]
    }
    fn reach(&self) -> f64 {
        self.x_cut
    }
}

impl<S: WellShape> CohesionLaw for VdwWell<S> {
    const ACTIVE: bool = true;

    #[inline(always)]
    fn force(&self, g: &PairGeom) -> f64 {
        if g.gap <= 0.0 {
            // ch2 eq. 2.5: constant contact value of the well force while in contact.
            self.a6 * g.r_eff / (self.d0 * self.d0)
        } else if g.gap < self.x_cut {
            self.a6 * g.r_eff * S::force_scaled(g.gap, self.d0)
        } else {
            0.0
        }
    }

    fn energy(&self, g: &PairGeom) -> f64 {
        if g.gap <= 0.0 {
            self.potential(g.r_eff, 0.0) - self.contact_force(g.r_eff) * g.delta
        } else {
            self.potential(g.r_eff, g.gap)
        }
    }

    fn contact_force(&self, r_eff: f64) -> f64 {
        self.a6 * r_eff / (self.d0 * self.d0)
    }

    fn well_depth(&self, r_eff: f64) -> f64 {
        -self.a6 * r_eff * S::potential_scaled(0.0, self.d0)
    }

    fn d0(&self) -> f64 {
        self.d0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::Vec3;

    fn geom(gap: f64) -> PairGeom {
        PairGeom {
            n: Vec3::x(),
            dist: 1.0 + gap,
            gap,
            delta: (-gap).max(0.0),
            v_n: 0.0,
            v_t: Vec3::zeros(),
            r_eff: 0.25,
            m_eff: 0.5,
            l_ref: 1.0,
        }
    }

    #[test]
    fn offset_force_is_continuous_at_contact_and_minus_gradient() {
        let w = VdwWell::new(Offset, 1e-3, 1e-3, 100.0);
        let f_in = w.force(&geom(-1e-9));
        let f_out = w.force(&geom(1e-12));
        assert!((f_in - f_out).abs() < 1e-6 * f_in);
        for x in [1e-4, 5e-3, 5e-2] {
            let h = 1e-9;
            let fd = (w.energy(&geom(x + h)) - w.energy(&geom(x - h))) / (2.0 * h);
            assert!(
                (fd - w.force(&geom(x))).abs() < 1e-5 * w.force(&geom(x)),
                "x {x}"
            );
        }
        // 99 % of the potential is recovered at effective distance 100 d0 (ch2 §2.2).
        assert!((w.cutoff_gap() - 99e-3).abs() < 1e-15);
    }

    #[test]
    fn saturated_doubles_the_contact_potential() {
        let o = VdwWell::new(Offset, 1.0, 1e-3, 100.0);
        let s = VdwWell::new(Saturated, 1.0, 1e-3, 100.0);
        assert!((s.well_depth(0.25) / o.well_depth(0.25) - 2.0).abs() < 1e-12);
        assert_eq!(o.contact_force(0.25), s.contact_force(0.25));
    }
}
