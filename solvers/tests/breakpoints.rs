//! The driver stops at a model's breakpoints (`Model::breakpoints`, the sample times and end of
//! a recorded excitation) and restarts there, so every solver keeps its order on a forcing that
//! is only piecewise smooth. The problem: `q'' + q = f(t)` from rest with the piecewise
//! polynomial forcing `f = t^2` for `t <= TAU`, `0` after (a jump at `TAU`, off every step grid):
//! `q = t^2 - 2 + 2 cos t` up to `TAU`, free vibration from there (closed form).

use faer::MatMut;
use whirl_core::solver::{integrate, Observer, Solver, SolverStats};
use whirl_core::{Model, Result};
use whirl_solvers::{Dop853Params, Dopri5Params, NewmarkParams, Rk4Params};

const TAU: f64 = 1.013;
const T_END: f64 = 3.0;

#[derive(Clone, Debug)]
struct Kicked {
    names: Vec<String>,
    /// Whether the model declares its breakpoint (`false`: the driver steps across it).
    declare: bool,
}

impl Kicked {
    fn new(declare: bool) -> Self {
        Kicked {
            names: vec!["q".into()],
            declare,
        }
    }
}

impl Model for Kicked {
    fn dof_names(&self) -> &[String] {
        &self.names
    }
    fn mass(&self, _: f64, mut out: MatMut<'_, f64>) {
        out[(0, 0)] = 1.0;
    }
    fn damping(&self, _: f64, mut out: MatMut<'_, f64>) {
        out[(0, 0)] = 0.0;
    }
    fn stiffness(&self, _: f64, mut out: MatMut<'_, f64>) {
        out[(0, 0)] = 1.0;
    }
    fn forcing(&self, t: f64, out: &mut [f64]) {
        out[0] = if t <= TAU { t * t } else { 0.0 };
    }
    fn nonlinear_jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: MatMut<'_, f64>,
        _: MatMut<'_, f64>,
    ) {
    }
    fn breakpoints(&self, out: &mut Vec<f64>) {
        if self.declare {
            // Twice, and one outside the span: the driver merges and drops them.
            out.extend_from_slice(&[TAU, 7.0, TAU]);
        }
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

fn exact(t: f64) -> (f64, f64) {
    let q = |t: f64| (t * t - 2.0 + 2.0 * t.cos(), 2.0 * t - 2.0 * t.sin());
    if t <= TAU {
        return q(t);
    }
    let (q0, v0) = q(TAU);
    let (s, c) = (t - TAU).sin_cos();
    (q0 * c + v0 * s, -q0 * s + v0 * c)
}

/// The error at `T_END` and the run's statistics.
fn run(solver: &dyn Solver, declare: bool) -> Result<(f64, SolverStats)> {
    struct Last(Vec<f64>);
    impl Observer for Last {
        fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
            self.0.copy_from_slice(x);
        }
    }
    let mut last = Last(vec![0.0; 2]);
    let stats = integrate(
        solver,
        &Kicked::new(declare),
        0.0,
        &[0.0, 0.0],
        T_END,
        &mut [&mut last],
    )?;
    let (q, v) = exact(T_END);
    Ok(((last.0[0] - q).abs().max((last.0[1] - v).abs()), stats))
}

/// The fixed-step solvers keep their order (rk4 4, Newmark 2: the error ratio of h and h/2 is
/// 16 and 4, within 25 %) with the breakpoint. Without it rk4 falls to about first order (ratio
/// below 12) and Newmark, whose trapezoidal rule stays second order across a jump, is over 10 times
/// less accurate (measured: rk4 ratios 15.6 and 2.7; Newmark errors 1.2e-5 and 1.9e-3 at h = 0.01).
#[test]
fn fixed_step_solvers_keep_their_order() {
    for (name, order, h) in [("rk4", 4, 0.02), ("newmark", 2, 0.01)] {
        let solver = |h: f64| -> Box<dyn Solver> {
            match name {
                "rk4" => Box::new(Rk4Params::new(h)),
                _ => Box::new(NewmarkParams::new(h)),
            }
        };
        let errors = |declare: bool| {
            let (e1, _) = run(solver(h).as_ref(), declare).unwrap();
            let (e2, _) = run(solver(h / 2.0).as_ref(), declare).unwrap();
            println!(
                "{name} declare {declare}: errors {e1:e}, {e2:e}, ratio {}",
                e1 / e2
            );
            (e1, e1 / e2)
        };
        let want = 2f64.powi(order);
        let (e_with, with) = errors(true);
        assert!(
            (with / want - 1.0).abs() < 0.25,
            "{name}: ratio {with} with the breakpoint, order {order} wants {want}"
        );
        let (e_without, without) = errors(false);
        if name == "rk4" {
            assert!(
                without < 0.75 * want,
                "{name}: ratio {without} across the jump (the check would not see a lost order)"
            );
        } else {
            assert!(
                e_without > 10.0 * e_with,
                "{name}: error {e_without:e} across the jump, {e_with:e} with the breakpoint"
            );
        }
    }
}

/// dopri5 and dop853 restarted at the jump reach the closed form to within 1e-10 at rtol 1e-10
/// with at most 2 rejected steps (measured: errors 4.8e-12 and 3.3e-12, no rejection); stepping
/// across it costs them rejected steps the restart avoids (27 and 24) and accuracy (1.4e-9 and
/// 3.8e-10).
#[test]
fn adaptive_solvers_stop_at_breakpoints() {
    let solvers: [Box<dyn Solver>; 2] = [
        Box::new(Dopri5Params {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        }),
        Box::new(Dop853Params {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        }),
    ];
    for s in &solvers {
        let (e, with) = run(s.as_ref(), true).unwrap();
        let (e0, without) = run(s.as_ref(), false).unwrap();
        println!(
            "{}: with the breakpoint error {e:e}, {} accepted, {} rejected, {} rhs; without error {e0:e}, {} accepted, {} rejected, {} rhs",
            s.name(),
            with.accepted_steps,
            with.rejected_steps,
            with.rhs_evaluations,
            without.accepted_steps,
            without.rejected_steps,
            without.rhs_evaluations
        );
        assert!(e < 1e-10, "{}: error {e:e}", s.name());
        assert!(with.rejected_steps <= 2, "{}: {with:?}", s.name());
        assert!(
            without.rejected_steps > with.rejected_steps + 2,
            "{}: {without:?}",
            s.name()
        );
    }
}
