//! Hill's method: on the damped Mathieu equation at principal parametric resonance against the
//! Floquet multipliers of a monodromy matrix computed here by RK4, and a multiplier beyond the
//! range of a double reported by its exponent.

use whirl_solvers::harmonic_balance::aft::{Basis, HbSystem};
use whirl_solvers::harmonic_balance::{solve, stability, HarmonicBalanceParams};
use whirl_solvers::test_models::Oscillator;

/// The monodromy matrix of `m q'' + c q' + k0 (1 + eps cos(W t)) q = 0` over one period
/// `2 pi / W` by classical RK4 with `steps` fixed steps, columns from (q, q') = e1, e2.
fn monodromy(m: f64, c: f64, k0: f64, eps: f64, w: f64, steps: usize) -> [[f64; 2]; 2] {
    let period = 2.0 * std::f64::consts::PI / w;
    let h = period / steps as f64;
    let f = |t: f64, y: [f64; 2]| {
        [
            y[1],
            -(c * y[1] + k0 * (1.0 + eps * (w * t).cos()) * y[0]) / m,
        ]
    };
    let mut out = [[0.0; 2]; 2];
    for col in 0..2 {
        let mut y = [0.0; 2];
        y[col] = 1.0;
        for s in 0..steps {
            let t = s as f64 * h;
            let k1 = f(t, y);
            let k2 = f(
                t + h / 2.0,
                [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
            );
            let k3 = f(
                t + h / 2.0,
                [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
            );
            let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        out[0][col] = y[0];
        out[1][col] = y[1];
    }
    out
}

/// The largest |eigenvalue| of a 2x2 matrix.
fn spectral_radius(a: [[f64; 2]; 2]) -> f64 {
    let tr = a[0][0] + a[1][1];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        (tr / 2.0 + r).abs().max((tr / 2.0 - r).abs())
    } else {
        det.abs().sqrt()
    }
}

/// The damped Mathieu oscillator `q'' + c q' + (1 + eps cos(W t)) q = 0` (m = k0 = 1, so
/// w0 = 1) at H = 3..10: Hill's verdict equals the Floquet verdict of the RK4 monodromy matrix
/// (20000 steps per period: RK4's error ~(T/20000)^4 ~ 1e-15), its leading multiplier equals the
/// monodromy's spectral radius to 1e-9 relative, and the two kept exponents are the two
/// multipliers, not one of them twice: their real parts sum to `-c` (Liouville: det of the
/// monodromy = `exp(-c T)`), to 1e-9.
///
/// At principal parametric resonance (W = 2, 2.02) the multipliers are real and negative, the
/// exponents exactly on `|Im s| = W/2` with their conjugates; keeping the 2 smallest `|Im s|`
/// kept the stable pair twice at H = 3, 4, 5, 6, 10 for c = 0.02, eps = 0.2, W = 2 (reported
/// stable, multiplier 0.828 against 1.134) and at H = 5, 8 for c = 0.05 (checked before the
/// fix). W = 2.3 is outside the tongue (complex multipliers, |mu| = exp(-c T / 2)).
#[test]
fn hill_on_mathieu_matches_the_monodromy_matrix() {
    let cases = [
        (0.02, 0.2, 2.0),
        (0.05, 0.2, 2.0),
        (0.2, 0.2, 2.0),
        (0.02, 0.3, 2.02),
        (0.02, 0.2, 2.3),
    ];
    for &(c, eps, w) in &cases {
        let mono = monodromy(1.0, c, 1.0, eps, w, 20000);
        let rho = spectral_radius(mono);
        let period = 2.0 * std::f64::consts::PI / w;
        for h in 3..=10 {
            let o = Oscillator::mathieu(1.0, c, 1.0, eps, w);
            let p = HarmonicBalanceParams {
                fundamental_hz: Some(w / (2.0 * std::f64::consts::PI)),
                ..HarmonicBalanceParams::new(h)
            };
            let s = solve(&o, &p).unwrap();
            let pt = &s.points[0];
            assert!(pt.coefficients.iter().all(|v| *v == 0.0), "q = 0");
            let case = format!("c {c}, eps {eps}, W {w}, H {h}");
            assert_eq!(pt.stable, Some(rho < 1.0), "{case}: monodromy rho {rho}");
            let mult = pt.leading_multiplier.unwrap();
            assert!((mult - rho).abs() <= 1e-9 * rho, "{case}: {mult} vs {rho}");
            let exponent = pt.leading_exponent.unwrap();
            assert!((exponent * period - rho.ln()).abs() < 1e-9, "{case}");
            // The kind of multiplier: real and negative in the tongue (W = 2, 2.02: the
            // exponent on |Im s| = W/2, what a period doubling crosses with), a complex pair
            // outside it (W = 2.3: strictly inside (0, W/2)).
            let im = pt.leading_exponent_imag.unwrap();
            if w < 2.1 {
                assert!((im - w / 2.0).abs() <= 1e-6 * w, "{case}: |Im s| {im}");
            } else {
                assert!(
                    im > 1e-3 * w && im < (0.5 - 1e-3) * w,
                    "{case}: |Im s| {im}"
                );
            }
            // Both multipliers kept: the exponents' real parts sum to -c.
            let mut sys = HbSystem::new(Basis::new(h, s.samples), Box::new(o.clone()), w);
            let st = stability::hill(&mut sys, &pt.coefficients, 1e-7).unwrap();
            assert_eq!(st.exponents.len(), 2);
            let sum: f64 = st.exponents.iter().map(|e| e.0).sum();
            assert!((sum + c).abs() < 1e-9, "{case}: {:?}", st.exponents);
        }
    }
}

/// A negatively damped oscillator `q'' - q' + q = cos(0.003 t)`: its exponents are
/// `0.5 +- i sqrt(3)/2` (closed form), and over the period 2094 s the multiplier
/// `exp(0.5 T) = e^1047` overflows a double. The point is unstable with the leading exponent
/// 0.5 1/s, no multiplier, and the CSV holds neither `inf` nor `NaN` (before: the multiplier
/// `inf`, written as `inf`).
#[test]
fn an_overflowing_multiplier_is_reported_by_its_exponent() {
    let mut o = Oscillator::damped(1.0, -1.0, 1.0);
    o.f0 = vec![1.0];
    o.omega = 0.003;
    let s = solve(&o, &HarmonicBalanceParams::new(1)).unwrap();
    let pt = &s.points[0];
    assert_eq!(pt.stable, Some(false));
    assert_eq!(pt.leading_multiplier, None);
    let e = pt.leading_exponent.unwrap();
    assert!((e - 0.5).abs() < 1e-12, "{e}");
    let csv = s.csv().to_string();
    let lower = csv.to_lowercase();
    assert!(!lower.contains("inf") && !lower.contains("nan"), "{csv}");
    let header = &s.csv().header;
    let row = &s.csv().rows[0];
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(row[col("leading_multiplier")], "");
    assert_eq!(row[col("leading_exponent_1_s")].parse::<f64>().unwrap(), e);
    // Where the multiplier is a double (T = 6.28 s at w = 1), it is exp(0.5 T).
    o.omega = 1.0;
    let s = solve(&o, &HarmonicBalanceParams::new(1)).unwrap();
    let m = s.points[0].leading_multiplier.unwrap();
    let want = (0.5 * 2.0 * std::f64::consts::PI).exp();
    assert!((m - want).abs() < 1e-10 * want, "{m} vs {want}");
}
