//! `type = "harmonic_balance"`: periodic steady states by harmonic balance, at the model's own
//! parameters or continued in the rotor speed, an excitation frequency or any named parameter
//! of the model (`continuation = { parameter = "excitations[0].amplitude", ... }`, SI units;
//! with stability).
//!
//! The numerics are [`whirl_solvers::harmonic_balance::run`] (AFT, Newton with exact Jacobians,
//! pseudo-arc-length continuation, Hill's method). The table's fields are exactly those of
//! [`HarmonicBalanceParams`] plus `name`.
//!
//! Outputs: `<name>.csv` (one row per point: the parameter (`speed_rpm`, `frequency_hz`, or
//! the named parameter with its unit, `excitations_0_amplitude_N`), `max_abs_<dof>_<unit>`
//! (max over the period of |q|: `max_abs_x_m`, `max_abs_theta_x_rad`), `amax_<point>_m` (max
//! over the period of the point's distance from the bearing centre line, static offset
//! included), `amax_vibration_<point>_m` (the same about the orbit's centre, the static part
//! removed), the
//! harmonic amplitudes `amp_<dof>_h<k>_<unit>` of every DOF (k = 0 is the static part, a
//! gravity sag), `stable`, `leading_multiplier`, `leading_exponent_1_s`,
//! `leading_exponent_imag_rad_per_s` (|Im s| of the leading Floquet exponent)),
//! `<name>_harmonics.csv` (the raw Fourier coefficients `<dof>_c0_<unit>`, `<dof>_a<k>_<unit>`,
//! `<dof>_b<k>_<unit>`), and the plot `<name>`: for a continuation the response curve (A_max
//! of the disk and each bearing against the parameter, unstable parts dashed and their ranges
//! shaded, each bifurcation marked and labelled by kind ([`bifurcations`]): `fold` at a turning
//! point, `branch point` (a real multiplier through +1 elsewhere), `period doubling` (through
//! -1), `Neimark-Sacker` (a complex pair)), for a single point the orbits over one period
//! (keyphasor dots, whirl arrow). `summary.json` lists the `bifurcations` (index, kind,
//! parameter).
//!
//! With `speeds_rpm`, [`whirl_solvers::harmonic_balance::run_speeds`] repeats the analysis at
//! each speed in parallel (a progress bar counts the speeds): points become one curve over the
//! speeds (the single-point outputs with `speed_rpm` as the parameter); continuations keep a
//! curve each, the CSVs get a leading `speed_rpm` column, `summary.json` a `speeds` list, and
//! the plot a curve per speed.

use super::{named_params_serde, AnalysisOutput, Context};
use crate::config::Config;
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use crate::progress::Progress;
use serde_json::json;
use std::f64::consts::PI;
use std::sync::Mutex;
use whirl_core::{Error, Model, Result};
use whirl_solvers::harmonic_balance::{
    run, run_speeds, ContinuationParameter, HarmonicBalanceParams, HbSolution,
};

/// Periodic steady state by harmonic balance (AFT, Newton with exact Jacobians), at the model's own
/// parameters or continued (pseudo-arc-length) in the rotor speed, an excitation frequency or any
/// named parameter of the model, with Hill stability. Writes <name>.csv (parameter,
/// max_abs_<dof>_<unit> (max over the period of |q|), amax_<point>_m (static offset included),
/// amax_vibration_<point>_m (about the orbit's centre), harmonic amplitudes
/// amp_<dof>_h<k>_<unit> of every DOF, stable, leading_multiplier, leading_exponent_1_s,
/// leading_exponent_imag_rad_per_s), <name>_harmonics.csv (raw coefficients <dof>_a<k>_<unit>
/// ...) and the response curve (unstable parts dashed and shaded, bifurcations labelled by
/// kind: fold, branch point, period doubling, Neimark-Sacker) or, for a single point, the
/// orbits.
#[derive(Clone, Debug, schemars::JsonSchema)]
#[schemars(deny_unknown_fields, transform = super::named_order::<HarmonicBalanceParams>)]
pub struct HarmonicBalance {
    /// names the output files and the summary entry
    pub name: String,
    #[schemars(flatten)]
    pub params: HarmonicBalanceParams,
}

named_params_serde!(HarmonicBalance, HarmonicBalanceParams);

/// The file's column names of the library's tables (`HbSolution::csv`, `harmonics_csv`):
/// `amp_<dof>` (max over the period of |q|) becomes `max_abs_<dof>_<unit>`, `amax_<point>`
/// `amax_<point>_m` (and `amax_vibration_<point>` `amax_vibration_<point>_m`), `<dof>_h<k>` (the amplitude of harmonic k) `amp_<dof>_h<k>_<unit>`, the
/// raw coefficients `<dof>_c0`, `<dof>_a<k>`, `<dof>_b<k>` get their unit suffix, and the
/// leading exponent's imaginary part is appended (`leading_exponent_imag_rad_per_s`, empty when
/// stability was not computed).
fn file_csv(
    sol: &HbSolution,
    mut t: whirl_solvers::harmonic_balance::Csv,
) -> whirl_solvers::harmonic_balance::Csv {
    use crate::columns::dof_unit;
    let mut map = std::collections::HashMap::new();
    for d in &sol.dof_names {
        let u = dof_unit(d);
        map.insert(format!("amp_{d}"), format!("max_abs_{d}_{u}"));
        map.insert(format!("{d}_c0"), format!("{d}_c0_{u}"));
        for k in 0..=sol.harmonics {
            map.insert(format!("{d}_h{k}"), format!("amp_{d}_h{k}_{u}"));
            map.insert(format!("{d}_a{k}"), format!("{d}_a{k}_{u}"));
            map.insert(format!("{d}_b{k}"), format!("{d}_b{k}_{u}"));
        }
    }
    for p in &sol.orbit_points {
        map.insert(format!("amax_{p}"), format!("amax_{p}_m"));
        map.insert(
            format!("amax_vibration_{p}"),
            format!("amax_vibration_{p}_m"),
        );
    }
    let main = t.header.iter().any(|h| h == "leading_exponent_1_s");
    for h in t.header.iter_mut().skip(1) {
        if let Some(n) = map.get(h.as_str()) {
            *h = n.clone();
        }
    }
    if main {
        t.header.push("leading_exponent_imag_rad_per_s".into());
        for (r, pt) in t.rows.iter_mut().zip(&sol.points) {
            r.push(
                pt.leading_exponent_imag
                    .map_or(String::new(), |v| format!("{v:.12e}")),
            );
        }
    }
    t
}

/// The library's field errors (`harmonics: ...`) as config paths (`analyses[0].harmonics`).
fn in_table(field: &str, e: Error) -> Error {
    match e {
        Error::Invalid { field: f, message } => Error::Invalid {
            field: format!("{field}.{f}"),
            message,
        },
        other => other,
    }
}

/// Samples of the reconstructed orbit per period of the fundamental (single-point plot).
const ORBIT_SAMPLES: usize = 720;

whirl_core::register_plugin!(Analysis, "harmonic_balance", HarmonicBalance);

#[typetag::serde(name = "harmonic_balance")]
impl super::Analysis for HarmonicBalance {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &["", "_harmonics"], &[""], ctx)
    }

    /// The fields; a rotor for a speed continuation and nonzero `speeds_rpm`; a named
    /// parameter the model has (the error lists them).
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.params.validate().map_err(|e| in_table(field, e))?;
        if let Some(r) = &self.params.reduction {
            r.reduce(model, &format!("{field}.reduction"))?;
        }
        if let Some(speeds) = &self.params.speeds_rpm {
            for rpm in speeds {
                whirl_core::require_rotor(
                    model,
                    &format!("{field}.speeds_rpm"),
                    whirl_core::units::rpm_to_rad_s(*rpm),
                )?;
            }
        }
        if let Some(c) = &self.params.continuation {
            c.parameter
                .check(&format!("{field}.continuation.parameter"), model)?;
            if c.parameter == ContinuationParameter::ExcitationFrequency
                && c.excitation >= model.excitations().len()
            {
                return Err(Error::invalid(
                    format!("{field}.continuation.excitation"),
                    format!(
                        "index {} is out of range: the config has {} excitations",
                        c.excitation,
                        model.excitations().len()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The AFT workspace and the solution points
    /// ([`HarmonicBalanceParams::check_budget`](whirl_solvers::harmonic_balance::HarmonicBalanceParams::check_budget)).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        self.params
            .check_budget(model, budget)
            .map_err(|e| in_table(field, e))
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        self.run_with(model, None, ctx)
    }

    fn run_in(&self, config: &Config, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        self.run_with(model, Some(config.model.as_ref()), ctx)
    }
}

impl HarmonicBalance {
    fn run_with(
        &self,
        model: &dyn Model,
        config: Option<&dyn whirl_core::ModelConfig>,
        ctx: &Context,
    ) -> Result<AnalysisOutput> {
        if let Some(r) = &self.params.reduction {
            let reduced = r.reduce(model, &format!("{}.reduction", self.name))?;
            let mut full = self.clone();
            full.params.reduction = None;
            let mut out = full.run_with(&reduced, config, ctx)?;
            super::add_reduction(&mut out, &reduced)?;
            return Ok(out);
        }
        let Some(speeds) = &self.params.speeds_rpm else {
            let sol = run(model, config, &self.params)?;
            return self.output(model, &sol, ctx);
        };
        // One speed per task, in parallel; the bar counts finished speeds.
        let bar = Mutex::new(Progress::new(speeds.len() as u64, &self.name, ctx.progress));
        let sols = run_speeds(model, config, &self.params, &|| {
            if let Ok(mut b) = bar.lock() {
                b.inc(1);
            }
        })?;
        if let Ok(b) = bar.into_inner() {
            b.finish();
        }
        if self.params.continuation.is_none() {
            // A point per speed: one curve over the speeds.
            let mut all = sols[0].clone();
            all.parameter = Some(ContinuationParameter::Speed);
            all.parameter_column = ContinuationParameter::Speed.column(model);
            all.parameter_label = ContinuationParameter::Speed.label(model);
            all.points = sols.iter().flat_map(|s| s.points.clone()).collect();
            all.notes = sols.iter().flat_map(|s| s.notes.clone()).collect();
            all.notes.dedup();
            return self.output(model, &all, ctx);
        }
        self.family_output(&sols, speeds, ctx)
    }

    /// A continuation per speed: the CSVs with a leading `speed_rpm` column, a summary entry
    /// and a report line per speed, one figure with a curve per speed.
    fn family_output(
        &self,
        sols: &[HbSolution],
        speeds: &[f64],
        ctx: &Context,
    ) -> Result<AnalysisOutput> {
        let mut out = AnalysisOutput::default();
        for (file, table) in [
            (
                "",
                HbSolution::csv as fn(&HbSolution) -> whirl_solvers::harmonic_balance::Csv,
            ),
            ("_harmonics", HbSolution::harmonics_csv),
        ] {
            let mut text = String::new();
            for (k, (sol, rpm)) in sols.iter().zip(speeds).enumerate() {
                let t = file_csv(sol, table(sol));
                if k == 0 {
                    text.push_str(&format!("speed_rpm,{}\n", t.header.join(",")));
                }
                for r in &t.rows {
                    // The number format of the library's tables.
                    text.push_str(&format!("{rpm:.12e},{}\n", r.join(",")));
                }
            }
            out.file(format!("{}{file}.csv", self.name), text.into_bytes());
        }
        let mut per_speed = Vec::new();
        for (sol, rpm) in sols.iter().zip(speeds) {
            let turning = turning_values(sol);
            let turning_entries = turning_summary(sol);
            let unstable = sol
                .points
                .iter()
                .filter(|q| q.stable == Some(false))
                .count();
            per_speed.push(json!({
                "speed_rpm": rpm,
                "points": sol.points.len(),
                "unstable_points": unstable,
                "turning_points": turning_entries,
                "bifurcations": bifurcation_summary(sol),
                "complete": sol.complete,
            }));
            out.report.push(format!(
                "{rpm} rpm: {} points ({unstable} unstable), turning points at {}{}",
                sol.points.len(),
                turning_text(&turning),
                incomplete_text(sol.complete)
            ));
            for n in &sol.notes {
                if !out.notes.contains(n) {
                    out.notes.push(n.clone());
                }
            }
        }
        let short: Vec<String> = sols
            .iter()
            .zip(speeds)
            .filter_map(|(sol, rpm)| incomplete_reason(sol).map(|r| format!("at {rpm} rpm: {r}")))
            .collect();
        if !short.is_empty() {
            out.incomplete = Some(format!(
                "{} of {} speeds incomplete; {}",
                short.len(),
                sols.len(),
                short[0]
            ));
        }
        let s = &mut out.summary;
        let first = &sols[0];
        s.insert(
            "parameter".into(),
            json!(first
                .parameter
                .as_ref()
                .map(|_| first.parameter_column.clone())),
        );
        s.insert("harmonics".into(), json!(first.harmonics));
        s.insert("samples".into(), json!(first.samples));
        s.insert("speeds".into(), json!(per_speed));
        if ctx.plots {
            out.plot(&self.name, &family_figure(&self.name, sols, speeds))?;
        }
        Ok(out)
    }
}

impl HarmonicBalance {
    fn output(&self, model: &dyn Model, sol: &HbSolution, ctx: &Context) -> Result<AnalysisOutput> {
        let mut out = AnalysisOutput {
            notes: sol.notes.clone(),
            ..Default::default()
        };
        out.file(
            format!("{}.csv", self.name),
            file_csv(sol, sol.csv()).to_string().into_bytes(),
        );
        out.file(
            format!("{}_harmonics.csv", self.name),
            file_csv(sol, sol.harmonics_csv()).to_string().into_bytes(),
        );
        out.incomplete = incomplete_reason(sol);
        let param = sol.parameter.clone();
        let stable = sol.points.iter().filter(|p| p.stable == Some(true)).count();
        let unstable = sol
            .points
            .iter()
            .filter(|p| p.stable == Some(false))
            .count();
        let turning = turning_values(sol);
        let s = &mut out.summary;
        s.insert(
            "parameter".into(),
            json!(param
                .as_ref()
                .map_or("single point", |_| sol.parameter_column.as_str())),
        );
        s.insert("harmonics".into(), json!(sol.harmonics));
        s.insert("samples".into(), json!(sol.samples));
        s.insert(
            "fundamental_hz".into(),
            json!(sol.points.first().map(|p| p.fundamental / (2.0 * PI))),
        );
        s.insert(
            "sources".into(),
            json!(sol
                .sources
                .iter()
                .map(|(n, m)| json!({"source": n, "multiple": m}))
                .collect::<Vec<_>>()),
        );
        s.insert("points".into(), json!(sol.points.len()));
        s.insert("stable_points".into(), json!(stable));
        s.insert("unstable_points".into(), json!(unstable));
        s.insert("turning_points".into(), json!(turning_summary(sol)));
        s.insert("bifurcations".into(), json!(bifurcation_summary(sol)));
        s.insert("complete".into(), json!(sol.complete));
        if param.is_none() {
            if let Some(p) = sol.points.first() {
                let points = &sol.orbit_points;
                s.insert("amax".into(), by_name(points, &p.orbit_amplitude));
                s.insert(
                    "amax_vibration".into(),
                    by_name(points, &p.orbit_vibration_amplitude),
                );
                s.insert("stable".into(), json!(p.stable));
                s.insert("leading_multiplier".into(), json!(p.leading_multiplier));
                s.insert("leading_exponent_1_s".into(), json!(p.leading_exponent));
                s.insert("newton_iterations".into(), json!(p.newton_iterations));
                let list = |v: &[f64]| {
                    sol.orbit_points
                        .iter()
                        .zip(v)
                        .map(|(n, v)| format!("{n} {v:.4e} m"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                // The vibration about the orbit's centre, when a static offset makes it differ.
                let offset = p
                    .orbit_amplitude
                    .iter()
                    .zip(&p.orbit_vibration_amplitude)
                    .any(|(a, v)| (a - v).abs() > 1e-9 * a.abs());
                out.report.push(format!(
                    "H = {}, N = {}; A_max: {}{}; {}",
                    sol.harmonics,
                    sol.samples,
                    list(&p.orbit_amplitude),
                    if offset {
                        format!(
                            " (static offset included; about the orbit's centre: {})",
                            list(&p.orbit_vibration_amplitude)
                        )
                    } else {
                        String::new()
                    },
                    match p.stable {
                        Some(true) => "stable".to_string(),
                        Some(false) => match (p.leading_multiplier, p.leading_exponent) {
                            (Some(m), _) => format!("unstable (leading multiplier {m:.4})"),
                            (None, Some(e)) => format!(
                                "unstable (leading Floquet exponent {e:.4e} 1/s: the multiplier \
                                 exceeds 1e308)"
                            ),
                            (None, None) => "unstable".to_string(),
                        },
                        None => "stability not computed".to_string(),
                    }
                ));
            }
        } else {
            out.report.push(format!(
                "H = {}, N = {}: {} points ({stable} stable, {unstable} unstable), turning points at {}{}",
                sol.harmonics,
                sol.samples,
                sol.points.len(),
                turning_text(&turning),
                incomplete_text(sol.complete)
            ));
        }
        if ctx.plots {
            let fig = if param.is_some() {
                curve_figure(&self.name, sol)
            } else {
                orbit_figure(&self.name, model, sol)
            };
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}

/// The turning points' refined parameters in config units (Hz or rpm).
fn turning_values(sol: &HbSolution) -> Vec<f64> {
    let p = sol
        .parameter
        .clone()
        .unwrap_or(ContinuationParameter::Speed);
    sol.folds
        .iter()
        .map(|f| p.to_user(f.point.parameter))
        .collect()
}

/// `{name: value}` for the summary, in the order of `names`.
fn by_name(names: &[String], values: &[f64]) -> serde_json::Value {
    serde_json::Value::Object(
        names
            .iter()
            .zip(values)
            .map(|(n, v)| (n.clone(), json!(v)))
            .collect(),
    )
}

/// The `turning_points` summary entries: per refined fold the computed point just past it
/// (`index`, a row of `<name>.csv`), the parameter (its CSV column's name), `refined`,
/// `amax` and `amax_vibration` per orbit point (m) and `max_abs` per DOF there, keyed
/// `<dof>_<unit>` (`x_m`, `theta_x_rad`) as the CSV's `max_abs_<dof>_<unit>`.
fn turning_summary(sol: &HbSolution) -> Vec<serde_json::Value> {
    let p = sol
        .parameter
        .clone()
        .unwrap_or(ContinuationParameter::Speed);
    sol.folds
        .iter()
        .map(|f| {
            let mut e = serde_json::Map::new();
            e.insert("index".into(), json!(f.index));
            e.insert(
                sol.parameter_column.clone(),
                json!(p.to_user(f.point.parameter)),
            );
            e.insert("refined".into(), json!(f.refined));
            e.insert(
                "amax".into(),
                by_name(&sol.orbit_points, &f.point.orbit_amplitude),
            );
            e.insert(
                "amax_vibration".into(),
                by_name(&sol.orbit_points, &f.point.orbit_vibration_amplitude),
            );
            // Keyed as the CSV's `max_abs_<dof>_<unit>` columns: each DOF with its unit.
            let with_units: Vec<String> = sol
                .dof_names
                .iter()
                .map(|d| format!("{d}_{}", crate::columns::dof_unit(d)))
                .collect();
            e.insert(
                "max_abs".into(),
                by_name(&with_units, &f.point.dof_amplitude),
            );
            serde_json::Value::Object(e)
        })
        .collect()
}

/// The points a curve is drawn through, then the refined turning points (each plotted curve's
/// values follow this order: [`add_curves`] splits them).
fn curve_points(
    sol: &HbSolution,
) -> impl Iterator<Item = &whirl_solvers::harmonic_balance::HbPoint> {
    sol.points.iter().chain(sol.folds.iter().map(|f| &f.point))
}

/// `12.3456, 23.4567` or `none`, for the report line.
fn turning_text(turning: &[f64]) -> String {
    if turning.is_empty() {
        return "none".to_string();
    }
    turning
        .iter()
        .map(|v| format!("{v:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why `sol` is incomplete (the solver's note on `max_points`), or `None`.
fn incomplete_reason(sol: &HbSolution) -> Option<String> {
    (!sol.complete).then(|| {
        sol.notes
            .iter()
            .find(|n| n.starts_with("stopped after max_points"))
            .cloned()
            .unwrap_or_else(|| "the continuation ran out of max_points before stop".into())
    })
}

fn incomplete_text(complete: bool) -> &'static str {
    if complete {
        ""
    } else {
        " (incomplete: max_points reached)"
    }
}

/// Runs of consecutive points with the same stability: `(first, last, stable)`, each run
/// sharing its end point with the next so the curve stays connected.
fn stability_runs(stable: &[Option<bool>]) -> Vec<(usize, usize, bool)> {
    let mut runs = Vec::new();
    if stable.is_empty() {
        return runs;
    }
    let is = |i: usize| stable[i] != Some(false);
    let mut start = 0;
    for i in 1..stable.len() {
        if is(i) != is(start) {
            runs.push((start, i, is(start)));
            start = i;
        }
    }
    runs.push((start, stable.len() - 1, is(start)));
    runs
}

/// One response-curve panel: `curves` (label, value per point of [`curve_points`]) against
/// the parameter; unstable parts dashed, turning points marked.
fn curve_panel(
    title: String,
    x_label: &str,
    y_label: &str,
    sol: &HbSolution,
    curves: &[(String, Vec<f64>)],
) -> Panel {
    let mut panel = Panel::new(title, x_label, y_label);
    panel.legend = Legend::Outside;
    add_curves(&mut panel, sol, curves, 0, true, true);
    panel
}

/// Adds `curves` of `sol` (values per point of [`curve_points`]) to `panel` in the colours
/// from `first_color` on (unstable parts dashed, the refined turning points marked; their
/// legend entries only with `legend_styles`).
fn add_curves(
    panel: &mut Panel,
    sol: &HbSolution,
    curves: &[(String, Vec<f64>)],
    first_color: usize,
    legend_styles: bool,
    shade: bool,
) {
    let p = sol
        .parameter
        .clone()
        .unwrap_or(ContinuationParameter::Speed);
    let stable: Vec<Option<bool>> = sol.points.iter().map(|q| q.stable).collect();
    let runs = stability_runs(&stable);
    let bifs = bifurcations(sol);
    // The parameter's unit from its axis label (`rotor speed (rpm)`).
    let unit = sol
        .parameter_label
        .rsplit_once('(')
        .and_then(|(_, u)| u.strip_suffix(')'))
        .map(|u| format!(" {u}"))
        .unwrap_or_default();
    for (k, (label, values)) in curves.iter().enumerate() {
        let xy: Vec<(f64, f64)> = sol
            .points
            .iter()
            .zip(values)
            .map(|(q, v)| (p.to_user(q.parameter), *v))
            .collect();
        for (r, &(a, b, st)) in runs.iter().enumerate() {
            // Wider first: a curve lying on another (x and y of an isotropic rotor) shows
            // around it.
            let s = Series::line(
                (r == 0).then(|| label.clone()),
                xy[a..=b].to_vec(),
                plot::color(first_color + k),
            )
            .width(4u32.saturating_sub(k as u32).max(1));
            panel.series.push(if st { s } else { s.dashed() });
        }
        // The bifurcations on this curve: folds at their refined points (the values after
        // the computed points), stability changes at the unstable side's point.
        let fold_values = &values[sol.points.len().min(values.len())..];
        let mut marks: Vec<(f64, f64, &'static str)> = Vec::new();
        let mut fold_k = 0;
        for b in &bifs {
            let v = if b.kind == "fold" {
                let v = fold_values.get(fold_k).copied();
                fold_k += 1;
                v
            } else {
                sol.points
                    .iter()
                    .position(|q| q == &b.point)
                    .and_then(|i| values.get(i).copied())
            };
            if let Some(v) = v {
                marks.push((b.parameter, v, b.kind));
            }
        }
        for (kind, marker) in [
            ("fold", Marker::Triangle),
            ("branch point", Marker::Square),
            ("period doubling", Marker::Cross),
            ("Neimark-Sacker", Marker::Ring),
        ] {
            let pts: Vec<(f64, f64)> = marks
                .iter()
                .filter(|m| m.2 == kind)
                .map(|m| (m.0, m.1))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let mut s = Series::scatter(
                (k == 0 && legend_styles).then(|| kind.to_string()),
                pts,
                plotters::style::BLACK,
                marker,
            );
            s.marker_size = 6;
            panel.series.push(s);
        }
        if k == 0 {
            // The curve's peaks (strict local maxima along the branch, not at its ends, nor at
            // a fold, whose label says where it is), the three largest, with their parameter.
            let n = sol.points.len().min(values.len());
            let mut peaks: Vec<usize> = (1..n.saturating_sub(1))
                .filter(|&i| values[i] > values[i - 1] && values[i] > values[i + 1])
                .filter(|&i| !sol.turning_points.iter().any(|&t| t.abs_diff(i) <= 2))
                .collect();
            peaks.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
            for &i in peaks.iter().take(3) {
                panel.annotations.push(plot::Annotation::new(
                    xy[i],
                    format!("peak {}{unit}", significant(xy[i].0)),
                    plot::color(first_color),
                ));
            }
            // One label per kind and cluster (within 5% of the parameter span), at its first
            // mark: `branch point 668.5, 681.2 rpm`.
            let (lo, hi) = xy
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.0), b.max(q.0)));
            let near = 0.05 * (hi - lo).abs().max(1e-300);
            let mut done = vec![false; marks.len()];
            for i in 0..marks.len() {
                if done[i] {
                    continue;
                }
                let mut values = vec![marks[i].0];
                for j in i + 1..marks.len() {
                    if !done[j]
                        && marks[j].2 == marks[i].2
                        && (marks[j].0 - marks[i].0).abs() <= near
                    {
                        done[j] = true;
                        if values.iter().all(|v| (v - marks[j].0).abs() > 1e-9 * near) {
                            values.push(marks[j].0);
                        }
                    }
                }
                let text: Vec<String> = values.iter().map(|v| significant(*v)).collect();
                panel.annotations.push(plot::Annotation::new(
                    (marks[i].0, marks[i].1),
                    format!("{} {}{unit}", marks[i].2, text.join(", ")),
                    plotters::style::BLACK,
                ));
            }
        }
    }
    if shade {
        for (i, x) in unstable_ranges(sol).into_iter().enumerate() {
            panel.spans.push(plot::Span {
                x,
                color: plotters::style::RGBColor(214, 39, 40),
                label: (i == 0 && legend_styles).then(|| "unstable range".to_string()),
            });
        }
    }
    if legend_styles && stable.contains(&Some(false)) {
        // A legend entry for the dashed style.
        panel.series.push(
            Series::line(
                Some("unstable".to_string()),
                Vec::new(),
                plotters::style::RGBColor(90, 90, 90),
            )
            .dashed(),
        );
    }
}

/// Relative width (of the fundamental w) within which the leading Floquet exponent's
/// `|Im s|` counts as 0 (a real multiplier above +1) or as `w/2` (below -1). Hill's exponents
/// of a real multiplier come out on those lines to round-off (~1e-12 w,
/// [`whirl_solvers::harmonic_balance`]'s stability module); a Neimark-Sacker pair sits well
/// inside.
const KIND_TOLERANCE: f64 = 1e-3;

/// A bifurcation along a continuation: between points `index - 1` and `index`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bifurcation {
    pub index: usize,
    /// `fold`, `branch point`, `period doubling` or `Neimark-Sacker`.
    pub kind: &'static str,
    /// The parameter where it is placed (config units): the refined fold, or the unstable
    /// side's point of a stability change.
    pub parameter: f64,
    /// The point it is drawn at (a fold's refined point, else the unstable side).
    pub point: whirl_solvers::harmonic_balance::HbPoint,
}

/// The kind of the loss (or gain) of stability at `unstable`, the point on the unstable side,
/// from its leading Floquet exponent: a real multiplier through +1 is a fold at a turning
/// point (`fold`) and a `branch point` elsewhere (pitchfork, transcritical: a branch crosses);
/// through -1 `period doubling` (`|Im s| = w/2`); a complex pair `Neimark-Sacker`.
pub fn bifurcation_kind(
    unstable: &whirl_solvers::harmonic_balance::HbPoint,
    at_turning_point: bool,
) -> &'static str {
    let w = unstable.fundamental.abs();
    let im = unstable.leading_exponent_imag.unwrap_or(0.0).abs();
    if im <= KIND_TOLERANCE * w {
        if at_turning_point {
            "fold"
        } else {
            "branch point"
        }
    } else if (im - 0.5 * w).abs() <= KIND_TOLERANCE * w {
        "period doubling"
    } else {
        "Neimark-Sacker"
    }
}

/// The bifurcations of `sol`: every refined turning point (`fold`) and every change of
/// stability between two computed points away from a turning point (its kind from
/// [`bifurcation_kind`]); by index.
pub fn bifurcations(sol: &HbSolution) -> Vec<Bifurcation> {
    let p = sol
        .parameter
        .clone()
        .unwrap_or(ContinuationParameter::Speed);
    let mut out: Vec<Bifurcation> = sol
        .folds
        .iter()
        .map(|f| Bifurcation {
            index: f.index,
            kind: "fold",
            parameter: p.to_user(f.point.parameter),
            point: f.point.clone(),
        })
        .collect();
    let near_fold = |i: usize| sol.turning_points.iter().any(|&t| t.abs_diff(i) <= 1);
    let mut seen: Vec<usize> = Vec::new();
    for i in 1..sol.points.len() {
        let (a, b) = (&sol.points[i - 1], &sol.points[i]);
        let (Some(sa), Some(sb)) = (a.stable, b.stable) else {
            continue;
        };
        if sa == sb {
            continue;
        }
        let (unstable, at) = if sa { (b, i) } else { (a, i - 1) };
        let kind = bifurcation_kind(unstable, near_fold(i));
        if kind == "fold" || seen.contains(&at) {
            // A fold is drawn at its refined turning point; a lone unstable point between two
            // stable ones is one bifurcation, entered and left.
            continue;
        }
        seen.push(at);
        out.push(Bifurcation {
            index: i,
            kind,
            parameter: p.to_user(unstable.parameter),
            point: unstable.clone(),
        });
    }
    out.sort_by_key(|b| b.index);
    out
}

/// `v` with four significant digits (`668.5`, `33.20`, `1.235e-3`).
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        format!("{:.*}", (3 - e).max(0) as usize, v)
    } else {
        format!("{v:.3e}")
    }
}

/// The `bifurcations` summary entries: index, kind and the parameter under its CSV column.
fn bifurcation_summary(sol: &HbSolution) -> Vec<serde_json::Value> {
    bifurcations(sol)
        .iter()
        .map(|b| {
            let mut e = serde_json::Map::new();
            e.insert("index".into(), json!(b.index));
            e.insert("kind".into(), json!(b.kind));
            e.insert(sol.parameter_column.clone(), json!(b.parameter));
            serde_json::Value::Object(e)
        })
        .collect()
}

/// The parameter ranges (config units) of the runs of unstable points.
fn unstable_ranges(sol: &HbSolution) -> Vec<(f64, f64)> {
    let p = sol
        .parameter
        .clone()
        .unwrap_or(ContinuationParameter::Speed);
    let stable: Vec<Option<bool>> = sol.points.iter().map(|q| q.stable).collect();
    stability_runs(&stable)
        .into_iter()
        .filter(|r| !r.2)
        .map(|(a, b, _)| {
            let (x0, x1) = (
                p.to_user(sol.points[a].parameter),
                p.to_user(sol.points[b].parameter),
            );
            (x0.min(x1), x0.max(x1))
        })
        .collect()
}

/// One plotted value of a point (µm or µrad).
type PointValue = Box<dyn Fn(&whirl_solvers::harmonic_balance::HbPoint) -> f64>;

/// A continuation per speed (`speeds_rpm`): the amplitude of the DOF that moves most against
/// the parameter, a curve per speed, and the disk's A_max when it moves laterally.
fn family_figure(name: &str, sols: &[HbSolution], speeds: &[f64]) -> Figure {
    let first = &sols[0];
    let x_label = first.parameter_label.as_str();
    let n = first.dof_names.len();
    let dof_top: Vec<f64> = (0..n)
        .map(|i| {
            sols.iter()
                .flat_map(|s| s.points.iter().map(move |q| q.dof_amplitude[i]))
                .fold(0.0, f64::max)
        })
        .collect();
    let dof = (0..n)
        .max_by(|&a, &b| dof_top[a].total_cmp(&dof_top[b]))
        .unwrap_or(0);
    let disk_top = sols
        .iter()
        .flat_map(|s| {
            s.points
                .iter()
                .map(|q| q.orbit_amplitude.first().copied().unwrap_or(0.0))
        })
        .fold(0.0, f64::max);
    let title = |what: &str| {
        format!(
            "Harmonic balance \"{name}\" (H = {}) at {} speeds: {what}; solid stable, dashed unstable",
            first.harmonics,
            speeds.len()
        )
    };
    let mut panels = Vec::new();
    let mut quantities: Vec<(String, &str, PointValue)> = Vec::new();
    if disk_top > 1e-6 * dof_top[dof].max(1e-300) && disk_top > 1e-9 {
        quantities.push((
            title("disk A_max"),
            "A_max (µm)",
            Box::new(|q| q.orbit_amplitude.first().copied().unwrap_or(0.0) * 1e6),
        ));
    }
    let dof_name = first.dof_names.get(dof).cloned().unwrap_or_default();
    quantities.push((
        title(&format!("max |{dof_name}|")),
        "max |q| (µm, µrad)",
        Box::new(move |q| q.dof_amplitude[dof] * 1e6),
    ));
    for (t, y_label, get) in &quantities {
        let mut panel = Panel::new(t.clone(), x_label, *y_label);
        panel.legend = Legend::Outside;
        for (k, (sol, rpm)) in sols.iter().zip(speeds).enumerate() {
            let values = curve_points(sol).map(|q| get(q)).collect();
            add_curves(
                &mut panel,
                sol,
                &[(format!("{rpm} rpm"), values)],
                k,
                k == 0,
                false,
            );
        }
        panels.push(panel);
    }
    Figure::column(None, panels, (1000, 500))
}

/// The response curve: A_max (µm) of the disk and each bearing against the parameter (left
/// out when nothing moves laterally), and the amplitude of each DOF that moves (µm, µrad).
pub fn curve_figure(name: &str, sol: &HbSolution) -> Figure {
    let x_label = sol.parameter_label.as_str();
    let series = |get: &dyn Fn(&whirl_solvers::harmonic_balance::HbPoint) -> &[f64],
                  names: &[String]|
     -> Vec<(String, Vec<f64>)> {
        names
            .iter()
            .enumerate()
            .map(|(k, n)| {
                (
                    n.clone(),
                    curve_points(sol).map(|q| get(q)[k] * 1e6).collect(),
                )
            })
            .collect()
    };
    let orbits = series(&|q| &q.orbit_amplitude, &sol.orbit_points);
    let dofs = series(&|q| &q.dof_amplitude, &sol.dof_names);
    let top = |c: &[(String, Vec<f64>)]| {
        c.iter()
            .flat_map(|(_, v)| v.iter().copied())
            .fold(0.0_f64, f64::max)
    };
    let dof_top = top(&dofs);
    let moving: Vec<(String, Vec<f64>)> = dofs
        .into_iter()
        .filter(|(_, v)| v.iter().copied().fold(0.0_f64, f64::max) > 1e-6 * dof_top)
        .collect();
    let mut panels = Vec::new();
    let title = |what: &str| {
        format!(
            "Harmonic balance \"{name}\" (H = {}): {what}; solid stable, dashed unstable",
            sol.harmonics
        )
    };
    if top(&orbits) > 1e-6 * dof_top.max(1e-300) && top(&orbits) > 1e-9 {
        panels.push(curve_panel(
            title("orbit A_max"),
            x_label,
            "A_max (µm)",
            sol,
            &orbits,
        ));
    }
    panels.push(curve_panel(
        title("amplitude per DOF"),
        x_label,
        "max |q| (µm, µrad)",
        sol,
        &moving,
    ));
    Figure::column(None, panels, (1000, 500))
}

/// The orbits of a single point over one period of the fundamental.
fn orbit_figure(name: &str, model: &dyn Model, sol: &HbSolution) -> Figure {
    let points = whirl_core::reported_points(model);
    let Some(pt) = sol.points.first() else {
        return super::harmonic_response::figure(name, &points, &[], &[], None);
    };
    let period = 2.0 * PI / pt.fundamental;
    let mut q = vec![0.0; model.ndof()];
    let mut orbits = vec![Vec::with_capacity(ORBIT_SAMPLES + 1); points.len()];
    let times: Vec<f64> = (0..=ORBIT_SAMPLES)
        .map(|i| period * i as f64 / ORBIT_SAMPLES as f64)
        .collect();
    for &t in &times {
        pt.response(t, &mut q);
        for (k, p) in points.iter().enumerate() {
            orbits[k].push((
                whirl_core::analysis::harmonic::dot(&p.x_row, &q),
                whirl_core::analysis::harmonic::dot(&p.y_row, &q),
            ));
        }
    }
    let spin = model.rotor().map(|_| model.speed());
    let mut fig = super::harmonic_response::figure(
        name,
        &points,
        &orbits,
        &pt.orbit_amplitude,
        spin.map(|w| (times.as_slice(), w)),
    );
    fig.title = Some(format!(
        "Harmonic balance \"{name}\" (H = {}): orbits over one period",
        sol.harmonics
    ));
    fig
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(parameter: f64, stable: bool, imag: f64) -> whirl_solvers::harmonic_balance::HbPoint {
        whirl_solvers::harmonic_balance::HbPoint {
            parameter,
            fundamental: 100.0,
            coefficients: vec![0.0],
            dof_amplitude: vec![0.0],
            orbit_amplitude: vec![],
            orbit_vibration_amplitude: vec![],
            harmonic_amplitude: vec![vec![0.0]],
            stable: Some(stable),
            leading_multiplier: Some(if stable { 0.5 } else { 1.5 }),
            leading_exponent: Some(if stable { -1.0 } else { 1.0 }),
            leading_exponent_imag: Some(imag),
            newton_iterations: 1,
        }
    }

    #[test]
    fn bifurcations_are_named_by_the_leading_multiplier() {
        // w = 100 rad/s: |Im s| 0 real (+1), 50 real (-1), 20 a complex pair.
        assert_eq!(bifurcation_kind(&point(0.0, false, 0.0), true), "fold");
        assert_eq!(
            bifurcation_kind(&point(0.0, false, 1e-9), false),
            "branch point"
        );
        assert_eq!(
            bifurcation_kind(&point(0.0, false, 50.0), false),
            "period doubling"
        );
        assert_eq!(
            bifurcation_kind(&point(0.0, false, 49.99), false),
            "period doubling"
        );
        assert_eq!(
            bifurcation_kind(&point(0.0, false, 20.0), false),
            "Neimark-Sacker"
        );
        // Along a branch: stable, unstable (period doubling), stable, one unstable point
        // (a complex pair: entered and left, one bifurcation), stable.
        let pts = vec![
            point(1.0, true, 10.0),
            point(2.0, false, 50.0),
            point(3.0, false, 50.0),
            point(4.0, true, 10.0),
            point(5.0, false, 20.0),
            point(6.0, true, 10.0),
        ];
        let sol = HbSolution {
            parameter: Some(ContinuationParameter::Speed),
            parameter_column: "speed_rpm".into(),
            parameter_label: "rotor speed (rpm)".into(),
            harmonics: 0,
            samples: 1,
            dof_names: vec!["x".into()],
            orbit_points: vec![],
            sources: vec![],
            points: pts,
            turning_points: vec![],
            folds: vec![],
            complete: true,
            notes: vec![],
        };
        let b: Vec<(usize, &str)> = bifurcations(&sol)
            .iter()
            .map(|b| (b.index, b.kind))
            .collect();
        assert_eq!(
            b,
            [
                (1, "period doubling"),
                (3, "period doubling"),
                (4, "Neimark-Sacker")
            ]
        );
        let rpm = |w: f64| ContinuationParameter::Speed.to_user(w);
        assert_eq!(
            unstable_ranges(&sol),
            [(rpm(2.0), rpm(4.0)), (rpm(5.0), rpm(6.0))]
        );
    }

    #[test]
    fn runs_share_their_ends() {
        let s = [Some(true), Some(true), Some(false), Some(false), Some(true)];
        assert_eq!(
            stability_runs(&s),
            vec![(0, 2, true), (2, 4, false), (4, 4, true)]
        );
        assert_eq!(stability_runs(&[None, None]), vec![(0, 1, true)]);
    }
}
