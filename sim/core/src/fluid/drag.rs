//! Drag closures of the point-particle (Euler-Lagrange) model, ch8-9 §3.2, in one normalisation:
//! F_d = 3πμD(1 − φ) W F(Re_m, φ), with W the slip (fluid velocity at the particle minus the
//! particle's), Re_m = (1 − φ)|W|D/ν and F = 1/(1 − φ) for an isolated Stokes sphere (so that
//! F_d = 3πμDW). Also the fluctuation-dissipation factors of the HCGSF mean-field ODE (ch8 §4.1).

use serde::Deserialize;

/// A drag closure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Closure {
    /// Stokes: F = 1/(1 − φ).
    Stokes,
    /// Wen-Yu: F = (1 + 0.15 Re_m^0.687)(1 − φ)^−3.65.
    WenYu,
    /// Beetstra, van der Hoef and Kuipers (2007), as OpenFOAM codes it.
    Beetstra,
    /// Tenneti, Garg and Subramaniam (2011), the PUReIBM correlation (0.1 ≤ φ ≤ 0.5, Re_m ≤ 300).
    Tenneti,
    /// The fluctuation dissipation of the HCGSF mean field (ch8-9 §3.2, ch8 §4.1): Koch-Sangani
    /// R_diss with the Wylie-Koch-Ladd finite-Re correction, per particle
    /// F_d = 3πμDW [R_diss + c K |W|D/ν] with c = 3√(2π)/16, so that a Maxwellian of slips
    /// (variance T per component) dissipates at exactly the rate (R_diss + K Re_T) of eq. 8.1.
    KochSangani,
}

/// c of [`Closure::KochSangani`]: ⟨|W|³⟩ = 8√(2/π) T^{3/2} for a Maxwellian against the mean
/// field's 3T · √T per particle, so c = 3/(8√(2/π)) = 3√(2π)/16.
pub const KOCH_SANGANI_MAXWELL: f64 = 0.469_992_801_493_312_6;

impl Closure {
    /// The dimensionless drag F(Re_m, φ).
    pub fn f(self, re_m: f64, phi: f64) -> f64 {
        let e = 1.0 - phi;
        match self {
            Self::Stokes => 1.0 / e,
            Self::WenYu => (1.0 + 0.15 * re_power(re_m)) * e.powf(-3.65),
            Self::Beetstra => {
                let f0 = 10.0 * phi / (e * e) + e * e * (1.0 + 1.5 * phi.sqrt());
                let f1 = if re_m > 0.0 {
                    0.413 * re_m / (24.0 * e * e)
                        * (1.0 / e + 3.0 * phi * e + 8.4 * re_m.powf(-0.343))
                        / (1.0 + 10f64.powf(3.0 * phi) * re_m.powf(-(1.0 + 4.0 * phi) / 2.0))
                } else {
                    0.0
                };
                f0 + f1
            }
            Self::Tenneti => {
                let f_isol = 1.0 + 0.15 * re_power(re_m);
                let f_phi = 5.81 * phi / e.powi(3) + 0.48 * phi.cbrt() / e.powi(4);
                let f_phi_re = phi.powi(3) * re_m * (0.95 + 0.61 * phi.powi(3) / (e * e));
                f_isol / e.powi(3) + f_phi + f_phi_re
            }
            Self::KochSangani => (r_diss(phi) + KOCH_SANGANI_MAXWELL * k_re(phi) * re_m / e) / e,
        }
    }

    /// Drag force on a particle of diameter `d` [N] for slip `w` [m/s] in a fluid of density
    /// `rho_f` and kinematic viscosity `nu`, at local solid fraction `phi`.
    pub fn force(self, w: crate::Vec3, d: f64, rho_f: f64, nu: f64, phi: f64) -> crate::Vec3 {
        let re_m = (1.0 - phi) * w.norm() * d / nu;
        w * (3.0 * std::f64::consts::PI * rho_f * nu * d * (1.0 - phi) * self.f(re_m, phi))
    }
}

/// Re^0.687 of the Schiller-Naumann factor, in single precision: it enters the drag as a
/// correction term, so 1e-7 relative suffices, and the double-precision power is the largest
/// cost of the coupling.
fn re_power(re: f64) -> f64 {
    f64::from((re as f32).powf(0.687))
}

/// A closure at a fixed solid fraction, its φ-only factors computed once (the drag of a
/// homogeneous box is evaluated for every particle and step at the same mean φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragAt {
    closure: Closure,
    phi: f64,
    pre: [f64; 3],
}

impl DragAt {
    /// `closure` at solid fraction `phi`.
    pub fn new(closure: Closure, phi: f64) -> Self {
        let e = 1.0 - phi;
        let pre = match closure {
            Closure::Stokes => [1.0 / e, 0.0, 0.0],
            Closure::WenYu => [e.powf(-3.65), 0.0, 0.0],
            Closure::Beetstra => [0.0; 3],
            Closure::Tenneti => [
                1.0 / e.powi(3),
                5.81 * phi / e.powi(3) + 0.48 * phi.cbrt() / e.powi(4),
                phi.powi(3) * (0.95 + 0.61 * phi.powi(3) / (e * e)),
            ],
            Closure::KochSangani => [
                r_diss(phi) / e,
                KOCH_SANGANI_MAXWELL * k_re(phi) / (e * e),
                0.0,
            ],
        };
        Self { closure, phi, pre }
    }

    /// F(Re_m) at this φ; equal to [`Closure::f`].
    pub fn f(&self, re_m: f64) -> f64 {
        let p = &self.pre;
        match self.closure {
            Closure::Stokes => p[0],
            Closure::WenYu => (1.0 + 0.15 * re_power(re_m)) * p[0],
            Closure::Beetstra => self.closure.f(re_m, self.phi),
            Closure::Tenneti => (1.0 + 0.15 * re_power(re_m)) * p[0] + p[1] + p[2] * re_m,
            Closure::KochSangani => p[0] + p[1] * re_m,
        }
    }

    /// Drag force [N] as [`Closure::force`] at this φ.
    pub fn force(&self, w: crate::Vec3, d: f64, rho_f: f64, nu: f64) -> crate::Vec3 {
        let e = 1.0 - self.phi;
        let re_m = e * w.norm() * d / nu;
        w * (3.0 * std::f64::consts::PI * rho_f * nu * d * e * self.f(re_m))
    }
}

/// Carnahan-Starling contact value g0(φ) = (1 − φ/2)/(1 − φ)³.
pub fn g0(phi: f64) -> f64 {
    (1.0 - 0.5 * phi) / (1.0 - phi).powi(3)
}

/// Koch-Sangani viscous dissipation factor R_diss(φ) with the lubrication cut-off ε_m = 0.01.
pub fn r_diss(phi: f64) -> f64 {
    // φ ln φ → 0 as φ → 0: a particle alone in its cells sees the isolated sphere's R = 1.
    let phi_ln_phi = if phi > 0.0 { phi * phi.ln() } else { 0.0 };
    1.0 + 3.0 * (phi / 2.0).sqrt()
        + 135.0 / 64.0 * phi_ln_phi
        + 11.26 * phi * (1.0 - 5.1 * phi + 16.57 * phi * phi - 21.77 * phi.powi(3))
        - phi * g0(phi) * 0.01f64.ln()
}

/// Wylie-Koch-Ladd finite-Re_T correction K(φ).
pub fn k_re(phi: f64) -> f64 {
    0.096 + 0.142 * phi.powf(0.212) / (1.0 - phi).powf(4.454)
}

/// The HCGSF mean-field coefficients in t* = t√T0/D units (ch8 §4.1, [EXT] reconstruction):
/// A* = (8/√π)(1 − ε²)φ g0 + 36 (ρ_f/ρ_s) K, B* = 36 (ρ_f/ρ_s) R_diss/Re_T0.
pub fn mean_field(phi: f64, eps: f64, density_ratio: f64, re_t0: f64) -> (f64, f64) {
    let a = 8.0 / std::f64::consts::PI.sqrt() * (1.0 - eps * eps) * phi * g0(phi)
        + 36.0 / density_ratio * k_re(phi);
    let b = 36.0 / density_ratio * r_diss(phi) / re_t0;
    (a, b)
}

/// T/T0 of eq. 8.2 at t* for the coefficients (A*, B*) (T0 = 1 in these units).
pub fn mean_field_temperature(a: f64, b: f64, t: f64) -> f64 {
    let x = (-b * t / 2.0).exp();
    b * b * (-b * t).exp() / (b + a * (1.0 - x)).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use std::f64::consts::PI;

    #[test]
    fn closures_give_the_check_values_of_ch8_9_at_phi_0_2() {
        let close = |got: f64, want: f64, tol: f64, what: &str| {
            assert!((got - want).abs() <= tol, "{what}: {got} vs {want}");
        };
        for (re, want) in [(0.01, 4.920), (1.0, 5.209), (30.0, 8.169), (159.0, 15.658)] {
            close(Closure::Tenneti.f(re, 0.2), want, 1e-3, "Tenneti");
        }
        for (re, want) in [(0.01, 4.19), (1.0, 4.25), (30.0, 7.15), (159.0, 17.36)] {
            close(Closure::Beetstra.f(re, 0.2), want, 1e-2, "Beetstra");
        }
        for (re, want) in [(30.0, 5.76), (159.0, 13.28)] {
            close(Closure::WenYu.f(re, 0.2), want, 1e-2, "Wen-Yu");
        }
        close(Closure::Stokes.f(5.0, 0.2), 1.25, 1e-12, "Stokes");
        for c in [
            Closure::Stokes,
            Closure::WenYu,
            Closure::Beetstra,
            Closure::Tenneti,
            Closure::KochSangani,
        ] {
            for phi in [0.05, 0.2, 0.45] {
                let at = DragAt::new(c, phi);
                for re in [0.0, 0.01, 3.0, 159.0] {
                    let (a, b) = (at.f(re), c.f(re, phi));
                    assert!(
                        (a - b).abs() <= 1e-13 * b,
                        "{c:?} φ {phi} Re {re}: {a} vs {b}"
                    );
                }
            }
        }
        // An isolated Stokes sphere: F_d = 3πμDW.
        let f = Closure::Stokes.force(crate::Vec3::new(0.0, 0.0, 2.0), 0.1, 1.2, 1e-5, 0.0);
        close(
            f.z,
            3.0 * std::f64::consts::PI * 1.2e-5 * 0.1 * 2.0,
            1e-18,
            "Stokes force",
        );
    }

    #[test]
    fn koch_sangani_dissipates_a_maxwellian_at_the_rate_of_the_mean_field() {
        // F_d·W averaged over a Maxwellian of slips W (variance T per component) must equal
        // 3πμD · 3T (R_diss + K Re_T), Re_T = D√T/ν: the rate of eq. 8.1 (ch8 §4.1). Radial
        // quadrature of 4π s² f(s) F_d(s) s with the Maxwell density f.
        let (rho_f, nu, d, phi) = (1.2, 1.5e-5, 1e-3, 0.2);
        assert!((KOCH_SANGANI_MAXWELL - 3.0 * (2.0 * PI).sqrt() / 16.0).abs() < 1e-15);
        for t in [1e-6, 4e-4, 1e-2] {
            let sigma = f64::sqrt(t);
            let (n, s_max) = (200_000, 12.0 * sigma);
            let ds = s_max / n as f64;
            let mut mean = 0.0;
            for i in 1..n {
                let s = i as f64 * ds;
                let density =
                    4.0 * PI * s * s * (-s * s / (2.0 * t)).exp() / (2.0 * PI * t).powf(1.5);
                let f = Closure::KochSangani.force(Vec3::new(s, 0.0, 0.0), d, rho_f, nu, phi);
                mean += density * f.x * s * ds;
            }
            let re_t = d * sigma / nu;
            let want = 3.0 * PI * rho_f * nu * d * 3.0 * t * (r_diss(phi) + k_re(phi) * re_t);
            assert!(
                (mean / want - 1.0).abs() < 1e-9,
                "T {t}: Re_T {re_t}, {mean} vs {want}"
            );
        }
        // An empty neighbourhood (a local φ of 0) is the isolated Stokes sphere, not NaN.
        close_to(r_diss(0.0), 1.0, 0.0);
        close_to(Closure::KochSangani.f(0.0, 0.0), 1.0, 0.0);
        // Stokes limit: 3πμD R_diss W.
        close_to(
            (1.0 - phi) * Closure::KochSangani.f(0.0, phi),
            r_diss(phi),
            1e-12,
        );
    }

    #[test]
    fn mean_field_coefficients_and_temperature_of_ch8_table_8_1() {
        close_to(g0(0.2), 1.758, 1e-3);
        close_to(r_diss(0.2), 3.944, 1e-3);
        close_to(k_re(0.2), 0.369, 1e-3);
        let (a1, b) = mean_field(0.2, 1.0, 1000.0, 3.0);
        let (a08, _) = mean_field(0.2, 0.8, 1000.0, 3.0);
        close_to(b, 0.0473, 1e-4);
        close_to(a1, 0.0133, 1e-4);
        close_to(a08, 0.5845, 1e-4);
        for (t, want) in [(10.0, 0.555), (20.0, 0.317), (50.0, 0.066), (100.0, 0.0056)] {
            let got = mean_field_temperature(a1, b, t);
            assert!(
                (got / want - 1.0).abs() < 0.01,
                "ε = 1, t* = {t}: {got} vs {want}"
            );
        }
        for (t, want) in [
            (10.0, 0.048),
            (20.0, 0.012),
            (50.0, 0.0010),
            (100.0, 5.9e-5),
        ] {
            let got = mean_field_temperature(a08, b, t);
            assert!(
                (got / want - 1.0).abs() < 0.05,
                "ε = 0.8, t* = {t}: {got} vs {want}"
            );
        }
    }

    fn close_to(got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol, "{got} vs {want}");
    }
}
