//! A team of helper threads that share one operator's work within a step.
//!
//! A step of a large network is a few hundred microseconds; its LIF
//! populations are a few tens each. A thread pool that puts idle threads to
//! sleep (rayon) spends about as long waking one as its half of such a
//! population saves. Here each helper spins for [`SPIN`] after its last job
//! before it sleeps, so in a run it is awake when the next job comes. The
//! caller works on the job too and takes the parts of a helper that has not
//! started, so a busy machine (no core free for a helper) costs a few atomic
//! operations, not a wait; a process forked from one with helpers (which
//! has none) runs everything on the caller's thread.
//!
//! [`Team::for_each`] is a scoped fork-join: it returns only when every part
//! is done, so the parts may borrow from the caller's stack. That is the
//! crate's `unsafe` that matters (the other is a `madvise` hint on probe
//! memory, in `mod.rs`): a part and the closure go to a helper as raw
//! pointers, valid because `for_each` waits for the helper to finish with
//! them (also when a part panics).

use std::any::Any;
use std::cell::UnsafeCell;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering::Relaxed, Ordering::SeqCst};
use std::thread::{self, JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How long a helper spins for the next job before it sleeps: longer than
/// the gap between two large populations of a step, shorter than anything
/// a user would notice as a busy core after a run.
const SPIN: Duration = Duration::from_millis(2);

/// A slot's states.
const IDLE: u8 = 0;
const POSTED: u8 = 1;
const CLAIMED: u8 = 2;
const DONE: u8 = 3;

/// A helper's job: a type-erased [`Items::take_all`].
#[derive(Clone, Copy)]
struct Job {
    work: *const (),
    /// The helper's thread number in the job (the caller is 0).
    me: usize,
    call: unsafe fn(*const (), usize),
}

/// The items of one [`Team::for_each`], dealt out as one home range a
/// thread: each takes its own items from the front, then the others' from
/// the back until none is left. A thread mostly gets the same items step
/// after step (they stay in its cache), and a slower one fewer. Each index
/// is taken once (a compare-and-swap of its range's `front, back`), so each
/// item is lent to one thread.
struct Items<'a, C, F> {
    base: *mut C,
    /// Per thread: the front (high 32 bits) and back (low 32 bits) of the
    /// range not yet taken.
    ranges: Vec<AtomicU64>,
    f: &'a F,
}

impl<'a, C, F: Fn(&mut C)> Items<'a, C, F> {
    fn new(items: &mut [C], threads: usize, f: &'a F) -> Self {
        let n = items.len() as u64;
        let t = threads as u64;
        let ranges = (0..t)
            .map(|k| AtomicU64::new((n * k / t) << 32 | (n * (k + 1) / t)))
            .collect();
        Items {
            base: items.as_mut_ptr(),
            ranges,
            f,
        }
    }

    /// The next index of range `k`, from its front or its back.
    fn take(&self, k: usize, front: bool) -> Option<usize> {
        let r = &self.ranges[k];
        let mut cur = r.load(Relaxed);
        loop {
            let (lo, hi) = (cur >> 32, cur & 0xffff_ffff);
            if lo >= hi {
                return None;
            }
            let (next, i) = if front {
                ((lo + 1) << 32 | hi, lo)
            } else {
                (lo << 32 | (hi - 1), hi - 1)
            };
            match r.compare_exchange_weak(cur, next, Relaxed, Relaxed) {
                Ok(_) => return Some(i as usize),
                Err(now) => cur = now,
            }
        }
    }

    /// Runs `f` on items as thread `me` until none is left.
    ///
    /// # Safety
    /// `base` must point to the items the ranges cover, which no one else
    /// uses meanwhile.
    unsafe fn take_all(&self, me: usize) {
        let t = self.ranges.len();
        let order = std::iter::once((me, true)).chain((1..t).map(|d| ((me + d) % t, false)));
        for (k, front) in order {
            while let Some(i) = self.take(k, front) {
                // SAFETY: `i` is in range, and no other thread takes `i`.
                (self.f)(unsafe { &mut *self.base.add(i) });
            }
        }
    }
}

/// # Safety
/// `work` must point to an `Items<C, F>` that outlives the call.
unsafe fn take_items<C, F: Fn(&mut C)>(work: *const (), me: usize) {
    // SAFETY: the caller's contract.
    unsafe { (*(work as *const Items<'_, C, F>)).take_all(me) }
}

/// What a helper and the caller share: one job at a time.
struct Slot {
    state: AtomicU8,
    /// Written by the caller while the state is IDLE, read by whoever moves
    /// it from POSTED to CLAIMED.
    job: UnsafeCell<Option<Job>>,
    /// The payload of a part that panicked on the helper.
    panic: UnsafeCell<Option<Box<dyn Any + Send>>>,
    sleeping: AtomicBool,
    quit: AtomicBool,
}

// SAFETY: `job` and `panic` are only touched by the side that the state
// hands them to (caller while IDLE or DONE, the claimer while CLAIMED), and
// every hand-over is a SeqCst store or swap on `state`.
unsafe impl Sync for Slot {}
unsafe impl Send for Slot {}

struct Helper {
    slot: Arc<Slot>,
    thread: Thread,
    handle: Option<JoinHandle<()>>,
}

fn helper_loop(slot: &Slot) {
    let mut last = Instant::now();
    let mut spins = 0u32;
    loop {
        if slot.quit.load(SeqCst) {
            return;
        }
        if slot.state.load(SeqCst) == POSTED
            && slot
                .state
                .compare_exchange(POSTED, CLAIMED, SeqCst, SeqCst)
                .is_ok()
        {
            // SAFETY: CLAIMED gives this thread the job until DONE.
            let job = unsafe { (*slot.job.get()).take() };
            if let Some(job) = job {
                // SAFETY: `for_each` keeps the closure and the item alive
                // and unused until this slot is DONE.
                let r = catch_unwind(AssertUnwindSafe(|| unsafe { (job.call)(job.work, job.me) }));
                if let Err(p) = r {
                    // SAFETY: still CLAIMED.
                    unsafe { *slot.panic.get() = Some(p) };
                }
            }
            slot.state.store(DONE, SeqCst);
            last = Instant::now();
            spins = 0;
            continue;
        }
        spins = spins.wrapping_add(1);
        if !spins.is_multiple_of(64) || last.elapsed() < SPIN {
            std::hint::spin_loop();
            continue;
        }
        // Sleep until the caller posts or quits; it reads `sleeping` after
        // its own store, so one of the two sees the other (both SeqCst).
        slot.sleeping.store(true, SeqCst);
        if slot.state.load(SeqCst) != POSTED && !slot.quit.load(SeqCst) {
            thread::park();
        }
        slot.sleeping.store(false, SeqCst);
        last = Instant::now();
    }
}

/// Up to `threads - 1` helpers, started on first use.
pub(super) struct Team {
    threads: usize,
    helpers: Vec<Helper>,
    /// The process that started the helpers (a forked child has none).
    pid: u32,
}

impl Team {
    /// A team that runs a job on `threads` threads at most (the caller's
    /// and `threads - 1` helpers); 1 runs everything on the caller's.
    pub(super) fn new(threads: usize) -> Self {
        Team {
            threads: threads.max(1),
            helpers: Vec::new(),
            pid: std::process::id(),
        }
    }

    pub(super) fn threads(&self) -> usize {
        self.threads
    }

    /// Starts helpers until there are `n` (fewer if the system refuses a
    /// thread: the parts then run on the caller's).
    fn grow(&mut self, n: usize) {
        while self.helpers.len() < n {
            let slot = Arc::new(Slot {
                state: AtomicU8::new(IDLE),
                job: UnsafeCell::new(None),
                panic: UnsafeCell::new(None),
                sleeping: AtomicBool::new(false),
                quit: AtomicBool::new(false),
            });
            let theirs = Arc::clone(&slot);
            let spawned = thread::Builder::new()
                .name(format!("snn-helper-{}", self.helpers.len() + 1))
                .spawn(move || helper_loop(&theirs));
            let Ok(handle) = spawned else {
                // No more threads: run on those there are from now on.
                self.threads = self.helpers.len() + 1;
                return;
            };
            self.helpers.push(Helper {
                slot,
                thread: handle.thread().clone(),
                handle: Some(handle),
            });
        }
    }

    /// `f(item)` for every item, on the caller's thread and on up to
    /// `threads - 1` helpers (dealt out as [`Items`] says). Returns when all are
    /// done; a panic in any item is resumed here after every item has
    /// finished or been given up.
    pub(super) fn for_each<C: Send, F: Fn(&mut C) + Sync>(&mut self, items: &mut [C], f: &F) {
        let n = items.len();
        // One thread, or more items than a range's 32 bits count: no helper.
        if self.threads == 1 || n > u32::MAX as usize {
            items.iter_mut().for_each(f);
            return;
        }
        self.grow((n - 1).min(self.threads - 1));
        let helpers = &self.helpers[..(n - 1).min(self.helpers.len())];
        let work = Items::new(items, helpers.len() + 1, f);
        for (k, h) in helpers.iter().enumerate() {
            let job = Job {
                work: &work as *const Items<C, F> as *const (),
                me: k + 1,
                call: take_items::<C, F>,
            };
            // SAFETY: the slot is IDLE (every `for_each` leaves its slots
            // so), so no one else touches `job`.
            unsafe { *h.slot.job.get() = Some(job) };
            h.slot.state.store(POSTED, SeqCst);
            if h.slot.sleeping.load(SeqCst) {
                h.thread.unpark();
            }
        }
        // SAFETY: `work` outlives every helper's use of it (waited for below).
        let mine = catch_unwind(AssertUnwindSafe(|| unsafe { work.take_all(0) }));
        let mut panic = mine.err();
        // Payloads past the first are dropped after every helper is done
        // (a payload's drop may panic, and nothing may unwind before then).
        let mut spare = Vec::new();
        for h in helpers {
            let slot = &h.slot;
            if slot
                .state
                .compare_exchange(POSTED, IDLE, SeqCst, SeqCst)
                .is_ok()
            {
                // Not started (the caller took its items): nothing to wait for.
                // SAFETY: back to IDLE, the job is the caller's again.
                unsafe { *slot.job.get() = None };
                continue;
            }
            let mut waits = 0u32;
            while slot.state.load(SeqCst) != DONE {
                waits = waits.wrapping_add(1);
                if waits < 1 << 14 {
                    std::hint::spin_loop();
                } else {
                    thread::yield_now();
                }
            }
            // SAFETY: DONE hands the slot back to the caller.
            if let Some(p) = unsafe { (*slot.panic.get()).take() } {
                match panic {
                    None => panic = Some(p),
                    Some(_) => spare.push(p),
                }
            }
            slot.state.store(IDLE, SeqCst);
        }
        drop(spare);
        if let Some(p) = panic {
            resume_unwind(p);
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        for h in &self.helpers {
            h.slot.quit.store(true, SeqCst);
            h.thread.unpark();
        }
        // In a forked child the helpers do not exist: nothing to join.
        if std::process::id() != self.pid {
            return;
        }
        for h in &mut self.helpers {
            if let Some(handle) = h.handle.take() {
                let _ = handle.join();
            }
        }
    }
}

/// A clone has the same number of threads and starts its own helpers.
impl Clone for Team {
    fn clone(&self) -> Self {
        Team::new(self.threads)
    }
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Team")
            .field("threads", &self.threads)
            .field("helpers", &self.helpers.len())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn a_helper_runs_a_part_while_the_caller_runs_its_own() {
        // The caller's part waits for the other part to start: only a
        // helper can start it (the caller takes back parts after its own).
        assert!(in_parallel(&mut Team::new(2)));
    }

    #[test]
    fn every_item_runs_once_with_more_items_than_threads() {
        for threads in [1, 2, 3] {
            let mut team = Team::new(threads);
            let calls = AtomicUsize::new(0);
            for _ in 0..200 {
                let mut items = [0u32; 7];
                team.for_each(&mut items, &|x: &mut u32| {
                    *x += 1;
                    calls.fetch_add(1, SeqCst);
                });
                assert_eq!(items, [1; 7]);
            }
            assert_eq!(calls.load(SeqCst), 1400);
            assert_eq!(team.helpers.len(), threads - 1);
        }
    }

    #[test]
    fn a_panic_on_a_helper_reaches_the_caller_and_the_team_goes_on() {
        let mut team = Team::new(2);
        for bad in [0usize, 1] {
            let r = catch_unwind(AssertUnwindSafe(|| {
                let mut items = [0usize, 1];
                team.for_each(&mut items, &|i: &mut usize| {
                    assert!(*i != bad, "part {bad} fails");
                });
            }));
            let msg = r.expect_err("the panic is resumed");
            assert_eq!(
                msg.downcast_ref::<String>().unwrap(),
                &format!("part {bad} fails")
            );
        }
        let mut items = [1u8, 2];
        team.for_each(&mut items, &|x: &mut u8| *x *= 3);
        assert_eq!(items, [3, 6]);
    }

    /// Runs parts 0 and 1 on a team of 2; whether part 1 started while
    /// part 0 ran (so on the helper).
    fn in_parallel(team: &mut Team) -> bool {
        let (started, saw) = (AtomicBool::new(false), AtomicBool::new(false));
        let mut items = [0usize, 1];
        team.for_each(&mut items, &|i: &mut usize| {
            if *i == 1 {
                started.store(true, SeqCst);
            } else {
                let t0 = Instant::now();
                while !started.load(SeqCst) && t0.elapsed() < Duration::from_secs(20) {
                    thread::yield_now();
                }
                saw.store(started.load(SeqCst), SeqCst);
            }
        });
        saw.load(SeqCst)
    }

    #[test]
    fn a_sleeping_helper_is_woken() {
        let mut team = Team::new(2);
        assert!(in_parallel(&mut team));
        // Past the spin the helper sleeps; the next job unparks it.
        let t0 = Instant::now();
        while !team.helpers[0].slot.sleeping.load(SeqCst) {
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "the helper never sleeps"
            );
            thread::sleep(SPIN);
        }
        assert!(in_parallel(&mut team));
    }
}
