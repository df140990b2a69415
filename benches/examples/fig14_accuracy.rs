//! The steps at which RK4 and Newmark match DOPRI5's accuracy on the Fig. 14 run (2 s,
//! DOPRI5 at rtol 1e-9, atol 1e-12): each run's max |q - q_ref| over a 1 ms grid, divided by
//! max |q_ref|, against a DOPRI5 reference at rtol 1e-13.
//!
//!     cargo run --release -p whirl-benches --example fig14_accuracy

use whirl_core::solver::{integrate, Sampler, Solver};
use whirl_solvers::{Dopri5Params, NewmarkParams, Rk4Params};

fn history(solver: &dyn Solver, model: &dyn whirl_core::Model) -> (Vec<Vec<f64>>, u64, f64) {
    let mut s = Sampler::uniform(0.0, whirl_benches::FIG14_T_END, 1e-3);
    let stats = integrate(
        solver,
        model,
        0.0,
        &[0.0; 10],
        whirl_benches::FIG14_T_END,
        &mut [&mut s],
    )
    .unwrap();
    (s.states, stats.rhs_evaluations, stats.wall_time_s)
}

fn error(a: &[Vec<f64>], r: &[Vec<f64>]) -> f64 {
    let (mut e, mut m) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(r) {
        for i in 0..5 {
            e = e.max((x[i] - y[i]).abs());
            m = m.max(y[i].abs());
        }
    }
    e / m
}

fn main() {
    let model = whirl_benches::fig14_model();
    let reference = Dopri5Params {
        rtol: 1e-13,
        atol: 1e-18,
        ..Default::default()
    };
    let (r, _, _) = history(&reference, model.as_ref());
    let (d, ev, w) = history(&whirl_benches::fig14_dopri5(), model.as_ref());
    println!(
        "dopri5 rtol 1e-9 atol 1e-12: error {:.3e}, {ev} evaluations, {w:.4} s",
        error(&d, &r)
    );
    for h in [1e-4, 5e-5, 4e-5, 2.5e-5, 2e-5, 1e-5] {
        let (x, ev, w) = history(&Rk4Params::new(h), model.as_ref());
        println!(
            "rk4 h = {h:e}: error {:.3e}, {ev} evaluations, {w:.4} s",
            error(&x, &r)
        );
    }
    for h in [1e-5, 5e-6, 2e-6, 1e-6, 5e-7] {
        let (x, ev, w) = history(&NewmarkParams::new(h), model.as_ref());
        println!(
            "newmark h = {h:e}: error {:.3e}, {ev} evaluations, {w:.4} s",
            error(&x, &r)
        );
    }
}
