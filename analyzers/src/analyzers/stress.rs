//! `stress`: the step's stress tensor split by kind (kinetic, normal contact, tangential,
//! cohesion in contact and across a gap), the pressure, the shear stress τ = −P_xy, the stress
//! ratio µ = τ/P, the inertial number, the energetic scaling σ* and the energy budget of the
//! sheared flow (ch4 §2.1, §2.2, §1.5). Reads only what the step published (`[output] stress`):
//! forces are never re-derived from positions.
//!
//! Output `analysis/stress`, one row per frame: P, tau, mu (NaN when P ≤ 0: ch4 §6 "do not
//! average µ across a sign change"), N1 = P_xx − P_yy, N2 = P_yy − P_zz, the xy component and the
//! pressure of each part, I = γ̇ D sqrt(ρ/P), sigma* = τ D³/Φ_vdW (cohesive runs), tau_bagnold
//! and P_bagnold = τ/(ρD²γ̇²) and P/(ρD²γ̇²), the viscous heating rate τ γ̇ V, the dissipation
//! rate between this frame and the last (dashpot + friction counters), the shear-work rate from
//! the boundary counter, and the cumulative counters. The budget of the peculiar energy
//! (ch4 §1.5): `budget_residual` = ΔH − ΔD − Δ(K' + U_elastic + U_cohesive) since the first
//! frame, with H the viscous heating ∫ τ_yx γ̇ V dt the step integrates and D the dashpot and
//! frictional dissipation (integration error only), and `mean_flow_work` = ΔW − ΔH, the part of
//! the boundary work that went into the energy of the mean flow and its correlation with the
//! fluctuations (bounded: W − D over a window differs from ΔK' + ΔU by it). From the stress
//! impulse ∫ P_ab dt the step sums at every step: `P_interval`, `tau_interval` and
//! `mu_interval` (and `sigma_star_interval`, `tau_bagnold_interval`, `P_bagnold_interval`),
//! the time averages over every step since the last frame (the frames' own
//! values sample single states, whose stress in a stiff cohesive packing swings by up to tens
//! of times its mean), and the cumulative `P_impulse` and `tau_impulse`, whose differences over
//! a window give its exact time average.
//! With the contact list in the frames (`[output] forces`), also `analysis/stress/atom`: the
//! per-particle virial by kind ([`per_particle_virial`]).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::step::{StressParts, Tensor};
use grains_stream::schema::frame_stress::FrameEnergy;
use std::f64::consts::PI;

/// Scalars of one stress tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressScalars {
    /// Pressure tr(P)/3 [Pa], positive in compression.
    pub p: f64,
    /// Shear stress τ = −P_xy [Pa] (positive for u_x = γ̇ y).
    pub tau: f64,
    /// First normal stress difference P_xx − P_yy [Pa].
    pub n1: f64,
    /// Second normal stress difference P_yy − P_zz [Pa].
    pub n2: f64,
}

/// The scalars of a tensor (ch4 §2.1).
pub fn scalars(t: &Tensor) -> StressScalars {
    StressScalars {
        p: (t[0][0] + t[1][1] + t[2][2]) / 3.0,
        tau: -t[0][1],
        n1: t[0][0] - t[1][1],
        n2: t[1][1] - t[2][2],
    }
}

/// The stress analyzer.
pub struct Stress {
    rate: f64,
    volume: f64,
    diameter: f64,
    rho: f64,
    well: f64,
    last: Option<(f64, FrameEnergy, Tensor)>,
    first: Option<FrameEnergy>,
    summary: Option<String>,
}

impl Stress {
    /// A new analyzer.
    pub fn new() -> Self {
        Self {
            rate: 0.0,
            volume: 0.0,
            diameter: 1.0,
            rho: 0.0,
            well: 0.0,
            last: None,
            first: None,
            summary: None,
        }
    }
}

impl Default for Stress {
    fn default() -> Self {
        Self::new()
    }
}

fn parts(s: &StressParts) -> [(&'static str, &Tensor); 5] {
    [
        ("kinetic", &s.kinetic),
        ("normal", &s.normal),
        ("tangential", &s.tangential),
        ("cohesion_contact", &s.cohesion_contact),
        ("cohesion_gap", &s.cohesion_gap),
    ]
}

impl Analyzer for Stress {
    fn name(&self) -> &'static str {
        "stress"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        self.rate = run.domain.shear_rate();
        self.volume = run.domain.volume();
        self.diameter = run.diameter();
        let m_r = run.require("stress", "m_r")?;
        self.rho = 2.0 * m_r / (PI / 6.0 * self.diameter.powi(3));
        // Φ_vdW = Ha0 m_r v_f²/2 (ch2 §3; Ha0 is Ha_γ̇ with v_f = γ̇ D in sheared scenes).
        let ha = run.param("Ha0").unwrap_or(0.0);
        let v = run.param("v_f_ref").unwrap_or(0.0);
        self.well = ha * 0.5 * m_r * v * v;
        self.last = None;
        self.first = None;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let Some(fs) = ctx.frame.stress.as_ref() else {
            return Err(AnalyzerError::Frame {
                analyzer: "stress",
                message: "the frame carries no stress; run the scene with [output] stress = true"
                    .into(),
            });
        };
        let total = scalars(&fs.stress.total());
        let mu = if total.p > 0.0 {
            total.tau / total.p
        } else {
            f64::NAN
        };
        let inertial = if total.p > 0.0 {
            self.rate.abs() * self.diameter * (self.rho / total.p).sqrt()
        } else {
            f64::NAN
        };
        let scaled = |tau: f64| {
            if self.well > 0.0 {
                tau * self.diameter.powi(3) / self.well
            } else {
                f64::NAN
            }
        };
        let sigma_star = scaled(total.tau);
        // Bagnold's stress scale ρ D² γ̇² (ch4 App. H: the inertial regime's τ and P ∝ γ̇²).
        let bagnold = self.rho * (self.diameter * self.rate).powi(2);
        let e = fs.energy;
        let t = ctx.header.time;
        let impulse = scalars(&fs.impulse);
        let (diss_rate, work_rate, interval) = match self.last {
            Some((t0, e0, i0)) if t > t0 => {
                let i0 = scalars(&i0);
                (
                    (e.dashpot + e.friction - e0.dashpot - e0.friction) / (t - t0),
                    (e.shear_work - e0.shear_work) / (t - t0),
                    (
                        (impulse.p - i0.p) / (t - t0),
                        (impulse.tau - i0.tau) / (t - t0),
                    ),
                )
            }
            _ => (f64::NAN, f64::NAN, (f64::NAN, f64::NAN)),
        };
        self.last = Some((t, e, fs.impulse));
        // µ of the interval's mean stresses; NaN where the mean pressure is not positive.
        let mu_interval = if interval.0 > 0.0 {
            interval.1 / interval.0
        } else {
            f64::NAN
        };
        let e0 = *self.first.get_or_insert(e);
        let fluctuation = |e: &FrameEnergy| e.kinetic_peculiar + e.elastic + e.cohesive;
        let residual = (e.heating - e0.heating)
            - (e.dashpot - e0.dashpot)
            - (e.friction - e0.friction)
            - (fluctuation(&e) - fluctuation(&e0));
        let mean_flow = (e.shear_work - e0.shear_work) - (e.heating - e0.heating);
        let heating = total.tau * self.rate * self.volume;
        self.summary = Some(format!(
            "P = {:.4e}, tau = {:.4e}, mu = {mu:.4}, I = {inertial:.4}, heating {heating:.4e} vs dissipation {diss_rate:.4e} W",
            total.p, total.tau
        ));
        let mut table = Table::new()
            .f64("time", vec![t])
            .f64("strain", vec![t * self.rate])
            .f64("P", vec![total.p])
            .f64("tau", vec![total.tau])
            .f64("mu", vec![mu])
            .f64("N1", vec![total.n1])
            .f64("N2", vec![total.n2])
            .f64("I", vec![inertial])
            .f64("sigma_star", vec![sigma_star])
            .f64("tau_bagnold", vec![total.tau / bagnold])
            .f64("P_bagnold", vec![total.p / bagnold])
            .f64("P_interval", vec![interval.0])
            .f64("tau_interval", vec![interval.1])
            .f64("mu_interval", vec![mu_interval])
            .f64("sigma_star_interval", vec![scaled(interval.1)])
            .f64("tau_bagnold_interval", vec![interval.1 / bagnold])
            .f64("P_bagnold_interval", vec![interval.0 / bagnold])
            .f64("P_impulse", vec![impulse.p])
            .f64("tau_impulse", vec![impulse.tau]);
        for (name, part) in parts(&fs.stress) {
            let s = scalars(part);
            table = table
                .f64(&format!("P_{name}"), vec![s.p])
                .f64(&format!("tau_{name}"), vec![s.tau]);
        }
        let out = table
            .f64("heating_rate", vec![heating])
            .f64("dissipation_rate", vec![diss_rate])
            .f64("shear_work_rate", vec![work_rate])
            .f64("shear_work", vec![e.shear_work])
            .f64("dissipated_dashpot", vec![e.dashpot])
            .f64("dissipated_friction", vec![e.friction])
            .f64("viscous_heating", vec![e.heating])
            .f64("kinetic_peculiar", vec![e.kinetic_peculiar])
            .f64("elastic_energy", vec![e.elastic])
            .f64("cohesive_energy", vec![e.cohesive])
            .f64("tangential_energy", vec![e.tangential])
            .f64("budget_residual", vec![residual])
            .f64("mean_flow_work", vec![mean_flow])
            .output("stress", ctx.header)?;
        let mut outs = vec![out];
        if let Some(pairs) = ctx.frame.pairs.as_ref() {
            outs.push(per_particle_table(ctx, pairs)?);
        }
        Ok(outs)
    }

    fn summary(&self) -> Option<String> {
        self.summary.clone()
    }
}

/// Per-particle virial by kind, as LAMMPS `compute stress/atom` splits it: each pair gives half
/// of r ⊗ F to each of its particles, s_i = ½ Σ_j r_ij ⊗ F_ij [N m] (r = x_i − x_j at the frame's
/// images, F the force on i), so Σ_i s_i = V × the pair part of the published stress. From the
/// contact list the step published (frames with `[output] forces`); components xx yy zz xy xz yz.
pub fn per_particle_virial(
    pos: &[grains_core::Vec3],
    pairs: &[grains_core::step::PairForce],
    domain: &grains_core::domain::PeriodicBox,
) -> [Vec<[f64; 6]>; 3] {
    let n = pos.len();
    let mut s = [vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n]];
    const AB: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    for p in pairs {
        let (i, j) = (p.i as usize, p.j as usize);
        let r = domain.min_image(pos[i] - pos[j]);
        for (kind, f) in [p.normal, p.tangential, p.cohesion].iter().enumerate() {
            for (c, &(a, b)) in AB.iter().enumerate() {
                let h = 0.5 * r[a] * f[b];
                s[kind][i][c] += h;
                s[kind][j][c] += h;
            }
        }
    }
    s
}

fn per_particle_table(
    ctx: &FrameCtx<'_>,
    pairs: &[grains_core::step::PairForce],
) -> Result<Output, AnalyzerError> {
    let s = per_particle_virial(&ctx.frame.pos, pairs, &ctx.domain());
    let mut t = Table::new().u64("id", ctx.frame.id.clone());
    for (kind, name) in ["normal", "tangential", "cohesion"].iter().enumerate() {
        for (c, comp) in ["xx", "yy", "zz", "xy", "xz", "yz"].iter().enumerate() {
            t = t.f64(
                &format!("{name}_{comp}"),
                s[kind].iter().map(|v| v[c]).collect(),
            );
        }
    }
    t.output("stress/atom", ctx.header)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars_of_a_simple_shear_stress() {
        // Isotropic pressure 2 plus a shear stress 0.5 (P_xy = −0.5 for u_x = γ̇ y).
        let t = [[2.0, -0.5, 0.0], [-0.5, 2.0, 0.0], [0.0, 0.0, 2.0]];
        let s = scalars(&t);
        assert_eq!((s.p, s.tau, s.n1, s.n2), (2.0, 0.5, 0.0, 0.0));
    }
}
