//! A frequency-response curve with a fold: the axial mode of the Table 1 rotor on cubic bearings
//! (K1 = 1e8 N/m, K3 = 1e16 N/m^3 per bearing and axis, zeta 0.005, 1000 rpm, no unbalance)
//! under base translation along Z, X0 = 1e-6 m, continued in the base frequency from 25 to
//! 40 Hz. The axial equation is a Duffing oscillator; its curve bends right with two turning
//! points and an unstable middle branch.

mod hb_common;

use whirl_core::units;
use whirl_solvers::harmonic_balance::{run, solve_from, HarmonicBalanceParams, HbSolution};
use whirl_validation::hb_cases::{self, fold_backbone, fold_config, fold_rotor};

const H: usize = 5;

fn params() -> HarmonicBalanceParams {
    hb_cases::fold_params(true)
}

/// The curve, computed once for all tests of this file.
fn curve() -> &'static HbSolution {
    static CURVE: std::sync::OnceLock<HbSolution> = std::sync::OnceLock::new();
    CURVE.get_or_init(|| {
        let (config, exc) = fold_config();
        let model = whirl_core::ModelConfig::build(&config, &exc).unwrap();
        let start = std::time::Instant::now();
        let s = run(model.as_ref(), Some(&config), &params()).unwrap();
        println!(
            "fold curve: {} points in {:.3} s",
            s.points.len(),
            start.elapsed().as_secs_f64()
        );
        s
    })
}

fn hz(s: &HbSolution, i: usize) -> f64 {
    units::rad_s_to_hz(s.points[i].parameter)
}

/// Two turning points; every point on the middle branch unstable, the outer branches stable.
#[test]
fn continuation_passes_both_folds_middle_unstable() {
    let s = curve();
    println!(
        "turning points (index, Hz, z amplitude) at {:?}",
        s.turning_points
            .iter()
            .map(|&i| (i, hz(&s, i), s.points[i].dof_amplitude[2]))
            .collect::<Vec<_>>()
    );
    assert!(s.complete);
    assert_eq!(s.turning_points.len(), 2, "{:?}", s.turning_points);
    let (t1, t2) = (s.turning_points[0], s.turning_points[1]);
    assert!(
        (hz(&s, s.points.len() - 1) - 40.0).abs() < 1e-12,
        "ends on stop"
    );
    // The first fold is the upper one (at the higher frequency).
    assert!(hz(&s, t1) > hz(&s, t2) + 0.5);
    for (i, p) in s.points.iter().enumerate() {
        let stable = p.stable.unwrap();
        let mult = p.leading_multiplier.unwrap();
        if (t1..t2).contains(&i) {
            assert!(
                !stable && mult > 1.0,
                "middle branch point {i} ({} Hz) is unstable: {mult}",
                hz(&s, i)
            );
        } else if i + 1 < t1 || i > t2 {
            assert!(
                stable && mult < 1.0,
                "outer branch point {i} ({} Hz) is stable: {mult}",
                hz(&s, i)
            );
        }
    }
    let csv = s.csv();
    assert_eq!(csv.rows.len(), s.points.len());
    assert_eq!(csv.header[0], "frequency_hz");
    assert!(csv.header.contains(&"stable".to_string()));
    assert_eq!(s.harmonics_csv().header.len(), 2 + 5 * (2 * H + 1));
}

/// The peak of the curve (the upper fold) lies on the single-DOF Duffing backbone
/// `w^2 = w0^2 + (3/4) k3_eff a^2 / m_eff` (m_eff = m, k3_eff = 2 K3, a = first-harmonic z
/// amplitude) to 0.2 % in frequency (measured 0.09 %: the estimate neglects the third harmonic,
/// a3/a1 = 0.8 %, and the peak is the largest computed point, not the exact fold).
#[test]
fn backbone_agrees_with_duffing_estimate() {
    let s = curve();
    let (i, p) = s
        .points
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.harmonic_amplitude[2][1].total_cmp(&b.1.harmonic_amplitude[2][1]))
        .unwrap();
    let a = p.harmonic_amplitude[2][1];
    let w_backbone = fold_backbone(a);
    let rel = (p.parameter - w_backbone).abs() / w_backbone;
    println!(
        "peak at point {i}: {:.5} Hz, a1 = {a:.6e} m (a3/a1 = {:.3e}); backbone {:.5} Hz; linear fa {:.5} Hz; relative difference {rel:.3e}",
        units::rad_s_to_hz(p.parameter),
        p.harmonic_amplitude[2][3] / a,
        units::rad_s_to_hz(w_backbone),
        units::rad_s_to_hz(fold_backbone(0.0))
    );
    assert!(rel < 2e-3, "{rel}");
}

/// In the bistable range, the upper and lower stable solutions agree with DOPRI5 started 1 % away
/// from them (12 s, the last period sampled at 400 points): each attracts its neighbourhood.
#[test]
fn stable_branches_agree_with_time_marching() {
    let s = curve();
    let (t1, t2) = (s.turning_points[0], s.turning_points[1]);
    let f_mid = 0.5 * (hz(&s, t1) + hz(&s, t2));
    let near = |range: std::ops::Range<usize>| {
        range
            .min_by(|&a, &b| {
                (hz(&s, a) - f_mid)
                    .abs()
                    .total_cmp(&(hz(&s, b) - f_mid).abs())
            })
            .unwrap()
    };
    let model = fold_rotor(f_mid).unwrap();
    let p0 = HarmonicBalanceParams::new(H);
    let mut amps = Vec::new();
    for (name, idx) in [("upper", near(0..t1)), ("lower", near(t2..s.points.len()))] {
        let sol = solve_from(model.as_ref(), &p0, Some(&s.points[idx].coefficients)).unwrap();
        let p = &sol.points[0];
        assert_eq!(p.stable, Some(true), "{name}");
        let (q, qd) = hb_common::hb_state(p, 5, 0.0);
        let q: Vec<f64> = q.iter().map(|v| v * 1.01).collect();
        let qd: Vec<f64> = qd.iter().map(|v| v * 0.99).collect();
        let periods = (12.0 * p.fundamental / (2.0 * std::f64::consts::PI)).ceil() as usize;
        let errs = hb_common::last_period_error(model.as_ref(), p, q, qd, periods, 400);
        let (e, a) = errs[2];
        println!("{name} branch at {f_mid:.4} Hz: z amplitude {a:.6e}, max |dopri5 - hb| {e:.3e} ({:.2e} relative)", e / a);
        assert!(e <= 1e-6 * a, "{name}: {e} vs {a}");
        amps.push(a);
    }
    assert!(amps[0] > 2.0 * amps[1], "two distinct solutions: {amps:?}");
}

/// Hill's method skips the harmonic blocks of the lateral DOFs (at rest on this curve, so
/// time-invariant: one block per harmonic, the constant block's exponents shifted by +- i k w).
/// At every point of the curve the verdict, the leading multiplier and the kept exponents equal
/// those of solving every block (`hill_reference`).
#[test]
fn hill_shortcut_equals_every_block_solved() {
    use whirl_solvers::harmonic_balance::aft::{Basis, HbSystem};
    use whirl_solvers::harmonic_balance::stability::{hill, hill_reference};
    let s = curve();
    let mut worst: f64 = 0.0;
    for p in &s.points {
        let model = fold_rotor(units::rad_s_to_hz(p.parameter)).unwrap();
        let mut sys = HbSystem::new(Basis::new(H, s.samples), model, p.fundamental);
        let fast = hill(&mut sys, &p.coefficients, 1e-7).unwrap();
        let full = hill_reference(&mut sys, &p.coefficients, 1e-7).unwrap();
        assert_eq!(fast.stable, full.stable, "{} Hz", hz_of(p.parameter));
        assert_eq!(fast.stable, p.stable.unwrap());
        let rel =
            (fast.leading_multiplier - full.leading_multiplier).abs() / full.leading_multiplier;
        assert!(rel < 1e-9, "{} Hz: {rel}", hz_of(p.parameter));
        assert_eq!(fast.exponents.len(), full.exponents.len());
        // The real parts, sorted (the kept set's imaginary parts may pick other shifted copies of
        // the same exponent when two have equal |Im s|).
        let re = |v: &[(f64, f64)]| {
            let mut r: Vec<f64> = v.iter().map(|e| e.0).collect();
            r.sort_by(f64::total_cmp);
            r
        };
        for (a, b) in re(&fast.exponents).iter().zip(re(&full.exponents)) {
            worst = worst.max((a - b).abs() / p.fundamental);
        }
    }
    println!("Hill shortcut vs every block: largest |Re s| difference {worst:.2e} w");
    assert!(worst < 1e-9, "{worst}");
}

fn hz_of(w: f64) -> f64 {
    units::rad_s_to_hz(w)
}

/// The corrector's work per point (a guard on the predictor and the Broyden-updated corrector
/// of `continuation`): the cubic predictor lands within ~3e-6 relative residual at the largest
/// step, so one Newton step converges most points. Measured: 190 points, 1.39 corrector
/// iterations per point; the bound 1.8 fails if the predictor falls back to the tangent alone
/// (checked: 2.78 per point).
#[test]
fn about_one_corrector_step_per_point() {
    let s = curve();
    let per_point = s
        .points
        .iter()
        .map(|p| p.newton_iterations as f64)
        .sum::<f64>()
        / s.points.len() as f64;
    println!(
        "{} points, {per_point:.3} corrector iterations per point",
        s.points.len()
    );
    assert!(per_point < 1.8, "{per_point}");
    assert!(s.points.len() < 260, "{}", s.points.len());
}
