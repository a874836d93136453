//! Mean-field cooling laws of a cohesive granular gas on the time axis s = t/τ_Haff:
//! θ' = −2 θ^{3/2} F(θ)/(1 − ε²) with F = 1 − ε² (Haff), F = 1 − ε² e^{−κ/θ} (present theory,
//! ch3 eq. 3.6 with the sign of eq. 3.5 corrected), F = (1 − ε²)(2 − e^{−|Ha0|/(2θ)}) (Müller &
//! Luding, eq. 3.7); the coordination number Z' = 6 θ^{1/2}(1 − e^{−κ/θ})/(1 − ε²) (eq. 3.8) and
//! the collisions per particle C' = 6 θ^{1/2}/(1 − ε²).
//!
//! Note: ch3 §2.3–2.7 (algorithm §2.6, quadrature §2.7, regression values §5.2, ratio map §5.3).
//! Parameters: restitution ε ∈ [0, 1), |Ha0| ≥ 0 (stored as a magnitude; ch3 writes Ha0 < 0),
//! κ = v_crit²/(4 T0) = |Ha0| (1 − ε²)/(4 ε²). Validity: molecular chaos, monomer-monomer
//! collisions dominant, i.e. up to the breakdown time where ⟨Z⟩ = 1 (ch3 §2.5); l_well ≪ D.
//! The ODE is not stiff (ch3 §6 item 12): RK4 at ds = 1e-4 reproduces §5.2 to better than 1e-5.
//! References: Haff 1983; Müller & Luding 2011; Murphy & Subramaniam 2015.

use super::population;

/// Which cooling law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// Haff's law with ε (no cohesion).
    Haff,
    /// Short-range cohesive law, ch3 eq. 3.6.
    Present,
    /// Müller-Luding long-range law, ch3 eq. 3.7.
    Muller,
}

impl Law {
    /// All three, in the order tables print them.
    pub const ALL: [Law; 3] = [Law::Haff, Law::Present, Law::Muller];

    /// Column name.
    pub fn name(self) -> &'static str {
        match self {
            Law::Haff => "haff",
            Law::Present => "present",
            Law::Muller => "muller",
        }
    }
}

/// Inputs outside the theory's range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    /// ε must lie in [0, 1): the Haff time is infinite for elastic spheres.
    #[error("restitution {0} is out of range for the cooling theory; allowed: [0, 1)")]
    Restitution(f64),
    /// |Ha0| must be finite and ≥ 0.
    #[error("|Ha0| = {0} is out of range; allowed: >= 0 (the magnitude of ch3's negative Ha0)")]
    Hamaker(f64),
}

/// State of the theory at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// s = t/τ_Haff.
    pub s: f64,
    /// θ = T/T0.
    pub theta: f64,
    /// Quality factor Q = θ (1 + s)² (θ against Haff with the same ε).
    pub q: f64,
    /// Coordination number ⟨Z⟩ from eq. 3.8 (sticking collisions per particle).
    pub z: f64,
    /// Collisions per particle C = ∫ω dt.
    pub c: f64,
    /// Monomer number fraction n1/n of the App. G balance (monomer-monomer kernel only).
    pub monomers: f64,
    /// Dimer number fraction n2/n.
    pub dimers: f64,
}

/// The cooling theory for one gas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoolingTheory {
    /// Restitution ε.
    pub eps: f64,
    /// |Ha0| at T0.
    pub ha0: f64,
    /// κ = v_crit²/(4 T0) (ch3 §2.3).
    pub kappa: f64,
    /// Integration step in s.
    pub ds: f64,
}

impl CoolingTheory {
    /// Theory for restitution `eps` and well strength `ha0` = |Ha0|.
    pub fn new(eps: f64, ha0: f64) -> Result<Self, TheoryError> {
        if !(0.0..1.0).contains(&eps) {
            return Err(TheoryError::Restitution(eps));
        }
        if !(ha0.is_finite() && ha0 >= 0.0) {
            return Err(TheoryError::Hamaker(ha0));
        }
        // ε = 0 with cohesion: every approaching pair sticks (κ = ∞, ch3 §2.6 edge case).
        let kappa = if ha0 == 0.0 {
            0.0
        } else if eps == 0.0 {
            f64::INFINITY
        } else {
            ha0 * (1.0 - eps * eps) / (4.0 * eps * eps)
        };
        Ok(Self {
            eps,
            ha0,
            kappa,
            ds: 1e-4,
        })
    }

    /// |Ha_crit,p| = ε²/(1 − ε²) (ch3 §1.1).
    pub fn ha_crit(&self) -> f64 {
        self.eps * self.eps / (1.0 - self.eps * self.eps)
    }

    /// |Ha|(θ) = |Ha0|/θ.
    pub fn ha(&self, theta: f64) -> f64 {
        self.ha0 / theta
    }

    /// v_crit/√(2 T) = −√(2κ/θ) (ch3 §2.6 step 4).
    pub fn v_crit_scaled(&self, theta: f64) -> f64 {
        -(2.0 * self.kappa / theta).sqrt()
    }

    /// Flux-weighted sticking probability of an approaching contact, P_s = 1 − e^{−κ/θ}
    /// (ch3 §2.5).
    pub fn sticking_probability(&self, theta: f64) -> f64 {
        if theta <= 0.0 {
            return 1.0;
        }
        1.0 - (-self.kappa / theta).exp()
    }

    /// The bracket F(θ) of the law (ch3 §2.6 step 3); rate/Haff = F/(1 − ε²).
    pub fn rate_factor(&self, law: Law, theta: f64) -> f64 {
        let e2 = self.eps * self.eps;
        match law {
            Law::Haff => 1.0 - e2,
            Law::Present => 1.0 - e2 * (1.0 - self.sticking_probability(theta)),
            Law::Muller => {
                // Guard θ → 0: e^{−|Ha0|/(2θ)} → 0 (ch3 §6 item 12).
                let x = if theta > 0.0 {
                    (-self.ha0 / (2.0 * theta)).exp()
                } else {
                    0.0
                };
                (1.0 - e2) * (2.0 - x)
            }
        }
    }

    fn rhs(&self, law: Law, y: &[f64; 5]) -> [f64; 5] {
        let th = y[0].max(0.0);
        let inv = 1.0 / (1.0 - self.eps * self.eps);
        let sq = th.sqrt();
        let ps = self.sticking_probability(th);
        let (d1, d2) = population::rates(6.0 * inv * sq * ps, y[3]);
        [
            -2.0 * th * sq * self.rate_factor(law, th) * inv,
            6.0 * inv * sq * ps,
            6.0 * inv * sq,
            d1,
            d2,
        ]
    }

    fn rk4(&self, law: Law, y: &mut [f64; 5], h: f64) {
        let add = |a: &[f64; 5], b: &[f64; 5], f: f64| -> [f64; 5] {
            std::array::from_fn(|k| a[k] + f * b[k])
        };
        let k1 = self.rhs(law, y);
        let k2 = self.rhs(law, &add(y, &k1, h / 2.0));
        let k3 = self.rhs(law, &add(y, &k2, h / 2.0));
        let k4 = self.rhs(law, &add(y, &k3, h));
        for k in 0..5 {
            y[k] += h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
        }
    }

    fn point(s: f64, y: &[f64; 5]) -> Point {
        Point {
            s,
            theta: y[0],
            q: y[0] * (1.0 + s) * (1.0 + s),
            z: y[1],
            c: y[2],
            monomers: y[3],
            dimers: y[4],
        }
    }

    /// The law's state at each of `times` (s = t/τ_Haff, any order, ≥ 0).
    pub fn at(&self, law: Law, times: &[f64]) -> Vec<Point> {
        let mut order: Vec<usize> = (0..times.len()).collect();
        order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
        let mut out = vec![Self::point(0.0, &[1.0, 0.0, 0.0, 1.0, 0.0]); times.len()];
        let mut y = [1.0, 0.0, 0.0, 1.0, 0.0];
        let mut s = 0.0;
        for k in order {
            let target = times[k].max(0.0);
            while s < target {
                let h = self.ds.min(target - s);
                self.rk4(law, &mut y, h);
                s += h;
                if target - s < 1e-14 {
                    s = target;
                }
            }
            out[k] = Self::point(target, &y);
        }
        out
    }

    /// The present theory's breakdown time s_b where ⟨Z⟩ = 1 (ch3 §2.5), searched up to `s_max`.
    pub fn breakdown_time(&self, s_max: f64) -> Option<f64> {
        let mut y = [1.0, 0.0, 0.0, 1.0, 0.0];
        let mut s = 0.0;
        while s < s_max {
            let prev = (s, y);
            self.rk4(Law::Present, &mut y, self.ds);
            s += self.ds;
            if y[1] >= 1.0 {
                // Refine inside the last step by bisection on the step length.
                let (mut lo, mut hi) = (0.0, self.ds);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let mut t = prev.1;
                    self.rk4(Law::Present, &mut t, mid);
                    if t[1] >= 1.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(prev.0 + 0.5 * (lo + hi));
            }
        }
        None
    }
}

/// Ratio of the instantaneous cooling rates of eq. 3.6 and eq. 3.7 at |Ha| (ch3 §5.3, Fig. 3.1b).
pub fn rate_ratio(eps: f64, ha: f64) -> Result<f64, TheoryError> {
    let th = CoolingTheory::new(eps, ha)?;
    Ok(th.rate_factor(Law::Present, 1.0) / th.rate_factor(Law::Muller, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance: 1e-4 relative, or half a unit of the last digit the note prints.
    fn close(got: f64, want: f64, decimals: i32) -> bool {
        let tol = (1e-4 * want.abs()).max(0.5 * 10f64.powi(-decimals));
        let ok = (got - want).abs() <= tol;
        if !ok {
            eprintln!("got {got}, want {want} (tol {tol})");
        }
        ok
    }

    fn check(eps: f64, ha0: f64, law: Law, s: &[f64], theta: &[(f64, i32)], q: &[(f64, i32)]) {
        let th = CoolingTheory::new(eps, ha0).unwrap();
        let p = th.at(law, s);
        for k in 0..s.len() {
            assert!(
                close(p[k].theta, theta[k].0, theta[k].1),
                "theta at s={}",
                s[k]
            );
            assert!(close(p[k].q, q[k].0, q[k].1), "Q at s={}", s[k]);
        }
    }

    #[test]
    fn rate_factors_of_5_2() {
        // (eps, |Ha0|, kappa, v_crit/sqrt(2T0), present/Haff, Muller/Haff)
        let rows = [
            (0.97, 0.049, 7.6945e-4, -0.0392, 1.01225, 1.02420),
            (0.97, 0.398, 6.2498e-3, -0.1118, 1.09919, 1.18045),
            (0.7, 0.24, 0.062449, -0.3534, 1.05816, 1.11308),
            (0.7, 2.4, 0.62449, -1.1176, 1.44625, 1.69881),
        ];
        for (eps, ha0, kappa, vc, pres, mul) in rows {
            let th = CoolingTheory::new(eps, ha0).unwrap();
            let haff = th.rate_factor(Law::Haff, 1.0);
            assert!((th.kappa / kappa - 1.0).abs() < 1e-4, "kappa {}", th.kappa);
            assert!((th.v_crit_scaled(1.0) - vc).abs() < 5e-5);
            assert!(close(th.rate_factor(Law::Present, 1.0) / haff, pres, 5));
            assert!(close(th.rate_factor(Law::Muller, 1.0) / haff, mul, 5));
        }
        assert!((CoolingTheory::new(0.97, 1.0).unwrap().ha_crit() - 15.9205).abs() < 1e-4);
        assert!((CoolingTheory::new(0.7, 1.0).unwrap().ha_crit() - 0.96078).abs() < 1e-5);
    }

    #[test]
    fn dilute_weak_table_of_5_2() {
        let s = [0.5, 1.0, 2.0, 5.0];
        check(
            0.97,
            0.049,
            Law::Present,
            &s,
            &[(0.43872, 5), (0.24290, 5), (0.10335, 5), (0.02011, 5)],
            &[(0.9871, 4), (0.9716, 4), (0.9302, 4), (0.7240, 4)],
        );
        check(
            0.97,
            0.049,
            Law::Muller,
            &s,
            &[(0.43324, 5), (0.23631, 5), (0.096809, 6), (0.016916, 6)],
            &[(0.9748, 4), (0.9453, 4), (0.8713, 4), (0.6090, 4)],
        );
        let th = CoolingTheory::new(0.97, 0.049).unwrap();
        let z: Vec<f64> = th.at(Law::Present, &s).iter().map(|p| p.z).collect();
        for (g, (w, d)) in z
            .iter()
            .zip([(0.04896, 5), (0.1179, 4), (0.3177, 4), (1.468, 3)])
        {
            assert!(close(*g, w, d));
        }
        let sb = th.breakdown_time(10.0).unwrap();
        assert!(close(sb, 4.0367, 4));
        let p = th.at(Law::Present, &[sb])[0];
        assert!(close(p.theta, 0.03163, 5) && close(p.c, 159.4, 1));
    }

    #[test]
    fn dilute_strong_table_of_5_2() {
        let s = [0.5, 1.0, 2.0];
        check(
            0.97,
            0.398,
            Law::Present,
            &s,
            &[(0.39899, 5), (0.19492, 5), (0.055197, 6)],
            &[(0.8977, 4), (0.7797, 4), (0.4968, 4)],
        );
        check(
            0.97,
            0.398,
            Law::Muller,
            &s,
            &[(0.36910, 5), (0.17031, 5), (0.054275, 6)],
            &[(0.8305, 4), (0.6812, 4), (0.4885, 4)],
        );
        let th = CoolingTheory::new(0.97, 0.398).unwrap();
        let sb = th.breakdown_time(10.0).unwrap();
        assert!(close(sb, 0.9961, 4));
        let p = th.at(Law::Present, &[sb])[0];
        assert!(close(p.theta, 0.1959, 4) && close(p.c, 66.8, 1));
    }

    #[test]
    fn moderately_dilute_weak_table_of_5_2() {
        let s = [0.2, 0.5, 1.0, 2.0];
        check(
            0.7,
            0.24,
            Law::Present,
            &s,
            &[(0.67831, 5), (0.41808, 5), (0.21869, 5), (0.081137, 6)],
            &[(0.9768, 4), (0.9407, 4), (0.8748, 4), (0.7302, 4)],
        );
        check(
            0.7,
            0.24,
            Law::Muller,
            &s,
            &[(0.66347, 5), (0.39491, 5), (0.19397, 5), (0.06451, 5)],
            &[(0.9554, 4), (0.8886, 4), (0.7759, 4), (0.5806, 4)],
        );
        let th = CoolingTheory::new(0.7, 0.24).unwrap();
        let z: Vec<f64> = th.at(Law::Present, &s).iter().map(|p| p.z).collect();
        for (g, w) in z.iter().zip([0.1565, 0.4429, 1.050, 2.660]) {
            assert!(close(*g, w, if w < 1.0 { 4 } else { 3 }));
        }
        let sb = th.breakdown_time(10.0).unwrap();
        assert!(close(sb, 0.9630, 4));
        let p = th.at(Law::Present, &[sb])[0];
        assert!(close(p.theta, 0.2283, 4) && close(p.c, 7.73, 2));
    }

    #[test]
    fn moderately_dilute_strong_table_of_5_2() {
        let s = [0.1, 0.2, 0.5, 1.0, 1.07];
        check(
            0.7,
            2.4,
            Law::Present,
            &s,
            &[
                (0.75707, 5),
                (0.58463, 5),
                (0.29803, 5),
                (0.12846, 5),
                (0.11673, 5),
            ],
            &[
                (0.9161, 4),
                (0.8419, 4),
                (0.6706, 4),
                (0.5138, 4),
                (0.5002, 4),
            ],
        );
        check(
            0.7,
            2.4,
            Law::Muller,
            &s,
            &[
                (0.72353, 5),
                (0.53990, 5),
                (0.26369, 5),
                (0.11519, 5),
                (0.10498, 5),
            ],
            &[
                (0.8755, 4),
                (0.7775, 4),
                (0.5933, 4),
                (0.4608, 4),
                (0.4498, 4),
            ],
        );
        let th = CoolingTheory::new(0.7, 2.4).unwrap();
        let z: Vec<f64> = th.at(Law::Present, &s).iter().map(|p| p.z).collect();
        for (g, w) in z.iter().zip([0.5618, 1.146, 2.900, 5.359, 5.646]) {
            assert!(close(*g, w, if w < 1.0 { 4 } else { 3 }));
        }
        let sb = th.breakdown_time(10.0).unwrap();
        assert!(close(sb, 0.1753, 4));
        let p = th.at(Law::Present, &[sb])[0];
        assert!(close(p.theta, 0.6221, 4) && close(p.c, 1.83, 2));
        // V2: v_crit/sqrt(2T) = -1.12 initially; -3.6 corresponds to theta = 0.0964.
        assert!((th.v_crit_scaled(1.0) + 1.1176).abs() < 1e-4);
        assert!((th.v_crit_scaled(0.0964) + 3.6).abs() < 2e-3);
    }

    #[test]
    fn haff_is_the_cohesionless_limit_v1() {
        let th = CoolingTheory::new(0.7, 0.0).unwrap();
        for law in Law::ALL {
            let p = th.at(law, &[0.3, 1.07, 4.0]);
            for q in &p {
                assert!((q.theta - super::super::enskog::haff_theta(q.s)).abs() < 1e-10);
                assert_eq!(q.z, 0.0);
            }
        }
        let p = th.at(Law::Haff, &[1.07])[0];
        assert!(close(p.c, 8.56, 2));
    }

    #[test]
    fn limits_of_v7() {
        for eps in [0.5, 0.7, 0.9] {
            let ha = 1e-4;
            let th = CoolingTheory::new(eps, ha).unwrap();
            let haff = th.rate_factor(Law::Haff, 1.0);
            let p = th.rate_factor(Law::Present, 1.0) / haff - 1.0;
            let m = th.rate_factor(Law::Muller, 1.0) / haff - 1.0;
            assert!((p / ha - 0.25).abs() < 1e-3, "present slope {}", p / ha);
            assert!((m / ha - 0.5).abs() < 1e-3, "muller slope {}", m / ha);
            let strong = CoolingTheory::new(eps, 1e4).unwrap();
            let h = strong.rate_factor(Law::Haff, 1.0);
            assert!((strong.rate_factor(Law::Muller, 1.0) / h - 2.0).abs() < 1e-9);
            let full = 1.0 / (1.0 - eps * eps);
            assert!((strong.rate_factor(Law::Present, 1.0) / h - full).abs() < 1e-6);
        }
    }

    #[test]
    fn ratio_map_of_5_3() {
        let ha = [-0.01, -0.1, -0.5, -1.0, -2.4, -5.0, -10.0, -100.0];
        let rows: [(f64, [f64; 8]); 6] = [
            (
                0.10,
                [
                    0.9972, 0.9623, 0.8271, 0.7249, 0.5946, 0.5267, 0.5068, 0.5051,
                ],
            ),
            (
                0.50,
                [
                    0.9975, 0.9765, 0.9042, 0.8438, 0.7524, 0.6911, 0.6688, 0.6667,
                ],
            ),
            (
                0.70,
                [
                    0.9975, 0.9770, 0.9148, 0.8756, 0.8513, 0.8860, 0.9480, 0.9804,
                ],
            ),
            (
                0.90,
                [
                    0.9975, 0.9773, 0.9197, 0.8919, 0.9181, 1.0863, 1.4506, 2.6255,
                ],
            ),
            (
                0.97,
                [
                    0.9975, 0.9773, 0.9208, 0.8956, 0.9353, 1.1482, 1.6624, 6.8047,
                ],
            ),
            (
                0.99,
                [
                    0.9975, 0.9773, 0.9211, 0.8966, 0.9397, 1.1649, 1.7246, 10.3025,
                ],
            ),
        ];
        for (eps, want) in rows {
            for (h, w) in ha.iter().zip(want) {
                let r = rate_ratio(eps, -h).unwrap();
                assert!(close(r, w, 4), "eps {eps} Ha {h}: {r} vs {w}");
            }
        }
    }

    #[test]
    fn quadrature_forms_of_2_7_agree_with_the_ode() {
        // s(θ) and Z(θ) by Simpson quadrature against the RK4 solution at θ(s = 1).
        let th = CoolingTheory::new(0.7, 2.4).unwrap();
        let p = th.at(Law::Present, &[1.0])[0];
        let e2 = 0.49;
        let simpson = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
            let n = 20000;
            let h = (b - a) / n as f64;
            (0..=n)
                .map(|k| {
                    let w = if k == 0 || k == n {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * f(a + k as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        let k = th.kappa;
        let s = 0.5
            * (1.0 - e2)
            * simpson(
                &|t| t.powf(-1.5) / (1.0 - e2 * (-k / t).exp()),
                p.theta,
                1.0,
            );
        let z = 3.0
            * simpson(
                &|t| (1.0 - (-k / t).exp()) / (t * (1.0 - e2 * (-k / t).exp())),
                p.theta,
                1.0,
            );
        assert!((s - 1.0).abs() < 1e-8, "s {s}");
        assert!((z - p.z).abs() < 1e-8, "z {z} vs {}", p.z);
    }

    #[test]
    fn bad_inputs_are_named() {
        assert_eq!(
            CoolingTheory::new(1.0, 0.1),
            Err(TheoryError::Restitution(1.0))
        );
        assert!(CoolingTheory::new(0.5, -1.0).is_err());
        // eps = 0 with cohesion: everything sticks, the law is Haff with eps = 0.
        let th = CoolingTheory::new(0.0, 1.0).unwrap();
        assert_eq!(th.rate_factor(Law::Present, 0.5), 1.0);
    }
}
