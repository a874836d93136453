//! Collapse fit for the contact restitution (ch2 eq. 2.10, Table 2.2):
//! ε_c/ε_α = (a/π) arccos(2 (Π/Π_crit)^c − 1) for Π < Π_crit, 0 beyond, with
//! a = 1 − (1 − ε)^{d1}, c = b1 ε^{d2} + (1 − ε)^{d3}, Π_crit = exp(−b2 ε^{d4} + b3 (1 − ε)^{d5}).
//!
//! For LSD the table's d1 = 0 is read as "not used, a ≡ 1" (ch2 §5.5 note). The fit is an
//! approximation (1.5–4 % in ε_c/ε against the exact solution, worse near Π_crit; ch2 T4).

use std::f64::consts::PI;

/// Fit constants of one model (Table 2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitParams {
    b1: f64,
    b2: f64,
    b3: f64,
    d1: Option<f64>,
    d2: f64,
    d3: f64,
    d4: f64,
    d5: f64,
}

/// LSD column of Table 2.2.
pub const LSD: FitParams = FitParams {
    b1: 0.504,
    b2: 122.9,
    b3: 122.2,
    d1: None,
    d2: 2.155,
    d3: -0.119,
    d4: -0.017,
    d5: -0.008,
};
/// KK column of Table 2.2.
pub const KK: FitParams = FitParams {
    b1: 0.306,
    b2: 12.62,
    b3: 11.92,
    d1: Some(7.227),
    d2: 0.170,
    d3: -0.224,
    d4: -0.160,
    d5: -0.067,
};

impl FitParams {
    /// Fitted Π_crit at non-cohesive restitution `eps`.
    pub fn pi_crit(&self, eps: f64) -> f64 {
        (-self.b2 * eps.powf(self.d4) + self.b3 * (1.0 - eps).powf(self.d5)).exp()
    }

    /// Fitted ε_c at (ε, Π).
    pub fn eps_c(&self, eps: f64, pi: f64) -> f64 {
        let pc = self.pi_crit(eps);
        if pi >= pc {
            return 0.0;
        }
        let a = self.d1.map_or(1.0, |d1| 1.0 - (1.0 - eps).powf(d1));
        let c = self.b1 * eps.powf(self.d2) + (1.0 - eps).powf(self.d3);
        a * eps / PI * (2.0 * (pi / pc).powf(c) - 1.0).acos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_pi_crit_matches_note_table() {
        // ch2 T2 (fit column) and T7 (bracketed fit values, ε from T6).
        for (eps, want) in [
            (0.5, 0.2283),
            (0.6, 0.4178),
            (0.7, 0.7674),
            (0.8, 1.5166),
            (0.9, 3.8634),
            (0.95, 8.643),
            (0.99, 47.70),
        ] {
            assert!((LSD.pi_crit(eps) / want - 1.0).abs() < 2e-3, "lsd {eps}");
        }
        for (eps, want) in [
            (0.944260, 5.63),
            (0.892148, 2.68),
            (0.573825, 0.310),
            (0.331165, 0.060),
        ] {
            assert!(
                (KK.pi_crit(eps) / want - 1.0).abs() < 1e-2,
                "kk {eps}: {}",
                KK.pi_crit(eps)
            );
        }
        // Π → 0 gives the non-cohesive value.
        assert!((LSD.eps_c(0.9, 0.0) - 0.9).abs() < 1e-12);
    }
}
