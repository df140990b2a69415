//! Modal reduction (`whirl_core::reduction`, Craig-Bampton on the nonlinear DOFs) under the
//! solvers: harmonic balance and time integration of a reduced 24-DOF chain with a cubic
//! spring at its free end against the full model. The reduced results converge to the full
//! ones as modes are added; the tolerances are the measured errors with margin.

use whirl_core::reduction::{Reduced, ReductionOptions};
use whirl_core::solver::time_response::{time_response, InitialState, TimeResponseParams};
use whirl_core::Model;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams};
use whirl_solvers::test_models::Oscillator;
use whirl_solvers::Dopri5Params;

const N: usize = 24;

/// A clamped-free chain: masses 1 + 0.05 i kg, springs 1e5 N/m, damping 2e-4 K, a cubic spring
/// 1e11 N/m^3 from the free end to ground, 30 N at 9 rad/s on mass 15 (near the first mode,
/// about 10.5 rad/s).
fn chain() -> Oscillator {
    let (mut m, mut k) = (vec![0.0; N * N], vec![0.0; N * N]);
    for i in 0..N {
        m[i * N + i] = 1.0 + 0.05 * i as f64;
        k[i * N + i] += 1e5;
        if i + 1 < N {
            k[i * N + i] += 1e5;
            k[i * N + i + 1] -= 1e5;
            k[(i + 1) * N + i] -= 1e5;
        }
    }
    let c = k.iter().map(|v| 2e-4 * v).collect();
    let mut o = Oscillator::new(N, m, c, k);
    o.k3[N - 1] = 1e11;
    o.f0[15] = 30.0;
    o.omega = 9.0;
    o
}

fn reduced(modes: usize) -> Reduced {
    Reduced::new(
        Box::new(chain()),
        ReductionOptions {
            modes,
            static_correction: true,
        },
        "reduction",
    )
    .unwrap()
}

/// The tip amplitude of the harmonic-balance solution (the tip is the boundary DOF, kept
/// physical: reduced coordinate 0).
#[test]
fn harmonic_balance_on_the_reduced_chain_converges_to_the_full_one() {
    let params = HarmonicBalanceParams::new(5);
    let full = solve(&chain(), &params).unwrap();
    let a_full = full.points[0].dof_amplitude[N - 1];
    // The cubic spring matters here: the linear tip amplitude differs by more than 10 %.
    let mut lin = chain();
    lin.k3[N - 1] = 0.0;
    let a_lin = solve(&lin, &params).unwrap().points[0].dof_amplitude[N - 1];
    assert!((a_lin - a_full).abs() > 0.1 * a_full, "{a_lin} vs {a_full}");
    let mut last = f64::INFINITY;
    for modes in [2, 4, 8] {
        let r = reduced(modes);
        assert_eq!(r.ndof(), 1 + modes + 1);
        let sol = solve(&r, &params).unwrap();
        let a = sol.points[0].dof_amplitude[0];
        let err = (a - a_full).abs() / a_full;
        assert!(err < 0.5 * last, "{modes} modes: {err:e} after {last:e}");
        last = err;
    }
    assert!(last < 1e-5, "8 modes: {last:e}");
}

/// Time integration from rest for 3 s: the reduced model's tip history converges to the full
/// one as modes are added.
#[test]
fn time_integration_on_the_reduced_chain_follows_the_full_one() {
    let params = TimeResponseParams {
        t_end: 3.0,
        output_from: 0.0,
        output_step: 1e-2,
        initial_state: InitialState::Rest,
        solver: Box::new(Dopri5Params {
            rtol: 1e-10,
            atol: 1e-14,
            ..Default::default()
        }),
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    };
    let full = time_response(&chain(), &params).unwrap();
    let tip_full = full
        .history
        .column(&format!("q{}", N - 1))
        .unwrap()
        .to_vec();
    let peak = tip_full.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // Measured: 0.30, 6.6e-2, 1.2e-4, 1.3e-10 of the peak for 4, 8, 16 and 22 modes. A load
    // switched on at t = 0 excites every mode, so the transient needs more modes than the
    // steady state of the harmonic-balance test; 22 modes and the static vector span the
    // whole interior (23 DOFs): a change of coordinates.
    let mut last = f64::INFINITY;
    for modes in [4, 8, 16, 22] {
        let r = reduced(modes);
        let red = time_response(&r, &params).unwrap();
        let tip = red.history.column(&format!("q{}", N - 1)).unwrap();
        let err = tip
            .iter()
            .zip(&tip_full)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        let rel = err / peak;
        assert!(rel < 0.5 * last, "{modes} modes: {rel:e} after {last:e}");
        if modes == 16 {
            assert!(rel < 1e-3, "{rel:e}");
        }
        last = rel;
    }
    assert!(last < 1e-8, "the complete basis: {last:e}");
}
