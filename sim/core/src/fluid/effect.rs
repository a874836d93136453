//! The fluid as an effect of the particle step (ch8-9 §3, the Euler-Lagrange model): the
//! spectral fluid of [`super::spectral`] two-way coupled to the particles through
//! [`super::coupling`].
//!
//! Every particle step the drag of the closure is evaluated at each particle against the fluid
//! velocity of the last fluid step (trilinear, with the steady undisturbed-velocity correction
//! of [`super::coupled`] or the unsteady one of [`super::self_field`], which also takes the
//! particle's own volume out of a local solid fraction) and added to the particle forces with
//! the other effects; the velocity it
//! sees is the one the dashpots see. The particles' drag impulses are summed, and every
//! `substeps` particle steps the fluid takes one step of the summed time with the opposite of
//! those impulses spread on the grid as a force density, so the momentum the fluid gains is the
//! momentum the particles lost, to round-off (the fluid step is chosen by its CFL, coupling and
//! self-feedback limits, ch8-9 §7; the particle step by the contacts).
//!
//! With a coupling filter (`filter_width`, ch8-9 §7) the drag sees the Gaussian-filtered fluid
//! velocity and the reaction is filtered with the same kernel ([`SpectralFluid::set_filter`]).
//!
//! A mean-slip drive (SGSF, ch8-9 §1.4) applies a uniform acceleration g(t) to the particles and
//! the opposite total force to the fluid (the mean pressure gradient), so the total momentum
//! stays fixed; g is set every step from the exact mean-momentum balance so that the mean slip
//! W = ⟨v⟩ − ⟨u⟩ relaxes to its target with time τ: g = (W* − W)/(τ (1 + M_p/M_f)) − ΣF_d/M_p.
//! A body force on the particles (gravity) is carried by a mean pressure gradient in the same way.

use super::coupled::{corrected_drag, linear_coefficient, SelfMobility};
use super::coupling::{interpolate, solid_fraction_into, sphere_volume, spread};
use super::drag::{Closure, DragAt};
use super::fft::C64;
use super::self_field::SelfField;
use super::spectral::SpectralFluid;
use crate::par::{light_parts, pieces, Team};
use crate::state::{Particles, Vec3};

/// The mean-slip drive of a pressure-driven suspension (ch8-9 §1.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipDrive {
    /// Axis of the mean slip (0 = x).
    pub axis: usize,
    /// Target mean slip W* = ⟨v⟩ − ⟨u⟩ along the axis [m/s].
    pub slip: f64,
    /// Relaxation time of the slip toward its target [s].
    pub relax: f64,
}

/// Which solid fraction the closure sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FractionSource {
    /// The box's mean φ (the homogeneous suspensions the closures were fitted to; the default).
    #[default]
    Mean,
    /// The particle volumes spread on the grid, interpolated at the particle.
    Local,
}

/// Cumulative energy exchanges since the start of the run [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FluidCounters {
    /// Work of the drag on the particles, ∫ Σ F_i·v_i dt (negative while the fluid brakes them).
    pub drag_on_particles: f64,
    /// Work of the drag reaction on the fluid, Σ over fluid steps of −Σ_i J_i·ū(x_i) (J_i the
    /// impulse of the step, ū the mean of the fluid velocity before and after it).
    pub drag_on_fluid: f64,
    /// Viscous dissipation of the fluid, ∫ ρ_f ν ⟨|ω|²⟩ L³ dt (trapezoid over fluid steps).
    pub viscous: f64,
    /// Work of the drive on the particles, ∫ Σ m_i g·v_i dt.
    pub drive_on_particles: f64,
    /// Work of the mean pressure gradient (drive and carried weight) on the fluid, ∫ f·⟨u⟩ L³ dt.
    pub drive_on_fluid: f64,
    /// Fluid steps taken.
    pub fluid_steps: u64,
}

/// What a checkpoint needs of the fluid effect to resume bit for bit: the spectral velocity,
/// the local solid fraction of the last fluid step, what the particles owe the fluid since then,
/// and the counters.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidState {
    /// Fourier coefficients of the velocity (x-fastest, n³ per component).
    pub spectrum: [Vec<C64>; 3],
    /// Local solid fraction on the grid at the last fluid step (empty with the mean fraction).
    pub phi: Vec<f64>,
    /// Drag impulse of each particle since the last fluid step [N s].
    pub impulse: Vec<Vec3>,
    /// The drive's acceleration integrated since the last fluid step [m/s].
    pub drive_impulse: Vec3,
    /// Particle steps since the last fluid step.
    pub since: u64,
    /// Time since the last fluid step [s].
    pub elapsed: f64,
    /// Energy counters.
    pub counters: FluidCounters,
    /// The unsteady correction's per-particle disturbances ([`SelfField::state`]; empty when
    /// it is off).
    pub own: Vec<f64>,
}

/// The fluid effect.
pub struct FluidEffect {
    fluid: SpectralFluid,
    rho_f: f64,
    closure: Closure,
    mobility: Option<SelfMobility>,
    fraction: FractionSource,
    mean_phi: f64,
    m_p: f64,
    substeps: u64,
    drive: Option<SlipDrive>,
    body: Option<Vec3>,
    u: [Vec<f64>; 3],
    /// The filtered velocity the particles see, when the fluid has a coupling filter.
    seen: Option<[Vec<f64>; 3]>,
    /// The field the particles saw before the last fluid step (the trapezoid of the work on the
    /// fluid), and the force density of that step: kept, so that a fluid step allocates nothing.
    before: [Vec<f64>; 3],
    force: [Vec<f64>; 3],
    phi: Vec<f64>,
    drag: Vec<Vec3>,
    impulse: Vec<Vec3>,
    accel: Vec3,
    drive_impulse: Vec3,
    since: u64,
    elapsed: f64,
    counters: FluidCounters,
    /// The fluid takes the particles' drag reaction (false: a fluid held at rest, the mean
    /// field's own assumption, ch8 §4.1, a reference that does not conserve momentum).
    two_way: bool,
    /// The unsteady undisturbed-velocity correction: each particle's own disturbance of the
    /// fluid, taken out of the velocity its drag sees (None: off).
    self_field: Option<SelfField>,
    /// Linear drag coefficient of each particle at the last evaluation [N s/m] (computed with
    /// the unsteady correction only, 0 otherwise).
    coef: Vec<f64>,
}

impl FluidEffect {
    /// The effect for `fluid` of density `rho_f` [kg/m³] with drag `closure`, the
    /// undisturbed-velocity correction's self-mobility (None: off), `substeps` particle steps
    /// per fluid step, an optional slip drive and the body acceleration of the particles whose
    /// weight a mean pressure gradient carries.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fluid: SpectralFluid,
        rho_f: f64,
        closure: Closure,
        mobility: Option<SelfMobility>,
        fraction: FractionSource,
        substeps: u64,
        drive: Option<SlipDrive>,
        body: Option<Vec3>,
    ) -> Self {
        let u = fluid.velocity();
        let seen = fluid.filtered_velocity();
        Self {
            fluid,
            rho_f,
            closure,
            mobility,
            fraction,
            mean_phi: 0.0,
            m_p: 0.0,
            substeps: substeps.max(1),
            drive,
            body,
            u,
            seen,
            before: Default::default(),
            force: Default::default(),
            phi: Vec::new(),
            drag: Vec::new(),
            impulse: Vec::new(),
            accel: Vec3::zeros(),
            drive_impulse: Vec3::zeros(),
            since: 0,
            elapsed: 0.0,
            counters: FluidCounters::default(),
            two_way: true,
            self_field: None,
            coef: Vec::new(),
        }
    }

    /// Turns on the unsteady undisturbed-velocity correction ([`SelfField`]) for `particles`
    /// particles, in place of the steady one.
    pub fn set_unsteady_correction(&mut self, particles: usize) {
        self.mobility = None;
        self.self_field = Some(SelfField::new(&self.fluid, self.rho_f, particles));
    }

    /// The self-induced velocity particle `i` sees under the unsteady correction (None: off).
    pub fn self_velocity(&self, i: usize) -> Option<Vec3> {
        self.self_field.as_ref().map(|s| s.seen(i))
    }

    /// Holds the fluid out of the particles' reaction (one-way coupling): the drag acts on the
    /// particles only. A reference for the mean field of ch8 §4.1, whose drag brakes every
    /// particle against a fluid at rest; the gas-solid model itself is two-way.
    pub fn set_one_way(&mut self) {
        self.two_way = false;
    }

    fn h(&self) -> f64 {
        self.fluid.l / self.fluid.n() as f64
    }

    fn refresh_fraction(&mut self, p: &Particles) {
        let l = self.fluid.l;
        self.mean_phi = p.radius.iter().map(|&r| sphere_volume(r)).sum::<f64>() / (l * l * l);
        self.m_p = p.mass.iter().sum();
        if self.fraction == FractionSource::Local {
            let (n, h) = (self.fluid.n(), self.h());
            solid_fraction_into(&mut self.phi, &p.pos, &p.radius, n, h);
        }
    }

    /// Evaluates the drag on every particle at its current position and velocity, and the
    /// drive's acceleration; [`FluidEffect::drag`] and [`FluidEffect::acceleration`] give them.
    /// The particles are cut across `team` as in the step's other light passes.
    pub fn evaluate(&mut self, p: &Particles, team: &Team) {
        if self.drag.len() != p.len() {
            self.drag = vec![Vec3::zeros(); p.len()];
            self.impulse = vec![Vec3::zeros(); p.len()];
            self.refresh_fraction(p);
        }
        let (n, h) = (self.fluid.n(), self.h());
        let u = self.seen.as_ref().unwrap_or(&self.u);
        let (phi_grid, mobility) = (&self.phi, self.mobility.as_ref());
        let (closure, rho_f, nu, mean_phi) =
            (self.closure, self.rho_f, self.fluid.nu, self.mean_phi);
        let local = self.fraction == FractionSource::Local;
        let mean_law = DragAt::new(closure, mean_phi);
        let own = self.self_field.as_ref();
        let inv_cell = 1.0 / (h * h * h);
        // The drag's linear coefficient |F|/|W| of each particle, for the screening of the
        // unsteady correction (ch8-9 §3).
        let mut coef = std::mem::take(&mut self.coef);
        coef.resize(p.len(), 0.0);
        let one = |i: usize, f: &mut Vec3, c: &mut f64| {
            let x = p.pos[i];
            let mut uf = interpolate(u, &x, n, h);
            if let Some(sf) = own {
                uf -= sf.seen(i);
            }
            let law = if local {
                let st = super::coupling::stencil(&x, n, h);
                let mut phi = st.iter().map(|(c, w)| w * phi_grid[*c]).sum::<f64>();
                if own.is_some() {
                    // The particle's own volume, spread and read back with the same weights
                    // (V Σw²/Δx³, about 0.3 V/Δx³), is taken out with its own disturbance: the
                    // closure wants the suspension's fraction around it, which the spread
                    // estimates without bias only without it.
                    let r = p.radius[i];
                    let w2: f64 = st.iter().map(|(_, w)| w * w).sum();
                    phi -= sphere_volume(r) * w2 * inv_cell;
                }
                DragAt::new(closure, phi.clamp(0.0, 0.6))
            } else {
                mean_law
            };
            let slip = uf - p.vel[i];
            let d = 2.0 * p.radius[i];
            *f = corrected_drag(&law, slip, d, rho_f, nu, mobility.map(|m| m.at(&x)));
            if own.is_some() {
                *c = linear_coefficient(&law, slip, *f, d, rho_f, nu);
            }
        };
        let len = p.len();
        team.scatter(
            pieces(
                (&mut self.drag[..], &mut coef[..], 0..len),
                len,
                light_parts(team, len),
            ),
            |(fs, cs, range)| {
                for ((i, f), c) in range.zip(fs).zip(cs) {
                    one(i, f, c);
                }
            },
            |()| {},
        );
        self.coef = coef;
        self.accel = Vec3::zeros();
        if let Some(d) = self.drive {
            let m_p: f64 = p.mass.iter().sum();
            let m_f = self.rho_f * self.fluid.l.powi(3);
            let v_mean: f64 = p
                .vel
                .iter()
                .zip(&p.mass)
                .map(|(v, m)| v[d.axis] * m)
                .sum::<f64>()
                / m_p;
            // The fluid's mean velocity with what it is owed since its last step (drag
            // impulses and the drive's counter-force), so the balance is exact in between.
            let u_mean = self.mean_velocity()[d.axis] + self.pending_momentum()[d.axis] / m_f;
            let w = v_mean - u_mean;
            let f_total: f64 = self.drag.iter().map(|f| f[d.axis]).sum();
            self.accel[d.axis] += (d.slip - w) / (d.relax * (1.0 + m_p / m_f)) - f_total / m_p;
        }
    }

    /// Reorders the particles by `perm` (new index k holds old particle `perm.order()[k]`): the
    /// drag of the last evaluation, the impulses owed to the fluid since its last step, the
    /// drag coefficients and each particle's own disturbance go with their particles. The
    /// fluid's grids are the same; only the order of the sums into them changes.
    pub fn permute(&mut self, perm: &crate::permutation::Permutation) {
        // Before the first evaluation they are empty, and stay so.
        perm.apply_kept(&mut self.drag);
        perm.apply_kept(&mut self.impulse);
        perm.apply_kept(&mut self.coef);
        if let Some(sf) = self.self_field.as_mut() {
            sf.permute(perm);
        }
    }

    /// Drag on each particle at the last evaluation [N].
    pub fn drag(&self) -> &[Vec3] {
        &self.drag
    }

    /// Uniform acceleration of the particles by the drive [m/s²] (a body force such as gravity
    /// is applied by its own effect; the fluid only carries its weight).
    pub fn acceleration(&self) -> Vec3 {
        self.accel
    }

    /// Books one particle step of Δt that used the last evaluation (velocities at its end) and
    /// steps the fluid when its step is due, on the threads of `team`.
    pub fn exchange(&mut self, p: &Particles, dt: f64, team: &Team) {
        let mut on_p = 0.0;
        let mut drive = 0.0;
        for i in 0..p.len() {
            let f = self.drag[i];
            self.impulse[i] += f * dt;
            on_p += f.dot(&p.vel[i]);
            drive += p.mass[i] * self.accel.dot(&p.vel[i]);
        }
        self.counters.drag_on_particles += on_p * dt;
        self.counters.drive_on_particles += drive * dt;
        self.drive_impulse += self.accel * dt;
        self.since += 1;
        self.elapsed += dt;
        if self.since >= self.substeps {
            self.fluid_step(p, team);
        }
    }

    fn fluid_step(&mut self, p: &Particles, team: &Team) {
        let (n, h, l) = (self.fluid.n(), self.h(), self.fluid.l);
        let dt_f = self.elapsed;
        let cells = n * n * n;
        let f = &mut self.force;
        for c in f.iter_mut() {
            c.clear();
            c.resize(cells, 0.0);
        }
        // The spread reaction, and the mean pressure gradient: the particles' drive (and weight)
        // taken from the fluid. A fluid held at rest (one-way) takes neither.
        let mut uniform = Vec3::zeros();
        if self.two_way {
            for (x, j) in p.pos.iter().zip(&self.impulse) {
                spread(f, x, &(-j / dt_f), n, h);
            }
            let m_p: f64 = p.mass.iter().sum();
            let carried = self.drive_impulse / dt_f + self.body.unwrap_or_else(Vec3::zeros);
            uniform = -carried * m_p / (l * l * l);
        }
        for (a, c) in f.iter_mut().enumerate() {
            for v in c.iter_mut() {
                *v = (*v + uniform[a]) / self.rho_f;
            }
        }
        let mean_u = self.mean_velocity();
        let visc = |s: &SpectralFluid| self.rho_f * s.nu * s.enstrophy() * l * l * l;
        let before = visc(&self.fluid);
        // The field the drag saw over the step moves to `before`; its slot takes the old buffer.
        let mut u_before = std::mem::take(&mut self.before);
        std::mem::swap(&mut u_before, self.seen.as_mut().unwrap_or(&mut self.u));
        self.fluid.step_forced(dt_f, &self.force, team);
        let after = visc(&self.fluid);
        self.fluid.velocity_into(&mut self.u, team);
        if let Some(seen) = self.seen.as_mut() {
            self.fluid.filtered_velocity_into(seen, team);
        }
        let u_after = self.coupling_field();
        // The work of the spread reaction on the fluid over its step, trapezoid in time: the
        // spread and the interpolation are adjoint, and the parts of the force the projection
        // and the dealiasing remove do no work on the divergence-free, dealiased field.
        let on_f: f64 = if self.two_way {
            p.pos
                .iter()
                .zip(&self.impulse)
                .map(|(x, j)| {
                    let u = 0.5 * (interpolate(&u_before, x, n, h) + interpolate(u_after, x, n, h));
                    -j.dot(&u)
                })
                .sum()
        } else {
            0.0
        };
        self.counters.drag_on_fluid += on_f;
        self.before = u_before;
        let mean_after = self.mean_velocity();
        self.counters.viscous += 0.5 * (before + after) * dt_f;
        self.counters.drive_on_fluid +=
            uniform.dot(&(0.5 * (mean_u + mean_after))) * l * l * l * dt_f;
        self.counters.fluid_steps += 1;
        if let (true, Some(sf)) = (self.two_way, self.self_field.as_mut()) {
            // Fluid momentum is taken up by the particles' drag at γ = Σc/(ρ_f L³): the
            // Brinkman screening of a particle's disturbance by the others (its own drag does
            // not see it), ch8-9 §3.
            let others = self.coef.len().saturating_sub(1) as f64 / self.coef.len().max(1) as f64;
            let screening = others * self.coef.iter().sum::<f64>() / (self.rho_f * l * l * l);
            sf.step(&p.pos, &self.impulse, dt_f, screening, team);
        }
        for j in self.impulse.iter_mut() {
            *j = Vec3::zeros();
        }
        self.drive_impulse = Vec3::zeros();
        self.since = 0;
        self.elapsed = 0.0;
        self.refresh_fraction(p);
    }

    /// The state a checkpoint stores.
    pub fn state(&self) -> FluidState {
        FluidState {
            spectrum: self.fluid.spectrum().clone(),
            phi: self.phi.clone(),
            impulse: self.impulse.clone(),
            drive_impulse: self.drive_impulse,
            since: self.since,
            elapsed: self.elapsed,
            counters: self.counters,
            own: self
                .self_field
                .as_ref()
                .map_or_else(Vec::new, SelfField::state),
        }
    }

    /// Restores a [`FluidEffect::state`] taken with the particles `p` of the same run.
    pub fn restore(&mut self, p: &Particles, s: FluidState) -> Result<(), String> {
        let cells = self.u[0].len();
        if s.impulse.len() != p.len() {
            return Err(format!(
                "fluid state holds {} particle impulses for {} particles",
                s.impulse.len(),
                p.len()
            ));
        }
        let local = self.fraction == FractionSource::Local;
        if local && s.phi.len() != cells {
            return Err(format!(
                "fluid state holds {} solid-fraction cells, the grid has {cells}",
                s.phi.len()
            ));
        }
        self.fluid.set_spectrum(s.spectrum)?;
        self.u = self.fluid.velocity();
        self.seen = self.fluid.filtered_velocity();
        // The totals (Σ volume, Σ mass) do not depend on the positions; the local fraction is
        // that of the last fluid step, restored below, not that of the present positions.
        self.drag = vec![Vec3::zeros(); p.len()];
        self.refresh_fraction(p);
        if local {
            self.phi = s.phi;
        }
        self.impulse = s.impulse;
        self.drive_impulse = s.drive_impulse;
        self.since = s.since;
        self.elapsed = s.elapsed;
        self.counters = s.counters;
        match self.self_field.as_mut() {
            Some(sf) => sf.restore(&s.own, p.len())?,
            None if !s.own.is_empty() => {
                return Err(
                    "fluid state holds the unsteady correction's disturbances, the scene has none"
                        .to_string(),
                )
            }
            None => {}
        }
        Ok(())
    }

    /// The fluid.
    pub fn fluid(&self) -> &SpectralFluid {
        &self.fluid
    }

    /// Fluid velocity on the grid at the last fluid step, x-fastest [m/s].
    pub fn velocity(&self) -> &[Vec<f64>; 3] {
        &self.u
    }

    /// The grid velocity the drag sees: the coupling-filtered field when the scene sets
    /// `filter_width`, else [`Self::velocity`].
    pub fn coupling_field(&self) -> &[Vec<f64>; 3] {
        self.seen.as_ref().unwrap_or(&self.u)
    }

    /// Mean fluid velocity ⟨u⟩ over the box [m/s].
    pub fn mean_velocity(&self) -> Vec3 {
        let cells = self.u[0].len() as f64;
        Vec3::new(
            self.u[0].iter().sum::<f64>() / cells,
            self.u[1].iter().sum::<f64>() / cells,
            self.u[2].iter().sum::<f64>() / cells,
        )
    }

    /// Fluid kinetic energy ½ρ_f ∫|u|² dV [J].
    pub fn energy(&self) -> f64 {
        self.rho_f * self.fluid.energy() * self.fluid.l.powi(3)
    }

    /// Fluid momentum ρ_f ∫u dV [kg m/s].
    pub fn momentum(&self) -> Vec3 {
        self.mean_velocity() * (self.rho_f * self.fluid.l.powi(3))
    }

    /// The momentum the fluid is owed for the particle steps since its last step (the drag
    /// impulses and the drive's counter-force, not yet applied) [kg m/s].
    pub fn pending_momentum(&self) -> Vec3 {
        -self.impulse.iter().sum::<Vec3>() - self.drive_impulse * self.m_p
    }

    /// Energy counters.
    pub fn counters(&self) -> &FluidCounters {
        &self.counters
    }

    /// Fluid density [kg/m³].
    pub fn density(&self) -> f64 {
        self.rho_f
    }

    /// Particle steps per fluid step.
    pub fn substeps(&self) -> u64 {
        self.substeps
    }

    /// Heap memory of the fluid effect [bytes]: the fluid with the grids its step works in,
    /// the grid copies the particles read, and the per-particle coupling state.
    pub fn heap_bytes(&self) -> usize {
        let grids = |g: &[Vec<f64>; 3]| g.iter().map(|c| c.capacity() * 8).sum::<usize>();
        self.fluid.heap_bytes()
            + grids(&self.u)
            + self.seen.as_ref().map_or(0, grids)
            + grids(&self.before)
            + grids(&self.force)
            + self.phi.capacity() * 8
            + (self.drag.capacity() + self.impulse.capacity()) * 24
            + self.coef.capacity() * 8
            + self.self_field.as_ref().map_or(0, SelfField::heap_bytes)
    }
}
