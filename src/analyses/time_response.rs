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
//! Outputs: `<name>.csv` (`t`, the model's DOFs (`x, y, z, theta_x, theta_y`), the output
//! points not already DOF columns (`x_<point>, y_<point>...`), then the velocities
//! `<dof>_dot...`), `<name>_fft.csv` (`frequency_hz` and the amplitude spectrum of each
//! column), `<name>_poincare.csv` (the same columns at the section times), and the plots
//! `<name>_orbit`, `<name>_fft`, `<name>_poincare` (SVG and PNG; a panel per output point, or
//! per DOF (its phase portrait) for a model without points). Two sources of one column name
//! are refused at check.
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

/// Time integration from t = 0 to t_end with any solver. Writes <name>.csv (t, the model's DOFs,
/// the output points not already DOF columns as x_<point>, y_<point>, then the velocities
/// <dof>_dot), <name>_fft.csv (frequency_hz and the Hann-windowed one-sided amplitude spectrum of
/// each column), <name>_poincare.csv (the state once per revolution of an unbalanced rotor, else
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

fn csv_bytes(t: &Table) -> Result<Vec<u8>> {
    let mut v = Vec::new();
    t.write_csv(&mut v)
        .map_err(|e| Error::numerical("csv", e.to_string()))?;
    Ok(v)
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
fn peak_lines(r: &Response, columns: &[String]) -> Vec<String> {
    columns
        .iter()
        .filter_map(|c| {
            let peaks = r.peaks_of(c);
            (!peaks.is_empty()).then(|| {
                format!(
                    "{c} peaks (Hz): {}",
                    peaks
                        .iter()
                        .take(8)
                        .map(|p| format!("{:.3}", p.frequency_hz))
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
        out.file(format!("{}.csv", self.name), csv_bytes(&r.history)?);
        out.file(format!("{}_fft.csv", self.name), csv_bytes(&r.spectrum)?);
        out.file(
            format!("{}_poincare.csv", self.name),
            csv_bytes(&r.poincare)?,
        );
        if let Value::Object(m) = super::summary_value("", &r.summary())? {
            for (k, v) in m {
                if k != "notes" {
                    out.summary.insert(k, v);
                }
            }
        }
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
        out.report
            .extend(peak_lines(&r, &displacement_columns(model)));
        if ctx.plots {
            let runs = [(None, &r)];
            self.plots(&mut out, &panels, &runs, model.speed())?;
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
        out.file(
            format!("{}.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.history))?,
        );
        out.file(
            format!("{}_fft.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.spectrum))?,
        );
        out.file(
            format!("{}_poincare.csv", self.name),
            csv_bytes(&stacked(&runs, |r| &r.poincare))?,
        );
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
            per_speed.push(Value::Object(e));
            out.report.push(format!("{rpm} rpm: {}", stats_line(r)));
            out.report.push(format!("{rpm} rpm: {}", verdict_line(r)));
            for l in peak_lines(r, &columns) {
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
            self.plots(&mut out, &panels(model), &list, top)?;
        }
        Ok(out)
    }

    fn plots(
        &self,
        out: &mut AnalysisOutput,
        panels: &[PanelSpec],
        runs: &[(Option<&str>, &Response)],
        speed: f64,
    ) -> Result<()> {
        out.plot(
            &format!("{}_orbit", self.name),
            &orbit_figure(&self.name, panels, runs),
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

/// The orbits (µm) of each panel over the recorded window, equal axes; a curve per run.
pub fn orbit_figure(
    name: &str,
    panels: &[PanelSpec],
    runs: &[(Option<&str>, &Response)],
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
            p.legend = if runs.len() > 1 {
                Legend::UpperRight
            } else {
                Legend::Hidden
            };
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
                p.series
                    .push(Series::line(label.map(str::to_string), pts, color));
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
        (480, 480),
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
                    p.series
                        .push(Series::line(Some(lab), pts, plot::color(line)).width(1));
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
    fn square_ranges_are_square() {
        let ((x0, x1), (y0, y1)) = square_ranges(&[(0.0, 0.0), (2.0, 1.0)]).unwrap();
        assert!(((x1 - x0) - (y1 - y0)).abs() < 1e-12);
        assert!(x0 < 0.0 && x1 > 2.0);
    }
}
