//! A team of threads that stays with one stepper: piece k of every parallel pass of the step
//! runs on thread k, and an idle member waits spinning for the next pass instead of sleeping.
//!
//! Why not rayon's pool for the step: its work stealing hands a half to whichever thread is
//! free, and an idle worker falls asleep within a few µs, so a pass of a few tens of µs paid
//! a wake-up, and any pass left serial (the force zeroing of a sparse list, the skin scan)
//! pulled the other thread's particles across to the first core's cache. On this 2-core
//! machine the 19,683-sphere dilute gas ran at 1.3e8 particle-steps/s on one thread and on
//! two; with every pass cut the same way across a team, 2.3e8 on two.

use std::cell::UnsafeCell;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Most threads a team holds (the caller and `MAX_PARTS - 1` members).
pub const MAX_PARTS: usize = 16;

/// A job as the members see it: the borrow is erased, and [`Team::run`] does not return
/// before every piece of it is done.
type Job = &'static (dyn Fn(usize) + Sync);

struct Shared {
    /// Written by the caller before it bumps `generation`, read by members after they see
    /// the bump, cleared after they all report.
    job: UnsafeCell<Option<Job>>,
    /// Bumped once per job (and once to stop).
    generation: AtomicU64,
    /// Whether piece k of the current job was taken (by member k, or by the caller when the
    /// member was late).
    claimed: [AtomicBool; MAX_PARTS],
    /// Pieces of the current job done.
    finished: AtomicUsize,
    panicked: AtomicBool,
    stop: AtomicBool,
    /// Members asleep on `wake` (after [`Team::SPIN`] without a job).
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

// SAFETY: `job` is written only by the caller while no member reads it: every piece of the
// previous job is taken and done, and a member reads it only after taking a piece.
unsafe impl Sync for Shared {}

/// The caller's thread and `parts - 1` members.
pub struct Team {
    parts: usize,
    /// The size asked for (more than `parts` when the system refused a member).
    requested: usize,
    shared: Arc<Shared>,
    members: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Team").field("parts", &self.parts).finish()
    }
}

impl Default for Team {
    /// The caller alone.
    fn default() -> Self {
        Self::new(1)
    }
}

impl Team {
    /// How long a member spins for its next job before it sleeps: longer than the gaps
    /// between the passes of a step, short enough that a paused run gives its core back.
    const SPIN: Duration = Duration::from_millis(1);

    /// Polls before a waiting thread starts yielding its core (a few µs): on a busy machine
    /// the thread it waits for may need that core.
    const PURE_SPINS: u32 = 256;

    /// Polls before a waiting member starts yielding.
    const MEMBER_SPINS: u32 = 1 << 10;

    /// A team of `parts` threads (1..=[`MAX_PARTS`]; the calling thread is part 0).
    pub fn new(parts: usize) -> Self {
        let parts = parts.clamp(1, MAX_PARTS);
        let shared = Arc::new(Shared {
            job: UnsafeCell::new(None),
            generation: AtomicU64::new(0),
            claimed: std::array::from_fn(|_| AtomicBool::new(true)),
            finished: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let members = (1..parts)
            .filter_map(|part| {
                let s = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("grains-team-{part}"))
                    .spawn(move || member(&s, part))
                    .ok()
            })
            .collect::<Vec<_>>();
        // A member the system refused to start shrinks the team, never the work.
        Self {
            parts: members.len() + 1,
            requested: parts,
            shared,
            members,
        }
    }

    /// Threads in the team.
    pub fn parts(&self) -> usize {
        self.parts
    }

    /// The size the team was made for (its threads, unless the system refused some).
    pub fn requested(&self) -> usize {
        self.requested
    }

    /// Runs `f(k)` for every part k and returns when all are done; a panic in any part is
    /// raised here. Part 0 runs on the calling thread, part k on member k, unless member k has
    /// not taken it by the time the caller is done with its own: then the caller runs it too,
    /// so a team on an oversubscribed machine is never slower than one thread by much.
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        if self.parts == 1 {
            f(0);
            return;
        }
        let s = &*self.shared;
        // SAFETY: the borrow outlives the job: this function waits below until every piece
        // is done (also when one panics), and a member calls the job only after it took a
        // piece, which cannot happen once all are taken.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        // SAFETY: no member reads the job now: every piece of the last one is taken and done.
        unsafe { *s.job.get() = Some(job) };
        s.finished.store(0, Ordering::Relaxed);
        for c in &s.claimed[..self.parts] {
            c.store(false, Ordering::Release);
        }
        s.generation.fetch_add(1, Ordering::SeqCst);
        if s.sleepers.load(Ordering::SeqCst) > 0 {
            let _held = lock(&s.lock);
            s.wake.notify_all();
        }
        let mut mine = Ok(());
        for k in 0..self.parts {
            if !s.claimed[k].swap(true, Ordering::AcqRel) {
                if let Err(e) = catch_unwind(AssertUnwindSafe(|| f(k))) {
                    mine = Err(e);
                }
                s.finished.fetch_add(1, Ordering::AcqRel);
            }
        }
        let mut spins = 0u32;
        while s.finished.load(Ordering::Acquire) < self.parts {
            spins = spins.saturating_add(1);
            if spins < Self::PURE_SPINS {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        if let Err(e) = mine {
            resume_unwind(e);
        }
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a thread of the step's team panicked");
        }
    }

    /// Runs `f` on each of `pieces` (at most [`Team::parts`] of them; piece k on part k) and
    /// hands the results to `merge` in piece order.
    pub fn scatter<D: Send, R: Send>(
        &self,
        pieces: impl IntoIterator<Item = D>,
        f: impl Fn(D) -> R + Sync,
        mut merge: impl FnMut(R),
    ) {
        let slots: [Mutex<Option<D>>; MAX_PARTS] = std::array::from_fn(|_| Mutex::new(None));
        let out: [Mutex<Option<R>>; MAX_PARTS] = std::array::from_fn(|_| Mutex::new(None));
        let mut count = 0;
        for (slot, piece) in slots.iter().zip(pieces).take(self.parts) {
            *lock(slot) = Some(piece);
            count += 1;
        }
        if count == 1 {
            if let Some(d) = lock(&slots[0]).take() {
                merge(f(d));
            }
            return;
        }
        self.run(&|k| {
            if let Some(d) = slots.get(k).and_then(|s| lock(s).take()) {
                let r = f(d);
                *lock(&out[k]) = Some(r);
            }
        });
        for r in out.iter().take(count).filter_map(|o| lock(o).take()) {
            merge(r);
        }
    }
}

/// A slot is only ever held by one thread at a time; a poisoned one still holds its value.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.stop.store(true, Ordering::SeqCst);
        s.generation.fetch_add(1, Ordering::SeqCst);
        {
            let _held = lock(&s.lock);
            s.wake.notify_all();
        }
        for m in self.members.drain(..) {
            let _ = m.join();
        }
    }
}

/// A member's life: wait for a job, take its piece unless the caller already did, report.
fn member(s: &Shared, part: usize) {
    let mut seen = 0u64;
    loop {
        seen = wait_for_job(s, seen);
        if s.stop.load(Ordering::Acquire) {
            return;
        }
        if s.claimed[part].swap(true, Ordering::AcqRel) {
            continue;
        }
        // SAFETY: a piece was free, so the caller is inside `run` with the job set (the job
        // is written before the pieces are released) and waits for this piece.
        let job = unsafe { *s.job.get() };
        if let Some(job) = job {
            if catch_unwind(AssertUnwindSafe(|| job(part))).is_err() {
                s.panicked.store(true, Ordering::Release);
            }
        }
        s.finished.fetch_add(1, Ordering::AcqRel);
    }
}

/// Spins, then yields, then sleeps until the generation moves past `seen`; returns the new one.
fn wait_for_job(s: &Shared, seen: u64) -> u64 {
    let start = Instant::now();
    let mut spins = 0u32;
    loop {
        let g = s.generation.load(Ordering::Acquire);
        if g != seen {
            return g;
        }
        spins = spins.saturating_add(1);
        if spins < Team::MEMBER_SPINS {
            std::hint::spin_loop();
            continue;
        }
        // The core is offered to whatever else wants it (another stepper's team, another
        // process); a yield with nothing else to run returns within a µs.
        if start.elapsed() > Team::SPIN {
            break;
        }
        std::thread::yield_now();
    }
    let mut held = lock(&s.lock);
    s.sleepers.fetch_add(1, Ordering::SeqCst);
    let g = loop {
        let g = s.generation.load(Ordering::SeqCst);
        if g != seen {
            break g;
        }
        held = s.wake.wait(held).unwrap_or_else(|e| e.into_inner());
    };
    s.sleepers.fetch_sub(1, Ordering::SeqCst);
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_part_runs_once_per_job_on_the_caller_or_its_member() {
        let team = Team::new(3);
        assert_eq!(team.parts(), 3);
        let me = std::thread::current().id();
        let mut by_member = 0;
        for _ in 0..50 {
            let hits: [AtomicUsize; 3] = Default::default();
            let ids: [Mutex<Option<std::thread::ThreadId>>; 3] = Default::default();
            team.run(&|k| {
                // The caller's own piece takes long enough for the members to take theirs.
                if k == 0 {
                    std::thread::sleep(Duration::from_millis(2));
                }
                hits[k].fetch_add(1, Ordering::Relaxed);
                *lock(&ids[k]) = Some(std::thread::current().id());
            });
            assert!(hits.iter().all(|h| h.load(Ordering::Relaxed) == 1));
            let ids: Vec<_> = ids.iter().map(|i| lock(i).unwrap()).collect();
            assert_eq!(ids[0], me);
            // A late member leaves its piece to the caller, never to another member.
            assert!(ids[1] != ids[2] || ids[1] == me);
            by_member += ids.iter().filter(|&&i| i != me).count();
        }
        // A busy test machine may starve the members, so this only asks that they took part.
        assert!(by_member > 0, "the members never took a piece");
    }

    #[test]
    fn a_member_woken_from_sleep_takes_its_part() {
        let team = Team::new(2);
        let sum = AtomicUsize::new(0);
        team.run(&|k| {
            sum.fetch_add(k + 1, Ordering::Relaxed);
        });
        std::thread::sleep(Team::SPIN * 3);
        team.run(&|k| {
            sum.fetch_add(k + 1, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 6);
    }

    #[test]
    fn scatter_merges_in_piece_order() {
        let team = Team::new(2);
        let mut v: Vec<u64> = (0..1000).collect();
        let (a, b) = v.split_at_mut(400);
        let mut got = Vec::new();
        team.scatter(
            [a, b],
            |s: &mut [u64]| {
                s.iter_mut().for_each(|x| *x *= 2);
                s.len()
            },
            |n| got.push(n),
        );
        assert_eq!(got, [400, 600]);
        assert!(v.iter().enumerate().all(|(i, &x)| x == 2 * i as u64));
    }

    #[test]
    fn a_panicking_member_is_reported_to_the_caller_and_the_team_goes_on() {
        let team = Team::new(2);
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|k| {
                if k == 1 {
                    panic!("part 1 fails");
                }
            })
        }));
        assert!(r.is_err());
        let sum = AtomicUsize::new(0);
        team.run(&|k| {
            sum.fetch_add(k + 1, Ordering::Relaxed);
        });
        assert_eq!(sum.load(Ordering::Relaxed), 3);
    }
}
