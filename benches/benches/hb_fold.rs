//! The fold curve of `validation/tests/hb_fold.rs` by harmonic-balance continuation (H = 5,
//! 25 -> 40 Hz, with and without Hill stability), the lateral curves of
//! `examples/hb_speeds.toml` at four speeds in parallel (without and with stability), and one
//! Fig. 14 point (H = 11).
//!
//! Against time-marching: DOPRI5 (rtol 1e-9, atol 1e-12) from rest to steady state
//! ([`whirl_benches::FOLD_STEADY_STATE_T`] = 15 s) at the frequencies of the HB curve's points.
//! Marching all of them takes minutes, so the bench times every `FOLD_MARCH_STRIDE`-th point
//! and `benches/compare.sh` scales that to the whole curve (the cost per point barely depends
//! on the frequency: the same span, similar steps).

use criterion::{criterion_group, criterion_main, Criterion};
use whirl_benches::FOLD_MARCH_STRIDE;
use whirl_core::ModelConfig;
use whirl_solvers::harmonic_balance::{run, run_speeds, solve, HarmonicBalanceParams};
use whirl_validation::hb_cases::{
    fig14_rotor, fold_config, fold_params, fold_rotor, lateral_speeds_case,
};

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
    // Time-marching the same frequencies (a sample of them).
    let curve = run(model.as_ref(), Some(&config), &fold_params(false)).unwrap();
    let freqs: Vec<f64> = curve
        .points
        .iter()
        .step_by(FOLD_MARCH_STRIDE)
        .map(|p| p.fundamental / (2.0 * std::f64::consts::PI))
        .collect();
    let models: Vec<_> = freqs.iter().map(|&hz| fold_rotor(hz).unwrap()).collect();
    println!(
        "hb_fold: {} curve points; time-marching every {FOLD_MARCH_STRIDE}th: {} points",
        curve.points.len(),
        freqs.len()
    );
    g.bench_function(
        format!("time_march_dopri5_every_{FOLD_MARCH_STRIDE}th_point"),
        |b| {
            b.iter(|| {
                models
                    .iter()
                    .zip(&freqs)
                    .map(|(m, &hz)| whirl_benches::fold_time_march(m.as_ref(), hz))
                    .sum::<f64>()
            })
        },
    );
    // Curves at four speeds in parallel (`speeds_rpm`); compare.sh also runs this group with
    // RAYON_NUM_THREADS=1 for the speed-up.
    let (lm, lc, lp) = lateral_speeds_case(&[0.0, 1000.0, 2000.0, 3000.0], false).unwrap();
    g.bench_function("lateral_curves_4_speeds", |b| {
        b.iter(|| run_speeds(lm.as_ref(), Some(&lc), &lp, &|| {}).unwrap())
    });
    // The same with Hill stability at every point (as examples/hb_speeds.toml runs): the
    // stability pass is parallel within each curve too.
    let (sm, sc, sp) = lateral_speeds_case(&[0.0, 1000.0, 2000.0, 3000.0], true).unwrap();
    g.bench_function("lateral_curves_4_speeds_stability", |b| {
        b.iter(|| run_speeds(sm.as_ref(), Some(&sc), &sp, &|| {}).unwrap())
    });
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
