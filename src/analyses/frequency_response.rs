//! `type = "frequency_response"`: `A_max / X0` of every output point (the rigid rotor's disk
//! and bearings) versus the frequency of one harmonic excitation, base motion or force (then
//! `X0` is the force amplitude and the ratio a compliance, m/N), at several rotor speeds
//! (paper Figs. 7-9, 11-12); nonzero speeds only for a rotor model.
//!
//! The numerics are [`whirl_core::analysis::sweep::frequency_response`]: one steady-state solve
//! (spec section 4, Eq. 46-47) per speed and frequency, `A_max = max over a cycle of
//! sqrt(x^2 + y^2)` in closed form, divided by the excitation's amplitude X0. The sweep replaces
//! the excitation's own frequency (`frequency_ratio`, `frequency_hz`, ...) by each swept one.
//!
//! Outputs: `<name>.csv` with `speed_rpm, frequency_hz` and per point the ratio named by the
//! input and its unit: `amax_over_x0_<point>` (base translation, dimensionless),
//! `amax_over_theta0_<point>_m_per_rad` (base rotation), `amax_over_f0_<point>_m_per_N`
//! (force);
//! `<name>.svg`/`.png`, one panel per point, one curve per speed, log y axis; the peaks in
//! `summary.json` and the report: each strict local maximum of a grid curve refined by
//! golden-section search on the exact response between its grid neighbours
//! ([`whirl_core::analysis::sweep::refined_peaks`]; `frequency_hz`, `amax`), with the grid's
//! own (`grid_frequency_hz`, `grid_amax`). The CSV stays the grid. Speeds where the linear
//! system is unstable are listed (`unstable`) and warned about.

use super::campbell::{instability_warning, unstable_json};
use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use crate::progress::Progress;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use whirl_core::analysis::sweep::{frequency_response, refined_peaks, Peak};
use whirl_core::error::require_positive;
use whirl_core::{units, Error, Model, Result, Values};

/// A_max / X0 of every output point (the rigid rotor's disk and bearings) versus the frequency of
/// one harmonic excitation, base motion or force (X0 its amplitude: m/N for a force), at several
/// rotor speeds (nonzero ones for a rotor model; paper Figs. 7-9, 11-12). Writes <name>.csv
/// (speed_rpm, frequency_hz, amax_over_x0_<point>..., or amax_over_theta0_<point>_m_per_rad
/// for a base rotation, amax_over_f0_<point>_m_per_N for a force), the response plot (peaks
/// annotated) and the peaks.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FrequencyResponse {
    /// names the output files and the summary entry
    pub name: String,
    /// index into [[excitations]] (0 is the first) of the harmonic excitation to sweep; its own
    /// frequency is replaced by the swept one
    pub excitation: usize,
    /// excitation frequencies, each > 0: a list or a range { start, stop, step } (at most 1e7
    /// points; frequencies x speeds within --max-output-mb)
    #[schemars(extend("x-unit" = "Hz"))]
    pub frequency_hz: Values,
    /// rotor speeds: a list or a range { start, stop, step } (at most 1e7 points)
    #[schemars(extend("x-unit" = "rpm"))]
    pub speeds_rpm: Values,
}

impl FrequencyResponse {
    fn check(&self, field: &str, model: &dyn Model) -> Result<(Vec<f64>, Vec<f64>)> {
        let n = model.excitations().len();
        if self.excitation >= n {
            return Err(Error::invalid(
                format!("{field}.excitation"),
                match n {
                    0 => format!(
                        "index {} is out of range: the config has no [[excitations]]",
                        self.excitation
                    ),
                    _ => format!(
                        "index {} is out of range: the config has {n} [[excitations]] (indices 0..={})",
                        self.excitation,
                        n - 1
                    ),
                },
            ));
        }
        let exc = &model.excitations()[self.excitation];
        match whirl_core::analysis::sweep::harmonic_amplitude(exc.as_ref(), model.speed()) {
            None => {
                return Err(Error::invalid(
                    format!("{field}.excitation"),
                    format!(
                        "excitations[{}] ({}) is not harmonic",
                        self.excitation,
                        exc.describe()
                    ),
                ))
            }
            Some(a) if a == 0.0 => {
                return Err(Error::invalid(
                    format!("{field}.excitation"),
                    format!(
                        "excitations[{}] has amplitude 0: the response cannot be divided by it",
                        self.excitation
                    ),
                ))
            }
            Some(_) => {}
        }
        let fname = format!("{field}.frequency_hz");
        let freqs = self.frequency_hz.values(&fname)?;
        for (i, f) in freqs.iter().enumerate() {
            require_positive(&format!("{fname}[{i}]"), *f)?;
        }
        let sf = format!("{field}.speeds_rpm");
        let speeds = self.speeds_rpm.values(&sf)?;
        for rpm in &speeds {
            whirl_core::require_rotor(model, &sf, units::rpm_to_rad_s(*rpm))?;
        }
        Ok((freqs, speeds))
    }
}

/// What the response is divided by: the excitation's input and the ratio's name and unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// `X0` (base translation, m), `theta0` (base rotation, rad) or `F0` (force, N).
    pub symbol: &'static str,
    /// The ratio's unit: `-`, `m/rad`, `m/N`.
    pub unit: &'static str,
    /// One line: the excitation and its amplitude (`base rotation_y, theta0 = 0.001 rad`).
    pub description: String,
}

impl Input {
    /// The input of `exc` at spin speed `speed`.
    pub fn of(exc: &dyn whirl_core::Excitation, speed: f64) -> Input {
        let force = exc
            .force()
            .and_then(|f| f.harmonic(speed).map(|h| (f.target(), h.amplitude)));
        match (force, exc.harmonic(speed)) {
            (Some((target, a)), _) => Input {
                symbol: "F0",
                unit: "m/N",
                description: format!("force on {target}, F0 = {} N", num(a)),
            },
            (None, Some(h)) if h.dof.index() >= 3 => Input {
                symbol: "theta0",
                unit: "m/rad",
                description: format!("base {}, theta0 = {} rad", h.dof.name(), num(h.amplitude)),
            },
            (None, Some(h)) => Input {
                symbol: "X0",
                unit: "-",
                description: format!("base {}, X0 = {} m", h.dof.name(), num(h.amplitude)),
            },
            (None, None) => Input {
                symbol: "X0",
                unit: "-",
                description: exc.describe(),
            },
        }
    }

    /// The CSV column of point `p`: `amax_over_x0_<p>` (dimensionless),
    /// `amax_over_theta0_<p>_m_per_rad`, `amax_over_f0_<p>_m_per_N`.
    pub fn column(&self, p: &str) -> String {
        match self.symbol {
            "F0" => format!("amax_over_f0_{p}_m_per_N"),
            "theta0" => format!("amax_over_theta0_{p}_m_per_rad"),
            _ => format!("amax_over_x0_{p}"),
        }
    }

    /// The plot's y label: `A_max / X0 (-)`, `A_max / theta0 (m/rad)`, `A_max / F0 (m/N)`.
    pub fn label(&self) -> String {
        format!("A_max / {} ({})", self.symbol, self.unit)
    }
}

whirl_core::register_plugin!(Analysis, "frequency_response", FrequencyResponse);

#[typetag::serde(name = "frequency_response")]
impl super::Analysis for FrequencyResponse {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.check(field, model).map(|_| ())
    }

    /// Per (speed, frequency) cell with p orbit points: the amplitudes (`8 p` bytes) and the
    /// CSV row (`2 + p` numbers); each axis is at most 1e7 points, their product is checked
    /// here (as `frequency_hz`, the axis a sweep usually refines).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let nf = self.frequency_hz.count(&format!("{field}.frequency_hz"))?;
        let ns = self.speeds_rpm.count(&format!("{field}.speeds_rpm"))?;
        let p = whirl_core::reported_points(model).len() as u64;
        budget.check(
            &format!("{field}.frequency_hz"),
            "frequency-speed points",
            nf as f64 * ns as f64,
            8 * p + (2 + p) * whirl_core::budget::CSV_BYTES_PER_NUMBER,
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let (freqs_hz, speeds_rpm) = self.check(&self.name, model)?;
        let freqs: Vec<f64> = freqs_hz.iter().map(|&f| units::hz_to_rad_s(f)).collect();
        // One speed at a time so the progress bar can move; each sweep is parallel inside.
        let mut bar = Progress::new(speeds_rpm.len() as u64, &self.name, ctx.progress);
        let mut amax = Vec::with_capacity(speeds_rpm.len());
        let mut points = Vec::new();
        let mut notes = Vec::new();
        let mut x0 = 1.0;
        // Per speed and point, the peaks refined between their grid neighbours on the exact
        // response (the grid maximum under-reads a lightly damped peak narrower than the step).
        let mut refined: Vec<Vec<Vec<Peak>>> = Vec::with_capacity(speeds_rpm.len());
        let mut unstable = Vec::new();
        for &rpm in &speeds_rpm {
            whirl_core::cancel::check(&self.name)?;
            let r =
                frequency_response(model, self.excitation, &freqs, &[units::rpm_to_rad_s(rpm)])?;
            refined.push(
                (0..r.points.len())
                    .map(|p| refined_peaks(model, self.excitation, &r, 0, p))
                    .collect::<Result<Vec<_>>>()?,
            );
            unstable.extend(r.unstable.iter().copied());
            for n in &r.notes {
                if !notes.contains(n) {
                    notes.push(n.clone());
                }
            }
            points = r.points;
            x0 = r.amplitude;
            amax.extend(r.amax);
            bar.inc(1);
        }
        bar.finish();
        let exc = &model.excitations()[self.excitation];
        let input = Input::of(exc.as_ref(), model.speed());

        let mut out = AnalysisOutput {
            notes,
            ..Default::default()
        };
        let mut header = vec!["speed_rpm".to_string(), "frequency_hz".to_string()];
        header.extend(points.iter().map(|p| input.column(p)));
        let mut csv = Csv::new(&header);
        let mut row = Vec::with_capacity(header.len());
        for (s, rpm) in speeds_rpm.iter().enumerate() {
            for (j, f) in freqs_hz.iter().enumerate() {
                row.clear();
                row.push(*rpm);
                row.push(*f);
                row.extend(amax[s].iter().map(|curve| curve[j]));
                csv.numbers(&row);
            }
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());

        // Peaks per speed and point: refined (frequency_hz, amax) and the grid's.
        let mut peak_list = Vec::new();
        for (s, rpm) in speeds_rpm.iter().enumerate() {
            let mut per_point = serde_json::Map::new();
            for (p, name) in points.iter().enumerate() {
                let pk: Vec<Value> = refined[s][p]
                    .iter()
                    .map(|k| {
                        json!({
                            "frequency_hz": units::rad_s_to_hz(k.frequency),
                            "amax": k.amplitude,
                            "amax_m": k.amplitude * x0,
                            "grid_frequency_hz": units::rad_s_to_hz(k.grid_frequency),
                            "grid_amax": k.grid_amplitude,
                        })
                    })
                    .collect();
                per_point.insert(name.clone(), Value::Array(pk));
            }
            peak_list.push(json!({ "speed_rpm": rpm, "points": per_point }));
        }
        out.summary
            .insert("unstable".into(), json!(unstable_json(&unstable)));
        if let Some(w) = instability_warning(&unstable, speeds_rpm.len()) {
            out.warnings.push(format!(
                "{w}: the steady-state response there is not what the system does (any disturbance grows; the amplitudes are the particular solution only)"
            ));
        }
        out.summary
            .insert("excitation".into(), json!(self.excitation));
        out.summary
            .insert("excitation_description".into(), json!(exc.describe()));
        out.summary.insert("amplitude".into(), json!(x0));
        out.summary.insert(
            "amplitude_unit".into(),
            json!(match input.symbol {
                "F0" => "N",
                "theta0" => "rad",
                _ => "m",
            }),
        );
        out.summary.insert(
            "ratio".into(),
            json!({ "name": format!("A_max / {}", input.symbol), "unit": input.unit }),
        );
        out.summary.insert("points".into(), json!(points));
        out.summary.insert("speeds_rpm".into(), json!(speeds_rpm));
        out.summary.insert(
            "frequency_hz".into(),
            json!({
                "first": freqs_hz.first(),
                "last": freqs_hz.last(),
                "count": freqs_hz.len()
            }),
        );
        out.summary.insert("peaks".into(), Value::Array(peak_list));

        out.report.push(format!(
            "{} speeds x {} frequencies ({} to {} Hz), points: {}",
            speeds_rpm.len(),
            freqs_hz.len(),
            num(freqs_hz[0]),
            num(*freqs_hz.last().unwrap_or(&0.0)),
            points.join(", ")
        ));
        if let Some(disk) = points.first() {
            for (s, rpm) in speeds_rpm.iter().enumerate() {
                let pk: Vec<String> = refined[s][0]
                    .iter()
                    .map(|k| {
                        format!(
                            "{:.4} Hz ({:.4e})",
                            units::rad_s_to_hz(k.frequency),
                            k.amplitude
                        )
                    })
                    .collect();
                out.report.push(format!(
                    "{} rpm: {disk} peaks (refined; A_max / {}) at {}",
                    num(*rpm),
                    input.symbol,
                    if pk.is_empty() {
                        "(none)".to_string()
                    } else {
                        pk.join(", ")
                    }
                ));
            }
        }
        if ctx.plots {
            let fig = figure(
                &self.name,
                &input,
                &freqs_hz,
                &speeds_rpm,
                &points,
                &amax,
                &refined,
            );
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}

/// One panel per point (disk, then bearings), one curve per speed (a colour and a marker
/// each, so a curve under another still shows), log y axis, each refined peak marked and
/// annotated with its frequency.
pub fn figure(
    name: &str,
    input: &Input,
    freqs_hz: &[f64],
    speeds_rpm: &[f64],
    points: &[String],
    amax: &[Vec<Vec<f64>>],
    peaks: &[Vec<Vec<Peak>>],
) -> Figure {
    let panels = points
        .iter()
        .enumerate()
        .map(|(p, point)| {
            let title = format!("point \"{point}\"");
            let mut panel = Panel::new(title, "excitation frequency (Hz)", input.label());
            panel.log_y = true;
            panel.legend = Legend::Outside;
            let span = (freqs_hz[0], *freqs_hz.last().unwrap_or(&freqs_hz[0]));
            panel.x_range = Some(span);
            let mut labels: Vec<(f64, f64, usize)> = Vec::new();
            for (s, rpm) in speeds_rpm.iter().enumerate() {
                let pts: Vec<(f64, f64)> = freqs_hz
                    .iter()
                    .zip(&amax[s][p])
                    .map(|(f, a)| (*f, *a))
                    .collect();
                panel.series.push(
                    Series::line(Some(format!("{} rpm", num(*rpm))), pts, plot::color(s))
                        .width(2)
                        .dash_index(s),
                );
                let pk: Vec<(f64, f64)> = peaks
                    .get(s)
                    .and_then(|v| v.get(p))
                    .map(|v| {
                        v.iter()
                            .map(|k| (units::rad_s_to_hz(k.frequency), k.amplitude))
                            .collect()
                    })
                    .unwrap_or_default();
                labels.extend(pk.iter().map(|&(f, a)| (f, a, s)));
                if !pk.is_empty() {
                    panel.series.push(Series::scatter(
                        (s == 0).then(|| "peak".to_string()),
                        pk,
                        plot::color(s),
                        Marker::Triangle,
                    ));
                }
            }
            // Every peak is marked; the frequency is written next to the larger ones first,
            // above the peak, or below it when a label near it (within 6% of the span in
            // frequency and a factor 4 in amplitude) is above; left out when both are taken.
            labels.sort_by(|a, b| b.1.total_cmp(&a.1));
            let near = 0.06 * (span.1 - span.0).abs();
            let mut written: Vec<(f64, f64, bool)> = Vec::new();
            for (f, a, s) in labels {
                let taken = |below: bool| {
                    written.iter().any(|w| {
                        w.2 == below && (w.0 - f).abs() < near && (w.1 / a).max(a / w.1) < 4.0
                    })
                };
                let below = match (taken(false), taken(true)) {
                    (false, _) => false,
                    (true, false) => true,
                    (true, true) => continue,
                };
                written.push((f, a, below));
                let label = plot::Annotation::new((f, a), format!("{f:.2} Hz"), plot::color(s));
                panel
                    .annotations
                    .push(if below { label.below() } else { label });
            }
            panel
        })
        .collect();
    Figure::column(
        Some(format!(
            "Frequency response \"{name}\" ({})",
            input.description
        )),
        panels,
        (1200, 420),
    )
}
