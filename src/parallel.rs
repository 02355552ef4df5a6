//! Splitting per-node and per-bond loops over threads in fixed, disjoint ranges. Each element is
//! computed by the same arithmetic whatever the thread count, so results are byte-identical for
//! 1, 2 or more threads.

/// The worker threads of one run (none beyond the caller's for a single thread).
pub struct Threads {
    pool: Option<rayon::ThreadPool>,
    count: usize,
}

impl std::fmt::Debug for Threads {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Threads({})", self.count)
    }
}

/// Loops shorter than this per thread are not worth splitting.
const MIN_RANGE: usize = 4096;

impl Threads {
    /// `count` threads (1 = run on the calling thread only).
    pub fn new(count: usize) -> Self {
        let count = count.max(1);
        let pool = (count > 1).then(|| rayon::ThreadPoolBuilder::new().num_threads(count).build().expect("thread pool"));
        Threads { pool, count }
    }

    /// Number of threads.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Calls `f(lo, hi)` on disjoint ranges covering 0..len, in parallel when worthwhile.
    pub fn for_ranges(&self, len: usize, f: impl Fn(usize, usize) + Sync) {
        match &self.pool {
            Some(pool) if len >= 2 * MIN_RANGE => {
                let parts = self.count.min(len / MIN_RANGE).max(1);
                pool.scope(|s| {
                    for p in 0..parts {
                        let (lo, hi) = (len * p / parts, len * (p + 1) / parts);
                        let f = &f;
                        s.spawn(move |_| f(lo, hi));
                    }
                });
            }
            _ => f(0, len),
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
        Shared { ptr: data.as_mut_ptr(), len: data.len() }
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
