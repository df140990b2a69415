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
pub mod harmonic_balance;
pub mod harmonic_response;
pub mod rapier_crosscheck;
pub mod time_response;

pub use campbell::Campbell;
pub use frequency_response::FrequencyResponse;
pub use harmonic_balance::HarmonicBalance;
pub use harmonic_response::HarmonicResponse;
pub use rapier_crosscheck::RapierCrosscheck;
pub use time_response::TimeResponse;

use crate::config::Config;
use serde::de::DeserializeOwned;
use serde::Serialize;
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
    /// What makes the results mislead if read alone (an unstable linear system, a growing
    /// motion): in `summary.json` (`warnings`), the report lines and on stderr.
    pub warnings: Vec<String>,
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
    /// [`Analysis::validate`] with the config the model was built from, for analyses that
    /// rebuild the model (a continuation in an excitation frequency, the rapier world).
    fn validate_in(&self, field: &str, config: &Config, model: &dyn Model) -> Result<()> {
        let _ = config;
        self.validate(field, model)
    }
    /// [`Analysis::run`] with the config the model was built from (what the runner calls).
    fn run_in(&self, config: &Config, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let _ = config;
        self.run(model, ctx)
    }
}

/// Splits an analysis table into its `name` and the library's parameter struct `T` (which
/// denies unknown fields itself): the analyses that wrap a library `Params` type use it, so
/// the config fields are exactly the library's.
pub fn split_named<T: DeserializeOwned>(
    mut table: toml::Table,
) -> std::result::Result<(String, T), String> {
    let name = match table.remove("name") {
        Some(toml::Value::String(s)) => s,
        Some(v) => {
            return Err(format!(
                "invalid type: {} for `name`, expected a string",
                v.type_str()
            ))
        }
        None => {
            // An unknown field is reported before a missing name, as serde would.
            let params =
                T::deserialize(toml::Value::Table(table)).map_err(|e| e.message().to_string());
            return Err(params
                .err()
                .unwrap_or_else(|| "missing field `name`".into()));
        }
    };
    let params = T::deserialize(toml::Value::Table(table)).map_err(|e| e.message().to_string())?;
    Ok((name, params))
}

/// The table of `params` with `name` added (the inverse of [`split_named`]).
pub fn named_table<T: Serialize>(
    name: &str,
    params: &T,
) -> std::result::Result<toml::Table, String> {
    let mut t = toml::Table::try_from(params).map_err(|e| e.to_string())?;
    t.insert("name".into(), toml::Value::String(name.to_string()));
    Ok(t)
}

/// `Serialize` and `Deserialize` for an analysis struct `{ name: String, params: P }` through
/// [`split_named`] / [`named_table`].
macro_rules! named_params_serde {
    ($ty:ident, $params:ty) => {
        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(
                &self,
                s: S,
            ) -> std::result::Result<S::Ok, S::Error> {
                use serde::ser::Error as _;
                super::named_table(&self.name, &self.params)
                    .map_err(S::Error::custom)?
                    .serialize(s)
            }
        }
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(
                d: D,
            ) -> std::result::Result<Self, D::Error> {
                use serde::de::Error as _;
                let table = toml::Table::deserialize(d)?;
                let (name, params) =
                    super::split_named::<$params>(table).map_err(D::Error::custom)?;
                Ok($ty { name, params })
            }
        }
    };
}
pub(crate) use named_params_serde;
