//! Analyses a config runs: `[[analyses]]` tables, each a plugin named by `type`.
//!
//! An analysis is one file here: its parameter struct (public fields, units in the doc
//! comments, `deny_unknown_fields`), its [`Analysis`] impl registered with
//! `#[typetag::serde(name = "...")]`, and its unit tests. It does its numerics through
//! `whirl-core` and returns everything in memory ([`AnalysisOutput`]): the runner writes the
//! files only once every analysis has succeeded. Add a type by adding a file, a `mod` line
//! below and its entry in [`crate::plugins`] (a test checks the table against the registry).

pub mod campbell;
pub mod critical_speed_map;
pub mod frequency_response;
pub mod harmonic_balance;
pub mod harmonic_response;
pub mod mode_shapes;
pub mod monte_carlo;
pub mod operating_point;
pub mod random_response;
pub mod rapier_crosscheck;
pub mod response_spectrum;
pub mod run_up;
pub mod static_equilibrium;
pub mod time_response;
pub mod unbalance_response;

pub use campbell::Campbell;
pub use critical_speed_map::CriticalSpeedMap;
pub use frequency_response::FrequencyResponse;
pub use harmonic_balance::HarmonicBalance;
pub use harmonic_response::HarmonicResponse;
pub use mode_shapes::ModeShapes;
pub use monte_carlo::MonteCarlo;
pub use random_response::RandomResponse;
pub use rapier_crosscheck::RapierCrosscheck;
pub use response_spectrum::ResponseSpectrum;
pub use run_up::RunUp;
pub use static_equilibrium::StaticEquilibrium;
pub use time_response::TimeResponse;
pub use unbalance_response::UnbalanceResponse;

use crate::config::Config;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};
use std::fmt::Debug;
use whirl_core::{Budget, Model, Result};

/// Settings the runner passes to every analysis.
#[derive(Clone, Debug, Default)]
pub struct Context {
    /// Show progress bars for long sweeps (on stderr, and only on a terminal).
    pub progress: bool,
    /// Render SVG and PNG plots.
    pub plots: bool,
    /// The memory and output one analysis may use (`--max-output-mb`, default 2000 MB):
    /// [`Analysis::check_budget`] refuses a config above it before anything runs.
    pub budget: Budget,
    /// Report vibration amplitudes peak to peak (`--peak-to-peak`): analyses that honour it
    /// (unbalance_response) double them and say so in their column names (`_pkpk_m`).
    pub peak_to_peak: bool,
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
    /// Why the result is incomplete (a continuation stopped by `max_points` before `stop`), or
    /// `None`. The files are still written; `summary.json` says `"complete": false` and the CLI
    /// exits with its own code unless `--allow-incomplete` is given.
    pub incomplete: Option<String>,
    /// What makes the results mislead if read alone (an unstable linear system, a growing
    /// motion): in `summary.json` (`warnings`), the report lines and on stderr.
    pub warnings: Vec<String>,
}

impl AnalysisOutput {
    /// Adds a file.
    pub fn file(&mut self, name: String, bytes: Vec<u8>) {
        self.files.push(OutputFile { name, bytes });
    }

    /// Inserts `value` into the summary under `key`, refusing NaN and inf anywhere in it
    /// (see [`summary_value`]).
    pub fn set<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<()> {
        let v = summary_value(key, value)?;
        self.summary.insert(key.to_string(), v);
        Ok(())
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

/// `value` as JSON for `summary.json`, or an error naming the first NaN or inf in it
/// (`summary.json: amax.disk is NaN`). serde_json turns a non-finite float into `null` without
/// a word; this looks at the floats before that happens (through `serde-value`, which keeps
/// them as they are), so summary figures go through here ([`AnalysisOutput::set`]).
pub fn summary_value<T: Serialize + ?Sized>(what: &str, value: &T) -> Result<Value> {
    let raw = serde_value::to_value(value)
        .map_err(|e| whirl_core::Error::numerical(crate::output::SUMMARY, e.to_string()))?;
    if let Some((path, v)) = non_finite_in(&raw, what) {
        return Err(whirl_core::Error::numerical(
            crate::output::SUMMARY,
            format!(
                "{path} is {} (no NaN or inf is ever written)",
                crate::output::non_finite_name(v)
            ),
        ));
    }
    serde_json::to_value(value)
        .map_err(|e| whirl_core::Error::numerical(crate::output::SUMMARY, e.to_string()))
}

/// The path and value of the first non-finite float in `v` (`path` names `v` itself).
fn non_finite_in(v: &serde_value::Value, path: &str) -> Option<(String, f64)> {
    use serde_value::Value as V;
    match v {
        V::F64(x) if !x.is_finite() => Some((path.to_string(), *x)),
        V::F32(x) if !x.is_finite() => Some((path.to_string(), f64::from(*x))),
        V::Option(Some(b)) | V::Newtype(b) => non_finite_in(b, path),
        V::Seq(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, x)| non_finite_in(x, &format!("{path}[{i}]"))),
        V::Map(m) => m.iter().find_map(|(k, x)| {
            let key = match k {
                V::String(s) => s.clone(),
                other => format!("{other:?}"),
            };
            let at = if path.is_empty() {
                key
            } else {
                format!("{path}.{key}")
            };
            non_finite_in(x, &at)
        }),
        _ => None,
    }
}

/// Puts a reduced model's error against the full model into an analysis's output: the
/// summary's `reduction` entry, a note and a report line ([`whirl_core::reduction`]).
pub fn add_reduction(
    out: &mut AnalysisOutput,
    reduced: &whirl_core::reduction::Reduced,
) -> Result<()> {
    let r = reduced.report();
    out.set("reduction", r)?;
    let freq = match (r.frequencies.first(), r.frequencies.last()) {
        (Some(a), Some(b)) => format!(
            "natural-frequency error {:.2e} at {:.2} Hz (the first) to {:.2e} at {:.2} Hz ({} frequencies)",
            a.relative_error,
            a.full_hz,
            b.relative_error,
            b.full_hz,
            r.frequencies.len()
        ),
        _ => "natural frequencies not compared (the linearised model is not restrained)".into(),
    };
    let line = format!(
        "reduced model: {} to {} DOFs ({} boundary, {} modes, {} static vectors); {freq}; static response error {}",
        r.full_dofs,
        r.reduced_dofs,
        r.boundary_dofs.len(),
        r.modes,
        r.static_vectors,
        r.static_relative_error
            .map_or("not computed".to_string(), |e| format!("{e:.2e}")),
    );
    out.notes.push(line.clone());
    out.report.push(line);
    Ok(())
}

/// `<stem>.svg` and `<stem>.png`, the files of [`AnalysisOutput::plot`].
pub fn plot_files(stem: &str) -> [String; 2] {
    [format!("{stem}.svg"), format!("{stem}.png")]
}

/// The usual file list of an analysis named `name`: `<name><suffix>.csv` for each of `csvs`,
/// then, with plots on, `<name><suffix>.svg` and `.png` for each of `plots` (`""` is the bare
/// name).
pub fn files_of(name: &str, csvs: &[&str], plots: &[&str], ctx: &Context) -> Vec<String> {
    let mut v: Vec<String> = csvs.iter().map(|s| format!("{name}{s}.csv")).collect();
    if ctx.plots {
        v.extend(plots.iter().flat_map(|s| plot_files(&format!("{name}{s}"))));
    }
    v
}

whirl_core::plugin_trait_schema!(Analysis, Analysis, "Analysis");

/// A `#[schemars(transform = ...)]` for the tables that are `name` plus a library parameter
/// struct `P` (flattened): the field order `name`, then `P`'s.
pub fn named_order<P: serde::de::DeserializeOwned>(schema: &mut schemars::Schema) {
    let mut order = vec!["name"];
    order.extend(whirl_core::plugin::serde_fields::<P>().unwrap_or_default());
    schema.insert("x-order".into(), order.into());
}

/// An analysis of a model: an `[[analyses]]` table with a `name` (naming its output files) and
/// a `type`.
#[typetag::serde(tag = "type")]
pub trait Analysis: Send + Sync + Debug {
    /// The `name` field.
    fn name(&self) -> &str;
    /// The names of the files [`Analysis::run`] writes with these settings (`ctx.plots`), known
    /// before it runs: [`Config::build`] refuses two analyses that would write the same file,
    /// and the runner refuses an output with a file not in this list.
    fn output_files(&self, ctx: &Context) -> Vec<String>;
    /// Checks the fields against the built model before anything runs; `field` is this
    /// table's config path (`analyses[1]`) and errors name `field.<field>`.
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()>;
    /// Estimates, with checked arithmetic, the sizes the config derives (samples, points,
    /// steps) and the memory and output they take, and refuses one above `budget` (or above a
    /// count limit such as a solver's `max_steps`) before anything is allocated, with one line
    /// naming the field, the number and the limit ([`whirl_core::budget`]). Called after
    /// [`Analysis::validate`], by `whirl check` as by `whirl run`.
    fn check_budget(&self, field: &str, model: &dyn Model, budget: &Budget) -> Result<()>;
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

/// Refuses two analyses that would write the same file (or `summary.json`), naming both:
/// `analyses[1].name: "a_fft" would write a_fft.csv, which analyses[0] ("a", time_response)
/// also writes`. Checked with the plots on, so a config that passes is free of collisions with
/// and without `--no-plots`.
pub fn check_collisions(analyses: &[Box<dyn Analysis>]) -> Result<()> {
    let ctx = Context {
        plots: true,
        ..Default::default()
    };
    let mut owner: std::collections::HashMap<String, usize> = Default::default();
    for (i, a) in analyses.iter().enumerate() {
        let field = format!("analyses[{i}].name");
        for f in a.output_files(&ctx) {
            if f == crate::output::SUMMARY {
                return Err(whirl_core::Error::invalid(
                    field,
                    format!(
                        "\"{}\" would write {f}, which is the run's own summary",
                        a.name()
                    ),
                ));
            }
            match owner.get(&f) {
                Some(&j) if j != i => {
                    let o = &analyses[j];
                    return Err(whirl_core::Error::invalid(
                        field,
                        format!(
                            "\"{}\" would write {f}, which analyses[{j}] (\"{}\", {}) also writes",
                            a.name(),
                            o.name(),
                            o.typetag_name()
                        ),
                    ));
                }
                _ => {
                    owner.insert(f, i);
                }
            }
        }
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_values_refuse_nan_and_inf_that_serde_json_would_make_null() {
        // What the net is for: serde_json writes NaN as null without a word.
        assert_eq!(serde_json::json!(f64::NAN), Value::Null);
        let mut out = AnalysisOutput::default();
        out.set("amax", &[("disk", 1e-6), ("left", 2e-6)]).unwrap();
        assert_eq!(
            out.summary["amax"],
            serde_json::json!([["disk", 1e-6], ["left", 2e-6]])
        );
        let mut m = std::collections::BTreeMap::new();
        m.insert("disk", vec![Some(1.0), None, Some(f64::INFINITY)]);
        let e = out.set("amax", &m).unwrap_err();
        assert_eq!(
            e.to_string(),
            "summary.json: amax.disk[2] is inf (no NaN or inf is ever written)"
        );
        let e = summary_value("leading_multiplier", &Some(f64::NAN)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "summary.json: leading_multiplier is NaN (no NaN or inf is ever written)"
        );
        assert_eq!(summary_value("x", &None::<f64>).unwrap(), Value::Null);
        assert_eq!(
            summary_value("x", &-f32::INFINITY).unwrap_err().to_string(),
            "summary.json: x is -inf (no NaN or inf is ever written)"
        );
    }

    #[test]
    fn file_lists_follow_the_name_and_the_plots() {
        let on = Context {
            plots: true,
            ..Default::default()
        };
        assert_eq!(
            files_of("a", &["", "_fft"], &["_orbit"], &on),
            ["a.csv", "a_fft.csv", "a_orbit.svg", "a_orbit.png"]
        );
        assert_eq!(
            files_of("a", &["", "_fft"], &["_orbit"], &Context::default()),
            ["a.csv", "a_fft.csv"]
        );
    }
}
