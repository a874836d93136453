//! Velocity-Verlet kicks and drift (ch2 §6: the LAMMPS integrator all thesis data refer to).

use super::forces::Forces;
use crate::domain::PeriodicBox;
use crate::state::Particles;
use rayon::prelude::*;

/// v += F/m Δt/2 and, when the laws exert torques, ω += τ/I Δt/2 (without torques ω is
/// constant, so skipping it is exact).
pub(super) fn half_kick(p: &mut Particles, f: &Forces, dt: f64, torques: bool) {
    let h = 0.5 * dt;
    p.vel
        .par_iter_mut()
        .zip(&f.force)
        .zip(&p.inv_mass)
        .with_min_len(4096)
        .for_each(|((v, f), im)| {
            *v += f * (im * h);
        });
    if !torques {
        return;
    }
    p.omega
        .par_iter_mut()
        .zip(&f.torque)
        .zip(&p.inv_inertia)
        .with_min_len(4096)
        .for_each(|((w, t), ii)| {
            *w += t * (ii * h);
        });
}

/// x += v Δt, wrapped into the box. In a sheared box a particle crossing the sliding boundary
/// also has its v_x shifted by the streaming jump; returns the kinetic energy those jumps added
/// [J] when `count` asks for it (summed in index order, so sequential; 0 otherwise).
pub(super) fn drift(p: &mut Particles, domain: &PeriodicBox, dt: f64, count: bool) -> f64 {
    if domain.is_sheared() && !count {
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter_mut())
            .with_min_len(4096)
            .for_each(|(x, v)| {
                *x += *v * dt;
                domain.wrap_moving(x, v);
            });
        return 0.0;
    }
    if domain.is_sheared() {
        let mut gained = 0.0;
        for ((x, v), m) in p.pos.iter_mut().zip(p.vel.iter_mut()).zip(&p.mass) {
            *x += *v * dt;
            let vx = v.x;
            let jump = domain.wrap_moving(x, v);
            if jump != 0.0 {
                gained += m * jump * (vx + 0.5 * jump);
            }
        }
        return gained;
    }
    p.pos
        .par_iter_mut()
        .zip(&p.vel)
        .with_min_len(4096)
        .for_each(|(x, v)| {
            *x += v * dt;
            domain.wrap(x);
        });
    0.0
}

/// Replaces a predicted kick by the true one: v += (F_new − F_old)/m Δt/2 (and for ω).
pub(super) fn correct_kick(p: &mut Particles, new: &Forces, old: &Forces, dt: f64, torques: bool) {
    let h = 0.5 * dt;
    p.vel
        .par_iter_mut()
        .zip(&new.force)
        .zip(&old.force)
        .zip(&p.inv_mass)
        .with_min_len(4096)
        .for_each(|(((v, f), f0), im)| {
            *v += (f - f0) * (im * h);
        });
    if !torques {
        return;
    }
    p.omega
        .par_iter_mut()
        .zip(&new.torque)
        .zip(&old.torque)
        .zip(&p.inv_inertia)
        .with_min_len(4096)
        .for_each(|(((w, t), t0), ii)| {
            *w += (t - t0) * (ii * h);
        });
}
