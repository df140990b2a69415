//! # whirl-solvers
//!
//! Solvers for any `whirl_core::Model`:
//!
//! - [`harmonic_balance`]: periodic steady states by harmonic balance (AFT, Newton with exact
//!   Jacobians), pseudo-arc-length continuation in speed or excitation frequency, Hill
//!   stability.
pub mod harmonic_balance;
