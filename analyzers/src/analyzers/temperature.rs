//! `temperature`: the granular temperature of a sheared flow from the peculiar velocity
//! v' = v − γ̇ (y − L_y/2) x̂ (ch4 §2.3), its components (velocity anisotropy T_xx, T_yy, T_zz,
//! T_xy), T/(γ̇D)², Ha_T = Ha_γ̇ (γ̇D)²/T (ch4 §1.3), and a steady-state flag.
//!
//! Steady state: over the last `window` frames, the least-squares drift and curvature of T
//! across the window are each within twice their standard error (the window's drift is within
//! its noise, and no transient rises and falls inside it), and the whole window lies after the
//! initial transient that the marginal standard error rule (MSER-5, White 1997) finds in the
//! series so far. The window test alone is fooled by a start-up burst inside the window (its
//! scatter hides the decay that follows); MSER weighs the whole history. From the first
//! steady frame on, the running mean of T/(γ̇D)² is reported, so averages start only when the
//! flow is steady; offline averages start at the MSER truncation of the whole series
//! (`grains_core::stats`). Without shear the scales are NaN and T is the plain fluctuation temperature.

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::domain::PeriodicBox;
use grains_core::stats::steady_now;
use grains_core::Vec3;

/// Temperature tensor (1/N) Σ v'_a v'_b with the peculiar velocities [m²/s²], equal masses.
pub fn temperature_tensor(pos: &[Vec3], vel: &[Vec3], domain: &PeriodicBox) -> [[f64; 3]; 3] {
    let n = pos.len().max(1) as f64;
    let c: Vec<Vec3> = pos
        .iter()
        .zip(vel)
        .map(|(x, v)| domain.peculiar(x, v))
        .collect();
    let mean = c.iter().sum::<Vec3>() / n;
    let mut t = [[0.0; 3]; 3];
    for v in &c {
        let d = v - mean;
        for a in 0..3 {
            for b in 0..3 {
                t[a][b] += d[a] * d[b] / n;
            }
        }
    }
    t
}

/// The temperature analyzer.
pub struct Temperature {
    window: usize,
    rate: f64,
    diameter: f64,
    ha: f64,
    series: Vec<f64>,
    steady_since: Option<f64>,
    sum: f64,
    count: u64,
}

impl Temperature {
    /// A new analyzer with a steady-state window of `window` frames (≥ 5: a quadratic fit and its
    /// scatter).
    pub fn new(window: usize) -> Result<Self, AnalyzerError> {
        if window < 5 {
            return Err(AnalyzerError::Option {
                analyzer: "temperature",
                option: "steady-window",
                value: window as f64,
                allowed: ">= 5 frames".into(),
            });
        }
        Ok(Self {
            window,
            rate: 0.0,
            diameter: 1.0,
            ha: 0.0,
            series: Vec::new(),
            steady_since: None,
            sum: 0.0,
            count: 0,
        })
    }
}

impl Analyzer for Temperature {
    fn name(&self) -> &'static str {
        "temperature"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        self.rate = run.domain.shear_rate();
        self.diameter = run.diameter();
        self.ha = run.param("Ha0").unwrap_or(0.0);
        self.series.clear();
        self.steady_since = None;
        self.sum = 0.0;
        self.count = 0;
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let t = temperature_tensor(&f.pos, &f.vel, &ctx.domain());
        let tg = (t[0][0] + t[1][1] + t[2][2]) / 3.0;
        let scale = (self.rate * self.diameter).powi(2);
        let scaled = if scale > 0.0 { tg / scale } else { f64::NAN };
        // Ha_T = Φ_vdW/(m_r T/2) = Ha_γ̇ (γ̇D)²/T (ch4 §1.3).
        let ha_t = if scale > 0.0 && tg > 0.0 {
            self.ha * scale / tg
        } else {
            f64::NAN
        };
        self.series.push(scaled);
        let time = ctx.header.time;
        if self.steady_since.is_none() && steady_now(&self.series, self.window) {
            self.steady_since = Some(time);
        }
        let steady = self.steady_since.is_some();
        if steady {
            self.sum += scaled;
            self.count += 1;
        }
        let mean = if self.count > 0 {
            self.sum / self.count as f64
        } else {
            f64::NAN
        };
        let out = Table::new()
            .f64("time", vec![time])
            .f64("strain", vec![time * self.rate])
            .f64("T", vec![tg])
            .f64("T_xx", vec![t[0][0]])
            .f64("T_yy", vec![t[1][1]])
            .f64("T_zz", vec![t[2][2]])
            .f64("T_xy", vec![t[0][1]])
            .f64("T_scaled", vec![scaled])
            .f64("Ha_T", vec![ha_t])
            .f64("Ha_gamma", vec![self.ha])
            .flag("steady", vec![steady])
            .f64("T_scaled_steady_mean", vec![mean])
            .output("temperature", ctx.header)?;
        Ok(vec![out])
    }

    fn summary(&self) -> Option<String> {
        Some(match self.steady_since {
            Some(t) => format!(
                "steady from t = {t:.4} (strain {:.3}); <T/(gamma_dot D)^2> = {:.5} over {} frames",
                t * self.rate,
                self.sum / self.count.max(1) as f64,
                self.count
            ),
            None => "never steady".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grains_core::rng::Rng;

    #[test]
    fn peculiar_temperature_removes_the_streaming_profile() {
        let mut d = PeriodicBox::sheared(Vec3::new(10.0, 10.0, 10.0), 2.0).unwrap();
        d.set_time(1.3);
        let mut rng = Rng::new(4);
        let (mut pos, mut vel) = (Vec::new(), Vec::new());
        for _ in 0..20000 {
            let x = Vec3::new(
                rng.uniform() * 10.0,
                rng.uniform() * 10.0,
                rng.uniform() * 10.0,
            );
            let c = Vec3::new(rng.normal(), rng.normal() * 0.5, rng.normal() * 2.0);
            vel.push(c + Vec3::x() * d.streaming(x.y));
            pos.push(x);
        }
        let t = temperature_tensor(&pos, &vel, &d);
        for (got, want) in [(t[0][0], 1.0), (t[1][1], 0.25), (t[2][2], 4.0)] {
            assert!((got / want - 1.0).abs() < 0.04, "{got} vs {want}");
        }
        assert!(t[0][1].abs() < 0.03);
    }
}
