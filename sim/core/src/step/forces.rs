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
        }
    }
}

impl Forces {
    /// Heap memory held by the force arrays [bytes].
    pub fn heap_bytes(&self) -> usize {
        let v = |x: &Vec<Vec3>| x.capacity() * std::mem::size_of::<Vec3>();
        v(&self.force)
            + v(&self.torque)
            + self.by_kind.as_ref().map_or(0, |k| {
                v(&k.contact) + v(&k.cohesion) + v(&k.friction) + v(&k.body) + v(&k.hydro)
            })
    }
}
