//! `Pair`: fork-join over exactly two threads, with a helper thread that spin-waits for work.
//!
//! Why not `rayon::join`: a DVN training step takes tens of microseconds, and between two steps
//! rayon's idle worker goes to sleep on a futex, so every join pays a wake-up (on the
//! 400-episode `small` DVN run that doubled the wall time, most of it system time; docs/speed.md
//! has the figures). The helper spins for a while (`SPIN`) and then parks, so it
//! burns no CPU once training is over or paused.
//!
//! Soundness: the job is a pointer to a closure on the owner's stack. [`Pair::join`] takes
//! `&mut self`, so only one job is ever posted at a time, and it waits (even when unwinding)
//! until the helper has finished with the pointer.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

const IDLE: u8 = 0;
const POSTED: u8 = 1;
const DONE: u8 = 2;
const QUIT: u8 = 3;

/// How long the helper spins for new work before it parks.
const SPIN: Duration = Duration::from_millis(2);

/// Spin-loop iterations the owner waits for the helper before it starts yielding its core.
const SPIN_BEFORE_YIELD: u32 = 1 << 12;

type Job = *mut (dyn FnMut() + Send);

struct Shared {
    state: AtomicU8,
    parked: AtomicBool,
    panicked: AtomicBool,
    job: UnsafeCell<Option<Job>>,
}

// SAFETY: `job` is written only by the owner — the one holder of `&mut Pair` — while the state
// is IDLE or DONE, and read only by the helper while it is POSTED; the state's
// release/acquire transitions order those accesses, so the cell is never touched by both
// threads at once.
unsafe impl Sync for Shared {}
// SAFETY: the raw job pointer is only dereferenced under the protocol above.
unsafe impl Send for Shared {}

/// A helper thread for two-way fork-join. See the module doc.
pub struct Pair {
    shared: Arc<Shared>,
    helper: Option<JoinHandle<()>>,
}

impl Pair {
    /// A pair, or `None` (then the caller runs both halves itself) when the machine offers a
    /// single core, when the process was given one thread (`RAYON_NUM_THREADS=1`: a driver
    /// runs one run a core, and a spinning helper would take another run's core), or when
    /// called on a rayon worker thread: there the pool's other workers are meant to fill the
    /// cores (several seeds trained at once), and a spinning helper would only steal their
    /// time slices (docs/speed.md has the figures).
    pub fn new() -> Option<Self> {
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        if cores < 2 || rayon::current_num_threads() < 2 || rayon::current_thread_index().is_some()
        {
            return None;
        }
        let shared = Arc::new(Shared {
            state: AtomicU8::new(IDLE),
            parked: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            job: UnsafeCell::new(None),
        });
        let s = shared.clone();
        let helper = std::thread::Builder::new()
            .name("pongsearch-pair".into())
            .spawn(move || helper_loop(&s))
            .ok()?;
        Some(Pair {
            shared,
            helper: Some(helper),
        })
    }

    /// Runs `a` on the helper and `b` here; returns both results once both are done.
    pub fn join<RA: Send, RB>(
        &mut self,
        a: impl FnOnce() -> RA + Send,
        b: impl FnOnce() -> RB,
    ) -> (RA, RB) {
        let mut a = Some(a);
        let mut ra: Option<RA> = None;
        let mut job = || {
            if let Some(f) = a.take() {
                ra = Some(f());
            }
        };
        let job_ref: &mut (dyn FnMut() + Send) = &mut job;
        // SAFETY: the pointer is used by the helper only until it stores DONE, and `Wait`
        // below does not let this frame end (even by unwinding) before that.
        let ptr: Job = unsafe { std::mem::transmute::<&mut (dyn FnMut() + Send), Job>(job_ref) };
        // SAFETY: the state is IDLE (the last join reset it), so the helper does not read
        // `job` now, and `&mut self` rules out another owner-side writer.
        unsafe { *self.shared.job.get() = Some(ptr) };
        self.shared.state.store(POSTED, Ordering::SeqCst);
        if self.shared.parked.load(Ordering::SeqCst) {
            if let Some(h) = &self.helper {
                h.thread().unpark();
            }
        }
        struct Wait<'a>(&'a Shared);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                // Spin (the helper's half is ~25 µs), then yield: when more threads than
                // cores compete, the helper may be descheduled and spinning would only steal
                // its core.
                let mut spins = 0u32;
                while self.0.state.load(Ordering::Acquire) != DONE {
                    if spins < SPIN_BEFORE_YIELD {
                        spins += 1;
                        std::hint::spin_loop();
                    } else {
                        std::thread::yield_now();
                    }
                }
                // SAFETY: DONE means the helper has stopped using `job`.
                unsafe { *self.0.job.get() = None };
                self.0.state.store(IDLE, Ordering::Release);
            }
        }
        let wait = Wait(&self.shared);
        let rb = b();
        drop(wait);
        if self.shared.panicked.swap(false, Ordering::SeqCst) {
            panic!("a job of the helper thread panicked");
        }
        let _ = &mut job; // `job` (and its borrow of `ra`) ends here.
        (ra.expect("the helper ran the job"), rb)
    }
}

fn helper_loop(s: &Shared) {
    loop {
        let since = Instant::now();
        loop {
            match s.state.load(Ordering::Acquire) {
                POSTED | QUIT => break,
                _ => {}
            }
            if since.elapsed() > SPIN {
                s.parked.store(true, Ordering::SeqCst);
                if !matches!(s.state.load(Ordering::SeqCst), POSTED | QUIT) {
                    std::thread::park();
                }
                s.parked.store(false, Ordering::SeqCst);
            } else if since.elapsed() > SPIN / 16 {
                // Between gradient steps the owner acts (~5–50 µs); longer gaps yield the core.
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
        if s.state.load(Ordering::Acquire) == QUIT {
            return;
        }
        // SAFETY: POSTED means the owner stored a live job and waits for DONE before it touches
        // `job` again or lets the closure's frame end.
        let Some(job) = (unsafe { *s.job.get() }) else {
            s.state.store(DONE, Ordering::Release);
            continue;
        };
        // SAFETY: as above, the closure behind `job` outlives this call.
        let ok =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job)() })).is_ok();
        if !ok {
            s.panicked.store(true, Ordering::SeqCst);
        }
        s.state.store(DONE, Ordering::Release);
    }
}

impl Drop for Pair {
    fn drop(&mut self) {
        self.shared.state.store(QUIT, Ordering::SeqCst);
        if let Some(h) = self.helper.take() {
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

/// Runs `a` and `b`, on the pair's two threads if there is a pair, else one after the other.
pub fn join2<RA: Send, RB>(
    pair: Option<&mut Pair>,
    a: impl FnOnce() -> RA + Send,
    b: impl FnOnce() -> RB,
) -> (RA, RB) {
    match pair {
        Some(p) => p.join(a, b),
        None => (a(), b()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joins_borrowed_work_many_times() {
        let mut pair = Pair::new();
        let mut xs = vec![1u64; 1000];
        let mut total = 0;
        for round in 0..2000u64 {
            let (left, right) = xs.split_at_mut(500);
            let (a, b) = join2(
                pair.as_mut(),
                || {
                    left.iter_mut().for_each(|x| *x += round);
                    left.iter().sum::<u64>()
                },
                || right.iter().sum::<u64>(),
            );
            total += a + b;
        }
        // Left half: 500 · (1 + Σ_{r ≤ round} r) summed over rounds; right half: 500 each round.
        let left: u64 = (0..2000u64).map(|r| 500 * (1 + r * (r + 1) / 2)).sum();
        assert_eq!(total, left + 500 * 2000);
        // After a pause longer than the spin, the parked helper still wakes for new work.
        std::thread::sleep(SPIN * 3);
        assert_eq!(join2(pair.as_mut(), || 2, || 3), (2, 3));
    }

    #[test]
    fn no_helper_on_a_rayon_worker() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        assert!(pool.install(|| Pair::new().is_none()));
    }
}
