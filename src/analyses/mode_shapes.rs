//! `type = "mode_shapes"`: the complex mode shapes at chosen speeds, at every output point and,
//! for a model with a shaft line ([`whirl_core::Rotor::shaft_line`], FE nodes), at every
//! station along the shaft, with the whirl direction of each point's orbit.
//!
//! The numerics are [`whirl_core::analysis::campbell::mode_shapes`]: the eigenvector `u` of
//! each mode (`q(t) = Re(u e^{lambda t})`, the displacement part of the state eigenvector).
//! A point P moves as `x_P = r_x . u`, `y_P = r_y . u` (its rows of q). Normalisation, per mode:
//! the largest displacement modulus over the reported points and stations is 1 and its phase
//! 0, so `x_P(t) = amp_x cos(w t + phase_x)` with amplitudes relative to that largest one.
//! A point whirls forward when `|X + iY| > |X - iY|` in the sense of the spin (counter-clockwise
//! for a positive speed), backward when less, `none` (a straight line) when equal to 1e-3.
//!
//! Outputs: `<name>.csv`, one row per speed, mode and point: `speed_rpm, mode, frequency_hz,
//! zeta, log_dec, mode_whirl, point, z_m, re_x_norm, im_x_norm, re_y_norm, im_y_norm, amp_x_norm,
//! phase_x_deg, amp_y_norm,
//! phase_y_deg, point_whirl` (`z_m` empty for output points; shapes dimensionless); per speed
//! `<name>_<i>.svg`/`.png` (i = 1.. in the order of `speeds_rpm`): a panel per mode, the two
//! planes x-z and y-z along the shaft (real parts at phase 0, moduli as envelopes) for a model
//! with a shaft line, the points' orbits otherwise.

use super::operating_point::{at_operating_point, OperatingPoint};
use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use whirl_core::analysis::campbell::{mode_shapes, CampbellParams, ModeShape, Whirl};
use whirl_core::{units, Error, Model, Result, Values};

/// The most speeds one analysis takes (a plot each).
pub const MAX_SPEEDS: u64 = 20;

/// Complex mode shapes at chosen speeds: per mode the shape at every output point and along the
/// shaft (FE nodes), forward/backward whirl per point, normalised (largest displacement 1, its
/// phase 0). Writes <name>.csv and a plot per speed (<name>_1, <name>_2, ...).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModeShapes {
    /// names the output files and the summary entry
    pub name: String,
    /// rotor speeds: a list or a range { start, stop, step }, at most 20 (a plot each)
    #[schemars(extend("x-unit" = "rpm"))]
    pub speeds_rpm: Values,
    /// the number of modes reported per speed, lowest frequency first (1 to 100)
    #[serde(default = "default_modes")]
    #[schemars(extend("x-default" = 6))]
    pub modes: usize,
    /// keep the damping (damped modes, complex shapes); false gives the undamped ones
    #[serde(default = "default_damped")]
    pub damped: bool,
    /// the state a nonlinear model is linearised about: "undeflected" (q = 0, the nonlinear
    /// forces' Jacobian there) or "static_equilibrium" (under gravity and the constant loads,
    /// re-solved at each speed where it moves; docs/static-equilibrium.md)
    #[serde(default, skip_serializing_if = "OperatingPoint::is_default")]
    #[schemars(extend("x-default" = "undeflected"))]
    pub operating_point: OperatingPoint,
}

fn default_modes() -> usize {
    6
}

fn default_damped() -> bool {
    true
}

/// One reported location: an output point (no z) or a shaft-line station.
struct Location {
    name: String,
    z: Option<f64>,
    x_row: Vec<f64>,
    y_row: Vec<f64>,
}

/// The output points ([`whirl_core::reported_points`]), then the shaft-line stations
/// (`station_1..`).
fn locations(model: &dyn Model) -> Vec<Location> {
    let n = model.ndof();
    let mut out: Vec<Location> = whirl_core::reported_points(model)
        .into_iter()
        .map(|p| Location {
            name: p.name,
            z: None,
            x_row: p.x_row,
            y_row: p.y_row,
        })
        .collect();
    for (i, s) in model
        .rotor()
        .map(|r| r.shaft_line())
        .unwrap_or_default()
        .into_iter()
        .enumerate()
    {
        let unit = |d: usize| (0..n).map(|j| f64::from(u8::from(j == d))).collect();
        out.push(Location {
            name: format!("station_{}", i + 1),
            z: Some(s.z),
            x_row: unit(s.x),
            y_row: unit(s.y),
        });
    }
    out
}

/// One mode's motion at the locations, normalised (see the module doc).
struct Shape {
    xy: Vec<(whirl_core::faer::c64, whirl_core::faer::c64)>,
}

fn shape_at(locs: &[Location], m: &ModeShape) -> Shape {
    let dot = |row: &[f64]| {
        row.iter()
            .zip(&m.shape)
            .fold(whirl_core::faer::c64::new(0.0, 0.0), |s, (r, u)| s + u * *r)
    };
    let mut xy: Vec<(whirl_core::faer::c64, whirl_core::faer::c64)> = locs
        .iter()
        .map(|l| (dot(&l.x_row), dot(&l.y_row)))
        .collect();
    let top = xy
        .iter()
        .flat_map(|(x, y)| [*x, *y])
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(whirl_core::faer::c64::new(0.0, 0.0));
    if top.norm() > 0.0 {
        for (x, y) in &mut xy {
            *x /= top;
            *y /= top;
        }
    }
    Shape { xy }
}

/// The whirl of a point moving as `Re((X, Y) e^{i w t})` relative to a spin of sign `sense`.
fn point_whirl(x: whirl_core::faer::c64, y: whirl_core::faer::c64, sense: f64) -> Whirl {
    let i = whirl_core::faer::c64::new(0.0, 1.0);
    let (f, b) = ((x + i * y).norm(), (x - i * y).norm());
    if f + b == 0.0 {
        return Whirl::None;
    }
    let r = sense * (f - b) / (f + b);
    if r > 1e-3 {
        Whirl::Forward
    } else if r < -1e-3 {
        Whirl::Backward
    } else {
        Whirl::None
    }
}

fn phase_deg(z: whirl_core::faer::c64) -> f64 {
    if z.norm() == 0.0 {
        0.0
    } else {
        // (-180, 180]: a negative real number with a negative zero imaginary part is 180.
        let p = z.im.atan2(z.re).to_degrees();
        if p <= -180.0 {
            p + 360.0
        } else {
            p
        }
    }
}

whirl_core::register_plugin!(Analysis, "mode_shapes", ModeShapes);

#[typetag::serde(name = "mode_shapes")]
impl super::Analysis for ModeShapes {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        let count = self
            .speeds_rpm
            .count("speeds_rpm")
            .unwrap_or(0)
            .min(MAX_SPEEDS);
        let plots: Vec<String> = (1..=count).map(|i| format!("_{i}")).collect();
        let plots: Vec<&str> = plots.iter().map(String::as_str).collect();
        super::files_of(&self.name, &[""], &plots, ctx)
    }

    /// 1 to 20 speeds (nonzero ones only for a rotor), 1 to 100 modes.
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        let f = format!("{field}.speeds_rpm");
        let count = self.speeds_rpm.count(&f)?;
        if count == 0 || count > MAX_SPEEDS {
            return Err(Error::invalid(
                f,
                format!("{count} speeds: give 1 to {MAX_SPEEDS} (one plot each)"),
            ));
        }
        for rpm in self.speeds_rpm.values(&f)? {
            whirl_core::require_rotor(model, &f, units::rpm_to_rad_s(rpm))?;
        }
        if !(1..=100).contains(&self.modes) {
            return Err(Error::invalid(
                format!("{field}.modes"),
                format!("{}: give 1 to 100", self.modes),
            ));
        }
        Ok(())
    }

    /// Per speed, mode and location a CSV row of 17 numbers and the plot's points.
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let f = format!("{field}.speeds_rpm");
        let speeds = self.speeds_rpm.count(&f)?;
        let locs = locations(model).len() as u64;
        let per_speed = (self.modes as u64)
            .saturating_mul(locs.max(1))
            .saturating_mul(17 * whirl_core::budget::CSV_BYTES_PER_NUMBER + 100 * 16);
        budget.check(&f, "speeds", speeds as f64, per_speed)
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let speeds_rpm = self.speeds_rpm.values("speeds_rpm")?;
        let params = CampbellParams {
            damped: self.damped,
            ..Default::default()
        };
        let at = at_operating_point(self.operating_point, model, &speeds_rpm, "operating_point")?;
        let built = model;
        let model = at.model.as_ref();
        let base = if model.is_time_invariant() {
            model.clone_box()
        } else {
            model.time_invariant_part()
        };
        let locs = locations(base.as_ref());
        let has_whirl = model.rotor().is_some_and(|r| !r.whirl_pairs().is_empty());
        let shaft = locs.iter().any(|l| l.z.is_some());
        let mut out = AnalysisOutput::default();
        out.notes.extend(model.time_varying_note());
        if !model.is_linear() {
            out.notes
                .push("nonlinear forces linearised about q = 0".into());
        }
        out.notes.extend(at.note());
        if let Some(v) = at.summary(built) {
            out.summary.insert("static_equilibrium".into(), v);
        }
        let mut header = vec!["speed_rpm", "mode", "frequency_hz", "zeta", "log_dec"];
        if has_whirl {
            header.push("mode_whirl");
        }
        header.extend([
            "point",
            "z_m",
            "re_x_norm",
            "im_x_norm",
            "re_y_norm",
            "im_y_norm",
            "amp_x_norm",
            "phase_x_deg",
            "amp_y_norm",
            "phase_y_deg",
            "point_whirl",
        ]);
        let mut csv = Csv::new(&header);
        let mut summary = Vec::new();
        for (si, &rpm) in speeds_rpm.iter().enumerate() {
            let at = base.at_speed(units::rpm_to_rad_s(rpm));
            let sense = if rpm < 0.0 { -1.0 } else { 1.0 };
            let all = mode_shapes(at.as_ref(), &params)?;
            let shown = &all[..all.len().min(self.modes)];
            let mut panels = Vec::new();
            let mut modes_json = Vec::new();
            for (k, m) in shown.iter().enumerate() {
                let s = shape_at(&locs, m);
                let mut points_json = Vec::new();
                for (l, (x, y)) in locs.iter().zip(&s.xy) {
                    let pw = point_whirl(*x, *y, sense);
                    let mut r = vec![
                        num(rpm),
                        (k + 1).to_string(),
                        num(m.mode.frequency_hz),
                        num(m.mode.damping_ratio),
                        num(m.mode.log_dec),
                    ];
                    if has_whirl {
                        r.push(m.mode.whirl.name().into());
                    }
                    r.extend([
                        l.name.clone(),
                        l.z.map_or(String::new(), num),
                        num(x.re),
                        num(x.im),
                        num(y.re),
                        num(y.im),
                        num(x.norm()),
                        num(phase_deg(*x)),
                        num(y.norm()),
                        num(phase_deg(*y)),
                        pw.name().into(),
                    ]);
                    csv.row(r);
                    if l.z.is_none() {
                        points_json.push(json!({
                            "point": l.name,
                            "amp_x": x.norm(),
                            "amp_y": y.norm(),
                            "whirl": pw.name(),
                        }));
                    }
                }
                let mut e = json!({
                    "mode": k + 1,
                    "frequency_hz": m.mode.frequency_hz,
                    "zeta": m.mode.damping_ratio,
                    "log_dec": m.mode.log_dec,
                    "points": points_json,
                });
                if has_whirl {
                    e["whirl"] = json!(m.mode.whirl.name());
                }
                modes_json.push(e);
                if ctx.plots {
                    let title = format!(
                        "mode {}: {:.3} Hz{}, zeta {}",
                        k + 1,
                        m.mode.frequency_hz,
                        if has_whirl {
                            format!(" ({})", m.mode.whirl.name())
                        } else {
                            String::new()
                        },
                        zeta_text(m.mode.damping_ratio)
                    );
                    panels.push(if shaft {
                        shaft_panel(&title, &locs, &s)
                    } else {
                        orbit_panel(&title, &locs, &s)
                    });
                }
            }
            out.report.push(format!(
                "{} rpm: {} modes, {}",
                num(rpm),
                shown.len(),
                shown
                    .iter()
                    .map(|m| format!("{:.3} Hz", m.mode.frequency_hz))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            summary.push(json!({ "speed_rpm": rpm, "modes": modes_json }));
            if ctx.plots {
                let cols = if panels.len() > 1 { 2 } else { 1 };
                let rows = panels.len().div_ceil(cols).max(1);
                let fig = Figure {
                    title: Some(format!(
                        "Mode shapes \"{}\" at {} rpm ({})",
                        self.name,
                        num(rpm),
                        if shaft {
                            "x-z and y-z planes, phase 0 of the largest displacement"
                        } else {
                            "orbits of the points, dot at phase 0"
                        }
                    )),
                    rows,
                    cols,
                    panel_size: (620, 440),
                    panels,
                };
                out.plot(&format!("{}_{}", self.name, si + 1), &fig)?;
            }
        }
        out.files.insert(
            0,
            super::OutputFile {
                name: format!("{}.csv", self.name),
                bytes: csv.into_bytes(),
            },
        );
        out.summary.insert(
            "normalisation".into(),
            json!("per mode: the largest displacement modulus over the reported points and stations is 1, its phase 0; x_P(t) = amp_x cos(w t + phase_x)"),
        );
        out.summary.insert("damped".into(), json!(self.damped));
        out.summary.insert("speeds".into(), Value::Array(summary));
        Ok(out)
    }
}

/// The x-z and y-z planes along the shaft: real parts (phase 0) solid, moduli dashed, the
/// output points as markers.
fn shaft_panel(title: &str, locs: &[Location], s: &Shape) -> Panel {
    let mut p = Panel::new(title, "axial position z (m)", "normalised displacement (-)");
    p.legend = Legend::UpperRight;
    let station =
        |f: &dyn Fn(&(whirl_core::faer::c64, whirl_core::faer::c64)) -> f64| -> Vec<(f64, f64)> {
            locs.iter()
                .zip(&s.xy)
                .filter_map(|(l, v)| l.z.map(|z| (z, f(v))))
                .collect()
        };
    let (cx, cy) = (plot::color(0), plot::color(3));
    p.series.push(Series::line(
        Some("x (real part)".into()),
        station(&|v| v.0.re),
        cx,
    ));
    p.series.push(Series::line(
        Some("y (real part)".into()),
        station(&|v| v.1.re),
        cy,
    ));
    p.series
        .push(Series::line(Some("|x|".into()), station(&|v| v.0.norm()), cx).dashed());
    p.series
        .push(Series::line(Some("|y|".into()), station(&|v| v.1.norm()), cy).dashed());
    p.y_range = Some((-1.1, 1.1));
    p
}

/// The orbit of each point over one period, `(Re(X e^{i theta}), Re(Y e^{i theta}))`, a dot
/// at theta = 0.
fn orbit_panel(title: &str, locs: &[Location], s: &Shape) -> Panel {
    let mut p = Panel::new(title, "x (normalised)", "y (normalised)");
    p.equal_aspect = true;
    p.legend = Legend::Outside;
    for (i, (l, (x, y))) in locs.iter().zip(&s.xy).enumerate() {
        let pts: Vec<(f64, f64)> = (0..=72)
            .map(|j| {
                let e =
                    whirl_core::faer::c64::from_polar(1.0, j as f64 * std::f64::consts::PI / 36.0);
                ((x * e).re, (y * e).re)
            })
            .collect();
        p.series
            .push(Series::line(Some(l.name.clone()), pts, plot::color(i)).width(2));
        let mut dot = Series::scatter(None, vec![(x.re, y.re)], plot::color(i), Marker::Circle);
        dot.marker_size = 4;
        p.series.push(dot);
    }
    p.x_range = Some((-1.1, 1.1));
    p.y_range = Some((-1.1, 1.1));
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(X, Y) = (1, -i)`, `x = cos(w t)`, `y = sin(w t)`, whirls counter-clockwise: forward
    /// for a positive spin, backward for a negative one; (1, i) the other way; (1, 1) is a
    /// line.
    #[test]
    fn point_whirl_senses() {
        let (one, i) = (
            whirl_core::faer::c64::new(1.0, 0.0),
            whirl_core::faer::c64::new(0.0, 1.0),
        );
        assert_eq!(point_whirl(one, -i, 1.0), Whirl::Forward);
        assert_eq!(point_whirl(one, -i, -1.0), Whirl::Backward);
        assert_eq!(point_whirl(one, i, 1.0), Whirl::Backward);
        assert_eq!(point_whirl(one, one, 1.0), Whirl::None);
    }
}

/// A damping ratio for a plot title: `0` for an undamped mode (no `-0.000e0` from round-off),
/// four significant digits otherwise.
fn zeta_text(zeta: f64) -> String {
    if zeta.abs() < 1e-12 {
        "0".into()
    } else {
        format!("{zeta:.4e}")
    }
}
