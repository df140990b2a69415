//! Issue 12, verdicts and results that tell the truth, end to end through the `whirl` binary:
//! an unstable rotor is reported growing and every linear analysis of it warns (summary.json
//! `unstable` and `warnings`, stderr); a speed whose unbalance underflows writes no NaN; the
//! frequency response reports refined peaks; a negative speed has the same critical speeds.

use serde_json::Value;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

/// Runs `config` (text) in a fresh directory; the output, `summary.json` (Null if none) and
/// the directory (kept alive).
fn run(config: &str) -> (Output, Value, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let out = Command::new(BIN)
        .args(["run", "c.toml", "--out", "out", "--no-plots"])
        .current_dir(dir.path())
        .output()
        .expect("the whirl binary runs");
    let summary = std::fs::read_to_string(dir.path().join("out/summary.json"))
        .map(|t| serde_json::from_str(&t).expect("summary.json parses"))
        .unwrap_or(Value::Null);
    (out, summary, dir)
}

/// The Table 1 rotor at `speed_rpm` with bearing law `law` (inline table text) on both.
fn rotor(speed_rpm: &str, law: &str) -> String {
    format!(
        r#"[model]
type = "rigid_rotor"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
eccentricity = [1.0e-4, 1.0e-4]
center_of_mass = [0.0, 0.0, 0.33]
speed_rpm = {speed_rpm}
damping_ratio = 0.005

[[model.bearings]]
name = "left"
position = -0.33
law = {law}

[[model.bearings]]
name = "right"
position = 0.67
law = {law}
"#
    )
}

const LINEAR: &str = r#"{ type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }"#;
/// The issue's cross-coupled bearing (follower stiffness 5e8 N/m, five times the direct one).
const CROSS_COUPLED: &str =
    r#"{ type = "linear", k = [[1.0e8, 5.0e8, 0], [-5.0e8, 1.0e8, 0], [0, 0, 1.0e8]] }"#;

const ANALYSES: &str = r#"
[[analyses]]
name = "orbit"
type = "time_response"
t_end = 1.0
output_step = 1.0e-3
initial_state = { type = "rest" }
solver = { type = "dopri5", rtol = 1.0e-9, atol = 1.0e-12 }

[[analyses]]
name = "campbell"
type = "campbell"
speeds_rpm = { start = 0.0, stop = 2000.0, step = 500.0 }

[[analyses]]
name = "hr"
type = "harmonic_response"
"#;

/// Before: x reached 1e110 m and the verdict read "periodic, 1 point(s) per revolution cycle",
/// exit 0, no warning. Now: growing, at the rate of the unstable eigenvalue (an independent
/// computation: the eigen-solve of the linear analyses against the time integration's
/// Poincare section), and all three analyses warn.
#[test]
fn an_unstable_rotor_is_growing_and_its_linear_analyses_warn() {
    let (out, s, _dir) = run(&(rotor("1000.0", CROSS_COUPLED) + ANALYSES));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let a = &s["analyses"];
    let verdict = &a["orbit"]["verdict"];
    assert_eq!(verdict["kind"], "growing", "{verdict}");
    // At 1000 rpm, the largest real part of the eigenvalues.
    let hr_unstable = a["hr"]["unstable"].as_array().expect("hr unstable");
    assert!(!hr_unstable.is_empty());
    let re = hr_unstable
        .iter()
        .map(|u| u["eigenvalue_real_per_s"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((hr_unstable[0]["speed_rpm"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    let rate = verdict["rate_per_s"].as_f64().unwrap();
    println!("growth rate {rate} 1/s, largest Re(lambda) {re} 1/s");
    assert!((rate / re - 1.0).abs() < 0.01, "{rate} vs {re}");
    assert!(verdict["factor"].as_f64().unwrap() > 1e90);
    // Campbell: unstable at every listed speed; the 1000 rpm entry is the harmonic response's.
    let c_unstable = a["campbell"]["unstable"].as_array().unwrap();
    let speeds: Vec<f64> = c_unstable
        .iter()
        .map(|u| u["speed_rpm"].as_f64().unwrap())
        .collect();
    for rpm in [0.0, 500.0, 1000.0, 1500.0, 2000.0] {
        assert!(
            speeds.iter().any(|s| (s - rpm).abs() < 1e-6),
            "{rpm}: {speeds:?}"
        );
    }
    for name in ["orbit", "campbell", "hr"] {
        let w = a[name]["warnings"].as_array().unwrap();
        assert_eq!(w.len(), 1, "{name}: {w:?}");
        assert!(
            stderr.contains(&format!("warning: {name}: ")),
            "{name}: {stderr}"
        );
        assert!(stdout.contains("  warning: "), "{stdout}");
    }
    assert!(a["hr"]["warnings"][0]
        .as_str()
        .unwrap()
        .contains("not what the system does"));
}

/// The same analyses on the stable rotor: no `unstable` entries, no warnings, not growing
/// (so the test above cannot pass by warning about everything).
#[test]
fn a_stable_rotor_has_no_instability_warnings() {
    let (out, s, _dir) = run(&(rotor("1000.0", LINEAR) + ANALYSES));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("warning"), "{stderr}");
    let a = &s["analyses"];
    for name in ["campbell", "hr"] {
        assert_eq!(a[name]["unstable"], Value::Array(vec![]), "{name}");
    }
    for name in ["orbit", "campbell", "hr"] {
        assert_eq!(a[name]["warnings"], Value::Array(vec![]), "{name}");
    }
    assert_ne!(a["orbit"]["verdict"]["kind"], "growing");
}

/// Before: `speed_rpm = 1e-308` wrote NaN and inf into hr.csv and hr_orbit.csv (the period of
/// the unbalance, 2 pi / Omega, overflows) with exit 0. The unbalance force m e Omega^2
/// underflows to exactly 0 there: the steady state is rest, A_max = 0, and nothing
/// non-finite is written.
#[test]
fn a_vanishing_speed_writes_no_nan() {
    let text =
        rotor("1e-308", LINEAR) + "\n[[analyses]]\nname = \"hr\"\ntype = \"harmonic_response\"\n";
    let (out, s, dir) = run(&text);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["hr.csv", "hr_amax.csv", "hr_orbit.csv", "summary.json"] {
        let t = std::fs::read_to_string(dir.path().join("out").join(f)).unwrap();
        let lower = t.to_lowercase();
        assert!(
            !lower.contains("nan") && !lower.contains("inf"),
            "{f}:\n{t}"
        );
    }
    for p in ["disk", "left", "right"] {
        assert_eq!(s["analyses"]["hr"]["amax"][p].as_f64(), Some(0.0), "{p}");
    }
}

/// A one-DOF closed form through the whole rotor: bearings symmetric about the disk
/// (s = -0.5, +0.5 m) decouple the x translation from the tilt, and at rest there are no
/// gyroscopic terms, so a base translation X0 sin(w t) drives `m x'' + c x' + k x = m X0 w^2
/// sin(w t)` with k, c the two bearings' sums. Its peak `A_max / X0 = 1 / (2 zeta sqrt(1 -
/// zeta^2))` at `f_n / sqrt(1 - 2 zeta^2)`. At zeta = 1e-4 the half-power width (0.006 Hz) is
/// below the 0.01 Hz grid step: the grid maximum under-reads by about 2x; the reported
/// (refined) peak is within 1e-3.
#[test]
fn frequency_response_reports_refined_peaks() {
    let (m, k_b, c_b): (f64, f64, f64) = (5670.0, 1e8, 106.5);
    let (k, c) = (2.0 * k_b, 2.0 * c_b);
    let zeta = c / (2.0 * (k * m).sqrt());
    let fn_hz = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    let f_peak = fn_hz / (1.0 - 2.0 * zeta * zeta).sqrt();
    let a_peak = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    let text = format!(
        r#"[model]
type = "rigid_rotor"
mass = {m}
diametral_inertia = 3550.0
polar_inertia = 7100.0
center_of_mass = [0.0, 0.0, 0.5]
speed_rpm = 0.0

[[model.bearings]]
name = "left"
position = -0.5
law = {{ type = "linear", k = [{k_b}, {k_b}, {k_b}], c = [{c_b}, {c_b}, {c_b}] }}

[[model.bearings]]
name = "right"
position = 0.5
law = {{ type = "linear", k = [{k_b}, {k_b}, {k_b}], c = [{c_b}, {c_b}, {c_b}] }}

[[excitations]]
type = "base_harmonic"
motion = "translation_x"
amplitude = 1.0e-4
frequency_hz = 10.0

[[analyses]]
name = "fr"
type = "frequency_response"
excitation = 0
frequency_hz = {{ start = 25.005, stop = 34.995, step = 0.01 }}
speeds_rpm = [0.0]
"#
    );
    let (out, s, _dir) = run(&text);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let peaks = s["analyses"]["fr"]["peaks"][0]["points"]["disk"]
        .as_array()
        .expect("disk peaks")
        .clone();
    println!("{stdout}\nzeta {zeta}, closed form {a_peak} at {f_peak} Hz; {peaks:?}");
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    let p = &peaks[0];
    let get = |k: &str| p[k].as_f64().unwrap();
    assert!(
        (get("amax") / a_peak - 1.0).abs() < 1e-3,
        "refined {} vs {a_peak}",
        get("amax")
    );
    assert!((get("frequency_hz") - f_peak).abs() < 1e-5);
    assert!(
        (get("grid_amax") / a_peak - 1.0).abs() > 1e-3,
        "the grid maximum {} is not off: the test would not tell",
        get("grid_amax")
    );
    assert!(get("grid_amax") < 0.7 * a_peak);
    // The report line gives the refined peak too.
    let shown = format!("{:.4e}", get("amax"));
    assert!(stdout.contains(&shown), "{shown} in {stdout}");
}

/// A negative speed spins the other way at the same rate: the same critical speeds (on the
/// |rpm| / 60 line, mirrored), with the same whirl labels. Before: none were found.
#[test]
fn negative_speeds_have_mirrored_critical_speeds() {
    let crit = |range: &str| {
        let text = rotor("1000.0", LINEAR)
            + &format!("\n[[analyses]]\nname = \"c\"\ntype = \"campbell\"\nspeeds_rpm = {range}\n");
        let (out, s, _dir) = run(&text);
        assert_eq!(out.status.code(), Some(0));
        // Every 1x crossing, forward (critical speeds) and backward.
        let c = &s["analyses"]["c"];
        let mut all = c["critical_speeds"].as_array().unwrap().clone();
        all.extend(c["other_1x_crossings"].as_array().unwrap().iter().cloned());
        all.sort_by(|a, b| {
            a["speed_rpm"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["speed_rpm"].as_f64().unwrap())
        });
        all
    };
    let pos = crit("{ start = 100.0, stop = 3000.0, step = 100.0 }");
    let neg = crit("{ start = -3000.0, stop = -100.0, step = 100.0 }");
    assert!(!pos.is_empty());
    assert_eq!(pos.len(), neg.len(), "{pos:?}\n{neg:?}");
    for (p, n) in pos.iter().zip(neg.iter().rev()) {
        let (sp, sn) = (
            p["speed_rpm"].as_f64().unwrap(),
            n["speed_rpm"].as_f64().unwrap(),
        );
        assert!((sp + sn).abs() < 1e-5, "{p} / {n}");
        assert_eq!(p["whirl"], n["whirl"], "{p} / {n}");
        // (Mode numbers are tracked from each run's first speed, 100 and -3000 rpm: they
        // need not agree.)
        assert!((p["frequency_hz"].as_f64().unwrap() - sp / 60.0).abs() < 1e-9);
        assert!((n["frequency_hz"].as_f64().unwrap() - sp / 60.0).abs() < 1e-7);
    }
}

/// The frequency response of the unstable rotor lists the unstable eigenvalues per speed (the
/// same as Campbell's at those speeds) and warns; the stable rotor's does not.
#[test]
fn an_unstable_frequency_response_warns() {
    let analysis = r#"
[[excitations]]
type = "base_harmonic"
motion = "translation_x"
amplitude = 1.0e-4
frequency_hz = 10.0

[[analyses]]
name = "fr"
type = "frequency_response"
excitation = 0
frequency_hz = { start = 1.0, stop = 60.0, step = 0.5 }
speeds_rpm = [500.0, 1000.0]

[[analyses]]
name = "campbell"
type = "campbell"
speeds_rpm = [500.0, 1000.0]
"#;
    let (out, s, _dir) = run(&(rotor("1000.0", CROSS_COUPLED) + analysis));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let a = &s["analyses"];
    assert!(!a["fr"]["unstable"].as_array().unwrap().is_empty());
    assert_eq!(a["fr"]["unstable"], a["campbell"]["unstable"]);
    assert!(stderr.contains("warning: fr: the linear system is unstable at 2 of 2 speeds"));
    let (out, s, _dir) = run(&(rotor("1000.0", LINEAR) + analysis));
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(s["analyses"]["fr"]["unstable"], Value::Array(vec![]));
    assert!(out.stderr.is_empty());
}
