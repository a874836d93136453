//! `pairs`: radial distribution g(r) = V/(N(N−1)) · 2 n_b/(4π/3 (r_{b+1}³ − r_b³)) with the
//! minimum image up to r_max ≤ L/2, the conditional second-order structure functions
//! ⟨w_∥²|r⟩/(2T) and ⟨w_⊥²|r⟩/(4T) (w = v_j − v_k; both are 1 for uncorrelated Maxwellian
//! velocities), and the pdf of z = (v_j − v_k)·r̂/√(2T) over pairs with the Gaussian
//! (2π)^{-1/2} e^{−z²/2} and i.i.d.-Laplace ½(1 + 2|z|) e^{−2|z|} references.
//!
//! Note: ch3 §4 items 6–8, §0.2; ch7 §C items 1–3 (Poisson g = 1, ⟨w_r²⟩ = 2T, ⟨w_⊥²⟩ = 4T).
//! Parameters: r_max [D] (default 8, capped at L/2), bin width Δr [D] (default 0.02), pdf
//! samples (default 2e5 unordered pairs: all pairs when N(N−1)/2 is smaller, else pairs drawn
//! uniformly with a seed taken from the frame's seq, so the output is reproducible).
//! Counting error of g in a bin is g/√n_b. Outputs `pairs` (one row per shell) and
//! `pairs/pdf` (one row per z bin).

use crate::analyzer::{Analyzer, AnalyzerError, FrameCtx, Output, RunInfo};
use crate::table::Table;
use grains_core::domain::PeriodicBox;
use grains_core::neighbours::fold_pairs_within;
use grains_core::rng::Rng;
use grains_core::state::equal_mass_temperature;
use grains_core::Vec3;
use std::f64::consts::PI;

/// Shell statistics of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Shells {
    /// Bin edges [m] (bins + 1).
    pub edges: Vec<f64>,
    /// Pairs per bin.
    pub count: Vec<u64>,
    /// g(r).
    pub g: Vec<f64>,
    /// ⟨w_∥²|r⟩/(2T).
    pub s_par: Vec<f64>,
    /// ⟨w_⊥²|r⟩/(4T).
    pub s_perp: Vec<f64>,
}

/// Accumulates shells of width `dr` up to `r_max`.
pub fn shells(pos: &[Vec3], vel: &[Vec3], domain: &PeriodicBox, r_max: f64, dr: f64) -> Shells {
    let nb = (r_max / dr).floor().max(1.0) as usize;
    let r_top = nb as f64 * dr;
    struct Acc {
        n: Vec<u64>,
        par: Vec<f64>,
        perp: Vec<f64>,
    }
    let acc = fold_pairs_within(
        pos,
        domain,
        r_top,
        (
            || Acc {
                n: vec![0; nb],
                par: vec![0.0; nb],
                perp: vec![0.0; nb],
            },
            |a: &mut Acc, i, j, d: Vec3| {
                let r = d.norm();
                let b = ((r / dr) as usize).min(nb - 1);
                let w = vel[i] - vel[j];
                let wr = if r > 0.0 { w.dot(&d) / r } else { 0.0 };
                a.n[b] += 1;
                a.par[b] += wr * wr;
                a.perp[b] += w.norm_squared() - wr * wr;
            },
            |mut a, b| {
                for k in 0..nb {
                    a.n[k] += b.n[k];
                    a.par[k] += b.par[k];
                    a.perp[k] += b.perp[k];
                }
                a
            },
        ),
    );
    let n = pos.len() as f64;
    let t = equal_mass_temperature(vel);
    let edges: Vec<f64> = (0..=nb).map(|k| k as f64 * dr).collect();
    let mut g = vec![0.0; nb];
    let mut s_par = vec![f64::NAN; nb];
    let mut s_perp = vec![f64::NAN; nb];
    for k in 0..nb {
        let shell = 4.0 / 3.0 * PI * (edges[k + 1].powi(3) - edges[k].powi(3));
        g[k] = domain.volume() / (n * (n - 1.0)) * 2.0 * acc.n[k] as f64 / shell;
        if acc.n[k] > 0 && t > 0.0 {
            s_par[k] = acc.par[k] / acc.n[k] as f64 / (2.0 * t);
            s_perp[k] = acc.perp[k] / acc.n[k] as f64 / (4.0 * t);
        }
    }
    Shells {
        edges,
        count: acc.n,
        g,
        s_par,
        s_perp,
    }
}

/// Histogram of z = (v_j − v_k)·r̂/√(2T) over `samples` pairs (all when there are fewer),
/// on `bins` bins over [−z_max, z_max], normalised to unit area over all sampled pairs.
pub fn z_pdf(
    pos: &[Vec3],
    vel: &[Vec3],
    domain: &PeriodicBox,
    samples: u64,
    seed: u64,
    z_max: f64,
    bins: usize,
) -> (Vec<f64>, Vec<f64>, u64) {
    let n = pos.len();
    let t = equal_mass_temperature(vel);
    let scale = 1.0 / (2.0 * t).sqrt();
    let mut h = vec![0u64; bins];
    let dz = 2.0 * z_max / bins as f64;
    let mut add = |i: usize, j: usize| {
        let d = domain.min_image(pos[j] - pos[i]);
        let r = d.norm();
        if r > 0.0 {
            let z = (vel[j] - vel[i]).dot(&d) / r * scale;
            let b = ((z + z_max) / dz).floor();
            if b >= 0.0 && (b as usize) < bins {
                h[b as usize] += 1;
            }
        }
    };
    let all = (n as u64) * (n as u64).saturating_sub(1) / 2;
    let used = if all <= samples {
        for i in 0..n {
            for j in i + 1..n {
                add(i, j);
            }
        }
        all
    } else {
        let mut rng = Rng::new(seed);
        for _ in 0..samples {
            let i = (rng.uniform() * n as f64) as usize % n;
            let mut j = (rng.uniform() * (n - 1) as f64) as usize % (n - 1);
            if j >= i {
                j += 1;
            }
            add(i, j);
        }
        samples
    };
    let z: Vec<f64> = (0..bins).map(|k| -z_max + (k as f64 + 0.5) * dz).collect();
    let pdf: Vec<f64> = h
        .iter()
        .map(|&c| c as f64 / (used.max(1) as f64 * dz))
        .collect();
    (z, pdf, used)
}

/// The pairs analyzer.
pub struct Pairs {
    r_max_d: f64,
    dr_d: f64,
    samples: u64,
    r_max: f64,
    dr: f64,
    last: Option<String>,
}

impl Pairs {
    /// `r_max_d` and `dr_d` in diameters; `samples` pairs for the z pdf.
    pub fn new(r_max_d: f64, dr_d: f64, samples: u64) -> Result<Self, AnalyzerError> {
        let bad = |option, value, allowed: &str| AnalyzerError::Option {
            analyzer: "pairs",
            option,
            value,
            allowed: allowed.into(),
        };
        if !(r_max_d > 0.0 && r_max_d.is_finite()) {
            return Err(bad("--r-max", r_max_d, "> 0 diameters (capped at L/2)"));
        }
        if !(dr_d > 0.0 && dr_d < r_max_d) {
            return Err(bad("--dr", dr_d, "(0, r_max) diameters"));
        }
        Ok(Self {
            r_max_d,
            dr_d,
            samples,
            r_max: 0.0,
            dr: 0.0,
            last: None,
        })
    }
}

impl Analyzer for Pairs {
    fn name(&self) -> &'static str {
        "pairs"
    }

    fn start(&mut self, run: &RunInfo) -> Result<(), AnalyzerError> {
        let d = run.diameter();
        let l = run.domain.lengths();
        let half = 0.5 * l.x.min(l.y).min(l.z);
        self.dr = self.dr_d * d;
        self.r_max = (self.r_max_d * d).min(half);
        if self.r_max < self.r_max_d * d {
            tracing::warn!(
                "pairs: r_max {} D capped at L/2 = {:.3} D",
                self.r_max_d,
                half / d
            );
        }
        Ok(())
    }

    fn compute(&mut self, ctx: &FrameCtx<'_>) -> Result<Vec<Output>, AnalyzerError> {
        let f = ctx.frame;
        let vel = ctx.velocities();
        let sh = shells(&f.pos, &vel, &ctx.domain(), self.r_max, self.dr);
        let nb = sh.g.len();
        let mid: Vec<f64> = (0..nb)
            .map(|k| 0.5 * (sh.edges[k] + sh.edges[k + 1]))
            .collect();
        let err: Vec<f64> = (0..nb)
            .map(|k| {
                if sh.count[k] > 0 {
                    sh.g[k] / (sh.count[k] as f64).sqrt()
                } else {
                    f64::NAN
                }
            })
            .collect();
        let seed = 0x9e37_79b9_7f4a_7c15 ^ ctx.header.seq;
        let (z, pdf, used) = z_pdf(&f.pos, &vel, &ctx.domain(), self.samples, seed, 6.0, 120);
        let gauss: Vec<f64> = z
            .iter()
            .map(|z| (-0.5 * z * z).exp() / (2.0 * PI).sqrt())
            .collect();
        let laplace: Vec<f64> = z
            .iter()
            .map(|z| 0.5 * (1.0 + 2.0 * z.abs()) * (-2.0 * z.abs()).exp())
            .collect();
        let peak = (0..nb)
            .max_by(|&a, &b| sh.g[a].total_cmp(&sh.g[b]))
            .unwrap_or(0);
        self.last = Some(format!(
            "g peak {:.3} at r = {:.3}, {} pairs within {:.2}, pdf over {used} pairs",
            sh.g[peak],
            mid[peak],
            sh.count.iter().sum::<u64>(),
            self.r_max
        ));
        let shells_out = Table::new()
            .f64("r_lo", sh.edges[..nb].to_vec())
            .f64("r_hi", sh.edges[1..].to_vec())
            .f64("r", mid)
            .u64("count", sh.count)
            .f64("g", sh.g)
            .f64("g_err", err)
            .f64("s_par", sh.s_par)
            .f64("s_perp", sh.s_perp)
            .output("pairs", ctx.header)?;
        let pdf_out = Table::new()
            .f64("z", z)
            .f64("pdf", pdf)
            .f64("gauss", gauss)
            .f64("laplace", laplace)
            .u64("samples", vec![used; 120])
            .output("pairs/pdf", ctx.header)?;
        Ok(vec![shells_out, pdf_out])
    }

    fn summary(&self) -> Option<String> {
        self.last.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Poisson points with i.i.d. Maxwellian velocities (ch7 §C 1–3).
    fn poisson(n: usize, l: f64, seed: u64) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut rng = Rng::new(seed);
        let pos = (0..n)
            .map(|_| Vec3::new(rng.uniform() * l, rng.uniform() * l, rng.uniform() * l))
            .collect();
        let vel = (0..n)
            .map(|_| Vec3::new(rng.normal(), rng.normal(), rng.normal()))
            .collect();
        (pos, vel)
    }

    #[test]
    fn poisson_g_is_one_within_counting_error_in_every_shell() {
        let l = 20.0;
        let (pos, vel) = poisson(4000, l, 11);
        let domain = PeriodicBox::cube(l).unwrap();
        let sh = shells(&pos, &vel, &domain, 8.0, 0.25);
        let mut worst: f64 = 0.0;
        for k in 0..sh.g.len() {
            // The expected count in the shell gives the Poisson error of g.
            let shell = 4.0 / 3.0 * PI * (sh.edges[k + 1].powi(3) - sh.edges[k].powi(3));
            let expect = 4000.0 * 3999.0 / 2.0 * shell / domain.volume();
            let sigma = 1.0 / expect.sqrt();
            let dev = (sh.g[k] - 1.0) / sigma;
            worst = worst.max(dev.abs());
        }
        // 32 shells: the largest of 32 standard normals exceeds 4 with probability 2e-3.
        println!(
            "Poisson g: largest deviation {worst:.2} sigma over {} shells",
            sh.g.len()
        );
        assert!(worst < 4.0, "largest deviation {worst} sigma");
    }

    #[test]
    fn uncorrelated_maxwellian_structure_functions_are_one() {
        let l = 20.0;
        let (pos, vel) = poisson(4000, l, 5);
        let domain = PeriodicBox::cube(l).unwrap();
        let sh = shells(&pos, &vel, &domain, 8.0, 1.0);
        for k in 1..sh.g.len() {
            // Each pair gives w_r² with relative variance 2 (chi² of one Gaussian), but pairs
            // share particles; 6/sqrt(n) is a loose 3-sigma bound for these shells.
            let tol = 6.0 / (sh.count[k] as f64).sqrt();
            assert!(
                (sh.s_par[k] - 1.0).abs() < tol,
                "s_par {} at shell {k}",
                sh.s_par[k]
            );
            assert!(
                (sh.s_perp[k] - 1.0).abs() < tol,
                "s_perp {} at shell {k}",
                sh.s_perp[k]
            );
        }
        println!("s_par {:?}", &sh.s_par[1..]);
        println!("s_perp {:?}", &sh.s_perp[1..]);
    }

    #[test]
    fn maxwellian_z_pdf_is_gaussian() {
        let l = 20.0;
        let (pos, vel) = poisson(3000, l, 9);
        let domain = PeriodicBox::cube(l).unwrap();
        let (z, pdf, used) = z_pdf(&pos, &vel, &domain, 1_000_000, 3, 6.0, 60);
        assert_eq!(used, 1_000_000);
        let area: f64 = pdf.iter().sum::<f64>() * 0.2;
        assert!((area - 1.0).abs() < 1e-3, "area {area}");
        for k in 0..z.len() {
            let g = (-0.5 * z[k] * z[k]).exp() / (2.0 * PI).sqrt();
            if g > 0.05 {
                assert!(
                    (pdf[k] / g - 1.0).abs() < 0.05,
                    "z {} pdf {} gauss {g}",
                    z[k],
                    pdf[k]
                );
            }
        }
    }
}
