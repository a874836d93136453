//! Run-time guards: instability is detected, not silently integrated (ARCHITECTURE "Physics").
//!
//! Checks after every step: non-finite state, and overlap beyond a scene-set bound (δ/l_ref).
//! On trigger the step returns an [`Instability`] that names the particles, the step and the check.

use super::pair_kernel::PairStats;
use super::World;

/// Guard settings, from the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// Largest allowed overlap δ/l_ref (default 0.1).
    pub max_overlap: f64,
    /// Check non-finite state every this many steps (1 = every step).
    pub finite_every: u64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            max_overlap: 0.1,
            finite_every: 1,
        }
    }
}

/// Which check fired.
#[derive(Debug, Clone, PartialEq)]
pub enum InstabilityKind {
    /// A position or velocity became NaN or infinite.
    NonFinite,
    /// An overlap exceeded the bound.
    Overlap {
        /// δ/l_ref reached.
        overlap: f64,
        /// The bound.
        bound: f64,
    },
}

/// The run became numerically unstable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unstable at step {step}: {}", describe(.kind, .ids))]
pub struct Instability {
    /// Step at which the check fired.
    pub step: u64,
    /// Stable ids of the particles involved.
    pub ids: Vec<u64>,
    /// What fired.
    pub kind: InstabilityKind,
}

fn describe(kind: &InstabilityKind, ids: &[u64]) -> String {
    match kind {
        InstabilityKind::NonFinite => {
            format!("non-finite position or velocity of particle(s) {ids:?}")
        }
        InstabilityKind::Overlap { overlap, bound } => format!(
            "overlap δ/l_ref = {overlap:.4} between particles {ids:?} exceeds the bound {bound} \
             (time step too large for the impact speed, or stiffness too low)"
        ),
    }
}

impl GuardConfig {
    pub(super) fn check(&self, w: &World, pairs: &PairStats) -> Result<(), Instability> {
        if pairs.max_overlap > self.max_overlap {
            let p = &w.particles;
            let (i, j) = pairs.worst_pair;
            return Err(Instability {
                step: w.step,
                ids: vec![p.id[i as usize], p.id[j as usize]],
                kind: InstabilityKind::Overlap {
                    overlap: pairs.max_overlap,
                    bound: self.max_overlap,
                },
            });
        }
        if self.finite_every > 0 && w.step.is_multiple_of(self.finite_every) {
            let p = &w.particles;
            let bad: Vec<u64> = (0..p.len())
                .filter(|&k| {
                    !(p.pos[k].iter().all(|x| x.is_finite())
                        && p.vel[k].iter().all(|x| x.is_finite()))
                })
                .take(8)
                .map(|k| p.id[k])
                .collect();
            if !bad.is_empty() {
                return Err(Instability {
                    step: w.step,
                    ids: bad,
                    kind: InstabilityKind::NonFinite,
                });
            }
        }
        Ok(())
    }
}
