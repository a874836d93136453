//! Kuwabara-Kono viscoelastic contact: F = a_r^{1/2} (k δ^{3/2} + b δ^{1/2} δ̇).
//!
//! Note: ch2 §2.1 (table, q = 3/2, p = 1/2), §5.4 (similarity form, ε_KK(β) with
//! β = k*^{2/5} b*), T6. Parameters: k [Pa], damping b [Pa s], or restitution ε at the
//! reference impact speed (β found by inverting ε_KK(β) with the §5.4 ODE; ε then varies with
//! impact speed as the law says). Validity: δ ≪ a_r, quasi-static viscoelastic regime.
//! Time step: elastic Hertz t_c = 3.2180 k*^{−2/5} l_ref/v_c (damping only lengthens it), /50.
//! References: Kuwabara & Kono 1987; Brilliantov et al. 1996.

use super::normal_params::{ContactRaw, DampingInput, StiffnessInput};
use super::{
    parse_raw, Effect, ForceKind, Materials, Normal, NormalLaw, PairGeom, ParamError, Resolved,
};
use crate::collision::kk;

/// Elastic Hertz contact time in units of l_ref/v_c times k*^{2/5} (ch2 T6).
pub const HERTZ_TC_SCALED: f64 = 3.2180;

/// Hertz/KK k* = k l_ref^{5/2} a_r^{1/2}/(m_r v_c²) (ch2 §2.1).
pub fn hertz_k_star(k: f64, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
    k * l_ref.powf(2.5) * r_eff.sqrt() / (m_eff * v_c * v_c)
}

/// Hertz/KK Bo* = F_c/(k a_r^{1/2} l_ref^{3/2}) (ch2 §3).
pub fn hertz_bond(k: f64, f_c: f64, r_eff: f64, l_ref: f64) -> f64 {
    f_c / (k * r_eff.sqrt() * l_ref.powf(1.5))
}

/// Elastic Hertz contact time [s] at impact speed v_c.
pub fn hertz_contact_time(k: f64, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
    HERTZ_TC_SCALED * hertz_k_star(k, m_eff, r_eff, l_ref, v_c).powf(-0.4) * l_ref / v_c
}

/// k [Pa] from the stiffness form given for a Hertz-type spring.
pub(crate) fn resolve_hertz_stiffness(raw: &ContactRaw, m: &Materials) -> Result<f64, ParamError> {
    let v_c = m.v_impact();
    Ok(match raw.stiffness_input(m)? {
        StiffnessInput::K(k) => k,
        StiffnessInput::KStar(ks) => {
            ks * m.m_eff * v_c * v_c / (m.l_ref.powf(2.5) * m.r_eff.sqrt())
        }
        StiffnessInput::Bond { bond, f_c } => f_c / (bond * m.r_eff.sqrt() * m.l_ref.powf(1.5)),
    })
}

/// Resolved Kuwabara-Kono constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KuwabaraKono {
    /// Stiffness k [Pa].
    pub k: f64,
    /// Damping b [Pa s].
    pub b: f64,
    /// β = k*^{2/5} b* at the reference impact speed (sets ε_KK there).
    pub beta_ref: f64,
}

impl KuwabaraKono {
    /// Resolves `[effects.contact] model = "kk"`.
    pub fn resolve(raw: &toml::Table, m: &Materials) -> Result<Self, ParamError> {
        let raw: ContactRaw = parse_raw("contact", raw)?;
        let k = resolve_hertz_stiffness(&raw, m)?;
        let v_c = m.v_impact();
        let k_star = hertz_k_star(k, m.m_eff, m.r_eff, m.l_ref, v_c);
        // ch2 §2.1: b* = b v_c/(k l_ref); ch2 §5.4: β = k*^{2/5} b*.
        let to_b = |beta: f64| beta * k_star.powf(-0.4) * k * m.l_ref / v_c;
        let (b, beta_ref) = match raw.damping_input()? {
            DampingInput::B(b) => (b, b * v_c / (k * m.l_ref) * k_star.powf(0.4)),
            DampingInput::Restitution(e) => {
                if e <= 0.0 {
                    return Err(ParamError::OutOfRange {
                        section: "contact",
                        key: "restitution",
                        value: e,
                        allowed: "0 < restitution <= 1 for kk (no finite β gives ε = 0)",
                    });
                }
                let beta = kk::beta_from_restitution(e);
                (to_b(beta), beta)
            }
        };
        Ok(Self { k, b, beta_ref })
    }
}

impl KuwabaraKono {
    /// β = k*^{2/5} b* of a pair at impact speed `v_c` (ch2 §5.4); sets its ε_KK.
    pub fn beta(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
        let b_star = self.b * v_c / (self.k * l_ref);
        hertz_k_star(self.k, m_eff, r_eff, l_ref, v_c).powf(0.4) * b_star
    }
}

impl Effect for KuwabaraKono {
    const NAME: &'static str = "kk";
    const KIND: ForceKind = ForceKind::Contact;
    fn table(&self) -> Vec<Resolved> {
        vec![
            Resolved::new("k_n", self.k, "Pa", "ch2 §2.1"),
            Resolved::new("b_n", self.b, "Pa s", "ch2 §2.1"),
            Resolved::new("beta_ref", self.beta_ref, "-", "ch2 §5.4"),
        ]
    }
}

impl NormalLaw for KuwabaraKono {
    #[inline(always)]
    fn force(&self, g: &PairGeom) -> Normal {
        let s = (g.r_eff * g.delta).sqrt();
        Normal {
            elastic: self.k * s * g.delta,
            damping: -self.b * s * g.v_n,
        }
    }

    fn energy(&self, g: &PairGeom) -> f64 {
        0.4 * self.k * g.r_eff.sqrt() * g.delta.powf(2.5)
    }

    fn contact_time(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
        hertz_contact_time(self.k, m_eff, r_eff, l_ref, v_c)
    }

    fn k_star(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
        hertz_k_star(self.k, m_eff, r_eff, l_ref, v_c)
    }

    fn bond(&self, f_c: f64, r_eff: f64, l_ref: f64) -> f64 {
        hertz_bond(self.k, f_c, r_eff, l_ref)
    }

    fn q(&self) -> f64 {
        1.5
    }

    fn stiffness(&self) -> f64 {
        self.k
    }

    fn restitution(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64 {
        kk::restitution(self.beta(m_eff, r_eff, l_ref, v_c)).epsilon
    }
}
