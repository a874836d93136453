//! Touching pairs of a frame, for colouring (coordination, cluster id) and for drawing contacts.
//! Geometry only (overlap of the published positions and radii, with the box's images at the
//! frame time); forces stay with the step.

use grains_core::domain::PeriodicBox;
use grains_core::neighbours::fold_pairs_within;
use grains_core::Vec3;

/// The touching pairs (i < j, |x_i − x_j| < r_i + r_j) with their separation x_i − x_j.
pub fn touching(pos: &[Vec3], radius: &[f64], domain: &PeriodicBox) -> Vec<(usize, usize, Vec3)> {
    let r_max = 2.0 * radius.iter().copied().fold(0.0, f64::max);
    let half = 0.5 * domain.lengths().min();
    if pos.is_empty() || r_max <= 0.0 || r_max > half {
        return Vec::new();
    }
    let mut pairs = fold_pairs_within(
        pos,
        domain,
        r_max,
        (
            Vec::new,
            |acc: &mut Vec<(usize, usize, Vec3)>, i, j, d: Vec3| {
                if d.norm() < radius[i] + radius[j] {
                    acc.push((i, j, d));
                }
            },
            |mut a, b| {
                a.extend(b);
                a
            },
        ),
    );
    pairs.sort_by_key(|p| (p.0, p.1));
    pairs
}

/// Touching neighbours of each particle.
pub fn coordination(n: usize, pairs: &[(usize, usize, Vec3)]) -> Vec<u32> {
    let mut z = vec![0u32; n];
    for &(i, j, _) in pairs {
        z[i] += 1;
        z[j] += 1;
    }
    z
}

/// Cluster id of each particle: connected components of the touching pairs, numbered by
/// decreasing size (0 = largest; ties by smallest member), so the colours are stable while
/// clusters keep their rank.
pub fn cluster_ids(n: usize, pairs: &[(usize, usize, Vec3)]) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for &(i, j, _) in pairs {
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    }
    let roots: Vec<usize> = (0..n).map(|i| root(&mut parent, i)).collect();
    let mut size = vec![0usize; n];
    for &r in &roots {
        size[r] += 1;
    }
    let mut order: Vec<usize> = (0..n).filter(|&i| roots[i] == i).collect();
    order.sort_by_key(|&r| (std::cmp::Reverse(size[r]), r));
    let mut rank = vec![0usize; n];
    for (k, &r) in order.iter().enumerate() {
        rank[r] = k;
    }
    roots.iter().map(|&r| rank[r]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_across_the_boundary_is_one_cluster() {
        let domain = PeriodicBox::cube(10.0).unwrap();
        // 0-1 touch across x = 0, 1-2 touch, 3 alone, 4-5 a dimer.
        let pos = vec![
            Vec3::new(0.2, 5.0, 5.0),
            Vec3::new(9.5, 5.0, 5.0),
            Vec3::new(8.6, 5.0, 5.0),
            Vec3::new(3.0, 3.0, 3.0),
            Vec3::new(6.0, 1.0, 1.0),
            Vec3::new(6.0, 1.9, 1.0),
        ];
        let r = vec![0.5; 6];
        let pairs = touching(&pos, &r, &domain);
        let ij: Vec<(usize, usize)> = pairs.iter().map(|p| (p.0, p.1)).collect();
        assert_eq!(ij, vec![(0, 1), (1, 2), (4, 5)]);
        assert_eq!(coordination(6, &pairs), vec![1, 2, 1, 0, 1, 1]);
        assert_eq!(cluster_ids(6, &pairs), vec![0, 0, 0, 2, 1, 1]);
    }
}
