//! The plugin crate's binary, `whirl-custom` (whirl's CLI with this crate linked in): it lists
//! and describes the plugins, its schema names them, every example runs through it and its
//! outputs carry the plugins' own names; config errors name the field.

mod common;
use common::{example, examples, Csv};
use std::process::{Command, Output};

fn whirl(dir: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_whirl-custom"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs whirl-custom")
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn error(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn lists_and_describes_its_plugins() {
    let dir = tempfile::tempdir().unwrap();
    let list = stdout(&whirl(dir.path(), &["plugins"]));
    for t in [
        "jeffcott",
        "duffing",
        "hertz_clearance",
        "rigid_rotor",
        "dopri5",
    ] {
        assert!(
            list.contains(&format!("type = \"{t}\"")),
            "{t} missing:\n{list}"
        );
    }
    for field in [
        "k_shaft",
        "bearings[].law",
        "clearance",
        "N/m^1.5",
        "k3",
        "N/m^3",
    ] {
        assert!(list.contains(field), "{field} missing");
    }
    let md = stdout(&whirl(dir.path(), &["plugins", "--markdown"]));
    assert!(md.contains("#### `type = \"jeffcott\"`"), "{md}");
    assert!(md.contains("| `clearance` | m | required |"), "{md}");
    let schema: serde_json::Value =
        serde_json::from_str(&stdout(&whirl(dir.path(), &["schema"]))).expect("JSON");
    let text = schema.to_string();
    for t in [
        "\"jeffcott\"",
        "\"duffing\"",
        "\"hertz_clearance\"",
        "k_shaft",
    ] {
        assert!(text.contains(t), "schema lacks {t}");
    }
}

/// Every example runs; the time responses' columns are the models' DOF names (the Jeffcott's
/// points `disk` and `ring` are the DOFs x, y themselves, so they add no columns), the harmonic
/// balance's have the points' names, and the Poincare section is once per revolution for the
/// rotor and once per forcing period for the Duffing oscillator.
#[test]
fn every_example_runs_with_the_plugins_names_in_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let all = examples();
    assert!(all.len() >= 9, "{all:?}");
    for p in &all {
        let stem = p.file_stem().unwrap().to_str().unwrap();
        let out = stdout(&whirl(
            dir.path(),
            &["run", p.to_str().unwrap(), "--out", stem],
        ));
        assert!(out.contains("wrote "), "{stem}: {out}");
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(stem).join("summary.json")).unwrap(),
        )
        .unwrap();
        for (name, a) in summary["analyses"].as_object().unwrap() {
            assert_eq!(a["complete"], true, "{stem}: {name}");
        }
        if stem.starts_with("jeffcott_time") {
            let csv = Csv::parse(
                &std::fs::read_to_string(dir.path().join(stem).join("orbit.csv")).unwrap(),
            );
            assert_eq!(
                csv.header,
                ["t_s", "x_m", "y_m", "x_dot_m_per_s", "y_dot_m_per_s"],
                "{stem}"
            );
            assert!(out.contains("verdict: periodic"), "{stem}: {out}");
            assert!(out.contains("once per revolution"), "{stem}: {out}");
        }
        if stem == "jeffcott_harmonic_balance" {
            let csv = Csv::parse(
                &std::fs::read_to_string(dir.path().join(stem).join("hb_speed.csv")).unwrap(),
            );
            csv.column("amax_disk");
            csv.column("amax_ring");
        }
        if stem == "duffing_time_response" {
            assert!(out.contains("once per period of excitations[0]"), "{out}");
        }
    }
    let csv = Csv::parse(
        &std::fs::read_to_string(dir.path().join("duffing_time_response/response.csv")).unwrap(),
    );
    assert_eq!(csv.header, ["t_s", "x_m", "x_dot_m_per_s"]);
}

/// The errors a plugin user meets name the field: a misspelt field, an unknown type (listing
/// this crate's types), and a rotor that only a clearance law would hold (the library's
/// restraint check at the operating point).
#[test]
fn config_errors_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(example("jeffcott_time_dopri5.toml")).unwrap();
    let check = |text: &str| {
        let p = dir.path().join("c.toml");
        std::fs::write(&p, text).unwrap();
        whirl(dir.path(), &["check", p.to_str().unwrap()])
    };
    stdout(&check(&base));
    let e = error(&check(&base.replace("k_shaft = ", "k_shat = ")));
    assert!(e.contains("unknown field `k_shat`"), "{e}");
    let e = error(&check(
        &base.replace("type = \"jeffcott\"", "type = \"laval\""),
    ));
    assert!(
        e.contains("duffing, fe_rotor, jeffcott, rigid_rotor"),
        "{e}"
    );
    let e = error(&check(
        &base.replace("k = 1.0e9, clearance", "k = -1.0, clearance"),
    ));
    assert!(e.contains("model.bearings[0].law.k"), "{e}");
    // k_shaft = 0: only the clearance ring, which holds nothing at rest.
    let e = error(&check(&base.replace("k_shaft = 1.0e6", "k_shaft = 0.0")));
    assert!(
        e.contains("model.bearings: the bearings leave the rotor free: its x motion"),
        "{e}"
    );
    assert!(e.contains("clearance law: ring"), "{e}");
    // A linear law at the disk restrains it; its axial entry is refused (no axial DOF).
    let lin = base.replace("k_shaft = 1.0e6", "k_shaft = 0.0").replace(
        "law = { type = \"hertz_clearance\", k = 1.0e9, clearance = 1.0e-4 }",
        "law = { type = \"linear\", k = [1.0e6, 1.0e6, 0.0] }",
    );
    stdout(&check(&lin));
    let e = error(&check(&lin.replace("1.0e6, 0.0]", "1.0e6, 1.0e6]")));
    assert!(e.contains("model.bearings[0].law.k"), "{e}");
}

/// A model without output points (the Duffing oscillator) still gets its amplitude columns,
/// under its DOF's name (`amax_over_f0_x_m_per_N`: the force's compliance), and the refined compliance peak of the linear oscillator
/// (k3 = 0, zeta = 0.01) equals the closed form: at w0 sqrt(1 - 2 zeta^2), |X / F| =
/// 1 / (2 zeta sqrt(1 - zeta^2)) / k (Den Hartog, Mechanical Vibrations, 4th ed., ch. 2.6),
/// to 1e-6 relative.
#[test]
fn a_model_without_points_reports_its_dofs() {
    let dir = tempfile::tempdir().unwrap();
    let p = example("duffing_frequency_response.toml");
    stdout(&whirl(
        dir.path(),
        &["run", p.to_str().unwrap(), "--out", "d", "--no-plots"],
    ));
    let csv = std::fs::read_to_string(dir.path().join("d/compliance.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("speed_rpm,frequency_hz,amax_over_f0_x_m_per_N")
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("d/summary.json")).unwrap())
            .unwrap();
    let peak = &summary["analyses"]["compliance"]["peaks"][0]["points"]["x"][0];
    let zeta: f64 = 0.01;
    let f0 = (1.0 - 2.0 * zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI);
    let a0 = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    let (f, a) = (
        peak["frequency_hz"].as_f64().unwrap(),
        peak["amax"].as_f64().unwrap(),
    );
    assert!((f - f0).abs() < 1e-6 * f0, "{f} vs {f0}");
    assert!((a - a0).abs() < 1e-6 * a0, "{a} vs {a0}");
}
