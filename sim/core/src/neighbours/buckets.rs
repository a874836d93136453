//! Counting sort of indices by bucket into kept buffers: the cells of a binning, and the
//! transposed index of the list.

/// Sorts the indices `0..n` by their bucket `key(i)` (each below `buckets`), stably:
/// afterwards `members` holds them bucket by bucket, each bucket's ascending, and bucket b is
/// `members[start[b]..start[b + 1]]`. Both buffers are kept (no allocation once sized). The
/// key is asked twice per index rather than kept: a cell grid computes its particles' cells
/// from their positions, and holds no array of them (4 bytes a particle).
pub(crate) fn sort_into_buckets(
    n: usize,
    key: impl Fn(usize) -> u32,
    buckets: usize,
    start: &mut Vec<u32>,
    members: &mut Vec<u32>,
) {
    // start[b + 1] first counts bucket b, then is its end; the members are placed from the
    // back, which keeps each bucket ascending and leaves start[b + 1] at the bucket's start.
    start.clear();
    start.resize(buckets + 1, 0);
    for i in 0..n {
        start[key(i) as usize + 1] += 1;
    }
    for b in 0..buckets {
        start[b + 1] += start[b];
    }
    members.clear();
    members.resize(n, 0);
    for i in (0..n).rev() {
        let end = &mut start[key(i) as usize + 1];
        *end -= 1;
        members[*end as usize] = i as u32;
    }
    start.copy_within(1..=buckets, 0);
    start[buckets] = n as u32;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_hold_their_indices_ascending() {
        let (mut start, mut members) = (Vec::new(), Vec::new());
        let keys = [2, 0, 2, 1, 0];
        sort_into_buckets(keys.len(), |i| keys[i], 4, &mut start, &mut members);
        assert_eq!(start, [0, 2, 3, 5, 5]);
        assert_eq!(members, [1, 4, 3, 0, 2]);
        sort_into_buckets(0, |_| 0, 0, &mut start, &mut members);
        assert_eq!(
            (start.as_slice(), members.as_slice()),
            (&[0u32][..], &[][..])
        );
    }
}
