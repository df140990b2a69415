//! The config file: `[model]`, `[[excitations]]`, `[[analyses]]`, each a plugin named by `type`.
//!
//! [`Config::parse`] turns serde's and toml's errors into one line
//! `FILE:LINE:COLUMN: <table>: <message>` (the table is the dotted config path the error falls
//! in, e.g. `model.bearings[1]`), so a misspelt or missing field is found at once. Physical
//! validation is the plugins' own (`ModelConfig::build`, `Analysis::validate`); their errors
//! name the field (`model.mass: must be a finite number > 0, got -1`).

use crate::analyses::Analysis;
use serde::{Deserialize, Serialize};
use whirl_core::{Error, Excitation, Model, ModelConfig, Result};

/// A whole config file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The `[model]` table (`type = "rigid_rotor"`, ...).
    pub model: Box<dyn ModelConfig>,
    /// The `[[excitations]]` tables, in order; analyses refer to them by index.
    #[serde(default)]
    pub excitations: Vec<Box<dyn Excitation>>,
    /// The `[[analyses]]` tables, run in order.
    pub analyses: Vec<Box<dyn Analysis>>,
}

impl Config {
    /// Parses `text`; `path` names the file in error messages.
    pub fn parse(text: &str, path: &str) -> Result<Config> {
        let config: Config = toml::from_str(text).map_err(|e| parse_error(text, path, &e))?;
        Ok(config)
    }

    /// Reads and parses the file at `path`.
    pub fn read(path: &std::path::Path) -> Result<Config> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: shown.clone(),
            message: format!("cannot read the config file: {}", io_reason(&e)),
        })?;
        Config::parse(&text, &shown)
    }

    /// Builds the model with the excitations attached and validates every analysis against
    /// it (names unique and usable as file names, indices in range, ranges not empty).
    pub fn build(&self) -> Result<Box<dyn Model>> {
        if self.analyses.is_empty() {
            return Err(Error::invalid(
                "analyses",
                "the config has no [[analyses]]: nothing to run",
            ));
        }
        let model = self.model.build(&self.excitations)?;
        for (i, a) in self.analyses.iter().enumerate() {
            let field = format!("analyses[{i}]");
            check_name(&format!("{field}.name"), a.name())?;
            if let Some(j) = self.analyses[..i].iter().position(|o| o.name() == a.name()) {
                return Err(Error::invalid(
                    format!("{field}.name"),
                    format!(
                        "\"{}\" is already the name of analyses[{j}] (names must be unique: they name the output files)",
                        a.name()
                    ),
                ));
            }
            a.validate(&field, model.as_ref())?;
        }
        Ok(model)
    }
}

/// A lower-case reason for an I/O error ("no such file or directory").
pub(crate) fn io_reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    // "No such file or directory (os error 2)" -> "no such file or directory"
    let s = s.split(" (os error").next().unwrap_or(&s).to_string();
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => s,
    }
}

/// An analysis name becomes `<name>.csv`: it must be a plain file stem.
fn check_name(field: &str, name: &str) -> Result<()> {
    if name.is_empty() {
        return Err(Error::invalid(field, "must not be empty"));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
    {
        return Err(Error::invalid(
            field,
            format!("\"{name}\" contains '{c}'; use letters, digits, '_' and '-' (it names the output files)"),
        ));
    }
    if name == "summary" {
        return Err(Error::invalid(
            field,
            "\"summary\" is reserved for summary.json",
        ));
    }
    Ok(())
}

/// One line: `path:line:col: <table>: message`.
fn parse_error(text: &str, path: &str, e: &toml::de::Error) -> Error {
    let message = one_line(e.message());
    match e.span() {
        Some(span) => {
            let (line, col) = line_col(text, span.start);
            let table = table_path(text, span.start);
            let location = format!("{path}:{line}:{col}");
            if table.is_empty() {
                Error::invalid(location, message)
            } else {
                Error::invalid(location, format!("{table}: {message}"))
            }
        }
        None => Error::invalid(path, message),
    }
}

/// Collapses a multi-line message into one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 1-based line and column (in characters) of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..floor_char_boundary(text, offset)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The dotted path of the table that contains byte `offset` (`model.bearings[1]`,
/// `analyses[0]`), from the `[table]` / `[[array]]` headers above it, with the key of an
/// inline table on the error's line appended (`model.bearings[1].law`). Empty at top level.
/// A heuristic for messages only: it reads headers line by line and ignores quoting.
fn table_path(text: &str, offset: usize) -> String {
    let offset = floor_char_boundary(text, offset.min(text.len()));
    let mut path = String::new();
    // Count of [[array]] occurrences per full header name, to give indices.
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    let mut line_start = 0;
    let mut error_line = "";
    for line in text.split_inclusive('\n') {
        let line_end = line_start + line.len();
        let t = strip_comment(line).trim();
        if line_start > offset {
            break;
        }
        if offset < line_end {
            error_line = line;
        }
        if let Some(name) = t.strip_prefix("[[").and_then(|s| s.strip_suffix("]]")) {
            let name = name.trim().to_string();
            let n = counts.entry(name.clone()).or_insert(0);
            *n += 1;
            // Arrays nested under an array of tables restart their count per parent; this
            // covers `[[model.bearings]]` under a single `[model]`, which is what configs use.
            path = indexed(&name, &counts);
        } else if let Some(name) = t.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            path = indexed(name.trim(), &counts);
        }
        line_start = line_end;
    }
    // An inline table on the error's line: `law = { ... }`.
    let t = strip_comment(error_line).trim();
    if let Some((key, value)) = t.split_once('=') {
        if value.trim_start().starts_with('{') {
            let key = key.trim();
            if !key.is_empty() && !key.starts_with('[') {
                if path.is_empty() {
                    path = key.to_string();
                } else {
                    path = format!("{path}.{key}");
                }
            }
        }
    }
    path
}

/// `a.b.c` with `[i]` after every prefix that is an array of tables (its latest index).
fn indexed(name: &str, counts: &std::collections::HashMap<String, usize>) -> String {
    let mut out = String::new();
    let mut prefix = String::new();
    for (i, part) in name.split('.').map(str::trim).enumerate() {
        if i > 0 {
            prefix.push('.');
            out.push('.');
        }
        prefix.push_str(part);
        out.push_str(part);
        if let Some(n) = counts.get(&prefix) {
            out.push_str(&format!("[{}]", n - 1));
        }
    }
    out
}

fn strip_comment(line: &str) -> &str {
    // Good enough for headers and `key = {` detection: configs rarely put '#' in strings.
    line.split('#').next().unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_paths_follow_headers_and_arrays() {
        let text = "[model]\nmass = 1\n[[model.bearings]]\nname='a'\n[[model.bearings]]\nlaw = { type = 'x' }\n[[analyses]]\nname='c'\n";
        let at = |s: &str| text.find(s).unwrap();
        assert_eq!(table_path(text, at("mass")), "model");
        assert_eq!(table_path(text, at("name='a'")), "model.bearings[0]");
        assert_eq!(table_path(text, at("law")), "model.bearings[1].law");
        assert_eq!(table_path(text, at("name='c'")), "analyses[0]");
        assert_eq!(table_path(text, 0), "model");
        assert_eq!(line_col(text, at("law")), (6, 1));
        assert_eq!(line_col(text, at("type")), (6, 9));
    }

    #[test]
    fn names_must_be_file_stems() {
        assert!(check_name("n", "sweep_1-a").is_ok());
        assert!(check_name("n", "a/b")
            .unwrap_err()
            .to_string()
            .starts_with("n: "));
        assert!(check_name("n", "summary").is_err());
        assert!(check_name("n", "").is_err());
    }
}
