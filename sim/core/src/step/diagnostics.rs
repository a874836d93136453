//! What only the step knows, computed on request: the virial (stress) split by effect kind and
//! cumulative energy counters (ch4 §2.1 stress, §1.5 energy budget).
//!
//! Stress (ch4 §2.1, the full tensor): P_ab = (1/V) [Σ_i m_i v'_ia v'_ib + Σ_{i<j} r_a F_b],
//! r = x_i − x_j (nearest image, Lees-Edwards included) and F the pair force on i. The pair sum is
//! split into normal contact (spring + dashpot), tangential, cohesion in contact and cohesion
//! across a gap. Sums run sequentially in list order, so they do not depend on the thread count.
//!
//! Energy counters, integrated over the steps with the forces of each step's evaluation:
//! - shear work: Σ_pairs J F_i,x Δt (J the streaming jump of the image, the only pairs through
//!   which the sliding boundary does work) plus the kinetic energy a particle gains when its
//!   velocity jumps by J on crossing the boundary; with the pair energies and the dissipation it
//!   closes dE = W − D_dashpot − D_friction to the integration error;
//! - dashpot dissipation: −Σ b v_n² Δt ≥ 0;
//! - tangential work: Σ F_t·v_t Δt; frictional dissipation is its negative minus the energy
//!   stored in the tangential springs now;
//! - stress impulse: ∫ P_ab dt, the full stress tensor (kinetic and pair parts, as [`stress`]
//!   gives it) summed over every step, so that its difference between two frames over their
//!   time apart is the time average of the stress at every step between them. In a stiff
//!   cohesive packing the stress of one state swings by up to tens of times its mean (elastic
//!   waves cross the box in a few hundred steps), and frames far apart cannot average that out;
//! - viscous heating: Σ τ_yx γ̇ V Δt, the work of the mean shear on the fluctuations (ch4 §1.5).
//!   With c = v − γ̇ (y − L_y/2) x̂ the peculiar velocity, d/dt (Σ ½ m c² + U) =
//!   −γ̇ [Σ m c_x c_y + Σ_pairs r_y F_x] − D: this closes the budget of the peculiar energy, while
//!   the boundary work closes that of the lab-frame energy. The two differ by the change of
//!   E_lab − K' − U = Σ m c_x γ̇ (y − L_y/2) + ½ γ̇² Σ m (y − L_y/2)², the energy of the mean flow
//!   and its correlation with the fluctuations: bounded, but it moves by about ½ m γ̇² L_y² each
//!   time a particle crosses the sliding boundary, so W − D over a finite window carries a
//!   fluctuation that τγ̇V − D does not.

use super::pair_kernel::PairDiag;
use crate::domain::PeriodicBox;
use crate::neighbours::VerletList;
use crate::state::{Particles, Vec3};

/// A 3×3 tensor, row-major [a][b].
pub type Tensor = [[f64; 3]; 3];

/// The virial split by kind, divided by the volume: each part is a stress [Pa].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StressParts {
    /// Kinetic part (1/V) Σ m v'_a v'_b with the peculiar velocity.
    pub kinetic: Tensor,
    /// Normal contact (spring + dashpot).
    pub normal: Tensor,
    /// Tangential (friction).
    pub tangential: Tensor,
    /// Cohesion of touching pairs.
    pub cohesion_contact: Tensor,
    /// Cohesion across a gap (inside the cutoff).
    pub cohesion_gap: Tensor,
}

impl StressParts {
    /// Sum of all parts [Pa].
    pub fn total(&self) -> Tensor {
        let mut t = [[0.0; 3]; 3];
        for part in [
            &self.kinetic,
            &self.normal,
            &self.tangential,
            &self.cohesion_contact,
            &self.cohesion_gap,
        ] {
            for a in 0..3 {
                for b in 0..3 {
                    t[a][b] += part[a][b];
                }
            }
        }
        t
    }
}

/// Cumulative energies since diagnostics were switched on [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyCounters {
    /// Work done by the sliding boundary (pairs across it and velocity jumps).
    pub shear_work: f64,
    /// Energy dissipated by the normal dashpots (≥ 0).
    pub dashpot: f64,
    /// Work of the tangential forces on the relative surface motion (≤ 0 when dissipative).
    pub tangential_work: f64,
    /// Viscous heating ∫ τ_yx γ̇ V dt: the work of the mean shear on the peculiar motion.
    pub heating: f64,
    /// Stress impulse ∫ P_ab dt [Pa s]: the full stress (kinetic and pair parts) of every step.
    pub stress_impulse: Tensor,
}

/// One interacting pair of the last evaluation: the forces on `i` due to `j` by kind [N] (the
/// forces on `j` are their negatives). The contact list that analyzers use to separate the
/// direct pair interaction from third-particle effects (ch7 §7.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairForce {
    /// First particle (index in the particle arrays).
    pub i: u32,
    /// Second particle, > i.
    pub j: u32,
    /// Normal contact force (spring + dashpot) on i.
    pub normal: Vec3,
    /// Tangential (friction) force on i.
    pub tangential: Vec3,
    /// Cohesive force on i.
    pub cohesion: Vec3,
}

/// The pairs of `list` with a nonzero force in `diag` (indexed like the list), in list order
/// (ascending i, then j).
pub fn pair_forces(list: &VerletList, diag: &[PairDiag]) -> Vec<PairForce> {
    let zero = Vec3::zeros();
    list.pairs()
        .zip(diag)
        .filter(|(_, d)| d.f_normal != zero || d.f_tangential != zero || d.f_cohesion != zero)
        .map(|((i, j), d)| PairForce {
            i,
            j,
            normal: d.f_normal,
            tangential: d.f_tangential,
            cohesion: d.f_cohesion,
        })
        .collect()
}

fn outer(t: &mut Tensor, r: &Vec3, f: &Vec3, w: f64) {
    for a in 0..3 {
        for b in 0..3 {
            t[a][b] += w * r[a] * f[b];
        }
    }
}

/// The stress of the current state from the per-pair diagnostics of its evaluation.
pub fn stress(p: &Particles, domain: &PeriodicBox, diag: &[PairDiag]) -> StressParts {
    let inv_v = 1.0 / domain.volume();
    let mut s = StressParts::default();
    for ((x, v), m) in p.pos.iter().zip(&p.vel).zip(&p.mass) {
        let c = domain.peculiar(x, v);
        outer(&mut s.kinetic, &c, &c, m * inv_v);
    }
    for d in diag {
        outer(&mut s.normal, &d.r, &d.f_normal, inv_v);
        outer(&mut s.tangential, &d.r, &d.f_tangential, inv_v);
        let coh = if d.touching {
            &mut s.cohesion_contact
        } else {
            &mut s.cohesion_gap
        };
        outer(coh, &d.r, &d.f_cohesion, inv_v);
    }
    s
}

impl EnergyCounters {
    /// Adds one step of length `dt` with the per-pair diagnostics of its force evaluation in
    /// `domain`: the pair part −γ̇ Σ r_y F_x Δt of the viscous heating and the pair part
    /// (1/V) Σ r ⊗ F Δt of the stress impulse are summed in the same pass
    /// ([`Self::add_heating`] adds the kinetic parts).
    pub fn add_pairs(&mut self, diag: &[PairDiag], dt: f64, domain: &PeriodicBox) {
        let (mut w, mut d, mut t, mut yx) = (0.0, 0.0, 0.0, 0.0);
        let mut virial = [[0.0; 3]; 3];
        for q in diag {
            let f = q.f_normal + q.f_tangential + q.f_cohesion;
            if q.jump != 0.0 {
                w += q.jump * f.x;
            }
            yx += q.r.y * f.x;
            d -= q.p_dashpot;
            t += q.p_tangential;
            outer(&mut virial, &q.r, &f, 1.0);
        }
        self.shear_work += w * dt;
        self.dashpot += d * dt;
        self.tangential_work += t * dt;
        self.heating -= domain.shear_rate() * yx * dt;
        self.add_impulse(&virial, dt / domain.volume());
    }

    /// Adds the kinetic parts of one step, with the velocities the step ends in (the pair parts
    /// come with [`Self::add_pairs`]): −γ̇ Σ m c_x c_y Δt of the viscous heating (0 without
    /// shear) and (1/V) Σ m c ⊗ c Δt of the stress impulse.
    pub fn add_heating(&mut self, p: &Particles, domain: &PeriodicBox, dt: f64) {
        let mut kinetic = [[0.0; 3]; 3];
        for ((x, v), m) in p.pos.iter().zip(&p.vel).zip(&p.mass) {
            let c = domain.peculiar(x, v);
            outer(&mut kinetic, &c, &c, *m);
        }
        self.heating -= domain.shear_rate() * kinetic[0][1] * dt;
        self.add_impulse(&kinetic, dt / domain.volume());
    }

    fn add_impulse(&mut self, t: &Tensor, w: f64) {
        for (row, add) in self.stress_impulse.iter_mut().zip(t) {
            for (s, a) in row.iter_mut().zip(add) {
                *s += a * w;
            }
        }
    }
}
