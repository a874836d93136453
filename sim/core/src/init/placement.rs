//! Non-overlapping placement: random sequential insertion with a hard core (up to φ ≈ 0.35),
//! or simple-cubic / fcc lattices for denser packings.

use crate::domain::PeriodicBox;
use crate::rng::Rng;
use crate::state::Vec3;

/// How particles are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// Random sequential insertion with hard core (Matérn-like), φ ≤ 0.35.
    Random,
    /// Simple-cubic lattice (φ ≤ π/6 for equal spheres).
    Lattice,
    /// Face-centred cubic lattice (φ ≤ 0.74).
    Fcc,
}

impl Placement {
    /// Largest volume fraction the placement can reach.
    pub fn max_fraction(self) -> f64 {
        match self {
            Placement::Random => 0.35,
            Placement::Lattice => std::f64::consts::PI / 6.0,
            Placement::Fcc => 0.74,
        }
    }
}

/// Placement failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementError {
    /// Random insertion gave up.
    #[error("random placement placed only {placed} of {wanted} spheres after {attempts} attempts; lower the volume fraction or use placement = \"fcc\"")]
    Jammed {
        /// Placed so far.
        placed: usize,
        /// Asked for.
        wanted: usize,
        /// Attempts made.
        attempts: u64,
    },
    /// The lattice spacing is smaller than the largest diameter.
    #[error("a {kind} lattice of {n} sites in this box has spacing {spacing:.4} m, below the largest diameter {d_max:.4} m")]
    LatticeTooTight {
        /// Lattice name.
        kind: &'static str,
        /// Sites.
        n: usize,
        /// Nearest-neighbour spacing.
        spacing: f64,
        /// Largest diameter.
        d_max: f64,
    },
}

/// Places spheres of the given radii without overlap.
pub fn place(
    kind: Placement,
    radius: &[f64],
    domain: &PeriodicBox,
    rng: &mut Rng,
) -> Result<Vec<Vec3>, PlacementError> {
    match kind {
        Placement::Random => random(radius, domain, rng),
        Placement::Lattice => lattice(radius, domain, false),
        Placement::Fcc => lattice(radius, domain, true),
    }
}

fn random(
    radius: &[f64],
    domain: &PeriodicBox,
    rng: &mut Rng,
) -> Result<Vec<Vec3>, PlacementError> {
    let l = domain.lengths();
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * r_max;
    let nc = [0, 1, 2].map(|k| ((l[k] / cell).floor() as usize).max(1));
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nc[0] * nc[1] * nc[2]];
    let cell_of = |x: &Vec3| -> [usize; 3] {
        [0, 1, 2].map(|k| ((x[k] / l[k] * nc[k] as f64) as usize).min(nc[k] - 1))
    };
    let mut pos: Vec<Vec3> = Vec::with_capacity(radius.len());
    let max_attempts = 2000 * radius.len() as u64 + 10_000;
    let mut attempts = 0u64;
    // Largest first: big spheres are the hardest to fit.
    let mut order: Vec<usize> = (0..radius.len()).collect();
    order.sort_by(|&a, &b| radius[b].total_cmp(&radius[a]));
    let mut placed = vec![Vec3::zeros(); radius.len()];
    for (count, &k) in order.iter().enumerate() {
        loop {
            attempts += 1;
            if attempts > max_attempts {
                return Err(PlacementError::Jammed {
                    placed: count,
                    wanted: radius.len(),
                    attempts,
                });
            }
            let x = Vec3::new(
                rng.uniform() * l.x,
                rng.uniform() * l.y,
                rng.uniform() * l.z,
            );
            let c = cell_of(&x);
            let mut ok = true;
            'scan: for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let cc = [(c[0] as i64 + dx), (c[1] as i64 + dy), (c[2] as i64 + dz)];
                        let idx = [0, 1, 2].map(|a| cc[a].rem_euclid(nc[a] as i64) as usize);
                        for &o in &grid[(idx[2] * nc[1] + idx[1]) * nc[0] + idx[0]] {
                            let o = o as usize;
                            let d = domain.min_image(x - placed[o]).norm();
                            if d < radius[k] + radius[o] {
                                ok = false;
                                break 'scan;
                            }
                        }
                    }
                }
            }
            if ok {
                placed[k] = x;
                grid[(c[2] * nc[1] + c[1]) * nc[0] + c[0]].push(k as u32);
                break;
            }
        }
    }
    pos.extend_from_slice(&placed);
    Ok(pos)
}

fn lattice(radius: &[f64], domain: &PeriodicBox, fcc: bool) -> Result<Vec<Vec3>, PlacementError> {
    let n = radius.len();
    let l = domain.lengths();
    let basis: &[[f64; 3]] = if fcc {
        &[
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.5, 0.0, 0.5],
            [0.0, 0.5, 0.5],
        ]
    } else {
        &[[0.0, 0.0, 0.0]]
    };
    let mut m = 1usize;
    while m * m * m * basis.len() < n {
        m += 1;
    }
    let a = l / m as f64;
    let spacing = if fcc { a.min() / 2f64.sqrt() } else { a.min() };
    let d_max = 2.0 * radius.iter().copied().fold(0.0, f64::max);
    let kind = if fcc { "fcc" } else { "simple-cubic" };
    if spacing < d_max {
        return Err(PlacementError::LatticeTooTight {
            kind,
            n,
            spacing,
            d_max,
        });
    }
    let mut pos = Vec::with_capacity(n);
    'fill: for iz in 0..m {
        for iy in 0..m {
            for ix in 0..m {
                for b in basis {
                    if pos.len() == n {
                        break 'fill;
                    }
                    pos.push(Vec3::new(
                        (ix as f64 + b[0] + 0.25) * a.x,
                        (iy as f64 + b[1] + 0.25) * a.y,
                        (iz as f64 + b[2] + 0.25) * a.z,
                    ));
                }
            }
        }
    }
    Ok(pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn min_gap(pos: &[Vec3], r: &[f64], d: &PeriodicBox) -> f64 {
        let mut g = f64::INFINITY;
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                g = g.min(d.min_image(pos[i] - pos[j]).norm() - r[i] - r[j]);
            }
        }
        g
    }

    #[test]
    fn random_placement_reaches_035_without_overlap() {
        let n = 600;
        let r = vec![0.5; n];
        let vol = n as f64 * std::f64::consts::PI / 6.0 / 0.35;
        let d = PeriodicBox::cube(vol.cbrt()).unwrap();
        let pos = place(Placement::Random, &r, &d, &mut Rng::new(1)).unwrap();
        assert_eq!(pos.len(), n);
        assert!(min_gap(&pos, &r, &d) >= 0.0);
    }

    #[test]
    fn fcc_reaches_055() {
        let n = 500;
        let r = vec![0.5; n];
        let vol = n as f64 * std::f64::consts::PI / 6.0 / 0.55;
        let d = PeriodicBox::cube(vol.cbrt()).unwrap();
        let pos = place(Placement::Fcc, &r, &d, &mut Rng::new(1)).unwrap();
        assert!(min_gap(&pos, &r, &d) >= 0.0);
        assert!(place(Placement::Lattice, &r, &d, &mut Rng::new(1)).is_err());
    }
}
