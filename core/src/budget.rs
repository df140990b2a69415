//! Resource limits: every size a config derives (output samples, sweep points, continuation
//! points, time steps) is estimated with checked arithmetic and refused above a limit before
//! anything is allocated or run.
//!
//! - [`Budget`]: the in-memory result and output an analysis may build, in bytes (the CLI's
//!   `--max-output-mb`, default [`DEFAULT_MAX_OUTPUT_MB`]). [`Budget::check`] refuses `count`
//!   items of `bytes_per_item` each above it, with one line naming the field, the count, the
//!   bytes and the limit:
//!   `analyses[0].output_step: 3.0e11 output samples (1.2e14 bytes); the limit is 2000 MB
//!   (--max-output-mb), 5.1e6 output samples`.
//! - [`check_count`]: a count against a count limit (a solver's `max_steps`).
//!
//! The per-item sizes are estimates (the analysis' tables, their CSV text at about 24 bytes a
//! number, the per-item bookkeeping), documented beside each analysis' check.

use crate::{Error, Result};

/// The default of `--max-output-mb`: 2000 MB of in-memory results and output per analysis.
pub const DEFAULT_MAX_OUTPUT_MB: u64 = 2000;

/// Bytes one number takes in a CSV file (up to 17 significant digits, sign, exponent,
/// separator), for output-size estimates.
pub const CSV_BYTES_PER_NUMBER: u64 = 24;

/// The memory and output an analysis may use (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Largest in-memory result plus output of one analysis (bytes).
    pub max_bytes: u64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget::from_mb(DEFAULT_MAX_OUTPUT_MB)
    }
}

impl Budget {
    /// A budget of `mb` megabytes (1 MB = 1e6 bytes).
    pub fn from_mb(mb: u64) -> Self {
        Budget {
            max_bytes: mb.saturating_mul(1_000_000),
        }
    }

    /// The limit in MB (for messages).
    pub fn mb(&self) -> f64 {
        self.max_bytes as f64 / 1e6
    }

    /// Refuses `count` items (`what`: "output samples") of `bytes_per_item` bytes each when
    /// their total exceeds the budget or does not fit in 64 bits. `count` is an estimate and
    /// may be any number (inf, NaN and negative counts are refused as too many).
    pub fn check(&self, field: &str, what: &str, count: f64, bytes_per_item: u64) -> Result<()> {
        let bytes = (count.is_finite() && count >= 0.0 && count < u64::MAX as f64)
            .then(|| (count.ceil() as u64).checked_mul(bytes_per_item.max(1)))
            .flatten();
        match bytes {
            Some(b) if b <= self.max_bytes => Ok(()),
            _ => {
                let total = count * bytes_per_item.max(1) as f64;
                Err(Error::invalid(
                    field,
                    format!(
                        "{} {what} ({} bytes); the limit is {} MB (--max-output-mb), {} {what}",
                        sci(count),
                        sci(total),
                        self.mb(),
                        sci((self.max_bytes / bytes_per_item.max(1)) as f64)
                    ),
                ))
            }
        }
    }
}

/// Refuses `count` (`what`: "steps") above `limit`, naming the limit's field `limit_field`:
/// `analyses[0].solver.step: 3.0e12 steps; the limit is analyses[0].solver.max_steps = 1.0e7`.
pub fn check_count(
    field: &str,
    what: &str,
    count: f64,
    limit: u64,
    limit_field: &str,
) -> Result<()> {
    if count.is_finite() && count >= 0.0 && count <= limit as f64 {
        return Ok(());
    }
    Err(Error::invalid(
        field,
        format!(
            "{} {what}; the limit is {limit_field} = {}",
            sci(count),
            sci(limit as f64)
        ),
    ))
}

/// The points of the grid `0, step, 2 step, ... <= span` (within 1e-9 of a step) as a float,
/// for [`Budget::check`]; infinite when `span / step` overflows.
pub fn grid_points(span: f64, step: f64) -> f64 {
    (span / step + 1e-9).floor() + 1.0
}

/// `1.0e11`-style scientific notation, or `inf`.
pub fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1e}")
    } else {
        "inf".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_names_the_field_the_count_and_the_limit() {
        let b = Budget::from_mb(2000);
        assert!(b.check("f", "samples", 1e6, 100).is_ok());
        // Exactly at the limit passes, one item more does not.
        assert!(b.check("f", "samples", 2e7, 100).is_ok());
        let e = b.check("f", "samples", 2e7 + 1.0, 100).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f: 2.0e7 samples (2.0e9 bytes); the limit is 2000 MB (--max-output-mb), 2.0e7 samples"
        );
    }

    #[test]
    fn check_refuses_what_does_not_fit_in_64_bits() {
        let b = Budget {
            max_bytes: u64::MAX,
        };
        // 2^62 items of 8 bytes overflow u64: refused, not wrapped.
        let e = b.check("f", "samples", 2f64.powi(62), 8).unwrap_err();
        assert!(e.to_string().starts_with("f: 4.6e18 samples"), "{e}");
        for c in [f64::INFINITY, f64::NAN, -1.0, 1e300] {
            assert!(b.check("f", "x", c, 1).is_err(), "{c}");
        }
        assert!(sci(f64::INFINITY) == "inf");
    }

    #[test]
    fn check_count_names_the_limit_field() {
        assert!(check_count("s.step", "steps", 1e7, 10_000_000, "s.max_steps").is_ok());
        let e = check_count("s.step", "steps", 3e12, 10_000_000, "s.max_steps").unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.step: 3.0e12 steps; the limit is s.max_steps = 1.0e7"
        );
        assert!(check_count("s", "steps", f64::NAN, 10, "m").is_err());
    }

    #[test]
    fn grid_points_counts_both_ends() {
        assert_eq!(grid_points(1.0, 0.1), 11.0);
        assert!((grid_points(0.3, 1e-300) / 3e299 - 1.0).abs() < 1e-12);
        assert_eq!(grid_points(1e300, 1e-300), f64::INFINITY);
    }
}
