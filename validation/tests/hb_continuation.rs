//! The continuation's bookkeeping: the fundamental recorded at each point is the one at its
//! parameter, the corrector's tolerance follows the point (a speed continuation over three
//! decades of unbalance force), and the last point is on `stop`, never past it.

use whirl_core::{units, ModelConfig};
use whirl_solvers::harmonic_balance::{
    run, ContinuationParameter, ContinuationParams, HarmonicBalanceParams, HbSolution,
};
use whirl_validation::hb_cases::{fold_config, fold_params, linear_rotor};

fn fold_curve(params: &HarmonicBalanceParams) -> HbSolution {
    let (config, exc) = fold_config();
    let model = config.build(&exc).unwrap();
    run(model.as_ref(), Some(&config), params).unwrap()
}

/// In a continuation in the base frequency (the only source) the fundamental is the
/// parameter, at every point: also at the points whose prediction already converged (corrector
/// iteration 0, frequent at `newton_tolerance = 1e-6`), which recorded the fundamental at
/// lambda + h, the end of the forward difference for `R_lambda` (1e-8 relative off; checked
/// before the fix).
#[test]
fn the_fundamental_is_the_points_own() {
    let s = fold_curve(&HarmonicBalanceParams {
        newton_tolerance: 1e-6,
        ..fold_params(false)
    });
    let at_zero = s.points[1..]
        .iter()
        .filter(|p| p.newton_iterations == 0)
        .count();
    println!(
        "{} points, {at_zero} converged at corrector iteration 0",
        s.points.len()
    );
    assert!(at_zero > 0, "the case exercises iteration-0 convergence");
    for (i, p) in s.points.iter().enumerate() {
        assert!(
            (p.fundamental - p.parameter).abs() <= 1e-15 * p.parameter,
            "point {i} ({} Hz, {} iterations): fundamental {} Hz",
            units::rad_s_to_hz(p.parameter),
            p.newton_iterations,
            units::rad_s_to_hz(p.fundamental)
        );
    }
    for f in &s.folds {
        assert!((f.point.fundamental - f.point.parameter).abs() <= 1e-15 * f.point.parameter);
    }
}

/// A speed continuation of the unbalanced Table 1 rotor from 1 rpm to 1300 rpm: the unbalance
/// force grows 1.7e6-fold, so a tolerance fixed by ||P F|| at the start asks at 1300 rpm for a
/// residual 6e-17 of the force there, below round-off (before the fix: "stuck at speed = ..."
/// as every step down to min_step failed). With the tolerance relative to the current point the
/// curve completes, ends on 1300 rpm, and the response at every point is the linear unbalance
/// response `A(w)^-1 P F` that the same model's single-point solve gives there to 1e-9.
#[test]
fn a_speed_continuation_from_1_rpm_keeps_a_relative_tolerance() {
    let model = linear_rotor(1.0, 0.05, &[]).unwrap();
    let params = HarmonicBalanceParams {
        stability: false,
        continuation: Some(ContinuationParams {
            parameter: ContinuationParameter::Speed,
            excitation: 0,
            start: 1.0,
            stop: 1300.0,
            step: 10.0,
            min_step: None,
            max_step: Some(50.0),
            max_points: 2000,
            corrector_iterations: 10,
        }),
        ..HarmonicBalanceParams::new(1)
    };
    let s = run(model.as_ref(), None, &params).unwrap();
    assert!(s.complete);
    let last = s.points.last().unwrap();
    assert_eq!(units::rad_s_to_rpm(last.parameter), 1300.0);
    for p in s.points.iter().step_by(7).chain([last]) {
        let m = model.at_speed(p.parameter);
        let single = whirl_solvers::harmonic_balance::solve(
            m.as_ref(),
            &HarmonicBalanceParams {
                stability: false,
                ..HarmonicBalanceParams::new(1)
            },
        )
        .unwrap();
        let q = &single.points[0].coefficients;
        let scale = q.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let diff = q
            .iter()
            .zip(&p.coefficients)
            .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
        assert!(
            diff <= 1e-9 * scale,
            "{} rpm: {diff:e} of {scale:e}",
            units::rad_s_to_rpm(p.parameter)
        );
    }
}

/// The last point is on `stop`, never past it: with `newton_iterations = 1` the solve at stop
/// from the interpolation of a long step's ends does not converge (the corrector has its own
/// `corrector_iterations`), and the step past stop was then accepted as the last point, past
/// stop, with the curve marked complete (checked before the fix: 29.07 Hz for stop = 29 Hz).
/// Now a shorter step is taken and the curve ends on 29 Hz exactly.
#[test]
fn the_last_point_is_on_stop() {
    let mut params = fold_params(false);
    params.newton_iterations = 1;
    if let Some(c) = params.continuation.as_mut() {
        c.start = 10.0;
        c.stop = 29.0;
        c.step = 0.5;
        c.max_step = Some(2.0);
    }
    let s = fold_curve(&params);
    let stop = units::hz_to_rad_s(29.0);
    for p in &s.points {
        assert!(
            p.parameter <= stop,
            "{} Hz",
            units::rad_s_to_hz(p.parameter)
        );
    }
    assert!(s.complete);
    assert_eq!(s.points.last().unwrap().parameter, stop);
}
