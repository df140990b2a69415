//! `type = "time_response"`: integrate the model in time with any solver (paper Figs. 5, 6,
//! 13-16).
//!
//! The numerics are [`whirl_core::solver::time_response`]: the configured [`Solver`]
//! (`rk4`, `dopri5`, `dop853`, `newmark`) through the one driver loop, a uniform output grid and the
//! Poincare section through dense output, then the spectra, their peaks and the verdict. The
//! section is once per revolution for an unbalanced rotor, once per period of the excitations'
//! fundamental otherwise, none (and no verdict) without periodic forcing
//! ([`whirl_core::solver::time_response::poincare_section`]). The table's fields are exactly
//! those of [`TimeResponseParams`] plus `name`.
//!
//! Outputs: `<name>.csv` (`t_s`, the model's DOFs with their units (`x_m, y_m, z_m,
//! theta_x_rad, theta_y_rad`, [`Names`]), the output points not already DOF columns
//! (`x_<point>_m, y_<point>_m...`), then the velocities (`x_dot_m_per_s`,
//! `theta_x_dot_rad_per_s`...)), `<name>_fft.csv` (`frequency_hz` and `amp_<column>`, the
//! amplitude spectrum of each column in its unit), `<name>_poincare.csv` (the history's
//! columns at the section times), and the plots `<name>_orbit` (keyphasor dots at spin angle
//! 0 mod 2 pi and a whirl arrow), `<name>_fft` (peaks labelled 1x, 2x, 0.5x for a spinning
//! rotor, in Hz otherwise), `<name>_poincare` (SVG and PNG; a panel per output point, or per
//! DOF (its phase portrait) for a model without points). The summary's `peaks` name the
//! history file's columns, with each peak's `order` of the spin. Two sources of one column
//! name are refused at check.
//!
//! With `speeds_rpm` (a list or `{ start, stop, step }`; a rotor model only) the run is
//! repeated at each speed in parallel: the CSVs get a leading `speed_rpm` column (the runs one
//! after another), `summary.json` a `speeds` list (one entry per speed: its verdict, samples,
//! peaks, solver statistics), the report a line per speed, and the plots a curve per speed.
//!
//! [`Solver`]: whirl_core::solver::Solver

use super::{named_params_serde, AnalysisOutput, Context};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde_json::{json, Value};
use whirl_core::signal::Table;
use whirl_core::solver::time_response::{
    point_columns, time_response_speeds, time_response_within, TimeResponseParams,
};
use whirl_core::solver::TimeResponse as Response;
use whirl_core::{units, Budget, Error, Model, Result};

/// Time integration from t = 0 to t_end with any solver. Writes <name>.csv (t_s, the model's DOFs
/// with their units, x_m ... theta_y_rad, the output points not already DOF columns as
/// x_<point>_m, y_<point>_m, then the velocities <dof>_dot_m_per_s or _rad_per_s),
/// <name>_fft.csv (frequency_hz and amp_<column>, the Hann-windowed one-sided amplitude spectrum
/// of each column, peaks labelled by their order of the spin on the plot), <name>_poincare.csv (the state once per revolution of an unbalanced rotor, else
/// once per period of the excitations' fundamental, from dense output), the orbit, FFT and
/// Poincare plots, and in summary.json the solver statistics, the FFT peaks and the verdict
/// (growing / periodic / periodic with a decaying transient / quasi-periodic / unclassified).
/// With speeds_rpm the run is repeated at each speed (a leading speed_rpm column).
#[derive(Clone, Debug, schemars::JsonSchema)]
#[schemars(deny_unknown_fields, transform = super::named_order::<TimeResponseParams>)]
pub struct TimeResponse {
    /// names the output files and the summary entry
    pub name: String,
    #[schemars(flatten)]
    pub params: TimeResponseParams,
}

named_params_serde!(TimeResponse, TimeResponseParams);

/// At most this many points per line series in the plots (the orbit is decimated evenly).
const MAX_PLOT_POINTS: usize = 12_000;

/// The CSV of `t` under the file's column names ([`file_column`]; the in-memory tables keep
/// the library's names, `t`, `x`, `x_dot`).
fn csv_bytes(t: &Table, names: &Names) -> Result<Vec<u8>> {
    use std::io::Write;
    let mut v = Vec::new();
    let header: Vec<String> = t.columns.iter().map(|c| names.file(c)).collect();
    let mut write = || -> std::io::Result<()> {
        writeln!(v, "{}", header.join(","))?;
        let mut line = String::new();
        for r in 0..t.rows() {
            line.clear();
            for (i, c) in t.data.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&format!("{:e}", c[r]));
            }
            writeln!(v, "{line}")?;
        }
        Ok(())
    };
    write().map_err(|e| Error::numerical("csv", e.to_string()))?;
    Ok(v)
}

/// The file names of the history's columns: `t_s`, each DOF with its unit (`x_m`,
/// `theta_x_rad`), an output point's own columns in m (`x_left_m`), the velocities
/// (`x_dot_m_per_s`, `theta_x_dot_rad_per_s`); a spectrum column is `amp_<that name>` (the
/// one-sided amplitude, in the column's unit) next to `frequency_hz`.
pub struct Names {
    map: std::collections::HashMap<String, String>,
}

impl Names {
    /// The names of `model`'s history columns.
    pub fn of(model: &dyn Model) -> Names {
        let mut map = std::collections::HashMap::new();
        map.insert("t".to_string(), "t_s".to_string());
        map.insert("speed_rpm".to_string(), "speed_rpm".to_string());
        map.insert("frequency_hz".to_string(), "frequency_hz".to_string());
        for d in model.dof_names() {
            map.insert(d.clone(), crate::columns::dof_column(d));
            map.insert(format!("{d}_dot"), crate::columns::velocity_column(d));
        }
        for p in point_columns(model).into_iter().filter(|p| p.own) {
            map.insert(p.x.clone(), format!("{}_m", p.x));
            map.insert(p.y.clone(), format!("{}_m", p.y));
        }
        Names { map }
    }

    /// The history file's name of library column `c` (`c` itself if unknown).
    pub fn file(&self, c: &str) -> String {
        self.map.get(c).cloned().unwrap_or_else(|| c.to_string())
    }

    /// The spectrum file's name of history column `c`: `amp_<file name>`.
    pub fn spectrum(&self, c: &str) -> String {
        format!("amp_{}", self.file(c))
    }
}

/// A spectrum table under the spectrum file's names (`frequency_hz`, `amp_x_m`, ...).
fn spectrum_names(names: &Names) -> Names {
    let map = names
        .map
        .iter()
        .map(|(k, v)| {
            let n = if matches!(k.as_str(), "frequency_hz" | "speed_rpm" | "t") {
                v.clone()
            } else {
                format!("amp_{v}")
            };
            (k.clone(), n)
        })
        .collect();
    Names { map }
}

/// The summary's `peaks` under the file's column names, each with its unit and, for a
/// spinning rotor, each peak's order of the spin (`order`: f / f_spin, 1 for 1x).
fn peaks_json(r: &Response, names: &Names, speed: f64) -> Value {
    let spin_hz = units::rad_s_to_hz(speed.abs());
    let list: Vec<Value> = r
        .peaks
        .iter()
        .map(|cp| {
            let file = names.file(&cp.column);
            let unit = crate::columns::unit(&file).unwrap_or("?");
            let peaks: Vec<Value> = cp
                .peaks
                .iter()
                .map(|p| {
                    let mut e = serde_json::Map::new();
                    e.insert("frequency_hz".into(), json!(p.frequency_hz));
                    e.insert("amplitude".into(), json!(p.amplitude));
                    if spin_hz > 0.0 {
                        e.insert("order".into(), json!(p.frequency_hz / spin_hz));
                        e.insert(
                            "order_label".into(),
                            json!(order_label(p.frequency_hz / spin_hz)),
                        );
                    }
                    Value::Object(e)
                })
                .collect();
            json!({ "column": file, "unit": unit, "peaks": peaks })
        })
        .collect();
    Value::Array(list)
}

/// A spectral peak's order of the spin as an engineer labels it: `1x`, `2x` for a ratio within
/// 1% of a whole multiple (up to 40x), `0.5x`, `1.5x`, `1/3x`, `2/3x` within 0.5% of a half or
/// a third below 5x (subsynchronous whirl, rubs), otherwise the ratio itself (`0.24x`).
pub fn order_label(order: f64) -> String {
    let k = order.round();
    if (1.0..=40.0).contains(&k) && (order - k).abs() <= 0.01 * order {
        return format!("{k}x");
    }
    if order < 5.0 {
        for den in [2.0, 3.0] {
            let m = (order * den).round();
            let exact = m / den;
            if m >= 1.0 && m % den != 0.0 && (order - exact).abs() <= 0.005 * order {
                return if den == 2.0 {
                    format!("{exact}x")
                } else {
                    format!("{m}/3x")
                };
            }
        }
    }
    format!("{order:.2}x")
}

whirl_core::register_plugin!(Analysis, "time_response", TimeResponse);

impl TimeResponse {
    /// The same analysis on `reduced` (no `reduction` of its own): a full-length initial state
    /// mapped to the reduced coordinates ([`whirl_core::reduction::Reduced::reduce_state`]).
    fn reduced(&self, reduced: &whirl_core::reduction::Reduced) -> Result<TimeResponse> {
        let mut params = self.params.clone();
        params.reduction = None;
        if let whirl_core::solver::time_response::InitialState::State { q, qd } =
            &mut params.initial_state
        {
            if q.len() == reduced.inner().ndof() && qd.len() == q.len() {
                *q = reduced.reduce_state(q)?;
                *qd = reduced.reduce_state(qd)?;
            }
        }
        Ok(TimeResponse {
            name: self.name.clone(),
            params,
        })
    }
}

/// The tables of several runs one after another, with a leading `speed_rpm` column.
fn stacked(runs: &[(f64, Response)], table: impl Fn(&Response) -> &Table) -> Table {
    let mut out = Table::default();
    let Some((_, first)) = runs.first() else {
        return out;
    };
    out.columns.push("speed_rpm".into());
    out.columns.extend(table(first).columns.iter().cloned());
    out.data = vec![Vec::new(); out.columns.len()];
    for (rpm, r) in runs {
        let t = table(r);
        out.data[0].extend(std::iter::repeat(*rpm).take(t.rows()));
        for (o, c) in out.data[1..].iter_mut().zip(&t.data) {
            o.extend_from_slice(c);
        }
    }
    out
}

/// The report line of a run's peaks: every DOF and output-point coordinate (not the
/// velocities) with peaks, up to 8 each.
fn peak_lines(r: &Response, columns: &[String], names: &Names, speed: f64) -> Vec<String> {
    let spin_hz = units::rad_s_to_hz(speed.abs());
    columns
        .iter()
        .filter_map(|c| {
            let peaks = r.peaks_of(c);
            (!peaks.is_empty()).then(|| {
                format!(
                    "{} peaks (Hz): {}",
                    names.file(c),
                    peaks
                        .iter()
                        .take(8)
                        .map(|p| if spin_hz > 0.0 {
                            format!(
                                "{:.3} ({})",
                                p.frequency_hz,
                                order_label(p.frequency_hz / spin_hz)
                            )
                        } else {
                            format!("{:.3}", p.frequency_hz)
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
        })
        .collect()
}

fn stats_line(r: &Response) -> String {
    let s = &r.stats;
    format!(
        "{}: {} accepted / {} rejected steps, {} RHS, {} Jacobian evaluations, {} Newton iterations, {:.3} s",
        s.solver,
        s.accepted_steps,
        s.rejected_steps,
        s.rhs_evaluations,
        s.jacobian_evaluations,
        s.newton_iterations,
        s.wall_time_s
    )
}

fn verdict_line(r: &Response) -> String {
    match &r.verdict {
        Some(v) => format!(
            "verdict: {} ({} Poincare points, {})",
            v.describe(),
            r.poincare.rows(),
            r.section.reference
        ),
        None => format!("verdict: none ({})", r.section.reference),
    }
}

fn growth_warning(r: &Response) -> Option<String> {
    match r.verdict {
        Some(whirl_core::signal::Verdict::Growing { rate_per_s, .. }) => Some(format!(
            "the motion grows (rate {rate_per_s:+.4e} 1/s): it is unstable, the spectra and the section show a transient, not a steady state"
        )),
        _ => None,
    }
}

#[typetag::serde(name = "time_response")]
impl super::Analysis for TimeResponse {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(
            &self.name,
            &["", "_fft", "_poincare"],
            &["_orbit", "_fft", "_poincare"],
            ctx,
        )
    }

    /// The fields, the initial state's length, the history columns (two sources of one
    /// column name refused), a rotor for nonzero `speeds_rpm`
    /// ([`TimeResponseParams::validate_for`]).
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.params.validate_for(field, model)?;
        if let Some(r) = &self.params.reduction {
            let reduced = r.reduce(model, &format!("{field}.reduction"))?;
            self.reduced(&reduced)?
                .params
                .validate_for(field, &reduced)?;
        }
        Ok(())
    }

    /// The output grid and the Poincare section, times the speeds
    /// ([`TimeResponseParams::check_budget`]); the fixed-step solvers' `max_steps` is checked
    /// by [`TimeResponseParams::validate`].
    fn check_budget(&self, field: &str, model: &dyn Model, budget: &Budget) -> Result<()> {
        self.params.check_budget(field, model, budget)
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        if let Some(r) = &self.params.reduction {
            let reduced = r.reduce(model, &format!("{}.reduction", self.name))?;
            let mut out = self.reduced(&reduced)?.run(&reduced, ctx)?;
            super::add_reduction(&mut out, &reduced)?;
            return Ok(out);
        }
        if self.params.speeds_rpm.is_some() {
            return self.run_speeds(model, ctx);
        }
        let r = time_response_within(model, &self.params, &ctx.budget)?;
        let mut out = AnalysisOutput {
            notes: r.notes.clone(),
            ..Default::default()
        };
        let names = Names::of(model);
        let spectrum = spectrum_names(&names);
        out.file(format!("{}.csv", self.name), csv_bytes(&r.history, &names)?);
        out.file(
            format!("{}_fft.csv", self.name),
            csv_bytes(&r.spectrum, &spectrum)?,
        );
        out.file(
            format!("{}_poincare.csv", self.name),
            csv_bytes(&r.poincare, &names)?,
        );
        if let Value::Object(m) = super::summary_value("", &r.summary())? {
            for (k, v) in m {
                if k != "notes" {
                    out.summary.insert(k, v);
                }
            }
        }
        out.summary
            .insert("peaks".into(), peaks_json(&r, &names, model.speed()));
        out.summary.insert(
            "speed_rpm".into(),
            json!(units::rad_s_to_rpm(model.speed())),
        );
        out.summary
            .insert("solver_config".into(), json!(self.params.solver.describe()));
        out.report.push(stats_line(&r));
        out.report.push(verdict_line(&r));
        out.warnings.extend(growth_warning(&r));
        let panels = panels(model);
        out.report.extend(peak_lines(
            &r,
            &displacement_columns(model),
            &names,
            model.speed(),
        ));
        if ctx.plots {
            let runs = [(None, &r)];
            let spin = model.rotor().map(|_| model.speed());
            self.plots(&mut out, &panels, &runs, model.speed(), &[spin])?;
        }
        Ok(out)
    }
}

/// The DOF and output-point columns of the history (not `t`, not the velocities).
fn displacement_columns(model: &dyn Model) -> Vec<String> {
    let mut c: Vec<String> = model.dof_names().to_vec();
    for p in point_columns(model).into_iter().filter(|p| p.own) {
        c.push(p.x);
        c.push(p.y);
    }
    c
}

impl TimeResponse {
    /// `speeds_rpm`: a run per speed (see the module doc).
    fn run_speeds(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let runs = time_response_speeds(model, &self.params, &ctx.budget)?;
        let mut out = AnalysisOutput::default();
        let names = Names::of(model);
        let spectrum = spectrum_names(&names);
        out.file(
            format!("{}.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.history), &names)?,
        );
        out.file(
            format!("{}_fft.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.spectrum), &spectrum)?,
        );
        out.file(
            format!("{}_poincare.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.poincare), &names)?,
        );
        let sense = if model.speed() < 0.0 { -1.0 } else { 1.0 };
        let columns = displacement_columns(model);
        let mut per_speed = Vec::new();
        for (rpm, r) in &runs {
            let mut e = serde_json::Map::new();
            e.insert("speed_rpm".into(), json!(rpm));
            if let Value::Object(m) = super::summary_value("", &r.summary())? {
                for (k, v) in m {
                    if k != "notes" {
                        e.insert(k, v);
                    }
                }
            }
            let speed = sense * units::rpm_to_rad_s(*rpm);
            e.insert("peaks".into(), peaks_json(r, &names, speed));
            per_speed.push(Value::Object(e));
            out.report.push(format!("{rpm} rpm: {}", stats_line(r)));
            out.report.push(format!("{rpm} rpm: {}", verdict_line(r)));
            for l in peak_lines(r, &columns, &names, speed) {
                out.report.push(format!("{rpm} rpm: {l}"));
            }
            if let Some(w) = growth_warning(r) {
                out.warnings.push(format!("at {rpm} rpm: {w}"));
            }
            for n in &r.notes {
                if !out.notes.contains(n) {
                    out.notes.push(n.clone());
                }
            }
        }
        out.summary.insert(
            "speeds_rpm".into(),
            json!(runs.iter().map(|(s, _)| *s).collect::<Vec<_>>()),
        );
        out.summary.insert("speeds".into(), Value::Array(per_speed));
        out.summary
            .insert("solver_config".into(), json!(self.params.solver.describe()));
        if ctx.plots {
            let labels: Vec<String> = runs.iter().map(|(s, _)| format!("{s} rpm")).collect();
            let list: Vec<(Option<&str>, &Response)> = runs
                .iter()
                .zip(&labels)
                .map(|((_, r), l)| (Some(l.as_str()), r))
                .collect();
            let top = runs
                .iter()
                .map(|(s, _)| units::rpm_to_rad_s(*s))
                .fold(0.0, f64::max);
            let spins: Vec<Option<f64>> = runs
                .iter()
                .map(|(rpm, _)| model.rotor().map(|_| sense * units::rpm_to_rad_s(*rpm)))
                .collect();
            self.plots(&mut out, &panels(model), &list, top, &spins)?;
        }
        Ok(out)
    }

    fn plots(
        &self,
        out: &mut AnalysisOutput,
        panels: &[PanelSpec],
        runs: &[(Option<&str>, &Response)],
        speed: f64,
        spins: &[Option<f64>],
    ) -> Result<()> {
        out.plot(
            &format!("{}_orbit", self.name),
            &orbit_figure(&self.name, panels, runs, spins),
        )?;
        out.plot(
            &format!("{}_fft", self.name),
            &fft_figure(&self.name, panels, runs, speed),
        )?;
        let verdict = match runs {
            [(_, r)] => r.verdict_text(),
            _ => format!("{} speeds", runs.len()),
        };
        out.plot(
            &format!("{}_poincare", self.name),
            &poincare_figure(&self.name, panels, runs, &verdict),
        )?;
        Ok(())
    }
}

/// One plot panel: its title, the history columns on its two axes, their labels, and the
/// columns whose spectra it shows.
#[derive(Clone, Debug)]
pub struct PanelSpec {
    pub label: String,
    pub x: String,
    pub y: String,
    pub x_label: String,
    pub y_label: String,
    pub spectra: Vec<String>,
}

/// A panel per output point (its x, y: columns of [`point_columns`]), or, for a model without
/// output points, per DOF (its phase portrait: the DOF against its velocity).
pub fn panels(model: &dyn Model) -> Vec<PanelSpec> {
    let pts = point_columns(model);
    if pts.is_empty() {
        return model
            .dof_names()
            .iter()
            .map(|d| PanelSpec {
                label: format!("DOF \"{d}\""),
                x: d.clone(),
                y: format!("{d}_dot"),
                x_label: format!("{d} (µm, µrad)"),
                y_label: format!("{d}_dot (µm/s, µrad/s)"),
                spectra: vec![d.clone()],
            })
            .collect();
    }
    pts.into_iter()
        .map(|p| PanelSpec {
            label: format!("point \"{}\"", p.point),
            spectra: vec![p.x.clone(), p.y.clone()],
            x: p.x,
            y: p.y,
            x_label: "x (µm)".into(),
            y_label: "y (µm)".into(),
        })
        .collect()
}

fn xy_um(t: &Table, xc: &str, yc: &str, max: usize) -> Vec<(f64, f64)> {
    let (Some(x), Some(y)) = (t.column(xc), t.column(yc)) else {
        return Vec::new();
    };
    let stride = x.len().div_ceil(max.max(1)).max(1);
    x.iter()
        .zip(y)
        .step_by(stride)
        .map(|(a, b)| (a * 1e6, b * 1e6))
        .collect()
}

/// Square ranges around the data (equal axes), with an 8% margin.
fn square_ranges(pts: &[(f64, f64)]) -> Option<((f64, f64), (f64, f64))> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        return None;
    }
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // A periodic section is a few points: keep a window of 5% of their distance from 0.
    let half = ((x1 - x0).max(y1 - y0) / 2.0 * 1.08)
        .max(0.05 * cx.hypot(cy))
        .max(1e-9);
    Some(((cx - half, cx + half), (cy - half, cy + half)))
}

fn grid(title: String, panels: Vec<Panel>, size: (u32, u32)) -> Figure {
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    Figure {
        title: Some(title),
        rows,
        cols,
        panel_size: size,
        panels,
    }
}

/// The keyphasor marks of an orbit sampled at `times`: the positions where the spin angle
/// `speed t` passes a multiple of 2 pi (linear interpolation between samples), at most the
/// last `max` of them.
pub fn keyphasor_points(
    times: &[f64],
    xy: &[(f64, f64)],
    speed: f64,
    max: usize,
) -> Vec<(f64, f64)> {
    let turn = |t: f64| (speed.abs() * t / (2.0 * std::f64::consts::PI)).floor();
    let mut out = Vec::new();
    for i in 1..times.len().min(xy.len()) {
        let (t0, t1) = (times[i - 1], times[i]);
        let k = turn(t1);
        let at_start = i == 1 && speed.abs() * t0 == 0.0;
        if at_start {
            out.push(xy[0]);
        }
        if k > turn(t0) {
            let tk = k * 2.0 * std::f64::consts::PI / speed.abs();
            let f = if t1 > t0 { (tk - t0) / (t1 - t0) } else { 0.0 };
            let (a, b) = (xy[i - 1], xy[i]);
            out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }
    let n = out.len();
    out.split_off(n.saturating_sub(max))
}

/// The signed area swept by an orbit (`> 0` counter-clockwise, x towards y).
fn swept_area(pts: &[(f64, f64)]) -> f64 {
    pts.windows(2)
        .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
        .sum::<f64>()
        / 2.0
}

/// Marks an orbit in `panel`: keyphasor dots (`keyphasor`, the positions at spin angle 0
/// mod 2 pi) and an arrow along the orbit's last part in the direction of travel; with a spin
/// (`speed`, rad/s, its sign the spin sense about +z) the arrow's legend names the whirl:
/// forward when the orbit turns with the spin, backward against it.
pub fn mark_orbit(
    panel: &mut Panel,
    orbit: &[(f64, f64)],
    keyphasor: Vec<(f64, f64)>,
    speed: Option<f64>,
    color: plotters::style::RGBColor,
    legend: bool,
) {
    if !keyphasor.is_empty() {
        let mut s = Series::scatter(
            legend.then(|| "keyphasor".to_string()),
            keyphasor,
            plotters::style::BLACK,
            Marker::Circle,
        );
        s.marker_size = 4;
        panel.series.push(s);
    }
    let n = orbit.len();
    if n < 8 {
        return;
    }
    // An arrow along the orbit over 12% of its extent, ending at its last tenth.
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in orbit {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let extent = (x1 - x0).max(y1 - y0);
    let end = n - 1 - n / 10;
    let mut start = end;
    let mut run = 0.0;
    while start > 0 && run < 0.12 * extent {
        run += (orbit[start].0 - orbit[start - 1].0).hypot(orbit[start].1 - orbit[start - 1].1);
        start -= 1;
    }
    if start == end || run == 0.0 {
        return;
    }
    // Black, so that it shows on the orbit's own colour.
    panel.arrows.push(plot::Arrow {
        from: orbit[start],
        to: orbit[end],
        color: plotters::style::BLACK,
    });
    if let (Some(w), true) = (speed.filter(|w| *w != 0.0), legend) {
        let tail = &orbit[n.saturating_sub(n / 2)..];
        let area = swept_area(tail);
        if area != 0.0 {
            let forward = (area > 0.0) == (w > 0.0);
            panel.series.push(Series::line(
                Some(if forward {
                    "forward whirl".to_string()
                } else {
                    "backward whirl".to_string()
                }),
                Vec::new(),
                color,
            ));
        }
    }
}

/// The orbits (µm) of each panel over the recorded window, equal axes; a curve per run, each
/// with its keyphasor dots and whirl arrow ([`mark_orbit`]; `spins` the runs' spin speeds,
/// rad/s, `None` for a model that does not spin).
pub fn orbit_figure(
    name: &str,
    panels: &[PanelSpec],
    runs: &[(Option<&str>, &Response)],
    spins: &[Option<f64>],
) -> Figure {
    let panels = panels
        .iter()
        .enumerate()
        .map(|(k, spec)| {
            let mut p = Panel::new(
                spec.label.clone(),
                spec.x_label.clone(),
                spec.y_label.clone(),
            );
            p.equal_aspect = true;
            p.legend = Legend::Outside;
            let mut all = Vec::new();
            for (i, (label, r)) in runs.iter().enumerate() {
                let pts = xy_um(
                    &r.history,
                    &spec.x,
                    &spec.y,
                    MAX_PLOT_POINTS / runs.len().max(1),
                );
                all.extend_from_slice(&pts);
                let color = plot::color(if runs.len() > 1 { i } else { k });
                let spin = spins.get(i).copied().flatten();
                let keys = match (spin, r.history.column("t")) {
                    (Some(w), Some(t)) if w != 0.0 => {
                        let full = xy_um(&r.history, &spec.x, &spec.y, usize::MAX);
                        keyphasor_points(t, &full, w, 60)
                    }
                    _ => Vec::new(),
                };
                p.series
                    .push(Series::line(label.map(str::to_string), pts.clone(), color));
                let point_panel = spec.y != format!("{}_dot", spec.x);
                mark_orbit(
                    &mut p,
                    &pts,
                    keys,
                    spin.filter(|_| point_panel),
                    color,
                    i == 0,
                );
            }
            if let Some((xr, yr)) = square_ranges(&all) {
                p.x_range = Some(xr);
                p.y_range = Some(yr);
            }
            p
        })
        .collect();
    let (t0, t1) = runs
        .first()
        .and_then(|(_, r)| r.history.column("t"))
        .and_then(|t| Some((*t.first()?, *t.last()?)))
        .unwrap_or((0.0, 0.0));
    grid(
        format!("Orbits \"{name}\", t = {t0:.3} .. {t1:.3} s"),
        panels,
        (640, 480),
    )
}

/// Amplitude spectra (log axis) of each panel's columns, peaks marked; a line per column and
/// run.
pub fn fft_figure(
    name: &str,
    panels: &[PanelSpec],
    runs: &[(Option<&str>, &Response)],
    speed: f64,
) -> Figure {
    let Some((_, first)) = runs.first() else {
        return grid(format!("Spectra \"{name}\""), Vec::new(), (560, 420));
    };
    let f = first.spectrum.column("frequency_hz").unwrap_or(&[]);
    let nyquist = f.last().copied().unwrap_or(1.0);
    let spin_hz = units::rad_s_to_hz(speed.abs());
    // Up to 12x the spin (odd harmonics of cubic bearings) or past the highest peak.
    let top_peak = runs
        .iter()
        .flat_map(|(_, r)| r.peaks.iter())
        .flat_map(|c| c.peaks.iter().map(|p| p.frequency_hz))
        .fold(0.0, f64::max);
    let mut fmax = (12.0 * spin_hz).max(1.3 * top_peak);
    if !(fmax > 0.0) || fmax > nyquist {
        fmax = nyquist;
    }
    let panels = panels
        .iter()
        .map(|spec| {
            let mut p = Panel::new(spec.label.clone(), "frequency (Hz)", "amplitude (µm, µrad)");
            p.log_y = true;
            p.legend = Legend::UpperRight;
            p.x_range = Some((0.0, fmax));
            let mut top: f64 = 0.0;
            let mut line = 0;
            for (run, (run_label, r)) in runs.iter().enumerate() {
                let f = r.spectrum.column("frequency_hz").unwrap_or(&[]);
                for (i, c) in spec.spectra.iter().enumerate() {
                    let Some(a) = r.spectrum.column(c) else {
                        continue;
                    };
                    let pts: Vec<(f64, f64)> = f
                        .iter()
                        .zip(a)
                        .filter(|(fr, _)| **fr <= fmax)
                        .map(|(fr, v)| (*fr, v * 1e6))
                        .collect();
                    top = pts.iter().map(|q| q.1).fold(top, f64::max);
                    let lab = match run_label {
                        Some(l) => format!("{c}, {l}"),
                        None => c.clone(),
                    };
                    // x solid and wide under y dashed and thin: neither hides the other.
                    p.series.push(
                        Series::line(Some(lab), pts, plot::color(line))
                            .width(if i == 0 { 3 } else { 1 })
                            .dash_index(i),
                    );
                    line += 1;
                    let peaks: Vec<(f64, f64)> = r
                        .peaks
                        .iter()
                        .filter(|cp| cp.column == *c)
                        .flat_map(|cp| cp.peaks.iter())
                        .filter(|pk| pk.frequency_hz <= fmax)
                        .map(|pk| (pk.frequency_hz, pk.amplitude * 1e6))
                        .collect();
                    if !peaks.is_empty() {
                        p.series.push(Series::scatter(
                            (run == 0 && i == 0).then(|| "peaks".to_string()),
                            peaks,
                            plotters::style::BLACK,
                            if i == 0 { Marker::Ring } else { Marker::Cross },
                        ));
                    }
                }
            }
            if top > 0.0 {
                // Seven decades below the largest line: the integrator's noise floor stays out.
                p.y_range = Some((top * 1e-7, top * 3.0));
            }
            // The largest peaks of the panel's columns (first run), each once: the order of
            // the spin (1x, 2x, 0.5x) where the rotor spins, else the frequency.
            if let Some((_, r)) = runs.first() {
                let mut all: Vec<(f64, f64)> = r
                    .peaks
                    .iter()
                    .filter(|cp| spec.spectra.contains(&cp.column))
                    .flat_map(|cp| cp.peaks.iter())
                    .filter(|pk| pk.frequency_hz <= fmax)
                    .map(|pk| (pk.frequency_hz, pk.amplitude * 1e6))
                    .collect();
                all.sort_by(|a, b| b.1.total_cmp(&a.1));
                let mut shown: Vec<(f64, f64)> = Vec::new();
                for q in all {
                    if shown.len() == 8 {
                        break;
                    }
                    if shown
                        .iter()
                        .all(|s| (s.0 - q.0).abs() > 0.02 * fmax.max(1e-12))
                    {
                        shown.push(q);
                    }
                }
                for (f, a) in shown {
                    let text = if spin_hz > 0.0 {
                        order_label(f / spin_hz)
                    } else {
                        format!("{f:.2} Hz")
                    };
                    p.annotations
                        .push(plot::Annotation::new((f, a), text, plotters::style::BLACK));
                }
            }
            p
        })
        .collect();
    grid(
        format!("Spectra \"{name}\" (Hann window, one-sided amplitude)"),
        panels,
        (560, 420),
    )
}

/// The Poincare section (µm) of each panel's columns; points per run.
pub fn poincare_figure(
    name: &str,
    panels: &[PanelSpec],
    runs: &[(Option<&str>, &Response)],
    verdict: &str,
) -> Figure {
    let count: usize = runs.iter().map(|(_, r)| r.poincare.rows()).sum();
    let panels = panels
        .iter()
        .enumerate()
        .map(|(k, spec)| {
            let mut p = Panel::new(
                spec.label.clone(),
                spec.x_label.clone(),
                spec.y_label.clone(),
            );
            p.equal_aspect = true;
            p.legend = if runs.len() > 1 {
                Legend::UpperRight
            } else {
                Legend::Hidden
            };
            let mut all = Vec::new();
            for (i, (label, r)) in runs.iter().enumerate() {
                let pts = xy_um(&r.poincare, &spec.x, &spec.y, usize::MAX);
                all.extend_from_slice(&pts);
                let color = plot::color(if runs.len() > 1 { i } else { k });
                let mut s = Series::scatter(label.map(str::to_string), pts, color, Marker::Circle);
                s.marker_size = 3;
                p.series.push(s);
            }
            if let Some((xr, yr)) = square_ranges(&all) {
                p.x_range = Some(xr);
                p.y_range = Some(yr);
            }
            p
        })
        .collect();
    grid(
        format!("Poincare section \"{name}\" ({count} points): {verdict}"),
        panels,
        (480, 480),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_fields_are_the_library_ones() {
        let text = "name = \"o\"\nt_end = 1.0\noutput_step = 1e-3\nsolver = { type = \"rk4\", step = 1e-4 }\n";
        let _ = whirl_solvers::ensure_linked();
        let t: toml::Table = toml::from_str(text).unwrap();
        let (name, p) = super::super::split_named::<TimeResponseParams>(t).unwrap();
        assert_eq!(name, "o");
        assert_eq!(p.t_end, 1.0);
        let t: toml::Table = toml::from_str("t_end = 1.0").unwrap();
        let e = super::super::split_named::<TimeResponseParams>(t).unwrap_err();
        assert!(e.contains("missing field"), "{e}");
    }

    #[test]
    fn peak_orders_are_labelled_as_an_engineer_would() {
        for (order, text) in [
            (1.0, "1x"),
            (0.999, "1x"),
            (2.004, "2x"),
            (0.5, "0.5x"),
            (0.501, "0.5x"),
            (1.5, "1.5x"),
            (1.0 / 3.0, "1/3x"),
            (2.0 / 3.0, "2/3x"),
            (0.24, "0.24x"),
            (2.25, "2.25x"),
            (7.3, "7.30x"),
        ] {
            assert_eq!(order_label(order), text, "{order}");
        }
    }

    #[test]
    fn keyphasor_marks_fall_at_whole_revolutions() {
        // A circle at 10 rad/s sampled every 0.01 s: the position at t = 2 pi k / 10.
        let w: f64 = 10.0;
        let t: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
        let xy: Vec<(f64, f64)> = t.iter().map(|t| ((w * t).cos(), (w * t).sin())).collect();
        let k = keyphasor_points(&t, &xy, w, 100);
        // t = 0 and the whole turns within 20 s (2 pi k / 10 = 0.628 k s: k = 1..31).
        assert_eq!(k.len(), 32);
        // Linear interpolation on a chord of 0.1 rad: off the circle by at most
        // 0.1^2 / 8 = 1.25e-3.
        for p in &k {
            assert!((p.0 - 1.0).abs() < 1.3e-3 && p.1.abs() < 1e-4, "{p:?}");
        }
        assert_eq!(keyphasor_points(&t, &xy, w, 5).len(), 5);
        // Counter-clockwise for a positive spin: forward whirl.
        assert!(swept_area(&xy) > 0.0);
    }

    #[test]
    fn square_ranges_are_square() {
        let ((x0, x1), (y0, y1)) = square_ranges(&[(0.0, 0.0), (2.0, 1.0)]).unwrap();
        assert!(((x1 - x0) - (y1 - y0)).abs() < 1e-12);
        assert!(x0 < 0.0 && x1 > 2.0);
    }
}
