//! Excitation plugins (spec section 3): prescribed base motion. One kind per file.

pub mod base_harmonic;

pub use base_harmonic::BaseHarmonic;
