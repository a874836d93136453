//! Stiffness and damping inputs shared by the normal laws (ch2 §2.1, §3).
//!
//! A stiffness is given as the dimensional `stiffness` k, as `k_star` at the reference impact
//! speed, or as `bond` (Bo*), which needs cohesion; damping as `restitution` ε ∈ [0, 1] or as the
//! dimensional `damping` b. Exactly one of each.

use super::{check_range, Materials, ParamError};

/// Raw `[effects.contact]` keys common to LSD, Hertz and Kuwabara-Kono.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactRaw {
    /// Dimensional stiffness k (LSD [N/m], Hertz/KK [Pa]).
    pub stiffness: Option<f64>,
    /// Dimensionless stiffness k* at the reference impact speed.
    pub k_star: Option<f64>,
    /// Modified Bond number Bo* = F_c/(k l_ref) (LSD) (needs `[effects.cohesion]`).
    pub bond: Option<f64>,
    /// Normal restitution coefficient of the non-cohesive contact, in [0, 1].
    pub restitution: Option<f64>,
    /// Dimensional damping b (LSD [N s/m], KK [Pa s]).
    pub damping: Option<f64>,
}

/// How the stiffness was specified, before the law turns it into k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StiffnessInput {
    /// k itself.
    K(f64),
    /// k* at the reference impact speed.
    KStar(f64),
    /// Bo*, with the cohesive contact force F_c of the reference pair.
    Bond {
        /// Bo*.
        bond: f64,
        /// Cohesive contact force F_c of the reference pair [N].
        f_c: f64,
    },
}

/// How the damping was specified.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DampingInput {
    /// ε of the non-cohesive contact.
    Restitution(f64),
    /// b itself.
    B(f64),
}

impl ContactRaw {
    /// Picks the one stiffness form given and checks its range.
    pub fn stiffness_input(&self, m: &Materials) -> Result<StiffnessInput, ParamError> {
        const S: &str = "contact";
        match (self.stiffness, self.k_star, self.bond) {
            (Some(k), None, None) => Ok(StiffnessInput::K(check_range(
                S,
                "stiffness",
                k,
                k > 0.0,
                "stiffness > 0",
            )?)),
            (None, Some(ks), None) => Ok(StiffnessInput::KStar(check_range(
                S,
                "k_star",
                ks,
                ks > 0.0,
                "k_star > 0",
            )?)),
            (None, None, Some(bo)) => {
                let bond = check_range(S, "bond", bo, bo > 0.0 && bo < 1.0, "0 < bond < 1")?;
                let f_c = m.f_c.ok_or(ParamError::Missing {
                    section: S,
                    alternatives: "stiffness or k_star (bond needs [effects.cohesion])",
                })?;
                Ok(StiffnessInput::Bond { bond, f_c })
            }
            (None, None, None) => Err(ParamError::Missing {
                section: S,
                alternatives: "stiffness, k_star or bond",
            }),
            (Some(_), Some(_), _) => Err(ParamError::Conflict {
                section: S,
                a: "stiffness",
                b: "k_star",
            }),
            (Some(_), _, Some(_)) => Err(ParamError::Conflict {
                section: S,
                a: "stiffness",
                b: "bond",
            }),
            (_, Some(_), Some(_)) => Err(ParamError::Conflict {
                section: S,
                a: "k_star",
                b: "bond",
            }),
        }
    }

    /// Picks the one damping form given (default: elastic, ε = 1) and checks its range.
    pub fn damping_input(&self) -> Result<DampingInput, ParamError> {
        const S: &str = "contact";
        match (self.restitution, self.damping) {
            (Some(e), None) => Ok(DampingInput::Restitution(check_range(
                S,
                "restitution",
                e,
                (0.0..=1.0).contains(&e),
                "0 <= restitution <= 1",
            )?)),
            (None, Some(b)) => Ok(DampingInput::B(check_range(
                S,
                "damping",
                b,
                b >= 0.0,
                "damping >= 0",
            )?)),
            (None, None) => Ok(DampingInput::Restitution(1.0)),
            (Some(_), Some(_)) => Err(ParamError::Conflict {
                section: S,
                a: "restitution",
                b: "damping",
            }),
        }
    }
}
