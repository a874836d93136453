//! A reorder of the particles, applied in place to every per-particle column.
//!
//! The reorder into cell order (`[time] sort_every`) renames every particle at once; the
//! particle columns, the forces, the fluid's coupling state and the contact history all
//! follow it. Applied cycle by cycle, a column is reordered where it lies: no second copy of
//! it, and no allocation once the permutation's own buffers have their size (the step
//! allocates nothing in a settled run, `tests/no_allocation.rs`).

/// New place k holds old particle `order[k]`; kept with its inverse and one place of each of
/// its cycles.
#[derive(Debug, Clone, Default)]
pub struct Permutation {
    order: Vec<u32>,
    new_of: Vec<u32>,
    /// One place of every cycle longer than one, in ascending order.
    starts: Vec<u32>,
    /// Scratch of [`Self::set_order`]: the places already on a found cycle.
    seen: Vec<bool>,
}

impl Permutation {
    /// The permutation taking old particle `order[k]` to place k.
    ///
    /// # Panics
    /// When `order` is not a permutation of `0..order.len()`.
    pub fn from_order(order: &[u32]) -> Self {
        let mut p = Self::default();
        p.order.extend_from_slice(order);
        p.resolve();
        p
    }

    /// Takes the order `order` (as [`Self::from_order`]), keeping the buffers.
    ///
    /// # Panics
    /// When `order` is not a permutation of `0..order.len()`.
    pub fn set_order(&mut self, order: &[u32]) {
        self.order.clear();
        self.order.extend_from_slice(order);
        self.resolve();
    }

    fn resolve(&mut self) {
        let n = self.order.len();
        self.new_of.clear();
        self.new_of.resize(n, u32::MAX);
        for (place, &k) in self.order.iter().enumerate() {
            assert!(
                (k as usize) < n && self.new_of[k as usize] == u32::MAX,
                "not a permutation: {k} at place {place}"
            );
            self.new_of[k as usize] = place as u32;
        }
        self.seen.clear();
        self.seen.resize(n, false);
        self.starts.clear();
        // At most one cycle per two places: reserved once, never grown.
        self.starts.reserve(n / 2);
        for s in 0..n {
            if self.seen[s] || self.order[s] as usize == s {
                continue;
            }
            self.starts.push(s as u32);
            let mut k = s;
            while !self.seen[k] {
                self.seen[k] = true;
                k = self.order[k] as usize;
            }
        }
    }

    /// Number of places.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// True for the permutation of nothing.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Entry k: the old particle that goes to place k.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Entry k: the new place of old particle k.
    pub fn new_of(&self) -> &[u32] {
        &self.new_of
    }

    /// Walks every cycle: place s's entry set aside (`Move::Hold`), each place filled from its
    /// source (`Move::Shift`) until the source is s again, whose entry goes to the last place
    /// (`Move::Put`). The one walk of [`Self::apply`] and [`Self::apply_blocks`].
    fn each_move(&self, mut step: impl FnMut(Move)) {
        for &s in &self.starts {
            let s = s as usize;
            step(Move::Hold(s));
            let mut to = s;
            loop {
                let from = self.order[to] as usize;
                if from == s {
                    step(Move::Put(to));
                    break;
                }
                step(Move::Shift { from, to });
                to = from;
            }
        }
    }

    /// Reorders one column in place: afterwards `v[k]` holds what `v[order[k]]` held.
    ///
    /// # Panics
    /// When `v` is not one entry per place.
    pub fn apply<T: Copy>(&self, v: &mut [T]) {
        assert_eq!(v.len(), self.len(), "a column of another size");
        let Some(&first) = v.first() else { return };
        let mut held = first;
        self.each_move(|m| match m {
            Move::Hold(s) => held = v[s],
            Move::Shift { from, to } => v[to] = v[from],
            Move::Put(to) => v[to] = held,
        });
    }

    /// [`Self::apply`] for a column kept only sometimes: one of another size (empty, or sized
    /// for another set) stays as it is.
    pub fn apply_kept<T: Copy>(&self, v: &mut [T]) {
        if v.len() == self.len() {
            self.apply(v);
        }
    }

    /// [`Self::apply`] for a column of `width` entries per particle, with `held` as the
    /// scratch for one particle's entries (its capacity kept).
    ///
    /// # Panics
    /// When `v` is not `width` entries per place.
    pub fn apply_blocks<T: Copy>(&self, v: &mut [T], width: usize, held: &mut Vec<T>) {
        assert_eq!(v.len(), self.len() * width, "a column of another size");
        let block = |k: usize| k * width..(k + 1) * width;
        self.each_move(|m| match m {
            Move::Hold(s) => {
                held.clear();
                held.extend_from_slice(&v[block(s)]);
            }
            Move::Shift { from, to } => v.copy_within(block(from), to * width),
            Move::Put(to) => v[block(to)].copy_from_slice(held),
        });
    }
}

/// One step of a cycle walk ([`Permutation::each_move`]).
enum Move {
    /// Set place s's entry aside.
    Hold(usize),
    /// Fill place `to` from place `from`.
    Shift { from: usize, to: usize },
    /// Give the entry set aside to place `to`.
    Put(usize),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn applied_in_place_it_is_the_gather() {
        for n in [0usize, 1, 2, 7, 1000] {
            let order = Rng::new(n as u64 + 3).permutation(n);
            let p = Permutation::from_order(&order);
            let v: Vec<u64> = (0..n as u64).map(|k| k * k + 5).collect();
            let gathered: Vec<u64> = order.iter().map(|&k| v[k as usize]).collect();
            let mut w = v.clone();
            p.apply(&mut w);
            assert_eq!(w, gathered, "n = {n}");
            for (k, &o) in order.iter().enumerate() {
                assert_eq!(p.new_of()[o as usize] as usize, k);
            }
            // Three entries per particle.
            let b: Vec<u64> = (0..3 * n as u64).collect();
            let mut c = b.clone();
            p.apply_blocks(&mut c, 3, &mut Vec::new());
            for (k, &o) in order.iter().enumerate() {
                let o = o as usize;
                assert_eq!(
                    c[3 * k..3 * k + 3],
                    b[3 * o..3 * o + 3],
                    "n = {n}, place {k}"
                );
            }
        }
    }

    #[test]
    #[should_panic(expected = "not a permutation")]
    fn a_repeated_entry_is_refused() {
        Permutation::from_order(&[0, 2, 2]);
    }
}
