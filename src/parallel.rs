//! Splitting per-node and per-bond loops over threads in fixed, disjoint ranges. Each element is
//! computed by the same arithmetic whatever the thread count, so results are byte-identical for
//! 1, 2 or more threads.
//!
//! A run calls these loops several times per step, every few microseconds, so the helper
//! threads are kept hot: they spin on a job counter, then yield the CPU, instead of sleeping
//! and being woken by the scheduler for every loop. When nothing comes for about a millisecond
//! (a serial phase: output, percolation checks, another run's turn on a shared core) they park,
//! and the next job wakes them, so idle helpers cost no CPU.
//!
//! A loop is cut into a few chunks per thread, and each thread starts on chunks of its own
//! part. One that finishes early takes the last chunks left in another's part: on a shared
//! machine one core can run 10-30 % slower than the other for seconds at a time, and a fixed
//! half would keep the faster one waiting. Which thread computes a chunk never changes what it
//! computes.
//!
//! One caller at a time: a loop started while another is running on the same threads (a
//! nested call from inside a loop body, or a second thread sharing them) runs on its calling
//! thread alone, with the same results.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;

/// Loops shorter than this per thread are not worth splitting.
pub const MIN_RANGE: usize = 4096;

/// Chunks per part of a split loop: enough for a faster thread to take over a slower one's
/// tail, few enough that the per-chunk costs (one atomic; the lattice kernel recomputes one
/// row of slots per chunk) stay small.
const CHUNKS_PER_PART: usize = 4;

/// The current job: a borrowed range function, erased to a raw pointer for the helpers. The
/// caller does not return before every helper has finished with it.
#[derive(Clone, Copy)]
struct Job {
    f: *const (dyn Fn(usize, usize) + Sync + 'static),
    len: usize,
    /// Threads that own chunks (the others only take over).
    parts: usize,
    /// Chunks of the whole range; part t owns chunks t chunks / parts .. (t + 1) chunks / parts.
    chunks: usize,
}

impl Job {
    /// The element range of chunk `c`.
    fn chunk(&self, c: usize) -> (usize, usize) {
        (self.len * c / self.chunks, self.len * (c + 1) / self.chunks)
    }

    /// Thread `me`'s share: its own chunks from the front, then whatever is left at the back of
    /// the other parts.
    fn work(&self, queues: &[Queue], me: usize) {
        // SAFETY: the caller of the loop waits for every thread to finish before its borrow ends.
        let f = unsafe { &*self.f };
        if let Some(mine) = queues.get(me).filter(|_| me < self.parts) {
            while let Some(c) = mine.take_front() {
                let (lo, hi) = self.chunk(c);
                f(lo, hi);
            }
        }
        for other in (1..=self.parts).map(|k| (me + k) % self.parts) {
            while let Some(c) = queues[other].take_back() {
                let (lo, hi) = self.chunk(c);
                f(lo, hi);
            }
        }
    }
}

/// The chunks of one part not yet taken, next..end, packed in one word so that the owner (from
/// the front) and a thread taking over (from the back) never both take the same chunk.
struct Queue(AtomicU64);

impl Queue {
    fn set(&self, next: usize, end: usize) {
        self.0
            .store(((next as u64) << 32) | end as u64, Ordering::Release);
    }

    fn take(&self, front: bool) -> Option<usize> {
        let mut word = self.0.load(Ordering::Acquire);
        loop {
            let (next, end) = (word >> 32, word & u64::from(u32::MAX));
            if next >= end {
                return None;
            }
            let (taken, left) = if front {
                (next, ((next + 1) << 32) | end)
            } else {
                (end - 1, (next << 32) | (end - 1))
            };
            match self
                .0
                .compare_exchange_weak(word, left, Ordering::AcqRel, Ordering::Acquire)
            {
                Ok(_) => return Some(taken as usize),
                Err(now) => word = now,
            }
        }
    }

    fn take_front(&self) -> Option<usize> {
        self.take(true)
    }

    fn take_back(&self) -> Option<usize> {
        self.take(false)
    }
}

struct Board {
    epoch: AtomicU64,
    job: UnsafeCell<Option<Job>>,
    pending: AtomicUsize,
    panicked: AtomicBool,
    stop: AtomicBool,
    /// A caller is between publishing a job and seeing it finished.
    busy: AtomicBool,
    /// Helpers parked (or about to park) waiting for a job.
    parked: AtomicUsize,
    /// Each thread's chunks of the current job.
    queues: Vec<Queue>,
}

/// Spins on the job counter before yielding, and yields before parking.
const SPINS: u32 = 2_000;
const YIELDS: u32 = 1_000;

// SAFETY: `job` is written only by the caller while no helper reads it (between jobs, after
// `pending` reached 0) and read by helpers only after the Release store of `epoch`.
unsafe impl Sync for Board {}
unsafe impl Send for Board {}

/// The worker threads of one run (none beyond the caller's for a single thread).
pub struct Threads {
    count: usize,
    board: Option<Arc<Board>>,
    helpers: Vec<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for Threads {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Threads({})", self.count)
    }
}

fn helper(board: Arc<Board>, index: usize) {
    let mut seen = 0u64;
    loop {
        let mut spins = 0u32;
        let epoch = loop {
            let e = board.epoch.load(Ordering::SeqCst);
            if e != seen {
                break e;
            }
            spins += 1;
            if spins < SPINS {
                std::hint::spin_loop();
            } else if spins < SPINS + YIELDS {
                std::thread::yield_now();
            } else {
                // Announce the nap, then look once more: a caller that published after this
                // look sees `parked` and unparks us (the token makes a wake-up before the park
                // count); one that published before it is seen here.
                board.parked.fetch_add(1, Ordering::SeqCst);
                if board.epoch.load(Ordering::SeqCst) == seen {
                    std::thread::park();
                }
                board.parked.fetch_sub(1, Ordering::SeqCst);
            }
        };
        seen = epoch;
        if board.stop.load(Ordering::Acquire) {
            return;
        }
        // SAFETY: published before the epoch; the caller keeps it alive until `pending` is 0.
        let job = unsafe { (*board.job.get()).expect("a job is published with its epoch") };
        let work = || job.work(&board.queues, index);
        if std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).is_err() {
            board.panicked.store(true, Ordering::Release);
        }
        board.pending.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Threads {
    /// `count` threads (1 = run on the calling thread only).
    pub fn new(count: usize) -> Self {
        let count = count.max(1);
        if count == 1 {
            return Threads {
                count,
                board: None,
                helpers: Vec::new(),
            };
        }
        let board = Arc::new(Board {
            epoch: AtomicU64::new(0),
            job: UnsafeCell::new(None),
            pending: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            busy: AtomicBool::new(false),
            parked: AtomicUsize::new(0),
            queues: (0..count).map(|_| Queue(AtomicU64::new(0))).collect(),
        });
        let helpers = (1..count)
            .map(|index| {
                let board = Arc::clone(&board);
                std::thread::Builder::new()
                    .name(format!("springnet-{index}"))
                    .spawn(move || helper(board, index))
                    .expect("spawning a helper thread")
            })
            .collect();
        Threads {
            count,
            board: Some(board),
            helpers,
        }
    }

    /// Number of threads.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Calls `f(lo, hi)` on disjoint ranges covering 0..len, in parallel when worthwhile.
    pub fn for_ranges(&self, len: usize, f: impl Fn(usize, usize) + Sync) {
        self.for_blocks(len, MIN_RANGE, f)
    }

    /// As [`Threads::for_ranges`] for items worth `MIN_RANGE / min` elements each: ranges of at
    /// least `min` items (rows of a lattice, say).
    pub fn for_blocks(&self, len: usize, min: usize, f: impl Fn(usize, usize) + Sync) {
        let parts = self.count.min(len / min.max(1)).max(1);
        let Some(board) = self.board.as_ref().filter(|_| parts > 1) else {
            return f(0, len);
        };
        // One caller at a time (see the module notes): a second one runs serially.
        if board.busy.swap(true, Ordering::Acquire) {
            return f(0, len);
        }
        struct Release<'a>(&'a AtomicBool);
        impl Drop for Release<'_> {
            fn drop(&mut self) {
                self.0.store(false, Ordering::Release);
            }
        }
        let _release = Release(&board.busy);
        let f: &(dyn Fn(usize, usize) + Sync) = &f;
        // SAFETY: only the lifetime is erased; this function does not return (or unwind) before
        // every helper has decremented `pending`, i.e. stopped using `f`.
        let f: &'static (dyn Fn(usize, usize) + Sync) = unsafe { std::mem::transmute(f) };
        let chunks = (parts * CHUNKS_PER_PART).min(len / min.max(1)).max(parts);
        let job = Job {
            f,
            len,
            parts,
            chunks,
        };
        for (t, queue) in board.queues.iter().enumerate().take(parts) {
            queue.set(t * chunks / parts, (t + 1) * chunks / parts);
        }
        // SAFETY: no helper reads the job now: the previous job's `pending` reached 0.
        unsafe { *board.job.get() = Some(job) };
        board.pending.store(self.count - 1, Ordering::Release);
        self.publish(board);
        let mine =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job.work(&board.queues, 0)));
        // Spin briefly, then give the CPU away: on a busy machine the helper may need it.
        let mut spins = 0u32;
        while board.pending.load(Ordering::Acquire) != 0 {
            spins += 1;
            if spins < SPINS {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        if mine.is_err() || board.panicked.swap(false, Ordering::AcqRel) {
            panic!("a parallel loop panicked");
        }
    }

    /// As [`Threads::for_blocks`], each range returning a value: the values in range order (so
    /// a reduction over them does not depend on the thread count when it does not depend on
    /// the grouping).
    pub fn map_blocks<T: Send>(
        &self,
        len: usize,
        min: usize,
        f: impl Fn(usize, usize) -> T + Sync,
    ) -> Vec<T> {
        let parts = std::sync::Mutex::new(Vec::new());
        self.for_blocks(len, min, |lo, hi| {
            let value = f(lo, hi);
            parts
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push((lo, value));
        });
        let mut parts = parts.into_inner().unwrap_or_else(|e| e.into_inner());
        parts.sort_by_key(|(lo, _)| *lo);
        parts.into_iter().map(|(_, value)| value).collect()
    }

    /// Starts the next epoch (a job, or the stop) and wakes the helpers that parked.
    fn publish(&self, board: &Board) {
        board.epoch.fetch_add(1, Ordering::SeqCst);
        if board.parked.load(Ordering::SeqCst) > 0 {
            self.helpers.iter().for_each(|h| h.thread().unpark());
        }
    }
}

impl Drop for Threads {
    fn drop(&mut self) {
        if let Some(board) = &self.board {
            board.stop.store(true, Ordering::Release);
            self.publish(board);
        }
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

/// A mutable slice that threads write in disjoint ranges.
pub struct Shared<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: access goes through `slice`, whose callers promise disjoint ranges.
unsafe impl<T: Send> Sync for Shared<T> {}
unsafe impl<T: Send> Send for Shared<T> {}

impl<T> Shared<T> {
    /// Wraps `data` for the duration of the borrow.
    pub fn new(data: &mut [T]) -> Self {
        Shared {
            ptr: data.as_mut_ptr(),
            len: data.len(),
        }
    }

    /// The elements lo..hi.
    ///
    /// # Safety
    /// No two live slices may overlap, and the wrapped slice must outlive them.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, lo: usize, hi: usize) -> &mut [T] {
        assert!(lo <= hi && hi <= self.len);
        std::slice::from_raw_parts_mut(self.ptr.add(lo), hi - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_everything_once_for_any_thread_count() {
        for count in [1, 2, 3] {
            let threads = Threads::new(count);
            for len in [0, 1, 5000, 10_000, 100_003] {
                let mut hits = vec![0u8; len];
                let shared = Shared::new(&mut hits);
                for _ in 0..3 {
                    threads.for_ranges(len, |lo, hi| {
                        // SAFETY: disjoint ranges.
                        for h in unsafe { shared.slice(lo, hi) } {
                            *h += 1;
                        }
                    });
                }
                assert!(hits.iter().all(|&h| h == 3), "count {count}, len {len}");
            }
        }
    }

    #[test]
    fn a_thread_that_finishes_early_takes_over_the_chunks_left_to_a_slow_one() {
        let threads = Threads::new(2);
        let caller = std::thread::current().id();
        let len = 8 * MIN_RANGE;
        let by_caller = AtomicUsize::new(0);
        let mut hits = vec![0u8; len];
        let shared = Shared::new(&mut hits);
        threads.for_ranges(len, |lo, hi| {
            if std::thread::current().id() == caller {
                by_caller.fetch_add(hi - lo, Ordering::Relaxed);
            } else {
                std::thread::sleep(std::time::Duration::from_millis(200));
            }
            // SAFETY: disjoint ranges.
            for h in unsafe { shared.slice(lo, hi) } {
                *h += 1;
            }
        });
        assert!(hits.iter().all(|&h| h == 1), "every element once");
        let share = by_caller.into_inner() as f64 / len as f64;
        assert!(
            share > 0.7,
            "the caller did {share} of the loop while the helper slept on each chunk"
        );
    }

    #[test]
    fn nested_and_concurrent_loops_run_serially_with_the_same_results() {
        let threads = Threads::new(2);
        let len = 50_000;
        let mut hits = vec![0u32; len];
        let shared = Shared::new(&mut hits);
        // A loop inside a loop body: the inner one takes the serial path.
        threads.for_ranges(len, |lo, hi| {
            threads.for_ranges(hi - lo, |a, b| {
                // SAFETY: the outer ranges are disjoint and a..b lies inside lo..hi.
                for h in unsafe { shared.slice(lo + a, lo + b) } {
                    *h += 1;
                }
            });
        });
        assert!(hits.iter().all(|&h| h == 1));
        // Two callers at once on the same threads.
        let sums: Vec<u64> = std::thread::scope(|scope| {
            let jobs: Vec<_> = (0..2)
                .map(|_| {
                    scope.spawn(|| {
                        let total = AtomicU64::new(0);
                        for _ in 0..200 {
                            threads.for_ranges(len, |lo, hi| {
                                total
                                    .fetch_add((lo..hi).map(|k| k as u64).sum(), Ordering::Relaxed);
                            });
                        }
                        total.into_inner()
                    })
                })
                .collect();
            jobs.into_iter().map(|j| j.join().unwrap()).collect()
        });
        let once = (len as u64 - 1) * len as u64 / 2;
        assert_eq!(sums, vec![200 * once; 2]);
    }
}
