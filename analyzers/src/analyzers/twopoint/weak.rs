//! The weak-form (test-function) estimator of the isotropic pair budgets (ch7 §7.7). With C¹
//! bumps φ_k(r) = cos²(π(r − r_k)/2h) on |r − r_k| < h, nodes h apart (a partition of unity),
//! the pair sums B_k[Q] = Σ_{i<j} φ_k(r_ij) Q obey, for every trajectory,
//!
//!   dB_k[Q]/dt = Σ [ φ_k' w_r Q  +  φ_k w·∂Q/∂r  +  Σ_c φ_k A^c·∂Q/∂w ]
//!                   (flux)          (geometric)      (acceleration, per channel c)
//!
//! for Q = 1, w_r, w_r², w_⊥², |w|² (the integrands of the ch7 §7.7 table). Integrated in time
//! (trapezoid over frames) the terms close the change of B_k to the integration error of the
//! frame cadence: O(Δt²) under velocity Verlet. E[2 B_k[Q]] = ∫ φ_k n⁽²⁾⟨Q|r⟩ d³r, so n_k =
//! 2 B_k[1]/V_k with V_k = 4π[h r_k² + h³(1/3 − 2/π²)].

use super::inputs::{PairState, NC};
use std::f64::consts::PI;

/// Moments Q of the isotropic budgets, in output order.
pub const MOMENTS: [&str; 5] = ["1", "w_r", "w_r2", "w_perp2", "w2"];
/// Moment count.
pub const NQ: usize = MOMENTS.len();
/// Terms per node and moment: B, flux, geometric, then one per channel.
pub const NT: usize = 3 + NC;

/// The cos² nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Nodes {
    /// Node centres r_k [m].
    pub centre: Vec<f64>,
    /// Half-width h = spacing [m].
    pub h: f64,
}

impl Nodes {
    /// Nodes r_k = k h, k = 1.., with support inside (0, r_max].
    pub fn new(h: f64, r_max: f64) -> Self {
        let k_max = ((r_max / h).floor() as usize).saturating_sub(1).max(1);
        Self {
            centre: (1..=k_max).map(|k| k as f64 * h).collect(),
            h,
        }
    }

    /// The outer edge of the last support.
    pub fn r_top(&self) -> f64 {
        self.centre.last().copied().unwrap_or(0.0) + self.h
    }

    /// ∫ φ_k d³r.
    pub fn volume(&self, k: usize) -> f64 {
        let (r, h) = (self.centre[k], self.h);
        4.0 * PI * (h * r * r + h.powi(3) * (1.0 / 3.0 - 2.0 / (PI * PI)))
    }

    /// The (at most two) nodes whose support holds r, with φ and φ'.
    pub fn at(&self, r: f64) -> [(usize, f64, f64); 2] {
        let mut out = [(usize::MAX, 0.0, 0.0); 2];
        let x = r / self.h;
        let k0 = x.floor() as isize; // nodes k0 (index k0−1) and k0+1 (index k0)
        let mut n = 0;
        for kk in [k0, k0 + 1] {
            if kk < 1 || kk as usize > self.centre.len() {
                continue;
            }
            let u = PI * (r - kk as f64 * self.h) / (2.0 * self.h);
            if u.abs() < 0.5 * PI {
                let c = u.cos();
                out[n] = (
                    kk as usize - 1,
                    c * c,
                    -(2.0 * u).sin() * PI / (2.0 * self.h),
                );
                n += 1;
            }
        }
        out
    }
}

/// Per node: [moment][term] sums at one instant.
pub type NodeSums = Vec<[[f64; NT]; NQ]>;

/// Adds one pair to the node sums.
pub fn add_pair(nodes: &Nodes, sums: &mut NodeSums, p: &PairState) {
    if p.r <= 0.0 {
        return;
    }
    let w_r = p.w_r();
    let w2 = p.w.norm_squared();
    let wp2 = (w2 - w_r * w_r).max(0.0);
    let inv_r = 1.0 / p.r;
    // Q, flux integrand (× φ'), geometric integrand (× φ), and per channel ∂Q/∂w · A (× φ).
    let q = [1.0, w_r, w_r * w_r, wp2, w2];
    let geom = [
        0.0,
        wp2 * inv_r,
        2.0 * w_r * wp2 * inv_r,
        -2.0 * w_r * wp2 * inv_r,
        0.0,
    ];
    for (k, phi, dphi) in nodes.at(p.r) {
        if k == usize::MAX {
            continue;
        }
        let s = &mut sums[k];
        for m in 0..NQ {
            s[m][0] += phi * q[m];
            s[m][1] += dphi * w_r * q[m];
            s[m][2] += phi * geom[m];
        }
        for (c, a) in p.a.iter().enumerate() {
            let a_r = a.dot(&p.e);
            let a_w = a.dot(&p.w);
            let da = [
                0.0,
                a_r,
                2.0 * a_r * w_r,
                2.0 * (a_w - a_r * w_r),
                2.0 * a_w,
            ];
            for m in 0..NQ {
                s[m][3 + c] += phi * da[m];
            }
        }
    }
}

/// The running time integrals of one realization: B at the start, the trapezoid integrals of
/// every right-hand-side term, and the last sample.
#[derive(Debug, Clone)]
pub struct Budget {
    /// B_k[Q] at the start of the window.
    pub b0: NodeSums,
    /// ∫ term dt per node, moment, term (index 0 unused).
    pub integral: NodeSums,
    last: (f64, NodeSums),
    /// Time of the window start.
    pub t0: f64,
}

impl Budget {
    /// Starts a window at time `t` with the sums of that instant.
    pub fn start(t: f64, sums: NodeSums) -> Self {
        let zero = vec![[[0.0; NT]; NQ]; sums.len()];
        Self {
            b0: sums.clone(),
            integral: zero,
            last: (t, sums),
            t0: t,
        }
    }

    /// Adds the instant `t` (trapezoid from the previous one).
    pub fn advance(&mut self, t: f64, sums: NodeSums) {
        let dt = t - self.last.0;
        for ((acc, prev), now) in self.integral.iter_mut().zip(&self.last.1).zip(&sums) {
            for ((a, p), n) in acc.iter_mut().zip(prev).zip(now) {
                for term in 1..NT {
                    a[term] += 0.5 * dt * (p[term] + n[term]);
                }
            }
        }
        self.last = (t, sums);
    }

    /// The current sums.
    pub fn now(&self) -> &NodeSums {
        &self.last.1
    }

    /// B_k[Q](t) − B_k[Q](t0) − Σ ∫ terms.
    pub fn residual(&self, k: usize, m: usize) -> f64 {
        let change = self.last.1[k][m][0] - self.b0[k][m][0];
        change - self.integral[k][m][1..].iter().sum::<f64>()
    }

    /// max_k |residual| / max_k |ΔB| for moment m.
    pub fn relative_residual(&self, m: usize) -> f64 {
        let (mut res, mut change) = (0.0f64, 0.0f64);
        for k in 0..self.b0.len() {
            res = res.max(self.residual(k, m).abs());
            change = change.max((self.last.1[k][m][0] - self.b0[k][m][0]).abs());
        }
        if change > 0.0 {
            res / change
        } else {
            f64::NAN
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bumps_are_a_partition_of_unity_with_the_right_derivative_and_volume() {
        let n = Nodes::new(0.25, 4.0);
        assert_eq!(n.centre.len(), 15);
        for i in 0..400 {
            let r = 0.25 + i as f64 * 0.009; // interior [h, r_top − h]
            if r > n.r_top() - n.h {
                break;
            }
            let s: f64 = n
                .at(r)
                .iter()
                .filter(|x| x.0 != usize::MAX)
                .map(|x| x.1)
                .sum();
            assert!((s - 1.0).abs() < 1e-12, "Σφ = {s} at r = {r}");
            // φ' against a central difference.
            for (k, _, d) in n.at(r) {
                if k == usize::MAX {
                    continue;
                }
                let phi = |x: f64| n.at(x).iter().find(|y| y.0 == k).map_or(0.0, |y| y.1);
                let fd = (phi(r + 1e-6) - phi(r - 1e-6)) / 2e-6;
                assert!((fd - d).abs() < 1e-5, "φ' {d} vs {fd} at r = {r}");
            }
        }
        // ∫φ_k d³r by quadrature.
        let k = 6;
        let (c, h) = (n.centre[k], n.h);
        let m = 20000;
        let q: f64 = (0..m)
            .map(|i| {
                let r = c - h + (i as f64 + 0.5) * 2.0 * h / m as f64;
                let u = PI * (r - c) / (2.0 * h);
                u.cos().powi(2) * 4.0 * PI * r * r * 2.0 * h / m as f64
            })
            .sum();
        assert!(
            (q / n.volume(k) - 1.0).abs() < 1e-8,
            "{q} vs {}",
            n.volume(k)
        );
    }
}
