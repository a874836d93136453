//! Clustering entropies of ch4 App. J: the excess two-body entropy from g(r) (eq. J.4,
//! Baranyai & Evans) as a running integral, the entropy of a sub-volume count distribution
//! (plug-in, with the Miller-Madow bias correction), and its references for independent
//! particles: Poisson (eq. J.7, λ = ⟨n⟩V_m) and binomial (eq. J.8, N_p particles, p = V_m/V).
//! All entropies in units of k_B (nats).
//!
//! ```
//! use grains_core::theory::entropy::{binomial_count_entropy, poisson_count_entropy};
//! // ch4 §5 check 23 and 24 (V15).
//! assert!((poisson_count_entropy(10.0) - 2.56141).abs() < 1e-5);
//! assert!((binomial_count_entropy(1000, 0.5) - 4.17967).abs() < 1e-5);
//! ```

/// ln k! (exact summation below 256, Stirling series above).
pub fn ln_factorial(k: u64) -> f64 {
    if k < 256 {
        (2..=k).map(|i| (i as f64).ln()).sum()
    } else {
        let x = k as f64 + 1.0;
        // ln Γ(x), Stirling with three correction terms (error < 1e-12 for x > 256).
        (x - 0.5) * x.ln() - x + 0.5 * (2.0 * std::f64::consts::PI).ln() + 1.0 / (12.0 * x)
            - 1.0 / (360.0 * x.powi(3))
            + 1.0 / (1260.0 * x.powi(5))
    }
}

/// −Σ_k P(k) ln P(k) of a pmf given by its log-probabilities.
fn entropy_of_log_pmf(logs: impl Iterator<Item = f64>) -> f64 {
    logs.filter(|l| l.is_finite()).map(|l| -l.exp() * l).sum()
}

/// Poisson count entropy S = Σ_k P(k)(λ − k ln λ + ln k!), P(k) = λ^k e^{−λ}/k! (eq. J.7),
/// summed until the tail is below 1e-17 of the mass.
pub fn poisson_count_entropy(lambda: f64) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    let k_max = (lambda + 40.0 * lambda.sqrt() + 40.0).ceil() as u64;
    entropy_of_log_pmf((0..=k_max).map(|k| k as f64 * lambda.ln() - lambda - ln_factorial(k)))
}

/// Binomial count entropy of N_p independent particles in a sub-volume fraction p (eq. J.8).
pub fn binomial_count_entropy(n: u64, p: f64) -> f64 {
    if p <= 0.0 || p >= 1.0 {
        return 0.0;
    }
    let ln_c = |k: u64| ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k);
    entropy_of_log_pmf(
        (0..=n).map(|k| ln_c(k) + k as f64 * p.ln() + (n - k) as f64 * (1.0 - p).ln()),
    )
}

/// Plug-in entropy of sampled counts (histogram `hist[k]` = test volumes holding k particles)
/// and its Miller-Madow correction (+ (occupied bins − 1)/(2M)).
pub fn count_entropy(hist: &[u64]) -> (f64, f64) {
    let m: u64 = hist.iter().sum();
    if m == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mf = m as f64;
    let s: f64 = hist
        .iter()
        .filter(|&&h| h > 0)
        .map(|&h| {
            let p = h as f64 / mf;
            -p * p.ln()
        })
        .sum();
    let occupied = hist.iter().filter(|&&h| h > 0).count() as f64;
    (s, s + (occupied - 1.0) / (2.0 * mf))
}

/// Running excess two-body entropy S2(r) = −2πn ∫_0^r r'² [g ln g − (g − 1)] dr' (eq. J.4, sign
/// as the hard-core result requires) over shells with `edges` (len = g.len() + 1), g constant
/// in each shell and the shell integral ∫r'²dr' = (r_hi³ − r_lo³)/3 exact; n the number density.
pub fn excess_entropy_running(edges: &[f64], g: &[f64], n: f64) -> Vec<f64> {
    let mut acc = 0.0;
    g.iter()
        .enumerate()
        .map(|(k, &gk)| {
            let integrand = if gk > 0.0 {
                gk * gk.ln() - (gk - 1.0)
            } else {
                1.0
            };
            acc += integrand * (edges[k + 1].powi(3) - edges[k].powi(3)) / 3.0;
            -2.0 * std::f64::consts::PI * n * acc
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poisson_and_binomial_references_of_ch4_v15() {
        for (lambda, want) in [
            (1.0, 1.30484),
            (5.0, 2.20440),
            (10.0, 2.56141),
            (100.0, 3.72069),
        ] {
            let s = poisson_count_entropy(lambda);
            assert!(
                (s - want).abs() < 1e-5,
                "Poisson λ = {lambda}: {s} vs {want}"
            );
        }
        for (n, p, want) in [
            (1000, 0.5, 4.17967),
            (3500, 0.5, 4.80605),
            (1000, 0.1, 3.66825),
            (1000, 0.01, 2.55664),
        ] {
            let s = binomial_count_entropy(n, p);
            assert!(
                (s - want).abs() < 1e-5,
                "binomial ({n}, {p}): {s} vs {want}"
            );
        }
        // Symmetric about p = 1/2, zero at the ends, largest at 1/2.
        let s = |p| binomial_count_entropy(1000, p);
        assert!((s(0.3) - s(0.7)).abs() < 1e-10);
        assert_eq!((s(0.0), s(1.0)), (0.0, 0.0));
        assert!(s(0.5) > s(0.45) && s(0.5) > s(0.55));
    }

    #[test]
    fn stirling_continues_the_exact_sum() {
        let exact: f64 = (2..=300u64).map(|i| (i as f64).ln()).sum();
        assert!((ln_factorial(300) - exact).abs() < 1e-9 * exact);
    }

    #[test]
    fn excess_entropy_is_zero_for_the_ideal_gas_and_the_hard_core_value_below_contact() {
        let edges: Vec<f64> = (0..=100).map(|k| k as f64 * 0.05).collect();
        let ones = vec![1.0; 100];
        assert!(excess_entropy_running(&edges, &ones, 0.3)
            .iter()
            .all(|s| s.abs() < 1e-15));
        // Hard core of radius 1 (g = 0 below, 1 above): S2 = −2πn R³/3 at and beyond R.
        let hc: Vec<f64> = (0..100).map(|k| if k < 20 { 0.0 } else { 1.0 }).collect();
        let s = excess_entropy_running(&edges, &hc, 0.3);
        let want = -2.0 * std::f64::consts::PI * 0.3 / 3.0;
        assert!((s[99] - want).abs() < 1e-12 && (s[19] - want).abs() < 1e-12);
        // Any structure lowers it.
        let peak: Vec<f64> = (0..100).map(|k| if k == 20 { 3.0 } else { 1.0 }).collect();
        assert!(excess_entropy_running(&edges, &peak, 0.3)[99] < 0.0);
    }

    #[test]
    fn plug_in_entropy_of_a_uniform_histogram_and_its_correction() {
        let (s, mm) = count_entropy(&[10, 10, 10, 10]);
        assert!((s - 4f64.ln()).abs() < 1e-12);
        assert!((mm - s - 3.0 / 80.0).abs() < 1e-12);
    }
}
