//! Model-agnostic linear analyses (spec section 4).
//!
//! - [`campbell`]: eigenvalues of the first-order state matrix, natural frequencies, damping
//!   ratios, forward/backward whirl, swept over rotor speed.
//! - [`critical_map`]: synchronous critical speeds of the undamped rotor (the undamped
//!   critical speed map).
//! - [`harmonic`]: steady-state response to harmonic loads, one complex solve per frequency
//!   (Eq. 46-47), superposed.
//! - [`random`]: random base motion (Kanai-Tajimi, Clough-Penzien, JONSWAP), seeded sample
//!   paths, the response PSD through the frequency response functions, sample statistics.
//! - [`sweep`]: frequency-response sweeps `A_max / X0` of every orbit point (Figs. 7-9).
//! - [`static_equilibrium`]: the static equilibrium under gravity and constant loads (Newton
//!   with load continuation) and the linear model about it ([`static_equilibrium::Linearised`]).
//! - [`unbalance`]: unbalance response against speed (Bode, polar) and the API 684 figures of its
//!   peaks (critical speed, amplification factor, separation margins).
//!
//! Each applies to the time-invariant linear part of a model; [`linear_part`] fetches it and
//! reports what was dropped.

pub mod campbell;
#[doc(hidden)]
pub mod chain_rotor;
pub mod critical_map;
pub mod harmonic;
pub mod random;
pub mod small_eigen;
pub mod static_equilibrium;
pub mod sweep;
pub mod unbalance;

use crate::{Error, Model, Result};

/// The model an LTI analysis works on, and a note on what it dropped (time-varying matrix
/// terms). Nonlinear models are refused: `analysis` names the caller in the error.
pub fn linear_part(model: &dyn Model, analysis: &str) -> Result<(Box<dyn Model>, Option<String>)> {
    if !model.is_linear() {
        return Err(Error::not_applicable(
            analysis,
            "the model has nonlinear forces (e.g. cubic bearings); linear analyses need a linear model \
             (use a time_response or harmonic_balance analysis)",
        ));
    }
    if model.is_time_invariant() {
        Ok((model.clone_box(), None))
    } else {
        Ok((model.time_invariant_part(), model.time_varying_note()))
    }
}
