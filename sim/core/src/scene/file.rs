//! The scene file's shape. Every field documents its default and range; `grains scene
//! --explain` prints these docs.

use crate::init::Placement;
use std::collections::BTreeMap;

/// A whole scene file.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Free-form name (default: the file stem).
    pub name: Option<String>,
    /// Scene kind for viewers and analyzers: collision, cooling, shear, gas-solid (default cooling).
    pub kind: Option<String>,
    /// What the scene is and what it changes against its reference (printed at start).
    pub description: Option<String>,
    /// Random seed for placement and velocities (default 1).
    pub seed: Option<u64>,
    /// Periodic box.
    pub domain: DomainSpec,
    /// Particles.
    pub particles: ParticlesSpec,
    /// Initial condition.
    pub initial: InitialSpec,
    /// Reference speeds for the dimensionless groups and the time step.
    pub reference: Option<ReferenceSpec>,
    /// Effects, by slot: contact (required), cohesion, friction, gravity. Each has `model`.
    pub effects: BTreeMap<String, toml::Table>,
    /// Time step and run length.
    #[serde(default)]
    pub time: TimeSpec,
    /// Run-time guards.
    pub guard: Option<GuardSpec>,
    /// Output cadence.
    pub output: Option<OutputSpec>,
    /// Homogeneous simple shear with Lees-Edwards images (ch4 §1.5).
    pub shear: Option<ShearSpec>,
}

/// `[shear]`: u_x = γ̇ (y − L_y/2) through sliding periodic images (x flow, y gradient,
/// z vorticity); no thermostat, energy enters by shear work only.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSpec {
    /// Shear rate γ̇ [1/s], finite and ≠ 0. The reference speed becomes γ̇ D (so `ha0` of the
    /// cohesion is Ha_γ̇, ch4 §1.3) unless `[reference] speed` says otherwise.
    pub rate: f64,
    /// Run length as total strain γ̇ t > 0 (instead of `[time] steps` or `duration`).
    pub strain: Option<f64>,
    /// Start from the streaming profile plus the thermal velocities (default true); false starts
    /// at rest and lets the boundary set the flow up.
    pub profile: Option<bool>,
}

/// `[domain]`: give `box` or `solid_fraction` (cube sized for the particle count).
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Box sides [m], each > 0.
    #[serde(rename = "box")]
    pub box_: Option<[f64; 3]>,
    /// Solid volume fraction φ ∈ (0, 0.74) of a cubic box holding the particles.
    pub solid_fraction: Option<f64>,
}

/// `[particles]`: monodisperse (`diameter` with `density` or `mass`) or `[[particles.species]]`.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesSpec {
    /// Number of particles, ≥ 1 (≥ 2 for pair laws to matter).
    pub count: usize,
    /// Diameter D [m] > 0 (monodisperse).
    pub diameter: Option<f64>,
    /// Material density ρ [kg/m³] > 0.
    pub density: Option<f64>,
    /// Particle mass [kg] > 0 (instead of density).
    pub mass: Option<f64>,
    /// Species table for polydisperse mixtures (instead of diameter/density).
    pub species: Option<Vec<SpeciesSpec>>,
}

/// One species of a mixture.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// Diameter [m] > 0.
    pub diameter: f64,
    /// Density [kg/m³] > 0 (or `mass`).
    pub density: Option<f64>,
    /// Mass [kg] > 0 (or `density`).
    pub mass: Option<f64>,
    /// Number fraction in (0, 1]; fractions are normalised.
    pub fraction: f64,
}

/// `[initial]`.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// random (φ ≤ 0.35), lattice (simple cubic, φ ≤ 0.52) or fcc (φ ≤ 0.74); default random.
    pub placement: Option<Placement>,
    /// Granular temperature T0 [m²/s²] ≥ 0 (per-component velocity variance).
    pub temperature: f64,
    /// Elastic, cohesionless collisions per particle before t = 0 (ch3 §1); default 0.
    pub equilibrate_collisions: Option<f64>,
}

/// `[reference]`.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Free relative normal speed v_f [m/s] > 0 that Ha0 and k* refer to (default sqrt(T0),
    /// the ch3 convention Ha0 = |Φ_c|/(m T0/4)).
    pub speed: Option<f64>,
    /// Largest expected free relative normal speed [m/s] for the time step (default: twice the
    /// largest initial particle speed).
    pub max_speed: Option<f64>,
}

/// `[time]`: give `steps` or `duration`.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Explicit Δt [s] (default: the policy, ch2 §5.8); must give ≥ 10 steps per contact.
    pub dt: Option<f64>,
    /// Number of steps.
    pub steps: Option<u64>,
    /// Simulated duration [s].
    pub duration: Option<f64>,
    /// Steps per contact time of the policy, ≥ 10 (default 50).
    pub steps_per_contact: Option<f64>,
    /// Steps per well crossing of the policy, ≥ 10 (default 100).
    pub steps_per_well: Option<f64>,
    /// Verlet skin in units of the largest diameter, > 0 (default 0.1).
    pub skin: Option<f64>,
    /// Steps between reorders of the particles into cell order, 0 = never (default 1000 from
    /// 4,096 particles, 0 below and with a fluid effect).
    pub sort_every: Option<u64>,
    /// Velocity the dashpots see: predicted (default, full step) or half_step (as LAMMPS).
    pub dashpot_velocity: Option<crate::step::DashpotVelocity>,
}

/// `[guard]`.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Largest overlap δ/l_ref before the run stops as unstable, in (0, 1) (default 0.1).
    pub max_overlap: Option<f64>,
    /// Largest rise of the total energy above its running minimum, as a fraction of the kinetic
    /// energy there, before the run stops as unstable; > 0 (default 0.05). Checked every 50 steps
    /// in scenes without gravity.
    pub energy_growth: Option<f64>,
}

/// `[output]`.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Steps between published frames, ≥ 1 (default 100).
    pub every: Option<u64>,
    /// Publish the stress split by kind and the energy counters with every frame (default
    /// false; costs one pass over the pairs per step when on). On by default in sheared and
    /// gas-solid scenes.
    pub stress: Option<bool>,
    /// Publish the contact list (pairs, separation, normal, tangential and cohesive force) with
    /// every frame (default false; turns the stress diagnostics on).
    pub contacts: Option<bool>,
    /// Publish each particle's force split by kind (contact, cohesion, friction, body) and the
    /// contact list with every frame, as the two-point analyzer needs (default false; also
    /// `grains run --forces`, and on when a launched analyzer asks for it).
    pub forces: Option<bool>,
}
