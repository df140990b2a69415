//! `whirl._whirl`, the extension module of the Python package (`python/whirl/` is the pure-Python
//! part: the `Result` class, numpy and pandas conversion, the `Model` helpers).
//!
//! Everything here is compiled only with the `extension-module` feature, which maturin turns on
//! (`python/pyproject.toml`), so `cargo test --workspace` never builds PyO3 nor links libpython.
//!
//! A run goes on a worker thread with the GIL released ([`Python::detach`]); the calling thread
//! waits for it in slices of [`POLL`], checking for signals between them
//! ([`Python::check_signals`]): on Ctrl-C it sets [`whirl_core::cancel`]'s flag, waits for the
//! worker (the solver driver and the long per-speed loops check the flag) and raises the
//! `KeyboardInterrupt`. The same thread forwards the run's progress ([`whirl::progress::Hook`])
//! to a Python callable between slices, so the callable runs with the GIL on the caller's thread.
#![cfg(feature = "extension-module")]

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use whirl::analyses::Context;
use whirl::Config;
use whirl_core::{Budget, Error};

/// How often the waiting thread checks for Ctrl-C and forwards progress.
const POLL: Duration = Duration::from_millis(50);

/// Where a failure happened: a config error (parsing, validation, sizes: `whirl.ConfigError`)
/// or a run or write failure (`whirl.WhirlError`).
enum Failure {
    Config(String),
    Run(String),
}

/// The CLI's one line for `e` (`whirl: error: <this>`): whitespace collapsed as `cli::main` does.
fn one_line(e: &Error) -> String {
    e.to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// The error of a run: field errors (`Invalid`, `NotApplicable`) are config errors wherever they
/// arise, the rest are run failures.
fn run_failure(e: Error) -> Failure {
    match e {
        Error::Invalid { .. } | Error::NotApplicable { .. } => Failure::Config(one_line(&e)),
        other => Failure::Run(one_line(&other)),
    }
}

/// The source of a config: a file (relative paths inside it resolve as the CLI resolves them)
/// or TOML text (`name` shown in messages; relative paths from the working directory).
enum Source {
    Path(PathBuf),
    Text { text: String, name: String },
}

impl Source {
    fn new(kind: &str, source: String, name: Option<String>) -> PyResult<Source> {
        match kind {
            "path" => Ok(Source::Path(PathBuf::from(source))),
            "text" => Ok(Source::Text {
                text: source,
                name: name.unwrap_or_else(|| "<config>".into()),
            }),
            other => Err(pyo3::exceptions::PyValueError::new_err(format!(
                "source kind must be \"path\" or \"text\", got {other:?}"
            ))),
        }
    }

    fn parse(&self) -> Result<(Config, String), Failure> {
        match self {
            Source::Path(p) => Config::read(p)
                .map(|c| (c, p.display().to_string()))
                .map_err(|e| Failure::Config(one_line(&e))),
            Source::Text { text, name } => Config::parse(text, name)
                .map(|c| (c, name.clone()))
                .map_err(|e| Failure::Config(one_line(&e))),
        }
    }
}

/// What a run hands back to Python.
struct Outcome {
    files: Vec<(String, Vec<u8>)>,
    lines: Vec<String>,
    warnings: Vec<String>,
    incomplete: Vec<String>,
    written: Vec<PathBuf>,
}

fn run_source(source: &Source, out: Option<&Path>, ctx: &Context) -> Result<Outcome, Failure> {
    let (config, shown) = source.parse()?;
    config
        .build_within(&ctx.budget)
        .map_err(|e| Failure::Config(one_line(&e)))?;
    let mut report = whirl::run_config(&config, &shown, ctx).map_err(run_failure)?;
    // summary.json as the CLI writes it: with the config's text.
    let text = match source {
        Source::Path(p) => std::fs::read_to_string(p).ok(),
        Source::Text { text, .. } => Some(text.clone()),
    };
    if let Some(text) = text {
        whirl::run::add_config_text(&mut report, &text).map_err(|e| Failure::Run(one_line(&e)))?;
    }
    if let Some(dir) = out {
        whirl::run::write(&mut report, dir).map_err(|e| Failure::Run(one_line(&e)))?;
    }
    Ok(Outcome {
        files: report
            .files
            .into_iter()
            .map(|f| (f.name, f.bytes))
            .collect(),
        lines: report.lines,
        warnings: report.warnings,
        incomplete: report.incomplete,
        written: report.written,
    })
}

/// The progress reports of the worker not yet forwarded: `(label, done, total)`, consecutive
/// reports of one bar coalesced into its latest (an analysis start is never dropped).
type Shared = Arc<Mutex<Vec<(String, u64, u64)>>>;

/// Runs `work` on a worker thread with the GIL released, forwarding progress to `progress`
/// and turning Ctrl-C into a cancellation (see the module doc).
fn in_worker<T: Send + 'static>(
    py: Python<'_>,
    progress: Option<Bound<'_, PyAny>>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let shared: Shared = Arc::new(Mutex::new(Vec::new()));
    let hook_state = shared.clone();
    let hook: whirl::progress::Hook = Arc::new(move |label: &str, done: u64, total: u64| {
        if let Ok(mut q) = hook_state.lock() {
            match q.last_mut() {
                Some(last) if last.0 == label && !label.starts_with("analyses[") => {
                    last.1 = done;
                    last.2 = total;
                }
                _ => q.push((label.to_string(), done, total)),
            }
        }
    });
    let (tx, rx) = channel();
    // A Mutex makes the receiver Sync, which the GIL-free closures below need.
    let rx = Mutex::new(rx);
    let recv = |timeout: Option<Duration>| match rx.lock() {
        Ok(r) => match timeout {
            Some(t) => r.recv_timeout(t),
            None => r.recv().map_err(|_| RecvTimeoutError::Disconnected),
        },
        Err(_) => Err(RecvTimeoutError::Disconnected),
    };
    let worker = std::thread::Builder::new()
        .name("whirl-run".into())
        .spawn(move || {
            let r = whirl::progress::with_hook(hook, work);
            let _ = tx.send(r);
        })
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start the run thread: {e}"))
        })?;
    let forward = |_py: Python<'_>| -> PyResult<()> {
        let Some(cb) = &progress else { return Ok(()) };
        let reports = shared
            .lock()
            .map(|mut q| std::mem::take(&mut *q))
            .unwrap_or_default();
        for r in reports {
            cb.call1(r)?;
        }
        Ok(())
    };
    loop {
        match py.detach(|| recv(Some(POLL))) {
            Ok(r) => {
                let _ = worker.join();
                forward(py)?;
                return Ok(r);
            }
            Err(RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "the run thread ended without a result (a panic in whirl: a bug)",
                ));
            }
            Err(RecvTimeoutError::Timeout) => {
                let interrupted = py.check_signals().and_then(|()| forward(py));
                if let Err(e) = interrupted {
                    // Ctrl-C (or an exception in the progress callback): stop the run, wait for
                    // it, clear the flag, raise.
                    whirl_core::cancel::request();
                    let _ = py.detach(|| recv(None));
                    let _ = worker.join();
                    whirl_core::cancel::reset();
                    return Err(e);
                }
            }
        }
    }
}

/// Raises `whirl.errors.ConfigError` or `whirl.errors.WhirlError` with the CLI's one line.
fn raise(py: Python<'_>, f: Failure) -> PyErr {
    let (class, msg) = match f {
        Failure::Config(m) => ("ConfigError", m),
        Failure::Run(m) => ("WhirlError", m),
    };
    match py
        .import("whirl.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1((msg.clone(),)))
    {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => e,
    }
}

/// `_run(kind, source, name, out, plots, progress, max_output_mb, peak_to_peak)`: runs a config
/// (`kind` "path" or "text") and returns a dict: `files` (a list of `(name, bytes)`), `lines`,
/// `warnings`, `incomplete` and `written` (the paths, when `out` is given).
#[pyfunction]
#[pyo3(signature = (kind, source, name=None, out=None, plots=false, progress=None, max_output_mb=whirl_core::budget::DEFAULT_MAX_OUTPUT_MB, peak_to_peak=false))]
#[allow(clippy::too_many_arguments)]
fn _run<'py>(
    py: Python<'py>,
    kind: &str,
    source: String,
    name: Option<String>,
    out: Option<PathBuf>,
    plots: bool,
    progress: Option<Bound<'py, PyAny>>,
    max_output_mb: u64,
    peak_to_peak: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let source = Source::new(kind, source, name)?;
    let ctx = Context {
        progress: progress.is_some(),
        plots,
        budget: Budget::from_mb(max_output_mb),
        peak_to_peak,
    };
    let outcome = in_worker(py, progress, move || {
        run_source(&source, out.as_deref(), &ctx)
    })?
    .map_err(|f| raise(py, f))?;
    if whirl_core::cancel::requested() {
        return Err(PyKeyboardInterrupt::new_err(whirl_core::cancel::MESSAGE));
    }
    let d = PyDict::new(py);
    let files = PyList::empty(py);
    for (n, b) in &outcome.files {
        files.append((n, PyBytes::new(py, b)))?;
    }
    d.set_item("files", files)?;
    d.set_item("lines", outcome.lines)?;
    d.set_item("warnings", outcome.warnings)?;
    d.set_item("incomplete", outcome.incomplete)?;
    d.set_item(
        "written",
        outcome
            .written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// `_check(kind, source, name=None, max_output_mb=...)`: parses and validates a config without
/// running it (the CLI's `whirl check`); returns its one-line description.
#[pyfunction]
#[pyo3(signature = (kind, source, name=None, max_output_mb=whirl_core::budget::DEFAULT_MAX_OUTPUT_MB))]
fn _check(
    py: Python<'_>,
    kind: &str,
    source: String,
    name: Option<String>,
    max_output_mb: u64,
) -> PyResult<String> {
    let source = Source::new(kind, source, name)?;
    let budget = Budget::from_mb(max_output_mb);
    py.detach(|| {
        let (config, shown) = source.parse()?;
        config
            .build_within(&budget)
            .map_err(|e| Failure::Config(one_line(&e)))?;
        Ok(format!(
            "{shown}: ok: {}; {} excitation(s); analyses: {}",
            config.model.describe(),
            config.excitations.len(),
            config
                .analyses
                .iter()
                .map(|a| format!("{} ({})", a.name(), a.typetag_name()))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
    .map_err(|f| raise(py, f))
}

/// `_model_toml(kind, source, name=None)`: the `[model]` and `[[excitations]]` of a config (any
/// `[[analyses]]` dropped) as TOML text, after checking that they parse and build.
#[pyfunction]
#[pyo3(signature = (kind, source, name=None))]
fn _model_toml(
    py: Python<'_>,
    kind: &str,
    source: String,
    name: Option<String>,
) -> PyResult<String> {
    let source = Source::new(kind, source, name)?;
    py.detach(|| {
        let (text, shown) = match &source {
            Source::Path(p) => (
                std::fs::read_to_string(p).map_err(|e| {
                    Failure::Config(format!("{}: cannot read the config file: {e}", p.display()))
                })?,
                p.display().to_string(),
            ),
            Source::Text { text, name } => (text.clone(), name.clone()),
        };
        let mut table: toml::Table = toml::from_str(&text).map_err(|_| {
            // The parser's own message, with line and column.
            match Config::parse(&text, &shown) {
                Err(e) => Failure::Config(one_line(&e)),
                Ok(_) => Failure::Config(format!("{shown}: not a TOML table")),
            }
        })?;
        table.remove("analyses");
        let model_text = toml::to_string(&table)
            .map_err(|e| Failure::Run(format!("{shown}: cannot write the model as TOML: {e}")))?;
        let config = Config::parse(&format!("analyses = []\n{model_text}"), &shown)
            .map_err(|e| Failure::Config(one_line(&e)))?;
        whirl_core::build_model(config.model.as_ref(), &config.excitations)
            .map_err(|e| Failure::Config(one_line(&e)))?;
        Ok(model_text)
    })
    .map_err(|f| raise(py, f))
}

/// `_toml_from_json(text)`: a JSON object (the Python dict as `json.dumps` writes it) as TOML
/// text; `whirl.run(dict)` goes through it (Python's `tomllib` reads TOML but cannot write it).
#[pyfunction]
fn _toml_from_json(py: Python<'_>, text: &str) -> PyResult<String> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| raise(py, Failure::Config(format!("config dict: {e}"))))?;
    if !value.is_object() {
        return Err(raise(
            py,
            Failure::Config("config dict: must be a dict (a TOML table)".into()),
        ));
    }
    let table: toml::Table = toml::Table::try_from(value)
        .map_err(|e| raise(py, Failure::Config(format!("config dict: {e}"))))?;
    toml::to_string(&table).map_err(|e| raise(py, Failure::Config(format!("config dict: {e}"))))
}

/// `_json_from_toml(path)`: a config file as JSON text (Python's `json.loads` makes the dict).
#[pyfunction]
fn _json_from_toml(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        raise(
            py,
            Failure::Config(format!("{shown}: cannot read the config file: {e}")),
        )
    })?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|_| match Config::parse(&text, &shown) {
            Err(e) => raise(py, Failure::Config(one_line(&e))),
            Ok(_) => raise(py, Failure::Config(format!("{shown}: not a TOML table"))),
        })?;
    serde_json::to_string(&table).map_err(|e| raise(py, Failure::Run(format!("{shown}: {e}"))))
}

/// `_parse_csv(bytes)`: the columns of a whirl CSV, in order, each `(name, "f", bytes)` (a
/// numeric column: little-endian float64, an empty cell NaN) or `(name, "s", [str, ...])` (a
/// text column: any non-empty cell that is not a number). The cells are split as whirl writes
/// them ([`whirl::output::split_csv_line`]) and parsed by Rust's correctly rounded `f64` parser,
/// so a column is exactly what the CLI's file holds.
#[pyfunction]
fn _parse_csv<'py>(py: Python<'py>, bytes: &[u8]) -> PyResult<Bound<'py, PyList>> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("CSV is not UTF-8: {e}")))?;
    let mut lines = text.lines().filter(|l| !l.is_empty());
    let header = lines
        .next()
        .map(whirl::output::split_csv_line)
        .unwrap_or_default();
    let mut cols: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for (row, line) in lines.enumerate() {
        let cells = whirl::output::split_csv_line(line);
        if cells.len() != header.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "CSV row {} has {} cells, the header {}",
                row + 1,
                cells.len(),
                header.len()
            )));
        }
        for (c, v) in cols.iter_mut().zip(cells) {
            c.push(v);
        }
    }
    let out = PyList::empty(py);
    for (name, cells) in header.iter().zip(cols) {
        let numbers: Option<Vec<f64>> = cells
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Some(f64::NAN)
                } else {
                    c.parse::<f64>().ok()
                }
            })
            .collect();
        match numbers {
            Some(v) => {
                let mut b = Vec::with_capacity(8 * v.len());
                for x in v {
                    b.extend_from_slice(&x.to_le_bytes());
                }
                out.append((name, "f", PyBytes::new(py, &b)))?;
            }
            None => out.append((name, "s", cells))?,
        }
    }
    Ok(out)
}

/// `_cancel()` and `_reset_cancel()`: the cancellation flag ([`whirl_core::cancel`]), for tests.
#[pyfunction]
fn _cancel() {
    whirl_core::cancel::request();
}

#[pyfunction]
fn _reset_cancel() {
    whirl_core::cancel::reset();
}

/// The version of the whirl crates this module was built from.
#[pymodule]
fn _whirl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(_check, m)?)?;
    m.add_function(wrap_pyfunction!(_model_toml, m)?)?;
    m.add_function(wrap_pyfunction!(_toml_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(_parse_csv, m)?)?;
    m.add_function(wrap_pyfunction!(_json_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(_cancel, m)?)?;
    m.add_function(wrap_pyfunction!(_reset_cancel, m)?)?;
    Ok(())
}
