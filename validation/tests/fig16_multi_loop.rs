//! Fig. 16 (spec section 6): cubic K1 = 1e8, K3 = 2e13, zeta = 0.005, 700 rpm; base
//! translation X (X0 = 2e-4 m at 440 rpm) plus base rotation about Y at wb = Omega / 6,
//! th0 = 2 pi / 360 rad. The paper: the left-bearing orbit is multi-loop quasi-periodic and
//! its Poincare map six closed curves.
//!
//! Frequencies: 440 / 700 = 22/35 and 1/6 of the speed, so the motion repeats every
//! lcm(35, 6) = 210 revolutions (18 s); sampled once per revolution, the base rotation is at
//! one of six phases: six families of 35 points. dopri5 (rtol 1e-10, atol 1e-14) from the
//! linear part's steady state to 66 s; window the last 36 s (420 revolutions).
//!
//! What the verdict sees (asserted): on the full state `[q, q']` six closed curves. On the
//! left bearing's (x, y) alone it is reported too (printed, not asserted): in that plane the
//! six families overlap.

use whirl_core::signal::{classify, Verdict};
use whirl_core::solver::{time_response, InitialState, TimeResponseParams};
use whirl_solvers::Dopri5Params;
use whirl_validation::time_domain::fig16;

#[test]
fn fig16_six_closed_curves() {
    let model = fig16().unwrap();
    let r = time_response(
        model.as_ref(),
        &TimeResponseParams {
            t_end: 66.0,
            output_from: 30.0,
            output_step: 2e-4,
            initial_state: InitialState::LinearSteadyState,
            solver: Box::new(Dopri5Params {
                rtol: 1e-10,
                atol: 1e-14,
                ..Default::default()
            }),
            peaks: Default::default(),
            verdict: Default::default(),
        },
    )
    .unwrap();
    println!(
        "{:?}\nfull-state verdict: {}",
        r.stats,
        r.verdict.describe()
    );
    let cols = ["x_left", "y_left"];
    let pts: Vec<Vec<f64>> = (0..r.poincare.rows())
        .map(|k| {
            cols.iter()
                .map(|c| r.poincare.column(c).unwrap()[k])
                .collect()
        })
        .collect();
    let scale: Vec<f64> = cols
        .iter()
        .map(|c| {
            let v = r.history.column(c).unwrap();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        })
        .collect();
    let left = classify(&pts, &scale, &Default::default());
    println!("left bearing (x, y) verdict: {}", left.describe());
    println!("left bearing x peaks: {:?}", r.peaks_of("x_left"));
    assert_eq!(r.poincare.rows(), 421); // t = 30 s and 66 s are both revolution times
    assert_eq!(
        r.verdict,
        Verdict::QuasiPeriodic {
            curves: 6,
            points: 210
        }
    );
    assert!(!matches!(left, Verdict::Periodic { .. }));
}
