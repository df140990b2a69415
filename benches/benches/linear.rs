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

/// The reference of the Campbell's cost: the bare eigenvalue loop over the same 1301 speeds
/// (`whirl_benches::bare_campbell_eigenvalues`, one thread). Run both with
/// `RAYON_NUM_THREADS=1` for the ratio of benches/RESULTS.md.
fn bench_bare_eigenvalues(c: &mut Criterion) {
    let model = whirl_benches::campbell_rotor();
    let speeds = whirl_benches::campbell_speeds();
    c.bench_function("campbell_bare_eigenvalues_1301_speeds", |b| {
        b.iter(|| whirl_benches::bare_campbell_eigenvalues(model.as_ref(), &speeds))
    });
}

/// The switch between the small eigen kernel and faer (`SMALL_EIGEN_MAX_DOFS`): all modes with
/// eigenvectors of a chain rotor of 2..16 stations (8..64 DOFs) by both paths, and of 100
/// stations (400 DOFs, the FE rotor's largest) by faer.
fn bench_eigen_switch(c: &mut Criterion) {
    use whirl_core::analysis::campbell::mode_shapes_via;
    use whirl_core::analysis::chain_rotor::ChainRotor;
    let params = CampbellParams::default();
    let mut g = c.benchmark_group("eigen_switch");
    g.sample_size(20);
    for nodes in [2usize, 4, 6, 8, 10, 12, 16] {
        let r = ChainRotor::new(nodes, 3000.0);
        for (path, large) in [("small", false), ("faer", true)] {
            g.bench_function(format!("{}_dofs_{path}", 4 * nodes), |b| {
                b.iter(|| mode_shapes_via(&r, &params, large).unwrap())
            });
        }
    }
    g.sample_size(10);
    let r = ChainRotor::new(100, 3000.0);
    g.bench_function("400_dofs_faer", |b| {
        b.iter(|| mode_shapes_via(&r, &params, true).unwrap())
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_campbell,
    bench_bare_eigenvalues,
    bench_eigen_switch,
    bench_sweep
);
criterion_main!(benches);
