//! Tangential spring with history and a Coulomb cap (Cundall-Strack; LAMMPS
//! `gran/hooke/history`): F_t = −k_t u_t − b_t v_t, |F_t| ≤ µ_f |F_n|.
//!
//! Note: ch4 §1.2 (eq. 4.2). u_t is the elastic tangential displacement, kept per contact from
//! first touch to separation, rotated into the current tangent plane each step (magnitude kept)
//! and rescaled while sliding so that |k_t u_t + b_t v_t| = µ_f |F_n|.
//! Parameters: `mu` µ_f ≥ 0; `kt_ratio` k_t/k_n (default 2/7, Schäfer et al. 1996: equal normal
//! and tangential periods for solid spheres); `bt` b_t [N s/m] (default 0); `cap` chooses the
//! |F_n| of the cap (the ch4 note's ambiguity): `contact` (default, LAMMPS: spring + dashpot),
//! `total` (contact minus cohesion) or `jkr` (contact plus F_c, i.e. net load + 2F_c).
//! For a Hertz-type spring (q = 3/2) the stiffness scales as k_t (a_r δ)^{1/2} (ch4 eq. 4.2).
//! Torques use lever arms R − δ/2 (contact point in mid-overlap) so that angular momentum about
//! the pair's centre of mass is conserved exactly. Time step: none beyond the normal law's.
//! References: Cundall & Strack 1979; Schäfer, Dippel & Wolf 1996.

use super::{
    check_range, parse_raw, Effect, ForceKind, Normal, PairGeom, ParamError, Resolved,
    TangentialLaw,
};
use crate::state::Vec3;

/// Which normal force magnitude sets the Coulomb cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CapForce {
    /// Contact normal force (spring + dashpot), as LAMMPS `gran/*`.
    Contact,
    /// Contact normal force minus the cohesive pull.
    Total,
    /// Contact normal force plus the cohesive pull (net load + 2 F_c).
    Jkr,
}

#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    mu: Option<f64>,
    kt_ratio: Option<f64>,
    bt: Option<f64>,
    cap: Option<CapForce>,
}

/// Resolved tangential spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialSpring {
    /// Sliding friction coefficient µ_f.
    pub mu: f64,
    /// Tangential stiffness k_t [N/m] (LSD) or [Pa] (Hertz-type).
    pub k_t: f64,
    /// Tangential damping b_t [N s/m].
    pub b_t: f64,
    /// Which |F_n| caps the force.
    pub cap: CapForce,
    /// True when the spring scales with (a_r δ)^{1/2} (Hertz-type normal law).
    pub hertzian: bool,
}

impl TangentialSpring {
    /// Resolves `[effects.friction] model = "tangential_spring"` against the normal stiffness
    /// `k_n` and the normal law's exponent `q`.
    pub fn resolve(raw: &toml::Table, k_n: f64, q: f64) -> Result<Self, ParamError> {
        const SEC: &str = "friction";
        let raw: Raw = parse_raw(SEC, raw)?;
        let mu = raw.mu.ok_or(ParamError::Missing {
            section: SEC,
            alternatives: "mu",
        })?;
        check_range(SEC, "mu", mu, mu >= 0.0, "mu >= 0")?;
        let ratio = raw.kt_ratio.unwrap_or(2.0 / 7.0);
        check_range(
            SEC,
            "kt_ratio",
            ratio,
            ratio > 0.0 && ratio <= 1.0,
            "0 < kt_ratio <= 1",
        )?;
        let b_t = raw.bt.unwrap_or(0.0);
        check_range(SEC, "bt", b_t, b_t >= 0.0, "bt >= 0")?;
        Ok(Self {
            mu,
            k_t: ratio * k_n,
            b_t,
            cap: raw.cap.unwrap_or(CapForce::Contact),
            hertzian: q != 1.0,
        })
    }

    #[inline(always)]
    fn stiffness(&self, g: &PairGeom) -> f64 {
        if self.hertzian {
            self.k_t * (g.r_eff * g.delta).sqrt()
        } else {
            self.k_t
        }
    }
}

impl Effect for TangentialSpring {
    const NAME: &'static str = "tangential_spring";
    const KIND: ForceKind = ForceKind::Friction;
    fn table(&self) -> Vec<Resolved> {
        vec![
            Resolved::new("mu_f", self.mu, "-", "ch4 §1.2"),
            Resolved::new(
                "k_t",
                self.k_t,
                if self.hertzian { "Pa" } else { "N/m" },
                "ch4 §1.2",
            ),
            Resolved::new("b_t", self.b_t, "N s/m", "ch4 §1.2"),
        ]
    }
}

/// Elastic tangential displacement of one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Spring {
    /// u_t [m].
    pub u: Vec3,
}

impl TangentialLaw for TangentialSpring {
    const ACTIVE: bool = true;
    type History = Spring;
    type Torque = super::LeverTorque;

    #[inline(always)]
    fn force(&self, g: &PairGeom, n: &Normal, f_coh: f64, h: &mut Spring, dt: f64) -> Vec3 {
        // Rotate the stored displacement into the current tangent plane, keeping its length.
        let u0 = h.u.norm_squared();
        let mut u = h.u - g.n * h.u.dot(&g.n);
        let u1 = u.norm_squared();
        if u1 > 0.0 {
            u *= (u0 / u1).sqrt();
        }
        u += g.v_t * dt;
        let kt = self.stiffness(g);
        let mut f = -(u * kt) - g.v_t * self.b_t;
        let f_n = match self.cap {
            CapForce::Contact => n.total(),
            CapForce::Total => n.total() - f_coh,
            CapForce::Jkr => n.total() + f_coh,
        }
        .abs();
        let f_max = self.mu * f_n;
        // Sticking contacts (|F| clearly below the cap) skip the square root; the margin
        // leaves every force within rounding of the cap to the exact test.
        let f2 = f.norm_squared();
        if f2 > f_max * f_max * (1.0 - 1e-12) {
            let f_mag = f2.sqrt();
            if f_mag > f_max {
                f *= if f_mag > 0.0 { f_max / f_mag } else { 0.0 };
                if kt > 0.0 {
                    u = -(f + g.v_t * self.b_t) * (1.0 / kt);
                }
            }
        }
        h.u = u;
        f
    }

    fn energy(&self, g: &PairGeom, h: &Spring) -> f64 {
        0.5 * self.stiffness(g) * h.u.norm_squared()
    }

    fn history_to_array(h: &Spring) -> [f64; 3] {
        [h.u.x, h.u.y, h.u.z]
    }

    fn history_from_array(a: [f64; 3]) -> Spring {
        Spring {
            u: Vec3::new(a[0], a[1], a[2]),
        }
    }

    fn history_swapped(h: &Spring) -> Spring {
        // u_t is the displacement of i's contact point relative to j's: seen from j it is −u_t.
        Spring { u: -h.u }
    }
}
