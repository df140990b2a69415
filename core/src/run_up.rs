//! Run-up and coast-down: [`SpeedVarying`] wraps any rotor [`Model`] so that it spins at the
//! speed of a [`Schedule`] (docs/run-up.md). No model writes code for it.
//!
//! The rotor is built once at a reference speed `Omega_ref` (the largest speed of the profile
//! over the run, so `Omega_ref > 0`), and the terms a varying speed brings are put in from it:
//!
//! - the gyroscopic matrix follows the speed, `G(t) = Omega(t) / Omega_ref G_ref` (G is linear
//!   in the speed: the rigid rotor's `Omega I_p` block, spec section 2, and the FE rotor's
//!   `Omega G_1` of ROSS's Timoshenko elements, docs/fe-rotor.md; checked by the tests);
//! - the spin angle is `phi(t) = integral_0^t Omega` ([`Schedule::angle`], closed form), and
//!   [`Rotor::spin_angle`] returns it (signed with the model's spin sense), so keyphasor phases
//!   follow it;
//! - the unbalance load is that of a mass `m` at radius `e` on a shaft turning by `phi(t)`,
//!   `-m r''` with `r = e (cos phi, sin phi)`:
//!
//!   ```text
//!   F_u = m e (phi'^2 cos phi + phi'' sin phi,  phi'^2 sin phi - phi'' cos phi)
//!   ```
//!
//!   the centrifugal part along the unbalance and the tangential part `m e Omega'` behind it
//!   (the forcing of Lewis 1932 and of Gasch, Nordmann & Pfuetzner, *Rotordynamik*, 2006, on
//!   the run-up of the Laval rotor). From the
//!   model's own unbalance load at `Omega_ref` (`fc cos(phi) + fs sin(phi)` at constant speed,
//!   [`Rotor::unbalance_load_into`]) this is, for any unbalance distribution,
//!
//!   ```text
//!   F_u(t) = (Omega^2 (fc cos phi + fs sin phi) + Omega' (fc sin phi - fs cos phi)) / Omega_ref^2
//!   ```
//!
//!   It replaces the constant-speed unbalance in the model's forcing: the model's `F(t)` minus
//!   `fc cos(Omega_ref t) + fs sin(Omega_ref t)`, plus `F_u(t)`, so static loads (gravity) stay.
//!
//! Held at `Omega_ref` (said in the analysis notes): the bearing coefficients of a
//! speed-dependent law, the damping (the rigid rotor's damping rule does not depend on the
//! speed). Refused: a model with excitations or with harmonic loads other than its unbalance
//! (a speed-locked excitation would need its own phase law).

use crate::model::{OutputPoint, Rotor, WhirlPair};
use crate::speed_profile::Schedule;
use crate::{Error, HarmonicLoad, Model, Result};
use faer::MatMut;

/// A rotor model turning at the speed of a [`Schedule`] (see the module doc).
#[derive(Clone, Debug)]
pub struct SpeedVarying {
    /// The model at `omega_ref` (signed: the model's spin sense).
    inner: Box<dyn Model>,
    schedule: Schedule,
    /// |Omega_ref| (rad/s), > 0.
    omega_ref: f64,
    /// +1 or -1: the model's spin sense.
    sense: f64,
    /// The unbalance load at Omega_ref: `fc cos(Omega_ref t) + fs sin(Omega_ref t)`.
    fc: Vec<f64>,
    fs: Vec<f64>,
}

impl SpeedVarying {
    /// `model` (a rotor) following `schedule` over `[0, t_end]`; errors name `field` (the
    /// analysis). Refuses a model without the rotor capability, without unbalance, with
    /// excitations or other harmonic loads, and a profile that stays at rest.
    pub fn new(model: &dyn Model, schedule: Schedule, t_end: f64, field: &str) -> Result<Self> {
        if model.rotor().is_none() {
            return Err(Error::not_applicable(
                field,
                "a speed profile needs a rotor model; this model does not spin",
            ));
        }
        if !model.excitations().is_empty() {
            return Err(Error::not_applicable(
                field,
                "a run-up takes the model's unbalance only; remove the excitations (their speed-locked phases would need the speed profile too)",
            ));
        }
        let loads: Vec<HarmonicLoad> = model.harmonic_loads()?;
        if let Some(l) = loads.iter().find(|l| l.source != "unbalance") {
            return Err(Error::not_applicable(
                field,
                format!(
                    "a run-up takes the model's unbalance only, but the model has a harmonic load from {}",
                    l.source
                ),
            ));
        }
        let omega_ref = schedule.max_speed(t_end);
        if !(omega_ref > 0.0 && omega_ref.is_finite()) {
            return Err(Error::invalid(
                format!("{field}.speed_profile"),
                "the speed stays 0 over the run: nothing turns",
            ));
        }
        let sense = if model.speed() < 0.0 { -1.0 } else { 1.0 };
        let inner = model.at_speed(sense * omega_ref);
        let n = inner.ndof();
        let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
        let has = inner
            .rotor()
            .is_some_and(|r| r.unbalance_load_into(omega_ref, &mut fc, &mut fs));
        if !has || fc.iter().chain(&fs).all(|v| *v == 0.0) {
            return Err(Error::not_applicable(
                field,
                "the rotor has no unbalance (give the model an eccentricity or unbalance masses)",
            ));
        }
        Ok(SpeedVarying {
            inner,
            schedule,
            omega_ref,
            sense,
            fc,
            fs,
        })
    }

    /// The reference speed |Omega_ref| (rad/s) the model is built at.
    pub fn reference_speed(&self) -> f64 {
        self.omega_ref
    }

    /// The schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The model at the reference speed.
    pub fn inner(&self) -> &dyn Model {
        self.inner.as_ref()
    }

    /// The unbalance load at time `t` under the speed profile, added into `out`, with `sign`
    /// (+1 adds the run-up load, the module doc's `F_u(t)`).
    fn add_unbalance(&self, t: f64, out: &mut [f64]) {
        let (w, a, phi) = self.schedule.state(t);
        let r2 = self.omega_ref * self.omega_ref;
        let (s, c) = crate::math::sin_cos(phi);
        let (s0, c0) = crate::math::sin_cos(self.omega_ref * t);
        let (kc, ks) = ((w * w * c + a * s) / r2, (w * w * s - a * c) / r2);
        for ((o, fc), fs) in out.iter_mut().zip(&self.fc).zip(&self.fs) {
            *o += kc * fc + ks * fs - (fc * c0 + fs * s0);
        }
    }
}

impl Model for SpeedVarying {
    fn dof_names(&self) -> &[String] {
        self.inner.dof_names()
    }
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    fn mass(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.mass(t, out)
    }
    fn damping(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.damping(t, out)
    }
    /// `G(t) = Omega(t) / Omega_ref G_ref`.
    fn gyroscopic(&self, t: f64, mut out: MatMut<'_, f64>) {
        self.inner.gyroscopic(t, out.as_mut());
        let k = self.schedule.speed(t) / self.omega_ref;
        for j in 0..out.ncols() {
            for i in 0..out.nrows() {
                out[(i, j)] *= k;
            }
        }
    }
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.stiffness(t, out)
    }
    /// The model's forcing with its constant-speed unbalance replaced by the run-up's.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        self.inner.forcing(t, out);
        self.add_unbalance(t, out);
    }
    fn is_time_invariant(&self) -> bool {
        false
    }
    /// The model at the reference speed.
    fn time_invariant_part(&self) -> Box<dyn Model> {
        self.inner.time_invariant_part()
    }
    fn time_varying_note(&self) -> Option<String> {
        Some(format!(
            "the speed profile dropped: the rotor at its reference speed {:.6} rpm",
            crate::units::rad_s_to_rpm(self.omega_ref)
        ))
    }
    fn is_linear(&self) -> bool {
        self.inner.is_linear()
    }
    fn nonlinear_dofs(&self) -> Vec<usize> {
        self.inner.nonlinear_dofs()
    }
    fn nonlinear_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.inner.nonlinear_force(t, q, qd, out)
    }
    fn nonlinear_jacobian(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        d_q: MatMut<'_, f64>,
        d_qd: MatMut<'_, f64>,
    ) {
        self.inner.nonlinear_jacobian(t, q, qd, d_q, d_qd)
    }
    /// A run-up's forcing is not a sum of harmonic loads.
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        out.clear();
        Err(Error::not_applicable(
            "run_up",
            "the forcing of a rotor under a speed profile is not harmonic",
        ))
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn rotor(&self) -> Option<&dyn Rotor> {
        Some(self)
    }
    fn output_points(&self) -> Vec<OutputPoint> {
        self.inner.output_points()
    }
}

impl Rotor for SpeedVarying {
    /// The reference speed (signed).
    fn spin_speed(&self) -> f64 {
        self.inner.speed()
    }
    /// The machine at a constant speed.
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        self.inner.at_speed(speed)
    }
    fn wrapped_rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor()
    }
    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        self.inner
            .rotor()
            .map(|r| r.whirl_pairs())
            .unwrap_or_default()
    }
    /// `phi(t)`, signed with the spin sense.
    fn spin_angle(&self, t: f64) -> f64 {
        self.sense * self.schedule.angle(t)
    }
}

/// Where a run-up starts.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum RunUpStart {
    /// q = 0, q' = 0 (a start from standstill has no transient from it).
    #[default]
    Rest,
    /// The steady unbalance response at the profile's speed at t = 0 (linear time-invariant
    /// part, [`crate::analysis::unbalance::UnbalanceSolver`]): a coast-down from a running
    /// speed without the start transient (the acceleration's own term is not in it).
    SteadyState,
}

/// Parameters of a run-up (the `run_up` analysis; docs/run-up.md). Times in s.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunUpParams {
    /// the speed profile Omega(t): { type = "linear", from_rpm, to_rpm, t_start = 0, t_end },
    /// { type = "table", t_s = [..], rpm = [..] } (linear interpolation) or { type =
    /// "motor_torque", from_rpm, torque_n_m, drag_n_m_s = 0, polar_inertia_kg_m2 }
    pub speed_profile: crate::speed_profile::SpeedProfile,
    /// end of the integration, > 0
    #[schemars(extend("x-unit" = "s"))]
    pub t_end: f64,
    /// uniform output grid step (dense output), > 0; at least 8 samples per revolution at the
    /// top speed are needed for the order tracking
    #[schemars(extend("x-unit" = "s"))]
    pub output_step: f64,
    /// "rest" or "steady_state" (the steady unbalance response at the speed at t = 0)
    #[serde(default)]
    #[schemars(extend("x-default" = "rest"))]
    pub initial_state: RunUpStart,
    /// the integrator, an inline table with its `type` (see Solvers)
    pub solver: Box<dyn crate::Solver>,
    /// order-tracking window, whole revolutions (>= 2), advancing by half a window
    #[serde(default = "default_revolutions")]
    #[schemars(extend("x-default" = 8))]
    pub revolutions: u32,
    /// number of short-time spectra of the waterfall (1..=500), windows at 50 % overlap
    #[serde(default = "default_spectra")]
    #[schemars(extend("x-default" = 60))]
    pub waterfall_spectra: usize,
}

fn default_revolutions() -> u32 {
    8
}
fn default_spectra() -> usize {
    60
}

impl RunUpParams {
    /// Checks the fields; errors name `<prefix>.<field>`. Returns the schedule.
    pub fn validate(&self, prefix: &str) -> Result<Schedule> {
        let f = |n: &str| {
            if prefix.is_empty() {
                n.to_string()
            } else {
                format!("{prefix}.{n}")
            }
        };
        let schedule = self.speed_profile.schedule(&f("speed_profile"))?;
        crate::error::require_positive(&f("t_end"), self.t_end)?;
        crate::error::require_positive(&f("output_step"), self.output_step)?;
        if self.output_step > self.t_end {
            return Err(Error::invalid(
                f("output_step"),
                format!("must not exceed t_end = {} s", self.t_end),
            ));
        }
        if self.revolutions < 2 {
            return Err(Error::invalid(
                f("revolutions"),
                format!(
                    "needs at least 2 whole revolutions, got {}",
                    self.revolutions
                ),
            ));
        }
        if !(1..=500).contains(&self.waterfall_spectra) {
            return Err(Error::invalid(
                f("waterfall_spectra"),
                format!("must be 1 to 500, got {}", self.waterfall_spectra),
            ));
        }
        let top = schedule.max_speed(self.t_end);
        if top > 0.0 {
            let per_rev = 2.0 * std::f64::consts::PI / top / self.output_step;
            if per_rev < 8.0 {
                return Err(Error::invalid(
                    f("output_step"),
                    format!(
                        "{} s gives {per_rev:.2} samples per revolution at the top speed {:.6} rpm; order tracking needs at least 8 (output_step <= {:.3e} s)",
                        self.output_step,
                        crate::units::rad_s_to_rpm(top),
                        2.0 * std::f64::consts::PI / top / 8.0
                    ),
                ));
            }
        }
        self.solver.validate(&f("solver"))?;
        crate::solver::check_steps(self.solver.as_ref(), &f("solver"), self.t_end)?;
        Ok(schedule)
    }

    /// Refuses a run whose samples do not fit in `budget` (per sample: the state, the time,
    /// speed and angle, and the history table with its CSV for the points).
    pub fn check_budget(
        &self,
        prefix: &str,
        model: &dyn Model,
        budget: &crate::Budget,
    ) -> Result<()> {
        let n = model.ndof() as u64;
        let cols = 3 + 2 * crate::reported_points(model).len() as u64;
        budget.check(
            &if prefix.is_empty() {
                "output_step".to_string()
            } else {
                format!("{prefix}.output_step")
            },
            "output samples",
            crate::budget::grid_points(self.t_end, self.output_step),
            16 * n + 32 + cols * (16 + crate::budget::CSV_BYTES_PER_NUMBER),
        )
    }
}

/// A recorded run-up ([`run_up`]).
#[derive(Clone, Debug)]
pub struct RunUpRecord {
    /// Times (s), the uniform output grid from 0.
    pub t: Vec<f64>,
    /// Omega(t) (rad/s, magnitude).
    pub speed: Vec<f64>,
    /// phi(t) (rad, the magnitude's integral; the spin angle is sense * phi).
    pub angle: Vec<f64>,
    /// The state `[q, q']` at each time.
    pub states: Vec<Vec<f64>>,
    pub stats: crate::SolverStats,
    /// |Omega_ref| (rad/s).
    pub reference_speed: f64,
    pub notes: Vec<String>,
}

impl RunUpRecord {
    /// The coordinate `row . q` at every sample (an output point's x or y row).
    pub fn series(&self, row: &[f64]) -> Vec<f64> {
        self.states
            .iter()
            .map(|x| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect()
    }
}

/// Integrates `model` (a rotor with unbalance) under the speed profile of `params` from 0 to
/// `t_end` (the [`SpeedVarying`] wrapper) and records the output grid.
pub fn run_up(model: &dyn Model, params: &RunUpParams) -> Result<RunUpRecord> {
    let schedule = params.validate("")?;
    let wrapped = SpeedVarying::new(model, schedule.clone(), params.t_end, "run_up")?;
    let n = model.ndof();
    let mut x0 = vec![0.0; 2 * n];
    let mut notes = vec![format!(
        "the rotor is built at the reference speed {:.6} rpm (the profile's largest): the damping and any speed-dependent bearing coefficients are held there; G scales with Omega(t)/Omega_ref",
        crate::units::rad_s_to_rpm(wrapped.reference_speed())
    )];
    if let crate::speed_profile::SpeedProfile::MotorTorque { .. } = params.speed_profile {
        notes.push("motor_torque: the drive is ideal with respect to the vibration (the rotor's whirl does not load it)".into());
    }
    if params.initial_state == RunUpStart::SteadyState {
        let w0 = schedule.speed(0.0);
        if w0 > 0.0 {
            let s = crate::analysis::unbalance::UnbalanceSolver::new(wrapped.inner())?;
            let (qc, qs) = s.dof_response(w0)?;
            // q = qc cos(w t) + qs sin(w t) at t = 0.
            for i in 0..n {
                x0[i] = qc[i];
                x0[n + i] = w0 * qs[i];
            }
        }
    }
    let mut grid = crate::solver::Sampler::uniform(0.0, params.t_end, params.output_step);
    let stats = {
        let mut obs: [&mut dyn crate::solver::Observer; 1] = [&mut grid];
        crate::solver::integrate(
            params.solver.as_ref(),
            &wrapped,
            0.0,
            &x0,
            params.t_end,
            &mut obs,
        )?
    };
    let t = grid.times().to_vec();
    let (speed, angle) = t
        .iter()
        .map(|&ti| {
            let (w, _, p) = schedule.state(ti);
            (w, p)
        })
        .unzip();
    Ok(RunUpRecord {
        t,
        speed,
        angle,
        states: grid.states,
        stats,
        reference_speed: wrapped.reference_speed(),
        notes,
    })
}
