//! The HTML report of a run (`whirl report OUT_DIR`, `whirl run --report`): one self-contained
//! file (docs/report.md).
//!
//! It is built from what a run committed: `summary.json` (the config text, the parsed model,
//! the model's parameters, per analysis its files, column units, figures, notes, warnings and
//! wall time) and the SVG plots it lists, which go in inline. Nothing is fetched: no script,
//! style, font or image comes from outside the file, and a Content-Security-Policy
//! (`default-src 'none'`) makes the browser refuse anything that would. CSVs are linked
//! relative to the report, not embedded.
//!
//! Everything read from the run is text to the report: escaped ([`escape`]) wherever it goes
//! into the HTML. The one exception is the plots, which are markup: an SVG goes in inline only
//! when it is made of the elements whirl's plots are made of and carries no script, event
//! handler, link or external reference ([`inline_safe`]); any other SVG goes in as an image
//! (`<img src="data:image/svg+xml,...">`, where a browser runs no script).
//!
//! Interactivity, by a small inline script and no library: the wheel zooms a plot about the
//! cursor and a drag pans it (the SVG's `viewBox`; a double click resets), and the readout under
//! a plot gives the data coordinates of the cursor and of the nearest drawn point of a curve,
//! mapped back through each panel's axes that [`crate::plot`] records in the SVG
//! ([`crate::plot::AXES_ATTRIBUTE`]). The plots hold pixels, not the data: the nearest point is
//! exact to a pixel (about 0.1-0.2 % of the axis); the CSV next to each plot has the numbers.
//! The size stays bounded without embedding data: the plots already reduce a long series to at
//! most four points per pixel column (first, lowest, highest, last), so a plot is a few hundred
//! kB whatever the run's length.

use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;
use whirl_core::{Error, Result};

/// The report's file name in an output directory.
pub const REPORT: &str = "report.html";

/// The largest file the report reads from an output directory (`summary.json`, a plot).
const READ_LIMIT: u64 = 64 << 20;
/// Plots larger than this are linked instead of inlined.
const INLINE_LIMIT: usize = 8 << 20;
/// Rows shown of a table in the figures (the rest is in summary.json).
const MAX_ROWS: usize = 60;
/// Values of a list shown in full; a longer list is summarized.
const MAX_LIST: usize = 16;
/// Nesting shown as tables; deeper values are shown as compact JSON.
const MAX_DEPTH: usize = 4;

/// HTML-escapes `s` for text and for quoted attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// Percent-encodes a relative link (every byte but unreserved ones and `/`).
fn link(path: &str) -> String {
    let mut o = String::new();
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            o.push(b as char);
        } else {
            let _ = write!(o, "%{b:02X}");
        }
    }
    o
}

/// Percent-encodes bytes for a `data:` URI (every byte but unreserved ones).
fn data_uri_text(bytes: &[u8]) -> String {
    let mut o = String::with_capacity(bytes.len() * 2);
    for &b in bytes {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            o.push(b as char);
        } else {
            let _ = write!(o, "%{b:02X}");
        }
    }
    o
}

/// A number as an engineer reads it: 6 significant digits, exponent form outside 1e-3..1e6.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == v.trunc() && v.abs() < 1e15 {
        return format!("{}", v as i64);
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.5e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// The elements whirl's plots are made of (plotters' SVG backend).
const SVG_ELEMENTS: [&str; 13] = [
    "svg", "g", "rect", "line", "polyline", "polygon", "path", "circle", "ellipse", "text",
    "tspan", "title", "desc",
];

/// True when `svg` may go into the page as markup: one `<svg>` root, only [`SVG_ELEMENTS`], no
/// event-handler attribute (`on...=`), no link (`href`), no `url(`, `javascript:`, entity or
/// doctype declaration, CDATA or processing instruction after the XML declaration.
pub fn inline_safe(svg: &str) -> bool {
    let body = strip_prolog(svg);
    if !body.starts_with("<svg") || !body.trim_end().ends_with("</svg>") {
        return false;
    }
    let lower = body.to_ascii_lowercase();
    if ["href", "url(", "javascript:", "<!", "<?", "&#"]
        .iter()
        .any(|p| lower.contains(p))
    {
        return false;
    }
    let mut roots = 0;
    let bytes = lower.as_bytes();
    let mut i = 0;
    while let Some(p) = lower[i..].find('<') {
        let start = i + p + 1;
        let start = if bytes.get(start) == Some(&b'/') {
            start + 1
        } else {
            start
        };
        let end = lower[start..]
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == ':'))
            .map_or(lower.len(), |e| start + e);
        let name = &lower[start..end];
        if !SVG_ELEMENTS.contains(&name) {
            return false;
        }
        if name == "svg" && bytes[i + p + 1] != b'/' {
            roots += 1;
        }
        // The tag's attributes: no event handler.
        let close = lower[end..].find('>').map_or(lower.len(), |e| end + e);
        let tag = &lower[end..close];
        if has_event_handler(tag) {
            return false;
        }
        i = close.max(start);
    }
    roots == 1
}

/// An `on<name>=` attribute in a tag's attribute text.
fn has_event_handler(tag: &str) -> bool {
    let b = tag.as_bytes();
    let mut in_quote: Option<u8> = None;
    for k in 0..b.len() {
        match in_quote {
            Some(q) if b[k] == q => in_quote = None,
            Some(_) => {}
            None if b[k] == b'"' || b[k] == b'\'' => in_quote = Some(b[k]),
            None => {
                let starts = k == 0 || b[k - 1].is_ascii_whitespace() || b[k - 1] == b'/';
                if starts && b[k..].starts_with(b"on") {
                    let rest = &b[k + 2..];
                    let name_end = rest
                        .iter()
                        .position(|c| !c.is_ascii_alphanumeric())
                        .unwrap_or(rest.len());
                    let after = rest[name_end..].iter().find(|c| !c.is_ascii_whitespace());
                    if name_end > 0 && after == Some(&b'=') {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// `svg` without a leading XML declaration and whitespace.
fn strip_prolog(svg: &str) -> &str {
    let s = svg.trim_start();
    if s.starts_with("<?xml") {
        if let Some(e) = s.find("?>") {
            return s[e + 2..].trim_start();
        }
    }
    s
}

/// The run's files as the report reads them: by name, `None` when absent or unreadable.
pub trait RunFiles {
    fn read(&self, name: &str) -> Option<Vec<u8>>;
}

/// The files of a run still in memory (`whirl run --report`).
pub struct Memory<'a>(pub &'a [crate::analyses::OutputFile]);

impl RunFiles for Memory<'_> {
    fn read(&self, name: &str) -> Option<Vec<u8>> {
        self.0
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.bytes.clone())
    }
}

/// An output directory: only plain files (no link, FIFO or device) of at most 64 MiB.
pub struct Directory<'a>(pub &'a Path);

impl RunFiles for Directory<'_> {
    fn read(&self, name: &str) -> Option<Vec<u8>> {
        read_plain(&self.0.join(name)).ok()
    }
}

/// Reads a plain file of at most [`READ_LIMIT`] bytes (refusing links, FIFOs, devices).
fn read_plain(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let plain = |m: &std::fs::Metadata| m.is_file() && m.len() <= READ_LIMIT;
    let m = std::fs::symlink_metadata(path)?;
    if !plain(&m) {
        return Err(std::io::Error::other(if m.is_file() {
            "larger than 64 MiB"
        } else {
            "not a plain file"
        }));
    }
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(READ_LIMIT).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Reads and parses `dir/summary.json`: a one-line error naming it when it is missing, not a
/// plain file or not a run's summary.
pub fn read_summary(dir: &Path) -> Result<Value> {
    let path = dir.join(crate::output::SUMMARY);
    let shown = path.display().to_string();
    let bytes = read_plain(&path).map_err(|e| Error::Io {
        path: shown.clone(),
        message: format!(
            "cannot read the run's summary ({}): is this an output directory of `whirl run`?",
            crate::config::io_reason(&e)
        ),
    })?;
    let v: Value = serde_json::from_slice(&bytes).map_err(|e| Error::Io {
        path: shown.clone(),
        message: format!("not valid JSON: {e}"),
    })?;
    if !v.get("analyses").is_some_and(Value::is_object) {
        return Err(Error::Io {
            path: shown,
            message: "has no \"analyses\" object: not the summary of a whirl run".into(),
        });
    }
    Ok(v)
}

/// The relative link prefix from the directory the report goes into to the run's directory:
/// `""` when they are the same, else e.g. `"../out/"`.
pub fn link_prefix(report_dir: &Path, run_dir: &Path) -> String {
    let (Ok(from), Ok(to)) = (report_dir.canonicalize(), run_dir.canonicalize()) else {
        return String::new();
    };
    if from == to {
        return String::new();
    }
    let a: Vec<_> = from.components().collect();
    let b: Vec<_> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut s = String::new();
    for _ in common..a.len() {
        s.push_str("../");
    }
    for c in &b[common..] {
        s.push_str(&c.as_os_str().to_string_lossy());
        s.push('/');
    }
    s
}

fn str_of<'a>(v: &'a Value, key: &str) -> &'a str {
    v.get(key).and_then(Value::as_str).unwrap_or("")
}

/// The report of the run whose `summary` this is, its files read through `files`; links to the
/// run's files are `prefix` + name.
pub fn render(summary: &Value, files: &dyn RunFiles, prefix: &str) -> String {
    let mut h = String::with_capacity(1 << 20);
    let config = str_of(summary, "config");
    let title = if config.is_empty() {
        "whirl report".to_string()
    } else {
        format!("whirl report: {config}")
    };
    let empty = serde_json::Map::new();
    let analyses = summary
        .get("analyses")
        .and_then(Value::as_object)
        .unwrap_or(&empty);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(h, "<title>{}</title>", escape(&title));
    h.push_str("<script>");
    h.push_str(ERROR_COLLECTOR);
    h.push_str("</script>\n<style>");
    h.push_str(STYLE);
    h.push_str("</style>\n</head>\n<body>\n");
    // Table of contents.
    h.push_str("<nav id=\"toc\"><h2>Contents</h2><ol>\n");
    h.push_str("<li><a href=\"#run\">Run</a></li>\n<li><a href=\"#config\">Config</a></li>\n");
    h.push_str("<li><a href=\"#parameters\">Model parameters</a></li>\n<li><a href=\"#analyses\">Analyses</a><ol>\n");
    for (i, (name, a)) in analyses.iter().enumerate() {
        let _ = writeln!(
            h,
            "<li><a href=\"#analysis-{i}\">{}</a> <span class=\"type\">{}</span>{}</li>",
            escape(name),
            escape(str_of(a, "type")),
            if a.get("warnings")
                .and_then(Value::as_array)
                .is_some_and(|w| !w.is_empty())
            {
                " <span class=\"warn-badge\">warning</span>"
            } else {
                ""
            }
        );
    }
    h.push_str("</ol></li>\n<li><a href=\"#files\">Files</a></li>\n</ol></nav>\n<main>\n<pre id=\"whirl-errors\" class=\"warn\" hidden></pre>\n");
    let _ = writeln!(h, "<h1>{}</h1>", escape(&title));
    run_section(&mut h, summary, analyses);
    config_section(&mut h, summary);
    parameters_section(&mut h, summary);
    h.push_str("<section id=\"analyses\"><h2>Analyses</h2>\n");
    for (i, (name, a)) in analyses.iter().enumerate() {
        analysis_section(&mut h, i, name, a, files, prefix);
    }
    h.push_str("</section>\n");
    files_section(&mut h, summary, prefix);
    let _ = writeln!(
        h,
        "<footer>Written by whirl {} from {}.</footer>",
        escape(env!("CARGO_PKG_VERSION")),
        escape(crate::output::SUMMARY)
    );
    h.push_str("</main>\n<pre id=\"whirl-boxes\" hidden></pre>\n<script>");
    h.push_str(INTERACTION);
    h.push_str("</script>\n</body>\n</html>\n");
    h
}

fn run_section(h: &mut String, s: &Value, analyses: &serde_json::Map<String, Value>) {
    h.push_str("<section id=\"run\"><h2>Run</h2>\n<table class=\"kv\">\n");
    let row = |h: &mut String, k: &str, v: &str| {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(v));
    };
    row(h, "config", str_of(s, "config"));
    row(h, "model", str_of(s, "model"));
    if let Some(ex) = s.get("excitations").and_then(Value::as_array) {
        for (i, e) in ex.iter().enumerate() {
            row(h, &format!("excitations[{i}]"), e.as_str().unwrap_or(""));
        }
    }
    row(h, "whirl version", str_of(s, "whirl_version"));
    let started = str_of(s, "started_utc");
    row(
        h,
        "run started (UTC)",
        if started.is_empty() {
            "not recorded"
        } else {
            started
        },
    );
    let total: f64 = analyses
        .values()
        .filter_map(|a| a.get("wall_time_s").and_then(Value::as_f64))
        .sum();
    row(
        h,
        "wall time of the analyses",
        &format!("{} s", number(total)),
    );
    h.push_str("</table>\n<table><tr><th>analysis</th><th>type</th><th>wall time (s)</th><th>complete</th><th>warnings</th></tr>\n");
    for (i, (name, a)) in analyses.iter().enumerate() {
        let warnings = a
            .get("warnings")
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        let complete = a.get("complete").and_then(Value::as_bool).unwrap_or(true);
        let _ = writeln!(
            h,
            "<tr><td><a href=\"#analysis-{i}\">{}</a></td><td>{}</td><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{warnings}</td></tr>",
            escape(name),
            escape(str_of(a, "type")),
            a.get("wall_time_s").and_then(Value::as_f64).map(number).unwrap_or_default(),
            if complete { "yes" } else { "<strong class=\"warn\">no</strong>" },
        );
    }
    h.push_str("</table>\n</section>\n");
}

fn config_section(h: &mut String, s: &Value) {
    h.push_str("<section id=\"config\"><h2>Config</h2>\n");
    match s.get("config_text").and_then(Value::as_str) {
        Some(text) => {
            let _ = writeln!(
                h,
                "<p>The config file as run ({}):</p>\n<pre class=\"config\">{}</pre>",
                escape(str_of(s, "config")),
                escape(text)
            );
        }
        None => h.push_str("<p>The config's text is not in summary.json (a run by an older whirl, or the built-in reproduction).</p>\n"),
    }
    if let Some(mc) = s.get("model_config") {
        let parsed = toml::Value::try_from(mc)
            .ok()
            .and_then(|t| toml::to_string_pretty(&t).ok())
            .unwrap_or_else(|| serde_json::to_string_pretty(mc).unwrap_or_default());
        let _ = writeln!(
            h,
            "<details><summary>The model and excitations as parsed (defaults filled in, config units)</summary>\n<pre class=\"config\">{}</pre></details>",
            escape(&parsed)
        );
    }
    h.push_str("</section>\n");
}

fn parameters_section(h: &mut String, s: &Value) {
    h.push_str("<section id=\"parameters\"><h2>Model parameters</h2>\n");
    let params = s.get("parameters").and_then(Value::as_array);
    match params {
        Some(p) if !p.is_empty() => {
            h.push_str("<p>The built model's named parameters, SI.</p>\n<table><tr><th>name</th><th>value</th><th>unit</th><th>meaning</th></tr>\n");
            for p in p {
                let _ = writeln!(
                    h,
                    "<tr><td><code>{}</code></td>{}<td>{}</td><td>{}</td></tr>",
                    escape(str_of(p, "name")),
                    value_cell(p.get("value").unwrap_or(&Value::Null), 0),
                    escape(str_of(p, "unit")),
                    escape(str_of(p, "meaning"))
                );
            }
            h.push_str("</table>\n");
        }
        _ => h.push_str("<p>The model names no parameters.</p>\n"),
    }
    h.push_str("</section>\n");
}

/// Keys of an analysis entry shown elsewhere than in its figures.
const NOT_FIGURES: [&str; 8] = [
    "type",
    "files",
    "columns",
    "notes",
    "warnings",
    "complete",
    "incomplete",
    "wall_time_s",
];

fn analysis_section(
    h: &mut String,
    i: usize,
    name: &str,
    a: &Value,
    files: &dyn RunFiles,
    prefix: &str,
) {
    let _ = writeln!(
        h,
        "<section class=\"analysis\" id=\"analysis-{i}\"><h3>{} <span class=\"type\">{}</span></h3>",
        escape(name),
        escape(str_of(a, "type"))
    );
    let _ = write!(
        h,
        "<p class=\"meta\">wall time {} s",
        a.get("wall_time_s")
            .and_then(Value::as_f64)
            .map(number)
            .unwrap_or_else(|| "?".into())
    );
    if a.get("complete").and_then(Value::as_bool) == Some(false) {
        let _ = write!(
            h,
            "; <strong class=\"warn\">incomplete</strong>: {}",
            escape(str_of(a, "incomplete"))
        );
    }
    h.push_str("</p>\n");
    for (key, class) in [("warnings", "warn"), ("notes", "note")] {
        if let Some(list) = a.get(key).and_then(Value::as_array) {
            if !list.is_empty() {
                let _ = writeln!(h, "<ul class=\"{class}\">");
                for l in list {
                    let _ = writeln!(
                        h,
                        "<li>{}{}</li>",
                        if class == "warn" {
                            "warning: "
                        } else {
                            "note: "
                        },
                        escape(l.as_str().unwrap_or(&l.to_string()))
                    );
                }
                h.push_str("</ul>\n");
            }
        }
    }
    let names: Vec<&str> = a
        .get("files")
        .and_then(Value::as_array)
        .map(|f| f.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    for (k, svg) in names.iter().filter(|n| n.ends_with(".svg")).enumerate() {
        plot(h, &format!("plot-{i}-{k}"), svg, files, prefix);
    }
    // Figures: the scalars in one table, then each list or table under its key.
    let obj = a.as_object();
    let figures: Vec<(&String, &Value)> = obj
        .into_iter()
        .flatten()
        .filter(|(k, _)| !NOT_FIGURES.contains(&k.as_str()))
        .collect();
    let (scalars, nested): (Vec<_>, Vec<_>) = figures
        .into_iter()
        .partition(|(_, v)| !(v.is_object() || v.is_array()) || is_short_list(v));
    if !scalars.is_empty() {
        h.push_str("<h4>Figures</h4>\n<table class=\"kv\">\n");
        for (k, v) in scalars {
            let _ = writeln!(h, "<tr><th>{}</th>{}</tr>", escape(k), value_cell(v, 1));
        }
        h.push_str("</table>\n");
    }
    for (k, v) in nested {
        let _ = writeln!(h, "<h4>{}</h4>", escape(k));
        h.push_str(&value_html(v, 1));
        h.push('\n');
    }
    // The CSVs with their columns' units.
    let columns = a.get("columns").and_then(Value::as_object);
    let data: Vec<&&str> = names.iter().filter(|n| !n.ends_with(".svg")).collect();
    if !data.is_empty() {
        h.push_str("<h4>Files</h4>\n<ul class=\"files\">\n");
        for n in data {
            let units = columns
                .and_then(|c| c.get(*n))
                .and_then(Value::as_object)
                .map(|c| {
                    c.iter()
                        .map(|(col, u)| format!("{col} [{}]", u.as_str().unwrap_or("?")))
                        .collect::<Vec<_>>()
                })
                .unwrap_or_default();
            let shown = if units.len() > 12 {
                format!("{}, ... ({} columns)", units[..12].join(", "), units.len())
            } else {
                units.join(", ")
            };
            let _ = writeln!(
                h,
                "<li><a href=\"{}\">{}</a>{}</li>",
                escape(&link(&format!("{prefix}{n}"))),
                escape(n),
                if shown.is_empty() {
                    String::new()
                } else {
                    format!(" <span class=\"cols\">{}</span>", escape(&shown))
                }
            );
        }
        h.push_str("</ul>\n");
    }
    h.push_str("</section>\n");
}

/// One plot: inline when [`inline_safe`], else an image; a readout line under it.
fn plot(h: &mut String, id: &str, name: &str, files: &dyn RunFiles, prefix: &str) {
    let href = escape(&link(&format!("{prefix}{name}")));
    let Some(bytes) = files.read(name) else {
        let _ = writeln!(
            h,
            "<p class=\"warn\">The plot <a href=\"{href}\">{}</a> could not be read.</p>",
            escape(name)
        );
        return;
    };
    let text = String::from_utf8_lossy(&bytes);
    if text.len() > INLINE_LIMIT {
        let _ = writeln!(
            h,
            "<p>The plot <a href=\"{href}\">{}</a> ({} MB) is too large to inline.</p>",
            escape(name),
            text.len() >> 20
        );
        return;
    }
    let _ = write!(
        h,
        "<figure class=\"plot\" id=\"{id}\"><div class=\"frame\">"
    );
    if inline_safe(&text) {
        let body = strip_prolog(&text).replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
        h.push_str(&body);
    } else {
        let _ = write!(
            h,
            "<img alt=\"{}\" src=\"data:image/svg+xml,{}\">",
            escape(name),
            data_uri_text(text.as_bytes())
        );
    }
    let _ = writeln!(
        h,
        "</div><figcaption><a href=\"{href}\">{}</a> <span class=\"readout\">wheel: zoom, drag: pan, double click: reset; hover for values</span></figcaption></figure>",
        escape(name)
    );
}

fn is_short_list(v: &Value) -> bool {
    v.as_array()
        .is_some_and(|a| a.len() <= MAX_LIST && a.iter().all(|x| !(x.is_object() || x.is_array())))
}

/// A `<td>` for a value.
fn value_cell(v: &Value, depth: usize) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!(
                "<td class=\"num\" title=\"{}\">{}</td>",
                escape(&n.to_string()),
                escape(&number(f))
            ),
            _ => format!("<td class=\"num\">{}</td>", escape(&n.to_string())),
        },
        _ => format!("<td>{}</td>", value_html(v, depth)),
    }
}

/// A value as HTML: scalars as text, objects as key/value tables, lists of objects as tables
/// with a column per key, long lists of numbers summarized.
fn value_html(v: &Value, depth: usize) -> String {
    match v {
        Value::Null => "<span class=\"null\">none</span>".into(),
        Value::Bool(b) => (if *b { "yes" } else { "no" }).into(),
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!(
                "<span title=\"{}\">{}</span>",
                escape(&n.to_string()),
                escape(&number(f))
            ),
            _ => escape(&n.to_string()),
        },
        Value::String(s) => escape(s),
        _ if depth > MAX_DEPTH => {
            let mut s = v.to_string();
            if s.len() > 300 {
                let cut = (0..=300)
                    .rev()
                    .find(|&i| s.is_char_boundary(i))
                    .unwrap_or(0);
                s.truncate(cut);
                s.push_str(" ...");
            }
            format!("<code>{}</code>", escape(&s))
        }
        Value::Array(a) if a.is_empty() => "<span class=\"null\">none</span>".into(),
        Value::Array(a) if a.iter().all(|x| !(x.is_object() || x.is_array())) => {
            if a.len() <= MAX_LIST {
                a.iter()
                    .map(|x| value_html(x, depth + 1))
                    .collect::<Vec<_>>()
                    .join(", ")
            } else {
                let nums: Vec<f64> = a.iter().filter_map(Value::as_f64).collect();
                let range = if nums.len() == a.len() {
                    let lo = nums.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = nums.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    format!(" from {} to {}", number(lo), number(hi))
                } else {
                    String::new()
                };
                format!(
                    "{} values{range}: {}, ..., {}",
                    a.len(),
                    value_html(&a[0], depth + 1),
                    value_html(&a[a.len() - 1], depth + 1)
                )
            }
        }
        Value::Array(a) if a.iter().all(Value::is_object) => {
            let mut keys: Vec<&str> = Vec::new();
            for o in a.iter().filter_map(Value::as_object) {
                for k in o.keys() {
                    if !keys.contains(&k.as_str()) {
                        keys.push(k);
                    }
                }
            }
            let mut s = String::from("<table><tr>");
            for k in &keys {
                let _ = write!(s, "<th>{}</th>", escape(k));
            }
            s.push_str("</tr>\n");
            for o in a.iter().take(MAX_ROWS) {
                s.push_str("<tr>");
                for k in &keys {
                    match o.get(*k) {
                        Some(x) => s.push_str(&value_cell(x, depth + 1)),
                        None => s.push_str("<td></td>"),
                    }
                }
                s.push_str("</tr>\n");
            }
            s.push_str("</table>");
            if a.len() > MAX_ROWS {
                let _ = write!(
                    s,
                    "<p class=\"meta\">{} of {} rows shown; all are in summary.json.</p>",
                    MAX_ROWS,
                    a.len()
                );
            }
            s
        }
        Value::Array(a) => {
            let mut s = String::from("<ol class=\"list\">");
            for x in a.iter().take(MAX_ROWS) {
                let _ = write!(s, "<li>{}</li>", value_html(x, depth + 1));
            }
            s.push_str("</ol>");
            if a.len() > MAX_ROWS {
                let _ = write!(
                    s,
                    "<p class=\"meta\">{} of {} shown.</p>",
                    MAX_ROWS,
                    a.len()
                );
            }
            s
        }
        Value::Object(o) => {
            let mut s = String::from("<table class=\"kv\">");
            for (k, x) in o {
                let _ = write!(
                    s,
                    "<tr><th>{}</th>{}</tr>",
                    escape(k),
                    value_cell(x, depth + 1)
                );
            }
            s.push_str("</table>");
            s
        }
    }
}

fn files_section(h: &mut String, s: &Value, prefix: &str) {
    h.push_str("<section id=\"files\"><h2>Files</h2>\n<p>Every file of the run (summary.json's <code>files</code>), relative to this report.</p>\n<ul class=\"files\">\n");
    let mut names = crate::output::summary_files(s);
    names.retain(|n| n != REPORT);
    names.push(crate::output::SUMMARY.into());
    for n in names {
        let _ = writeln!(
            h,
            "<li><a href=\"{}\">{}</a></li>",
            escape(&link(&format!("{prefix}{n}"))),
            escape(&n)
        );
    }
    h.push_str("</ul>\n</section>\n");
}

/// `whirl report DIR [--output FILE]`: writes the report of the run in `dir` to `output`
/// (default `dir/report.html`) through [`crate::output::write_all`] (a private temporary
/// directory beside it, then one rename: never half-written). Returns the path written.
pub fn report_dir(dir: &Path, output: Option<&Path>) -> Result<std::path::PathBuf> {
    let summary = read_summary(dir)?;
    let target = output.map_or_else(|| dir.join(REPORT), Path::to_path_buf);
    let name = target
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.starts_with('.') && !n.is_empty())
        .ok_or_else(|| Error::Io {
            path: target.display().to_string(),
            message: "--output must name a file (not hidden, UTF-8)".into(),
        })?
        .to_string();
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if name == crate::output::SUMMARY && parent.canonicalize().ok() == dir.canonicalize().ok() {
        return Err(Error::Io {
            path: target.display().to_string(),
            message: "would replace the run's summary.json".into(),
        });
    }
    std::fs::create_dir_all(&parent).map_err(|e| Error::Io {
        path: parent.display().to_string(),
        message: format!(
            "cannot create the directory: {}",
            crate::config::io_reason(&e)
        ),
    })?;
    let prefix = link_prefix(&parent, dir);
    let html = render(&summary, &Directory(dir), &prefix);
    let written = crate::output::write_all(
        &parent,
        &[crate::analyses::OutputFile {
            name,
            bytes: html.into_bytes(),
        }],
    )?;
    Ok(written.into_iter().next().unwrap_or(target))
}

/// Collects the page's errors (script errors, failed resources, refused content, console
/// errors) into `#whirl-errors`, for the browser test and for a reader.
const ERROR_COLLECTOR: &str = r#"
(function(){
  var errs = [];
  function flush(){ var e = document.getElementById('whirl-errors'); if (e && errs.length) { e.textContent = errs.join('\n'); e.hidden = false; } }
  function note(m){ errs.push(String(m)); flush(); }
  window.whirlErrors = errs;
  window.addEventListener('error', function(ev){ note(ev.message ? ev.message + ' (' + ev.filename + ':' + ev.lineno + ')' : 'failed to load ' + (ev.target && (ev.target.src || ev.target.href || ev.target.tagName))); }, true);
  window.addEventListener('unhandledrejection', function(ev){ note('unhandled rejection: ' + ev.reason); });
  document.addEventListener('securitypolicyviolation', function(ev){ note('refused by the content security policy: ' + ev.blockedURI + ' (' + ev.violatedDirective + ')'); });
  var ce = console.error; console.error = function(){ note(Array.prototype.join.call(arguments, ' ')); return ce.apply(console, arguments); };
  window.addEventListener('DOMContentLoaded', flush);
})();
"#;

const STYLE: &str = r#"
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1d2329; background: #f4f5f7; margin: 0; display: flex; }
nav#toc { position: sticky; top: 0; align-self: flex-start; max-height: 100vh; overflow: auto; width: 220px; flex: none; padding: 12px 14px; box-sizing: border-box; font-size: 14px; }
nav#toc h2 { font-size: 15px; margin: 4px 0 8px; }
nav#toc ol { padding-left: 18px; margin: 0; }
main { flex: 1; min-width: 0; max-width: 1180px; padding: 8px 24px 40px; }
h1 { font-size: 24px; margin: 14px 0; word-break: break-all; }
h2 { font-size: 20px; border-bottom: 1px solid #c9ced6; padding-bottom: 3px; margin-top: 28px; }
h3 { font-size: 18px; margin: 0 0 6px; }
h4 { font-size: 15px; margin: 14px 0 4px; }
section.analysis { background: #fff; border: 1px solid #dde1e6; border-radius: 6px; padding: 12px 16px; margin: 16px 0; }
.type { font: 13px ui-monospace, monospace; color: #5b6570; background: #eef0f3; border-radius: 3px; padding: 1px 5px; }
table { border-collapse: collapse; margin: 4px 0 8px; background: #fff; font-size: 14px; }
main table { display: block; overflow-x: auto; max-width: 100%; width: max-content; } td table { display: table; }
th, td { border: 1px solid #dde1e6; padding: 2px 7px; text-align: left; vertical-align: top; }
th { background: #f0f2f5; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.kv th { font-weight: 500; font-family: ui-monospace, monospace; font-size: 13px; }
pre.config { background: #fff; border: 1px solid #dde1e6; padding: 8px 10px; overflow: auto; max-height: 480px; font-size: 13px; }
.warn { color: #a4161a; } .note { color: #3d4650; } ul.warn, ul.note { margin: 4px 0; }
.warn-badge { font-size: 11px; color: #fff; background: #c9302c; border-radius: 3px; padding: 0 4px; }
.meta, .cols, .null { color: #66707a; font-size: 13px; }
figure.plot { margin: 10px 0; }
figure.plot .frame { overflow: hidden; border: 1px solid #dde1e6; background: #fff; width: max-content; max-width: 100%; }
figure.plot svg, figure.plot img { display: block; max-width: 100%; height: auto; cursor: crosshair; touch-action: none; }
figcaption { font-size: 13px; margin-top: 3px; } .readout { color: #44505c; font-family: ui-monospace, monospace; margin-left: 8px; }
ul.files { columns: 2; font-size: 14px; } ul.files li { break-inside: avoid; }
#whirl-errors { white-space: pre-wrap; border: 1px solid #a4161a; padding: 6px; }
footer { margin-top: 30px; color: #66707a; font-size: 13px; }
@media (max-width: 800px) { body { display: block; } nav#toc { position: static; width: auto; max-height: none; } }
"#;

/// Zoom, pan and the hover readout of the inline plots; then the plots' boxes into
/// `#whirl-boxes` (JSON, page pixels) for the browser test.
const INTERACTION: &str = r#"
(function(){
  function fmt(v){ if (!isFinite(v)) return String(v); var a = Math.abs(v); if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(4); return String(Number(v.toPrecision(5))); }
  function toData(ax, px, py){
    var fx = (px - ax.px[0]) / (ax.px[2] - ax.px[0]), fy = (ax.px[3] - py) / (ax.px[3] - ax.px[1]);
    var x = ax.log_x ? Math.pow(10, Math.log10(ax.x[0]) + fx * (Math.log10(ax.x[1]) - Math.log10(ax.x[0]))) : ax.x[0] + fx * (ax.x[1] - ax.x[0]);
    var y = ax.log_y ? Math.pow(10, Math.log10(ax.y[0]) + fy * (Math.log10(ax.y[1]) - Math.log10(ax.y[0]))) : ax.y[0] + fy * (ax.y[1] - ax.y[0]);
    return [x, y];
  }
  function inside(ax, p){ return p[0] >= ax.px[0] && p[0] <= ax.px[2] && p[1] >= ax.px[1] && p[1] <= ax.px[3]; }
  document.querySelectorAll('figure.plot').forEach(function(fig){
    var svg = fig.querySelector('svg'), out = fig.querySelector('.readout');
    if (!svg) return;
    var axes = []; try { axes = JSON.parse(svg.getAttribute('data-whirl-axes') || '[]'); } catch (e) { axes = []; }
    var vb0 = (svg.getAttribute('viewBox') || ('0 0 ' + svg.getAttribute('width') + ' ' + svg.getAttribute('height'))).split(/[ ,]+/).map(Number);
    var vb = vb0.slice();
    // The drawn points of each panel (polyline vertices, markers), SVG pixels.
    var pts = axes.map(function(){ return []; });
    function add(x, y){ for (var k = 0; k < axes.length; k++) if (inside(axes[k], [x, y])) { pts[k].push(x, y); return; } }
    svg.querySelectorAll('polyline').forEach(function(el){ var n = (el.getAttribute('points') || '').trim().split(/[\s,]+/).map(Number); for (var k = 0; k + 1 < n.length; k += 2) add(n[k], n[k+1]); });
    svg.querySelectorAll('circle').forEach(function(el){ add(+el.getAttribute('cx'), +el.getAttribute('cy')); });
    var mark = document.createElementNS('http://www.w3.org/2000/svg', 'circle');
    mark.setAttribute('r', '4'); mark.setAttribute('fill', 'none'); mark.setAttribute('stroke', '#d62728'); mark.setAttribute('stroke-width', '2'); mark.style.display = 'none';
    svg.appendChild(mark);
    function local(ev){ var m = svg.getScreenCTM(); if (!m) return null; var p = svg.createSVGPoint(); p.x = ev.clientX; p.y = ev.clientY; p = p.matrixTransform(m.inverse()); return [p.x, p.y]; }
    function setVb(){ svg.setAttribute('viewBox', vb.join(' ')); }
    svg.addEventListener('wheel', function(ev){
      var p = local(ev); if (!p) return; ev.preventDefault();
      var f = ev.deltaY < 0 ? 0.8 : 1.25, w = Math.min(vb0[2], vb[2] * f), s = w / vb[2], hgt = vb[3] * s;
      vb = [p[0] - (p[0] - vb[0]) * s, p[1] - (p[1] - vb[1]) * s, w, hgt];
      if (w >= vb0[2]) vb = vb0.slice();
      setVb();
    }, { passive: false });
    var drag = null;
    svg.addEventListener('pointerdown', function(ev){ drag = local(ev); svg.setPointerCapture(ev.pointerId); });
    svg.addEventListener('pointerup', function(ev){ drag = null; svg.releasePointerCapture(ev.pointerId); });
    svg.addEventListener('dblclick', function(){ vb = vb0.slice(); setVb(); });
    svg.addEventListener('pointermove', function(ev){
      var p = local(ev); if (!p) return;
      if (drag) { vb[0] += drag[0] - p[0]; vb[1] += drag[1] - p[1]; setVb(); return; }
      for (var k = 0; k < axes.length; k++) {
        var ax = axes[k]; if (!inside(ax, p)) continue;
        var d = toData(ax, p[0], p[1]), best = -1, bd = 100 * (vb[2] / vb0[2]) * (vb[2] / vb0[2]), q = pts[k];
        for (var j = 0; j < q.length; j += 2) { var dx = q[j] - p[0], dy = q[j+1] - p[1], dd = dx*dx + dy*dy; if (dd < bd) { bd = dd; best = j; } }
        var txt = ax.x_label + ' = ' + fmt(d[0]) + ', ' + ax.y_label + ' = ' + fmt(d[1]);
        if (best >= 0) { var n = toData(ax, q[best], q[best+1]); txt = 'curve: ' + ax.x_label + ' = ' + fmt(n[0]) + ', ' + ax.y_label + ' = ' + fmt(n[1]); mark.setAttribute('cx', q[best]); mark.setAttribute('cy', q[best+1]); mark.style.display = ''; }
        else { txt = 'cursor: ' + txt; mark.style.display = 'none'; }
        out.textContent = txt; return;
      }
      mark.style.display = 'none';
    });
  });
  var boxes = [];
  document.querySelectorAll('figure.plot .frame > *').forEach(function(el){ var r = el.getBoundingClientRect(); boxes.push({ id: el.closest('figure').id, x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height }); });
  var b = document.getElementById('whirl-boxes');
  b.textContent = JSON.stringify({ width: document.documentElement.scrollWidth, height: document.documentElement.scrollHeight, plots: boxes });
})();
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_markup_and_quotes() {
        assert_eq!(
            escape("</pre><script>alert('x')</script> & \"q\""),
            "&lt;/pre&gt;&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;q&quot;"
        );
        assert_eq!(link("a b#c%.csv"), "a%20b%23c%25.csv");
        assert_eq!(link("../out/x.csv"), "../out/x.csv");
    }

    #[test]
    fn numbers_keep_six_significant_digits() {
        assert_eq!(number(1764.0965691109554), "1764.1");
        assert_eq!(number(50.81868338273829), "50.8187");
        assert_eq!(number(0.00122), "0.00122");
        assert_eq!(number(44336.0), "44336");
        assert_eq!(number(5.271889254916269e-05), "5.27189e-5");
        assert_eq!(number(2.5e8), "250000000");
        assert_eq!(number(2.5e-8), "2.5e-8");
        assert_eq!(number(-0.5), "-0.5");
    }

    #[test]
    fn only_plain_plot_svgs_go_inline() {
        let ok = "<svg width=\"10\" height=\"10\" viewBox=\"0 0 10 10\" xmlns=\"http://www.w3.org/2000/svg\">\n<rect x=\"0\" y=\"0\"/><text x=\"1\">on = 3, a &lt; b</text><polyline points=\"1,2 3,4\"/></svg>\n";
        assert!(inline_safe(ok));
        assert!(inline_safe(&format!("<?xml version=\"1.0\"?>\n{ok}")));
        for bad in [
            "<svg><script>alert(1)</script></svg>",
            "<svg><rect onclick=\"x()\"/></svg>",
            "<svg><rect ONLOAD = 'x()'/></svg>",
            "<svg><a href=\"http://x\"><rect/></a></svg>",
            "<svg><image href=\"http://x/y.png\"/></svg>",
            "<svg><rect style=\"fill:url(http://x)\"/></svg>",
            "<svg><foreignObject><iframe/></foreignObject></svg>",
            "<svg></svg><img src=x>",
            "<svg></svg><svg></svg>",
            "<!DOCTYPE svg [<!ENTITY x \"y\">]><svg>&x;</svg>",
            "<svg><text>&#60;script</text></svg>",
            "<p>not svg</p>",
        ] {
            assert!(!inline_safe(bad), "{bad}");
        }
    }

    fn summary() -> Value {
        serde_json::json!({
            "whirl_version": "0.1.0",
            "config": "cfg/<evil>.toml",
            "config_text": "[model]\ntype = \"rigid_rotor\" # </pre><script>alert(1)</script>\n",
            "model": "rigid rotor",
            "started_utc": "2026-12-22T10:00:00Z",
            "model_config": { "model": { "type": "rigid_rotor", "mass": 1.0 }, "excitations": [] },
            "parameters": [{ "name": "mass", "unit": "kg", "value": 5670.0, "meaning": "disk <mass>" }],
            "excitations": [],
            "files": ["a&b.csv", "a&b.svg", "c.csv", "report.html"],
            "analyses": {
                "a&b": { "type": "campbell", "wall_time_s": 0.5, "complete": true,
                         "files": ["a&b.csv", "a&b.svg"],
                         "columns": { "a&b.csv": { "speed_rpm": "rpm" } },
                         "notes": ["n <1>"], "warnings": ["w <2>"],
                         "critical_speeds": [{ "speed_rpm": 648.5913928598166, "mode": 1, "whirl": "forward" }] },
                "c": { "type": "time_response", "wall_time_s": 0.25, "complete": false, "incomplete": "stopped",
                       "files": ["c.csv"], "columns": {}, "notes": [], "warnings": [],
                       "solver": { "accepted_steps": 77881, "rejected_steps": 3 },
                       "verdict": { "kind": "periodic", "points": 1 } }
            }
        })
    }

    fn files() -> Vec<crate::analyses::OutputFile> {
        vec![crate::analyses::OutputFile {
            name: "a&b.svg".into(),
            bytes: b"<svg width=\"100\" height=\"50\" viewBox=\"0 0 100 50\" xmlns=\"http://www.w3.org/2000/svg\"><rect x=\"0\" y=\"0\" width=\"100\" height=\"50\"/></svg>".to_vec(),
        }]
    }

    #[test]
    fn the_report_escapes_what_it_reads_and_has_every_analysis() {
        let html = render(&summary(), &Memory(&files()), "");
        // Escaped config text, names, notes; no markup from the run but the plot's.
        assert!(html.contains("# &lt;/pre&gt;&lt;script&gt;alert(1)&lt;/script&gt;"));
        assert!(!html.contains("<script>alert"));
        assert!(html.contains("<title>whirl report: cfg/&lt;evil&gt;.toml</title>"));
        assert!(html.contains("disk &lt;mass&gt;"));
        assert!(html.contains("note: n &lt;1&gt;") && html.contains("warning: w &lt;2&gt;"));
        // Every analysis has its section and a contents entry; the figures are there.
        for (i, name) in ["a&amp;b", "c"].iter().enumerate() {
            assert!(html.contains(&format!(
                "<section class=\"analysis\" id=\"analysis-{i}\"><h3>{name} "
            )));
            assert!(html.contains(&format!("<a href=\"#analysis-{i}\">{name}</a>")));
        }
        assert!(
            html.contains("title=\"648.5913928598166\">648.591</td>"),
            "critical speed"
        );
        assert!(
            html.contains("<th>accepted_steps</th><td class=\"num\">77881</td>"),
            "solver statistics"
        );
        assert!(html.contains("<strong class=\"warn\">incomplete</strong>: stopped"));
        // The plot inline, without its namespace URL; links percent-encoded and escaped.
        assert!(html.contains(
            "<figure class=\"plot\" id=\"plot-0-0\"><div class=\"frame\"><svg width=\"100\""
        ));
        assert!(html.contains(
            "<a href=\"a%26b.csv\">a&amp;b.csv</a> <span class=\"cols\">speed_rpm [rpm]</span>"
        ));
        // No external reference anywhere: the only URL is the SVG namespace the script uses
        // to create its marker.
        let ext = html.matches("http").count();
        assert_eq!(
            ext,
            html.matches("http://www.w3.org/2000/svg").count() + html.matches("http-equiv").count()
        );
        assert_eq!(
            html.matches("http://www.w3.org/2000/svg").count(),
            1,
            "only the script's createElementNS"
        );
        for attr in ["src=\"", "href=\""] {
            for (k, _) in html.match_indices(attr) {
                let v = &html[k + attr.len()..];
                let v = &v[..v.find('"').unwrap()];
                assert!(
                    v.starts_with('#')
                        || v.starts_with("data:")
                        || !(v.contains(':') || v.starts_with('/')),
                    "{attr}{v}"
                );
            }
        }
    }

    #[test]
    fn a_plot_that_is_not_plain_goes_in_as_an_image() {
        let evil = vec![crate::analyses::OutputFile {
            name: "a&b.svg".into(),
            bytes: b"<svg><script>alert(1)</script></svg>".to_vec(),
        }];
        let html = render(&summary(), &Memory(&evil), "");
        assert!(!html.contains("<script>alert"));
        assert!(html
            .contains("<img alt=\"a&amp;b.svg\" src=\"data:image/svg+xml,%3Csvg%3E%3Cscript%3E"));
        // A missing plot is said, not left out.
        let none: Vec<crate::analyses::OutputFile> = Vec::new();
        let html = render(&summary(), &Memory(&none), "../run/");
        assert!(html
            .contains("The plot <a href=\"../run/a%26b.svg\">a&amp;b.svg</a> could not be read."));
    }

    #[test]
    fn link_prefix_walks_from_the_report_to_the_run() {
        let d = tempfile::tempdir().unwrap();
        let run = d.path().join("out");
        let other = d.path().join("reports/x");
        std::fs::create_dir_all(&run).unwrap();
        std::fs::create_dir_all(&other).unwrap();
        assert_eq!(link_prefix(&run, &run), "");
        assert_eq!(link_prefix(&other, &run), "../../out/");
        assert_eq!(link_prefix(d.path(), &run), "out/");
    }
}
