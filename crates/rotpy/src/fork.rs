//! Fork safety: every parallel job runs on a rayon pool owned by the
//! current process.
//!
//! `fork()` copies a process's memory but only the calling thread, so a
//! child of a process that used a thread pool inherits a pool whose workers
//! do not exist, and the first job sent to it waits forever
//! (`multiprocessing`'s fork start method, PyTorch data loaders, gunicorn
//! workers). The pool here, and the bulk paths' rotators (whose GPU
//! devices a child cannot use either), are keyed by process id
//! ([`PerProcess`]): a forked child builds its own on first use and never
//! touches the parent's (rayon's global pool is never used, so nothing
//! inherited is waited on).

use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::sync::{Mutex, TryLockError};

/// A value built once per process (on first use): a forked child builds
/// its own and never touches its parent's — the worker pool here, the
/// rotators (GPU devices) of the bulk paths. Values are leaked: a child
/// never drops (and so never signals or frees) the parent's copy.
pub struct PerProcess<T: 'static> {
    slot: Mutex<Option<(u32, &'static T)>>,
}

impl<T: Send + Sync + 'static> PerProcess<T> {
    /// An empty slot (a `static`).
    pub const fn new() -> Self {
        Self {
            slot: Mutex::new(None),
        }
    }

    /// This process's value, built by `build` on its first use here.
    pub fn get_or_init(&self, build: impl FnOnce() -> T) -> &'static T {
        let pid = std::process::id();
        if let Some(v) = self.lookup(pid) {
            return v;
        }
        // Built outside the lock (a GPU probe takes a while); a thread that
        // lost the race to store its value drops it.
        let v: &'static T = Box::leak(Box::new(build()));
        self.with_slot(|slot| match *slot {
            Some((owner, other)) if owner == pid => other,
            _ => {
                *slot = Some((pid, v));
                v
            }
        })
        .unwrap_or(v)
    }

    /// The value this process stored, if any.
    fn lookup(&self, pid: u32) -> Option<&'static T> {
        self.with_slot(|slot| match *slot {
            Some((owner, v)) if owner == pid => Some(v),
            _ => None,
        })
        .flatten()
    }

    /// `f` on the slot under its lock, which is held only to read or set
    /// the pair. A lock that stays taken was held by a parent thread at
    /// the fork (that thread does not exist here): `None`, and the caller
    /// goes on without the slot.
    fn with_slot<R>(&self, f: impl FnOnce(&mut Option<(u32, &'static T)>) -> R) -> Option<R> {
        for _ in 0..10_000 {
            match self.slot.try_lock() {
                Ok(mut g) => return Some(f(&mut g)),
                Err(TryLockError::Poisoned(p)) => return Some(f(&mut p.into_inner())),
                Err(TryLockError::WouldBlock) => std::thread::yield_now(),
            }
        }
        None
    }
}

/// This process's pool, built on its first parallel job.
fn pool() -> &'static ThreadPool {
    static POOL: PerProcess<ThreadPool> = PerProcess::new();
    POOL.get_or_init(build)
}

/// A new pool on every core (one thread if no more can be started).
fn build() -> ThreadPool {
    ThreadPoolBuilder::new()
        .thread_name(|i| format!("rot-{i}"))
        .build()
        .or_else(|_| ThreadPoolBuilder::new().num_threads(1).build())
        .unwrap_or_else(|e| panic!("no thread can be started for rot's worker pool: {e}"))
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
