//! How the step's passes over the particles are split across threads: a [`Team`] that stays
//! with the stepper runs piece k of every pass (kicks, drift, skin scan, list build, pair loop,
//! guard scan) on thread k, and [`pieces`] cuts the arrays the same way for each pass.

mod team;

pub use team::{Team, MAX_PARTS};

/// Below this many particles a light pass of the step (kicks, drift) runs on the calling
/// thread: a few µs of work, about what a round trip through the team costs.
pub(crate) const TEAM_LIGHT_BELOW: usize = 1024;

/// Below this many listed pairs the pair loop runs on the calling thread (its chunks one after
/// the other): a sparse list (a small dilute gas) is a few µs of work.
pub(crate) const TEAM_PAIRS_BELOW: usize = 1024;

/// Data that can be cut at an index into two pieces of the same kind.
pub(crate) trait Cut: Sized {
    /// Elements `..at` and `at..`.
    fn cut(self, at: usize) -> (Self, Self);
}

impl<T> Cut for &mut [T] {
    fn cut(self, at: usize) -> (Self, Self) {
        self.split_at_mut(at.min(self.len()))
    }
}

impl<T> Cut for &[T] {
    fn cut(self, at: usize) -> (Self, Self) {
        self.split_at(at.min(self.len()))
    }
}

impl Cut for std::ops::Range<usize> {
    fn cut(self, at: usize) -> (Self, Self) {
        let mid = (self.start + at).min(self.end);
        (self.start..mid, mid..self.end)
    }
}

/// A slice of `.1` elements per item (a particle's modes, a grid's planes), cut at item
/// boundaries.
pub(crate) struct Blocks<'a, T>(pub &'a mut [T], pub usize);

impl<T> Cut for Blocks<'_, T> {
    fn cut(self, at: usize) -> (Self, Self) {
        let (a, b) = self.0.cut(at * self.1);
        (Blocks(a, self.1), Blocks(b, self.1))
    }
}

/// Runs `f(i, block)` on every block of `len` elements of `data` (block i), the blocks cut into
/// one contiguous run per part of `team` when `parallel` (else all on the calling thread).
pub(crate) fn each_block<T: Send>(
    team: &Team,
    data: &mut [T],
    len: usize,
    parallel: bool,
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    let blocks = data.len() / len;
    let parts = if parallel { team.parts() } else { 1 };
    team.scatter(
        pieces((Blocks(data, len), 0..blocks), blocks, parts),
        |(Blocks(d, _), range)| {
            for (i, b) in range.zip(d.chunks_mut(len)) {
                f(i, b);
            }
        },
        |()| {},
    );
}

macro_rules! cut_tuple {
    ($($t:ident $v:ident $a:ident $b:ident),+) => {
        impl<$($t: Cut),+> Cut for ($($t,)+) {
            fn cut(self, at: usize) -> (Self, Self) {
                let ($($v,)+) = self;
                $(let ($a, $b) = $v.cut(at);)+
                (($($a,)+), ($($b,)+))
            }
        }
    };
}
cut_tuple!(A a a0 a1, B b b0 b1);
cut_tuple!(A a a0 a1, B b b0 b1, C c c0 c1);
cut_tuple!(A a a0 a1, B b b0 b1, C c c0 c1, D d d0 d1);
cut_tuple!(A a a0 a1, B b b0 b1, C c c0 c1, D d d0 d1, E e e0 e1);
cut_tuple!(A a a0 a1, B b b0 b1, C c c0 c1, D d d0 d1, E e e0 e1, F f f0 f1);

/// How many pieces a light pass over `n` particles is cut into for `team`.
pub(crate) fn light_parts(team: &Team, n: usize) -> usize {
    if n < TEAM_LIGHT_BELOW {
        1
    } else {
        team.parts()
    }
}

/// `data` (of `n` elements) cut into `parts` contiguous pieces, piece k holding elements
/// `k n / parts .. (k + 1) n / parts`: the same particles for every pass, so each thread
/// keeps working on the particles it already holds in its cache.
pub(crate) fn pieces<D: Cut>(data: D, n: usize, parts: usize) -> impl Iterator<Item = D> {
    let parts = parts.max(1);
    let mut rest = Some(data);
    let mut at = 0;
    (0..parts).filter_map(move |k| {
        let end = (k + 1) * n / parts;
        let d = rest.take()?;
        if k + 1 == parts {
            return Some(d);
        }
        let (a, b) = d.cut(end - at);
        at = end;
        rest = Some(b);
        Some(a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_cover_the_data_once_in_order() {
        let mut x: Vec<u32> = (0..10).collect();
        let y: Vec<u32> = (100..110).collect();
        let got: Vec<(Vec<u32>, Vec<u32>)> = pieces((&mut x[..], &y[..]), 10, 3)
            .map(|(a, b)| (a.to_vec(), b.to_vec()))
            .collect();
        assert_eq!(got.len(), 3);
        assert_eq!(got[0].0, [0, 1, 2]);
        assert_eq!(got[1].0, [3, 4, 5]);
        assert_eq!(got[2].0, [6, 7, 8, 9]);
        assert_eq!(got[2].1, [106, 107, 108, 109]);
        assert_eq!(pieces(&y[..], 10, 1).count(), 1);
    }
}
