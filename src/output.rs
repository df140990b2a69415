//! Output files: CSV formatting and atomic writes.
//!
//! [`write_all`] writes a set of in-memory files into a directory so that a reader never sees
//! a half-written file: each goes to a hidden temporary file in the same directory first, and
//! only when every one of them is complete are they renamed into place (a rename within a
//! directory is atomic). If any write fails, the temporary files are removed and nothing
//! appears.

use crate::analyses::OutputFile;
use crate::config::io_reason;
use std::io::Write;
use std::path::{Path, PathBuf};
use whirl_core::{Error, Result};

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

/// Writes `files` into `dir` (created if missing), all or nothing (see the module doc).
/// Returns the written paths.
pub fn write_all(dir: &Path, files: &[OutputFile]) -> Result<Vec<PathBuf>> {
    let shown = dir.display().to_string();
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
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(files.len());
    let result = (|| -> Result<()> {
        for f in files {
            let target = dir.join(&f.name);
            let temp = dir.join(format!(".{}.{}.tmp", f.name, std::process::id()));
            temps.push((temp.clone(), target));
            let write = || -> std::io::Result<()> {
                let mut file = std::fs::File::create(&temp)?;
                file.write_all(&f.bytes)?;
                file.sync_all()
            };
            write().map_err(|e| Error::Io {
                path: temp.display().to_string(),
                message: format!("cannot write: {}", io_reason(&e)),
            })?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        for (temp, _) in &temps {
            let _ = std::fs::remove_file(temp);
        }
        if !existed {
            let _ = std::fs::remove_dir(dir);
        }
        return Err(e);
    }
    let mut written = Vec::with_capacity(temps.len());
    for (temp, target) in &temps {
        if let Err(e) = std::fs::rename(temp, target) {
            for (t, _) in &temps {
                let _ = std::fs::remove_file(t);
            }
            return Err(Error::Io {
                path: target.display().to_string(),
                message: format!("cannot move into place: {}", io_reason(&e)),
            });
        }
        written.push(target.clone());
    }
    Ok(written)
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
}
