//! Static equilibrium under the constant loads, and the linear model about it.
//!
//! At rest (q' = q'' = 0) the equations of motion reduce to
//!
//! ```text
//! R(q) = K q + f_nl(q, 0, t0) - F_s = 0
//! ```
//!
//! with `F_s` the time-invariant part of the forcing ([`Model::static_load_into`]: gravity
//! `M g`, constant forces) and `t0 = 0` (a model with time-varying matrices is taken by its
//! time-invariant part). [`static_equilibrium`] solves it by Newton's method with the exact
//! tangent `K_t(q) = K + d f_nl / dq (q, 0)` ([`Model::nonlinear_jacobian`]), a backtracking line
//! search on `|R|_inf` (Armijo, step halved up to 30 times) and continuation in the load factor
//! `lambda` (`R = K q + f_nl - lambda F_s`, `lambda` 0 to 1; the first try is the whole load in
//! one step, a step that fails is halved, one that succeeds lets the next double), for hard
//! nonlinearities such as clearance laws. A step has converged when
//! `|R|_inf <= tolerance max(|lambda F_s|_inf, |K q|_inf, |f_nl|_inf)`.
//!
//! [`Linearised`] is the linear time-invariant model of small motions `p = q - q0` about an
//! equilibrium `q0` (Lalanne & Ferraris 1998, ch. 1; Friswell et al. 2010, sec. 5.6):
//!
//! ```text
//! M p'' + (C + d f_nl/dq' (q0, 0) + G) p' + (K + d f_nl/dq (q0, 0)) p = F(t) - F_s
//! ```
//!
//! The nonlinear force is dropped beyond first order. The linear analyses take it through
//! `operating_point = "static_equilibrium"`; their default linearises about q = 0.

use crate::connection::first_free_dof;
use crate::model::{
    BearingReaction, HarmonicLoad, LateralBearingCoefficients, OutputPoint, Parameter, Rotor,
    WhirlPair,
};
use crate::solver::lu::{lu_factor_in_place, lu_solve_in_place};
use crate::{Error, Excitation, Model, Result};
use faer::{Mat, MatMut};
use serde::Serialize;

/// Options of [`static_equilibrium`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticParams {
    /// Relative residual at which a load step has converged (see the module doc). Default 1e-10.
    pub tolerance: f64,
    /// Newton iterations per load step. Default 50.
    pub max_iterations: usize,
    /// Load steps tried in all (accepted and halved). Default 64.
    pub max_load_steps: usize,
}

impl Default for StaticParams {
    fn default() -> Self {
        StaticParams {
            tolerance: 1e-10,
            max_iterations: 50,
            max_load_steps: 64,
        }
    }
}

/// A converged static equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Equilibrium {
    /// The coordinates at equilibrium (SI per DOF).
    pub q: Vec<f64>,
    /// The static load `F_s` balanced (N, N m per DOF).
    #[serde(skip)]
    pub load: Vec<f64>,
    /// Newton iterations over all load steps.
    pub iterations: usize,
    /// Load steps accepted (1 when the whole load converged at once).
    pub load_steps: usize,
    /// Load steps halved after a failed Newton solve.
    pub rejected_load_steps: usize,
    /// `|R(q)|_inf` at the solution (N or N m).
    pub residual: f64,
    /// `residual` over the scale of the convergence test.
    pub relative_residual: f64,
    /// What the solve dropped (time-varying terms).
    pub notes: Vec<String>,
}

/// Why one Newton solve stopped.
enum Failure {
    /// The tangent stiffness is singular: the DOF index.
    Singular(usize),
    /// No convergence: the residual reached.
    NotConverged(f64),
}

/// The buffers of a static solve, set up once.
struct Work<'a> {
    model: &'a dyn Model,
    n: usize,
    k: Mat<f64>,
    load: Vec<f64>,
    jq: Mat<f64>,
    jqd: Mat<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    r: Vec<f64>,
    fnl: Vec<f64>,
    dq: Vec<f64>,
    trial: Vec<f64>,
    zero: Vec<f64>,
    params: StaticParams,
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

impl<'a> Work<'a> {
    fn new(model: &'a dyn Model, params: StaticParams) -> Self {
        let n = model.ndof();
        let mut k = Mat::zeros(n, n);
        model.stiffness(0.0, k.as_mut());
        let mut load = vec![0.0; n];
        model.static_load_into(&mut load);
        Work {
            model,
            n,
            k,
            load,
            jq: Mat::zeros(n, n),
            jqd: Mat::zeros(n, n),
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            r: vec![0.0; n],
            fnl: vec![0.0; n],
            dq: vec![0.0; n],
            trial: vec![0.0; n],
            zero: vec![0.0; n],
            params,
        }
    }

    /// `r = K q + f_nl(q, 0) - lambda F_s`; returns `(|r|_inf, scale)`.
    fn residual(&mut self, q: &[f64], lambda: f64) -> (f64, f64) {
        let n = self.n;
        self.model
            .nonlinear_force(0.0, q, &self.zero, &mut self.fnl);
        let (mut kq_max, mut f_max) = (0.0f64, 0.0f64);
        for i in 0..n {
            let mut kq = 0.0;
            for j in 0..n {
                kq += self.k[(i, j)] * q[j];
            }
            kq_max = kq_max.max(kq.abs());
            f_max = f_max.max((lambda * self.load[i]).abs());
            self.r[i] = kq + self.fnl[i] - lambda * self.load[i];
        }
        let scale = kq_max.max(f_max).max(norm_inf(&self.fnl));
        (norm_inf(&self.r), scale)
    }

    fn converged(&self, r: f64, scale: f64) -> bool {
        r == 0.0 || r <= self.params.tolerance * scale
    }

    /// Factors the tangent `K + d f_nl/dq (q, 0)` into `lu`; `Err(dof)` when singular.
    fn factor_tangent(&mut self, q: &[f64]) -> std::result::Result<(), usize> {
        let n = self.n;
        self.model
            .nonlinear_jacobian(0.0, q, &self.zero, self.jq.as_mut(), self.jqd.as_mut());
        for i in 0..n {
            for j in 0..n {
                self.lu[i * n + j] = self.k[(i, j)] + self.jq[(i, j)];
            }
        }
        let scale = norm_inf(&self.lu).max(f64::MIN_POSITIVE);
        let singular = lu_factor_in_place(&mut self.lu, n, &mut self.piv).is_err()
            || (0..n).any(|i| {
                let d = self.lu[i * n + i];
                !d.is_finite() || d.abs() <= 1e-13 * scale
            });
        if !singular {
            return Ok(());
        }
        // Name the DOF: the first that the symmetric part's Cholesky finds free, else the
        // first pivot that failed.
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| self.k[(i, j)] + self.jq[(i, j)]).collect())
            .collect();
        let j = first_free_dof(&rows).unwrap_or_else(|| {
            (0..n)
                .find(|&i| {
                    let d = self.lu[i * n + i];
                    !d.is_finite() || d.abs() <= 1e-13 * scale
                })
                .unwrap_or(0)
        });
        Err(j)
    }

    /// Newton with a line search at load factor `lambda` from `q` (updated in place); the
    /// iterations taken.
    fn newton(&mut self, q: &mut [f64], lambda: f64) -> std::result::Result<usize, Failure> {
        let n = self.n;
        let (mut r0, mut scale) = self.residual(q, lambda);
        for it in 0..self.params.max_iterations {
            if self.converged(r0, scale) {
                return Ok(it);
            }
            self.factor_tangent(q).map_err(Failure::Singular)?;
            for i in 0..n {
                self.dq[i] = -self.r[i];
            }
            lu_solve_in_place(&self.lu, n, &self.piv, &mut self.dq);
            if !self.dq.iter().all(|v| v.is_finite()) {
                return Err(Failure::NotConverged(r0));
            }
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                for i in 0..n {
                    self.trial[i] = q[i] + alpha * self.dq[i];
                }
                let trial = std::mem::take(&mut self.trial);
                let (rt, st) = self.residual(&trial, lambda);
                self.trial = trial;
                if rt.is_finite() && (rt <= (1.0 - 1e-4 * alpha) * r0 || self.converged(rt, st)) {
                    q.copy_from_slice(&self.trial);
                    r0 = rt;
                    scale = st;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                // Leave `r` at q's residual for the caller's message.
                let (r, _) = self.residual(q, lambda);
                return Err(Failure::NotConverged(r));
            }
        }
        if self.converged(r0, scale) {
            Ok(self.params.max_iterations)
        } else {
            Err(Failure::NotConverged(r0))
        }
    }
}

fn singular_error(model: &dyn Model, dof: usize, lambda: f64) -> Error {
    let name = model
        .dof_names()
        .get(dof)
        .cloned()
        .unwrap_or_else(|| format!("DOF {dof}"));
    Error::numerical(
        "static_equilibrium",
        format!(
            "the tangent stiffness K + d f_nl/dq is singular at load factor {lambda}: the {name} \
             motion is not restrained by any stiffness (an unrestrained rotor, or a clearance law \
             that holds nothing there)"
        ),
    )
}

/// Checks the options; errors name `field.<option>`.
pub fn validate_params(field: &str, p: &StaticParams) -> Result<()> {
    if !(p.tolerance.is_finite() && p.tolerance > 0.0 && p.tolerance < 1.0) {
        return Err(Error::invalid(
            format!("{field}.tolerance"),
            format!("must lie in (0, 1), got {}", p.tolerance),
        ));
    }
    for (name, v, max) in [
        ("max_iterations", p.max_iterations, 10_000),
        ("max_load_steps", p.max_load_steps, 100_000),
    ] {
        if v == 0 || v > max {
            return Err(Error::invalid(
                format!("{field}.{name}"),
                format!("must be 1 to {max}, got {v}"),
            ));
        }
    }
    Ok(())
}

/// The static equilibrium of `model` under its static load (see the module doc), from q = 0.
pub fn static_equilibrium(model: &dyn Model, params: &StaticParams) -> Result<Equilibrium> {
    static_equilibrium_from(model, None, params)
}

/// [`static_equilibrium`] from the guess `start` (the equilibrium at a neighbouring speed):
/// Newton at the whole load from there first; if that fails, the load continuation from q = 0.
pub fn static_equilibrium_from(
    model: &dyn Model,
    start: Option<&[f64]>,
    params: &StaticParams,
) -> Result<Equilibrium> {
    let mut notes = Vec::new();
    let invariant;
    let model: &dyn Model = if model.is_time_invariant() {
        model
    } else {
        notes.extend(model.time_varying_note());
        invariant = model.time_invariant_part();
        invariant.as_ref()
    };
    let n = model.ndof();
    let mut w = Work::new(model, *params);
    let done = |w: &mut Work, q: Vec<f64>, iterations, steps, rejected, notes: Vec<String>| {
        let (r, scale) = w.residual(&q, 1.0);
        Equilibrium {
            q,
            load: w.load.clone(),
            iterations,
            load_steps: steps,
            rejected_load_steps: rejected,
            residual: r,
            relative_residual: if scale > 0.0 { r / scale } else { 0.0 },
            notes,
        }
    };
    if let Some(s) = start.filter(|s| s.len() == n && s.iter().all(|v| v.is_finite())) {
        let mut q = s.to_vec();
        if let Ok(it) = w.newton(&mut q, 1.0) {
            return Ok(done(&mut w, q, it, 1, 0, notes));
        }
    }
    let mut q = vec![0.0; n];
    // The tangent at rest must be regular (else nothing restrains some DOF).
    if let Err(j) = w.factor_tangent(&q) {
        return Err(singular_error(model, j, 0.0));
    }
    let (mut lambda, mut dlambda) = (0.0f64, 1.0f64);
    let (mut iterations, mut steps, mut rejected) = (0, 0, 0);
    let mut trial = vec![0.0; n];
    while lambda < 1.0 {
        if steps + rejected >= params.max_load_steps {
            let (r, _) = w.residual(&q, (lambda + dlambda).min(1.0));
            return Err(Error::numerical(
                "static_equilibrium",
                format!(
                    "no equilibrium within max_load_steps = {} load steps: reached load factor \
                     {lambda:.6} of 1 ({steps} steps accepted, {rejected} halved; residual {r:.3e} \
                     at the next); raise max_load_steps or max_iterations",
                    params.max_load_steps
                ),
            ));
        }
        let target = if 1.0 - lambda <= dlambda {
            1.0
        } else {
            lambda + dlambda
        };
        trial.copy_from_slice(&q);
        match w.newton(&mut trial, target) {
            Ok(it) => {
                iterations += it;
                steps += 1;
                lambda = target;
                std::mem::swap(&mut q, &mut trial);
                dlambda = (2.0 * dlambda).min(1.0);
            }
            Err(f) => {
                rejected += 1;
                if let Failure::Singular(j) = f {
                    // A singular tangent on the way: a smaller step may avoid it, but say so
                    // if the step cannot shrink further.
                    if dlambda < 1e-9 {
                        return Err(singular_error(model, j, target));
                    }
                }
                if dlambda < 1e-9 {
                    let r = match f {
                        Failure::NotConverged(r) => r,
                        Failure::Singular(_) => f64::NAN,
                    };
                    return Err(Error::numerical(
                        "static_equilibrium",
                        format!(
                            "Newton did not converge at load factor {target:.6} (load step {}, \
                             the last converged at {lambda:.6}; residual {r:.3e}) even with \
                             load steps of 1e-9: no equilibrium near this path",
                            steps + 1
                        ),
                    ));
                }
                dlambda *= 0.5;
            }
        }
    }
    Ok(done(&mut w, q, iterations, steps, rejected, notes))
}

/// The linear model of small motions about an equilibrium `q0` (see the module doc).
#[derive(Clone, Debug)]
pub struct Linearised {
    inner: Box<dyn Model>,
    q0: Vec<f64>,
    static_load: Vec<f64>,
    /// `d f_nl/dq (q0, 0)` and `d f_nl/dq' (q0, 0)`.
    jq: Mat<f64>,
    jqd: Mat<f64>,
    params: StaticParams,
    /// `false` when a move to another speed could not re-solve the equilibrium there (q0 is
    /// then the previous speed's): [`Linearised::at_equilibrium`] says whether it holds.
    at_equilibrium: bool,
}

impl Linearised {
    /// The linearisation of `model` about its static equilibrium, solved with `params`.
    pub fn new(model: &dyn Model, params: &StaticParams) -> Result<(Self, Equilibrium)> {
        let eq = static_equilibrium(model, params)?;
        Ok((Self::about(model.clone_box(), &eq.q, params), eq))
    }

    /// The linearisation of `model` about `q0` (an equilibrium from [`static_equilibrium`]).
    pub fn about(model: Box<dyn Model>, q0: &[f64], params: &StaticParams) -> Self {
        let n = model.ndof();
        let (mut jq, mut jqd) = (Mat::zeros(n, n), Mat::zeros(n, n));
        if !model.is_linear() {
            model.nonlinear_jacobian(0.0, q0, &vec![0.0; n], jq.as_mut(), jqd.as_mut());
        }
        let mut static_load = vec![0.0; n];
        model.static_load_into(&mut static_load);
        Linearised {
            inner: model,
            q0: q0.to_vec(),
            static_load,
            jq,
            jqd,
            params: *params,
            at_equilibrium: true,
        }
    }

    /// The equilibrium the model is linearised about.
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// The nonlinear model.
    pub fn inner(&self) -> &dyn Model {
        self.inner.as_ref()
    }

    /// False when the last speed move could not re-solve the equilibrium.
    pub fn at_equilibrium(&self) -> bool {
        self.at_equilibrium
    }

    fn with_inner(&self, inner: Box<dyn Model>) -> Self {
        let mut l = Self::about(inner, &self.q0, &self.params);
        l.at_equilibrium = self.at_equilibrium;
        l
    }
}

fn add_into(a: &Mat<f64>, mut out: MatMut<'_, f64>) {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            out[(i, j)] += a[(i, j)];
        }
    }
}

impl Model for Linearised {
    fn dof_names(&self) -> &[String] {
        self.inner.dof_names()
    }
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    fn mass(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.mass(t, out)
    }
    /// `C + d f_nl/dq' (q0, 0)`.
    fn damping(&self, t: f64, mut out: MatMut<'_, f64>) {
        self.inner.damping(t, out.as_mut());
        add_into(&self.jqd, out);
    }
    fn gyroscopic(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.gyroscopic(t, out)
    }
    /// `K + d f_nl/dq (q0, 0)`.
    fn stiffness(&self, t: f64, mut out: MatMut<'_, f64>) {
        self.inner.stiffness(t, out.as_mut());
        add_into(&self.jq, out);
    }
    /// `F(t) - F_s`: the static load is balanced at q0.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        self.inner.forcing(t, out);
        for (o, s) in out.iter_mut().zip(&self.static_load) {
            *o -= s;
        }
    }
    fn is_time_invariant(&self) -> bool {
        self.inner.is_time_invariant()
    }
    fn time_invariant_part(&self) -> Box<dyn Model> {
        Box::new(self.with_inner(self.inner.time_invariant_part()))
    }
    fn time_varying_note(&self) -> Option<String> {
        self.inner.time_varying_note()
    }
    fn is_linear(&self) -> bool {
        true
    }
    /// The model's loads with the static load taken out of the 0-harmonic ones: they are
    /// summed, and what remains beyond round-off (1e-12 of the larger), e.g. a base rotation's
    /// mean centripetal load, is one 0-harmonic load `constant_about_equilibrium`.
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        self.inner.harmonic_loads_into(out)?;
        if !out.iter().any(|l| l.harmonic == 0) && self.static_load.iter().all(|v| *v == 0.0) {
            return Ok(());
        }
        let n = self.ndof();
        let mut sum = vec![0.0; n];
        for l in out.iter().filter(|l| l.harmonic == 0) {
            for (s, f) in sum.iter_mut().zip(&l.fc) {
                *s += f;
            }
        }
        out.retain(|l| l.harmonic != 0);
        let size = norm_inf(&sum).max(norm_inf(&self.static_load));
        for (s, f) in sum.iter_mut().zip(&self.static_load) {
            *s -= f;
        }
        if norm_inf(&sum) > 1e-12 * size {
            out.push(HarmonicLoad {
                source: "constant_about_equilibrium".into(),
                harmonic: 0,
                omega: 0.0,
                fc: sum,
                fs: vec![0.0; n],
            });
        }
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor().map(|_| self as &dyn Rotor)
    }
    fn output_points(&self) -> Vec<OutputPoint> {
        self.inner.output_points()
    }
    fn parameters(&self) -> Vec<Parameter> {
        self.inner.parameters()
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let _ = value;
        Err(Error::not_applicable(
            "parameter",
            format!(
                "\"{name}\": a model linearised about its static equilibrium does not move its \
                 parameters (the equilibrium would move with them)"
            ),
        ))
    }
    fn excitations(&self) -> &[Box<dyn Excitation>] {
        self.inner.excitations()
    }
    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        self.inner.excitation_loads_into(excitation, source, out)
    }
}

impl Rotor for Linearised {
    fn spin_speed(&self) -> f64 {
        self.inner.speed()
    }
    /// The model at `speed` linearised about its equilibrium there: `q0` when it is still one
    /// (the static equations hold no gyroscopic term, so the equilibrium moves with speed only
    /// through speed-dependent bearing coefficients or static loads), otherwise re-solved by
    /// Newton from `q0`.
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        let inner = self.inner.at_speed(speed);
        let mut w = Work::new(inner.as_ref(), self.params);
        let (r, scale) = w.residual(&self.q0, 1.0);
        if w.converged(r, scale) {
            return Box::new(self.with_inner(inner));
        }
        match static_equilibrium_from(inner.as_ref(), Some(&self.q0), &self.params) {
            Ok(eq) => Box::new(Self::about(inner, &eq.q, &self.params)),
            Err(_) => {
                let mut l = self.with_inner(inner);
                l.at_equilibrium = false;
                Box::new(l)
            }
        }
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
    /// Each bearing's tangent stiffness and damping at the equilibrium (the K and C of this
    /// linearisation).
    fn bearing_coefficients(&self) -> Vec<LateralBearingCoefficients> {
        self.bearing_reactions(&vec![0.0; self.ndof()])
            .into_iter()
            .map(|r| {
                LateralBearingCoefficients::lateral(
                    r.name,
                    &r.tangent_stiffness,
                    &r.tangent_damping,
                    1.0,
                )
            })
            .collect()
    }
    /// The reactions at `q0 + p`.
    fn bearing_reactions(&self, p: &[f64]) -> Vec<BearingReaction> {
        let Some(r) = self.inner.rotor() else {
            return Vec::new();
        };
        let q: Vec<f64> = self.q0.iter().zip(p).map(|(a, b)| a + b).collect();
        r.bearing_reactions(&q)
    }
    /// The inner rotor's: linear bearings have no equilibrium to linearise about.
    fn with_isotropic_bearings(&self, k: f64) -> Option<Box<dyn Model>> {
        self.inner.rotor()?.with_isotropic_bearings(k)
    }
}
