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
        "{:<5} {:>12} | {:>12} {:>8} | {:>11} {:>8} | {:>11} {:>8} | {:>11} {:>8}\n",
        "mode",
        "whirl",
        "closed form",
        "rel.err",
        "paper exact",
        "rel.err",
        "paper QR",
        "rel.err",
        "MATLAB",
        "rel.err"
    ));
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
    for (mode, w, cf, [ex, qr, ml]) in &t2 {
        text.push_str(&format!(
            "{:<5} {:>12.7} | {:>12.7} {:>8.1e} | {:>11.6} {:>8.1e} | {:>11.6} {:>8.1e} | {:>11.6} {:>8.1e}\n",
            mode, w, cf, rel(*w, *cf), ex, rel(*w, *ex), qr, rel(*w, *qr), ml, rel(*w, *ml)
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
        "{:>5} {:<4} {:>12} | {:>10} {:>8} | {:>10} {:>8}\n",
        "rpm", "mode", "whirl", "own code", "rel.err", "MATLAB", "rel.err"
    ));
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
    for (rpm, mode, w, own, ml) in &t3 {
        let shown_rpm = if *rpm == last_rpm {
            String::new()
        } else {
            num(*rpm)
        };
        last_rpm = *rpm;
        text.push_str(&format!(
            "{:>5} {:<4} {:>12.7} | {:>10} {:>8.1e} | {:>10} {:>8.1e}\n",
            shown_rpm,
            mode,
            w,
            num(*own),
            rel(*w, *own),
            num(*ml),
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
    text.push_str(&format!(
        "\nLargest relative error: Table 2 vs closed form {e2_closed:.1e}, vs the printed exact/QR values \
         {e2_printed:.1e} (printed to 8 digits); Table 3 vs the own-code column {e3_own:.1e} (printed to 6-7 \
         digits), vs MATLAB {e3_matlab:.1e}.\n"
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
            },
            "table3": {
                "file": "table3.csv",
                "max_rel_err_own_code": e3_own,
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
    }
}
