//! Speed continuation of the Fig. 14 rotor (cubic bearings, unbalance, zeta 0.005): just above
//! the backward critical speed (the 1x line crosses f1B at 648.6 rpm) the symmetric periodic
//! solution (equal x and y amplitudes) that harmonic balance follows is flagged unstable
//! (`examples/hb_speed_sweep.toml`: 668 and 681 rpm). That is physics, not an artefact of the
//! Hill eigenvalue selection: the element-wise cubic law is not axisymmetric, the symmetric
//! orbit loses stability to a symmetry-broken one, and time integration started on the HB
//! solution (perturbed by 1e-3) leaves it for an elliptical orbit with unequal x and y
//! amplitudes and a 34% larger A_max (measured: HB A_max 2.61e-5 m, multiplier 1.18; marched
//! x/y amplitudes 2.44e-5 / 2.66e-5 m, A_max 3.50e-5 m).

mod hb_common;

use whirl_core::solver::{time_response, InitialState, TimeResponseParams};
use whirl_core::units;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams};
use whirl_validation::hb_cases::fig14_rotor;

#[test]
fn symmetric_branch_is_unstable_above_the_backward_critical_speed() {
    let model = fig14_rotor().unwrap().at_speed(units::rpm_to_rad_s(674.0));
    let s = solve(model.as_ref(), &HarmonicBalanceParams::new(5)).unwrap();
    let p = &s.points[0];
    let (ax, ay) = (p.dof_amplitude[0], p.dof_amplitude[1]);
    assert!(
        ((ax - ay) / ax).abs() < 1e-9,
        "HB branch symmetric: {ax} vs {ay}"
    );
    assert_eq!(p.stable, Some(false));
    let mu = p.leading_multiplier.unwrap();
    assert!(mu > 1.1, "leading multiplier {mu}");

    let (mut q, qd) = hb_common::hb_state(p, 5, 0.0);
    for v in &mut q {
        *v *= 1.001;
    }
    let r = time_response(
        model.as_ref(),
        &TimeResponseParams {
            t_end: 40.0,
            output_from: 34.0,
            output_step: 1e-4,
            initial_state: InitialState::State { q, qd },
            solver: Box::new(hb_common::reference_solver()),
            peaks: Default::default(),
            verdict: Default::default(),
            speeds_rpm: None,
            reduction: None,
        },
    )
    .unwrap();
    let (x, y) = (
        r.history.column("x").unwrap(),
        r.history.column("y").unwrap(),
    );
    let amp = |v: &[f64]| {
        (v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min))
            / 2.0
    };
    let (mx, my) = (amp(x), amp(y));
    let amax = x
        .iter()
        .zip(y)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max);
    println!("HB: amp {ax:.4e}, A_max {:.4e}, multiplier {mu:.4}; marched: x {mx:.4e}, y {my:.4e}, A_max {amax:.4e}", p.orbit_amplitude[0]);
    assert!(
        ((mx - my) / mx).abs() > 0.05,
        "the marched orbit stays symmetric: {mx} vs {my}"
    );
    assert!(
        amax > 1.2 * p.orbit_amplitude[0],
        "A_max {amax} vs HB {}",
        p.orbit_amplitude[0]
    );
}
