//! The plugin crate's models through whirl's solvers and analyses, against closed forms:
//!
//! - the isotropic Jeffcott rotor with a radial Hertzian contact at the disk has an exact
//!   circular synchronous orbit ([`jeffcott_orbit`]): every time integrator started on it stays
//!   on it, the integrators started from the linear steady state converge to it, and harmonic
//!   balance finds it;
//! - the Duffing oscillator: the H = 1 harmonic-balance curve satisfies the first-order
//!   frequency-amplitude relation exactly, and the H = 7 curve's peak lies on the exact backbone
//!   (complete elliptic integral, [`duffing_backbone`]), not on the first-order one.

mod common;
use common::{example, file, run, Csv};
use whirl_custom_plugin::closed_form::{duffing_backbone, jeffcott_orbit};

/// The Jeffcott examples' parameters (examples/jeffcott_*.toml).
const M: f64 = 10.0;
const K: f64 = 1.0e6;
const C: f64 = 300.0;
const ME: f64 = 1.0e-3;
const KC: f64 = 1.0e9;
const GAP: f64 = 1.0e-4;

fn omega() -> f64 {
    2500.0 * std::f64::consts::PI / 30.0
}

fn orbit() -> (f64, f64) {
    jeffcott_orbit(M, K, C, ME, omega(), KC, GAP)
}

/// The largest relative deviation of the disk's radius from `r` over the CSV.
fn radius_error(csv: &Csv, r: f64) -> f64 {
    let (x, y) = (csv.column("x"), csv.column("y"));
    x.iter()
        .zip(&y)
        .map(|(a, b)| (a.hypot(*b) - r).abs() / r)
        .fold(0.0, f64::max)
}

/// Started on the exact orbit, each integrator stays on it for 10 revolutions; the tolerance
/// is a few times what each one's order and step give (measured: dopri5 1.8e-11 and dop853
/// 1.6e-10 at rtol 1e-10; rk4 1.1e-10 at h = 2e-5 s; Newmark's average acceleration 1.1e-6 at
/// the same step, its O((Omega h)^2 / 12) = 2.3e-6 error).
#[test]
fn integrators_stay_on_the_exact_circular_orbit() {
    let (zr, zi) = orbit();
    let r = zr.hypot(zi);
    // Radius 0.1103 mm: in contact (clearance 0.1 mm), inside the linear orbit (0.211 mm).
    assert!(r > 1.1e-4 && r < 1.11e-4, "{r}");
    let w = omega();
    let state = format!(
        "initial_state = {{ type = \"state\", q = [{zr:e}, {zi:e}], qd = [{:e}, {:e}] }}",
        -w * zi,
        w * zr
    );
    for (solver, tol) in [
        ("dopri5", 1e-9),
        ("dop853", 1e-9),
        ("rk4", 1e-9),
        ("newmark", 5e-6),
    ] {
        let text = std::fs::read_to_string(example(&format!("jeffcott_time_{solver}.toml")))
            .expect("example")
            .replace("initial_state = { type = \"linear_steady_state\" }", &state)
            .replace("t_end = 1.2 ", "t_end = 0.24 ")
            .replace("output_from = 0.96 ", "output_from = 0.0 ");
        let files = run(&text);
        let csv = Csv::parse(file(&files, "orbit.csv"));
        assert!(csv.rows.len() > 5000, "{solver}: {} rows", csv.rows.len());
        let e = radius_error(&csv, r);
        println!("{solver}: max |r - r_exact| / r_exact = {e:.3e}");
        assert!(e < tol, "{solver}: {e:e} >= {tol:e}");
    }
}

/// The examples as shipped: from the linear steady state (outside the ring, radius 0.211 mm)
/// into the contact orbit; after 40 revolutions the transient is exp(-c t / 2 m) (r_lin - r) / r
/// = 5.2e-7 of the radius (measured: 5.4e-7, 1.1e-6 with Newmark's own error).
#[test]
fn integrators_converge_to_the_exact_circular_orbit() {
    let r = {
        let (a, b) = orbit();
        a.hypot(b)
    };
    for solver in ["dopri5", "dop853", "rk4", "newmark"] {
        let text = std::fs::read_to_string(example(&format!("jeffcott_time_{solver}.toml")))
            .expect("example");
        let files = run(&text);
        let e = radius_error(&Csv::parse(file(&files, "orbit.csv")), r);
        println!("{solver}: window max |r - r_exact| / r_exact = {e:.3e}");
        let tol = if solver == "newmark" { 3e-6 } else { 1e-6 };
        assert!(e < tol, "{solver}: {e:e}");
    }
}

/// Harmonic balance at 2500 rpm is the exact orbit (the contact force on a circle has no
/// higher harmonic) to the Newton tolerance; the continuations in speed and in the ring's
/// clearance follow the closed form.
#[test]
fn harmonic_balance_finds_the_exact_circular_orbit() {
    let (zr, zi) = orbit();
    let r = zr.hypot(zi);
    let files = run(&std::fs::read_to_string(example("jeffcott_harmonic_balance.toml")).unwrap());
    let point = Csv::parse(file(&files, "hb_point.csv"));
    for col in [
        "amax_disk",
        "amax_ring",
        "max_abs_x",
        "max_abs_y",
        "amp_x_h1",
        "amp_y_h1",
    ] {
        let v = point.column(col)[0];
        assert!((v - r).abs() <= 1e-10 * r, "{col}: {v:e} vs {r:e}");
    }
    for col in ["amp_x_h0", "amp_x_h2", "amp_x_h3"] {
        assert!(point.column(col)[0] <= 1e-12 * r, "{col}");
    }
    // The continuation: below contact onset the linear circle, above it the closed form.
    let sweep = Csv::parse(file(&files, "hb_speed.csv"));
    let (rpm, amax) = (sweep.column("speed_rpm"), sweep.column("amax_disk"));
    let mut checked = 0;
    for (n, a) in rpm.iter().zip(&amax) {
        if *n >= 2900.0 {
            continue; // the last point may overshoot the range
        }
        let w = n * std::f64::consts::PI / 30.0;
        let (zr, zi) = jeffcott_orbit(M, K, C, ME, w, KC, GAP);
        let re = zr.hypot(zi);
        assert!((a - re).abs() <= 1e-9 * re, "{n} rpm: {a:e} vs {re:e}");
        checked += 1;
    }
    assert!(checked > 20, "{checked}");
    assert!(amax.iter().any(|a| *a < GAP) && amax.iter().any(|a| *a > GAP));
    // The continuation in the law's clearance (a named parameter of the model, `ring.clearance`,
    // the first column): the closed form at each clearance, in contact and beyond it.
    let sweep = Csv::parse(file(&files, "hb_clearance.csv"));
    assert!(
        sweep.header[0].starts_with("ring_clearance"),
        "{:?}",
        sweep.header
    );
    let amax = sweep.column("amax_disk");
    for (row, a) in sweep.rows.iter().zip(&amax) {
        let (zr, zi) = jeffcott_orbit(M, K, C, ME, omega(), KC, row[0]);
        let re = zr.hypot(zi);
        assert!(
            (a - re).abs() <= 1e-9 * re,
            "clearance {}: {a:e} vs {re:e}",
            row[0]
        );
    }
    assert!(sweep.rows.len() > 20 && sweep.rows.iter().any(|r| r[0] > 2.2e-4));
}

/// The linear Jeffcott (no ring): the harmonic response's unbalance circle is
/// m e W^2 / |k - m W^2 + i c W|.
#[test]
fn harmonic_response_is_the_linear_unbalance_circle() {
    let files = run(&std::fs::read_to_string(example("jeffcott_harmonic_response.toml")).unwrap());
    let s: serde_json::Value = serde_json::from_str(file(&files, "summary.json")).unwrap();
    let w = omega();
    let r = ME * w * w / (K - M * w * w).hypot(C * w);
    let h = &s["analyses"]["steady"]["harmonics"][0];
    assert_eq!(h["source"], "unbalance");
    for d in ["x", "y"] {
        let a = h["dofs"][d]["amplitude_m"].as_f64().unwrap();
        assert!((a - r).abs() <= 1e-12 * r, "{d}: {a:e} vs {r:e}");
    }
}

/// Duffing, F = 1e-3 N, c = 1e-3 N s/m, m = k = k3 = 1: with H = 1 every point of the curve
/// satisfies the first-order relation `[(k - m w^2 + 3/4 k3 A^2)^2 + (c w)^2] A^2 = F^2` (exact
/// for one harmonic: the AFT of a cubic is exact with N >= 4H + 1); at the peak the relation
/// puts w within `|w^2 - w_1(A)^2| <= F / (m A)` of the first-order backbone w_1. With H = 7 the
/// peak lies within that band of the exact backbone (elliptic integral) and outside it for the
/// first-order one: the two differ by 3 eps^2 A^4 / 256 in w (O(A^4); 7.2e-3 in w^2 at
/// A = 0.83), six times the band.
#[test]
fn duffing_peak_lies_on_the_exact_backbone() {
    let (m, k, k3, c, f) = (1.0, 1.0, 1.0, 1e-3, 1e-3);
    let first_order = |a: f64| (k + 0.75 * k3 * a * a) / m;
    let files = run(&std::fs::read_to_string(example("duffing_harmonic_balance.toml")).unwrap());
    let curve = |name: &str| {
        let csv = Csv::parse(file(&files, &format!("{name}.csv")));
        let w: Vec<f64> = csv
            .column("frequency_hz")
            .iter()
            .map(|h| 2.0 * std::f64::consts::PI * h)
            .collect();
        (w, csv.column("max_abs_x"))
    };
    let (w1, a1) = curve("hb1");
    assert!(w1.len() > 50);
    for (w, a) in w1.iter().zip(&a1) {
        let lhs = ((k - m * w * w + 0.75 * k3 * a * a).powi(2) + (c * w).powi(2)) * a * a;
        assert!(
            (lhs - f * f).abs() <= 1e-8 * f * f,
            "w = {w}, A = {a}: {lhs:e} vs {:e}",
            f * f
        );
    }
    let peak = |w: &[f64], a: &[f64]| {
        let i = (0..a.len()).max_by(|&i, &j| a[i].total_cmp(&a[j])).unwrap();
        (w[i], a[i])
    };
    let (wp, ap) = peak(&w1, &a1);
    assert!(ap > 0.8, "{ap}");
    assert!((wp * wp - first_order(ap)).abs() <= f / (m * ap));
    let (w7, a7) = curve("hb7");
    let (wp, ap) = peak(&w7, &a7);
    let band = f / (m * ap);
    let exact = duffing_backbone(m, k, k3, ap);
    println!(
        "H = 7 peak: A = {ap}, w = {wp}; exact backbone {exact}, first order {}",
        first_order(ap).sqrt()
    );
    assert!((wp * wp - exact * exact).abs() <= band);
    assert!((wp * wp - first_order(ap)).abs() > 3.0 * band);
}

/// The linear part of the Jeffcott (the ring has no linear stiffness, no gyroscopic terms):
/// Campbell's two modes are the damped shaft mode at every speed,
/// `f = sqrt(k/m - (c/2m)^2) / 2 pi`, `zeta = c / (2 sqrt(k m))`; the force frequency response
/// of the ring-less rotor peaks at `w = sqrt(k/m - c^2/(2 m^2))` with
/// `A / F = 1 / (c sqrt(k/m - c^2/(4 m^2)))`, the same at rest and at 2500 rpm.
#[test]
fn campbell_and_frequency_response_are_the_damped_shaft_mode() {
    let two_pi = 2.0 * std::f64::consts::PI;
    let files = run(&std::fs::read_to_string(example("jeffcott_campbell.toml")).unwrap());
    let csv = Csv::parse(file(&files, "campbell.csv"));
    let f = (K / M - (C / (2.0 * M)).powi(2)).sqrt() / two_pi;
    let zeta = C / (2.0 * (K * M).sqrt());
    assert_eq!(csv.rows.len(), 61);
    for col in ["f1_hz", "f2_hz"] {
        for v in csv.column(col) {
            assert!((v - f).abs() <= 1e-12 * f, "{col}: {v} vs {f}");
        }
    }
    for v in csv.column("zeta_1") {
        assert!((v - zeta).abs() <= 1e-12 * zeta, "{v} vs {zeta}");
    }
    let files = run(&std::fs::read_to_string(example("jeffcott_frequency_response.toml")).unwrap());
    let s: serde_json::Value = serde_json::from_str(file(&files, "summary.json")).unwrap();
    let peaks = s["analyses"]["sweep"]["peaks"].as_array().unwrap();
    assert_eq!(peaks.len(), 2);
    let wp = (K / M - C * C / (2.0 * M * M)).sqrt();
    let ap = 1.0 / (C * (K / M - C * C / (4.0 * M * M)).sqrt());
    for p in peaks {
        let d = &p["points"]["disk"][0];
        let (fh, a) = (
            d["frequency_hz"].as_f64().unwrap(),
            d["amax"].as_f64().unwrap(),
        );
        assert!(
            (fh * two_pi - wp).abs() <= 1e-6 * wp,
            "{fh} Hz vs {}",
            wp / two_pi
        );
        assert!((a - ap).abs() <= 1e-9 * ap, "{a:e} vs {ap:e}");
    }
}
