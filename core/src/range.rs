//! Parameter ranges as a config gives them: `{ start, stop, step }` or an explicit list.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// An inclusive, evenly stepped range: `start, start + step, ..., stop`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

impl Range {
    /// The values, computed as `start + i step` (no accumulated round-off); `stop` is included
    /// when it lies on the grid to within 1e-9 of a step.
    pub fn values(&self, field: &str) -> Result<Vec<f64>> {
        let Range { start, stop, step } = *self;
        crate::error::require_finite(field, &[start, stop, step])?;
        if step <= 0.0 {
            return Err(Error::invalid(
                format!("{field}.step"),
                format!("must be > 0, got {step}"),
            ));
        }
        if stop < start {
            return Err(Error::invalid(
                field,
                format!("reversed range: stop {stop} < start {start}"),
            ));
        }
        let n = ((stop - start) / step + 1e-9).floor() as usize + 1;
        if n > 10_000_000 {
            return Err(Error::invalid(
                field,
                format!("{n} points is too many (at most 1e7)"),
            ));
        }
        Ok((0..n).map(|i| start + i as f64 * step).collect())
    }
}

/// Either an explicit list of values or a [`Range`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Values {
    List(Vec<f64>),
    Range(Range),
}

impl Values {
    /// The values; an empty list or a non-finite entry is an error naming `field`.
    pub fn values(&self, field: &str) -> Result<Vec<f64>> {
        let v = match self {
            Values::List(v) => v.clone(),
            Values::Range(r) => r.values(field)?,
        };
        if v.is_empty() {
            return Err(Error::invalid(field, "is empty"));
        }
        crate::error::require_finite(field, &v)?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_includes_stop_without_drift() {
        let v = Range {
            start: 1.0,
            stop: 60.0,
            step: 0.01,
        }
        .values("f")
        .unwrap();
        assert_eq!(v.len(), 5901);
        assert_eq!(*v.last().unwrap(), 1.0 + 5900.0 * 0.01);
        assert!((v[5900] - 60.0).abs() < 1e-12);
    }

    #[test]
    fn bad_ranges_name_the_field() {
        let e = Range {
            start: 2.0,
            stop: 1.0,
            step: 0.1,
        }
        .values("a.b")
        .unwrap_err();
        assert!(e.to_string().starts_with("a.b: reversed"), "{e}");
        let e = Range {
            start: 0.0,
            stop: 1.0,
            step: 0.0,
        }
        .values("a.b")
        .unwrap_err();
        assert!(e.to_string().starts_with("a.b.step"), "{e}");
        let e = Values::List(vec![]).values("s").unwrap_err();
        assert!(e.to_string().contains("empty"));
    }
}
