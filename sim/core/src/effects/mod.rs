//! Effects: the force laws a scene composes, one file each (ARCHITECTURE "effects are composed").
//!
//! Four fixed slots, as LAMMPS GRANULAR has them, each with a `()` impl meaning "absent":
//! [`NormalLaw`] (LSD, Hertz, Kuwabara-Kono; damping folded in, ch2 §2.1),
//! [`CohesionLaw`] (van der Waals well with the DMT-like constant attraction in contact,
//! ch2 §2.2–2.3), [`TangentialLaw`] (spring with history and Coulomb cap, ch4 §1.2) and
//! [`BodyLaw`] (gravity). A law is a struct of resolved constants; its force is a pure function of
//! the immutable [`PairGeom`] of a pair. Slots talk through arguments only: the tangential law
//! receives the [`Normal`] force the normal law computed.
//!
//! The composition is resolved once per scene by [`registry::compose`] into a
//! `Box<dyn PairKernel>`: one virtual call per step, none per pair.

pub mod gravity;
pub mod hertz;
pub mod kuwabara_kono;
pub mod lsd;
pub mod normal_params;
pub mod registry;
pub mod tangential_spring;
pub mod vdw_well;

use crate::state::Vec3;
use std::fmt;

/// Geometry and kinematics of one pair (i, j), computed once per pair and step.
///
/// The unit normal points from j to i, so a repulsive force on i is `+F n`.
#[derive(Debug, Clone, Copy)]
pub struct PairGeom {
    /// Unit normal from j to i.
    pub n: Vec3,
    /// Centre distance |r| [m].
    pub dist: f64,
    /// Surface gap x = |r| − (R_i + R_j) [m]; negative when overlapping.
    pub gap: f64,
    /// Overlap δ = max(−x, 0) [m].
    pub delta: f64,
    /// Normal relative velocity v_n = (v_i − v_j)·n [m/s]; negative on approach.
    pub v_n: f64,
    /// Tangential relative surface velocity at the contact point [m/s] (zero unless a
    /// tangential law is active).
    pub v_t: Vec3,
    /// Effective radius a_r = R_i R_j/(R_i + R_j) [m] (ch2 §0.1).
    pub r_eff: f64,
    /// Reduced mass m_r = m_i m_j/(m_i + m_j) [kg].
    pub m_eff: f64,
    /// Contact distance l_ref = R_i + R_j [m].
    pub l_ref: f64,
}

/// The normal contact force of a pair, split into its elastic and dissipative parts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Normal {
    /// Elastic (spring) part [N], repulsive positive.
    pub elastic: f64,
    /// Dashpot part [N], positive when it pushes the pair apart.
    pub damping: f64,
}

impl Normal {
    /// Total contact normal force [N], repulsive positive.
    pub fn total(&self) -> f64 {
        self.elastic + self.damping
    }
}

/// What a force is, for the per-kind split that two-point budgets need.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ForceKind {
    /// Normal contact (spring and dashpot).
    Contact,
    /// Cohesion (van der Waals well and the constant attraction in contact).
    Cohesion,
    /// Tangential (friction) force.
    Friction,
    /// Body force (gravity, pressure gradient).
    Body,
    /// Hydrodynamic force of a fluid effect (drag).
    Hydro,
}

impl ForceKind {
    /// All pair kinds, in the order of the per-kind buffers.
    pub const PAIR: [ForceKind; 3] = [ForceKind::Contact, ForceKind::Cohesion, ForceKind::Friction];

    /// One-word name used in schemas and tables.
    pub fn name(self) -> &'static str {
        match self {
            ForceKind::Contact => "contact",
            ForceKind::Cohesion => "cohesion",
            ForceKind::Friction => "friction",
            ForceKind::Body => "body",
            ForceKind::Hydro => "hydro",
        }
    }
}

/// One resolved parameter for the `run/start` table: name, value, unit, note section.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// Symbol or key (`k_n`, `b_n`, `Bo*`).
    pub name: String,
    /// Resolved value.
    pub value: f64,
    /// SI unit, or `-` for a dimensionless group.
    pub unit: &'static str,
    /// Where the quantity is defined (`ch2 §3`).
    pub note: &'static str,
}

impl Resolved {
    /// Builds a table row.
    pub fn new(
        name: impl Into<String>,
        value: f64,
        unit: &'static str,
        note: &'static str,
    ) -> Self {
        Self {
            name: name.into(),
            value,
            unit,
            note,
        }
    }
}

/// A stable time-step bound that an effect imposes, with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct DtBound {
    /// Largest Δt the effect accepts [s].
    pub dt: f64,
    /// Why (`t_c/50, ch2 §5.8`).
    pub reason: String,
}

/// Invalid effect parameters: names the key, the value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A value outside its allowed range.
    #[error("[effects.{section}] {key} = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// Effect section (`contact`).
        section: &'static str,
        /// Key within the section.
        key: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A required quantity was given in no accepted form.
    #[error("[effects.{section}] needs one of: {alternatives}")]
    Missing {
        /// Effect section.
        section: &'static str,
        /// The accepted keys, in words.
        alternatives: &'static str,
    },
    /// Two keys that exclude each other were both given.
    #[error("[effects.{section}] gives both {a} and {b}; give only one")]
    Conflict {
        /// Effect section.
        section: &'static str,
        /// First key.
        a: &'static str,
        /// Second key.
        b: &'static str,
    },
    /// A key that is not part of the effect's parameters, or a malformed value.
    #[error("[effects.{section}] {message}")]
    Malformed {
        /// Effect section.
        section: &'static str,
        /// What the deserializer said.
        message: String,
    },
}

impl ParamError {
    /// The key the error is about, for locating it in the scene file.
    pub fn key(&self) -> Option<&'static str> {
        match self {
            ParamError::OutOfRange { key, .. } => Some(key),
            ParamError::Conflict { b, .. } => Some(b),
            _ => None,
        }
    }

    /// The effect section the error is about.
    pub fn section(&self) -> &'static str {
        match self {
            ParamError::OutOfRange { section, .. }
            | ParamError::Missing { section, .. }
            | ParamError::Conflict { section, .. }
            | ParamError::Malformed { section, .. } => section,
        }
    }
}

/// Checks `lo < value <= hi` style ranges with one message format.
pub(crate) fn check_range(
    section: &'static str,
    key: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<f64, ParamError> {
    if ok && value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange {
            section,
            key,
            value,
            allowed,
        })
    }
}

/// Metadata every law carries: its name, kind, resolved table and time-step bound.
pub trait Effect {
    /// Registry name (`lsd`).
    const NAME: &'static str;
    /// Kind, for the force split.
    const KIND: ForceKind;
    /// Resolved parameters for `run/start`.
    fn table(&self) -> Vec<Resolved>;
    /// Interaction reach beyond contact (largest surface gap with a force) [m].
    fn reach(&self) -> f64 {
        0.0
    }
}

/// Normal contact law with its damping (ch2 §2.1).
pub trait NormalLaw: Effect + Send + Sync {
    /// Contact force for a pair with `g.delta > 0`.
    fn force(&self, g: &PairGeom) -> Normal;
    /// Stored elastic energy of the pair [J].
    fn energy(&self, g: &PairGeom) -> f64;
    /// Contact duration of a head-on collision of a pair (m_eff, r_eff, l_ref) at impact speed
    /// `v_c` [s] (the time-step policy divides it by 50, ch2 §5.8).
    fn contact_time(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64;
    /// Stiffness and dimensionless stiffness k* of a pair at impact speed `v_c` (ch2 §2.1).
    fn k_star(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64;
    /// Bond number Bo* for a cohesive contact force `f_c` (ch2 §3).
    fn bond(&self, f_c: f64, r_eff: f64, l_ref: f64) -> f64;
    /// Exponent q of the elastic term (1 for LSD, 3/2 for Hertz/KK).
    fn q(&self) -> f64;
    /// Normal stiffness k (LSD [N/m], Hertz-type [Pa]).
    fn stiffness(&self) -> f64;
    /// Non-cohesive restitution of a head-on impact at speed `v_c` (ch2 §5.1, §5.4).
    fn restitution(&self, m_eff: f64, r_eff: f64, l_ref: f64, v_c: f64) -> f64;
}

/// Cohesive attraction: van der Waals well outside contact and the constant pull in contact.
pub trait CohesionLaw: Effect + Send + Sync {
    /// False only for the `()` (absent) impl; lets the pair loop drop the term at compile time.
    const ACTIVE: bool;
    /// Attractive force magnitude [N] (positive pulls the pair together) at gap `g.gap`.
    fn force(&self, g: &PairGeom) -> f64;
    /// Potential energy of the pair [J] (zero beyond the cutoff).
    fn energy(&self, g: &PairGeom) -> f64;
    /// Force at contact F_c [N] for effective radius `r_eff`.
    fn contact_force(&self, r_eff: f64) -> f64;
    /// Well depth at contact |V(0)| [J] for effective radius `r_eff`.
    fn well_depth(&self, r_eff: f64) -> f64;
    /// Interatomic distance d0 [m] (0 when absent).
    fn d0(&self) -> f64;
}

/// Tangential (frictional) law with per-contact history (ch4 §1.2).
pub trait TangentialLaw: Effect + Send + Sync {
    /// False only for the `()` impl.
    const ACTIVE: bool;
    /// Per-contact history (elastic tangential displacement).
    type History: Copy + Default + Send + Sync + fmt::Debug + PartialEq;
    /// Per-pair torque output: `()` when absent, the torques on i and j otherwise.
    type Torque: TorquePair;
    /// Tangential force on i [N]; updates the history by one step of length `dt`.
    fn force(&self, g: &PairGeom, n: &Normal, f_coh: f64, h: &mut Self::History, dt: f64) -> Vec3;
    /// Stored tangential spring energy [J].
    fn energy(&self, g: &PairGeom, h: &Self::History) -> f64;
    /// History as three numbers, for checkpoints.
    fn history_to_array(h: &Self::History) -> [f64; 3];
    /// History from three numbers, for checkpoints.
    fn history_from_array(a: [f64; 3]) -> Self::History;
    /// The same contact's history with the roles of i and j exchanged (a reorder of the
    /// particles can list the pair the other way round).
    fn history_swapped(h: &Self::History) -> Self::History;
}

/// Torques a pair puts on its two particles; `()` stores nothing.
///
/// A force F_t at the contact point, at lever R_k − δ/2 from each centre, exerts the torque
/// −(R_k − δ/2) n × F_t on both particles (ch2 §6), so a pair keeps c = n × F_t and δ/2, and each
/// particle's torque follows from its own radius in the gather.
pub trait TorquePair: Copy + Default + Send + Sync {
    /// From c = n × F_t and half the overlap δ/2.
    fn new(c: Vec3, half_overlap: f64) -> Self;
    /// Torque on a particle of radius `r`, −c (r − δ/2).
    fn on(&self, r: f64) -> Vec3;
}

impl TorquePair for () {
    #[inline(always)]
    fn new(_: Vec3, _: f64) -> Self {}
    #[inline(always)]
    fn on(&self, _: f64) -> Vec3 {
        Vec3::zeros()
    }
}

/// The torque of a tangential force: c = n × F_t and δ/2 (32 bytes, where the two torques took
/// 48).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LeverTorque {
    c: Vec3,
    half_overlap: f64,
}

impl TorquePair for LeverTorque {
    #[inline(always)]
    fn new(c: Vec3, half_overlap: f64) -> Self {
        Self { c, half_overlap }
    }
    #[inline(always)]
    fn on(&self, r: f64) -> Vec3 {
        -self.c * (r - self.half_overlap)
    }
}

/// Body force per particle (gravity, pressure gradient).
pub trait BodyLaw: Effect + Send + Sync {
    /// False only for the `()` impl.
    const ACTIVE: bool;
    /// Acceleration of a particle [m/s²].
    fn acceleration(&self) -> Vec3;
}

impl Effect for () {
    const NAME: &'static str = "none";
    const KIND: ForceKind = ForceKind::Cohesion;
    fn table(&self) -> Vec<Resolved> {
        Vec::new()
    }
}

impl CohesionLaw for () {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn force(&self, _: &PairGeom) -> f64 {
        0.0
    }
    fn energy(&self, _: &PairGeom) -> f64 {
        0.0
    }
    fn contact_force(&self, _: f64) -> f64 {
        0.0
    }
    fn well_depth(&self, _: f64) -> f64 {
        0.0
    }
    fn d0(&self) -> f64 {
        0.0
    }
}

impl TangentialLaw for () {
    const ACTIVE: bool = false;
    type History = ();
    type Torque = ();
    #[inline(always)]
    fn force(&self, _: &PairGeom, _: &Normal, _: f64, _: &mut (), _: f64) -> Vec3 {
        Vec3::zeros()
    }
    fn energy(&self, _: &PairGeom, _: &()) -> f64 {
        0.0
    }
    fn history_to_array(_: &()) -> [f64; 3] {
        [0.0; 3]
    }
    fn history_from_array(_: [f64; 3]) {}
    fn history_swapped(_: &()) {}
}

impl BodyLaw for () {
    const ACTIVE: bool = false;
    fn acceleration(&self) -> Vec3 {
        Vec3::zeros()
    }
}

/// LSD damping from a restitution coefficient: ζ = −ln ε / sqrt(π² + ln²ε) (ch2 §5.1 inverse),
/// so that b = 2 ζ sqrt(m_r k).
pub fn damping_ratio_from_restitution(eps: f64) -> f64 {
    if eps <= 0.0 {
        return 1.0;
    }
    let l = -eps.ln();
    l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// The reference pair and speeds the dimensionless inputs are measured against (ch2 §3).
///
/// `v_free` is the free relative normal speed v_f far from the well; velocity-based groups use
/// the impact speed v_c, with v_c² = v_f² (1 + Ha0) (ch2 eq. 2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Materials {
    /// Reduced mass of the reference pair m_r [kg].
    pub m_eff: f64,
    /// Effective radius of the reference pair a_r [m].
    pub r_eff: f64,
    /// Contact distance of the reference pair l_ref [m].
    pub l_ref: f64,
    /// Reference free relative normal speed v_f [m/s].
    pub v_free: f64,
    /// Cohesive contact force F_c of the reference pair [N], once cohesion is resolved.
    pub f_c: Option<f64>,
    /// Well depth at contact |V(0)| of the reference pair [J], once cohesion is resolved.
    pub well_depth: Option<f64>,
}

impl Materials {
    /// Well strength Ha0 = |V(0)| / (m_r v_f²/2) (ch2 §3), 0 without cohesion.
    pub fn ha0(&self) -> f64 {
        self.well_depth
            .map_or(0.0, |w| w / (0.5 * self.m_eff * self.v_free * self.v_free))
    }

    /// Impact speed v_c = v_f sqrt(1 + Ha0) (ch2 eq. 2.4).
    pub fn v_impact(&self) -> f64 {
        self.v_free * (1.0 + self.ha0()).sqrt()
    }
}

/// Deserializes an effect's own parameter struct from its scene table, rejecting unknown keys.
pub(crate) fn parse_raw<T: serde::de::DeserializeOwned>(
    section: &'static str,
    raw: &toml::Table,
) -> Result<T, ParamError> {
    raw.clone()
        .try_into()
        .map_err(|e: toml::de::Error| ParamError::Malformed {
            section,
            message: e.message().to_string(),
        })
}
