//! [`Gate`]: one caller at a time inside an env, whichever Python thread it comes from.
//!
//! A step runs with the GIL released, so without a gate a second thread could call into
//! the env while it steps (PyO3's bare "Already borrowed" before). The gate makes calls
//! wait for each other instead, without the GIL, so that the caller inside may take it
//! back. Its word holds who is inside: the process id and a token of the thread. That is
//! what makes `fork` safe: a child forked while a thread of its parent was inside a call
//! inherits an env that thread left half-done, and the word names the parent, so the
//! child's calls raise a `RuntimeError` that says so instead of waiting forever for a
//! thread that does not exist in the child.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How often a waiting caller runs Python's signal handlers (Ctrl-C stops the wait).
const SIGNAL_EVERY: Duration = Duration::from_millis(50);

/// This thread's token: non-zero, distinct between the threads of a process.
fn thread_token() -> u32 {
    static NEXT: AtomicU32 = AtomicU32::new(1);
    thread_local! {
        static TOKEN: u32 = NEXT.fetch_add(1, Ordering::Relaxed).max(1);
    }
    TOKEN.with(|t| *t)
}

fn word(pid: u32, token: u32) -> u64 {
    (u64::from(pid) << 32) | u64::from(token)
}

/// Who is inside an env: `0` for no one, else `pid << 32 | thread token`.
#[derive(Default)]
pub struct Gate {
    holder: AtomicU64,
}

/// Being inside: leaving (dropping it) opens the gate.
pub struct Entered<'a>(&'a Gate);

impl Drop for Entered<'_> {
    fn drop(&mut self) {
        self.0.holder.store(0, Ordering::Release);
    }
}

impl Gate {
    /// Enter, waiting (without the GIL) while another thread of this process is inside.
    /// A `RuntimeError` where the caller is already inside (a re-entrant call) or where a
    /// thread of the process this one was forked from was inside at the fork.
    pub fn enter(&self, py: Python<'_>) -> PyResult<Entered<'_>> {
        let pid = std::process::id();
        let me = word(pid, thread_token());
        match self.try_enter(me, pid) {
            Ok(true) => return Ok(Entered(self)),
            Ok(false) => {}
            Err(e) => return Err(e),
        }
        let mut raised: Option<PyErr> = None;
        let entered = py.detach(|| {
            let mut last_check = Instant::now();
            let mut spins = 0u32;
            loop {
                match self.try_enter(me, pid) {
                    Ok(true) => return Ok(true),
                    Ok(false) => {}
                    Err(e) => return Err(e),
                }
                spins += 1;
                if spins < 64 {
                    std::thread::yield_now();
                } else {
                    std::thread::sleep(Duration::from_micros(200));
                }
                if last_check.elapsed() >= SIGNAL_EVERY {
                    last_check = Instant::now();
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        raised = Some(e);
                        return Ok(false);
                    }
                }
            }
        })?;
        match (entered, raised) {
            (true, _) => Ok(Entered(self)),
            (false, Some(e)) => Err(e),
            (false, None) => unreachable!("the wait ends entered or interrupted"),
        }
    }

    /// `Ok(true)`: entered; `Ok(false)`: another thread of this process is inside.
    fn try_enter(&self, me: u64, pid: u32) -> PyResult<bool> {
        match self.holder.compare_exchange(0, me, Ordering::Acquire, Ordering::Relaxed) {
            Ok(_) => Ok(true),
            Err(h) if h == me => Err(PyRuntimeError::new_err(
                "RMP env: a call into the env was made from inside another call on the same thread",
            )),
            Err(h) if (h >> 32) as u32 != pid => Err(PyRuntimeError::new_err(format!(
                "RMP env: this process was forked (from pid {}) while another thread was inside a \
                 call to this env, so its copy here is incomplete and cannot be used; make the env \
                 in the child, or fork only between calls",
                h >> 32
            ))),
            Err(_) => Ok(false),
        }
    }
}
