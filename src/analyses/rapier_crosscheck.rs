//! `type = "rapier_crosscheck"`: the same rotor as a full rigid-body simulation in
//! `rapier3d-f64`, compared with the ODE model over one window at a series of time steps
//! (issue 5; `whirl_validation::rapier`).
//!
//! The ODE reference is DOPRI5 with tight tolerances (rtol 1e-10, atol 1e-9 times the largest
//! initial displacement, 1e-14 m for a 10 µm orbit), sampled through dense output at rapier's
//! times `n dt`. Both start at t = 0 from the same state: the analytical steady state of the
//! model's linear time-invariant part (spec section 4). For a linear time-invariant model that
//! is the steady state itself, so the window holds no transient; for cubic bearings (the linear
//! part is k1) or base rotation (time-varying terms) it is a documented starting point and the
//! window holds the transient from identical initial states. The window is the configured one
//! (default 8 revolutions from t = 0).
//!
//! The table's fields are those of [`CrosscheckParams`] plus `name`. Outputs: `<name>.csv`
//! (`dt_s,quantity,kind,ode_m,rapier_m,ode_hz,rapier_hz,relative_difference`, one row per dt
//! and quantity: amplitudes and RMS values in m, tone frequencies in Hz; dt = 0 is rapier
//! extrapolated to dt -> 0), `summary.json` with the extrapolated `max_relative_error`
//! and the observed convergence order, and the plot `<name>` (the relative difference against
//! dt, log-log, with the extrapolated error and the observed order).

use super::{named_params_serde, AnalysisOutput, Context};
use crate::config::Config;
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde_json::Value;
use whirl_core::solver::time_response::linear_steady_state;
use whirl_core::solver::{integrate, Sampler};
use whirl_core::{Error, Model, Result};
use whirl_models::rigid_rotor::NDOF;
use whirl_solvers::Dopri5Params;
use whirl_validation::rapier::{
    crosscheck, ClosureReference, CrosscheckParams, CrosscheckReport, RotorSpec, State, Window,
    ANALYSIS,
};

/// The rigid rotor rebuilt as a rapier3d-f64 rigid-body simulation (springs as the bearing laws,
/// kinematic base) and compared with the ODE model (dopri5, rtol 1e-10) from the same initial state
/// (the steady state of the linear time-invariant part) at a series of time steps; rapier
/// extrapolated to dt -> 0. Writes <name>.csv (dt_s, quantity, kind, ode_m, rapier_m, ode_hz,
/// rapier_hz, relative_difference), max_relative_error and observed_order in summary.json, and
/// the error against dt with the extrapolation. All fields optional. `whirl crosscheck CONFIG` runs only this.
#[derive(Clone, Debug, schemars::JsonSchema)]
#[schemars(deny_unknown_fields, transform = super::named_order::<CrosscheckParams>)]
pub struct RapierCrosscheck {
    /// names the output files and the summary entry
    pub name: String,
    #[schemars(flatten)]
    pub params: CrosscheckParams,
}

named_params_serde!(RapierCrosscheck, CrosscheckParams);

/// Relative tolerance of the DOPRI5 reference.
pub const REFERENCE_RTOL: f64 = 1e-10;

impl RapierCrosscheck {
    /// The defaults, named `name`.
    pub fn with_defaults(name: &str) -> Self {
        RapierCrosscheck {
            name: name.to_string(),
            params: CrosscheckParams::default(),
        }
    }

    /// The cross-check of `model` (built from `config`) against DOPRI5.
    pub fn report(&self, config: &Config, model: &dyn Model) -> Result<CrosscheckReport> {
        let spec = RotorSpec::from_model_config(config.model.as_ref(), &config.excitations)?;
        if model.ndof() != NDOF {
            return Err(Error::not_applicable(
                ANALYSIS,
                format!(
                    "needs the 5-DOF rigid rotor, the model has {} DOFs",
                    model.ndof()
                ),
            ));
        }
        // The LTI part's steady state (for finite base kinematics, the linearised model's).
        let x0 = linear_steady_state(model.time_invariant_part().as_ref(), 0.0)?;
        let mut initial = State {
            q: [0.0; NDOF],
            qd: [0.0; NDOF],
        };
        initial.q.copy_from_slice(&x0[..NDOF]);
        initial.qd.copy_from_slice(&x0[NDOF..]);
        let scale = initial.q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let atol = if scale > 0.0 { 1e-9 * scale } else { 1e-14 };
        let solver = Dopri5Params {
            rtol: REFERENCE_RTOL,
            atol,
            max_steps: 50_000_000,
            ..Default::default()
        };
        let start = if model.is_linear() && model.is_time_invariant() {
            "from the linear steady state (no transient)"
        } else {
            "from the steady state of the model's linear time-invariant part (the window holds the transient from identical initial states)"
        };
        let reference = ClosureReference {
            description: format!("dopri5 rtol {REFERENCE_RTOL:.0e}, atol {atol:.1e}, {start}"),
            initial,
            f: |init: &State, times: &[f64], out: &mut Vec<[f64; NDOF]>| {
                out.clear();
                let Some(&t_end) = times.last() else {
                    return Ok(());
                };
                if t_end <= 0.0 {
                    out.extend(times.iter().map(|_| init.q));
                    return Ok(());
                }
                let x: Vec<f64> = init.q.iter().chain(&init.qd).copied().collect();
                let mut sampler = Sampler::new(times.to_vec());
                integrate(&solver, model, 0.0, &x, t_end, &mut [&mut sampler])?;
                for s in &sampler.states {
                    let mut q = [0.0; NDOF];
                    q.copy_from_slice(&s[..NDOF]);
                    out.push(q);
                }
                Ok(())
            },
        };
        crosscheck(&spec, model, &reference, &self.params)
    }
}

whirl_core::register_plugin!(Analysis, "rapier_crosscheck", RapierCrosscheck);

#[typetag::serde(name = "rapier_crosscheck")]
impl super::Analysis for RapierCrosscheck {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    fn validate(&self, field: &str, _model: &dyn Model) -> Result<()> {
        let p = &self.params;
        if p.dts.len() < 2 {
            return Err(Error::invalid(
                format!("{field}.dts"),
                "give at least two time steps (three for the observed order)",
            ));
        }
        for (i, dt) in p.dts.iter().enumerate() {
            whirl_core::error::require_positive(&format!("{field}.dts[{i}]"), *dt)?;
            if i > 0 && *dt >= p.dts[i - 1] {
                return Err(Error::invalid(
                    format!("{field}.dts[{i}]"),
                    format!(
                        "time steps must decrease (coarse to fine), got {dt} after {}",
                        p.dts[i - 1]
                    ),
                ));
            }
        }
        match p.window {
            Window::Seconds(s) => {
                whirl_core::error::require_positive(&format!("{field}.window.seconds"), s)?
            }
            Window::Revolutions(r) => {
                whirl_core::error::require_positive(&format!("{field}.window.revolutions"), r)?
            }
        }
        whirl_core::error::require_non_negative(
            &format!("{field}.tone_threshold"),
            p.tone_threshold,
        )
    }

    /// The rapier runs and the reference's samples ([`CrosscheckParams::check_budget`]).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let bearings = model.output_points().len().saturating_sub(1);
        self.params
            .check_budget(field, model.speed(), bearings, budget)
    }

    fn validate_in(&self, field: &str, config: &Config, model: &dyn Model) -> Result<()> {
        self.validate(field, model)?;
        let spec = RotorSpec::from_model_config(config.model.as_ref(), &config.excitations)?;
        if spec.has_base_yaw() {
            return Err(Error::not_applicable(
                format!("{field} ({ANALYSIS})"),
                "base yaw (rotation_z): the ODE model drops its tilt and spin couplings (spec section 3), so rapier and the model are not expected to agree",
            ));
        }
        if let (Window::Revolutions(_), 0.0) = (self.params.window, spec.speed) {
            return Err(Error::invalid(
                format!("{field}.window"),
                "the rotor does not spin: give the window in seconds, window = { seconds = .. }",
            ));
        }
        Ok(())
    }

    fn run(&self, _model: &dyn Model, _ctx: &Context) -> Result<AnalysisOutput> {
        Err(Error::not_applicable(
            ANALYSIS,
            "needs the model config to build the rapier world (run it through a config)",
        ))
    }

    fn run_in(&self, config: &Config, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let report = self.report(config, model)?;
        let mut out = AnalysisOutput {
            notes: report.summary.notes.clone(),
            ..Default::default()
        };
        out.file(format!("{}.csv", self.name), report.to_csv().into_bytes());
        if let Value::Object(m) = super::summary_value("", &report.summary)? {
            for (k, v) in m {
                if k != "notes" {
                    out.summary.insert(k, v);
                }
            }
        }
        out.report.extend(
            report
                .table()
                .lines()
                .filter(|l| !l.starts_with("note: "))
                .map(str::to_string),
        );
        if ctx.plots {
            out.plot(&self.name, &figure(&self.name, &report))?;
        }
        Ok(out)
    }
}

/// The convergence of the cross-check: against dt (log-log), the largest relative error of
/// the amplitudes and the largest relative RMS difference of the histories at each dt, the
/// amplitude error of rapier extrapolated to dt -> 0 (Richardson, from the two finest dts:
/// what is left is the difference of the models, not of the step) as a horizontal line, and
/// a guide of the observed order through the finest point.
pub fn figure(name: &str, report: &CrosscheckReport) -> Figure {
    let s = &report.summary;
    let mut p = Panel::new(
        "relative difference rapier vs ODE".to_string(),
        "rapier time step dt (s)",
        "relative difference (-)",
    );
    p.log_x = true;
    p.log_y = true;
    p.legend = Legend::Outside;
    let amp: Vec<(f64, f64)> = s
        .dts
        .iter()
        .zip(&s.max_relative_error_per_dt)
        .map(|(d, e)| (*d, *e))
        .collect();
    let rms: Vec<(f64, f64)> = s
        .dts
        .iter()
        .zip(&s.rms_relative_difference)
        .map(|(d, e)| (*d, *e))
        .collect();
    let mut a = Series::line(
        Some("amplitude error".to_string()),
        amp.clone(),
        plot::color(0),
    );
    a.marker = Marker::Circle;
    p.series.push(a);
    let mut r = Series::line(Some("RMS difference".to_string()), rms, plot::color(1)).dash_index(1);
    r.marker = Marker::Square;
    p.series.push(r);
    let (lo, hi) = (
        s.dts.last().copied().unwrap_or(1e-6),
        s.dts.first().copied().unwrap_or(1e-3),
    );
    if s.max_relative_error > 0.0 {
        p.series.push(
            Series::line(
                Some("dt -> 0 (extrap.)".to_string()),
                vec![
                    (lo / 1.5, s.max_relative_error),
                    (hi * 1.5, s.max_relative_error),
                ],
                plotters::style::RGBColor(40, 40, 40),
            )
            .dash_index(1)
            .width(1),
        );
        p.annotations.push(plot::Annotation::new(
            (lo, s.max_relative_error),
            format!("{:.2e}", s.max_relative_error),
            plotters::style::RGBColor(40, 40, 40),
        ));
    }
    if let (true, Some(&(d0, e0))) = (s.observed_order.is_finite(), amp.last()) {
        if e0 > 0.0 {
            let q = s.observed_order;
            p.series.push(
                Series::line(
                    Some(format!("slope {q:.2}")),
                    vec![(d0, e0), (hi, e0 * (hi / d0).powf(q))],
                    plot::color(2),
                )
                .dash_index(2)
                .width(1),
            );
        }
    }
    for (d, e) in &amp {
        p.annotations.push(plot::Annotation::new(
            (*d, *e),
            format!("{e:.1e}"),
            plot::color(0),
        ));
    }
    Figure {
        title: Some(format!(
            "rapier cross-check \"{name}\": max relative error {:.2e} (extrapolated), order {}",
            s.max_relative_error,
            if s.observed_order.is_finite() {
                format!("{:.2}", s.observed_order)
            } else {
                "n/a (two dts)".to_string()
            }
        )),
        rows: 1,
        cols: 1,
        panel_size: (900, 560),
        panels: vec![p],
    }
}
