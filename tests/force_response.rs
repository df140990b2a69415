//! Model-agnostic outputs through the `whirl` binary (issue 13, item 5): the rigid rotor at
//! 0 rpm under a harmonic force (`examples/force_response.toml`) gets its Poincare section at
//! the force's period and a periodic verdict, its steady state equals the closed-form linear
//! response; a harmonic-balance continuation in the force amplitude is exactly proportional to
//! it; a time history with two sources of one column name is refused at check; `time_response`
//! runs a list of speeds.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use whirl::whirl_core::faer::Mat;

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

fn run_config(cmd: &str, config: &str, extra: &[&str]) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    let mut args = vec![cmd, "c.toml"];
    if cmd == "run" {
        args.extend(["--out", "out"]);
    }
    args.extend_from_slice(extra);
    let out = Command::new(BIN)
        .args(&args)
        .current_dir(dir.path())
        .output()
        .expect("the whirl binary runs");
    (dir, out)
}

fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "whirl failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Exit 1 with a one-line error containing every needle, nothing written.
fn expect_error(cmd: &str, config: &str, needles: &[&str]) -> String {
    let (dir, out) = run_config(cmd, config, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "expected {n:?} in: {}", lines[0]);
    }
    assert!(!dir.path().join("out").exists(), "nothing written");
    stderr
}

/// A CSV file as its header and numeric rows.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json parses")
}

/// The analysis `name` in `summary.json`.
fn entry<'a>(s: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    s["analyses"]
        .get(name)
        .unwrap_or_else(|| panic!("no analysis {name} in {s}"))
}

/// The disk-x response per newton of force of the example's model, `X = (K - w^2 M + i w C)^-1
/// e_x` (complex, 5 DOFs), solved here by Gaussian elimination with partial pivoting on the
/// model's own matrices (independent of the library's harmonic solver).
fn receptance_x(w: f64) -> [(f64, f64); 5] {
    let config = whirl::Config::parse(&example_text("force_response.toml"), "force_response.toml")
        .expect("config");
    let model = config.build().expect("model");
    assert_eq!(model.speed(), 0.0);
    let n = model.ndof();
    assert_eq!(n, 5);
    let (mut m, mut c, mut k) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    model.mass(0.0, m.as_mut());
    model.damping(0.0, c.as_mut());
    model.stiffness(0.0, k.as_mut());
    // [A | b], complex as (re, im).
    let mut a = vec![vec![(0.0, 0.0); n + 1]; n];
    for i in 0..n {
        for j in 0..n {
            a[i][j] = (k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)]);
        }
    }
    a[0][n] = (1.0, 0.0); // the disk point's x row is DOF x (index 0)
    let mul = |p: (f64, f64), q: (f64, f64)| (p.0 * q.0 - p.1 * q.1, p.0 * q.1 + p.1 * q.0);
    let div = |p: (f64, f64), q: (f64, f64)| {
        let d = q.0 * q.0 + q.1 * q.1;
        ((p.0 * q.0 + p.1 * q.1) / d, (p.1 * q.0 - p.0 * q.1) / d)
    };
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&x, &y| {
                a[x][col]
                    .0
                    .hypot(a[x][col].1)
                    .total_cmp(&a[y][col].0.hypot(a[y][col].1))
            })
            .unwrap();
        a.swap(col, piv);
        for r in col + 1..n {
            let f = div(a[r][col], a[col][col]);
            for j in col..=n {
                let t = mul(f, a[col][j]);
                a[r][j] = (a[r][j].0 - t.0, a[r][j].1 - t.1);
            }
        }
    }
    let mut x = [(0.0, 0.0); 5];
    for r in (0..n).rev() {
        let mut s = a[r][n];
        for j in r + 1..n {
            let t = mul(a[r][j], x[j]);
            s = (s.0 - t.0, s.1 - t.1);
        }
        x[r] = div(s, a[r][r]);
    }
    x
}

/// At 0 rpm under `F_x = 1000 N sin(2 pi 7 t)` on the disk: the section is once per 1/7 s
/// (before: none, "unclassified: 0 Poincare points"), the verdict periodic with one point, and
/// every sample of x, y, theta_x, theta_y equals the closed-form steady state `Im(X F0 e^{iwt})`.
#[test]
fn a_force_at_rest_has_its_section_at_the_force_period_and_the_closed_form_steady_state() {
    let (dir, out) = run_config("run", &example_text("force_response.toml"), &[]);
    let stdout = ok(&out);
    assert!(stdout.contains("verdict: periodic, 1 point(s)"), "{stdout}");
    let s = summary(dir.path());
    let tr = entry(&s, "forced");
    let period = tr["poincare_period_s"].as_f64().expect("a section period");
    assert!((period - 1.0 / 7.0).abs() < 1e-15, "{period}");
    assert_eq!(tr["verdict"]["kind"], "periodic", "{tr}");
    assert_eq!(tr["verdict"]["points"], 1, "{tr}");
    let (h, rows) = csv(&dir.path().join("out/forced_poincare.csv"));
    assert_eq!(rows.len(), 22, "t = k/7 for k = 0..=21 in [0, 3]");
    for (k, r) in rows.iter().enumerate() {
        assert!((r[col(&h, "t_s")] - k as f64 / 7.0).abs() < 1e-12, "{r:?}");
    }

    let w = 2.0 * PI * 7.0;
    let x = receptance_x(w);
    let f0 = 1000.0;
    let amp = f0 * x[0].0.hypot(x[0].1);
    // The disk moves about 6 µm in x at 7 Hz; y and the axial DOF not at all.
    assert!(amp > 1e-6 && amp < 1e-5, "{amp}");
    let (h, rows) = csv(&dir.path().join("out/forced.csv"));
    assert!(rows.len() > 29_000);
    let mut worst: f64 = 0.0;
    for r in &rows {
        let t = r[col(&h, "t_s")];
        let (sn, cs) = (w * t).sin_cos();
        for (i, name) in ["x_m", "y_m", "z_m", "theta_x_rad", "theta_y_rad"]
            .iter()
            .enumerate()
        {
            // Im((re + i im) (cos + i sin)) = re sin + im cos.
            let exact = f0 * (x[i].0 * sn + x[i].1 * cs);
            worst = worst.max((r[col(&h, name)] - exact).abs());
        }
    }
    println!("steady amplitude {amp:.6e} m, worst deviation {worst:.3e} m");
    assert!(
        worst < 1e-6 * amp,
        "worst {worst:.3e} vs amplitude {amp:.3e}"
    );
    // The frequency response at 7 Hz (the grid has it) is the same compliance.
    let (h, rows) = csv(&dir.path().join("out/compliance.csv"));
    let r = rows
        .iter()
        .find(|r| (r[col(&h, "frequency_hz")] - 7.0).abs() < 1e-9)
        .expect("7 Hz on the grid");
    let disk = r[col(&h, "amax_over_f0_disk_m_per_N")];
    assert!(
        (disk - amp / f0).abs() < 1e-9 * amp / f0,
        "{disk} vs {}",
        amp / f0
    );
}

/// A harmonic-balance continuation in the force amplitude (a named parameter, N) of the
/// linear model: every DOF's amplitude is exactly proportional to it, and equals the closed
/// form; the CSV names the parameter with its unit.
#[test]
fn hb_continuation_in_the_force_amplitude_is_proportional_to_it() {
    let mut text = example_text("force_response.toml");
    text.push_str(
        r#"
[[analyses]]
name = "amplitude"
type = "harmonic_balance"
harmonics = 1
stability = false
continuation = { parameter = "excitations[0].amplitude", start = 100.0, stop = 2000.0, step = 100.0 }
"#,
    );
    let (dir, out) = run_config("run", &text, &[]);
    ok(&out);
    let (h, rows) = csv(&dir.path().join("out/amplitude.csv"));
    assert_eq!(h[0], "excitations_0_amplitude_N", "{h:?}");
    for d in [
        "x_h1_m",
        "y_h1_m",
        "z_h1_m",
        "theta_x_h1_rad",
        "theta_y_h1_rad",
    ] {
        col(&h, &format!("amp_{d}"));
    }
    let x = receptance_x(2.0 * PI * 7.0);
    let per_newton = x[0].0.hypot(x[0].1);
    assert!(rows.len() >= 10, "{} points", rows.len());
    let (first, last) = (rows[0][0], rows[rows.len() - 1][0]);
    assert!((first - 100.0).abs() < 1e-9 && (last - 2000.0).abs() < 1e-9);
    for r in &rows {
        let f = r[0];
        let ratio = r[col(&h, "max_abs_x_m")] / f;
        assert!(
            (ratio - per_newton).abs() < 1e-9 * per_newton,
            "at {f} N: {ratio:e} vs {per_newton:e}"
        );
        assert!((r[col(&h, "amp_x_h1_m")] / f - per_newton).abs() < 1e-9 * per_newton);
    }
    let s = summary(dir.path());
    assert_eq!(
        entry(&s, "amplitude")["parameter"],
        "excitations_0_amplitude_N"
    );
}

/// An unknown parameter name is refused at check, listing the model's parameters.
#[test]
fn an_unknown_continuation_parameter_lists_the_models() {
    let mut text = example_text("force_response.toml");
    text.push_str(
        r#"
[[analyses]]
name = "bad"
type = "harmonic_balance"
harmonics = 1
continuation = { parameter = "stiffness", start = 1.0, stop = 2.0, step = 0.1 }
"#,
    );
    expect_error(
        "check",
        &text,
        &[
            "analyses[2].continuation.parameter",
            "unknown parameter \"stiffness\"",
            "eccentricity_a",
            "excitations[0].amplitude",
        ],
    );
}

/// A bearing named `dot` gives the point columns `x_dot`, `y_dot`, which are also the
/// velocities of DOFs x and y: refused at check, naming the analysis and both sources (before:
/// a CSV with two `x_dot` columns).
#[test]
fn duplicate_history_columns_are_refused_at_check() {
    let text = edit(
        &example_text("force_response.toml"),
        "name = \"right\"",
        "name = \"dot\"",
    );
    expect_error(
        "check",
        &text,
        &[
            "analyses[0]: time-history column \"x_dot\" comes from both point \"dot\" (x) and the velocity of DOF \"x\"",
        ],
    );
}

/// `speeds_rpm` on a time response: a run per speed, the CSVs with a leading `speed_rpm`
/// column, a `speeds` list in the summary with each speed's section (once per revolution of
/// the unbalanced rotor) and verdict; the budget counts every run.
#[test]
fn time_response_runs_a_list_of_speeds() {
    let text = example_text("paper_fig5.toml");
    assert!(text.contains("type = \"time_response\""));
    let (dir, out) = {
        let t = text
            .lines()
            .map(|l| {
                if l.starts_with("t_end") {
                    "t_end = 0.3\nspeeds_rpm = { start = 500.0, stop = 1000.0, step = 500.0 }"
                        .to_string()
                } else if l.starts_with("output_from") {
                    "output_from = 0.0".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        run_config("run", &t, &[])
    };
    let stdout = ok(&out);
    assert!(stdout.contains("500 rpm: verdict: periodic"), "{stdout}");
    assert!(stdout.contains("1000 rpm: verdict: periodic"), "{stdout}");
    let s = summary(dir.path());
    let name = "orbit".to_string();
    let (h, rows) = csv(&dir.path().join(format!("out/{name}.csv")));
    assert_eq!(&h[..3], &["speed_rpm", "t_s", "x_m"]);
    let at = |rpm: f64| rows.iter().filter(|r| r[0] == rpm).count();
    assert_eq!(at(500.0) + at(1000.0), rows.len());
    assert_eq!(at(500.0), at(1000.0));
    let speeds = entry(&s, &name)["speeds"].as_array().unwrap().clone();
    assert_eq!(speeds.len(), 2);
    for (e, rpm) in speeds.iter().zip([500.0, 1000.0]) {
        assert_eq!(e["speed_rpm"], rpm);
        let p = e["poincare_period_s"].as_f64().unwrap();
        assert!((p - 60.0 / rpm).abs() < 1e-12, "{p}");
        assert_eq!(e["verdict"]["kind"], "periodic", "{e}");
    }
    let (h, _) = csv(&dir.path().join(format!("out/{name}_poincare.csv")));
    assert_eq!(h[0], "speed_rpm");
}

/// The budget counts every speed's run: a window that fits `--max-output-mb 1` once is
/// refused at check for two speeds, naming the field.
#[test]
fn time_response_speeds_count_against_the_budget() {
    let t = edit(
        &example_text("paper_fig5.toml"),
        "t_end = 0.3",
        "t_end = 0.1",
    );
    let (_, out) = run_config("check", &t, &["--max-output-mb", "1"]);
    ok(&out);
    let t2 = edit(
        &t,
        "t_end = 0.1",
        "t_end = 0.1\nspeeds_rpm = [500.0, 1000.0]",
    );
    let (dir, out) = run_config("check", &t2, &["--max-output-mb", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("analyses[0].output_step: 2.0e3 output samples"),
        "{stderr}"
    );
    assert!(!dir.path().join("out").exists());
}
