//! The effect registry: one row per law, and the composer that turns a scene's effect tables
//! into one monomorphised [`Pair`] kernel (STYLE §2.5, LAMMPS `gran_sub_mod_register.cpp`).
//!
//! Adding a law: write its file, add its row to [`EFFECTS`] and its arm to the slot's match
//! below. Nothing else changes.

use super::gravity::Gravity;
use super::hertz::Hertz;
use super::kuwabara_kono::KuwabaraKono;
use super::lsd::Lsd;
use super::tangential_spring::TangentialSpring;
#[cfg(feature = "cohesion")]
use super::vdw_well::{well_kind, ContactOnly, Offset, Saturated, VdwWell, WellKind, WellShape};
use super::{BodyLaw, CohesionLaw, Materials, NormalLaw, ParamError, TangentialLaw};
use crate::state::Vec3;
use crate::step::{Pair, PairKernel};

/// The slot a law fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// `[effects.contact]`.
    Normal,
    /// `[effects.cohesion]`.
    Cohesion,
    /// `[effects.friction]`.
    Tangential,
    /// `[effects.gravity]` and other body forces.
    Body,
}

impl Slot {
    /// Scene section of the slot.
    pub fn section(self) -> &'static str {
        match self {
            Slot::Normal => "contact",
            Slot::Cohesion => "cohesion",
            Slot::Tangential => "friction",
            Slot::Body => "gravity",
        }
    }
}

/// One registry row.
#[derive(Debug, Clone, Copy)]
pub struct EffectInfo {
    /// Slot.
    pub slot: Slot,
    /// Name used as `model = "..."`.
    pub name: &'static str,
    /// Physics note section.
    pub note: &'static str,
    /// One line for `grains effects --list`.
    pub summary: &'static str,
    /// Keys the law accepts besides `model`.
    pub keys: &'static str,
}

/// Every law grains knows.
pub const EFFECTS: &[EffectInfo] = &[
    EffectInfo {
        slot: Slot::Normal,
        name: "lsd",
        note: "ch2 §2.1, §5.1",
        summary: "linear spring-dashpot F = k δ + b δ̇",
        keys: "stiffness | k_star | bond; restitution | damping",
    },
    EffectInfo {
        slot: Slot::Normal,
        name: "hertz",
        note: "ch2 §2.1",
        summary: "elastic Hertz F = k a_r^1/2 δ^3/2",
        keys: "stiffness | k_star | bond",
    },
    EffectInfo {
        slot: Slot::Normal,
        name: "kk",
        note: "ch2 §2.1, §5.4",
        summary: "Kuwabara-Kono F = a_r^1/2 (k δ^3/2 + b δ^1/2 δ̇)",
        keys: "stiffness | k_star | bond; restitution (at the reference speed) | damping",
    },
    EffectInfo {
        slot: Slot::Cohesion,
        name: "vdw_well",
        note: "ch2 §2.2-2.3",
        summary: "van der Waals well (offset | saturated | none) + DMT-like pull in contact",
        keys: "well; hamaker | ha0; d0 | d0_ratio; cutoff",
    },
    EffectInfo {
        slot: Slot::Tangential,
        name: "tangential_spring",
        note: "ch4 §1.2",
        summary: "tangential spring with history and Coulomb cap",
        keys: "mu; kt_ratio; bt; cap = contact | total | jkr",
    },
    EffectInfo {
        slot: Slot::Body,
        name: "gravity",
        note: "ch2 §0.1",
        summary: "uniform body acceleration",
        keys: "g = [gx, gy, gz]",
    },
];

/// A composition error: unknown names, or invalid parameters of a law.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComposeError {
    /// `model` names no law of the slot.
    #[error("unknown {kind} '{name}' in [effects.{section}] model; known: {known}")]
    Unknown {
        /// Slot kind in words.
        kind: &'static str,
        /// Section.
        section: &'static str,
        /// The name given.
        name: String,
        /// Known names.
        known: String,
    },
    /// A law's parameters are invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The law exists but this build left its effect out (a feature of grains-core turned off,
    /// to time the step without it).
    #[error("[effects.{section}] model '{name}': this build of grains-core has no {section} effect (built without its `{section}` feature)")]
    Absent {
        /// Section.
        section: &'static str,
        /// The name given.
        name: String,
    },
}

impl ComposeError {
    /// Section and key the error is about.
    pub fn location(&self) -> (&'static str, Option<&'static str>) {
        match self {
            ComposeError::Unknown { section, .. } | ComposeError::Absent { section, .. } => {
                (section, Some("model"))
            }
            ComposeError::Param(p) => (p.section(), p.key()),
        }
    }
}

/// Effect tables of a scene (the `model` key removed), one per present slot.
#[derive(Debug, Clone, Default)]
pub struct EffectTables {
    /// `[effects.contact]`: model name and keys.
    pub contact: (String, toml::Table),
    /// `[effects.cohesion]`, if present.
    pub cohesion: Option<(String, toml::Table)>,
    /// `[effects.friction]`, if present.
    pub friction: Option<(String, toml::Table)>,
    /// `[effects.gravity]`, if present.
    pub gravity: Option<toml::Table>,
}

/// What the time-step policy and the resolved table need from the composed laws, evaluated for
/// the reference pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawSummary {
    /// Contact time at the reference impact speed [s].
    pub t_c_ref: f64,
    /// Contact time at the largest expected impact speed [s].
    pub t_c_max: f64,
    /// k* at the reference impact speed.
    pub k_star: f64,
    /// Normal stiffness k (units of the law).
    pub k_n: f64,
    /// Elastic exponent q.
    pub q: f64,
    /// Cohesive contact force F_c [N] (0 without cohesion).
    pub f_c: f64,
    /// Well depth |V(0)| [J] (0 without cohesion or without a well).
    pub well_depth: f64,
    /// Bo* (0 without cohesion).
    pub bond: f64,
    /// Interatomic distance d0 [m] (0 without cohesion).
    pub d0: f64,
    /// Interaction reach beyond contact [m].
    pub reach: f64,
    /// Non-cohesive restitution of the reference pair (LSD exact; KK at the reference speed).
    pub restitution: f64,
}

/// The composed effects of a scene.
pub struct Composed {
    /// The pair kernel.
    pub kernel: Box<dyn PairKernel>,
    /// Body acceleration, if any body law is present.
    pub body: Option<Vec3>,
    /// Values for the time-step policy and the resolved table.
    pub summary: LawSummary,
    /// Materials with the cohesive contact force and well depth filled in.
    pub materials: Materials,
}

fn known(slot: Slot) -> String {
    EFFECTS
        .iter()
        .filter(|e| e.slot == slot)
        .map(|e| e.name)
        .collect::<Vec<_>>()
        .join(", ")
}

fn unknown(slot: Slot, kind: &'static str, name: &str) -> ComposeError {
    ComposeError::Unknown {
        kind,
        section: slot.section(),
        name: name.to_string(),
        known: known(slot),
    }
}

/// Composes a scene's effects into one kernel. `v_max` is the largest expected free relative
/// normal speed (for the contact time of velocity-dependent laws); `skin` the Verlet skin [m].
pub fn compose(
    t: &EffectTables,
    m: Materials,
    v_max: f64,
    skin: f64,
) -> Result<Composed, ComposeError> {
    let body = match &t.gravity {
        Some(g) => Some(Gravity::resolve(g)?.acceleration()),
        None => None,
    };
    let ctx = Ctx {
        t,
        v_max,
        skin,
        body,
    };
    // Cohesion resolves first: Bo*-given stiffness needs its contact force (ch2 §3).
    match &t.cohesion {
        None => ctx.normal((), m),
        #[cfg(feature = "cohesion")]
        Some((name, raw)) if name == "vdw_well" => match well_kind(raw)? {
            WellKind::Offset => ctx.cohesive(VdwWell::resolve(Offset, raw, &m)?, m),
            WellKind::Saturated => ctx.cohesive(VdwWell::resolve(Saturated, raw, &m)?, m),
            WellKind::None => ctx.cohesive(VdwWell::resolve(ContactOnly, raw, &m)?, m),
        },
        #[cfg(not(feature = "cohesion"))]
        Some((name, _)) if name == "vdw_well" => Err(ComposeError::Absent {
            section: Slot::Cohesion.section(),
            name: name.clone(),
        }),
        Some((name, _)) => Err(unknown(Slot::Cohesion, "cohesion law", name)),
    }
}

struct Ctx<'a> {
    t: &'a EffectTables,
    v_max: f64,
    skin: f64,
    body: Option<Vec3>,
}

impl Ctx<'_> {
    #[cfg(feature = "cohesion")]
    fn cohesive<S: WellShape>(
        &self,
        c: VdwWell<S>,
        mut m: Materials,
    ) -> Result<Composed, ComposeError> {
        m.f_c = Some(c.contact_force(m.r_eff));
        m.well_depth = Some(c.well_depth(m.r_eff));
        self.normal(c, m)
    }

    fn normal<C: CohesionLaw + 'static>(
        &self,
        c: C,
        m: Materials,
    ) -> Result<Composed, ComposeError> {
        let (name, raw) = &self.t.contact;
        match name.as_str() {
            "lsd" => self.tangential(Lsd::resolve(raw, &m)?, c, m),
            "hertz" => self.tangential(Hertz::resolve(raw, &m)?, c, m),
            "kk" => self.tangential(KuwabaraKono::resolve(raw, &m)?, c, m),
            other => Err(unknown(Slot::Normal, "normal law", other)),
        }
    }

    fn tangential<N: NormalLaw + 'static, C: CohesionLaw + 'static>(
        &self,
        n: N,
        c: C,
        m: Materials,
    ) -> Result<Composed, ComposeError> {
        let k_n = n.stiffness();
        match &self.t.friction {
            None => self.finish(n, c, (), m),
            Some((name, raw)) if name == "tangential_spring" => {
                let t = TangentialSpring::resolve(raw, k_n, n.q())?;
                self.finish(n, c, t, m)
            }
            Some((name, _)) => Err(unknown(Slot::Tangential, "tangential law", name)),
        }
    }

    fn finish<N: NormalLaw + 'static, C: CohesionLaw + 'static, T: TangentialLaw + 'static>(
        &self,
        n: N,
        c: C,
        t: T,
        m: Materials,
    ) -> Result<Composed, ComposeError> {
        let v_c = m.v_impact();
        let depth = c.well_depth(m.r_eff);
        let v_c_max = (self.v_max * self.v_max + 2.0 * depth / m.m_eff).sqrt();
        let f_c = c.contact_force(m.r_eff);
        let summary = LawSummary {
            t_c_ref: n.contact_time(m.m_eff, m.r_eff, m.l_ref, v_c),
            t_c_max: n.contact_time(m.m_eff, m.r_eff, m.l_ref, v_c_max),
            k_star: n.k_star(m.m_eff, m.r_eff, m.l_ref, v_c),
            k_n: n.stiffness(),
            q: n.q(),
            f_c,
            well_depth: depth,
            bond: if C::ACTIVE {
                n.bond(f_c, m.r_eff, m.l_ref)
            } else {
                0.0
            },
            d0: c.d0(),
            reach: c.reach(),
            restitution: n.restitution(m.m_eff, m.r_eff, m.l_ref, v_c),
        };
        Ok(Composed {
            kernel: Box::new(Pair::new(n, c, t, self.skin)),
            body: self.body,
            summary,
            materials: m,
        })
    }
}
