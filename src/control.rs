//! Process-wide run control: the interrupt request that every iterative solver
//! honours within one iteration, and the optional log of solver iterations.
//!
//! A signal handler (SIGINT/SIGTERM, installed by the command line) calls
//! [`interrupt`]. Newton's method, the arc-length corrector and L-BFGS check
//! [`interrupted`] before each iteration (L-BFGS also at every cost and gradient
//! evaluation of its line search) and return an unconverged state with
//! `SolverFailure::Interrupted`; the continuation then stops without recording
//! the partial step (`failure: "interrupted"`).

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static LOG_ITERATIONS: AtomicBool = AtomicBool::new(false);

/// Ask the running solve to stop (async-signal-safe: one atomic store).
pub fn interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was asked for.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Withdraw a stop request (a library caller that runs again after an interruption).
pub fn clear_interrupt() {
    INTERRUPTED.store(false, Ordering::SeqCst);
}

/// Print every solver iteration on stderr (`rodnet run --log-iterations`).
pub fn set_log_iterations(on: bool) {
    LOG_ITERATIONS.store(on, Ordering::SeqCst);
}

/// Log one iterate of a solver (Newton, the arc-length corrector, or an outer
/// update of L-BFGS) when logging is on: `iteration` counts from 0 (the starting
/// state) within the current solve, `residual` is the scaled residual (max norm).
pub fn log_iteration(iteration: usize, residual: f64) {
    if LOG_ITERATIONS.load(Ordering::Relaxed) {
        eprintln!("iteration {iteration}: residual {residual:.3e}");
    }
}
