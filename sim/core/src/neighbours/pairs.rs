//! All pairs closer than a radius, for analysis: linked cells at least `r_max` wide, minimum
//! image, each unordered pair (i < j) visited once, folded in parallel into per-chunk
//! accumulators that are merged in index order, so results do not depend on the thread count.

use super::cells::CellGrid;
use crate::domain::PeriodicBox;
use crate::state::Vec3;
use rayon::prelude::*;

/// Folds every pair (i < j) with minimum-image separation |d| < `r_max` (d = x_i − x_j) into an
/// accumulator: `init` makes one per chunk, `visit(acc, i, j, d)` adds a pair, `merge(a, b)`
/// combines chunks in index order. `r_max` must not exceed half the shortest box side.
pub fn fold_pairs_within<A, I, V, M>(
    pos: &[Vec3],
    domain: &PeriodicBox,
    r_max: f64,
    ops: (I, V, M),
) -> A
where
    A: Send,
    I: Fn() -> A + Sync,
    V: Fn(&mut A, usize, usize, Vec3) + Sync,
    M: Fn(A, A) -> A,
{
    let (init, visit, merge) = ops;
    let mut wrapped = pos.to_vec();
    for x in wrapped.iter_mut() {
        domain.wrap(x);
    }
    let grid = CellGrid::build(&wrapped, domain, r_max);
    let r2 = r_max * r_max;
    let chunk = (pos.len() / (8 * rayon::current_num_threads()).max(1)).clamp(64, 4096);
    let parts: Vec<A> = (0..pos.len())
        .collect::<Vec<_>>()
        .par_chunks(chunk)
        .map(|idx| {
            let mut acc = init();
            for &i in idx {
                grid.for_each_near(&pos[i], |j| {
                    let j = j as usize;
                    if j > i {
                        let d = domain.min_image(wrapped[i] - wrapped[j]);
                        if d.norm_squared() < r2 {
                            visit(&mut acc, i, j, d);
                        }
                    }
                });
            }
            acc
        })
        .collect();
    parts.into_iter().reduce(merge).unwrap_or_else(init)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn finds_exactly_the_pairs_of_a_brute_force_search() {
        let domain = PeriodicBox::cube(10.0).unwrap();
        let mut rng = Rng::new(7);
        let pos: Vec<Vec3> = (0..600)
            .map(|_| {
                Vec3::new(
                    rng.uniform() * 10.0,
                    rng.uniform() * 10.0,
                    rng.uniform() * 10.0,
                )
            })
            .collect();
        for r_max in [1.0, 2.6, 4.9] {
            let got = fold_pairs_within(
                &pos,
                &domain,
                r_max,
                (
                    Vec::new,
                    |a: &mut Vec<(usize, usize)>, i, j, _| a.push((i, j)),
                    |mut a, b| {
                        a.extend(b);
                        a
                    },
                ),
            );
            let mut got = got;
            got.sort();
            let mut want = Vec::new();
            for i in 0..pos.len() {
                for j in i + 1..pos.len() {
                    if domain.min_image(pos[i] - pos[j]).norm() < r_max {
                        want.push((i, j));
                    }
                }
            }
            assert_eq!(got, want, "r_max {r_max}");
        }
    }
}
