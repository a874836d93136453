//! The unsteady undisturbed-velocity correction (ch8-9 §3): each particle's own disturbance of
//! the grid fluid, tracked exactly for the linearised (Stokes) part of the solver's step, so the
//! drag can see the fluid velocity without it, at any particle-to-cell size ratio.
//!
//! The steady correction of [`super::coupled::SelfMobility`] takes the self-induced velocity as
//! the steady Stokes response to the present force, which holds only while the particle is well
//! below a cell. With d ≈ Δx the disturbance is neither small nor steady: a force held for a
//! time t moves the fluid of the particle's cells by ∝ t until viscosity carries it over the
//! cell (Δx²/ν), and a moving particle leaves it behind. Here every particle carries the Fourier
//! modes ŝ(k) of the velocity its own reaction has put into the fluid, on the modes the solver
//! keeps but the mean (2/3 rule, half of them: the field is real; k = 0 is the frame the
//! closures' slip is measured in, not the particle's to take out). A fluid step of Δt with
//! the particle's impulse J spread at x advances them as the solver's Heun step with integrating
//! factor does for a force held over the step, without the advective term:
//!
//!   ŝ ← e ŝ + ½Δt (1 + e) G P f̂,   e = exp(−νk²Δt),   f̂ = −J/(Δt ρ_f Δx³) S(k; x),
//!
//! with S(k; x) = Σ_c w_c e^{−ik·x_c} the transform of the trilinear weights (separable per
//! axis), P the projection and G the coupling filter's gain. The particle sees its own part of
//! the grid velocity interpolated at x, u_s = n⁻³ Σ_k G ŝ(k) S*(k; x) (real part), which the
//! drag subtracts from the interpolated fluid velocity. With the local solid fraction the
//! effect also takes the particle's own spread volume out of the fraction its closure reads
//! (see `FluidEffect::evaluate`).
//!
//! The other particles brake the fluid a particle moves: their drag takes fluid momentum at
//! the rate γ = Σ_j c_j/(ρ_f L³) (c_j the linear drag coefficient |F|/|W|), so the decay rate of
//! ŝ(k) is νk² + γ ⟨|S(k)|²⟩ G², ⟨|S|²⟩ = Π_a (2 + cos k_a Δx)/3 the position average of the
//! kernel's transfer (Brinkman screening, in the mean over the others' positions). With heavy
//! particles in a light fluid γ ≫ νk² (ρ_s/ρ_f = 1000, φ = 0.2: γ ≈ 6 √T0/D against νk² ≲ 1):
//! unscreened, a particle's tracked disturbance grows past the whole fluid velocity, which the
//! others' reactions cancel. Exact for the linear part of the scheme with one particle (the
//! same arithmetic on the same modes); what it leaves out is the advection of the particle's
//! disturbance by the flow and the fluctuations of the others' positions and velocities.

use super::fft::MAX_N;
use super::spectral::SpectralFluid;
use crate::par::{pieces, Blocks, Team};
use crate::state::Vec3;
use std::f64::consts::PI;

/// One kept Fourier mode.
#[derive(Debug, Clone, Copy)]
struct Mode {
    /// Integer wavenumbers, each in [−m_max, m_max].
    m: [i32; 3],
    /// Wavevector [1/m].
    k: [f64; 3],
    k2: f64,
    /// Coupling filter gain G(k) (1 without a filter).
    gain: f64,
    /// Share of the screening rate this mode feels: the position average of |S(k; x)|² (the
    /// trilinear kernel's), times G² with a filter.
    screen: f64,
}

/// Every particle's own disturbance of the fluid, on the solver's modes.
#[derive(Debug, Clone)]
pub struct SelfField {
    modes: Vec<Mode>,
    m_max: i32,
    n: usize,
    h: f64,
    nu: f64,
    rho_f: f64,
    /// ŝ per particle and mode: re, im of x, y, z.
    s: Vec<[f64; 6]>,
    /// The self-induced velocity each particle sees until the next fluid step [m/s].
    seen: Vec<Vec3>,
    /// Scratch of a reorder: one particle's modes.
    held: Vec<[f64; 6]>,
    /// Each mode's decay over the last fluid step (kept, so that a step allocates nothing).
    decay: Vec<f64>,
}

/// Per-axis stencil factors a particle needs: 2 m_max + 1 with m_max = ⌊n/3⌋, n ≤ [`MAX_N`].
const FACTORS: usize = 2 * (MAX_N / 3) + 1;

/// S_a(m) per axis, m + m_max indexing (re, im).
type Factors = [[(f64, f64); FACTORS]; 3];

impl SelfField {
    /// For the modes `fluid` keeps, fluid density `rho_f`, and `particles` particles.
    pub fn new(fluid: &SpectralFluid, rho_f: f64, particles: usize) -> Self {
        let n = fluid.n();
        let l = fluid.l;
        let mut modes = Vec::new();
        let mut m_max = 0;
        for i in 0..n * n * n {
            if !fluid.keeps(i) {
                continue;
            }
            let m = fluid.mode(i);
            // Half space: the first nonzero of (m_z, m_y, m_x) positive (each mode stands for
            // itself and −k). k = 0 is left out: the mean fluid velocity is the frame the
            // closures' slip is measured in (the particle's share of it is the momentum it gave
            // the box).
            let first = m.iter().rev().find(|&&v| v != 0).copied().unwrap_or(0);
            if first <= 0 {
                continue;
            }
            let k = m.map(|v| 2.0 * PI * f64::from(v) / l);
            m_max = m.iter().fold(m_max, |a, v| a.max(v.abs()));
            modes.push(Mode {
                m,
                k,
                k2: k[0] * k[0] + k[1] * k[1] + k[2] * k[2],
                gain: fluid.gain_at(i),
                screen: fluid.read_back(i),
            });
        }
        Self {
            s: vec![[0.0; 6]; particles * modes.len()],
            seen: vec![Vec3::zeros(); particles],
            held: Vec::new(),
            decay: Vec::new(),
            modes,
            m_max,
            n,
            h: l / n as f64,
            nu: fluid.nu,
            rho_f,
        }
    }

    /// Modes per particle.
    pub fn modes(&self) -> usize {
        self.modes.len()
    }

    /// Modes per particle on an n³ grid, without building one: ((2m + 1)³ − 1)/2 with
    /// m = ⌊n/3⌋ (the 2/3 rule's half space without the mean), as [`SelfField::new`] keeps.
    pub fn modes_on(n: usize) -> usize {
        let side = 2 * (n / 3) + 1;
        (side * side * side - 1) / 2
    }

    /// Bytes each particle's modes hold.
    pub const BYTES_PER_MODE: usize = 48;

    /// The self-induced velocity particle `i` sees [m/s].
    pub fn seen(&self, i: usize) -> Vec3 {
        self.seen[i]
    }

    /// Per axis, S_a(m) = (1 − f) e^{−i k_m x_0} + f e^{−i k_m (x_0 + Δx)} for m in
    /// [−m_max, m_max], x_0 the node below x and f its fraction of the cell (the stencil of
    /// [`super::coupling::stencil`]).
    /// Written into `out` (on the caller's stack: a particle step's factors allocate nothing).
    fn factors(&self, x: &Vec3, out: &mut Factors) {
        let (n, h, m_max) = (self.n, self.h, self.m_max);
        let nf = n as f64;
        for (a, fa) in out.iter_mut().enumerate() {
            let mut s = x[a] / h;
            if !(0.0..nf).contains(&s) {
                s = s.rem_euclid(nf);
            }
            let i0 = (s as usize).min(n - 1);
            let f = s - i0 as f64;
            for (m, v) in (-m_max..=m_max).zip(fa.iter_mut()) {
                let phase = -2.0 * PI * f64::from(m) / nf;
                let (s0, c0) = (phase * i0 as f64).sin_cos();
                let (s1, c1) = (phase * (i0 + 1) as f64).sin_cos();
                *v = ((1.0 - f) * c0 + f * c1, (1.0 - f) * s0 + f * s1);
            }
        }
    }

    /// S(k; x) for mode `md` from the per-axis factors.
    fn stencil_transform(&self, fac: &Factors, md: &Mode) -> (f64, f64) {
        let o = self.m_max;
        let [a, b, c] = [0, 1, 2].map(|ax| fac[ax][(md.m[ax] + o) as usize]);
        let ab = (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        (ab.0 * c.0 - ab.1 * c.1, ab.0 * c.1 + ab.1 * c.0)
    }

    /// Advances every particle's disturbance over a fluid step of `dt` with the drag
    /// `impulse` [N s] of each particle, spread at `pos`, and the others' screening rate
    /// `screening` = γ [1/s] (module docs), then evaluates the velocity each one sees at `pos`
    /// until the next fluid step.
    pub fn step(&mut self, pos: &[Vec3], impulse: &[Vec3], dt: f64, screening: f64, team: &Team) {
        let nm = self.modes.len();
        if nm == 0 {
            return;
        }
        if self.seen.len() != pos.len() {
            self.s = vec![[0.0; 6]; pos.len() * nm];
            self.seen = vec![Vec3::zeros(); pos.len()];
        }
        let mut decay = std::mem::take(&mut self.decay);
        decay.clear();
        decay.extend(
            self.modes
                .iter()
                .map(|md| (-(self.nu * md.k2 + screening * md.screen) * dt).exp()),
        );
        let cells = (self.n * self.n * self.n) as f64;
        let to_density = -1.0 / (dt * self.rho_f * self.h.powi(3));
        let mut s = std::mem::take(&mut self.s);
        let mut seen = std::mem::take(&mut self.seen);
        let this = &*self;
        let one = |i: usize, s: &mut [[f64; 6]], fac: &mut Factors| -> Vec3 {
            this.factors(&pos[i], fac);
            let f = impulse[i] * to_density;
            let mut u = Vec3::zeros();
            for ((md, e), sm) in this.modes.iter().zip(&decay).zip(s.iter_mut()) {
                // P f: the projection of the real force vector.
                let kf = (md.k[0] * f.x + md.k[1] * f.y + md.k[2] * f.z) / md.k2;
                let pf = Vec3::new(f.x - md.k[0] * kf, f.y - md.k[1] * kf, f.z - md.k[2] * kf);
                let (sr, si) = this.stencil_transform(fac, md);
                let c = 0.5 * dt * (1.0 + e) * md.gain;
                // Twice the half space: each mode and its conjugate at −k.
                let w = 2.0 * md.gain / cells;
                for a in 0..3 {
                    let re = sm[2 * a] * e + c * pf[a] * sr;
                    let im = sm[2 * a + 1] * e + c * pf[a] * si;
                    sm[2 * a] = re;
                    sm[2 * a + 1] = im;
                    // Re(ŝ S*) = re·sr + im·si.
                    u[a] += w * (re * sr + im * si);
                }
            }
            u
        };
        let len = seen.len();
        team.scatter(
            pieces(
                (Blocks(&mut s, nm), &mut seen[..], 0..len),
                len,
                team.parts(),
            ),
            |(Blocks(sc, _), vc, range)| {
                let mut fac = [[(0.0, 0.0); FACTORS]; 3];
                for ((i, sp), v) in range.zip(sc.chunks_mut(nm)).zip(vc.iter_mut()) {
                    *v = one(i, sp, &mut fac);
                }
            },
            |()| {},
        );
        self.s = s;
        self.seen = seen;
        self.decay = decay;
    }

    /// Reorders the particles by `perm` (new index k holds old particle `perm.order()[k]`),
    /// each with its modes and the velocity it sees. In place, cycle by cycle through one
    /// particle's modes: the modes of a large box hold tens of kilobytes per particle, and a
    /// copy would double them.
    pub fn permute(&mut self, perm: &crate::permutation::Permutation) {
        let nm = self.modes.len();
        perm.apply_blocks(&mut self.s, nm, &mut self.held);
        perm.apply(&mut self.seen);
    }

    /// The state a checkpoint stores, per particle: ŝ of each mode (re, im of x, y, z), then
    /// the velocity it sees (x, y, z).
    pub fn state(&self) -> Vec<f64> {
        let nm = self.modes.len();
        let mut out = Vec::with_capacity(self.seen.len() * (6 * nm + 3));
        for (i, v) in self.seen.iter().enumerate() {
            for m in &self.s[i * nm..(i + 1) * nm] {
                out.extend_from_slice(m);
            }
            out.extend_from_slice(&[v.x, v.y, v.z]);
        }
        out
    }

    /// Restores a [`SelfField::state`] of `particles` particles.
    pub fn restore(&mut self, state: &[f64], particles: usize) -> Result<(), String> {
        let nm = self.modes.len();
        let stride = 6 * nm + 3;
        if state.len() != particles * stride {
            return Err(format!(
                "self-field state holds {} values; {particles} particles of {nm} modes need {}",
                state.len(),
                particles * stride
            ));
        }
        self.s.clear();
        self.seen.clear();
        for p in state.chunks(stride) {
            for m in p[..6 * nm].chunks(6) {
                self.s.push([m[0], m[1], m[2], m[3], m[4], m[5]]);
            }
            self.seen
                .push(Vec3::new(p[6 * nm], p[6 * nm + 1], p[6 * nm + 2]));
        }
        Ok(())
    }

    /// Heap memory [bytes].
    pub fn heap_bytes(&self) -> usize {
        self.s.capacity() * Self::BYTES_PER_MODE
            + self.seen.capacity() * 24
            + self.modes.capacity() * std::mem::size_of::<Mode>()
            + (self.held.capacity() * 6 + self.decay.capacity()) * 8
    }
}

#[cfg(test)]
mod tests {
    use super::super::coupling::{interpolate, spread};
    use super::*;

    /// The in-place reorder moves every particle's modes and seen velocity with it, through
    /// a fixed point, a swap and a longer cycle.
    #[test]
    fn a_reorder_moves_each_particles_modes_with_it() {
        let n = 8;
        let z = vec![0.0; n * n * n];
        let fluid = SpectralFluid::new(n, 6.0, 0.3, [z.clone(), z.clone(), z]);
        let count = 7;
        let mut sf = SelfField::new(&fluid, 2.0, count);
        let nm = sf.modes();
        let value = |i: usize, m: usize, c: usize| (i * 100_000 + m * 6 + c) as f64;
        for (k, v) in sf.s.iter_mut().enumerate() {
            *v = std::array::from_fn(|c| value(k / nm, k % nm, c));
        }
        for (i, v) in sf.seen.iter_mut().enumerate() {
            *v = Vec3::new(i as f64, 0.5, -(i as f64));
        }
        let perm = [0u32, 2, 1, 5, 3, 6, 4];
        sf.permute(&crate::permutation::Permutation::from_order(&perm));
        for (k, &old) in perm.iter().enumerate() {
            let old = old as usize;
            for m in 0..nm {
                assert_eq!(sf.s[k * nm + m], std::array::from_fn(|c| value(old, m, c)));
            }
            assert_eq!(sf.seen[k], Vec3::new(old as f64, 0.5, -(old as f64)));
        }
    }

    /// The tracked disturbance equals the solver's own response to the particle's force, less
    /// its mean, when the advective term is negligible (a weak force, so u × ω is second
    /// order).
    #[test]
    fn the_tracked_disturbance_is_the_solvers_response_to_the_particles_force() {
        let (n, l, nu, rho_f) = (8, 6.0, 0.3, 2.0);
        let h = l / n as f64;
        let team = Team::default();
        for filter in [0.0, 1.7] {
            let z = vec![0.0; n * n * n];
            let mut fluid = SpectralFluid::new(n, l, nu, [z.clone(), z.clone(), z]);
            fluid.set_filter(filter);
            let mut sf = SelfField::new(&fluid, rho_f, 1);
            let mut x = Vec3::new(1.13, 4.71, 2.38);
            let dt = 0.05;
            let mut worst: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for step in 0..120 {
                // A force turning in time, on a particle crossing cells.
                let t = step as f64 * dt;
                let j = Vec3::new((1.3 * t).cos(), (0.7 * t).sin(), 0.4) * (1e-9 * dt);
                let mut f = [
                    vec![0.0; n * n * n],
                    vec![0.0; n * n * n],
                    vec![0.0; n * n * n],
                ];
                spread(&mut f, &x, &(-j / dt), n, h);
                for c in f.iter_mut() {
                    for v in c.iter_mut() {
                        *v /= rho_f;
                    }
                }
                fluid.step_forced(dt, &f, &team);
                sf.step(&[x], &[j], dt, 0.0, &team);
                let u = fluid
                    .filtered_velocity()
                    .unwrap_or_else(|| fluid.velocity());
                // The particle's disturbance about the mean (k = 0 is its momentum, not taken out).
                let mean = Vec3::from_fn(|a, _| u[a].iter().sum::<f64>() / (n * n * n) as f64);
                let want = interpolate(&u, &x, n, h) - mean;
                worst = worst.max((sf.seen(0) - want).norm());
                scale = scale.max(want.norm());
                x += Vec3::new(0.031, -0.017, 0.022);
            }
            println!("filter {filter}: worst {worst:e} of {scale:e}");
            assert_eq!(sf.modes(), SelfField::modes_on(n));
            assert!(scale > 0.0);
            assert!(worst < 1e-9 * scale, "{worst:e} of {scale:e}");
        }
    }
}
