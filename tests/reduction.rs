//! The `reduction` table of `harmonic_balance` and `time_response` through the `whirl` binary:
//! examples/fe_reduced_hb.toml runs on the 14-DOF reduction of its 84-DOF rotor and
//! summary.json reports the error against the full model; the time history's output points stay
//! physical (the disk's steady orbit equals the full model's harmonic balance); refused inputs
//! name the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn example_text(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    std::fs::read_to_string(p).expect("example")
}

fn run_config(cmd: &str, config: &str) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let mut args = vec![cmd, "c.toml"];
    if cmd == "run" {
        args.extend(["--out", "out", "--no-plots"]);
    }
    let out = Command::new(BIN)
        .args(&args)
        .current_dir(dir.path())
        .output()
        .expect("the whirl binary runs");
    (dir, out)
}

#[test]
fn the_reduced_example_reports_its_error_against_the_full_model() {
    let (dir, out) = run_config("run", &example_text("fe_reduced_hb.toml"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    for name in ["hb_speed_reduced", "steady_reduced"] {
        let r = &summary["analyses"][name]["reduction"];
        assert_eq!(r["full_dofs"], 84, "{name}: {r}");
        assert_eq!(r["reduced_dofs"], 14, "{name}: {r}");
        assert_eq!(
            r["boundary_dofs"],
            serde_json::json!(["x_0", "y_0", "x_20", "y_20"])
        );
        let f0 = &r["frequencies"][0];
        assert!(
            (f0["full_hz"].as_f64().unwrap() - 40.26).abs() < 0.01,
            "{f0}"
        );
        assert!(f0["relative_error"].as_f64().unwrap() < 1e-6, "{f0}");
        assert!(r["static_relative_error"].as_f64().unwrap() < 1e-10, "{r}");
    }
}

#[test]
fn a_model_whose_nonlinear_forces_touch_every_dof_is_refused() {
    // The paper's rotor on cubic bearings: its bearing forces act on all five DOFs.
    let text = example_text("hb_fig14_cubic.toml");
    let i = text.find("[[analyses]]").unwrap();
    let config = format!(
        "{}[[analyses]]\nname = \"hb\"\ntype = \"harmonic_balance\"\nharmonics = 3\nreduction = {{ modes = 2 }}\n",
        &text[..i]
    );
    let (dir, out) = run_config("check", &config);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("analyses[0].reduction") && stderr.contains("nothing is left to reduce"),
        "{stderr}"
    );
    assert!(!dir.path().join("out").exists());
    // Too many modes on the FE rotor, and zero.
    let fe = example_text("fe_reduced_hb.toml");
    for (modes, needle) in [("500", "500 modes asked"), ("0", "must be 1 to 1000")] {
        let c = fe.replacen(
            "reduction = { modes = 8 }",
            &format!("reduction = {{ modes = {modes} }}"),
            1,
        );
        let (_d, out) = run_config("check", &c);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("analyses[0].reduction.modes") && stderr.contains(needle),
            "{stderr}"
        );
    }
}
