//! Enskog collision statistics of a monodisperse hard-sphere gas: the Carnahan-Starling contact
//! value g_c = (1 − ν/2)/(1 − ν)³ and the collision frequency per particle
//! ω = 24 ν g_c T^{1/2}/(√π D).
//!
//! Note: ch3 §2.1 (App. F), §2.6 step 1. Parameters: solid fraction ν ∈ (0, 0.74), diameter
//! D [m], per-mass granular temperature T [m²/s²]. Validity: molecular chaos, moderately dense
//! (CS is accurate to ν ≈ 0.5 for the fluid branch). References: Carnahan & Starling 1969;
//! Haff 1983.

use std::f64::consts::PI;

/// Carnahan-Starling radial distribution at contact, g_c = (1 − ν/2)/(1 − ν)³ (ch3 §2.1).
pub fn g_contact(nu: f64) -> f64 {
    (1.0 - 0.5 * nu) / (1.0 - nu).powi(3)
}

/// Enskog collision frequency per particle ω = 24 ν g_c √T/(√π D) [1/s] (ch3 §2.1).
pub fn collision_frequency(nu: f64, diameter: f64, temperature: f64) -> f64 {
    24.0 * nu * g_contact(nu) * temperature.max(0.0).sqrt() / (PI.sqrt() * diameter)
}

/// Haff time τ_Haff = 6/(ω0 (1 − ε²)) [s] (ch3 eq. F.8); infinite for ε = 1.
pub fn tau_haff(nu: f64, diameter: f64, eps: f64, t0: f64) -> f64 {
    6.0 / (collision_frequency(nu, diameter, t0) * (1.0 - eps * eps))
}

/// Haff's law T/T0 = (1 + t/τ)⁻² at s = t/τ_Haff (ch3 F.7).
pub fn haff_theta(s: f64) -> f64 {
    1.0 / ((1.0 + s) * (1.0 + s))
}

/// Collisions per particle under Haff, C(s) = 6 ln(1 + s)/(1 − ε²) (ch3 §2.1, derived).
pub fn haff_collisions(eps: f64, s: f64) -> f64 {
    6.0 * (1.0 + s).ln() / (1.0 - eps * eps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_flight_table_of_ch3_1_4() {
        // ch3 §1.4 table: nu = 0.01 -> g_c 1.0255, omega0 0.1389, tau 731.2 (eps 0.97);
        // nu = 0.0844 -> 1.2478, 1.4261, 8.25 (eps 0.7), 4.21 (eps 0).
        assert!((g_contact(0.01) - 1.0255).abs() < 1e-4);
        assert!((collision_frequency(0.01, 1.0, 1.0) - 0.1389).abs() < 1e-4);
        assert!((tau_haff(0.01, 1.0, 0.97, 1.0) - 731.2).abs() < 0.1);
        assert!((g_contact(0.0844) - 1.2478).abs() < 1e-4);
        assert!((collision_frequency(0.0844, 1.0, 1.0) - 1.4261).abs() < 1e-4);
        assert!((tau_haff(0.0844, 1.0, 0.7, 1.0) - 8.25).abs() < 0.01);
        assert!((tau_haff(0.0844, 1.0, 0.0, 1.0) - 4.21).abs() < 0.01);
    }

    #[test]
    fn haff_collisions_match_5_2_references() {
        // ch3 §5.2: eps = 0.7 at s = 1.07: theta 0.23338, C 8.56.
        assert!((haff_theta(1.07) - 0.23338).abs() < 1e-5);
        assert!((haff_collisions(0.7, 1.07) - 8.56).abs() < 0.01);
    }
}
