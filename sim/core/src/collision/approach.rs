//! Approach time through the offset well (ch2 §5.7, App. A eq. A.1, fit eq. 2.6), in units of
//! d0/v_f with s = (x + d0)/d0: t̃_a = ∫_1^{s0} ds/sqrt(H* + Ha0/s), H* = 1 − Ha0/s0 when v_f is
//! the speed at s0. The antiderivatives F(s) = ∫ sqrt(s/(Ha0 + H* s)) ds are the clean forms of
//! the note (the printed branches are garbled).

/// Exact approach time from effective distance `s0` (= x0/d0 + 1) to contact, with v_f the speed
/// at s0.
pub fn time_exact(ha0: f64, s0: f64) -> f64 {
    let h = 1.0 - ha0 / s0;
    let f = |s: f64| -> f64 {
        if ha0 == 0.0 {
            return s / h.sqrt();
        }
        if h.abs() < 1e-14 {
            (2.0 / 3.0) * s.powf(1.5) / ha0.sqrt()
        } else if h < 0.0 {
            let g = -h;
            -(s * (ha0 - g * s)).sqrt() / g
                + ha0 / g.powf(1.5) * ((g * s / (ha0 - g * s)).sqrt()).atan()
        } else {
            (s * (ha0 + h * s)).sqrt() / h
                - ha0 / h.powf(1.5) * ((h * s).sqrt() + (ha0 + h * s).sqrt()).ln()
        }
    };
    f(s0) - f(1.0)
}

/// The fit t̃_a,fit = sqrt(2000/(40 + Ha0)) (eq. 2.6), made for a start at x0 = 9 d0.
pub fn time_fit(ha0: f64) -> f64 {
    (2000.0 / (40.0 + ha0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(ha0: f64, s0: f64) -> f64 {
        // Substitution s = 1 + (s0 − 1) u² removes nothing singular here; plain Simpson is fine.
        let h = 1.0 - ha0 / s0;
        let n = 200_000;
        let dx = (s0 - 1.0) / n as f64;
        let g = |s: f64| 1.0 / (h + ha0 / s).sqrt();
        let mut acc = g(1.0) + g(s0);
        for k in 1..n {
            acc += g(1.0 + k as f64 * dx) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * dx / 3.0
    }

    /// ch2 T9: closed form against quadrature; fit/exact ratios from x0 = 9 d0.
    #[test]
    fn t9_approach_time() {
        for ha0 in [0.0, 1.0, 10.0, 40.0, 100.0, 1e3] {
            let e = time_exact(ha0, 10.0);
            assert!((e / quad(ha0, 10.0) - 1.0).abs() < 1e-6, "ha0 {ha0}");
        }
        assert!((time_exact(0.0, 10.0) - 9.0).abs() < 1e-12);
        for (ha0, ratio) in [
            (1.0, 0.828),
            (10.0, 0.98),
            (40.0, 1.08),
            (100.0, 1.10),
            (1e3, 1.01),
        ] {
            let r = time_fit(ha0) / time_exact(ha0, 10.0);
            assert!((r - ratio).abs() < 0.006, "ha0 {ha0}: {r}");
        }
    }
}
