//! The unbalance response (`whirl_core::analysis::unbalance`) of rigid rotors against the closed
//! form of spec section 4 (the steady state of Eq. 46-47 under the unbalance of spec section 3),
//! amplitude and phase to 1e-9 relative:
//!
//! - the paper's Table 1 rotor (isotropic bearings, disk off centre, gyroscopic): in complex
//!   coordinates `z = x + i y`, `psi = theta_y - i theta_x` the forward response is a 2 x 2
//!   complex system (derived in `paper_rotor_closed_form`), and each orbit is a circle;
//! - an asymmetric rotor (disk centred between equal bearings, k_x != k_y): x and y decouple from
//!   the tilts and from each other, each a one-DOF closed form, and the orbit is an ellipse;
//! - the same rotor made isotropic: a single mode, whose amplification factor by the half-power
//!   method equals the closed form's exactly and 1/(2 zeta) to the method's own error.
//!
//! Phase convention (the analysis' own): `d(t) = A cos(Omega t - phi)`, `phi` in [0, 360) the lag
//! behind the spin angle.

use whirl_core::analysis::unbalance::{unbalance_response, UnbalanceSolver};
use whirl_core::faer::c64;
use whirl_core::{units, Model, ModelConfig};
use whirl_models::RigidRotorConfig;
use whirl_validation::paper;

/// `(A, phi)` of `d(t) = Re(D e^{i Omega t})`: `A = |D|`, `phi = -arg D` in [0, 360).
fn lag(d: c64) -> (f64, f64) {
    let p = (-d.im.atan2(d.re).to_degrees()).rem_euclid(360.0);
    (d.norm(), if p >= 360.0 { 0.0 } else { p })
}

/// Phase difference in degrees, wrapped to [-180, 180].
fn dphase(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

const REL: f64 = 1e-9;

fn check(what: &str, got: (f64, f64), want: (f64, f64)) {
    let rel = (got.0 - want.0).abs() / want.0;
    let dp = dphase(got.1, want.1).abs();
    assert!(
        rel <= REL && dp <= REL * 360.0,
        "{what}: amplitude {} vs {} (rel {rel:.2e}), phase {} vs {} deg",
        got.0,
        want.0,
        got.1,
        want.1
    );
}

/// The Table 1 rotor at zeta = 0.005: disk and both bearings, x and y, at speeds across the
/// critical speed.
///
/// Closed form. With `k = K_l + K_r`, `kappa = L_r K_r - L_l K_l`, `k_t = L_r^2 K_r + L_l^2 K_l`
/// (spec section 2's K) and the same combinations `c, c_kappa, c_t` of the bearing damping
/// `c_b = 2 zeta sqrt(m (aK_r + aK_l))` (the paper's rule), the x and y rows combine into
/// `m z'' + c z' + k z + kappa psi + c_kappa psi' = m Omega^2 (e_a + i e_b) e^{i Omega t}` and the
/// tilt rows into `I_d psi'' + (c_t - i Omega I_p) psi' + k_t psi + kappa z + c_kappa z' = 0`
/// (G of spec section 3: +Omega I_p at [theta_x, theta_y]). With `z = Z e^{i Omega t}`,
/// `psi = Psi e^{i Omega t}`:
///
/// ```text
/// [k - m W^2 + i W c,        kappa + i W c_kappa          ] [Z  ]   [m W^2 (e_a + i e_b)]
/// [kappa + i W c_kappa,      k_t - (I_d - I_p) W^2 + i W c_t] [Psi] = [0                  ]
/// ```
///
/// A point at axial position s (0 the disk, -L_l and L_r the bearings) moves as
/// `z_s = Z + s Psi`: `x = Re(z_s e^{iWt})`, `y = Im(z_s e^{iWt}) = Re(-i z_s e^{iWt})`.
#[test]
fn paper_rotor_closed_form() {
    let zeta = 0.005;
    let model = paper::table1_rotor(1000.0, zeta, &[]).unwrap();
    let (m, id, ip): (f64, f64, f64) = (5670.0, 3550.0, 7100.0);
    let (ll, lr, kb, e): (f64, f64, f64, c64) = (0.33, 0.67, 1e8, c64::new(1e-4, 1e-4));
    let cb = 2.0 * zeta * (m * 2.0 * kb).sqrt();
    let comb = |b: f64| (2.0 * b, (lr - ll) * b, (lr * lr + ll * ll) * b);
    let (k, kap, kt) = comb(kb);
    let (c, ckap, ct) = comb(cb);
    let solver = UnbalanceSolver::new(model.as_ref()).unwrap();
    let names: Vec<&str> = solver.points().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["disk", "left", "right"]);
    let positions = [0.0, -ll, lr];
    let rpms = [
        50.0, 500.0, 1000.0, 1300.0, 1700.0, 1764.0, 1764.1, 1800.0, 2500.0, 6000.0,
    ];
    let speeds: Vec<f64> = rpms.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
    let r = unbalance_response(model.as_ref(), &speeds).unwrap();
    let i = c64::new(0.0, 1.0);
    for (si, &w) in speeds.iter().enumerate() {
        let a11 = c64::new(k - m * w * w, w * c);
        let a12 = c64::new(kap, w * ckap);
        let a22 = c64::new(kt - (id - ip) * w * w, w * ct);
        let f = e * (m * w * w);
        let det = a11 * a22 - a12 * a12;
        let (z, psi) = (f * a22 / det, -(f * a12) / det);
        for (p, s) in positions.iter().enumerate() {
            let zs = z + psi * *s;
            let got = r.response[si][p];
            let at = format!("{} at {} rpm", names[p], rpms[si]);
            check(
                &format!("{at} x"),
                (got.x.amplitude, got.x.phase_deg),
                lag(zs),
            );
            check(
                &format!("{at} y"),
                (got.y.amplitude, got.y.phase_deg),
                lag(-(i * zs)),
            );
            // A circular forward orbit: semi-axes equal |z_s|.
            assert!((got.major() / zs.norm() - 1.0).abs() <= REL, "{at}");
            assert!((got.minor() / zs.norm() - 1.0).abs() <= 1e-6, "{at}");
        }
    }
    // At rest: amplitude 0, phase the static limit (-arg(e_a + i e_b) = 315 deg for x).
    let rest = solver.response(0.0).unwrap();
    assert_eq!(rest[0].x.amplitude, 0.0);
    assert!(dphase(rest[0].x.phase_deg, 315.0).abs() < 1e-9);
    assert!(dphase(rest[0].y.phase_deg, 45.0).abs() < 1e-9);
}

/// A rigid rotor with its disk centred between two equal bearings (no x-tilt coupling:
/// `L_r K_r - L_l K_l = 0`), bearing stiffness `k_x`, `k_y` and damping `c_x`, `c_y` each.
fn centred(kx: f64, ky: f64, cx: f64, cy: f64) -> Box<dyn Model> {
    let toml = format!(
        r#"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
eccentricity = [1.0e-4, 0.5e-4]
speed_rpm = 0.0

[[bearings]]
name = "left"
position = -0.5
law = {{ type = "linear", k = [{kx:e}, {ky:e}, 1.0e8], c = [{cx:e}, {cy:e}, 1.0e4] }}

[[bearings]]
name = "right"
position = 0.5
law = {{ type = "linear", k = [{kx:e}, {ky:e}, 1.0e8], c = [{cx:e}, {cy:e}, 1.0e4] }}
"#
    );
    let c: RigidRotorConfig = toml::from_str(&toml).unwrap();
    c.build(&[]).unwrap()
}

/// Asymmetric supports: x and y each a one-DOF closed form, the orbit an ellipse whose
/// semi-axes follow from the two amplitudes and their phase difference.
#[test]
fn asymmetric_rotor_closed_form_ellipse() {
    let (m, kx, ky, cx, cy): (f64, f64, f64, f64, f64) = (5670.0, 1e8, 1.6e8, 2.0e4, 3.0e4);
    let model = centred(kx, ky, cx, cy);
    let (ea, eb) = (1e-4, 0.5e-4);
    let rpms = [
        100.0, 1000.0, 1700.0, 1790.0, 2000.0, 2260.0, 2400.0, 5000.0,
    ];
    let speeds: Vec<f64> = rpms.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
    let r = unbalance_response(model.as_ref(), &speeds).unwrap();
    let mut most_elliptic: f64 = 1.0;
    for (si, &w) in speeds.iter().enumerate() {
        // F_x = m W^2 (e_a cos - e_b sin) = Re(m W^2 (e_a + i e_b) e^{iWt});
        // F_y = m W^2 (e_a sin + e_b cos) = Re(m W^2 (e_b - i e_a) e^{iWt}).
        let f = m * w * w;
        let x = c64::new(f * ea, f * eb) / c64::new(2.0 * kx - m * w * w, 2.0 * w * cx);
        let y = c64::new(f * eb, -f * ea) / c64::new(2.0 * ky - m * w * w, 2.0 * w * cy);
        let ((ax, px), (ay, py)) = (lag(x), lag(y));
        let d = (px - py).to_radians();
        let major = ((ax * ax + ay * ay) / 2.0
            + (((ax * ax - ay * ay) / 2.0).powi(2) + (ax * ay * d.cos()).powi(2)).sqrt())
        .sqrt();
        for p in 0..3 {
            // Tilts are not excited: the bearings move with the disk.
            let got = r.response[si][p];
            let at = format!("{} at {} rpm", r.points[p], rpms[si]);
            check(
                &format!("{at} x"),
                (got.x.amplitude, got.x.phase_deg),
                (ax, px),
            );
            check(
                &format!("{at} y"),
                (got.y.amplitude, got.y.phase_deg),
                (ay, py),
            );
            assert!((got.major() / major - 1.0).abs() <= REL, "{at}");
            most_elliptic = most_elliptic.max(got.major() / got.minor());
        }
    }
    assert!(
        most_elliptic > 2.0,
        "the orbit should be an ellipse: {most_elliptic}"
    );
}

/// Isotropic supports on the centred rotor: the unbalance excites the translational mode only
/// (`m x'' + 2 c x' + 2 k x = m e W^2 cos`), a single mode of damping ratio
/// `zeta = 2 c / (2 sqrt(2 k m))`. AF by the half-power method equals the closed form's
/// `N_c / (N_2 - N_1)` (half-power points by bisection on `e r^2 / |1 - r^2 + 2 i zeta r|`) to
/// 1e-7, and 1/(2 zeta) to the half-power method's own error on an unbalance response, which is
/// `AF 2 zeta - 1 = -4 zeta^2 + O(zeta^4)` (computed: -4.0e-4 at zeta = 0.01): bounded by 5 zeta^2.
#[test]
fn single_mode_amplification_factor() {
    let (m, k, zeta): (f64, f64, f64) = (5670.0, 1e8, 0.01);
    let c = zeta * (2.0 * k * m).sqrt();
    let model = centred(k, k, c, c);
    let solver = UnbalanceSolver::new(model.as_ref()).unwrap();
    let speeds: Vec<f64> = (0..=300)
        .map(|i| units::rpm_to_rad_s(10.0 * i as f64))
        .collect();
    let r = solver.sweep(&speeds).unwrap();
    let peaks = solver.peaks(&r, 0).unwrap();
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    let wn = (2.0 * k / m).sqrt();
    let e = (1e-4f64).hypot(0.5e-4);
    let amp = |w: f64| {
        let r = w / wn;
        e * r * r / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
    };
    let wp = wn / (1.0 - 2.0 * zeta * zeta).sqrt();
    let level = amp(wp) / 2f64.sqrt();
    let bisect = |mut below: f64, mut above: f64| {
        for _ in 0..200 {
            let mid = 0.5 * (below + above);
            if amp(mid) < level {
                below = mid;
            } else {
                above = mid;
            }
        }
        0.5 * (below + above)
    };
    let (n1, n2) = (bisect(0.5 * wn, wp), bisect(2.0 * wn, wp));
    let exact = wp / (n2 - n1);
    let p = peaks[0];
    let af = p.amplification_factor.unwrap();
    println!(
        "N_c {:.6} rpm (closed form {:.6}), AF {af:.9}, closed-form half-power AF {exact:.9}, 1/(2 zeta) {}",
        units::rad_s_to_rpm(p.speed),
        units::rad_s_to_rpm(wp),
        0.5 / zeta
    );
    assert!((p.speed / wp - 1.0).abs() < 1e-7);
    assert!((p.amplitude / amp(wp) - 1.0).abs() < 1e-9);
    assert!((p.lower.speed().unwrap() / n1 - 1.0).abs() < 1e-9);
    assert!((p.upper.speed().unwrap() / n2 - 1.0).abs() < 1e-9);
    assert!((af / exact - 1.0).abs() < 1e-7, "{af} vs {exact}");
    assert!((af * 2.0 * zeta - 1.0).abs() < 5.0 * zeta * zeta, "{af}");
}
