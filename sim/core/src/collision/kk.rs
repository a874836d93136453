//! The (p, q) similarity ODE of ch2 §5.3–5.4, integrated to high accuracy (RK4, fine steps,
//! cubic-Hermite location of the contact end):
//!
//!   y'' + y^q − c + D y^p y' = 0,  y(0) = 0,  y'(0) = v0.
//!
//! Non-cohesive KK (c = 0, q = 3/2, p = 1/2, D = β, v0 = 1): η of §5.4, ε_KK(β) and t*_c k*^{2/5}.
//! Cohesive (c = 1, v0 = sqrt(2/Π), D = β_gen (Π/2)^{(2p+1−q)/(2(q+1))}): w of §5.3; for KK
//! D = β (Π/2)^{1/10} and t*_c k*^{2/5} = s_c/(Π/2)^{1/10}.

use super::roots::bisect_log;
use super::ContactOutcome;

/// Exponents and constants of one similarity problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Elastic exponent q.
    pub q: f64,
    /// Damping exponent p.
    pub p: f64,
    /// Damping group D.
    pub d: f64,
    /// Cohesive constant c (0 or 1).
    pub c: f64,
    /// Entry speed y'(0).
    pub v0: f64,
}

impl Similarity {
    #[inline]
    fn acc(&self, y: f64, v: f64) -> f64 {
        let y = y.max(0.0);
        if self.q == 1.5 && self.p == 0.5 {
            // KK exponents: sqrt is exact and far cheaper than powf.
            let r = y.sqrt();
            -(y * r - self.c + self.d * r * v)
        } else {
            -(y.powf(self.q) - self.c + self.d * y.powf(self.p) * v)
        }
    }

    /// Integrates one contact: ε = −y'(s_c)/v0, scaled time s_c; stuck when y' turns positive
    /// again before y returns to 0 (the damped oscillation never reaches y = 0 afterwards).
    pub fn solve(&self) -> ContactOutcome {
        // Time scale of the elastic rebound: y_max/v0 with y_max from energy; cohesion adds O(1).
        let y_max = ((self.q + 1.0) * 0.5 * self.v0 * self.v0).powf(1.0 / (self.q + 1.0));
        let scale = (y_max / self.v0).min(1.0);
        let h = scale / 20000.0;
        let max_steps = (200.0 / h) as u64 + 4_000_000;
        let (mut y, mut v, mut s) = (0.0f64, self.v0, 0.0f64);
        let mut went_down = false;
        for _ in 0..max_steps {
            let (y0, v0, a0) = (y, v, self.acc(y, v));
            let k1y = v;
            let k1v = a0;
            let k2y = v + 0.5 * h * k1v;
            let k2v = self.acc(y + 0.5 * h * k1y, k2y);
            let k3y = v + 0.5 * h * k2v;
            let k3v = self.acc(y + 0.5 * h * k2y, k3y);
            let k4y = v + h * k3v;
            let k4v = self.acc(y + h * k3y, k4y);
            y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            s += h;
            if v < 0.0 {
                went_down = true;
            } else if went_down && y > 0.0 {
                return ContactOutcome {
                    epsilon: 0.0,
                    t_scaled: f64::INFINITY,
                    stuck: true,
                };
            }
            if y <= 0.0 && went_down {
                // Cubic Hermite on [s − h, s] for y(θ) = 0, then the velocity there.
                let herm = |t: f64| {
                    let (t2, t3) = (t * t, t * t * t);
                    (2.0 * t3 - 3.0 * t2 + 1.0) * y0
                        + (t3 - 2.0 * t2 + t) * h * v0
                        + (-2.0 * t3 + 3.0 * t2) * y
                        + (t3 - t2) * h * v
                };
                let theta = super::roots::bisect(herm, 0.0, 1.0);
                let dherm = |t: f64| {
                    let t2 = t * t;
                    ((6.0 * t2 - 6.0 * t) * y0
                        + (3.0 * t2 - 4.0 * t + 1.0) * h * v0
                        + (-6.0 * t2 + 6.0 * t) * y
                        + (3.0 * t2 - 2.0 * t) * h * v)
                        / h
                };
                let v_end = dherm(theta);
                return ContactOutcome {
                    epsilon: -v_end / self.v0,
                    t_scaled: s - h + theta * h,
                    stuck: false,
                };
            }
        }
        ContactOutcome {
            epsilon: 0.0,
            t_scaled: f64::INFINITY,
            stuck: true,
        }
    }
}

/// Non-cohesive KK at β = k*^{2/5} b*: ε_KK and t*_c k*^{2/5} (ch2 T6).
pub fn restitution(beta: f64) -> ContactOutcome {
    Similarity {
        q: 1.5,
        p: 0.5,
        d: beta,
        c: 0.0,
        v0: 1.0,
    }
    .solve()
}

/// β that gives the non-cohesive restitution `eps` ∈ (0, 1] (inverse of ε_KK(β), monotone).
pub fn beta_from_restitution(eps: f64) -> f64 {
    if eps >= 1.0 {
        return 0.0;
    }
    bisect_log(|b| restitution(b).epsilon > eps, 1e-9, 1e4, 60)
}

/// Cohesive KK contact at (β, Π) (ch2 §5.4); `t_scaled` is t*_c k*^{2/5}.
pub fn contact(beta: f64, pi: f64) -> ContactOutcome {
    let sim = Similarity {
        q: 1.5,
        p: 0.5,
        d: beta * (0.5 * pi).powf(0.1),
        c: 1.0,
        v0: (2.0 / pi).sqrt(),
    };
    let mut o = sim.solve();
    o.epsilon = o.epsilon.max(0.0);
    o.t_scaled /= (0.5 * pi).powf(0.1);
    o
}

/// Critical Π for contact sticking of KK at β (ch2 T7).
pub fn pi_crit(beta: f64) -> f64 {
    bisect_log(|p| !contact(beta, p).stuck, 1e-5, 1e4, 45)
}

/// General (p, q) cohesive contact with β_gen = b* k*^{(q−p)/(q+1)} (ch2 §5.3).
pub fn contact_general(q: f64, p: f64, beta_gen: f64, pi: f64) -> ContactOutcome {
    let d = beta_gen * (0.5 * pi).powf((2.0 * p + 1.0 - q) / (2.0 * (q + 1.0)));
    Similarity {
        q,
        p,
        d,
        c: 1.0,
        v0: (2.0 / pi).sqrt(),
    }
    .solve()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ch2 T6: ε_KK(β) and t*_c k*^{2/5}, within 0.5 % (the table itself is to 1e-6).
    #[test]
    fn t6_kk_table() {
        let rows = [
            (0.001, 0.998847, f64::NAN),
            (0.01, 0.988545, f64::NAN),
            (0.05, 0.944260, 3.2372),
            (0.1, 0.892148, 3.2573),
            (0.2, 0.797550, 3.3008),
            (0.3, 0.714045, 3.3487),
            (0.5, 0.573825, 3.4583),
            (0.7, 0.461466, 3.5884),
            (1.0, 0.331165, 3.8285),
        ];
        for (beta, eps, tc) in rows {
            let o = restitution(beta);
            println!(
                "beta {beta}: eps {:.6} (note {eps}), tc {:.4} (note {tc})",
                o.epsilon, o.t_scaled
            );
            assert!((o.epsilon / eps - 1.0).abs() < 1e-4, "beta {beta}");
            if tc.is_finite() {
                assert!((o.t_scaled / tc - 1.0).abs() < 1e-3, "beta {beta} tc");
            }
        }
        // Elastic Hertz contact time 3.2180 (ch2 T6).
        assert!((restitution(0.0).t_scaled - 3.2180).abs() < 2e-4);
        // Inverse.
        assert!((beta_from_restitution(0.714045) - 0.3).abs() < 1e-4);
    }

    /// ch2 T7: KK Π_crit, within 0.5 %.
    #[test]
    fn t7_kk_pi_crit() {
        for (beta, want) in [
            (0.05, 5.45),
            (0.1, 2.64),
            (0.2, 1.177),
            (0.3, 0.687),
            (0.5, 0.310),
            (0.7, 0.163),
            (1.0, 0.070),
        ] {
            let got = pi_crit(beta);
            println!("beta {beta}: Pi_crit {got:.4} (note {want})");
            assert!(
                (got / want - 1.0).abs() < 5e-3,
                "beta {beta}: {got} vs {want}"
            );
        }
    }

    /// The general form with LSD exponents reproduces the closed-form LSD solution.
    #[test]
    fn general_form_matches_lsd_closed_form() {
        let eps = 0.9;
        let zeta = crate::effects::damping_ratio_from_restitution(eps);
        for pi in [0.01, 0.5, 2.0] {
            let g = contact_general(1.0, 0.0, 2.0 * zeta, pi);
            let e = super::super::lsd_exact::contact(eps, pi);
            assert!(
                (g.epsilon - e.epsilon).abs() < 1e-6,
                "pi {pi}: {} vs {}",
                g.epsilon,
                e.epsilon
            );
        }
    }
}
