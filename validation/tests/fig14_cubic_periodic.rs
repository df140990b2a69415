//! Fig. 14 (spec section 6): cubic bearings K1 = 1e8 N/m, K3 = 1e16 N/m^3, zeta = 0.005,
//! unbalance at 1000 rpm. Periodic: the Poincare map is one point; FFT peaks at fs = 16.665 Hz
//! and 3 fs = 49.996 Hz (the paper's readings; exactly 50/3 and 50 Hz here). The three
//! integrators agree on the steady-state amplitude to 1e-5.
//!
//! Settling run: dopri5 (rtol 1e-10, atol 1e-14) from the linear part's steady state to
//! t = 24 s = 400 revolutions; the recorded window is the last 4.8 s (80 revolutions, a whole
//! number of periods: every harmonic of fs on an FFT bin). Cross-solver: each solver restarts
//! from the state at t = 24 s (the unbalance phase is the same at t = 0) and runs 0.6 s
//! (10 revolutions); amplitude = max over samples (every 1e-5 s, dense output) of the disk
//! radius sqrt(x^2 + y^2).

use whirl_core::signal::Verdict;
use whirl_core::solver::{time_response, InitialState, Solver, TimeResponse, TimeResponseParams};
use whirl_solvers::{Dop853Params, Dopri5Params, NewmarkParams, Rk4Params};
use whirl_validation::time_domain::{fig14, reference_dopri5};

fn dopri5() -> Box<dyn Solver> {
    reference_dopri5()
}

fn settle() -> TimeResponse {
    let model = fig14().unwrap();
    time_response(
        model.as_ref(),
        &TimeResponseParams {
            t_end: 24.0,
            output_from: 19.2,
            output_step: 1e-4,
            initial_state: InitialState::LinearSteadyState,
            solver: dopri5(),
            peaks: Default::default(),
            verdict: Default::default(),
            speeds_rpm: None,
            reduction: None,
        },
    )
    .unwrap()
}

fn amplitude(r: &TimeResponse) -> f64 {
    let (x, y) = (
        r.history.column("x").unwrap(),
        r.history.column("y").unwrap(),
    );
    x.iter()
        .zip(y)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max)
}

#[test]
fn fig14_periodic_with_fs_and_3fs_and_solvers_agree() {
    let r = settle();
    println!("settling run: {:?}\nverdict: {}", r.stats, r.verdict_text());
    assert_eq!(r.verdict, Some(Verdict::Periodic { points: 1 }));
    let peaks = r.peaks_of("x");
    println!("x peaks: {peaks:?}");
    let fs = 1000.0 / 60.0;
    assert!((peaks[0].frequency_hz - fs).abs() < 0.02, "{peaks:?}");
    assert!((peaks[1].frequency_hz - 3.0 * fs).abs() < 0.02, "{peaks:?}");
    assert!((peaks[0].frequency_hz - 16.665).abs() < 0.02);
    assert!((peaks[1].frequency_hz - 49.996).abs() < 0.02);

    // Restart every solver from the settled state.
    let n = r.history.rows() - 1;
    let q: Vec<f64> = ["x", "y", "z", "theta_x", "theta_y"]
        .iter()
        .map(|c| r.history.column(c).unwrap()[n])
        .collect();
    let qd: Vec<f64> = ["x_dot", "y_dot", "z_dot", "theta_x_dot", "theta_y_dot"]
        .iter()
        .map(|c| r.history.column(c).unwrap()[n])
        .collect();
    assert!((r.history.column("t").unwrap()[n] - 24.0).abs() < 1e-12);
    let model = fig14().unwrap();
    let mut amps = Vec::new();
    let solvers: Vec<(Box<dyn Solver>, &str)> = vec![
        (dopri5(), "dopri5 rtol 1e-10"),
        (Box::new(Rk4Params::new(2e-5)), "rk4 h = 2e-5 s"),
        (Box::new(NewmarkParams::new(1e-5)), "newmark h = 1e-5 s"),
    ];
    for (solver, label) in solvers {
        let rr = time_response(
            model.as_ref(),
            &TimeResponseParams {
                t_end: 0.6,
                output_from: 0.0,
                output_step: 1e-5,
                initial_state: InitialState::State {
                    q: q.clone(),
                    qd: qd.clone(),
                },
                solver,
                peaks: Default::default(),
                verdict: Default::default(),
                speeds_rpm: None,
                reduction: None,
            },
        )
        .unwrap();
        let a = amplitude(&rr);
        println!(
            "{label}: amplitude {a:.10e} m, {} steps, {} rhs, {} jacobians, {} newton iterations",
            rr.stats.accepted_steps,
            rr.stats.rhs_evaluations,
            rr.stats.jacobian_evaluations,
            rr.stats.newton_iterations
        );
        amps.push((label, a));
    }
    let a0 = amps[0].1;
    for (label, a) in &amps {
        let rel = (a - a0).abs() / a0;
        println!("{label}: relative difference to dopri5 {rel:.2e}");
        assert!(rel < 1e-5, "{label}: {rel}");
    }
    // The settled amplitude is the one of the settling run's window.
    assert!((amplitude(&r) - a0).abs() / a0 < 1e-3);
}

/// The rhs-evaluation count of Hairer's dopri5.f (through scipy's `integrate.ode('dopri5')`)
/// on this case: from rest, 2 s, rtol 1e-9, atol 1e-12. Recorded by
/// `/work/venv/bin/python benches/scipy/fig14.py > validation/data/fig14_scipy_dopri5.json`
/// (scipy 1.17.1, numpy; same right-hand side written in Python).
const HAIRER_RHS_EVALUATIONS: u64 = 44336;

/// whirl's dopri5 takes Hairer's step sequence: evaluations within 2% of dopri5.f on the
/// same problem and tolerances, and the same final state.
#[test]
fn fig14_dopri5_evaluations_match_hairer() {
    let model = fig14().unwrap();
    let solver = Dopri5Params {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    struct Last(Vec<f64>);
    impl whirl_core::solver::Observer for Last {
        fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
            self.0.copy_from_slice(x);
        }
    }
    let mut last = Last(vec![0.0; 10]);
    let stats = whirl_core::solver::integrate(
        &solver,
        model.as_ref(),
        0.0,
        &[0.0; 10],
        2.0,
        &mut [&mut last],
    )
    .unwrap();
    let rel = (stats.rhs_evaluations as f64 - HAIRER_RHS_EVALUATIONS as f64).abs()
        / HAIRER_RHS_EVALUATIONS as f64;
    println!(
        "whirl dopri5: {} rhs evaluations ({} accepted, {} rejected steps, {:.4} s wall); dopri5.f: {HAIRER_RHS_EVALUATIONS}; difference {:.3}%",
        stats.rhs_evaluations,
        stats.accepted_steps,
        stats.rejected_steps,
        stats.wall_time_s,
        100.0 * rel
    );
    assert!(rel < 0.02, "{rel}");
    let recorded: serde_json::Value =
        serde_json::from_str(include_str!("../data/fig14_scipy_dopri5.json")).unwrap();
    assert_eq!(
        recorded["rhs_evaluations"].as_u64(),
        Some(HAIRER_RHS_EVALUATIONS)
    );
    let xf: Vec<f64> = recorded["x_final"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (i, (a, b)) in last.0.iter().zip(&xf).enumerate() {
        let scale = if i < 5 { 6e-5 } else { 6e-5 * 104.7 };
        assert!(
            (a - b).abs() < 1e-5 * scale,
            "component {i}: whirl {a:e}, dopri5.f {b:e}"
        );
    }
}

/// The counters of Hairer's dop853.f on this case (IWORK(17..20) through scipy 1.14.1's
/// `integrate.ode('dop853')`, the Fortran code, with dop853.f's FAC1 = 0.333, FAC2 = 6): from
/// rest, 2 s, rtol 1e-9, atol 1e-12, no dense output (scipy's ode never asks for it). Recorded
/// by `benches/scipy/fig14_dop853.py` in `validation/data/fig14_scipy_dop853.json`.
const HAIRER_DOP853_RHS_EVALUATIONS: u64 = 15421;
const HAIRER_DOP853_ACCEPTED: u64 = 1141;
const HAIRER_DOP853_REJECTED: u64 = 157;

/// The final state of a Fig. 14 run (2 s from rest) with `solver` and `observers`, and its
/// statistics.
fn fig14_final(
    solver: &dyn Solver,
    extra: Option<&mut dyn whirl_core::solver::Observer>,
) -> (Vec<f64>, whirl_core::solver::SolverStats) {
    struct Last(Vec<f64>);
    impl whirl_core::solver::Observer for Last {
        fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
            self.0.copy_from_slice(x);
        }
    }
    let model = fig14().unwrap();
    let mut last = Last(vec![0.0; 10]);
    let stats = match extra {
        None => whirl_core::solver::integrate(
            solver,
            model.as_ref(),
            0.0,
            &[0.0; 10],
            2.0,
            &mut [&mut last],
        ),
        Some(o) => whirl_core::solver::integrate(
            solver,
            model.as_ref(),
            0.0,
            &[0.0; 10],
            2.0,
            &mut [&mut last, o],
        ),
    }
    .unwrap();
    (last.0, stats)
}

/// whirl's dop853 takes the step sequence of Hairer's dop853.f: evaluations within 2 % of
/// dop853.f's (identical here), the same accepted and rejected steps, the same final state;
/// with dense output at every step, 3 more evaluations per accepted step, as dop853.f with
/// IOUT = 2 counts them. The final state also agrees with whirl's dopri5 run.
#[test]
fn fig14_dop853_evaluations_match_hairer() {
    let recorded: serde_json::Value =
        serde_json::from_str(include_str!("../data/fig14_scipy_dop853.json")).unwrap();
    assert_eq!(
        recorded["rhs_evaluations"].as_u64(),
        Some(HAIRER_DOP853_RHS_EVALUATIONS)
    );
    assert_eq!(
        recorded["accepted_steps"].as_u64(),
        Some(HAIRER_DOP853_ACCEPTED)
    );
    assert_eq!(
        recorded["rejected_steps"].as_u64(),
        Some(HAIRER_DOP853_REJECTED)
    );
    assert_eq!(
        recorded["backend"].as_str(),
        Some("Fortran dop853.f (f2py)")
    );
    let solver = Dop853Params {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    let (x, stats) = fig14_final(&solver, None);
    let rel = (stats.rhs_evaluations as f64 - HAIRER_DOP853_RHS_EVALUATIONS as f64).abs()
        / HAIRER_DOP853_RHS_EVALUATIONS as f64;
    println!(
        "whirl dop853: {} rhs evaluations ({} accepted, {} rejected steps, {:.4} s wall); dop853.f: {HAIRER_DOP853_RHS_EVALUATIONS} ({HAIRER_DOP853_ACCEPTED}, {HAIRER_DOP853_REJECTED}); difference {:.3}%",
        stats.rhs_evaluations,
        stats.accepted_steps,
        stats.rejected_steps,
        stats.wall_time_s,
        100.0 * rel
    );
    assert!(rel < 0.02, "{rel}");
    assert!(
        stats.accepted_steps.abs_diff(HAIRER_DOP853_ACCEPTED) <= HAIRER_DOP853_ACCEPTED / 50,
        "{stats:?}"
    );
    // 2 to start, 11 per step, 1 more per accepted step.
    assert_eq!(
        stats.rhs_evaluations,
        2 + 11 * (stats.accepted_steps + stats.rejected_steps) + stats.accepted_steps
    );
    let xf: Vec<f64> = recorded["x_final"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // Scales: displacements ~6e-5 m, velocities 1000 rpm = 104.7 rad/s times that.
    let scale = |i: usize| if i < 5 { 6e-5 } else { 6e-5 * 104.7 };
    let worst = |a: &[f64], b: &[f64]| {
        (0..10)
            .map(|i| (a[i] - b[i]).abs() / scale(i))
            .fold(0.0, f64::max)
    };
    let d_hairer = worst(&x, &xf);
    let (x5, _) = fig14_final(
        &Dopri5Params {
            rtol: 1e-9,
            atol: 1e-12,
            ..Default::default()
        },
        None,
    );
    let d_dopri5 = worst(&x, &x5);
    println!(
        "final state, largest difference relative to the scales: {d_hairer:.2e} to dop853.f, {d_dopri5:.2e} to whirl dopri5"
    );
    assert!(d_hairer < 1e-10, "{d_hairer}");
    assert!(d_dopri5 < 1e-7, "{d_dopri5}");

    // Dense output inside every step (a grid much finer than the steps): the same steps and 3
    // more evaluations per accepted one, dop853.f's count with dense output.
    let mut grid = whirl_core::solver::Sampler::uniform(0.0, 2.0, 1e-5);
    let (xd, dense) = fig14_final(&solver, Some(&mut grid));
    let with_dense = recorded["rhs_evaluations_with_dense_output"]
        .as_u64()
        .unwrap();
    println!(
        "with dense output at every step: {} rhs evaluations ({} accepted); dop853.f with IOUT = 2: {with_dense}",
        dense.rhs_evaluations, dense.accepted_steps
    );
    assert_eq!(grid.states.len(), grid.times().len());
    assert_eq!(dense.accepted_steps, stats.accepted_steps);
    assert_eq!(
        dense.rhs_evaluations,
        stats.rhs_evaluations + 3 * stats.accepted_steps
    );
    assert!((dense.rhs_evaluations as f64 - with_dense as f64).abs() / (with_dense as f64) < 0.02);
    assert_eq!(xd, x);
}
