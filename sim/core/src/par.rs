//! How light passes over the particles (a few flops per particle: kicks, drift, the skin scan)
//! are split across threads.

/// Below this many particles a light pass runs on the calling thread: it takes a few tens of
/// µs, about what waking a second thread costs on this class of machine (a 2-core VM: the
/// parallel second half-kick of the 19,683-sphere gas took 48 µs against 23 µs alone).
const SERIAL_BELOW: usize = 32_768;

/// Smallest piece a light parallel pass over `n` particles is split into (`n` itself, i.e. no
/// split, below [`SERIAL_BELOW`]).
pub(crate) fn light_min_len(n: usize) -> usize {
    if n < SERIAL_BELOW {
        n.max(1)
    } else {
        4096
    }
}
