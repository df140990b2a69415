//! Running a config: parse, build, run every analysis in memory, then write all files.
//!
//! Nothing is written unless every analysis succeeded; the files then go out atomically
//! ([`crate::output::write_all`]). `summary.json` has one entry per analysis name:
//!
//! ```json
//! { "whirl_version": "...", "config": "...", "model": "...", "excitations": ["..."],
//!   "analyses": { "<name>": { "type": "campbell", "wall_time_s": 0.01,
//!                             "files": ["<name>.csv", ...], "notes": [...],
//!                             "warnings": [...], ... } } }
//! ```
//!
//! where `...` are the analysis' own figures (critical speeds, peaks, amplitudes).

use crate::analyses::{Context, OutputFile};
use crate::config::Config;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;
use whirl_core::{Error, Result};

/// What a run produced.
#[derive(Clone, Debug, Default)]
pub struct RunReport {
    /// The files, in memory.
    pub files: Vec<OutputFile>,
    /// Lines for the terminal: per analysis its name, type, time and own report.
    pub lines: Vec<String>,
    /// The paths written (empty until [`write`]).
    pub written: Vec<PathBuf>,
    /// The analyses' warnings, each `<name>: <warning>` (the CLI prints them on stderr).
    pub warnings: Vec<String>,
}

/// Prefixes an error with the analysis it came from.
fn in_analysis(i: usize, name: &str, e: Error) -> Error {
    let ctx = format!("analyses[{i}] (\"{name}\")");
    match e {
        Error::Invalid { field, message } => Error::Invalid {
            field: if field.starts_with("analyses[") {
                field
            } else {
                format!("{ctx}: {field}")
            },
            message,
        },
        Error::NotApplicable { analysis, message } => Error::NotApplicable {
            analysis: format!("{ctx}: {analysis}"),
            message,
        },
        Error::Numerical { context, message } => Error::Numerical {
            context: format!("{ctx}: {context}"),
            message,
        },
        other => other,
    }
}

/// Runs every analysis of `config` in memory; `source` names the config in `summary.json`.
pub fn run_config(config: &Config, source: &str, ctx: &Context) -> Result<RunReport> {
    let model = config.build()?;
    let mut report = RunReport::default();
    let mut entries = Map::new();
    for (i, a) in config.analyses.iter().enumerate() {
        let t0 = Instant::now();
        let out = a
            .run_in(config, model.as_ref(), ctx)
            .map_err(|e| in_analysis(i, a.name(), e))?;
        let secs = t0.elapsed().as_secs_f64();
        let mut entry = Map::new();
        entry.insert("type".into(), json!(a.typetag_name()));
        entry.insert("wall_time_s".into(), json!(secs));
        entry.insert(
            "files".into(),
            json!(out.files.iter().map(|f| f.name.clone()).collect::<Vec<_>>()),
        );
        entry.insert("notes".into(), json!(out.notes));
        entry.insert("warnings".into(), json!(out.warnings));
        for (k, v) in out.summary {
            entry.insert(k, v);
        }
        entries.insert(a.name().to_string(), Value::Object(entry));
        report.lines.push(format!(
            "{} ({}, {:.3} s)",
            a.name(),
            a.typetag_name(),
            secs
        ));
        report
            .lines
            .extend(out.report.iter().map(|l| format!("  {l}")));
        report
            .lines
            .extend(out.notes.iter().map(|l| format!("  note: {l}")));
        report
            .lines
            .extend(out.warnings.iter().map(|l| format!("  warning: {l}")));
        report
            .warnings
            .extend(out.warnings.iter().map(|l| format!("{}: {l}", a.name())));
        report.files.extend(out.files);
    }
    let summary = json!({
        "whirl_version": env!("CARGO_PKG_VERSION"),
        "config": source,
        "model": config.model.describe(),
        "excitations": config.excitations.iter().map(|e| e.describe()).collect::<Vec<_>>(),
        "analyses": entries,
    });
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::numerical("summary.json", e.to_string()))?;
    report.files.push(OutputFile {
        name: "summary.json".into(),
        bytes: (text + "\n").into_bytes(),
    });
    Ok(report)
}

/// Writes the report's files into `out_dir`, all or nothing.
pub fn write(report: &mut RunReport, out_dir: &Path) -> Result<()> {
    report.written = crate::output::write_all(out_dir, &report.files)?;
    Ok(())
}

/// Reads the config at `path`, runs it and writes the outputs into `out_dir`.
pub fn run_file(path: &Path, out_dir: &Path, ctx: &Context) -> Result<RunReport> {
    let config = Config::read(path)?;
    let mut report = run_config(&config, &path.display().to_string(), ctx)?;
    write(&mut report, out_dir)?;
    Ok(report)
}

/// Parses and validates the config at `path` (model, excitations, every analysis) without
/// running anything; returns a one-line description of what it would run.
pub fn check_file(path: &Path) -> Result<String> {
    let config = Config::read(path)?;
    config.build()?;
    Ok(format!(
        "{}: ok: {}; {} excitation(s); analyses: {}",
        path.display(),
        config.model.describe(),
        config.excitations.len(),
        config
            .analyses
            .iter()
            .map(|a| format!("{} ({})", a.name(), a.typetag_name()))
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// The config's `rapier_crosscheck` analysis (the first), or the defaults named `crosscheck`.
fn crosscheck_of(config: &Config) -> Result<crate::analyses::RapierCrosscheck> {
    use crate::analyses::RapierCrosscheck;
    for a in &config.analyses {
        if a.typetag_name() == "rapier_crosscheck" {
            let mut t = toml::Table::try_from(a.as_ref())
                .map_err(|e| Error::numerical("rapier_crosscheck", e.to_string()))?;
            t.remove("type");
            return toml::Value::Table(t)
                .try_into::<RapierCrosscheck>()
                .map_err(|e| Error::numerical("rapier_crosscheck", e.to_string()));
        }
    }
    Ok(RapierCrosscheck::with_defaults("crosscheck"))
}

/// `whirl crosscheck`: runs only the rapier cross-check on the model and excitations of the
/// config at `path` (its `rapier_crosscheck` table if it has one, else the defaults) and writes
/// `<name>.csv`, the plot and `summary.json` into `out_dir`.
pub fn crosscheck_file(path: &Path, out_dir: &Path, ctx: &Context) -> Result<RunReport> {
    let config = Config::read(path)?;
    let rc = crosscheck_of(&config)?;
    let only = Config {
        model: config.model,
        excitations: config.excitations,
        analyses: vec![Box::new(rc)],
    };
    let mut report = run_config(&only, &path.display().to_string(), ctx)?;
    write(&mut report, out_dir)?;
    Ok(report)
}
