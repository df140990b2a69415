//! Recorded base motion: a CSV file of samples of the base's acceleration, velocity or
//! displacement on any of its six DOFs (an accelerogram, a measured platform motion), one
//! interpolant per DOF giving displacement, velocity and acceleration consistently
//! ([`whirl_core::time_history`]: natural cubic spline of the recorded quantity, integrated or
//! differentiated piecewise exactly; optional baseline correction, Boore & Bommer 2005). The
//! motion is zero before the first and after the last sample. The sample times are
//! breakpoints: the time integration stops and restarts at each rather than step across the
//! spline's joins ([`whirl_core::solver::integrate`]). A model turns the kinematics into loads as
//! for any base motion (spec section 3: `-m a_b` on the translations, `-Idd a - Omega Ipd w` on
//! the tilts, `D_b`, `K_b` from a rotation).
//!
//! Not harmonic: the frequency-domain analyses refuse it (`... is not harmonic`).

use super::record::read_record;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use whirl_core::time_history::{Baseline, Quantity, TimeHistory};
use whirl_core::{BaseDof, BaseMotion, Error, Excitation, Result};

/// Recorded base motion from a CSV file: header t (s) plus any of translation_x, translation_y,
/// translation_z (m, m/s or m/s^2), rotation_x, rotation_y, rotation_z (rad, rad/s or rad/s^2),
/// one row per sample, times strictly increasing; lines starting with # are comments. Each
/// column is interpolated by a natural cubic spline of the recorded quantity, integrated or
/// differentiated piecewise exactly; the motion is zero outside the record; the solvers stop at
/// every sample time (docs/excitations.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseTimeHistory {
    /// the CSV file, relative to the config file's directory (to the current directory for a
    /// config given as text)
    pub file: String,
    /// acceleration | velocity | displacement: what the columns are (SI units)
    pub quantity: Quantity,
    /// none | rest (subtract the cubic that brings displacement and velocity to zero at both
    /// ends) | quadratic_velocity (subtract the least-squares quadratic of the velocity)
    #[serde(default)]
    #[schemars(extend("x-default" = "none"))]
    pub baseline: Baseline,
    /// factor on every value of the file (1 = as recorded)
    #[serde(default = "one")]
    #[schemars(extend("x-default" = "1"))]
    pub scale: f64,
    /// The interpolants, one per column, set by `load_files`.
    #[serde(skip)]
    #[schemars(skip)]
    loaded: Option<Arc<Loaded>>,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, PartialEq)]
struct Loaded {
    /// The file as opened.
    path: String,
    dofs: Vec<(BaseDof, TimeHistory)>,
}

impl BaseTimeHistory {
    /// A record built in code: `columns` of samples at times `t` (the config path loads it from
    /// `file` instead). `field` names it in errors.
    pub fn from_samples(
        field: &str,
        t: &[f64],
        columns: &[(BaseDof, Vec<f64>)],
        quantity: Quantity,
        baseline: Baseline,
    ) -> Result<BaseTimeHistory> {
        let mut e = BaseTimeHistory {
            file: String::new(),
            quantity,
            baseline,
            scale: 1.0,
            loaded: None,
        };
        e.set_columns(field, "(samples)", t, columns)?;
        Ok(e)
    }

    fn set_columns(
        &mut self,
        field: &str,
        path: &str,
        t: &[f64],
        columns: &[(BaseDof, Vec<f64>)],
    ) -> Result<()> {
        let mut dofs = Vec::with_capacity(columns.len());
        for (dof, values) in columns {
            let v: Vec<f64> = values.iter().map(|v| v * self.scale).collect();
            let th = TimeHistory::from_samples(t, &v, self.quantity, self.baseline)
                .map_err(|m| Error::invalid(field, format!("{path}: {}: {m}", dof.name())))?;
            dofs.push((*dof, th));
        }
        self.loaded = Some(Arc::new(Loaded {
            path: path.to_string(),
            dofs,
        }));
        Ok(())
    }

    /// The interpolant of base DOF `dof`, once loaded.
    pub fn history(&self, dof: BaseDof) -> Option<&TimeHistory> {
        self.loaded
            .as_ref()?
            .dofs
            .iter()
            .find(|(d, _)| *d == dof)
            .map(|(_, h)| h)
    }
}

whirl_core::register_plugin!(Excitation, "base_time_history", BaseTimeHistory);

#[typetag::serde(name = "base_time_history")]
impl Excitation for BaseTimeHistory {
    fn load_files(&mut self, field: &str, config_dir: &std::path::Path) -> Result<()> {
        if !self.scale.is_finite() {
            return Err(Error::invalid(
                format!("{field}.scale"),
                format!("must be finite, got {}", self.scale),
            ));
        }
        let names: Vec<&str> = BaseDof::ALL.iter().map(|d| d.name()).collect();
        let f = format!("{field}.file");
        let r = read_record(&f, config_dir, &self.file, Some(&names), "base DOF")?;
        let columns: Vec<(BaseDof, Vec<f64>)> = r
            .columns
            .into_iter()
            .map(|(n, v)| {
                let dof = BaseDof::ALL[names.iter().position(|m| *m == n).unwrap_or(0)];
                (dof, v)
            })
            .collect();
        self.set_columns(&f, &r.path.display().to_string(), &r.t, &columns)
    }

    fn validate(&self, field: &str) -> Result<()> {
        super::record::validate_loaded(field, self.scale, &self.file, self.loaded.is_some())
    }

    fn base_motion(&self, t: f64, _speed: f64, out: &mut BaseMotion) {
        let Some(l) = &self.loaded else { return };
        for (dof, h) in &l.dofs {
            let (u, v, a) = h.eval(t);
            let i = dof.index();
            if i < 3 {
                out.displacement[i] += u;
                out.velocity[i] += v;
                out.acceleration[i] += a;
            } else {
                out.rotation[i - 3] += u;
                out.angular_velocity[i - 3] += v;
                out.angular_acceleration[i - 3] += a;
            }
        }
    }

    fn with_frequency(&self, _omega: f64) -> Option<Box<dyn Excitation>> {
        None
    }

    /// Only a record with a rotation column turns the base (a translation record keeps the
    /// model time-invariant, spec section 3).
    fn rotates_base(&self, _speed: f64) -> bool {
        match &self.loaded {
            Some(l) => l.dofs.iter().any(|(d, _)| d.index() >= 3),
            None => true,
        }
    }

    /// Every sample time (the first DOF's: all columns share the file's times).
    fn breakpoints(&self, out: &mut Vec<f64>) {
        if let Some((_, h)) = self.loaded.as_ref().and_then(|l| l.dofs.first()) {
            out.extend_from_slice(h.knots());
        }
    }

    fn describe(&self) -> String {
        match &self.loaded {
            Some(l) => {
                let h = &l.dofs[0].1;
                let dofs: Vec<&str> = l.dofs.iter().map(|(d, _)| d.name()).collect();
                format!(
                    "base_time_history {} of {} from {} ({} samples, {} s to {} s, baseline {}{})",
                    self.quantity.name(),
                    dofs.join(", "),
                    l.path,
                    h.knots().len(),
                    h.start(),
                    h.end(),
                    self.baseline.name(),
                    if self.scale == 1.0 {
                        String::new()
                    } else {
                        format!(", scale {}", self.scale)
                    }
                )
            }
            None => format!(
                "base_time_history {} from {} (not read)",
                self.quantity.name(),
                self.file
            ),
        }
    }

    fn clone_box(&self) -> Box<dyn Excitation> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(text: &str) -> BaseTimeHistory {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn loads_relative_to_the_config_dir_and_adds_kinematics() {
        let d = super::super::record::tests::temp_dir("base");
        std::fs::write(
            d.join("r.csv"),
            "t,translation_x,rotation_y\n0,0,0\n0.5,2,0.1\n1,2,0.2\n",
        )
        .unwrap();
        let mut e = config("file = \"r.csv\"\nquantity = \"displacement\"\nscale = 2.0");
        assert!(e.validate("excitations[0]").is_err());
        e.load_files("excitations[0]", &d).unwrap();
        e.validate("excitations[0]").unwrap();
        let mut m = BaseMotion::default();
        e.base_motion(0.5, 0.0, &mut m);
        assert_eq!(m.displacement[0], 4.0);
        assert!((m.rotation[1] - 0.2).abs() < 1e-15);
        let mut b = Vec::new();
        e.breakpoints(&mut b);
        assert_eq!(b, vec![0.0, 0.5, 1.0]);
        assert!(e.describe().contains("3 samples"), "{}", e.describe());
        let mut m = BaseMotion::default();
        e.base_motion(1.5, 0.0, &mut m);
        assert_eq!(m, BaseMotion::default());
        let mut bad = config("file = \"missing.csv\"\nquantity = \"acceleration\"");
        let err = bad
            .load_files("excitations[3]", &d)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("excitations[3].file: "), "{err}");
    }
}
