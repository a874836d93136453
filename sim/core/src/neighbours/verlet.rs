//! Verlet half list (i < j) in CSR form, with the transposed index the deterministic force
//! gather needs, and the kept old pairs (the contacts) found in the new list, which carry
//! contact history across rebuilds and reorders.

use super::at_build::AtBuild;
use super::buckets::sort_into_buckets;
use super::cells::CellGrid;
use crate::domain::PeriodicBox;
use crate::par::{light_parts, pieces, Team, MAX_PARTS};
use crate::permutation::Permutation;
use crate::state::{fit_room, make_room, Vec3};

/// Bit of a carried rank set when the pair's particles swapped order ([`VerletList::build_renamed`]).
pub const SWAPPED: u32 = 1 << 31;

/// Verlet half list with skin.
#[derive(Debug, Clone, Default)]
pub struct VerletList {
    /// Skin added to the interaction range [m].
    pub skin: f64,
    /// Interaction reach beyond contact [m].
    pub reach: f64,
    /// First particle of each pair (ascending). The row starts hold it too, but the pair loop
    /// reads it per pair: walking the row starts instead was no faster in the dense-shear bench
    /// and in some runs a few per cent slower.
    pub pi: Vec<u32>,
    /// Second particle of each pair (ascending within a row), always > `pi`.
    pub pj: Vec<u32>,
    /// Row starts: pairs of particle i are `row[i]..row[i+1]`.
    pub row: Vec<u32>,
    /// Transposed index: `rev[rev_start[k]..rev_start[k+1]]` are the pairs whose `pj == k`.
    /// Built by [`Self::build_transposed`] on request (the per-kind force split), empty after
    /// each build until then.
    pub rev: Vec<u32>,
    /// Starts of the transposed rows (empty until [`Self::build_transposed`]).
    pub rev_start: Vec<u32>,
    /// Positions at the build, rounded (the skin test needs them to a small fraction of the
    /// skin only: a quarter or half the bytes of the scan and of the memory).
    pos_at_build: AtBuild,
    /// What the rounding can hide of a displacement [m] ([`AtBuild::record`]).
    rounding_at_build: f64,
    /// Lees-Edwards image offset at the build [m] (0 without shear).
    offset_at_build: f64,
    /// The cells of the last build (or cell order), buffers kept.
    grid: CellGrid,
    /// Per piece of a build but the first, the rows found (the j of each pair, then the end
    /// of each row in the piece's pairs); the first piece's go straight into the list.
    found: Vec<(Vec<u32>, Vec<u32>)>,
    /// Largest listed centre distance at the build, 2 r_max + reach + skin [m].
    range_at_build: f64,
    /// The one radius of every particle at the build, when they are all alike [m] (the pair
    /// loop's range test then needs no radius per pair).
    pub uniform_radius: Option<f64>,
    /// Number of builds so far.
    pub builds: u64,
    /// Number of displacement scans so far (the skin tests the drift bound did not settle).
    pub scans: u64,
    /// An upper bound on every particle's displacement since the build [m], kept up to date
    /// by [`Self::drifted`]; infinite when unknown (then the test scans the particles).
    moved: f64,
    /// Displacement bound of the drift since the last test [m]; None when positions may have
    /// changed by other means since then.
    pending: Option<f64>,
    /// Strain γ̇ Δt since the build at the last test (0 without shear).
    strain_at_test: f64,
}

impl VerletList {
    /// An empty list for interaction reach `reach` and skin `skin` [m].
    pub fn new(reach: f64, skin: f64) -> Self {
        Self {
            reach,
            skin,
            moved: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Tells the list that every particle moved by at most `max_step` [m] since the last
    /// [`Self::needs_rebuild`] (the drift's max |v| Δt; in a sheared box the peculiar max
    /// |v'| Δt). Until the bound summed over the drifts reaches skin/2 (less twice the
    /// rounding of the kept positions, and in a sheared box less the strain's share) the test
    /// needs no scan, and it scans from the first step the bound exceeds that, so it rebuilds
    /// at exactly the step the scan alone would.
    pub fn drifted(&mut self, max_step: f64) {
        self.pending = Some(self.pending.unwrap_or(0.0) + max_step);
    }

    /// Largest listed centre distance for spheres of largest radius `r_max`,
    /// 2 r_max + reach + skin [m]: the cell width of the build.
    pub fn range(&self, r_max: f64) -> f64 {
        2.0 * r_max + self.reach + self.skin
    }

    /// Number of listed pairs.
    pub fn len(&self) -> usize {
        self.pi.len()
    }

    /// True when no pair is listed.
    pub fn is_empty(&self) -> bool {
        self.pi.is_empty()
    }

    /// Every listed pair (i, j) in list order: ascending i, then ascending j.
    pub fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.pi.iter().copied().zip(self.pj.iter().copied())
    }

    /// Heap memory held by the list [bytes].
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.pi.capacity()
            + self.pj.capacity()
            + self.row.capacity()
            + self.rev.capacity()
            + self.rev_start.capacity())
            * size_of::<u32>()
            + self
                .found
                .iter()
                .map(|(js, counts)| (js.capacity() + counts.capacity()) * size_of::<u32>())
                .sum::<usize>()
            + self.grid.heap_bytes()
            + self.pos_at_build.heap_bytes()
    }

    /// True when some pair may have closed by the skin since the last build (or never built):
    /// some particle moved more than skin/2.
    ///
    /// In a sheared box the test is on peculiar displacements, because the streaming carries
    /// every particle (up to γ̇ L_y/2) without bringing neighbours closer. With Δt since the
    /// build, d_k = Δx_k − γ̇ Δt (y⁰_k − L_y/2) x̂ (Δx_k the continuous displacement: the
    /// nearest Lees-Edwards image at the current offset, which is how a crossing particle's
    /// wrapped position relates to its path) and the pair's y separation at the build Δy⁰, a
    /// pair's separation changed from r⁰ to exactly r⁰ + γ̇ Δt Δy⁰ x̂ + d_j − d_i (the same for
    /// the images across the sliding boundary). With s = |γ̇ Δt|, |r⁰ + s Δy⁰ x̂| ≥ |r⁰|
    /// √(1 − s + s²/2) (the worst case is r⁰ at 45° in the x-y plane), so an unlisted pair
    /// (|r⁰| ≥ R = 2 r_max + reach + skin) stays out of range while 2 max|d| < skin −
    /// R (1 − √(1 − s + s²/2)) (≈ skin − s R/2). γ̇ Δt is read off the offset: Δs / L_y.
    ///
    /// The scan runs piece by piece across `team` (each thread the particles it drifted).
    pub fn needs_rebuild(&mut self, team: &Team, pos: &[Vec3], domain: &PeriodicBox) -> bool {
        // A displacement bound holds only for motion the drifts reported.
        let drifted = self.pending.take();
        if self.pos_at_build.len() != pos.len() || self.builds == 0 {
            return true;
        }
        // Without shear the strain is 0 and the test is the plain skin/2 on |Δx|.
        let mut strain = 0.0;
        let mut half = 0.5 * self.skin;
        if domain.is_sheared() {
            let l = domain.lengths();
            let ds = (domain.offset() - self.offset_at_build).rem_euclid(l.x);
            // The offset wraps at L_x; unwrapped, Δs = γ̇ L_y Δt with the sign of γ̇. A list
            // older than a quarter period of the offset is rebuilt so that Δs stays unambiguous.
            let ds = if ds > 0.5 * l.x { ds - l.x } else { ds };
            if ds.abs() > 0.25 * l.x {
                return true;
            }
            strain = ds / l.y;
            let s = strain.abs();
            half -= 0.5 * self.range_at_build * (1.0 - (1.0 - s + 0.5 * s * s).sqrt());
            if half <= 0.0 {
                return true;
            }
        }
        let ulp = 4.0 * f64::EPSILON * domain.lengths().max();
        match drifted {
            // Unsheared, |Δx_k| ≤ the sum of the drifts' max |v| Δt. The margin covers the
            // rounding of x + v Δt and of the wrap (a few ulp of L per step).
            Some(step) if !domain.is_sheared() => self.moved += step * (1.0 + 1e-12) + ulp,
            // Sheared, a step changes d_k by v'_k Δt + γ̇ Δt (y_k − y⁰_k) x̂ (the streaming at
            // the particle against that at its kept height), and |y_k − y⁰_k| ≤ |d_k|: the
            // bound grows by the drifts' max |v'| Δt and by the factor 1 + |γ̇ Δt| (here
            // e^δ ≤ 1 + δ + δ² for the strain δ since the last test, however many drifts).
            Some(step) => {
                let grow = (strain - self.strain_at_test).abs();
                self.moved =
                    (self.moved + step * (1.0 + 1e-12) + 2.0 * ulp) * (1.0 + grow + grow * grow);
            }
            None => self.moved = f64::INFINITY,
        }
        self.strain_at_test = strain;
        // The scan sees a displacement up to half the rounding longer than it is and
        // rebuilds past half − rounding: below half − 2 rounding it could not.
        if self.moved <= half - 2.0 * self.rounding_at_build {
            return false;
        }
        // The scan sees the displacement from the rounded position: a particle is taken to
        // have moved skin/2 once the seen one is within the rounding of it.
        let seen_half = half - self.rounding_at_build;
        if seen_half <= 0.0 {
            return true;
        }
        let lim = seen_half * seen_half;
        self.scans += 1;
        let d2 = self.pos_at_build.max_moved2(team, pos, domain, strain);
        // The scan's maximum and the rounding are the bound from here on (in a sheared box
        // with the rounding of the strain term and of the image shift, a few ulp of L, on
        // either side: the scan's d and the one it bounds next).
        let sheared_ulp = if domain.is_sheared() { 4.0 * ulp } else { 0.0 };
        self.moved = d2.sqrt() + self.rounding_at_build + sheared_ulp;
        d2 > lim
    }

    /// Fills the first particle of every pair from the row starts (its buffer held the kept
    /// old pairs until now), in a buffer fitted to the larger of the two needs: the extends'
    /// doubling had left a dense shear's with 1.8 times the pairs (13 bytes a particle).
    fn fill_first(&mut self) {
        let held = self.pi.len();
        self.pi.clear();
        fit_room(&mut self.pi, self.pj.len().max(held));
        for (i, w) in self.row.windows(2).enumerate() {
            self.pi
                .extend(std::iter::repeat_n(i as u32, (w[1] - w[0]) as usize));
        }
    }

    /// Puts into `into` the particles in cell order, cells of the list's range for spheres of
    /// largest radius `r_max` (so that one cell's neighbours are the cells next to it),
    /// numbered x fastest; within a cell in their current order (the grid's buffers kept).
    ///
    /// The periodic sort of LAMMPS' `atom_modify sort`: a long run mixes the particles (from a
    /// lattice start the neighbours of a particle are a few rows away in the arrays, after many
    /// collision times anywhere), and a step of the dilute bench gas in a random order costs
    /// 2.2–2.4 times one in cell order at 1e6 spheres, 1.1–1.25 times at 1e5 (README
    /// "Performance").
    pub fn cell_order(
        &mut self,
        pos: &[Vec3],
        domain: &PeriodicBox,
        r_max: f64,
        into: &mut Permutation,
    ) {
        self.grid.rebin(pos, domain, self.range(r_max));
        into.set_order(self.grid.members());
    }

    /// Builds the transposed index of the current list, if it is not built yet: by counting
    /// sort, deterministic, ascending pair order per particle.
    pub fn build_transposed(&mut self) {
        let n = self.row.len().saturating_sub(1);
        if self.rev_start.len() == n + 1 {
            return;
        }
        let pj = &self.pj;
        sort_into_buckets(pj.len(), |q| pj[q], n, &mut self.rev_start, &mut self.rev);
    }

    /// Rebuilds the list. `kept(q)` marks the old pairs whose state the caller carries over
    /// (its contacts); before the list is complete, `carry(carried, row)` is given, in list
    /// order, for each new pair the rank of the same pair among the kept old ones (in old list
    /// order), or none, and the new row starts.
    /// The rows are found piece by piece across `team` (each thread the particles it drifts),
    /// the first piece's straight into the list and the others' into buffers kept from build to
    /// build, then appended.
    pub fn build(
        &mut self,
        team: &Team,
        pos: &[Vec3],
        radius: &[f64],
        domain: &PeriodicBox,
        kept: impl Fn(usize) -> bool,
        carry: impl FnOnce(Carried<'_>, &[u32]),
    ) {
        self.keep_old(pos.len(), kept, None);
        self.finish(team, pos, radius, domain, carry);
    }

    /// [`Self::build`] after a reorder of the particles `perm` (`pos` and `radius` in the new
    /// order, the list still of the old): the kept old pairs are found under their new names,
    /// and a rank comes with [`SWAPPED`] set when the pair's particles swapped order. A fresh
    /// build rather than the old pairs renamed and sorted: it needs no room for a second copy
    /// of the list, and a reorder is rare beside the rebuilds.
    #[allow(clippy::too_many_arguments)]
    pub fn build_renamed(
        &mut self,
        team: &Team,
        perm: &Permutation,
        pos: &[Vec3],
        radius: &[f64],
        domain: &PeriodicBox,
        kept: impl Fn(usize) -> bool,
        carry: impl FnOnce(Carried<'_>, &[u32]),
    ) {
        self.keep_old(pos.len(), kept, Some(perm.new_of()));
        self.finish(team, pos, radius, domain, carry);
    }

    /// Writes the kept old pairs of a list over the same `n` particles as (i, j, rank), in the
    /// buffer of the first particles (which the build does not read, and refills from the
    /// row starts at its end): under the names `new_of` when given, with [`SWAPPED`] on the
    /// rank of a pair whose particles swapped, sorted by (i, j). Three words per contact, and
    /// the buffer holds one per listed pair: a dense shear lists five pairs per contact.
    fn keep_old(&mut self, n: usize, kept: impl Fn(usize) -> bool, new_of: Option<&[u32]>) {
        let mut held = std::mem::take(&mut self.pi);
        held.clear();
        if self.row.len() == n + 1 {
            let mut rank = 0u32;
            for i in 0..n {
                for q in self.row[i] as usize..self.row[i + 1] as usize {
                    if !kept(q) {
                        continue;
                    }
                    let j = self.pj[q];
                    held.extend_from_slice(&match new_of {
                        None => [i as u32, j, rank],
                        Some(new_of) => {
                            let (a, b) = (new_of[i], new_of[j as usize]);
                            [a.min(b), a.max(b), rank | if a > b { SWAPPED } else { 0 }]
                        }
                    });
                    rank += 1;
                }
            }
        }
        if new_of.is_some() {
            held.as_chunks_mut::<3>()
                .0
                .sort_unstable_by_key(|c| (c[0], c[1]));
        }
        self.pi = held;
    }

    /// The build proper, once the kept old pairs are in the first particles' buffer.
    fn finish(
        &mut self,
        team: &Team,
        pos: &[Vec3],
        radius: &[f64],
        domain: &PeriodicBox,
        carry: impl FnOnce(Carried<'_>, &[u32]),
    ) {
        let n = pos.len();
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let r_min = radius.iter().copied().fold(f64::INFINITY, f64::min);
        self.uniform_radius = (n > 0 && r_min == r_max).then_some(r_max);
        let range = self.reach + self.skin;
        let cell = self.range(r_max);
        self.grid.rebin(pos, domain, cell);
        let parts = light_parts(team, n).min(MAX_PARTS);
        // Room for as many pairs as the old list had in each piece (the whole list in the
        // first piece's, which the others are appended to).
        let mut room = [0usize; MAX_PARTS];
        if self.row.len() == n + 1 {
            for (k, is) in pieces(0..n, n, parts).enumerate() {
                room[k] = (self.row[is.end] - self.row[is.start]) as usize;
            }
            room[0] = self.row[n] as usize;
        }
        self.found
            .resize_with((parts - 1).max(self.found.len()), Default::default);
        self.pj.clear();
        fit_room(&mut self.pj, room[0]);
        self.row.clear();
        make_room(&mut self.row, n + 1);
        self.row.push(0);
        // Rows of pieces of particles, each piece one flat buffer (no allocation per
        // particle): the j > i in range, ascending, and the end of each row. A row does not
        // depend on the piece it is found in.
        let grid = &self.grid;
        let first = std::iter::once((&mut self.pj, &mut self.row));
        let rest = self.found.iter_mut().map(|(js, ends)| (js, ends));
        team.scatter(
            pieces(0..n, n, parts).zip(room).zip(first.chain(rest)),
            |((is, room), (js, ends)): ((std::ops::Range<usize>, usize), _)| {
                if is.start > 0 {
                    js.clear();
                    ends.clear();
                    fit_room(js, room);
                    make_room(ends, is.len());
                }
                let at = js.len();
                for i in is {
                    let s0 = js.len();
                    grid.for_each_near(&pos[i], |j| {
                        let j = j as usize;
                        if j > i {
                            let d = domain.min_image(pos[i] - pos[j]);
                            let lim = radius[i] + radius[j] + range;
                            if d.norm_squared() < lim * lim {
                                // Short of room (a first build, a denser piece): an eighth
                                // more, not the push's doubling.
                                if js.len() == js.capacity() {
                                    js.reserve_exact(js.len() / 8 + 64);
                                }
                                js.push(j as u32);
                            }
                        }
                    });
                    js[s0..].sort_unstable();
                    ends.push((js.len() - at) as u32);
                }
            },
            |()| {},
        );
        for (js, ends) in &self.found[..parts - 1] {
            let at = self.pj.len();
            make_room(&mut self.pj, at + js.len());
            self.pj.extend_from_slice(js);
            self.row.extend(ends.iter().map(|&e| e + at as u32));
        }
        carry(
            Carried {
                pj: &self.pj,
                row: &self.row,
                kept: self.pi.as_chunks::<3>().0,
                i: 0,
                q: 0,
                c: 0,
            },
            &self.row,
        );
        self.fill_first();
        self.rev.clear();
        self.rev_start.clear();
        self.rounding_at_build = self.pos_at_build.record(pos, domain, 0.5 * self.skin);
        self.offset_at_build = domain.offset();
        self.range_at_build = cell;
        self.moved = 0.0;
        self.strain_at_test = 0.0;
        self.builds += 1;
    }
}

/// The kept old pairs of a build found in the new list ([`VerletList::build`]): for each new
/// pair in list order, the rank of the same pair among the kept old ones, or none. A merge of
/// the new rows with the kept pairs, both sorted by (i, j).
pub struct Carried<'a> {
    pj: &'a [u32],
    row: &'a [u32],
    kept: &'a [[u32; 3]],
    /// Row of the next pair, the next pair, the next kept pair.
    i: usize,
    q: usize,
    c: usize,
}

impl Iterator for Carried<'_> {
    type Item = Option<u32>;

    fn next(&mut self) -> Option<Option<u32>> {
        if self.q >= self.pj.len() {
            return None;
        }
        while self.row[self.i + 1] as usize <= self.q {
            self.i += 1;
        }
        let key = (self.i as u32, self.pj[self.q]);
        self.q += 1;
        while self.c < self.kept.len() && (self.kept[self.c][0], self.kept[self.c][1]) < key {
            self.c += 1;
        }
        Some(match self.kept.get(self.c) {
            Some(k) if (k[0], k[1]) == key => {
                self.c += 1;
                Some(k[2])
            }
            _ => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform numbers in [0, 1) from a 64-bit LCG seeded with `seed`.
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` spheres uniform in a cube of side `l`, radii uniform in r0 + [0, 1) dr.
    fn spheres(
        rnd: &mut impl FnMut() -> f64,
        l: f64,
        n: usize,
        (r0, dr): (f64, f64),
    ) -> (Vec<Vec3>, Vec<f64>) {
        let pos = (0..n)
            .map(|_| Vec3::new(rnd() * l, rnd() * l, rnd() * l))
            .collect();
        (pos, (0..n).map(|_| r0 + dr * rnd()).collect())
    }

    fn brute(pos: &[Vec3], radius: &[f64], domain: &PeriodicBox, range: f64) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let d = domain.min_image(pos[i] - pos[j]).norm();
                if d < radius[i] + radius[j] + range {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    /// Builds `vl` keeping nothing of its old pairs.
    fn plain(vl: &mut VerletList, pos: &[Vec3], radius: &[f64], domain: &PeriodicBox) {
        vl.build(&Team::default(), pos, radius, domain, |_| false, |_, _| {});
    }

    #[test]
    fn a_renamed_build_lists_the_permuted_particles_and_finds_every_kept_pair() {
        let (l, n) = (6.0, 300usize);
        let domain = PeriodicBox::cube(l).unwrap();
        let (pos, radius) = spheres(&mut uniform(77), l, n, (0.3, 0.2));
        let mut vl = VerletList::new(0.1, 0.2);
        plain(&mut vl, &pos, &radius, &domain);
        let old: Vec<(u32, u32)> = vl.pairs().collect();
        // A random permutation: perm[k] is the old particle at place k.
        let perm = crate::rng::Rng::new(4).permutation(n);
        let reorder = Permutation::from_order(&perm);
        let new_of = reorder.new_of();
        let pos2: Vec<Vec3> = perm.iter().map(|&o| pos[o as usize]).collect();
        let rad2: Vec<f64> = perm.iter().map(|&o| radius[o as usize]).collect();
        // Every old pair kept (rank = old index): each new pair is one of them.
        let mut map = Vec::new();
        let team = Team::default();
        vl.build_renamed(
            &team,
            &reorder,
            &pos2,
            &rad2,
            &domain,
            |_| true,
            |c, _| map.extend(c.map(|r| r.map(|m| (m & !SWAPPED, m & SWAPPED != 0)))),
        );
        let mut fresh = VerletList::new(0.1, 0.2);
        plain(&mut fresh, &pos2, &rad2, &domain);
        assert_eq!(vl.pi, fresh.pi);
        assert_eq!(vl.pj, fresh.pj);
        assert_eq!(vl.row, fresh.row);
        assert_eq!(vl.pos_at_build, fresh.pos_at_build);
        assert_eq!(map.len(), old.len());
        let mut swaps = 0;
        for (q, (found, (i, j))) in map.iter().zip(vl.pairs()).enumerate() {
            let &(o, swapped) = found.as_ref().expect("every pair carried");
            let (a, b) = old[o as usize];
            let (a, b) = (new_of[a as usize], new_of[b as usize]);
            assert_eq!((a.min(b), a.max(b)), (i, j), "pair {q}");
            assert_eq!(swapped, a > b, "pair {q}");
            swaps += swapped as usize;
        }
        assert!(
            swaps > 0 && swaps < map.len(),
            "{swaps} of {} swapped",
            map.len()
        );
    }

    #[test]
    fn cell_order_lists_the_particles_cell_by_cell() {
        let domain = PeriodicBox::cube(4.0).unwrap();
        // Four spheres of radius 0.4 (cells of 2 r + skin 0.2 + reach 1.0 = 2.0): in the cells
        // (x, y, z) = (1,1,1), (0,0,0), (1,0,0), (0,0,0) of the 2-wide grid, so the order is
        // cell 0 (particles 1, 3), cell 1 along x (2), then the (1,1,1) cell (0).
        let pos = [
            Vec3::new(3.0, 3.0, 3.0),
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(2.5, 0.5, 0.5),
            Vec3::new(1.5, 1.5, 1.5),
        ];
        let mut vl = VerletList::new(1.0, 0.2);
        let mut perm = Permutation::default();
        vl.cell_order(&pos, &domain, 0.4, &mut perm);
        assert_eq!(perm.order(), &[1, 3, 2, 0]);
        for (place, &k) in perm.order().iter().enumerate() {
            assert_eq!(perm.new_of()[k as usize] as usize, place);
        }
    }

    #[test]
    fn matches_brute_force_polydisperse_small_and_large_boxes() {
        let mut rnd = uniform(12345);
        for &(l, n) in &[(2.5, 30usize), (12.0, 400), (40.0, 300)] {
            let domain = PeriodicBox::cube(l).unwrap();
            let (pos, radius) = spheres(&mut rnd, l, n, (0.2, 0.4));
            let mut vl = VerletList::new(0.3, 0.2);
            plain(&mut vl, &pos, &radius, &domain);
            vl.build_transposed();
            let got: Vec<(u32, u32)> = vl.pi.iter().copied().zip(vl.pj.iter().copied()).collect();
            assert_eq!(got, brute(&pos, &radius, &domain, 0.5), "box {l}");
            for k in 0..n {
                for &p in &vl.rev[vl.rev_start[k] as usize..vl.rev_start[k + 1] as usize] {
                    assert_eq!(vl.pj[p as usize] as usize, k);
                }
            }
            // A second build keeping every pair finds each at its own rank; keeping every
            // third, those at theirs and no other.
            vl.build(
                &Team::default(),
                &pos,
                &radius,
                &domain,
                |_| true,
                |c, _| assert!(c.enumerate().all(|(q, r)| r == Some(q as u32))),
            );
            vl.build(
                &Team::default(),
                &pos,
                &radius,
                &domain,
                |q| q % 3 == 1,
                |c, _| {
                    let expect = |q: usize| (q % 3 == 1).then_some((q / 3) as u32);
                    assert!(c.enumerate().all(|(q, r)| r == expect(q)))
                },
            );
        }
    }

    #[test]
    fn sheared_boxes_match_brute_force_at_any_offset() {
        let mut rnd = uniform(777);
        // Boxes from 2 to 13 cells wide; offsets spread over the whole period.
        for &(l, n) in &[(2.5, 30usize), (6.0, 200), (12.0, 600), (14.9, 900)] {
            for t in [0.0, 0.137, 0.5, 0.93, 7.71] {
                let mut domain = PeriodicBox::sheared(Vec3::new(l, l, l), 1.0).unwrap();
                domain.set_time(t * l);
                let (pos, radius) = spheres(&mut rnd, l, n, (0.2, 0.3));
                let mut vl = VerletList::new(0.2, 0.2);
                plain(&mut vl, &pos, &radius, &domain);
                let got: Vec<(u32, u32)> =
                    vl.pi.iter().copied().zip(vl.pj.iter().copied()).collect();
                assert_eq!(
                    got,
                    brute(&pos, &radius, &domain, 0.4),
                    "box {l}, offset {}",
                    domain.offset()
                );
            }
        }
    }

    /// The sheared rebuild test on peculiar displacements: particles stream with u_x = γ̇ (y −
    /// L/2) plus random peculiar velocities, crossing the sliding boundary; whenever the list
    /// says it needs no rebuild, every pair within the interaction range (brute force at the
    /// current offset) must be listed. Both shear signs; the test also counts how much rarer
    /// rebuilds are than the lab-frame test would make them.
    #[test]
    fn sheared_list_without_rebuild_holds_every_pair_in_range() {
        let mut u = uniform(4242);
        let mut rnd = || u() - 0.5;
        // Long in x, so that the list's quarter-period limit on the offset (L_x/4) does not
        // cut the interval the shear term sets.
        let (l, n, reach, skin) = (Vec3::new(16.0, 8.0, 8.0), 700usize, 0.1, 0.2);
        // Peculiar motion (both shear signs), and pure streaming, where pairs close only by
        // the shear of the affine motion (γ̇ Δy⁰ per unit time).
        for (rate, pec) in [(3.0, 1.0), (-3.0, 1.0), (3.0, 0.0)] {
            let mut domain = PeriodicBox::sheared(l, rate).unwrap();
            let mut pos: Vec<Vec3> = (0..n)
                .map(|_| {
                    Vec3::new(
                        (rnd() + 0.5) * l.x,
                        (rnd() + 0.5) * l.y,
                        (rnd() + 0.5) * l.z,
                    )
                })
                .collect();
            let radius: Vec<f64> = (0..n).map(|_| 0.3 + 0.2 * (rnd() + 0.5)).collect();
            let mut vel: Vec<Vec3> = pos
                .iter()
                .map(|x| {
                    Vec3::new(rnd(), rnd(), rnd()) * pec
                        + Vec3::new(domain.streaming(x.y), 0.0, 0.0)
                })
                .collect();
            let mut vl = VerletList::new(reach, skin);
            let dt = 1e-3;
            let (mut rebuilds, mut lab) = (0, 0);
            let mut lab_start = pos.clone();
            for step in 1..=1500 {
                let t = step as f64 * dt;
                domain.set_time(t);
                for (x, v) in pos.iter_mut().zip(vel.iter_mut()) {
                    *x += *v * dt;
                    domain.wrap_moving(x, v);
                    // A new peculiar v_y now and then (|v'| ≤ √3/2, a sixth of γ̇ L/2).
                    if rnd() > 0.45 {
                        v.y = pec * rnd();
                    }
                }
                let moved = pos
                    .iter()
                    .zip(&lab_start)
                    .any(|(x, x0)| domain.min_image(x - x0).norm() > 0.5 * skin);
                if moved {
                    lab += 1;
                    lab_start.clone_from(&pos);
                }
                if vl.needs_rebuild(&Team::default(), &pos, &domain) {
                    plain(&mut vl, &pos, &radius, &domain);
                    rebuilds += 1;
                    continue;
                }
                let listed: std::collections::HashSet<(u32, u32)> =
                    vl.pi.iter().copied().zip(vl.pj.iter().copied()).collect();
                for (i, j) in brute(&pos, &radius, &domain, reach) {
                    assert!(
                        listed.contains(&(i, j)),
                        "rate {rate}, step {step}: pair ({i}, {j}) in range but not listed"
                    );
                }
            }
            println!(
                "rate {rate}, peculiar {pec}: {rebuilds} rebuilds in 1500 steps, lab-frame test {lab}"
            );
            assert!(rebuilds * 3 < lab, "{rebuilds} vs {lab}");
        }
    }

    /// One step's skin test by the drift bound (`lists.0`, told `step_bound` except at step 0,
    /// before its first build) and by a scan (`lists.1`): both must decide alike, and a kept
    /// list must hold every pair in range. Whether they rebuilt.
    fn bound_and_scan(
        lists: (&mut VerletList, &mut VerletList),
        (pos, radius): (&[Vec3], &[f64]),
        domain: &PeriodicBox,
        reach: f64,
        step: usize,
        step_bound: f64,
    ) -> bool {
        let (bounded, scanned) = lists;
        if step > 0 {
            bounded.drifted(step_bound);
        }
        let a = bounded.needs_rebuild(&Team::default(), pos, domain);
        let b = scanned.needs_rebuild(&Team::default(), pos, domain);
        assert_eq!(a, b, "step {step}: bound says {a}, scan says {b}");
        if a {
            plain(bounded, pos, radius, domain);
            plain(scanned, pos, radius, domain);
            return true;
        }
        let listed: std::collections::HashSet<(u32, u32)> = bounded.pairs().collect();
        for (i, j) in brute(pos, radius, domain, reach) {
            assert!(
                listed.contains(&(i, j)),
                "step {step}: ({i}, {j}) not listed"
            );
        }
        false
    }

    #[test]
    fn the_drift_bound_rebuilds_at_the_same_steps_as_the_scan_and_scans_less() {
        // A gas whose velocities change now and then (collisions), drifted in a periodic box:
        // one list is told each drift's max |v| Δt, the other scans every step. Both must
        // decide alike at every step, and every pair in range must stay listed.
        let mut rnd = uniform(31337);
        let (l, n, reach, skin) = (10.0, 500usize, 0.05, 0.2);
        let domain = PeriodicBox::cube(l).unwrap();
        let mut pos: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(rnd() * l, rnd() * l, rnd() * l))
            .collect();
        let radius = vec![0.25; n];
        let mut vel: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5))
            .collect();
        let (mut bounded, mut scanned) =
            (VerletList::new(reach, skin), VerletList::new(reach, skin));
        let dt = 2e-3;
        let mut rebuilds = 0;
        for step in 0..3000 {
            let mut fastest = 0.0f64;
            for (x, v) in pos.iter_mut().zip(vel.iter_mut()) {
                if rnd() > 0.97 {
                    *v = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 2.0;
                }
                fastest = fastest.max(v.norm());
                *x += *v * dt;
                domain.wrap(x);
            }
            let lists = (&mut bounded, &mut scanned);
            rebuilds +=
                bound_and_scan(lists, (&pos, &radius), &domain, reach, step, fastest * dt) as usize;
        }
        println!(
            "{rebuilds} rebuilds; scans: {} with the bound, {} without, in 3000 steps",
            bounded.scans, scanned.scans
        );
        assert!(rebuilds > 10, "{rebuilds}");
        assert!(bounded.scans * 4 < scanned.scans, "{} scans", bounded.scans);
        // A test without a reported drift scans: the bound holds only for reported drifts.
        let before = bounded.scans;
        bounded.needs_rebuild(&Team::default(), &pos, &domain);
        assert_eq!(bounded.scans, before + 1);
        // With one reported (zero) drift it is settled without a scan.
        bounded.drifted(0.0);
        assert!(!bounded.needs_rebuild(&Team::default(), &pos, &domain));
        assert_eq!(bounded.scans, before + 1);
    }

    #[test]
    fn the_peculiar_drift_bound_rebuilds_a_sheared_list_at_the_scans_steps() {
        // The same in a Lees-Edwards box: the particles stream with u_x = γ̇ (y − L_y/2) and
        // cross the sliding boundary; one list is told each drift's max |v'| Δt (peculiar),
        // the other scans every step.
        let mut rnd = uniform(4242);
        let (l, n, reach, skin, rate) = (10.0, 500usize, 0.05, 0.2, 0.5);
        let mut domain = PeriodicBox::sheared(Vec3::new(l, l, l), rate).unwrap();
        let mut pos: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(rnd() * l, rnd() * l, rnd() * l))
            .collect();
        let radius = vec![0.25; n];
        let peculiar =
            |rnd: &mut dyn FnMut() -> f64| Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 1.5;
        let mut vel: Vec<Vec3> = pos
            .iter()
            .map(|x| peculiar(&mut rnd) + Vec3::x() * domain.streaming(x.y))
            .collect();
        let (mut bounded, mut scanned) =
            (VerletList::new(reach, skin), VerletList::new(reach, skin));
        let dt = 2e-3;
        let (mut rebuilds, mut crossings) = (0, 0);
        for step in 0..3000 {
            domain.set_time((step + 1) as f64 * dt);
            let mut fastest = 0.0f64;
            for (x, v) in pos.iter_mut().zip(vel.iter_mut()) {
                if rnd() > 0.97 {
                    *v = peculiar(&mut rnd) + Vec3::x() * domain.streaming(x.y);
                }
                fastest = fastest.max(domain.peculiar(x, v).norm());
                *x += *v * dt;
                crossings += (domain.wrap_moving(x, v) != 0.0) as usize;
            }
            let lists = (&mut bounded, &mut scanned);
            rebuilds +=
                bound_and_scan(lists, (&pos, &radius), &domain, reach, step, fastest * dt) as usize;
        }
        println!(
            "{rebuilds} rebuilds, {crossings} crossings; scans: {} with the bound, {} without",
            bounded.scans, scanned.scans
        );
        assert!(rebuilds > 10 && crossings > 100, "{rebuilds}, {crossings}");
        assert!(bounded.scans * 2 < scanned.scans, "{} scans", bounded.scans);
    }
}
