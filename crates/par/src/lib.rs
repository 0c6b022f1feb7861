//! Two-way fork–join for millisecond-scale work: [`join`] runs one closure on the calling thread
//! and the other on a single **spinning** worker thread, while a [`Session`] is open.
//!
//! # Why not `std::thread::scope` or rayon
//! On the 2-vCPU machines this project runs on, a freshly spawned or futex-woken thread did not
//! start on the idle vCPU for about the length of a 1 ms job: splitting 1 ms of work over
//! two threads took 1.05–1.2 ms either way (spawned per section, or a parked worker woken by a
//! channel), while a worker that was already spinning did it in 0.53 ms, and 0.105 ms of work in
//! 0.053 ms (`cargo run --release -p myodyn-par --example latency` reproduces the measurement). rayon's workers go to
//! sleep microseconds after their last job, so they meet the same wake-up latency. The
//! analyses of one study take about 10 ms in all, in sections of 0.5–3 ms: only a worker that
//! spins for the duration of the run makes them parallel.
//!
//! # Rules
//! * Outside a session, or when the worker is busy (another thread's join, or a join nested in
//!   the worker's own job), [`join`] runs both closures on the calling thread, `a` then `b`.
//!   Results therefore never depend on whether the work ran in parallel; callers must split
//!   their work the same way in either case.
//! * A session spins one core for as long as it is open; open it around a whole run, not in a
//!   library. The worker parks (no CPU) when no session is open.
//! * A panic in either closure propagates to the caller after both have finished.

#![warn(missing_docs)]

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};

type Job = Box<dyn FnOnce() + Send + 'static>;

struct Worker {
    /// The job handed to the worker (at most one).
    slot: Mutex<Option<Job>>,
    /// Set when `slot` holds a job (checked without the lock while spinning).
    has_job: AtomicBool,
    /// Open sessions.
    sessions: AtomicUsize,
    /// Held by the one caller whose job may be in `slot` or running.
    owner: Mutex<()>,
    /// Wakes a parked worker when a session opens.
    wake: Condvar,
    park: Mutex<()>,
}

static WORKER: OnceLock<&'static Worker> = OnceLock::new();

fn worker() -> &'static Worker {
    WORKER.get_or_init(|| {
        let w: &'static Worker = Box::leak(Box::new(Worker {
            slot: Mutex::new(None),
            has_job: AtomicBool::new(false),
            sessions: AtomicUsize::new(0),
            owner: Mutex::new(()),
            wake: Condvar::new(),
            park: Mutex::new(()),
        }));
        // If no thread can be started, nothing takes the jobs and `join` runs them itself.
        let _ = std::thread::Builder::new().name("myodyn-par".into()).spawn(move || run_worker(w));
        w
    })
}

fn run_worker(w: &'static Worker) {
    loop {
        if w.has_job.load(Ordering::Acquire) {
            let job = w.slot.lock().unwrap_or_else(|e| e.into_inner()).take();
            w.has_job.store(false, Ordering::Release);
            if let Some(job) = job {
                job();
            }
            continue;
        }
        if w.sessions.load(Ordering::Acquire) > 0 {
            // Spin, but give the CPU away now and then: if the scheduler has put this thread on
            // the caller's CPU, the caller must not lose a whole time slice to it.
            for _ in 0..64 {
                std::hint::spin_loop();
            }
            std::thread::yield_now();
            continue;
        }
        let g = w.park.lock().unwrap_or_else(|e| e.into_inner());
        if w.sessions.load(Ordering::Acquire) == 0 && !w.has_job.load(Ordering::Acquire) {
            let _ = w.wake.wait_timeout(g, std::time::Duration::from_millis(100));
        }
    }
}

/// While alive, [`join`] runs its second closure on the spinning worker. Open one around a
/// whole run (e.g. a command-line analysis), as early as possible: the worker needs about a
/// millisecond to be running the first time.
#[must_use = "the session ends when this guard is dropped"]
pub struct Session(bool);

/// How many [`SessionsOff`] guards are alive.
static SESSIONS_OFF: AtomicUsize = AtomicUsize::new(0);

/// While alive (in this process), [`Session::start`] opens nothing and [`join`] runs both halves
/// on the calling thread. For callers that run several analyses on threads of their own (the
/// batch): the spinning worker would otherwise take a core from them while any of their
/// analyses has a session open.
#[must_use = "sessions are back on when this guard is dropped"]
pub struct SessionsOff(());

/// Turns sessions off until the guard is dropped (see [`SessionsOff`]).
pub fn sessions_off() -> SessionsOff {
    SESSIONS_OFF.fetch_add(1, Ordering::AcqRel);
    SessionsOff(())
}

impl Drop for SessionsOff {
    fn drop(&mut self) {
        SESSIONS_OFF.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Session {
    /// Opens a session (starting the worker on first use), unless a [`SessionsOff`] guard is
    /// alive.
    pub fn start() -> Session {
        if SESSIONS_OFF.load(Ordering::Acquire) > 0 {
            return Session(false);
        }
        let w = worker();
        w.sessions.fetch_add(1, Ordering::AcqRel);
        let _g = w.park.lock().unwrap_or_else(|e| e.into_inner());
        w.wake.notify_all();
        Session(true)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if self.0 {
            worker().sessions.fetch_sub(1, Ordering::AcqRel);
        }
    }
}

/// Waits (spinning) for `done`, even while unwinding: the job borrows the caller's stack.
struct WaitFor<'a>(&'a AtomicBool);
impl Drop for WaitFor<'_> {
    fn drop(&mut self) {
        while !self.0.load(Ordering::Acquire) {
            std::hint::spin_loop();
        }
    }
}

/// `a` then `b` on this thread; as in the parallel case, `b` runs even if `a` panics, and the
/// panic reaches the caller after both.
fn sequential<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA,
    B: FnOnce() -> RB,
{
    let ra = catch_unwind(AssertUnwindSafe(a));
    let rb = catch_unwind(AssertUnwindSafe(b));
    match (ra, rb) {
        (Ok(ra), Ok(rb)) => (ra, rb),
        (Err(p), _) | (_, Err(p)) => resume_unwind(p),
    }
}

/// Runs `a` on this thread and `b` on the worker (inside a session and when the worker is
/// free), or `a` then `b` on this thread; returns both results. If the worker has not picked
/// `b` up by the time `a` is done, this thread runs `b` itself.
pub fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA,
    B: FnOnce() -> RB + Send,
    RB: Send,
{
    let Some(w) = WORKER.get().copied() else { return sequential(a, b) };
    if w.sessions.load(Ordering::Acquire) == 0 || SESSIONS_OFF.load(Ordering::Acquire) > 0 {
        return sequential(a, b);
    }
    let Ok(owner) = w.owner.try_lock() else { return sequential(a, b) };
    let done = AtomicBool::new(false);
    let mut out: Option<std::thread::Result<RB>> = None;
    {
        let out_ref = &mut out;
        let done_ref = &done;
        let job = move || {
            *out_ref = Some(catch_unwind(AssertUnwindSafe(b)));
            done_ref.store(true, Ordering::Release);
        };
        let job: Box<dyn FnOnce() + Send + '_> = Box::new(job);
        // SAFETY: the job borrows `out` and `done` on this stack frame. It is either run by
        // the worker, and `WaitFor` below does not let this frame end (even by unwinding)
        // before the job has set `done`, or taken back from the slot and run (or dropped)
        // here. So the borrows never outlive the frame.
        let job: Job = unsafe { std::mem::transmute::<Box<dyn FnOnce() + Send + '_>, Job>(job) };
        *w.slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(job);
        w.has_job.store(true, Ordering::Release);
        let wait = WaitFor(&done);
        let ra = catch_unwind(AssertUnwindSafe(a));
        // Not picked up yet: run it here.
        let stolen = w.slot.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(job) = stolen {
            w.has_job.store(false, Ordering::Release);
            job();
        }
        drop(wait);
        drop(owner);
        let rb = out.take().expect("the job ran and stored its result");
        match (ra, rb) {
            (Ok(ra), Ok(rb)) => (ra, rb),
            (Err(p), _) | (_, Err(p)) => resume_unwind(p),
        }
    }
}
