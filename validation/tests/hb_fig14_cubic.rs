//! Fig. 14 by harmonic balance: cubic bearings K1 = 1e8 N/m, K3 = 1e16 N/m^3, zeta 0.005,
//! unbalance (Table 1), 1000 rpm. Periodic at the spin frequency with odd harmonics.

mod hb_common;

use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams, HbSolution};
use whirl_validation::hb_cases::fig14_rotor;

fn run(h: usize) -> HbSolution {
    solve(
        fig14_rotor().unwrap().as_ref(),
        &HarmonicBalanceParams::new(h),
    )
    .unwrap()
}

/// The H convergence study: the x and y amplitudes (max over the period) change by less than
/// 1e-8 relative when H grows by 2: measured (amplitude change vs H - 2) 3.6e-2 (H = 3),
/// 1.5e-3 (5), 5.1e-5 (7), 1.8e-6 (9), 6.3e-8 (11), 2.3e-9 (13): converged at H = 11, which is
/// used against DOPRI5 below.
#[test]
fn h_convergence_study() {
    let mut prev: Option<(usize, f64, f64)> = None;
    let mut converged_at = None;
    for h in (1..=13).step_by(2) {
        let s = run(h);
        let p = &s.points[0];
        let (ax, ay) = (p.dof_amplitude[0], p.dof_amplitude[1]);
        if let Some((_, px, py)) = prev {
            let d = ((ax - px) / ax).abs().max(((ay - py) / ay).abs());
            println!(
                "H = {h:2} (N = {:2}): amp x {ax:.12e}, amp y {ay:.12e}, change vs H - 2: {d:.3e}, x_h3/x_h1 = {:.3e}",
                s.samples,
                p.harmonic_amplitude[0][3] / p.harmonic_amplitude[0][1]
            );
            if d < 1e-8 && converged_at.is_none() {
                converged_at = Some(h - 2);
            }
        }
        prev = Some((h, ax, ay));
        // Odd nonlinearity, symmetric forcing: no even harmonics, no constant.
        for k in (0..=h).step_by(2) {
            assert!(p.harmonic_amplitude[0][k] <= 1e-12 * ax, "H = {h}, x_h{k}");
        }
        assert_eq!(p.stable, Some(true));
    }
    let h = converged_at.expect("converged below 1e-8");
    println!("converged (change < 1e-8 when H grows by 2) at H = {h}");
    assert_eq!(h, 11, "the study converges at H = 11");
}

/// HB with H = 11 against DOPRI5 from rest (40 s, the last revolution sampled at 2000 points): the last revolution
/// agrees to 1e-6 relative in x and y (and in the tilts).
#[test]
fn agrees_with_time_integration() {
    let model = fig14_rotor().unwrap();
    let s = run(11);
    let p = &s.points[0];
    let periods = (40.0 * p.fundamental / (2.0 * std::f64::consts::PI)).ceil() as usize;
    let errs =
        hb_common::last_period_error(model.as_ref(), p, vec![0.0; 5], vec![0.0; 5], periods, 2000);
    for (i, (e, a)) in errs.iter().enumerate() {
        println!(
            "{}: amplitude {a:.9e}, max |dopri5 - hb| {e:.3e} ({:.2e} relative)",
            s.dof_names[i],
            e / a
        );
    }
    for i in [0, 1, 3, 4] {
        let (e, a) = errs[i];
        assert!(e <= 1e-6 * a, "{}: {e} vs {a}", s.dof_names[i]);
    }
}
