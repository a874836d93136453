//! Incompressible Navier-Stokes on a triply periodic cube, pseudo-spectral (ch8-9 §3, the
//! Euler-Lagrange route): ∂u/∂t = P[u × ω + f] − νk²u with P = I − kk/k² the projection on
//! divergence-free fields (the pressure, and the gradient ∇|u|²/2 of the rotational form, drop
//! out), the product u × ω formed on the grid and dealiased by the 2/3 rule, and time stepped by
//! Heun's method with the viscous term integrated exactly (integrating factor e^{−νk²Δt}), so a
//! mode whose nonlinear term is a pure gradient (Taylor-Green) decays at exactly the viscous rate.

use super::fft::{fft3_in, Plan, C64};
use crate::par::Team;

/// The fluid state: the velocity in Fourier space.
pub struct SpectralFluid {
    n: usize,
    /// Box side [m].
    pub l: f64,
    /// Kinematic viscosity [m²/s].
    pub nu: f64,
    plan: Plan,
    u: [Vec<C64>; 3],
    k: [Vec<f64>; 3],
    k2: Vec<f64>,
    keep: Vec<bool>,
    /// Gain G(k) of the coupling filter per mode (None: no filter).
    gain: Option<Vec<f64>>,
    /// The grids a step works in, kept so that a step allocates nothing.
    work: Work,
}

/// Three complex grids, one per component.
type Field = [Vec<C64>; 3];

/// The grids of the nonlinear term: the vorticity and the velocity brought to the grid (each
/// transformed in place, its real part read), and the transposition of the z pass.
#[derive(Default)]
struct Grids {
    w: Field,
    ug: Field,
    t: Vec<C64>,
}

/// What one step of [`SpectralFluid::advance`] works in: the viscous factors e^{−νk²Δt} of the
/// last Δt, the two nonlinear terms, Heun's predictor, the transformed forcing, and the grids
/// of the nonlinear term. Sized on first use; a step then reuses them.
#[derive(Default)]
struct Work {
    e: Vec<f64>,
    e_dt: f64,
    n0: Field,
    n1: Field,
    star: Field,
    force: Field,
    grids: Grids,
}

/// Resizes each component of `f` to `cells` (no allocation once it has that size).
fn size(f: &mut Field, cells: usize) {
    for c in f.iter_mut() {
        c.resize(cells, C64::default());
    }
}

/// Integer wavenumber of index j on an n-point axis, in (−n/2, n/2].
pub(crate) fn signed_index(j: usize, n: usize) -> i32 {
    if j <= n / 2 {
        j as i32
    } else {
        j as i32 - n as i32
    }
}

/// Whether the 2/3 rule keeps index j on an n-point axis: |m| ≤ n/3 and not the Nyquist mode.
pub(crate) fn dealias_keeps(j: usize, n: usize) -> bool {
    f64::from(signed_index(j, n).abs()) <= n as f64 / 3.0 && j != n / 2
}

/// Wavenumber of index j on an n-point axis of length l (Nyquist mode set to 0).
fn wavenumber(j: usize, n: usize, l: f64) -> f64 {
    let m = if j == n / 2 {
        0.0
    } else {
        f64::from(signed_index(j, n))
    };
    2.0 * std::f64::consts::PI * m / l
}

impl SpectralFluid {
    /// From grid velocities (x-fastest, n³ each) in a cube of side `l`; the field is projected
    /// on its divergence-free part.
    pub fn new(n: usize, l: f64, nu: f64, u: [Vec<f64>; 3]) -> Self {
        let plan = Plan::new(n);
        let cells = n * n * n;
        let mut k = [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]];
        let mut k2 = vec![0.0; cells];
        let mut keep = vec![true; cells];
        for i in 0..cells {
            let idx = [i % n, (i / n) % n, i / (n * n)];
            for a in 0..3 {
                k[a][i] = wavenumber(idx[a], n, l);
                // 2/3 rule: drop |m| > n/3 on any axis (and the Nyquist mode).
                if !dealias_keeps(idx[a], n) {
                    keep[i] = false;
                }
            }
            k2[i] = k[0][i] * k[0][i] + k[1][i] * k[1][i] + k[2][i] * k[2][i];
        }
        let (mut t, team) = (Vec::new(), Team::default());
        let mut to_hat = |v: Vec<f64>| {
            let mut g: Vec<C64> = v.into_iter().map(|x| C64::new(x, 0.0)).collect();
            fft3_in(&plan, &mut g, false, &mut t, &team);
            g
        };
        let [ux, uy, uz] = u;
        let mut f = Self {
            n,
            l,
            nu,
            u: [to_hat(ux), to_hat(uy), to_hat(uz)],
            k,
            k2,
            keep,
            plan,
            gain: None,
            work: Work::default(),
        };
        let mut u = std::mem::take(&mut f.u);
        f.project(&mut u);
        f.dealias(&mut u);
        f.u = u;
        f
    }

    /// Cells per axis.
    pub fn n(&self) -> usize {
        self.n
    }

    fn project(&self, v: &mut [Vec<C64>; 3]) {
        for i in 0..v[0].len() {
            if self.k2[i] == 0.0 {
                continue;
            }
            let kd = (0..3).fold(C64::default(), |s, a| s + v[a][i].scale(self.k[a][i]));
            for (comp, k) in v.iter_mut().zip(&self.k) {
                comp[i] = comp[i] - kd.scale(k[i] / self.k2[i]);
            }
        }
    }

    /// Zeroes the modes the 2/3 rule drops (and the Nyquist modes, which have no derivative and
    /// would otherwise be neither damped nor projected).
    fn dealias(&self, v: &mut [Vec<C64>; 3]) {
        for comp in v.iter_mut() {
            for (x, keep) in comp.iter_mut().zip(&self.keep) {
                if !keep {
                    *x = C64::default();
                }
            }
        }
    }

    /// Whether the solver keeps the mode of flat index `i` (the 2/3 rule).
    pub fn keeps(&self, i: usize) -> bool {
        self.keep[i]
    }

    /// The grid values of the coefficients `h`, each scaled by `gain` when given, into `out`,
    /// through the complex grid `c` and the transposition `t`.
    fn to_grid_into(
        &self,
        h: &[C64],
        gain: Option<&[f64]>,
        out: &mut Vec<f64>,
        (c, t): (&mut Vec<C64>, &mut Vec<C64>),
        team: &Team,
    ) {
        c.clear();
        match gain {
            Some(g) => c.extend(h.iter().zip(g).map(|(c, g)| c.scale(*g))),
            None => c.extend_from_slice(h),
        }
        fft3_in(&self.plan, c, true, t, team);
        out.clear();
        out.extend(c.iter().map(|c| c.re));
    }

    /// The velocity on the grid, filtered when `filtered` and the fluid has a filter, into
    /// `out`, through the grids `g`.
    fn grid_velocity(&self, filtered: bool, out: &mut [Vec<f64>; 3], g: &mut Grids, team: &Team) {
        let gain = if filtered { self.gain.as_deref() } else { None };
        let [c, _, _] = &mut g.w;
        for (h, o) in self.u.iter().zip(out.iter_mut()) {
            self.to_grid_into(h, gain, o, (c, &mut g.t), team);
        }
    }

    /// The Fourier coefficients of the velocity (x-fastest, n³ each): the whole state, as a
    /// checkpoint stores it.
    pub fn spectrum(&self) -> &[Vec<C64>; 3] {
        &self.u
    }

    /// Sets the Fourier coefficients from [`Self::spectrum`] of the same grid (a checkpoint of
    /// a divergence-free, dealiased field: stored bit for bit, so it is not projected again).
    pub fn set_spectrum(&mut self, u: [Vec<C64>; 3]) -> Result<(), String> {
        let cells = self.n * self.n * self.n;
        if u.iter().any(|c| c.len() != cells) {
            return Err(format!(
                "fluid spectrum has {} coefficients per component, the grid {}³ needs {cells}",
                u[0].len(),
                self.n
            ));
        }
        self.u = u;
        Ok(())
    }

    /// Sets the Gaussian filter of width `width` [m] between the fluid and the particles,
    /// G(k) = exp(−k²Δ²/24) (the LES convention: a Gaussian kernel of variance Δ²/12). The
    /// particles then see [`Self::filtered_velocity`] and the forcing of [`Self::step_forced`]
    /// is filtered with the same G: the filter is its own adjoint, so the work the reaction does
    /// on the fluid is the work of the drag on the filtered velocity, and G(0) = 1 keeps the
    /// momentum exchange exact. `width` = 0 removes the filter.
    pub fn set_filter(&mut self, width: f64) {
        self.gain = (width > 0.0).then(|| {
            self.k2
                .iter()
                .map(|k2| (-k2 * width * width / 24.0).exp())
                .collect()
        });
    }

    /// The integer wavenumbers (m_x, m_y, m_z) of the mode of flat index `i`, each in
    /// (−n/2, n/2].
    pub fn mode(&self, i: usize) -> [i32; 3] {
        let n = self.n;
        [i % n, (i / n) % n, i / (n * n)].map(|j| signed_index(j, n))
    }

    /// The position average of |S(k)|² for the trilinear spread-and-read kernel at the mode of
    /// flat index `i`, Π_a (2 + cos 2πm_a/n)/3 (S the transform of the weights).
    pub fn kernel_transfer(&self, i: usize) -> f64 {
        let n = self.n;
        self.mode(i)
            .iter()
            .map(|&v| (2.0 + (2.0 * std::f64::consts::PI * f64::from(v) / n as f64).cos()) / 3.0)
            .product::<f64>()
    }

    /// κ = n⁻³ Σ_k G² ⟨|S(k)|²⟩ over the kept modes but the mean: a particle's reaction read
    /// back at its own position through the grid, per unit force density, position-averaged.
    /// A drag of linear coefficient c that sees its own disturbance feeds back on itself by
    /// c Δt κ/(3 ρ_f Δx³) per fluid step of Δt at the alternating mode (the projection keeps
    /// 2/3, the step's response to a force alternating each step is Δt/2).
    pub fn self_coupling(&self) -> f64 {
        let cells = self.keep.len();
        (0..cells)
            .filter(|&i| self.keep[i] && self.k2[i] > 0.0)
            .map(|i| self.read_back(i))
            .sum::<f64>()
            / cells as f64
    }

    /// G² ⟨|S(k)|²⟩ at the mode of flat index `i`: how much of a particle's filtered reaction on
    /// that mode its own filtered read sees, position-averaged.
    pub fn read_back(&self, i: usize) -> f64 {
        let g = self.gain_at(i);
        g * g * self.kernel_transfer(i)
    }

    /// The coupling filter's gain at the mode of flat index `i` (1 without a filter).
    pub fn gain_at(&self, i: usize) -> f64 {
        self.gain.as_ref().map_or(1.0, |g| g[i])
    }

    /// The grid velocity the particles see: filtered by [`Self::set_filter`], None without a
    /// filter (then it is [`Self::velocity`]).
    pub fn filtered_velocity(&self) -> Option<[Vec<f64>; 3]> {
        self.gain.as_ref()?;
        let mut out = Default::default();
        self.grid_velocity(true, &mut out, &mut Grids::default(), &Team::default());
        Some(out)
    }

    /// Grid velocities (x-fastest).
    pub fn velocity(&self) -> [Vec<f64>; 3] {
        let mut out = Default::default();
        self.grid_velocity(false, &mut out, &mut Grids::default(), &Team::default());
        out
    }

    /// [`Self::velocity`] into `out`, through the kept grids and on the threads of `team`: no
    /// allocation once `out` has been sized by an earlier call.
    pub fn velocity_into(&mut self, out: &mut [Vec<f64>; 3], team: &Team) {
        let mut g = std::mem::take(&mut self.work.grids);
        self.grid_velocity(false, out, &mut g, team);
        self.work.grids = g;
    }

    /// [`Self::filtered_velocity`] into `out` the same way; false, `out` untouched, without a
    /// filter.
    pub fn filtered_velocity_into(&mut self, out: &mut [Vec<f64>; 3], team: &Team) -> bool {
        let filtered = self.gain.is_some();
        if filtered {
            let mut g = std::mem::take(&mut self.work.grids);
            self.grid_velocity(true, out, &mut g, team);
            self.work.grids = g;
        }
        filtered
    }

    /// P[u × ω], dealiased, into `out`.
    fn nonlinear(&self, u: &Field, out: &mut Field, g: &mut Grids, team: &Team) {
        let cells = u[0].len();
        size(&mut g.w, cells);
        size(&mut g.ug, cells);
        size(out, cells);
        // ω̂ = i k × û, then ω and u on the grid (real parts of the inverse transforms).
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for (i, w) in g.w[a].iter_mut().enumerate() {
                *w = (u[c][i].scale(self.k[b][i]) - u[b][i].scale(self.k[c][i])).times_i();
            }
            fft3_in(&self.plan, &mut g.w[a], true, &mut g.t, team);
            g.ug[a].copy_from_slice(&u[a]);
            fft3_in(&self.plan, &mut g.ug[a], true, &mut g.t, team);
        }
        let (ug, wg) = (&g.ug, &g.w);
        for (a, o) in out.iter_mut().enumerate() {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for (i, v) in o.iter_mut().enumerate() {
                *v = C64::new(ug[b][i].re * wg[c][i].re - ug[c][i].re * wg[b][i].re, 0.0);
            }
            fft3_in(&self.plan, o, false, &mut g.t, team);
            for (v, keep) in o.iter_mut().zip(&self.keep) {
                if !keep {
                    *v = C64::default();
                }
            }
        }
        self.project(out);
    }

    /// One step of Δt (Heun with the exact viscous factor), its transforms on the threads of
    /// `team`.
    pub fn step(&mut self, dt: f64, team: &Team) {
        self.advance(dt, false, team);
    }

    /// One step of Δt with a body force per unit mass on the grid (x-fastest), held over the
    /// step; its mean (k = 0) changes the fluid's momentum, the rest is projected and dealiased.
    pub fn step_forced(&mut self, dt: f64, f: &[Vec<f64>; 3], team: &Team) {
        let mut w = std::mem::take(&mut self.work);
        for (fh, fa) in w.force.iter_mut().zip(f) {
            fh.clear();
            fh.extend(fa.iter().map(|&x| C64::new(x, 0.0)));
            fft3_in(&self.plan, fh, false, &mut w.grids.t, team);
            if let Some(gain) = &self.gain {
                for (v, g) in fh.iter_mut().zip(gain) {
                    *v = v.scale(*g);
                }
            }
        }
        self.project(&mut w.force);
        // Forcing at modes the grid does not resolve is dropped; the mean (k = 0), the only
        // mode that carries momentum, is kept.
        self.dealias(&mut w.force);
        self.work = w;
        self.advance(dt, true, team);
    }

    /// Heun's step; `forced`: with the transformed forcing in the work's `force`.
    fn advance(&mut self, dt: f64, forced: bool, team: &Team) {
        let mut w = std::mem::take(&mut self.work);
        let cells = self.k2.len();
        if w.e.len() != cells || w.e_dt != dt {
            w.e.clear();
            w.e.extend(self.k2.iter().map(|k2| (-self.nu * k2 * dt).exp()));
            w.e_dt = dt;
        }
        let add = |nl: &mut Field, force: &Field| {
            if forced {
                for a in 0..3 {
                    for (v, g) in nl[a].iter_mut().zip(&force[a]) {
                        *v = *v + *g;
                    }
                }
            }
        };
        self.nonlinear(&self.u, &mut w.n0, &mut w.grids, team);
        add(&mut w.n0, &w.force);
        size(&mut w.star, cells);
        for a in 0..3 {
            for (i, s) in w.star[a].iter_mut().enumerate() {
                *s = (self.u[a][i] + w.n0[a][i].scale(dt)).scale(w.e[i]);
            }
        }
        self.nonlinear(&w.star, &mut w.n1, &mut w.grids, team);
        add(&mut w.n1, &w.force);
        for a in 0..3 {
            for i in 0..cells {
                self.u[a][i] = (self.u[a][i] + w.n0[a][i].scale(0.5 * dt)).scale(w.e[i])
                    + w.n1[a][i].scale(0.5 * dt);
            }
        }
        self.work = w;
    }

    /// Heap memory of the fluid's state, wavenumbers, filter and the grids a step works in
    /// [bytes].
    pub fn heap_bytes(&self) -> usize {
        let field = |f: &Field| f.iter().map(|c| c.capacity() * 16).sum::<usize>();
        let w = &self.work;
        field(&self.u)
            + self.k.iter().map(|k| k.capacity() * 8).sum::<usize>()
            + (self.k2.capacity() + w.e.capacity()) * 8
            + self.keep.capacity()
            + self.gain.as_ref().map_or(0, |g| g.capacity() * 8)
            + [&w.n0, &w.n1, &w.star, &w.force, &w.grids.w, &w.grids.ug]
                .into_iter()
                .map(field)
                .sum::<usize>()
            + w.grids.t.capacity() * 16
            + self.plan.heap_bytes()
    }

    /// Kinetic energy per unit mass, ½⟨|u|²⟩ over the box (Parseval).
    pub fn energy(&self) -> f64 {
        let cells = self.u[0].len() as f64;
        0.5 * self.u.iter().flatten().map(|c| c.norm2()).sum::<f64>() / (cells * cells)
    }

    /// Mean enstrophy ⟨|ω|²⟩; dE/dt = −ν⟨|ω|²⟩ without forcing.
    pub fn enstrophy(&self) -> f64 {
        let cells = self.u[0].len() as f64;
        (0..self.u[0].len())
            .map(|i| self.k2[i] * (0..3).map(|a| self.u[a][i].norm2()).sum::<f64>())
            .sum::<f64>()
            / (cells * cells)
    }

    /// Largest |k·û| relative to the largest |k||û| (0 for a divergence-free field).
    pub fn divergence(&self) -> f64 {
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for i in 0..self.u[0].len() {
            let kd = (0..3).fold(C64::default(), |s, a| s + self.u[a][i].scale(self.k[a][i]));
            worst = worst.max(kd.norm2().sqrt());
            let mag = (0..3).map(|a| self.u[a][i].norm2()).sum::<f64>().sqrt();
            scale = scale.max(self.k2[i].sqrt() * mag);
        }
        if scale > 0.0 {
            worst / scale
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn grid(n: usize, f: impl Fn(f64, f64, f64) -> [f64; 3]) -> [Vec<f64>; 3] {
        let h = 2.0 * PI / n as f64;
        let mut u = [
            vec![0.0; n * n * n],
            vec![0.0; n * n * n],
            vec![0.0; n * n * n],
        ];
        for i in 0..n * n * n {
            let (x, y, z) = (
                (i % n) as f64 * h,
                ((i / n) % n) as f64 * h,
                (i / (n * n)) as f64 * h,
            );
            let v = f(x, y, z);
            for (comp, val) in u.iter_mut().zip(v) {
                comp[i] = val;
            }
        }
        u
    }

    #[test]
    fn the_coupling_filter_damps_a_mode_by_its_gain_and_keeps_the_mean() {
        // u = (1 + sin 2x) ŷ in the 2π box: the k = 2 mode is filtered by exp(−4Δ²/24), the
        // mean (k = 0) passes; a uniform force changes the mean velocity as without a filter.
        let (n, w) = (16, 0.9);
        let mut f = SpectralFluid::new(
            n,
            2.0 * PI,
            0.1,
            grid(n, |x, _, _| [0.0, 1.0 + (2.0 * x).sin(), 0.0]),
        );
        assert!(f.filtered_velocity().is_none());
        f.set_filter(w);
        let g = f.filtered_velocity().unwrap();
        let gain = (-4.0 * w * w / 24.0).exp();
        for (i, v) in g[1].iter().enumerate() {
            let x = (i % n) as f64 * 2.0 * PI / n as f64;
            assert!((v - (1.0 + gain * (2.0 * x).sin())).abs() < 1e-12);
        }
        let mean = |f: &SpectralFluid| f.spectrum()[0][0].re / (n * n * n) as f64;
        let push = [
            vec![0.5; n * n * n],
            vec![0.0; n * n * n],
            vec![0.0; n * n * n],
        ];
        let before = mean(&f);
        f.step_forced(0.1, &push, &Team::default());
        assert!(
            (mean(&f) - before - 0.05).abs() < 1e-12,
            "{}",
            mean(&f) - before
        );
    }

    #[test]
    fn taylor_green_decays_at_the_viscous_rate_and_stays_solenoidal() {
        // 2-D Taylor-Green in the 2π box: u·∇u is a gradient, E(t) = E0 e^{−4νt}.
        let (n, nu, dt) = (16, 0.05, 0.01);
        let mut f = SpectralFluid::new(
            n,
            2.0 * PI,
            nu,
            grid(n, |x, y, _| [x.sin() * y.cos(), -x.cos() * y.sin(), 0.0]),
        );
        let e0 = f.energy();
        assert!((e0 - 0.25).abs() < 1e-12, "E0 = {e0}");
        for _ in 0..200 {
            f.step(dt, &Team::default());
        }
        let want = e0 * (-4.0 * nu * 2.0).exp();
        let rel = (f.energy() / want - 1.0).abs();
        println!(
            "Taylor-Green 16³, t = 2: E/E_exact − 1 = {rel:e}, divergence {:e}",
            f.divergence()
        );
        assert!(rel < 1e-6, "energy off by {rel:e}");
        assert!(f.divergence() < 1e-12);
    }

    #[test]
    fn three_d_taylor_green_dissipates_at_minus_nu_enstrophy() {
        // The 3-D vortex is not an exact solution; its energy budget is dE/dt = −ν⟨|ω|²⟩ because the
        // dealiased nonlinear term conserves energy. Central difference against the enstrophy.
        let (n, nu, dt) = (16, 0.1, 2e-3);
        let mut f = SpectralFluid::new(
            n,
            2.0 * PI,
            nu,
            grid(n, |x, y, z| {
                [
                    x.sin() * y.cos() * z.cos(),
                    -x.cos() * y.sin() * z.cos(),
                    0.0,
                ]
            }),
        );
        for _ in 0..100 {
            f.step(dt, &Team::default());
        }
        let e_prev = f.energy();
        let om = f.enstrophy();
        f.step(dt, &Team::default());
        let om1 = f.enstrophy();
        let rate = (f.energy() - e_prev) / dt;
        let want = -nu * 0.5 * (om + om1);
        let rel = (rate / want - 1.0).abs();
        println!(
            "3-D Taylor-Green: dE/dt {rate:e} vs −ν⟨ω²⟩ {want:e} ({rel:e}); divergence {:e}",
            f.divergence()
        );
        assert!(rel < 1e-4, "energy budget off by {rel:e}");
        assert!(f.divergence() < 1e-12);
    }
}
