//! The paper's Fig. 14 case (cubic bearings, unbalance, 1000 rpm, 2 s from rest): the
//! first-order right-hand side alone; whirl's dopri5 and dop853 (rtol 1e-9, atol 1e-12), rk4 and newmark
//! at the steps of equal accuracy (`whirl_benches::FIG14_RK4_STEP`, `FIG14_NEWMARK_STEP`);
//! the `ode_solvers` crate's `Dopri5` on the same right-hand side and tolerances; one step of
//! the rapier cross-check of the same case. Setup (models, solvers, states) outside the timed
//! closures.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use whirl_benches::{fig14_dop853, fig14_dopri5, fig14_model, FIG14_NEWMARK_STEP, FIG14_RK4_STEP};
use whirl_core::solver::Problem;
use whirl_solvers::{NewmarkParams, Rk4Params};

fn bench_rhs(c: &mut Criterion) {
    let model = fig14_model();
    let mut problem = Problem::new(model.as_ref()).unwrap();
    let x = whirl_benches::fig14_typical_state();
    let mut dx = vec![0.0; 10];
    let mut t = 0.0;
    c.bench_function("fig14_rhs", |b| {
        b.iter(|| {
            t += 1e-6;
            problem.rhs(black_box(t), black_box(&x), &mut dx).unwrap();
            black_box(&dx);
        })
    });
    // The same with each evaluation's input depending on the previous output, as in a
    // Runge-Kutta step (`y = x + c dx` with c = 0 unknown to the compiler, so y stays x): the
    // evaluations cannot overlap in the processor, the latency a solver sees. `fig14_rhs`
    // (independent evaluations) measures throughput.
    let c0 = black_box(0.0);
    let mut y = x.clone();
    c.bench_function("fig14_rhs_dependent", |b| {
        b.iter(|| {
            t += 1e-6;
            problem.rhs(black_box(t), &y, &mut dx).unwrap();
            for i in 0..10 {
                y[i] = x[i] + c0 * dx[i];
            }
        })
    });
}

fn bench_solvers(c: &mut Criterion) {
    let model = fig14_model();
    let mut g = c.benchmark_group("fig14_2s");
    g.sample_size(10);
    let d = fig14_dopri5();
    g.bench_function("whirl_dopri5", |b| {
        b.iter(|| whirl_benches::fig14_run(&d, model.as_ref()))
    });
    let d8 = fig14_dop853();
    g.bench_function("whirl_dop853", |b| {
        b.iter(|| whirl_benches::fig14_run(&d8, model.as_ref()))
    });
    g.bench_function("ode_solvers_dopri5", |b| {
        b.iter(|| {
            let mut s = whirl_benches::fig14_ode_solvers(model.as_ref());
            s.integrate().unwrap()
        })
    });
    let rk4 = Rk4Params::new(FIG14_RK4_STEP);
    g.bench_function("whirl_rk4", |b| {
        b.iter(|| whirl_benches::fig14_run(&rk4, model.as_ref()))
    });
    // Newmark needs h = 2e-7 s (1e7 steps, ~15 s a run) for dopri5's accuracy: timed only
    // with WHIRL_BENCH_NEWMARK=1 (10 samples take minutes).
    if std::env::var_os("WHIRL_BENCH_NEWMARK").is_some() {
        let nm = NewmarkParams::new(FIG14_NEWMARK_STEP);
        g.bench_function("whirl_newmark", |b| {
            b.iter(|| whirl_benches::fig14_run(&nm, model.as_ref()))
        });
    }
    g.finish();
}

fn bench_rapier_step(c: &mut Criterion) {
    use whirl_validation::rapier::{CrosscheckCase, RapierRotor, Reference, SteadyStateReference};
    let text = include_str!("../../examples/crosscheck_fig14_cubic.toml");
    let case = CrosscheckCase::from_toml(text, "examples/crosscheck_fig14_cubic.toml").unwrap();
    let (spec, _) = case.build().unwrap();
    let linear = whirl_validation::paper::table1_rotor(1000.0, 0.005, &[]).unwrap();
    let initial = SteadyStateReference::new(linear.as_ref())
        .unwrap()
        .initial_state()
        .unwrap();
    let mut rotor = RapierRotor::new(&spec, &initial, case.params.dts[0]).unwrap();
    c.bench_function("rapier_crosscheck_step", |b| {
        b.iter(|| rotor.step().unwrap())
    });
}

criterion_group!(benches, bench_rhs, bench_solvers, bench_rapier_step);
criterion_main!(benches);
