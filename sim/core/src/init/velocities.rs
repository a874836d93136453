//! Maxwellian velocities at a target granular temperature with zero total momentum.

use crate::rng::Rng;
use crate::state::{Particles, Vec3};

/// Draws i.i.d. Maxwellian velocities (per-component variance ∝ 1/m), removes the mass-weighted
/// mean and rescales so the temperature is exactly `t0` [m²/s²] (ch3 §0.1 item 2).
pub fn maxwellian(p: &mut Particles, t0: f64, rng: &mut Rng) {
    let m_mean = p.mass.iter().sum::<f64>() / p.len().max(1) as f64;
    for k in 0..p.len() {
        let s = (m_mean / p.mass[k]).sqrt();
        p.vel[k] = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * s;
    }
    rescale(p, t0);
}

/// Removes the mean velocity and rescales to temperature `t0`.
pub fn rescale(p: &mut Particles, t0: f64) {
    let mtot: f64 = p.mass.iter().sum();
    if mtot == 0.0 {
        return;
    }
    let u = p.momentum() / mtot;
    for v in p.vel.iter_mut() {
        *v -= u;
    }
    let t = p.temperature();
    if t > 0.0 {
        let f = (t0 / t).sqrt();
        for v in p.vel.iter_mut() {
            *v *= f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_momentum_exact_temperature() {
        let mut p = Particles::default();
        for k in 0..1000 {
            p.push(k, 0, Vec3::zeros(), 0.5, 1.0 + (k % 3) as f64);
        }
        maxwellian(&mut p, 2.5, &mut Rng::new(9));
        assert!(p.momentum().norm() < 1e-10);
        assert!((p.temperature() - 2.5).abs() < 1e-12);
    }
}
