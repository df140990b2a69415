//! Seeded mutation test over the shipped examples (`examples/*.toml`), issue 12 section 4.
//!
//! Each example is parsed into a `toml::Table`; a fixed-seed generator picks `MUTANTS_PER_EXAMPLE`
//! mutations of it: a number replaced by NaN, inf, -inf, 0, its negative, 1e308 or 1e-308 (an
//! integer also by -1 and i64::MAX); a key deleted (or an array element removed); a key
//! duplicated (textually, in the serialised config: a TOML parser must refuse it); a value of the
//! wrong type (a string for a number, a table for an array, a number for a string or a table, an
//! array for a number). Each mutant is run by the built binary, `whirl check` then
//! `whirl run --out <dir> --no-plots`, each under a time limit (`CPU_LIMIT_S` of CPU time,
//! `setrlimit(RLIMIT_CPU)`, and a wall-time backstop) and an address-space limit
//! (`MEMORY_LIMIT`, `setrlimit(RLIMIT_AS)`), both set in the child before exec.
//!
//! Every case must end in one of three ways (the guide's rule for user input):
//! - exit code 1 and exactly one `error: ` line on stderr (other lines only `warning: `);
//! - exit code 0, and every number in every output CSV finite;
//! - exit code 3 (an analysis incomplete, its files written): `error:` lines that say
//!   `incomplete`, and every CSV number finite.
//!
//! Never a panic (`panicked` on stderr), a signal (an abort on a failed allocation, a kill by
//! the time limit) or another exit code. A mutant that `check` refuses must be refused by `run`
//! too (check validates what run would run).
//!
//! The failing mutants that longer runs found (more mutants, other seeds) are run every time
//! as well ([`FOUND_BY_LONGER_RUNS`]: rapier windows of 1e308 revolutions or at 1e-308 rpm,
//! `t_end = 1e308`, which ran until killed or aborted before the size budget). Every case is
//! asserted: there is no list of tolerated failures.
//!
//! Cost: about 12 s with a release build on 2 cores (two cases at a time, each child on one
//! rayon thread).

use std::fmt::Write as _;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use toml::{Table, Value};

const BIN: &str = env!("CARGO_BIN_EXE_whirl");
const SEED: u64 = 12;
const MUTANTS_PER_EXAMPLE: usize = 8;
/// CPU time of one command (`RLIMIT_CPU`: SIGXCPU past it). CPU rather than wall time, so a
/// busy machine does not turn a slow case into a hang; [`WALL_LIMIT`] catches a process that
/// blocks without using CPU.
const CPU_LIMIT_S: u64 = 10;
const WALL_LIMIT: Duration = Duration::from_secs(60);
/// Address space of one command. faer's matrix products (private-gemm-x86) reserve, untouched,
/// a packing buffer of twice the L3 cache per thread on first use: 960 MiB per thread on this
/// VM, which reports 480 MiB of L3, so an FE rotor's harmonic balance (faer's blocked LU on
/// two rayon threads and the main one) reserves about 3 GiB of address space while it uses
/// 55 MB; 8 GiB leaves that room and still stops a real hog.
const MEMORY_LIMIT: u64 = 8 << 30;
const WORKERS: usize = 2;

/// Mutants found failing by longer runs of this test (`WHIRL_MUTANTS=40` with the seed 12,
/// `WHIRL_MUTANTS=100 WHIRL_MUTATION_SEED=7`: 920 and 2300 mutants), run every time in
/// addition to the seeded ones, as `(example, field path, number mutation)`; one per example
/// and class (`crosscheck_fig14_cubic.toml` with `model.speed_rpm = 1e-308` failed as
/// `crosscheck_fig6_base_x.toml` does).
const FOUND_BY_LONGER_RUNS: &[(&str, &str, &str)] = &[
    ("crosscheck_fig6_base_x.toml", "model.speed_rpm", "1e-308"),
    (
        "crosscheck_fig11_base_rotation_y.toml",
        "analyses[0].window.revolutions",
        "1e308",
    ),
    ("paper_fig13.toml", "analyses[0].t_end", "1e308"),
    ("paper_fig14_dop853.toml", "analyses[0].t_end", "1e308"),
];

#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

fn path_string(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => {
                let _ = write!(s, "[{i}]");
            }
        }
    }
    s
}

/// Every value's path in `table`, depth first.
fn paths(table: &Table) -> Vec<Vec<Seg>> {
    fn walk(v: &Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
        out.push(path.clone());
        match v {
            Value::Table(t) => {
                for (k, v) in t {
                    path.push(Seg::Key(k.clone()));
                    walk(v, path, out);
                    path.pop();
                }
            }
            Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    path.push(Seg::Index(i));
                    walk(v, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    let mut path = Vec::new();
    for (k, v) in table {
        path.push(Seg::Key(k.clone()));
        walk(v, &mut path, &mut out);
        path.pop();
    }
    out
}

fn get_mut<'a>(table: &'a mut Table, path: &[Seg]) -> &'a mut Value {
    let Seg::Key(first) = &path[0] else {
        unreachable!("paths start with a key")
    };
    let mut v = table.get_mut(first).expect("path exists");
    for seg in &path[1..] {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k).expect("path exists"),
            (Seg::Index(i), Value::Array(a)) => &mut a[*i],
            _ => unreachable!("path follows the structure"),
        };
    }
    v
}

/// Removes the value at `path` (a key from its table, an element from its array).
fn remove(table: &mut Table, path: &[Seg]) {
    let (last, parent) = path.split_last().expect("non-empty path");
    let container: &mut Value;
    if parent.is_empty() {
        let Seg::Key(k) = last else { unreachable!() };
        table.remove(k);
        return;
    }
    container = get_mut(table, parent);
    match (last, container) {
        (Seg::Key(k), Value::Table(t)) => {
            t.remove(k);
        }
        (Seg::Index(i), Value::Array(a)) => {
            a.remove(*i);
        }
        _ => unreachable!(),
    }
}

/// One mutant: its description and config text.
struct Mutant {
    example: String,
    path: String,
    label: String,
    text: String,
}

fn number_mutations(v: &Value) -> Vec<(&'static str, Value)> {
    let mut m = vec![
        ("nan", Value::Float(f64::NAN)),
        ("inf", Value::Float(f64::INFINITY)),
        ("-inf", Value::Float(f64::NEG_INFINITY)),
        ("1e308", Value::Float(1e308)),
        ("1e-308", Value::Float(1e-308)),
    ];
    match v {
        Value::Integer(i) => {
            m.push(("0", Value::Integer(0)));
            m.push(("negative", Value::Integer(-i.abs().max(1))));
            m.push(("-1", Value::Integer(-1)));
            m.push(("i64::MAX", Value::Integer(i64::MAX)));
        }
        Value::Float(x) => {
            m.push(("0", Value::Float(0.0)));
            m.push(("negative", Value::Float(-x.abs().max(1.0))));
        }
        _ => unreachable!(),
    }
    m
}

fn wrong_types(v: &Value) -> Vec<(&'static str, Value)> {
    let table = || {
        let mut t = Table::new();
        t.insert("a".into(), Value::Integer(1));
        Value::Table(t)
    };
    match v {
        Value::Integer(_) | Value::Float(_) => vec![
            ("string for a number", Value::String("1.0".into())),
            ("array for a number", Value::Array(vec![Value::Float(1.0)])),
            ("bool for a number", Value::Boolean(true)),
        ],
        Value::String(_) => vec![
            ("number for a string", Value::Float(1.0)),
            ("table for a string", table()),
        ],
        Value::Array(_) => vec![
            ("table for an array", table()),
            ("number for an array", Value::Float(1.0)),
        ],
        Value::Table(_) => vec![
            ("number for a table", Value::Float(1.0)),
            ("array for a table", Value::Array(vec![])),
        ],
        Value::Boolean(_) => vec![("string for a bool", Value::String("yes".into()))],
        Value::Datetime(_) => vec![("number for a datetime", Value::Float(1.0))],
    }
}

/// Duplicates one `key = value` line of the serialised config right after itself.
fn duplicate_a_key(text: &str, rng: &mut fastrand::Rng) -> Option<(String, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let candidates: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('[') && t.contains(" = ")
        })
        .map(|(i, _)| i)
        .collect();
    let i = *candidates.get(rng.usize(..candidates.len().max(1)))?;
    let key = lines[i]
        .split(" = ")
        .next()
        .unwrap_or("")
        .trim()
        .to_string();
    let mut out = String::new();
    for (j, l) in lines.iter().enumerate() {
        out.push_str(l);
        out.push('\n');
        if j == i {
            out.push_str(l);
            out.push('\n');
        }
    }
    Some((key, out))
}

/// The mutant `(field path, number mutation)` of one example, as listed in
/// [`FOUND_BY_LONGER_RUNS`].
fn listed_mutant(example: &str, text: &str, path: &str, label: &str) -> Mutant {
    let mut table: Table = toml::from_str(text).expect("the example parses");
    let p = paths(&table)
        .into_iter()
        .find(|p| path_string(p) == path)
        .unwrap_or_else(|| panic!("{example} has no field {path}"));
    let v = get_mut(&mut table, &p);
    let (_, nv) = number_mutations(v)
        .into_iter()
        .find(|(l, _)| *l == label)
        .unwrap_or_else(|| panic!("no number mutation {label}"));
    *v = nv;
    Mutant {
        example: example.into(),
        path: path.into(),
        label: label.into(),
        text: toml::to_string(&table).expect("serialises"),
    }
}

fn mutants(example: &str, text: &str, rng: &mut fastrand::Rng, n: usize) -> Vec<Mutant> {
    let table: Table = toml::from_str(text).expect("the example parses");
    let all = paths(&table);
    let numbers: Vec<&Vec<Seg>> = all
        .iter()
        .filter(|p| {
            matches!(
                get_mut(&mut table.clone(), p),
                Value::Integer(_) | Value::Float(_)
            )
        })
        .collect();
    let mut out = Vec::new();
    while out.len() < n {
        let mut t = table.clone();
        let kind = rng.usize(..10);
        let (path, label) = match kind {
            // Numbers are the most common field: half the mutants.
            0..=4 => {
                let p = numbers[rng.usize(..numbers.len())];
                let v = get_mut(&mut t, p);
                let ms = number_mutations(v);
                let (label, nv) = ms[rng.usize(..ms.len())].clone();
                *v = nv;
                (path_string(p), label.to_string())
            }
            5 | 6 => {
                let p = &all[rng.usize(..all.len())];
                remove(&mut t, p);
                (path_string(p), "deleted".to_string())
            }
            7 => {
                let base = toml::to_string(&t).expect("serialises");
                let Some((key, text)) = duplicate_a_key(&base, rng) else {
                    continue;
                };
                out.push(Mutant {
                    example: example.into(),
                    path: key,
                    label: "duplicated key".into(),
                    text,
                });
                continue;
            }
            _ => {
                let p = &all[rng.usize(..all.len())];
                let v = get_mut(&mut t, p);
                let ms = wrong_types(v);
                let (label, nv) = ms[rng.usize(..ms.len())].clone();
                *v = nv;
                (path_string(p), label.to_string())
            }
        };
        let Ok(text) = toml::to_string(&t) else {
            // A mutation toml cannot write (e.g. a table before plain keys in an array):
            // draw again.
            continue;
        };
        out.push(Mutant {
            example: example.into(),
            path,
            label,
            text,
        });
    }
    out
}

/// What one command did.
#[derive(Debug)]
struct Outcome {
    code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    stderr: String,
}

fn run_limited(dir: &Path, args: &[&str], tag: &str) -> Outcome {
    let out_path = dir.join(format!("{tag}.stdout"));
    let err_path = dir.join(format!("{tag}.stderr"));
    let mut cmd = Command::new(BIN);
    cmd.args(args)
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", "1")
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).expect("stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("stderr file"));
    // SAFETY: only async-signal-safe setrlimit between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: MEMORY_LIMIT as libc::rlim_t,
                rlim_max: MEMORY_LIMIT as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            let cpu = libc::rlimit {
                rlim_cur: CPU_LIMIT_S as libc::rlim_t,
                rlim_max: CPU_LIMIT_S as libc::rlim_t + 1,
            };
            if libc::setrlimit(libc::RLIMIT_CPU, &cpu) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("the whirl binary starts");
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > WALL_LIMIT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Outcome {
        code: status.code(),
        signal: status.signal(),
        timed_out,
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
    }
}

/// Every number in every CSV under `dir` that is not finite, as `file: field`.
fn non_finite_in_csvs(dir: &Path) -> Vec<String> {
    let mut bad = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return bad;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "csv") {
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            for (ln, line) in text.lines().enumerate() {
                for f in line.split(',') {
                    if f.trim().parse::<f64>().is_ok_and(|v| !v.is_finite()) {
                        bad.push(format!(
                            "{} line {}: {f}",
                            p.file_name().unwrap().to_string_lossy(),
                            ln + 1
                        ));
                        break;
                    }
                }
                if bad.len() > 3 {
                    return bad;
                }
            }
        }
    }
    bad
}

/// The rule for one command's outcome; `None` when it holds, else what went wrong.
fn violation(o: &Outcome, out_dir: Option<&Path>) -> Option<String> {
    if o.timed_out {
        return Some(format!("timed out after {WALL_LIMIT:?} of wall time"));
    }
    if o.signal == Some(libc::SIGXCPU) || o.signal == Some(libc::SIGKILL) {
        return Some(format!("timed out after {CPU_LIMIT_S} s of CPU time"));
    }
    if let Some(s) = o.signal {
        return Some(format!(
            "killed by signal {s}: {}",
            o.stderr.lines().next().unwrap_or("")
        ));
    }
    if o.stderr.contains("panicked") {
        return Some(format!("panic: {}", o.stderr.trim()));
    }
    match o.code {
        Some(0) => {
            let bad = out_dir.map(non_finite_in_csvs).unwrap_or_default();
            (!bad.is_empty()).then(|| format!("exit 0 with non-finite output: {}", bad.join("; ")))
        }
        Some(1) => {
            let errors = o
                .stderr
                .lines()
                .filter(|l| l.starts_with("error: "))
                .count();
            let others: Vec<&str> = o
                .stderr
                .lines()
                .filter(|l| !l.starts_with("error: ") && !l.starts_with("warning: "))
                .collect();
            (errors != 1 || !others.is_empty()).then(|| {
                format!(
                    "exit 1 with {errors} error lines and {} other lines: {}",
                    others.len(),
                    o.stderr.trim()
                )
            })
        }
        Some(3) => {
            // An incomplete analysis (a continuation stopped by `max_points`): the files are
            // written, one `error:` line per incomplete analysis says so.
            let bad = out_dir.map(non_finite_in_csvs).unwrap_or_default();
            let errors: Vec<&str> = o
                .stderr
                .lines()
                .filter(|l| l.starts_with("error: "))
                .collect();
            if errors.is_empty() || errors.iter().any(|l| !l.contains("incomplete")) {
                Some(format!(
                    "exit 3 without an incomplete line: {}",
                    o.stderr.trim()
                ))
            } else {
                (!bad.is_empty())
                    .then(|| format!("exit 3 with non-finite output: {}", bad.join("; ")))
            }
        }
        c => Some(format!("exit code {c:?}: {}", o.stderr.trim())),
    }
}

/// Runs one mutant; `None` when both commands keep the rule.
fn check_mutant(m: &Mutant, root: &Path, index: usize) -> Option<String> {
    let dir = root.join(format!("case{index}"));
    std::fs::create_dir_all(&dir).expect("case dir");
    std::fs::write(dir.join("c.toml"), &m.text).expect("write mutant");
    // The recorded excitations' files are relative to the config (examples/data/...).
    let data = dir.join("data");
    if !data.exists() {
        std::os::unix::fs::symlink(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data"),
            &data,
        )
        .expect("link examples/data");
    }
    let check = run_limited(&dir, &["check", "c.toml"], "check");
    if let Some(v) = violation(&check, None) {
        return Some(format!("check: {v}"));
    }
    let run = run_limited(
        &dir,
        &["run", "c.toml", "--out", "out", "--no-plots"],
        "run",
    );
    let result = if let Some(v) = violation(&run, Some(&dir.join("out"))) {
        Some(format!("run: {v}"))
    } else if check.code == Some(1) && run.code != Some(1) {
        Some(format!(
            "check refused ({}) but run exited {:?}",
            check.stderr.trim(),
            run.code
        ))
    } else {
        None
    };
    // Keep the disk use bounded: a finished case's files are not needed.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn mutated_examples_fail_cleanly_or_give_finite_results() {
    let per_example: usize = std::env::var("WHIRL_MUTANTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(MUTANTS_PER_EXAMPLE);
    // Overrides for exploring more mutants (the test as run by the suite uses the constants).
    let seed: u64 = std::env::var("WHIRL_MUTATION_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SEED);
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut cases = Vec::new();
    for p in examples() {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&p).expect("read example");
        cases.extend(mutants(&name, &text, &mut rng, per_example));
        for (_, path, label) in FOUND_BY_LONGER_RUNS.iter().filter(|m| m.0 == name) {
            cases.push(listed_mutant(&name, &text, path, label));
        }
    }
    assert!(cases.len() >= 20 * MUTANTS_PER_EXAMPLE.min(per_example));
    let root = tempfile::tempdir().expect("temp dir");
    let next = AtomicUsize::new(0);
    let failures: Mutex<Vec<(usize, String)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..WORKERS {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(m) = cases.get(i) else { break };
                if let Some(v) = check_mutant(m, root.path(), i) {
                    failures.lock().unwrap().push((i, v));
                }
            });
        }
    });
    let mut failures = failures.into_inner().unwrap();
    failures.sort_by_key(|f| f.0);
    let broken: Vec<String> = failures
        .iter()
        .map(|(i, v)| {
            let m = &cases[*i];
            format!("{} {} -> {}: {v}", m.example, m.path, m.label)
        })
        .collect();
    println!("{} mutants, {} broke the rule", cases.len(), broken.len());
    assert!(
        broken.is_empty(),
        "mutants that broke the rule:\n{}",
        broken.join("\n")
    );
}
