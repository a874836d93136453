//! Velocity-Verlet kicks and drift (ch2 §6: the LAMMPS integrator all thesis data refer to).

use super::forces::Forces;
use crate::domain::PeriodicBox;
use crate::state::Particles;
use rayon::prelude::*;

/// Below this many particles a pass over them runs on the calling thread: it takes a few tens
/// of µs, about what waking a second thread costs on this class of machine (a 2-core VM:
/// the parallel second half-kick of the 19,683-sphere gas took 48 µs against 23 µs alone).
const SERIAL_BELOW: usize = 32_768;

/// Smallest piece a parallel pass over `n` particles is split into.
fn min_len(n: usize) -> usize {
    if n < SERIAL_BELOW {
        n.max(1)
    } else {
        4096
    }
}

/// v += F/m Δt/2 and, when the laws exert torques, ω += τ/I Δt/2 (without torques ω is
/// constant, so skipping it is exact).
pub(super) fn half_kick(p: &mut Particles, f: &Forces, dt: f64, torques: bool) {
    let h = 0.5 * dt;
    let m = min_len(p.len());
    p.vel
        .par_iter_mut()
        .zip(&f.force)
        .zip(&p.inv_mass)
        .with_min_len(m)
        .for_each(|((v, f), im)| {
            *v += f * (im * h);
        });
    if torques {
        kick_omega(p, f, h);
    }
}

/// ω += τ/I h.
fn kick_omega(p: &mut Particles, f: &Forces, h: f64) {
    let m = min_len(p.len());
    p.omega
        .par_iter_mut()
        .zip(&f.torque)
        .zip(&p.inv_inertia)
        .with_min_len(m)
        .for_each(|((w, t), ii)| {
            *w += t * (ii * h);
        });
}

/// The first half-kick fused with the drift: v += F/m Δt/2 (and ω when the laws exert
/// torques), then x += v Δt wrapped into the box, in one pass over the particles. In a sheared
/// box a particle crossing the sliding boundary also has its v_x shifted by the streaming jump.
///
/// Returns the kinetic energy those jumps added [J] when `count` asks for it (summed in index
/// order, so sequential; 0 otherwise) and the largest |v| Δt of the pass [m], the bound on this
/// step's displacement that spares the neighbour list its scan (a maximum, so the same for any
/// thread count).
pub(super) fn kick_drift(
    p: &mut Particles,
    f: &Forces,
    domain: &PeriodicBox,
    dt: f64,
    torques: bool,
    count: bool,
) -> Drift {
    let h = 0.5 * dt;
    if torques {
        kick_omega(p, f, h);
    }
    let sheared = domain.is_sheared();
    if sheared && count {
        let mut gained = 0.0;
        let mut fastest = 0.0f64;
        for (((x, v), m), (fk, im)) in p
            .pos
            .iter_mut()
            .zip(p.vel.iter_mut())
            .zip(&p.mass)
            .zip(f.force.iter().zip(&p.inv_mass))
        {
            *v += fk * (im * h);
            fastest = fastest.max(v.norm_squared());
            *x += *v * dt;
            let vx = v.x;
            let jump = domain.wrap_moving(x, v);
            if jump != 0.0 {
                gained += m * jump * (vx + 0.5 * jump);
            }
        }
        return Drift::new(gained, fastest, dt);
    }
    let fastest = if sheared {
        kick_drift_chunks::<true>(p, f, domain, dt)
    } else {
        kick_drift_chunks::<false>(p, f, domain, dt)
    };
    Drift::new(0.0, fastest, dt)
}

/// The parallel fused kick and drift, one loop per kind of box (`SHEARED`: the sliding
/// boundary shifts v_x of a crossing particle); returns the largest |v|² of the pass.
fn kick_drift_chunks<const SHEARED: bool>(
    p: &mut Particles,
    f: &Forces,
    domain: &PeriodicBox,
    dt: f64,
) -> f64 {
    // Explicit chunks keep the inner loop plain (no iterator adapters between the loads and
    // the stores); the maximum is the same for any split.
    let chunk = min_len(p.len());
    let h = 0.5 * dt;
    p.pos
        .par_chunks_mut(chunk)
        .zip(p.vel.par_chunks_mut(chunk))
        .zip(f.force.par_chunks(chunk).zip(p.inv_mass.par_chunks(chunk)))
        .map(|((xs, vs), (fs, ims))| {
            let mut fastest = 0.0f64;
            for k in 0..xs.len().min(vs.len()).min(fs.len()).min(ims.len()) {
                let v = vs[k] + fs[k] * (ims[k] * h);
                let s = v.norm_squared();
                if s > fastest {
                    fastest = s;
                }
                let mut x = xs[k] + v * dt;
                if SHEARED {
                    let mut v = v;
                    domain.wrap_moving(&mut x, &mut v);
                    vs[k] = v;
                } else {
                    domain.wrap(&mut x);
                    vs[k] = v;
                }
                xs[k] = x;
            }
            fastest
        })
        .reduce(|| 0.0, f64::max)
}

/// What the fused kick and drift report.
#[derive(Debug, Clone, Copy)]
pub(super) struct Drift {
    /// Kinetic energy added by the streaming jumps [J] (0 unless counted).
    pub gained: f64,
    /// Largest displacement of the drift, max |v| Δt [m].
    pub max_step: f64,
}

impl Drift {
    fn new(gained: f64, fastest_sq: f64, dt: f64) -> Self {
        Self {
            gained,
            max_step: fastest_sq.sqrt() * dt,
        }
    }
}

/// Replaces a predicted kick by the true one: v += (F_new − F_old)/m Δt/2 (and for ω).
pub(super) fn correct_kick(p: &mut Particles, new: &Forces, old: &Forces, dt: f64, torques: bool) {
    let h = 0.5 * dt;
    let m = min_len(p.len());
    p.vel
        .par_iter_mut()
        .zip(&new.force)
        .zip(&old.force)
        .zip(&p.inv_mass)
        .with_min_len(m)
        .for_each(|(((v, f), f0), im)| {
            *v += (f - f0) * (im * h);
        });
    if !torques {
        return;
    }
    let m = min_len(p.len());
    p.omega
        .par_iter_mut()
        .zip(&new.torque)
        .zip(&old.torque)
        .zip(&p.inv_inertia)
        .with_min_len(m)
        .for_each(|(((w, t), t0), ii)| {
            *w += (t - t0) * (ii * h);
        });
}
