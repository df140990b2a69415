//! A recorded force on a named DOF or output point: one column of a CSV file (header `t` and
//! named columns, N or N m, [`super::record`]), interpolated by the natural cubic spline of its
//! samples ([`whirl_core::time_history`], zero outside the record) and applied to any model as
//! `F(t) += f(t) b` ([`whirl_core::forced`]), `b` the DOF's unit vector or the point's row. Its
//! sample times are breakpoints of the time integration, as for `base_time_history`.

use super::record::read_record;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use whirl_core::time_history::{Baseline, Quantity, TimeHistory};
use whirl_core::{Error, Excitation, ForceExcitation, ForceTarget, Result};

/// A recorded force f(t) on a named DOF or output point, for any model: one column of a CSV file
/// (header t (s) then named columns, N or N m, one row per sample, # comments), interpolated by
/// a natural cubic spline, zero outside the record; the solvers stop at every sample time. Give
/// the target as dof, or point with direction (docs/excitations.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ForceTimeHistory {
    /// the CSV file, relative to the config file's directory (to the current directory for a
    /// config given as text)
    pub file: String,
    /// the file's column to apply; may be omitted when the file has one value column
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "the only value column"))]
    pub column: Option<String>,
    /// the model DOF it acts on (x, theta_y, ...)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub dof: Option<String>,
    /// the output point it acts on (disk, a bearing name, ...)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub point: Option<String>,
    /// x | y: the point's row the force acts along
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "x"))]
    pub direction: Option<String>,
    /// factor on every value of the column (1 = as recorded)
    #[serde(default = "one")]
    #[schemars(extend("x-default" = "1"))]
    pub scale: f64,
    /// The interpolant, set by `load_files`.
    #[serde(skip)]
    #[schemars(skip)]
    loaded: Option<Arc<(String, TimeHistory)>>,
}

fn one() -> f64 {
    1.0
}

whirl_core::register_plugin!(Excitation, "force_time_history", ForceTimeHistory);

#[typetag::serde(name = "force_time_history")]
impl Excitation for ForceTimeHistory {
    fn load_files(&mut self, field: &str, config_dir: &std::path::Path) -> Result<()> {
        if !self.scale.is_finite() {
            return Err(Error::invalid(
                format!("{field}.scale"),
                format!("must be finite, got {}", self.scale),
            ));
        }
        let f = format!("{field}.file");
        let r = read_record(&f, config_dir, &self.file, None, "force")?;
        let shown = r.path.display().to_string();
        let names: Vec<&str> = r.columns.iter().map(|(n, _)| n.as_str()).collect();
        let values = match &self.column {
            Some(c) => r
                .columns
                .iter()
                .find(|(n, _)| n == c)
                .map(|(_, v)| v)
                .ok_or_else(|| {
                    Error::invalid(
                        format!("{field}.column"),
                        format!(
                            "{shown} has no column \"{c}\"; its columns are {}",
                            names.join(", ")
                        ),
                    )
                })?,
            None if r.columns.len() == 1 => &r.columns[0].1,
            None => {
                return Err(Error::invalid(
                    format!("{field}.column"),
                    format!(
                        "{shown} has {} value columns ({}): name the one to apply",
                        names.len(),
                        names.join(", ")
                    ),
                ))
            }
        };
        let v: Vec<f64> = values.iter().map(|v| v * self.scale).collect();
        let th = TimeHistory::from_samples(&r.t, &v, Quantity::Displacement, Baseline::None)
            .map_err(|m| Error::invalid(&f, format!("{shown}: {m}")))?;
        self.loaded = Some(Arc::new((shown, th)));
        Ok(())
    }

    fn validate(&self, field: &str) -> Result<()> {
        super::validate_force_target(field, &self.dof, &self.point, &self.direction)?;
        super::record::validate_loaded(field, self.scale, &self.file, self.loaded.is_some())
    }

    fn force(&self) -> Option<&dyn ForceExcitation> {
        Some(self)
    }

    fn with_frequency(&self, _omega: f64) -> Option<Box<dyn Excitation>> {
        None
    }

    fn breakpoints(&self, out: &mut Vec<f64>) {
        if let Some(l) = &self.loaded {
            out.extend_from_slice(l.1.knots());
        }
    }

    fn describe(&self) -> String {
        let col = self
            .column
            .as_deref()
            .map(|c| format!(" column {c}"))
            .unwrap_or_default();
        match &self.loaded {
            Some(l) => format!(
                "force_time_history on {} from {}{col} ({} samples, {} s to {} s{})",
                self.target(),
                l.0,
                l.1.knots().len(),
                l.1.start(),
                l.1.end(),
                if self.scale == 1.0 {
                    String::new()
                } else {
                    format!(", scale {}", self.scale)
                }
            ),
            None => format!(
                "force_time_history on {} from {}{col} (not read)",
                self.target(),
                self.file
            ),
        }
    }

    fn clone_box(&self) -> Box<dyn Excitation> {
        Box::new(self.clone())
    }
}

impl ForceExcitation for ForceTimeHistory {
    fn target(&self) -> ForceTarget {
        super::force_target(&self.dof, &self.point, &self.direction)
    }

    /// The spline of the column at `t` (N), zero outside the record.
    fn value(&self, t: f64, _speed: f64) -> f64 {
        self.loaded.as_ref().map_or(0.0, |l| l.1.eval(t).0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_column_and_interpolates() {
        let d = super::super::record::tests::temp_dir("force");
        std::fs::write(d.join("f.csv"), "t,fa,fb\n0,0,1\n1,10,2\n2,0,3\n").unwrap();
        let mut e: ForceTimeHistory =
            toml::from_str("file = \"f.csv\"\ndof = \"x\"\ncolumn = \"fb\"\nscale = 3.0").unwrap();
        e.load_files("excitations[0]", &d).unwrap();
        e.validate("excitations[0]").unwrap();
        // fb is a straight line: the natural spline is that line.
        assert!((e.value(0.5, 0.0) - 4.5).abs() < 1e-14);
        assert_eq!(e.value(2.5, 0.0), 0.0);
        let mut e: ForceTimeHistory = toml::from_str("file = \"f.csv\"\ndof = \"x\"").unwrap();
        let err = e.load_files("excitations[1]", &d).unwrap_err().to_string();
        assert!(err.starts_with("excitations[1].column: "), "{err}");
        let mut e: ForceTimeHistory =
            toml::from_str("file = \"f.csv\"\ndof = \"x\"\ncolumn = \"fc\"").unwrap();
        let err = e.load_files("excitations[1]", &d).unwrap_err().to_string();
        assert!(
            err.contains("no column \"fc\"; its columns are fa, fb"),
            "{err}"
        );
    }
}
