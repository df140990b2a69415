//! `type = "harmonic_response"`: the linear steady state at the model's own speed under the
//! unbalance and every excitation (paper Figs. 5-6 analytically).
//!
//! The numerics are [`whirl_core::analysis::harmonic::steady_state`]: one solve of Eq. 46-47
//! per harmonic load (unbalance at Omega, each base excitation at its frequency, and for a base
//! rotation its centripetal loads at 0 and 2x), superposed. Each harmonic of each quantity is
//! reported as `q(t) = amplitude sin(omega t + phase)`, the convention of the base excitations.
//!
//! The superposed orbit's `A_max = max_t sqrt(x^2 + y^2)` is found by sampling over the common
//! period of all harmonics when their frequencies are commensurate (ratios p/q with q <= 64),
//! otherwise over a long window (`window_periods` periods of the slowest harmonic), and then
//! refining the largest sample by golden-section search.
//!
//! Outputs: `<name>.csv`, one row per harmonic load: `source, harmonic, frequency_hz`, then
//! per DOF `amp_<dof>_<unit>, phase_<dof>_rad` (`amp_x_m`, `amp_theta_x_rad`), per output point
//! `amp_x_<point>_m, phase_x_<point>_rad, amp_y_<point>_m, phase_y_<point>_rad` and
//! `major_<point>_m` (the semi-major axis of that harmonic's orbit ellipse);
//! `<name>_amax.csv`, one row per point of the superposed orbit: `point, static_x_m,
//! static_y_m` (the static offset: the 0-harmonic loads, gravity or a base rotation's
//! centripetal mean), `amax_m` (A_max of the whole orbit, offset included) and
//! `amax_vibration_m` (A_max about the static position: the moving harmonics only);
//! `<name>_orbit.csv` (`t_s, x_<point>_m, y_<point>_m...` over the sampled period),
//! `<name>.svg`/`.png` (the orbits).

use super::campbell::{instability_warning, unstable_json};
use super::operating_point::{at_operating_point, OperatingPoint};
use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::f64::consts::PI;
use whirl_core::analysis::harmonic::{dot, ellipse_max_radius, steady_state, SteadyState};
use whirl_core::{units, Error, Model, OutputPoint, Result};

/// Linear steady state at the model's speed under unbalance and every excitation: amplitude and
/// phase of each harmonic, and A_max of the superposed orbit per point (the static offset of
/// 0-harmonic loads such as gravity apart). Writes <name>.csv (a row per harmonic load),
/// <name>_amax.csv (per point: static offset, A_max, vibration A_max), <name>_orbit.csv and the
/// orbit plot.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HarmonicResponse {
    /// names the output files and the summary entry
    pub name: String,
    /// orbit samples per period of the fastest harmonic (A_max search and orbit CSV), 8..100000
    #[serde(default = "default_samples")]
    pub samples_per_period: usize,
    /// when the harmonics have no common period: the sampled window, in periods of the slowest one
    /// (>= 1)
    #[serde(default = "default_window")]
    pub window_periods: f64,
    /// the state a nonlinear model is linearised about: "undeflected" (the model as built: a
    /// nonlinear one is refused) or "static_equilibrium" (the response of small motions
    /// about the equilibrium under gravity and the constant loads; docs/static-equilibrium.md)
    #[serde(default, skip_serializing_if = "OperatingPoint::is_default")]
    #[schemars(extend("x-default" = "undeflected"))]
    pub operating_point: OperatingPoint,
}

fn default_samples() -> usize {
    256
}
fn default_window() -> f64 {
    200.0
}

/// At most this many samples for the `A_max` search.
const MAX_SAMPLES: usize = 2_000_000;
/// At most this many rows in the orbit CSV (the sampled window is decimated).
const MAX_ORBIT_ROWS: usize = 5000;

/// The time window the superposed orbit is sampled over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// All harmonics repeat after this period (s).
    Period(f64),
    /// No common period was found: a window of this length (s).
    Long(f64),
    /// Only static loads: nothing moves.
    Static,
}

/// `p/q` with `q <= max_q` approximating `x` to relative `tol`, by continued fractions.
fn rational(x: f64, max_q: u64, tol: f64) -> Option<(u64, u64)> {
    let (mut h0, mut h1, mut k0, mut k1) = (0u64, 1u64, 1u64, 0u64);
    let mut r = x;
    for _ in 0..32 {
        let a = r.floor();
        if a > 1e12 {
            break;
        }
        let a = a as u64;
        let (h2, k2) = (
            a.checked_mul(h1)?.checked_add(h0)?,
            a.checked_mul(k1)?.checked_add(k0)?,
        );
        if k2 > max_q {
            break;
        }
        (h0, h1, k0, k1) = (h1, h2, k1, k2);
        if ((h1 as f64 / k1 as f64) - x).abs() <= tol * x.abs().max(1e-300) {
            return Some((h1, k1));
        }
        let frac = r - a as f64;
        if frac.abs() < 1e-15 {
            break;
        }
        r = 1.0 / frac;
    }
    None
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The window over which the harmonics at `omegas` (rad/s) are sampled.
pub fn window(omegas: &[f64], window_periods: f64) -> Window {
    let pos: Vec<f64> = omegas.iter().copied().filter(|w| *w > 0.0).collect();
    let Some(wmin) = pos.iter().copied().reduce(f64::min) else {
        return Window::Static;
    };
    // Every w = wmin p_i / q_i; the fundamental is wmin / lcm(q_i) times gcd of the scaled p's.
    let mut fracs = Vec::with_capacity(pos.len());
    for w in &pos {
        match rational(w / wmin, 64, 1e-9) {
            Some(pq) => fracs.push(pq),
            None => return Window::Long(window_periods * 2.0 * PI / wmin),
        }
    }
    let lcm_q = fracs.iter().fold(1u64, |l, &(_, q)| l / gcd(l, q) * q);
    let g = fracs
        .iter()
        .fold(0u64, |g, &(p, q)| gcd(g, p * (lcm_q / q)));
    let fundamental = wmin / lcm_q as f64 * g.max(1) as f64;
    Window::Period(2.0 * PI / fundamental)
}

/// Lateral coordinates of `point` at time `t`.
fn xy(ss: &SteadyState, point: &OutputPoint, q: &mut [f64], t: f64) -> (f64, f64) {
    ss.response(t, q);
    (dot(&point.x_row, q), dot(&point.y_row, q))
}

/// `max_t sqrt(x^2 + y^2)` of `point` over `[0, length]` with `n` samples, the largest one
/// refined by golden-section search between its neighbours.
fn amax(ss: &SteadyState, point: &OutputPoint, ndof: usize, length: f64, n: usize) -> f64 {
    let mut q = vec![0.0; ndof];
    let r2 = |q: &mut [f64], t: f64| {
        let (x, y) = xy(ss, point, q, t);
        x * x + y * y
    };
    let dt = length / n as f64;
    let (mut best_i, mut best) = (0, f64::NEG_INFINITY);
    for i in 0..n {
        let v = r2(&mut q, i as f64 * dt);
        if v > best {
            (best_i, best) = (i, v);
        }
    }
    let (mut a, mut b) = ((best_i as f64 - 1.0) * dt, (best_i as f64 + 1.0) * dt);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (r2(&mut q, c), r2(&mut q, d));
    for _ in 0..60 {
        if fc > fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - g * (b - a);
            fc = r2(&mut q, c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + g * (b - a);
            fd = r2(&mut q, d);
        }
    }
    best.max(fc).max(fd).sqrt()
}

/// The model's speed in rpm, rounded to 1e-9 rpm (undoes the rpm -> rad/s -> rpm round trip).
fn speed_rpm(model: &dyn Model) -> f64 {
    (units::rad_s_to_rpm(model.speed()) * 1e9).round() / 1e9
}

/// The config field a harmonic load comes from: the unbalance's speed or the excitation.
fn source_field(source: &str) -> String {
    if source == "unbalance" {
        "model.speed_rpm".into()
    } else {
        source.into()
    }
}

/// `(amplitude, phase)` with `qc cos + qs sin = amplitude sin(w t + phase)`.
fn amp_phase(qc: f64, qs: f64) -> (f64, f64) {
    ((qc * qc + qs * qs).sqrt(), qc.atan2(qs))
}

whirl_core::register_plugin!(Analysis, "harmonic_response", HarmonicResponse);

#[typetag::serde(name = "harmonic_response")]
impl super::Analysis for HarmonicResponse {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &["", "_amax", "_orbit"], &[""], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        if !(8..=100_000).contains(&self.samples_per_period) {
            return Err(Error::invalid(
                format!("{field}.samples_per_period"),
                format!(
                    "must be between 8 and 100000, got {}",
                    self.samples_per_period
                ),
            ));
        }
        if !(self.window_periods.is_finite() && self.window_periods >= 1.0) {
            return Err(Error::invalid(
                format!("{field}.window_periods"),
                format!("must be a finite number >= 1, got {}", self.window_periods),
            ));
        }
        if !model.is_linear() && self.operating_point == OperatingPoint::Undeflected {
            return Err(Error::not_applicable(
                format!("{field} (harmonic_response)"),
                "the model has nonlinear forces (e.g. cubic bearings); the linear steady state does not apply (operating_point = \"static_equilibrium\" gives the one of small motions about the static equilibrium)",
            ));
        }
        Ok(())
    }

    /// Bounded by construction: the orbit maxima are searched on at most `MAX_SAMPLES` (2e6)
    /// samples of the window, one at a time, whatever `samples_per_period` and
    /// `window_periods` say; the output is one row per DOF and orbit point.
    fn check_budget(
        &self,
        _field: &str,
        _model: &dyn Model,
        _budget: &whirl_core::Budget,
    ) -> Result<()> {
        Ok(())
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let at = at_operating_point(self.operating_point, model, &[], "operating_point")?;
        let built = model;
        let model = at.model.as_ref();
        let ss = steady_state(model)?;
        let points = whirl_core::reported_points(model);
        let dofs = model.dof_names().to_vec();
        let ndof = model.ndof();
        // The harmonics that move anything set the window (a load that underflowed to zero,
        // as the unbalance at 1e-308 rpm, has none and no period to sample).
        let moving: Vec<_> = ss
            .solutions
            .iter()
            .filter(|s| s.qc.iter().chain(&s.qs).any(|v| *v != 0.0))
            .collect();
        let omegas: Vec<f64> = moving.iter().map(|s| s.omega).collect();
        let win = window(&omegas, self.window_periods);
        if let Window::Period(t) | Window::Long(t) = win {
            if !t.is_finite() {
                let slow = moving
                    .iter()
                    .filter(|s| s.omega > 0.0)
                    .min_by(|a, b| a.omega.total_cmp(&b.omega))
                    .expect("a window has a slowest harmonic");
                return Err(Error::invalid(
                    source_field(&slow.source),
                    format!(
                        "its harmonic at {:e} Hz has a period of {t:e} s: too slow to sample the steady-state orbit",
                        units::rad_s_to_hz(slow.omega)
                    ),
                ));
            }
        }
        let wmax = omegas.iter().copied().fold(0.0, f64::max);
        let (length, n) = match win {
            Window::Period(t) | Window::Long(t) => {
                let per = 2.0 * PI / wmax;
                let n = ((t / per) * self.samples_per_period as f64).ceil() as usize;
                (t, n.clamp(self.samples_per_period, MAX_SAMPLES))
            }
            Window::Static => (0.0, 1),
        };
        let amax_pts: Vec<f64> = points
            .iter()
            .map(|p| match win {
                Window::Static => {
                    let mut q = vec![0.0; ndof];
                    let (x, y) = xy(&ss, p, &mut q, 0.0);
                    (x * x + y * y).sqrt()
                }
                _ => amax(&ss, p, ndof, length, n),
            })
            .collect();

        // The static offset (the 0-harmonic loads: gravity, a base rotation's centripetal
        // mean) and the vibration about it: the same search on the moving harmonics only.
        let vibration = SteadyState {
            solutions: ss
                .solutions
                .iter()
                .filter(|s| s.omega > 0.0)
                .cloned()
                .collect(),
            unstable: Vec::new(),
            notes: Vec::new(),
        };
        let offsets: Vec<(f64, f64)> = {
            let mut q = vec![0.0; ndof];
            for s in ss.solutions.iter().filter(|s| s.omega == 0.0) {
                for (a, b) in q.iter_mut().zip(&s.qc) {
                    *a += b;
                }
            }
            points
                .iter()
                .map(|p| (dot(&p.x_row, &q), dot(&p.y_row, &q)))
                .collect()
        };
        let amax_vib: Vec<f64> = points
            .iter()
            .map(|p| match win {
                Window::Static => 0.0,
                _ => amax(&vibration, p, ndof, length, n),
            })
            .collect();
        if let Some(p) = amax_pts
            .iter()
            .chain(&amax_vib)
            .position(|a| !a.is_finite())
        {
            let p = p % points.len();
            let a = if amax_pts[p].is_finite() {
                amax_vib[p]
            } else {
                amax_pts[p]
            };
            return Err(Error::numerical(
                "harmonic_response",
                format!(
                    "A_max of {} is {a}: the steady state overflows",
                    points[p].name
                ),
            ));
        }

        let mut out = AnalysisOutput {
            notes: ss.notes.clone(),
            ..Default::default()
        };
        out.notes.extend(at.note());
        if let Some(v) = at.summary(built) {
            out.summary.insert("static_equilibrium".into(), v);
        }
        // The steady state of an unstable system is a particular solution only.
        out.summary
            .insert("unstable".into(), json!(unstable_json(&ss.unstable)));
        if let Some(w) = instability_warning(&ss.unstable, 1) {
            out.warnings.push(format!(
                "{w}: the steady-state harmonic response is not what the system does (any disturbance grows; these amplitudes are the particular solution only)"
            ));
        }
        if ss.solutions.is_empty() {
            out.notes
                .push("no harmonic loads: no unbalance at this speed and no excitations".into());
        }
        // Per-harmonic table: a row per harmonic load, DOF-named columns with their units.
        let mut header = vec![
            "source".to_string(),
            "harmonic".to_string(),
            "frequency_hz".to_string(),
        ];
        for d in &dofs {
            let u = crate::columns::dof_unit(d);
            header.push(format!("amp_{d}_{u}"));
            header.push(format!("phase_{d}_rad"));
        }
        for p in &points {
            for c in ["x", "y"] {
                header.push(format!("amp_{c}_{}_m", p.name));
                header.push(format!("phase_{c}_{}_rad", p.name));
            }
            header.push(format!("major_{}_m", p.name));
        }
        let mut csv = Csv::new(&header);
        let mut harmonics = Vec::new();
        for s in &ss.solutions {
            let f = units::rad_s_to_hz(s.omega);
            let mut row = vec![s.source.clone(), s.harmonic.to_string(), num(f)];
            let mut dof_json = serde_json::Map::new();
            for (i, d) in dofs.iter().enumerate() {
                let (a, ph) = amp_phase(s.qc[i], s.qs[i]);
                row.push(num(a));
                row.push(num(ph));
                let u = crate::columns::dof_unit(d);
                dof_json.insert(
                    d.clone(),
                    json!({ format!("amplitude_{u}"): a, "phase_rad": ph }),
                );
            }
            let mut pt_json = serde_json::Map::new();
            for p in &points {
                let (xc, xs) = (dot(&p.x_row, &s.qc), dot(&p.x_row, &s.qs));
                let (yc, ys) = (dot(&p.y_row, &s.qc), dot(&p.y_row, &s.qs));
                let (xa, xp) = amp_phase(xc, xs);
                let (ya, yp) = amp_phase(yc, ys);
                let r = ellipse_max_radius(xc, xs, yc, ys);
                row.extend([num(xa), num(xp), num(ya), num(yp), num(r)]);
                pt_json.insert(
                    p.name.clone(),
                    json!({
                        "x_amplitude_m": xa, "x_phase_rad": xp,
                        "y_amplitude_m": ya, "y_phase_rad": yp,
                        "major_m": r
                    }),
                );
            }
            csv.row(row);
            harmonics.push(json!({
                "source": s.source,
                "harmonic": s.harmonic,
                "frequency_hz": f,
                "dofs": dof_json,
                "points": pt_json,
            }));
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());
        // The superposed orbit per point: its static offset apart from the vibration.
        let mut totals = Csv::new(&[
            "point",
            "static_x_m",
            "static_y_m",
            "amax_m",
            "amax_vibration_m",
        ]);
        for (k, p) in points.iter().enumerate() {
            totals.row([
                p.name.clone(),
                num(offsets[k].0),
                num(offsets[k].1),
                num(amax_pts[k]),
                num(amax_vib[k]),
            ]);
        }
        out.file(format!("{}_amax.csv", self.name), totals.into_bytes());

        // Orbit samples.
        let rows = n.min(MAX_ORBIT_ROWS);
        let mut header = vec!["t_s".to_string()];
        for p in &points {
            header.push(format!("x_{}_m", p.name));
            header.push(format!("y_{}_m", p.name));
        }
        let mut orbit_csv = Csv::new(&header);
        let mut orbits: Vec<Vec<(f64, f64)>> = vec![Vec::with_capacity(rows + 1); points.len()];
        let mut q = vec![0.0; ndof];
        let mut line = Vec::with_capacity(header.len());
        let mut times = Vec::with_capacity(rows + 1);
        for i in 0..=rows {
            let t = if rows == 0 {
                0.0
            } else {
                length * i as f64 / rows as f64
            };
            times.push(t);
            ss.response(t, &mut q);
            line.clear();
            line.push(t);
            for (k, p) in points.iter().enumerate() {
                let (x, y) = (dot(&p.x_row, &q), dot(&p.y_row, &q));
                line.push(x);
                line.push(y);
                orbits[k].push((x, y));
            }
            orbit_csv.numbers(&line);
        }
        out.file(format!("{}_orbit.csv", self.name), orbit_csv.into_bytes());

        let mut amax_json = serde_json::Map::new();
        for (p, a) in points.iter().zip(&amax_pts) {
            amax_json.insert(p.name.clone(), json!(a));
        }
        out.summary
            .insert("speed_rpm".into(), json!(speed_rpm(model)));
        let (period, window_s) = match win {
            Window::Period(t) => (json!(t), json!(t)),
            Window::Long(t) => (Value::Null, json!(t)),
            Window::Static => (Value::Null, json!(0.0)),
        };
        out.summary.insert("period_s".into(), period);
        out.summary.insert("window_s".into(), window_s);
        out.summary.insert("amax".into(), Value::Object(amax_json));
        let mut vib_json = serde_json::Map::new();
        let mut static_json = serde_json::Map::new();
        for (k, p) in points.iter().enumerate() {
            vib_json.insert(p.name.clone(), json!(amax_vib[k]));
            static_json.insert(
                p.name.clone(),
                json!({ "x_m": offsets[k].0, "y_m": offsets[k].1 }),
            );
        }
        out.summary
            .insert("amax_vibration".into(), Value::Object(vib_json));
        out.summary
            .insert("static_offset".into(), Value::Object(static_json));
        out.summary
            .insert("harmonics".into(), Value::Array(harmonics));
        if let Window::Long(_) = win {
            out.notes.push(format!(
                "the harmonics have no common period (ratios p/q with q <= 64): A_max is the maximum over {} periods of the slowest one",
                self.window_periods
            ));
        }

        out.report.push(format!(
            "{} harmonic loads at {} rpm; A_max: {}",
            ss.solutions.len(),
            num(speed_rpm(model)),
            points
                .iter()
                .zip(&amax_pts)
                .map(|(p, a)| format!("{} {:.4e} m", p.name, a))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        if offsets.iter().any(|o| o.0 != 0.0 || o.1 != 0.0) {
            out.report.push(format!(
                "static offset (0-harmonic loads) apart: vibration A_max {}",
                points
                    .iter()
                    .zip(&amax_vib)
                    .map(|(p, a)| format!("{} {:.4e} m", p.name, a))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if ctx.plots {
            let spin = model.rotor().map(|_| model.speed());
            out.plot(
                &self.name,
                &figure(
                    &self.name,
                    &points,
                    &orbits,
                    &amax_pts,
                    spin.map(|w| (times.as_slice(), w)),
                ),
            )?;
        }
        Ok(out)
    }
}

/// The orbits (µm), one panel per point side by side, equal axes, with the A_max circle, the
/// keyphasor dots (`keyphasor`: the orbit's sample times and the spin speed, rad/s; the
/// position at spin angle 0 mod 2 pi) and the whirl arrow
/// ([`super::time_response::mark_orbit`]); without a spin the t = 0 point.
pub fn figure(
    name: &str,
    points: &[OutputPoint],
    orbits: &[Vec<(f64, f64)>],
    amax: &[f64],
    keyphasor: Option<(&[f64], f64)>,
) -> Figure {
    let um = 1e6;
    let panels: Vec<Panel> = points
        .iter()
        .zip(orbits)
        .zip(amax)
        .enumerate()
        .map(|(k, ((p, o), a))| {
            let title = format!("point \"{}\"", p.name);
            let mut panel = Panel::new(title, "x (µm)", "y (µm)");
            panel.equal_aspect = true;
            panel.legend = Legend::UpperRight;
            let r = a * um;
            let lim = (r * 1.15).max(1e-9);
            panel.x_range = Some((-lim, lim));
            panel.y_range = Some((-lim, lim));
            let circle: Vec<(f64, f64)> = (0..=180)
                .map(|i| {
                    let t = i as f64 * 2.0 * PI / 180.0;
                    (r * t.cos(), r * t.sin())
                })
                .collect();
            panel.series.push(
                Series::line(
                    Some(format!("A_max = {:.3} µm", r)),
                    circle,
                    plotters::style::RGBColor(170, 170, 170),
                )
                .dashed()
                .width(1),
            );
            let pts: Vec<(f64, f64)> = o.iter().map(|(x, y)| (x * um, y * um)).collect();
            panel
                .series
                .push(Series::line(None, pts.clone(), plot::color(k)));
            match keyphasor.filter(|(_, w)| *w != 0.0) {
                Some((times, w)) => {
                    let keys = super::time_response::keyphasor_points(times, &pts, w, 60);
                    super::time_response::mark_orbit(
                        &mut panel,
                        &pts,
                        keys,
                        Some(w),
                        plot::color(k),
                        true,
                    );
                }
                None => {
                    if let Some(first) = pts.first() {
                        panel.series.push(Series::scatter(
                            Some("t = 0".to_string()),
                            vec![*first],
                            plotters::style::BLACK,
                            Marker::Circle,
                        ));
                    }
                    super::time_response::mark_orbit(
                        &mut panel,
                        &pts,
                        Vec::new(),
                        None,
                        plot::color(k),
                        false,
                    );
                }
            }
            panel
        })
        .collect();
    let cols = panels.len().max(1);
    Figure {
        title: Some(format!("Steady-state orbits \"{name}\"")),
        rows: 1,
        cols,
        panel_size: (520, 520),
        panels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_period_of_commensurate_tones() {
        let w = 100.0;
        match window(&[w, w / 2.0, w], 200.0) {
            Window::Period(t) => assert!((t - 2.0 * PI / (w / 2.0)).abs() < 1e-12, "{t}"),
            other => panic!("{other:?}"),
        }
        match window(&[0.0, 3.0 * w, 2.0 * w], 200.0) {
            Window::Period(t) => assert!((t - 2.0 * PI / w).abs() < 1e-12, "{t}"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            window(&[w, w * 2f64.sqrt()], 10.0),
            Window::Long(_)
        ));
        assert_eq!(window(&[0.0], 10.0), Window::Static);
    }

    #[test]
    fn phase_convention_is_sine() {
        // q = 2 sin(wt + 0.3) = 2 sin 0.3 cos + 2 cos 0.3 sin.
        let (a, p) = amp_phase(2.0 * 0.3f64.sin(), 2.0 * 0.3f64.cos());
        assert!((a - 2.0).abs() < 1e-15 && (p - 0.3).abs() < 1e-15);
    }
}
