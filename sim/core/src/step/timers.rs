//! Wall-clock time per stage of the step, reported in `run/end` and `grains bench`.

use std::time::{Duration, Instant};

/// Accumulated time per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimers {
    /// First half-kick fused with the drift and wrap (one pass over the particles).
    pub kick_drift: Duration,
    /// Pair forces including neighbour refresh, and body forces.
    pub forces: Duration,
    /// Second half-kick and clock.
    pub kick2: Duration,
    /// Guard and event emission.
    pub guard: Duration,
    /// Reorders of the particles into cell order (a reorder renames the list, it does not
    /// rebuild it).
    pub sort: Duration,
    /// Steps timed.
    pub steps: u64,
    /// Neighbour-list rebuilds.
    pub rebuilds: u64,
    /// Reorders of the particles into cell order ([`super::Stepper::set_sort_every`]).
    pub sorts: u64,
    /// Second half-kicks of v carried into the next step's kick and drift
    /// ([`super::Stepper::steps`]).
    pub carried: u64,
}

impl StageTimers {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add(
        &mut self,
        t0: Instant,
        t2: Instant,
        t3: Instant,
        t4: Instant,
        t5: Instant,
        rebuilt: bool,
    ) {
        self.kick_drift += t2 - t0;
        self.forces += t3 - t2;
        self.kick2 += t4 - t3;
        self.guard += t5 - t4;
        self.steps += 1;
        self.rebuilds += rebuilt as u64;
    }

    /// Total timed wall time.
    pub fn total(&self) -> Duration {
        self.kick_drift + self.forces + self.kick2 + self.guard + self.sort
    }
}
