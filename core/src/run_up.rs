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

use crate::model::{BearingStiffness, OutputPoint, Rotor, ShaftStation, WhirlPair};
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
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        self.inner
            .rotor()
            .is_some_and(|r| r.unbalance_load_into(speed, fc, fs))
    }
    fn shaft_line(&self) -> Vec<ShaftStation> {
        self.inner
            .rotor()
            .map(|r| r.shaft_line())
            .unwrap_or_default()
    }
    fn bearing_stiffnesses(&self) -> Vec<BearingStiffness> {
        self.inner
            .rotor()
            .map(|r| r.bearing_stiffnesses())
            .unwrap_or_default()
    }
}
