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
pub use time_response::{
    time_response, time_response_within, InitialState, TimeResponse, TimeResponseParams,
};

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
    /// The most steps (accepted and rejected) of one run: the config field `max_steps` every
    /// solver has. [`integrate`] stops a run there with an error naming the time reached.
    fn max_steps(&self) -> u64;
    /// The steps a run over `span` seconds takes, when the solver knows it in advance (the
    /// fixed-step solvers: `span / step`), so that [`check_steps`] refuses a run above
    /// [`Solver::max_steps`] before it starts. `None` (the default) for adaptive solvers.
    fn steps_for(&self, span: f64) -> Option<f64> {
        let _ = span;
        None
    }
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

/// The times a [`Sampler`] asks for, generated one at a time (a grid of 1e12 times costs
/// nothing until sampled; the sizes are checked by the analyses' budgets before a run).
#[derive(Clone, Debug)]
enum Times {
    List(Vec<f64>),
    Grid { from: f64, step: f64, count: u64 },
    Poincare(crate::signal::poincare::PoincareTimes),
}

/// Records the state at a set of ascending times (a uniform output grid, Poincare times).
#[derive(Clone, Debug)]
pub struct Sampler {
    source: Times,
    /// Index of the next time to sample.
    next: u64,
    /// The next Poincare time (the iterator's head).
    head: Option<f64>,
    sampled: Vec<f64>,
    /// The recorded states, one per sampled time ([`Sampler::times`]).
    pub states: Vec<Vec<f64>>,
}

impl Default for Sampler {
    fn default() -> Self {
        Sampler::new(Vec::new())
    }
}

/// Storage reserved up front at most (samples); beyond it the vectors grow as they fill.
const RESERVE: u64 = 1 << 16;

impl Sampler {
    fn with(source: Times, expected: u64) -> Self {
        let cap = expected.min(RESERVE) as usize;
        let mut s = Sampler {
            source,
            next: 0,
            head: None,
            sampled: Vec::with_capacity(cap),
            states: Vec::with_capacity(cap),
        };
        if let Times::Poincare(it) = &mut s.source {
            s.head = it.next();
        }
        s
    }
    /// Samples at the given ascending times.
    pub fn new(times: Vec<f64>) -> Self {
        let n = times.len() as u64;
        Self::with(Times::List(times), n)
    }
    /// A uniform grid `from, from + step, ...` up to `to` inclusive (within 1e-9 of a step).
    /// The times are generated as they are sampled; a count beyond 64 bits is cut at
    /// `u64::MAX` (the analyses refuse such grids before they run).
    pub fn uniform(from: f64, to: f64, step: f64) -> Self {
        let n = crate::budget::grid_points(to - from, step);
        let count = if n >= 1.0 && n < u64::MAX as f64 {
            n as u64
        } else if n >= 1.0 {
            u64::MAX
        } else {
            0
        };
        Self::with(Times::Grid { from, step, count }, count)
    }
    /// The Poincare times `k 2 pi / |speed|` in `[from, to]`
    /// ([`crate::signal::poincare_times`]), `speed` the section's circular frequency (rad/s,
    /// [`time_response::poincare_section`]); none when it is 0.
    pub fn poincare(speed: f64, from: f64, to: f64) -> Self {
        let it = crate::signal::poincare_times(speed, from, to);
        let n = it.count_estimate();
        Self::with(
            Times::Poincare(it),
            if n < 1e18 { n as u64 } else { u64::MAX },
        )
    }
    /// The times sampled so far, one per entry of [`Sampler::states`].
    pub fn times(&self) -> &[f64] {
        &self.sampled
    }
}

impl Observer for Sampler {
    fn next_time(&self) -> Option<f64> {
        match &self.source {
            Times::List(v) => usize::try_from(self.next)
                .ok()
                .and_then(|i| v.get(i).copied()),
            Times::Grid { from, step, count } => {
                (self.next < *count).then(|| from + self.next as f64 * step)
            }
            Times::Poincare(_) => self.head,
        }
    }
    fn sample(&mut self, t: f64, x: &[f64]) {
        self.sampled.push(t);
        self.states.push(x.to_vec());
        self.next += 1;
        if let Times::Poincare(it) = &mut self.source {
            self.head = it.next();
        }
    }
}

/// Refuses a run of `solver` over `span` seconds that needs more than its `max_steps`
/// ([`Solver::steps_for`], fixed-step solvers), naming `field.step`:
/// `analyses[0].solver.step: 3.0e12 steps of 1e-12 s over 3 s; the limit is
/// analyses[0].solver.max_steps = 1.0e7`.
pub fn check_steps(solver: &dyn Solver, field: &str, span: f64) -> Result<()> {
    match solver.steps_for(span) {
        Some(n) => crate::budget::check_count(
            &format!("{field}.step"),
            &format!("steps over {span} s"),
            n,
            solver.max_steps(),
            &format!("{field}.max_steps"),
        ),
        None => Ok(()),
    }
}

/// Runs `solver` on `model` from `(t0, x0)` to `t_end`, feeding `observers`.
///
/// Errors: [`Error::Invalid`] for a bad span or state length or bad solver parameters
/// (`field` prefix `solver`; a fixed-step run needing more than `max_steps`, [`check_steps`]),
/// [`Error::Solver`] when the integration fails (the stepper's own errors, a non-finite state,
/// or `max_steps` steps taken before `t_end`, counted here for every solver), naming the
/// solver and the time reached.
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
    check_steps(solver, "solver", t_end - t0)?;
    let max_steps = solver.max_steps();
    let mut steps: u64 = 0;
    let started = std::time::Instant::now();
    let mut problem = Problem::new(model)?;
    let (start, stops) = segments(model, t0, t_end);
    let mut segment = 0;
    let mut stepper = solver.start(&mut problem, start, x0, stops[0])?;
    let mut buf = vec![0.0; n2];
    let mut restart = vec![0.0; n2];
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
        if steps >= max_steps {
            return Err(Error::Solver {
                solver: solver.name().into(),
                t: stepper.time(),
                message: format!(
                    "reached max_steps = {max_steps} steps (accepted and rejected) before t_end = {t_end} s; raise solver.max_steps or the step"
                ),
            });
        }
        steps += 1;
        if steps % crate::cancel::CHECK_EVERY_STEPS == 0 && crate::cancel::requested() {
            return Err(solver_error(
                solver.name(),
                stepper.time(),
                crate::cancel::MESSAGE,
            ));
        }
        match stepper.step(&mut problem)? {
            Step::Rejected => continue,
            Step::Accepted { last: segment_done } => {
                // The end of a segment before the last is a breakpoint, not the end of the run.
                let last = segment_done && segment + 1 == stops.len();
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
                if segment_done {
                    // Restart one ulp after the breakpoint from the state reached there: the
                    // new stepper sees the forcing on the far side of it (an excitation is
                    // left-continuous at its breakpoints, `Excitation::breakpoints`).
                    stepper.add_stats(&mut stats);
                    restart.copy_from_slice(stepper.state());
                    segment += 1;
                    stepper = solver.start(&mut problem, next_up(tb), &restart, stops[segment])?;
                }
            }
        }
    }
    stepper.add_stats(&mut stats);
    if stops.len() > 1 {
        // One stepper per segment: keep each distinct warning once.
        let mut seen = std::collections::HashSet::new();
        stats.warnings.retain(|w| seen.insert(w.clone()));
    }
    stats.rhs_evaluations += problem.rhs_evaluations();
    stats.jacobian_evaluations += problem.jacobian_evaluations();
    if stats.accepted_steps == 0 {
        stats.h_min_used = 0.0;
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(stats)
}

/// The segments a run from `t0` to `t_end` is integrated in: the start of the first and the
/// ends of all. The ends are the model's breakpoints inside `(t0, t_end)`
/// ([`Model::breakpoints`]: the sample times of a recorded excitation, its end), ascending, then
/// `t_end`; breakpoints closer than `1e-9` of the span to each other or to the ends are merged, so
/// no segment is degenerate. Each segment after a breakpoint starts one ulp after it, and so
/// does the first when a breakpoint is at `t0`: an excitation's value at a breakpoint is its
/// limit from the left (`Excitation::breakpoints`), so a step ending there and a step starting
/// just after it each see their own side of a jump. Without breakpoints the run is one segment
/// from `t0`, as before there were any.
///
/// Why: a method of order p keeps its order over a step only if the solution is smooth to order
/// p + 1 inside it (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., section II.6,
/// discontinuities: stop at them and restart). A cubic-spline forcing has a jump in its third
/// derivative at every sample, a record's end possibly a jump in the forcing itself; an adaptive
/// step across one is rejected repeatedly or accepted with the low-order error, and a fixed step
/// loses its order there. Stopping at each and starting again costs one stepper set-up (and, for
/// dopri5/dop853, the initial-step heuristic) per segment.
fn segments(model: &dyn Model, t0: f64, t_end: f64) -> (f64, Vec<f64>) {
    let mut b = Vec::new();
    model.breakpoints(&mut b);
    if b.is_empty() {
        return (t0, vec![t_end]);
    }
    let tol = 1e-9 * (t_end - t0);
    let start = if b.iter().any(|t| (t - t0).abs() <= tol) {
        next_up(t0)
    } else {
        t0
    };
    b.retain(|t| t.is_finite() && *t > t0 + tol && *t < t_end - tol);
    b.sort_by(f64::total_cmp);
    let mut ends: Vec<f64> = Vec::with_capacity(b.len() + 1);
    for t in b {
        if ends.last().is_none_or(|l| t > l + tol) {
            ends.push(t);
        }
    }
    ends.push(t_end);
    (start, ends)
}

/// The next representable `f64` above `x` (finite `x`; `f64::next_up`, stable only from Rust
/// 1.86).
fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

/// The [`Error::Solver`] of solver `solver` at time `t`.
pub fn solver_error(solver: &str, t: f64, message: impl Into<String>) -> Error {
    Error::Solver {
        solver: solver.into(),
        t,
        message: message.into(),
    }
}
