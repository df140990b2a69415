//! The HTML report in a real browser: Debian's Chromium, headless (`.ci/run` installs it; the
//! tests fail without it, they never skip). For the reports of shipped examples:
//!
//! - the page loads without errors: the page's own collector (`#whirl-errors`: script errors,
//!   failed loads, anything the Content-Security-Policy refuses, `console.error`) is empty, and
//!   Chromium's log (`--enable-logging=stderr`) has no console line;
//! - every plot renders: a screenshot of the whole page at a fixed width, and inside each plot's
//!   box (which the page's script writes into `#whirl-boxes`) at least 2 % of the pixels are
//!   ink, neither the page's background nor the plot's white (the unbalance_response plots
//!   have 19 % and 27 %, the blank control plot 0);
//! - every link resolves: each `href="#x"` has an element with id `x`, each other link is a
//!   relative path to a file that exists; no `src` but `data:`.
//!
//! A control report with a blank plot, a script error and a broken link fails each check.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const WIDTH: u32 = 1280;
const WINDOW_HEIGHT: u32 = 14_000;
/// Fraction of a plot's pixels that must be ink.
const MIN_INK: f64 = 0.02;

fn whirl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_whirl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("whirl runs")
}

fn chromium() -> String {
    let exe = std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let found = Command::new(&exe)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        found,
        "`{exe}` not found: the report's browser test needs Chromium (apt-get install chromium; .ci/run installs it)"
    );
    exe
}

/// Runs headless Chromium on `page` with `args`; returns (stdout, stderr) (through files: a
/// dumped DOM fills a pipe). A run that takes
/// over 3 minutes is killed and fails the test (a hang guard, not a speed check).
fn browse(page: &Path, window_height: u32, args: &[&str]) -> (String, String) {
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--window-size={WIDTH},{window_height}"))
        .args(args)
        .arg(format!("file://{}", page.display()))
        .stdout(std::fs::File::create(profile.path().join("stdout")).unwrap())
        .stderr(std::fs::File::create(profile.path().join("stderr")).unwrap())
        .spawn()
        .expect("chromium starts");
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("chromium did not finish on {}", page.display());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let read = |n: &str| {
        String::from_utf8_lossy(&std::fs::read(profile.path().join(n)).unwrap()).into_owned()
    };
    (read("stdout"), read("stderr"))
}

/// The text of `<pre id="ID" ...>...</pre>` in a dumped DOM, unescaped.
fn pre_text(dom: &str, id: &str) -> String {
    let start = dom
        .find(&format!("<pre id=\"{id}\""))
        .unwrap_or_else(|| panic!("no #{id} in the DOM"));
    let open = start + dom[start..].find('>').unwrap() + 1;
    let close = open + dom[open..].find("</pre>").unwrap();
    dom[open..close]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// Every value of `attr="..."` in `html`.
fn attributes<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let pat = format!(" {attr}=\"");
    html.match_indices(&pat)
        .map(|(k, _)| {
            let v = &html[k + pat.len()..];
            &v[..v.find('"').unwrap()]
        })
        .collect()
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 3 <= b.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8(out).unwrap()
}

/// What the browser saw of a report.
#[derive(Debug, Default)]
struct Findings {
    errors: Vec<String>,
    plots: usize,
    /// Plots whose ink fraction is below [`MIN_INK`]: (id, fraction).
    blank: Vec<(String, f64)>,
    /// Ink fraction of every plot.
    ink: Vec<f64>,
    broken_links: Vec<String>,
}

fn examine(report: &Path) -> Findings {
    let html = std::fs::read_to_string(report).unwrap();
    let mut f = Findings::default();
    // Links, from the file itself.
    let dir = report.parent().unwrap();
    for href in attributes(&html, "href") {
        if let Some(id) = href.strip_prefix('#') {
            if !html.contains(&format!(" id=\"{id}\"")) {
                f.broken_links.push(href.to_string());
            }
        } else if href.contains(':')
            || href.starts_with('/')
            || !dir.join(percent_decode(href)).is_file()
        {
            f.broken_links.push(href.to_string());
        }
    }
    for src in attributes(&html, "src") {
        if !src.starts_with("data:") {
            f.broken_links.push(format!("src={src}"));
        }
    }
    // Load: the page's collector and Chromium's console log.
    // One window size for both runs, taller than the page, so that the screenshot is the
    // whole page laid out as the dumped boxes say.
    let (dom, log) = browse(
        report,
        WINDOW_HEIGHT,
        &["--virtual-time-budget=5000", "--dump-dom"],
    );
    let errors = pre_text(&dom, "whirl-errors");
    f.errors
        .extend(errors.lines().filter(|l| !l.is_empty()).map(String::from));
    f.errors.extend(
        log.lines()
            .filter(|l| l.contains(":CONSOLE"))
            .map(String::from),
    );
    let boxes: Value = serde_json::from_str(&pre_text(&dom, "whirl-boxes"))
        .unwrap_or_else(|e| panic!("#whirl-boxes: {e}; the page's script did not run"));
    let height = boxes["height"].as_f64().unwrap();
    assert!(height < WINDOW_HEIGHT as f64, "page height {height}");
    // Render: a screenshot of the whole page.
    let shot = tempfile::tempdir().unwrap();
    let png = shot.path().join("page.png");
    let (_, log) = browse(
        report,
        WINDOW_HEIGHT,
        &[
            "--virtual-time-budget=5000",
            &format!("--screenshot={}", png.display()),
        ],
    );
    let img = image::open(&png)
        .unwrap_or_else(|e| panic!("no screenshot ({e}): {log}"))
        .to_rgb8();
    for b in boxes["plots"].as_array().unwrap() {
        let (x, y, w, h) = (
            b["x"].as_f64().unwrap(),
            b["y"].as_f64().unwrap(),
            b["w"].as_f64().unwrap(),
            b["h"].as_f64().unwrap(),
        );
        f.plots += 1;
        assert!(w > 100.0 && h > 100.0, "plot box {b}");
        let (x0, y0) = (x.ceil() as u32, y.ceil() as u32);
        let (x1, y1) = (
            ((x + w).floor() as u32).min(img.width()),
            ((y + h).floor() as u32).min(img.height()),
        );
        let mut ink = 0usize;
        let mut all = 0usize;
        for py in y0..y1 {
            for px in x0..x1 {
                let p = img.get_pixel(px, py).0;
                all += 1;
                let white = p.iter().all(|c| *c >= 250);
                let page = (p[0] as i32 - 0xf4).abs() <= 2
                    && (p[1] as i32 - 0xf5).abs() <= 2
                    && (p[2] as i32 - 0xf7).abs() <= 2;
                if !(white || page) {
                    ink += 1;
                }
            }
        }
        let frac = ink as f64 / all.max(1) as f64;
        f.ink.push(frac);
        if frac < MIN_INK {
            f.blank
                .push((b["id"].as_str().unwrap_or("?").to_string(), frac));
        }
    }
    f
}

/// The SVG plots a run's summary lists.
fn svg_count(dir: &Path) -> usize {
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s["analyses"]
        .as_object()
        .unwrap()
        .values()
        .flat_map(|a| a["files"].as_array().unwrap())
        .filter(|n| n.as_str().unwrap().ends_with(".svg"))
        .count()
}

fn run_with_report(example: &str) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = whirl(&[
        "run",
        &format!("examples/{example}.toml"),
        "--out",
        out.to_str().unwrap(),
        "--report",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (d, out)
}

fn assert_clean(f: &Findings, plots: usize) {
    assert!(f.errors.is_empty(), "errors: {:?}", f.errors);
    assert!(
        f.broken_links.is_empty(),
        "broken links: {:?}",
        f.broken_links
    );
    assert_eq!(f.plots, plots, "every plot has a box");
    assert!(
        f.blank.is_empty(),
        "blank plots: {:?} (ink {:?})",
        f.blank,
        f.ink
    );
}

#[test]
fn the_time_response_report_loads_renders_and_links() {
    let (_d, out) = run_with_report("paper_fig14");
    let f = examine(&out.join("report.html"));
    assert_clean(&f, 3);
    eprintln!("paper_fig14: ink per plot {:?}", f.ink);
}

#[test]
fn the_unbalance_response_report_has_its_api_684_figures_and_renders() {
    let (_d, out) = run_with_report("unbalance_response");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for k in [
        "amplification_factor",
        "critical_speed_rpm",
        "operating_range_rpm",
        "verdict",
    ] {
        assert!(html.contains(&format!("<th>{k}</th>")), "{k}");
    }
    // The run lists the report among its files; a run without --report removes it again.
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"report.html\""));
    let f = examine(&out.join("report.html"));
    assert_clean(&f, svg_count(&out));
    eprintln!("unbalance_response: ink per plot {:?}", f.ink);
    let o = whirl(&[
        "run",
        "examples/unbalance_response.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        !out.join("report.html").exists(),
        "the stale report is removed"
    );
}

#[test]
fn whirl_report_writes_elsewhere_with_links_back_to_the_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = whirl(&[
        "run",
        "examples/paper_fig7.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = d.path().join("reports/fig7.html");
    let o = whirl(&[
        "report",
        out.to_str().unwrap(),
        "--output",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        format!("wrote {}", page.display())
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("href=\"../out/sweep.csv\""));
    let f = examine(&page);
    assert_clean(&f, svg_count(&out));
    // Nothing but the report beside it (no temporary directory left).
    let names: Vec<_> = std::fs::read_dir(page.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["fig7.html"]);
}

#[test]
fn whirl_report_refuses_a_directory_without_a_run_in_one_line() {
    let d = tempfile::tempdir().unwrap();
    let o = whirl(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("summary.json: cannot read the run's summary"),
        "{err}"
    );
    std::fs::write(d.path().join("summary.json"), "{\"a\": 1}").unwrap();
    let o = whirl(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not the summary of a whirl run"));
    assert!(!d.path().join("report.html").exists());
}

/// The checks fail on a report with a blank plot, a script error and broken links.
#[test]
fn the_checks_catch_a_blank_plot_a_script_error_and_a_broken_link() {
    let (_d, out) = run_with_report("hb_fold");
    let good = examine(&out.join("report.html"));
    assert_clean(&good, 1);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html.find("<div class=\"frame\"><svg").unwrap() + "<div class=\"frame\">".len();
    let end = start + html[start..].find("</svg>").unwrap() + "</svg>".len();
    let blank = "<svg width=\"800\" height=\"500\" viewBox=\"0 0 800 500\"><rect x=\"0\" y=\"0\" width=\"800\" height=\"500\" fill=\"#FFFFFF\"/></svg>";
    let bad = format!(
        "{}{blank}{}",
        &html[..start],
        html[end..]
            .replacen("</main>", "<a href=\"#nowhere\">x</a><a href=\"missing.csv\">y</a><script>no_such_function();</script></main>", 1)
    );
    let page = out.join("bad.html");
    std::fs::write(&page, bad).unwrap();
    let f = examine(&page);
    assert_eq!(f.blank.len(), 1, "{f:?}");
    assert!(
        f.errors.iter().any(|e| e.contains("no_such_function")),
        "{:?}",
        f.errors
    );
    assert_eq!(f.broken_links, ["#nowhere", "missing.csv"]);
}
