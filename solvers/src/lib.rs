//! # whirl-solvers
//!
//! Solvers for any `whirl_core::Model`.
//!
//! Time integrators behind [`whirl_core::solver::Solver`], each one file with its parameter
//! struct and its `typetag` registration (a config names it by `type`):
//!
//! - [`rk4`]: classical Runge-Kutta, fixed step (`type = "rk4"`);
//! - [`dopri5`]: Dormand-Prince 5(4) with Hairer's step control and dense output
//!   (`type = "dopri5"`);
//! - [`dop853`]: Dormand-Prince 8(5,3) with the step control of Hairer's `dop853.f` and its
//!   7th-order dense output (`type = "dop853"`; HNW I, section II.10);
//! - [`newmark`]: Newmark-beta / HHT-alpha with Newton on the second-order form
//!   (`type = "newmark"`).
//!
//! And [`harmonic_balance`]: periodic steady states by harmonic balance (AFT, Newton with exact
//! Jacobians), pseudo-arc-length continuation in speed or excitation frequency, Hill stability.
//!
//! The driver loop, observers and statistics are in `whirl_core::solver`; reference problems
//! with closed forms in [`test_models`]. Depends on `whirl-core` only.
//!
//! Registration goes through `typetag` (link-time); a binary that only names solvers in
//! configs must still link this crate, e.g. with [`ensure_linked`].

pub mod dop853;
pub mod dopri5;
mod hairer;
pub mod harmonic_balance;
pub mod newmark;
pub mod rk4;
pub mod test_models;

pub use dop853::Dop853Params;
pub use dopri5::Dopri5Params;
pub use newmark::NewmarkParams;
pub use rk4::Rk4Params;

/// Names of the registered solvers (also a handle to keep this crate linked).
pub fn ensure_linked() -> [&'static str; 4] {
    ["rk4", "dopri5", "dop853", "newmark"]
}
