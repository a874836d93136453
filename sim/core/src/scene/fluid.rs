//! `[effects.fluid]`: the two-way coupled fluid of gas-solid scenes (ch8-9 §3), resolved once:
//! grid, density, viscosity (given, or from Re_T or the mean-slip Re), closure, the fluid step
//! from its CFL and coupling limits, the optional mean-slip drive, and the ch8-9 §7 validity
//! checks; adds the rows of `run/start` (ρ_f, ν, Re_T0, τ_p, Δx/D, fluid Δt, the mean-field A*
//! and B* of ch8 §4.1).

use super::build::ResolvedTable;
use super::Scene;
use super::SceneError;
use crate::effects::Resolved;
use crate::fluid::coupled::SelfMobility;
use crate::fluid::drag::{mean_field, Closure};
use crate::fluid::effect::{FluidEffect, FractionSource, SlipDrive};
use crate::fluid::self_field::SelfField;
use crate::fluid::spectral::SpectralFluid;
use crate::state::Vec3;
use crate::step::World;
use std::f64::consts::PI;

/// The keys of `[effects.fluid]` (the `model` key removed).
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FluidSpec {
    /// Grid cells per axis: a power of two in [8, 256].
    cells: usize,
    /// Fluid density ρ_f [kg/m³] > 0 (or `density_ratio`).
    density: Option<f64>,
    /// Solid-to-fluid density ratio ρ_s/ρ_f > 0 (or `density`).
    density_ratio: Option<f64>,
    /// Kinematic viscosity ν [m²/s] > 0 (or `re_t`, or `drive_re` with `drive_slip`).
    viscosity: Option<f64>,
    /// Thermal Reynolds number Re_T = √T0 D/ν > 0 (needs T0 > 0).
    re_t: Option<f64>,
    /// Drag closure: stokes, wen_yu, beetstra, tenneti or koch_sangani (default tenneti).
    closure: Option<Closure>,
    /// Undisturbed-velocity correction of the point particle: true (steady), false, or
    /// "unsteady" (default: steady where c M < 0.5).
    correction: Option<toml::Value>,
    /// Width Δ [m] of the Gaussian filter between fluid and particles, G(k) = exp(−k²Δ²/24),
    /// in (0, L/2] (default none: the drag sees the grid velocity at the particle).
    filter_width: Option<f64>,
    /// Solid fraction the closure sees: mean (default) or local.
    fraction: Option<FractionSource>,
    /// The fluid takes the particles' drag reaction (default true). false holds the fluid at
    /// rest: the mean field's drag against a quiescent fluid (ch8 §4.1), a reference only.
    two_way: Option<bool>,
    /// Courant number of the fluid step against the largest expected speed, in (0, 1]
    /// (default 0.2).
    cfl: Option<f64>,
    /// Fluid step against the slip relaxation time of the coupled mean modes, in (0, 1]
    /// (default 0.1).
    coupling: Option<f64>,
    /// Target mean-slip Reynolds number Re_m = (1 − φ)|W|D/ν of a pressure-driven flow (> 0).
    drive_re: Option<f64>,
    /// Mean slip |W*| [m/s] > 0 of the drive (with `drive_re` it sets ν instead).
    drive_slip: Option<f64>,
    /// Axis of the drive: x, y or z (default x).
    drive_axis: Option<String>,
    /// Relaxation time of the slip toward its target, in fluid steps ≥ 1 (default 20).
    drive_relax_steps: Option<f64>,
    /// Fluid frames every this many particle frames, ≥ 1 (default 1).
    publish_every: Option<u64>,
}

/// Which undisturbed-velocity correction a scene asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Correction {
    Steady,
    Unsteady,
    Off,
}

/// What the fluid needs of the resolved particle step.
#[derive(Debug, Clone, Copy)]
pub(super) struct ParticleStep {
    /// Particle time step [s].
    pub dt: f64,
    /// Largest expected speed [m/s].
    pub v_max: f64,
    /// Body acceleration of the particles, whose weight the fluid carries [m/s²].
    pub body: Option<Vec3>,
    /// Non-cohesive restitution (for the mean-field A*).
    pub restitution: f64,
}

/// The resolved fluid of a scene.
pub struct ResolvedFluid {
    /// The effect, ready for the stepper.
    pub effect: FluidEffect,
    /// Fluid frames every this many particle frames.
    pub publish_every: u64,
}

const S: &str = "effects.fluid";

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// The most the unsteady correction's per-particle modes may hold [bytes].
const UNSTEADY_MAX_BYTES: f64 = 8.0 * GIB;

impl Scene {
    /// Resolves `[effects.fluid]` for the built `world` and the resolved particle step, and adds
    /// its rows and warnings to `table`.
    pub(super) fn resolve_fluid(
        &self,
        raw: &toml::Table,
        world: &World,
        step: &ParticleStep,
        table: &mut ResolvedTable,
    ) -> Result<ResolvedFluid, SceneError> {
        let ParticleStep {
            dt,
            v_max,
            body,
            restitution: eps,
        } = *step;
        let spec: FluidSpec = raw
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| self.err(S, None, e.message().to_string()))?;
        let d = &world.domain;
        let l = d.lengths();
        if d.is_sheared() {
            return Err(self.err(
                S,
                None,
                "a fluid cannot be combined with [shear] (the spectral grid is not sheared)",
            ));
        }
        if (l.x - l.y).abs() > 1e-12 * l.x || (l.x - l.z).abs() > 1e-12 * l.x {
            return Err(self.err(
                "domain",
                Some("box"),
                "a fluid needs a cubic box (the spectral grid has one side); allowed: equal sides",
            ));
        }
        let n = spec.cells;
        if !(8..=256).contains(&n) || !n.is_power_of_two() {
            return Err(self.err(
                S,
                Some("cells"),
                format!("{n} is out of range; allowed: a power of two in [8, 256]"),
            ));
        }
        let p = &world.particles;
        let diam = 2.0 * p.radius[0];
        let rho_s = p.mass[0] / (PI / 6.0 * diam.powi(3));
        let m_p: f64 = p.mass.iter().sum();
        let phi = p
            .radius
            .iter()
            .map(|r| 4.0 / 3.0 * PI * r.powi(3))
            .sum::<f64>()
            / d.volume();
        let rho_f = match (spec.density, spec.density_ratio) {
            (Some(r), None) => self.positive(S, "density", r)?,
            (None, Some(q)) => rho_s / self.positive(S, "density_ratio", q)?,
            _ => return Err(self.err(S, None, "give exactly one of density or density_ratio")),
        };
        let t0 = p.temperature();
        let drive_re = spec
            .drive_re
            .map(|r| self.positive(S, "drive_re", r))
            .transpose()?;
        let nu = match (spec.viscosity, spec.re_t, drive_re.zip(spec.drive_slip)) {
            (Some(v), None, None) => self.positive(S, "viscosity", v)?,
            (None, Some(re), None) => {
                if t0 <= 0.0 {
                    return Err(self.err(
                        S,
                        Some("re_t"),
                        "Re_T needs initial.temperature > 0; give viscosity instead",
                    ));
                }
                t0.sqrt() * diam / self.positive(S, "re_t", re)?
            }
            (None, None, Some((re, w))) => {
                (1.0 - phi) * self.positive(S, "drive_slip", w)? * diam / re
            }
            _ => {
                return Err(self.err(
                    S,
                    None,
                    "give exactly one of viscosity, re_t, or drive_re with drive_slip",
                ))
            }
        };
        let mu = rho_f * nu;
        let closure = spec.closure.unwrap_or(Closure::Tenneti);
        let h = l.x / n as f64;
        let drive = match drive_re {
            None => {
                if spec.drive_slip.is_some() || spec.drive_axis.is_some() {
                    return Err(self.err(S, Some("drive_re"), "the drive keys need drive_re"));
                }
                None
            }
            Some(re) => {
                let axis = match spec.drive_axis.as_deref().unwrap_or("x") {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(self.err(
                            S,
                            Some("drive_axis"),
                            format!("'{other}' is out of range; allowed: x, y, z"),
                        ))
                    }
                };
                Some((axis, re * nu / ((1.0 - phi) * diam)))
            }
        };
        // Fluid step: CFL on the largest speed, and the coupling limit on the relaxation rate
        // of the slip between the phases, r = β N (1/M_p + 1/M_f) (ch8-9 §7).
        let slip = drive.map_or(0.0, |(_, w)| w);
        let speed = v_max.max(2.0 * slip).max(1e-300);
        let re_m = (1.0 - phi) * slip * diam / nu;
        let beta = 3.0 * PI * mu * diam * (1.0 - phi) * closure.f(re_m, phi);
        let m_f = rho_f * l.x.powi(3);
        let rate = beta * p.len() as f64 * (1.0 / m_p + 1.0 / m_f);
        let cfl = self.fraction_key("cfl", spec.cfl, 0.2)?;
        let coupling = self.fraction_key("coupling", spec.coupling, 0.1)?;
        // The particle step resolves the drag of one particle (explicit, ch8-9 §7).
        let drag_rate = beta / p.mass[0];
        if drag_rate * dt > 0.1 {
            return Err(self.err(
                S,
                None,
                format!(
                    "the particle drag relaxes in {:.3e} s, under 10 particle steps of {dt:.3e} s; allowed: a lighter fluid (density), a lower viscosity or a smaller [time] dt",
                    1.0 / drag_rate
                ),
            ));
        }
        // Checked here, with the other keys, before the grid is built; the drive's time is
        // set once the fluid step is known.
        let relax_steps = match spec.drive_relax_steps {
            None => 20.0,
            Some(v) if v >= 1.0 && v.is_finite() => v,
            Some(v) => {
                return Err(self.err(
                    S,
                    Some("drive_relax_steps"),
                    format!("{v} is out of range; allowed: >= 1"),
                ))
            }
        };
        let publish_every = spec.publish_every.unwrap_or(1);
        if publish_every == 0 {
            return Err(self.err(S, Some("publish_every"), "0 is out of range; allowed: >= 1"));
        }
        // The undisturbed-velocity correction holds while the particle's own disturbance at its
        // position is small, c M << 1 (d well below a cell, ch8-9 §3); by default it is on
        // only there.
        let mobility = SelfMobility::new(n, l.x, rho_f, nu);
        let c_m = beta * mobility.peak();
        let filter = match spec.filter_width {
            None => None,
            Some(w) if w > 0.0 && w <= 0.5 * l.x => Some(w),
            Some(w) => {
                return Err(self.err(
                    S,
                    Some("filter_width"),
                    format!(
                        "{w} is out of range; allowed: 0 < filter_width <= L/2 = {}",
                        0.5 * l.x
                    ),
                ))
            }
        };
        let two_way = spec.two_way.unwrap_or(true);
        // `correction = true | false | "steady" | "unsteady" | "off"`.
        let asked = match &spec.correction {
            None => None,
            Some(toml::Value::Boolean(true)) => Some(Correction::Steady),
            Some(toml::Value::Boolean(false)) => Some(Correction::Off),
            Some(toml::Value::String(v)) if v == "steady" => Some(Correction::Steady),
            Some(toml::Value::String(v)) if v == "unsteady" => Some(Correction::Unsteady),
            Some(toml::Value::String(v)) if v == "off" => Some(Correction::Off),
            Some(other) => {
                return Err(self.err(
                    S,
                    Some("correction"),
                    format!("{other} is out of range; allowed: true, false, \"steady\", \"unsteady\", \"off\""),
                ))
            }
        };
        let correction = match asked {
            // A fluid at rest holds no disturbance of the particle's own to take out.
            Some(Correction::Steady | Correction::Unsteady) if !two_way => {
                return Err(self.err(
                    S,
                    Some("correction"),
                    "a fluid held at rest (two_way = false) has no self-induced velocity to correct; allowed: correction = false with two_way = false",
                ))
            }
            _ if !two_way => Correction::Off,
            // The steady correction's self-mobility is that of the unfiltered trilinear kernel;
            // the unsteady one tracks the filtered modes too.
            Some(Correction::Steady) if filter.is_some() => {
                return Err(self.err(
                    S,
                    Some("correction"),
                    "the steady undisturbed-velocity correction assumes the unfiltered coupling; allowed: correction = \"unsteady\" or false with filter_width",
                ))
            }
            None if filter.is_some() => Correction::Off,
            Some(Correction::Steady) if c_m > 0.5 => {
                return Err(self.err(
                    S,
                    Some("correction"),
                    format!(
                        "the steady undisturbed-velocity correction needs c M < 0.5 (particles well below a cell); here c M = {c_m:.3}; allowed: correction = \"unsteady\" or false, or fewer cells"
                    ),
                ))
            }
            Some(c) => c,
            None if c_m > 0.5 => {
                table.warnings.push(format!(
                    "undisturbed-velocity correction off: c M = {c_m:.3} > 0.5 (particles are not well below a cell, dx = {:.2} D); the drag sees the fluid velocity the particles themselves disturb (ch8-9 §3); correction = \"unsteady\" takes it out",
                    h / diam
                ));
                Correction::Off
            }
            None => Correction::Steady,
        };
        let mobility = (correction == Correction::Steady).then_some(mobility);
        let mut unsteady_bytes = 0.0;
        if correction == Correction::Unsteady {
            // Refuse what this machine class cannot hold, before the grid is built.
            let modes = SelfField::modes_on(n);
            let bytes = (p.len() * modes * SelfField::BYTES_PER_MODE) as f64;
            if bytes > UNSTEADY_MAX_BYTES {
                let gib = bytes / GIB;
                let most = UNSTEADY_MAX_BYTES / GIB;
                return Err(self.err(
                    S,
                    Some("correction"),
                    format!(
                        "the unsteady correction would hold {gib:.1} GiB ({} particles x {modes} modes x {} B); allowed: at most {most:.0} GiB, so fewer cells or particles, or correction = false",
                        p.len(),
                        SelfField::BYTES_PER_MODE
                    ),
                ));
            }
            unsteady_bytes = bytes;
        }
        let z = vec![0.0; n * n * n];
        let mut fluid = SpectralFluid::new(n, l.x, nu, [z.clone(), z.clone(), z]);
        if let Some(w) = filter {
            fluid.set_filter(w);
        }
        // Fluid step: CFL on the largest speed, the coupling limit on the relaxation rate of the
        // slip between the phases, r = β N (1/M_p + 1/M_f) (ch8-9 §7), and, where the drag sees
        // the particle's own disturbance (no unsteady correction), its feedback on itself:
        // β Δt κ/(3 ρ_f Δx³) per fluid step (`SpectralFluid::self_coupling`), held at 1/2
        // (a sphere whose gain passes 1 has its drag grow step by step, ch8-9 §7).
        let mut dt_f = (cfl * h / speed).min(coupling / rate);
        let self_rate = if two_way && correction != Correction::Unsteady {
            beta * fluid.self_coupling() / (3.0 * rho_f * h * h * h)
        } else {
            0.0
        };
        if self_rate > 0.0 {
            dt_f = dt_f.min(0.5 / self_rate);
        }
        let substeps = ((dt_f / dt).floor() as u64).max(1);
        let dt_fluid = substeps as f64 * dt;
        if self_rate * dt_fluid > 0.5 {
            return Err(self.err(
                S,
                Some("correction"),
                format!(
                    "the drag feeds back on the particle's own disturbance of the fluid by {:.2} per fluid step of {dt_fluid:.3e} s (the particle step), above 0.5: the coupling would diverge; allowed: correction = \"unsteady\", a smaller [time] dt, fewer cells or a denser fluid",
                    self_rate * dt_fluid
                ),
            ));
        }
        let drive = drive.map(|(axis, w)| SlipDrive {
            axis,
            slip: w,
            relax: relax_steps * dt_fluid,
        });
        if !two_way && drive.is_some() {
            return Err(self.err(
                S,
                Some("two_way"),
                "a mean-slip drive needs the fluid to take the reaction; allowed: two_way = true with drive_re",
            ));
        }
        let mut effect = FluidEffect::new(
            fluid,
            rho_f,
            closure,
            mobility,
            spec.fraction.unwrap_or_default(),
            substeps,
            drive,
            body,
        );
        if correction == Correction::Unsteady {
            table.rows.push(Resolved::new(
                "correction_memory",
                unsteady_bytes,
                "B",
                "ch8-9 §3",
            ));
            effect.set_unsteady_correction(p.len());
        }
        if !two_way {
            effect.set_one_way();
            table.warnings.push(
                "two_way = false: the fluid takes no reaction and stays at rest (the mean field's assumption, ch8 §4.1); a reference run, momentum is not conserved".to_string(),
            );
        }
        let tau_p = rho_s * diam * diam / (18.0 * mu);
        let mut rows = vec![
            Resolved::new("rho_f", rho_f, "kg/m3", "ch8-9 §1.2"),
            Resolved::new("density_ratio", rho_s / rho_f, "-", "ch8-9 §1.2"),
            Resolved::new("nu", nu, "m2/s", "ch8-9 §1.2"),
            Resolved::new("fluid_cells", n as f64, "-", "ch8-9 §7"),
            Resolved::new("dx/D", h / diam, "-", "ch8-9 §7"),
            Resolved::new("tau_p", tau_p, "s", "ch8-9 §1.2"),
            Resolved::new("dt_fluid", dt_fluid, "s", "ch8-9 §7"),
            Resolved::new("fluid_substeps", substeps as f64, "-", "ch8-9 §7"),
            Resolved::new("F_drag", closure.f(re_m, phi), "-", "ch8-9 §3.2"),
            Resolved::new("c_M", c_m, "-", "ch8-9 §3"),
            Resolved::new(
                "filter_width/D",
                filter.map_or(0.0, |w| w / diam),
                "-",
                "ch8-9 §7",
            ),
            // 0 off, 1 steady, 2 unsteady.
            Resolved::new(
                "correction",
                match correction {
                    Correction::Off => 0.0,
                    Correction::Steady => 1.0,
                    Correction::Unsteady => 2.0,
                },
                "-",
                "ch8-9 §3",
            ),
            Resolved::new("two_way", f64::from(u8::from(two_way)), "-", "ch8-9 §3"),
        ];
        if t0 > 0.0 {
            let re_t0 = t0.sqrt() * diam / nu;
            let (a, b) = mean_field(phi, eps, rho_s / rho_f, re_t0);
            rows.extend([
                Resolved::new("Re_T0", re_t0, "-", "ch8-9 §1.2"),
                Resolved::new("tau_p*", tau_p * t0.sqrt() / diam, "-", "ch8-9 §1.2"),
                Resolved::new("A*", a, "-", "ch8 §4.1"),
                Resolved::new("B*", b, "-", "ch8 §4.1"),
            ]);
        }
        if let Some(dr) = drive {
            rows.extend([
                Resolved::new("Re_slip", re_m, "-", "ch8-9 §1.4"),
                Resolved::new("W_slip", dr.slip, "m/s", "ch8-9 §1.4"),
                Resolved::new("drive_axis", dr.axis as f64, "-", "ch8-9 §1.4"),
                Resolved::new("tau_p_W/D", tau_p * dr.slip / diam, "-", "ch8-9 §1.4"),
            ]);
        }
        table.rows.extend(rows);
        // 1 % slack: a box sized from the particle count is rarely an exact multiple of D.
        if h < 1.5 * diam * 0.99 {
            table.warnings.push(format!(
                "fluid cell dx = {:.3} D is below 1.5 D: the point-particle (Euler-Lagrange) model assumes particles well below a cell (ch8-9 §7)",
                h / diam
            ));
        }
        if closure == Closure::Tenneti && !(0.1..=0.5).contains(&phi) {
            table.warnings.push(format!(
                "phi = {phi:.3} is outside the 0.1-0.5 range the Tenneti closure was fitted on (ch8-9 §3.2)"
            ));
        }
        if closure == Closure::KochSangani && drive.is_some() {
            table.warnings.push(
                "the koch_sangani closure is the dissipation of velocity fluctuations about a fluid at rest (ch8 §4.1); with a mean slip (drive_re) it is outside its range, use tenneti or beetstra (ch8-9 §3.2)".to_string(),
            );
        }
        if re_m > 300.0 {
            table.warnings.push(format!(
                "mean-slip Re = {re_m:.1} is above 300, beyond the closures' fits (ch8-9 §3.2)"
            ));
        }
        Ok(ResolvedFluid {
            effect,
            publish_every,
        })
    }

    fn fraction_key(&self, key: &str, v: Option<f64>, default: f64) -> Result<f64, SceneError> {
        let v = v.unwrap_or(default);
        if v > 0.0 && v <= 1.0 {
            Ok(v)
        } else {
            Err(self.err(
                S,
                Some(key),
                format!("{v} is out of range; allowed: (0, 1]"),
            ))
        }
    }
}
