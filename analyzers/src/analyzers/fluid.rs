//! `fluid`: the fluid's energy and the energy exchanged between the phases in a gas-solid run
//! (ch8-9 §0.2 A13, needed to close the energy budget of an Euler-Lagrange model), from the
//! step's fluid counters that travel with each frame (`fluid.*` metadata): fluid kinetic energy
//! E_f, particle energy E_p (translation + rotation + the pair laws' potential), and over the interval since the
//! previous frame the rates of viscous dissipation, drag work on the particles and on the fluid,
//! their sum (−: the slip dissipation of the interphase drag), the drive's power on both phases,
//! the collisional dissipation (dashpots and friction, from the step's energy counters when the
//! frame carries them; 0 otherwise), and the budget residual
//! d(E_p + E_f)/dt − (drive − viscous − slip − collisional), the integration error.

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::state::sphere_inertia;
use grains_stream::schema::frame_hydro::FrameHydro;

/// The fluid analyzer.
#[derive(Default)]
pub struct Fluid {
    last: Option<(f64, f64, FrameHydro, Option<f64>)>,
    worst: f64,
    scale: f64,
}

impl Fluid {
    /// A new analyzer.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Analyzer for Fluid {
    fn name(&self) -> &'static str {
        "fluid"
    }

    fn start(&mut self, _run: &RunInfo) -> Result<(), AnalyzerError> {
        *self = Self::default();
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let h = f.hydro.ok_or_else(|| AnalyzerError::Frame {
            analyzer: "fluid",
            message: "the frame carries no fluid (fluid.* metadata): is this a gas-solid run?"
                .into(),
        })?;
        // Particle energy: kinetic plus what the contacts and cohesion hold.
        let e_p = kinetic(ctx) + h.pair_energy;
        let time = ctx.header.time;
        let nan = f64::NAN;
        let (mut visc, mut on_p, mut on_f, mut drive, mut resid) = (nan, nan, nan, nan, nan);
        // Collisional dissipation (dashpots, friction) from the step's counters when the frame
        // carries them (on by default in gas-solid scenes).
        let lost = f.stress.map(|s| s.energy.dashpot + s.energy.friction);
        let mut coll = nan;
        if let Some((t1, e1, h1, lost1)) = self.last {
            let dt = time - t1;
            if dt > 0.0 {
                visc = (h.viscous - h1.viscous) / dt;
                on_p = (h.drag_on_particles - h1.drag_on_particles) / dt;
                on_f = (h.drag_on_fluid - h1.drag_on_fluid) / dt;
                drive = (h.drive_on_particles + h.drive_on_fluid
                    - h1.drive_on_particles
                    - h1.drive_on_fluid)
                    / dt;
                let de = (e_p + h.energy - e1 - h1.energy) / dt;
                coll = match (lost, lost1) {
                    (Some(a), Some(b)) => (a - b) / dt,
                    _ => 0.0,
                };
                resid = de - (drive - visc + on_p + on_f - coll);
                self.scale = self.scale.max(visc.abs()).max((on_p + on_f).abs());
                self.worst = self.worst.max(resid.abs());
            }
        }
        self.last = Some((time, e_p, h, lost));
        let out = Table::new()
            .f64("time", vec![time])
            .f64("E_fluid", vec![h.energy])
            .f64("E_particles", vec![e_p])
            .f64("mean_u_x", vec![h.mean_u[0]])
            .f64("mean_u_y", vec![h.mean_u[1]])
            .f64("mean_u_z", vec![h.mean_u[2]])
            .f64("dissipation", vec![visc])
            .f64("drag_power_particles", vec![on_p])
            .f64("drag_power_fluid", vec![on_f])
            .f64("slip_dissipation", vec![-(on_p + on_f)])
            .f64("drive_power", vec![drive])
            .f64("collisional_dissipation", vec![coll])
            .f64("budget_residual", vec![resid])
            .output("fluid", ctx.header)?;
        Ok(vec![out])
    }

    fn summary(&self) -> Option<String> {
        Some(format!(
            "energy budget: largest |residual| {:.3e} W against the largest exchange rate {:.3e} W",
            self.worst, self.scale
        ))
    }
}

/// Kinetic energy of the frame's particles, ½ Σ m v² + rotation: the frame has no masses, so
/// m = 2 m_r (the run's reference pair) scaled by (r/r_0)³ (one density).
fn kinetic(ctx: &FrameCtx<'_>) -> f64 {
    let f = ctx.frame;
    let m0 = ctx.run.param("m_r").map_or(1.0, |m| 2.0 * m);
    let r0 = f.radius.first().copied().unwrap_or(1.0);
    f.vel
        .iter()
        .zip(&f.omega)
        .zip(&f.radius)
        .map(|((v, w), r)| {
            let m = m0 * (r / r0).powi(3);
            0.5 * m * v.norm_squared() + 0.5 * sphere_inertia(m, *r) * w.norm_squared()
        })
        .sum()
}
