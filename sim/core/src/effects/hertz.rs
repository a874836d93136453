//! Hertz elastic contact: F = k a_r^{1/2} δ^{3/2}, no dissipation.
//!
//! Note: ch2 §2.1 (table, q = 3/2), §5.4 (elastic contact time t*_c = 3.2180 k*^{−2/5}).
//! Parameters: k [Pa] (k = 2E/(3(1−ν²)) for identical materials), or k*, or Bo* with cohesion.
//! Validity: small overlaps, δ ≪ a_r. Time step: t_c/50 at the largest expected impact speed.
//! References: Hertz 1882; Brilliantov & Pöschel 2004.

use super::kuwabara_kono::{hertz_bond, hertz_contact_time, hertz_k_star, resolve_hertz_stiffness};
use super::normal_params::{ContactRaw, DampingInput};
use super::{
    parse_raw, Effect, ForceKind, Materials, Normal, NormalLaw, PairGeom, ParamError, Resolved,
};

/// Resolved Hertz constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Stiffness k [Pa].
    pub k: f64,
}

impl Hertz {
    /// Resolves `[effects.contact] model = "hertz"`.
    pub fn resolve(raw: &toml::Table, m: &Materials) -> Result<Self, ParamError> {
        let raw: ContactRaw = parse_raw("contact", raw)?;
        if raw.damping_input()? != DampingInput::Restitution(1.0) {
            return Err(ParamError::Malformed {
                section: "contact",
                message:
                    "the Hertz law is elastic; use model = \"kk\" for a dissipative Hertz contact"
                        .into(),
            });
        }
        Ok(Self {
            k: resolve_hertz_stiffness(&raw, m)?,
        })
    }
}

impl Effect for Hertz {
    const NAME: &'static str = "hertz";
    const KIND: ForceKind = ForceKind::Contact;
    fn table(&self) -> Vec<Resolved> {
        vec![Resolved::new("k_n", self.k, "Pa", "ch2 §2.1")]
    }
}

impl NormalLaw for Hertz {
    #[inline(always)]
    fn force(&self, g: &PairGeom) -> Normal {
        Normal {
            elastic: self.k * (g.r_eff * g.delta).sqrt() * g.delta,
            damping: 0.0,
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

    fn restitution(&self, _: f64, _: f64, _: f64, _: f64) -> f64 {
        1.0
    }
}
