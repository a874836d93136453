//! Turning a parsed scene into a world and a stepper, resolving every parameter once.

use super::error::SceneError;
use super::file::TimeSpec;
use super::groups::Groups;
use super::Scene;
use crate::domain::PeriodicBox;
use crate::effects::registry::{compose, Composed, EffectTables};
use crate::effects::{Materials, Resolved};
use crate::init::{maxwellian, place, rescale, Placement};
use crate::rng::Rng;
use crate::state::{Particles, Vec3};
use crate::step::{GuardConfig, Stepper, World};
use crate::timestep::{choose, Policy, TimeStep};
use std::f64::consts::PI;

/// The resolved parameters of a run: rows for `run/start`, and validity warnings.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedTable {
    /// One row per resolved quantity.
    pub rows: Vec<Resolved>,
    /// What lies outside the validity ranges of the physics notes, or was overridden.
    pub warnings: Vec<String>,
}

impl ResolvedTable {
    /// Value of a row by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.rows.iter().find(|r| r.name == name).map(|r| r.value)
    }
}

impl std::fmt::Display for ResolvedTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{:<20} {:>14}  {:<8} note", "quantity", "value", "unit")?;
        for r in &self.rows {
            writeln!(
                f,
                "{:<20} {:>14.6e}  {:<8} {}",
                r.name, r.value, r.unit, r.note
            )?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}

/// A built scene.
pub struct Built {
    /// Scene name.
    pub name: String,
    /// Scene kind (cooling, shear, collision, gas-solid).
    pub kind: String,
    /// The scene's description (what it changes against its reference).
    pub description: Option<String>,
    /// Seed used.
    pub seed: u64,
    /// Initial state (after equilibration, clock at 0).
    pub world: World,
    /// The stepper with the composed effects.
    pub stepper: Stepper,
    /// Resolved parameters and warnings.
    pub table: ResolvedTable,
    /// The time step and its reasons.
    pub timestep: TimeStep,
    /// Dimensionless groups.
    pub groups: Groups,
    /// Steps to run.
    pub steps: u64,
    /// Steps between frames.
    pub output_every: u64,
    /// Collisions per particle done during equilibration.
    pub equilibration_collisions: f64,
    /// Publish the stress split and the energy counters (the stepper's diagnostics are on).
    pub stress: bool,
    /// Publish the contact list.
    pub contacts: bool,
    /// Publish the per-kind force of each particle.
    pub forces: bool,
    /// Fluid frames every this many particle frames (0: the scene has no fluid).
    pub fluid_every: u64,
}

impl Built {
    /// From now on frames carry each particle's force by kind and the contact list with pair
    /// forces (`[output] forces`, `grains run --forces`, or an analyzer that asks for them).
    pub fn publish_forces(&mut self) {
        self.forces = true;
        self.contacts = true;
        if !self.stress {
            self.stress = true;
            self.stepper.set_diagnostics(true);
        }
        self.stepper.split_forces(true);
    }
}

/// Radius, mass and species index per particle.
type ParticleTable = (Vec<f64>, Vec<f64>, Vec<u32>);

/// Particle count from which a scene reorders its particles into cell order by default: below
/// it the step's data fits in the L2 cache and the order did not matter (README "Performance").
pub const SORT_FROM: usize = 4096;

const SLOTS: [&str; 5] = ["contact", "cohesion", "friction", "gravity", "fluid"];

impl Scene {
    pub(super) fn err(
        &self,
        section: &str,
        key: Option<&str>,
        msg: impl Into<String>,
    ) -> SceneError {
        SceneError::invalid(&self.path, &self.text, section, key, msg)
    }

    pub(super) fn positive(&self, section: &str, key: &str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(
                section,
                Some(key),
                format!("{v} is out of range; allowed: > 0"),
            ))
        }
    }

    /// Radii and masses per particle, from the monodisperse keys or the species table.
    fn particle_table(&self) -> Result<ParticleTable, SceneError> {
        let p = &self.file.particles;
        if p.count == 0 {
            return Err(self.err(
                "particles",
                Some("count"),
                "0 is out of range; allowed: >= 1",
            ));
        }
        let mass_of =
            |sec: &str, d: f64, rho: Option<f64>, m: Option<f64>| -> Result<f64, SceneError> {
                match (rho, m) {
                    (Some(r), None) => Ok(self.positive(sec, "density", r)? * PI / 6.0 * d * d * d),
                    (None, Some(m)) => self.positive(sec, "mass", m),
                    _ => Err(self.err(sec, None, "give exactly one of density or mass")),
                }
            };
        let species: Vec<(f64, f64, f64)> = match (&p.species, p.diameter) {
            (None, Some(d)) => {
                let d = self.positive("particles", "diameter", d)?;
                vec![(d, mass_of("particles", d, p.density, p.mass)?, 1.0)]
            }
            (Some(list), None) if !list.is_empty() => {
                let mut v = Vec::new();
                for s in list {
                    let d = self.positive("particles.species", "diameter", s.diameter)?;
                    let f = s.fraction;
                    if !(f > 0.0 && f <= 1.0) {
                        return Err(self.err(
                            "particles.species",
                            Some("fraction"),
                            format!("{f} is out of range; allowed: (0, 1]"),
                        ));
                    }
                    v.push((d, mass_of("particles.species", d, s.density, s.mass)?, f));
                }
                v
            }
            _ => {
                return Err(self.err(
                    "particles",
                    None,
                    "give either diameter (with density or mass) or [[particles.species]]",
                ))
            }
        };
        let ftot: f64 = species.iter().map(|s| s.2).sum();
        let mut radius = Vec::with_capacity(p.count);
        let mut mass = Vec::with_capacity(p.count);
        let mut kind = Vec::with_capacity(p.count);
        let mut acc = 0.0;
        for (k, s) in species.iter().enumerate() {
            acc += s.2 / ftot;
            let upto = if k + 1 == species.len() {
                p.count
            } else {
                (acc * p.count as f64).round() as usize
            };
            while radius.len() < upto {
                radius.push(0.5 * s.0);
                mass.push(s.1);
                kind.push(k as u32);
            }
        }
        Ok((radius, mass, kind))
    }

    fn effect_tables(&self) -> Result<EffectTables, SceneError> {
        let mut t = EffectTables::default();
        for (slot, table) in &self.file.effects {
            if !SLOTS.contains(&slot.as_str()) {
                return Err(self.err(
                    &format!("effects.{slot}"),
                    None,
                    format!(
                        "unknown effect section '{slot}'; known: {}",
                        SLOTS.join(", ")
                    ),
                ));
            }
            let mut table = table.clone();
            let model = match table.remove("model") {
                Some(toml::Value::String(s)) => Some(s),
                Some(_) => {
                    return Err(self.err(
                        &format!("effects.{slot}"),
                        Some("model"),
                        "model must be a string",
                    ))
                }
                None => None,
            };
            let need = |m: Option<String>| {
                m.ok_or_else(|| self.err(&format!("effects.{slot}"), None, "missing key 'model'"))
            };
            match slot.as_str() {
                "contact" => t.contact = (need(model)?, table),
                "cohesion" => t.cohesion = Some((need(model)?, table)),
                "friction" => t.friction = Some((need(model)?, table)),
                "fluid" => {
                    if let Some(m) = model.filter(|m| m != "spectral") {
                        return Err(self.err(
                            "effects.fluid",
                            Some("model"),
                            format!("unknown fluid model '{m}'; known: spectral"),
                        ));
                    }
                }
                _ => {
                    if let Some(m) = model.filter(|m| m != "gravity") {
                        return Err(self.err(
                            "effects.gravity",
                            Some("model"),
                            format!("unknown body law '{m}'; known: gravity"),
                        ));
                    }
                    t.gravity = Some(table);
                }
            }
        }
        if t.contact.0.is_empty() {
            return Err(self.err(
                "effects.contact",
                None,
                "every scene needs [effects.contact] with a model (lsd, hertz, kk)",
            ));
        }
        Ok(t)
    }

    /// Resolves every parameter, places the particles, runs the elastic pre-run of
    /// `[initial] equilibrate_collisions` and builds the stepper.
    pub fn build(&self) -> Result<Built, SceneError> {
        self.build_with(true)
    }

    /// [`Self::build`] without the elastic pre-run: the same parameters, checks, table and
    /// stepper, the placed state as it was drawn (`equilibration_collisions` = 0). For what
    /// needs no initial state: the resolved table (`grains scene`), a sweep's check of its
    /// points, a state a checkpoint replaces. The pre-run of a full-size cooling scene takes
    /// tens of seconds.
    pub fn resolve(&self) -> Result<Built, SceneError> {
        self.build_with(false)
    }

    fn build_with(&self, pre_run: bool) -> Result<Built, SceneError> {
        let f = &self.file;
        let seed = f.seed.unwrap_or(1);
        let (radius, mass, species) = self.particle_table()?;
        let n = radius.len();
        let v_solid: f64 = radius.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
        let rate = match &f.shear {
            Some(sh) if !(sh.rate.is_finite() && sh.rate != 0.0) => {
                return Err(self.err(
                    "shear",
                    Some("rate"),
                    format!("{} is out of range; allowed: finite and != 0", sh.rate),
                ))
            }
            Some(sh) => sh.rate,
            None => 0.0,
        };
        let mut domain = match (f.domain.box_, f.domain.solid_fraction) {
            (Some(b), None) => PeriodicBox::new(Vec3::from(b))
                .map_err(|e| self.err("domain", Some("box"), e.to_string()))?,
            (None, Some(phi)) => {
                if !(phi > 0.0 && phi < 0.74) {
                    return Err(self.err(
                        "domain",
                        Some("solid_fraction"),
                        format!("{phi} is out of range; allowed: (0, 0.74)"),
                    ));
                }
                PeriodicBox::cube((v_solid / phi).cbrt())
                    .map_err(|e| self.err("domain", None, e.to_string()))?
            }
            _ => return Err(self.err("domain", None, "give exactly one of box or solid_fraction")),
        };
        if rate != 0.0 {
            domain = PeriodicBox::sheared(domain.lengths(), rate)
                .map_err(|e| self.err("shear", Some("rate"), e.to_string()))?;
        }
        let phi = v_solid / domain.volume();
        let placement = f.initial.placement.unwrap_or(Placement::Random);
        if phi > placement.max_fraction() {
            let key = if f.domain.solid_fraction.is_some() {
                "solid_fraction"
            } else {
                "box"
            };
            return Err(self.err(
                "domain",
                Some(key),
                format!(
                    "solid fraction {phi:.4} is above what placement = {placement:?} reaches ({:.3}); allowed: <= {:.3}, or use placement = \"fcc\" (<= 0.74)",
                    placement.max_fraction(),
                    placement.max_fraction()
                ),
            ));
        }
        let t0 = f.initial.temperature;
        if !(t0 >= 0.0 && t0.is_finite()) {
            return Err(self.err(
                "initial",
                Some("temperature"),
                format!("{t0} is out of range; allowed: >= 0"),
            ));
        }
        let mut rng = Rng::new(seed);
        let pos = place(placement, &radius, &domain, &mut rng)
            .map_err(|e| self.err("initial", Some("placement"), e.to_string()))?;
        let mut particles = Particles::with_capacity(n);
        for k in 0..n {
            particles.push(k as u64, species[k], pos[k], radius[k], mass[k]);
        }
        maxwellian(&mut particles, t0, &mut rng);
        let sheared = f.shear.is_some();
        if sheared && f.shear.as_ref().and_then(|s| s.profile).unwrap_or(true) {
            for (x, v) in particles.pos.iter().zip(particles.vel.iter_mut()) {
                v.x += domain.streaming(x.y);
            }
        }

        let reference = f.reference.clone().unwrap_or_default();
        let v_free = match reference.speed {
            Some(v) => self.positive("reference", "speed", v)?,
            // ch4 §1.3: Ha_γ̇ and k* refer to v_ref = γ̇ D.
            None if sheared => rate.abs() * 2.0 * radius[0],
            None if t0 > 0.0 => t0.sqrt(),
            None => {
                return Err(self.err(
                    "reference",
                    Some("speed"),
                    "needed when initial.temperature = 0; allowed: > 0",
                ))
            }
        };
        let v_max = match reference.max_speed {
            Some(v) => self.positive("reference", "max_speed", v)?,
            None => {
                // Relative speeds: thermal (peculiar) plus at most γ̇ D between touching
                // neighbours under shear.
                let vmax = particles
                    .pos
                    .iter()
                    .zip(&particles.vel)
                    .map(|(x, v)| domain.peculiar(x, v).norm())
                    .fold(0.0, f64::max);
                (2.0 * vmax)
                    .max(v_free)
                    .max(2.0 * rate.abs() * 2.0 * particles.max_radius())
            }
        };
        let (r0, m0) = (radius[0], mass[0]);
        let materials = Materials {
            m_eff: 0.5 * m0,
            r_eff: 0.5 * r0,
            l_ref: 2.0 * r0,
            v_free,
            f_c: None,
            well_depth: None,
        };

        let time = &f.time;
        let skin_factor = time.skin.unwrap_or(0.1);
        let skin = self.positive("time", "skin", skin_factor)? * 2.0 * particles.max_radius();
        let tables = self.effect_tables()?;
        let composed = compose(&tables, materials, v_max, skin).map_err(|e| {
            let (sec, key) = e.location();
            self.err(&format!("effects.{sec}"), key, e.to_string())
        })?;
        let policy = Policy {
            steps_per_contact: self.at_least(
                "time",
                "steps_per_contact",
                time.steps_per_contact,
                50.0,
                10.0,
            )?,
            steps_per_well: self.at_least(
                "time",
                "steps_per_well",
                time.steps_per_well,
                100.0,
                10.0,
            )?,
        };
        let ts = choose(
            &composed.summary,
            &composed.materials,
            v_max,
            policy,
            time.dt,
        )
        .map_err(|e| self.err("time", Some("dt"), e.to_string()))?;
        let strain = f.shear.as_ref().and_then(|s| s.strain);
        let steps = match (time.steps, time.duration, strain) {
            (Some(s), None, None) => s,
            (None, Some(d), None) => (self.positive("time", "duration", d)? / ts.dt).ceil() as u64,
            (None, None, Some(g)) => {
                (self.positive("shear", "strain", g)? / (rate.abs() * ts.dt)).ceil() as u64
            }
            _ => {
                return Err(self.err(
                    "time",
                    None,
                    "give exactly one of [time] steps, [time] duration or [shear] strain",
                ))
            }
        };
        // Nearest images are unique only if every side holds two interaction ranges.
        let range = 2.0 * particles.max_radius() + composed.kernel.reach() + skin;
        let l = domain.lengths();
        if l.min() < 2.0 * range {
            return Err(self.err(
                "domain",
                None,
                format!(
                    "smallest box side {:.4} m is below twice the interaction range 2 x {range:.4} m (diameter + cohesion reach + skin); allowed: >= {:.4} m",
                    l.min(),
                    2.0 * range
                ),
            ));
        }
        let every = f.output.as_ref().and_then(|o| o.every).unwrap_or(100);
        if every == 0 {
            return Err(self.err("output", Some("every"), "0 is out of range; allowed: >= 1"));
        }
        let max_overlap = f.guard.as_ref().and_then(|g| g.max_overlap).unwrap_or(0.1);
        if !(max_overlap > 0.0 && max_overlap < 1.0) {
            return Err(self.err(
                "guard",
                Some("max_overlap"),
                format!("{max_overlap} is out of range; allowed: (0, 1)"),
            ));
        }
        let energy_growth = f
            .guard
            .as_ref()
            .and_then(|g| g.energy_growth)
            .unwrap_or(0.05);
        if !(energy_growth > 0.0 && energy_growth.is_finite()) {
            return Err(self.err(
                "guard",
                Some("energy_growth"),
                format!("{energy_growth} is out of range; allowed: > 0"),
            ));
        }
        let guard = GuardConfig {
            max_overlap,
            energy_growth: Some(energy_growth),
            ..Default::default()
        };

        let groups = Groups::new(&composed.summary, &composed.materials);
        let mut world = World {
            particles,
            domain,
            time: 0.0,
            step: 0,
        };
        let eq = f.initial.equilibrate_collisions.unwrap_or(0.0);
        if sheared && eq > 0.0 {
            return Err(self.err(
                "initial",
                Some("equilibrate_collisions"),
                format!("{eq} is out of range for a sheared scene; allowed: 0 (the shear sets the state up)"),
            ));
        }
        if eq.is_nan() || eq < 0.0 {
            return Err(self.err(
                "initial",
                Some("equilibrate_collisions"),
                format!("{eq} is out of range; allowed: >= 0"),
            ));
        }
        let done = if eq > 0.0 && pre_run {
            equilibrate(&mut world, &composed, &tables, ts.dt, skin, eq, t0)?
        } else {
            0.0
        };
        let mut table = resolved_table(&composed, &groups, &ts, phi, n, v_max);
        let kind = f.kind.clone().unwrap_or_else(|| {
            if sheared {
                "shear"
            } else if f.effects.contains_key("fluid") {
                "gas-solid"
            } else {
                "cooling"
            }
            .into()
        });
        if kind == "cooling" {
            add_cooling_rows(&mut table, &world, phi, &groups);
        }
        if sheared {
            super::shear_rows::add(&mut table, &world, &groups, ts.dt, skin);
        }
        let output = f.output.clone().unwrap_or_default();
        let forces = output.forces.unwrap_or(false);
        let contacts = output.contacts.unwrap_or(false) || forces;
        // Sheared and gas-solid scenes publish the energy counters their budgets need.
        let stress = output
            .stress
            .unwrap_or(sheared || f.effects.contains_key("fluid"))
            || contacts;
        let body = composed.body;
        let mut stepper = Stepper::new(composed.kernel, composed.body, ts.dt, guard);
        let mut fluid_every = 0;
        if let Some(raw) = self.file.effects.get("fluid") {
            let mut raw = raw.clone();
            raw.remove("model");
            let step = super::fluid::ParticleStep {
                dt: ts.dt,
                v_max,
                body,
                restitution: groups.restitution,
            };
            let r = self.resolve_fluid(&raw, &world, &step, &mut table)?;
            fluid_every = r.publish_every;
            stepper.set_fluid(r.effect);
        }
        stepper.set_dashpot_velocity(time.dashpot_velocity.unwrap_or_default());
        let sort_every = self.sort_every(time, world.particles.len());
        stepper.set_sort_every(sort_every);
        table.rows.push(Resolved::new(
            "sort_every",
            sort_every as f64,
            "steps",
            "neighbour order",
        ));
        if stress {
            stepper.set_diagnostics(true);
        }
        stepper.split_forces(forces);
        let name = f.name.clone().unwrap_or_else(|| {
            std::path::Path::new(&self.path)
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Built {
            name,
            kind,
            description: f.description.clone(),
            seed,
            world,
            stepper,
            table,
            timestep: ts,
            groups,
            steps,
            output_every: every,
            equilibration_collisions: done,
            stress,
            contacts,
            forces,
            fluid_every,
        })
    }

    /// Steps between reorders into cell order: `[time] sort_every`, by default every 1000 steps
    /// (LAMMPS' default) from [`SORT_FROM`] particles and never below, nor with a fluid effect
    /// unless asked for: there the fluid's work dominates the step, and moving each particle's
    /// own-disturbance modes with it cost more than the order saved (full-size hcgsf: 2.3 % of
    /// the step, no gain; README "Cell order").
    fn sort_every(&self, time: &TimeSpec, n: usize) -> u64 {
        let fluid = self.file.effects.contains_key("fluid");
        match time.sort_every {
            Some(k) => k,
            None if n >= SORT_FROM && !fluid => 1000,
            None => 0,
        }
    }

    fn at_least(
        &self,
        sec: &str,
        key: &str,
        v: Option<f64>,
        default: f64,
        min: f64,
    ) -> Result<f64, SceneError> {
        let v = v.unwrap_or(default);
        if v >= min && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(
                sec,
                Some(key),
                format!("{v} is out of range; allowed: >= {min}"),
            ))
        }
    }
}

/// The scales of the cooling theory at t = 0 (ch3 §1.4, §2.1): the measured T0 after
/// equilibration, D, ω0 and τ_Haff, and a warning when the well is not short-ranged.
fn add_cooling_rows(table: &mut ResolvedTable, world: &World, phi: f64, g: &Groups) {
    let p = &world.particles;
    let d = 2.0 * p.radius.iter().sum::<f64>() / p.len().max(1) as f64;
    let t0 = p.temperature();
    let omega0 = crate::theory::enskog::collision_frequency(phi, d, t0);
    table.rows.extend([
        Resolved::new("T0", t0, "m2/s2", "ch3 §4 item 1"),
        Resolved::new("D", d, "m", "ch3 §1.1"),
        Resolved::new(
            "g_c",
            crate::theory::enskog::g_contact(phi),
            "-",
            "ch3 §2.1",
        ),
        Resolved::new("omega0", omega0, "1/s", "ch3 §2.1"),
    ]);
    if g.restitution < 1.0 {
        let tau = crate::theory::enskog::tau_haff(phi, d, g.restitution, t0);
        table
            .rows
            .push(Resolved::new("tau_Haff", tau, "s", "ch3 eq. F.8"));
    }
    if let Some(x_cut) = table.get("x_cut") {
        if x_cut > 0.1 * d {
            table.warnings.push(format!(
                "well range x_cut = {:.3} D exceeds 0.1 D: the ch3 cooling theory assumes l_well << D (ch3 §1.1)",
                x_cut / d
            ));
        }
    }
}

/// Elastic, cohesionless pre-run for `target` collisions per particle (ch3 §1), then velocities
/// rescaled to T0 and the clock reset. Returns the collisions per particle done.
fn equilibrate(
    world: &mut World,
    composed: &Composed,
    tables: &EffectTables,
    dt: f64,
    skin: f64,
    target: f64,
    t0: f64,
) -> Result<f64, SceneError> {
    let mut contact = toml::Table::new();
    contact.insert("stiffness".into(), toml::Value::Float(composed.summary.k_n));
    let elastic = EffectTables {
        contact: (tables.contact.0.clone(), contact),
        ..Default::default()
    };
    let model = if elastic.contact.0 == "kk" {
        "hertz".to_string()
    } else {
        elastic.contact.0.clone()
    };
    let elastic = EffectTables {
        contact: (model, elastic.contact.1),
        ..Default::default()
    };
    let c = compose(&elastic, composed.materials, 0.0, skin).map_err(|e| SceneError::Invalid {
        file: String::new(),
        line: None,
        key: "initial.equilibrate_collisions".into(),
        message: e.to_string(),
    })?;
    let mut st = Stepper::new(c.kernel, None, dt, GuardConfig::default());
    let n = world.particles.len() as f64;
    let mut began = 0usize;
    let cap = 1_000_000_000u64 / world.particles.len().max(1) as u64 + 1000;
    for _ in 0..cap {
        let r = st.step(world, &mut ()).map_err(|e| SceneError::Invalid {
            file: String::new(),
            line: None,
            key: "initial.equilibrate_collisions".into(),
            message: e.to_string(),
        })?;
        began += r.pairs.began;
        if 2.0 * began as f64 / n >= target {
            break;
        }
    }
    rescale(&mut world.particles, t0);
    world.time = 0.0;
    world.step = 0;
    Ok(2.0 * began as f64 / n)
}

fn resolved_table(
    c: &Composed,
    g: &Groups,
    ts: &TimeStep,
    phi: f64,
    n: usize,
    v_max: f64,
) -> ResolvedTable {
    let s = &c.summary;
    let m = &c.materials;
    let mut rows = vec![
        Resolved::new("N", n as f64, "-", "scene"),
        Resolved::new("phi", phi, "-", "scene"),
        Resolved::new("v_f_ref", m.v_free, "m/s", "ch2 §1"),
        Resolved::new("v_c_ref", m.v_impact(), "m/s", "ch2 eq. 2.4"),
        Resolved::new("v_f_max", v_max, "m/s", "ch2 §5.8"),
        Resolved::new("l_ref", m.l_ref, "m", "ch2 §0.1"),
        Resolved::new("m_r", m.m_eff, "kg", "ch2 §0.1"),
    ];
    rows.extend(c.kernel.table());
    rows.extend([
        Resolved::new("eps", g.restitution, "-", "ch2 §5.1"),
        Resolved::new("k*", g.k_star, "-", "ch2 §2.1"),
        Resolved::new("Ha0", g.ha0, "-", "ch2 §3"),
        Resolved::new("Bo*", g.bond, "-", "ch2 §3"),
        Resolved::new("l_ref/d0", g.d0_ratio, "-", "ch2 §3"),
        Resolved::new("Pi", g.pi, "-", "ch2 eq. 2.9"),
        Resolved::new("Pi_crit", g.pi_crit, "-", "ch2 T2/T7"),
        Resolved::new("mu_T", g.mu_t, "-", "ch2 §5.9"),
        Resolved::new("t_c", s.t_c_ref, "s", "ch2 §5.1"),
        Resolved::new("t_c_max", s.t_c_max, "s", "ch2 §5.8"),
        Resolved::new("dt_contact", ts.contact.dt, "s", "ch2 §5.8"),
    ]);
    if let Some(w) = &ts.well {
        rows.push(Resolved::new("dt_well", w.dt, "s", "ch2 §5.8"));
    }
    rows.push(Resolved::new("dt", ts.dt, "s", "ch2 §5.8"));
    rows.push(Resolved::new(
        "steps_per_contact",
        ts.steps_per_contact,
        "-",
        "ch2 §5.8",
    ));
    if let Some(sw) = ts.steps_per_well {
        rows.push(Resolved::new("steps_per_well", sw, "-", "ch2 §5.8"));
    }
    // The contact speed of the fastest free approach the step is set for (ch2 eq. 2.4): the
    // run compares its impacts with it (runner's end-of-run check).
    let v_c_max = (v_max * v_max + 2.0 * s.well_depth / m.m_eff).sqrt();
    rows.push(Resolved::new("v_c_max", v_c_max, "m/s", "ch2 eq. 2.4"));
    let mut warnings = Vec::new();
    if let Some(w) = &ts.warning {
        warnings.push(w.clone());
    }
    warnings.push(format!(
        "time step limited by {} ({})",
        ts.limited_by,
        match ts.limited_by {
            "well" => ts.well.as_ref().map_or("", |w| w.reason.as_str()),
            "contact" => ts.contact.reason.as_str(),
            _ => "scene dt",
        }
    ));
    if g.bond > 0.0 && g.pi_crit.is_finite() {
        let r = g.pi / g.pi_crit;
        if r >= 1.0 {
            warnings.push(format!("Pi = {:.3e} >= Pi_crit = {:.3e}: every head-on contact sticks (contact sticking, ch2 §5.2); soft springs make this spurious", g.pi, g.pi_crit));
        } else if r > 0.1 {
            warnings.push(format!("Pi/Pi_crit = {r:.3}: contact restitution depends on stiffness here (ch2 §5.2, §8); stiffen or rescale cohesion"));
        }
    }
    if g.mu_t.is_finite() && g.mu_t > 0.1 {
        warnings.push(format!(
            "Tabor parameter mu_T = {:.3} is outside the DMT validity mu_T << 1 (ch2 §5.9)",
            g.mu_t
        ));
    }
    // ch2 §5.1 rule of thumb: overlaps below 1 % of l_ref. Elastic estimate at the largest speed.
    let xi_max = if s.q == 1.0 {
        v_c_max * (m.m_eff / s.k_n).sqrt()
    } else {
        (1.25 * m.m_eff * v_c_max * v_c_max / (s.k_n * m.r_eff.sqrt())).powf(0.4)
    };
    if xi_max > 0.01 * m.l_ref {
        warnings.push(format!(
            "largest expected overlap {:.2} % of l_ref exceeds the 1 % guideline (ch2 §5.1); results may depend on stiffness",
            100.0 * xi_max / m.l_ref
        ));
    }
    ResolvedTable { rows, warnings }
}
