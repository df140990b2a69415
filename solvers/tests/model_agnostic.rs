//! The analyses on a model without the rotor capability (issue 13, item 5): the reference
//! oscillator of `whirl_solvers::test_models` (`M q'' + C q' + K q = f0 cos(omega t)`, no
//! spin, no output points, DOFs `q0, q1, ...`). Its Poincare section is at the load's period
//! (before: none, "unclassified: 0 Poincare points"), growth is detected without spin, a model
//! without periodic forcing gets no verdict, and nonzero speeds are refused everywhere.

use std::f64::consts::PI;
use whirl_core::analysis::campbell::{campbell, CampbellParams};
use whirl_core::signal::Verdict;
use whirl_core::solver::time_response::{
    history_columns, time_response, time_response_speeds, InitialState, TimeResponseParams,
};
use whirl_core::{Budget, Model, Values};
use whirl_solvers::harmonic_balance::{
    run, solve, ContinuationParameter, ContinuationParams, HarmonicBalanceParams,
};
use whirl_solvers::test_models::Oscillator;
use whirl_solvers::Dopri5Params;

fn params(t_end: f64, output_from: f64, initial_state: InitialState) -> TimeResponseParams {
    TimeResponseParams {
        t_end,
        output_from,
        output_step: 1e-3,
        initial_state,
        solver: Box::new(Dopri5Params {
            rtol: 1e-10,
            atol: 1e-14,
            ..Default::default()
        }),
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    }
}

/// `q'' + c q' + 100 q = cos(3 t)`.
fn forced(c: f64) -> Oscillator {
    let mut o = Oscillator::damped(1.0, c, 100.0);
    o.f0 = vec![1.0];
    o.omega = 3.0;
    o
}

/// Damped and forced at 3 rad/s from its steady state: the section is once per 2 pi / 3 s and
/// the verdict periodic with one point; the columns are the model's DOF names.
#[test]
fn a_forced_oscillator_is_periodic_at_the_load_period() {
    let o = forced(0.4);
    assert!(o.rotor().is_none() && o.output_points().is_empty());
    assert_eq!(history_columns(&o), ["t", "q0", "q0_dot"]);
    let r = time_response(&o, &params(30.0, 0.0, InitialState::LinearSteadyState)).unwrap();
    let period = 2.0 * PI / 3.0;
    assert_eq!(r.section.period_s, Some(period));
    assert!(r.section.reference.contains("load"), "{:?}", r.section);
    assert_eq!(r.poincare.rows(), (30.0 / period) as usize + 1);
    for (k, t) in r.poincare.column("t").unwrap().iter().enumerate() {
        assert!((t - k as f64 * period).abs() < 1e-12);
    }
    assert_eq!(
        r.verdict,
        Some(Verdict::Periodic { points: 1 }),
        "{}",
        r.verdict_text()
    );
    // Peaks of the DOF (not of DOFs named x/y): the load's 3 rad/s.
    let p = r.peaks_of("q0");
    assert!(!p.is_empty());
    assert!((p[0].frequency_hz - 3.0 / (2.0 * PI)).abs() < 5e-3, "{p:?}");
}

/// Negative damping, `c = -0.4`: the free part grows as `exp(0.2 t)`; the verdict is growing
/// at that rate (before: no section at 0 rpm, so "unclassified: 0 Poincare points").
#[test]
fn growth_is_detected_without_spin() {
    let o = forced(-0.4);
    let r = time_response(&o, &params(60.0, 0.0, InitialState::Rest)).unwrap();
    match r.verdict {
        Some(Verdict::Growing { rate_per_s, .. }) => {
            assert!((rate_per_s - 0.2).abs() < 0.01, "{rate_per_s}");
        }
        ref v => panic!("{v:?}: {}", r.verdict_text()),
    }
}

/// Nothing periodic drives it: no section and no verdict, and the reason is said.
#[test]
fn no_periodic_forcing_no_verdict() {
    let o = Oscillator::damped(1.0, 0.4, 100.0);
    let r = time_response(
        &o,
        &params(
            5.0,
            0.0,
            InitialState::State {
                q: vec![1e-3],
                qd: vec![0.0],
            },
        ),
    )
    .unwrap();
    assert_eq!(r.verdict, None);
    assert_eq!(r.poincare.rows(), 0);
    assert!(
        r.section.reference.contains("no periodic forcing"),
        "{:?}",
        r.section
    );
    assert!(
        r.verdict_text().starts_with("none ("),
        "{}",
        r.verdict_text()
    );
    assert!(r.notes.iter().any(|n| n.contains("no periodic forcing")));
}

/// Nonzero speeds need a rotor: time response, Campbell, HB (speed continuation, speeds).
#[test]
fn nonzero_speeds_are_refused_without_a_rotor() {
    let o = forced(0.4);
    let mut p = params(1.0, 0.0, InitialState::Rest);
    p.speeds_rpm = Some(Values::List(vec![0.0, 100.0]));
    let e = time_response_speeds(&o, &p, &Budget::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("speeds_rpm: ") && e.contains("needs a rotor model"),
        "{e}"
    );
    // Zero alone is fine.
    p.speeds_rpm = Some(Values::List(vec![0.0]));
    assert_eq!(
        time_response_speeds(&o, &p, &Budget::default())
            .unwrap()
            .len(),
        1
    );

    let e = campbell(&o, &[10.0], &CampbellParams::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs a rotor model"), "{e}");
    let c = campbell(&o, &[0.0], &CampbellParams::default()).unwrap();
    assert!(!c.has_whirl);

    let mut hb = HarmonicBalanceParams::new(1);
    hb.continuation = Some(ContinuationParams {
        parameter: ContinuationParameter::Speed,
        excitation: 0,
        start: 0.0,
        stop: 100.0,
        step: 10.0,
        min_step: None,
        max_step: None,
        max_points: 100,
        corrector_iterations: 10,
    });
    let e = run(&o, None, &hb).unwrap_err().to_string();
    assert!(
        e.starts_with("continuation.parameter: a continuation in the speed needs a rotor"),
        "{e}"
    );
    if let Some(c) = hb.continuation.as_mut() {
        c.parameter = ContinuationParameter::Named("k".into());
    }
    let e = run(&o, None, &hb).unwrap_err().to_string();
    assert!(e.contains("this model has no named parameters"), "{e}");
    hb.continuation = None;
    hb.speeds_rpm = Some(vec![0.0, 50.0]);
    let e = whirl_solvers::harmonic_balance::run_speeds(&o, None, &hb, &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs a rotor model"), "{e}");
}

/// The HB table reports the harmonics of every DOF (before: the two named x and y, else the
/// first two).
#[test]
fn hb_harmonic_columns_for_every_dof() {
    let n = 3;
    let mut o = Oscillator::new(
        n,
        vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        vec![0.2, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.2],
        vec![
            200.0, -100.0, 0.0, -100.0, 200.0, -100.0, 0.0, -100.0, 100.0,
        ],
    );
    o.f0 = vec![0.0, 0.0, 1.0];
    o.omega = 5.0;
    let sol = solve(&o, &HarmonicBalanceParams::new(2)).unwrap();
    let csv = sol.csv();
    for d in ["q0", "q1", "q2"] {
        for k in 0..=2 {
            assert!(
                csv.header.contains(&format!("{d}_h{k}")),
                "{d}_h{k} in {:?}",
                csv.header
            );
        }
    }
    // The column of q2's first harmonic holds |q2| of the linear response (H = 1 exact).
    let i = csv.header.iter().position(|h| h == "q2_h1").unwrap();
    let v: f64 = csv.rows[0][i].parse().unwrap();
    assert!(
        (v - sol.points[0].dof_amplitude[2]).abs() < 1e-12 * v,
        "{v}"
    );
}
