//! Harmonic balance on linear time-invariant models equals the framework's steady-state harmonic
//! response (issue 4, "Linear, H = 1": 1e-10 relative).

use whirl_core::analysis::harmonic::steady_state;
use whirl_core::BaseDof;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams};
use whirl_validation::hb_cases::linear_rotor;
use whirl_validation::paper::table1_rotor;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Unbalance only, 1000 rpm, zeta 0.001: H = 1 coefficients (a_1, b_1) = (q_c, q_s).
#[test]
fn h1_equals_linear_harmonic_response() {
    let model = linear_rotor(1000.0, 0.001, &[]).unwrap();
    let hb = solve(model.as_ref(), &HarmonicBalanceParams::new(1)).unwrap();
    let lin = steady_state(model.as_ref()).unwrap();
    assert_eq!(lin.solutions.len(), 1);
    let (qc, qs) = (&lin.solutions[0].qc, &lin.solutions[0].qs);
    let x = &hb.points[0].coefficients;
    let n = 5;
    let scale = max_abs(qc).max(max_abs(qs));
    let err = (0..n)
        .map(|i| (x[n + i] - qc[i]).abs().max((x[2 * n + i] - qs[i]).abs()))
        .fold(0.0, f64::max);
    println!("H=1 vs harmonic response: max error {err:.3e}, scale {scale:.3e}");
    assert!(err <= 1e-10 * scale, "relative error {}", err / scale);
    assert!(max_abs(&x[..n]) <= 1e-10 * scale, "no constant term");
    // A linear model converges in one Newton step from the linear solution (zero steps).
    assert!(hb.points[0].newton_iterations <= 1);
    // A damped linear system is stable.
    assert_eq!(hb.points[0].stable, Some(true));
    assert!(hb.points[0].leading_multiplier.unwrap() < 1.0);
}

/// Unbalance at 1000 rpm with base translation X at Omega/2 (Fig. 6): fundamental 500 rpm, the
/// base load at harmonic 1 and the unbalance at harmonic 2; H = 2 equals the superposed linear
/// solutions to 1e-10.
#[test]
fn two_frequencies_superpose() {
    let exc = vec![whirl_validation::hb_cases::base_rpm(
        BaseDof::TranslationX,
        2e-4,
        500.0,
    )];
    let model = table1_rotor(1000.0, 0.001, &exc).unwrap();
    let hb = solve(model.as_ref(), &HarmonicBalanceParams::new(2)).unwrap();
    assert_eq!(
        hb.sources,
        vec![
            ("excitations[0]".to_string(), 1),
            ("unbalance".to_string(), 2)
        ]
    );
    let lin = steady_state(model.as_ref()).unwrap();
    let n = 5;
    let x = &hb.points[0].coefficients;
    let mut scale = 0.0f64;
    let mut err = 0.0f64;
    for s in &lin.solutions {
        let k = (s.omega / hb.points[0].fundamental).round() as usize;
        assert!(k == 1 || k == 2);
        for i in 0..n {
            scale = scale.max(s.qc[i].abs()).max(s.qs[i].abs());
            err = err
                .max((x[(2 * k - 1) * n + i] - s.qc[i]).abs())
                .max((x[2 * k * n + i] - s.qs[i]).abs());
        }
    }
    println!("H=2 two sources: max error {err:.3e}, scale {scale:.3e}");
    assert!(err <= 1e-10 * scale, "relative error {}", err / scale);
}
