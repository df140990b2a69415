//! The `response_spectrum` analysis end to end (docs/random.md): the points are the rotor's
//! bearings where the model gives them, for the FE rotor too, and with a force excitation
//! beside the base motion (the model is then wrapped, `whirl_core::forced`, and the wrapper
//! passes the positions through).
//!
//! An FE rotor with `base_origin = [0, 3, 0]` (node 0 three metres above the base origin, the
//! shaft along +z) rolls about z, `theta_z = theta0 sin(W t)`. At a point `r = (0, 3, z)` the
//! base acceleration is `alpha x r + w x (w x r)`, whose x component is `-3 alpha_z`: its peak is
//! `3 theta0 W^2` whatever z (sampled every 1 ms at 1 Hz: within `(W dt)^2 / 8 = 5e-6` of it),
//! and the zero-period pseudo-acceleration S_pa(T -> 0) tends to it.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

const CONFIG: &str = r#"
[model]
type = "fe_rotor"
speed_rpm = 0.0
base_origin = [0.0, 3.0, 0.0]
material = { density = 7850.0, youngs_modulus = 2.05e11, shear_modulus = 7.9e10 }

[[model.shaft]]
length = 1.2
outer_diameter = 0.08
elements = 6

[[model.bearings]]
name = "drive_end"
node = 1
law = { type = "linear", k = [5.0e7, 5.0e7, 0.0] }

[[model.bearings]]
name = "free_end"
node = 5
law = { type = "linear", k = [5.0e7, 5.0e7, 0.0] }

[[model.disks]]
name = "disk"
node = 3
mass = 20.0
diametral_inertia = 0.1
polar_inertia = 0.2

[[excitations]]
type = "base_harmonic"
motion = "rotation_z"
amplitude = 0.01
frequency_hz = 1.0

[[excitations]]
type = "harmonic_force"
point = "disk"
direction = "x"
amplitude = 10.0
frequency_hz = 7.0

[[analyses]]
name = "floor"
type = "response_spectrum"
duration = 2.0
time_step = 1.0e-3
damping = 0.05
periods_s = { start = 0.002, stop = 1.0, step = 0.002 }
"#;

#[test]
fn fe_rotor_bearings_are_the_points_at_their_node_positions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cfg = dir.path().join("floor.toml");
    std::fs::write(&cfg, CONFIG).expect("write config");
    let out = dir.path().join("out");
    let r = Command::new(BIN)
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ])
        .output()
        .expect("run whirl");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let s = &summary["analyses"]["floor"];
    let points = s["points"].as_array().expect("points");
    // The nodes of 6 elements over 1.2 m: node 1 at 0.2 m, node 5 at 1.0 m.
    let want = [("drive_end", 0.2), ("free_end", 1.0)];
    assert_eq!(points.len(), 2, "{points:?}");
    for (p, (name, z)) in points.iter().zip(want) {
        assert_eq!(p["name"], name);
        let r: Vec<f64> = p["position_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(r[0], 0.0);
        assert_eq!(r[1], 3.0);
        assert!((r[2] - z).abs() < 1e-12, "{name}: z {}", r[2]);
    }
    let w = std::f64::consts::TAU;
    let peak = 3.0 * 0.01 * w * w;
    for (name, _) in want {
        let a = s["peak_base_acceleration_m_per_s2"][name]["x_m_per_s2"]
            .as_f64()
            .expect("x peak");
        assert!((a - peak).abs() < 1e-5 * peak, "{name}: {a} vs {peak}");
    }
    // The table: S_pa at the shortest period is the peak acceleration (within 1%: T = 2 ms is
    // 1/500 of the 1 s excitation period).
    let text = std::fs::read_to_string(out.join("floor.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    for name in ["drive_end", "free_end"] {
        let i = header
            .iter()
            .position(|h| *h == format!("psa_{name}_x_m_per_s2"))
            .unwrap_or_else(|| panic!("psa_{name}_x_m_per_s2 in {header:?}"));
        assert!(
            (first[i] - peak).abs() < 0.01 * peak,
            "{name}: S_pa(2 ms) {} vs {peak}",
            first[i]
        );
    }
    assert!(!Path::new(&out.join("floor.png")).exists());
}
