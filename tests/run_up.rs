//! The `run_up` analysis end to end (docs/run-up.md): `examples/run_up.toml` and
//! `examples/coast_down.toml` through the binary.
//!
//! - Well below the critical (600 to 1300 rpm, quasi-static, past the start transient) the tracked 1x
//!   amplitude is the steady unbalance response within 1 % and the phase lag within 1 degree;
//! - passing the critical, the tracked peak is below the steady one and comes later in the sense
//!   of the sweep: above the steady critical speed on the run-up, below it on the coast-down
//!   (Lewis 1932);
//! - the history's speed column is the profile (linear: 2500 rpm t / 10 s; the coast-down
//!   2500 exp(-t b / I_p) rpm) to 1e-9 relative;
//! - bad input is one line naming the field.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("{name} in {h:?}"))
}

fn run(dir: &Path, example_name: &str) {
    let o = Command::new(BIN)
        .args([
            "run",
            example(example_name).to_str().unwrap(),
            "--out",
            "out",
            "--no-plots",
        ])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn run_up_and_coast_down_examples() {
    for (ex, name, sense) in [
        ("run_up.toml", "run_up", 1.0),
        ("coast_down.toml", "coast_down", -1.0),
    ] {
        let dir = tempfile::tempdir().unwrap();
        run(dir.path(), ex);
        let out = dir.path().join("out");
        // The speed column follows the profile.
        let (h, rows) = table(&out.join(format!("{name}.csv")));
        let (it, is) = (col(&h, "t_s"), col(&h, "speed_rpm"));
        for r in rows.iter().step_by(997) {
            let expect = if sense > 0.0 {
                2500.0 * r[it] / 10.0
            } else {
                2500.0 * (-r[it] * 1400.0 / 7100.0).exp()
            };
            assert!((r[is] - expect).abs() <= 1e-9 * 2500.0, "{r:?}");
        }
        // Quasi-static below 1300 rpm: tracked = steady.
        let (h, rows) = table(&out.join(format!("{name}_order.csv")));
        let (s, a, p, sa, sp) = (
            col(&h, "speed_rpm"),
            col(&h, "amp_x_disk_m"),
            col(&h, "phase_x_disk_deg"),
            col(&h, "steady_amp_x_disk_m"),
            col(&h, "steady_phase_x_disk_deg"),
        );
        let mut n = 0;
        for r in rows.iter().filter(|r| r[s] > 600.0 && r[s] < 1300.0) {
            n += 1;
            assert!((r[a] - r[sa]).abs() < 0.01 * r[sa], "{name}: {r:?}");
            let d = (r[p] - r[sp]).rem_euclid(360.0);
            assert!(d.min(360.0 - d) < 1.0, "{name}: {r:?}");
        }
        assert!(n > 20, "{name}: {n} windows below 1300 rpm");
        // The peak: lower, and later in the sense of the sweep.
        let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let pk = &v["analyses"][name]["peaks_1x"]["x_disk"];
        let ratio = pk["tracked_over_steady_peak"].as_f64().unwrap();
        let (nt, ns) = (
            pk["tracked_peak_speed_rpm"].as_f64().unwrap(),
            pk["steady_peak_speed_rpm"].as_f64().unwrap(),
        );
        assert!(ratio < 1.0 && ratio > 0.8, "{name}: {pk}");
        assert!(sense * (nt - ns) > 20.0, "{name}: {pk}");
        assert!((ns - 1766.0).abs() < 5.0, "{name}: {pk}");
    }
}

fn expect_error(config: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), config).unwrap();
    let o = Command::new(BIN)
        .args(["run", "c.toml", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(needle), "expected {needle:?} in {err}");
    assert!(!dir.path().join("out").exists());
}

#[test]
fn bad_run_up_input_names_the_field() {
    let text = std::fs::read_to_string(example("run_up.toml")).unwrap();
    let cases = [
        (
            text.replace("output_step = 5.0e-4", "output_step = 5.0e-3"),
            "analyses[0].output_step: 0.005 s gives 4.80 samples per revolution at the top speed",
        ),
        (
            text.replace("revolutions = 2", "revolutions = 1"),
            "analyses[0].revolutions: needs at least 2 whole revolutions",
        ),
        (
            text.replace(
                "to_rpm = 2500.0, t_end = 10.0",
                "to_rpm = 2500.0, t_end = 1e-308",
            ),
            "analyses[0].speed_profile.t_end",
        ),
        (
            text.replace("to_rpm = 2500.0", "to_rpm = 0.0"),
            "analyses[0].speed_profile: the speed stays 0 over the run",
        ),
        (
            text.replace(
                "eccentricity = [1.0e-4, 1.0e-4]",
                "eccentricity = [0.0, 0.0]",
            ),
            "the rotor has no unbalance",
        ),
        (
            text.replace(
                "type = \"linear\", from_rpm = 0.0, to_rpm = 2500.0, t_end = 10.0",
                "type = \"table\", t_s = [0.0, 5.0, 4.0], rpm = [0.0, 1000.0, 2500.0]",
            ),
            "analyses[0].speed_profile.t_s[2]: times must increase strictly",
        ),
    ];
    for (config, needle) in &cases {
        expect_error(config, needle);
    }
}
