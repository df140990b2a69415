//! # whirl-validation
//!
//! The paper's cases (El-Saeidy & Sticher 2010, `shared/spec/rigid-rotor-on-moving-base.md`) as
//! library code: the Table 1 rotor, the printed Tables 2 and 3 (`validation/data/`), the closed
//! forms of spec section 4, and the comparisons the `whirl` CLI prints and the tests in
//! `validation/tests/` assert.
//!
//! Depends on `whirl-core`, `whirl-models` and `whirl-solvers`.

pub mod fe_cases;
pub mod fe_ross;
pub mod hb_cases;
pub mod paper;
pub mod rapier;
pub mod time_domain;
