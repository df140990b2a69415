//! Cancellation of a running analysis: one process-wide flag that a caller sets (the Python
//! package on Ctrl-C, `whirl.run`) and the long loops check (the solver driver
//! [`crate::solver::integrate`] every [`CHECK_EVERY_STEPS`] steps, the per-speed loops of the
//! Campbell diagram and the unbalance response, the harmonic-balance continuation). A check is
//! one relaxed atomic load, so it costs nothing measurable in a step.
//!
//! The flag is process-wide: setting it cancels every run in the process (Ctrl-C is
//! process-wide too). The caller that set it resets it once its run has returned.

use crate::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};

static CANCELLED: AtomicBool = AtomicBool::new(false);

/// How many solver steps the driver takes between two checks of the flag.
pub const CHECK_EVERY_STEPS: u64 = 256;

/// Asks every running analysis to stop at its next check.
pub fn request() {
    CANCELLED.store(true, Ordering::Relaxed);
}

/// Clears the flag (after the cancelled run has returned).
pub fn reset() {
    CANCELLED.store(false, Ordering::Relaxed);
}

/// Whether a cancellation has been requested.
pub fn requested() -> bool {
    CANCELLED.load(Ordering::Relaxed)
}

/// The message of a cancelled run.
pub const MESSAGE: &str = "cancelled (interrupted by the user)";

/// `Err(Numerical { context, "cancelled ..." })` once a cancellation has been requested.
pub fn check(context: &str) -> Result<()> {
    if requested() {
        Err(Error::numerical(context, MESSAGE))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_sets_checks_and_resets() {
        reset();
        assert!(check("campbell").is_ok());
        request();
        assert_eq!(
            check("campbell").unwrap_err().to_string(),
            "campbell: cancelled (interrupted by the user)"
        );
        reset();
        assert!(!requested());
    }
}
