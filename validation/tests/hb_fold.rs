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
        let (fm, rm) = (
            fast.leading_multiplier.unwrap(),
            full.leading_multiplier.unwrap(),
        );
        let rel = (fm - rm).abs() / rm;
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

/// The branch through a fold parametrized by one coefficient instead of the arc length: the
/// solution of `R(x, lambda) = 0, x_j = c` by Newton in (x, lambda) (`R_lambda` by central
/// differences), independent of the continuation. Returns lambda (rad/s) and x.
fn solve_at_coefficient(
    samples: usize,
    guess: &[f64],
    lambda0: f64,
    j: usize,
    c: f64,
) -> (f64, Vec<f64>) {
    use whirl_core::faer::{linalg::solvers::Solve, Mat};
    use whirl_solvers::harmonic_balance::aft::{Basis, HbSystem};
    let nd = guess.len();
    let sys_at = |l: f64| {
        let m = fold_rotor(units::rad_s_to_hz(l)).unwrap();
        HbSystem::new(Basis::new(H, samples), m, l)
    };
    let (mut x, mut l) = (guess.to_vec(), lambda0);
    x[j] = c;
    let mut r = vec![0.0; nd];
    for it in 0..30 {
        let mut sys = sys_at(l);
        let mut jac = Mat::<f64>::zeros(nd, nd);
        sys.residual_jacobian(&x, &mut r, jac.as_mut());
        let scale = sys.forcing().iter().map(|v| v * v).sum::<f64>().sqrt();
        let rel = r.iter().map(|v| v * v).sum::<f64>().sqrt() / scale;
        if rel < 1e-13 {
            return (l, x);
        }
        assert!(it < 29, "no convergence at c = {c}: {rel:e}");
        let h = 1e-6 * l;
        let (mut rp, mut rm) = (vec![0.0; nd], vec![0.0; nd]);
        sys_at(l + h).residual(&x, &mut rp);
        sys_at(l - h).residual(&x, &mut rm);
        // [[J, R_lambda], [e_j^T, 0]] (dx, dl) = -(R, 0).
        let a = Mat::from_fn(nd + 1, nd + 1, |i, k| match (i < nd, k < nd) {
            (true, true) => jac[(i, k)],
            (true, false) => (rp[i] - rm[i]) / (2.0 * h),
            (false, true) => (k == j) as u8 as f64,
            (false, false) => 0.0,
        });
        let b = Mat::from_fn(nd + 1, 1, |i, _| if i < nd { -r[i] } else { 0.0 });
        let d = a.partial_piv_lu().solve(&b);
        for i in 0..nd {
            x[i] += d[(i, 0)];
        }
        l += d[(nd, 0)];
    }
    unreachable!()
}

/// The turning points are refined, not the nearest computed points: each fold's frequency
/// equals the extremum of the frequency along the branch parametrized by the coefficient that
/// moves most between the two computed points around it ([`solve_at_coefficient`], extremum
/// by golden section to 1e-10 of the coefficient's range: the frequency is then exact to
/// ~1e-20 relative, quadratic near the extremum) to 1e-9 relative, and the fold's z amplitude
/// the reference solution's to 1e-6 relative (the coefficient, unlike the frequency, is only
/// first order in the position along the branch). Before: the lower fold was reported at the
/// computed point 31.0705 Hz, 0.0085 Hz past the fold at 31.0620.
#[test]
fn turning_points_are_refined_to_the_fold() {
    let s = curve();
    assert_eq!(s.folds.len(), s.turning_points.len());
    for (f, &i) in s.folds.iter().zip(&s.turning_points) {
        assert_eq!(f.index, i);
        assert!(f.refined);
        let (a, b) = (&s.points[i - 1], &s.points[i]);
        let j = (0..a.coefficients.len())
            .max_by(|&p, &q| {
                let d = |k: usize| (a.coefficients[k] - b.coefficients[k]).abs();
                d(p).total_cmp(&d(q))
            })
            .unwrap();
        let upper = f.point.parameter > a.parameter;
        // The frequency along the branch, its extremum (max at the upper fold, min at the
        // lower) by golden section between the two computed coefficients.
        let lam = |c: f64| {
            solve_at_coefficient(s.samples, &f.point.coefficients, f.point.parameter, j, c)
        };
        let sign = if upper { -1.0 } else { 1.0 };
        let (mut lo, mut hi) = {
            let (p, q) = (a.coefficients[j], b.coefficients[j]);
            (p.min(q), p.max(q))
        };
        let range = hi - lo;
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c1, mut c2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (sign * lam(c1).0, sign * lam(c2).0);
        while hi - lo > 1e-10 * range {
            if f1 < f2 {
                hi = c2;
                (c2, f2) = (c1, f1);
                c1 = hi - g * (hi - lo);
                f1 = sign * lam(c1).0;
            } else {
                lo = c1;
                (c1, f1) = (c2, f2);
                c2 = lo + g * (hi - lo);
                f2 = sign * lam(c2).0;
            }
        }
        let (l_ref, x_ref) = lam(0.5 * (lo + hi));
        let z_ref = x_ref[2 * 5 + 2].hypot(x_ref[5 + 2]);
        let z_fold = f.point.harmonic_amplitude[2][1];
        let rel = (f.point.parameter - l_ref).abs() / l_ref;
        let grid = (b.parameter - l_ref).abs().min((a.parameter - l_ref).abs()) / l_ref;
        println!(
            "fold after point {i}: {:.9} Hz (reference {:.9} Hz, relative {rel:.2e}; nearest \
             computed point {grid:.2e} away); z first harmonic {z_fold:.9e} m (reference \
             {z_ref:.9e})",
            units::rad_s_to_hz(f.point.parameter),
            units::rad_s_to_hz(l_ref)
        );
        assert!(rel < 1e-9, "{rel}");
        assert!((z_fold - z_ref).abs() < 1e-6 * z_ref);
    }
}
