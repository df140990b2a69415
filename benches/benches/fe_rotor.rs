//! The FE rotor against ROSS 2.3 (issue 14's performance rows): the Campbell diagram of ROSS's
//! `rotor_example()` at 51 speeds (0..10000 rpm) and its unbalance response at 1000 speeds,
//! the problems `validation/data/ross/ross_reference.py --only-timing` times in ROSS
//! (`validation/data/ross/timing.json`). The model is `examples/fe_ross_rotor_example.toml`,
//! the one `validation/tests/fe_vs_ross.rs` checks against ROSS to round-off.

use criterion::{criterion_group, criterion_main, Criterion};
use whirl_core::analysis::campbell::{campbell, CampbellParams};
use whirl_core::analysis::harmonic::{HarmonicWork, LinearMatrices};
use whirl_core::analysis::unbalance::unbalance_response;
use whirl_core::{units, Model};
use whirl_validation::fe_ross;

/// 0..10000 rpm, `n` speeds evenly spaced (ROSS: `np.linspace(0, 10000, n)`), rad/s.
fn speeds(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| units::rpm_to_rad_s(10000.0 * k as f64 / (n - 1) as f64))
        .collect()
}

fn bench_campbell(c: &mut Criterion) {
    let model = fe_ross::model(fe_ross::ROTOR_EXAMPLE).expect("rotor_example");
    let speeds = speeds(51);
    let params = CampbellParams::default();
    c.bench_function("fe_campbell_rotor_example_51_speeds", |b| {
        b.iter(|| campbell(model.as_ref(), &speeds, &params).unwrap())
    });
}

/// The unbalance response at each speed: the model at that speed (its gyroscopic matrix),
/// `Rotor::unbalance_load_into`, one `LinearMatrices::solve_into`; returns a checksum.
fn unbalance_sweep(model: &dyn Model, speeds: &[f64]) -> f64 {
    let n = model.ndof();
    let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
    let mut work = HarmonicWork::new(n);
    let mut sum = 0.0;
    for &w in speeds {
        let m = model.at_speed(w);
        m.rotor().unwrap().unbalance_load_into(w, &mut fc, &mut fs);
        let (qc, qs) = LinearMatrices::of(m.as_ref())
            .solve_into(w, &fc, &fs, &mut work)
            .unwrap();
        sum += qc[0].abs() + qs[0].abs();
    }
    sum
}

fn bench_unbalance(c: &mut Criterion) {
    let model = fe_ross::model(fe_ross::ROTOR_EXAMPLE).expect("rotor_example");
    let speeds = speeds(1000);
    let mut g = c.benchmark_group("fe_unbalance");
    g.sample_size(20);
    // The bare solves, one after another.
    g.bench_function("rotor_example_1000_speeds", |b| {
        b.iter(|| unbalance_sweep(model.as_ref(), &speeds))
    });
    // The analysis as `type = "unbalance_response"` runs it: parallel over speeds, the response
    // at the example's three probes, and a stability check (eigenvalues) at every speed.
    g.bench_function("analysis_rotor_example_1000_speeds", |b| {
        b.iter(|| unbalance_response(model.as_ref(), &speeds).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_campbell, bench_unbalance);
criterion_main!(benches);
