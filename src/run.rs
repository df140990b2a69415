//! Running a config: parse, build, run every analysis in memory, then write all files.
//!
//! Nothing is written unless every analysis succeeded, wrote only the files it declared
//! ([`crate::analyses::Analysis::output_files`]) and put no NaN or inf into a CSV; the files
//! then go out all or nothing, `summary.json` last ([`crate::output::write_all`]).
//! `summary.json` lists every file of the run and has one entry per analysis name:
//!
//! ```json
//! { "whirl_version": "...", "config": "...", "model": "...",
//!   "model_config": { "model": { "type": "rigid_rotor", ... }, "excitations": [...] },
//!   "parameters": [{ "name": "speed", "unit": "rad/s", "value": 104.7, "meaning": "..." }, ...],
//!   "excitations": ["..."],
//!   "files": ["<name>.csv", ...],
//!   "analyses": { "<name>": { "type": "campbell", "wall_time_s": 0.01, "complete": true,
//!                             "files": ["<name>.csv", ...],
//!                             "columns": { "<name>.csv": { "speed_rpm": "rpm", ... } },
//!                             "notes": [...], "warnings": [...], ... } } }
//! ```
//!
//! where `model_config` is the config's `[model]` and `[[excitations]]` as parsed (defaults
//! filled in, config units), `parameters` the built model's named parameters in SI
//! ([`whirl_core::Model::parameters`]), `columns` the unit of every column of every CSV
//! ([`crate::columns`]: `"-"` dimensionless, `"text"` a text column) and `...` the analysis'
//! own figures (critical speeds, peaks, amplitudes); an incomplete analysis has
//! `"complete": false` and `"incomplete": "<why>"`.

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
    /// One line per incomplete analysis: `analyses[0] ("fold"): <why>`.
    pub incomplete: Vec<String>,
    /// The analyses' warnings, each `<name>: <warning>` (the CLI prints them on stderr).
    pub warnings: Vec<String>,
}

/// Checks what analysis `i` produced before anything is written: only the files it declared
/// for `ctx`, and no NaN or inf in any of its CSVs (`analyses[0] ("h"): h.csv column
/// amplitude_m row 3 is NaN: ...`, the row counted from 1 after the header).
pub fn check_output(
    i: usize,
    analysis: &dyn crate::analyses::Analysis,
    out: &crate::analyses::AnalysisOutput,
    ctx: &Context,
) -> Result<()> {
    let context = format!("analyses[{i}] (\"{}\")", analysis.name());
    let declared = analysis.output_files(ctx);
    for f in &out.files {
        if !declared.contains(&f.name) {
            return Err(Error::numerical(
                context,
                format!(
                    "produced {}, which is not among the files it declares ({}): a bug in whirl; nothing was written",
                    f.name,
                    declared.join(", ")
                ),
            ));
        }
        if f.name.ends_with(".csv") {
            if let Some((col, row, v)) = crate::output::first_non_finite(&f.bytes) {
                return Err(Error::numerical(
                    context,
                    format!(
                        "{} column {col} row {row} is {}: no NaN or inf is ever written; nothing was written",
                        f.name,
                        crate::output::non_finite_name(v)
                    ),
                ));
            }
        }
    }
    Ok(())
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
    let started = std::time::SystemTime::now();
    let model = config.build_within(&ctx.budget)?;
    let mut report = RunReport::default();
    let mut entries = Map::new();
    for (i, a) in config.analyses.iter().enumerate() {
        crate::progress::report(
            &format!("analyses[{i}] (\"{}\", {})", a.name(), a.typetag_name()),
            i as u64,
            config.analyses.len() as u64,
        );
        let t0 = Instant::now();
        let out = a
            .run_in(config, model.as_ref(), ctx)
            .map_err(|e| in_analysis(i, a.name(), e))?;
        check_output(i, a.as_ref(), &out, ctx)?;
        let secs = t0.elapsed().as_secs_f64();
        let mut entry = Map::new();
        entry.insert("type".into(), json!(a.typetag_name()));
        entry.insert("wall_time_s".into(), json!(secs));
        entry.insert(
            "files".into(),
            json!(out.files.iter().map(|f| f.name.clone()).collect::<Vec<_>>()),
        );
        entry.insert("columns".into(), crate::columns::units_json(&out.files));
        entry.insert("notes".into(), json!(out.notes));
        entry.insert("warnings".into(), json!(out.warnings));
        for (k, v) in out.summary {
            entry.insert(k, v);
        }
        entry.insert("complete".into(), json!(out.incomplete.is_none()));
        if let Some(why) = &out.incomplete {
            entry.insert("incomplete".into(), json!(why));
            report.incomplete.push(format!(
                "analyses[{i}] (\"{}\"): incomplete: {why}",
                a.name()
            ));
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
        "started_utc": utc_iso8601(started),
        "config": source,
        "model": config.model.describe(),
        "model_config": model_config_json(config)?,
        "parameters": parameters_json(model.as_ref())?,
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

/// The `[model]` table as parsed (its `type` and every field, defaults filled in, in the
/// config's units: `speed_rpm` in rpm), and the `[[excitations]]` likewise.
fn model_config_json(config: &Config) -> Result<Value> {
    let model = crate::analyses::summary_value("model_config", &config.model)?;
    let excitations = config
        .excitations
        .iter()
        .enumerate()
        .map(|(i, e)| crate::analyses::summary_value(&format!("model_config.excitations[{i}]"), e))
        .collect::<Result<Vec<_>>>()?;
    Ok(json!({ "model": model, "excitations": excitations }))
}

/// The built model's named parameters ([`whirl_core::Model::parameters`]), SI: `name`,
/// `unit`, `value`, `meaning` each.
fn parameters_json(model: &dyn whirl_core::Model) -> Result<Value> {
    let list: Vec<Value> = model
        .parameters()
        .iter()
        .map(|p| json!({ "name": p.name, "unit": p.unit, "value": p.value, "meaning": p.meaning }))
        .collect();
    crate::analyses::summary_value("parameters", &list)
}

/// Writes the report's files into `out_dir`, all or nothing, after adding the list of every
/// file to `summary.json` (its `files`).
pub fn write(report: &mut RunReport, out_dir: &Path) -> Result<()> {
    add_file_list(report)?;
    report.written = crate::output::write_all(out_dir, &report.files)?;
    Ok(())
}

/// `time` as `YYYY-MM-DDTHH:MM:SSZ` (UTC; the civil date from the day count as in Hinnant,
/// "chrono-Compatible Low-Level Date Algorithms", `civil_from_days`).
pub fn utc_iso8601(time: std::time::SystemTime) -> String {
    let secs = time
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Reads the config at `path`, runs it and writes the outputs into `out_dir`.
pub fn run_file(path: &Path, out_dir: &Path, ctx: &Context) -> Result<RunReport> {
    run_file_with(path, out_dir, ctx, false)
}

/// [`run_file`], and with `html_report` the HTML report of the run ([`crate::report`]) among
/// its files: `report.html`, declared in `summary.json` and committed with the rest.
/// `summary.json` holds the config's text (`config_text`) either way.
pub fn run_file_with(
    path: &Path,
    out_dir: &Path,
    ctx: &Context,
    html_report: bool,
) -> Result<RunReport> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: shown.clone(),
        message: format!(
            "cannot read the config file: {}",
            crate::config::io_reason(&e)
        ),
    })?;
    // Files an excitation names are relative to the config file's directory.
    let dir = path.parent().unwrap_or(Path::new(""));
    let config = Config::parse_in(&text, &shown, dir)?;
    let mut report = run_config(&config, &shown, ctx)?;
    add_config_text(&mut report, &text)?;
    if html_report {
        report.files.push(OutputFile {
            name: crate::report::REPORT.into(),
            bytes: Vec::new(),
        });
        add_file_list(&mut report)?;
        let summary = report
            .files
            .iter()
            .find(|f| f.name == crate::output::SUMMARY)
            .and_then(|f| serde_json::from_slice::<Value>(&f.bytes).ok())
            .unwrap_or(Value::Null);
        let html = crate::report::render(&summary, &crate::report::Memory(&report.files), "");
        if let Some(f) = report
            .files
            .iter_mut()
            .find(|f| f.name == crate::report::REPORT)
        {
            f.bytes = html.into_bytes();
        }
    }
    write(&mut report, out_dir)?;
    Ok(report)
}

/// Records the config's text in the report's `summary.json` (`config_text`), as a run of a
/// config file does (the HTML report shows it).
pub fn add_config_text(report: &mut RunReport, text: &str) -> Result<()> {
    edit_summary(report, |m| {
        m.insert("config_text".into(), json!(text));
    })
}

/// Applies `edit` to the top-level object of the report's `summary.json`.
fn edit_summary(report: &mut RunReport, edit: impl FnOnce(&mut Map<String, Value>)) -> Result<()> {
    if let Some(f) = report
        .files
        .iter_mut()
        .find(|f| f.name == crate::output::SUMMARY)
    {
        let mut v: Value = serde_json::from_slice(&f.bytes)
            .map_err(|e| Error::numerical(crate::output::SUMMARY, e.to_string()))?;
        if let Some(m) = v.as_object_mut() {
            edit(m);
        }
        let text = serde_json::to_string_pretty(&v)
            .map_err(|e| Error::numerical(crate::output::SUMMARY, e.to_string()))?;
        f.bytes = (text + "\n").into_bytes();
    }
    Ok(())
}

/// Adds the list of every file of the report but `summary.json` to it (its `files`).
fn add_file_list(report: &mut RunReport) -> Result<()> {
    let names: Vec<String> = report
        .files
        .iter()
        .map(|f| f.name.clone())
        .filter(|n| n != crate::output::SUMMARY)
        .collect();
    edit_summary(report, |m| {
        m.insert("files".into(), json!(names));
    })
}

/// Parses and validates the config at `path` (model, excitations, every analysis) without
/// running anything, the sizes against `budget`; returns a one-line description of what it
/// would run.
pub fn check_file(path: &Path, budget: &whirl_core::Budget) -> Result<String> {
    let config = Config::read(path)?;
    config.build_within(budget)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyses::{AnalysisOutput, Campbell};
    use whirl_core::Values;

    fn campbell(name: &str) -> Campbell {
        Campbell {
            name: name.into(),
            speeds_rpm: Values::List(vec![0.0]),
            damped: true,
            modes: None,
            operating_point: Default::default(),
        }
    }

    fn output(files: &[(&str, &str)]) -> AnalysisOutput {
        let mut out = AnalysisOutput::default();
        for (n, text) in files {
            out.file(n.to_string(), text.as_bytes().to_vec());
        }
        out
    }

    static PLOTS: std::sync::LazyLock<Context> = std::sync::LazyLock::new(|| Context {
        progress: false,
        plots: true,
        budget: whirl_core::Budget::default(),
        peak_to_peak: false,
    });

    #[test]
    fn a_non_finite_csv_cell_is_refused_naming_file_column_and_row() {
        let a = campbell("h");
        let csv = "speed_rpm,whirl_1,amplitude_m\n0,forward,1e-6\n100,\"back, ward\",2e-6\n200,backward,NaN\n";
        let e = check_output(0, &a, &output(&[("h.csv", csv)]), &PLOTS).unwrap_err();
        assert_eq!(
            e.to_string(),
            "analyses[0] (\"h\"): h.csv column amplitude_m row 3 is NaN: no NaN or inf is ever written; nothing was written"
        );
        for (cell, shown) in [
            ("inf", "inf"),
            ("-inf", "-inf"),
            ("-Infinity", "-inf"),
            ("nan", "NaN"),
            ("1e400", "inf"),
            ("-2.5E+309", "-inf"),
        ] {
            let csv = format!("t_s,x\n0,1\n1,2\n{cell},3\n");
            let e = check_output(2, &a, &output(&[("h.csv", &csv)]), &PLOTS).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("analyses[2] (\"h\"): h.csv column t_s row 3 is {shown}: no NaN or inf is ever written; nothing was written")
            );
        }
        // Finite numbers, names, empty cells and the plots pass.
        let ok = output(&[
            (
                "h.csv",
                "a,b,c\n1e308,-0,\n,x,nano\n1.7e-308,1e-400,-9.9e99\n",
            ),
            ("h.svg", "<svg>NaN</svg>"),
        ]);
        check_output(0, &a, &ok, &PLOTS).unwrap();
    }

    #[test]
    fn utc_dates_are_civil() {
        let at = |s: u64| utc_iso8601(std::time::UNIX_EPOCH + std::time::Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century leap year) and 2026-12-22 10:35:07.
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(1_797_935_707), "2026-12-22T10:35:07Z");
    }

    #[test]
    fn a_file_the_analysis_did_not_declare_is_refused() {
        let a = campbell("h");
        let e = check_output(1, &a, &output(&[("h_extra.csv", "a\n1\n")]), &PLOTS).unwrap_err();
        assert!(
            e.to_string().starts_with(
                "analyses[1] (\"h\"): produced h_extra.csv, which is not among the files it declares (h.csv, h_long.csv, h.svg, h.png, h_stability.svg, h_stability.png)"
            ),
            "{e}"
        );
        // Plots declared only when they are on.
        let no_plots = Context::default();
        assert!(check_output(0, &a, &output(&[("h.svg", "")]), &no_plots).is_err());
        assert!(check_output(0, &a, &output(&[("h.svg", "")]), &PLOTS).is_ok());
    }
}
