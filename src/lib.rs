//! # whirl
//!
//! The facade crate and the `whirl` command-line tool: rotor dynamics from a TOML config.
//!
//! A config names plugins by `type`: one `[model]` ([`whirl_core::ModelConfig`]), any number of
//! `[[excitations]]` ([`whirl_core::Excitation`]) and `[[analyses]]` ([`Analysis`]). [`run`]
//! parses it, builds the model, runs every analysis in memory and only then writes
//! `<name>.csv`, the plots and `summary.json`, each file atomically ([`output`]).
//!
//! Layout: [`config`] (parsing, one-line errors with line and column), [`analyses`] (one file
//! per analysis type, each a `typetag` plugin), [`plot`] (reusable SVG/PNG line and scatter
//! plots), [`output`] (CSV formatting, atomic writes), [`plugins`] (every plugin and its fields,
//! rendered from their schemas, what `whirl plugins` and `whirl schema` print), [`cli`] (the
//! command line, public for plugin crates' binaries), [`reproduce`] (the paper's Tables 2 and 3, what
//! `whirl` with no arguments prints) and [`progress`] (progress bars for long sweeps).
//!
//! This crate holds no physics: models live in `whirl-models`, analyses' numerics in
//! `whirl-core`, the paper's data in `whirl-validation`. Depends on all of them, plus `clap`,
//! `plotters`, `image` (PNG encoding), `indicatif`, `serde_json` and `toml`.

pub mod analyses;
pub mod cli;
pub mod columns;
pub mod config;
pub mod output;
pub mod plot;
pub mod plugins;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod run;

pub use analyses::{Analysis, AnalysisOutput};
pub use config::Config;
pub use run::{run_config, run_file, RunReport};

pub use whirl_core;
pub use whirl_models;
pub use whirl_validation;
