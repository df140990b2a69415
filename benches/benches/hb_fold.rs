//! The fold curve of `validation/tests/hb_fold.rs` by harmonic-balance continuation (H = 5,
//! 25 -> 40 Hz, with and without Hill stability), and one Fig. 14 point (H = 11).
//!
//! TODO: add the comparison, time-marching the same frequencies to steady state with
//! whirl_solvers::Dopri5, once the time-domain solvers are merged.

use criterion::{criterion_group, criterion_main, Criterion};
use whirl_core::ModelConfig;
use whirl_solvers::harmonic_balance::{
    run, solve, ContinuationParameter, ContinuationParams, HarmonicBalanceParams,
};
use whirl_validation::hb_cases::{fig14_rotor, fold_config};

fn fold_params(stability: bool) -> HarmonicBalanceParams {
    HarmonicBalanceParams {
        stability,
        continuation: Some(ContinuationParams {
            parameter: ContinuationParameter::ExcitationFrequency,
            excitation: 0,
            start: 25.0,
            stop: 40.0,
            step: 0.1,
            min_step: None,
            max_step: Some(0.5),
            max_points: 2000,
            corrector_iterations: 10,
        }),
        ..HarmonicBalanceParams::new(5)
    }
}

fn bench(c: &mut Criterion) {
    let (config, exc) = fold_config();
    let model = config.build(&exc).unwrap();
    let mut g = c.benchmark_group("hb_fold");
    g.sample_size(10);
    for stability in [false, true] {
        let p = fold_params(stability);
        g.bench_function(format!("fold_curve_h5_stability_{stability}"), |b| {
            b.iter(|| run(model.as_ref(), Some(&config), &p).unwrap())
        });
    }
    let m14 = fig14_rotor().unwrap();
    let p14 = HarmonicBalanceParams {
        stability: false,
        ..HarmonicBalanceParams::new(11)
    };
    g.bench_function("fig14_point_h11", |b| {
        b.iter(|| solve(m14.as_ref(), &p14).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
