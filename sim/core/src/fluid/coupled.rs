//! A two-way coupled box: point particles in the spectral fluid, exchanging drag through
//! [`super::coupling`] (ch8-9 §3). Per step: the fluid velocity and the local solid fraction at
//! each particle, the drag of the closure, the particles kicked by drag and external force, the
//! reaction spread to the grid as a body force on the fluid, and one fluid step. A uniform
//! counter-force on the fluid (`balance_external`) plays the mean pressure gradient that holds
//! a sedimenting suspension's total momentum fixed.
//!
//! The undisturbed-velocity correction: the reaction −F_d spread on the grid moves the fluid at
//! the particle's own position by −M F_d (M the self-mobility of the spread-interpolate pair in
//! Stokes flow, computed once on this grid), which a drag law calibrated on undisturbed flow
//! must not see. The slip uses u + M F_d, solved with the drag: (I − cM) F_d = c(u − v) for the
//! closure's coefficient c at this slip (ch8-9 §3), M from [`SelfMobility`] at the particle's
//! position in its cell. Valid while cM is small (d well below the cell).

use super::coupling::{interpolate, solid_fraction, spread, stencil};
use super::drag::{Closure, DragAt};
use super::fft::{fft3, Plan, C64};
use super::spectral::{dealias_keeps, signed_index, SpectralFluid};
use crate::par::Team;
use crate::Vec3;

/// Particles of the coupled box.
#[derive(Debug, Clone)]
pub struct PointParticles {
    /// Positions [m].
    pub pos: Vec<Vec3>,
    /// Velocities [m/s].
    pub vel: Vec<Vec3>,
    /// Diameters [m].
    pub d: Vec<f64>,
    /// Masses [kg].
    pub m: Vec<f64>,
}

/// The coupled box.
pub struct CoupledBox {
    /// The fluid.
    pub fluid: SpectralFluid,
    /// The particles.
    pub p: PointParticles,
    /// Fluid density [kg/m³].
    pub rho_f: f64,
    /// Drag closure.
    pub closure: Closure,
    /// External force on every particle [N] (gravity minus buoyancy).
    pub external: Vec3,
    /// Apply the opposite of the total external force to the fluid, uniformly.
    pub balance_external: bool,
    /// Self-mobility of the undisturbed-velocity correction (None: off).
    pub self_mobility: Option<SelfMobility>,
    /// Drag on each particle at the last step [N].
    pub drag: Vec<Vec3>,
}

/// Self-mobility of the spread-interpolate pair in steady Stokes flow on this grid (the modes
/// the solver keeps, k = 0 left out): G_ij(d) is the velocity i at node offset d ∈ {−1, 0, 1}³
/// from a unit force j spread at a node; a particle at x sees M_ij(x) = Σ_ab w_a w_b
/// G_ij(node_a − node_b) over its 8 trilinear weights.
#[derive(Debug, Clone)]
pub struct SelfMobility {
    g: [[[f64; 3]; 3]; 27],
    n: usize,
    h: f64,
}

impl SelfMobility {
    /// For an n³ grid of side `l`, fluid density `rho_f` and viscosity `nu`.
    pub fn new(n: usize, l: f64, rho_f: f64, nu: f64) -> Self {
        let h = l / n as f64;
        let plan = Plan::new(n);
        let k = |j: usize| 2.0 * std::f64::consts::PI * f64::from(signed_index(j, n)) / l;
        let mu = rho_f * nu;
        let mut g = [[[0.0; 3]; 3]; 27];
        for force in 0..3 {
            let mut f = vec![C64::default(); n * n * n];
            f[0] = C64::new(1.0 / (h * h * h), 0.0);
            fft3(&plan, &mut f, false);
            let mut u: [Vec<C64>; 3] = std::array::from_fn(|_| vec![C64::default(); n * n * n]);
            for (i, fv) in f.iter().enumerate() {
                let idx = [i % n, (i / n) % n, i / (n * n)];
                let kv = [k(idx[0]), k(idx[1]), k(idx[2])];
                let k2 = kv[0] * kv[0] + kv[1] * kv[1] + kv[2] * kv[2];
                let dropped = idx.iter().any(|&j| !dealias_keeps(j, n));
                if k2 == 0.0 || dropped {
                    continue;
                }
                for (comp, uc) in u.iter_mut().enumerate() {
                    let p = if comp == force { 1.0 } else { 0.0 } - kv[comp] * kv[force] / k2;
                    uc[i] = fv.scale(p / (mu * k2));
                }
            }
            for uc in u.iter_mut() {
                fft3(&plan, uc, true);
            }
            for (o, slot) in g.iter_mut().enumerate() {
                let d = [o % 3, (o / 3) % 3, o / 9];
                let at = |a: usize| (n + d[a] - 1) % n;
                let i = at(0) + n * (at(1) + n * at(2));
                for comp in 0..3 {
                    slot[force][comp] = u[comp][i].re;
                }
            }
        }
        Self { g, n, h }
    }

    /// The largest diagonal self-mobility, at a node (where the spread is most concentrated)
    /// [m/(N s)]; c M with the closure's coefficient c must stay well below 1 for the
    /// correction to hold.
    pub fn peak(&self) -> f64 {
        let m = self.at(&Vec3::zeros());
        m[0][0].max(m[1][1]).max(m[2][2])
    }

    /// M(x) as rows [force][velocity component] [m/(N s)].
    pub fn at(&self, x: &Vec3) -> [[f64; 3]; 3] {
        let (n, h) = (self.n, self.h);
        let mut frac = [0.0; 3];
        for a in 0..3 {
            let s = (x[a] / h).rem_euclid(n as f64);
            frac[a] = s - s.floor();
        }
        let w = |c: usize, a: usize| {
            if (c >> a) & 1 == 1 {
                frac[a]
            } else {
                1.0 - frac[a]
            }
        };
        let mut m = [[0.0; 3]; 3];
        for ca in 0..8usize {
            for cb in 0..8usize {
                let wab = (0..3).map(|a| w(ca, a) * w(cb, a)).product::<f64>();
                let d: [usize; 3] = std::array::from_fn(|a| {
                    (((ca >> a) & 1) as isize - ((cb >> a) & 1) as isize + 1) as usize
                });
                let g = &self.g[d[0] + 3 * d[1] + 9 * d[2]];
                for f in 0..3 {
                    for c in 0..3 {
                        m[f][c] += wab * g[f][c];
                    }
                }
            }
        }
        m
    }
}

/// Solves (I − c Mᵀ) F = b for the 3-vector F (M rows [force][component]).
fn solve_correction(m: &[[f64; 3]; 3], c: f64, b: Vec3) -> Vec3 {
    // A_ij = δ_ij − c M_ji (velocity i from force j).
    let a = nalgebra::Matrix3::from_fn(|i, j| if i == j { 1.0 } else { 0.0 } - c * m[j][i]);
    a.lu().solve(&b).unwrap_or(b)
}

/// The drag of `closure` at slip `slip` (fluid minus particle) on a particle of diameter `d`
/// at local solid fraction `phi`, with the undisturbed-velocity correction when the particle's
/// self-mobility `m` is given: (I − c Mᵀ) F = c W for the closure's linear coefficient c at this
/// slip (module docs).
pub(crate) fn corrected_drag(
    law: &DragAt,
    slip: Vec3,
    d: f64,
    rho_f: f64,
    nu: f64,
    m: Option<[[f64; 3]; 3]>,
) -> Vec3 {
    let f0 = law.force(slip, d, rho_f, nu);
    let Some(m) = m else { return f0 };
    let c = linear_coefficient(law, slip, f0, d, rho_f, nu);
    solve_correction(&m, c, f0)
}

/// The closure's linear coefficient c = |F|/|W| for the drag `f` at slip `slip` (its limit at
/// zero slip when the slip vanishes) [N s/m].
pub(crate) fn linear_coefficient(
    law: &DragAt,
    slip: Vec3,
    f: Vec3,
    d: f64,
    rho_f: f64,
    nu: f64,
) -> f64 {
    let w = slip.norm();
    if w > 0.0 {
        f.norm() / w
    } else {
        law.force(Vec3::new(1e-12, 0.0, 0.0), d, rho_f, nu).x / 1e-12
    }
}

impl CoupledBox {
    /// Total momentum, particles plus fluid [kg m/s].
    pub fn momentum(&self) -> Vec3 {
        let l = self.fluid.l;
        let u = self.fluid.velocity();
        let cells = u[0].len() as f64;
        let mean = Vec3::new(
            u[0].iter().sum::<f64>() / cells,
            u[1].iter().sum::<f64>() / cells,
            u[2].iter().sum::<f64>() / cells,
        );
        let particles: Vec3 = self.p.vel.iter().zip(&self.p.m).map(|(v, m)| v * *m).sum();
        particles + mean * (self.rho_f * l * l * l)
    }

    /// One coupled step of Δt.
    pub fn step(&mut self, dt: f64) {
        let n = self.fluid.n();
        let l = self.fluid.l;
        let h = l / n as f64;
        let u = self.fluid.velocity();
        let vol: Vec<f64> = self
            .p
            .d
            .iter()
            .map(|d| std::f64::consts::PI / 6.0 * d * d * d)
            .collect();
        let phi_grid = solid_fraction(&self.p.pos, &vol, n, h);
        let mut force = [
            vec![0.0; n * n * n],
            vec![0.0; n * n * n],
            vec![0.0; n * n * n],
        ];
        let nu = self.fluid.nu;
        self.drag.resize(self.p.pos.len(), Vec3::zeros());
        for i in 0..self.p.pos.len() {
            let x = self.p.pos[i];
            let uf = interpolate(&u, &x, n, h);
            let phi: f64 = stencil(&x, n, h)
                .iter()
                .map(|(c, w)| w * phi_grid[*c])
                .sum::<f64>()
                .clamp(0.0, 0.6);
            let fd = corrected_drag(
                &DragAt::new(self.closure, phi),
                uf - self.p.vel[i],
                self.p.d[i],
                self.rho_f,
                nu,
                self.self_mobility.as_ref().map(|m| m.at(&x)),
            );
            self.drag[i] = fd;
            spread(&mut force, &x, &(-fd), n, h);
        }
        if self.balance_external {
            let total = self.external * self.p.pos.len() as f64;
            let per = total / (l * l * l);
            for a in 0..3 {
                for v in force[a].iter_mut() {
                    *v -= per[a];
                }
            }
        }
        // Force density → acceleration of the fluid.
        for comp in force.iter_mut() {
            for v in comp.iter_mut() {
                *v /= self.rho_f;
            }
        }
        for i in 0..self.p.pos.len() {
            let a = (self.drag[i] + self.external) / self.p.m[i];
            self.p.vel[i] += a * dt;
            let v = self.p.vel[i];
            self.p.pos[i] += v * dt;
            for k in 0..3 {
                self.p.pos[i][k] = self.p.pos[i][k].rem_euclid(l);
            }
        }
        self.fluid.step_forced(dt, &force, &Team::default());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_particle(n: usize, l: f64, rho_s: f64, d: f64, nu: f64) -> CoupledBox {
        let rho_f = 1.0;
        let z = vec![0.0; n * n * n];
        CoupledBox {
            fluid: SpectralFluid::new(n, l, nu, [z.clone(), z.clone(), z]),
            p: PointParticles {
                pos: vec![Vec3::new(0.31 * l, 0.47 * l, 0.52 * l)],
                vel: vec![Vec3::zeros()],
                d: vec![d],
                m: vec![rho_s * std::f64::consts::PI / 6.0 * d * d * d],
            },
            rho_f,
            closure: Closure::Stokes,
            external: Vec3::zeros(),
            balance_external: false,
            self_mobility: None,
            drag: Vec::new(),
        }
    }

    #[test]
    fn momentum_of_fluid_and_particles_is_conserved_without_forcing() {
        let mut b = one_particle(16, 6.0, 10.0, 0.2, 0.1);
        b.p.pos.push(Vec3::new(1.0, 2.0, 3.0));
        b.p.vel = vec![Vec3::new(1.0, -0.5, 0.3), Vec3::new(-0.2, 0.4, 0.9)];
        b.p.d.push(0.3);
        b.p.m.push(10.0 * std::f64::consts::PI / 6.0 * 0.027);
        b.closure = Closure::Tenneti;
        let p0 = b.momentum();
        for _ in 0..200 {
            b.step(1e-2);
        }
        let p1 = b.momentum();
        let scale = b.p.m[0] * 1.2;
        println!("momentum change {:e} of {scale:e}", (p1 - p0).norm());
        assert!((p1 - p0).norm() < 1e-12 * scale, "{p0:?} → {p1:?}");
        // and the particles did exchange momentum with the fluid.
        assert!(b.p.vel[0].norm() < 0.9);
    }

    #[test]
    fn a_sedimenting_point_particle_reaches_the_stokes_terminal_velocity() {
        // d = 0.05 h (smaller than a cell), constant force, the fluid holding the total momentum
        // at zero (mean pressure gradient); run for 20 viscous times of a cell (h²/ν = 1) so the
        // particle's own disturbance approaches steady, as the correction assumes.
        let (n, l) = (8, 8.0);
        let mut b = one_particle(n, l, 1000.0, 0.05, 1.0);
        b.external = Vec3::new(0.0, 0.0, -1e-3);
        b.balance_external = true;
        b.self_mobility = Some(SelfMobility::new(n, l, b.rho_f, b.fluid.nu));
        let mu = b.rho_f * b.fluid.nu;
        let v_t = 1e-3 / (3.0 * std::f64::consts::PI * mu * 0.05);
        let tau_p = b.p.m[0] / (3.0 * std::f64::consts::PI * mu * 0.05);
        let dt = tau_p / 20.0;
        let steps = (20.0 / dt) as usize;
        for _ in 0..steps {
            b.step(dt);
        }
        // The fall speed relative to the mean fluid velocity (the mean pressure gradient holds
        // the total momentum at zero, so the fluid far from the particle is at rest).
        let u = b.fluid.velocity();
        let cells = (n * n * n) as f64;
        let mean_uz = u[2].iter().sum::<f64>() / cells;
        let fall = mean_uz - b.p.vel[0].z;
        let rel = (fall / v_t - 1.0).abs();
        let uf = interpolate(&u, &b.p.pos[0], n, l / n as f64);
        println!(
            "fall speed {fall:e} vs Stokes {v_t:e}: {rel:e}; self-induced fluid velocity at the particle {:e}",
            uf.z - mean_uz
        );
        // Target 2 % (the issue); the corrected point particle does far better.
        assert!(rel < 1e-3, "terminal velocity off by {rel:e}");
        // Without the correction the particle sees its own wake and falls too fast.
        let mut raw = one_particle(n, l, 1000.0, 0.05, 1.0);
        raw.external = b.external;
        raw.balance_external = true;
        for _ in 0..steps {
            raw.step(dt);
        }
        let raw_fall = -raw.p.vel[0].z;
        println!(
            "uncorrected fall speed {raw_fall:e} ({:+.2} %)",
            (raw_fall / v_t - 1.0) * 100.0
        );
        // The correction removes the particle's own wake: it falls slower than without it.
        assert!(raw_fall > fall);
    }
}
