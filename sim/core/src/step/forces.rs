//! Per-particle force and torque accumulators, optionally split by effect kind.

use crate::state::Vec3;

/// Forces of the last evaluation, per particle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Forces {
    /// Total force [N].
    pub force: Vec<Vec3>,
    /// Total torque [N m].
    pub torque: Vec<Vec3>,
    /// Per-kind split, kept only when a consumer asked for it (two-point budgets).
    pub by_kind: Option<KindForces>,
    /// `Some(list)`: force and torque are exactly zero outside the particles of `list`
    /// (ascending), so a kick needs to visit only those: in a dilute gas most particles are
    /// between collisions at any instant. `None`: any particle may carry a force.
    pub acting: Option<Vec<u32>>,
    /// The buffer of the last list while there is none (so that listing again allocates
    /// nothing).
    spare: Spare,
}

/// A buffer kept for reuse; its content means nothing (equal to any other).
#[derive(Debug, Clone, Default)]
struct Spare(Vec<u32>);

impl PartialEq for Spare {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Per-particle forces split by [`crate::effects::ForceKind`] [N].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KindForces {
    /// Normal contact (spring + dashpot).
    pub contact: Vec<Vec3>,
    /// Cohesion.
    pub cohesion: Vec<Vec3>,
    /// Friction (tangential).
    pub friction: Vec<Vec3>,
    /// Body forces (gravity, a drive's uniform acceleration).
    pub body: Vec<Vec3>,
    /// Hydrodynamic (drag) forces of a fluid effect.
    pub hydro: Vec<Vec3>,
}

impl Forces {
    /// Zeroed accumulators for `n` particles; `split` keeps the per-kind parts.
    pub fn new(n: usize, split: bool) -> Self {
        let z = || vec![Vec3::zeros(); n];
        Self {
            force: z(),
            torque: z(),
            by_kind: split.then(|| KindForces {
                contact: z(),
                cohesion: z(),
                friction: z(),
                body: z(),
                hydro: z(),
            }),
            acting: Some(Vec::new()),
            spare: Spare::default(),
        }
    }

    /// Any particle may carry a force from now on (the list's buffer is kept).
    pub fn unlist(&mut self) {
        if let Some(v) = self.acting.take() {
            self.spare.0 = v;
        }
    }

    /// Lists the acting particles as `list` when `keep`, else drops the listing (keeping the
    /// buffer).
    pub(crate) fn set_acting(&mut self, list: Vec<u32>, keep: bool) {
        if keep {
            self.acting = Some(list);
        } else {
            self.acting = None;
            self.spare.0 = list;
        }
    }

    /// An empty buffer for a new list: the last list's, if any.
    pub(crate) fn list_buffer(&mut self) -> Vec<u32> {
        let mut v = self
            .acting
            .take()
            .unwrap_or_else(|| std::mem::take(&mut self.spare.0));
        v.clear();
        v
    }

    /// Reorders the per-particle forces like [`crate::state::Particles::permute`] (new index k
    /// holds old particle `perm.order()[k]`); the acting list becomes "any particle".
    pub fn permute(&mut self, perm: &crate::permutation::Permutation) {
        // Columns not kept (the torques of a torque-free copy) stay empty.
        let apply = |v: &mut Vec<Vec3>| perm.apply_kept(v);
        apply(&mut self.force);
        apply(&mut self.torque);
        if let Some(k) = self.by_kind.as_mut() {
            for v in [
                &mut k.contact,
                &mut k.cohesion,
                &mut k.friction,
                &mut k.body,
                &mut k.hydro,
            ] {
                apply(v);
            }
        }
        self.unlist();
    }

    /// The particles that may carry a force: all (`None`), or the ascending list.
    pub fn acting(&self) -> Option<&[u32]> {
        self.acting.as_deref()
    }

    /// Makes `self` a copy of `src` (force, the torque when `torques`, the acting list),
    /// visiting only the listed particles of both when both are sparse and of one size.
    /// Without `torques` the torques are never read, so none are kept.
    pub(crate) fn copy_from(&mut self, src: &Forces, torques: bool) {
        let same = self.force.len() == src.force.len()
            && (!torques || self.torque.len() == src.torque.len());
        match (self.acting.as_mut(), src.acting.as_deref()) {
            (Some(mine), Some(theirs)) if same => {
                for &k in mine.iter() {
                    self.force[k as usize] = Vec3::zeros();
                    if torques {
                        self.torque[k as usize] = Vec3::zeros();
                    }
                }
                for &k in theirs {
                    self.force[k as usize] = src.force[k as usize];
                    if torques {
                        self.torque[k as usize] = src.torque[k as usize];
                    }
                }
                mine.clear();
                mine.extend_from_slice(theirs);
            }
            _ => {
                self.force.clone_from(&src.force);
                if torques {
                    self.torque.clone_from(&src.torque);
                }
                match src.acting.as_deref() {
                    Some(theirs) => {
                        let mut v = self.list_buffer();
                        v.extend_from_slice(theirs);
                        self.acting = Some(v);
                    }
                    None => self.unlist(),
                }
            }
        }
    }
}

impl Forces {
    /// Heap memory held by the force arrays [bytes].
    pub fn heap_bytes(&self) -> usize {
        let v = |x: &Vec<Vec3>| x.capacity() * std::mem::size_of::<Vec3>();
        v(&self.force)
            + v(&self.torque)
            + self
                .acting
                .as_ref()
                .map_or(0, |l| l.capacity() * std::mem::size_of::<u32>())
            + self.spare.0.capacity() * std::mem::size_of::<u32>()
            + self.by_kind.as_ref().map_or(0, |k| {
                v(&k.contact) + v(&k.cohesion) + v(&k.friction) + v(&k.body) + v(&k.hydro)
            })
    }
}

/// The ascending union (each once) of two ascending runs of particle indices: the particles
/// either of two sparse force sets acts on.
pub(crate) fn ascending_union<A, B>(a: A, b: B) -> impl Iterator<Item = u32>
where
    A: IntoIterator<Item = u32>,
    B: IntoIterator<Item = u32>,
{
    let (mut a, mut b) = (a.into_iter().peekable(), b.into_iter().peekable());
    std::iter::from_fn(move || {
        let k = match (a.peek(), b.peek()) {
            (Some(&x), Some(&y)) => x.min(y),
            (Some(&x), None) => x,
            (None, Some(&y)) => y,
            (None, None) => return None,
        };
        a.next_if_eq(&k);
        b.next_if_eq(&k);
        Some(k)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_union_of_two_ascending_runs_is_ascending_and_holds_each_once() {
        let u: Vec<u32> = ascending_union([1, 4, 5, 9], [0, 4, 6, 9, 12]).collect();
        assert_eq!(u, [0, 1, 4, 5, 6, 9, 12]);
        assert_eq!(ascending_union([], [3]).collect::<Vec<_>>(), [3]);
        assert_eq!(ascending_union([2], []).collect::<Vec<_>>(), [2]);
    }
}
