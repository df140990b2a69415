//! Output files: CSV formatting and the all-or-nothing write of a run's files.
//!
//! [`write_all`] writes a set of in-memory files into the output directory so that a reader can
//! trust what it sees:
//!
//! 1. every file is written into one private temporary directory created inside the output
//!    directory (`.whirl-XXXXXX`, random name, mode 0700, each file created exclusively), so
//!    no predictable name exists that a planted link could redirect;
//! 2. the previous `summary.json` is removed (the old run is no longer committed), then the
//!    files are renamed into place one by one (a rename replaces a link at the target instead
//!    of following it), and `summary.json` goes last: it is the commit record;
//! 3. the files that the previous `summary.json` listed and this run does not write are removed;
//!    anything else in the directory is left alone.
//!
//! If a write fails before the renames, the temporary directory is removed and the directory
//! is as it was. On SIGINT or SIGTERM (with [`remove_uncommitted_on_signal`] installed, as the
//! `whirl` command does) the handler waits for the file being written or, once the renames
//! have begun, for all of them and the removal of stale files, then removes the temporary
//! directory and exits: a reader sees
//! the previous `summary.json` with its files or the new one with its files. Only a kill that
//! cannot be caught (SIGKILL, a crash) or a failing rename leaves the directory without a
//! `summary.json` (the old one is removed before the first rename), which then says that it
//! holds no committed run.

use crate::analyses::OutputFile;
use crate::config::io_reason;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use whirl_core::{Error, Result};

/// The commit record of a run, written last.
pub const SUMMARY: &str = "summary.json";

/// Temporary directories of the writes in progress. A writer holds the lock while it writes a
/// file and during the whole rename phase; the signal handler takes it, removes what is
/// listed, and exits.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by the signal handler before it takes [`PENDING`]'s lock.
static CANCELLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// [`pending`] for a writer's next step: once a signal has come, the writer lets the handler
/// have the lock and waits for the process to end (the handler exits), so a signal stops the
/// write at the next file instead of waiting for a lock the writer keeps taking again.
fn next_step() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    let guard = pending();
    if CANCELLED.load(std::sync::atomic::Ordering::SeqCst) {
        drop(guard);
        loop {
            std::thread::park();
        }
    }
    guard
}

/// Installs the SIGINT/SIGTERM handler of the `whirl` command (`signal-hook`): on a signal it
/// waits for the file or rename step under way, removes every uncommitted temporary
/// directory, prints one line on stderr and exits with 128 + the signal number (130, 143).
pub fn remove_uncommitted_on_signal() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("whirl-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                CANCELLED.store(true, std::sync::atomic::Ordering::SeqCst);
                let dirs = pending();
                for d in dirs.iter() {
                    let _ = std::fs::remove_dir_all(d);
                }
                let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                let what = if dirs.is_empty() {
                    "nothing was being written".to_string()
                } else {
                    format!(
                        "removed the uncommitted output {}",
                        dirs.iter()
                            .map(|d| d.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                eprintln!("error: interrupted by {name}: {what}");
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}

/// A temporary directory listed in [`PENDING`] while it lives.
struct Pending(tempfile::TempDir);

impl Pending {
    fn new(dir: &Path) -> std::io::Result<Pending> {
        let mut b = tempfile::Builder::new();
        b.prefix(".whirl-");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            b.permissions(std::fs::Permissions::from_mode(0o700));
        }
        let mut list = pending();
        let t = b.tempdir_in(dir)?;
        list.push(t.path().to_path_buf());
        Ok(Pending(t))
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        pending().retain(|p| p != self.0.path());
    }
}

/// A plain file name inside the output directory: no separator, not hidden, not `.`/`..`.
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0'])
        && Path::new(name).file_name() == Some(std::ffi::OsStr::new(name))
}

/// The file names a `summary.json` lists: its top-level `files` and each analysis' `files`.
pub fn summary_files(summary: &serde_json::Value) -> Vec<String> {
    let names = |v: Option<&serde_json::Value>| -> Vec<String> {
        v.and_then(|f| f.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut v = names(summary.get("files"));
    if let Some(a) = summary.get("analyses").and_then(|a| a.as_object()) {
        for e in a.values() {
            v.extend(names(e.get("files")));
        }
    }
    v.sort();
    v.dedup();
    v
}

fn io_error(path: &Path, what: &str, e: &std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        message: format!("{what}: {}", io_reason(e)),
    }
}

/// A number for CSV and terminal output: the shortest text that reads back to the same f64,
/// in exponent form outside 1e-4..1e7; `nan`, `inf`, `-inf` for non-finite values.
pub fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else if v == 0.0 || (1e-4..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `NaN`, `inf` or `-inf`, for messages about a non-finite `v`.
pub fn non_finite_name(v: f64) -> &'static str {
    if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// The first non-finite number in a CSV document: `(column, row, value)`, the row counted from
/// 1 after the header. Cells that are not numbers (names, empty cells) are skipped; `nan`,
/// `inf`, `infinity` in any case and sign count as numbers, as Rust parses them.
pub fn first_non_finite(csv: &[u8]) -> Option<(String, usize, f64)> {
    let text = String::from_utf8_lossy(csv);
    let mut lines = text.lines();
    let header = split_csv_line(lines.next()?);
    let bad = |c: usize, r: usize, cell: &str| -> Option<(String, usize, f64)> {
        if !may_be_non_finite(cell) {
            return None;
        }
        let v = cell.trim().parse::<f64>().ok().filter(|v| !v.is_finite())?;
        let col = header
            .get(c)
            .cloned()
            .unwrap_or_else(|| format!("{}", c + 1));
        Some((col, r + 1, v))
    };
    for (r, line) in lines.enumerate() {
        let found = if line.contains('"') {
            let cells = split_csv_line(line);
            cells.iter().enumerate().find_map(|(c, x)| bad(c, r, x))
        } else {
            line.split(',').enumerate().find_map(|(c, x)| bad(c, r, x))
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

/// False when `cell` cannot parse to a non-finite f64: no `n`/`i` (`nan`, `inf`, `infinity`),
/// an exponent of at most two digits and at most 300 characters (an f64 overflows only past
/// 1.8e308). A fast filter before `parse`, which decides the rest.
fn may_be_non_finite(cell: &str) -> bool {
    let b = cell.as_bytes();
    if b.len() > 300 || b.iter().any(|c| matches!(c, b'n' | b'N' | b'i' | b'I')) {
        return true;
    }
    match b.iter().position(|&c| c == b'e' || c == b'E') {
        Some(p) => b[p + 1..].iter().filter(|c| c.is_ascii_digit()).count() > 2,
        None => false,
    }
}

/// The cells of one CSV line as [`Csv::row`] writes them (quoted cells with `""` escapes).
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    cells.push(cur);
    cells
}

/// A CSV document built row by row.
#[derive(Clone, Debug, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// Starts a CSV with its header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        let mut c = Csv::default();
        c.row(header.iter().map(|s| s.as_ref().to_string()));
        c
    }

    /// Appends a row of already formatted cells (quoted when they contain a comma or quote).
    pub fn row<I: IntoIterator<Item = String>>(&mut self, cells: I) {
        let mut first = true;
        for c in cells {
            if !first {
                self.text.push(',');
            }
            first = false;
            if c.contains([',', '"', '\n']) {
                self.text.push('"');
                self.text.push_str(&c.replace('"', "\"\""));
                self.text.push('"');
            } else {
                self.text.push_str(&c);
            }
        }
        self.text.push('\n');
    }

    /// Appends a row of numbers.
    pub fn numbers(&mut self, values: &[f64]) {
        self.row(values.iter().map(|v| num(*v)));
    }

    /// The CSV bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        self.text.into_bytes()
    }
}

/// Writes `files` into `dir` (created if missing), all or nothing, `summary.json` last (see
/// the module doc). Returns the written paths, in the order of `files`.
pub fn write_all(dir: &Path, files: &[OutputFile]) -> Result<Vec<PathBuf>> {
    let shown = dir.display().to_string();
    let mut names: Vec<&str> = Vec::with_capacity(files.len());
    for f in files {
        if !plain_name(&f.name) || names.contains(&f.name.as_str()) {
            return Err(Error::Io {
                path: dir.join(&f.name).display().to_string(),
                message: if plain_name(&f.name) {
                    "two outputs of this run have this name (nothing was written)".into()
                } else {
                    "not a plain file name (nothing was written)".into()
                },
            });
        }
        names.push(&f.name);
    }
    let existed = dir.is_dir();
    if dir.exists() && !existed {
        return Err(Error::Io {
            path: shown,
            message: "the output path exists and is not a directory".into(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: shown.clone(),
        message: format!("cannot create the output directory: {}", io_reason(&e)),
    })?;
    let result = write_committed(dir, files);
    if result.is_err() && !existed {
        let _ = std::fs::remove_dir(dir);
    }
    result
}

/// The previous run's `summary.json` if it is a plain file (not a link, a FIFO or a device)
/// of at most 64 MiB that parses.
fn previous_summary(path: &Path) -> Option<serde_json::Value> {
    use std::io::Read;
    const LIMIT: u64 = 64 << 20;
    let plain = |m: &std::fs::Metadata| m.is_file() && m.len() <= LIMIT;
    if !std::fs::symlink_metadata(path).is_ok_and(|m| plain(&m)) {
        return None;
    }
    let file = std::fs::File::open(path).ok()?;
    if !file.metadata().is_ok_and(|m| plain(&m)) {
        return None;
    }
    let mut bytes = Vec::new();
    file.take(LIMIT).read_to_end(&mut bytes).ok()?;
    serde_json::from_slice(&bytes).ok()
}

/// [`write_all`] once the directory exists.
fn write_committed(dir: &Path, files: &[OutputFile]) -> Result<Vec<PathBuf>> {
    let temp =
        Pending::new(dir).map_err(|e| io_error(dir, "cannot create a temporary directory", &e))?;
    let tdir = temp.0.path();
    for f in files {
        let _lock = next_step();
        let path = tdir.join(&f.name);
        let write = || -> std::io::Result<()> {
            let mut file = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)?;
            file.write_all(&f.bytes)?;
            file.sync_all()
        };
        write().map_err(|e| io_error(&path, "cannot write", &e))?;
    }
    // Nothing is replaced unless every target can be: a directory in the way fails here.
    for f in files {
        let target = dir.join(&f.name);
        if let Ok(m) = std::fs::symlink_metadata(&target) {
            if m.is_dir() {
                return Err(Error::Io {
                    path: target.display().to_string(),
                    message: "a directory is in the way of an output file (nothing was written)"
                        .into(),
                });
            }
        }
    }
    let summary = dir.join(SUMMARY);
    let old = previous_summary(&summary);
    let commit = files.iter().position(|f| f.name == SUMMARY);
    // The renames, the commit and the removal of stale files run to the end once begun.
    let lock = next_step();
    if commit.is_some() {
        match std::fs::remove_file(&summary) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io_error(&summary, "cannot replace", &e)),
        }
    }
    let order = (0..files.len())
        .filter(|&i| Some(i) != commit)
        .chain(commit);
    for i in order {
        let name = &files[i].name;
        if Some(i) == commit {
            // The renames before the commit record are on disk before it.
            let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
        }
        let target = dir.join(name);
        std::fs::rename(tdir.join(name), &target).map_err(|e| {
            io_error(
                &target,
                if commit.is_some() {
                    "cannot move into place (no summary.json: the directory holds no committed run)"
                } else {
                    "cannot move into place"
                },
                &e,
            )
        })?;
    }
    let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
    // Committed. The files of the previous run that this one does not write go.
    if let (Some(old), Some(_)) = (old, commit) {
        for name in summary_files(&old) {
            if plain_name(&name) && !files.iter().any(|f| f.name == name) {
                let p = dir.join(&name);
                if std::fs::symlink_metadata(&p).is_ok_and(|m| !m.is_dir()) {
                    let _ = std::fs::remove_file(&p);
                }
            }
        }
    }
    // The (now empty) temporary directory is no longer the handler's business.
    let mut lock = lock;
    lock.retain(|p| p != tdir);
    drop(lock);
    drop(temp);
    Ok(files.iter().map(|f| dir.join(&f.name)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0, 1.0, 0.1, 18.23017, 1e-10, 2.5e8, -3.75, 1300.0, 0.00012,
        ] {
            let s = num(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        assert_eq!(num(1e-10), "1e-10");
        assert_eq!(num(1300.0), "1300");
        assert_eq!(num(f64::NAN), "nan");
    }

    #[test]
    fn csv_quotes_cells_with_commas() {
        let mut c = Csv::new(&["a", "b"]);
        c.row(["x,y".to_string(), "z".to_string()]);
        c.numbers(&[1.5, 2.0]);
        assert_eq!(
            String::from_utf8(c.into_bytes()).unwrap(),
            "a,b\n\"x,y\",z\n1.5,2\n"
        );
    }

    #[test]
    fn write_all_is_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let files = vec![
            OutputFile {
                name: "a.csv".into(),
                bytes: b"1\n".to_vec(),
            },
            // A name with a directory that does not exist makes the second write fail.
            OutputFile {
                name: "no/such/b.csv".into(),
                bytes: b"2\n".to_vec(),
            },
        ];
        assert!(write_all(&out, &files).is_err());
        assert!(
            !out.exists(),
            "the output directory created for the run is removed again"
        );
        let ok = write_all(&out, &files[..1]).unwrap();
        assert_eq!(ok.len(), 1);
        assert_eq!(std::fs::read(out.join("a.csv")).unwrap(), b"1\n");
        let names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "no temporary files left: {names:?}");
    }

    fn file(name: &str, text: &str) -> OutputFile {
        OutputFile {
            name: name.into(),
            bytes: text.as_bytes().to_vec(),
        }
    }

    #[test]
    fn a_directory_in_the_way_fails_before_anything_is_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        std::fs::write(out.join("a.csv"), "old a\n").unwrap();
        std::fs::write(out.join(SUMMARY), "{}\n").unwrap();
        std::fs::create_dir(out.join("b.csv")).unwrap();
        let files = [
            file("a.csv", "new a\n"),
            file("b.csv", "b\n"),
            file(SUMMARY, "{\"n\":1}\n"),
        ];
        let e = write_all(out, &files).unwrap_err();
        assert!(e.to_string().contains("a directory is in the way"), "{e}");
        assert_eq!(
            std::fs::read_to_string(out.join("a.csv")).unwrap(),
            "old a\n"
        );
        assert_eq!(std::fs::read_to_string(out.join(SUMMARY)).unwrap(), "{}\n");
        let mut names: Vec<_> = std::fs::read_dir(out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["a.csv", "b.csv", SUMMARY],
            "no temporary directory left"
        );
        // Names that are not plain file names, or twice the same, are refused up front.
        for bad in [
            vec![file("../x.csv", "")],
            vec![file(".hidden", "")],
            vec![file("a/b.csv", "")],
            vec![file("a.csv", ""), file("a.csv", "")],
        ] {
            assert!(write_all(out, &bad).is_err(), "{:?}", bad[0].name);
        }
        assert!(!dir.path().join("x.csv").exists());
    }

    #[cfg(unix)]
    #[test]
    fn the_temporary_directory_is_private_and_listed_while_it_lives() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = Pending::new(dir.path()).unwrap();
        let path = p.0.path().to_path_buf();
        assert_eq!(path.parent(), Some(dir.path()));
        assert!(path
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .starts_with(".whirl-"));
        let mode = std::fs::metadata(&path).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);
        assert!(pending().contains(&path));
        drop(p);
        assert!(!pending().contains(&path));
        assert!(!path.exists());
    }

    #[test]
    fn summary_files_are_the_top_level_and_per_analysis_lists() {
        let v = serde_json::json!({
            "files": ["a.csv", "b.csv"],
            "analyses": { "a": { "files": ["a.csv", "a.svg"] }, "x": { "files": 3 } }
        });
        assert_eq!(summary_files(&v), ["a.csv", "a.svg", "b.csv"]);
        assert!(summary_files(&serde_json::json!([1])).is_empty());
    }
}
