//! What `whirl` with no arguments does: reproduce the paper's Tables 2 and 3 (El-Saeidy &
//! Sticher 2010, Table 1 rotor, undamped) and print them beside the printed values with the
//! relative error; write `table2.csv`, `table3.csv`, the Campbell diagram of the same rotor
//! (0 to 1300 rpm) and `summary.json` like a run would.

use crate::analyses::{Campbell, Context, OutputFile};
use crate::config::Config;
use crate::output::{num, Csv};
use crate::run::{run_config, RunReport};
use serde_json::{json, Value};
use whirl_core::{Error, Range, Result, Values};
use whirl_validation::paper;

/// The printed tables as text, so values show with exactly the printed digits.
const TABLE2_TEXT: &str = include_str!("../validation/data/paper_table2.csv");
const TABLE3_TEXT: &str = include_str!("../validation/data/paper_table3_own_code.csv");
const TABLE3_MATLAB_TEXT: &str = include_str!("../validation/data/paper_table3_matlab.csv");

/// The cells of a printed table's data rows (comments and the header skipped).
fn cells(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| l.split(',').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// The printed text of row `r`, column `c` (after the label), or the value formatted.
fn printed(table: &[Vec<String>], r: usize, c: usize, value: f64) -> String {
    table
        .get(r)
        .and_then(|row| row.get(c + 1))
        .cloned()
        .unwrap_or_else(|| num(value))
}

/// True when `value` rounded to the decimals of `printed` reads `printed`.
pub fn matches_digits(value: f64, printed: &str) -> bool {
    let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
    format!("{value:.decimals$}") == printed
}

/// Relative error `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The Table 2 rows: `(mode, whirl, closed form, [paper exact, QR, MATLAB])`.
type Table2Row = (String, f64, f64, [f64; 3]);

/// The Table 3 rows: `(speed rpm, mode, whirl, paper own code, MATLAB)`.
type Table3Row = (f64, String, f64, f64, f64);

fn table2_rows() -> Result<Vec<Table2Row>> {
    let ours = paper::table2()?;
    let closed = paper::table2_closed_form();
    let printed = paper::printed_table2();
    let col = |name: &str| -> Result<usize> {
        printed
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| Error::numerical("table 2", format!("printed column {name} missing")))
    };
    let (exact, qr, matlab) = (col("exact")?, col("qr")?, col("matlab")?);
    if ours.len() != 5 || printed.rows.len() != 5 {
        return Err(Error::numerical(
            "table 2",
            format!(
                "expected 5 modes, got {} (printed {})",
                ours.len(),
                printed.rows.len()
            ),
        ));
    }
    Ok(printed
        .rows
        .iter()
        .enumerate()
        .map(|(i, (label, v))| {
            (
                label.clone(),
                ours[i],
                closed[i],
                [v[exact], v[qr], v[matlab]],
            )
        })
        .collect())
}

fn table3_rows() -> Result<Vec<Table3Row>> {
    let own = paper::printed_table3();
    let matlab = paper::printed_table3_matlab();
    let speeds: Vec<f64> = own
        .rows
        .iter()
        .map(|(s, _)| {
            s.parse::<f64>()
                .map_err(|_| Error::numerical("table 3", format!("bad speed {s}")))
        })
        .collect::<Result<_>>()?;
    let ours = paper::table3(&speeds)?;
    let mut rows = Vec::new();
    for (i, rpm) in speeds.iter().enumerate() {
        for (k, mode) in own.columns.iter().enumerate() {
            let m = matlab
                .rows
                .get(i)
                .and_then(|r| r.1.get(k))
                .copied()
                .unwrap_or(f64::NAN);
            rows.push((*rpm, mode.clone(), ours[i][k], own.rows[i].1[k], m));
        }
    }
    Ok(rows)
}

/// The comparison text, the files to write and the run report of the Campbell diagram.
pub struct Reproduction {
    pub text: String,
    pub report: RunReport,
}

/// Computes Tables 2 and 3 and the Campbell diagram of the Table 1 rotor (nothing written).
pub fn reproduce(ctx: &Context) -> Result<Reproduction> {
    let t2 = table2_rows()?;
    let t3 = table3_rows()?;
    let mut text = String::new();
    text.push_str(&format!(
        "whirl {}: El-Saeidy & Sticher (2010), Table 1 rotor (undamped), Tables 2 and 3\n\n",
        env!("CARGO_PKG_VERSION")
    ));
    text.push_str(
        "Table 2. Natural frequencies at 0 rpm (Hz); rel.err = |whirl - value| / value\n",
    );
    text.push_str(&format!(
        "{:<5} {:>12} | {:>12} {:>8} | {:>11} {:>8} {:>6} | {:>11} {:>8} {:>6} | {:>11} {:>8}\n",
        "mode",
        "whirl",
        "closed form",
        "rel.err",
        "paper exact",
        "rel.err",
        "digits",
        "paper QR",
        "rel.err",
        "digits",
        "MATLAB",
        "rel.err"
    ));
    let p2 = cells(TABLE2_TEXT);
    let (mut digits2, mut digits3) = (true, true);
    let mut csv2 = Csv::new(&[
        "mode",
        "whirl_hz",
        "closed_form_hz",
        "rel_err_closed_form",
        "paper_exact_hz",
        "rel_err_paper_exact",
        "paper_qr_hz",
        "rel_err_paper_qr",
        "paper_matlab_hz",
        "rel_err_paper_matlab",
    ]);
    let (mut e2_closed, mut e2_printed) = (0.0f64, 0.0f64);
    for (r, (mode, w, cf, [ex, qr, ml])) in t2.iter().enumerate() {
        // Printed columns: exact, jacobi, qr, matlab.
        let (sx, sq, sm) = (
            printed(&p2, r, 0, *ex),
            printed(&p2, r, 2, *qr),
            printed(&p2, r, 3, *ml),
        );
        let (dx, dq) = (matches_digits(*w, &sx), matches_digits(*w, &sq));
        digits2 &= dx && dq;
        let yes = |b: bool| if b { "all" } else { "DIFF" };
        text.push_str(&format!(
            "{:<5} {:>12.7} | {:>12.7} {:>8.1e} | {:>11} {:>8.1e} {:>6} | {:>11} {:>8.1e} {:>6} | {:>11} {:>8.1e}\n",
            mode, w, cf, rel(*w, *cf), sx, rel(*w, *ex), yes(dx), sq, rel(*w, *qr), yes(dq), sm, rel(*w, *ml)
        ));
        csv2.row([
            mode.clone(),
            num(*w),
            num(*cf),
            num(rel(*w, *cf)),
            num(*ex),
            num(rel(*w, *ex)),
            num(*qr),
            num(rel(*w, *qr)),
            num(*ml),
            num(rel(*w, *ml)),
        ]);
        e2_closed = e2_closed.max(rel(*w, *cf));
        e2_printed = e2_printed.max(rel(*w, *ex)).max(rel(*w, *qr));
    }
    text.push_str(
        "\nTable 3. Natural frequencies versus speed (Hz): the paper's own-code column, and its MATLAB column for reference\n",
    );
    text.push_str(&format!(
        "{:>5} {:<4} {:>12} | {:>10} {:>8} {:>6} | {:>10} {:>8}\n",
        "rpm", "mode", "whirl", "own code", "rel.err", "digits", "MATLAB", "rel.err"
    ));
    let (p3, p3m) = (cells(TABLE3_TEXT), cells(TABLE3_MATLAB_TEXT));
    let mut csv3 = Csv::new(&[
        "speed_rpm",
        "mode",
        "whirl_hz",
        "paper_own_code_hz",
        "rel_err_own_code",
        "paper_matlab_hz",
        "rel_err_matlab",
    ]);
    let (mut e3_own, mut e3_matlab) = (0.0f64, 0.0f64);
    let mut last_rpm = f64::NAN;
    for (n, (rpm, mode, w, own, ml)) in t3.iter().enumerate() {
        let shown_rpm = if *rpm == last_rpm {
            String::new()
        } else {
            num(*rpm)
        };
        last_rpm = *rpm;
        let (so, sm) = (
            printed(&p3, n / 5, n % 5, *own),
            printed(&p3m, n / 5, n % 5, *ml),
        );
        let d = matches_digits(*w, &so);
        digits3 &= d;
        text.push_str(&format!(
            "{:>5} {:<4} {:>12.7} | {:>10} {:>8.1e} {:>6} | {:>10} {:>8.1e}\n",
            shown_rpm,
            mode,
            w,
            so,
            rel(*w, *own),
            if d { "all" } else { "DIFF" },
            sm,
            rel(*w, *ml)
        ));
        csv3.row([
            num(*rpm),
            mode.clone(),
            num(*w),
            num(*own),
            num(rel(*w, *own)),
            num(*ml),
            num(rel(*w, *ml)),
        ]);
        e3_own = e3_own.max(rel(*w, *own));
        e3_matlab = e3_matlab.max(rel(*w, *ml));
    }
    let all = |b: bool| {
        if b {
            "every printed digit matches"
        } else {
            "SOME PRINTED DIGITS DIFFER"
        }
    };
    text.push_str(&format!(
        "\n\"digits\": whirl's value rounded to the printed decimals reads the printed value.\n\
         Table 2: largest rel.err vs the closed form {e2_closed:.1e}, vs the paper's exact/QR {e2_printed:.1e}; {}.\n\
         Table 3: largest rel.err vs the paper's own code {e3_own:.1e}; {}. (vs its MATLAB column: {e3_matlab:.1e})\n",
        all(digits2),
        all(digits3)
    ));

    // The Campbell diagram of the same rotor, through the ordinary analysis pipeline.
    let mut model = paper::table1_config();
    model.speed_rpm = 0.0;
    let config = Config {
        model: Box::new(model),
        excitations: Vec::new(),
        analyses: vec![Box::new(Campbell {
            name: "campbell".into(),
            speeds_rpm: Values::Range(Range {
                start: 0.0,
                stop: 1300.0,
                step: 10.0,
            }),
            damped: false,
            modes: None,
            operating_point: Default::default(),
        })],
    };
    let mut report = run_config(&config, "built-in: paper Table 1 rotor", ctx)?;
    report.files.push(OutputFile {
        name: "table2.csv".into(),
        bytes: csv2.into_bytes(),
    });
    report.files.push(OutputFile {
        name: "table3.csv".into(),
        bytes: csv3.into_bytes(),
    });
    // Add the comparison to summary.json.
    if let Some(f) = report.files.iter_mut().find(|f| f.name == "summary.json") {
        let mut v: Value = serde_json::from_slice(&f.bytes)
            .map_err(|e| Error::numerical("summary.json", e.to_string()))?;
        v["reproduction"] = json!({
            "paper": "El-Saeidy & Sticher (2010), J. Vibration and Control 16(3)",
            "table2": {
                "file": "table2.csv",
                "max_rel_err_closed_form": e2_closed,
                "max_rel_err_printed": e2_printed,
                "all_printed_digits_match": digits2,
            },
            "table3": {
                "file": "table3.csv",
                "max_rel_err_own_code": e3_own,
                "all_printed_digits_match": digits3,
                "max_rel_err_matlab": e3_matlab,
            },
        });
        let s = serde_json::to_string_pretty(&v)
            .map_err(|e| Error::numerical("summary.json", e.to_string()))?;
        f.bytes = (s + "\n").into_bytes();
    }
    Ok(Reproduction { text, report })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in reproduction meets the tolerances.
    #[test]
    fn tables_match_the_paper() {
        for (mode, w, cf, [ex, qr, _]) in table2_rows().unwrap() {
            assert!(rel(w, cf) < 1e-9, "{mode}: {w} vs closed form {cf}");
            // Printed to 6 decimals: within half a unit of the last digit.
            assert!(
                (w - ex).abs() <= 5e-7 && (w - qr).abs() <= 5e-7,
                "{mode}: {w} vs {ex}"
            );
        }
        for (rpm, mode, w, own, _) in table3_rows().unwrap() {
            assert!(rel(w, own) < 2e-6, "{rpm} rpm {mode}: {w} vs {own}");
        }
        let r = reproduce(&Context::default()).unwrap();
        assert!(!r.text.contains("DIFF"), "{}", r.text);
        assert!(
            r.text.contains("   30.970187 ") && r.text.contains("    28.7066 "),
            "{}",
            r.text
        );
        // Printed values keep their printed digits (trailing zeros included).
        assert!(
            r.text.contains(" 14.22720 ") && r.text.contains(" 30.82990 "),
            "{}",
            r.text
        );
        let names: Vec<&str> = r.report.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "campbell.csv",
                "campbell_long.csv",
                "summary.json",
                "table2.csv",
                "table3.csv"
            ]
        );
    }

    #[test]
    fn digit_matching_rounds() {
        assert!(matches_digits(28.70656, "28.7066"));
        assert!(!matches_digits(28.70644, "28.7066"));
        assert!(matches_digits(14.22720, "14.22720"));
    }
}
