//! `type = "unbalance_response"`: the linear steady-state response to the rotor's unbalance
//! against speed at every output point (Bode and polar plots), and the API 684 figures of each
//! response peak: critical speed, amplification factor (half-power method), required and actual
//! separation margins against an operating range, pass/fail.
//!
//! The numerics are [`whirl_core::analysis::unbalance`] (its module doc states the equations,
//! the phase convention and the API 684 / API 617 formulas). Any rotor model with an unbalance:
//! the rigid rotor's eccentricity, an FE rotor's unbalance planes.
//!
//! Outputs: `<name>.csv` with `speed_rpm` and per point P `amp_x_P_m, phase_x_P_deg, amp_y_P_m,
//! phase_y_P_deg, major_P_m` (`..._pkpk_m` with `peak_to_peak`; a point that is a DOF, moving
//! along x only, has no y columns); `<name>.svg`/`.png`, the Bode plot (per point: amplitude and
//! phase against speed, each peak marked with its critical speed, AF and margin verdict, the
//! operating range drawn); `<name>_polar.svg`/`.png`, the polar plot per point; the peaks, the
//! margins and the verdict in `summary.json` with the phase convention.

use super::campbell::{instability_warning, unstable_json};
use super::operating_point::{at_operating_point, OperatingPoint};
use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use whirl_core::analysis::unbalance::{
    coverage_band, separation_margin, HalfPower, Margin, ResponsePeak, UnbalanceResponse as Sweep,
    UnbalanceSolver, Verdict,
};
use whirl_core::{units, Error, Model, Result, Values};

/// The phase convention, as `summary.json` and the config reference state it.
pub const PHASE_CONVENTION: &str = "for each point P and direction d: d(t) = A cos(Omega t - phi), A the amplitude (m; twice it with peak_to_peak), phi the lag in degrees in [0, 360) behind the rotor's reference angle (0 along +x at t = 0); phase 0 where A = 0, except at 0 rpm, where it is the limit as the speed goes to 0";

/// The API 684 formulas applied, for `summary.json`.
pub const API684: &str = "API RP 684 / API 617 (as ross-report cites them: API 684 SP6.8.2.1, SP6.8.2.10): AF = N_c / (N_2 - N_1), N_1 and N_2 where the semi-major axis is peak/sqrt(2) (the 0.707 points); AF < 2.5: no separation margin required; below the operating range required SM = min(16, 17 (1 - 1/(AF - 1.5))) % of N_min, actual 100 (N_min - N_c)/N_min; above it required SM = min(26, 10 + 17 (1 - 1/(AF - 1.5))) % of N_max, actual 100 (N_c - N_max)/N_max; AF >= 2.5 inside the range fails";

/// The linear steady-state response to the rotor's unbalance against speed at every output point
/// (amplitude and phase lag per direction, orbit semi-major axis), with the API 684 figures of each
/// response peak (critical speed, amplification factor, separation margins against
/// `operating_range_rpm`, pass/fail). Writes <name>.csv (speed_rpm, amp_x_<P>_m, phase_x_<P>_deg,
/// amp_y_<P>_m, phase_y_<P>_deg, major_<P>_m per point), the Bode and polar plots.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceResponse {
    /// names the output files and the summary entry
    pub name: String,
    /// rotor speeds, each >= 0: a list or a range { start, stop, step } (at most 1e7 points);
    /// peaks need a speed on each side
    #[schemars(extend("x-unit" = "rpm"))]
    pub speeds_rpm: Values,
    /// [min, max] operating speeds (0 < min <= max; max the maximum continuous speed): the
    /// separation margins and the pass/fail verdict of each peak; without it only the critical
    /// speeds and amplification factors are given
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "none"))]
    pub operating_range_rpm: Option<[f64; 2]>,
    /// report amplitudes peak to peak (twice zero-to-peak), columns `..._pkpk_m`; the
    /// `--peak-to-peak` flag of `whirl run` does the same
    #[serde(default)]
    pub peak_to_peak: bool,
    /// the state a nonlinear model is linearised about: "undeflected" (q = 0, the nonlinear
    /// forces' Jacobian there) or "static_equilibrium" (under gravity and the constant loads,
    /// re-solved at each speed where it moves; docs/static-equilibrium.md)
    #[serde(default, skip_serializing_if = "OperatingPoint::is_default")]
    #[schemars(extend("x-default" = "undeflected"))]
    pub operating_point: OperatingPoint,
}

whirl_core::register_plugin!(Analysis, "unbalance_response", UnbalanceResponse);

impl UnbalanceResponse {
    /// The speeds (rpm) and the operating range, checked; the model's capability too.
    fn check(&self, field: &str, model: &dyn Model) -> Result<(Vec<f64>, Option<(f64, f64)>)> {
        UnbalanceSolver::new(model).map_err(|e| in_table(field, e))?;
        let sf = format!("{field}.speeds_rpm");
        let speeds = self.speeds_rpm.values(&sf)?;
        if let Some(i) = speeds.iter().position(|s| *s < 0.0) {
            return Err(Error::invalid(
                format!("{sf}[{i}]"),
                format!(
                    "must be >= 0, got {} (the response is reported against the speed's magnitude; give the magnitudes)",
                    speeds[i]
                ),
            ));
        }
        let range = match self.operating_range_rpm {
            None => None,
            Some([lo, hi]) => {
                let f = format!("{field}.operating_range_rpm");
                whirl_core::error::require_finite(&f, &[lo, hi])?;
                if !(lo > 0.0) {
                    return Err(Error::invalid(
                        f,
                        format!("the minimum operating speed must be > 0 rpm, got {lo}"),
                    ));
                }
                if hi < lo {
                    return Err(Error::invalid(
                        f,
                        format!("reversed range: max {hi} < min {lo} rpm"),
                    ));
                }
                Some((lo, hi))
            }
        };
        Ok((speeds, range))
    }

    fn pkpk(&self, ctx: &Context) -> bool {
        self.peak_to_peak || ctx.peak_to_peak
    }
}

/// The model-capability refusal with the table's path: `analyses[0] (unbalance_response): ...`.
fn in_table(field: &str, e: Error) -> Error {
    match e {
        Error::NotApplicable { analysis, message } => Error::NotApplicable {
            analysis: format!("{field} ({analysis})"),
            message,
        },
        e => e,
    }
}

#[typetag::serde(name = "unbalance_response")]
impl super::Analysis for UnbalanceResponse {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &["", "_polar"], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.check(field, model).map(|_| ())
    }

    /// Per speed with p points: the responses (32 bytes per point) and the CSV row (1 + 5 p
    /// numbers).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let f = format!("{field}.speeds_rpm");
        let n = self.speeds_rpm.count(&f)?;
        let p = whirl_core::reported_points(model).len() as u64;
        budget.check(
            &f,
            "speeds",
            n as f64,
            32 * p + (1 + 5 * p) * whirl_core::budget::CSV_BYTES_PER_NUMBER,
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let (speeds_rpm, range) = self.check(&self.name, model)?;
        let at = at_operating_point(self.operating_point, model, &speeds_rpm, "operating_point")?;
        let built = model;
        let model = at.model.as_ref();
        let solver = UnbalanceSolver::new(model)?;
        let speeds: Vec<f64> = speeds_rpm.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
        let r = solver.sweep(&speeds)?;
        let pkpk = self.pkpk(ctx);
        let scale = if pkpk { 2.0 } else { 1.0 };
        let unit = if pkpk { "pkpk_m" } else { "m" };
        // The points' peaks in parallel (each refinement is a sequence of solves).
        let peaks: Vec<Vec<ResponsePeak>> = {
            use rayon::prelude::*;
            (0..r.points.len())
                .into_par_iter()
                .map(|p| solver.peaks(&r, p))
                .collect::<Result<_>>()?
        };

        let mut out = AnalysisOutput {
            notes: r.notes.clone(),
            ..Default::default()
        };
        out.notes.extend(at.note());
        if let Some(v) = at.summary(built) {
            out.summary.insert("static_equilibrium".into(), v);
        }
        out.file(
            format!("{}.csv", self.name),
            csv(&speeds_rpm, &r, scale, unit),
        );

        // Peaks and margins.
        let rpm = units::rad_s_to_rpm;
        let mut all = Vec::new();
        let mut per_point = serde_json::Map::new();
        let mut margins: Vec<Vec<Option<Margin>>> = Vec::new();
        for (p, name) in r.points.iter().enumerate() {
            let mut list = Vec::new();
            let mut ms = Vec::new();
            for k in &peaks[p] {
                let nc = rpm(k.speed);
                let m = range.map(|rg| separation_margin(nc, k.amplification_factor, rg));
                let hp = |h: &HalfPower| match h {
                    HalfPower::At(s) => json!(rpm(*s)),
                    _ => Value::Null,
                };
                let hp_kind = |h: &HalfPower| match h {
                    HalfPower::At(_) => "found",
                    HalfPower::OutsideRange => "outside_speed_range",
                    HalfPower::Merged => "merged_with_another_peak",
                };
                let mut e = json!({
                    "critical_speed_rpm": nc,
                    format!("major_{unit}"): scale * k.amplitude,
                    "grid_speed_rpm": speeds_rpm[speeds.iter().position(|s| *s == k.grid_speed).unwrap_or(0)],
                    format!("grid_major_{unit}"): scale * k.grid_amplitude,
                    "n1_rpm": hp(&k.lower),
                    "n2_rpm": hp(&k.upper),
                    "n1": hp_kind(&k.lower),
                    "n2": hp_kind(&k.upper),
                    "amplification_factor": k.amplification_factor,
                });
                if k.amplification_factor.is_none() {
                    e["amplification_factor_note"] = json!(format!(
                        "AF cannot be given: the half-power point {} the peak is {}",
                        if k.lower.speed().is_none() {
                            "below"
                        } else {
                            "above"
                        },
                        if matches!(
                            if k.lower.speed().is_none() {
                                k.lower
                            } else {
                                k.upper
                            },
                            HalfPower::Merged
                        ) {
                            "not reached before the response rises to another peak"
                        } else {
                            "outside the speed range"
                        }
                    ));
                }
                if let Some(m) = &m {
                    e["separation_margin"] = json!({
                        "position": m.position,
                        "required_pct": m.required_pct,
                        "actual_pct": m.actual_pct,
                        "verdict": m.verdict,
                        "reason": m.reason,
                    });
                }
                all.push((name.clone(), *k, m.clone()));
                ms.push(m);
                list.push(e);
            }
            margins.push(ms);
            per_point.insert(name.clone(), Value::Array(list));
        }
        out.set("peaks", &per_point)?;

        // What the ends of the range show: a maximum there is not a critical speed.
        let mut edges = Vec::new();
        for (p, name) in r.points.iter().enumerate() {
            let c = r.major(p);
            let n = c.len();
            if n >= 2 && c[n - 1] > c[n - 2] {
                edges.push(format!(
                    "{name}: the response still rises at the last speed ({} rpm): a critical speed may lie above the range",
                    num(speeds_rpm[n - 1])
                ));
            }
            if n >= 2 && c[0] > c[1] {
                edges.push(format!(
                    "{name}: the response falls from the first speed ({} rpm): a critical speed may lie below the range",
                    num(speeds_rpm[0])
                ));
            }
        }
        out.summary.insert("range_ends".into(), json!(edges));

        // The verdict over every peak, and whether the sweep covers where a peak could fail.
        if let Some(rg) = range {
            let band = coverage_band(rg);
            let (first, last) = (speeds_rpm[0], *speeds_rpm.last().unwrap_or(&0.0));
            // A peak needs a speed on each side: the grid must reach past both ends of the band.
            let covered = (first == 0.0 || first < band.0) && last > band.1;
            let fails: Vec<&(String, ResponsePeak, Option<Margin>)> = all
                .iter()
                .filter(|(_, _, m)| m.as_ref().is_some_and(|m| m.verdict == Verdict::Fail))
                .collect();
            let undetermined = all
                .iter()
                .filter(|(_, _, m)| {
                    m.as_ref()
                        .is_some_and(|m| m.verdict == Verdict::Undetermined)
                })
                .count();
            let (verdict, reason) = if !fails.is_empty() {
                (
                    Verdict::Fail,
                    format!(
                        "{} peak(s) fail: {}",
                        fails.len(),
                        fails
                            .iter()
                            .map(|(p, k, m)| format!(
                                "{p} at {:.1} rpm ({})",
                                rpm(k.speed),
                                m.as_ref().map_or("", |m| m.reason.as_str())
                            ))
                            .collect::<Vec<_>>()
                            .join("; ")
                    ),
                )
            } else if undetermined > 0 {
                (
                    Verdict::Undetermined,
                    format!("{undetermined} peak(s) cannot be judged (AF undefined)"),
                )
            } else if !covered {
                (
                    Verdict::Undetermined,
                    format!(
                        "the speeds ({} to {} rpm) do not reach past {:.1} to {:.1} rpm, where a critical speed could fail its margin",
                        num(first),
                        num(last),
                        band.0,
                        band.1
                    ),
                )
            } else {
                (
                    Verdict::Pass,
                    format!(
                        "{} peak(s) over {} point(s) in {} to {} rpm, each with its margin; the speeds cover {:.1} to {:.1} rpm",
                        all.len(),
                        r.points.len(),
                        num(first),
                        num(last),
                        band.0,
                        band.1
                    ),
                )
            };
            out.set("operating_range_rpm", &[rg.0, rg.1])?;
            out.set(
                "margin_band_rpm",
                &json!({ "band": [band.0, band.1], "covered": covered }),
            )?;
            out.summary.insert(
                "verdict".into(),
                json!({ "verdict": verdict, "reason": reason }),
            );
            out.report.push(format!(
                "API 684 verdict against {}..{} rpm: {} ({reason})",
                num(rg.0),
                num(rg.1),
                verdict_name(verdict)
            ));
        }
        out.summary
            .insert("phase_convention".into(), json!(PHASE_CONVENTION));
        out.summary.insert("api684".into(), json!(API684));
        out.summary.insert(
            "amplitude".into(),
            json!(if pkpk { "peak_to_peak" } else { "zero_to_peak" }),
        );
        out.summary.insert("points".into(), json!(r.points));
        out.summary.insert(
            "speeds_rpm".into(),
            json!({ "first": speeds_rpm.first(), "last": speeds_rpm.last(), "count": speeds_rpm.len() }),
        );
        out.summary
            .insert("unstable".into(), json!(unstable_json(&r.unstable)));
        if let Some(w) = instability_warning(&r.unstable, speeds.len()) {
            out.warnings.push(format!(
                "{w}: the unbalance response there is not what the system does (the amplitudes are the particular solution only)"
            ));
        }
        out.warnings.extend(edges.iter().cloned());

        out.report.push(format!(
            "{} speeds from {} to {} rpm, points: {} ({})",
            speeds_rpm.len(),
            num(speeds_rpm[0]),
            num(*speeds_rpm.last().unwrap_or(&0.0)),
            r.points.join(", "),
            if pkpk { "peak to peak" } else { "zero to peak" }
        ));
        for (p, k, m) in &all {
            out.report.push(format!(
                "{p}: peak at {:.2} rpm, semi-major axis {:.4e} {}, AF {}{}",
                rpm(k.speed),
                scale * k.amplitude,
                axis_unit(scale),
                k.amplification_factor
                    .map_or("undefined".to_string(), |a| format!("{a:.3}")),
                m.as_ref().map_or(String::new(), |m| format!(
                    ", {}: {}",
                    verdict_name(m.verdict),
                    m.reason
                ))
            ));
        }
        if all.is_empty() {
            out.report
                .push("no response peak inside the speed range".to_string());
        }
        if ctx.plots {
            // The curves on the grid and densely around each peak (the exact response), so a
            // sharp peak is drawn as it is; the CSV stays the grid.
            let dense = solver.sweep_unchecked(&plot_speeds(&speeds, &peaks))?;
            let dense_rpm: Vec<f64> = dense.speeds.iter().map(|&s| rpm(s)).collect();
            let at_peaks: Vec<Vec<_>> = (0..r.points.len())
                .map(|p| {
                    peaks[p]
                        .iter()
                        .map(|k| solver.response(k.speed).map(|v| v[p]))
                        .collect::<Result<Vec<_>>>()
                })
                .collect::<Result<_>>()?;
            out.plot(
                &self.name,
                &bode(
                    &self.name, &dense_rpm, &dense, &peaks, &margins, range, scale,
                ),
            )?;
            out.plot(
                &format!("{}_polar", self.name),
                &polar(&self.name, &dense_rpm, &dense, &at_peaks, scale),
            )?;
        }
        Ok(out)
    }
}

/// The amplitude axis' label: `amplitude (m)` or `amplitude, peak to peak (m)`.
fn amplitude_label(scale: f64) -> String {
    if scale == 2.0 {
        "amplitude, peak to peak (m)".into()
    } else {
        "amplitude (m)".into()
    }
}

/// `m` or `m pk-pk`, for the polar axes and the report.
fn axis_unit(scale: f64) -> &'static str {
    if scale == 2.0 {
        "m pk-pk"
    } else {
        "m"
    }
}

fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Undetermined => "undetermined",
    }
}

/// The CSV: `speed_rpm`, then per point its amplitudes, phases and semi-major axis.
fn csv(speeds_rpm: &[f64], r: &Sweep, scale: f64, unit: &str) -> Vec<u8> {
    let mut header = vec!["speed_rpm".to_string()];
    for (p, name) in r.points.iter().enumerate() {
        header.push(format!("amp_x_{name}_{unit}"));
        header.push(format!("phase_x_{name}_deg"));
        if r.has_y[p] {
            header.push(format!("amp_y_{name}_{unit}"));
            header.push(format!("phase_y_{name}_deg"));
        }
        header.push(format!("major_{name}_{unit}"));
    }
    let mut csv = Csv::new(&header);
    let mut row = Vec::with_capacity(header.len());
    for (rpm, resp) in speeds_rpm.iter().zip(&r.response) {
        row.clear();
        row.push(*rpm);
        for (p, pr) in resp.iter().enumerate() {
            row.push(scale * pr.x.amplitude);
            row.push(pr.x.phase_deg);
            if r.has_y[p] {
                row.push(scale * pr.y.amplitude);
                row.push(pr.y.phase_deg);
            }
            row.push(scale * pr.major());
        }
        csv.numbers(&row);
    }
    csv.into_bytes()
}

/// The plot's speeds (rad/s): the grid and 81 more across each peak's half-power band (four
/// half-widths each side; a grid step each side where AF is undefined), inside the grid's range;
/// peaks of several points at nearly the same speed share their samples, and at most 64 such
/// clusters get them (a real response has a few; this bounds the plot).
fn plot_speeds(speeds: &[f64], peaks: &[Vec<ResponsePeak>]) -> Vec<f64> {
    let (first, last) = (speeds[0], *speeds.last().unwrap_or(&speeds[0]));
    let mut spans: Vec<(f64, f64)> = peaks
        .iter()
        .flatten()
        .map(|k| {
            let half = match (k.lower.speed(), k.upper.speed()) {
                (Some(a), Some(b)) => 4.0 * 0.5 * (b - a),
                _ => (k.speed - k.grid_speed).abs().max(1e-3 * k.speed),
            };
            ((k.speed - half).max(first), (k.speed + half).min(last))
        })
        .collect();
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut v = speeds.to_vec();
    let mut covered = f64::NEG_INFINITY;
    let mut n = 0;
    for (a, b) in spans {
        // A span centred inside the previous one (the same peak at another point) adds
        // nothing visible.
        if 0.5 * (a + b) <= covered || n >= 64 {
            continue;
        }
        v.extend((0..=80).map(|i| a + (b - a) * i as f64 / 80.0));
        covered = b;
        n += 1;
    }
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// A phase curve split where it wraps (a jump of more than 180 deg between neighbours), so the
/// plot draws no vertical line across the panel.
fn phase_segments(speeds: &[f64], phase: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut segs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (i, (s, p)) in speeds.iter().zip(phase).enumerate() {
        if i > 0 && (p - phase[i - 1]).abs() > 180.0 {
            segs.push(Vec::new());
        }
        if let Some(last) = segs.last_mut() {
            last.push((*s, *p));
        }
    }
    segs
}

/// The Bode plot: per point, amplitude (log) and phase against speed; each peak marked and
/// titled with its critical speed, AF and margin verdict, the operating range drawn.
#[allow(clippy::too_many_arguments)]
fn bode(
    name: &str,
    speeds_rpm: &[f64],
    r: &Sweep,
    peaks: &[Vec<ResponsePeak>],
    margins: &[Vec<Option<Margin>>],
    range: Option<(f64, f64)>,
    scale: f64,
) -> Figure {
    let rpm = units::rad_s_to_rpm;
    let x_range = Some((speeds_rpm[0], *speeds_rpm.last().unwrap_or(&speeds_rpm[0])));
    let x_range = x_range.map(|(a, b)| if b > a { (a, b) } else { (a - 1.0, a + 1.0) });
    let mut panels = Vec::new();
    for (p, point) in r.points.iter().enumerate() {
        let major: Vec<f64> = r.major(p).iter().map(|v| v * scale).collect();
        let ax: Vec<f64> = r
            .response
            .iter()
            .map(|x| scale * x[p].x.amplitude)
            .collect();
        let ay: Vec<f64> = r
            .response
            .iter()
            .map(|x| scale * x[p].y.amplitude)
            .collect();
        let figures: Vec<String> = peaks[p]
            .iter()
            .zip(&margins[p])
            .map(|(k, m)| {
                let af = k
                    .amplification_factor
                    .map_or("AF n/a".into(), |a| format!("AF {a:.1}"));
                let sm = m.as_ref().map_or(String::new(), |m| {
                    let act = m
                        .actual_pct
                        .map_or("inside".to_string(), |a| format!("SM {a:.0}%"));
                    let req = m
                        .required_pct
                        .map_or(String::new(), |q| format!(" (req. {q:.0}%)"));
                    format!(", {act}{req} {}", verdict_name(m.verdict))
                });
                format!("Nc {:.0} rpm, {af}{sm}", rpm(k.speed))
            })
            .collect();
        // The largest peak in the title (a longer title would not fit); the rest are marked
        // on the curve and listed in summary.json.
        let largest = peaks[p]
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.amplitude.total_cmp(&b.1.amplitude))
            .map(|(i, _)| i);
        let title = match largest {
            None => format!("\"{point}\": no peak in range"),
            Some(i) if figures.len() == 1 => format!("\"{point}\": {}", figures[i]),
            Some(i) => format!(
                "\"{point}\": {} (+{} more peaks)",
                figures[i],
                figures.len() - 1
            ),
        };
        let mut amp = Panel::new(title, "speed (rpm)", amplitude_label(scale));
        amp.log_y = true;
        amp.legend = Legend::LowerRight;
        amp.x_range = x_range;
        let pos: Vec<f64> = major.iter().copied().filter(|v| *v > 0.0).collect();
        let (lo, hi) = pos
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        // Four decades below the largest: the rise from 0 rpm would take the rest.
        let lo = lo.max(hi * 1e-4);
        if lo.is_finite() && hi > 0.0 {
            amp.y_range = Some((lo / 2.0, hi * 2.0));
        }
        // Points below the axis are left out (not drawn along its bottom edge).
        let zip = |v: &[f64]| -> Vec<(f64, f64)> {
            speeds_rpm
                .iter()
                .copied()
                .zip(v.iter().copied())
                .filter(|(_, a)| *a >= lo / 2.0)
                .collect()
        };
        amp.series
            .push(Series::line(Some("x".to_string()), zip(&ax), plot::color(0)).width(2));
        if r.has_y[p] {
            amp.series
                .push(Series::line(Some("y".to_string()), zip(&ay), plot::color(1)).dashed());
            amp.series.push(
                Series::line(Some("major axis".to_string()), zip(&major), plot::color(2)).width(1),
            );
        }
        if let (Some((a, b)), true) = (range, lo.is_finite() && hi > 0.0) {
            for (i, s) in [a, b].into_iter().enumerate() {
                amp.series.push(
                    Series::line(
                        (i == 0).then(|| format!("operating {}-{} rpm", num(a), num(b))),
                        vec![(s, lo), (s, hi)],
                        plot::color(7),
                    )
                    .dashed(),
                );
            }
        }
        if !peaks[p].is_empty() {
            amp.series.push(Series::scatter(
                Some("critical speed".to_string()),
                peaks[p]
                    .iter()
                    .map(|k| (rpm(k.speed), scale * k.amplitude))
                    .collect(),
                plot::color(3),
                Marker::Circle,
            ));
            let hp: Vec<(f64, f64)> = peaks[p]
                .iter()
                .flat_map(|k| {
                    [k.lower, k.upper]
                        .into_iter()
                        .filter_map(|h| h.speed())
                        .map(|s| {
                            (
                                rpm(s),
                                scale * k.amplitude * std::f64::consts::FRAC_1_SQRT_2,
                            )
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            if !hp.is_empty() {
                amp.series.push(Series::scatter(
                    Some("half-power N1, N2".to_string()),
                    hp,
                    plot::color(3),
                    Marker::Cross,
                ));
            }
        }
        panels.push(amp);

        let mut ph = Panel::new(
            format!("\"{point}\": phase lag"),
            "speed (rpm)",
            "phase lag (deg)",
        );
        ph.y_range = Some((0.0, 360.0));
        ph.x_range = x_range;
        ph.legend = Legend::LowerRight;
        let px: Vec<f64> = r.response.iter().map(|x| x[p].x.phase_deg).collect();
        let py: Vec<f64> = r.response.iter().map(|x| x[p].y.phase_deg).collect();
        for (i, seg) in phase_segments(speeds_rpm, &px).into_iter().enumerate() {
            ph.series.push(
                Series::line((i == 0).then(|| "x".to_string()), seg, plot::color(0)).width(2),
            );
        }
        if r.has_y[p] {
            for (i, seg) in phase_segments(speeds_rpm, &py).into_iter().enumerate() {
                ph.series.push(
                    Series::line((i == 0).then(|| "y".to_string()), seg, plot::color(1)).dashed(),
                );
            }
        }
        for k in &peaks[p] {
            ph.series.push(
                Series::line(
                    None,
                    vec![(rpm(k.speed), 0.0), (rpm(k.speed), 360.0)],
                    plot::color(3),
                )
                .dashed()
                .width(1),
            );
        }
        panels.push(ph);
    }
    Figure {
        title: Some(format!(
            "Unbalance response \"{name}\" ({}; phase: d = A cos(Omega t - phi))",
            if scale == 2.0 {
                "peak to peak"
            } else {
                "zero to peak"
            }
        )),
        rows: r.points.len().max(1),
        cols: 2,
        panel_size: (760, 380),
        panels,
    }
}

/// The polar plot per point: the phasor `(A cos phi, A sin phi)` of x and y over the speeds,
/// the critical speeds marked.
fn polar(
    name: &str,
    speeds_rpm: &[f64],
    r: &Sweep,
    at_peaks: &[Vec<whirl_core::analysis::unbalance::PointResponse>],
    scale: f64,
) -> Figure {
    let mut panels = Vec::new();
    for (p, point) in r.points.iter().enumerate() {
        let mut panel = Panel::new(
            format!(
                "\"{point}\" from {} to {} rpm",
                num(speeds_rpm[0]),
                num(*speeds_rpm.last().unwrap_or(&0.0))
            ),
            format!("A cos(phi) ({})", axis_unit(scale)),
            format!("A sin(phi) ({})", axis_unit(scale)),
        );
        panel.equal_aspect = true;
        panel.legend = Legend::Outside;
        let phasor = |f: &dyn Fn(&whirl_core::analysis::unbalance::PointResponse) -> (f64, f64)| {
            r.response
                .iter()
                .map(|x| {
                    let (c, s) = f(&x[p]);
                    (scale * c, scale * s)
                })
                .collect::<Vec<_>>()
        };
        panel.series.push(
            Series::line(
                Some("x".to_string()),
                phasor(&|x| x.x.cos_sin()),
                plot::color(0),
            )
            .width(2),
        );
        if r.has_y[p] {
            panel.series.push(
                Series::line(
                    Some("y".to_string()),
                    phasor(&|x| x.y.cos_sin()),
                    plot::color(1),
                )
                .dashed(),
            );
        }
        // The critical speeds: the exact response there.
        let marks: Vec<(f64, f64)> = at_peaks[p]
            .iter()
            .map(|x| {
                let (c, s) = x.x.cos_sin();
                (scale * c, scale * s)
            })
            .collect();
        if !marks.is_empty() {
            panel.series.push(Series::scatter(
                Some("x at Nc".to_string()),
                marks,
                plot::color(3),
                Marker::Circle,
            ));
        }
        panels.push(panel);
    }
    let cols = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(cols).max(1);
    Figure {
        title: Some(format!(
            "Unbalance response \"{name}\", polar (lag phi grows counter-clockwise)"
        )),
        rows,
        cols,
        panel_size: (760, 640),
        panels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = r#"
[model]
type = "rigid_rotor"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
eccentricity = [1.0e-4, 1.0e-4]
center_of_mass = [0.0, 0.0, 0.33]
speed_rpm = 1000.0
damping_ratio = 0.005

[[model.bearings]]
name = "left"
position = -0.33
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }

[[model.bearings]]
name = "right"
position = 0.67
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }
"#;

    fn config(analysis: &str) -> Result<crate::config::Config> {
        crate::config::Config::parse(&format!("{MODEL}\n[[analyses]]\n{analysis}"), "t.toml")
    }

    fn model(c: &crate::config::Config) -> Box<dyn Model> {
        whirl_core::build_model(c.model.as_ref(), &c.excitations).unwrap()
    }

    fn run(analysis: &str, ctx: &Context) -> AnalysisOutput {
        let c = config(analysis).unwrap();
        let model = model(&c);
        c.analyses[0].run(model.as_ref(), ctx).unwrap()
    }

    #[test]
    fn columns_units_and_no_nan() {
        let out = run(
            "name = \"u\"\ntype = \"unbalance_response\"\nspeeds_rpm = { start = 0.0, stop = 3000.0, step = 10.0 }\noperating_range_rpm = [900.0, 1300.0]",
            &Context::default(),
        );
        let csv = String::from_utf8(out.files[0].bytes.clone()).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(header.starts_with(
            "speed_rpm,amp_x_disk_m,phase_x_disk_deg,amp_y_disk_m,phase_y_disk_deg,major_disk_m,amp_x_left_m"
        ), "{header}");
        assert_eq!(csv.lines().count(), 302);
        assert!(crate::output::first_non_finite(csv.as_bytes()).is_none());
        let v = &out.summary["verdict"];
        assert_eq!(v["verdict"], "pass", "{v}");
        let pk = &out.summary["peaks"]["disk"][0];
        assert!(pk["critical_speed_rpm"].as_f64().unwrap() > 1300.0, "{pk}");
        assert_eq!(pk["separation_margin"]["position"], "above");
        // Peak to peak doubles the amplitudes and renames the columns.
        let pp = run(
            "name = \"u\"\ntype = \"unbalance_response\"\nspeeds_rpm = [1000.0, 1100.0]",
            &Context {
                peak_to_peak: true,
                ..Default::default()
            },
        );
        let zp = run(
            "name = \"u\"\ntype = \"unbalance_response\"\nspeeds_rpm = [1000.0, 1100.0]",
            &Context::default(),
        );
        let (pp, zp) = (
            String::from_utf8(pp.files[0].bytes.clone()).unwrap(),
            String::from_utf8(zp.files[0].bytes.clone()).unwrap(),
        );
        assert!(pp.lines().next().unwrap().contains("amp_x_disk_pkpk_m"));
        assert!(pp.lines().next().unwrap().contains("major_right_pkpk_m"));
        let cell = |t: &str, c: usize| -> f64 {
            t.lines()
                .nth(1)
                .unwrap()
                .split(',')
                .nth(c)
                .unwrap()
                .parse()
                .unwrap()
        };
        assert_eq!(cell(&pp, 1), 2.0 * cell(&zp, 1));
        assert_eq!(cell(&pp, 2), cell(&zp, 2));
    }

    #[test]
    fn refused_inputs_name_the_field() {
        let e = |a: &str| {
            let c = config(a).unwrap();
            let model = model(&c);
            c.analyses[0]
                .validate("analyses[0]", model.as_ref())
                .unwrap_err()
                .to_string()
        };
        let base = "name = \"u\"\ntype = \"unbalance_response\"\n";
        assert_eq!(
            e(&format!(
                "{base}speeds_rpm = [0.0, 100.0]\noperating_range_rpm = [1300.0, 900.0]"
            )),
            "analyses[0].operating_range_rpm: reversed range: max 900 < min 1300 rpm"
        );
        assert_eq!(
            e(&format!(
                "{base}speeds_rpm = [0.0, 100.0]\noperating_range_rpm = [0.0, 900.0]"
            )),
            "analyses[0].operating_range_rpm: the minimum operating speed must be > 0 rpm, got 0"
        );
        assert!(e(&format!("{base}speeds_rpm = [0.0, -100.0]"))
            .starts_with("analyses[0].speeds_rpm[1]: must be >= 0, got -100"));
        assert_eq!(
            e(&format!("{base}speeds_rpm = []")),
            "analyses[0].speeds_rpm: is empty"
        );
        let no_unbalance = crate::config::Config::parse(
            &format!(
                "{}\n[[analyses]]\n{base}speeds_rpm = [100.0]",
                MODEL.replace("eccentricity = [1.0e-4, 1.0e-4]", "")
            ),
            "t.toml",
        )
        .unwrap();
        let model = model(&no_unbalance);
        let msg = no_unbalance.analyses[0]
            .validate("analyses[0]", model.as_ref())
            .unwrap_err()
            .to_string();
        assert!(
            msg.starts_with("analyses[0] (unbalance_response): the rotor has no unbalance"),
            "{msg}"
        );
        assert!(!msg.contains('\n'));
    }
}
