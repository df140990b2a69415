//! The config file: `[model]`, `[[excitations]]`, `[[analyses]]`, each a plugin named by `type`.
//!
//! [`Config::parse`] turns serde's and toml's errors into one line
//! `FILE:LINE:COLUMN: <table>: <message>` (the table is the dotted config path the error falls
//! in, e.g. `model.bearings[1]`), so a misspelt or missing field is found at once; a plugin
//! `type` nobody registered names the registered ones and how a plugin crate is linked
//! (`model.type: unknown type "jeffcott"; registered models: fe_rotor, rigid_rotor. ...`). Physical
//! validation is the plugins' own (`ModelConfig::build`, `Analysis::validate`); their errors
//! name the field (`model.mass: must be a finite number > 0, got -1`).

use crate::analyses::Analysis;
use serde::{Deserialize, Serialize};
use whirl_core::plugin::Kind;
use whirl_core::{Budget, Error, Excitation, Model, ModelConfig, Result};

/// A whole config file.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// the model table `[model]`; its `type` picks the model plugin
    pub model: Box<dyn ModelConfig>,
    /// array of tables `[[excitations]]`, each with a `type`; analyses refer to them by index (0 is
    /// the first)
    #[serde(default)]
    pub excitations: Vec<Box<dyn Excitation>>,
    /// array of tables `[[analyses]]`, each with a `name` (unique; names its output files) and a
    /// `type`; run in order
    pub analyses: Vec<Box<dyn Analysis>>,
}

impl Config {
    /// Parses `text`; `path` names the file in error messages. Files the excitations name
    /// (`excitations[i].file`) are read relative to the current directory: a config given as
    /// text has no directory of its own ([`Config::parse_in`] gives one).
    pub fn parse(text: &str, path: &str) -> Result<Config> {
        Config::parse_in(text, path, std::path::Path::new(""))
    }

    /// Parses `text` and reads the files its excitations name relative to `dir`
    /// ([`Excitation::load_files`]); `path` names the file in error messages.
    pub fn parse_in(text: &str, path: &str, dir: &std::path::Path) -> Result<Config> {
        // The solvers register with typetag at link time; keep their crate linked.
        let _ = whirl_solvers::ensure_linked();
        let mut config: Config = toml::from_str(text).map_err(|e| parse_error(text, path, &e))?;
        for (i, e) in config.excitations.iter_mut().enumerate() {
            e.load_files(&whirl_core::excitation_field(i), dir)?;
        }
        Ok(config)
    }

    /// Reads and parses the file at `path`; the excitations' files are read relative to its
    /// directory.
    pub fn read(path: &std::path::Path) -> Result<Config> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: shown.clone(),
            message: format!("cannot read the config file: {}", io_reason(&e)),
        })?;
        let dir = path.parent().unwrap_or(std::path::Path::new(""));
        Config::parse_in(&text, &shown, dir)
    }

    /// [`Config::build_within`] the default [`Budget`] (2000 MB per analysis).
    pub fn build(&self) -> Result<Box<dyn Model>> {
        self.build_within(&Budget::default())
    }

    /// Builds the model with the excitations attached and validates every analysis against
    /// it (names unique and usable as file names, no two analyses writing the same file,
    /// indices in range, ranges not empty, sizes within `budget`: [`Analysis::check_budget`]).
    pub fn build_within(&self, budget: &Budget) -> Result<Box<dyn Model>> {
        if self.analyses.is_empty() {
            return Err(Error::invalid(
                "analyses",
                "the config has no [[analyses]]: nothing to run",
            ));
        }
        let model = whirl_core::build_model(self.model.as_ref(), &self.excitations)?;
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
            a.validate_in(&field, self, model.as_ref())?;
            a.check_budget(&field, model.as_ref(), budget)?;
        }
        crate::analyses::check_collisions(&self.analyses)?;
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

/// One line: `path:line:col: <config path>: message`.
///
/// toml reports errors inside plugin tables (`typetag` buffers them) at the table's header,
/// so for those the offending line is searched: the last line of the table whose removal
/// changes the error (earlier lines can only change it into "missing field"; later ones cannot
/// change it, since deserialization stops at the culprit).
fn parse_error(text: &str, path: &str, e: &toml::de::Error) -> Error {
    let raw = e.message().trim();
    let message = friendly(&one_line(raw));
    let Some(span) = e.span() else {
        return Error::invalid(path, message);
    };
    let mut offset = span.start;
    let mut key = None;
    let at_header = strip_comment(line_at(text, span.start))
        .trim_start()
        .starts_with('[');
    if at_header && !raw.starts_with("missing field") {
        if let Some((off, k)) = find_culprit(text, span.start, raw) {
            offset = off;
            // "unknown field `k`" names the key itself; otherwise the key is the field.
            if !raw.starts_with(&format!("unknown field `{k}`")) {
                key = Some(k);
            }
        }
    }
    let (mut line, mut col) = line_col(text, offset);
    let mut table = table_path(text, offset);
    if let Some(k) = key {
        table = if table.is_empty() {
            k
        } else {
            format!("{table}.{k}")
        };
    }
    let mut message = message;
    if let Some((kind, names)) = unknown_plugin(raw, &table) {
        // Point at the unknown name and list the registered ones.
        let name = raw.split('`').nth(1).unwrap_or("");
        if let Some(off) = type_value_offset(text, offset, name) {
            (line, col) = line_col(text, off);
        }
        table = format!("{table}.type");
        message = format!(
            "unknown type \"{name}\"; registered {}: {}. A plugin from another crate must be \
             linked into the binary: see docs/plugins.md (\"Linking a plugin crate\")",
            kind.title().to_lowercase(),
            names.join(", ")
        );
    }
    let location = format!("{path}:{line}:{col}");
    if table.is_empty() {
        Error::invalid(location, message)
    } else {
        Error::invalid(location, format!("{table}: {message}"))
    }
}

/// The plugin kind and its registered names when `raw` is typetag's "unknown variant `x`,
/// expected ..." for the plugin `type` of the table at config path `table` (`model`,
/// `model.bearings[1].law`, `excitations[0]`, `analyses[2].solver`, `analyses[2]`), not for an
/// ordinary enum field: the expected names must be the registered ones of that kind.
fn unknown_plugin(raw: &str, table: &str) -> Option<(Kind, Vec<String>)> {
    if !raw.starts_with("unknown variant `") {
        return None;
    }
    let last = table.rsplit('.').next().unwrap_or(table);
    let kind = if table == "model" {
        Kind::Model
    } else if last == "law" {
        Kind::BearingLaw
    } else if last == "solver" {
        Kind::Solver
    } else if table.starts_with("excitations[") && !table.contains('.') {
        Kind::Excitation
    } else if table.starts_with("analyses[") && !table.contains('.') {
        Kind::Analysis
    } else {
        return None;
    };
    let mut expected = crate::plugins::backticked_after_expected(raw);
    let mut names = crate::plugins::registered_names(kind);
    expected.sort();
    names.sort();
    (expected == names).then_some((kind, names))
}

/// The byte offset of the value `"name"` (or `'name'`) of a `type` key at or after `from`.
fn type_value_offset(text: &str, from: usize, name: &str) -> Option<usize> {
    let from = floor_char_boundary(text, from.min(text.len()));
    let at = [format!("\"{name}\""), format!("'{name}'")]
        .iter()
        .filter_map(|q| text[from..].find(q.as_str()))
        .min()?
        + from;
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    text[line_start..at].contains("type").then_some(at)
}

/// serde's messages for whirl's untagged enums, said in config terms.
fn friendly(message: &str) -> String {
    match message {
        "data did not match any variant of untagged enum Values" => {
            "expected a list of numbers [a, b, ...] or a range { start = .., stop = .., step = .. }"
                .into()
        }
        "data did not match any variant of untagged enum Coefficients" => {
            "expected [x, y, z] (diagonal) or a 3x3 matrix [[..], [..], [..]] of numbers".into()
        }
        m => m.to_string(),
    }
}

/// The line containing byte `offset`.
fn line_at(text: &str, offset: usize) -> &str {
    let offset = floor_char_boundary(text, offset.min(text.len()));
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    &text[start..end]
}

/// The key of a `key = value` line (not a header, comment or blank).
fn line_key(line: &str) -> Option<String> {
    let t = strip_comment(line).trim();
    if t.is_empty() || t.starts_with('[') {
        return None;
    }
    let (k, _) = t.split_once('=')?;
    let k = k.trim().trim_matches('"');
    (!k.is_empty()).then(|| k.to_string())
}

/// The header name of a `[a.b]` or `[[a.b]]` line.
fn header_name(line: &str) -> Option<&str> {
    let t = strip_comment(line).trim();
    t.strip_prefix("[[")
        .and_then(|s| s.strip_suffix("]]"))
        .or_else(|| t.strip_prefix('[').and_then(|s| s.strip_suffix(']')))
        .map(str::trim)
}

/// The offending line of an error reported at the header at `header_offset`: its byte offset
/// and key (see [`parse_error`]).
fn find_culprit(text: &str, header_offset: usize, message: &str) -> Option<(usize, String)> {
    let header = header_name(line_at(text, header_offset))?.to_string();
    let inside = format!("{header}.");
    // Lines of the table: from the header to the next header outside it.
    let mut lines = Vec::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let end = start + line.len();
        if end > header_offset {
            if start > header_offset {
                // The next header outside this table, or the next element of its array.
                if let Some(h) = header_name(line) {
                    if h == header || !h.starts_with(&inside) {
                        break;
                    }
                }
            }
            lines.push((start, line));
        }
        start = end;
    }
    // Remove one line at a time. Only the culprit's removal can give anything but the same
    // error or "missing field `<its key>`"; a required field of a table processed before the
    // culprit gives the latter too, so those are ranked by processing order below.
    let remove = |skip: &[usize]| -> Option<std::result::Result<(), toml::de::Error>> {
        let mut edited = String::with_capacity(text.len());
        for (i, (_, line)) in lines.iter().enumerate() {
            if i == 0 {
                edited.push_str(&text[..lines[0].0]);
            }
            if skip.contains(&i) {
                edited.push('\n');
            } else {
                edited.push_str(line);
            }
        }
        let tail = lines.last().map_or(text.len(), |(o, l)| o + l.len());
        edited.push_str(&text[tail..]);
        if toml::from_str::<toml::Table>(&edited).is_err() {
            return None; // part of a multi-line value: removing it breaks the syntax
        }
        Some(toml::from_str::<Config>(&edited).map(|_| ()))
    };
    let at = |i: usize| -> (usize, String) {
        let (off, line) = lines[i];
        let indent = line.len() - line.trim_start().len();
        (off + indent, line_key(line).unwrap_or_default())
    };
    let mut ambiguous = Vec::new();
    for (i, (_, line)) in lines.iter().enumerate() {
        let Some(key) = line_key(line) else { continue };
        if key == "type" {
            continue;
        }
        match remove(&[i]) {
            None => continue,
            Some(Ok(())) => return Some(at(i)),
            Some(Err(e2)) if e2.message().trim() == message => continue,
            Some(Err(e2)) if e2.message().trim() == format!("missing field `{key}`") => {
                ambiguous.push(i)
            }
            Some(Err(_)) => return Some(at(i)),
        }
    }
    // Among the ambiguous ones the culprit is processed last: with two removed, the error is
    // the missing field of the one processed first.
    let mut best = *ambiguous.first()?;
    let first_alone = |i: usize| {
        remove(&[i])
            .and_then(|r| r.err())
            .map(|e| (e.message().trim().to_string(), e.span()))
    };
    for &x in &ambiguous[1..] {
        let both = remove(&[best, x])
            .and_then(|r| r.err())
            .map(|e| (e.message().trim().to_string(), e.span()));
        if both.is_some() && both == first_alone(best) {
            best = x;
        }
    }
    Some(at(best))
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
/// `analyses[0]`), from the `[table]` / `[[array]]` headers above it. Empty at top level.
/// A heuristic for messages only: it reads headers line by line and ignores quoting.
fn table_path(text: &str, offset: usize) -> String {
    let offset = floor_char_boundary(text, offset.min(text.len()));
    let mut path = String::new();
    // Count of [[array]] occurrences per full header name, to give indices.
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let line_end = line_start + line.len();
        let t = strip_comment(line).trim();
        if line_start > offset {
            break;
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
        assert_eq!(table_path(text, at("law")), "model.bearings[1]");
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

#[cfg(test)]
mod error_tests {
    use super::*;

    pub(super) const GOOD: &str = r#"
[model]
type = "rigid_rotor"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
damping_ratio = 0.001

[[model.bearings]]
name = "left"
position = -0.33
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }

[[model.bearings]]
name = "right"
position = 0.67
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }

[[analyses]]
name = "c"
type = "campbell"
speeds_rpm = [0.0, 100.0]
"#;

    fn err(text: &str) -> String {
        Config::parse(text, "f.toml").unwrap_err().to_string()
    }

    #[test]
    fn good_config_parses() {
        let c = Config::parse(GOOD, "f.toml").unwrap();
        assert_eq!(c.analyses.len(), 1);
        assert!(c.build().is_ok());
    }

    #[test]
    fn errors_inside_plugin_tables_point_at_the_line() {
        // A wrong value type: the line and the field are found.
        let e = err(&GOOD.replace("damping_ratio = 0.001", "damping_ratio = \"high\""));
        assert_eq!(
            e,
            "f.toml:7:1: model.damping_ratio: invalid type: string \"high\", expected f64"
        );
        // An unknown law in the second bearing, not the first.
        let e = err(&GOOD
            .replacen("type = \"linear\"", "type = \"linear\"", 1)
            .replace(
                "position = 0.67\nlaw = { type = \"linear\"",
                "position = 0.67\nlaw = { type = \"lineer\"",
            ));
        assert_eq!(
            e,
            "f.toml:17:16: model.bearings[1].law.type: unknown type \"lineer\"; registered bearing laws: cubic, linear. A plugin from another crate must be linked into the binary: see docs/plugins.md (\"Linking a plugin crate\")"
        );
        // A misspelt field is reported at its own line.
        let e = err(&GOOD.replace("polar_inertia", "polar_inertai"));
        assert!(
            e.starts_with("f.toml:6:1: model: unknown field `polar_inertai`, expected one of"),
            "{e}"
        );
        // A missing field at the table's header.
        let e = err(&GOOD.replace("mass = 5670.0\n", ""));
        assert_eq!(e, "f.toml:2:1: model: missing field `mass`");
        // A malformed range, said in config terms.
        let e = err(&GOOD.replace("[0.0, 100.0]", "{ begin = 0.0 }"));
        assert!(
            e.starts_with("f.toml:22:1: analyses[0].speeds_rpm: expected a list of numbers"),
            "{e}"
        );
        assert!(!e.contains('\n'));
        // A wrong type in a required field, with required fields in earlier tables.
        let e = err(&GOOD.replace("position = 0.67", "position = \"far\""));
        assert_eq!(
            e,
            "f.toml:16:1: model.bearings[1].position: invalid type: string \"far\", expected f64"
        );
        let e = err(&GOOD.replace("mass = 5670.0", "mass = [1]"));
        assert!(
            e.starts_with("f.toml:4:1: model.mass: invalid type: sequence"),
            "{e}"
        );
    }
}
