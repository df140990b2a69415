//! Model-agnostic post-processing of time histories (spec section 4, "post-processing"):
//!
//! - [`spectrum`]: zero-mean, Hann-windowed, amplitude-correct one-sided spectrum (`rustfft`);
//! - [`peaks`]: spectral peaks with interpolated frequencies;
//! - [`poincare`]: Poincare sampling times (once per shaft revolution) and the verdict
//!   periodic (k points) / quasi-periodic (points on m closed curves) / unclassified;
//! - [`response_spectrum`]: SDOF response spectra of a base acceleration record (Nigam &
//!   Jennings 1969);
//! - [`Table`]: named columns, the shape of every CSV the CLI writes.

pub mod order_tracking;
pub mod peaks;
pub mod poincare;
pub mod response_spectrum;
pub mod spectrum;

pub use peaks::{find_peaks, Peak, PeakParams};
pub use poincare::{classify, classify_section, poincare_times, Verdict, VerdictParams};
pub use spectrum::{amplitude_spectrum, Spectrum};

use serde::Serialize;

/// Named columns of equal length (`columns[i]` names `data[i]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Table {
    pub columns: Vec<String>,
    pub data: Vec<Vec<f64>>,
}

impl Table {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .position(|c| c == name)
            .map(|i| self.data[i].as_slice())
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, |c| c.len())
    }
    /// Row `r` as a vector.
    pub fn row(&self, r: usize) -> Vec<f64> {
        self.data.iter().map(|c| c[r]).collect()
    }
    /// Writes the table as CSV (header line, then `{:e}`-formatted rows, full precision).
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        writeln!(out, "{}", self.columns.join(","))?;
        let mut line = String::new();
        for r in 0..self.rows() {
            line.clear();
            for (i, c) in self.data.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&format!("{:e}", c[r]));
            }
            writeln!(out, "{line}")?;
        }
        Ok(())
    }
}
