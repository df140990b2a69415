//! The `whirl` binary on the time-domain, harmonic-balance and rapier analyses (issues 3-5):
//! short runs that write the contract's files, `whirl check` on every example, `whirl
//! crosscheck`, and bad input for each (one-line error, exit 1, nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn example_text(name: &str) -> String {
    std::fs::read_to_string(examples_dir().join(name)).expect("example")
}

fn whirl(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the whirl binary runs")
}

/// `text` with `from` replaced (which must occur).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the config contains {from:?}");
    text.replacen(from, to, 1)
}

/// Writes `config` into a temp dir and runs `whirl <cmd> c.toml --out out`.
fn run_config(cmd: &str, config: &str) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let out = whirl(dir.path(), &[cmd, "c.toml", "--out", "out"]);
    (dir, out)
}

fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "whirl failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.lines().count() > 1, "{} has rows", path.display());
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect()
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json parses")
}

/// A one-line error containing every needle, exit 1, no panic, nothing written.
fn expect_error(cmd: &str, config: &str, needles: &[&str]) {
    let (dir, out) = run_config(cmd, config);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "expected {n:?} in: {}", lines[0]);
    }
    assert!(!dir.path().join("out").exists(), "nothing written");
}

fn fig14_short() -> String {
    let t = example_text("paper_fig14.toml");
    let t = edit(&t, "t_end = 24.0", "t_end = 0.6");
    edit(&t, "output_from = 19.2", "output_from = 0.3")
}

const HISTORY: [&str; 10] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "theta_x_rad",
    "theta_y_rad",
    "x_left_m",
    "y_left_m",
    "x_right_m",
    "y_right_m",
];

#[test]
fn every_example_passes_check() {
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(examples_dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        let out = whirl(dir.path(), &["check", p.to_str().unwrap()]);
        let stdout = ok(&out);
        assert!(stdout.contains(": ok: "), "{stdout}");
        n += 1;
    }
    assert!(n >= 20, "{n} examples");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "check writes nothing"
    );
}

#[test]
fn check_reports_bad_analyses_without_running() {
    let t = edit(&fig14_short(), "output_step = 1.0e-4", "output_step = 0.0");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), &t).unwrap();
    let out = whirl(dir.path(), &["check", "c.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("analyses[0].output_step"));
    assert!(!dir.path().join("out").exists());
}

#[test]
fn time_response_writes_history_spectrum_poincare_and_verdict() {
    let (dir, out) = run_config("run", &fig14_short());
    let stdout = ok(&out);
    assert!(stdout.contains("verdict: "), "{stdout}");
    let o = dir.path().join("out");
    assert_eq!(&header(&o.join("orbit.csv"))[..10], &HISTORY);
    let fft = header(&o.join("orbit_fft.csv"));
    assert_eq!(fft[0], "frequency_hz");
    let amp: Vec<String> = HISTORY[1..].iter().map(|c| format!("amp_{c}")).collect();
    assert_eq!(&fft[1..10], &amp[..]);
    assert_eq!(&header(&o.join("orbit_poincare.csv"))[..10], &HISTORY);
    for plot in ["orbit_orbit", "orbit_fft", "orbit_poincare"] {
        for ext in ["svg", "png"] {
            assert!(o.join(format!("{plot}.{ext}")).is_file(), "{plot}.{ext}");
        }
    }
    let s = summary(dir.path());
    let a = &s["analyses"]["orbit"];
    assert_eq!(a["type"], "time_response");
    assert!(a["verdict"]["kind"].is_string(), "{a}");
    assert!(a["verdict_text"].is_string());
    for k in [
        "accepted_steps",
        "rejected_steps",
        "rhs_evaluations",
        "jacobian_evaluations",
        "newton_iterations",
        "wall_time_s",
    ] {
        assert!(a["solver"][k].is_number(), "{k}: {a}");
    }
    assert_eq!(a["solver"]["solver"], "dopri5");
    // The x spectrum peaks at the spin frequency fs = 16.67 Hz: order 1 of the spin, `1x`.
    let x = a["peaks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["column"] == "x_m")
        .unwrap();
    assert_eq!(x["unit"], "m");
    let f0 = x["peaks"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f0 - 1000.0 / 60.0).abs() < 0.5, "{f0}");
    let order = x["peaks"][0]["order"].as_f64().unwrap();
    assert!((order - f0 / (1000.0 / 60.0)).abs() < 1e-12, "{order}");
    assert_eq!(x["peaks"][0]["order_label"], "1x");
}

#[test]
fn the_linear_steady_state_is_periodic_with_every_solver() {
    let t = example_text("paper_fig5.toml");
    let t = edit(&t, "t_end = 0.3", "t_end = 0.24");
    for solver in [
        "{ type = \"dopri5\", rtol = 1.0e-10, atol = 1.0e-14 }",
        "{ type = \"rk4\", step = 1.0e-4 }",
        "{ type = \"newmark\", step = 2.0e-5 }",
    ] {
        let c = edit(
            &t,
            "{ type = \"dopri5\", rtol = 1.0e-10, atol = 1.0e-14 }",
            solver,
        );
        let (dir, out) = run_config("run", &c);
        ok(&out);
        let a = &summary(dir.path())["analyses"]["orbit"];
        assert_eq!(a["verdict"]["kind"], "periodic", "{solver}: {a}");
        assert_eq!(a["verdict"]["points"], 1, "{solver}");
    }
}

#[test]
fn time_response_bad_input() {
    let t = fig14_short();
    expect_error(
        "run",
        &edit(&t, "output_step = 1.0e-4", "output_step = -1.0e-4"),
        &["analyses[0].output_step", "> 0"],
    );
    expect_error(
        "run",
        &edit(&t, "output_from = 0.3", "output_from = 2.0"),
        &["analyses[0].output_from", "t_end"],
    );
    expect_error(
        "run",
        &edit(&t, "rtol = 1.0e-9", "rtol = 0.0"),
        &["analyses[0].solver.rtol"],
    );
    expect_error(
        "run",
        &edit(
            &t,
            "solver = { type = \"dopri5\", rtol = 1.0e-9, atol = 1.0e-12 }",
            "solver = { type = \"rk4\", step = 0.0 }",
        ),
        &["analyses[0].solver.step"],
    );
    expect_error(
        "run",
        &edit(
            &t,
            "solver = { type = \"dopri5\", rtol = 1.0e-9, atol = 1.0e-12 }",
            "solver = { type = \"rk2\" }",
        ),
        &[
            "analyses[0].solver.type: unknown type \"rk2\"",
            "dopri5",
            "newmark",
            "rk4",
        ],
    );
    // A diverging solver: rk4 far beyond its stability limit overflows.
    let t = edit(&t, "t_end = 0.6", "t_end = 50.0");
    let t = edit(&t, "output_from = 0.3", "output_from = 0.0");
    expect_error(
        "run",
        &edit(
            &t,
            "solver = { type = \"dopri5\", rtol = 1.0e-9, atol = 1.0e-12 }",
            "solver = { type = \"rk4\", step = 0.05 }",
        ),
        &["solver rk4 failed at t = ", "non-finite"],
    );
}

#[test]
fn harmonic_balance_single_point_and_continuation() {
    let (dir, out) = run_config("run", &example_text("hb_linear.toml"));
    ok(&out);
    let o = dir.path().join("out");
    let h = header(&o.join("hb_linear.csv"));
    assert_eq!(h[0], "speed_rpm");
    for c in [
        "amax_disk_m",
        "amax_left_m",
        "amax_right_m",
        "max_abs_x_m",
        "amp_x_h1_m",
        "amp_theta_x_h1_rad",
        "stable",
        "leading_exponent_imag_rad_per_s",
    ] {
        assert!(h.iter().any(|x| x == c), "{c} in {h:?}");
    }
    assert!(!header(&o.join("hb_linear_harmonics.csv")).is_empty());
    let a = &summary(dir.path())["analyses"]["hb_linear"];
    assert_eq!(a["points"], 1);
    assert_eq!(a["stable"], true);

    // The Fig. 14 rotor with a small H, continued over a short speed range.
    let t = edit(&example_text("hb_fig14_cubic.toml"), "harmonics = 11", "harmonics = 3\ncontinuation = { parameter = \"speed\", start = 900.0, stop = 1000.0, step = 25.0 }");
    let (dir, out) = run_config("run", &t);
    ok(&out);
    let o = dir.path().join("out");
    assert_eq!(header(&o.join("hb_fig14.csv"))[0], "speed_rpm");
    assert!(o.join("hb_fig14_harmonics.csv").is_file());
    assert!(o.join("hb_fig14.png").is_file() && o.join("hb_fig14.svg").is_file());
    let a = &summary(dir.path())["analyses"]["hb_fig14"];
    assert!(a["points"].as_u64().unwrap() >= 3, "{a}");
    assert!(a["turning_points"].is_array() && a["stable_points"].is_number());
}

/// `amax_<point>_m` includes the static offset, `amax_vibration_<point>_m` does not: the linear
/// rotor of `hb_linear.toml` (isotropic bearings, a circular unbalance orbit) under gravity keeps
/// its vibration amplitude (superposition, to 1e-9), and its `amax` is the sag plus that
/// amplitude (the orbit is a circle about the sagged centre, to 1e-9); without gravity the two
/// are equal.
#[test]
fn harmonic_balance_amax_with_and_without_the_static_offset() {
    let run = |text: &str| {
        let (dir, out) = run_config("run", text);
        ok(&out);
        let path = dir.path().join("out/hb_linear.csv");
        let h = header(&path);
        let text = std::fs::read_to_string(&path).unwrap();
        let row: Vec<f64> = text
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let get = |c: &str| {
            row[h
                .iter()
                .position(|x| x == c)
                .unwrap_or_else(|| panic!("{c} in {h:?}"))]
        };
        let s = summary(dir.path());
        let a = &s["analyses"]["hb_linear"];
        // The CSV holds 13 significant digits, summary.json all of them.
        for (key, col) in [
            ("amax", "amax_disk_m"),
            ("amax_vibration", "amax_vibration_disk_m"),
        ] {
            let v = a[key]["disk"].as_f64().expect(key);
            assert!(
                (v - get(col)).abs() <= 1e-11 * v,
                "{key}: {v} vs {}",
                get(col)
            );
        }
        (
            get("amax_disk_m"),
            get("amax_vibration_disk_m"),
            get("amp_x_h0_m").hypot(get("amp_y_h0_m")),
        )
    };
    let base = example_text("hb_linear.toml");
    let (a0, v0, c0) = run(&base);
    assert!(c0 <= 1e-12 * v0, "no static part: {c0}");
    assert!((a0 - v0).abs() <= 1e-12 * v0, "{a0} vs {v0}");
    let (a, v, sag) = run(&edit(
        &base,
        "damping_ratio = 0.001",
        "damping_ratio = 0.001\ngravity = [0.0, -9.81, 0.0]",
    ));
    // The sag (m g / k_total, 2.8e-4 m) is larger than the orbit (v0), so the check sees it.
    assert!(sag > v0, "sag {sag} vs orbit {v0}");
    assert!((v - v0).abs() <= 1e-9 * v0, "vibration {v} vs {v0}");
    assert!(
        (a - (sag + v0)).abs() <= 1e-9 * a,
        "amax {a} vs {sag} + {v0}"
    );
}

/// The turning points of `hb_fold.toml` (cubic bearings, a base-excited fold) carry `amax` and
/// `amax_vibration` per orbit point and `max_abs` per DOF keyed with units as the CSV's
/// `max_abs_<dof>_<unit>` columns; the fold's value lies between its neighbours' computed rows.
#[test]
fn harmonic_balance_turning_points_name_their_units() {
    let (dir, out) = run_config("run", &example_text("hb_fold.toml"));
    ok(&out);
    let path = dir.path().join("out/hb_fold.csv");
    let h = header(&path);
    let text = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let columns: Vec<&str> = h
        .iter()
        .filter_map(|c| c.strip_prefix("max_abs_"))
        .collect();
    assert!(
        columns.contains(&"x_m") && columns.contains(&"theta_x_rad"),
        "{h:?}"
    );
    let s = summary(dir.path());
    let turning = s["analyses"]["hb_fold"]["turning_points"]
        .as_array()
        .expect("turning_points");
    assert!(!turning.is_empty(), "hb_fold has folds");
    for t in turning {
        let m = t["max_abs"].as_object().expect("max_abs");
        let mut keys: Vec<&str> = m.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut want = columns.clone();
        want.sort_unstable();
        assert_eq!(keys, want, "{t}");
        assert!(
            t["amax"]["disk"].is_number() && t["amax_vibration"]["disk"].is_number(),
            "{t}"
        );
        // z is the excited DOF: its value at the fold lies within the two computed points
        // around it (rows index - 1 and index), up to the refinement's overshoot of a fold.
        let i = t["index"].as_u64().unwrap() as usize;
        let c = h.iter().position(|x| x == "max_abs_z_m").unwrap();
        let (a, b) = (rows[i - 1][c], rows[i][c]);
        let z = m["z_m"].as_f64().unwrap();
        let (lo, hi) = (a.min(b), a.max(b));
        assert!(z > 0.9 * lo && z < 1.1 * hi, "fold z {z} vs rows {a}, {b}");
    }
}

/// `speeds_rpm`: points at each speed become one curve over the speeds; a continuation at each
/// speed gets a leading `speed_rpm` column and a summary entry per speed.
#[test]
fn harmonic_balance_at_several_speeds() {
    let t = edit(
        &example_text("hb_fig14_cubic.toml"),
        "harmonics = 11",
        "harmonics = 3\nspeeds_rpm = [800.0, 900.0, 1000.0]",
    );
    let (dir, out) = run_config("run", &t);
    ok(&out);
    let o = dir.path().join("out");
    assert_eq!(header(&o.join("hb_fig14.csv"))[0], "speed_rpm");
    let rows = std::fs::read_to_string(o.join("hb_fig14.csv")).unwrap();
    assert_eq!(rows.lines().count(), 4, "{rows}");
    let first: f64 = rows
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(first, 800.0, "{rows}");
    assert_eq!(summary(dir.path())["analyses"]["hb_fig14"]["points"], 3);

    let t = edit(
        &example_text("hb_speeds.toml"),
        "start = 10.0, stop = 40.0",
        "start = 28.0, stop = 31.0",
    );
    let t = edit(&t, "stability = true", "stability = false");
    let t = edit(&t, "[0.0, 1500.0, 3000.0]", "[0.0, 3000.0]");
    let (dir, out) = run_config("run", &t);
    let text = ok(&out);
    assert!(text.contains("3000 rpm: "), "{text}");
    let o = dir.path().join("out");
    let h = header(&o.join("hb_speeds.csv"));
    assert_eq!(&h[..2], ["speed_rpm", "frequency_hz"], "{h:?}");
    assert_eq!(header(&o.join("hb_speeds_harmonics.csv"))[0], "speed_rpm");
    assert!(o.join("hb_speeds.png").is_file());
    let a = &summary(dir.path())["analyses"]["hb_speeds"];
    let speeds = a["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 2, "{a}");
    assert_eq!(speeds[1]["speed_rpm"], 3000.0);
    assert!(speeds[1]["points"].as_u64().unwrap() >= 3, "{a}");

    expect_error(
        "run",
        &edit(&t, "[0.0, 3000.0]", "[0.0, -5.0]"),
        &["analyses[0].speeds_rpm", ">= 0"],
    );
}

#[test]
fn harmonic_balance_bad_input() {
    let t = example_text("hb_linear.toml");
    expect_error(
        "run",
        &edit(&t, "harmonics = 1", "harmonics = 0"),
        &["analyses[0].harmonics", ">= 1"],
    );
    expect_error(
        "run",
        &edit(&t, "harmonics = 1", "harmonics = 3\nsamples = 4"),
        &["analyses[0].samples", "2H + 1"],
    );
    expect_error(
        "run",
        &edit(&t, "harmonics = 1", "harmonics = 1\nharmonix = 2"),
        &["unknown field `harmonix`"],
    );
}

/// The Fig. 5 cross-check over one revolution at two time steps.
fn crosscheck_short() -> String {
    let t = example_text("crosscheck_fig5_unbalance.toml");
    let t = edit(
        &t,
        "dts = [5.0e-5, 2.5e-5, 1.25e-5]",
        "dts = [1.0e-4, 5.0e-5]",
    );
    edit(&t, "revolutions = 8.0", "revolutions = 1.0")
}

#[test]
fn rapier_crosscheck_run_and_subcommand() {
    let (dir, out) = run_config("run", &crosscheck_short());
    ok(&out);
    let o = dir.path().join("out");
    assert_eq!(
        header(&o.join("crosscheck.csv")),
        [
            "dt_s",
            "quantity",
            "kind",
            "ode_m",
            "rapier_m",
            "ode_hz",
            "rapier_hz",
            "relative_difference"
        ]
    );
    assert!(o.join("crosscheck.png").is_file());
    let a = &summary(dir.path())["analyses"]["crosscheck"];
    let e = a["max_relative_error"].as_f64().unwrap();
    assert!(e < 5e-3, "{a}");
    assert!(a["reference"].as_str().unwrap().contains("dopri5"));

    // `whirl crosscheck` on the same config prints the table and writes the same files.
    let (dir, out) = run_config("crosscheck", &crosscheck_short());
    let stdout = ok(&out);
    assert!(stdout.contains("extrapolated to dt -> 0"), "{stdout}");
    assert!(dir.path().join("out/crosscheck.csv").is_file());
}

#[test]
fn rapier_crosscheck_bad_input() {
    let t = crosscheck_short();
    expect_error(
        "run",
        &edit(&t, "dts = [1.0e-4, 5.0e-5]", "dts = [5.0e-5, 1.0e-4]"),
        &["analyses[0].dts[1]", "decrease"],
    );
    expect_error(
        "run",
        &edit(&t, "dts = [1.0e-4, 5.0e-5]", "dts = [1.0e-4]"),
        &["analyses[0].dts", "at least two"],
    );
    // Two base rotation axes at once: the rapier build cannot represent it.
    let two = format!(
        "{t}\n[[excitations]]\ntype = \"base_harmonic\"\nmotion = \"rotation_x\"\namplitude = 1.0e-4\nfrequency_ratio = 0.5\n\n[[excitations]]\ntype = \"base_harmonic\"\nmotion = \"rotation_y\"\namplitude = 1.0e-4\nfrequency_ratio = 0.5\n"
    );
    expect_error("crosscheck", &two, &["rotation"]);
}
