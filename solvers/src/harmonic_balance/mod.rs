//! Harmonic balance (HB) for any [`Model`] whose forcing and time-varying matrices are periodic:
//! steady-state periodic solutions, their continuation in a parameter, and their stability.
//!
//! # The method
//!
//! The periodic solution with fundamental `w` is sought as the truncated Fourier series
//!
//! ```text
//! q(t) = c_0 + sum_{k=1..H} a_k cos(k w t) + b_k sin(k w t)
//! ```
//!
//! and the equation of motion `M q'' + (C + G) q' + K q + f_nl(q, q', t) = F(t)` is projected on
//! the same 2H + 1 functions (Galerkin). Linear time-invariant terms are assembled directly in the
//! frequency domain; forcing, time-varying matrices (base rotation: D_b(t), K_b(t)) and nonlinear
//! forces by alternating frequency-time (AFT): inverse DFT to N samples over one period,
//! evaluate the model, DFT back. The Jacobian is exact, through the same path from the model's
//! Jacobians ([`aft`]). Newton solves a point ([`newton`]); pseudo-arc-length continuation
//! follows a branch through turning points ([`continuation`]); Hill's method gives the Floquet
//! exponents and the stability of each point ([`stability`]).
//!
//! - The fundamental is given (`fundamental_hz`) or is the common divisor of the excitation
//!   frequencies ([`fundamental`]): spin 870 rpm with base 290 rpm gives 290 rpm.
//!   Incommensurate frequencies are rejected, naming them.
//! - Samples: by default the smallest N that is alias-free: `N >= 4H + 1` for a (cubic)
//!   nonlinear model, `N > 2H + p` for time-varying matrices with harmonics up to p (measured),
//!   `N > H + p_F` for forcing with harmonics up to p_F.
//! - H = 1 on a linear time-invariant model is exactly the linear steady-state harmonic
//!   response of `whirl_core::analysis::harmonic`.
//!
//! # Cost
//!
//! Per continuation point (see [`continuation`]): one Jacobian by AFT at the predicted point,
//! a residual per corrector iteration (mostly one: the cubic predictor lands close) plus one
//! for `dR/dlambda`, each after an in-place parameter move, and one LU of each uncoupled block
//! that moves per iteration (the tangent reuses the last); then the amplitudes (one
//! trigonometric series per DOF and orbit point, maximized by sampling and Newton). With
//! `stability`, Hill's method runs at every point ([`stability`]): one more residual and
//! Jacobian, the Hill matrices, and the eigenvalues of the companion matrix block by block over
//! the uncoupled groups of unknowns. Measured on the fold case of `benches/benches/hb_fold.rs`
//! (n = 5, H = 5, 190 points; a shared 2-core machine): ~12 us per point without stability
//! (190 k instructions), ~60 us with (the Hill pass on two threads). Parameter moves, the
//! harmonic loads and the sources allocate nothing ([`Model::harmonic_loads_into`]).
//!
//! # Entry points
//!
//! [`solve`] (one point at the model's own parameters), [`run`] (a point or a continuation, as
//! [`HarmonicBalanceParams`] says), and [`HbSolution::csv`] / [`HbSolution::harmonics_csv`] for
//! the `<name>.csv` and `<name>_harmonics.csv` outputs.

pub mod aft;
pub mod continuation;
pub mod fundamental;
pub mod linsolve;
pub mod newton;
pub mod stability;

use aft::{Basis, HbSystem};
use continuation::{
    ExcitationFrequencyFamily, NamedParameterFamily, ParameterFamily, SpeedFamily, Tracker,
};
use linsolve::LuKind;
use serde::{Deserialize, Serialize};
use whirl_core::budget::{Budget, CSV_BYTES_PER_NUMBER};
use whirl_core::{units, Error, Excitation, Model, ModelConfig, OutputPoint, Result};

/// Newton settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonParams {
    /// Converged when `||R|| <= tolerance ||P F||`.
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for NewtonParams {
    fn default() -> Self {
        NewtonParams {
            tolerance: 1e-10,
            max_iterations: 30,
        }
    }
}

/// The continuation parameter: `"speed"` (rpm), `"excitation_frequency"` (Hz), or any
/// other name, one of the model's named parameters ([`Model::parameters`], in its SI unit),
/// moved in place by [`Model::set_parameter`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ContinuationParameter {
    /// The frequency of an excitation (`excitation` index); range in Hz.
    ExcitationFrequency,
    /// The rotor speed (unbalance and `frequency_ratio` excitations follow); range in rpm.
    Speed,
    /// A named parameter of the model (`excitations[0].amplitude`, `eccentricity_a`); range
    /// in its SI unit.
    Named(String),
}

/// A string in the schema: `"speed"`, `"excitation_frequency"` or a parameter name.
impl schemars::JsonSchema for ContinuationParameter {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "ContinuationParameter".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({ "type": "string" })
    }
}

impl Serialize for ContinuationParameter {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for ContinuationParameter {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Ok(match s.as_str() {
            "speed" => ContinuationParameter::Speed,
            "excitation_frequency" => ContinuationParameter::ExcitationFrequency,
            _ => ContinuationParameter::Named(s),
        })
    }
}

/// A parameter name and SI unit as a CSV column name: every run of characters other than
/// ASCII letters and digits becomes one `_` (`excitations[0].amplitude` ->
/// `excitations_0_amplitude`), then `_<unit>` with `/` read as `per` (`N/m` -> `N_per_m`;
/// none for the dimensionless `-`).
pub fn parameter_column(name: &str, unit: &str) -> String {
    let clean = |s: &str| {
        let mut out = String::new();
        for c in s.chars() {
            if c.is_ascii_alphanumeric() {
                out.push(c);
            } else if !out.ends_with('_') {
                out.push('_');
            }
        }
        out.trim_matches('_').to_string()
    };
    let unit = clean(&unit.replace('/', " per "));
    let name = clean(name);
    if unit.is_empty() {
        name
    } else {
        format!("{name}_{unit}")
    }
}

impl ContinuationParameter {
    /// The config spelling.
    pub fn name(&self) -> &str {
        match self {
            ContinuationParameter::ExcitationFrequency => "excitation_frequency",
            ContinuationParameter::Speed => "speed",
            ContinuationParameter::Named(n) => n,
        }
    }
    /// A value in config units (Hz, rpm, or the named parameter's SI unit) to SI.
    pub fn to_si(&self, v: f64) -> f64 {
        match self {
            ContinuationParameter::ExcitationFrequency => units::hz_to_rad_s(v),
            ContinuationParameter::Speed => units::rpm_to_rad_s(v),
            ContinuationParameter::Named(_) => v,
        }
    }
    /// SI to config units.
    pub fn to_user(&self, v: f64) -> f64 {
        match self {
            ContinuationParameter::ExcitationFrequency => units::rad_s_to_hz(v),
            ContinuationParameter::Speed => units::rad_s_to_rpm(v),
            ContinuationParameter::Named(_) => v,
        }
    }
    /// The CSV column name: `frequency_hz`, `speed_rpm`, or [`parameter_column`] of the name
    /// and the model's unit for it.
    pub fn column(&self, model: &dyn Model) -> String {
        match self {
            ContinuationParameter::ExcitationFrequency => "frequency_hz".into(),
            ContinuationParameter::Speed => "speed_rpm".into(),
            ContinuationParameter::Named(n) => parameter_column(n, self.unit(model)),
        }
    }
    /// The unit of the values in the config and the outputs.
    pub fn unit(&self, model: &dyn Model) -> &'static str {
        match self {
            ContinuationParameter::ExcitationFrequency => "Hz",
            ContinuationParameter::Speed => "rpm",
            ContinuationParameter::Named(n) => model
                .parameters()
                .iter()
                .find(|p| &p.name == n)
                .map_or("-", |p| p.unit),
        }
    }
    /// A plot axis label: `rotor speed (rpm)`, `excitations[0].amplitude (N)`.
    pub fn label(&self, model: &dyn Model) -> String {
        match self {
            ContinuationParameter::ExcitationFrequency => "excitation frequency (Hz)".into(),
            ContinuationParameter::Speed => "rotor speed (rpm)".into(),
            ContinuationParameter::Named(n) => format!("{n} ({})", self.unit(model)),
        }
    }
    /// Refuses what `model` cannot follow, naming `field` (`continuation.parameter`): a speed
    /// continuation without the rotor capability, a name that is not one of the model's
    /// parameters (listing them).
    pub fn check(&self, field: &str, model: &dyn Model) -> Result<()> {
        match self {
            ContinuationParameter::Speed => {
                if model.rotor().is_none() {
                    return Err(Error::invalid(
                        field,
                        "a continuation in the speed needs a rotor model; this model does not spin (continue in one of its parameters instead)",
                    ));
                }
                Ok(())
            }
            ContinuationParameter::ExcitationFrequency => Ok(()),
            ContinuationParameter::Named(n) => {
                let known = model.parameters();
                if known.iter().any(|p| &p.name == n) {
                    Ok(())
                } else {
                    Err(whirl_core::model::unknown_parameter(field, n, &known))
                }
            }
        }
    }
}

fn default_max_points() -> usize {
    2000
}
fn default_corrector_iterations() -> usize {
    10
}

/// `continuation = { ... }` of a `harmonic_balance` analysis: pseudo-arc-length continuation.
///
/// Steps are arc lengths in the scaled space (coefficients / their largest starting value,
/// parameter / range), given in parameter units: away from resonances one step moves the
/// parameter by about `step`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct ContinuationParams {
    /// "speed" (range in rpm; unbalance and frequency_ratio excitations follow),
    /// "excitation_frequency" (range in Hz) or the name of one of the model's parameters (`whirl
    /// check` lists them when the name is unknown; range in its SI unit, e.g.
    /// "excitations[0].amplitude" in N)
    pub parameter: ContinuationParameter,
    /// index into [[excitations]] of the excitation whose frequency is the parameter
    #[serde(default)]
    pub excitation: usize,
    /// start of the range: Hz (excitation_frequency), rpm (speed) or the named parameter's SI
    /// unit
    #[schemars(extend("x-unit" = "Hz, rpm or SI"))]
    pub start: f64,
    /// end of the range, same unit (below start to continue downwards)
    #[schemars(extend("x-unit" = "Hz, rpm or SI"))]
    pub stop: f64,
    /// initial arc-length step, > 0, same unit
    #[schemars(extend("x-unit" = "Hz, rpm or SI"))]
    pub step: f64,
    /// smallest step before the continuation is stuck
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz, rpm or SI", "x-default" = "step / 1000"))]
    pub min_step: Option<f64>,
    /// largest step
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz, rpm or SI", "x-default" = "10 step"))]
    pub max_step: Option<f64>,
    /// most points (times the speeds); they must fit in --max-output-mb
    #[serde(default = "default_max_points")]
    pub max_points: usize,
    /// Newton iterations of one corrector before the step is halved
    #[serde(default = "default_corrector_iterations")]
    pub corrector_iterations: usize,
}

impl ContinuationParams {
    pub fn min_step(&self) -> f64 {
        self.min_step.unwrap_or(self.step / 1000.0)
    }
    pub fn max_step(&self) -> f64 {
        self.max_step.unwrap_or(self.step * 10.0)
    }
}

fn default_max_denominator() -> u32 {
    16
}
fn default_true() -> bool {
    true
}
fn default_tolerance() -> f64 {
    NewtonParams::default().tolerance
}
fn default_iterations() -> usize {
    NewtonParams::default().max_iterations
}

/// The parameters of a `harmonic_balance` analysis (a `[[analyses]]` entry).
///
/// ```toml
/// [[analyses]]
/// name = "fold"
/// type = "harmonic_balance"
/// harmonics = 5
/// samples = 32                # optional; default the alias-free minimum
/// continuation = { parameter = "excitation_frequency", excitation = 0, start = 25.0, stop = 40.0, step = 0.1 }
/// # continuation = { parameter = "excitations[0].amplitude", start = 1.0, stop = 100.0, step = 1.0 }  # N
/// # speeds_rpm = [0.0, 1500.0, 3000.0]   # the same at each speed, in parallel (run_speeds)
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HarmonicBalanceParams {
    /// H >= 1, the highest harmonic of the fundamental
    pub harmonics: usize,
    /// N, AFT samples per period, >= 2H + 1; the AFT workspace must fit in --max-output-mb
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "alias-free minimum"))]
    pub samples: Option<usize>,
    /// the fundamental frequency
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "common divisor of the excitation frequencies"))]
    pub fundamental_hz: Option<f64>,
    /// largest denominator q of a frequency ratio p/q still called commensurate
    #[serde(default = "default_max_denominator")]
    pub max_denominator: u32,
    /// Newton converged when ||R|| <= newton_tolerance ||P F||
    #[serde(default = "default_tolerance")]
    pub newton_tolerance: f64,
    /// Newton iteration cap
    #[serde(default = "default_iterations")]
    pub newton_iterations: usize,
    /// Hill's-method stability of each point
    #[serde(default = "default_true")]
    pub stability: bool,
    /// pseudo-arc-length continuation, an inline table (fields below)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none (a single point)"))]
    pub continuation: Option<ContinuationParams>,
    /// a list of rotor speeds (a rotor model): the point, or the continuation (not in the speed), at
    /// each, in parallel; the tables get a leading speed_rpm column (points: one curve over the
    /// speeds), the plot a curve per speed
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "the model's speed"))]
    pub speeds_rpm: Option<Vec<f64>>,
    /// solve on a reduced model: { modes = N, static_correction = true } (Craig-Bampton on the
    /// nonlinear bearings' DOFs, docs/reduction.md); amplitudes at the output points stay
    /// physical, summary.json reports the error against the full model. The analysis plugin
    /// applies it (a library caller wraps the model in `whirl_core::reduction::Reduced`)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none (the full model)"))]
    pub reduction: Option<whirl_core::reduction::ReductionConfig>,
}

impl HarmonicBalanceParams {
    /// `harmonics = H`, everything else default (a single point).
    pub fn new(harmonics: usize) -> Self {
        HarmonicBalanceParams {
            harmonics,
            samples: None,
            fundamental_hz: None,
            max_denominator: default_max_denominator(),
            newton_tolerance: default_tolerance(),
            newton_iterations: default_iterations(),
            stability: true,
            continuation: None,
            speeds_rpm: None,
            reduction: None,
        }
    }

    pub fn newton(&self) -> NewtonParams {
        NewtonParams {
            tolerance: self.newton_tolerance,
            max_iterations: self.newton_iterations,
        }
    }

    /// Checks every field; errors name the field.
    pub fn validate(&self) -> Result<()> {
        if self.harmonics == 0 {
            return Err(Error::invalid(
                "harmonics",
                "must be >= 1 (H = 0 is only the static solution)",
            ));
        }
        if self.harmonics > 200 {
            return Err(Error::invalid(
                "harmonics",
                format!("{} is too many (at most 200)", self.harmonics),
            ));
        }
        if let Some(n) = self.samples {
            if n < 2 * self.harmonics + 1 {
                return Err(Error::invalid(
                    "samples",
                    format!(
                        "{n} samples cannot resolve H = {} harmonics: at least 2H + 1 = {} are needed",
                        self.harmonics,
                        2 * self.harmonics + 1
                    ),
                ));
            }
        }
        if let Some(f) = self.fundamental_hz {
            whirl_core::error::require_positive("fundamental_hz", f)?;
        }
        if self.max_denominator == 0 {
            return Err(Error::invalid("max_denominator", "must be >= 1"));
        }
        whirl_core::error::require_positive("newton_tolerance", self.newton_tolerance)?;
        if self.newton_iterations == 0 {
            return Err(Error::invalid("newton_iterations", "must be >= 1"));
        }
        if let Some(speeds) = &self.speeds_rpm {
            if speeds.is_empty() {
                return Err(Error::invalid("speeds_rpm", "give at least one speed"));
            }
            whirl_core::error::require_finite("speeds_rpm", speeds)?;
            if let Some(v) = speeds.iter().find(|v| **v < 0.0) {
                return Err(Error::invalid(
                    "speeds_rpm",
                    format!("{v} rpm: speeds are magnitudes (>= 0); the spin sense is the model's"),
                ));
            }
            if self
                .continuation
                .as_ref()
                .is_some_and(|c| c.parameter == ContinuationParameter::Speed)
            {
                return Err(Error::invalid(
                    "speeds_rpm",
                    "a continuation in the speed already covers the speeds: give one or the other",
                ));
            }
        }
        if let Some(c) = &self.continuation {
            let f = |s: &str| format!("continuation.{s}");
            whirl_core::error::require_finite(&f("start"), &[c.start])?;
            whirl_core::error::require_finite(&f("stop"), &[c.stop])?;
            if c.parameter == ContinuationParameter::ExcitationFrequency {
                whirl_core::error::require_positive(&f("start"), c.start)?;
                whirl_core::error::require_positive(&f("stop"), c.stop)?;
            }
            if c.start == c.stop {
                return Err(Error::invalid(f("stop"), "must differ from start"));
            }
            whirl_core::error::require_positive(&f("step"), c.step)?;
            whirl_core::error::require_positive(&f("min_step"), c.min_step())?;
            whirl_core::error::require_positive(&f("max_step"), c.max_step())?;
            if c.min_step() > c.step || c.step > c.max_step() {
                return Err(Error::invalid(
                    f("step"),
                    format!(
                        "need min_step <= step <= max_step, got {} <= {} <= {}",
                        c.min_step(),
                        c.step,
                        c.max_step()
                    ),
                ));
            }
            if c.max_points < 2 {
                return Err(Error::invalid(f("max_points"), "must be >= 2"));
            }
            if c.corrector_iterations == 0 {
                return Err(Error::invalid(f("corrector_iterations"), "must be >= 1"));
            }
        }
        Ok(())
    }
}

impl HarmonicBalanceParams {
    /// Refuses a run whose AFT workspace or solution does not fit in `budget`, before anything
    /// is allocated (errors name `samples` or `continuation.max_points`). Estimates for a model
    /// with n DOFs, p orbit points and H harmonics:
    ///
    /// - per AFT sample: the basis and its derivative at the sample (`2 (2H + 1)` numbers),
    ///   q, q', f_nl (`3 n`) and the two Jacobians (`2 n^2`), 8 bytes each
    ///   ([`aft`]'s buffers);
    /// - per solution point (at most `max_points` per speed, 1 without a continuation): its
    ///   coefficients, amplitudes and harmonic amplitudes (8 bytes each) and the two CSV tables'
    ///   numbers (`n (H + 2) + p + 4` and `n (2H + 1) + 2`), formatted in memory and written
    ///   (72 bytes each).
    pub fn check_budget(&self, model: &dyn Model, budget: &Budget) -> Result<()> {
        let n = model.ndof() as u64;
        let p = whirl_core::reported_points(model).len() as u64;
        let h = self.harmonics as u64;
        if let Some(ns) = self.samples {
            budget.check(
                "samples",
                "AFT samples",
                ns as f64,
                8 * (2 * (2 * h + 1) + 3 * n + 2 * n * n),
            )?;
        }
        let per_point = 8 * (n * (2 * h + 1) + n + p + 2 * (h + 1))
            + 3 * CSV_BYTES_PER_NUMBER * (n * (h + 2) + p + 4 + n * (2 * h + 1) + 2);
        let speeds = self.speeds_rpm.as_ref().map_or(1, Vec::len) as f64;
        match &self.continuation {
            Some(c) => budget.check(
                "continuation.max_points",
                "solution points",
                c.max_points as f64 * speeds,
                per_point,
            ),
            None => budget.check("speeds_rpm", "solution points", speeds, per_point),
        }
    }
}

/// One solution: a continuation point or the single point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HbPoint {
    /// The parameter (rad/s: speed or excitation frequency; the speed for a single point).
    pub parameter: f64,
    /// The fundamental w (rad/s).
    pub fundamental: f64,
    /// `[c_0; a_1; b_1; ...; a_H; b_H]`, n per block (m, rad).
    pub coefficients: Vec<f64>,
    /// max over the period of |q_i(t)| per DOF.
    pub dof_amplitude: Vec<f64>,
    /// max over the period of sqrt(x^2 + y^2) per orbit point (disk, bearings): static offset
    /// (a gravity sag) included, what a clearance is checked against.
    pub orbit_amplitude: Vec<f64>,
    /// The same with the static part `c_0` removed: the vibration amplitude about the orbit's
    /// centre (as `harmonic_response`'s `amax_vibration_m`).
    pub orbit_vibration_amplitude: Vec<f64>,
    /// `harmonic_amplitude[i][k] = sqrt(a_k^2 + b_k^2)` of DOF i (k = 0: |c_0|).
    pub harmonic_amplitude: Vec<Vec<f64>>,
    /// Hill's method; `None` when stability was not asked for.
    pub stable: Option<bool>,
    /// `exp(max Re(s) T)`, the largest |Floquet multiplier|; `None` when stability was not
    /// asked for, and when it overflows a double (a growth by more than 1e308 per period:
    /// [`HbPoint::leading_exponent`] has it).
    pub leading_multiplier: Option<f64>,
    /// `max Re(s)` (1/s), the real part of the leading Floquet exponent: always finite when
    /// stability was computed.
    pub leading_exponent: Option<f64>,
    /// `|Im s|` of that leading exponent (rad/s, in `[0, w/2]`): 0 for a real Floquet
    /// multiplier above +1 (a fold or a branch point), `w/2` for one below -1 (period
    /// doubling), in between for a complex pair (Neimark-Sacker); `None` when stability was
    /// not asked for.
    pub leading_exponent_imag: Option<f64>,
    pub newton_iterations: usize,
}

impl HbPoint {
    /// q(t) at time `t` (s) into `q`.
    pub fn response(&self, t: f64, q: &mut [f64]) {
        let h = self.harmonic_amplitude.first().map_or(0, |v| v.len() - 1);
        aft::evaluate(q.len(), h, &self.coefficients, self.fundamental * t, q);
    }
}

/// The result of a `harmonic_balance` analysis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HbSolution {
    /// `None` for a single point.
    pub parameter: Option<ContinuationParameter>,
    /// The CSV column of the parameter ([`ContinuationParameter::column`]; `speed_rpm` for a
    /// single point).
    pub parameter_column: String,
    /// Its plot axis label ([`ContinuationParameter::label`]).
    pub parameter_label: String,
    pub harmonics: usize,
    pub samples: usize,
    pub dof_names: Vec<String>,
    pub orbit_points: Vec<String>,
    /// The periodic sources and their multiples of the fundamental (at the first point).
    pub sources: Vec<(String, u32)>,
    pub points: Vec<HbPoint>,
    /// Indices i with a turning point (fold) between points i - 1 and i.
    pub turning_points: Vec<usize>,
    /// The turning points refined (one per entry of `turning_points`, in its order).
    pub folds: Vec<TurningPoint>,
    /// False when a continuation ran out of `max_points`.
    pub complete: bool,
    pub notes: Vec<String>,
}

/// A turning point (fold) of a continuation, located between two computed points by the sign
/// change of the tangent's parameter component and refined to where it vanishes
/// ([`continuation::Fold`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TurningPoint {
    /// The computed point just past the fold (its entry of [`HbSolution::turning_points`]).
    pub index: usize,
    /// False when the refinement did not reach its tolerance (a note says so).
    pub refined: bool,
    /// The solution at the fold: parameter, fundamental, amplitudes (no stability: a Floquet
    /// multiplier is exactly 1 there).
    pub point: HbPoint,
}

/// A CSV table: header and rows, already formatted.
#[derive(Clone, Debug, PartialEq)]
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl std::fmt::Display for Csv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.header.join(","))?;
        for r in &self.rows {
            writeln!(f, "{}", r.join(","))?;
        }
        Ok(())
    }
}

fn num(v: f64) -> String {
    format!("{v:.12e}")
}

impl HbSolution {
    fn param_column(&self) -> (&str, ContinuationParameter) {
        let p = self
            .parameter
            .clone()
            .unwrap_or(ContinuationParameter::Speed);
        (&self.parameter_column, p)
    }

    /// `<name>.csv`: the parameter (`frequency_hz`, `speed_rpm` or the named parameter's
    /// column, [`parameter_column`]), `amp_<dof>` per DOF, `amax_<point>` per output point,
    /// `<dof>_h<k>` per DOF (k = 0..H), `stable` (1/0,
    /// empty if not computed), `leading_multiplier` (empty if not computed or beyond 1e308),
    /// `leading_exponent_1_s` (max Re s, 1/s; empty if not computed).
    pub fn csv(&self) -> Csv {
        let (col, p) = self.param_column();
        let mut header = vec![col.to_string()];
        header.extend(self.dof_names.iter().map(|d| format!("amp_{d}")));
        header.extend(self.orbit_points.iter().map(|d| format!("amax_{d}")));
        header.extend(
            self.orbit_points
                .iter()
                .map(|d| format!("amax_vibration_{d}")),
        );
        for d in &self.dof_names {
            header.extend((0..=self.harmonics).map(|k| format!("{d}_h{k}")));
        }
        header.push("stable".into());
        header.push("leading_multiplier".into());
        header.push("leading_exponent_1_s".into());
        let rows = self
            .points
            .iter()
            .map(|pt| {
                let mut r = vec![num(p.to_user(pt.parameter))];
                r.extend(pt.dof_amplitude.iter().map(|v| num(*v)));
                r.extend(pt.orbit_amplitude.iter().map(|v| num(*v)));
                r.extend(pt.orbit_vibration_amplitude.iter().map(|v| num(*v)));
                for h in &pt.harmonic_amplitude {
                    r.extend(h.iter().map(|v| num(*v)));
                }
                r.push(pt.stable.map_or(String::new(), |s| (s as u8).to_string()));
                r.push(pt.leading_multiplier.map_or(String::new(), num));
                r.push(pt.leading_exponent.map_or(String::new(), num));
                r
            })
            .collect();
        Csv { header, rows }
    }

    /// `<name>_harmonics.csv`: parameter, `fundamental_hz`, then per DOF `<dof>_c0`, `<dof>_a1`,
    /// `<dof>_b1`, ..., `<dof>_bH` (the raw coefficients, m or rad).
    pub fn harmonics_csv(&self) -> Csv {
        let (col, p) = self.param_column();
        let n = self.dof_names.len();
        let mut header = vec![col.to_string(), "fundamental_hz".to_string()];
        for d in &self.dof_names {
            header.push(format!("{d}_c0"));
            for k in 1..=self.harmonics {
                header.push(format!("{d}_a{k}"));
                header.push(format!("{d}_b{k}"));
            }
        }
        let rows = self
            .points
            .iter()
            .map(|pt| {
                let mut r = vec![
                    num(p.to_user(pt.parameter)),
                    num(units::rad_s_to_hz(pt.fundamental)),
                ];
                for i in 0..n {
                    for b in 0..2 * self.harmonics + 1 {
                        r.push(num(pt.coefficients[b * n + i]));
                    }
                }
                r
            })
            .collect();
        Csv { header, rows }
    }
}

/// The value and first two theta-derivatives of the scalar trigonometric series
/// `c[0] + sum_k c[2k-1] cos(k theta) + c[2k] sin(k theta)` (one `sin_cos`, the multiples by
/// the angle-addition recurrence).
fn series3(c: &[f64], theta: f64) -> (f64, f64, f64) {
    let (s1, c1) = theta.sin_cos();
    let (mut ck, mut sk) = (1.0, 0.0);
    let (mut v, mut d1, mut d2) = (c[0], 0.0, 0.0);
    for k in 1..=c.len() / 2 {
        (ck, sk) = (ck * c1 - sk * s1, sk * c1 + ck * s1);
        let (a, b, kf) = (c[2 * k - 1], c[2 * k], k as f64);
        v += a * ck + b * sk;
        d1 += kf * (b * ck - a * sk);
        d2 -= kf * kf * (a * ck + b * sk);
    }
    (v, d1, d2)
}

/// max over one period of the magnitude of one series (`cs.len() == 1`) or of the planar
/// vector of two (`sqrt(u^2 + v^2)`), each as in [`series3`] (2H + 1 coefficients): sampled at
/// `samples` points (`table[j * H + k - 1] = (cos k theta_j, sin k theta_j)`), then refined by Newton on the derivative of the squared
/// magnitude from the best sample (converges to round-off in theta in a few steps), with golden
/// section on `[best - dt, best + dt]` (to ~1e-12 relative in theta) as the fallback when
/// Newton leaves that bracket or the curvature is not that of a maximum.
fn max_magnitude(samples: usize, cs: &[&[f64]], table: &[(f64, f64)]) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let dt = tau / samples as f64;
    let h = cs[0].len() / 2;
    if cs.iter().all(|c| c.iter().all(|v| *v == 0.0)) {
        return 0.0;
    }
    let sq = |th: f64| {
        cs.iter()
            .map(|c| {
                let (v, d1, d2) = series3(c, th);
                (v * v, 2.0 * v * d1, 2.0 * (d1 * d1 + v * d2))
            })
            .fold((0.0, 0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2))
    };
    let (mut best, mut jbest) = (f64::NEG_INFINITY, 0);
    for j in 0..samples {
        let v: f64 = cs
            .iter()
            .map(|c| {
                let mut v = c[0];
                for (k, (ck, sk)) in table[j * h..(j + 1) * h].iter().enumerate() {
                    v += c[2 * k + 1] * ck + c[2 * k + 2] * sk;
                }
                v * v
            })
            .sum();
        if v > best {
            best = v;
            jbest = j;
        }
    }
    if best == 0.0 {
        // A trigonometric polynomial of degree <= 2H zero at more than 4H samples is zero.
        return 0.0;
    }
    let arg = jbest as f64 * dt;
    // Newton on d/dtheta |.|^2 = 0.
    let mut th = arg;
    let mut newton = None;
    for _ in 0..20 {
        let (_, g, c) = sq(th);
        if !(c < 0.0) {
            break;
        }
        let step = g / c;
        th -= step;
        if (th - arg).abs() > dt {
            break;
        }
        if step.abs() <= 1e-14 * tau {
            newton = Some(sq(th).0);
            break;
        }
    }
    let refined = newton.unwrap_or_else(|| {
        let f = |th: f64| sq(th).0;
        let (mut a, mut b) = (arg - dt, arg + dt);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..60 {
            if fc > fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = f(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = f(d);
            }
        }
        fc.max(fd)
    });
    best.max(refined).sqrt()
}

/// Amplitudes of a solution (see [`HbPoint`]).
/// The phases at which [`make_point`] searches the amplitudes: `(cos k theta_j, sin k theta_j)`
/// for k = 1..H at `samples` phases (`16 H + 1`, at least 64); built once per run.
struct PhaseTable {
    harmonics: usize,
    samples: usize,
    table: Vec<(f64, f64)>,
}

impl PhaseTable {
    fn new(h: usize) -> Self {
        let ns = (16 * h + 1).max(64);
        let base: Vec<(f64, f64)> = (0..ns)
            .map(|r| {
                let (s, c) = (2.0 * std::f64::consts::PI * r as f64 / ns as f64).sin_cos();
                (c, s)
            })
            .collect();
        let table = (0..ns * h)
            .map(|i| base[((i % h + 1) * (i / h)) % ns])
            .collect();
        PhaseTable {
            harmonics: h,
            samples: ns,
            table,
        }
    }
}

fn make_point(
    n: usize,
    phases: &PhaseTable,
    orbit: &[OutputPoint],
    parameter: f64,
    fundamental: f64,
    x: Vec<f64>,
    iterations: usize,
) -> HbPoint {
    let (h, ns, table) = (phases.harmonics, phases.samples, &phases.table);
    let nb = 2 * h + 1;
    let dot = |row: &[f64], b: usize| {
        row.iter()
            .zip(&x[b * n..(b + 1) * n])
            .map(|(a, c)| a * c)
            .sum::<f64>()
    };
    // One buffer for the series searched (a DOF's, or an orbit point's x and y).
    let mut buf = vec![0.0; 2 * nb];
    let dof_amplitude = (0..n)
        .map(|i| {
            for (b, v) in buf[..nb].iter_mut().enumerate() {
                *v = x[b * n + i];
            }
            max_magnitude(ns, &[&buf[..nb]], table)
        })
        .collect();
    // Per orbit point: with the static part, then without it (c_0 of x and y set to 0).
    let (orbit_amplitude, orbit_vibration_amplitude) = orbit
        .iter()
        .map(|p| {
            let (cx, cy) = buf.split_at_mut(nb);
            for b in 0..nb {
                cx[b] = dot(&p.x_row, b);
                cy[b] = dot(&p.y_row, b);
            }
            let total = max_magnitude(ns, &[cx, cy], table);
            cx[0] = 0.0;
            cy[0] = 0.0;
            (total, max_magnitude(ns, &[cx, cy], table))
        })
        .unzip();
    let harmonic_amplitude = (0..n)
        .map(|i| {
            (0..=h)
                .map(|k| {
                    if k == 0 {
                        x[i].abs()
                    } else {
                        x[(2 * k - 1) * n + i].hypot(x[2 * k * n + i])
                    }
                })
                .collect()
        })
        .collect();
    HbPoint {
        parameter,
        fundamental,
        coefficients: x,
        dof_amplitude,
        orbit_amplitude,
        orbit_vibration_amplitude,
        harmonic_amplitude,
        stable: None,
        leading_multiplier: None,
        leading_exponent: None,
        leading_exponent_imag: None,
        newton_iterations: iterations,
    }
}

/// The alias-free sample count (see the module doc) for `model` at fundamental `omega`.
pub fn default_samples(model: &dyn Model, harmonics: usize, omega: f64) -> usize {
    let (pm, pf) = aft::bandwidth(model, omega);
    let mut n = 2 * harmonics + 1;
    if !model.is_linear() {
        n = n.max(4 * harmonics + 1);
    }
    if pm > 0 {
        n = n.max(2 * harmonics + pm + 1);
    }
    n.max(harmonics + pf + 1)
}

/// Checks H against the excitation multiples and sets up the discretization.
fn setup(
    model: &dyn Model,
    params: &HarmonicBalanceParams,
) -> Result<(fundamental::Fundamental, Basis)> {
    params.validate()?;
    // The library's own guard: what cannot be addressed at all (callers with a memory limit,
    // the CLI's --max-output-mb, call check_budget with it first).
    params.check_budget(
        model,
        &Budget {
            max_bytes: isize::MAX as u64,
        },
    )?;
    let f = fundamental::fundamental(
        &fundamental::sources(model)?,
        params.fundamental_hz.map(units::hz_to_rad_s),
        params.max_denominator,
    )?;
    if let Some((s, &m)) = f
        .sources
        .iter()
        .zip(&f.multiples)
        .find(|(_, &m)| m as usize > params.harmonics)
    {
        return Err(Error::invalid(
            "harmonics",
            format!(
                "H = {} is below the harmonic {m} at which {} ({:.6} Hz) excites, with fundamental \
                 {:.6} Hz: raise harmonics to at least {m}",
                params.harmonics,
                s.name,
                units::rad_s_to_hz(s.omega),
                units::rad_s_to_hz(f.omega)
            ),
        ));
    }
    let minimum = default_samples(model, params.harmonics, f.omega);
    let samples = match params.samples {
        None => minimum,
        Some(n) if n < minimum => {
            return Err(Error::invalid(
                "samples",
                format!(
                    "{n} samples alias for H = {}: this model needs at least {minimum} \
                     (4H + 1 for cubic nonlinear forces, 2H + p + 1 for time-varying matrices \
                     with harmonics up to p)",
                    params.harmonics
                ),
            ))
        }
        Some(n) => n,
    };
    Ok((f, Basis::new(params.harmonics, samples)))
}

/// The linear solution `A(w)^-1 P F` (the nonlinear forces dropped): the starting guess.
fn linear_guess(sys: &mut HbSystem) -> Result<Vec<f64>> {
    let nd = sys.size();
    let mut a = sys.linear_part().to_owned();
    let mut x = sys.forcing().to_vec();
    let mut lu = linsolve::Lu::new(nd, LuKind::Auto);
    if !lu.solve_in_place(a.as_mut(), &mut x) {
        return Err(Error::numerical(
            "harmonic_balance",
            "the linear dynamic stiffness is singular (an undamped resonance at a harmonic of \
             the fundamental)",
        ));
    }
    Ok(x)
}

fn solution_shell(
    model: &dyn Model,
    params: &HarmonicBalanceParams,
    f: &fundamental::Fundamental,
    samples: usize,
) -> HbSolution {
    let parameter = params.continuation.as_ref().map(|c| c.parameter.clone());
    let p = parameter.clone().unwrap_or(ContinuationParameter::Speed);
    HbSolution {
        parameter_column: p.column(model),
        parameter_label: p.label(model),
        parameter,
        harmonics: params.harmonics,
        samples,
        dof_names: model.dof_names().to_vec(),
        orbit_points: whirl_core::reported_points(model)
            .iter()
            .map(|p| p.name.clone())
            .collect(),
        sources: f
            .sources
            .iter()
            .zip(&f.multiples)
            .map(|(s, m)| (s.name.clone(), *m))
            .collect(),
        points: Vec::new(),
        turning_points: Vec::new(),
        folds: Vec::new(),
        complete: true,
        notes: Vec::new(),
    }
}

const STABILITY_TOLERANCE: f64 = 1e-7;

/// The periodic solution of `model` at its own speed and excitations (no continuation; a
/// `continuation` in `params` is ignored). Starts from the linear solution.
pub fn solve(model: &dyn Model, params: &HarmonicBalanceParams) -> Result<HbSolution> {
    solve_from(model, params, None)
}

/// As [`solve`], from the initial guess `guess` (coefficients as in [`HbPoint::coefficients`],
/// e.g. a point of a continuation) instead of the linear solution: picks one of several
/// coexisting solutions.
pub fn solve_from(
    model: &dyn Model,
    params: &HarmonicBalanceParams,
    guess: Option<&[f64]>,
) -> Result<HbSolution> {
    let (f, basis) = setup(model, params)?;
    let samples = basis.samples;
    let mut sys = HbSystem::new(basis, model.clone_box(), f.omega);
    let mut x = match guess {
        Some(g) if g.len() == sys.size() => g.to_vec(),
        Some(g) => {
            return Err(Error::invalid(
                "guess",
                format!("has {} coefficients, the system {}", g.len(), sys.size()),
            ))
        }
        None => linear_guess(&mut sys)?,
    };
    let mut newton = newton::Newton::new(sys.size(), LuKind::Auto);
    let stats = newton.solve(&mut sys, &mut x, &params.newton(), "harmonic_balance")?;
    let mut out = solution_shell(model, params, &f, samples);
    out.parameter = None;
    out.parameter_column = ContinuationParameter::Speed.column(model);
    out.parameter_label = ContinuationParameter::Speed.label(model);
    let mut p = make_point(
        model.ndof(),
        &PhaseTable::new(params.harmonics),
        &whirl_core::reported_points(model),
        model.speed(),
        f.omega,
        x,
        stats.iterations,
    );
    if params.stability {
        let s = stability::hill(&mut sys, &p.coefficients, STABILITY_TOLERANCE)?;
        p.stable = Some(s.stable);
        p.leading_multiplier = s.leading_multiplier;
        p.leading_exponent = Some(s.leading_exponent);
        p.leading_exponent_imag = Some(s.leading_exponent_imag());
    }
    out.points.push(p);
    Ok(out)
}

/// A point or a continuation, as `params` says. `config` (the `[model]` table the model was
/// built from, with `model.excitations()`) is needed for `parameter = "excitation_frequency"`,
/// which rebuilds the model at each frequency.
pub fn run(
    model: &dyn Model,
    config: Option<&dyn ModelConfig>,
    params: &HarmonicBalanceParams,
) -> Result<HbSolution> {
    if params.speeds_rpm.is_some() {
        return Err(Error::invalid(
            "speeds_rpm",
            "a list of speeds gives one solution per speed: run it with run_speeds",
        ));
    }
    let Some(c) = &params.continuation else {
        return solve(model, params);
    };
    params.validate()?;
    c.parameter.check("continuation.parameter", model)?;
    let excitations: Vec<Box<dyn Excitation>> = model.excitations().to_vec();
    let speed_family = SpeedFamily(model);
    let exc_family;
    let named_family;
    let family: &dyn ParameterFamily = match &c.parameter {
        ContinuationParameter::Speed => &speed_family,
        ContinuationParameter::Named(name) => {
            named_family = NamedParameterFamily {
                model,
                name: name.clone(),
            };
            &named_family
        }
        ContinuationParameter::ExcitationFrequency => {
            if c.excitation >= excitations.len() {
                return Err(Error::invalid(
                    "continuation.excitation",
                    format!(
                        "index {} is out of range: the config has {} excitations",
                        c.excitation,
                        excitations.len()
                    ),
                ));
            }
            let config = config.ok_or_else(|| {
                Error::not_applicable(
                    "harmonic_balance",
                    "parameter = \"excitation_frequency\" needs the model config to rebuild the model",
                )
            })?;
            exc_family = ExcitationFrequencyFamily {
                config,
                excitations: &excitations,
                index: c.excitation,
                speed: model.speed(),
            };
            &exc_family
        }
    };
    let (start, stop) = (c.parameter.to_si(c.start), c.parameter.to_si(c.stop));
    let m0 = family.at(start)?;
    let (f, basis) = setup(m0.as_ref(), params)?;
    let samples = basis.samples;
    let sys = HbSystem::new(basis, m0.clone_box(), f.omega);
    let mut tr = Tracker::new(family, f.clone(), sys, start);
    let mut x = linear_guess(&mut tr.sys)?;
    let newton_params = params.newton();
    let mut newton = newton::Newton::new(tr.sys.size(), LuKind::Auto);
    newton.solve(
        &mut tr.sys,
        &mut x,
        &newton_params,
        "harmonic_balance (start)",
    )?;
    let p = c.parameter.clone();
    let branch = continuation::continue_branch(
        &mut tr,
        x,
        start,
        stop,
        c,
        &newton_params,
        &|v| p.to_user(v),
        LuKind::Auto,
    )?;
    let mut out = solution_shell(m0.as_ref(), params, &f, samples);
    out.turning_points = branch.turning_points;
    out.complete = branch.complete;
    out.notes = branch.notes;
    // The points' amplitudes and (with `stability`) Hill's method, in parallel: each point on
    // its own (a system per rayon job, moved to the point's parameter), so the results do not
    // depend on the scheduling; inside `run_speeds` an idle thread takes part of the last
    // curve's pass. Amplitudes alone stay on this thread when they are little work.
    use rayon::prelude::*;
    let orbit = whirl_core::reported_points(m0.as_ref());
    let phases = PhaseTable::new(params.harmonics);
    let n = m0.ndof();
    let point = |bp: continuation::BranchPoint| {
        make_point(
            n,
            &phases,
            &orbit,
            bp.parameter,
            bp.fundamental,
            bp.x,
            bp.iterations,
        )
    };
    out.folds = branch
        .folds
        .into_iter()
        .map(|f| TurningPoint {
            index: f.index,
            refined: f.refined,
            point: make_point(n, &phases, &orbit, f.parameter, f.fundamental, f.x, 0),
        })
        .collect();
    let points: Vec<Result<HbPoint>> = if params.stability {
        let basis = tr.sys.basis.clone();
        branch
            .points
            .into_par_iter()
            .with_min_len(STABILITY_CHUNK)
            .map_init(
                || {
                    let sys = HbSystem::new(basis.clone(), m0.clone_box(), f.omega);
                    Tracker::new(family, f.clone(), sys, start)
                },
                |tr, bp| {
                    let mut pt = point(bp);
                    tr.set(pt.parameter)?;
                    let s = stability::hill(&mut tr.sys, &pt.coefficients, STABILITY_TOLERANCE)?;
                    pt.stable = Some(s.stable);
                    pt.leading_multiplier = s.leading_multiplier;
                    pt.leading_exponent = Some(s.leading_exponent);
                    pt.leading_exponent_imag = Some(s.leading_exponent_imag());
                    Ok(pt)
                },
            )
            .collect()
    } else if rayon::current_thread_index().is_none()
        && branch.points.len() * n < PARALLEL_AMPLITUDE_WORK
    {
        // A few microseconds per point: less than waking the thread pool costs, unless this
        // run is already a rayon job (`run_speeds`), where the pass lets an idle thread help
        // finish the last curve.
        branch.points.into_iter().map(|bp| Ok(point(bp))).collect()
    } else {
        branch
            .points
            .into_par_iter()
            .with_min_len(POINT_CHUNK)
            .map(|bp| Ok(point(bp)))
            .collect()
    };
    // The first failure along the branch, whatever the scheduling.
    out.points = points.into_iter().collect::<Result<Vec<_>>>()?;
    Ok(out)
}

/// Points per rayon job of the stability pass (each job sets up its own HB system).
const STABILITY_CHUNK: usize = 16;

/// Points per rayon job when only the amplitudes are computed (a few microseconds each).
const POINT_CHUNK: usize = 32;

/// Points x DOFs from which the amplitude pass of a top-level run goes parallel (the fold
/// curve's 190 x 5 runs faster on one thread: ~0.3 ms of work against the pool's wake-up).
const PARALLEL_AMPLITUDE_WORK: usize = 20_000;

/// The analysis of `params` (a point, or a continuation in an excitation frequency) at each of
/// `params.speeds_rpm`, the model moved there by [`Model::at_speed`] (unbalance and
/// speed-locked excitations follow; the spin sense stays the model's). The speeds run in
/// parallel (rayon), each on its own model and workspaces; `done` is called as each finishes
/// (a progress bar). Solutions in the order of the speeds; a failure at one speed is the error,
/// and says at which speed.
pub fn run_speeds(
    model: &dyn Model,
    config: Option<&dyn ModelConfig>,
    params: &HarmonicBalanceParams,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<HbSolution>> {
    use rayon::prelude::*;
    params.validate()?;
    let Some(speeds) = params.speeds_rpm.as_deref() else {
        return Err(Error::invalid("speeds_rpm", "no speeds given"));
    };
    let one = HarmonicBalanceParams {
        speeds_rpm: None,
        ..params.clone()
    };
    for rpm in speeds {
        whirl_core::require_rotor(model, "speeds_rpm", units::rpm_to_rad_s(*rpm))?;
    }
    let sense = if model.speed() < 0.0 { -1.0 } else { 1.0 };
    // Whole curves as tasks, handed out one at a time as threads free up (`par_bridge`: a
    // shared queue), so a long curve does not wait behind another on the same thread; back in
    // the order of the speeds afterwards.
    let mut done_runs: Vec<(usize, Result<HbSolution>)> = speeds
        .iter()
        .copied()
        .enumerate()
        .par_bridge()
        .map(|(i, rpm)| {
            let m = model.at_speed(sense * units::rpm_to_rad_s(rpm));
            let r = run(m.as_ref(), config, &one).map_err(|e| match e {
                Error::Numerical { context, message } => Error::Numerical {
                    context: format!("{context} at {rpm} rpm"),
                    message,
                },
                Error::NotApplicable { analysis, message } => Error::NotApplicable {
                    analysis,
                    message: format!("at {rpm} rpm: {message}"),
                },
                other => other,
            });
            done();
            (i, r)
        })
        .collect();
    done_runs.sort_by_key(|(i, _)| *i);
    done_runs.into_iter().map(|(_, r)| r).collect()
}
