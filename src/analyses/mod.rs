//! Analyses a config runs: `[[analyses]]` tables, each a plugin named by `type`.
//!
//! An analysis is one file here: its parameter struct (public fields, units in the doc
//! comments, `deny_unknown_fields`), its [`Analysis`] impl registered with
//! `#[typetag::serde(name = "...")]`, and its unit tests. It does its numerics through
//! `whirl-core` and returns everything in memory ([`AnalysisOutput`]): the runner writes the
//! files only once every analysis has succeeded. Add a type by adding a file, a `mod` line
//! below and its entry in [`crate::plugins`] (a test checks the table against the registry).

pub mod campbell;
pub mod frequency_response;
pub mod harmonic_response;

pub use campbell::Campbell;
pub use frequency_response::FrequencyResponse;
pub use harmonic_response::HarmonicResponse;

use serde_json::{Map, Value};
use std::fmt::Debug;
use whirl_core::{Model, Result};

/// Settings the runner passes to every analysis.
#[derive(Clone, Debug, Default)]
pub struct Context {
    /// Show progress bars for long sweeps (on stderr, and only on a terminal).
    pub progress: bool,
    /// Render SVG and PNG plots.
    pub plots: bool,
}

/// One output file, in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFile {
    /// File name inside the output directory (`sweep.csv`, `sweep.png`).
    pub name: String,
    pub bytes: Vec<u8>,
}

/// What an analysis produced.
#[derive(Clone, Debug, Default)]
pub struct AnalysisOutput {
    /// `<name>.csv` first, then plots and any other files.
    pub files: Vec<OutputFile>,
    /// The analysis' own figures for `summary.json` (critical speeds, peaks, amplitudes).
    pub summary: Map<String, Value>,
    /// What the analysis dropped or assumed (time-varying terms, linearisation).
    pub notes: Vec<String>,
    /// A few lines for the terminal.
    pub report: Vec<String>,
}

impl AnalysisOutput {
    /// Adds a file.
    pub fn file(&mut self, name: String, bytes: Vec<u8>) {
        self.files.push(OutputFile { name, bytes });
    }

    /// Renders `figure` as `<stem>.svg` and `<stem>.png`.
    pub fn plot(&mut self, stem: &str, figure: &crate::plot::Figure) -> Result<()> {
        let svg = crate::plot::render_svg(figure)?;
        let png = crate::plot::render_png(figure)?;
        self.file(format!("{stem}.svg"), svg.into_bytes());
        self.file(format!("{stem}.png"), png);
        Ok(())
    }
}

/// An analysis of a model: an `[[analyses]]` table with a `name` (naming its output files) and
/// a `type`.
#[typetag::serde(tag = "type")]
pub trait Analysis: Send + Sync + Debug {
    /// The `name` field.
    fn name(&self) -> &str;
    /// Checks the fields against the built model before anything runs; `field` is this
    /// table's config path (`analyses[1]`) and errors name `field.<field>`.
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()>;
    /// Runs the analysis on `model` (its speed and excitations as the config gives them).
    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput>;
}
