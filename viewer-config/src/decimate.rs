//! Decimation so the viewer never slows the run: a frame budget (frames per second of the run's
//! publication clock) and, for large N, a deterministic subsample or a thin slab. Both decisions
//! use only what is in the messages (the publication wall time of the header, particle ids and
//! positions), so a recorded run replayed through the viewer shows the same frames and particles
//! as the live one did.

/// Which particles of a frame are shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Subset {
    /// All (N at most `max_points`), or every k-th id above it.
    Stride {
        /// Largest number of points drawn.
        max_points: usize,
    },
    /// Particles whose z lies within `half_width` × L_z of the mid-plane.
    Slab {
        /// Half-width as a fraction of L_z, in (0, 0.5].
        half_width: f64,
    },
}

impl Subset {
    /// Indices of the particles shown, and a sentence saying how they were chosen.
    pub fn select(&self, z: &[f64], l_z: f64) -> (Vec<usize>, String) {
        let n = z.len();
        match *self {
            Self::Stride { max_points } => {
                let k = n.div_ceil(max_points.max(1)).max(1);
                let idx: Vec<usize> = (0..n).step_by(k).collect();
                let how = if k == 1 {
                    format!("all {n} particles")
                } else {
                    format!("{} of {n} particles (every {k}th)", idx.len())
                };
                (idx, how)
            }
            Self::Slab { half_width } => {
                let mid = 0.5 * l_z;
                let w = half_width * l_z;
                let idx: Vec<usize> = (0..n).filter(|&i| (z[i] - mid).abs() <= w).collect();
                let how = format!(
                    "{} of {n} particles in the slab |z − L_z/2| ≤ {half_width} L_z",
                    idx.len()
                );
                (idx, how)
            }
        }
    }
}

/// The frame budget: a frame is drawn when it was published at least `1/hz` after the last drawn
/// one (hz = 0: every frame).
#[derive(Debug, Clone)]
pub struct FrameBudget {
    period: f64,
    last: Option<f64>,
    /// Frames passed over.
    pub skipped: u64,
}

impl FrameBudget {
    /// At most `hz` frames per second of publication time.
    pub fn new(hz: f64) -> Self {
        Self {
            period: if hz > 0.0 { 1.0 / hz } else { 0.0 },
            last: None,
            skipped: 0,
        }
    }

    /// Whether the frame published at `wall_time` is drawn.
    pub fn admit(&mut self, wall_time: f64) -> bool {
        // Without a budget every frame is drawn, whatever the publication clock did (a wall
        // clock set back between two frames must not drop one).
        let ok = self.period == 0.0 || self.last.is_none_or(|l| wall_time - l >= self.period);
        if ok {
            self.last = Some(wall_time);
        } else {
            self.skipped += 1;
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_admits_at_most_hz() {
        let mut b = FrameBudget::new(10.0);
        let admitted = (0..100).filter(|i| b.admit(*i as f64 * 0.01)).count();
        assert_eq!(admitted, 10);
        assert_eq!(b.skipped, 90);
        let mut all = FrameBudget::new(0.0);
        assert!((0..5).all(|_| all.admit(1.0)));
        assert!(all.admit(0.5), "no budget: a clock set back drops nothing");
    }

    #[test]
    fn stride_and_slab() {
        let z: Vec<f64> = (0..10).map(|i| i as f64 / 10.0).collect();
        let (idx, how) = Subset::Stride { max_points: 4 }.select(&z, 1.0);
        assert_eq!(idx, vec![0, 3, 6, 9]);
        assert!(how.contains("4 of 10"), "{how}");
        let (idx, _) = Subset::Stride { max_points: 100 }.select(&z, 1.0);
        assert_eq!(idx.len(), 10);
        let (idx, _) = Subset::Slab { half_width: 0.1 }.select(&z, 1.0);
        assert_eq!(idx, vec![4, 5, 6]);
    }
}
