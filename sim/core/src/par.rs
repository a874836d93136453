//! How light passes over the particles (a few flops per particle: kicks, drift, the skin scan)
//! are split across threads, and how the pool's second thread is kept awake through a step.

/// Below this many particles a light pass runs on the calling thread: it takes a few tens of
/// µs, less than sharing it costs on this class of machine (a 2-core VM: the parallel second
/// half-kick of the 19,683-sphere gas took 48 µs against 23 µs alone; with the second thread
/// kept awake ([`KeepAwake`]) and one half per thread in every light pass, the 2-thread dilute
/// step ran at 0.6× the speed of the serial passes, most likely because the serial passes in
/// between (the pair loop's zeroing, the skin scan, the guard) pull each half back across the
/// cores' caches).
const SERIAL_BELOW: usize = 32_768;

/// Below this many listed pairs the pair loop runs on the calling thread (its chunks one after
/// the other): a sparse list (a dilute gas) is a few µs of work.
pub(crate) const SERIAL_PAIRS_BELOW: usize = 8192;

/// Whether a step over `n` particles and `pairs` listed pairs runs any pass in parallel (and so
/// is worth keeping a second thread awake for).
pub(crate) fn parallel_step(n: usize, pairs: usize) -> bool {
    n >= SERIAL_BELOW || pairs >= SERIAL_PAIRS_BELOW
}

/// Smallest piece a light parallel pass over `n` particles is split into (`n` itself, i.e. no
/// split, below [`SERIAL_BELOW`]).
pub(crate) fn light_min_len(n: usize) -> usize {
    if n < SERIAL_BELOW {
        n.max(1)
    } else {
        4096
    }
}

/// Keeps an idle worker of the thread pool awake from the end of one step to the start of the
/// next, so that the step's parallel passes do not wait for a sleeping thread to be woken (on a
/// 2-core VM the 2-thread dense-shear forces stage took 214–228 µs per step with a sleeping
/// worker and 168–192 µs with a kept one). The kept worker yields while it waits, so other
/// processes on its core still run, and it gives up after [`KeepAwake::LIMIT`].
#[derive(Debug, Default)]
pub struct KeepAwake {
    /// Bumped at the start of each step; a waiting worker returns when it changes.
    generation: std::sync::Arc<std::sync::atomic::AtomicU64>,
    waiting: bool,
}

impl KeepAwake {
    /// Longest wait between two steps.
    const LIMIT: std::time::Duration = std::time::Duration::from_millis(2);

    /// A step starts: the waiting worker (if any) returns to the pool and takes its work.
    pub fn starts(&mut self) {
        if self.waiting {
            self.generation
                .fetch_add(1, std::sync::atomic::Ordering::Release);
            self.waiting = false;
        }
    }

    /// A step ended: with more than one thread and a step that runs passes in parallel
    /// (`heavy`), one worker waits for the next step.
    pub fn ended(&mut self, heavy: bool) {
        if !heavy || rayon::current_num_threads() < 2 {
            return;
        }
        use std::sync::atomic::Ordering;
        let g = std::sync::Arc::clone(&self.generation);
        let at = g.load(Ordering::Acquire);
        let spawner = rayon::current_thread_index();
        self.waiting = true;
        rayon::spawn(move || {
            // The stepping thread may pick the job up itself while it waits for a stolen half
            // of a pass; it must not wait for its own next step there.
            if spawner.is_some() && rayon::current_thread_index() == spawner {
                return;
            }
            let t = std::time::Instant::now();
            while g.load(Ordering::Acquire) == at && t.elapsed() < Self::LIMIT {
                std::thread::yield_now();
            }
        });
    }
}

impl Drop for KeepAwake {
    /// A dropped stepper lets its waiting worker go at once.
    fn drop(&mut self) {
        self.starts();
    }
}
