//! `gas_solid`: the particle phase of a gas-solid run (ch8-9 §4): the granular temperature
//! T = ⟨u′·u′⟩/3 (mean removed) against the mean-field ODE of ch8 eqs. 8.1–8.2 with the run's
//! A* and B*, its split along and across the drive axis (x without a drive), and the mean slip W = ⟨v⟩ − ⟨u⟩ with
//! the global drag in the closures' normalisation F = −ΣF_d·Ŵ/(N 3πμD(1 − φ)|W|) (ch8-9 §3.2);
//! with a drive, a plateau flag on F (the window's drift within its noise, after the MSER end of the
//! start-up transient, as `temperature` detects steady
//! shear) so time averages start only after the drag has settled (ch8-9 §5.4).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::fluid::drag::mean_field_temperature;
use grains_core::stats::steady_now;
use grains_core::Vec3;

/// The gas-solid analyzer.
pub struct GasSolid {
    window: usize,
    d: f64,
    nu: f64,
    mu: f64,
    phi: f64,
    axis: Option<usize>,
    ab: Option<(f64, f64)>,
    t0: Option<f64>,
    /// The finite global drag of every frame so far.
    series: Vec<f64>,
    plateau_since: Option<f64>,
    sum: f64,
    count: u64,
    last: Option<(f64, f64, f64, f64, f64)>,
}

impl GasSolid {
    /// A new analyzer with a plateau window of `window` frames (≥ 5).
    pub fn new(window: usize) -> Result<Self, AnalyzerError> {
        if window < 5 {
            return Err(AnalyzerError::Option {
                analyzer: "gas_solid",
                option: "steady-window",
                value: window as f64,
                allowed: ">= 5 frames".into(),
            });
        }
        Ok(Self {
            window,
            d: 1.0,
            nu: 1.0,
            mu: 0.0,
            phi: 0.0,
            axis: None,
            ab: None,
            t0: None,
            series: Vec::new(),
            plateau_since: None,
            sum: 0.0,
            count: 0,
            last: None,
        })
    }
}

/// Mean velocity and the temperature tensor's diagonal of equal-mass particles.
fn moments(vel: &[Vec3]) -> (Vec3, Vec3) {
    let n = vel.len().max(1) as f64;
    let mean = vel.iter().sum::<Vec3>() / n;
    let var = vel
        .iter()
        .map(|v| (v - mean).component_mul(&(v - mean)))
        .sum::<Vec3>()
        / n;
    (mean, var)
}

impl Analyzer for GasSolid {
    fn name(&self) -> &'static str {
        "gas_solid"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        self.d = run.diameter();
        self.nu = run.require("gas_solid", "nu")?;
        self.mu = run.require("gas_solid", "rho_f")? * self.nu;
        self.phi = run.require("gas_solid", "phi")?;
        self.axis = run.param("drive_axis").map(|a| a as usize);
        self.ab = run.param("A*").zip(run.param("B*"));
        self.t0 = None;
        self.series.clear();
        self.plateau_since = None;
        self.sum = 0.0;
        self.count = 0;
        self.last = None;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let h = f.hydro.ok_or_else(|| AnalyzerError::Frame {
            analyzer: "gas_solid",
            message: "the frame carries no fluid (fluid.* metadata): is this a gas-solid run?"
                .into(),
        })?;
        let (mean, var) = moments(&f.vel);
        let t = (var.x + var.y + var.z) / 3.0;
        let t0 = *self.t0.get_or_insert(t);
        let time = ctx.header.time;
        // ch8 eq. 8.2 in t* = t√T0/D.
        let t_star = if t0 > 0.0 {
            time * t0.sqrt() / self.d
        } else {
            f64::NAN
        };
        let ode = match self.ab {
            Some((a, b)) if t0 > 0.0 => mean_field_temperature(a, b, t_star),
            _ => f64::NAN,
        };
        let u = Vec3::from(h.mean_u);
        let w = mean - u;
        // Along the drive axis (x without a drive, where the split only checks isotropy).
        let dir = Vec3::ith(self.axis.unwrap_or(0).min(2), 1.0);
        let w_par = w.dot(&dir);
        let t_par = dir.component_mul(&dir).dot(&var);
        let t_perp = (3.0 * t - t_par) / 2.0;
        let n = f.vel.len() as f64;
        let drag = Vec3::from(h.drag);
        let scale = n * 3.0 * std::f64::consts::PI * self.mu * self.d * (1.0 - self.phi);
        // The global drag means something only where a drive holds a mean slip.
        let f_norm = if self.axis.is_some() && w_par.abs() > 0.0 {
            -drag.dot(&dir) / (scale * w_par)
        } else {
            f64::NAN
        };
        let re_slip = (1.0 - self.phi) * w_par.abs() * self.d / self.nu;
        if f_norm.is_finite() {
            self.series.push(f_norm);
        }
        if self.plateau_since.is_none() && steady_now(&self.series, self.window) {
            self.plateau_since = Some(time);
        }
        let plateau = self.plateau_since.is_some();
        if plateau && f_norm.is_finite() {
            self.sum += f_norm;
            self.count += 1;
        }
        self.last = Some((t_star, t, t0, ode, w_par));
        let out = Table::new()
            .f64("time", vec![time])
            .f64("t_star", vec![t_star])
            .f64("T", vec![t])
            .f64("T_over_T0", vec![t / t0])
            .f64("T_ode_over_T0", vec![ode])
            .f64("T_par", vec![t_par])
            .f64("T_perp", vec![t_perp])
            .f64("slip", vec![w_par])
            .f64("slip_perp", vec![(w - dir * w_par).norm()])
            .f64("Re_slip", vec![re_slip])
            .f64("mean_u", vec![u.dot(&dir)])
            .f64("drag_F", vec![f_norm])
            .flag("plateau", vec![plateau])
            .f64(
                "drag_F_plateau_mean",
                vec![if self.count > 0 {
                    self.sum / self.count as f64
                } else {
                    f64::NAN
                }],
            )
            .output("gas_solid", ctx.header)?;
        Ok(vec![out])
    }

    fn summary(&self) -> Option<String> {
        let mut s = match self.last {
            Some((ts, t, t0, ode, _)) if ode.is_finite() => format!(
                "t* = {ts:.3}: T/T0 = {:.5}, mean-field ODE (ch8 eq. 8.2) {ode:.5}, ratio {:.4}",
                t / t0,
                t / t0 / ode
            ),
            // A run from rest (SGSF): the temperature against the slip.
            Some((_, t, _, _, w)) if w != 0.0 => {
                format!("T = {t:.5e}, sqrt(T)/|W| = {:.5}", t.sqrt() / w.abs())
            }
            Some((_, t, _, _, _)) => format!("T = {t:.5e}"),
            None => "no frames".into(),
        };
        if let Some(t) = self.plateau_since {
            s += &format!(
                "; drag plateau from t = {t:.4}: <F> = {:.4} over {} frames",
                self.sum / self.count.max(1) as f64,
                self.count
            );
        }
        Some(s)
    }
}
