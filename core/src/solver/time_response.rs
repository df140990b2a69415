//! The `time_response` analysis as library code: integrate a model with any [`Solver`], record
//! a uniform output grid and the Poincare section through dense output, and post-process
//! (spectra, peaks, verdict; [`crate::signal`]).
//!
//! Config (one `[[analyses]]` entry; the CLI parses it into [`TimeResponseParams`]):
//!
//! ```toml
//! [[analyses]]
//! name = "orbit"
//! type = "time_response"
//! t_end = 3.0            # s
//! output_from = 2.0      # s, start of the recorded (steady-state) window
//! output_step = 1.0e-4   # s, uniform output grid (dense output)
//! initial_state = { type = "rest" }   # or "linear_steady_state", or { type = "state", q = [..], qd = [..] }
//! solver = { type = "dopri5", rtol = 1.0e-9, atol = 1.0e-12 }
//! # speeds_rpm = [500.0, 1000.0]   # the same run at each speed (time_response_speeds)
//! ```
//!
//! Output tables ([`TimeResponse`]): `history` (`t`, the model's DOF names (`x, y, z, theta_x,
//! theta_y` for the rigid rotor), then `x_<point>, y_<point>` for each output point not
//! already reported by DOF columns ([`point_columns`]), then the velocities `<dof>_dot`),
//! `spectrum` (`frequency_hz` and the same columns), `poincare` (the history columns at the
//! section times `t = k T >= output_from`, [`poincare_section`]). Two sources of the same
//! column name are refused ([`history_columns_checked`]).
//!
//! The Poincare section samples once per period `T` of the forcing's fundamental
//! ([`poincare_section`]): once per revolution when the spin is a forcing (unbalance or a
//! speed-locked excitation at the spin frequency: the keyphasor convention, a subharmonic of
//! the spin shows as k points), otherwise once per common period of the harmonic excitations
//! and harmonic loads ([`crate::fundamental`]); none, and no verdict, when nothing periodic
//! drives the model.

use super::{check_steps, integrate, Observer, Sampler, Solver, SolverStats};
use crate::analysis::harmonic::LinearMatrices;
use crate::budget::{grid_points, Budget, CSV_BYTES_PER_NUMBER};
use crate::error::{require_finite, require_non_negative, require_positive};
use crate::signal::{
    amplitude_spectrum, classify_section, find_peaks, poincare_times, Peak, PeakParams, Table,
    Verdict, VerdictParams,
};
use crate::{Error, Model, Result};
use serde::{Deserialize, Serialize};

/// Where the integration starts (at t = 0).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum InitialState {
    /// q = 0, q' = 0.
    #[default]
    Rest,
    /// Given displacements `q` and velocities `qd` (SI, in DOF order).
    State { q: Vec<f64>, qd: Vec<f64> },
    /// The analytical steady state at t = 0 of the model's linear time-invariant part under its
    /// harmonic loads (spec section 4; nonlinear forces and time-varying matrices dropped). For
    /// a linear time-invariant model this skips the transient entirely.
    LinearSteadyState,
}

/// Parameters of a `time_response` analysis (see the module doc). Times in s.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TimeResponseParams {
    /// end of the integration, > 0
    #[schemars(extend("x-unit" = "s"))]
    pub t_end: f64,
    /// start of the recorded (steady-state) window, 0 <= output_from <= t_end
    #[serde(default)]
    #[schemars(extend("x-unit" = "s"))]
    pub output_from: f64,
    /// uniform output grid step (dense output), > 0; the samples and Poincare points must fit in
    /// --max-output-mb (about 0.8 kB a sample for the rigid rotor)
    #[schemars(extend("x-unit" = "s"))]
    pub output_step: f64,
    /// { type = "rest" }, { type = "linear_steady_state" } (the analytical steady state of the
    /// linear time-invariant part) or { type = "state", q = [..], qd = [..] } (SI, DOF order)
    #[serde(default)]
    #[schemars(extend("x-default" = "{ type = \"rest\" }"))]
    pub initial_state: InitialState,
    /// the integrator, an inline table with its `type` (see Solvers)
    pub solver: Box<dyn Solver>,
    /// spectral peak detection: relative threshold, half width in bins, most peaks
    #[serde(default)]
    #[schemars(extend("x-default" = "{ threshold = 1e-3, half_width = 3, max_peaks = 20 }"))]
    pub peaks: PeakParams,
    /// Poincare classification thresholds: { point_tolerance = 1e-3, max_period = 12, max_curves =
    /// 8, min_curve_points = 12, max_angle_gap = pi/2, max_variation = 8, scale_floor = 1e-4,
    /// trend_factor = 10 }
    #[serde(default)]
    #[schemars(extend("x-default" = "library defaults"))]
    pub verdict: VerdictParams,
    /// rotor speeds (magnitudes >= 0; the spin sense is the model's): the same run at each
    /// speed, a list or a range { start, stop, step }; refused for a model that does not spin
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "the model's speed"))]
    pub speeds_rpm: Option<crate::Values>,
    /// integrate a reduced model: { modes = N, static_correction = true } (Craig-Bampton on the
    /// nonlinear bearings' DOFs, docs/reduction.md); the DOF columns are then the reduced
    /// coordinates (mode_k, static_k: the displacement of the output point the mode moves
    /// most, m), the output points stay physical, summary.json reports the error against the
    /// full model. The analysis plugin applies it (a library caller wraps the model in
    /// `whirl_core::reduction::Reduced` itself)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none (the full model)"))]
    pub reduction: Option<crate::reduction::ReductionConfig>,
}

impl TimeResponseParams {
    /// Checks every field; errors name `<prefix>.<field>` (e.g. `analyses[2].output_step`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let f = |name: &str| {
            if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            }
        };
        require_positive(&f("t_end"), self.t_end)?;
        require_positive(&f("output_step"), self.output_step)?;
        require_non_negative(&f("output_from"), self.output_from)?;
        if self.output_from > self.t_end {
            return Err(Error::invalid(
                f("output_from"),
                format!(
                    "must not exceed t_end = {} s, got {} s",
                    self.t_end, self.output_from
                ),
            ));
        }
        if let InitialState::State { q, qd } = &self.initial_state {
            require_finite(&f("initial_state.q"), q)?;
            require_finite(&f("initial_state.qd"), qd)?;
        }
        self.solver.validate(&f("solver"))?;
        check_steps(self.solver.as_ref(), &f("solver"), self.t_end)?;
        self.speeds(prefix).map(|_| ())
    }

    /// The speeds of `speeds_rpm` (rpm), checked (errors name `<prefix>.speeds_rpm`); `None`
    /// when it is absent.
    pub fn speeds(&self, prefix: &str) -> Result<Option<Vec<f64>>> {
        let Some(v) = &self.speeds_rpm else {
            return Ok(None);
        };
        let field = if prefix.is_empty() {
            "speeds_rpm".to_string()
        } else {
            format!("{prefix}.speeds_rpm")
        };
        let speeds = v.values(&field)?;
        if let Some(s) = speeds.iter().find(|s| **s < 0.0) {
            return Err(Error::invalid(
                field,
                format!("{s} rpm: speeds are magnitudes (>= 0); the spin sense is the model's"),
            ));
        }
        Ok(Some(speeds))
    }

    /// [`TimeResponseParams::validate`] and what needs the model: the initial state's length,
    /// the history columns ([`history_columns_checked`]), a rotor for nonzero `speeds_rpm`
    /// ([`crate::require_rotor`]).
    pub fn validate_for(&self, prefix: &str, model: &dyn Model) -> Result<()> {
        self.validate(prefix)?;
        let f = |name: &str| {
            if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            }
        };
        if let InitialState::State { q, qd } = &self.initial_state {
            let n = model.ndof();
            if q.len() != n || qd.len() != n {
                return Err(Error::invalid(
                    f("initial_state"),
                    format!(
                        "q and qd need {n} entries each ({}), got {} and {}",
                        model.dof_names().join(", "),
                        q.len(),
                        qd.len()
                    ),
                ));
            }
        }
        history_columns_checked(
            model,
            if prefix.is_empty() {
                "time_response"
            } else {
                prefix
            },
        )?;
        if let Some(speeds) = self.speeds(prefix)? {
            for s in speeds {
                crate::require_rotor(model, &f("speeds_rpm"), crate::units::rpm_to_rad_s(s))?;
            }
        }
        Ok(())
    }

    /// Refuses a run whose output grid or Poincare section does not fit in `budget`, before
    /// anything is allocated (errors name `<prefix>.output_step` and `<prefix>.t_end`).
    ///
    /// Estimates, per output sample of a model with n DOFs and c history columns
    /// ([`history_columns`]): the recorded state and time (`16 n + 32` bytes), the history
    /// table and its CSV (`c (8 + 24)`), the spectrum (half as many rows) and its CSV
    /// (`c (4 + 12)`); per Poincare point the same without the spectrum.
    pub fn check_budget(&self, prefix: &str, model: &dyn Model, budget: &Budget) -> Result<()> {
        let f = |name: &str| {
            if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            }
        };
        let n = model.ndof() as u64;
        let c = history_columns(model).len() as u64;
        let state = 16 * n + 32;
        let table = c * (8 + CSV_BYTES_PER_NUMBER);
        let spectrum = c * (8 + CSV_BYTES_PER_NUMBER) / 2;
        // One run per speed: every run's outputs are held until the end.
        let (runs, models): (f64, Vec<Box<dyn Model>>) = match self.speeds(prefix)? {
            None => (1.0, vec![model.clone_box()]),
            Some(v) => (
                v.len() as f64,
                // The section at the slowest and the fastest speed bound the others'.
                [
                    v.iter().copied().fold(f64::INFINITY, f64::min),
                    v.iter().copied().fold(0.0, f64::max),
                ]
                .iter()
                .map(|rpm| at_rpm(model, *rpm))
                .collect(),
            ),
        };
        budget.check(
            &f("output_step"),
            "output samples",
            runs * grid_points(self.t_end - self.output_from, self.output_step),
            state + table + spectrum,
        )?;
        let section = models
            .iter()
            .map(|m| {
                poincare_times(
                    poincare_section(m.as_ref()).omega,
                    self.output_from,
                    self.t_end,
                )
                .count_estimate()
            })
            .fold(0.0, f64::max);
        budget.check(
            &f("t_end"),
            "Poincare points",
            runs * section,
            state + table,
        )
    }
}

/// The spectral peaks of one column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColumnPeaks {
    pub column: String,
    pub peaks: Vec<Peak>,
}

/// The model at `rpm` (a magnitude; the model's spin sense).
fn at_rpm(model: &dyn Model, rpm: f64) -> Box<dyn Model> {
    let sense = if model.speed() < 0.0 { -1.0 } else { 1.0 };
    model.at_speed(sense * crate::units::rpm_to_rad_s(rpm))
}

/// The Poincare section of a time response: its circular frequency and what it is locked to
/// (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Section {
    /// `2 pi / T` (rad/s); 0 when there is no section.
    pub omega: f64,
    /// The section's period T (s); `None` when there is no section.
    pub period_s: Option<f64>,
    /// One line: what the section is locked to (`once per revolution (spin 1000 rpm)`,
    /// `once per period of excitations[0] (7 Hz)`), or why there is none.
    pub reference: String,
}

/// The Poincare section of `model` (see the module doc): once per revolution when the spin is
/// one of the periodic sources of [`crate::fundamental::sources`] (the unbalance, a 1x
/// speed-locked excitation); otherwise once per period of their fundamental (the common
/// divisor of the excitations' and loads' frequencies, [`crate::fundamental::fundamental`]);
/// for incommensurate frequencies (a quasi-periodic forcing) once per period of the first
/// source, which the reference says; none when nothing periodic drives the model.
pub fn poincare_section(model: &dyn Model) -> Section {
    use crate::fundamental::{fundamental, sources};
    use crate::units::rad_s_to_hz;
    let none = |reference: String| Section {
        omega: 0.0,
        period_s: None,
        reference,
    };
    let src = match sources(model) {
        Ok(s) => s,
        Err(e) => {
            let msg = match e {
                Error::NotApplicable { message, .. } => message,
                other => other.to_string(),
            };
            return none(format!("no Poincare section: {msg}"));
        }
    };
    let at = |omega: f64, reference: String| Section {
        omega,
        period_s: Some(2.0 * std::f64::consts::PI / omega),
        reference,
    };
    let spin = model.speed().abs();
    if spin > 0.0
        && model.rotor().is_some()
        && src
            .iter()
            .any(|s| (s.omega - spin).abs() <= crate::fundamental::RATIO_TOLERANCE * spin)
    {
        return at(
            spin,
            format!(
                "once per revolution (spin {:.6} rpm)",
                crate::units::rad_s_to_rpm(spin)
            ),
        );
    }
    let names = |v: &[crate::fundamental::Source]| {
        v.iter()
            .map(|s| format!("{} ({:.6} Hz)", s.name, rad_s_to_hz(s.omega)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match src.as_slice() {
        [] => none(
            "no periodic forcing (no unbalance, no harmonic excitation or load): no Poincare section, no verdict"
                .into(),
        ),
        [one] => at(one.omega, format!("once per period of {}", names(&src[..1]))),
        _ => match fundamental(&src, None, 16) {
            Ok(f) => at(
                f.omega,
                format!(
                    "once per common period of {} (fundamental {:.6} Hz)",
                    names(&src),
                    rad_s_to_hz(f.omega)
                ),
            ),
            Err(_) => at(
                src[0].omega,
                format!(
                    "once per period of {} only: the forcing is quasi-periodic (incommensurate frequencies {})",
                    names(&src[..1]),
                    names(&src)
                ),
            ),
        },
    }
}

/// Result of [`time_response`].
#[derive(Clone, Debug, Serialize)]
pub struct TimeResponse {
    /// `t`, the DOFs, the output points' `x_<point>, y_<point>`, the velocities `<dof>_dot`
    /// on the output grid (see the module doc).
    pub history: Table,
    /// `frequency_hz` and the amplitude spectrum of every history column but `t`.
    pub spectrum: Table,
    /// The history columns at the Poincare times ([`TimeResponse::section`]).
    pub poincare: Table,
    /// What the Poincare section is locked to.
    pub section: Section,
    /// Spectral peaks of each column.
    pub peaks: Vec<ColumnPeaks>,
    /// Classification of the Poincare section (of the full state `[q, q']`); `None` when
    /// there is no section ([`Section::reference`] says why).
    pub verdict: Option<Verdict>,
    pub stats: SolverStats,
    pub notes: Vec<String>,
}

/// What `summary.json` holds for a time response.
#[derive(Clone, Debug, Serialize)]
pub struct TimeResponseSummary<'a> {
    pub solver: &'a SolverStats,
    pub verdict: Option<&'a Verdict>,
    pub verdict_text: String,
    /// What the Poincare section is locked to ([`Section::reference`]).
    pub poincare_reference: &'a str,
    /// The section's period (s); absent without a section.
    pub poincare_period_s: Option<f64>,
    pub samples: usize,
    pub poincare_points: usize,
    pub peaks: &'a [ColumnPeaks],
    pub notes: &'a [String],
}

impl TimeResponse {
    /// The `summary.json` entry.
    pub fn summary(&self) -> TimeResponseSummary<'_> {
        TimeResponseSummary {
            solver: &self.stats,
            verdict: self.verdict.as_ref(),
            verdict_text: self.verdict_text(),
            poincare_reference: &self.section.reference,
            poincare_period_s: self.section.period_s,
            samples: self.history.rows(),
            poincare_points: self.poincare.rows(),
            peaks: &self.peaks,
            notes: &self.notes,
        }
    }
    /// The verdict's line, or why there is none.
    pub fn verdict_text(&self) -> String {
        match &self.verdict {
            Some(v) => v.describe(),
            None => format!("none ({})", self.section.reference),
        }
    }
    /// The peaks of column `name`.
    pub fn peaks_of(&self, name: &str) -> &[Peak] {
        self.peaks
            .iter()
            .find(|p| p.column == name)
            .map_or(&[], |p| p.peaks.as_slice())
    }
}

/// The columns an output point is reported by in the time history: `x`, `y` name the
/// columns of its two coordinates, `own` is true when they are the point's own
/// (`x_<point>`, `y_<point>`), false when its rows are unit vectors of DOFs and the DOF
/// columns already hold them (the rigid rotor's disk: DOFs `x`, `y`).
#[derive(Clone, Debug, PartialEq)]
pub struct PointColumns {
    pub point: String,
    pub x: String,
    pub y: String,
    pub own: bool,
}

/// The DOF a row selects when it is a unit vector (one entry 1, the others 0).
fn unit_dof(row: &[f64]) -> Option<usize> {
    let mut hit = None;
    for (i, v) in row.iter().enumerate() {
        match *v {
            0.0 => {}
            1.0 if hit.is_none() => hit = Some(i),
            _ => return None,
        }
    }
    hit
}

/// How each output point of `model` appears in its time history (see [`PointColumns`]).
pub fn point_columns(model: &dyn Model) -> Vec<PointColumns> {
    let names = model.dof_names();
    model
        .output_points()
        .into_iter()
        .map(|p| match (unit_dof(&p.x_row), unit_dof(&p.y_row)) {
            (Some(i), Some(j)) if i != j && i < names.len() && j < names.len() => PointColumns {
                x: names[i].clone(),
                y: names[j].clone(),
                point: p.name,
                own: false,
            },
            _ => PointColumns {
                x: format!("x_{}", p.name),
                y: format!("y_{}", p.name),
                point: p.name,
                own: true,
            },
        })
        .collect()
}

/// The column names of a model's time history with the source of each (`DOF "x"`,
/// `point "left"`, `velocity of DOF "x"`), duplicates included.
fn sourced_columns(model: &dyn Model) -> Vec<(String, String)> {
    let mut c = vec![("t".to_string(), "the time".to_string())];
    c.extend(
        model
            .dof_names()
            .iter()
            .map(|d| (d.clone(), format!("DOF \"{d}\""))),
    );
    for p in point_columns(model).into_iter().filter(|p| p.own) {
        c.push((p.x, format!("point \"{}\" (x)", p.point)));
        c.push((p.y, format!("point \"{}\" (y)", p.point)));
    }
    c.extend(
        model
            .dof_names()
            .iter()
            .map(|d| (format!("{d}_dot"), format!("the velocity of DOF \"{d}\""))),
    );
    c
}

/// The column names of a model's time history (see the module doc); duplicates are possible,
/// [`history_columns_checked`] refuses them.
pub fn history_columns(model: &dyn Model) -> Vec<String> {
    sourced_columns(model).into_iter().map(|(c, _)| c).collect()
}

/// [`history_columns`], refusing two sources of one column name with an error naming `field`
/// (the analysis, `analyses[0]`), the column and both sources.
pub fn history_columns_checked(model: &dyn Model, field: &str) -> Result<Vec<String>> {
    let c = sourced_columns(model);
    for (i, (name, source)) in c.iter().enumerate() {
        if let Some((_, first)) = c[..i].iter().find(|(n, _)| n == name) {
            return Err(Error::invalid(
                field,
                format!(
                    "time-history column \"{name}\" comes from both {first} and {source}; rename one of them in the model"
                ),
            ));
        }
    }
    Ok(c.into_iter().map(|(n, _)| n).collect())
}

fn history_table(model: &dyn Model, times: &[f64], states: &[Vec<f64>]) -> Table {
    let n = model.ndof();
    let own: Vec<String> = point_columns(model)
        .into_iter()
        .filter(|p| p.own)
        .map(|p| p.point)
        .collect();
    let pts: Vec<_> = model
        .output_points()
        .into_iter()
        .filter(|p| own.contains(&p.name))
        .collect();
    let columns = history_columns(model);
    let mut data = vec![Vec::with_capacity(states.len()); columns.len()];
    for (t, x) in times.iter().zip(states) {
        let mut c = 0;
        data[c].push(*t);
        c += 1;
        for qi in &x[..n] {
            data[c].push(*qi);
            c += 1;
        }
        for p in &pts {
            data[c].push(crate::analysis::harmonic::dot(&p.x_row, &x[..n]));
            data[c + 1].push(crate::analysis::harmonic::dot(&p.y_row, &x[..n]));
            c += 2;
        }
        for vi in &x[n..] {
            data[c].push(*vi);
            c += 1;
        }
    }
    Table { columns, data }
}

/// The state `[q, q']` at time `t` of the analytical steady state of the model's linear
/// time-invariant part (spec section 4; nonlinear forces and time-varying terms dropped).
pub fn linear_steady_state(model: &dyn Model, t: f64) -> Result<Vec<f64>> {
    let lti = model.time_invariant_part();
    let mats = LinearMatrices::of(lti.as_ref());
    let n = model.ndof();
    let mut x = vec![0.0; 2 * n];
    for l in model.harmonic_loads()? {
        let (qc, qs) = mats.solve(l.omega, &l.fc, &l.fs)?;
        let (s, c) = (l.omega * t).sin_cos();
        for i in 0..n {
            x[i] += qc[i] * c + qs[i] * s;
            x[n + i] += l.omega * (-qc[i] * s + qs[i] * c);
        }
    }
    Ok(x)
}

/// Runs the `time_response` analysis on `model` (see the module doc) within the default
/// [`Budget`] ([`time_response_within`]).
pub fn time_response(model: &dyn Model, params: &TimeResponseParams) -> Result<TimeResponse> {
    time_response_within(model, params, &Budget::default())
}

/// Runs the `time_response` analysis on `model` (see the module doc), refusing outputs above
/// `budget` ([`TimeResponseParams::check_budget`]) before the run.
///
/// Errors: [`Error::Invalid`] for bad parameters (naming the field), [`Error::Solver`] when
/// the integration fails (naming the solver and the time reached). Nothing is returned
/// partially.
pub fn time_response_within(
    model: &dyn Model,
    params: &TimeResponseParams,
    budget: &Budget,
) -> Result<TimeResponse> {
    if params.speeds_rpm.is_some() {
        return Err(Error::invalid(
            "speeds_rpm",
            "a list of speeds gives one response per speed: run it with time_response_speeds",
        ));
    }
    params.validate_for("", model)?;
    params.check_budget("", model, budget)?;
    let n = model.ndof();
    let mut notes = Vec::new();
    let x0 = match &params.initial_state {
        InitialState::Rest => vec![0.0; 2 * n],
        InitialState::State { q, qd } => {
            if q.len() != n || qd.len() != n {
                return Err(Error::invalid(
                    "initial_state",
                    format!(
                        "q and qd need {n} entries each ({}), got {} and {}",
                        model.dof_names().join(", "),
                        q.len(),
                        qd.len()
                    ),
                ));
            }
            q.iter().chain(qd).copied().collect()
        }
        InitialState::LinearSteadyState => {
            if !model.is_linear() || !model.is_time_invariant() {
                notes.push(
                    "initial state: the linear time-invariant part's steady state (nonlinear forces and time-varying terms dropped for it)"
                        .to_string(),
                );
            }
            linear_steady_state(model, 0.0)?
        }
    };
    let mut grid = Sampler::uniform(params.output_from, params.t_end, params.output_step);
    let sec = poincare_section(model);
    let mut section = Sampler::poincare(sec.omega, params.output_from, params.t_end);
    if sec.period_s.is_none() {
        notes.push(sec.reference.clone());
    }
    let stats = {
        let mut obs: [&mut dyn Observer; 2] = [&mut grid, &mut section];
        integrate(
            params.solver.as_ref(),
            model,
            0.0,
            &x0,
            params.t_end,
            &mut obs,
        )?
    };
    if stats.warnings.iter().any(|w| w.contains("stiff")) {
        notes.extend(stats.warnings.iter().cloned());
    }
    let history = history_table(model, grid.times(), &grid.states);
    let poincare = history_table(model, section.times(), &section.states);

    // Spectra over [output_from, t_end): drop the end point of a whole window.
    let rows = history.rows();
    let times = &history.data[0];
    let nfft = if rows > 2
        && (times[rows - 1] - params.t_end).abs() < 1e-6 * params.output_step
        && ((params.t_end - params.output_from) / params.output_step)
            .fract()
            .min(1.0 - ((params.t_end - params.output_from) / params.output_step).fract())
            < 1e-6
    {
        rows - 1
    } else {
        rows
    };
    let mut spectrum = Table::default();
    let mut peaks = Vec::new();
    for (name, col) in history.columns.iter().zip(&history.data).skip(1) {
        let sp = amplitude_spectrum(&col[..nfft], params.output_step);
        if spectrum.columns.is_empty() {
            spectrum.columns.push("frequency_hz".into());
            spectrum.data.push(sp.frequency_hz.clone());
        }
        peaks.push(ColumnPeaks {
            column: name.clone(),
            peaks: find_peaks(&sp, &params.peaks),
        });
        spectrum.columns.push(name.clone());
        spectrum.data.push(sp.amplitude);
    }

    // Verdict on the full state, each component scaled by its range over the window.
    let scale: Vec<f64> = (0..2 * n)
        .map(|i| {
            let (lo, hi) = grid
                .states
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x[i]), hi.max(x[i]))
                });
            if hi > lo {
                hi - lo
            } else {
                0.0
            }
        })
        .collect();
    let verdict = sec
        .period_s
        .map(|period| classify_section(&section.states, period, &scale, &params.verdict));
    Ok(TimeResponse {
        history,
        spectrum,
        poincare,
        section: sec,
        peaks,
        verdict,
        stats,
        notes,
    })
}

/// The `time_response` analysis at each speed of `params.speeds_rpm` (the model moved there by
/// [`Model::at_speed`]; the spin sense stays the model's), in parallel, within `budget` for
/// all of them. Responses in the order of the speeds, with each speed in rpm; a failure at
/// one speed is the error, and says at which speed.
pub fn time_response_speeds(
    model: &dyn Model,
    params: &TimeResponseParams,
    budget: &Budget,
) -> Result<Vec<(f64, TimeResponse)>> {
    use rayon::prelude::*;
    params.validate_for("", model)?;
    params.check_budget("", model, budget)?;
    let Some(speeds) = params.speeds("")? else {
        return Err(Error::invalid("speeds_rpm", "no speeds given"));
    };
    let one = TimeResponseParams {
        speeds_rpm: None,
        reduction: None,
        ..params.clone()
    };
    // Each run is within the whole budget checked above.
    let unlimited = Budget {
        max_bytes: u64::MAX,
    };
    speeds
        .par_iter()
        .map(|&rpm| {
            let m = at_rpm(model, rpm);
            time_response_within(m.as_ref(), &one, &unlimited)
                .map(|r| (rpm, r))
                .map_err(|e| match e {
                    Error::Solver { solver, t, message } => Error::Solver {
                        solver,
                        t,
                        message: format!("at {rpm} rpm: {message}"),
                    },
                    Error::Numerical { context, message } => Error::Numerical {
                        context: format!("{context} at {rpm} rpm"),
                        message,
                    },
                    other => other,
                })
        })
        .collect()
}
