//! Harmonic balance of a 20-element FE rotor on cubic bearings
//! (`whirl_validation::fe_cases::cubic_fe_rotor`, 84 DOFs): the speed continuation through
//! the first bending critical (1500 -> 2500 rpm, H = 3, no stability: up the hardening resonance to 330 um; past it, both models' continuations stall near 2700-2850 rpm where the peak folds over) on the full model and on
//! its Craig-Bampton reduction (8 modes + 2 static vectors + 4 bearing DOFs = 14), one point
//! with Hill stability on the reduced model (the full one in `benches/examples/fe_march.rs`), and time-marching (DOPRI5, rtol 1e-9, atol 1e-12) from rest
//! on the reduced model to steady state at the curve's speeds (every 10th point). The full
//! model is not time-marched here: its stiffest element mode bounds an explicit step near
//! 3 us, about a minute per point (`benches/examples/fe_march.rs` times it once).

use criterion::{criterion_group, criterion_main, Criterion};
use whirl_core::reduction::{Reduced, ReductionOptions};
use whirl_core::Model;
use whirl_solvers::harmonic_balance::{
    run, solve, ContinuationParameter, ContinuationParams, HarmonicBalanceParams,
};
use whirl_validation::fe_cases::cubic_fe_rotor;

/// The continuation of the bench.
/// Newton tolerance 1e-9: on the reduced model the corrector's residual floor sits near 1e-10
/// on the upper branch (1.1e-10 at 2556 rpm, where the default 1e-10 stalls); both models run
/// with the same tolerance.
pub fn curve_params() -> HarmonicBalanceParams {
    HarmonicBalanceParams {
        stability: false,
        newton_tolerance: 1e-9,
        continuation: Some(ContinuationParams {
            parameter: ContinuationParameter::Speed,
            excitation: 0,
            start: 1500.0,
            stop: 2500.0,
            step: 25.0,
            min_step: None,
            max_step: Some(100.0),
            max_points: 2000,
            corrector_iterations: 10,
        }),
        ..HarmonicBalanceParams::new(3)
    }
}

fn bench(c: &mut Criterion) {
    let full = cubic_fe_rotor(1500.0, 20).unwrap();
    let reduced = Reduced::new(
        full.clone(),
        ReductionOptions {
            modes: 8,
            static_correction: true,
        },
        "reduction",
    )
    .unwrap();
    let p = curve_params();
    let cf = run(full.as_ref(), None, &p).unwrap();
    let cr = run(&reduced, None, &p).unwrap();
    let disk = |s: &whirl_solvers::harmonic_balance::HbSolution| {
        let i = s.orbit_points.iter().position(|n| n == "disk").unwrap();
        s.points
            .iter()
            .map(|p| p.orbit_amplitude[i])
            .fold(0.0f64, f64::max)
    };
    println!(
        "fe_hb: full {} DOFs, {} points, peak disk amplitude {:.6e} m; reduced {} DOFs, {} points, peak {:.6e} m (relative difference {:.2e})",
        full.ndof(),
        cf.points.len(),
        disk(&cf),
        reduced.ndof(),
        cr.points.len(),
        disk(&cr),
        (disk(&cr) - disk(&cf)).abs() / disk(&cf)
    );
    let mut g = c.benchmark_group("fe_hb");
    g.sample_size(10);
    g.bench_function("curve_full_84dof", |b| {
        b.iter(|| run(full.as_ref(), None, &p).unwrap())
    });
    g.bench_function("curve_reduced_14dof", |b| {
        b.iter(|| run(&reduced, None, &p).unwrap())
    });
    g.bench_function("reduction_build", |b| {
        b.iter(|| {
            Reduced::new(
                full.clone(),
                ReductionOptions {
                    modes: 8,
                    static_correction: true,
                },
                "reduction",
            )
            .unwrap()
        })
    });
    let point = HarmonicBalanceParams::new(3);
    let full_2200 = cubic_fe_rotor(2200.0, 20).unwrap();
    let red_2200 = reduced.at_speed(whirl_core::units::rpm_to_rad_s(2200.0));
    g.bench_function("point_stability_reduced_14dof", |b| {
        b.iter(|| solve(red_2200.as_ref(), &point).unwrap())
    });
    // The full model's point with stability (its 1176 x 1176 Hill eigenproblem) takes
    // seconds: `benches/examples/fe_march.rs` times it once.
    let _ = full_2200;
    // Time-marching the reduced model at every 10th speed of the curve.
    let speeds: Vec<f64> = cr.points.iter().step_by(10).map(|p| p.parameter).collect();
    let marched: Vec<Box<dyn Model>> = speeds.iter().map(|&s| reduced.at_speed(s)).collect();
    println!(
        "fe_hb: time-marching {} of {} curve points",
        marched.len(),
        cr.points.len()
    );
    g.bench_function("time_march_reduced_every_10th_point", |b| {
        b.iter(|| {
            marched
                .iter()
                .map(|m| whirl_benches::fe_time_march(m.as_ref()))
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
