//! The time step: velocity Verlet for translation and rotation over the composed effects.
//!
//! A step reads as the algorithm (STYLE §2.4): half-kick fused with drift and wrap → pair forces
//! (neighbour refresh inside, skin test) → body forces → half-kick → guard → contact events.
//! Velocity-dependent forces (dashpots, tangential springs) see the half-step velocity, as in
//! LAMMPS (ch2 §6). Each stage is timed; the totals are reported by [`Stepper::timers`].
//! [`Stepper::steps`] takes several steps in one call and, where nothing reads the full-step
//! velocities, carries each step's last kick of v into the next step's first pass (the same
//! state bit for bit).

mod diagnostics;
mod forces;
mod guard;
mod integrate;
mod pair_kernel;
mod timers;

pub use diagnostics::{EnergyCounters, PairForce, StressParts, Tensor};
pub use forces::{Forces, KindForces};
pub use guard::{EnergyWatch, GuardConfig, Instability, InstabilityKind};
pub use pair_kernel::{
    ContactEvent, Pair, PairDiag, PairEnergy, PairHistory, PairKernel, PairStats,
};
pub use timers::StageTimers;

use crate::domain::PeriodicBox;
use crate::fluid::effect::FluidEffect;
pub use crate::par::Team;
use crate::state::{Particles, Vec3};
use std::time::Instant;

/// Everything that is state: particles, domain, clock.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Particle state.
    pub particles: Particles,
    /// Periodic box.
    pub domain: PeriodicBox,
    /// Simulation time t [s].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
}

/// Receives what a step produces besides the state. `()` ignores everything at no cost.
pub trait StepSink {
    /// True when the sink wants contact events (they are only collected then).
    fn wants_contacts(&self) -> bool {
        false
    }
    /// One contact transition at step `step`.
    fn contact(&mut self, _step: u64, _event: &ContactEvent) {}
}

impl StepSink for () {}

/// What one step did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepReport {
    /// Pair statistics of the force evaluation.
    pub pairs: PairStats,
}

/// Which velocity the velocity-dependent forces (dashpots, tangential springs) see.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DashpotVelocity {
    /// The half-step velocity v(t + Δt/2), as LAMMPS does (first-order bias in ε, ch2 §6).
    HalfStep,
    /// The full-step velocity predicted with the previous acceleration,
    /// v(t + Δt) ≈ v(t + Δt/2) + a(t) Δt/2, which removes most of that bias (the default).
    #[default]
    Predicted,
}

/// Advances a [`World`] with the composed kernel; holds only scratch and timers.
pub struct Stepper {
    kernel: Box<dyn PairKernel>,
    body: Option<Vec3>,
    /// Time step Δt [s].
    pub dt: f64,
    forces: Forces,
    guard: GuardConfig,
    timers: StageTimers,
    events: Vec<ContactEvent>,
    primed: bool,
    dashpot: DashpotVelocity,
    old: Forces,
    energy: EnergyWatch,
    counters: Option<EnergyCounters>,
    fluid: Option<Box<FluidEffect>>,
    /// The threads the step's passes are split across (as many as the rayon pool it runs in).
    team: Team,
    /// The last step's second half-kick of v (with the predicted dashpot: its correction) is
    /// still owed (inside [`Stepper::steps`] only).
    owed: bool,
    /// Steps between reorders of the particles into cell order (0: never).
    sort_every: u64,
    /// The last reorder into cell order (buffers kept from reorder to reorder).
    order: crate::permutation::Permutation,
}

impl Stepper {
    /// A stepper for `kernel` with body acceleration `body` (gravity), step `dt` and `guard`.
    pub fn new(
        kernel: Box<dyn PairKernel>,
        body: Option<Vec3>,
        dt: f64,
        guard: GuardConfig,
    ) -> Self {
        Self {
            kernel,
            body,
            dt,
            forces: Forces::default(),
            guard,
            timers: StageTimers::default(),
            events: Vec::new(),
            primed: false,
            dashpot: DashpotVelocity::default(),
            old: Forces::default(),
            energy: EnergyWatch::default(),
            counters: None,
            fluid: None,
            team: Team::default(),
            owed: false,
            sort_every: 0,
            order: Default::default(),
        }
    }

    /// Puts the particles in cell order at every step that is a multiple of `every` (0: never),
    /// as LAMMPS' `atom_modify sort` does, so that a pair's particles stay near in memory however
    /// far the run has mixed them. A reorder moves the particles to new indices (their ids go
    /// with them), renames the pairs of the neighbour list and keeps every contact's history;
    /// the trajectory is that of the run without it up to the rounding of the reordered sums
    /// (and the same bit for bit for any thread count, and across a checkpoint). A fluid
    /// effect's per-particle coupling state (drag, owed impulses, own disturbances) goes with
    /// its particles.
    pub fn set_sort_every(&mut self, every: u64) {
        self.sort_every = every;
    }

    /// Steps between reorders of the particles (0: never).
    pub fn sort_every(&self) -> u64 {
        self.sort_every
    }

    /// Reorders the particles of `world` into cell order ([`Stepper::set_sort_every`]) with
    /// everything of the step that is per particle: the forces, the previous forces an owed
    /// correction needs, the fluid's coupling state and the contact history of the pair kernel.
    fn reorder(&mut self, world: &mut World) {
        let t = Instant::now();
        let mut domain = world.domain;
        domain.set_time(world.time);
        // The list's cells: the neighbours of a cell's particles are in the cells next to it.
        let perm = &mut self.order;
        self.kernel.cell_order(&world.particles, &domain, perm);
        world.particles.permute(perm);
        self.forces.permute(perm);
        self.old.permute(perm);
        if let Some(f) = self.fluid.as_mut() {
            f.permute(perm);
        }
        self.kernel
            .reorder(perm, &self.team, &world.particles, &domain);
        self.timers.sort += t.elapsed();
        self.timers.sorts += 1;
    }

    /// Whether the step about to be taken starts with a reorder.
    fn sort_due(&self, world: &World) -> bool {
        self.sort_every > 0
            && world.step.is_multiple_of(self.sort_every)
            && world.particles.len() > 1
    }

    /// Couples a fluid to the particles (ch8-9 §3); its drag joins the forces from the next
    /// evaluation on.
    pub fn set_fluid(&mut self, fluid: FluidEffect) {
        self.fluid = Some(Box::new(fluid));
        self.primed = false;
    }

    /// The fluid effect, if the scene has one.
    pub fn fluid(&self) -> Option<&FluidEffect> {
        self.fluid.as_deref()
    }

    /// The fluid effect, mutable (a resume restores its state).
    pub fn fluid_mut(&mut self) -> Option<&mut FluidEffect> {
        self.fluid.as_deref_mut()
    }

    /// Chooses the velocity the dashpots see (default: predicted full step).
    pub fn set_dashpot_velocity(&mut self, d: DashpotVelocity) {
        self.dashpot = d;
    }

    /// Keeps per-kind forces from now on (for two-point budgets); costs one extra gather.
    pub fn split_forces(&mut self, on: bool) {
        if on != self.forces.by_kind.is_some() {
            self.primed = false;
        }
        self.forces = Forces::new(self.forces.force.len(), on);
    }

    /// Keeps per-pair diagnostics and integrates the energy counters from the next force
    /// evaluation on (stress and energy budget on request; off costs nothing). Counters start
    /// at zero when switched on.
    pub fn set_diagnostics(&mut self, on: bool) {
        self.kernel.set_diagnostics(on);
        self.counters = on.then(EnergyCounters::default);
        self.primed = false;
    }

    /// The energy counters (None unless diagnostics are on).
    pub fn counters(&self) -> Option<&EnergyCounters> {
        self.counters.as_ref()
    }

    /// Restores the energy counters (resuming from a checkpoint).
    pub fn set_counters(&mut self, c: EnergyCounters) {
        if self.counters.is_some() {
            self.counters = Some(c);
        }
    }

    /// The stress of the last evaluated state split by kind (None unless diagnostics are on).
    pub fn stress(&self, world: &World) -> Option<StressParts> {
        self.counters.is_some().then(|| {
            let mut d = world.domain;
            d.set_time(world.time);
            diagnostics::stress(&world.particles, &d, self.kernel.diagnostics())
        })
    }

    /// The interacting pairs of the last evaluation with their forces by kind (None unless
    /// diagnostics are on).
    pub fn pair_forces(&self) -> Option<Vec<diagnostics::PairForce>> {
        self.counters
            .is_some()
            .then(|| diagnostics::pair_forces(self.kernel.list(), self.kernel.diagnostics()))
    }

    /// The composed pair kernel.
    pub fn kernel(&self) -> &dyn PairKernel {
        &*self.kernel
    }

    /// Mutable access to the kernel (checkpoint restore).
    pub fn kernel_mut(&mut self) -> &mut dyn PairKernel {
        &mut *self.kernel
    }

    /// Forces of the last evaluation.
    pub fn forces(&self) -> &Forces {
        &self.forces
    }

    /// Replaces the forces of the last evaluation (resuming from a checkpoint).
    pub fn set_forces(&mut self, force: Vec<Vec3>, torque: Vec<Vec3>) {
        let split = self.forces.by_kind.is_some();
        self.forces = Forces::new(force.len(), split);
        self.forces.force = force;
        self.forces.torque = torque;
        self.forces.unlist();
        self.primed = true;
    }

    /// Heap memory of the step: forces (and the predicted-dashpot copy), neighbour list,
    /// contact history and per-pair scratch [bytes]; the particles are counted separately.
    pub fn heap_bytes(&self) -> usize {
        self.forces.heap_bytes()
            + self.old.heap_bytes()
            + self.kernel.heap_bytes()
            + self.events.capacity() * std::mem::size_of::<ContactEvent>()
    }

    /// Stage timers accumulated so far.
    pub fn timers(&self) -> &StageTimers {
        &self.timers
    }

    /// Evaluates the forces of the current state (before the first step).
    pub fn prime(&mut self, world: &World) -> PairStats {
        let n = world.particles.len();
        if self.forces.force.len() != n {
            self.forces = Forces::new(n, self.forces.by_kind.is_some());
        }
        let mut domain = world.domain;
        domain.set_time(world.time);
        self.fit_team();
        let stats = self.kernel.compute(
            &self.team,
            &world.particles,
            &domain,
            self.dt,
            &mut self.forces,
            None,
        );
        self.add_body(&world.particles);
        self.add_hydro(&world.particles);
        self.primed = true;
        stats
    }

    /// Evaluates the forces of the current state unless they are known already (after a step,
    /// or restored from a checkpoint with [`Stepper::set_forces`]).
    pub fn ensure_primed(&mut self, world: &World) {
        if !self.primed {
            self.prime(world);
        }
    }

    /// Whether the forces list the particles they act on when those are few, so that the
    /// kicks visit only them (on by default; the state is the same bit for bit either way).
    pub fn set_sparse_forces(&mut self, on: bool) {
        self.kernel.set_sparse(on);
    }

    /// Sizes the team to the rayon pool the stepper runs in (a stepper moved into a pool of
    /// another size follows it).
    fn fit_team(&mut self) {
        let want = rayon::current_num_threads().min(crate::par::MAX_PARTS);
        // Compared with the size asked for, so that a refused member is not asked for again
        // at every step.
        if self.team.requested() != want {
            self.team = Team::new(want);
        }
    }

    /// One velocity-Verlet step.
    pub fn step(
        &mut self,
        world: &mut World,
        sink: &mut impl StepSink,
    ) -> Result<StepReport, Instability> {
        self.advance(world, sink, false)
    }

    /// `k` velocity-Verlet steps (the last one's report), the same bit for bit as `k` calls
    /// of [`Stepper::step`]. Nothing outside reads the state between them, so at the steps
    /// where nothing inside does either (no energy counters, no fluid, no energy check at that
    /// step), the second half-kick of v is carried into the next step's fused
    /// kick and drift, v + F/m Δt/2 + F/m Δt/2 in the same two roundings (with the predicted
    /// dashpot its correction, v + (F − F_old)/m Δt/2 + F/m Δt/2): one pass over the particles
    /// less per step. An unstable step settles the owed kick before it reports.
    pub fn steps(
        &mut self,
        world: &mut World,
        k: u64,
        sink: &mut impl StepSink,
    ) -> Result<StepReport, Instability> {
        let mut last = StepReport::default();
        for s in 0..k {
            let defer = s + 1 < k && self.may_defer_kick(world);
            last = self.advance(world, sink, defer)?;
        }
        Ok(last)
    }

    /// Whether the step about to be taken may leave its second half-kick of v owed: nothing
    /// at its end reads the full-step velocities.
    fn may_defer_kick(&self, world: &World) -> bool {
        let end = world.step + 1;
        self.counters.is_none() && self.fluid.is_none() && !self.energy_check_at(world, end)
    }

    /// Adds the owed second half-kick of v (or its correction), if any.
    fn settle(&mut self, world: &mut World) {
        if !std::mem::take(&mut self.owed) {
            return;
        }
        let p = &mut world.particles;
        if self.dashpot == DashpotVelocity::Predicted {
            integrate::correct_v(&self.team, p, &self.forces, &self.old, self.dt);
        } else {
            integrate::half_kick(&self.team, p, &self.forces, self.dt, false);
        }
    }

    /// One step; with `defer` its second half-kick of v is left owed to the next one.
    fn advance(
        &mut self,
        world: &mut World,
        sink: &mut impl StepSink,
        defer: bool,
    ) -> Result<StepReport, Instability> {
        self.fit_team();
        self.ensure_primed(world);
        if self.sort_due(world) {
            self.reorder(world);
        }
        let dt = self.dt;
        let torques = self.kernel.torques();
        let t0 = Instant::now();
        // The sliding images are where they are at t + Δt (ch4 §1.5).
        world.domain.set_time(world.time + dt);
        let predict = self.dashpot == DashpotVelocity::Predicted;
        // The old forces still hold the previous step's, which its correction needs.
        let owed = match (std::mem::take(&mut self.owed), predict) {
            (false, _) => integrate::Owed::Nothing,
            (true, false) => integrate::Owed::Kick,
            (true, true) => integrate::Owed::Correction(&self.old),
        };
        if torques {
            integrate::kick_omega(&self.team, &mut world.particles, &self.forces, 0.5 * dt);
        }
        let drift = integrate::kick_drift(
            &self.team,
            &mut world.particles,
            &self.forces,
            &world.domain,
            dt,
            self.counters.is_some(),
            owed,
        );
        let crossing = drift.gained;
        self.kernel.drifted(drift.max_step);
        if predict {
            // Without torques ω is never kicked, so the old torques are never read.
            self.old.copy_from(&self.forces, torques);
            integrate::half_kick(&self.team, &mut world.particles, &self.old, dt, torques);
        }
        let t2 = Instant::now();
        let want = sink.wants_contacts();
        self.events.clear();
        let pairs = self.kernel.compute(
            &self.team,
            &world.particles,
            &world.domain,
            dt,
            &mut self.forces,
            want.then_some(&mut self.events),
        );
        self.add_body(&world.particles);
        self.add_hydro(&world.particles);
        if let Some(c) = self.counters.as_mut() {
            c.add_pairs(self.kernel.diagnostics(), dt, &world.domain);
            c.shear_work += crossing;
        }
        let t3 = Instant::now();
        if defer {
            // ω is kicked now; only the kick of v is carried.
            if torques && predict {
                integrate::correct_omega(
                    &self.team,
                    &mut world.particles,
                    &self.forces,
                    &self.old,
                    dt,
                );
            } else if torques {
                integrate::kick_omega(&self.team, &mut world.particles, &self.forces, 0.5 * dt);
            }
            self.owed = true;
            self.timers.carried += 1;
        } else if predict {
            integrate::correct_kick(
                &self.team,
                &mut world.particles,
                &self.forces,
                &self.old,
                dt,
                torques,
            );
        } else {
            integrate::half_kick(&self.team, &mut world.particles, &self.forces, dt, torques);
        }
        if let Some(c) = self.counters.as_mut() {
            c.add_heating(&world.particles, &world.domain, dt);
        }
        if let Some(f) = self.fluid.as_mut() {
            f.exchange(&world.particles, dt, &self.team);
        }
        world.step += 1;
        world.time += dt;
        let t4 = Instant::now();
        let verdict = self
            .guard
            .check(world, &pairs, drift.finite)
            .and_then(|()| self.check_energy(world));
        if verdict.is_err() {
            self.settle(world);
        }
        for e in &self.events {
            sink.contact(world.step, e);
        }
        let t5 = Instant::now();
        self.timers.add(t0, t2, t3, t4, t5, pairs.rebuilt);
        verdict.map(|()| StepReport { pairs })
    }

    /// Whether the energy-growth guard looks at the state after step `step`. Gravity, shear
    /// and a fluid do work on the particles: it watches unforced scenes only.
    fn energy_check_at(&self, world: &World, step: u64) -> bool {
        self.guard.energy_growth.is_some()
            && self.body.is_none()
            && self.fluid.is_none()
            && !world.domain.is_sheared()
            && step.is_multiple_of(self.guard.energy_every.max(1))
    }

    /// The energy-growth guard (ch2 §6: instability is detected, not integrated).
    fn check_energy(&mut self, world: &World) -> Result<(), Instability> {
        let Some(bound) = self.guard.energy_growth else {
            return Ok(());
        };
        if !self.energy_check_at(world, world.step) {
            return Ok(());
        }
        let (k, e) = self.kinetic_and_energy(world);
        match self.energy.update(e, k, bound) {
            None => Ok(()),
            Some((minimum, kinetic)) => {
                let p = &world.particles;
                let mut order: Vec<usize> = (0..p.len()).collect();
                order.sort_by(|&a, &b| p.vel[b].norm_squared().total_cmp(&p.vel[a].norm_squared()));
                Err(Instability {
                    step: world.step,
                    ids: order.iter().take(3).map(|&i| p.id[i]).collect(),
                    kind: InstabilityKind::EnergyGrowth {
                        minimum,
                        now: e,
                        kinetic,
                        bound,
                    },
                })
            }
        }
    }

    fn add_body(&mut self, p: &Particles) {
        let Some(g) = self.body else { return };
        self.forces.unlist();
        for (f, m) in self.forces.force.iter_mut().zip(&p.mass) {
            *f += g * *m;
        }
        if let Some(k) = self.forces.by_kind.as_mut() {
            for (f, m) in k.body.iter_mut().zip(&p.mass) {
                *f = g * *m;
            }
        }
    }

    /// The fluid's drag and the drive's uniform acceleration, evaluated at the velocities the
    /// dashpots see (ch8-9 §3).
    fn add_hydro(&mut self, p: &Particles) {
        let Some(fl) = self.fluid.as_mut() else {
            return;
        };
        fl.evaluate(p, &self.team);
        self.forces.unlist();
        let g = fl.acceleration();
        for ((f, d), m) in self.forces.force.iter_mut().zip(fl.drag()).zip(&p.mass) {
            *f += d + g * *m;
        }
        if let Some(k) = self.forces.by_kind.as_mut() {
            k.hydro.copy_from_slice(fl.drag());
            let b = self.body.unwrap_or_else(Vec3::zeros) + g;
            for (f, m) in k.body.iter_mut().zip(&p.mass) {
                *f = b * *m;
            }
        }
    }

    /// Total mechanical energy: kinetic (translational + rotational) plus pair energies [J].
    pub fn energy(&self, world: &World) -> f64 {
        self.kinetic_and_energy(world).1
    }

    /// The kinetic energy (translation and rotation) and the total mechanical energy, kinetic
    /// + stored in the pairs [J].
    fn kinetic_and_energy(&self, world: &World) -> (f64, f64) {
        let p = &world.particles;
        let k = p.kinetic_translational() + p.kinetic_rotational();
        (k, k + self.kernel.energy(p, &world.domain).total())
    }
}
