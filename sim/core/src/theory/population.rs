//! Monomer/dimer population balance of ch3 App. G with only the closed monomer-monomer kernel:
//! dn1/dt = −β P_s n1², dn2/dt = +½ β P_s n1² (β = ω/n), and the energy bookkeeping of one
//! sticking collision.
//!
//! Note: ch3 §2.2 (eqs. G.4–G.8) and §2.5. In units of the total number density n and the time
//! s = t/τ_Haff the kernel is βn τ_Haff P_s = 6 θ^{1/2} P_s/(1 − ε²), the rate of eq. 3.8.
//! Validity: short times, n1 ≈ n (monomer-aggregate sticking and break-up are unclosed); the
//! balance keeps n1 + 2 n2 = n. References: Smoluchowski 1917; Murphy & Subramaniam 2015 App. G.

/// Rates (dx1/ds, dx2/ds) of the monomer and dimer fractions x1 = n1/n, x2 = n2/n, given the
/// sticking rate per particle `k_stick` = 6 θ^{1/2} P_s/(1 − ε²) of a monomer gas.
pub fn rates(k_stick: f64, x1: f64) -> (f64, f64) {
    let r = k_stick * x1 * x1;
    (-r, 0.5 * r)
}

/// Flux-weighted mean squared impact velocity of the sticking collisions (|u| < |v_crit|),
/// ⟨u²⟩_s = 4T [1 − e^{−x}(1 + x)]/(1 − e^{−x}) with x = v_crit²/(4T) (ch3 §2.5).
pub fn sticking_u2(temperature: f64, x: f64) -> f64 {
    if x < 1e-8 {
        // Small-x limit: u² averaged over the flux below a small v_crit is v_crit²/2 = 2 T x.
        return 2.0 * temperature * x;
    }
    let e = (-x).exp();
    4.0 * temperature * (1.0 - e * (1.0 + x)) / (1.0 - e)
}

/// Energy of one sticking collision of particles of mass m with normal impact speed² `u2` and
/// centre-of-mass component² `w2`: (lost, dimer translational, dimer rotational), eqs. G.5–G.7.
/// Lost = (m/4) u2: the normal relative degree of freedom is dissipated.
pub fn sticking_energies(m: f64, u2: f64, w2: f64) -> (f64, f64, f64) {
    (0.25 * m * u2, 3.0 * m * w2, 0.5 * m * u2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::cooling::{CoolingTheory, Law};

    #[test]
    fn monomer_and_dimer_fractions_conserve_particles() {
        let th = CoolingTheory::new(0.7, 2.4).unwrap();
        let p = th.at(Law::Present, &[0.1, 0.5, 1.0]);
        for q in &p {
            assert!((q.monomers + 2.0 * q.dimers - 1.0).abs() < 1e-12);
            assert!(q.monomers < 1.0 && q.dimers > 0.0);
        }
        // Early on each sticking collision makes one dimer out of two monomers: x2 ≈ Z/2.
        let early = th.at(Law::Present, &[0.005])[0];
        assert!((early.dimers - 0.5 * early.z).abs() < 0.02 * early.z);
    }

    #[test]
    fn sticking_average_matches_quadrature() {
        let (t, x): (f64, f64) = (1.3, 0.7);
        let v2 = 4.0 * t * x;
        let n = 100000;
        let h = v2.sqrt() / n as f64;
        let (mut a, mut b) = (0.0, 0.0);
        for k in 0..n {
            let u = (k as f64 + 0.5) * h;
            let w = (-u * u / (4.0 * t)).exp();
            a += u * u * u * w;
            b += u * w;
        }
        assert!((sticking_u2(t, x) - a / b).abs() < 1e-6 * a / b);
        assert!((sticking_u2(t, 1e-9) - 2.0 * t * 1e-9).abs() < 1e-15);
    }
}
