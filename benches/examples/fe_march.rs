//! Times DOPRI5 (rtol 1e-9, atol 1e-12) from rest on the 20-element FE rotor on cubic bearings
//! at 2200 rpm (`whirl_validation::fe_cases::cubic_fe_rotor`): the full 84-DOF model over a
//! short span (its step is bounded by the stiffest element mode, so the cost grows linearly
//! with the span) and the 14-DOF Craig-Bampton reduction to steady state; one harmonic-balance
//! point with Hill stability on each.
//! `cargo run --release -p whirl-benches --example fe_march [span_s]`.

use std::time::Instant;
use whirl_core::reduction::{Reduced, ReductionOptions};
use whirl_core::solver::{integrate, Observer};
use whirl_core::Model;

struct Count(usize);
impl Observer for Count {
    fn accepted(&mut self, _t_prev: f64, _t: f64, _x: &[f64]) {
        self.0 += 1;
    }
}

fn march(model: &dyn Model, span: f64) -> (f64, usize) {
    let x0 = vec![0.0; 2 * model.ndof()];
    let mut steps = Count(0);
    let t0 = Instant::now();
    integrate(
        &whirl_benches::fig14_dopri5(),
        model,
        0.0,
        &x0,
        span,
        &mut [&mut steps],
    )
    .expect("time-marching");
    (t0.elapsed().as_secs_f64(), steps.0)
}

fn main() {
    let span: f64 = std::env::args()
        .nth(1)
        .map_or(0.05, |s| s.parse().expect("span in s"));
    let full = whirl_validation::fe_cases::cubic_fe_rotor(2200.0, 20).unwrap();
    let reduced = Reduced::new(
        full.clone(),
        ReductionOptions {
            modes: 8,
            static_correction: true,
        },
        "reduction",
    )
    .unwrap();
    let (tf, nf) = march(full.as_ref(), span);
    println!(
        "full {} DOFs: {span} s in {tf:.3} s ({nf} steps): {:.1} s per simulated second, {:.1} s to the {} s steady state",
        full.ndof(),
        tf / span,
        tf / span * whirl_benches::FE_STEADY_STATE_T,
        whirl_benches::FE_STEADY_STATE_T
    );
    // One harmonic-balance point with Hill stability (H = 3) on both.
    let hb = whirl_solvers::harmonic_balance::HarmonicBalanceParams::new(3);
    for (name, m) in [("full", full.as_ref()), ("reduced", &reduced as &dyn Model)] {
        let t0 = Instant::now();
        let sol = whirl_solvers::harmonic_balance::solve(m, &hb).expect("HB point");
        println!(
            "{name} {} DOFs: HB point with Hill stability in {:.3} s (stable: {:?})",
            m.ndof(),
            t0.elapsed().as_secs_f64(),
            sol.points[0].stable
        );
    }
    let t = whirl_benches::FE_STEADY_STATE_T;
    let (tr, nr) = march(&reduced, t);
    println!(
        "reduced {} DOFs: {t} s in {tr:.3} s ({nr} steps)",
        reduced.ndof()
    );
}
