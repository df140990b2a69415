//! `type = "run_up"`: the rotor run up or coasted down through a speed profile Omega(t) in the
//! time domain, with order tracking (the 1x vector against speed, overlaid on the steady
//! unbalance response) and a waterfall of short-time spectra (docs/run-up.md).
//!
//! The numerics are [`whirl_core::run_up`] (the `SpeedVarying` wrapper: G follows Omega(t),
//! the unbalance load has its tangential part m e Omega', the spin angle is the integral of
//! Omega), [`whirl_core::speed_profile`] and [`whirl_core::signal::order_tracking`].
//!
//! Outputs: `<name>.csv` (`t_s`, `speed_rpm`, then per reported point P `x_P_m`, `y_P_m`; a
//! point that is a DOF moving along x only has no y column); `<name>_order.csv` (per
//! order-tracking window: `speed_rpm`, `t_s`, per point `amp_x_P_m, phase_x_P_deg` (and y), then
//! the steady unbalance response at the same speed, `steady_amp_x_P_m, steady_phase_x_P_deg`
//! (and y)); `<name>_waterfall.csv` (long format: `speed_rpm`, `t_s`, `frequency_hz`, per point
//! `amp_x_P_m` (and y), frequencies up to 4 times the top spin frequency); the plots
//! `<name>_order` (Bode plot per point: tracked amplitude and phase against speed, the steady
//! response dashed) and `<name>_waterfall` (cascade of the first point's x spectra, each drawn
//! at its mean speed, the 1x and 2x lines dashed).

use super::{AnalysisOutput, Context};
use crate::output::Csv;
use crate::plot::{self, Figure, Legend, Panel, Series};
use serde_json::json;
use whirl_core::analysis::unbalance::{Phasor, UnbalanceSolver};
use whirl_core::run_up::{run_up, RunUpParams, SpeedVarying};
use whirl_core::signal::order_tracking::{order_track, waterfall, OrderPoint};
use whirl_core::{reported_points, units, Error, Model, OutputPoint, Result};

/// A run-up or coast-down through a speed profile (linear ramp, table, motor torque) in the time
/// domain: the gyroscopic matrix follows the speed, the unbalance load has its tangential part m
/// e Omega', the spin angle is the integral of Omega. Writes <name>.csv (t_s, speed_rpm, x_<P>_m,
/// y_<P>_m per point), <name>_order.csv (1x amplitude and phase lag against speed by order
/// tracking, with the steady unbalance response at the same speeds), <name>_waterfall.csv
/// (short-time spectra against speed, long format) and the order-tracking and waterfall plots.
#[derive(Clone, Debug, schemars::JsonSchema)]
#[schemars(deny_unknown_fields, transform = super::named_order::<RunUpParams>)]
pub struct RunUp {
    /// names the output files and the summary entry
    pub name: String,
    #[schemars(flatten)]
    pub params: RunUpParams,
}

super::named_params_serde!(RunUp, RunUpParams);

/// At most this many points per line in the history-derived plots.
const MAX_PLOT_POINTS: usize = 6000;

/// A point's directions with their rows: x always, y when its row is not zero.
fn directions(p: &OutputPoint) -> Vec<(&'static str, &[f64])> {
    let mut v = vec![("x", p.x_row.as_slice())];
    if p.y_row.iter().any(|c| *c != 0.0) {
        v.push(("y", p.y_row.as_slice()));
    }
    v
}

#[typetag::serde(name = "run_up")]
impl super::Analysis for RunUp {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(
            &self.name,
            &["", "_order", "_waterfall"],
            &["_order", "_waterfall"],
            ctx,
        )
    }

    /// The fields ([`RunUpParams::validate`]) and the model: a rotor with unbalance and no
    /// excitations ([`SpeedVarying::new`]).
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        let schedule = self.params.validate(field)?;
        SpeedVarying::new(model, schedule, self.params.t_end, field).map(|_| ())
    }

    /// Per output sample: the state and the history row ([`RunUpParams::check_budget`]), twice
    /// (the waterfall's rows are about as many as the samples).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let doubled = whirl_core::Budget {
            max_bytes: budget.max_bytes / 2,
        };
        self.params.check_budget(field, model, &doubled)
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let p = &self.params;
        let rec = run_up(model, p).map_err(|e| match e {
            Error::Invalid { field, message } => Error::Invalid {
                field: format!("{}.{field}", self.name),
                message,
            },
            other => other,
        })?;
        let points = reported_points(model);
        let mut out = AnalysisOutput {
            notes: rec.notes.clone(),
            ..Default::default()
        };
        let speed_rpm: Vec<f64> = rec.speed.iter().map(|w| units::rad_s_to_rpm(*w)).collect();

        // History.
        let mut header = vec!["t_s".to_string(), "speed_rpm".to_string()];
        let mut series = Vec::new();
        for pt in &points {
            for (d, row) in directions(pt) {
                header.push(format!("{d}_{}_m", pt.name));
                series.push((pt.name.clone(), d, rec.series(row)));
            }
        }
        let mut csv = Csv::new(&header);
        let mut row = Vec::with_capacity(header.len());
        for k in 0..rec.t.len() {
            row.clear();
            row.push(rec.t[k]);
            row.push(speed_rpm[k]);
            row.extend(series.iter().map(|s| s.2[k]));
            csv.numbers(&row);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());

        // Order tracking, with the steady unbalance response at the windows' speeds.
        let revs = f64::from(p.revolutions);
        let tracks: Vec<Vec<OrderPoint>> = series
            .iter()
            .map(|s| order_track(&rec.t, &rec.angle, &rec.speed, &s.2, 1.0, revs))
            .collect();
        let windows = tracks.first().map_or(0, |t| t.len());
        let steady_solver = UnbalanceSolver::new(model)?;
        out.notes.extend(steady_solver.notes().iter().cloned());
        let steady: Vec<Vec<Phasor>> = {
            let mut per_series = vec![Vec::with_capacity(windows); series.len()];
            let idx: Vec<(usize, &str)> = series
                .iter()
                .map(|s| (points.iter().position(|q| q.name == s.0).unwrap_or(0), s.1))
                .collect();
            for k in 0..windows {
                let resp = steady_solver.response(tracks[0][k].speed)?;
                for (j, (pi, d)) in idx.iter().enumerate() {
                    per_series[j].push(if *d == "x" { resp[*pi].x } else { resp[*pi].y });
                }
            }
            per_series
        };
        let mut header = vec!["speed_rpm".to_string(), "t_s".to_string()];
        for s in &series {
            header.push(format!("amp_{}_{}_m", s.1, s.0));
            header.push(format!("phase_{}_{}_deg", s.1, s.0));
        }
        for s in &series {
            header.push(format!("steady_amp_{}_{}_m", s.1, s.0));
            header.push(format!("steady_phase_{}_{}_deg", s.1, s.0));
        }
        let mut csv = Csv::new(&header);
        for k in 0..windows {
            row.clear();
            row.push(units::rad_s_to_rpm(tracks[0][k].speed));
            row.push(tracks[0][k].t);
            for t in &tracks {
                row.push(t[k].amplitude);
                row.push(t[k].phase_deg);
            }
            for s in &steady {
                row.push(s[k].amplitude);
                row.push(s[k].phase_deg);
            }
            csv.numbers(&row);
        }
        out.file(format!("{}_order.csv", self.name), csv.into_bytes());

        // Waterfall, up to 4x the top spin frequency.
        let top_hz = units::rad_s_to_hz(rec.reference_speed);
        let f_max = 4.0 * top_hz;
        let falls: Vec<_> = series
            .iter()
            .map(|s| waterfall(&rec.speed, &s.2, p.output_step, p.waterfall_spectra))
            .collect();
        let mut header = vec![
            "speed_rpm".to_string(),
            "t_s".to_string(),
            "frequency_hz".to_string(),
        ];
        header.extend(series.iter().map(|s| format!("amp_{}_{}_m", s.1, s.0)));
        let mut csv = Csv::new(&header);
        if let Some(first) = falls.first() {
            for (i, slice) in first.iter().enumerate() {
                for (b, f) in slice.spectrum.frequency_hz.iter().enumerate() {
                    if *f > f_max {
                        break;
                    }
                    row.clear();
                    row.extend([units::rad_s_to_rpm(slice.speed), slice.t, *f]);
                    row.extend(falls.iter().map(|w| w[i].spectrum.amplitude[b]));
                    csv.numbers(&row);
                }
            }
        }
        out.file(format!("{}_waterfall.csv", self.name), csv.into_bytes());

        // Summary: per series the tracked and the steady 1x peaks.
        let mut peaks = serde_json::Map::new();
        for (j, s) in series.iter().enumerate() {
            let argmax = |v: &mut dyn Iterator<Item = f64>| {
                v.enumerate()
                    .fold((0, 0.0), |b, (k, a)| if a > b.1 { (k, a) } else { b })
            };
            if windows == 0 {
                continue;
            }
            let (kt, at) = argmax(&mut tracks[j].iter().map(|q| q.amplitude));
            let (ks, as_) = argmax(&mut steady[j].iter().map(|q| q.amplitude));
            let mut e = json!({
                "tracked_peak_m": at,
                "tracked_peak_speed_rpm": units::rad_s_to_rpm(tracks[j][kt].speed),
                "steady_peak_m": as_,
                "steady_peak_speed_rpm": units::rad_s_to_rpm(tracks[0][ks].speed),
            });
            if as_ > 0.0 {
                e["tracked_over_steady_peak"] = json!(at / as_);
            }
            peaks.insert(format!("{}_{}", s.1, s.0), e);
        }
        out.set(
            "reference_speed_rpm",
            &units::rad_s_to_rpm(rec.reference_speed),
        )?;
        out.set("samples", &rec.t.len())?;
        out.set("order_tracking_windows", &windows)?;
        out.set("order_tracking_revolutions", &p.revolutions)?;
        out.set("peaks_1x", &serde_json::Value::Object(peaks.clone()))?;
        out.set("solver", &rec.stats)?;
        out.set(
            "phase_convention",
            super::unbalance_response::PHASE_CONVENTION,
        )?;
        out.report.push(format!(
            "{} samples over {} s, {} to {} rpm; {} order-tracking windows of {} revolutions",
            rec.t.len(),
            p.t_end,
            crate::output::num(speed_rpm.first().copied().unwrap_or(0.0)),
            crate::output::num(speed_rpm.last().copied().unwrap_or(0.0)),
            windows,
            p.revolutions
        ));
        for (k, v) in &peaks {
            if let (Some(a), Some(n), Some(s), Some(ns)) = (
                v["tracked_peak_m"].as_f64(),
                v["tracked_peak_speed_rpm"].as_f64(),
                v["steady_peak_m"].as_f64(),
                v["steady_peak_speed_rpm"].as_f64(),
            ) {
                out.report.push(format!(
                    "{k}: 1x peak {a:.4e} m at {n:.1} rpm (steady {s:.4e} m at {ns:.1} rpm)"
                ));
            }
        }

        if ctx.plots {
            out.plot(
                &format!("{}_order", self.name),
                &order_figure(&self.name, &points, &series, &tracks, &steady),
            )?;
            if let (Some(fall), Some(s)) = (falls.first(), series.first()) {
                out.plot(
                    &format!("{}_waterfall", self.name),
                    &waterfall_figure(&self.name, &format!("{} {}", s.0, s.1), fall, f_max),
                )?;
            }
        }
        Ok(out)
    }
}

/// Every k-th element so that at most `MAX_PLOT_POINTS` remain.
fn decimate<T: Copy>(v: &[T]) -> Vec<T> {
    let step = v.len().div_ceil(MAX_PLOT_POINTS).max(1);
    v.iter().step_by(step).copied().collect()
}

fn order_figure(
    name: &str,
    points: &[OutputPoint],
    series: &[(String, &str, Vec<f64>)],
    tracks: &[Vec<OrderPoint>],
    steady: &[Vec<Phasor>],
) -> Figure {
    let mut panels = Vec::new();
    for pt in points {
        let mut amp = Panel::new(
            format!("\"{}\": 1x amplitude", pt.name),
            "speed (rpm)",
            "amplitude (m)",
        );
        let mut phase = Panel::new(
            format!("\"{}\": 1x phase lag", pt.name),
            "speed (rpm)",
            "phase lag (deg)",
        );
        phase.y_range = Some((0.0, 360.0));
        amp.legend = Legend::UpperLeft;
        phase.legend = Legend::UpperLeft;
        for (j, s) in series.iter().enumerate().filter(|(_, s)| s.0 == pt.name) {
            let color = plot::color(if s.1 == "x" { 0 } else { 1 });
            let rpm = |k: usize| units::rad_s_to_rpm(tracks[j][k].speed);
            let n = tracks[j].len();
            let tr: Vec<(f64, f64)> = (0..n).map(|k| (rpm(k), tracks[j][k].amplitude)).collect();
            let st: Vec<(f64, f64)> = (0..n).map(|k| (rpm(k), steady[j][k].amplitude)).collect();
            let tp: Vec<(f64, f64)> = (0..n).map(|k| (rpm(k), tracks[j][k].phase_deg)).collect();
            let sp: Vec<(f64, f64)> = (0..n).map(|k| (rpm(k), steady[j][k].phase_deg)).collect();
            amp.series.push(Series::line(
                Some(format!("{} run-up", s.1)),
                decimate(&tr),
                color,
            ));
            amp.series.push(
                Series::line(Some(format!("{} steady", s.1)), decimate(&st), color)
                    .dashed()
                    .width(1),
            );
            phase.series.push(Series::scatter(
                Some(format!("{} run-up", s.1)),
                decimate(&tp),
                color,
                plot::Marker::Circle,
            ));
            phase.series.push(
                Series::line(Some(format!("{} steady", s.1)), decimate(&sp), color)
                    .dashed()
                    .width(1),
            );
        }
        panels.push(amp);
        panels.push(phase);
    }
    Figure {
        title: Some(format!(
            "Run-up \"{name}\": order tracking at 1x (d = A cos(phi(t) - lag)) and the steady unbalance response"
        )),
        rows: points.len().max(1),
        cols: 2,
        panel_size: (700, 360),
        panels,
    }
}

fn waterfall_figure(
    name: &str,
    channel: &str,
    fall: &[whirl_core::signal::order_tracking::WaterfallSlice],
    f_max: f64,
) -> Figure {
    let mut panel = Panel::new(
        format!("\"{name}\": waterfall of {channel} (each spectrum drawn at its mean speed)"),
        "frequency (Hz)",
        "speed (rpm); spectrum amplitude offset",
    );
    panel.legend = Legend::UpperLeft;
    let speeds: Vec<f64> = fall.iter().map(|s| units::rad_s_to_rpm(s.speed)).collect();
    let (lo, hi) = speeds
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(*s), b.max(*s))
        });
    let amax = fall
        .iter()
        .flat_map(|s| s.spectrum.amplitude.iter().copied())
        .fold(0.0, f64::max);
    let spacing = if fall.len() > 1 {
        (hi - lo).abs() / (fall.len() - 1) as f64
    } else {
        1.0
    };
    let scale = if amax > 0.0 {
        6.0 * spacing.max(1e-9) / amax
    } else {
        0.0
    };
    // Back to front, so nearer (higher) slices are drawn last.
    for (i, s) in fall.iter().enumerate() {
        let pts: Vec<(f64, f64)> = s
            .spectrum
            .frequency_hz
            .iter()
            .zip(&s.spectrum.amplitude)
            .take_while(|(f, _)| **f <= f_max)
            .map(|(f, a)| (*f, speeds[i] + scale * a))
            .collect();
        panel
            .series
            .push(Series::line(None, pts, plot::color(0)).width(1));
    }
    for (k, label) in [(1.0, "1x"), (2.0, "2x")] {
        let line: Vec<(f64, f64)> = [lo, hi].iter().map(|r| (k * r / 60.0, *r)).collect();
        panel.series.push(
            Series::line(Some(label.to_string()), line, plot::color(1))
                .dashed()
                .width(1),
        );
    }
    // The CSV goes to 4x the top spin frequency; the plot to 2.5x, where a run-up's orders are.
    panel.x_range = Some((0.0, 0.625 * f_max));
    Figure::single(panel, (900, 700))
}

whirl_core::register_plugin!(Analysis, "run_up", RunUp);
