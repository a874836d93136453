//! Head-on binary collision with the real engine (ch2 §0.1 item 6): two spheres in a periodic
//! box, composed from the same registry as any scene, integrated through the three stages
//! (approach through the well, contact, exit). Reports t_c, ε_c, ε_eff, the number of contacts,
//! sticking and its mechanism, and the energy error through the well, beside the exact values.
//!
//! Reduced units: D = 1 (l_ref = 1, a_r = 1/4), m = 1 (m_r = 1/2), free relative speed v_f = 1.
//! Contact start and end are located by linear interpolation of the gap between steps.

use super::{kinematic, kk, lsd_exact};
use crate::domain::PeriodicBox;
use crate::effects::registry::{compose, EffectTables};
use crate::effects::Materials;
use crate::state::{Particles, Vec3};
use crate::step::{DashpotVelocity, GuardConfig, Stepper, World};
use crate::timestep::{choose, Policy};

/// One collision to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionSpec {
    /// Normal law: lsd, hertz or kk.
    pub model: String,
    /// Non-cohesive restitution ε (at the impact speed for kk).
    pub restitution: f64,
    /// k* at the impact speed (default 1e6 when `bond` is not given).
    pub k_star: Option<f64>,
    /// Bo* (sets the stiffness from the cohesion); needs `ha0 > 0`.
    pub bond: Option<f64>,
    /// Ha0 at the free speed; 0 = no cohesion. With `well = none`, sets A as the offset well would.
    pub ha0: f64,
    /// l_ref/d0.
    pub d0_ratio: f64,
    /// Well shape: offset, saturated, none.
    pub well: String,
    /// Outer cutoff in d0 (effective distance).
    pub cutoff: f64,
    /// Explicit Δt (default: the policy).
    pub dt: Option<f64>,
    /// Policy steps per contact time.
    pub steps_per_contact: f64,
    /// Policy steps per well crossing.
    pub steps_per_well: f64,
    /// Stop after this many contacts of a bound pair.
    pub max_contacts: usize,
    /// Velocity the dashpot sees.
    pub dashpot: DashpotVelocity,
}

impl Default for CollisionSpec {
    fn default() -> Self {
        Self {
            model: "lsd".into(),
            restitution: 0.9,
            k_star: None,
            bond: None,
            ha0: 0.0,
            d0_ratio: 1e4,
            well: "offset".into(),
            cutoff: 100.0,
            dt: None,
            steps_per_contact: 50.0,
            steps_per_well: 100.0,
            max_contacts: 50,
            dashpot: DashpotVelocity::default(),
        }
    }
}

/// How a pair ended up stuck.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sticking {
    /// The first contact never ended (Π ≥ Π_crit, ch2 §5.2).
    Contact,
    /// The pair rebounded but could not leave the well (ch2 §5.6).
    Kinematic,
}

/// Exact reference values of a collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact {
    /// Effective well strength over the cut well, Ha0 (1 − V(x_cut)/V(0)).
    pub ha_eff: f64,
    /// Impact speed v_c = v_f sqrt(1 + Ha_eff).
    pub v_c: f64,
    /// k* at v_c.
    pub k_star: f64,
    /// Π at v_c.
    pub pi: f64,
    /// Π_crit of the law at this ε.
    pub pi_crit: f64,
    /// Exact contact restitution.
    pub eps_c: f64,
    /// Exact contact time [l_ref/v_f units].
    pub t_c: f64,
    /// Kinematic ε_eff with the exact ε_c.
    pub eps_eff: f64,
    /// Contact sticking expected (Π ≥ Π_crit).
    pub contact_stuck: bool,
}

/// What the DEM collision gave.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionReport {
    /// Time step used.
    pub dt: f64,
    /// Steps per contact time (policy bound).
    pub steps_per_contact: f64,
    /// What limited the step.
    pub limited_by: &'static str,
    /// First contact time (None when it never ended).
    pub t_c: Option<f64>,
    /// First-contact restitution −v_out/v_in (None when it never ended).
    pub eps_c: Option<f64>,
    /// Effective restitution v_final/v_f (0 when stuck).
    pub eps_eff: f64,
    /// Contacts (re-collisions included).
    pub contacts: usize,
    /// Stuck and how.
    pub sticking: Option<Sticking>,
    /// Relative energy error at the last step before the first contact: (E − E0)/KE.
    pub well_energy_error: f64,
    /// Steps integrated.
    pub steps: u64,
    /// Exact references.
    pub exact: Exact,
}

/// A ready collision: world, stepper, exact values and the time-step facts.
pub struct Setup {
    /// Two particles approaching head-on.
    pub world: World,
    /// Stepper with the composed laws.
    pub stepper: Stepper,
    /// Exact references.
    pub exact: Exact,
    /// Δt.
    pub dt: f64,
    /// What limits Δt.
    pub limited_by: &'static str,
    /// Steps per contact time.
    pub steps_per_contact: f64,
    /// Non-cohesive contact time of the law at the impact speed [l_ref/v_f].
    pub t_c_law: f64,
}

/// Builds the two-particle world and the stepper for `spec`, with the exact values.
pub fn setup(spec: &CollisionSpec) -> Result<Setup, String> {
    let m = Materials {
        m_eff: 0.5,
        r_eff: 0.25,
        l_ref: 1.0,
        v_free: 1.0,
        f_c: None,
        well_depth: None,
    };
    let mut contact = toml::Table::new();
    match (spec.k_star, spec.bond) {
        (_, Some(b)) => contact.insert("bond".into(), b.into()),
        (k, None) => contact.insert("k_star".into(), k.unwrap_or(1e6).into()),
    };
    if spec.model != "hertz" {
        contact.insert("restitution".into(), spec.restitution.into());
    }
    let cohesion = (spec.ha0 > 0.0).then(|| {
        let mut c = toml::Table::new();
        c.insert("well".into(), spec.well.clone().into());
        c.insert("d0_ratio".into(), spec.d0_ratio.into());
        c.insert("cutoff".into(), spec.cutoff.into());
        if spec.well == "none" {
            // A as the offset well with this Ha0 would have it (F_c identical).
            let d0 = 1.0 / spec.d0_ratio;
            let a = spec.ha0 * 0.5 * m.m_eff * 6.0 * d0 / m.r_eff;
            c.insert("hamaker".into(), a.into());
        } else {
            c.insert("ha0".into(), spec.ha0.into());
        }
        ("vdw_well".to_string(), c)
    });
    let tables = EffectTables {
        contact: (spec.model.clone(), contact),
        cohesion,
        ..Default::default()
    };
    let composed = compose(&tables, m, 1.0, 0.05).map_err(|e| e.to_string())?;
    let policy = Policy {
        steps_per_contact: spec.steps_per_contact,
        steps_per_well: spec.steps_per_well,
    };
    let ts = choose(&composed.summary, &composed.materials, 1.0, policy, spec.dt)
        .map_err(|e| e.to_string())?;
    let s = composed.summary;
    let x_cut = s.reach;

    let domain = PeriodicBox::cube(8.0 + 4.0 * x_cut).map_err(|e| e.to_string())?;
    let mut p = Particles::with_capacity(2);
    let x0 = x_cut + 3.0 * ts.dt + 1e-9;
    let c = 0.5 * domain.lengths().x;
    p.push(0, 0, Vec3::new(c - 0.5 * (1.0 + x0), c, c), 0.5, 1.0);
    p.push(1, 0, Vec3::new(c + 0.5 * (1.0 + x0), c, c), 0.5, 1.0);
    p.vel[0] = Vec3::new(0.5, 0.0, 0.0);
    p.vel[1] = Vec3::new(-0.5, 0.0, 0.0);
    let world = World {
        particles: p,
        domain,
        time: 0.0,
        step: 0,
    };
    let mut stepper = Stepper::new(
        composed.kernel,
        None,
        ts.dt,
        GuardConfig {
            max_overlap: 0.5,
            ..Default::default()
        },
    );
    stepper.set_dashpot_velocity(spec.dashpot);

    // Depth of the cut, shifted well at contact, from the kernel itself.
    let depth_cut = if s.well_depth > 0.0 {
        let mut probe = world.clone();
        probe.particles.pos[1] = probe.particles.pos[0] + Vec3::new(1.0, 0.0, 0.0);
        stepper.prime(&probe);
        -stepper
            .kernel()
            .energy(&probe.particles, &probe.domain)
            .cohesive
    } else {
        0.0
    };
    let ha_eff = depth_cut / (0.5 * m.m_eff);
    let v_c = (1.0 + ha_eff).sqrt();
    let v_c_ref = composed.materials.v_impact();
    let k_star = s.k_star * (v_c_ref / v_c).powi(2);
    let rest = s.bond.powf(1.0 / s.q);
    let pi = 2.0 * rest * s.bond * k_star;
    let (eps_c, t_c_scaled, pi_crit) = match spec.model.as_str() {
        "lsd" => {
            let o = lsd_exact::contact(spec.restitution, pi);
            (
                o,
                o.t_scaled / k_star.sqrt(),
                if s.bond > 0.0 {
                    lsd_exact::pi_crit(spec.restitution)
                } else {
                    f64::INFINITY
                },
            )
        }
        _ => {
            let beta = if spec.model == "hertz" {
                0.0
            } else {
                kk::beta_from_restitution(spec.restitution)
            };
            let o = if s.bond > 0.0 {
                kk::contact(beta, pi)
            } else {
                kk::restitution(beta)
            };
            (
                o,
                o.t_scaled * k_star.powf(-0.4),
                if s.bond > 0.0 && beta > 0.0 {
                    kk::pi_crit(beta)
                } else {
                    f64::INFINITY
                },
            )
        }
    };
    let exact = Exact {
        ha_eff,
        v_c,
        k_star,
        pi,
        pi_crit,
        eps_c: eps_c.epsilon,
        // Scaled by l_ref/v_c; in l_ref/v_f units divide by v_c.
        t_c: t_c_scaled / v_c,
        eps_eff: kinematic::eps_eff(eps_c.epsilon, ha_eff),
        contact_stuck: eps_c.stuck,
    };
    Ok(Setup {
        world,
        stepper,
        exact,
        dt: ts.dt,
        limited_by: ts.limited_by,
        steps_per_contact: ts.steps_per_contact,
        t_c_law: s.t_c_max,
    })
}

/// Gap, normal relative velocity and normal relative acceleration of the pair.
fn gap_vn(w: &World, st: &Stepper) -> (f64, f64, f64) {
    let p = &w.particles;
    let r = w.domain.min_image(p.pos[0] - p.pos[1]);
    let d = r.norm();
    let n = r / d;
    let f = &st.forces().force;
    let a = f[0] * p.inv_mass[0] - f[1] * p.inv_mass[1];
    (d - 1.0, (p.vel[0] - p.vel[1]).dot(&n), a.dot(&n))
}

/// Runs one collision.
pub fn collide(spec: &CollisionSpec) -> Result<CollisionReport, String> {
    let Setup {
        mut world,
        stepper: mut st,
        exact,
        dt,
        limited_by,
        steps_per_contact: spc,
        t_c_law,
    } = setup(spec)?;
    st.prime(&world);
    let e0 = st.energy(&world);
    let x_cut = st.kernel().reach();
    let (mut g_prev, mut v_prev, mut a_prev) = gap_vn(&world, &st);
    let (mut t_in, mut v_in) = (0.0, 0.0);
    let mut t_c = None;
    let mut eps_c = None;
    let mut contacts = 0usize;
    let mut in_contact = false;
    let mut bound = false;
    let mut e_err = 0.0;
    let mut sticking = None;
    let mut eps_eff = 0.0;
    // A contact lasting 200 non-cohesive contact times has settled: the pair is stuck.
    let t_limit = 200.0 * t_c_law;
    let max_steps = 50_000_000u64;
    let mut steps = 0u64;
    while steps < max_steps {
        if contacts == 0 {
            let ke = world.particles.kinetic_translational();
            e_err = (st.energy(&world) - e0) / ke;
        }
        st.step(&mut world, &mut ()).map_err(|e| e.to_string())?;
        steps += 1;
        let (g, v, a) = gap_vn(&world, &st);
        let t = world.time;
        // The crossing is located on the straight drift between steps; the velocity there is
        // continued from the step on the free side with that side's (well) acceleration, since
        // the dashpot makes the force jump at δ = 0 (ch2 §6, contact-end detection).
        if !in_contact && g < 0.0 {
            let f = g_prev / (g_prev - g);
            t_in = t - dt + f * dt;
            v_in = v_prev + f * dt * a_prev;
            contacts += 1;
            in_contact = true;
        } else if in_contact && g >= 0.0 {
            let f = g_prev / (g_prev - g);
            let t_out = t - dt + f * dt;
            let v_out = v - (1.0 - f) * dt * a;
            if contacts == 1 {
                t_c = Some(t_out - t_in);
                eps_c = Some(-v_out / v_in);
            }
            in_contact = false;
            // Bound when the relative energy cannot climb out of the (cut) well.
            let e_rel =
                0.5 * 0.5 * v * v + st.kernel().energy(&world.particles, &world.domain).cohesive;
            bound = e_rel < 0.0;
        }
        if in_contact && t - t_in > t_limit {
            sticking = Some(if contacts == 1 {
                Sticking::Contact
            } else {
                Sticking::Kinematic
            });
            break;
        }
        if !in_contact && contacts > 0 && g > x_cut && v > 0.0 {
            eps_eff = v;
            break;
        }
        if contacts >= spec.max_contacts && bound {
            sticking = Some(Sticking::Kinematic);
            break;
        }
        g_prev = g;
        v_prev = v;
        a_prev = a;
    }
    if sticking.is_none() && eps_eff == 0.0 && bound {
        sticking = Some(Sticking::Kinematic);
    }
    Ok(CollisionReport {
        dt,
        steps_per_contact: spc,
        limited_by,
        t_c,
        eps_c,
        eps_eff,
        contacts,
        sticking,
        well_energy_error: e_err,
        steps,
        exact,
    })
}
