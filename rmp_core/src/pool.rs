//! [`WorkerPool`]: the worker threads of a batch or a planner, started when first
//! needed and again in a child of `fork`.
//!
//! A child of `fork` inherits the pool but not its threads: it must start its own, or
//! its first parallel call would wait forever for workers that do not exist.

use crate::bounds;
use crate::error::{self, Result, RmpError};

/// Check a thread count: 1 to [`bounds::MAX_THREADS`].
pub(crate) fn check_threads(threads: usize) -> Result<()> {
    error::count_in("threads", threads as u64, 1, bounds::MAX_THREADS as u64)
}

/// `threads` worker threads (1: the caller's only), and the process that started them.
#[derive(Debug)]
pub(crate) struct WorkerPool {
    threads: usize,
    started: Option<(u32, rayon::ThreadPool)>,
}

impl WorkerPool {
    /// A pool of `threads` workers (checked), none started yet.
    pub(crate) fn new(threads: usize) -> Result<Self> {
        check_threads(threads)?;
        Ok(Self { threads, started: None })
    }

    /// The number of workers.
    pub(crate) fn threads(&self) -> usize {
        self.threads
    }

    /// The workers of this process, started if there are none yet, or if the ones there
    /// were started by the parent of a `fork` (their threads are not in this process).
    pub(crate) fn get(&mut self) -> Result<&rayon::ThreadPool> {
        let pid = std::process::id();
        if let Some(inherited) = self.started.take_if(|(p, _)| *p != pid) {
            // Dropping it would wake workers that are not there: keep the parent's copy
            // of its memory instead (once per fork).
            std::mem::forget(inherited);
        }
        if self.started.is_none() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .thread_name(|i| format!("rmp-worker-{i}"))
                .build()
                .map_err(|e| RmpError::Invalid {
                    field: "threads".into(),
                    why: format!("cannot start {} worker threads: {e}", self.threads),
                })?;
            self.started = Some((pid, pool));
        }
        Ok(&self.started.as_ref().expect("just set").1)
    }
}

impl Clone for WorkerPool {
    /// The same number of workers, none started (threads are not copied).
    fn clone(&self) -> Self {
        Self { threads: self.threads, started: None }
    }
}
