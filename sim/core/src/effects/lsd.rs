//! Linear spring-dashpot (LSD) normal contact: F = k δ + b δ̇ (Cundall & Strack 1979).
//!
//! Note: ch2 §2.1 (table, q = 1, p = 0), §5.1 (t_c, ε), ch4 §1.1.
//! Parameters: k [N/m] (or k*, or Bo* with cohesion), damping b [N s/m] or restitution ε.
//! With ε the damping is set per pair from its own reduced mass, b = 2 ζ sqrt(m_r k) with
//! ζ = −ln ε/sqrt(π² + ln²ε), so every pair type of a polydisperse mix has the asked restitution.
//! Validity: overlaps below ~1 % of l_ref (ch2 §5.1 rules of thumb); ε ∈ [0, 1] (ε = 0 is
//! critical damping).
//! Time step: t_c = π/sqrt(k/m_r − b²/(4 m_r²)); the policy takes t_c/50 (ch2 §5.8).
//! References: Cundall & Strack 1979; Walton 1984.

use super::normal_params::{ContactRaw, DampingInput, StiffnessInput};
use super::{
    damping_ratio_from_restitution, parse_raw, Effect, ForceKind, Materials, Normal, NormalLaw,
};
use super::{PairGeom, ParamError, Resolved};
use std::f64::consts::PI;

/// Resolved LSD constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lsd {
    /// Normal stiffness k_n [N/m].
    pub k: f64,
    /// Damping ratio ζ (ε-parameterised, per pair b = 2ζ sqrt(m_r k)); 0 when `b_fixed` is used.
    pub zeta: f64,
    /// Fixed dashpot coefficient b_n [N s/m] (b-parameterised); 0 when `zeta` is used.
    pub b_fixed: f64,
    /// 2 ζ sqrt(k), cached.
    two_zeta_sqrt_k: f64,
}

impl Lsd {
    /// LSD with stiffness `k` and restitution `eps` for every pair.
    pub fn with_restitution(k: f64, eps: f64) -> Self {
        let zeta = damping_ratio_from_restitution(eps);
        Self {
            k,
            zeta,
            b_fixed: 0.0,
            two_zeta_sqrt_k: 2.0 * zeta * k.sqrt(),
        }
    }

    /// LSD with stiffness `k` and a fixed dashpot `b` for every pair.
    pub fn with_damping(k: f64, b: f64) -> Self {
        Self {
            k,
            zeta: 0.0,
            b_fixed: b,
            two_zeta_sqrt_k: 0.0,
        }
    }

    /// Resolves `[effects.contact] model = "lsd"`.
    pub fn resolve(raw: &toml::Table, m: &Materials) -> Result<Self, ParamError> {
        let raw: ContactRaw = parse_raw("contact", raw)?;
        let v_c = m.v_impact();
        // ch2 §2.1: k* = k l_ref²/(m_r v_c²); ch2 §3: Bo* = F_c/(k l_ref).
        let k = match raw.stiffness_input(m)? {
            StiffnessInput::K(k) => k,
            StiffnessInput::KStar(ks) => ks * m.m_eff * v_c * v_c / (m.l_ref * m.l_ref),
            StiffnessInput::Bond { bond, f_c } => f_c / (bond * m.l_ref),
        };
        Ok(match raw.damping_input()? {
            DampingInput::Restitution(e) => Self::with_restitution(k, e),
            DampingInput::B(b) => Self::with_damping(k, b),
        })
    }

    /// Dashpot coefficient b of a pair with reduced mass `m_eff` [N s/m].
    #[inline(always)]
    pub fn b(&self, m_eff: f64) -> f64 {
        // A fixed dashpot needs no square root per pair (the same value: b_fixed + 0).
        if self.two_zeta_sqrt_k == 0.0 {
            self.b_fixed
        } else {
            self.b_fixed + self.two_zeta_sqrt_k * m_eff.sqrt()
        }
    }

    /// Non-cohesive restitution of a pair, ε = exp(−b t_c/(2 m_r)) (ch2 §5.1); 0 if overdamped.
    pub fn restitution(&self, m_eff: f64) -> f64 {
        let b = self.b(m_eff);
        let w2 = self.k / m_eff - b * b / (4.0 * m_eff * m_eff);
        if w2 <= 0.0 {
            return 0.0;
        }
        (-b * PI / w2.sqrt() / (2.0 * m_eff)).exp()
    }
}

impl Effect for Lsd {
    const NAME: &'static str = "lsd";
    const KIND: ForceKind = ForceKind::Contact;
    fn table(&self) -> Vec<Resolved> {
        let mut t = vec![Resolved::new("k_n", self.k, "N/m", "ch2 §2.1")];
        if self.b_fixed > 0.0 || self.zeta == 0.0 {
            t.push(Resolved::new("b_n", self.b_fixed, "N s/m", "ch2 §2.1"));
        } else {
            t.push(Resolved::new("zeta", self.zeta, "-", "ch2 §5.1"));
        }
        t
    }
}

impl NormalLaw for Lsd {
    #[inline(always)]
    fn force(&self, g: &PairGeom) -> Normal {
        // δ̇ = −v_n; the dashpot opposes the normal relative motion (ch2 §2.1).
        Normal {
            elastic: self.k * g.delta,
            damping: -self.b(g.m_eff) * g.v_n,
        }
    }

    fn energy(&self, g: &PairGeom) -> f64 {
        0.5 * self.k * g.delta * g.delta
    }

    fn contact_time(&self, m_eff: f64, _r_eff: f64, _l_ref: f64, _v_c: f64) -> f64 {
        let b = self.b(m_eff);
        let w2 = self.k / m_eff - b * b / (4.0 * m_eff * m_eff);
        // Critical or over-damped pairs never rebound; the undamped period bounds the step.
        if w2 <= 0.25 * self.k / m_eff {
            PI * (m_eff / self.k).sqrt()
        } else {
            PI / w2.sqrt()
        }
    }

    fn k_star(&self, m_eff: f64, _r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
        self.k * l_ref * l_ref / (m_eff * v_c * v_c)
    }

    fn bond(&self, f_c: f64, _r_eff: f64, l_ref: f64) -> f64 {
        f_c / (self.k * l_ref)
    }

    fn q(&self) -> f64 {
        1.0
    }

    fn stiffness(&self) -> f64 {
        self.k
    }

    fn restitution(&self, m_eff: f64, _r_eff: f64, _l_ref: f64, _v_c: f64) -> f64 {
        Lsd::restitution(self, m_eff)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restitution_roundtrip() {
        for eps in [0.1, 0.5, 0.7, 0.9, 0.99] {
            let l = Lsd::with_restitution(1e5, eps);
            for m in [0.5, 2.0, 7.0] {
                assert!((l.restitution(m) - eps).abs() < 1e-12, "eps {eps} m {m}");
            }
        }
    }

    #[test]
    fn contact_time_undamped() {
        let l = Lsd::with_restitution(1e4, 1.0);
        assert!((l.contact_time(0.5, 0.25, 1.0, 1.0) - PI * (0.5f64 / 1e4).sqrt()).abs() < 1e-15);
    }
}
