//! The `whirl` binary end to end: the example config, the built-in reproduction, the
//! plugin listing, and every kind of bad input (one-line error naming the field, non-zero exit,
//! nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn fig7_text() -> String {
    std::fs::read_to_string(example("paper_fig7.toml")).expect("examples/paper_fig7.toml")
}

fn whirl(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the whirl binary runs")
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.map(|e| {
                e.expect("dir entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Runs `config` (text) and expects a one-line error containing every one of `needles`, a
/// non-zero exit, no panic, and nothing written (neither `out/` nor temporary files).
fn expect_error(config: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let out = whirl(dir.path(), &["run", "c.toml", "--out", "out"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "expected {n:?} in: {}", lines[0]);
    }
    assert!(out.stdout.is_empty(), "nothing on stdout");
    assert_eq!(
        files_in(dir.path()),
        vec!["c.toml".to_string()],
        "nothing written"
    );
}

fn replace(from: &str, to: &str) -> String {
    let t = fig7_text();
    assert!(t.contains(from), "the example contains {from:?}");
    t.replacen(from, to, 1)
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn paper_fig7_runs_and_writes_the_contract() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cfg = example("paper_fig7.toml");
    let out = whirl(
        dir.path(),
        &["run", cfg.to_str().expect("utf-8 path"), "--out", "out"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o = dir.path().join("out");
    assert_eq!(
        files_in(&o),
        [
            "campbell.csv",
            "campbell.png",
            "campbell.svg",
            "summary.json",
            "sweep.csv",
            "sweep.png",
            "sweep.svg"
        ]
    );

    // Campbell: the contract's columns, 14 speeds, Table 3 frequencies (damped, zeta 0.001).
    let (h, rows) = csv(&o.join("campbell.csv"));
    let expected: Vec<String> = ["speed_rpm"]
        .iter()
        .map(|s| s.to_string())
        .chain((1..=5).map(|k| format!("f{k}_hz")))
        .chain((1..=5).map(|k| format!("whirl_{k}")))
        .chain((1..=5).map(|k| format!("zeta_{k}")))
        .collect();
    assert_eq!(h, expected);
    assert_eq!(rows.len(), 14);
    let r1000 = rows.iter().find(|r| r[0] == "1000").expect("1000 rpm row");
    let f: Vec<f64> = r1000[1..6]
        .iter()
        .map(|v| v.parse().expect("number"))
        .collect();
    for (got, paper) in f.iter().zip([8.45222, 28.7066, 29.8912, 30.2916, 43.3706]) {
        assert!((got - paper).abs() / paper < 1e-4, "{got} vs {paper}");
    }
    assert_eq!(
        &r1000[6..11],
        ["backward", "forward", "none", "backward", "forward"]
    );
    let zeta: f64 = r1000[13].parse().expect("zeta");
    assert!(
        (zeta - 0.002).abs() < 1e-4,
        "axial mode damping ratio {zeta}"
    );

    // Sweep: the contract's columns, 6 speeds x 5901 frequencies, amplitudes / X0.
    let (h, rows) = csv(&o.join("sweep.csv"));
    assert_eq!(
        h,
        [
            "speed_rpm",
            "frequency_hz",
            "amax_disk",
            "amax_left",
            "amax_right"
        ]
    );
    assert_eq!(rows.len(), 6 * 5901);
    let low: Vec<f64> = rows[0].iter().map(|v| v.parse().expect("number")).collect();
    assert_eq!(&low[..2], &[0.0, 1.0]);
    // Far below resonance the disk follows the quasi-static response to the inertia load
    // m w^2 X0 on x: A/X0 = m w^2 Ktt / (Kxx Ktt - Kxt^2) (x and theta_y coupled by the
    // asymmetric bearings), within the small dynamic amplification at 1 Hz.
    let (kxx, kxt, ktt) = (
        2e8,
        0.67e8 - 0.33e8,
        (0.67f64.powi(2) + 0.33f64.powi(2)) * 1e8,
    );
    let quasi_static =
        5670.0 * (2.0 * std::f64::consts::PI).powi(2) * ktt / (kxx * ktt - kxt * kxt);
    assert!(
        low[2] > quasi_static && low[2] < 1.01 * quasi_static,
        "{} vs {quasi_static}",
        low[2]
    );

    // summary.json: one entry per analysis with its figures.
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(o.join("summary.json")).expect("summary"))
            .expect("valid JSON");
    let c = &s["analyses"]["campbell"];
    assert_eq!(c["type"], "campbell");
    assert!(c["wall_time_s"].as_f64().expect("wall time") >= 0.0);
    let crit = c["critical_speeds"].as_array().expect("critical speeds");
    assert_eq!(crit.len(), 1);
    assert_eq!(crit[0]["whirl"], "backward");
    let rpm = crit[0]["speed_rpm"].as_f64().expect("rpm");
    // Closed form: synchronous backward whirl (whirl frequency = speed) sees the tilt inertia
    // Idd + Ipd, so Omega^2 is an eigenvalue of K w = Omega^2 diag(m, Idd + Ipd) w on the
    // (x, theta_y) block, K = [[2K, (Lr - Ll) K], [(Lr - Ll) K, (Lr^2 + Ll^2) K]] (spec 2):
    // 648.59 rpm. The forward one (Idd - Ipd < 0) has no root below 1300 rpm.
    let (k11, k12, k22) = (2e8, 0.34e8, (0.67f64.powi(2) + 0.33f64.powi(2)) * 1e8);
    let (m1, m2) = (5670.0, 3550.0 + 7100.0);
    let (a, b, c) = (m1 * m2, k11 * m2 + k22 * m1, k11 * k22 - k12 * k12);
    let lambda = (b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    let closed_form = lambda.sqrt() * 60.0 / (2.0 * std::f64::consts::PI);
    // The Campbell diagram interpolates between its 100 rpm grid points.
    assert!((rpm - closed_form).abs() < 0.5, "{rpm} vs {closed_form}");
    let sw = &s["analyses"]["sweep"];
    assert_eq!(sw["type"], "frequency_response");
    let peaks = sw["peaks"].as_array().expect("peaks");
    assert_eq!(peaks.len(), 6);
    let p500 = &peaks[3];
    assert_eq!(p500["speed_rpm"], 500.0);
    let disk: Vec<f64> = p500["points"]["disk"]
        .as_array()
        .expect("disk peaks")
        .iter()
        .map(|p| p["frequency_hz"].as_f64().expect("f"))
        .collect();
    assert_eq!(disk.len(), 4, "{disk:?}");
    for (got, paper) in disk.iter().zip([12.11425, 25.80890, 30.47874, 33.45076]) {
        assert!((got - paper).abs() <= 0.011, "{got} vs {paper}");
    }
    let at0 = peaks[0]["points"]["disk"].as_array().expect("0 rpm").len();
    assert_eq!(at0, 2, "only f1 = f2 and f4 = f5 at 0 rpm");

    // Plots.
    for stem in ["campbell", "sweep"] {
        let png = std::fs::read(o.join(format!("{stem}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert!(png.len() > 20_000, "a real image, not a blank one");
        let svg = std::fs::read_to_string(o.join(format!("{stem}.svg"))).expect("svg");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    let svg = std::fs::read_to_string(o.join("campbell.svg")).expect("svg");
    for label in [
        "rotor speed (rpm)",
        "1x (synchronous)",
        "forward whirl",
        "backward whirl",
    ] {
        assert!(svg.contains(label), "{label}");
    }

    // The terminal report names the critical speed.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("crosses 1x at 648.59 rpm"), "{stdout}");
}

#[test]
fn no_arguments_reproduces_tables_2_and_3() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = whirl(dir.path(), &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Table 2.") && stdout.contains("Table 3."));
    assert!(!stdout.contains("DIFF"), "{stdout}");
    assert!(stdout.contains("whirl-out"), "says where it wrote");
    assert_eq!(
        files_in(&dir.path().join("whirl-out")),
        [
            "campbell.csv",
            "campbell.png",
            "campbell.svg",
            "summary.json",
            "table2.csv",
            "table3.csv"
        ]
    );
    let (h, rows) = csv(&dir.path().join("whirl-out/table3.csv"));
    assert_eq!(
        h[..4],
        ["speed_rpm", "mode", "whirl_hz", "paper_own_code_hz"]
    );
    assert_eq!(rows.len(), 40);
    for r in rows {
        let e: f64 = r[4].parse().expect("rel err");
        assert!(e < 2e-6, "{r:?}");
    }
}

#[test]
fn plugins_lists_every_type_and_the_reference_embeds_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = whirl(dir.path(), &["plugins"]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for t in [
        "rigid_rotor",
        "linear",
        "cubic",
        "base_harmonic",
        "campbell",
        "frequency_response",
        "harmonic_response",
    ] {
        assert!(s.contains(&format!("type = \"{t}\"")), "{t}");
    }
    assert!(s.contains("damping_ratio") && s.contains("frequency_ratio"));
    let md = whirl(dir.path(), &["plugins", "--markdown"]);
    let md = String::from_utf8_lossy(&md.stdout);
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/config-reference.md"),
    )
    .expect("docs/config-reference.md");
    assert!(
        doc.contains(md.trim()),
        "docs/config-reference.md must embed `whirl plugins --markdown` verbatim"
    );
    assert!(
        doc.contains(fig7_text().trim()),
        "the reference shows paper_fig7.toml"
    );
    assert!(files_in(dir.path()).is_empty(), "plugins writes nothing");
}

#[test]
fn a_failed_run_leaves_an_existing_output_directory_untouched() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).expect("mkdir");
    std::fs::write(out_dir.join("campbell.csv"), "old\n").expect("write");
    std::fs::write(
        dir.path().join("c.toml"),
        replace("excitation = 0", "excitation = 1"),
    )
    .expect("write");
    let out = whirl(dir.path(), &["run", "c.toml", "--out", "out"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(files_in(&out_dir), ["campbell.csv"]);
    assert_eq!(
        std::fs::read_to_string(out_dir.join("campbell.csv")).expect("read"),
        "old\n"
    );
}

#[test]
fn unknown_types_list_the_known_ones() {
    expect_error(
        &replace("type = \"rigid_rotor\"", "type = \"rigid_rotr\""),
        &[
            "c.toml:3:8",
            "model",
            "unknown variant `rigid_rotr`",
            "`rigid_rotor`",
        ],
    );
    expect_error(
        &replace("type = \"frequency_response\"", "type = \"sweep\""),
        &[
            "analyses[1]",
            "unknown variant `sweep`",
            "`campbell`, `frequency_response`, `harmonic_balance`, `harmonic_response`, `rapier_crosscheck`, `time_response`",
        ],
    );
    expect_error(
        &replace("type = \"base_harmonic\"", "type = \"base\""),
        &["excitations[0]", "`base_harmonic`"],
    );
    expect_error(
        &replace("law = { type = \"linear\"", "law = { type = \"lineer\""),
        &[
            "c.toml:15:1",
            "model.bearings[0].law",
            "`cubic` or `linear`",
        ],
    );
    expect_error(
        &replace("motion = \"translation_x\"", "motion = \"translation_q\""),
        &["excitations[0].motion", "`rotation_y`"],
    );
}

#[test]
fn misspelt_missing_and_mistyped_fields_name_the_field_and_line() {
    expect_error(
        &replace("polar_inertia = 7100.0", "polar_inertai = 7100.0"),
        &[
            "c.toml:6:1",
            "model",
            "unknown field `polar_inertai`",
            "`polar_inertia`",
        ],
    );
    expect_error(
        &replace("mass = 5670.0\n", ""),
        &["c.toml:2:1", "model", "missing field `mass`"],
    );
    expect_error(
        &replace("damping_ratio = 0.001", "damping_ratio = \"light\""),
        &[
            "c.toml:10:1",
            "model.damping_ratio",
            "invalid type: string \"light\"",
        ],
    );
    expect_error(
        &replace("amplitude = 2.0e-4", "amplitud = 2.0e-4"),
        &["excitations[0]", "unknown field `amplitud`"],
    );
    expect_error(
        &replace(
            "{ start = 0.0, stop = 1300.0",
            "{ begin = 0.0, stop = 1300.0",
        ),
        &["analyses[0].speeds_rpm", "a range { start"],
    );
    expect_error(
        &replace("k = [1.0e8, 1.0e8, 1.0e8] }", "k = [1.0e8, 1.0e8] }"),
        &["model.bearings[0].law", "[x, y, z]"],
    );
    expect_error(
        &replace(
            "[[analyses]]\nname = \"campbell\"",
            "[[analyses]]\nnme = \"campbell\"",
        ),
        &["analyses[0]", "unknown field `nme`"],
    );
    expect_error("[model\ntype = 1\n", &["c.toml:1:7"]);
}

#[test]
fn non_physical_values_name_the_field() {
    expect_error(
        &replace("mass = 5670.0", "mass = -1.0"),
        &["model.mass", "> 0", "-1"],
    );
    expect_error(
        &replace("diametral_inertia = 3550.0", "diametral_inertia = 0.0"),
        &["model.diametral_inertia", "> 0"],
    );
    expect_error(
        &replace("polar_inertia = 7100.0", "polar_inertia = -7100.0"),
        &["model.polar_inertia"],
    );
    let free = fig7_text().replace("k = [1.0e8, 1.0e8, 1.0e8]", "k = [0.0, 0.0, 0.0]");
    expect_error(&free, &["model.bearings", "free", "left, right"]);
    expect_error(
        &replace("damping_ratio = 0.001", "damping_ratio = -0.1"),
        &["model.damping_ratio", ">= 0"],
    );
    expect_error(
        &replace("frequency_ratio = 0.5", "frequency_ratio = 0.0"),
        &["excitations[0].frequency_ratio", "> 0"],
    );
}

#[test]
fn bad_ranges_and_indices_name_the_field() {
    expect_error(
        &replace(
            "speeds_rpm = [0.0, 100.0, 300.0, 500.0, 1000.0, 1300.0]",
            "speeds_rpm = []",
        ),
        &["analyses[1].speeds_rpm", "empty"],
    );
    expect_error(
        &replace(
            "{ start = 1.0, stop = 60.0, step = 0.01 }",
            "{ start = 60.0, stop = 1.0, step = 0.01 }",
        ),
        &["analyses[1].frequency_hz", "reversed"],
    );
    expect_error(
        &replace("stop = 1300.0, step = 100.0", "stop = 1300.0, step = 0.0"),
        &["analyses[0].speeds_rpm.step", "> 0"],
    );
    expect_error(
        &replace("{ start = 1.0, stop = 60.0, step = 0.01 }", "[0.0, 10.0]"),
        &["analyses[1].frequency_hz[0]", "> 0"],
    );
    expect_error(
        &replace("excitation = 0", "excitation = 1"),
        &[
            "analyses[1].excitation",
            "index 1 is out of range",
            "1 [[excitations]]",
        ],
    );
    expect_error(
        &replace("excitation = 0", "excitation = -1"),
        &["analyses[1].excitation", "-1"],
    );
    expect_error(
        &replace("name = \"sweep\"", "name = \"campbell\""),
        &["analyses[1].name", "already the name of analyses[0]"],
    );
    expect_error(
        &replace("name = \"sweep\"", "name = \"../sweep\""),
        &["analyses[1].name", "'.'"],
    );
    let no_analyses = &fig7_text()[..fig7_text().find("[[analyses]]").expect("analyses")];
    expect_error(no_analyses, &["missing field `analyses`"]);
}

#[test]
fn a_missing_config_file_is_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = whirl(dir.path(), &["run", "no_such.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim(),
        "error: no_such.toml: cannot read the config file: no such file or directory"
    );
    assert!(files_in(dir.path()).is_empty());
}

#[test]
fn harmonic_response_of_the_unbalance_is_the_circular_orbit() {
    // Fig. 5: unbalance only, 1000 rpm: a circle whose radius is the single solve's.
    let text = std::fs::read_to_string(example("paper_fig6.toml")).expect("example");
    let start = text.find("\n[[excitations]]").expect("excitations");
    let fig5 = format!(
        "{}\n[[analyses]]\nname = \"steady_state\"\ntype = \"harmonic_response\"\n",
        &text[..start]
    );
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), fig5).expect("write");
    let out = whirl(dir.path(), &["run", "c.toml", "--out", "o", "--no-plots"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("o/summary.json")).expect("read"))
            .expect("json");
    let h = &s["analyses"]["steady_state"];
    assert_eq!(h["harmonics"].as_array().expect("harmonics").len(), 1);
    let one = h["harmonics"][0]["points"]["disk"]["amax"]
        .as_f64()
        .expect("amax");
    let total = h["amax"]["disk"].as_f64().expect("amax");
    assert!((one - total).abs() < 1e-9 * one, "{one} vs {total}");
    let x = &h["harmonics"][0]["points"]["disk"];
    let (xa, ya) = (
        x["x_amplitude"].as_f64().expect("x"),
        x["y_amplitude"].as_f64().expect("y"),
    );
    assert!(
        (xa - ya).abs() < 1e-9 * xa && (xa - total).abs() < 1e-9 * xa,
        "circular"
    );
    assert_eq!(
        files_in(&dir.path().join("o")),
        ["steady_state.csv", "steady_state_orbit.csv", "summary.json"]
    );
}
