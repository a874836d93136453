//! The composed pair loop `Pair<N, C, T>`: one monomorphised kernel per combination of laws.
//!
//! Per step: refresh the Verlet list if the skin is used up (carrying contact history across),
//! then evaluate the listed pairs chunk by chunk. A chunk is a run of particles (set by N alone)
//! with their rows of pairs; it adds each pair force straight into its own particles and keeps
//! the forces on particles of later chunks aside, and those are added after all chunks, chunk by
//! chunk. The sum order never depends on the thread count, so runs are bit-identical for any
//! number of threads.

use super::forces::{ascending_union, Forces};
use crate::domain::{Images2, PeriodicBox};
use crate::effects::{CohesionLaw, NormalLaw, PairGeom, Resolved, TangentialLaw, TorquePair};
use crate::neighbours::{VerletList, SWAPPED};
use crate::par::{light_parts, Team};
use crate::permutation::Permutation;
use crate::state::{fit_room, make_room, Particles, Vec3};
use rayon::prelude::*;

/// A contact began or ended between two particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Stable id of the first particle.
    pub id_i: u64,
    /// Stable id of the second particle.
    pub id_j: u64,
    /// True when the contact began, false when it ended.
    pub began: bool,
    /// Normal relative velocity at the event [m/s] (negative on impact).
    pub v_n: f64,
}

/// Contact history of one pair, keyed by stable ids, for checkpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairHistory {
    /// Stable id of the first particle.
    pub id_i: u64,
    /// Stable id of the second particle.
    pub id_j: u64,
    /// In contact at the checkpoint.
    pub touching: bool,
    /// Tangential history (zeros when frictionless).
    pub history: [f64; 3],
}

/// What one pair pass saw.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairStats {
    /// Pairs in contact now.
    pub contacts: usize,
    /// Contacts that began this step.
    pub began: usize,
    /// Contacts that ended this step.
    pub ended: usize,
    /// Largest overlap over contact distance, δ/l_ref.
    pub max_overlap: f64,
    /// Dense indices of the pair with the largest overlap.
    pub worst_pair: (u32, u32),
    /// True when the neighbour list was rebuilt.
    pub rebuilt: bool,
}

/// What only the step knows about one listed pair, kept when diagnostics are on (ch4 §2.1
/// stress, energy budget; ch11 hard case "contact stress from the contact list").
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairDiag {
    /// Nearest-image separation r = x_i − x_j [m].
    pub r: Vec3,
    /// Normal contact force on i (spring + dashpot) [N].
    pub f_normal: Vec3,
    /// Tangential (friction) force on i [N].
    pub f_tangential: Vec3,
    /// Cohesive force on i [N].
    pub f_cohesion: Vec3,
    /// Streaming-velocity jump of the image of j [m/s] (0 unless across the sliding boundary).
    pub jump: f64,
    /// Power of the dashpot on the relative motion, b v_n² ≤ 0 [W].
    pub p_dashpot: f64,
    /// Power of the tangential force on the relative surface motion F_t·v_t [W].
    pub p_tangential: f64,
    /// In contact (overlapping).
    pub touching: bool,
}

/// Energies stored in the pairs [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairEnergy {
    /// Normal springs.
    pub elastic: f64,
    /// Cohesive potential (shifted to zero at the cutoff).
    pub cohesive: f64,
    /// Tangential springs.
    pub tangential: f64,
}

impl PairEnergy {
    /// Sum of all parts.
    pub fn total(&self) -> f64 {
        self.elastic + self.cohesive + self.tangential
    }
}

/// The pair forces of a scene, composed once (ARCHITECTURE "effects are composed").
pub trait PairKernel: Send + Sync {
    /// Names of the composed laws (`lsd+vdw_well`).
    fn name(&self) -> String;
    /// Evaluates all pair forces into `out` (zeroing it first); `events` receives contact
    /// transitions when given.
    /// The pair loop's chunks are split across `team` (a dense list) or run on the calling
    /// thread (a sparse one); the forces are the same bit for bit either way.
    fn compute(
        &mut self,
        team: &Team,
        p: &Particles,
        domain: &PeriodicBox,
        dt: f64,
        out: &mut Forces,
        events: Option<&mut Vec<ContactEvent>>,
    ) -> PairStats;
    /// Whether the forces list the particles they act on when those are few (on by default;
    /// the state is the same either way, only the kicks visit fewer particles).
    fn set_sparse(&mut self, on: bool);
    /// Every particle moved by at most `max_step` [m] since the last evaluation (the drift's
    /// max |v| Δt); the neighbour list skips its skin scan while the summed bound allows.
    fn drifted(&mut self, max_step: f64);
    /// Energies stored in the listed pairs at the current state.
    fn energy(&self, p: &Particles, domain: &PeriodicBox) -> PairEnergy;
    /// Resolved parameters of every composed law.
    fn table(&self) -> Vec<Resolved>;
    /// Heap memory of the list, the contact history and the per-pair scratch [bytes].
    fn heap_bytes(&self) -> usize;
    /// Interaction reach beyond contact [m].
    fn reach(&self) -> f64;
    /// Whether the composed laws exert torques (a tangential law is present); without them the
    /// angular velocities never change and the integrator skips them.
    fn torques(&self) -> bool;
    /// The neighbour list.
    fn list(&self) -> &VerletList;
    /// Contact history of every listed pair that has any (for checkpoints).
    fn history(&self, p: &Particles) -> Vec<PairHistory>;
    /// Rebuilds the list for `p` and restores history from a checkpoint.
    fn restore_history(&mut self, p: &Particles, domain: &PeriodicBox, h: &[PairHistory]);
    /// Puts into `into` the particles of `p` in the order of the list's cells (the list's
    /// grid and the buffers of `into` kept).
    fn cell_order(&mut self, p: &Particles, domain: &PeriodicBox, into: &mut Permutation);
    /// Follows the reorder `perm` of the particles (`p` in the new order): the list is built
    /// afresh across `team`, and every contact keeps its history (seen from the other particle
    /// when the pair is now listed the other way round).
    fn reorder(&mut self, perm: &Permutation, team: &Team, p: &Particles, domain: &PeriodicBox);
    /// Keeps a [`PairDiag`] per listed pair from the next evaluation on (off: no cost).
    fn set_diagnostics(&mut self, on: bool);
    /// Per-pair diagnostics of the last evaluation, indexed like the list (empty when off).
    fn diagnostics(&self) -> &[PairDiag];
}

/// The generic pair kernel over a normal, a cohesion and a tangential law.
pub struct Pair<N: NormalLaw, C: CohesionLaw, T: TangentialLaw> {
    /// Normal contact law.
    pub normal: N,
    /// Cohesion law (`()` when absent).
    pub cohesion: C,
    /// Tangential law (`()` when absent).
    pub tangential: T,
    list: VerletList,
    /// Tangential history of the touching pairs only, per chunk and in pair order: pair q has
    /// an entry exactly when `touching[q]`, since a pair apart has none (it starts from zero
    /// at its next contact). In dense shear a fifth of the listed pairs touch, so this holds
    /// 24 bytes per contact instead of per listed pair.
    hist: Vec<Vec<T::History>>,
    /// The next evaluation's history per chunk (swapped with `hist`, capacity kept).
    hist_next: Vec<Vec<T::History>>,
    /// In contact at the last evaluation, per listed pair.
    touching: Vec<bool>,
    /// Scratch for this step's contact flags (swapped with `touching`, never reallocated).
    now: Vec<bool>,
    /// Per chunk, its pair forces on particles of later chunks (capacity kept across steps).
    spills: Vec<Vec<Spill<T::Torque>>>,
    /// Per chunk, its particles a pair force acted on (ascending), while they are few.
    acting: Vec<Vec<u32>>,
    /// Whether the forces come with the list of the particles they act on when that list is
    /// short (see [`Forces::acting`]); off, every kick visits every particle.
    sparse: bool,
    /// Scratch: the particles of later chunks that spilled forces act on.
    spilled: Vec<u32>,
    kinds: Vec<[Vec3; 3]>,
    /// Fewer listed pairs than this run the chunks on the calling thread.
    serial_below: usize,
    diag_on: bool,
    diag: Vec<PairDiag>,
}

/// Particles per chunk of the pair sum (at least two chunks): set by N alone, never by the thread
/// count. Pairs whose second particle lies in a later chunk are kept aside (a few per cent of
/// them at this size in a spatially sorted dense packing).
const CHUNK: usize = 4096;

/// Entries a chunk's history buffer may hold unused beyond a quarter of its room before it is
/// shrunk (3 kB): a few contacts wander by more than a quarter between rebuilds (a dilute
/// gas-solid flow's 5 to 25), and a buffer shrunk at a low would grow again at the next high.
const HISTORY_SPARE: usize = 128;

/// Pairs per block of the passes over a chunk's pairs (a 7 kB stack buffer).
const NEAR_BLOCK: usize = 128;

/// A listed pair within the interaction range, found by the first pass over a chunk's pairs.
#[derive(Debug, Clone, Copy, Default)]
struct Near {
    /// Pair index in the list.
    q: u32,
    /// Index of its history among the chunk's pairs touching at the last evaluation.
    at: u32,
    /// Nearest-image separation r = x_i − x_j [m] and the streaming jump of that image (copied
    /// from the block's images for the near ones only).
    sep: Vec3,
    jump: f64,
    /// |r| and 1/|r|, filled for the near pairs of a block before their forces.
    dist: f64,
    inv: f64,
}

/// A pair force on a particle of a later chunk, added once every chunk is done.
#[derive(Debug, Clone, Copy)]
struct Spill<Tq> {
    j: u32,
    /// Force on the first particle of the pair (the second gets −f).
    f: Vec3,
    torque: Tq,
}

/// What one run of chunks saw.
#[derive(Debug, Clone, Copy)]
struct ChunkStats {
    contacts: usize,
    began: usize,
    ended: usize,
    /// Largest overlap and its pair index (lowest index among ties).
    worst: (f64, usize),
    /// A chunk had too many acting particles to list them.
    crowded: bool,
}

impl ChunkStats {
    const NONE: Self = Self {
        contacts: 0,
        began: 0,
        ended: 0,
        worst: (0.0, 0),
        crowded: false,
    };

    fn merge(self, b: Self) -> Self {
        Self {
            contacts: self.contacts + b.contacts,
            began: self.began + b.began,
            ended: self.ended + b.ended,
            worst: worst_of(self.worst, b.worst),
            crowded: self.crowded || b.crowded,
        }
    }
}

/// The mutable state of a run of chunks: its particles' forces and torques, its pairs' history,
/// contact flags and (when kept) diagnostics and per-kind forces, and its chunks' spills.
struct Span<'a, H, Tq> {
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    /// Per chunk, the history of its pairs touching at the last evaluation.
    hist: &'a [Vec<H>],
    /// Per chunk, the history of its pairs touching now (filled by the evaluation).
    next: &'a mut [Vec<H>],
    now: &'a mut [bool],
    diag: &'a mut [PairDiag],
    kinds: &'a mut [[Vec3; 3]],
    spills: &'a mut [Vec<Spill<Tq>>],
    acting: &'a mut [Vec<u32>],
}

impl<'a, H, Tq> Span<'a, H, Tq> {
    /// Splits after `particles` particles, `pairs` pairs and `chunks` chunks (the per-pair
    /// diagnostics and kinds only when kept).
    fn split(self, particles: usize, pairs: usize, chunks: usize) -> (Self, Self) {
        fn cut<T>(v: &mut [T], at: usize) -> (&mut [T], &mut [T]) {
            let at = if v.is_empty() { 0 } else { at };
            v.split_at_mut(at)
        }
        let (fa, fb) = self.force.split_at_mut(particles);
        let (ta, tb) = self.torque.split_at_mut(particles);
        let (ha, hb) = self.hist.split_at(chunks);
        let (xa, xb) = self.next.split_at_mut(chunks);
        let (na, nb) = self.now.split_at_mut(pairs);
        let (da, db) = cut(self.diag, pairs);
        let (ka, kb) = cut(self.kinds, pairs);
        let (sa, sb) = self.spills.split_at_mut(chunks);
        let (aa, ab) = self.acting.split_at_mut(chunks);
        (
            Span {
                force: fa,
                torque: ta,
                hist: ha,
                next: xa,
                now: na,
                diag: da,
                kinds: ka,
                spills: sa,
                acting: aa,
            },
            Span {
                force: fb,
                torque: tb,
                hist: hb,
                next: xb,
                now: nb,
                diag: db,
                kinds: kb,
                spills: sb,
                acting: ab,
            },
        )
    }
}

/// The read-only inputs of one evaluation.
struct Step<'a> {
    p: &'a Particles,
    domain: &'a PeriodicBox,
    dt: f64,
    chunks: usize,
    /// The particles the last evaluation's forces acted on, when they were listed: only
    /// these are non-zero.
    prev: Option<&'a [u32]>,
    /// Whether to list the particles acted on.
    list_acting: bool,
}

impl Step<'_> {
    /// First particle of chunk `c` (`N` for `c` = chunks).
    #[inline]
    fn bound(&self, c: usize) -> usize {
        chunk_bound(self.p.len(), self.chunks, c)
    }
}

/// First particle of chunk `c` of `chunks` over `n` particles (`n` for `c` = chunks).
#[inline]
fn chunk_bound(n: usize, chunks: usize, c: usize) -> usize {
    c * n / chunks
}

/// Chunks of the pair sum for `n` particles: a power of two, so that the runs of whole chunks
/// given to 2, 4 or 8 threads are equal.
fn chunk_count(n: usize) -> usize {
    if n < 2 {
        1
    } else {
        n.div_ceil(CHUNK).max(2).next_power_of_two()
    }
}

/// Per-pair result before it is stored.
struct PairResult<Tq> {
    /// Some force acts (a contact, or cohesion within reach).
    acts: bool,
    f_contact: Vec3,
    f_cohesion: Vec3,
    f_friction: Vec3,
    torque: Tq,
    touching: bool,
    overlap: f64,
    r: Vec3,
    jump: f64,
    p_dashpot: f64,
    p_tangential: f64,
}

impl<Tq: Default> PairResult<Tq> {
    /// No force, no contact, at separation `r` with the streaming jump `jump`.
    #[inline(always)]
    fn apart(r: Vec3, jump: f64) -> Self {
        Self {
            acts: false,
            f_contact: Vec3::zeros(),
            f_cohesion: Vec3::zeros(),
            f_friction: Vec3::zeros(),
            torque: Tq::default(),
            touching: false,
            overlap: 0.0,
            r,
            jump,
            p_dashpot: 0.0,
            p_tangential: 0.0,
        }
    }

    fn diag(&self) -> PairDiag {
        PairDiag {
            r: self.r,
            f_normal: self.f_contact,
            f_tangential: self.f_friction,
            f_cohesion: self.f_cohesion,
            jump: self.jump,
            p_dashpot: self.p_dashpot,
            p_tangential: self.p_tangential,
            touching: self.touching,
        }
    }
}

impl<N: NormalLaw, C: CohesionLaw, T: TangentialLaw> Pair<N, C, T> {
    /// Composes the laws with a Verlet skin `skin` [m].
    pub fn new(normal: N, cohesion: C, tangential: T, skin: f64) -> Self {
        let reach = cohesion.reach();
        Self {
            normal,
            cohesion,
            tangential,
            list: VerletList::new(reach, skin),
            hist: Vec::new(),
            hist_next: Vec::new(),
            touching: Vec::new(),
            now: Vec::new(),
            spills: Vec::new(),
            acting: Vec::new(),
            sparse: true,
            spilled: Vec::new(),
            kinds: Vec::new(),
            serial_below: crate::par::TEAM_PAIRS_BELOW,
            diag_on: false,
            diag: Vec::new(),
        }
    }

    fn rebuild(&mut self, team: &Team, p: &Particles, domain: &PeriodicBox) {
        let (touching, hist) = (&self.touching, &self.hist);
        let to = (&mut self.now, &mut self.hist_next);
        // The old contacts are the kept pairs: a found one's rank is its history's.
        let kept = |q: usize| touching[q];
        self.list
            .build(team, &p.pos, &p.radius, domain, kept, |carried, row| {
                let from = carried.map(|r| r.map(|r| (r as usize, false)));
                carry_over::<T>(p.len(), row, from, hist, to);
            });
        self.take_carried();
    }

    /// After [`carry_over`]: the carried state is the current one, and every chunk's history
    /// buffers have room for its contacts and an eighth more, so that contacts beginning until
    /// the next rebuild rarely reallocate: a buffer with less room is grown to that and an
    /// eighth ([`make_room`]), one with more than a quarter (and [`HISTORY_SPARE`]) beyond it
    /// is shrunk to it, and one
    /// in between is left as it is (a settled run's contact count wanders within it, and
    /// allocates nothing). A melting lattice start or a shear start's transient touches more
    /// pairs than the flow that follows; a rule of twice the room kept up to 2.5 times the
    /// contacts' 24 bytes each (in dense shear 53 of the 324 bytes a particle).
    fn take_carried(&mut self) {
        std::mem::swap(&mut self.touching, &mut self.now);
        std::mem::swap(&mut self.hist, &mut self.hist_next);
        let chunks = self.hist.len();
        self.hist_next.resize_with(chunks, Vec::new);
        for (kept, next) in self.hist.iter_mut().zip(&mut self.hist_next) {
            let room = kept.len() + kept.len() / 8 + 16;
            for v in [kept, next] {
                if v.capacity() > room + room / 4 + HISTORY_SPARE {
                    v.shrink_to(room);
                }
                make_room(v, room);
            }
        }
    }

    /// Builds a fresh list for `p` (the build count goes on) and gives the pairs of `kept`,
    /// (i, j, touching, history) in indices of `p` and either order, their contact state; a
    /// pair no longer listed is dropped.
    fn carry(
        &mut self,
        p: &Particles,
        domain: &PeriodicBox,
        kept: Vec<(u32, u32, bool, T::History)>,
    ) {
        let (builds, scans) = (self.list.builds, self.list.scans);
        self.list = VerletList::new(self.list.reach, self.list.skin);
        // A fresh list carries nothing over: the state comes from `kept` below.
        let none = |_: usize| false;
        self.list
            .build(&Team::default(), &p.pos, &p.radius, domain, none, |_, _| {});
        self.list.builds += builds;
        self.list.scans = scans;
        let pairs = self.list.len();
        let mut state = vec![(false, T::History::default()); pairs];
        for (a, b, touching, h) in kept {
            let (i, j, h) = if a < b {
                (a, b, h)
            } else {
                (b, a, T::history_swapped(&h))
            };
            let (s, t) = (
                self.list.row[i as usize] as usize,
                self.list.row[i as usize + 1] as usize,
            );
            if let Ok(k) = self.list.pj[s..t].binary_search(&j) {
                state[s + k] = (touching, h);
            }
        }
        // The restored state as the old list of a rebuild that found the same pairs.
        let touching: Vec<bool> = state.iter().map(|e| e.0).collect();
        let hist = vec![state
            .iter()
            .filter(|e| e.0)
            .map(|e| e.1)
            .collect::<Vec<_>>()];
        let mut at = 0;
        let from = touching.iter().map(|&t| {
            let r = at;
            at += t as usize;
            t.then_some((r, false))
        });
        carry_over::<T>(
            p.len(),
            &self.list.row,
            from,
            &hist,
            (&mut self.now, &mut self.hist_next),
        );
        self.take_carried();
    }

    /// The history of every listed pair in list order (zero for a pair apart).
    fn histories(&self) -> impl Iterator<Item = T::History> + '_ {
        let mut kept = self.hist.iter().flatten();
        self.touching.iter().map(move |&t| {
            if t {
                kept.next().copied().unwrap_or_default()
            } else {
                T::History::default()
            }
        })
    }

    #[inline(always)]
    fn geom(&self, p: &Particles, domain: &PeriodicBox, i: usize, j: usize) -> PairGeom {
        // Across a sliding boundary the image of j moves with the jump J (0 otherwise).
        let (r, jump) = domain.min_image_jump(p.pos[i] - p.pos[j]);
        self.geom_at(p, i, j, r, jump)
    }

    /// [`Self::geom`] for the nearest-image separation `r` and its streaming jump.
    #[inline(always)]
    fn geom_at(&self, p: &Particles, i: usize, j: usize, r: Vec3, jump: f64) -> PairGeom {
        let dist = r.norm();
        self.geom_with(p, i, j, r, jump, dist, 1.0 / dist)
    }

    /// [`Self::geom_at`] given |r| and 1/|r|.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn geom_with(
        &self,
        p: &Particles,
        i: usize,
        j: usize,
        r: Vec3,
        jump: f64,
        dist: f64,
        inv: f64,
    ) -> PairGeom {
        // One division for the three components.
        let n = r * inv;
        let l_ref = p.radius[i] + p.radius[j];
        let gap = dist - l_ref;
        let delta = (-gap).max(0.0);
        let mut v_rel = p.vel[i] - p.vel[j];
        v_rel.x -= jump;
        let (lever_i, lever_j) = (p.radius[i] - 0.5 * delta, p.radius[j] - 0.5 * delta);
        let v_t = if T::ACTIVE {
            let vc = v_rel - (p.omega[i] * lever_i + p.omega[j] * lever_j).cross(&n);
            vc - n * vc.dot(&n)
        } else {
            Vec3::zeros()
        };
        PairGeom {
            n,
            dist,
            gap,
            delta,
            v_n: v_rel.dot(&n),
            v_t,
            r_eff: p.radius[i] * p.radius[j] / l_ref,
            m_eff: p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
            l_ref,
        }
    }

    /// Whether the pair (i, j) at squared distance `r2` may be within the interaction range.
    /// Listed pairs beyond it (most of them in a dilute gas, half in a dense one) exert nothing:
    /// decided on the squared distance, without the sqrt and the divisions of the geometry. The
    /// margin leaves every pair within rounding of the range to the exact tests of
    /// [`Self::pair`], so the forces are bit for bit those of the full path.
    #[inline(always)]
    fn within_reach(&self, p: &Particles, i: usize, j: usize, r2: f64) -> bool {
        r2 <= self.reach_squared(p.radius[i] + p.radius[j])
    }

    /// The squared range of [`Self::within_reach`] for spheres of radii summing to `l_ref`.
    #[inline(always)]
    fn reach_squared(&self, l_ref: f64) -> f64 {
        let lim = (l_ref + self.list.reach) * (1.0 + 1e-9);
        lim * lim
    }

    /// The forces of the pair (i, j) at the nearest-image separation `sep` (with the streaming
    /// jump `jump`) that [`Self::within_reach`] let through.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn pair(
        &self,
        st: &Step,
        i: usize,
        j: usize,
        e: &Near,
        prev: Option<&T::History>,
        next: &mut Vec<T::History>,
    ) -> PairResult<T::Torque> {
        let (p, dt) = (st.p, st.dt);
        let (sep, jump) = (e.sep, e.jump);
        let g = self.geom_with(p, i, j, sep, jump, e.dist, e.inv);
        let mut r = PairResult {
            acts: g.delta > 0.0,
            touching: g.delta > 0.0,
            overlap: g.delta / g.l_ref,
            ..PairResult::apart(sep, jump)
        };
        if g.delta > 0.0 {
            let nf = self.normal.force(&g);
            let f_coh = if C::ACTIVE {
                self.cohesion.force(&g)
            } else {
                0.0
            };
            r.f_contact = g.n * nf.total();
            r.p_dashpot = nf.damping * g.v_n;
            if C::ACTIVE {
                r.f_cohesion = -g.n * f_coh;
            }
            if T::ACTIVE {
                // A contact continues its history or starts one from zero; only touching
                // pairs keep one (in pair order).
                let mut h = prev.copied().unwrap_or_default();
                let ft = self.tangential.force(&g, &nf, f_coh, &mut h, dt);
                next.push(h);
                // Torque of a force at the contact point, −lever n from each centre.
                let c = g.n.cross(&ft);
                r.f_friction = ft;
                r.p_tangential = ft.dot(&g.v_t);
                r.torque = T::Torque::new(c, 0.5 * g.delta);
            }
        } else {
            if C::ACTIVE && g.gap < self.list.reach {
                r.acts = true;
                r.f_cohesion = -g.n * self.cohesion.force(&g);
            }
        }
        r
    }

    /// Evaluates all chunks into `s`, cut into `parts` runs of whole chunks, run k on thread k
    /// of `team`; the statistics are merged in chunk order.
    fn run_parts(
        &self,
        team: &Team,
        st: &Step,
        parts: usize,
        s: Span<T::History, T::Torque>,
    ) -> ChunkStats {
        let first = |k: usize| k * st.chunks / parts;
        let runs = (0..parts).scan(Some(s), |rest, k| {
            let s = rest.take()?;
            let (c0, c1) = (first(k), first(k + 1));
            if k + 1 == parts {
                return Some((c0, c1, s));
            }
            let (lo, m) = (st.bound(c0), st.bound(c1));
            let row = &self.list.row;
            let (a, b) = s.split(m - lo, (row[m] - row[lo]) as usize, c1 - c0);
            *rest = Some(b);
            Some((c0, c1, a))
        });
        let mut seen = ChunkStats::NONE;
        team.scatter(
            runs,
            |(c0, c1, s)| self.run_chunks(st, c0, c1, s),
            |x| seen = seen.merge(x),
        );
        seen
    }

    /// Evaluates the chunks `c0..c1` into `s`, one after the other.
    fn run_chunks(
        &self,
        st: &Step,
        c0: usize,
        c1: usize,
        s: Span<T::History, T::Torque>,
    ) -> ChunkStats {
        if c1 - c0 == 1 {
            return self.sum_chunk(st, c0, s);
        }
        let mid = (c0 + c1) / 2;
        let (lo, m) = (st.bound(c0), st.bound(mid));
        let row = &self.list.row;
        let (a, b) = s.split(m - lo, (row[m] - row[lo]) as usize, mid - c0);
        let x = self.run_chunks(st, c0, mid, a);
        x.merge(self.run_chunks(st, mid, c1, b))
    }

    /// Evaluates the rows of chunk `c`: each pair force is added to both particles in pair
    /// order when the second one is in the chunk too, and kept aside for [`Self::add_spills`]
    /// otherwise.
    fn sum_chunk(&self, st: &Step, c: usize, s: Span<T::History, T::Torque>) -> ChunkStats {
        let (p, l) = (st.p, &self.list);
        let (lo, hi) = (st.bound(c), st.bound(c + 1));
        let qa = l.row[lo] as usize;
        let qb = l.row[hi] as usize;
        match st.prev {
            Some(prev) => {
                let (a, b) = (
                    prev.partition_point(|&k| (k as usize) < lo),
                    prev.partition_point(|&k| (k as usize) < hi),
                );
                for &k in &prev[a..b] {
                    s.force[k as usize - lo] = Vec3::zeros();
                    s.torque[k as usize - lo] = Vec3::zeros();
                }
            }
            None => {
                s.force.fill(Vec3::zeros());
                if T::ACTIVE {
                    s.torque.fill(Vec3::zeros());
                }
            }
        }
        // At most an eighth of the chunk is listed; past that the kicks visit everyone.
        // The growing lists are moved out for the loop: their headers sit side by side in the
        // per-chunk arrays, and a push by one thread would otherwise keep taking the cache line
        // from the thread next door (in 2-thread dense shear the halves of the pair loop each
        // took 80 % of the whole one's time).
        let mut acting = std::mem::take(&mut s.acting[0]);
        acting.clear();
        let cap = if st.list_acting {
            (hi - lo) / 8 + 16
        } else {
            0
        };
        let mut spill = std::mem::take(&mut s.spills[0]);
        // Room for the last evaluation's spills and an eighth more (56 bytes each; a push's
        // doubling held twice the room, 8 of the 324 bytes a particle of dense shear).
        let last = spill.len();
        spill.clear();
        make_room(&mut spill, last + last / 8 + 16);
        let (kept, mut next) = (&s.hist[0], std::mem::take(&mut s.next[0]));
        next.clear();
        // Room for the contacts of the last evaluation and an eighth more, grown by an eighth
        // when short (doubling in the pushes would leave up to twice the room).
        if T::ACTIVE {
            make_room(&mut next, kept.len() + kept.len() / 8 + 16);
        }
        let mut seen = ChunkStats::NONE;
        // Block by block of pairs, a first pass finds the pairs within range, in pair order,
        // without a branch (the slot is always written and kept when the pair is near), so that
        // the unpredictable near-or-apart of a dense packing costs no mispredictions; a pair
        // apart has no force, and its contact ended if it touched. The second pass evaluates
        // the near ones. The block lives on the stack, in L1.
        let mut near = [Near::default(); NEAR_BLOCK];
        let mut at = 0u32;
        let keep = !s.diag.is_empty() || !s.kinds.is_empty();
        // The first pass keeps everything it reads in registers: the box by value, the
        // chunk's slices cut once, the ended count local, and one squared range for spheres
        // all alike (a radius pair per pair otherwise).
        let (domain, pos) = (*st.domain, &p.pos[..]);
        let (pis, pjs, was_at) = (&l.pi[qa..qb], &l.pj[qa..qb], &self.touching[qa..qb]);
        let alike = l.uniform_radius.map(|r| self.reach_squared(r + r));
        let mut ended = 0usize;
        let mut images = [Images2::default(); NEAR_BLOCK / 2];
        for b0 in (0..qb - qa).step_by(NEAR_BLOCK) {
            let b1 = (b0 + NEAR_BLOCK).min(qb - qa);
            let mut nb = 0usize;
            // The images two pairs at a time (the odd last one in both lanes), in a loop of
            // their own: no iteration waits for the last one's verdict.
            for (m, k) in (b0..b1).step_by(2).enumerate() {
                let k1 = (k + 1).min(b1 - 1);
                let (i0, j0) = (pis[k] as usize, pjs[k] as usize);
                let (i1, j1) = (pis[k1] as usize, pjs[k1] as usize);
                images[m] = domain.min_image_jump2([pos[i0], pos[i1]], [pos[j0], pos[j1]]);
            }
            // Every pair's slot is written and kept when it is near: two indices; the near
            // ones' separations, |r| and 1/|r| are filled after.
            for k in b0..b1 {
                let (im, lane) = (&images[(k - b0) / 2], (k - b0) % 2);
                let was = was_at[k];
                let close = match alike {
                    Some(lim2) => im.r2[lane] <= lim2,
                    None => {
                        let (i, j) = (pis[k] as usize, pjs[k] as usize);
                        self.within_reach(p, i, j, im.r2[lane])
                    }
                };
                let e = &mut near[nb];
                (e.q, e.at) = ((qa + k) as u32, at);
                nb += close as usize;
                at += was as u32;
                ended += (was && !close) as usize;
            }
            s.now[b0..b1].fill(false);
            if keep {
                for k in b0..b1 {
                    let (im, lane) = (&images[(k - b0) / 2], (k - b0) % 2);
                    let r = PairResult::<T::Torque>::apart(im.sep[lane], im.jump[lane]);
                    if !s.diag.is_empty() {
                        s.diag[k] = r.diag();
                    }
                    if !s.kinds.is_empty() {
                        s.kinds[k] = [Vec3::zeros(); 3];
                    }
                }
            }
            // The square roots and divisions of the near pairs, in a loop of their own: short
            // enough that several are in flight at once, where in the force loop each waited
            // for the last.
            for e in &mut near[..nb] {
                let k = e.q as usize - qa - b0;
                let im = &images[k / 2];
                (e.sep, e.jump) = (im.sep[k % 2], im.jump[k % 2]);
                e.dist = e.sep.norm();
                e.inv = 1.0 / e.dist;
            }
            for e in &near[..nb] {
                let q = e.q as usize;
                let k = q - qa;
                let (i, j) = (l.pi[q] as usize, l.pj[q] as usize);
                // Only a pair touching at the last evaluation has a history (in pair order).
                let was = self.touching[q];
                let prev = kept.get(e.at as usize).filter(|_| T::ACTIVE && was);
                let r = self.pair(st, i, j, e, prev, &mut next);
                if !s.diag.is_empty() {
                    s.diag[k] = r.diag();
                }
                if !s.kinds.is_empty() {
                    s.kinds[k] = [r.f_contact, r.f_cohesion, r.f_friction];
                }
                s.now[k] = r.touching;
                seen.contacts += r.touching as usize;
                if was != r.touching {
                    if r.touching {
                        seen.began += 1;
                    } else {
                        seen.ended += 1;
                    }
                }
                seen.worst = worst_of(seen.worst, (r.overlap, q));
                // A pair without force adds nothing.
                if !r.acts {
                    continue;
                }
                let f = r.f_contact + r.f_cohesion + r.f_friction;
                if acting.len() + 2 <= cap {
                    acting.push(i as u32);
                    if j < hi {
                        acting.push(j as u32);
                    }
                } else {
                    seen.crowded = true;
                }
                s.force[i - lo] += f;
                if T::ACTIVE {
                    s.torque[i - lo] += r.torque.on(p.radius[i]);
                }
                if j < hi {
                    s.force[j - lo] -= f;
                    if T::ACTIVE {
                        s.torque[j - lo] += r.torque.on(p.radius[j]);
                    }
                } else {
                    if spill.len() == spill.capacity() {
                        spill.reserve_exact(spill.len() / 8 + 16);
                    }
                    spill.push(Spill {
                        j: j as u32,
                        f,
                        torque: r.torque,
                    });
                }
            }
        }
        seen.ended += ended;
        acting.sort_unstable();
        acting.dedup();
        s.acting[0] = acting;
        s.spills[0] = spill;
        s.next[0] = next;
        seen
    }

    /// Adds the kept-aside pair forces, chunk by chunk in pair order, and lists their second
    /// particles in `spilled` (ascending, each once) when `spilled` is given.
    fn add_spills(
        &self,
        p: &Particles,
        chunks: usize,
        out: &mut Forces,
        mut spilled: Option<&mut Vec<u32>>,
    ) {
        for sp in &self.spills[..chunks] {
            for s in sp {
                let j = s.j as usize;
                if let Some(l) = spilled.as_deref_mut() {
                    l.push(s.j);
                }
                out.force[j] -= s.f;
                if T::ACTIVE {
                    out.torque[j] += s.torque.on(p.radius[j]);
                }
            }
        }
    }

    fn gather_kinds(&self, out: &mut Forces) {
        let l = &self.list;
        if let Some(kf) = out.by_kind.as_mut() {
            let kinds = &self.kinds;
            for (slot, buf) in [&mut kf.contact, &mut kf.cohesion, &mut kf.friction]
                .into_iter()
                .enumerate()
            {
                buf.par_iter_mut()
                    .enumerate()
                    .with_min_len(1024)
                    .for_each(|(k, f)| {
                        let (a, b) = (l.row[k] as usize, l.row[k + 1] as usize);
                        let (c, d) = (l.rev_start[k] as usize, l.rev_start[k + 1] as usize);
                        let mut fk = Vec3::zeros();
                        for o in &kinds[a..b] {
                            fk += o[slot];
                        }
                        for &q in &l.rev[c..d] {
                            fk -= kinds[q as usize][slot];
                        }
                        *f = fk;
                    });
            }
        }
    }
}

impl<N: NormalLaw, C: CohesionLaw, T: TangentialLaw> PairKernel for Pair<N, C, T> {
    fn name(&self) -> String {
        let mut s = N::NAME.to_string();
        if C::ACTIVE {
            s += "+";
            s += C::NAME;
        }
        if T::ACTIVE {
            s += "+";
            s += T::NAME;
        }
        s
    }

    fn compute(
        &mut self,
        team: &Team,
        p: &Particles,
        domain: &PeriodicBox,
        dt: f64,
        out: &mut Forces,
        events: Option<&mut Vec<ContactEvent>>,
    ) -> PairStats {
        let rebuilt = self.list.needs_rebuild(team, &p.pos, domain);
        if rebuilt {
            self.rebuild(team, p, domain);
        }

        let n = p.len();
        let split = out.by_kind.is_some();
        let pairs = self.list.len();
        self.kinds
            .resize(if split { pairs } else { 0 }, [Vec3::zeros(); 3]);
        if self.diag_on {
            self.diag.resize(pairs, PairDiag::default());
        }
        let chunks = chunk_count(n);
        self.spills.resize_with(chunks, Vec::new);
        self.acting.resize_with(chunks, Vec::new);
        // The last evaluation's list, valid for arrays of this size only.
        let prev = out
            .acting
            .take()
            .filter(|_| out.force.len() == n && out.torque.len() == n);
        fit_room(&mut self.now, pairs);
        self.now.resize(pairs, false);
        let hist = std::mem::take(&mut self.hist);
        let mut next = std::mem::take(&mut self.hist_next);
        let mut kinds = std::mem::take(&mut self.kinds);
        let mut now = std::mem::take(&mut self.now);
        let mut diag = std::mem::take(&mut self.diag);
        let mut spills = std::mem::take(&mut self.spills);
        let mut acting = std::mem::take(&mut self.acting);
        let seen = if n == 0 {
            ChunkStats::NONE
        } else {
            let st = Step {
                p,
                domain,
                dt,
                chunks,
                prev: prev.as_deref(),
                list_acting: self.sparse,
            };
            let span = Span {
                force: &mut out.force[..n],
                torque: &mut out.torque[..n],
                hist: &hist,
                next: &mut next,
                now: &mut now,
                diag: &mut diag,
                kinds: &mut kinds,
                spills: &mut spills[..chunks],
                acting: &mut acting[..chunks],
            };
            // A sparse list still zeroes every particle's force: that is a light pass, cut
            // like the others so that each thread writes the forces it reads in its kicks.
            let parts = if pairs >= self.serial_below || light_parts(team, n) > 1 {
                team.parts().min(chunks)
            } else {
                1
            };
            self.run_parts(team, &st, parts, span)
        };
        self.hist = next;
        self.hist_next = hist;
        self.kinds = kinds;
        self.diag = diag;
        self.spills = spills;
        self.acting = acting;
        if self.sparse && !seen.crowded {
            let mut spilled = std::mem::take(&mut self.spilled);
            spilled.clear();
            self.add_spills(p, chunks, out, Some(&mut spilled));
            spilled.sort_unstable();
            spilled.dedup();
            let mut list = prev.unwrap_or_else(|| out.list_buffer());
            list.clear();
            // The chunks' lists are ascending one after the other.
            let own = self.acting[..chunks].iter().flatten().copied();
            list.extend(ascending_union(own, spilled.iter().copied()));
            let keep = list.len() <= n / 8 + 16;
            out.set_acting(list, keep);
            self.spilled = spilled;
        } else {
            self.add_spills(p, chunks, out, None);
            match prev {
                Some(v) => out.set_acting(v, false),
                None => out.unlist(),
            }
        }
        if split {
            self.list.build_transposed();
            self.gather_kinds(out);
        }

        let mut stats = PairStats {
            contacts: seen.contacts,
            began: seen.began,
            ended: seen.ended,
            max_overlap: seen.worst.0,
            rebuilt,
            ..Default::default()
        };
        if !self.list.is_empty() {
            stats.worst_pair = (self.list.pi[seen.worst.1], self.list.pj[seen.worst.1]);
        }
        if let Some(ev) = events {
            let flags = self.touching.iter().zip(&now);
            for ((i, j), (&was, &is)) in self.list.pairs().zip(flags) {
                if was != is {
                    let (i, j) = (i as usize, j as usize);
                    let (r, jump) = domain.min_image_jump(p.pos[i] - p.pos[j]);
                    let v_n = r.normalize().dot(&(p.vel[i] - p.vel[j] - Vec3::x() * jump));
                    ev.push(ContactEvent {
                        id_i: p.id[i],
                        id_j: p.id[j],
                        began: is,
                        v_n,
                    });
                }
            }
        }
        self.now = std::mem::replace(&mut self.touching, now);
        stats
    }

    fn set_sparse(&mut self, on: bool) {
        self.sparse = on;
    }

    fn drifted(&mut self, max_step: f64) {
        self.list.drifted(max_step);
    }

    fn energy(&self, p: &Particles, domain: &PeriodicBox) -> PairEnergy {
        let mut e = PairEnergy::default();
        for ((i, j), h) in self.list.pairs().zip(self.histories()) {
            let g = self.geom(p, domain, i as usize, j as usize);
            if g.delta > 0.0 {
                e.elastic += self.normal.energy(&g);
                e.tangential += self.tangential.energy(&g, &h);
            }
            if C::ACTIVE && g.gap < self.list.reach {
                e.cohesive += self.cohesion.energy(&g);
            }
        }
        e
    }

    fn table(&self) -> Vec<Resolved> {
        let mut t = self.normal.table();
        t.extend(self.cohesion.table());
        t.extend(self.tangential.table());
        t
    }

    fn reach(&self) -> f64 {
        self.list.reach
    }

    fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        self.list.heap_bytes()
            + self
                .hist
                .iter()
                .chain(&self.hist_next)
                .map(|v| v.capacity() * size_of::<T::History>())
                .sum::<usize>()
            + (self.touching.capacity() + self.now.capacity()) * size_of::<bool>()
            + self
                .spills
                .iter()
                .map(|v| v.capacity() * size_of::<Spill<T::Torque>>())
                .sum::<usize>()
            + self.kinds.capacity() * size_of::<[Vec3; 3]>()
            + self.diag.capacity() * size_of::<PairDiag>()
            + (self.acting.iter().map(Vec::capacity).sum::<usize>() + self.spilled.capacity())
                * size_of::<u32>()
    }

    fn torques(&self) -> bool {
        T::ACTIVE
    }

    fn list(&self) -> &VerletList {
        &self.list
    }

    fn history(&self, p: &Particles) -> Vec<PairHistory> {
        self.list
            .pairs()
            .zip(self.histories())
            .zip(&self.touching)
            .filter(|(_, &t)| t)
            .map(|(((i, j), h), _)| PairHistory {
                id_i: p.id[i as usize],
                id_j: p.id[j as usize],
                touching: true,
                history: T::history_to_array(&h),
            })
            .collect()
    }

    fn set_diagnostics(&mut self, on: bool) {
        self.diag_on = on;
        if !on {
            self.diag = Vec::new();
        }
    }

    fn diagnostics(&self) -> &[PairDiag] {
        &self.diag
    }

    fn restore_history(&mut self, p: &Particles, domain: &PeriodicBox, h: &[PairHistory]) {
        let index: std::collections::HashMap<u64, u32> =
            p.id.iter()
                .enumerate()
                .map(|(k, &id)| (id, k as u32))
                .collect();
        let kept: Vec<_> = h
            .iter()
            .filter_map(|e| {
                let (&a, &b) = (index.get(&e.id_i)?, index.get(&e.id_j)?);
                Some((a, b, e.touching, T::history_from_array(e.history)))
            })
            .collect();
        self.carry(p, domain, kept);
    }

    fn cell_order(&mut self, p: &Particles, domain: &PeriodicBox, into: &mut Permutation) {
        self.list.cell_order(&p.pos, domain, p.max_radius(), into);
    }

    fn reorder(&mut self, perm: &Permutation, team: &Team, p: &Particles, domain: &PeriodicBox) {
        let (touching, hist) = (&self.touching, &self.hist);
        let to = (&mut self.now, &mut self.hist_next);
        let kept = |q: usize| touching[q];
        self.list.build_renamed(
            team,
            perm,
            &p.pos,
            &p.radius,
            domain,
            kept,
            |carried, row| {
                let from = carried.map(|r| r.map(|r| ((r & !SWAPPED) as usize, r & SWAPPED != 0)));
                carry_over::<T>(p.len(), row, from, hist, to);
            },
        );
        self.take_carried();
    }
}

/// Gives each pair q of a new list (rows `row` over `n` particles) the contact state of the
/// old contact that `from` yields for it, (rank of its history among the old contacts',
/// swapped), none for a pair not touching before: its flag in `to.0` and, when touching, its
/// history (seen from the other particle when the two swapped order) in its chunk's buffer of
/// `to.1`. `old_h` is the old list's per-chunk history.
#[allow(clippy::type_complexity)]
fn carry_over<T: TangentialLaw>(
    n: usize,
    row: &[u32],
    mut from: impl Iterator<Item = Option<(usize, bool)>>,
    old_h: &[Vec<T::History>],
    to: (&mut Vec<bool>, &mut Vec<Vec<T::History>>),
) {
    let (now, next) = to;
    let chunks = chunk_count(n);
    next.resize_with(chunks, Vec::new);
    now.clear();
    // A flag per pair (the buffer swapped with the current flags').
    let pairs = row.last().map_or(0, |&r| r as usize);
    fit_room(now, pairs);
    // The old history's chunk starts, to find a rank's chunk.
    let mut base = [0usize; 2];
    let mut at = |r: usize| -> &T::History {
        // Ranks mostly ascend: search from the last chunk found, else from the start.
        if r < base[1] {
            base = [0, 0];
        }
        while r - base[1] >= old_h[base[0]].len() {
            base[1] += old_h[base[0]].len();
            base[0] += 1;
        }
        &old_h[base[0]][r - base[1]]
    };
    for (c, next) in next.iter_mut().enumerate() {
        next.clear();
        let (qa, qb) = (
            row[chunk_bound(n, chunks, c)] as usize,
            row[chunk_bound(n, chunks, c + 1)] as usize,
        );
        for _ in qa..qb {
            let touching = match from.next().flatten() {
                Some((r, swapped)) => {
                    if T::ACTIVE {
                        let h = at(r);
                        next.push(if swapped { T::history_swapped(h) } else { *h });
                    }
                    true
                }
                _ => false,
            };
            now.push(touching);
        }
    }
}

fn worst_of(a: (f64, usize), b: (f64, usize)) -> (f64, usize) {
    // Ties go to the lower pair index so the report does not depend on the thread count.
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::lsd::Lsd;
    use crate::effects::tangential_spring::{CapForce, TangentialSpring};
    use crate::rng::Rng;

    /// Overlapping frictional spheres (spacing 0.97 D on a jittered `side`³ lattice) with
    /// random velocities and spins: every particle has contacts, forces and torques.
    fn overlapping(side: usize) -> (Particles, PeriodicBox) {
        let mut rng = Rng::new(9);
        let a = 0.97;
        let domain = PeriodicBox::cube(side as f64 * a).unwrap();
        let mut p = Particles::with_capacity(side.pow(3));
        for k in 0..side.pow(3) {
            let c = Vec3::new(
                (k % side) as f64,
                ((k / side) % side) as f64,
                (k / (side * side)) as f64,
            );
            let jitter = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.02;
            p.push(k as u64, 0, c * a + jitter, 0.5, 1.0);
        }
        for (v, w) in p.vel.iter_mut().zip(p.omega.iter_mut()) {
            *v = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::repeat(0.5);
            *w = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::repeat(0.5);
        }
        (p, domain)
    }

    fn frictional() -> Pair<Lsd, (), TangentialSpring> {
        let friction = TangentialSpring {
            mu: 0.5,
            k_t: 2.0 / 7.0 * 1e5,
            b_t: 0.0,
            cap: CapForce::Contact,
            hertzian: false,
        };
        Pair::new(Lsd::with_restitution(1e5, 0.7), (), friction, 0.1)
    }

    #[test]
    fn the_chunked_sum_equals_the_pair_by_pair_sum() {
        // Two chunks with pairs across them (kept aside and added last): the forces and torques
        // must equal a plain sum over the per-pair diagnostics, in its own order.
        let (p, domain) = overlapping(8);
        let mut k = frictional();
        k.set_diagnostics(true);
        let mut f = Forces::new(p.len(), false);
        let stats = k.compute(&Team::default(), &p, &domain, 1e-4, &mut f, None);
        assert!(stats.contacts > 2 * p.len(), "{} contacts", stats.contacts);
        assert_eq!(chunk_count(p.len()), 2);
        let spilled = k.spills[0].len();
        assert!(spilled > 50, "{spilled} pairs across the chunks");
        let (mut fr, mut tr) = (vec![Vec3::zeros(); p.len()], vec![Vec3::zeros(); p.len()]);
        for ((i, j), d) in k.list.pairs().zip(k.diagnostics()) {
            let (i, j) = (i as usize, j as usize);
            let fq = d.f_normal + d.f_tangential + d.f_cohesion;
            fr[i] += fq;
            fr[j] -= fq;
            if d.touching {
                let dist = d.r.norm();
                let half = 0.5 * (p.radius[i] + p.radius[j] - dist);
                let c = (d.r / dist).cross(&d.f_tangential);
                tr[i] -= c * (p.radius[i] - half);
                tr[j] -= c * (p.radius[j] - half);
            }
        }
        let scale = fr.iter().map(|x| x.norm()).fold(0.0, f64::max);
        for q in 0..p.len() {
            assert!((f.force[q] - fr[q]).norm() < 1e-12 * scale, "force {q}");
            assert!((f.torque[q] - tr[q]).norm() < 1e-12 * scale, "torque {q}");
            assert!(f.torque[q].norm() > 0.0);
        }
    }

    #[test]
    fn the_contact_history_survives_rebuilds_and_checkpoints_bit_for_bit() {
        // The tangential history is kept for touching pairs only; it must come through list
        // rebuilds and checkpoint restores unchanged. A kernel rebuilt at every step and one
        // restored from its own checkpoint every fifth step must give the forces of a kernel
        // left alone, while contacts begin and end.
        let (mut p, domain) = overlapping(8);
        let (mut a, mut b, mut c) = (frictional(), frictional(), frictional());
        let mut f = [0, 1, 2].map(|_| Forces::new(p.len(), false));
        let (mut began, mut ended, mut sparse) = (0, 0, false);
        for step in 0..40 {
            if step > 0 {
                b.rebuild(&Team::default(), &p, &domain);
            }
            if step % 5 == 4 {
                let h = c.history(&p);
                c.restore_history(&p, &domain, &h);
            }
            let sa = a.compute(&Team::default(), &p, &domain, 1e-4, &mut f[0], None);
            let sb = b.compute(&Team::default(), &p, &domain, 1e-4, &mut f[1], None);
            let sc = c.compute(&Team::default(), &p, &domain, 1e-4, &mut f[2], None);
            assert_eq!(sa.contacts, sb.contacts, "step {step}");
            assert_eq!(sa.contacts, sc.contacts, "step {step}");
            for other in &f[1..] {
                assert_eq!(f[0].force, other.force, "step {step}");
                assert_eq!(f[0].torque, other.torque, "step {step}");
            }
            let kept: usize = a.hist.iter().map(Vec::len).sum();
            assert_eq!(kept, sa.contacts, "step {step}: one history per contact");
            sparse |= kept < a.list.len();
            (began, ended) = (began + sa.began, ended + sa.ended);
            for k in 0..p.len() {
                let v = p.vel[k];
                p.pos[k] += v * 0.02;
                domain.wrap(&mut p.pos[k]);
            }
        }
        assert!(a.list.builds > 3, "{} builds", a.list.builds);
        assert!(began > 100 && ended > 100, "{began} began, {ended} ended");
        assert!(sparse, "some listed pairs apart");
    }

    #[test]
    fn the_parallel_chunks_give_the_serial_forces_bit_for_bit() {
        // 32 chunks (a power of two) cut across two and three threads against the same chunks
        // one after the other.
        let (p, domain) = overlapping(48);
        assert!(chunk_count(p.len()) > 20);
        let run = |threads: usize, serial_below: usize| {
            let team = Team::new(threads);
            assert_eq!(team.parts(), threads);
            let mut k = frictional();
            k.serial_below = serial_below;
            let mut f = Forces::new(p.len(), false);
            let stats = k.compute(&team, &p, &domain, 1e-4, &mut f, None);
            (f, stats)
        };
        let (serial, s1) = run(1, usize::MAX);
        let (parallel, s2) = run(2, 0);
        // Three threads: runs of unequal length, one of them ending inside a halving.
        let (odd, s3) = run(3, 0);
        assert_eq!(s1, s3);
        assert_eq!(serial.force, odd.force);
        assert_eq!(serial.torque, odd.torque);
        assert!(s1.contacts > 2 * p.len());
        assert_eq!(s1, s2);
        assert_eq!(serial.force, parallel.force);
        assert_eq!(serial.torque, parallel.torque);
        let total: Vec3 = serial.force.iter().sum();
        assert!(total.norm() < 1e-9, "net force {total:?}");
    }
}
