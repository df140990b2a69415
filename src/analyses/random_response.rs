//! `type = "random_response"`: the response PSD and RMS of a linear model to a stationary random
//! base motion (`base_random`, `ship_motion`) through its frequency response functions
//! (docs/random.md).
//!
//! The numerics are [`whirl_core::analysis::random::response_psd`]: at each grid frequency `w`
//! the excitation's driving-process PSD `G_s(w)` and base transfer functions, one steady-state
//! solve of the linear time-invariant part (spec section 4, Eq. 46-47) for the superposed
//! harmonic loads of a unit driving process, and `G_y(w) = |H_y(w)|^2 G_s(w)` for every output
//! point coordinate (relative to the base) and, for a rotor whose bearings are output points,
//! every bearing's dynamic load `f = k delta + c delta'` (its eight linear coefficients,
//! [`whirl_core::LateralBearingCoefficients`]; `H_f = (k + i w c) H_delta`). RMS
//! values integrate the PSD by the trapezoidal rule on the grid. The PSDs are written one-sided
//! per Hz (`G_f = 2 pi G_w`).
//!
//! Outputs: `<name>.csv` (`frequency_hz`, `psd_input_<unit>`, `psd_x_<point>_m2_per_hz`,
//! `psd_y_<point>_m2_per_hz`, `psd_fx_<bearing>_N2_per_hz`, ...), the PSD plot, and in
//! `summary.json` the RMS of every channel and of the input over the grid.

use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::json;
use whirl_core::analysis::random::{response_psd, Channel};
use whirl_core::{units, Error, Excitation, HarmonicMotion, Model, Result, Values};

/// The response PSD and RMS of a linear model to a stationary random base motion (base_random,
/// ship_motion) through its frequency response functions: G_y(w) = |H_y(w)|^2 G_s(w) for every
/// output point coordinate and bearing load (k delta + c delta'), RMS by the trapezoidal rule on the grid.
/// Writes <name>.csv (frequency_hz, psd_input_..., psd_x_<point>_m2_per_hz, ...,
/// psd_fx_<bearing>_N2_per_hz, one-sided per Hz), the PSD plot and the RMS values.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RandomResponse {
    /// names the output files and the summary entry
    pub name: String,
    /// index into [[excitations]] (0 is the first) of the random excitation
    pub excitation: usize,
    /// the frequency grid, each > 0 and increasing: a list or a range { start, stop, step };
    /// resolve the half-power bandwidth 2 zeta f_n of every mode in the band (at most 1e6 points)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "the excitation's band, 4001 points"))]
    pub frequency_hz: Option<Values>,
}

/// The most grid points.
const MAX_POINTS: u64 = 1_000_000;

/// The response channels of `model` and their units: each output point's x and y (`x_<point>`,
/// `y_<point>`; m, or the DOF's unit for a model without points), then, for a rotor, each
/// bearing that is an output point: its loads `fx_<bearing>` = k_xx x + k_xy y + c_xx x' +
/// c_xy y' and `fy_<bearing>` = k_yx x + k_yy y + c_yx x' + c_yy y' (N), the bearing's dynamic
/// load at the point's motion relative to the base.
pub fn channels(model: &dyn Model) -> Vec<(Channel, &'static str)> {
    let own = !model.output_points().is_empty();
    let points = whirl_core::reported_points(model);
    let mut out = Vec::new();
    for p in &points {
        let unit = if own {
            "m"
        } else {
            crate::columns::dof_unit(&p.name)
        };
        out.push((
            Channel::of_rows(format!("x_{}", p.name), vec![p.x_row.clone()]),
            unit,
        ));
        if p.y_row.iter().any(|v| *v != 0.0) {
            out.push((
                Channel::of_rows(format!("y_{}", p.name), vec![p.y_row.clone()]),
                unit,
            ));
        }
    }
    if let Some(r) = model.rotor() {
        for b in r.bearing_coefficients() {
            if let Some(p) = points.iter().find(|p| p.name == b.name) {
                // m[0] x_row + m[1] y_row
                let comb = |m: [f64; 2]| -> Vec<f64> {
                    p.x_row
                        .iter()
                        .zip(&p.y_row)
                        .map(|(x, y)| m[0] * x + m[1] * y)
                        .collect()
                };
                for (axis, i) in [("fx", 0), ("fy", 1)] {
                    out.push((
                        Channel {
                            name: format!("{axis}_{}", b.name),
                            rows: vec![comb(b.k[i])],
                            velocity_rows: vec![comb(b.c[i])],
                        },
                        "N",
                    ));
                }
            }
        }
    }
    out
}

/// The unit-base-motion excitation the frequency response functions are computed with.
pub fn unit_harmonic(h: HarmonicMotion) -> Box<dyn Excitation> {
    Box::new(whirl_models::BaseHarmonic {
        motion: h.dof,
        amplitude: h.amplitude,
        frequency_ratio: None,
        frequency_hz: Some(units::rad_s_to_hz(h.omega)),
        frequency_rpm: None,
        phase: h.phase,
    })
}

/// The random excitation `index` of `model`, or an error naming `field`.
pub fn random_excitation<'m>(
    model: &'m dyn Model,
    index: usize,
    field: &str,
) -> Result<&'m dyn Excitation> {
    let n = model.excitations().len();
    let e = model.excitations().get(index).ok_or_else(|| {
        Error::invalid(
            field,
            format!("index {index} is out of range: the config has {n} [[excitations]]"),
        )
    })?;
    if e.spectral_band().is_none() {
        return Err(Error::invalid(
            field,
            format!(
                "excitations[{index}] ({}) is not a random excitation (base_random, ship_motion)",
                e.describe()
            ),
        ));
    }
    Ok(e.as_ref())
}

/// The PSD column suffix of a channel unit, per Hz.
pub fn psd_suffix(unit: &str) -> &'static str {
    match unit {
        "m" => "m2_per_hz",
        "rad" => "rad2_per_hz",
        "N" => "N2_per_hz",
        "m/s^2" => "m2_per_s4_per_hz",
        "rad/s^2" => "rad2_per_s4_per_hz",
        _ => "per_hz",
    }
}

impl RandomResponse {
    /// The grid (Hz), checked.
    fn grid(&self, field: &str, model: &dyn Model) -> Result<Vec<f64>> {
        let e = random_excitation(model, self.excitation, &format!("{field}.excitation"))?;
        let f = format!("{field}.frequency_hz");
        let grid = match &self.frequency_hz {
            Some(v) => {
                if v.count(&f)? > MAX_POINTS {
                    return Err(Error::invalid(
                        f,
                        format!("at most {MAX_POINTS} frequencies"),
                    ));
                }
                v.values(&f)?
            }
            None => {
                let (lo, hi, _, _) = e.spectral_band().unwrap_or_default();
                let (lo, hi) = (units::rad_s_to_hz(lo), units::rad_s_to_hz(hi));
                (0..=4000)
                    .map(|i| lo + (hi - lo) * i as f64 / 4000.0)
                    .collect()
            }
        };
        for (i, v) in grid.iter().enumerate() {
            whirl_core::error::require_positive(&format!("{f}[{i}]"), *v)?;
            if i > 0 && *v <= grid[i - 1] {
                return Err(Error::invalid(format!("{f}[{i}]"), "must increase"));
            }
        }
        if grid.len() < 2 {
            return Err(Error::invalid(f, "give at least two frequencies"));
        }
        Ok(grid)
    }
}

whirl_core::register_plugin!(Analysis, "random_response", RandomResponse);

#[typetag::serde(name = "random_response")]
impl super::Analysis for RandomResponse {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        whirl_core::analysis::linear_part(model, "random_response")
            .map_err(|e| Error::invalid(field, e.to_string()))?;
        self.grid(field, model).map(|_| ())
    }

    /// Per grid point with c channels: the PSDs (`8 (c + 2)` bytes) and the CSV row.
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let n = match &self.frequency_hz {
            Some(v) => v.count(&format!("{field}.frequency_hz"))?,
            None => 4001,
        };
        let c = channels(model).len() as u64 + 2;
        budget.check(
            &format!("{field}.frequency_hz"),
            "frequencies",
            n as f64,
            c * (8 + whirl_core::budget::CSV_BYTES_PER_NUMBER),
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let grid_hz = self.grid(&self.name, model)?;
        let e = random_excitation(model, self.excitation, &self.name)?;
        let (_, _, input_name, input_unit) = e.spectral_band().unwrap_or_default();
        let omega: Vec<f64> = grid_hz.iter().map(|f| units::hz_to_rad_s(*f)).collect();
        let chans = channels(model);
        let list: Vec<Channel> = chans.iter().map(|(c, _)| c.clone()).collect();
        let r = response_psd(model, e, &unit_harmonic, &list, &omega)?;
        let per_hz = std::f64::consts::TAU;
        let mut out = AnalysisOutput::default();
        let (_, note) = whirl_core::analysis::linear_part(model, "random_response")?;
        out.notes.extend(note);
        out.notes.push(
            "response PSD of the random excitation alone (deterministic loads such as the unbalance superpose and are not included); displacements relative to the base; bearing loads are k delta + c delta'".into(),
        );
        // Channels the excitation does not move (y under an x base motion) are left out of the
        // table and the plot; their RMS (0) stays in the summary.
        let moving: Vec<usize> = (0..chans.len())
            .filter(|i| r.psd[*i].iter().any(|g| *g != 0.0))
            .collect();
        let input_col = format!("psd_input_{}", psd_suffix(input_unit));
        let mut header = vec!["frequency_hz".to_string(), input_col];
        header.extend(
            moving
                .iter()
                .map(|i| format!("psd_{}_{}", chans[*i].0.name, psd_suffix(chans[*i].1))),
        );
        let mut csv = Csv::new(&header);
        let mut row = Vec::with_capacity(header.len());
        for (i, f) in grid_hz.iter().enumerate() {
            row.clear();
            row.push(*f);
            row.push(r.input[i] * per_hz);
            row.extend(moving.iter().map(|k| r.psd[*k][i] * per_hz));
            csv.numbers(&row);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());
        let input_rms = whirl_core::analysis::random::trapezoid(&omega, &r.input).sqrt();
        let mut rms = serde_json::Map::new();
        for ((c, u), v) in chans.iter().zip(&r.rms) {
            rms.insert(c.name.clone(), json!({ "rms": v, "unit": u }));
        }
        out.set("rms", &rms)?;
        out.set(
            "input",
            &json!({ "process": input_name, "unit": input_unit, "rms": input_rms }),
        )?;
        out.set("excitation", &json!(self.excitation))?;
        out.set("excitation_description", &json!(e.describe()))?;
        out.set(
            "frequency_hz",
            &json!({ "first": grid_hz[0], "last": grid_hz[grid_hz.len() - 1], "count": grid_hz.len(), "quadrature": "trapezoidal" }),
        )?;
        out.report.push(format!(
            "{} frequencies, {} to {} Hz; input {input_name} RMS {} {input_unit}",
            grid_hz.len(),
            num(grid_hz[0]),
            num(grid_hz[grid_hz.len() - 1]),
            num(input_rms)
        ));
        out.report.push(format!(
            "RMS: {}",
            chans
                .iter()
                .zip(&r.rms)
                .map(|((c, u), v)| format!("{} {v:.4e} {u}", c.name))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        if ctx.plots {
            let mut panels = Vec::new();
            let mut p = Panel::new(
                format!("input: {input_name}"),
                "frequency (Hz)",
                format!("PSD ({input_unit})^2/Hz"),
            );
            p.log_y = true;
            p.series.push(
                Series::line(
                    None,
                    grid_hz
                        .iter()
                        .zip(&r.input)
                        .map(|(f, g)| (*f, g * per_hz))
                        .collect(),
                    plot::color(0),
                )
                .width(2),
            );
            panels.push(p);
            for unit in ["m", "rad", "N"] {
                let of: Vec<usize> = moving
                    .iter()
                    .copied()
                    .filter(|i| chans[*i].1 == unit)
                    .collect();
                if of.is_empty() {
                    continue;
                }
                let what = if unit == "N" {
                    "bearing loads"
                } else {
                    "displacements (relative to the base)"
                };
                let mut p = Panel::new(
                    format!("response {what}"),
                    "frequency (Hz)",
                    format!("PSD ({unit})^2/Hz"),
                );
                p.log_y = true;
                p.legend = Legend::Outside;
                for (k, i) in of.iter().enumerate() {
                    p.series.push(
                        Series::line(
                            Some(chans[*i].0.name.clone()),
                            grid_hz
                                .iter()
                                .zip(&r.psd[*i])
                                .map(|(f, g)| (*f, g * per_hz))
                                .collect(),
                            plot::color(k),
                        )
                        .width(2)
                        .dash_index(k),
                    );
                }
                panels.push(p);
            }
            let fig = Figure::column(
                Some(format!(
                    "Random response \"{}\" to excitations[{}]",
                    self.name, self.excitation
                )),
                panels,
                (1100, 380),
            );
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotor whose left bearing has full, cross-coupled `k` and `c` (a fluid-film bearing's
    /// eight coefficients) and a linear, diagonal right bearing.
    const ROTOR: &str = r#"
type = "rigid_rotor"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
center_of_mass = [0.0, 0.0, 0.33]
speed_rpm = 3000.0
bearings = [
  { name = "left", position = -0.33, law = { type = "linear", k = [[1.0e8, 2.0e7, 0.0], [-3.0e7, 1.5e8, 0.0], [0.0, 0.0, 1.0e8]], c = [[4.0e5, 5.0e4, 0.0], [6.0e4, 7.0e5, 0.0], [0.0, 0.0, 0.0]] } },
  { name = "right", position = 0.67, law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] } },
]
"#;

    #[test]
    fn bearing_load_channels_carry_the_eight_coefficients() {
        let config: Box<dyn whirl_core::ModelConfig> = toml::from_str(ROTOR).unwrap();
        let model = whirl_core::build_model(config.as_ref(), &[]).unwrap();
        let chans = channels(model.as_ref());
        let points = whirl_core::reported_points(model.as_ref());
        let left = points.iter().find(|p| p.name == "left").unwrap();
        let comb = |a: f64, b: f64| -> Vec<f64> {
            left.x_row
                .iter()
                .zip(&left.y_row)
                .map(|(x, y)| a * x + b * y)
                .collect()
        };
        let get = |n: &str| chans.iter().find(|(c, _)| c.name == n).unwrap();
        let (fx, unit) = get("fx_left");
        assert_eq!(*unit, "N");
        assert_eq!(fx.rows, vec![comb(1.0e8, 2.0e7)]);
        assert_eq!(fx.velocity_rows, vec![comb(4.0e5, 5.0e4)]);
        let (fy, _) = get("fy_left");
        assert_eq!(fy.rows, vec![comb(-3.0e7, 1.5e8)]);
        assert_eq!(fy.velocity_rows, vec![comb(6.0e4, 7.0e5)]);
        // The undamped right bearing: a zero velocity part.
        let (fr, _) = get("fx_right");
        assert!(fr.velocity_rows[0].iter().all(|v| *v == 0.0));
        assert!(fr.rows[0].iter().any(|v| *v != 0.0));
    }
}
