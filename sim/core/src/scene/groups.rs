//! The dimensionless groups of a resolved scene (ch2 §3).

use crate::collision::{kk, lsd_exact};
use crate::effects::registry::LawSummary;
use crate::effects::Materials;

/// Dimensionless groups of the reference pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Groups {
    /// Non-cohesive restitution ε of the reference pair.
    pub restitution: f64,
    /// k* at the reference impact speed.
    pub k_star: f64,
    /// Ha0 = |V(0)|/(m_r v_f²/2).
    pub ha0: f64,
    /// Modified Bond number Bo*.
    pub bond: f64,
    /// l_ref/d0 (0 without cohesion).
    pub d0_ratio: f64,
    /// Π = Bo*^{1/q} (l_ref/d0) Ha0/(1 + Ha0) (ch2 eq. 2.9; with no well, 2 ξ*_eq Bo* k*).
    pub pi: f64,
    /// Π_crit of the contact law at this ε (exact solvers).
    pub pi_crit: f64,
    /// Tabor parameter µ_T = (2Bo*/(3π))^{2/3} l_ref/d0 (Hertz-type springs only, else NaN).
    pub mu_t: f64,
    /// Resting overlap ξ*_eq = Bo*^{1/q}.
    pub rest_overlap: f64,
}

impl Groups {
    /// Groups from the composed laws and the reference pair.
    pub fn new(s: &LawSummary, m: &Materials) -> Self {
        let ha0 = m.ha0();
        let d0_ratio = if s.d0 > 0.0 { m.l_ref / s.d0 } else { 0.0 };
        let rest_overlap = s.bond.powf(1.0 / s.q);
        // ch2 §3: Π = 2 ξ*_eq Bo* k*; equals Bo*^{1/q} (l_ref/d0) Ha0/(1+Ha0) with a well.
        let pi = 2.0 * rest_overlap * s.bond * s.k_star;
        let pi_crit = if s.bond == 0.0 {
            f64::INFINITY
        } else if s.q == 1.0 {
            lsd_exact::pi_crit(s.restitution)
        } else if s.restitution < 1.0 {
            kk::pi_crit(kk::beta_from_restitution(s.restitution))
        } else {
            f64::INFINITY
        };
        let mu_t = if s.q != 1.0 && s.bond > 0.0 {
            (2.0 * s.bond / (3.0 * std::f64::consts::PI)).powf(2.0 / 3.0) * d0_ratio
        } else {
            f64::NAN
        };
        Self {
            restitution: s.restitution,
            k_star: s.k_star,
            ha0,
            bond: s.bond,
            d0_ratio,
            pi,
            pi_crit,
            mu_t,
            rest_overlap,
        }
    }
}
