//! The comparison: rapier at a series of time steps against a [`Reference`] over one window,
//! first-order (Richardson) extrapolation to dt -> 0, observed convergence order, CSV rows and a
//! summary.
//!
//! Quantities, per signal (`disk.x`, `disk.y`, then `<bearing>.x`, `<bearing>.y`):
//! - `half-range`: (max - min) / 2 over the window (an orbit amplitude);
//! - at each known tone (the model's harmonic-load frequencies and `extra_harmonics` x Omega)
//!   whose ODE amplitude is at least `tone_threshold` of the signal's largest: the peak
//!   frequency and amplitude of a Hann-windowed DFT (zero mean), searched within one bin and a
//!   quarter of the way to the nearest other tone (so give a window of at least four bins
//!   between tones: 8 revolutions for tones at Omega/2 and Omega);
//! - `rms`: ode = RMS of the ODE signal, rapier = RMS of rapier's, relative difference =
//!   RMS(rapier - ode) / RMS(ode): it sees phase as well as amplitude.
//!
//! Extrapolation from the two finest steps h1 > h2: `A0 = (h1 A(h2) - h2 A(h1)) / (h1 - h2)`
//! (first order; `2 A(h/2) - A(h)` for a halving). For the RMS difference the histories
//! themselves are extrapolated on the coarser grid (when the steps nest). The observed order
//! from the three finest: `p = ln(|A(h0) - A(h1)| / |A(h1) - A(h2)|) / ln(h0 / h1)`, the median
//! over the amplitude quantities whose change is resolved.

use super::build::{rebuild_check, RotorSpec, ANALYSIS};
use super::reference::{History, Reference, SteadyStateReference};
use super::run::run;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use whirl_core::{units, Error, Excitation, Model, ModelConfig, Result};
use whirl_models::rigid_rotor::NDOF;

/// The comparison window, from t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// Shaft revolutions at the configured speed.
    Revolutions(f64),
    /// Seconds.
    Seconds(f64),
}

/// Settings of the cross-check (`[[analyses]] type = "rapier_crosscheck"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CrosscheckParams {
    /// rapier time steps, coarse to fine, at least two (three for the observed order); the steps
    /// over the window must fit in --max-output-mb
    #[schemars(extend("x-unit" = "s"))]
    pub dts: Vec<f64>,
    /// the compared window from t = 0: { revolutions = .. } or { seconds = .. }
    pub window: Window,
    /// tones compared besides the harmonic loads, as multiples of the spin (e.g. [3.0] for cubic
    /// bearings)
    pub extra_harmonics: Vec<f64>,
    /// a tone is compared when its ODE amplitude is at least this fraction of the signal's largest
    pub tone_threshold: f64,
}

impl Default for CrosscheckParams {
    fn default() -> Self {
        CrosscheckParams {
            dts: vec![5e-5, 2.5e-5, 1.25e-5],
            window: Window::Revolutions(8.0),
            extra_harmonics: Vec::new(),
            tone_threshold: 0.02,
        }
    }
}

impl CrosscheckParams {
    /// The window in seconds at rotor speed `speed` (rad/s; `None` for a window in
    /// revolutions of a rotor that does not spin).
    pub fn window_seconds(&self, speed: f64) -> Option<f64> {
        match self.window {
            Window::Seconds(s) => Some(s),
            Window::Revolutions(r) => (speed != 0.0).then(|| r * 2.0 * PI / speed.abs()),
        }
    }

    /// Refuses a cross-check whose rapier runs do not fit in `budget`, before any runs (errors
    /// name `<field>.window` when the window is too long even at the default coarsest step
    /// 5e-5 s, else the `dts[i]` at which the total passes the limit). Per step of `nb` bearings: rapier's history (time,
    /// q, deflections: `48 + 24 nb` bytes), the ODE reference's samples and history
    /// (`200 + 24 nb`) and the two compared signal sets kept for the extrapolation
    /// (`32 (1 + nb)`).
    pub fn check_budget(
        &self,
        field: &str,
        speed: f64,
        bearings: usize,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let Some(window) = self.window_seconds(speed) else {
            return Ok(());
        };
        let nb = bearings as u64;
        let per_step = 48 + 24 * nb + 200 + 24 * nb + 32 * (1 + nb);
        let what = "rapier steps";
        let coarse = CrosscheckParams::default().dts[0];
        budget.check(
            &format!("{field}.window"),
            what,
            (window / coarse).round() + 1.0,
            per_step,
        )?;
        let mut total = 0.0;
        for (i, dt) in self.dts.iter().enumerate() {
            total += (window / dt).round() + 1.0;
            budget.check(&format!("{field}.dts[{i}]"), what, total, per_step)?;
        }
        Ok(())
    }
}

/// The kind of a compared quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// m; counts towards `max_relative_error`.
    Amplitude,
    /// rad/s (reported in Hz in the table).
    Frequency,
    /// RMS of the time histories (see the module doc for the relative difference).
    Rms,
}

/// One row: one time step (0 for the extrapolation) and one quantity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrosscheckRow {
    /// s; 0 for the value extrapolated to dt -> 0.
    pub dt: f64,
    pub quantity: String,
    pub kind: Quantity,
    pub ode: f64,
    pub rapier: f64,
    pub relative_difference: f64,
}

/// The summary a CLI writes to `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrosscheckSummary {
    pub reference: String,
    pub dts: Vec<f64>,
    pub window_seconds: f64,
    /// Max relative difference over the amplitudes, per dt.
    pub max_relative_error_per_dt: Vec<f64>,
    /// The same, rapier extrapolated to dt -> 0.
    pub max_relative_error: f64,
    pub worst_quantity: String,
    /// Median observed convergence order of the amplitudes (NaN with fewer than three dts;
    /// `null` in `summary.json`).
    #[serde(serialize_with = "nan_as_null")]
    pub observed_order: f64,
    /// Median convergence order of the RMS history difference (the same).
    #[serde(serialize_with = "nan_as_null")]
    pub rms_order: f64,
    /// Max relative RMS history difference, per dt and extrapolated (last).
    pub rms_relative_difference: Vec<f64>,
    pub notes: Vec<String>,
}

/// A figure that is NaN when it is not available, serialized as `None` (`null`): said
/// explicitly, so that a NaN from a bug is still refused by the CLI's check of summary values.
fn nan_as_null<S: serde::Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if v.is_nan() {
        s.serialize_none()
    } else {
        s.serialize_some(v)
    }
}

/// The full result: every row and the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrosscheckReport {
    pub rows: Vec<CrosscheckRow>,
    pub summary: CrosscheckSummary,
    /// The compared signals at the finest dt (for plots; not serialized).
    #[serde(skip)]
    pub signals: Signals,
}

/// The compared signals of one run, sampled at `times` (s): `names[i]` (`disk.x`, ...) has
/// `ode[i]` and `rapier[i]` (m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signals {
    pub names: Vec<String>,
    pub times: Vec<f64>,
    pub ode: Vec<Vec<f64>>,
    pub rapier: Vec<Vec<f64>>,
}

impl CrosscheckReport {
    /// `dt_s,quantity,kind,ode_m,rapier_m,ode_hz,rapier_hz,relative_difference`, one line per
    /// row (amplitudes and RMS values in the `_m` pair, tone frequencies in the `_hz` pair).
    pub fn to_csv(&self) -> String {
        // One unit per column: amplitudes and RMS values (lateral displacements) in m, tone
        // frequencies in Hz; the other pair of a row is empty.
        let mut s = String::from(
            "dt_s,quantity,kind,ode_m,rapier_m,ode_hz,rapier_hz,relative_difference\n",
        );
        for r in &self.rows {
            let (kind, m, hz) = match r.kind {
                Quantity::Amplitude => (
                    "amplitude",
                    format!("{:e},{:e}", r.ode, r.rapier),
                    ",".to_string(),
                ),
                Quantity::Frequency => (
                    "frequency",
                    ",".to_string(),
                    format!(
                        "{:e},{:e}",
                        units::rad_s_to_hz(r.ode),
                        units::rad_s_to_hz(r.rapier)
                    ),
                ),
                Quantity::Rms => (
                    "rms",
                    format!("{:e},{:e}", r.ode, r.rapier),
                    ",".to_string(),
                ),
            };
            s.push_str(&format!(
                "{:e},{},{kind},{m},{hz},{:e}\n",
                r.dt, r.quantity, r.relative_difference
            ));
        }
        s
    }

    /// The rows at one dt (0 for the extrapolation).
    pub fn rows_at(&self, dt: f64) -> impl Iterator<Item = &CrosscheckRow> {
        self.rows.iter().filter(move |r| r.dt == dt)
    }

    /// A table a person reads: the convergence per dt, then the extrapolated quantities.
    pub fn table(&self) -> String {
        let s = &self.summary;
        let mut t = format!(
            "rapier cross-check over {:.4} s against {}\n",
            s.window_seconds, s.reference
        );
        t.push_str("      dt [s]   max rel. error (amplitudes)   max rel. RMS difference\n");
        for (i, dt) in s.dts.iter().enumerate() {
            t.push_str(&format!(
                "  {:>10.3e}   {:>27.3e}   {:>23.3e}\n",
                dt, s.max_relative_error_per_dt[i], s.rms_relative_difference[i]
            ));
        }
        t.push_str(&format!(
            "  {:>10}   {:>27.3e}   {:>23.3e}\n",
            "-> 0",
            s.max_relative_error,
            s.rms_relative_difference
                .last()
                .copied()
                .unwrap_or(f64::NAN)
        ));
        t.push_str(&format!(
            "observed order {:.3} (amplitudes), {:.3} (RMS difference); worst: {}\n",
            s.observed_order, s.rms_order, s.worst_quantity
        ));
        t.push_str("extrapolated to dt -> 0:\n");
        t.push_str(&format!(
            "  {:<40} {:>14} {:>14} {:>10}\n",
            "quantity", "ODE", "rapier", "rel. diff"
        ));
        for r in self.rows_at(0.0) {
            let (o, p) = match r.kind {
                Quantity::Frequency => (units::rad_s_to_hz(r.ode), units::rad_s_to_hz(r.rapier)),
                _ => (r.ode, r.rapier),
            };
            let unit = match r.kind {
                Quantity::Frequency => " [Hz]",
                _ => " [m]",
            };
            t.push_str(&format!(
                "  {:<40} {:>14.7e} {:>14.7e} {:>10.2e}\n",
                format!("{}{unit}", r.quantity),
                o,
                p,
                r.relative_difference
            ));
        }
        for n in &s.notes {
            t.push_str(&format!("note: {n}\n"));
        }
        t
    }
}

/// Hann-windowed DFT amplitude of `x` (mean removed) at `omega` (rad/s): a tone
/// `A sin(omega t + p)` exactly at `omega` gives A.
pub fn hann_amplitude(times: &[f64], x: &[f64], omega: f64) -> f64 {
    let n = x.len();
    if n < 2 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let (mut re, mut im, mut wsum) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let w = 0.5 * (1.0 - (2.0 * PI * k as f64 / (n - 1) as f64).cos());
        let (s, c) = (omega * times[k]).sin_cos();
        re += w * (x[k] - mean) * c;
        im += w * (x[k] - mean) * s;
        wsum += w;
    }
    2.0 * (re * re + im * im).sqrt() / wsum
}

/// The DFT peak within `half_width` (rad/s) of `omega`: (frequency, amplitude), grid search
/// then a parabola.
fn peak_near(times: &[f64], x: &[f64], omega: f64, half_width: f64) -> (f64, f64) {
    const N: usize = 21;
    let grid: Vec<f64> = (0..N)
        .map(|i| omega - half_width + 2.0 * half_width * i as f64 / (N - 1) as f64)
        .collect();
    let amps: Vec<f64> = grid.iter().map(|&w| hann_amplitude(times, x, w)).collect();
    let i = (0..N)
        .max_by(|&a, &b| amps[a].total_cmp(&amps[b]))
        .unwrap_or(N / 2);
    if i == 0 || i == N - 1 {
        return (grid[i], amps[i]);
    }
    let (a, b, c) = (amps[i - 1], amps[i], amps[i + 1]);
    let den = a - 2.0 * b + c;
    let off = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    let w = grid[i] + off * (grid[1] - grid[0]);
    (w, hann_amplitude(times, x, w))
}

fn rel(ode: f64, rapier: f64) -> f64 {
    if ode == 0.0 {
        if rapier == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        ((rapier - ode) / ode).abs()
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn half_range(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    0.5 * (hi - lo)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The compared signals of a history: disk x, y, then each bearing's x, y.
fn signals(h: &History) -> Vec<Vec<f64>> {
    let mut s = vec![
        h.q.iter().map(|q| q[0]).collect::<Vec<_>>(),
        h.q.iter().map(|q| q[1]).collect(),
    ];
    for d in &h.deflections {
        s.push(d.iter().map(|v| v[0]).collect());
        s.push(d.iter().map(|v| v[1]).collect());
    }
    s
}

/// One dt's measured quantities, in a fixed order: (name, kind, ode, rapier, rel).
struct Measured {
    rows: Vec<(String, Quantity, f64, f64, f64)>,
    ode_signals: Vec<Vec<f64>>,
    rapier_signals: Vec<Vec<f64>>,
    spin_rate: f64,
}

/// Runs the cross-check of `spec` (rapier) against `reference` (the ODE `model`).
pub fn crosscheck(
    spec: &RotorSpec,
    model: &dyn Model,
    reference: &dyn Reference,
    params: &CrosscheckParams,
) -> Result<CrosscheckReport> {
    rebuild_check(model)?;
    if spec.has_base_yaw() {
        return Err(Error::not_applicable(
            ANALYSIS,
            "base yaw (rotation_z): the ODE model drops its tilt and spin couplings (spec section \
             3), so rapier and the model are not expected to agree",
        ));
    }
    if params.dts.len() < 2 {
        return Err(Error::invalid(
            "rapier_crosscheck.dts",
            "give at least two time steps (three for the observed order)",
        ));
    }
    for (i, dt) in params.dts.iter().enumerate() {
        whirl_core::error::require_positive(&format!("rapier_crosscheck.dts[{i}]"), *dt)?;
        if i > 0 && *dt >= params.dts[i - 1] {
            return Err(Error::invalid(
                format!("rapier_crosscheck.dts[{i}]"),
                "time steps must decrease (coarse to fine)",
            ));
        }
    }
    whirl_core::error::require_non_negative(
        "rapier_crosscheck.tone_threshold",
        params.tone_threshold,
    )?;
    let window = match params.window {
        Window::Seconds(s) => {
            whirl_core::error::require_positive("rapier_crosscheck.window.seconds", s)?;
            s
        }
        Window::Revolutions(r) => {
            whirl_core::error::require_positive("rapier_crosscheck.window.revolutions", r)?;
            if spec.speed == 0.0 {
                return Err(Error::invalid(
                    "rapier_crosscheck.window",
                    "the rotor does not spin: give the window in seconds",
                ));
            }
            r * 2.0 * PI / spec.speed.abs()
        }
    };
    let mut tones: Vec<f64> = Vec::new();
    // The tones of the linear time-invariant part (for finite base kinematics, whose loads are
    // not harmonic, those of the linearised model: the same frequencies to first order).
    for l in model.time_invariant_part().harmonic_loads()? {
        if l.omega > 0.0 && !tones.iter().any(|t| (t - l.omega).abs() < 1e-9 * l.omega) {
            tones.push(l.omega);
        }
    }
    for h in &params.extra_harmonics {
        let w = h * spec.speed.abs();
        if w > 0.0 && !tones.iter().any(|t| (t - w).abs() < 1e-9 * w) {
            tones.push(w);
        }
    }
    tones.sort_by(f64::total_cmp);
    // The library's own guard: what cannot be addressed at all (the CLI checks its
    // --max-output-mb budget before, with CrosscheckParams::check_budget).
    params.check_budget(
        "rapier_crosscheck",
        spec.speed,
        spec.bearings.len(),
        &whirl_core::Budget {
            max_bytes: isize::MAX as u64,
        },
    )?;

    let initial = reference.initial_state()?;
    let points = model.output_points();
    let mut names = vec!["disk.x".to_string(), "disk.y".to_string()];
    for b in &spec.bearings {
        names.push(format!("{}.x", b.name));
        names.push(format!("{}.y", b.name));
    }
    let mut selected: Option<Vec<(usize, f64)>> = None;
    // Signals the ODE model keeps exactly at rest (a rotor that neither spins nor is moved in
    // that direction): no relative difference exists; left out, with a note.
    let mut at_rest: Option<Vec<bool>> = None;
    let mut measured: Vec<Measured> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    for &dt in &params.dts {
        let steps = (window / dt).round() as usize;
        let (rh, spin_rate) = run(spec, &initial, dt, steps)?;
        let mut oq: Vec<[f64; NDOF]> = Vec::new();
        reference.history(&rh.times, &mut oq)?;
        let oh = History {
            deflections: points[1..]
                .iter()
                .map(|p| {
                    oq.iter()
                        .map(|q| {
                            [
                                whirl_core::analysis::harmonic::dot(&p.x_row, q),
                                whirl_core::analysis::harmonic::dot(&p.y_row, q),
                                q[2],
                            ]
                        })
                        .collect()
                })
                .collect(),
            times: rh.times.clone(),
            q: oq,
        };
        let (os, rs) = (signals(&oh), signals(&rh));
        let rest = at_rest.get_or_insert_with(|| {
            let r: Vec<bool> = os.iter().map(|x| x.iter().all(|v| *v == 0.0)).collect();
            let names_at_rest: Vec<&str> = names
                .iter()
                .zip(&r)
                .filter(|(_, z)| **z)
                .map(|(n, _)| n.as_str())
                .collect();
            if !names_at_rest.is_empty() {
                notes.push(format!(
                    "not compared: {} (identically zero in the ODE model)",
                    names_at_rest.join(", ")
                ));
            }
            r
        });
        let sel = selected.get_or_insert_with(|| {
            let mut v = Vec::new();
            for (i, x) in os.iter().enumerate() {
                let a: Vec<f64> = tones
                    .iter()
                    .map(|&w| hann_amplitude(&oh.times, x, w))
                    .collect();
                let top = a.iter().copied().fold(0.0, f64::max);
                for (k, &w) in tones.iter().enumerate() {
                    if top > 0.0 && a[k] >= params.tone_threshold * top {
                        v.push((i, w));
                    }
                }
            }
            v
        });
        let mut rows = Vec::new();
        for i in (0..os.len()).filter(|i| !rest[*i]) {
            let (o, r) = (half_range(&os[i]), half_range(&rs[i]));
            rows.push((
                format!("{} half-range", names[i]),
                Quantity::Amplitude,
                o,
                r,
                rel(o, r),
            ));
        }
        for &(i, w) in sel.iter() {
            // Within one DFT bin, and a quarter of the way to the nearest other tone (the
            // Hann main lobe is two bins wide each side).
            let sep = tones
                .iter()
                .filter(|t| **t != w)
                .map(|t| (t - w).abs())
                .fold(w, f64::min);
            let hw = (2.0 * PI / window).min(0.25 * sep);
            let (fo, ao) = peak_near(&oh.times, &os[i], w, hw);
            let (fr, ar) = peak_near(&rh.times, &rs[i], w, hw);
            let hz = units::rad_s_to_hz(w);
            rows.push((
                format!("{} tone {hz:.3} Hz amplitude", names[i]),
                Quantity::Amplitude,
                ao,
                ar,
                rel(ao, ar),
            ));
            rows.push((
                format!("{} tone {hz:.3} Hz frequency", names[i]),
                Quantity::Frequency,
                fo,
                fr,
                rel(fo, fr),
            ));
        }
        for i in (0..os.len()).filter(|i| !rest[*i]) {
            let diff: Vec<f64> = os[i].iter().zip(&rs[i]).map(|(a, b)| b - a).collect();
            let ro = rms(&os[i]);
            rows.push((
                format!("{} rms", names[i]),
                Quantity::Rms,
                ro,
                rms(&rs[i]),
                rms(&diff) / ro,
            ));
        }
        measured.push(Measured {
            rows,
            ode_signals: os,
            rapier_signals: rs,
            spin_rate,
        });
    }

    // Rows per dt, then the extrapolation from the two finest.
    let n = measured.len();
    let mut rows: Vec<CrosscheckRow> = Vec::new();
    for (m, &dt) in measured.iter().zip(&params.dts) {
        for (q, k, o, r, d) in &m.rows {
            rows.push(CrosscheckRow {
                dt,
                quantity: q.clone(),
                kind: *k,
                ode: *o,
                rapier: *r,
                relative_difference: *d,
            });
        }
    }
    let (h1, h2) = (params.dts[n - 2], params.dts[n - 1]);
    let extrapolate = |a1: f64, a2: f64| (h1 * a2 - h2 * a1) / (h1 - h2);
    let (c, f) = (&measured[n - 2], &measured[n - 1]);
    for (k, (q, kind, o, r2, _)) in f.rows.iter().enumerate() {
        if *kind == Quantity::Rms {
            continue;
        }
        let a0 = extrapolate(c.rows[k].3, *r2);
        rows.push(CrosscheckRow {
            dt: 0.0,
            quantity: q.clone(),
            kind: *kind,
            ode: *o,
            rapier: a0,
            relative_difference: rel(*o, a0),
        });
    }
    // RMS of the extrapolated histories on the coarser grid, when the steps nest.
    let ratio = h1 / h2;
    let nested = (ratio - ratio.round()).abs() < 1e-9 && ratio.round() >= 2.0;
    let mut rms_extrapolated = f64::NAN;
    if nested {
        let stride = ratio.round() as usize;
        let mut worst: f64 = 0.0;
        let rest = at_rest.as_deref().unwrap_or(&[]);
        for i in (0..c.ode_signals.len()).filter(|i| !rest.get(*i).copied().unwrap_or(false)) {
            let ode = &c.ode_signals[i];
            let x0: Vec<f64> = (0..ode.len())
                .map(|j| {
                    let fine = f.rapier_signals[i]
                        .get(j * stride)
                        .copied()
                        .unwrap_or(f64::NAN);
                    extrapolate(c.rapier_signals[i][j], fine)
                })
                .collect();
            let diff: Vec<f64> = x0.iter().zip(ode).map(|(a, b)| a - b).collect();
            let d = rms(&diff) / rms(ode);
            rows.push(CrosscheckRow {
                dt: 0.0,
                quantity: format!("{} rms", names[i]),
                kind: Quantity::Rms,
                ode: rms(ode),
                rapier: rms(&x0),
                relative_difference: d,
            });
            worst = worst.max(d);
        }
        rms_extrapolated = worst;
    } else {
        notes.push(
            "the two finest time steps do not nest (integer ratio): no extrapolated RMS".into(),
        );
    }

    let max_amp = |dt: f64| {
        rows.iter()
            .filter(|r| r.dt == dt && r.kind == Quantity::Amplitude)
            .fold(0.0_f64, |m, r| m.max(r.relative_difference))
    };
    let max_rms = |dt: f64| {
        rows.iter()
            .filter(|r| r.dt == dt && r.kind == Quantity::Rms)
            .fold(0.0_f64, |m, r| m.max(r.relative_difference))
    };
    let per_dt: Vec<f64> = params.dts.iter().map(|&d| max_amp(d)).collect();
    let mut rms_per_dt: Vec<f64> = params.dts.iter().map(|&d| max_rms(d)).collect();
    rms_per_dt.push(rms_extrapolated);
    let worst = rows
        .iter()
        .filter(|r| r.dt == 0.0 && r.kind == Quantity::Amplitude)
        .max_by(|a, b| a.relative_difference.total_cmp(&b.relative_difference));
    let (max_relative_error, worst_quantity) = worst
        .map(|r| (r.relative_difference, r.quantity.clone()))
        .unwrap_or((f64::NAN, String::new()));

    let (mut orders, mut rms_orders) = (Vec::new(), Vec::new());
    if n >= 3 {
        let (a, b, cc) = (&measured[n - 3], &measured[n - 2], &measured[n - 1]);
        let r = params.dts[n - 3] / params.dts[n - 2];
        for k in 0..cc.rows.len() {
            let (kind, v0, v1, v2) = (cc.rows[k].1, a.rows[k].3, b.rows[k].3, cc.rows[k].3);
            match kind {
                Quantity::Amplitude => {
                    let (d1, d2) = (v0 - v1, v1 - v2);
                    if d2.abs() > 1e-9 * v2.abs() && d1 * d2 > 0.0 {
                        orders.push((d1 / d2).ln() / r.ln());
                    }
                }
                Quantity::Rms => {
                    let (e0, e1) = (b.rows[k].4, cc.rows[k].4);
                    if e0 > 0.0 && e1 > 0.0 {
                        rms_orders.push((e0 / e1).ln() / (params.dts[n - 2] / h2).ln());
                    }
                }
                Quantity::Frequency => {}
            }
        }
    } else {
        notes.push("fewer than three time steps: no observed order".into());
    }
    let spin = f.spin_rate;
    if spec.speed != 0.0 {
        notes.push(format!(
            "rapier spin rate at the end of the finest run: {spin:.9} rad/s (configured {:.9}; \
             relative drift {:.2e})",
            spec.speed,
            (spin - spec.speed).abs() / spec.speed.abs()
        ));
    }
    let finest = params.dts[n - 1];
    let signals = Signals {
        times: (0..f.ode_signals.first().map_or(0, |v| v.len()))
            .map(|j| j as f64 * finest)
            .collect(),
        names,
        ode: f.ode_signals.clone(),
        rapier: f.rapier_signals.clone(),
    };
    Ok(CrosscheckReport {
        rows,
        signals,
        summary: CrosscheckSummary {
            reference: reference.describe(),
            dts: params.dts.clone(),
            window_seconds: window,
            max_relative_error_per_dt: per_dt,
            max_relative_error,
            worst_quantity,
            observed_order: median(orders),
            rms_order: median(rms_orders),
            rms_relative_difference: rms_per_dt,
            notes,
        },
    })
}

/// A cross-check case from a config file: `[model]`, `[[excitations]]` and the
/// `[[analyses]]` table of `type = "rapier_crosscheck"` (its parameters; all optional).
#[derive(Debug)]
pub struct CrosscheckCase {
    pub model: Box<dyn ModelConfig>,
    pub excitations: Vec<Box<dyn Excitation>>,
    pub params: CrosscheckParams,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    model: Box<dyn ModelConfig>,
    #[serde(default)]
    excitations: Vec<Box<dyn Excitation>>,
    #[serde(default)]
    analyses: Vec<toml::Table>,
}

impl CrosscheckCase {
    /// Parses a config; without a `rapier_crosscheck` analysis table the defaults apply.
    pub fn from_toml(text: &str, path: &str) -> Result<Self> {
        let f: CaseFile = toml::from_str(text).map_err(|e| Error::Io {
            path: path.into(),
            message: e.to_string(),
        })?;
        let mut params = CrosscheckParams::default();
        for (i, a) in f.analyses.iter().enumerate() {
            if a.get("type").and_then(|t| t.as_str()) == Some(ANALYSIS) {
                let mut t = a.clone();
                t.remove("type");
                t.remove("name"); // the CLI's; names its output files
                params = toml::Value::Table(t)
                    .try_into()
                    .map_err(|e| Error::invalid(format!("analyses[{i}]"), format!("{e}")))?;
            }
        }
        Ok(CrosscheckCase {
            model: f.model,
            excitations: f.excitations,
            params,
        })
    }

    /// The spec and the ODE model of this case.
    pub fn build(&self) -> Result<(RotorSpec, Box<dyn Model>)> {
        let spec = RotorSpec::from_model_config(self.model.as_ref(), &self.excitations)?;
        let model = whirl_core::build_model(self.model.as_ref(), &self.excitations)?;
        Ok((spec, model))
    }

    /// Runs the cross-check against the analytical steady state (linear models only).
    pub fn run(&self) -> Result<CrosscheckReport> {
        let (spec, model) = self.build()?;
        if !model.is_linear() {
            return Err(Error::not_applicable(
                ANALYSIS,
                "the model has nonlinear bearings: the analytical steady-state reference needs a \
                 linear model; pass a time-integrated Reference (DOPRI5) to rapier::crosscheck",
            ));
        }
        let reference = SteadyStateReference::new(model.as_ref())?;
        crosscheck(&spec, model.as_ref(), &reference, &self.params)
    }

    /// Runs the cross-check against `reference`.
    pub fn run_with(&self, reference: &dyn Reference) -> Result<CrosscheckReport> {
        let (spec, model) = self.build()?;
        crosscheck(&spec, model.as_ref(), reference, &self.params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hann_amplitude_of_a_tone() {
        let w = 2.0 * PI * 16.0;
        // 0.5 s: whole periods of both tones.
        let times: Vec<f64> = (0..=5000).map(|k| k as f64 * 1e-4).collect();
        let x: Vec<f64> = times
            .iter()
            .map(|t| 3e-5 * (w * t + 0.4).sin() + 1e-5 * (0.5 * w * t).cos() + 2e-6)
            .collect();
        assert!((hann_amplitude(&times, &x, w) - 3e-5).abs() < 1e-3 * 3e-5);
        let (f, a) = peak_near(&times, &x, w * 1.002, 2.0 * PI / 0.5);
        assert!((f - w).abs() < 1e-3 * w, "{f} {w}");
        assert!((a - 3e-5).abs() < 1e-3 * 3e-5);
    }

    #[test]
    fn median_ignores_nan() {
        assert_eq!(median(vec![3.0, f64::NAN, 1.0, 2.0]), 2.0);
        assert!(median(vec![]).is_nan());
    }
}
