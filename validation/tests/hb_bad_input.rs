//! Bad input to harmonic balance: each gives a clear error naming the problem (issue 4).

use whirl_core::BaseDof;
use whirl_solvers::harmonic_balance::{
    run, solve, ContinuationParameter, ContinuationParams, HarmonicBalanceParams,
};
use whirl_validation::hb_cases::{base_hz, fig14_rotor, fold_config, linear_rotor};

fn err(r: whirl_core::Result<whirl_solvers::harmonic_balance::HbSolution>) -> String {
    r.err().expect("an error").to_string()
}

/// Unbalance at 1000 rpm (16.667 Hz) with a base excitation at 7.77 Hz: ratio 0.4662, not p/q
/// with q <= 16; the message names both sources.
#[test]
fn incommensurate_excitations_rejected_naming_them() {
    let m = linear_rotor(1000.0, 0.001, &[base_hz(BaseDof::TranslationX, 2e-4, 7.77)]).unwrap();
    let e = err(solve(m.as_ref(), &HarmonicBalanceParams::new(5)));
    println!("{e}");
    assert!(e.contains("incommensurate"), "{e}");
    assert!(
        e.contains("unbalance") && e.contains("excitations[0]"),
        "{e}"
    );
    assert!(e.contains("7.77"), "{e}");
}

#[test]
fn zero_harmonics() {
    let m = linear_rotor(1000.0, 0.001, &[]).unwrap();
    let e = err(solve(m.as_ref(), &HarmonicBalanceParams::new(0)));
    assert!(e.starts_with("harmonics: must be >= 1"), "{e}");
}

/// Fewer samples than 2H + 1 cannot resolve the harmonics; fewer than 4H + 1 alias a cubic force.
#[test]
fn too_few_samples() {
    let m = linear_rotor(1000.0, 0.001, &[]).unwrap();
    let p = HarmonicBalanceParams {
        samples: Some(6),
        ..HarmonicBalanceParams::new(3)
    };
    let e = err(solve(m.as_ref(), &p));
    assert!(
        e.starts_with("samples: 6 samples cannot resolve H = 3"),
        "{e}"
    );
    let p = HarmonicBalanceParams {
        samples: Some(9),
        ..HarmonicBalanceParams::new(3)
    };
    let e = err(solve(fig14_rotor().unwrap().as_ref(), &p));
    assert!(
        e.starts_with("samples: 9 samples alias") && e.contains("at least 13"),
        "{e}"
    );
}

/// H below the harmonic an excitation sits at.
#[test]
fn harmonics_below_an_excitation() {
    let m = whirl_validation::hb_cases::fig10_rotor(true).unwrap();
    let e = err(solve(m.as_ref(), &HarmonicBalanceParams::new(2)));
    assert!(
        e.starts_with("harmonics: H = 2 is below the harmonic 3") && e.contains("unbalance"),
        "{e}"
    );
}

/// Newton stopped after one iteration on the strongly nonlinear Fig. 14 case: the error reports
/// the iterations and the residual.
#[test]
fn newton_divergence_reported() {
    let p = HarmonicBalanceParams {
        newton_iterations: 1,
        ..HarmonicBalanceParams::new(5)
    };
    let e = err(solve(fig14_rotor().unwrap().as_ref(), &p));
    println!("{e}");
    assert!(e.contains("Newton did not converge in 1 iterations"), "{e}");
    assert!(e.contains("relative residual"), "{e}");
}

/// A continuation whose corrector may not iterate enough and may not reduce its step is stuck:
/// the error says where.
#[test]
fn continuation_stuck() {
    let (config, exc) = fold_config();
    let model = whirl_core::ModelConfig::build(&config, &exc).unwrap();
    let p = HarmonicBalanceParams {
        continuation: Some(ContinuationParams {
            parameter: ContinuationParameter::ExcitationFrequency,
            excitation: 0,
            start: 25.0,
            stop: 40.0,
            step: 2.0,
            min_step: Some(2.0),
            max_step: Some(2.0),
            max_points: 100,
            corrector_iterations: 1,
        }),
        ..HarmonicBalanceParams::new(5)
    };
    let e = err(run(model.as_ref(), Some(&config), &p));
    println!("{e}");
    assert!(e.contains("stuck at excitations[0] frequency = "), "{e}");
    assert!(e.contains("min_step 2"), "{e}");
}

/// Field validation names the field.
#[test]
fn continuation_fields_validated() {
    let m = linear_rotor(1000.0, 0.001, &[]).unwrap();
    let mut c = ContinuationParams {
        parameter: ContinuationParameter::Speed,
        excitation: 0,
        start: 500.0,
        stop: 500.0,
        step: 10.0,
        min_step: None,
        max_step: None,
        max_points: 100,
        corrector_iterations: 10,
    };
    let p = |c: &ContinuationParams| HarmonicBalanceParams {
        continuation: Some(c.clone()),
        ..HarmonicBalanceParams::new(1)
    };
    assert!(err(run(m.as_ref(), None, &p(&c))).starts_with("continuation.stop"));
    c.stop = 900.0;
    c.step = -1.0;
    assert!(err(run(m.as_ref(), None, &p(&c))).starts_with("continuation.step"));
    c.step = 10.0;
    c.parameter = ContinuationParameter::ExcitationFrequency;
    let e = err(run(m.as_ref(), None, &p(&c)));
    assert!(
        e.starts_with("continuation.excitation: index 0 is out of range"),
        "{e}"
    );
}
