//! Time integration: the [`Solver`] plugin trait, one driver loop ([`integrate`]), observers
//! and run statistics. The integrators themselves live in `whirl-solvers`.
//!
//! The split follows argmin/diffsol:
//!
//! - **problem**: a [`Model`] in first-order form `x = [q, q']`, with its workspace
//!   ([`Problem`], set up once per run);
//! - **solver**: a [`Solver`] is plain configuration (registered with `typetag`, so a config
//!   says `solver = { type = "dopri5", rtol = 1e-9, atol = 1e-12 }`); [`Solver::start`] sizes
//!   a [`Stepper`] for one run, whose [`Stepper::step`] takes one step and says what happened
//!   ([`Step`]) or fails with [`Error::Solver`] naming the solver and the time reached;
//! - **observers**: the driver hands every accepted step to each [`Observer`] and samples the
//!   stepper's dense output at the times an observer asks for ([`Observer::next_time`]):
//!   a uniform output grid, Poincare times `t = k 2 pi / Omega` ([`Sampler`]).
//!
//! Every run returns [`SolverStats`] (serde-serializable, for `summary.json`).

pub mod lu;
pub mod problem;
pub mod time_response;

pub use problem::Problem;
pub use time_response::{time_response, InitialState, TimeResponse, TimeResponseParams};

use crate::{Error, Model, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Debug;

/// What one call of [`Stepper::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// The step was accepted; the stepper's time and state advanced. `last` when `t_end` is
    /// reached.
    Accepted { last: bool },
    /// The step was rejected by the error control; time and state are unchanged.
    Rejected,
}

/// Statistics of one run (they go to `summary.json`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolverStats {
    /// The solver's `type` name.
    pub solver: String,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    /// Evaluations of the first-order right-hand side `f(t, x)`, or of the residual for
    /// second-order solvers (each one evaluation of the model's forcing and forces).
    pub rhs_evaluations: u64,
    /// Evaluations of the nonlinear-force Jacobians.
    pub jacobian_evaluations: u64,
    /// Newton iterations (implicit solvers).
    pub newton_iterations: u64,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
    /// Smallest and largest accepted step (s).
    pub h_min_used: f64,
    pub h_max_used: f64,
    /// Non-fatal diagnostics (e.g. dopri5's stiffness detection).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// A time integrator's configuration, registered with `typetag` under its config `type`.
#[typetag::serde(tag = "type")]
pub trait Solver: Send + Sync + Debug {
    /// The config `type` name (`dopri5`), used in errors and statistics.
    fn name(&self) -> &'static str;
    /// Checks the parameters; errors name `field.<param>` (e.g. `solver.rtol`).
    fn validate(&self, field: &str) -> Result<()>;
    /// Sets up a stepper for one run from `(t0, x0)` to `t_end`, sizing all its buffers.
    fn start(
        &self,
        problem: &mut Problem<'_>,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) -> Result<Box<dyn Stepper>>;
    /// One line for listings and summaries.
    fn describe(&self) -> String;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Solver>;
}

impl Clone for Box<dyn Solver> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// One run of a solver: its workspace and state. Built by [`Solver::start`].
pub trait Stepper {
    /// One step towards `t_end` (never past it). Allocates nothing.
    fn step(&mut self, problem: &mut Problem<'_>) -> Result<Step>;
    /// Current time.
    fn time(&self) -> f64;
    /// Current state `x = [q, q']`.
    fn state(&self) -> &[f64];
    /// Start of the last accepted step (its end is [`Stepper::time`]).
    fn previous_time(&self) -> f64;
    /// Readies the dense output of the last accepted step. The driver calls it once per
    /// accepted step, before the first [`Stepper::dense_output`] inside that step, and only
    /// when an observer asks for a time inside it. The default does nothing (the interpolant
    /// comes with the step); `dop853` computes its three extra stages here, as `dop853.f` does
    /// for dense output (`IOUT = 2`), so steps without output inside them cost no evaluations.
    fn prepare_dense_output(&mut self, problem: &mut Problem<'_>) -> Result<()> {
        let _ = problem;
        Ok(())
    }
    /// The dense output at `t` in the last accepted step `[previous_time, time]` into `out`
    /// (after [`Stepper::prepare_dense_output`] for that step).
    fn dense_output(&self, t: f64, out: &mut [f64]);
    /// Adds the stepper's own counters (steps, Newton iterations, warnings) to `stats`.
    fn add_stats(&self, stats: &mut SolverStats);
}

/// Receives the run's progress. All hooks have no-op defaults.
pub trait Observer {
    /// The next time (>= the last one sampled) at which this observer wants the state; the
    /// driver evaluates the dense output there and calls [`Observer::sample`].
    fn next_time(&self) -> Option<f64> {
        None
    }
    /// The state at a requested time.
    fn sample(&mut self, t: f64, x: &[f64]) {
        let _ = (t, x);
    }
    /// Every accepted step `[t_prev, t]` with the state at its end.
    fn accepted(&mut self, t_prev: f64, t: f64, x: &[f64]) {
        let _ = (t_prev, t, x);
    }
}

/// Records the state at a set of ascending times (a uniform output grid, Poincare times).
#[derive(Clone, Debug, Default)]
pub struct Sampler {
    times: Vec<f64>,
    next: usize,
    /// The recorded states, one per sampled time (`times()[..states.len()]`).
    pub states: Vec<Vec<f64>>,
}

impl Sampler {
    /// Samples at the given ascending times.
    pub fn new(times: Vec<f64>) -> Self {
        let cap = times.len();
        Sampler {
            times,
            next: 0,
            states: Vec::with_capacity(cap),
        }
    }
    /// A uniform grid `from, from + step, ...` up to `to` inclusive (within 1e-9 of a step).
    pub fn uniform(from: f64, to: f64, step: f64) -> Self {
        let n = ((to - from) / step + 1e-9).floor() as usize + 1;
        Self::new((0..n).map(|k| from + k as f64 * step).collect())
    }
    /// The requested times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

impl Observer for Sampler {
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }
    fn sample(&mut self, _t: f64, x: &[f64]) {
        self.states.push(x.to_vec());
        self.next += 1;
    }
}

/// Runs `solver` on `model` from `(t0, x0)` to `t_end`, feeding `observers`.
///
/// Errors: [`Error::Invalid`] for a bad span or state length or bad solver parameters
/// (`field` prefix `solver`), [`Error::Solver`] when the integration fails (the stepper's own
/// errors, or a non-finite state), naming the solver and the time reached.
pub fn integrate(
    solver: &dyn Solver,
    model: &dyn Model,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    observers: &mut [&mut dyn Observer],
) -> Result<SolverStats> {
    solver.validate("solver")?;
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(Error::invalid(
            "t_end",
            format!("the integration span must be finite with t_end > t0, got [{t0}, {t_end}]"),
        ));
    }
    let n2 = 2 * model.ndof();
    if x0.len() != n2 {
        return Err(Error::invalid(
            "initial_state",
            format!("needs {n2} entries [q, q'], got {}", x0.len()),
        ));
    }
    crate::error::require_finite("initial_state", x0)?;
    let started = std::time::Instant::now();
    let mut problem = Problem::new(model)?;
    let mut stepper = solver.start(&mut problem, t0, x0, t_end)?;
    let mut buf = vec![0.0; n2];
    let mut stats = SolverStats {
        solver: solver.name().to_string(),
        h_min_used: f64::INFINITY,
        ..Default::default()
    };
    // Samples requested at t0 itself.
    for obs in observers.iter_mut() {
        while let Some(ts) = obs.next_time() {
            if ts > t0 {
                break;
            }
            obs.sample(ts, x0);
        }
    }
    loop {
        match stepper.step(&mut problem)? {
            Step::Rejected => continue,
            Step::Accepted { last } => {
                let (ta, tb) = (stepper.previous_time(), stepper.time());
                let x = stepper.state();
                // sum of v * 0 is NaN exactly when some v is not finite (branch-free; the
                // component is looked up only then).
                let finite = x.iter().fold(0.0, |s, v| s + v * 0.0) == 0.0;
                if let Some(i) = (!finite)
                    .then(|| x.iter().position(|v| !v.is_finite()))
                    .flatten()
                {
                    return Err(Error::Solver {
                        solver: solver.name().into(),
                        t: tb,
                        message: format!("the state became non-finite (component {i}: {})", x[i]),
                    });
                }
                let h = tb - ta;
                if h < stats.h_min_used {
                    stats.h_min_used = h;
                }
                if h > stats.h_max_used {
                    stats.h_max_used = h;
                }
                let slack = 1e-12 * tb.abs().max(1.0);
                // The dense output is readied at most once a step, and only when needed.
                let mut dense_ready = false;
                for obs in observers.iter_mut() {
                    while let Some(ts) = obs.next_time() {
                        if ts > tb + slack || (ts > tb && !last) {
                            break;
                        }
                        if ts >= tb {
                            obs.sample(ts, stepper.state());
                        } else {
                            if !dense_ready {
                                stepper.prepare_dense_output(&mut problem)?;
                                dense_ready = true;
                            }
                            stepper.dense_output(ts.max(ta), &mut buf);
                            obs.sample(ts, &buf);
                        }
                    }
                    obs.accepted(ta, tb, stepper.state());
                }
                if last {
                    break;
                }
            }
        }
    }
    stepper.add_stats(&mut stats);
    stats.rhs_evaluations += problem.rhs_evaluations();
    stats.jacobian_evaluations += problem.jacobian_evaluations();
    if stats.accepted_steps == 0 {
        stats.h_min_used = 0.0;
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(stats)
}

/// The [`Error::Solver`] of solver `solver` at time `t`.
pub fn solver_error(solver: &str, t: f64, message: impl Into<String>) -> Error {
    Error::Solver {
        solver: solver.into(),
        t,
        message: message.into(),
    }
}
