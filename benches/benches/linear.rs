//! Linear analyses: the Campbell diagram 0..1300 rpm at 1 rpm and the Fig. 7 frequency sweep
//! (6 speeds x 5901 frequencies), whole analyses as a user runs them.

use criterion::{criterion_group, criterion_main, Criterion};
use whirl_core::analysis::campbell::{campbell, CampbellParams};
use whirl_core::analysis::sweep::frequency_response;

fn bench_campbell(c: &mut Criterion) {
    let model = whirl_benches::campbell_rotor();
    let speeds = whirl_benches::campbell_speeds();
    let params = CampbellParams {
        damped: false,
        ..Default::default()
    };
    c.bench_function("campbell_1301_speeds", |b| {
        b.iter(|| campbell(model.as_ref(), &speeds, &params).unwrap())
    });
}

fn bench_sweep(c: &mut Criterion) {
    let (model, freqs, speeds) = whirl_benches::fig7_setup();
    let mut g = c.benchmark_group("fig7_sweep");
    g.sample_size(10);
    g.bench_function("6_speeds_x_5901_frequencies", |b| {
        b.iter(|| frequency_response(model.as_ref(), 0, &freqs, &speeds).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_campbell, bench_sweep);
criterion_main!(benches);
