//! # whirl-core
//!
//! The framework's centre: the [`Model`] trait for second-order systems
//!
//! ```text
//! M q'' + (C + G) q' + K q + f_nl(q, q', t) = F(t)
//! ```
//!
//! the plugin traits a TOML config names by `type` ([`ModelConfig`], [`BearingLaw`],
//! [`Excitation`]), plain results types, and the analyses that apply to any model:
//! eigenvalues and Campbell diagrams ([`analysis::campbell`]), steady-state harmonic response
//! ([`analysis::harmonic`]) and frequency-response sweeps ([`analysis::sweep`]).
//!
//! Dependencies: `faer` (dense linear algebra), `serde` + `typetag` (plugin registration),
//! `thiserror`, `rayon`. This crate knows no concrete model, solver or file format: models live
//! in `whirl-models`, integrators in `whirl-solvers`, the CLI and output files in `whirl`.
//!
//! Units are SI throughout (m, kg, s, N, rad, rad/s); rpm and Hz appear only at the config and
//! output edges, through [`units`].

pub mod analysis;
pub mod bearing;
pub mod budget;
pub mod cancel;
pub mod connection;
pub mod error;
pub mod excitation;
pub mod forced;
pub mod fundamental;
pub mod math;
pub mod model;
pub mod plugin;
pub mod range;
pub mod reduction;
pub mod run_up;
pub mod signal;
pub mod solver;
pub mod speed_profile;
pub mod time_history;
pub mod units;

pub use bearing::{BearingCoefficients, BearingLaw};
pub use budget::Budget;
pub use connection::{Connection, Connections, DenseMut, RestraintWording, Station, StationMap};
pub use error::{Error, Result};
pub use excitation::{
    excitation_field, BaseDof, BaseMotion, Excitation, ForceExcitation, ForceTarget, HarmonicForce,
    HarmonicMotion, SpectralLine,
};
pub use model::{
    build_model, reported_points, require_rotor, BearingReaction, HarmonicLoad,
    LateralBearingCoefficients, LoadList, Model, ModelConfig, OutputPoint, Parameter, Rotor,
    ShaftStation, WhirlPair,
};
pub use range::{Range, Values};
pub use solver::{Solver, SolverStats};

/// Re-exported so plugins and callers use the same `faer` as the traits.
pub use faer;

/// A seeded pseudo-random sequence for the kernels' tests (Knuth's 64-bit LCG, top 53 bits).
#[cfg(test)]
pub(crate) fn test_uniform(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}
