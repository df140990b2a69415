//! The `whirl` binary end to end: the issue's example config, the built-in reproduction, the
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
            "campbell_long.csv",
            "campbell_stability.png",
            "campbell_stability.svg",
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
        .chain((1..=5).map(|k| format!("log_dec_{k}")))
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
            "amax_over_x0_disk",
            "amax_over_x0_left",
            "amax_over_x0_right"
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
    // The rotor's only 1x crossing below 1300 rpm is backward: not a critical speed (unbalance
    // excites forward whirl), listed apart.
    assert_eq!(c["critical_speeds"], serde_json::json!([]));
    let crit = c["other_1x_crossings"].as_array().expect("1x crossings");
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

    // The terminal report names the backward crossing, as not excited by unbalance.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("not excited by unbalance: mode 1 (backward whirl) at 648.59 rpm"),
        "{stdout}"
    );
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
            "campbell_long.csv",
            "campbell_stability.png",
            "campbell_stability.svg",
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
        "base_time_history",
        "force_time_history",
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
fn a_closed_stdout_ends_quietly() {
    // `whirl schema | head -1`: the schema (over 100 kB) is more than a pipe holds, so the write
    // meets the closed pipe whatever the timing. `println!` panicked there (exit 101).
    let dir = tempfile::tempdir().expect("temp dir");
    let mut child = Command::new(BIN)
        .arg("schema")
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn whirl");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {err}", out.status);
    assert!(err.is_empty(), "nothing on stderr: {err}");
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

/// The error for an unregistered plugin `type`, as whirl prints it.
fn unknown_type(at: &str, field: &str, name: &str, kind: &str, registered: &str) -> String {
    format!(
        "error: c.toml:{at}: {field}: unknown type \"{name}\"; registered {kind}: {registered}. \
         A plugin from another crate must be linked into the binary: see docs/plugins.md \
         (\"Linking a plugin crate\")"
    )
}

#[test]
fn unknown_types_list_the_registered_ones_and_how_to_link_a_plugin() {
    let cases = [
        (
            replace("type = \"rigid_rotor\"", "type = \"jeffcott\""),
            unknown_type("3:8", "model.type", "jeffcott", "models", "fe_rotor, rigid_rotor"),
        ),
        (
            replace("type = \"frequency_response\"", "type = \"sweep\""),
            unknown_type(
                "35:8",
                "analyses[1].type",
                "sweep",
                "analyses",
                "campbell, critical_speed_map, frequency_response, harmonic_balance, harmonic_response, mode_shapes, monte_carlo, random_response, rapier_crosscheck, response_spectrum, run_up, static_equilibrium, time_response, unbalance_response",
            ),
        ),
        (
            replace("type = \"base_harmonic\"", "type = \"base_wobble\""),
            unknown_type(
                "23:8",
                "excitations[0].type",
                "base_wobble",
                "excitations",
                "base_harmonic, base_random, base_time_history, constant_force, force_time_history, harmonic_force, ship_motion",
            ),
        ),
        (
            replace("law = { type = \"linear\"", "law = { type = \"hertz\""),
            unknown_type(
                "15:16",
                "model.bearings[0].law.type",
                "hertz",
                "bearing laws",
                "cubic, linear",
            ),
        ),
        (
            std::fs::read_to_string(example("paper_fig13.toml"))
                .expect("examples/paper_fig13.toml")
                .replace("solver = { type = \"dopri5\"", "solver = { type = \"radau5\""),
            unknown_type(
                "32:19",
                "analyses[0].solver.type",
                "radau5",
                "solvers",
                "dop853, dopri5, newmark, rk4",
            ),
        ),
    ];
    for (config, line) in cases {
        expect_error(&config, &[&line]);
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("c.toml"), &config).expect("write config");
        let out = whirl(dir.path(), &["check", "c.toml"]);
        assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end(), line);
    }
    // An ordinary enum field keeps serde's message: it is not a plugin.
    expect_error(
        &replace("motion = \"translation_x\"", "motion = \"translation_q\""),
        &[
            "excitations[0].motion",
            "unknown variant `translation_q`",
            "`rotation_y`",
        ],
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
    let one = h["harmonics"][0]["points"]["disk"]["major_m"]
        .as_f64()
        .expect("major_m");
    let total = h["amax"]["disk"].as_f64().expect("amax");
    assert!((one - total).abs() < 1e-9 * one, "{one} vs {total}");
    let x = &h["harmonics"][0]["points"]["disk"];
    let (xa, ya) = (
        x["x_amplitude_m"].as_f64().expect("x"),
        x["y_amplitude_m"].as_f64().expect("y"),
    );
    assert!(
        (xa - ya).abs() < 1e-9 * xa && (xa - total).abs() < 1e-9 * xa,
        "circular"
    );
    assert_eq!(
        files_in(&dir.path().join("o")),
        [
            "steady_state.csv",
            "steady_state_amax.csv",
            "steady_state_orbit.csv",
            "summary.json"
        ]
    );
}

// ---- The output directory: declared files, collisions, temp files, signals, incomplete runs.

/// The fig7 model and excitations without its analyses.
fn fig7_model() -> String {
    let t = fig7_text();
    t[..t.find("[[analyses]]").expect("analyses")].to_string()
}

const CAMPBELL: &str = "type = \"campbell\"\nspeeds_rpm = [0.0, 500.0, 1000.0]\n";
const TIME_RESPONSE: &str = "type = \"time_response\"\nt_end = 0.05\noutput_step = 1.0e-3\nsolver = { type = \"rk4\", step = 1.0e-4 }\n";
const HARMONIC_RESPONSE: &str = "type = \"harmonic_response\"\n";
const HARMONIC_BALANCE: &str = "type = \"harmonic_balance\"\nharmonics = 3\n";

/// `[[analyses]]` tables of (name, body).
fn with_analyses(tables: &[(&str, &str)]) -> String {
    let mut t = fig7_model();
    for (name, body) in tables {
        t.push_str(&format!("\n[[analyses]]\nname = \"{name}\"\n{body}"));
    }
    t
}

fn summary_of(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
        .expect("summary.json parses")
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

#[test]
fn colliding_output_files_are_refused_at_check_naming_both_analyses() {
    let cases = [
        (
            ("a", TIME_RESPONSE),
            ("a_fft", CAMPBELL),
            "analyses[1].name: \"a_fft\" would write a_fft.csv, which analyses[0] (\"a\", time_response) also writes",
        ),
        (
            ("r", HARMONIC_RESPONSE),
            ("r_orbit", CAMPBELL),
            "analyses[1].name: \"r_orbit\" would write r_orbit.csv, which analyses[0] (\"r\", harmonic_response) also writes",
        ),
        (
            ("h", HARMONIC_BALANCE),
            ("h_harmonics", CAMPBELL),
            "analyses[1].name: \"h_harmonics\" would write h_harmonics.csv, which analyses[0] (\"h\", harmonic_balance) also writes",
        ),
        // Only the plots collide: refused with and without --no-plots.
        (
            ("a", TIME_RESPONSE),
            ("a_orbit", CAMPBELL),
            "analyses[1].name: \"a_orbit\" would write a_orbit.svg, which analyses[0] (\"a\", time_response) also writes",
        ),
        // The later analysis' own files collide with the earlier one's.
        (
            ("a_poincare", CAMPBELL),
            ("a", TIME_RESPONSE),
            "analyses[1].name: \"a\" would write a_poincare.csv, which analyses[0] (\"a_poincare\", campbell) also writes",
        ),
    ];
    for (first, second, line) in cases {
        let config = with_analyses(&[first, second]);
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("c.toml"), &config).expect("write");
        let out = whirl(dir.path(), &["check", "c.toml"]);
        assert_eq!(out.status.code(), Some(1));
        assert_eq!(
            String::from_utf8_lossy(&out.stderr),
            format!("error: {line}\n")
        );
        let out = whirl(dir.path(), &["run", "c.toml", "--no-plots", "--out", "out"]);
        assert_eq!(out.status.code(), Some(1));
        assert_eq!(
            String::from_utf8_lossy(&out.stderr),
            format!("error: {line}\n")
        );
        expect_error(&config, &[line]);
    }
    // Names that only look alike are fine.
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("c.toml"),
        with_analyses(&[("a", TIME_RESPONSE), ("a_x", CAMPBELL)]),
    )
    .expect("write");
    assert_eq!(
        whirl(dir.path(), &["check", "c.toml"]).status.code(),
        Some(0)
    );
}

/// Every shipped example writes exactly the files its analyses declare (with the plots on), and
/// `summary.json` lists exactly those: the declared lists cannot drift from what is written.
#[test]
fn every_example_writes_exactly_the_files_it_declares() {
    let ctx = whirl::analyses::Context {
        plots: true,
        progress: false,
        ..Default::default()
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let mut n = 0;
    let mut paths: Vec<PathBuf> = std::fs::read_dir(example(""))
        .expect("examples/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("toml"))
        .collect();
    paths.sort();
    for p in paths {
        let config = whirl::Config::read(&p).expect("example parses");
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let out_dir = dir.path().join(&stem);
        let out = whirl(dir.path(), &["run", p.to_str().unwrap(), "--out", &stem]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{stem}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary = summary_of(&out_dir);
        let mut all = Vec::new();
        for a in &config.analyses {
            let declared = a.output_files(&ctx);
            let listed: Vec<String> =
                serde_json::from_value(summary["analyses"][a.name()]["files"].clone())
                    .expect("files list");
            assert_eq!(
                sorted(listed),
                sorted(declared.clone()),
                "{stem}: {}",
                a.name()
            );
            all.extend(declared);
        }
        let top: Vec<String> =
            serde_json::from_value(summary["files"].clone()).expect("top-level files");
        assert_eq!(sorted(top), sorted(all.clone()), "{stem}");
        all.push("summary.json".into());
        assert_eq!(files_in(&out_dir), sorted(all), "{stem}: the directory");
        n += 1;
    }
    assert!(n >= 20, "{n} examples");
}

#[cfg(unix)]
#[test]
fn planted_links_are_replaced_not_followed_and_nothing_outside_out_is_written() {
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().expect("temp dir");
    let outside = dir.path().join("outside");
    std::fs::create_dir(&outside).expect("mkdir");
    let victim = outside.join("victim.txt");
    std::fs::write(&victim, "precious\n").expect("write");
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).expect("mkdir");
    let names = ["c.csv", "c.svg", "c.png", "summary.json"];
    // The old predictable temporary names for the next 2000 process ids, and the
    // output names themselves, all pointing at the victim.
    let last_pid: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(std::process::id());
    let mut planted = Vec::new();
    for pid in last_pid..last_pid + 2000 {
        for n in names {
            planted.push(format!(".{n}.{pid}.tmp"));
        }
    }
    for p in &planted {
        symlink(&victim, out_dir.join(p)).expect("symlink");
    }
    for n in names {
        symlink(&victim, out_dir.join(n)).expect("symlink");
    }
    std::fs::write(dir.path().join("c.toml"), with_analyses(&[("c", CAMPBELL)])).expect("write");
    let out = whirl(dir.path(), &["run", "c.toml", "--out", "out"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&victim).expect("victim"),
        "precious\n"
    );
    assert_eq!(files_in(&outside), ["victim.txt"]);
    assert_eq!(files_in(dir.path()), ["c.toml", "out", "outside"]);
    for n in names {
        let m = std::fs::symlink_metadata(out_dir.join(n)).expect("output");
        assert!(m.file_type().is_file(), "{n} is a plain file now");
    }
    assert!(summary_of(&out_dir)["analyses"]["c"].is_object());
    // The planted links are still there, untouched; no temporary entry is left.
    let left: Vec<String> = files_in(&out_dir)
        .into_iter()
        .filter(|f| f.starts_with('.'))
        .collect();
    assert_eq!(left, sorted(planted));
}

#[test]
fn a_rerun_removes_the_files_of_the_previous_summary_it_does_not_write() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("out");
    let run = |config: &str, extra: &[&str]| {
        std::fs::write(dir.path().join("c.toml"), config).expect("write");
        let mut args = vec!["run", "c.toml", "--out", "out"];
        args.extend(extra);
        let out = whirl(dir.path(), &args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&with_analyses(&[("a", CAMPBELL), ("b", CAMPBELL)]), &[]);
    std::fs::write(out_dir.join("mine.txt"), "a user's file\n").expect("write");
    assert_eq!(
        files_in(&out_dir),
        [
            "a.csv",
            "a.png",
            "a.svg",
            "a_long.csv",
            "a_stability.png",
            "a_stability.svg",
            "b.csv",
            "b.png",
            "b.svg",
            "b_long.csv",
            "b_stability.png",
            "b_stability.svg",
            "mine.txt",
            "summary.json"
        ]
    );
    // Without b and without plots: b's files and a's plots go, the user's file stays.
    run(&with_analyses(&[("a", CAMPBELL)]), &["--no-plots"]);
    assert_eq!(
        files_in(&out_dir),
        ["a.csv", "a_long.csv", "mine.txt", "summary.json"]
    );
    let top: Vec<String> =
        serde_json::from_value(summary_of(&out_dir)["files"].clone()).expect("files");
    assert_eq!(top, ["a.csv", "a_long.csv"]);
    // A forged summary that lists paths outside the directory removes nothing there.
    let outside = dir.path().join("victim.csv");
    std::fs::write(&outside, "x\n").expect("write");
    std::fs::write(
        out_dir.join("summary.json"),
        r#"{"files": ["../victim.csv", "/etc/hostname", ".hidden", "mine.txt/"]}"#,
    )
    .expect("write");
    run(&with_analyses(&[("a", CAMPBELL)]), &["--no-plots"]);
    assert!(outside.exists());
    assert_eq!(
        files_in(&out_dir),
        ["a.csv", "a_long.csv", "mine.txt", "summary.json"]
    );
    // A FIFO in place of summary.json is not read (that would block) but replaced.
    #[cfg(unix)]
    {
        std::fs::remove_file(out_dir.join("summary.json")).expect("rm");
        let s = Command::new("mkfifo")
            .arg(out_dir.join("summary.json"))
            .status()
            .expect("mkfifo");
        assert!(s.success());
        run(&with_analyses(&[("a", CAMPBELL)]), &["--no-plots"]);
        assert!(std::fs::symlink_metadata(out_dir.join("summary.json"))
            .expect("summary")
            .is_file());
        assert_eq!(
            files_in(&out_dir),
            ["a.csv", "a_long.csv", "mine.txt", "summary.json"]
        );
    }
}

/// The bit of `sig` in the `SigCgt` mask of process `pid` (Linux): set once the process
/// catches the signal.
#[cfg(target_os = "linux")]
fn catches(pid: u32, sig: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("SigCgt:"))
                .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
        })
        .is_some_and(|m| m & (1 << (sig - 1)) != 0)
}

#[cfg(target_os = "linux")]
fn terminate(pid: u32) {
    let s = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .expect("kill");
    assert!(s.success());
}

/// A config whose run computes for seconds and writes about 130 MB (a time response of the
/// Fig. 14 rotor recorded at 10 µs from t = 0).
#[cfg(target_os = "linux")]
fn long_config() -> String {
    let t = std::fs::read_to_string(example("paper_fig14.toml")).expect("example");
    let t = t
        .replacen("t_end = 24.0", "t_end = 3.0 #", 1)
        .replacen("output_from = 19.2", "output_from = 0.0 #", 1)
        .replacen("output_step = 1.0e-4", "output_step = 1.0e-5", 1);
    assert!(t.contains("t_end = 3.0") && t.contains("output_step = 1.0e-5"));
    t
}

/// A temporary directory with a committed run (a Campbell diagram named `orbit`) in `out/`.
fn previous_run() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("out");
    std::fs::write(
        dir.path().join("old.toml"),
        with_analyses(&[("orbit", CAMPBELL)]),
    )
    .expect("write");
    assert_eq!(
        whirl(dir.path(), &["run", "old.toml", "--out", "out"])
            .status
            .code(),
        Some(0)
    );
    (dir, out_dir)
}

/// Every file in `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    files_in(dir)
        .into_iter()
        .map(|f| {
            let b = std::fs::read(dir.join(&f)).expect("read");
            (f, b)
        })
        .collect()
}

/// SIGTERM while the analyses compute: exit 143, one line, the previous run untouched.
#[cfg(target_os = "linux")]
#[test]
fn sigterm_during_the_run_leaves_the_previous_output() {
    let (dir, out_dir) = previous_run();
    let before = snapshot(&out_dir);
    std::fs::write(dir.path().join("c.toml"), long_config()).expect("write");
    let mut child = Command::new(BIN)
        .args(["run", "c.toml", "--out", "out"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Once the handler is installed (the run then computes for seconds).
    while !catches(child.id(), 15) {
        assert!(
            child.try_wait().expect("try_wait").is_none(),
            "whirl ended before it caught SIGTERM"
        );
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    terminate(child.id());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert_eq!(
        stderr,
        "error: interrupted by SIGTERM: nothing was being written\n"
    );
    let after = snapshot(&out_dir);
    assert_eq!(after, before, "the previous run, byte for byte");
}

/// SIGTERM while the files are being written: the private temporary directory is removed and
/// the directory holds the previous run, with exactly the files its summary.json lists.
#[cfg(target_os = "linux")]
#[test]
fn sigterm_during_the_write_removes_the_uncommitted_files() {
    let (dir, out_dir) = previous_run();
    let old_summary = std::fs::read(out_dir.join("summary.json")).expect("old summary");
    std::fs::write(dir.path().join("c.toml"), long_config()).expect("write");
    let mut child = Command::new(BIN)
        .args(["run", "c.toml", "--out", "out", "--no-plots"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Wait for the private directory to appear (the write phase has begun).
    let temp = loop {
        if let Some(t) = files_in(&out_dir)
            .into_iter()
            .find(|f| f.starts_with(".whirl-"))
        {
            break t;
        }
        assert!(
            child.try_wait().expect("try_wait").is_none(),
            "whirl ended before its write phase was seen (about 130 MB are written)"
        );
        std::thread::sleep(std::time::Duration::from_millis(1));
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        if let Ok(m) = std::fs::metadata(out_dir.join(&temp)) {
            assert_eq!(m.permissions().mode() & 0o777, 0o700, "private");
        }
    }
    terminate(child.id());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(
        stderr.starts_with("error: interrupted by SIGTERM: "),
        "{stderr}"
    );
    let left = files_in(&out_dir);
    assert!(
        !left.iter().any(|f| f.starts_with('.')),
        "no temporary entry: {left:?}"
    );
    let summary = std::fs::read(out_dir.join("summary.json")).expect("a committed summary");
    // The signal came while the first, 86 MB file was being written: the write stops at the
    // next file, the private directory is removed, and the previous run is what is committed,
    // with exactly the files its summary lists.
    assert_eq!(summary, old_summary, "the previous summary.json");
    let v: serde_json::Value = serde_json::from_slice(&summary).expect("json");
    let mut expected: Vec<String> = serde_json::from_value(v["files"].clone()).expect("files");
    expected.push("summary.json".into());
    assert_eq!(left, sorted(expected));
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: interrupted by SIGTERM: removed the uncommitted output {}",
            out_dir.join(&temp).display()
        )
    );
}

#[test]
fn an_incomplete_continuation_exits_3_unless_allowed() {
    let t = std::fs::read_to_string(example("hb_fold.toml")).expect("example");
    let t = t.replacen("max_step = 0.5 }", "max_step = 0.5, max_points = 5 }", 1);
    assert!(t.contains("max_points = 5"));
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), &t).expect("write");
    let out = whirl(dir.path(), &["run", "c.toml", "--out", "out", "--no-plots"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with(
            "error: analyses[0] (\"hb_fold\"): incomplete: stopped after max_points = 5 points"
        ),
        "{stderr}"
    );
    let o = dir.path().join("out");
    assert_eq!(
        files_in(&o),
        ["hb_fold.csv", "hb_fold_harmonics.csv", "summary.json"]
    );
    let s = summary_of(&o);
    assert_eq!(s["analyses"]["hb_fold"]["complete"], false);
    assert_eq!(s["analyses"]["hb_fold"]["points"], 5);
    let out = whirl(
        dir.path(),
        &[
            "run",
            "c.toml",
            "--out",
            "out",
            "--no-plots",
            "--allow-incomplete",
        ],
    );
    assert_eq!(out.status.code(), Some(0));
    // A complete run is 0 and says "complete": true.
    let out = whirl(
        dir.path(),
        &[
            "run",
            example("hb_fold.toml").to_str().unwrap(),
            "--out",
            "full",
            "--no-plots",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        summary_of(&dir.path().join("full"))["analyses"]["hb_fold"]["complete"],
        true
    );
}

/// `examples/unbalance_response.toml` with `--peak-to-peak`: the amplitude columns say
/// `_pkpk_m` and hold twice the zero-to-peak values, the summary states the convention and the
/// API 684 verdict (one critical speed near 1764 rpm, above the 900-1300 rpm range, pass); a bad
/// operating range is one line naming the field.
#[test]
fn unbalance_response_example_peak_to_peak_and_refusals() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cfg = example("unbalance_response.toml");
    let cfg = cfg.to_str().expect("utf-8 path");
    for (out, flag) in [("zp", None), ("pp", Some("--peak-to-peak"))] {
        let mut args = vec!["run", cfg, "--out", out, "--no-plots"];
        args.extend(flag);
        let o = whirl(dir.path(), &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (hz, rz) = csv(&dir.path().join("zp/unbalance.csv"));
    let (hp, rp) = csv(&dir.path().join("pp/unbalance.csv"));
    assert_eq!(hz[1], "amp_x_disk_m");
    assert_eq!(hp[1], "amp_x_disk_pkpk_m");
    assert_eq!(hp[5], "major_disk_pkpk_m");
    assert_eq!(hz[2], hp[2]);
    let v = |r: &Vec<Vec<String>>, i: usize, c: usize| -> f64 { r[i][c].parse().unwrap() };
    assert_eq!(v(&rp, 300, 1), 2.0 * v(&rz, 300, 1));
    assert_eq!(v(&rp, 300, 2), v(&rz, 300, 2));
    let s = summary_of(&dir.path().join("pp"));
    let a = &s["analyses"]["unbalance"];
    assert_eq!(a["amplitude"], "peak_to_peak");
    assert!(a["phase_convention"]
        .as_str()
        .unwrap()
        .starts_with("for each point P and direction d: d(t) = A cos(Omega t - phi)"));
    assert_eq!(a["verdict"]["verdict"], "pass", "{}", a["verdict"]);
    let pk = &a["peaks"]["disk"][0];
    let nc = pk["critical_speed_rpm"].as_f64().unwrap();
    assert!((nc - 1764.1).abs() < 0.05, "{nc}");
    assert_eq!(pk["separation_margin"]["required_pct"], 26.0);
    expect_error(
        &std::fs::read_to_string(example("unbalance_response.toml"))
            .unwrap()
            .replace("[900.0, 1300.0]", "[-5.0, 900.0]"),
        &["analyses[0].operating_range_rpm: the minimum operating speed must be > 0 rpm, got -5"],
    );
    expect_error(
        &std::fs::read_to_string(example("unbalance_response.toml"))
            .unwrap()
            .replace("[900.0, 1300.0]", "[1300.0, 900.0]"),
        &["analyses[0].operating_range_rpm: reversed range: max 900 < min 1300 rpm"],
    );
}
