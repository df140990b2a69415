//! The everyday rotordynamics analyses of issue 15 items 3-4 through the `whirl` binary:
//! the MAC-tracked Campbell diagram with log decrements, critical speeds (forward 1x
//! crossings) and unstable modes (`examples/campbell_tracked.toml`), mode shapes
//! (`examples/mode_shapes.toml`, against Table 2's closed form) and the undamped critical
//! speed map (`examples/critical_speed_map.toml`, against the rigid rotor's closed form).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn example_text(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    std::fs::read_to_string(p).expect("example")
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the config contains {from:?}");
    text.replacen(from, to, 1)
}

fn run_config(config: &str) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let out = Command::new(BIN)
        .args(["run", "c.toml", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .expect("the whirl binary runs");
    (dir, out)
}

fn run_ok(config: &str) -> tempfile::TempDir {
    let (dir, out) = run_config(config);
    assert!(
        out.status.success(),
        "whirl failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

/// Exit 1 with one line containing every needle, nothing written.
fn expect_error(config: &str, needles: &[&str]) {
    let (dir, out) = run_config(config);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "expected {n:?} in: {}", lines[0]);
    }
    assert!(!dir.path().join("out").exists(), "nothing written");
}

/// A CSV file as its header and rows of cells.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(lines.next().unwrap());
    (header, lines.map(split).collect())
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn f(cell: &str) -> f64 {
    cell.parse()
        .unwrap_or_else(|_| panic!("not a number: {cell:?}"))
}

fn summary(dir: &Path, name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/summary.json")).expect("summary.json");
    let s: serde_json::Value = serde_json::from_str(&text).expect("summary.json parses");
    s["analyses"][name].clone()
}

/// The long CSV repeats the wide one row by row, with log_dec = 2 pi zeta / sqrt(1 - zeta^2);
/// critical speeds are forward crossings of the 1x line (f = rpm / 60 there), the backward
/// ones are listed apart; two tracked modes cross (their order swaps) and each tracked curve
/// stays continuous (no jump between neighbouring speeds larger than the largest slope seen
/// away from it allows); the cross-coupled bearing makes a forward mode unstable, and that is
/// flagged in the long CSV, summary.json and the report.
#[test]
fn tracked_campbell_with_log_decrement_critical_speeds_and_instability() {
    let dir = run_ok(&example_text("campbell_tracked.toml"));
    let out = dir.path().join("out");
    for f in [
        "campbell.csv",
        "campbell_long.csv",
        "campbell.svg",
        "campbell_stability.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let (wh, wide) = csv(&out.join("campbell.csv"));
    let (lh, long) = csv(&out.join("campbell_long.csv"));
    assert_eq!(
        lh,
        [
            "speed_rpm",
            "mode",
            "frequency_hz",
            "whirl",
            "zeta",
            "log_dec",
            "stability"
        ]
    );
    let nmodes = wh.iter().filter(|h| h.ends_with("_hz")).count();
    assert_eq!(nmodes, 5);
    assert_eq!(long.len(), wide.len() * nmodes, "every mode at every speed");
    let mut unstable_rows = 0;
    for r in &long {
        let (rpm, k) = (f(&r[0]), &r[1]);
        let w = wide.iter().find(|w| f(&w[0]) == rpm).unwrap();
        assert_eq!(r[2], w[col(&wh, &format!("f{k}_hz"))]);
        assert_eq!(r[3], w[col(&wh, &format!("whirl_{k}"))]);
        assert_eq!(r[5], w[col(&wh, &format!("log_dec_{k}"))]);
        let (z, d) = (f(&r[4]), f(&r[5]));
        let expected = 2.0 * PI * z / (1.0 - z * z).sqrt();
        assert!(
            (d - expected).abs() <= 1e-9 * expected.abs().max(1e-12),
            "{r:?}"
        );
        if d < 0.0 {
            assert_eq!(r[6], "unstable", "{r:?}");
            unstable_rows += 1;
        }
    }
    assert!(
        unstable_rows > 0,
        "the cross-coupled bearing destabilises a mode"
    );
    let s = summary(dir.path(), "campbell");
    let crit = s["critical_speeds"].as_array().unwrap();
    let other = s["other_1x_crossings"].as_array().unwrap();
    assert!(!crit.is_empty() && !other.is_empty(), "{crit:?} {other:?}");
    assert!(crit.iter().all(|c| c["whirl"] == "forward"), "{crit:?}");
    assert!(other.iter().all(|c| c["whirl"] != "forward"), "{other:?}");
    let unstable = s["unstable_modes"].as_array().unwrap();
    assert!(!unstable.is_empty());
    assert!(unstable
        .iter()
        .all(|u| u["min_log_dec"].as_f64().unwrap() < 0.0));
    // Tracked curves: continuous, and at least one pair crosses.
    let track = |k: usize| -> Vec<f64> {
        let c = col(&wh, &format!("f{k}_hz"));
        wide.iter().map(|w| f(&w[c])).collect()
    };
    for k in 1..=nmodes {
        let t = track(k);
        let steps: Vec<f64> = t.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
        let mut sorted = steps.clone();
        sorted.sort_by(f64::total_cmp);
        let typical = sorted[sorted.len() * 9 / 10];
        let worst = sorted[sorted.len() - 1];
        assert!(
            worst < 3.0 * typical + 1e-9,
            "mode {k}: a jump of {worst} Hz (typical {typical})"
        );
    }
    let mut crossings = 0;
    for a in 1..=nmodes {
        for b in a + 1..=nmodes {
            let (ta, tb) = (track(a), track(b));
            let d: Vec<f64> = ta.iter().zip(&tb).map(|(x, y)| x - y).collect();
            crossings += d.windows(2).filter(|p| p[0] * p[1] < 0.0).count();
        }
    }
    assert!(crossings > 0, "no two tracked modes cross");
}

/// Undamped shapes of the paper's rotor at rest: the frequencies of Table 2's closed form;
/// every mode normalised (largest displacement 1, phase 0 there); at 1000 rpm the disk whirls
/// in its mode's direction.
#[test]
fn mode_shapes_normalised_with_table2_frequencies_and_whirl() {
    let text = edit(
        &example_text("mode_shapes.toml"),
        "modes = 5",
        "modes = 5\ndamped = false",
    );
    let dir = run_ok(&text);
    let out = dir.path().join("out");
    assert!(out.join("shapes_1.svg").exists() && out.join("shapes_2.png").exists());
    let (h, rows) = csv(&out.join("shapes.csv"));
    let c = |n: &str| col(&h, n);
    let table2 = [18.230170, 18.230170, 29.891217, 30.970187, 30.970187];
    let at_rest: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| f(&r[c("speed_rpm")]) == 0.0)
        .collect();
    assert_eq!(at_rest.len(), 5 * 3, "5 modes x (disk, left, right)");
    for k in 1..=5 {
        let r = at_rest
            .iter()
            .find(|r| r[c("mode")] == k.to_string())
            .unwrap();
        let fk = f(&r[c("frequency_hz")]);
        assert!((fk - table2[k - 1]).abs() < 2e-6 * fk, "mode {k}: {fk}");
    }
    for speed in ["0", "1000"] {
        for k in 1..=5 {
            let mine: Vec<&Vec<String>> = rows
                .iter()
                .filter(|r| r[c("speed_rpm")] == speed && r[c("mode")] == k.to_string())
                .collect();
            let (mut top, mut phase) = (0.0, 0.0);
            for r in &mine {
                for (a, p) in [("amp_x_norm", "phase_x_deg"), ("amp_y_norm", "phase_y_deg")] {
                    if f(&r[c(a)]) > top {
                        top = f(&r[c(a)]);
                        phase = f(&r[c(p)]);
                    }
                }
            }
            assert!(
                (top - 1.0).abs() < 1e-12 && phase.abs() < 1e-9,
                "{speed} rpm mode {k}: {top} {phase}"
            );
            if speed == "1000" {
                let disk = mine.iter().find(|r| r[c("point")] == "disk").unwrap();
                let whirl = &disk[c("mode_whirl")];
                if whirl != "none" {
                    assert_eq!(&disk[c("point_whirl")], whirl, "mode {k}");
                }
            }
        }
    }
}

/// The symmetric rotor of the example (m = 100 kg, Idd = 4, Ipd = 2 kg m^2, bearings at
/// +-0.5 m): forward critical speeds bounce sqrt(2 k / m) and rocking
/// sqrt(2 k L^2 / (Idd - Ipd)) at every stiffness, to 1e-9.
#[test]
fn critical_speed_map_matches_the_closed_form() {
    let dir = run_ok(&example_text("critical_speed_map.toml"));
    let out = dir.path().join("out");
    assert!(out.join("ucs.svg").exists());
    let (h, rows) = csv(&out.join("ucs.csv"));
    assert_eq!(
        h,
        [
            "bearing_stiffness_n_per_m",
            "critical_1_rpm",
            "critical_2_rpm"
        ]
    );
    assert_eq!(rows.len(), 60);
    let rpm = |w: f64| w * 60.0 / (2.0 * PI);
    for r in &rows {
        let k = f(&r[0]);
        let bounce = rpm((2.0 * k / 100.0).sqrt());
        let rocking = rpm((2.0 * k * 0.25 / (4.0 - 2.0)).sqrt());
        assert!(
            (f(&r[1]) - bounce).abs() < 1e-9 * bounce,
            "{r:?} vs {bounce}"
        );
        assert!(
            (f(&r[2]) - rocking).abs() < 1e-9 * rocking,
            "{r:?} vs {rocking}"
        );
    }
    assert!((f(&rows[0][0]) - 1e4).abs() < 1e-6 && (f(&rows[59][0]) - 1e9).abs() < 1e-3);
    let s = summary(dir.path(), "ucs");
    let b = &s["bearings"][0];
    assert_eq!(b["name"], "left");
    assert_eq!(b["k_xx_n_per_m"].as_f64(), Some(2.0e6));
    let at = b["critical_rpm_at_k_xx"][0].as_f64().unwrap();
    assert!((at - rpm((2.0 * 2.0e6 / 100.0f64).sqrt())).abs() < 1e-6);
}

#[test]
fn bad_input_is_one_line_naming_the_field() {
    let ucs = example_text("critical_speed_map.toml");
    expect_error(
        &edit(
            &ucs,
            "stiffness_n_per_m = [1.0e4, 1.0e9]",
            "stiffness_n_per_m = [1.0e9, 1.0e4]",
        ),
        &["analyses[0].stiffness_n_per_m", "0 < k_min < k_max"],
    );
    expect_error(
        &edit(&ucs, "points = 60", "points = 1"),
        &["analyses[0].points", "2 to 10000"],
    );
    let shapes = example_text("mode_shapes.toml");
    expect_error(
        &edit(
            &shapes,
            "speeds_rpm = [0.0, 1000.0]",
            "speeds_rpm = { start = 0.0, stop = 2000.0, step = 10.0 }",
        ),
        &["analyses[0].speeds_rpm", "201 speeds: give 1 to 20"],
    );
    expect_error(
        &edit(&shapes, "modes = 5", "modes = 0"),
        &["analyses[0].modes", "give 1 to 100"],
    );
}
