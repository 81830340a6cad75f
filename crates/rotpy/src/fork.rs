//! Fork safety: every parallel job runs on a rayon pool owned by the
//! current process.
//!
//! `fork()` copies a process's memory but only the calling thread, so a
//! child of a process that used a thread pool inherits a pool whose workers
//! do not exist, and the first job sent to it waits forever
//! (`multiprocessing`'s fork start method, PyTorch data loaders, gunicorn
//! workers). The pool here is keyed by process id: a forked child builds its
//! own on first use and never touches the parent's (rayon's global pool is
//! never used, so nothing inherited is waited on).

use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::sync::{Mutex, TryLockError};

/// The pool and the id of the process that built it. Pools are leaked: a
/// child never drops (and so never signals) the parent's copy.
static POOL: Mutex<Option<(u32, &'static ThreadPool)>> = Mutex::new(None);

/// This process's pool, built on its first parallel job.
fn pool() -> &'static ThreadPool {
    let pid = std::process::id();
    // The lock is held only to read or set the pair. A lock that stays
    // taken was held by a parent thread at the fork (that thread does not
    // exist here): the child then builds a pool of its own without it.
    for _ in 0..10_000 {
        let mut slot = match POOL.try_lock() {
            Ok(g) => g,
            Err(TryLockError::Poisoned(p)) => p.into_inner(),
            Err(TryLockError::WouldBlock) => {
                std::thread::yield_now();
                continue;
            }
        };
        return match *slot {
            Some((owner, p)) if owner == pid => p,
            _ => {
                let p = build();
                *slot = Some((pid, p));
                p
            }
        };
    }
    build()
}

/// A new pool on every core (one thread if no more can be started).
fn build() -> &'static ThreadPool {
    let p = ThreadPoolBuilder::new()
        .thread_name(|i| format!("rot-{i}"))
        .build()
        .or_else(|_| ThreadPoolBuilder::new().num_threads(1).build())
        .unwrap_or_else(|e| panic!("no thread can be started for rot's worker pool: {e}"));
    Box::leak(Box::new(p))
}

/// Runs `f` on this process's pool (its `par_iter`s included).
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    pool().install(f)
}

/// Releases the GIL and runs `f` on this process's pool.
pub fn detach<R: Send>(py: Python<'_>, f: impl FnOnce() -> R + Send) -> R {
    py.detach(|| install(f))
}

/// Runs `f` (a GPU probe) with the process's standard error sent to the
/// null device: graphics drivers write to file descriptor 2 when they look
/// for a display (`error: XDG_RUNTIME_DIR is invalid or not set` on
/// servers), and rot prints nothing unless asked. `f`'s result carries any
/// real failure. Nothing is hidden when Python's `os` cannot do it.
pub fn quietly<R>(f: impl FnOnce() -> R) -> R {
    Python::attach(|py| {
        let hush = || -> pyo3::PyResult<(pyo3::Bound<'_, pyo3::PyAny>, i32)> {
            let os = py.import("os")?.into_any();
            let saved: i32 = os.call_method1("dup", (2,))?.extract()?;
            let null: i32 = os
                .call_method1("open", (os.getattr("devnull")?, os.getattr("O_WRONLY")?))?
                .extract()?;
            os.call_method1("dup2", (null, 2))?;
            os.call_method1("close", (null,))?;
            Ok((os, saved))
        };
        let state = hush().ok();
        let r = f();
        if let Some((os, saved)) = state {
            let _ = os.call_method1("dup2", (saved, 2));
            let _ = os.call_method1("close", (saved,));
        }
        r
    })
}
