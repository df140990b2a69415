//! Every size a config derives is bounded before it is allocated (issue 12, section 2): each of
//! these configs aborted on an allocation, panicked, ran without end or "succeeded" with empty
//! output; each must now be refused by `whirl run` and `whirl check` with one line naming the
//! field, the number and the limit, and write nothing.
//!
//! The binary runs under `ulimit -v 4000000` (4 GB of address space) and `timeout 60`, so a
//! regression fails fast (an allocation failure or a timeout is not exit code 1) instead of
//! taking the machine's memory.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");

/// The Fig. 5 rotor (linear bearings, 1000 rpm), no analyses.
fn rotor() -> String {
    let t = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/paper_fig5.toml"),
    )
    .expect("examples/paper_fig5.toml");
    t[..t.find("[[analyses]]").expect("analyses")].to_string()
}

/// The hb_fold rotor (cubic bearings) with its base excitation, no analyses.
fn cubic_rotor() -> String {
    let t = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/hb_fold.toml"),
    )
    .expect("examples/hb_fold.toml");
    t[..t.find("[[analyses]]").expect("analyses")].to_string()
}

const BASE_X: &str = "[[excitations]]\ntype = \"base_harmonic\"\nmotion = \"translation_x\"\namplitude = 2.0e-4\nfrequency_ratio = 0.5\n";

/// `whirl <args>` in `dir`, limited to 4 GB of address space and 60 s.
fn whirl(dir: &Path, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4000000; exec timeout 60 \"$0\" \"$@\"")
        .arg(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the whirl binary runs")
}

/// `whirl run` and `whirl check` of `config` (with `extra` arguments) both fail with exit code
/// 1 and one `error:` line containing every needle; nothing is written.
fn expect_refused(config: &str, extra: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), config).expect("write config");
    for cmd in ["check", "run"] {
        let mut args = vec![cmd, "c.toml"];
        if cmd == "run" {
            args.extend(["--out", "out", "--no-plots"]);
        }
        args.extend(extra);
        let out = whirl(dir.path(), &args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{cmd}: exit code; stderr: {stderr}"
        );
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{cmd}: one line: {stderr}");
        assert!(lines[0].starts_with("error: "), "{stderr}");
        for n in needles {
            assert!(
                lines[0].contains(n),
                "{cmd}: expected {n:?} in: {}",
                lines[0]
            );
        }
        assert!(out.stdout.is_empty(), "{cmd}: nothing on stdout");
        let files: Vec<_> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(files, vec!["c.toml"], "{cmd}: nothing written");
    }
}

fn time_response(fields: &str) -> String {
    format!(
        "{}[[analyses]]\nname = \"o\"\ntype = \"time_response\"\n{fields}\n",
        rotor()
    )
}

#[test]
fn time_response_output_grids_and_sections_are_bounded() {
    // 3e11 samples: an 8e11-byte allocation abort.
    expect_refused(
        &time_response("t_end = 0.3\noutput_step = 1.0e-12\nsolver = { type = \"dopri5\" }"),
        &[],
        &[
            "analyses[0].output_step: 3.0e11 output samples (2.5e14 bytes)",
            "the limit is 2000 MB (--max-output-mb), 2.4e6 output samples",
        ],
    );
    // 3e299 samples: the count wrapped to 0 and the run "succeeded" with empty CSVs and a
    // periodic verdict.
    expect_refused(
        &time_response("t_end = 0.3\noutput_step = 1.0e-300\nsolver = { type = \"dopri5\" }"),
        &[],
        &["analyses[0].output_step: 3.0e299 output samples"],
    );
    // 1.7e13 Poincare times (one per revolution over 1e12 s) were built up front.
    expect_refused(
        &time_response("t_end = 1.0e12\noutput_step = 1.0e9\nsolver = { type = \"dopri5\" }"),
        &[],
        &["analyses[0].t_end: 1.7e13 Poincare points"],
    );
}

#[test]
fn fixed_step_solvers_are_bounded_by_max_steps() {
    // 3e12 steps of rk4 or newmark ran for hours.
    for solver in ["rk4", "newmark"] {
        expect_refused(
            &time_response(&format!(
                "t_end = 3.0\noutput_from = 2.9\noutput_step = 0.01\nsolver = {{ type = \"{solver}\", step = 1.0e-12 }}"
            )),
            &[],
            &["analyses[0].solver.step: 3.0e12 steps over 3 s; the limit is analyses[0].solver.max_steps = 1.0e7"],
        );
    }
    // The limit is the config's own.
    expect_refused(
        &time_response(
            "t_end = 3.0\noutput_from = 2.9\noutput_step = 0.01\nsolver = { type = \"rk4\", step = 1.0e-4, max_steps = 1000 }",
        ),
        &[],
        &["analyses[0].solver.step: 3.0e4 steps over 3 s; the limit is analyses[0].solver.max_steps = 1.0e3"],
    );
}

#[test]
fn the_limit_is_max_output_mb() {
    // Fig. 5's 0.3 s at 1e-4 s: 3001 samples, about 2.5 MB: refused at 1 MB, accepted at 3.
    let c = time_response(
        "t_end = 0.3\noutput_step = 1.0e-4\ninitial_state = { type = \"linear_steady_state\" }\nsolver = { type = \"dopri5\" }",
    );
    expect_refused(
        &c,
        &["--max-output-mb", "1"],
        &["analyses[0].output_step: 3.0e3 output samples (2.5e6 bytes); the limit is 1 MB (--max-output-mb), 1.2e3 output samples"],
    );
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("c.toml"), &c).expect("write config");
    let out = whirl(dir.path(), &["check", "c.toml", "--max-output-mb", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn sweeps_are_bounded_in_the_product_of_their_axes() {
    // 1e6 frequencies x 1e6 speeds, each axis under the 1e7 cap: the product was not checked.
    expect_refused(
        &format!(
            "{}{BASE_X}[[analyses]]\nname = \"s\"\ntype = \"frequency_response\"\nexcitation = 0\nfrequency_hz = {{ start = 1.0, stop = 2.0, step = 1.0e-6 }}\nspeeds_rpm = {{ start = 0.0, stop = 1.0, step = 1.0e-6 }}\n",
            rotor()
        ),
        &[],
        &["analyses[0].frequency_hz: 1.0e12 frequency-speed points"],
    );
    // A Campbell diagram of 5e6 speeds (24 GB: 976 bytes per speed and mode of the 5-DOF
    // rotor with tracking and the long CSV, campbell.rs `check_budget`).
    expect_refused(
        &format!(
            "{}[[analyses]]\nname = \"c\"\ntype = \"campbell\"\nspeeds_rpm = {{ start = 0.0, stop = 1000.0, step = 2.0e-4 }}\n",
            rotor()
        ),
        &[],
        &["analyses[0].speeds_rpm: 5.0e6 speeds (2.4e10 bytes)"],
    );
    // A range whose count overflows is too many, not empty.
    expect_refused(
        &format!(
            "{}[[analyses]]\nname = \"c\"\ntype = \"campbell\"\nspeeds_rpm = {{ start = 0.0, stop = 1000.0, step = 1.0e-300 }}\n",
            rotor()
        ),
        &[],
        &["analyses[0].speeds_rpm: 1.0e303 points is too many (at most 1e7)"],
    );
}

#[test]
fn harmonic_balance_samples_and_points_are_bounded() {
    let hb = |fields: &str| {
        format!(
            "{}[[analyses]]\nname = \"h\"\ntype = \"harmonic_balance\"\n{fields}\n",
            cubic_rotor()
        )
    };
    // usize::MAX / 2 samples: "capacity overflow" panic.
    expect_refused(
        &hb("harmonics = 1\nsamples = 9223372036854775807"),
        &[],
        &["analyses[0].samples: 9.2e18 AFT samples"],
    );
    // 1e12 samples: an 8e12-byte allocation abort.
    expect_refused(
        &hb("harmonics = 1\nsamples = 1000000000000"),
        &[],
        &["analyses[0].samples: 1.0e12 AFT samples"],
    );
    // A continuation of 1e12 points of 1e-9 Hz ran without end.
    expect_refused(
        &hb("harmonics = 5\ncontinuation = { parameter = \"excitation_frequency\", excitation = 0, start = 25.0, stop = 40.0, step = 1.0e-9, max_step = 1.0e-9, max_points = 1000000000000 }"),
        &[],
        &["analyses[0].continuation.max_points: 1.0e12 solution points"],
    );
}

#[test]
fn rapier_windows_and_steps_are_bounded() {
    let rc = |fields: &str| {
        format!(
            "{}[[analyses]]\nname = \"r\"\ntype = \"rapier_crosscheck\"\n{fields}\n",
            rotor()
        )
    };
    // A 1e6 s window: 2e10 steps at the default 5e-5 s (a 1.6e11-byte allocation abort).
    expect_refused(
        &rc("window = { seconds = 1.0e6 }"),
        &[],
        &["analyses[0].window: 2.0e10 rapier steps"],
    );
    // A 1e-12 s step over the default 8 revolutions (0.48 s): 4.8e11 steps.
    expect_refused(
        &rc("dts = [1.0e-4, 1.0e-12]"),
        &[],
        &["analyses[0].dts[1]: 4.8e11 rapier steps"],
    );
}
