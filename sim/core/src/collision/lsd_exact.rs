//! Exact cohesive LSD contact (ch2 §5.2, App. C eqs. C.1/C.3) in the reduced similarity form:
//! u'' + 2ζ u' + u + 1 = 0, u(0) = 0, u'(0) = −sqrt(2/Π), with u = δ*/Bo*, s = √k* t*.
//!
//! ε_c depends exactly on (ε_LSD, Π) only. Contact ends at the first s_c > 0 with u = 0;
//! ε_c = u'(s_c)/sqrt(2/Π). The pair is stuck (contact sticking) when the first maximum of u
//! after its minimum is below zero. Non-cohesive limit (Π → 0): ε = exp(−πζ/Ω), s_c = π/Ω.

use super::roots::{bisect, bisect_log};
use super::ContactOutcome;
use crate::effects::damping_ratio_from_restitution;
use std::f64::consts::PI;

/// Contact outcome of the cohesive LSD at restitution `eps` and sticking group `pi`
/// (`t_scaled` is s_c = ω0 t_c).
pub fn contact(eps: f64, pi: f64) -> ContactOutcome {
    let z = damping_ratio_from_restitution(eps);
    let w = (1.0 - z * z).sqrt();
    if pi <= 0.0 {
        return ContactOutcome {
            epsilon: (-PI * z / w).exp(),
            t_scaled: PI / w,
            stuck: false,
        };
    }
    if eps <= 0.0 {
        return ContactOutcome {
            epsilon: 0.0,
            t_scaled: f64::INFINITY,
            stuck: true,
        };
    }
    let v0 = (2.0 / pi).sqrt();
    let c2 = (z - v0) / w;
    let u = |s: f64| (-z * s).exp() * ((w * s).cos() + c2 * (w * s).sin()) - 1.0;
    let du =
        |s: f64| (-z * s).exp() * ((-z + w * c2) * (w * s).cos() + (-z * c2 - w) * (w * s).sin());
    // u' = e^{-ζs}(A cos Ωs + B sin Ωs) vanishes where Ωs ≡ atan2(A, −B) (mod π): the first two
    // positive zeros are the minimum and the following maximum of u.
    let (a, b) = (-z + w * c2, -z * c2 - w);
    let mut s1 = a.atan2(-b) / w;
    while s1 <= 0.0 {
        s1 += PI / w;
    }
    let s2 = s1 + PI / w;
    // Polish the extrema numerically (the closed form is exact up to rounding).
    let s_min = bisect(du, s1 - 0.25 * PI / w, s1 + 0.25 * PI / w);
    let s_max = bisect(du, s2 - 0.25 * PI / w, s2 + 0.25 * PI / w);
    if u(s_max) < 0.0 {
        return ContactOutcome {
            epsilon: 0.0,
            t_scaled: f64::INFINITY,
            stuck: true,
        };
    }
    let s_c = bisect(u, s_min, s_max);
    ContactOutcome {
        epsilon: du(s_c) / v0,
        t_scaled: s_c,
        stuck: false,
    }
}

/// Critical Π for contact sticking at restitution `eps` (ch2 T2), by bisection in log Π.
pub fn pi_crit(eps: f64) -> f64 {
    bisect_log(|p| !contact(eps, p).stuck, 1e-8, 1e8, 200)
}

/// Non-cohesive LSD: contact time t*_c = π/sqrt(k* − b*²k*²/4) and ε = exp(−b*k*t*_c/2)
/// (ch2 §5.1), returned as (t*_c, ε).
pub fn noncohesive(k_star: f64, b_star: f64) -> (f64, f64) {
    let tc = PI / (k_star - 0.25 * b_star * b_star * k_star * k_star).sqrt();
    (tc, (-0.5 * b_star * k_star * tc).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ch2 T2: exact Π_crit table, to 1e-3 relative.
    #[test]
    fn t2_pi_crit_table() {
        for (eps, want) in [
            (0.5, 0.2291),
            (0.6, 0.4173),
            (0.7, 0.7665),
            (0.8, 1.5236),
            (0.9, 3.9306),
            (0.95, 8.870),
            (0.99, 48.80),
        ] {
            let got = pi_crit(eps);
            println!("eps {eps}: Pi_crit {got:.5} (note {want})");
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "eps {eps}: {got} vs {want}"
            );
        }
    }

    /// ch2 T4: exact ε_c at Π = Π_crit/2.
    #[test]
    fn t4_eps_c_at_half_pi_crit() {
        for (eps, want) in [(0.5, 0.278), (0.6, 0.347), (0.9, 0.594), (0.99, 0.694)] {
            let got = contact(eps, 0.5 * pi_crit(eps)).epsilon;
            assert!((got - want).abs() < 1.5e-3, "eps {eps}: {got} vs {want}");
        }
    }

    /// ch2 T3: t*_c √k* → sqrt(π² + ln²ε) as Π → 0, finite maximum just below Π_crit.
    #[test]
    fn t3_contact_time() {
        for (eps, small, peak) in [
            (0.9, 3.1434, 5.64),
            (0.5, 3.2172, 4.92),
            (0.99, f64::NAN, 6.08),
        ] {
            let c = contact(eps, 1e-12);
            // s_c = π/Ω equals t*_c √k*, i.e. sqrt(π² + ln²ε) with the ε-based ζ.
            let s_ref = (PI * PI + eps.ln().powi(2)).sqrt();
            assert!(
                (c.t_scaled - s_ref).abs() < 1e-4,
                "{eps}: {} vs {s_ref}",
                c.t_scaled
            );
            if small.is_finite() {
                assert!((c.t_scaled - small).abs() < 1e-3);
            }
            let pc = pi_crit(eps);
            let max = (1..=400)
                .map(|k| contact(eps, pc * (k as f64 / 400.0) * 0.99999))
                .filter(|o| !o.stuck)
                .map(|o| o.t_scaled)
                .fold(0.0, f64::max);
            // The note's maxima come from a scan; the supremum is reached at Π_crit itself, where
            // the contact ends at the maximum of u. 1 % covers the scan's resolution.
            println!("eps {eps}: max t_c sqrt(k*) {max:.4} (note {peak})");
            assert!(
                (max / peak - 1.0).abs() < 0.01,
                "eps {eps}: max t_c {max} vs {peak}"
            );
        }
    }

    #[test]
    fn noncohesive_limits_agree() {
        let eps = 0.9;
        let z = damping_ratio_from_restitution(eps);
        let k_star: f64 = 1e6;
        let b_star = 2.0 * z / k_star.sqrt();
        let (tc, e) = noncohesive(k_star, b_star);
        let c = contact(eps, 0.0);
        assert!((e - eps).abs() < 1e-12);
        assert!((tc * k_star.sqrt() - c.t_scaled).abs() < 1e-9);
    }
}
