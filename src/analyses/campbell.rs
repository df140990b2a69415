//! `type = "campbell"`: natural frequencies, damping ratios, log decrements and whirl
//! directions over rotor speed, with the modes tracked across speeds, the critical speeds where
//! a forward mode crosses the synchronous (1x) line, and the unstable modes.
//!
//! The numerics are [`whirl_core::analysis::campbell`] (eigenvalues and eigenvectors of the
//! first-order state matrix, spec section 4; modes matched speed to speed by the MAC of their
//! eigenvectors, so a mode keeps its number and colour where frequencies cross). A 1x crossing
//! is a root of `f_k(rpm) - |rpm| / 60` for tracked mode k: bracketed between two listed
//! speeds, then refined by bisection with fresh eigen-solves (the mode followed by MAC) to
//! 1e-6 rpm, so it does not depend on the speed step. Unbalance excites forward synchronous
//! whirl: the forward crossings are the critical speeds (`critical_speeds`), the backward ones
//! are listed apart (`other_1x_crossings`). Eigenvalues with a positive real part are listed in
//! `summary.json` (`unstable`, and per mode `unstable_modes`) and warned about.
//!
//! Outputs: `<name>.csv` with `speed_rpm, f1_hz..fN_hz, whirl_1..whirl_N, zeta_1..zeta_N,
//! log_dec_1..log_dec_N` (tracked modes); `<name>_long.csv` with `speed_rpm, mode,
//! frequency_hz, whirl, zeta, log_dec, stability`; `<name>.svg`/`.png`, the Campbell diagram
//! (rpm vs Hz, one colour per tracked mode, the 1x line, forward and backward whirl marked,
//! critical speeds circled, backward crossings crossed); `<name>_stability.svg`/`.png`, the
//! stability map (log decrement vs rpm in the same colours).

use super::operating_point::{at_operating_point, OperatingPoint};
use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use whirl_core::analysis::campbell::{
    campbell, mac, mode_shapes, CampbellParams, Instability, Mode, ModeShape, Whirl,
};
use whirl_core::{units, Model, Result, Values};

/// Natural frequencies (Hz), damping ratios, log decrements and forward/backward whirl versus rotor
/// speed, modes tracked across speeds by MAC; critical speeds (forward modes on the 1x line),
/// backward 1x crossings apart, unstable modes flagged. Writes <name>.csv (speed_rpm,
/// f1_hz..fN_hz, whirl_1..whirl_N, zeta_1..zeta_N, log_dec_1..log_dec_N), <name>_long.csv
/// (speed_rpm, mode, frequency_hz, whirl, zeta, log_dec, stability), the Campbell diagram and the
/// stability map (<name>_stability).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Campbell {
    /// names the output files and the summary entry
    pub name: String,
    /// rotor speeds: a list [0.0, 100.0] or a range { start, stop, step } (at most 1e7 points;
    /// about 5 kB each against --max-output-mb)
    #[schemars(extend("x-unit" = "rpm"))]
    pub speeds_rpm: Values,
    /// keep the bearing damping (damped natural frequencies); false gives the undamped ones (the
    /// paper's Tables 2-3)
    #[serde(default = "default_damped")]
    pub damped: bool,
    /// report the lowest N tracked modes (numbered by frequency at the first speed) in the
    /// CSVs, plots, critical speeds and summary; an FE rotor has as many modes as DOFs, most of
    /// them far above any speed of interest. 1 to the model's DOF count
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "all"))]
    pub modes: Option<usize>,
    /// the state a nonlinear model is linearised about: "undeflected" (q = 0, the nonlinear
    /// forces' Jacobian there) or "static_equilibrium" (under gravity and the constant loads,
    /// re-solved at each speed where it moves; docs/static-equilibrium.md)
    #[serde(default, skip_serializing_if = "OperatingPoint::is_default")]
    #[schemars(extend("x-default" = "undeflected"))]
    pub operating_point: OperatingPoint,
}

fn default_damped() -> bool {
    true
}

/// A crossing of a mode with the 1x line.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// 1-based tracked mode number ([`whirl_core::analysis::campbell::Campbell::tracked`]).
    pub mode: usize,
    pub whirl: Whirl,
    pub speed_rpm: f64,
    pub frequency_hz: f64,
}

/// The eigenvector of the mode of `shapes` nearest to `reference` by MAC (or, without a
/// reference, nearest in frequency to `f_hz`).
fn pick<'a>(
    shapes: &'a [ModeShape],
    reference: Option<&(Vec<f64>, Vec<f64>)>,
    f_hz: f64,
) -> Option<&'a ModeShape> {
    let score = |m: &ModeShape| match reference {
        Some((r, i)) => {
            let (br, bi) = parts(&m.shape);
            mac(r, i, &br, &bi)
        }
        None => -(m.mode.frequency_hz - f_hz).abs(),
    };
    shapes.iter().max_by(|a, b| score(a).total_cmp(&score(b)))
}

fn parts(v: &[whirl_core::faer::c64]) -> (Vec<f64>, Vec<f64>) {
    (
        v.iter().map(|z| z.re).collect(),
        v.iter().map(|z| z.im).collect(),
    )
}

/// The modes at `rpm` of the model's time-invariant part, with their eigenvectors.
fn shapes_at(base: &dyn Model, rpm: f64, params: &CampbellParams) -> Result<Vec<ModeShape>> {
    mode_shapes(base.at_speed(units::rpm_to_rad_s(rpm)).as_ref(), params)
}

/// Every crossing of a tracked mode with the 1x line: roots of `f_k(rpm) - |rpm|/60`
/// bracketed by consecutive entries of `speeds_rpm`, refined by bisection with fresh
/// eigen-solves (the mode followed by MAC inside the bracket) to 1e-6 rpm; the whirl is the
/// mode's at the root.
pub fn critical_speeds(
    base: &dyn Model,
    speeds_rpm: &[f64],
    tracked: &[Vec<Option<Mode>>],
    params: &CampbellParams,
) -> Result<Vec<CriticalSpeed>> {
    let nmodes = tracked.first().map_or(0, Vec::len);
    // The 1x line is |rpm| / 60 (a negative speed spins the other way, at the same rate).
    let g = |row: &[Option<Mode>], k: usize, rpm: f64| {
        row[k].as_ref().map(|m| m.frequency_hz - rpm.abs() / 60.0)
    };
    let mut out = Vec::new();
    for k in 0..nmodes {
        for i in 0..speeds_rpm.len().saturating_sub(1) {
            let (a, b) = (speeds_rpm[i], speeds_rpm[i + 1]);
            let (Some(ga), Some(gb)) = (g(&tracked[i], k, a), g(&tracked[i + 1], k, b)) else {
                continue;
            };
            // Exact zeros count at their own speed (once); sign changes are bisected.
            let last = i + 2 == speeds_rpm.len();
            let fa = tracked[i][k].as_ref().map_or(0.0, |m| m.frequency_hz);
            let root = if ga == 0.0 {
                let ms = shapes_at(base, a, params)?;
                pick(&ms, None, fa).map(|m| (a, m.mode.whirl))
            } else if gb == 0.0 {
                if !last {
                    continue; // the next bracket records it as its `ga == 0`
                }
                let fb = tracked[i + 1][k].as_ref().map_or(0.0, |m| m.frequency_hz);
                let ms = shapes_at(base, b, params)?;
                pick(&ms, None, fb).map(|m| (b, m.mode.whirl))
            } else if (ga > 0.0) != (gb > 0.0) {
                bisect(base, a, b, fa, ga, gb, params)?
            } else {
                continue;
            };
            let whirl = tracked[i][k].as_ref().map_or(Whirl::None, |m| m.whirl);
            let (rpm, whirl) = root.unwrap_or((a + (b - a) * ga / (ga - gb), whirl));
            out.push(CriticalSpeed {
                mode: k + 1,
                whirl,
                speed_rpm: rpm,
                frequency_hz: rpm.abs() / 60.0,
            });
        }
    }
    out.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    Ok(out)
}

/// The root of `f(rpm) - |rpm|/60` in `[a, b]` (signs `ga`, `gb` differ) of the mode of
/// frequency `fa` at `a`, followed by MAC, to 1e-6 rpm, and its whirl there; `None` when
/// the mode vanishes inside the bracket (overdamped).
fn bisect(
    base: &dyn Model,
    a: f64,
    b: f64,
    fa: f64,
    ga: f64,
    _gb: f64,
    params: &CampbellParams,
) -> Result<Option<(f64, Whirl)>> {
    let ms = shapes_at(base, a, params)?;
    let Some(start) = pick(&ms, None, fa) else {
        return Ok(None);
    };
    let mut reference = parts(&start.shape);
    let mut whirl = start.mode.whirl;
    let (mut lo, mut hi, mut glo) = (a, b, ga);
    for _ in 0..60 {
        if (hi - lo).abs() < 1e-6 {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let ms = shapes_at(base, mid, params)?;
        let Some(m) = pick(&ms, Some(&reference), 0.0) else {
            return Ok(None);
        };
        let gm = m.mode.frequency_hz - mid.abs() / 60.0;
        whirl = m.mode.whirl;
        if gm == 0.0 {
            return Ok(Some((mid, whirl)));
        }
        if (gm > 0.0) == (glo > 0.0) {
            lo = mid;
            glo = gm;
            reference = parts(&m.shape);
        } else {
            hi = mid;
        }
    }
    Ok(Some((0.5 * (lo + hi), whirl)))
}

/// Per tracked mode, the speeds where it is unstable (negative log decrement): `{ mode,
/// whirl, from_rpm, to_rpm, speeds, min_log_dec }`, in the listed speeds' order.
pub fn unstable_modes(speeds_rpm: &[f64], tracked: &[Vec<Option<Mode>>]) -> Vec<Value> {
    let nmodes = tracked.first().map_or(0, Vec::len);
    let mut out = Vec::new();
    for k in 0..nmodes {
        let at: Vec<(f64, &Mode)> = speeds_rpm
            .iter()
            .zip(tracked)
            .filter_map(|(r, row)| row[k].as_ref().filter(|m| m.unstable).map(|m| (*r, m)))
            .collect();
        let Some(worst) = at.iter().min_by(|a, b| a.1.log_dec.total_cmp(&b.1.log_dec)) else {
            continue;
        };
        out.push(json!({
            "mode": k + 1,
            "whirl": worst.1.whirl.name(),
            "from_rpm": at.first().map(|a| a.0),
            "to_rpm": at.last().map(|a| a.0),
            "speeds": at.len(),
            "min_log_dec": worst.1.log_dec,
            "min_log_dec_rpm": worst.0,
        }));
    }
    out
}

whirl_core::register_plugin!(Analysis, "campbell", Campbell);

#[typetag::serde(name = "campbell")]
impl super::Analysis for Campbell {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &["", "_long"], &["", "_stability"], ctx)
    }

    /// The speeds; nonzero ones only for a rotor model ([`whirl_core::require_rotor`]).
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        let f = format!("{field}.speeds_rpm");
        self.speeds_rpm.count(&f)?;
        for rpm in self.speeds_rpm.values(&f)? {
            whirl_core::require_rotor(model, &f, units::rpm_to_rad_s(rpm))?;
        }
        if let Some(m) = self.modes {
            let n = model.ndof();
            if m == 0 || m > n {
                return Err(whirl_core::Error::invalid(
                    format!("{field}.modes"),
                    format!("{m}: give 1 to {n} (the model's DOF count)"),
                ));
            }
        }
        Ok(())
    }

    /// Per speed and mode (n modes of an n-DOF model): the mode twice (sorted and tracked, 56
    /// bytes each), its frequency, whirl, damping ratio and log decrement in the wide CSV, a
    /// row of 7 in the long CSV, and 4 values in `summary.json` (a JSON value and its text,
    /// about 150 bytes each): 976 bytes (was 2.2 kB measured per speed of the 5-DOF rotor
    /// before the long CSV).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let field = format!("{field}.speeds_rpm");
        let speeds = self.speeds_rpm.count(&field)?;
        let per_mode = 2 * 56 + 11 * whirl_core::budget::CSV_BYTES_PER_NUMBER + 4 * 150;
        budget.check(
            &field,
            "speeds",
            speeds as f64,
            model.ndof() as u64 * per_mode,
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let speeds_rpm = self.speeds_rpm.values("speeds_rpm")?;
        let speeds: Vec<f64> = speeds_rpm.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
        let params = CampbellParams {
            damped: self.damped,
            ..Default::default()
        };
        let at = at_operating_point(self.operating_point, model, &speeds_rpm, "operating_point")?;
        let built = model;
        let model = at.model.as_ref();
        let mut c = campbell(model, &speeds, &params)?;
        c.notes.extend(at.note());
        if let Some(m) = self.modes {
            for row in &mut c.tracked {
                row.truncate(m);
            }
        }
        let base = if model.is_time_invariant() {
            model.clone_box()
        } else {
            model.time_invariant_part()
        };
        let crossings = critical_speeds(base.as_ref(), &speeds_rpm, &c.tracked, &params)?;
        // Unbalance excites forward synchronous whirl only: those are the critical speeds; a
        // backward (or non-whirling) mode on the 1x line is listed apart. A model without
        // whirl pairs has no direction: all its crossings count.
        let (crit, other): (Vec<CriticalSpeed>, Vec<CriticalSpeed>) = crossings
            .into_iter()
            .partition(|cs| !c.has_whirl || cs.whirl == Whirl::Forward);
        let n = c.tracked.first().map_or(0, Vec::len);
        let tracked = &c.tracked;

        let mut out = AnalysisOutput {
            notes: c.notes.clone(),
            ..Default::default()
        };
        // Wide CSV, one column group per tracked mode.
        // Without whirl pairs (not a rotor) there is no whirl direction: its columns are left out.
        let mut header = vec!["speed_rpm".to_string()];
        header.extend((1..=n).map(|k| format!("f{k}_hz")));
        if c.has_whirl {
            header.extend((1..=n).map(|k| format!("whirl_{k}")));
        }
        header.extend((1..=n).map(|k| format!("zeta_{k}")));
        header.extend((1..=n).map(|k| format!("log_dec_{k}")));
        let mut csv = Csv::new(&header);
        for (rpm, row) in speeds_rpm.iter().zip(tracked) {
            let col = |f: &dyn Fn(&Mode) -> String| -> Vec<String> {
                row.iter()
                    .map(|m| m.as_ref().map_or(String::new(), f))
                    .collect()
            };
            let mut r = vec![num(*rpm)];
            r.extend(col(&|m| num(m.frequency_hz)));
            if c.has_whirl {
                r.extend(col(&|m| m.whirl.name().into()));
            }
            r.extend(col(&|m| num(m.damping_ratio)));
            r.extend(col(&|m| num(m.log_dec)));
            csv.row(r);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());
        // Long CSV: one row per speed and mode present.
        let mut header = vec!["speed_rpm", "mode", "frequency_hz"];
        if c.has_whirl {
            header.push("whirl");
        }
        header.extend(["zeta", "log_dec", "stability"]);
        let mut long = Csv::new(&header);
        for (rpm, row) in speeds_rpm.iter().zip(tracked) {
            for (k, m) in row.iter().enumerate() {
                let Some(m) = m else { continue };
                let mut r = vec![num(*rpm), (k + 1).to_string(), num(m.frequency_hz)];
                if c.has_whirl {
                    r.push(m.whirl.name().into());
                }
                r.extend([
                    num(m.damping_ratio),
                    num(m.log_dec),
                    if m.unstable { "unstable" } else { "stable" }.to_string(),
                ]);
                long.row(r);
            }
        }
        out.file(format!("{}_long.csv", self.name), long.into_bytes());

        // Summary: per tracked mode, the frequency, whirl, damping ratio and log decrement at
        // each speed.
        let per_mode: Vec<Value> = (0..n)
            .map(|k| {
                let col = |f: &dyn Fn(&Mode) -> Value| -> Vec<Value> {
                    tracked
                        .iter()
                        .map(|row| row[k].as_ref().map_or(Value::Null, f))
                        .collect()
                };
                let mut e = json!({
                    "mode": k + 1,
                    "frequency_hz": col(&|m| json!(m.frequency_hz)),
                    "damping_ratio": col(&|m| json!(m.damping_ratio)),
                    "log_dec": col(&|m| json!(m.log_dec)),
                });
                if c.has_whirl {
                    e["whirl"] = json!(col(&|m| json!(m.whirl.name())));
                }
                e
            })
            .collect();
        out.summary.insert("damped".into(), json!(self.damped));
        if let Some(v) = at.summary(built) {
            out.summary.insert("static_equilibrium".into(), v);
        }
        out.summary.insert(
            "tracking".into(),
            json!("modes matched speed to speed by the MAC of their eigenvectors"),
        );
        out.summary.insert("speeds_rpm".into(), json!(speeds_rpm));
        out.summary.insert("modes".into(), Value::Array(per_mode));
        out.set("critical_speeds", &crit)?;
        out.set("other_1x_crossings", &other)?;
        let unstable = unstable_json(&c.unstable);
        out.summary.insert("unstable".into(), json!(unstable));
        let unstable_by_mode = unstable_modes(&speeds_rpm, tracked);
        out.summary
            .insert("unstable_modes".into(), json!(unstable_by_mode));
        if let Some(w) = instability_warning(&c.unstable, speeds.len()) {
            out.warnings.push(w);
        }

        out.report.push(format!(
            "{} speeds from {} to {} rpm, {n} tracked modes ({})",
            speeds_rpm.len(),
            num(speeds_rpm[0]),
            num(*speeds_rpm.last().unwrap_or(&0.0)),
            if self.damped { "damped" } else { "undamped" }
        ));
        if crit.is_empty() && model.rotor().is_some() {
            out.report.push(
                "no forward mode crosses the 1x line in this speed range (no critical speed)"
                    .to_string(),
            );
        }
        for cs in &crit {
            out.report.push(format!(
                "critical speed: mode {} ({} whirl) crosses 1x at {:.2} rpm ({:.4} Hz)",
                cs.mode,
                cs.whirl.name(),
                cs.speed_rpm,
                cs.frequency_hz
            ));
        }
        for cs in &other {
            out.report.push(format!(
                "1x crossing, not excited by unbalance: mode {} ({} whirl) at {:.2} rpm ({:.4} Hz)",
                cs.mode,
                cs.whirl.name(),
                cs.speed_rpm,
                cs.frequency_hz
            ));
        }
        for u in &unstable_by_mode {
            out.report.push(format!(
                "unstable: mode {} ({} whirl), negative log decrement at {} speeds from {} to {} rpm (lowest {:.4e} at {} rpm)",
                u["mode"], u["whirl"].as_str().unwrap_or(""), u["speeds"],
                u["from_rpm"], u["to_rpm"], u["min_log_dec"].as_f64().unwrap_or(0.0), u["min_log_dec_rpm"]
            ));
        }
        if ctx.plots {
            let kind = if self.damped { "damped" } else { "undamped" };
            let title = format!(
                "Campbell diagram \"{}\" ({kind} natural frequencies)",
                self.name
            );
            out.plot(
                &self.name,
                &figure(&title, &speeds_rpm, tracked, &crit, &other),
            )?;
            let title = format!("Stability map \"{}\" (log decrement, {kind})", self.name);
            out.plot(
                &format!("{}_stability", self.name),
                &stability_figure(&title, &speeds_rpm, tracked),
            )?;
        }
        Ok(out)
    }
}

/// The `unstable` entries of `summary.json`: `{ speed_rpm, eigenvalue_real_per_s,
/// frequency_hz }` per eigenvalue with positive real part.
pub fn unstable_json(unstable: &[Instability]) -> Vec<Value> {
    let rpm = rounded_rpm;
    unstable
        .iter()
        .map(|u| {
            json!({
                "speed_rpm": rpm(u.speed),
                "eigenvalue_real_per_s": u.real_part,
                "frequency_hz": u.frequency_hz,
            })
        })
        .collect()
}

/// A speed (rad/s) in rpm, rounded to 1e-9 rpm (undoes the rpm -> rad/s -> rpm round trip).
fn rounded_rpm(speed: f64) -> f64 {
    let rpm = units::rad_s_to_rpm(speed);
    let r = (rpm * 1e9).round() / 1e9;
    if r.is_finite() {
        r
    } else {
        rpm
    }
}

/// One line on the instabilities found over `speeds` speeds (none if there are none): at how
/// many speeds, over which range, and the largest growth rate.
pub fn instability_warning(unstable: &[Instability], speeds: usize) -> Option<String> {
    let worst = unstable
        .iter()
        .max_by(|a, b| a.real_part.total_cmp(&b.real_part))?;
    let mut at: Vec<f64> = unstable.iter().map(|u| u.speed).collect();
    at.dedup();
    let (lo, hi) = at
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
            (l.min(*s), h.max(*s))
        });
    let rpm = |s: f64| num(rounded_rpm(s));
    let range = if at.len() == 1 {
        format!("{} rpm", rpm(lo))
    } else {
        format!(
            "{} of {speeds} speeds, {} to {} rpm",
            at.len(),
            rpm(lo),
            rpm(hi)
        )
    };
    Some(format!(
        "the linear system is unstable at {range}: an eigenvalue with positive real part (largest {:+.4e} 1/s, at {:.4} Hz, {} rpm); free motion there grows without bound",
        worst.real_part,
        worst.frequency_hz,
        rpm(worst.speed)
    ))
}

/// Whirl colours and markers of the Campbell diagram.
const FORWARD: plotters::style::RGBColor = plotters::style::RGBColor(200, 30, 30);
const BACKWARD: plotters::style::RGBColor = plotters::style::RGBColor(30, 70, 200);
const NO_WHIRL: plotters::style::RGBColor = plotters::style::RGBColor(30, 140, 30);

/// The runs of consecutive speeds where tracked mode `k` exists, as `(rpm, value)` lines.
fn segments(
    speeds_rpm: &[f64],
    tracked: &[Vec<Option<Mode>>],
    k: usize,
    value: impl Fn(&Mode) -> f64,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (r, row) in speeds_rpm.iter().zip(tracked) {
        match &row[k] {
            Some(m) => out.last_mut().unwrap().push((*r, value(m))),
            None if !out.last().unwrap().is_empty() => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Mode lines: one colour per tracked mode (the same in the Campbell diagram and the stability
/// map), labelled `mode k` in the legend up to 10 modes.
fn mode_lines(
    panel: &mut Panel,
    speeds_rpm: &[f64],
    tracked: &[Vec<Option<Mode>>],
    value: impl Fn(&Mode) -> f64 + Copy,
) {
    let n = tracked.first().map_or(0, Vec::len);
    for k in 0..n {
        for (i, seg) in segments(speeds_rpm, tracked, k, value)
            .into_iter()
            .enumerate()
        {
            let label = (i == 0 && n <= 10).then(|| format!("mode {}", k + 1));
            panel
                .series
                .push(Series::line(label, seg, plot::color(k)).width(3));
        }
    }
}

/// The Campbell diagram: each tracked mode a line in its own colour, markers by whirl
/// direction (forward: red triangles, backward: blue rings, none/axial: green squares), the 1x
/// line dashed, critical speeds (forward 1x crossings) circled in black, the other 1x
/// crossings (backward) marked with grey crosses.
pub fn figure(
    title: &str,
    speeds_rpm: &[f64],
    tracked: &[Vec<Option<Mode>>],
    crit: &[CriticalSpeed],
    other: &[CriticalSpeed],
) -> Figure {
    let n = tracked.first().map_or(0, Vec::len);
    let fmax = tracked
        .iter()
        .flatten()
        .flatten()
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    let (r0, r1) = (
        speeds_rpm.iter().copied().fold(f64::INFINITY, f64::min),
        speeds_rpm.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let mut panel = Panel::new(title, "rotor speed (rpm)", "natural frequency (Hz)");
    panel.legend = Legend::Outside;
    panel.x_range = Some(if r1 > r0 {
        (r0, r1)
    } else {
        (r0 - 1.0, r0 + 1.0)
    });
    panel.y_range = Some((
        0.0,
        (fmax * 1.1)
            .max(r0.abs().max(r1.abs()) / 60.0 * 1.05)
            .max(1.0),
    ));
    mode_lines(&mut panel, speeds_rpm, tracked, |m| m.frequency_hz);
    // Markers: at most ~25 per mode so dense speed grids stay readable and the mode colours
    // show between them.
    let every = speeds_rpm.len().div_ceil(25).max(1);
    let (mut fwd, mut bwd, mut none) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        for (i, (r, row)) in speeds_rpm.iter().zip(tracked).enumerate() {
            if i % every != 0 && i + 1 != speeds_rpm.len() {
                continue;
            }
            if let Some(m) = &row[k] {
                match m.whirl {
                    Whirl::Forward => fwd.push((*r, m.frequency_hz)),
                    Whirl::Backward => bwd.push((*r, m.frequency_hz)),
                    Whirl::None => none.push((*r, m.frequency_hz)),
                }
            }
        }
    }
    // The 1x line f = |rpm| / 60 (a V through 0 when the speeds change sign).
    let mut xs = vec![r0.min(0.0)];
    if r0 < 0.0 && r1 > 0.0 {
        xs.push(0.0);
    }
    xs.push(r1);
    let one_x: Vec<(f64, f64)> = xs.iter().map(|r| (*r, r.abs() / 60.0)).collect();
    panel.series.push(
        Series::line(
            Some("1x (synchronous)".to_string()),
            one_x,
            plotters::style::BLACK,
        )
        .dashed()
        .width(2),
    );
    for (label, pts, color, marker, size) in [
        ("forward whirl", fwd, FORWARD, Marker::Triangle, 4),
        ("backward whirl", bwd, BACKWARD, Marker::Ring, 4),
        ("no whirl (axial)", none, NO_WHIRL, Marker::Square, 3),
    ] {
        if !pts.is_empty() {
            let mut s = Series::scatter(Some(label.to_string()), pts, color, marker);
            s.marker_size = size;
            panel.series.push(s);
        }
    }
    if !crit.is_empty() {
        let mut s = Series::scatter(
            Some("critical speed".to_string()),
            crit.iter().map(|c| (c.speed_rpm, c.frequency_hz)).collect(),
            plotters::style::BLACK,
            Marker::Ring,
        );
        s.marker_size = 10;
        panel.series.push(s);
    }
    if !other.is_empty() {
        let mut s = Series::scatter(
            Some("backward on 1x".to_string()),
            other
                .iter()
                .map(|c| (c.speed_rpm, c.frequency_hz))
                .collect(),
            plotters::style::RGBColor(110, 110, 110),
            Marker::Cross,
        );
        s.marker_size = 8;
        panel.series.push(s);
    }
    Figure::single(panel, (1100, 700))
}

/// The stability map: each tracked mode's log decrement against speed in its Campbell colour,
/// the zero line dashed, unstable points (negative log decrement) marked with red crosses.
pub fn stability_figure(title: &str, speeds_rpm: &[f64], tracked: &[Vec<Option<Mode>>]) -> Figure {
    let mut panel = Panel::new(title, "rotor speed (rpm)", "logarithmic decrement (-)");
    panel.legend = Legend::Outside;
    mode_lines(&mut panel, speeds_rpm, tracked, |m| m.log_dec);
    let (r0, r1) = (
        speeds_rpm.iter().copied().fold(f64::INFINITY, f64::min),
        speeds_rpm.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    panel.series.push(
        Series::line(
            Some("log dec = 0".to_string()),
            vec![(r0, 0.0), (r1, 0.0)],
            plotters::style::BLACK,
        )
        .dashed(),
    );
    let unstable: Vec<(f64, f64)> = speeds_rpm
        .iter()
        .zip(tracked)
        .flat_map(|(r, row)| {
            row.iter()
                .flatten()
                .filter(|m| m.unstable)
                .map(move |m| (*r, m.log_dec))
        })
        .collect();
    if !unstable.is_empty() {
        let every = unstable.len().div_ceil(60).max(1);
        let mut s = Series::scatter(
            Some("unstable".to_string()),
            unstable.into_iter().step_by(every).collect(),
            FORWARD,
            Marker::Cross,
        );
        s.marker_size = 6;
        panel.series.push(s);
    }
    Figure::single(panel, (1100, 600))
}

#[cfg(test)]
mod tests {
    use super::*;
    use whirl_validation::paper;

    /// The paper rotor's first backward mode crosses 1x between 500 and 1000 rpm; the refined
    /// root satisfies f(rpm) = rpm/60 to the bisection tolerance, whatever the speed step.
    #[test]
    fn critical_speed_is_a_root_independent_of_the_grid() {
        let base = paper::table1_rotor(0.0, 0.0, &[]).unwrap();
        let params = CampbellParams {
            damped: false,
            ..Default::default()
        };
        let mut found = Vec::new();
        for step in [100.0, 37.0] {
            let rpm: Vec<f64> = (0..)
                .map(|i| i as f64 * step)
                .take_while(|r| *r <= 1300.0)
                .collect();
            let speeds: Vec<f64> = rpm.iter().map(|r| units::rpm_to_rad_s(*r)).collect();
            let table = campbell(base.as_ref(), &speeds, &params).unwrap().tracked;
            let crit = critical_speeds(base.as_ref(), &rpm, &table, &params).unwrap();
            assert_eq!(crit.len(), 1, "{crit:?}");
            let c = &crit[0];
            assert_eq!((c.mode, c.whirl), (1, Whirl::Backward));
            assert!(c.speed_rpm > 500.0 && c.speed_rpm < 1000.0);
            let f = shapes_at(base.as_ref(), c.speed_rpm, &params).unwrap()[0]
                .mode
                .frequency_hz;
            assert!(
                (f - c.speed_rpm / 60.0).abs() < 1e-6,
                "{f} vs {}",
                c.speed_rpm / 60.0
            );
            found.push(c.speed_rpm);
        }
        assert!((found[0] - found[1]).abs() < 1e-5, "{found:?}");
    }
}
