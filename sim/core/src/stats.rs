//! Output analysis of a time series: is it steady, and where does its start-up transient end.
//! `temperature` and `gas_solid` flag steady frames live with [`steady_now`]; `grains sweep`
//! starts its averages at [`mser_truncation`] of the whole series.

/// True when neither the least-squares slope nor the curvature of `y` (equally spaced) is
/// significant: a quadratic fit in orthogonal polynomials whose linear and quadratic
/// coefficients are each within twice their standard error. The curvature test rejects a
/// transient that rises and falls inside the window (the burst of a melting start lattice),
/// whose straight-line slope is small beside its scatter.
pub fn is_steady(y: &[f64]) -> bool {
    let n = y.len();
    if n < 5 {
        return false;
    }
    let nf = n as f64;
    let xm = (nf - 1.0) / 2.0;
    let p1: Vec<f64> = (0..n).map(|i| i as f64 - xm).collect();
    let s11: f64 = p1.iter().map(|x| x * x).sum();
    let p2: Vec<f64> = p1.iter().map(|x| x * x - s11 / nf).collect();
    let s22: f64 = p2.iter().map(|x| x * x).sum();
    let ym = y.iter().sum::<f64>() / nf;
    let b = p1.iter().zip(y).map(|(x, v)| x * v).sum::<f64>() / s11;
    let c = p2.iter().zip(y).map(|(x, v)| x * v).sum::<f64>() / s22;
    let res: f64 = (0..n)
        .map(|i| (y[i] - ym - b * p1[i] - c * p2[i]).powi(2))
        .sum();
    let var = res / (nf - 3.0);
    b.abs() <= 2.0 * (var / s11).sqrt() && c.abs() <= 2.0 * (var / s22).sqrt()
}

/// The end of the initial transient of `x` (equally spaced samples) by the marginal standard
/// error rule on batch means of 5 (MSER-5, White 1997): the truncation d that minimises
/// Σ_{j≥d} (Z_j − Z̄_d)² / (m − d)² over the m batch means Z_j, searched over the first half.
/// None when the series is too short (fewer than 4 batches), not finite, or when the minimum
/// falls on the half-way bound (the transient may last longer than the half the rule can
/// trust). Returns the first sample of the steady part.
pub fn mser_truncation(x: &[f64]) -> Option<usize> {
    const B: usize = 5;
    let m = x.len() / B;
    if m < 4 || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let z: Vec<f64> = x
        .chunks_exact(B)
        .map(|c| c.iter().sum::<f64>() / B as f64)
        .collect();
    let half = m / 2;
    let (mut s, mut s2) = (0.0, 0.0);
    let mut best = (f64::INFINITY, 0usize);
    for d in (0..m).rev() {
        s += z[d];
        s2 += z[d] * z[d];
        if d > half {
            continue;
        }
        let k = (m - d) as f64;
        let v = (s2 - s * s / k).max(0.0) / (k * k);
        // Downward, so ties keep the smaller truncation.
        if v <= best.0 {
            best = (v, d);
        }
    }
    (best.1 < half).then_some(best.1 * B)
}

/// The live steady-state test of `series` (all frames so far) over its last `window` frames:
/// [`is_steady`] on the window, and the window after the [`mser_truncation`] of the series.
pub fn steady_now(series: &[f64], window: usize) -> bool {
    let n = series.len();
    n >= window
        && is_steady(&series[n - window..])
        && mser_truncation(series).is_some_and(|d| d + window <= n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn steady_detection_rejects_a_trend_and_accepts_noise() {
        let mut rng = Rng::new(8);
        let noise: Vec<f64> = (0..40).map(|_| 1.0 + 0.1 * rng.normal()).collect();
        let trend: Vec<f64> = (0..40)
            .map(|i| 1.0 + 0.05 * i as f64 + 0.1 * rng.normal())
            .collect();
        assert!(is_steady(&noise));
        assert!(!is_steady(&trend));
        // A burst that rises and decays within the window: no net slope, strong curvature.
        let hump: Vec<f64> = (0..20)
            .map(|i| 1.0 + (std::f64::consts::PI * i as f64 / 19.0).sin() + 0.1 * rng.normal())
            .collect();
        assert!(!is_steady(&hump));
    }

    /// A melting start as the sheared fcc lattice has it (shear-smooth, Ha_γ̇ = 0.01): flat for
    /// 4 frames, a burst to 33 times the plateau, then a power-law decay, 1 + 32 (i − 3)^−1.5,
    /// that reaches the 2 % noise at frame 140.
    fn burst(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        (0..n)
            .map(|i| {
                let base = if i < 4 {
                    0.01
                } else {
                    1.0 + 32.0 * ((i - 3) as f64).powf(-1.5)
                };
                base * (1.0 + 0.02 * rng.normal())
            })
            .collect()
    }

    #[test]
    fn mser_finds_the_end_of_a_start_up_burst() {
        let x = burst(400, 3);
        let d = mser_truncation(&x).expect("steady part found");
        assert!((100..=180).contains(&d), "truncation at frame {d}");
        // Pure noise needs no truncation to speak of; a trend never settles.
        let mut rng = Rng::new(9);
        let noise: Vec<f64> = (0..200).map(|_| 1.0 + 0.1 * rng.normal()).collect();
        assert!(
            mser_truncation(&noise).is_some_and(|d| d <= 25),
            "{:?}",
            mser_truncation(&noise)
        );
        let trend: Vec<f64> = (0..200).map(|i| 1.0 + 0.01 * i as f64).collect();
        assert_eq!(mser_truncation(&trend), None);
        assert_eq!(mser_truncation(&x[..15]), None, "too short");
    }

    #[test]
    fn a_burst_inside_the_window_is_not_a_steady_state() {
        // The window test alone passes the first 20 frames of the burst (its scatter is the
        // burst itself); with MSER the first steady frame comes after the decay.
        let x = burst(400, 5);
        assert!(
            is_steady(&x[..20]),
            "the window test alone is fooled (the case guarded against)"
        );
        assert!(!steady_now(&x[..20], 20));
        let first = (20..=x.len())
            .find(|&k| steady_now(&x[..k], 20))
            .expect("steady eventually");
        assert!(first >= 60, "steady from frame {first}");
    }
}
