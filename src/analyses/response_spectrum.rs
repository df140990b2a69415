//! `type = "response_spectrum"`: the floor response spectra of the base motion at each bearing
//! (docs/random.md): the base acceleration there, `a_p = a_b + alpha x r_p + w x (w x r_p)`
//! (spec section 1: the base origin's acceleration, the angular acceleration and velocity, `r_p`
//! the bearing's position in base axes), sampled on a uniform grid from every base-motion
//! excitation of the config ([`whirl_core::Excitation::base_motion`]: harmonic, random or a
//! recorded time history alike), and for each direction that moves the peak relative
//! displacement `S_d(T)` of damped single-DOF oscillators and the pseudo-acceleration `S_pa =
//! (2 pi / T)^2 S_d` ([`whirl_core::signal::response_spectrum`], the exact piecewise-linear
//! recursion of Nigam & Jennings 1969).
//!
//! Points: the rotor's bearings ([`whirl_core::Rotor::bearing_positions`]), or the base origin
//! `origin` for a model that does not give them, or the config's `points`.
//!
//! Outputs: `<name>.csv` (`period_s`, `sd_<point>_<x|y|z>_m`, `psa_<point>_<x|y|z>_m_per_s2`),
//! the plot (`S_pa` against the period, a panel per point) and in `summary.json` the peak base
//! acceleration of each point and direction (the zero-period value).

use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::json;
use whirl_core::error::require_positive;
use whirl_core::signal::response_spectrum::displacement_spectrum;
use whirl_core::{BaseMotion, Error, Model, Result, Values};

/// A point of the base (a bearing's seat) by name and position in base axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BasePoint {
    /// names the point in the column names
    pub name: String,
    /// position in base axes
    #[schemars(extend("x-unit" = "m"))]
    pub position: [f64; 3],
}

/// Floor response spectra of the base motion at each bearing: the base acceleration there (a_b +
/// alpha x r + w x (w x r)) from every base-motion excitation, sampled on [0, duration] at
/// time_step, and per moving direction the peak relative displacement S_d(T) of SDOF oscillators
/// with the given damping and the pseudo-acceleration S_pa = (2 pi / T)^2 S_d (exact
/// piecewise-linear recursion, Nigam & Jennings 1969). Writes <name>.csv (period_s,
/// sd_<point>_<dir>_m, psa_<point>_<dir>_m_per_s2) and the spectrum plot.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResponseSpectrum {
    /// names the output files and the summary entry
    pub name: String,
    /// length of the record sampled from the excitations, > 0
    #[schemars(extend("x-unit" = "s"))]
    pub duration: f64,
    /// sampling step of the record, > 0 (the record is linear between samples); samples x
    /// periods at most 2e9
    #[schemars(extend("x-unit" = "s"))]
    pub time_step: f64,
    /// oscillator periods, each > 0: a list or a range { start, stop, step }
    #[schemars(extend("x-unit" = "s"))]
    pub periods_s: Values,
    /// oscillator damping ratio, 0 <= damping < 1
    #[serde(default = "default_damping")]
    #[schemars(extend("x-default" = "0.05"))]
    pub damping: f64,
    /// the points, instead of the rotor's bearings
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "the bearings (or the base origin)"))]
    pub points: Option<Vec<BasePoint>>,
}

fn default_damping() -> f64 {
    0.05
}

const MAX_WORK: f64 = 2e9;

impl ResponseSpectrum {
    fn check(&self, field: &str, model: &dyn Model) -> Result<(Vec<f64>, usize)> {
        let f = |n: &str| format!("{field}.{n}");
        require_positive(&f("duration"), self.duration)?;
        require_positive(&f("time_step"), self.time_step)?;
        if !(0.0..1.0).contains(&self.damping) {
            return Err(Error::invalid(
                f("damping"),
                format!("must be 0 <= damping < 1, got {}", self.damping),
            ));
        }
        if !model.excitations().iter().any(|e| e.force().is_none()) {
            return Err(Error::invalid(
                field,
                "the config has no base-motion excitation to take the spectrum of",
            ));
        }
        let periods = self.periods_s.values(&f("periods_s"))?;
        if periods.is_empty() {
            return Err(Error::invalid(f("periods_s"), "give at least one period"));
        }
        for (i, t) in periods.iter().enumerate() {
            let fi = format!("{}[{i}]", f("periods_s"));
            require_positive(&fi, *t)?;
            // The recursion needs w = 2 pi / T and w^2 as normal numbers.
            let w = std::f64::consts::TAU / t;
            if !((w * w).is_normal() && (w * self.time_step).is_finite()) {
                return Err(Error::invalid(
                    fi,
                    format!(
                        "{t} s is outside the periods an oscillator can have (1e-150 to 1e150 s)"
                    ),
                ));
            }
        }
        let samples = whirl_core::budget::grid_points(self.duration, self.time_step);
        if samples * periods.len() as f64 > MAX_WORK {
            return Err(Error::invalid(
                f("time_step"),
                format!(
                    "{} samples x {} periods is above {MAX_WORK:e} oscillator steps",
                    whirl_core::budget::sci(samples),
                    periods.len()
                ),
            ));
        }
        if let Some(p) = &self.points {
            if p.is_empty() {
                return Err(Error::invalid(f("points"), "give at least one point"));
            }
            for (i, b) in p.iter().enumerate() {
                whirl_core::error::require_finite(
                    &format!("{}[{i}].position", f("points")),
                    &b.position,
                )?;
            }
        }
        Ok((periods, samples as usize))
    }

    fn points(&self, model: &dyn Model) -> Vec<(String, [f64; 3])> {
        if let Some(p) = &self.points {
            return p.iter().map(|b| (b.name.clone(), b.position)).collect();
        }
        let b = model
            .rotor()
            .map(|r| r.bearing_positions())
            .unwrap_or_default();
        if b.is_empty() {
            vec![("origin".into(), [0.0; 3])]
        } else {
            b
        }
    }
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

whirl_core::register_plugin!(Analysis, "response_spectrum", ResponseSpectrum);

#[typetag::serde(name = "response_spectrum")]
impl super::Analysis for ResponseSpectrum {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.check(field, model).map(|_| ())
    }

    /// The record (3 directions per point, 8 bytes a sample) and the table (2 columns per
    /// point and direction per period).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let p = self.points(model).len() as u64;
        budget.check(
            &format!("{field}.time_step"),
            "record samples",
            whirl_core::budget::grid_points(self.duration, self.time_step),
            24 * p + 8,
        )?;
        let n = self.periods_s.count(&format!("{field}.periods_s"))?;
        budget.check(
            &format!("{field}.periods_s"),
            "periods",
            n as f64,
            6 * p * (8 + whirl_core::budget::CSV_BYTES_PER_NUMBER),
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let (periods, samples) = self.check(&self.name, model)?;
        let points = self.points(model);
        let dt = self.time_step;
        // The record: per point, per direction.
        let mut rec = vec![
            [
                Vec::with_capacity(samples),
                Vec::with_capacity(samples),
                Vec::with_capacity(samples)
            ];
            points.len()
        ];
        let speed = model.speed();
        for i in 0..samples {
            let t = i as f64 * dt;
            let mut b = BaseMotion::default();
            for e in model.excitations() {
                e.base_motion(t, speed, &mut b);
            }
            for (p, (_, r)) in points.iter().enumerate() {
                let axr = cross(&b.angular_acceleration, r);
                let wwr = cross(&b.angular_velocity, &cross(&b.angular_velocity, r));
                for d in 0..3 {
                    rec[p][d].push(b.acceleration[d] + axr[d] + wwr[d]);
                }
            }
        }
        if let Some((p, d)) = (0..points.len())
            .flat_map(|p| (0..3).map(move |d| (p, d)))
            .find(|(p, d)| rec[*p][*d].iter().any(|v| !v.is_finite()))
        {
            return Err(Error::numerical(
                self.name.clone(),
                format!(
                    "the base acceleration at point \"{}\" along {} is not finite (the excitation or the point's position is too large)",
                    points[p].0,
                    ["x", "y", "z"][d]
                ),
            ));
        }
        let mut out = AnalysisOutput::default();
        let mut header = vec!["period_s".to_string()];
        let mut cols: Vec<Vec<f64>> = Vec::new();
        let mut pga = serde_json::Map::new();
        let mut panels = Vec::new();
        for (p, (name, _)) in points.iter().enumerate() {
            let mut panel = Panel::new(
                String::new(),
                "period (s)",
                "pseudo-acceleration S_pa (m/s^2)",
            );
            let mut pga_text = Vec::new();
            panel.legend = Legend::Outside;
            let mut pt = serde_json::Map::new();
            for (d, dir) in ["x", "y", "z"].iter().enumerate() {
                let a = &rec[p][d];
                let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if peak == 0.0 {
                    continue;
                }
                pt.insert(format!("{dir}_m_per_s2"), json!(peak));
                pga_text.push(format!("{dir} {peak:.3}"));
                let sd = displacement_spectrum(a, dt, &periods, self.damping);
                let psa: Vec<f64> = sd
                    .iter()
                    .zip(&periods)
                    .map(|(s, t)| (std::f64::consts::TAU / t).powi(2) * s)
                    .collect();
                header.push(format!("sd_{name}_{dir}_m"));
                header.push(format!("psa_{name}_{dir}_m_per_s2"));
                panel.series.push(
                    Series::line(
                        Some(dir.to_string()),
                        periods.iter().copied().zip(psa.iter().copied()).collect(),
                        plot::color(d),
                    )
                    .width(2)
                    .dash_index(d),
                );
                cols.push(sd);
                cols.push(psa);
            }
            panel.title = format!(
                "point \"{name}\", {}% damping (peak base acceleration, m/s^2: {})",
                num(100.0 * self.damping),
                pga_text.join(", ")
            );
            pga.insert(name.clone(), serde_json::Value::Object(pt));
            panels.push(panel);
        }
        let mut csv = Csv::new(&header);
        let mut row = Vec::with_capacity(header.len());
        for (i, t) in periods.iter().enumerate() {
            row.clear();
            row.push(*t);
            row.extend(cols.iter().map(|c| c[i]));
            csv.numbers(&row);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());
        out.set("peak_base_acceleration_m_per_s2", &pga)?;
        out.set("damping", &json!(self.damping))?;
        out.set(
            "record_s",
            &json!({ "duration": self.duration, "step": dt, "samples": samples }),
        )?;
        out.set(
            "points",
            &points
                .iter()
                .map(|(n, r)| json!({ "name": n, "position_m": r }))
                .collect::<Vec<_>>(),
        )?;
        out.notes.push(format!(
            "the base acceleration at each point from every base-motion excitation, sampled every {} s over {} s and linear between samples; S_pa = (2 pi / T)^2 S_d",
            num(dt),
            num(self.duration)
        ));
        out.report.push(format!(
            "{} periods ({} to {} s), {} points: {}",
            periods.len(),
            num(periods[0]),
            num(periods[periods.len() - 1]),
            points.len(),
            points
                .iter()
                .map(|p| p.0.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        if ctx.plots {
            let fig = Figure::column(
                Some(format!("Floor response spectra \"{}\"", self.name)),
                panels,
                (1100, 380),
            );
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}
