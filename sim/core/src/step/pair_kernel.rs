//! The composed pair loop `Pair<N, C, T>`: one monomorphised kernel per combination of laws.
//!
//! Per step: refresh the Verlet list if the skin is used up (carrying contact history across),
//! evaluate every listed pair in parallel into its own slot, then gather per particle in a fixed
//! order (row pairs ascending, then transposed pairs ascending). The sum order never depends on
//! the thread count, so runs are bit-identical for any number of threads.

use super::forces::Forces;
use crate::domain::PeriodicBox;
use crate::effects::{CohesionLaw, NormalLaw, PairGeom, Resolved, TangentialLaw, TorquePair};
use crate::neighbours::{VerletList, NO_PAIR};
use crate::state::{Particles, Vec3};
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
    fn compute(
        &mut self,
        p: &Particles,
        domain: &PeriodicBox,
        dt: f64,
        out: &mut Forces,
        events: Option<&mut Vec<ContactEvent>>,
    ) -> PairStats;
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
    hist: Vec<T::History>,
    touching: Vec<bool>,
    /// Scratch for this step's contact flags (swapped with `touching`, never reallocated).
    now: Vec<bool>,
    out: Vec<(Vec3, T::Torque)>,
    kinds: Vec<[Vec3; 3]>,
    diag_on: bool,
    diag: Vec<PairDiag>,
}

/// Per-pair result before it is stored.
struct PairResult<Tq> {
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
            touching: Vec::new(),
            now: Vec::new(),
            out: Vec::new(),
            kinds: Vec::new(),
            diag_on: false,
            diag: Vec::new(),
        }
    }

    fn rebuild(&mut self, p: &Particles, domain: &PeriodicBox) {
        let map = self.list.build(&p.pos, &p.radius, domain);
        let old_h = std::mem::take(&mut self.hist);
        let old_t = std::mem::take(&mut self.touching);
        self.hist = map
            .iter()
            .map(|&o| {
                if o == NO_PAIR {
                    T::History::default()
                } else {
                    old_h[o as usize]
                }
            })
            .collect();
        self.touching = map
            .iter()
            .map(|&o| o != NO_PAIR && old_t[o as usize])
            .collect();
        self.out.resize(map.len(), Default::default());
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
        let n = r / dist;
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

    #[inline(always)]
    fn pair(
        &self,
        p: &Particles,
        domain: &PeriodicBox,
        i: usize,
        j: usize,
        h: &mut T::History,
        dt: f64,
    ) -> PairResult<T::Torque> {
        // Listed pairs beyond the interaction range (most of them in a dilute gas, half in a
        // dense one) exert nothing: decided on the squared distance, without the sqrt and the
        // divisions of the geometry. The margin leaves every pair within rounding of the range
        // to the exact test below, so the forces are bit for bit those of the full path.
        let (sep, jump) = domain.min_image_jump(p.pos[i] - p.pos[j]);
        let lim = (p.radius[i] + p.radius[j] + self.list.reach) * (1.0 + 1e-9);
        if sep.norm_squared() > lim * lim {
            if T::ACTIVE {
                *h = T::History::default();
            }
            return PairResult::apart(sep, jump);
        }
        let g = self.geom_at(p, i, j, sep, jump);
        let mut r = PairResult {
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
                let ft = self.tangential.force(&g, &nf, f_coh, h, dt);
                // Torque of a force at the contact point, −lever n from each centre.
                let c = g.n.cross(&ft);
                r.f_friction = ft;
                r.p_tangential = ft.dot(&g.v_t);
                r.torque = T::Torque::new(c, 0.5 * g.delta);
            }
        } else {
            if T::ACTIVE {
                *h = T::History::default();
            }
            if C::ACTIVE && g.gap < self.list.reach {
                r.f_cohesion = -g.n * self.cohesion.force(&g);
            }
        }
        r
    }

    /// Sums the pair slots into the particles. A sparse list (fewer pairs than particles, a
    /// dilute gas: most particles have no listed pair) is scattered in two sequential passes
    /// (about 1 ns per pair), a dense one gathered per particle in parallel (2.6 ns per
    /// particle on one thread, whatever its pairs); both
    /// add each particle's pairs in the same order (its row, then the transposed pairs, each
    /// ascending), so the forces are bit for bit the same either way and for any thread count.
    fn sum_pairs(&self, p: &Particles, out: &mut Forces) {
        if self.list.len() < p.len() {
            self.scatter(p, out);
        } else {
            self.gather(p, out);
        }
        if out.by_kind.is_some() {
            self.gather_kinds(out);
        }
    }

    fn scatter(&self, p: &Particles, out: &mut Forces) {
        out.force.fill(Vec3::zeros());
        if T::ACTIVE {
            out.torque.fill(Vec3::zeros());
        }
        let l = &self.list;
        // Rows first (pair order is row order), then the transposed pairs: the gather's order.
        for (o, &i) in self.out.iter().zip(&l.pi) {
            let i = i as usize;
            out.force[i] += o.0;
            if T::ACTIVE {
                out.torque[i] += o.1.on(p.radius[i]);
            }
        }
        for (o, &j) in self.out.iter().zip(&l.pj) {
            let j = j as usize;
            out.force[j] -= o.0;
            if T::ACTIVE {
                out.torque[j] += o.1.on(p.radius[j]);
            }
        }
    }

    fn gather(&self, p: &Particles, out: &mut Forces) {
        let l = &self.list;
        let pairs = &self.out;
        out.force
            .par_iter_mut()
            .zip(out.torque.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(k, (f, t))| {
                let (a, b) = (l.row[k] as usize, l.row[k + 1] as usize);
                let (c, d) = (l.rev_start[k] as usize, l.rev_start[k + 1] as usize);
                let mut fk = Vec3::zeros();
                let mut tk = Vec3::zeros();
                for o in &pairs[a..b] {
                    fk += o.0;
                    if T::ACTIVE {
                        tk += o.1.on(p.radius[k]);
                    }
                }
                for &q in &l.rev[c..d] {
                    let o = &pairs[q as usize];
                    fk -= o.0;
                    if T::ACTIVE {
                        tk += o.1.on(p.radius[k]);
                    }
                }
                *f = fk;
                // Without a tangential law the torques stay zero and are never written.
                if T::ACTIVE {
                    *t = tk;
                }
            });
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
        p: &Particles,
        domain: &PeriodicBox,
        dt: f64,
        out: &mut Forces,
        events: Option<&mut Vec<ContactEvent>>,
    ) -> PairStats {
        let rebuilt = self.list.needs_rebuild(&p.pos, domain);
        if rebuilt {
            self.rebuild(p, domain);
        }

        let split = out.by_kind.is_some();
        if split {
            self.kinds.resize(self.list.len(), [Vec3::zeros(); 3]);
        }
        if self.diag_on {
            self.diag.resize(self.list.len(), PairDiag::default());
        }
        let mut hist = std::mem::take(&mut self.hist);
        let mut outb = std::mem::take(&mut self.out);
        let mut kinds = std::mem::take(&mut self.kinds);
        let mut now = std::mem::take(&mut self.now);
        let mut diag = std::mem::take(&mut self.diag);
        now.resize(self.list.len(), false);
        let this = &*self;
        let (pi, pj) = (&this.list.pi, &this.list.pj);
        let worst = if this.diag_on {
            // Diagnostics on request: the same loop, keeping what the stress and the energy
            // budget need (and the per-kind split when asked).
            outb.par_iter_mut()
                .zip(diag.par_iter_mut())
                .zip(hist.par_iter_mut())
                .zip(now.par_iter_mut())
                .enumerate()
                .with_min_len(512)
                .map(|(q, (((o, dg), h), t))| {
                    let r = this.pair(p, domain, pi[q] as usize, pj[q] as usize, h, dt);
                    *o = (r.f_contact + r.f_cohesion + r.f_friction, r.torque);
                    *dg = r.diag();
                    *t = r.touching;
                    (r.overlap, q)
                })
                .reduce(|| (0.0, 0), worst_of)
        } else if split {
            outb.par_iter_mut()
                .zip(kinds.par_iter_mut())
                .zip(hist.par_iter_mut())
                .zip(now.par_iter_mut())
                .enumerate()
                .with_min_len(512)
                .map(|(q, (((o, kd), h), t))| {
                    let r = this.pair(p, domain, pi[q] as usize, pj[q] as usize, h, dt);
                    *o = (r.f_contact + r.f_cohesion + r.f_friction, r.torque);
                    *kd = [r.f_contact, r.f_cohesion, r.f_friction];
                    *t = r.touching;
                    (r.overlap, q)
                })
                .reduce(|| (0.0, 0), worst_of)
        } else {
            outb.par_iter_mut()
                .zip(hist.par_iter_mut())
                .zip(now.par_iter_mut())
                .enumerate()
                .with_min_len(512)
                .map(|(q, ((o, h), t))| {
                    let r = this.pair(p, domain, pi[q] as usize, pj[q] as usize, h, dt);
                    *o = (r.f_contact + r.f_cohesion + r.f_friction, r.torque);
                    *t = r.touching;
                    (r.overlap, q)
                })
                .reduce(|| (0.0, 0), worst_of)
        };
        self.hist = hist;
        self.out = outb;
        if split && self.diag_on {
            kinds.resize(diag.len(), [Vec3::zeros(); 3]);
            for (k, d) in kinds.iter_mut().zip(&diag) {
                *k = [d.f_normal, d.f_cohesion, d.f_tangential];
            }
        }
        self.kinds = kinds;
        self.diag = diag;

        let mut stats = PairStats {
            max_overlap: worst.0,
            rebuilt,
            ..Default::default()
        };
        if !self.list.is_empty() {
            stats.worst_pair = (self.list.pi[worst.1], self.list.pj[worst.1]);
        }
        let mut events = events;
        for (q, (&was, &is)) in self.touching.iter().zip(&now).enumerate() {
            stats.contacts += is as usize;
            if was != is {
                if is {
                    stats.began += 1;
                } else {
                    stats.ended += 1;
                }
                if let Some(ev) = events.as_deref_mut() {
                    let (i, j) = (self.list.pi[q] as usize, self.list.pj[q] as usize);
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
        self.sum_pairs(p, out);
        stats
    }

    fn drifted(&mut self, max_step: f64) {
        self.list.drifted(max_step);
    }

    fn energy(&self, p: &Particles, domain: &PeriodicBox) -> PairEnergy {
        let mut e = PairEnergy::default();
        for q in 0..self.list.len() {
            let g = self.geom(
                p,
                domain,
                self.list.pi[q] as usize,
                self.list.pj[q] as usize,
            );
            if g.delta > 0.0 {
                e.elastic += self.normal.energy(&g);
                e.tangential += self.tangential.energy(&g, &self.hist[q]);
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
            + self.hist.capacity() * size_of::<T::History>()
            + (self.touching.capacity() + self.now.capacity()) * size_of::<bool>()
            + self.out.capacity() * size_of::<(Vec3, T::Torque)>()
            + self.kinds.capacity() * size_of::<[Vec3; 3]>()
            + self.diag.capacity() * size_of::<PairDiag>()
    }

    fn torques(&self) -> bool {
        T::ACTIVE
    }

    fn list(&self) -> &VerletList {
        &self.list
    }

    fn history(&self, p: &Particles) -> Vec<PairHistory> {
        (0..self.list.len())
            .filter(|&q| self.touching[q])
            .map(|q| PairHistory {
                id_i: p.id[self.list.pi[q] as usize],
                id_j: p.id[self.list.pj[q] as usize],
                touching: true,
                history: T::history_to_array(&self.hist[q]),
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
        self.list = VerletList::new(self.list.reach, self.list.skin);
        self.rebuild(p, domain);
        let index: std::collections::HashMap<u64, u32> =
            p.id.iter()
                .enumerate()
                .map(|(k, &id)| (id, k as u32))
                .collect();
        for e in h {
            let (Some(&a), Some(&b)) = (index.get(&e.id_i), index.get(&e.id_j)) else {
                continue;
            };
            let (i, j) = (a.min(b), a.max(b));
            let (s, t) = (
                self.list.row[i as usize] as usize,
                self.list.row[i as usize + 1] as usize,
            );
            if let Ok(k) = self.list.pj[s..t].binary_search(&j) {
                self.touching[s + k] = e.touching;
                self.hist[s + k] = T::history_from_array(e.history);
            }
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

    #[test]
    fn the_scatter_and_the_gather_sum_the_pairs_bit_for_bit_alike() {
        // Overlapping frictional spheres (spacing 0.97 D on a jittered lattice) with random
        // velocities and spins: every particle has row and transposed pairs, forces and
        // torques. The sparse path (scatter) and the dense one (gather) must agree exactly.
        let mut rng = Rng::new(9);
        let (side, a) = (6usize, 0.97);
        let domain = PeriodicBox::cube(side as f64 * a).unwrap();
        let mut p = Particles::with_capacity(side.pow(3));
        for k in 0..side.pow(3) {
            let c = Vec3::new(
                (k % side) as f64,
                ((k / side) % side) as f64,
                (k / 36) as f64,
            );
            let jitter = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.02;
            p.push(k as u64, 0, c * a + jitter, 0.5, 1.0);
        }
        for (v, w) in p.vel.iter_mut().zip(p.omega.iter_mut()) {
            *v = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::repeat(0.5);
            *w = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::repeat(0.5);
        }
        let friction = TangentialSpring {
            mu: 0.5,
            k_t: 2.0 / 7.0 * 1e5,
            b_t: 0.0,
            cap: CapForce::Contact,
            hertzian: false,
        };
        let mut k = Pair::new(Lsd::with_restitution(1e5, 0.7), (), friction, 0.1);
        let mut f = Forces::new(p.len(), false);
        let stats = k.compute(&p, &domain, 1e-4, &mut f, None);
        assert!(stats.contacts > 2 * p.len(), "{} contacts", stats.contacts);
        let (mut a, mut b) = (Forces::new(p.len(), false), Forces::new(p.len(), false));
        k.scatter(&p, &mut a);
        k.gather(&p, &mut b);
        assert_eq!(a.force, b.force);
        assert_eq!(a.torque, b.torque);
        assert!(a.torque.iter().all(|t| t.norm() > 0.0));
    }
}
