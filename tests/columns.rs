//! Output hygiene (issue 15 item 5): every numeric column of every CSV that the examples write
//! names its unit (a suffix `whirl::columns::unit` reads, or a dimensionless name of its
//! list), `summary.json` lists those units and the model's parameters, no file has a NaN, and
//! the restructured `harmonic_response` tables carry the numbers of the old one, with
//! gravity's static offset apart from the vibration.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn whirl(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the whirl binary runs")
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "whirl failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The header and rows of a CSV (cells as text).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Every example: each CSV's numeric columns have a unit, no cell is NaN or inf, and
/// summary.json's `columns` lists every column of every CSV with that unit (`?` nowhere).
/// Adding a numeric column without a unit to any analysis an example runs fails here.
#[test]
fn every_numeric_column_of_every_example_names_its_unit() {
    let dir = tempfile::tempdir().unwrap();
    let mut examples: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("toml"))
        .collect();
    examples.sort();
    assert!(examples.len() >= 20);
    let mut types = std::collections::BTreeSet::new();
    let mut files = 0;
    for ex in &examples {
        let stem = ex.file_stem().unwrap().to_str().unwrap();
        let out = dir.path().join(stem);
        ok(&whirl(
            dir.path(),
            &[
                "run",
                ex.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--no-plots",
            ],
        ));
        let s = summary(&out);
        assert!(
            s["parameters"].as_array().is_some_and(|p| !p.is_empty()),
            "{stem}: parameters"
        );
        for p in s["parameters"].as_array().unwrap() {
            assert!(
                p["unit"].is_string() && p["value"].is_number(),
                "{stem}: {p}"
            );
        }
        assert!(s["model_config"]["model"]["type"].is_string(), "{stem}");
        for (name, a) in s["analyses"].as_object().unwrap() {
            types.insert(a["type"].as_str().unwrap().to_string());
            let cols = a["columns"].as_object().unwrap();
            for f in a["files"].as_array().unwrap() {
                let f = f.as_str().unwrap();
                if !f.ends_with(".csv") {
                    continue;
                }
                files += 1;
                let bytes = std::fs::read(out.join(f)).unwrap();
                let missing = whirl::columns::columns_without_unit(&bytes);
                assert!(missing.is_empty(), "{stem}/{f}: no unit in {missing:?}");
                let (header, rows) = csv(&out.join(f));
                let listed = cols[f].as_object().unwrap_or_else(|| panic!("{stem}/{f}"));
                assert_eq!(listed.len(), header.len(), "{stem}/{f}");
                for h in &header {
                    let u = listed[h].as_str().unwrap();
                    assert_ne!(u, "?", "{stem}/{f}: {h}");
                }
                // One name means one quantity: a column name appears once per file.
                let mut seen = std::collections::HashSet::new();
                for h in &header {
                    assert!(seen.insert(h), "{stem}/{f}: {h} twice");
                }
                for (r, row) in rows.iter().enumerate() {
                    for (c, cell) in row.iter().enumerate() {
                        if let Ok(v) = cell.parse::<f64>() {
                            assert!(v.is_finite(), "{stem}/{f} row {r} {}: {cell}", header[c]);
                        }
                    }
                }
            }
            assert!(a["complete"].is_boolean(), "{stem}: {name}");
        }
    }
    for t in [
        "time_response",
        "harmonic_response",
        "frequency_response",
        "harmonic_balance",
        "rapier_crosscheck",
        "campbell",
    ] {
        assert!(types.contains(t), "no example runs {t}: {types:?}");
    }
    assert!(files > 40, "{files} CSV files");
}

/// The old `harmonic_response` table of paper Fig. 6 (one row per harmonic and quantity, one
/// `amplitude` column for m and rad, `total` rows), saved from the last version that wrote it:
/// every number of it is in the new tables, in its own unit's column.
#[test]
fn harmonic_response_tables_carry_the_old_numbers() {
    let dir = tempfile::tempdir().unwrap();
    ok(&whirl(
        dir.path(),
        &[
            "run",
            root().join("examples/paper_fig6.toml").to_str().unwrap(),
            "--out",
            "o",
            "--no-plots",
        ],
    ));
    let o = dir.path().join("o");
    let (old_h, old) = csv(&root().join("tests/data/harmonic_response_fig6_old_format.csv"));
    assert_eq!(
        old_h,
        [
            "source",
            "harmonic",
            "frequency_hz",
            "quantity",
            "amplitude",
            "phase_rad"
        ]
    );
    let (h, rows) = csv(&o.join("steady_state.csv"));
    let (th, totals) = csv(&o.join("steady_state_amax.csv"));
    assert_eq!(
        th,
        [
            "point",
            "static_x_m",
            "static_y_m",
            "amax_m",
            "amax_vibration_m"
        ]
    );
    let col = |h: &[String], name: &str| {
        h.iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name} in {h:?}"))
    };
    let num = |s: &str| s.parse::<f64>().unwrap();
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-300,
            "{what}: {a:e} vs {b:e}"
        );
    };
    let mut checked = 0;
    for r in &old {
        if r[0] == "total" {
            let point = r[3].strip_prefix("amax_").unwrap();
            let t = totals.iter().find(|t| t[0] == point).unwrap();
            close(num(&t[col(&th, "amax_m")]), num(&r[4]), point);
            // No 0-harmonic load in Fig. 6: the vibration is the whole orbit.
            close(num(&t[col(&th, "amax_vibration_m")]), num(&r[4]), point);
            assert_eq!(num(&t[col(&th, "static_x_m")]), 0.0);
            checked += 1;
            continue;
        }
        let row = rows
            .iter()
            .find(|n| n[0] == r[0] && n[1] == r[1])
            .unwrap_or_else(|| panic!("{} harmonic {}", r[0], r[1]));
        close(num(&row[col(&h, "frequency_hz")]), num(&r[2]), "frequency");
        let q = &r[3];
        let (amp, phase) = if let Some(p) = q.strip_prefix("amax_") {
            (format!("major_{p}_m"), None)
        } else if let Some(p) = q.strip_prefix("x_").or(q.strip_prefix("y_")) {
            let c = &q[..1];
            (format!("amp_{c}_{p}_m"), Some(format!("phase_{c}_{p}_rad")))
        } else {
            let u = if q.starts_with("theta") { "rad" } else { "m" };
            (format!("amp_{q}_{u}"), Some(format!("phase_{q}_rad")))
        };
        close(num(&row[col(&h, &amp)]), num(&r[4]), &amp);
        if let Some(ph) = phase {
            close(num(&row[col(&h, &ph)]), num(&r[5]), &ph);
        }
        checked += 1;
    }
    assert_eq!(checked, old.len());
    // `harmonic` is an integer column now (the totals have their own file).
    for r in &rows {
        r[1].parse::<u32>().unwrap();
    }
}

/// Gravity on a rotor whose bearings (k each) are symmetric about the disk: the static offset
/// is the sag `-m g / (2 k)` in y, reported apart; the vibration about it is the unbalance
/// circle of the same rotor without gravity; the whole orbit's A_max is their sum (a circle
/// offset by the sag).
#[test]
fn gravity_is_a_static_offset_apart_from_the_vibration() {
    let (m, k, g): (f64, f64, f64) = (5670.0, 1.0e8, 9.81);
    let config = |gravity: &str| {
        format!(
            r#"[model]
type = "rigid_rotor"
mass = {m}
diametral_inertia = 3550.0
polar_inertia = 7100.0
eccentricity = [1.0e-4, 0.0]
center_of_mass = [0.0, 0.0, 0.0]
speed_rpm = 1000.0
damping_ratio = 0.005
{gravity}

[[model.bearings]]
name = "left"
position = -0.5
law = {{ type = "linear", k = [{k}, {k}, {k}] }}

[[model.bearings]]
name = "right"
position = 0.5
law = {{ type = "linear", k = [{k}, {k}, {k}] }}

[[analyses]]
name = "hr"
type = "harmonic_response"
"#
        )
    };
    let run = |text: String| {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("c.toml"), text).unwrap();
        let stdout = ok(&whirl(
            dir.path(),
            &["run", "c.toml", "--out", "o", "--no-plots"],
        ));
        let (h, rows) = csv(&dir.path().join("o/hr_amax.csv"));
        let s = summary(&dir.path().join("o"));
        let disk = rows.iter().find(|r| r[0] == "disk").unwrap().clone();
        let get = |c: &str| {
            disk[h.iter().position(|x| x == c).unwrap()]
                .parse::<f64>()
                .unwrap()
        };
        (
            get("static_x_m"),
            get("static_y_m"),
            get("amax_m"),
            get("amax_vibration_m"),
            s,
            stdout,
        )
    };
    let (sx0, sy0, a0, v0, _, _) = run(config(""));
    assert_eq!((sx0, sy0), (0.0, 0.0));
    close_rel(a0, v0, 1e-12);
    let (sx, sy, a, v, s, stdout) = run(config("gravity = [0.0, -9.81, 0.0]"));
    let sag = -m * g / (2.0 * k);
    assert!(sx.abs() <= 1e-12 * sag.abs(), "{sx:e}");
    close_rel(sy, sag, 1e-9);
    close_rel(v, v0, 1e-9);
    close_rel(a, v0 + sag.abs(), 1e-6);
    let e = &s["analyses"]["hr"];
    close_rel(
        e["static_offset"]["disk"]["y_m"].as_f64().unwrap(),
        sag,
        1e-9,
    );
    close_rel(e["amax_vibration"]["disk"].as_f64().unwrap(), v0, 1e-9);
    assert!(stdout.contains("static offset"), "{stdout}");
    // The parsed model, gravity included, is in summary.json.
    assert_eq!(
        s["model_config"]["model"]["gravity"],
        serde_json::json!([0.0, -9.81, 0.0])
    );
    let units: BTreeMap<String, String> =
        serde_json::from_value(e["columns"]["hr_amax.csv"].clone()).unwrap();
    assert_eq!(units["static_y_m"], "m");
    assert_eq!(units["point"], "text");
}

fn close_rel(a: f64, b: f64, tol: f64) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1e-300),
        "{a:e} vs {b:e} (tol {tol:e})"
    );
}
