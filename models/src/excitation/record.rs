//! Reading a recorded time history from a CSV file, for `base_time_history` and
//! `force_time_history`: a header line `t` (or `t_s`) and named value columns, then one row of
//! numbers per sample, SI units, comma separated; blank lines and lines starting with `#` are
//! skipped (a record documents its source there). The file is hand-parsed (numbers only) so
//! that every refusal names the field, the file and the line.
//!
//! Bounds, checked before anything is held: the file at most [`MAX_FILE_BYTES`], at most
//! [`MAX_SAMPLES`] rows.

use std::io::Read;
use std::path::{Path, PathBuf};
use whirl_core::{Error, Result};

/// The largest record file read (bytes): 64 MiB, a 1e6-row, seven-column record at full
/// precision.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// The most samples (rows) of one record.
pub const MAX_SAMPLES: usize = 1_000_000;

/// A record as read: the times and the named columns, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The file as opened (the config's directory joined with `file`).
    pub path: PathBuf,
    pub t: Vec<f64>,
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Reads `file` relative to `dir`; errors name `field` (`excitations[0].file`), the path and
/// the line. `allowed` lists the column names accepted besides the time (`None`: any name);
/// `what` says what they are in the error ("base DOF").
pub fn read_record(
    field: &str,
    dir: &Path,
    file: &str,
    allowed: Option<&[&str]>,
    what: &str,
) -> Result<Record> {
    if file.trim().is_empty() {
        return Err(Error::invalid(field, "the file name is empty"));
    }
    let path = dir.join(file);
    let shown = path.display().to_string();
    let fail = |m: String| Error::invalid(field, format!("{shown}: {m}"));
    let f = std::fs::File::open(&path).map_err(|e| fail(format!("cannot open: {}", reason(&e))))?;
    let meta = f
        .metadata()
        .map_err(|e| fail(format!("cannot read: {}", reason(&e))))?;
    if !meta.is_file() {
        return Err(fail("not a regular file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "{} bytes; a record file may have at most {MAX_FILE_BYTES} bytes",
            meta.len()
        )));
    }
    let mut text = String::new();
    f.take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| fail(format!("cannot read: {}", reason(&e))))?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(fail(format!(
            "more than {MAX_FILE_BYTES} bytes (the file grew while read)"
        )));
    }
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines
        .next()
        .ok_or_else(|| fail("empty: no header line (t, then the value columns)".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names[0] != "t" && names[0] != "t_s" {
        return Err(fail(format!(
            "line {hline}: the first column must be the time t (s), got \"{}\"",
            names[0]
        )));
    }
    if names.len() < 2 {
        return Err(fail(format!(
            "line {hline}: no value column after the time t"
        )));
    }
    for (k, n) in names.iter().enumerate().skip(1) {
        if n.is_empty() {
            return Err(fail(format!("line {hline}: column {} has no name", k + 1)));
        }
        if let Some(ok) = allowed {
            if !ok.contains(n) {
                return Err(fail(format!(
                    "line {hline}: unknown column \"{n}\"; a {what} column is one of {}",
                    ok.join(", ")
                )));
            }
        }
        if names[1..k].contains(n) {
            return Err(fail(format!("line {hline}: column \"{n}\" appears twice")));
        }
    }
    let ncol = names.len();
    let mut t = Vec::new();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); ncol - 1];
    for (line, l) in lines {
        if t.len() == MAX_SAMPLES {
            return Err(fail(format!(
                "line {line}: more than {MAX_SAMPLES} samples; a record may have at most {MAX_SAMPLES}"
            )));
        }
        let mut k = 0;
        for cell in l.split(',') {
            if k == ncol {
                return Err(fail(format!(
                    "line {line}: more than the header's {ncol} values"
                )));
            }
            let cell = cell.trim();
            let v: f64 = cell.parse().map_err(|_| {
                fail(format!(
                    "line {line}: column {} (\"{}\"): \"{cell}\" is not a number",
                    k + 1,
                    names[k]
                ))
            })?;
            if !v.is_finite() {
                return Err(fail(format!(
                    "line {line}: column {} (\"{}\"): {v} is not finite",
                    k + 1,
                    names[k]
                )));
            }
            if k == 0 {
                if let Some(&prev) = t.last() {
                    if v <= prev {
                        return Err(fail(format!(
                            "line {line}: the times must increase strictly, got t = {v} s after {prev} s"
                        )));
                    }
                }
                t.push(v);
            } else {
                cols[k - 1].push(v);
            }
            k += 1;
        }
        if k < ncol {
            return Err(fail(format!(
                "line {line}: {k} values, the header has {ncol}"
            )));
        }
    }
    if t.len() < 2 {
        return Err(fail(format!(
            "{} samples; a record needs at least two",
            t.len()
        )));
    }
    Ok(Record {
        path,
        t,
        columns: names[1..].iter().map(|n| n.to_string()).zip(cols).collect(),
    })
}

/// A lower-case reason for an I/O error ("no such file or directory").
fn reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    let s = s.split(" (os error").next().unwrap_or(&s).to_string();
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => s,
    }
}

/// The checks every recorded excitation ends its `validate` with: `scale` finite, and its
/// `file` read ([`whirl_core::Excitation::load_files`]); errors name `field.scale` or
/// `field.file`.
pub(crate) fn validate_loaded(
    field: &str,
    scale: f64,
    file: &str,
    loaded: bool,
) -> whirl_core::Result<()> {
    use whirl_core::Error;
    if !scale.is_finite() {
        return Err(Error::invalid(
            format!("{field}.scale"),
            format!("must be finite, got {scale}"),
        ));
    }
    if !loaded {
        return Err(Error::invalid(
            format!("{field}.file"),
            format!(
                "{file} was not read: load the config with whirl::config::Config (read or parse), which reads the excitations' files"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fresh directory under the system temp dir for one test's files.
    pub(crate) fn temp_dir(tag: &str) -> PathBuf {
        // One directory per call: the tests run in parallel threads of one process.
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("whirl-record-{tag}-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn read(text: &str) -> Result<Record> {
        let d = temp_dir("read");
        std::fs::write(d.join("r.csv"), text).unwrap();
        read_record(
            "excitations[0].file",
            &d,
            "r.csv",
            Some(&["translation_x", "rotation_y"]),
            "base DOF",
        )
    }

    #[test]
    fn reads_a_record_with_comments() {
        let r =
            read("# source: synthetic\nt,translation_x, rotation_y\n0,1,2\n\n0.1, 3,4\n").unwrap();
        assert_eq!(r.t, vec![0.0, 0.1]);
        assert_eq!(r.columns[0], ("translation_x".into(), vec![1.0, 3.0]));
        assert_eq!(r.columns[1], ("rotation_y".into(), vec![2.0, 4.0]));
    }

    #[test]
    fn refusals_name_the_field_and_the_line() {
        let cases = [
            ("", "empty"),
            (
                "x,translation_x\n0,1\n",
                "line 1: the first column must be the time",
            ),
            (
                "t,translation_q\n0,1\n",
                "line 1: unknown column \"translation_q\"",
            ),
            ("t,translation_x,translation_x\n", "appears twice"),
            (
                "t,translation_x\n0,1\n0.1,x\n",
                "line 3: column 2 (\"translation_x\"): \"x\" is not a number",
            ),
            (
                "t,translation_x\n0,1\n0.1,NaN\n",
                "line 3: column 2 (\"translation_x\"): NaN is not finite",
            ),
            (
                "t,translation_x\n0,1\n0,2\n",
                "line 3: the times must increase strictly",
            ),
            (
                "t,translation_x\n0,1\n0.1\n",
                "line 3: 1 values, the header has 2",
            ),
            (
                "t,translation_x\n0,1\n0.1,1,2\n",
                "line 3: more than the header's 2 values",
            ),
            (
                "t,translation_x\n0,1\n",
                "1 samples; a record needs at least two",
            ),
        ];
        for (text, want) in cases {
            let e = read(text).unwrap_err().to_string();
            assert!(e.starts_with("excitations[0].file: "), "{e}");
            assert!(e.contains(want), "{text:?}: {e}");
        }
        let e = read_record(
            "excitations[1].file",
            Path::new("/nonexistent"),
            "r.csv",
            None,
            "x",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("excitations[1].file: /nonexistent/r.csv: cannot open: no such file"),
            "{e}"
        );
    }
}
