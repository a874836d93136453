//! Run-time guards: instability is detected, not silently integrated (ARCHITECTURE "Physics").
//!
//! Checks after every step: overlap beyond a scene-set bound (δ/l_ref); non-finite velocities
//! and so positions (read off the fused kick and drift, which writes them all: a velocity made
//! non-finite by a step's second half-kick is caught by the next step's pass); every
//! `energy_every` steps in a scene without body forces, growth of the total mechanical
//! energy (kinetic + pair potential) above its running minimum by more than `energy_growth` times
//! the kinetic energy at that minimum: such a scene can only lose energy (or keep it, when
//! elastic), so growth is integration going wrong. On trigger the step returns an
//! [`Instability`] that names the particles, the step and the check.

use super::pair_kernel::PairStats;
use super::World;

/// Guard settings, from the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// Largest allowed overlap δ/l_ref (default 0.1).
    pub max_overlap: f64,
    /// Largest allowed rise of the total energy above its running minimum, as a fraction of the
    /// kinetic energy there (None: no energy check, e.g. with gravity).
    pub energy_growth: Option<f64>,
    /// Energy check every this many steps.
    pub energy_every: u64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            max_overlap: 0.1,
            energy_growth: None,
            energy_every: 50,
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
    /// The total energy rose in a scene that can only lose it.
    EnergyGrowth {
        /// Running minimum of the total energy [J].
        minimum: f64,
        /// Total energy now [J].
        now: f64,
        /// Kinetic energy at the minimum [J] (the scale of the bound).
        kinetic: f64,
        /// The bound, as a fraction of `kinetic`.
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
        InstabilityKind::EnergyGrowth {
            minimum,
            now,
            kinetic,
            bound,
        } => format!(
            "total energy rose from its minimum {minimum:.6e} J to {now:.6e} J, {:.3} times the \
             kinetic energy {kinetic:.6e} J there (bound {bound}) in a scene without energy input; \
             fastest particles {ids:?}",
            (now - minimum) / kinetic.max(f64::MIN_POSITIVE)
        ),
    }
}

/// Running minimum of the total energy, for the energy-growth check.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyWatch {
    /// (minimum total energy, kinetic energy there), once a value was seen.
    min: Option<(f64, f64)>,
}

impl EnergyWatch {
    /// Records total energy `e` with kinetic part `k`; returns (minimum, kinetic there) when `e`
    /// exceeds the minimum by more than `bound` times that kinetic energy.
    pub fn update(&mut self, e: f64, k: f64, bound: f64) -> Option<(f64, f64)> {
        match self.min {
            Some((m, km)) if e > m + bound * km => Some((m, km)),
            Some((m, _)) if e >= m => None,
            _ => {
                self.min = Some((e, k));
                None
            }
        }
    }
}

impl GuardConfig {
    /// The checks after step `w.step`, given the pair statistics of its force evaluation and
    /// whether its kick and drift wrote only finite values.
    pub(super) fn check(
        &self,
        w: &World,
        pairs: &PairStats,
        finite: bool,
    ) -> Result<(), Instability> {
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
        if !finite {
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

#[cfg(test)]
mod tests {
    use super::EnergyWatch;

    #[test]
    fn energy_watch_fires_only_on_growth_beyond_the_bound() {
        let mut w = EnergyWatch::default();
        // A cooling gas: energy falls, with round-off wiggles well inside 5 % of K.
        for (e, k) in [
            (10.0, 10.0),
            (9.0, 9.0),
            (9.05, 9.05),
            (7.0, 6.0),
            (7.2, 6.1),
        ] {
            assert_eq!(w.update(e, k, 0.05), None, "e = {e}");
        }
        // 7.0 + 0.05 * 6.0 = 7.3 is the bound.
        assert_eq!(w.update(7.31, 7.3, 0.05), Some((7.0, 6.0)));
        // Negative totals (a cohesive gas) use the kinetic scale, not |E|.
        let mut w = EnergyWatch::default();
        assert_eq!(w.update(-5.0, 1.0, 0.05), None);
        assert_eq!(w.update(-4.96, 1.0, 0.05), None);
        assert_eq!(w.update(-4.9, 1.1, 0.05), Some((-5.0, 1.0)));
    }
}
