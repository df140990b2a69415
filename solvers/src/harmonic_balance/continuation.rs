//! Pseudo-arc-length continuation of harmonic-balance solutions in one parameter (rotor speed,
//! a named model parameter ([`NamedParameterFamily`]) or
//! a base-excitation frequency).
//!
//! Unknowns `y = (x / s_x, lambda / s_l)`, scaled by the largest coefficient met so far on the
//! branch (`s_x`, updated after each accepted point) and by the parameter range (`s_l`), so that
//! the arc length weighs amplitude and parameter alike. From a converged point `y` with unit
//! tangent `t`:
//!
//! - predictor: the cubic Hermite through the previous point and this one with their tangents,
//!   extrapolated by the step `ds` in arc length (error O(ds^4); the tangent alone leaves
//!   O(ds^2)); along `t` from the first point;
//! - corrector on `[R(x, lambda) / s_R; t . (y - y_p)] = 0` (converged when `||R|| <= tol
//!   ||P F||`, `P F` at the iterate's parameter: relative to the current point) with the
//!   bordered matrix
//!   `[[J s_x, R_lambda s_l] / s_R; t]`: a Newton step with the exact x-Jacobian at the
//!   predicted point (`R_lambda` by a forward difference in lambda), then Broyden's rank-one
//!   updates of that matrix (quasi-Newton: no more Jacobians), and a fresh matrix at an iterate
//!   whose residual fell by less than a factor 4 in a step (`CHORD_RATE`);
//! - new tangent from `[[J s_x, R_lambda s_l]; t_old] t = [0; 1]` with the matrix of the last
//!   corrector step (its LU factors reused), normalised: this keeps the direction through
//!   turning points, where the lambda component of t changes sign;
//! - adaptive step: grow by 1.5 after a corrector that needed <= 3 iterations, halve on a
//!   failed corrector or a tangent that turned by more than ~25 degrees; below `min_step` the
//!   continuation is stuck and says where;
//! - turning points: where the tangent's lambda component changes sign between two points,
//!   refined to where it vanishes (`refine_fold`: regula falsi in the arc length on the
//!   Hermite cubic through the two, each guess corrected onto the branch), 2-3 corrector solves
//!   per fold;
//! - the end: a step past `stop` is accepted only when a Newton solve at `stop` (from the
//!   interpolation) converges, else it is halved; the last point is `stop` exactly.
//!
//! A point costs, on the fold case of `benches/benches/hb_fold.rs`, 1.4 corrector iterations:
//! one Jacobian, 2.4 residuals plus one for `R_lambda`, 1.4 LUs of the active block (the
//! tangent reuses the last). A Newton iteration at a fixed parameter allocates nothing; the
//! parameter moves once per residual: in place when the model can
//! ([`Model::set_excitation_frequency`], with `P F` from the harmonic loads), else by
//! `at_speed` or a config `build` with the new excitation frequency.

use super::aft::HbSystem;
use super::fundamental::{self, Fundamental};
use super::linsolve::{Lu, LuKind};
use super::newton::{norm, residual_scale, Newton};
use super::{ContinuationParams, NewtonParams};
use faer::Mat;
use whirl_core::{Error, Excitation, HarmonicLoad, Model, ModelConfig, Result};

/// How the model depends on the continuation parameter (SI: rad/s).
pub trait ParameterFamily: Sync {
    /// The model at parameter `value`.
    fn at(&self, value: f64) -> Result<Box<dyn Model>>;
    /// Moves `model` (this family's model at some value) to `value` in place; `Ok(false)` when
    /// it cannot (the default), and then [`ParameterFamily::at`] builds it.
    fn update(&self, model: &mut dyn Model, value: f64) -> Result<bool> {
        let _ = (model, value);
        Ok(false)
    }
    /// What the parameter is, for messages (`speed`, `excitations[0] frequency`).
    fn describe(&self) -> String;
}

/// The rotor speed: [`Model::at_speed`] (unbalance and speed-locked excitations follow).
pub struct SpeedFamily<'a>(pub &'a dyn Model);

impl ParameterFamily for SpeedFamily<'_> {
    fn at(&self, value: f64) -> Result<Box<dyn Model>> {
        Ok(self.0.at_speed(value))
    }
    fn describe(&self) -> String {
        "speed".into()
    }
}

/// The frequency of excitation `index`: the model rebuilt from `config` with that excitation
/// moved to the new frequency ([`Excitation::with_frequency`]), at rotor speed `speed`.
pub struct ExcitationFrequencyFamily<'a> {
    pub config: &'a dyn ModelConfig,
    pub excitations: &'a [Box<dyn Excitation>],
    pub index: usize,
    /// rad/s.
    pub speed: f64,
}

impl ParameterFamily for ExcitationFrequencyFamily<'_> {
    fn at(&self, value: f64) -> Result<Box<dyn Model>> {
        let mut exc = self.excitations.to_vec();
        exc[self.index] = self.excitations[self.index]
            .with_frequency(value)
            .ok_or_else(|| {
                Error::not_applicable(
                    "harmonic_balance",
                    format!("excitations[{}] cannot change its frequency", self.index),
                )
            })?;
        let m = whirl_core::build_model(self.config, &exc)?;
        Ok(if m.speed() == self.speed {
            m
        } else {
            m.at_speed(self.speed)
        })
    }
    /// [`Model::set_excitation_frequency`]: the same model as [`Self::at`] gives, without the
    /// config rebuild.
    fn update(&self, model: &mut dyn Model, value: f64) -> Result<bool> {
        if model.speed() != self.speed {
            return Ok(false);
        }
        model.set_excitation_frequency(self.index, value)
    }
    fn describe(&self) -> String {
        format!("excitations[{}] frequency", self.index)
    }
}

/// A named parameter of the model ([`Model::parameters`], SI), moved in place by
/// [`Model::set_parameter`] (`excitations[0].amplitude`, a bearing stiffness, the unbalance).
pub struct NamedParameterFamily<'a> {
    /// The model at the start of the continuation (any value of the parameter).
    pub model: &'a dyn Model,
    pub name: String,
}

impl ParameterFamily for NamedParameterFamily<'_> {
    fn at(&self, value: f64) -> Result<Box<dyn Model>> {
        let mut m = self.model.clone_box();
        m.set_parameter(&self.name, value)?;
        Ok(m)
    }
    /// [`Model::set_parameter`] in place: the same model as [`Self::at`] gives.
    fn update(&self, model: &mut dyn Model, value: f64) -> Result<bool> {
        model.set_parameter(&self.name, value)?;
        Ok(true)
    }
    fn describe(&self) -> String {
        self.name.clone()
    }
}

/// A converged point of the branch.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    /// rad/s.
    pub parameter: f64,
    pub fundamental: f64,
    pub x: Vec<f64>,
    pub iterations: usize,
    /// d lambda / ds of the unit tangent (scaled): its sign changes at a turning point.
    pub tangent_parameter: f64,
}

/// The branch and how it ended.
#[derive(Clone, Debug)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    /// Indices `i` with a turning point between points `i - 1` and `i`.
    pub turning_points: Vec<usize>,
    /// The turning points refined, one per entry of `turning_points` (in the same order).
    pub folds: Vec<Fold>,
    /// False when `max_points` ran out before `stop`.
    pub complete: bool,
    pub notes: Vec<String>,
}

/// The chord corrector refreshes its matrix at an iterate whose residual fell by less than this
/// factor in one iteration (a Newton step would square it).
const CHORD_RATE: f64 = 0.25;

/// The step grows after a corrector that needed at most this many chord iterations.
const CHORD_GROW_ITERATIONS: usize = 3;

/// The HB system that follows the parameter.
pub struct Tracker<'a> {
    pub family: &'a dyn ParameterFamily,
    pub reference: Fundamental,
    pub sys: HbSystem,
    pub lambda: f64,
    /// The harmonic loads and the sources at `lambda`, refound at each move into these
    /// buffers (no allocation per move).
    loads: Vec<HarmonicLoad>,
    sources: Vec<fundamental::Source>,
}

impl<'a> Tracker<'a> {
    /// A tracker at `lambda`, where `sys` already is; `reference` locks the sources' multiples.
    pub fn new(
        family: &'a dyn ParameterFamily,
        reference: Fundamental,
        sys: HbSystem,
        lambda: f64,
    ) -> Self {
        let sources = reference.sources.clone();
        Tracker {
            family,
            reference,
            sys,
            lambda,
            loads: Vec::new(),
            sources,
        }
    }

    /// `dR/dlambda` at (x, lambda) as the continuation's bordered matrix takes it: the forward
    /// difference `(R(x, lambda + h) - R(x, lambda)) / h`, `h = 1e-8 max(|lambda|, 1e-3
    /// range)` (truncation and round-off both ~1e-8 relative), into `out`, from `r =
    /// R(x, lambda)`; the tracker is left at lambda + h.
    pub fn parameter_derivative(
        &mut self,
        x: &[f64],
        lambda: f64,
        range: f64,
        r: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let h = 1e-8 * lambda.abs().max(1e-3 * range);
        self.set(lambda + h)?;
        self.sys.residual(x, out);
        for (o, ri) in out.iter_mut().zip(r) {
            *o = (*o - ri) / h;
        }
        Ok(())
    }

    /// Moves the system to parameter `lambda` (rebuilding the model) unless it is there.
    pub fn set(&mut self, lambda: f64) -> Result<()> {
        if lambda == self.lambda {
            return Ok(());
        }
        // Unknown until the move succeeds: a failure below leaves no half-moved state behind.
        self.lambda = f64::NAN;
        if self.family.update(self.sys.model_mut(), lambda)? {
            // The loads give the sources and (see `HbSystem::refresh_with_loads`) P F.
            let model = self.sys.model();
            model.harmonic_loads_into(&mut self.loads)?;
            fundamental::sources_into(model, &self.loads, &mut self.sources)?;
            let w = fundamental::locked_omega(&self.sources, &self.reference)?;
            self.sys.refresh_with_loads(w, &self.loads);
        } else {
            let m = self.family.at(lambda)?;
            let f = fundamental::locked_fundamental(
                &fundamental::sources(m.as_ref())?,
                &self.reference,
            )?;
            self.sys.set_model(m, f.omega);
        }
        self.lambda = lambda;
        Ok(())
    }
}

struct Work {
    r: Vec<f64>,
    rp: Vec<f64>,
    ext: Mat<f64>,
    rhs: Vec<f64>,
    lu: Lu,
    /// The blocks of `ext` (see [`border_blocks`]) and a flag per label.
    labels: Vec<usize>,
    touched: Vec<bool>,
    /// The last corrector step (scaled unknowns), for the Broyden update.
    delta: Vec<f64>,
}

/// Broyden's ("good") rank-one update of the stored bordered rows after a corrector step
/// `w.delta` that left the residual `w.r`: the stored rows `A` (see [`bordered_after_residual`])
/// solved `A delta = -r_old / s_x`, so the secant condition `A' delta = (r - r_old) / s_x` gives
/// `A' = A + (r / s_x) delta^T / (delta^T delta)`. Entries between blocks of `w.labels` are
/// left alone (the update stays block-diagonal; the arc-length row is linear and exact).
fn broyden_update(w: &mut Work, sx: f64) {
    let nd = w.r.len();
    let dd: f64 = w.delta.iter().map(|d| d * d).sum();
    if dd == 0.0 || !dd.is_finite() {
        return;
    }
    for j in 0..=nd {
        let dj = w.delta[j];
        if dj == 0.0 {
            continue;
        }
        let f = dj / (dd * sx);
        let lj = w.labels[j];
        for i in 0..nd {
            let ri = w.r[i];
            if ri != 0.0 && w.labels[i] == lj {
                w.ext[(i, j)] += ri * f;
            }
        }
    }
}

/// Labels the unknowns of the bordered system in `w.ext` with its uncoupled blocks: the DOF
/// groups of [`HbSystem::dof_blocks`], where every group that the border (the `R_lambda` column
/// or the tangent row) touches joins the parameter's block.
fn border_blocks(sys: &HbSystem, w: &mut Work) {
    let nd = w.labels.len() - 1;
    sys.dof_blocks(&mut w.labels[..nd]);
    w.touched.fill(false);
    for u in 0..nd {
        if w.ext[(u, nd)] != 0.0 || w.ext[(nd, u)] != 0.0 {
            w.touched[w.labels[u]] = true;
        }
    }
    for l in &mut w.labels[..nd] {
        if w.touched[*l] {
            *l = nd;
        }
    }
    w.labels[nd] = nd;
}

/// Fills `w.ext` with the bordered Jacobian at (x, lambda) with last row `t`, and `w.r` with
/// R(x, lambda) (unscaled): moves the tracker to lambda, evaluates the residual there and then
/// [`bordered_after_residual`] (which leaves the tracker at lambda + h).
#[allow(clippy::too_many_arguments)]
fn bordered(
    tr: &mut Tracker<'_>,
    w: &mut Work,
    x: &[f64],
    lambda: f64,
    t: &[f64],
    sx: f64,
    sl: f64,
) -> Result<()> {
    tr.set(lambda)?;
    tr.sys.residual(x, &mut w.r);
    bordered_after_residual(tr, w, x, lambda, t, sx, sl)
}

/// As [`bordered`] when the tracker is at lambda and `w.r` already holds R(x, lambda) from the
/// last residual evaluation (a converged corrector iterate): the Jacobian reuses its samples.
/// In the scaled unknowns the first nd rows are `[J s_x, R_lambda s_l] / s_R`; they are stored
/// times `s_R / s_x`, as `[J, R_lambda s_l / s_x]` (a row scaling: the same solution, and J
/// goes into `w.ext` without a copy), so their right-hand sides are divided by `s_x` instead
/// of `s_R`. `R_lambda` is a forward difference
/// (h ~ sqrt(eps) relative: truncation and round-off both ~1e-8 relative, ample for a Jacobian
/// column) from one more residual at lambda + h, where the tracker is left.
#[allow(clippy::too_many_arguments)]
fn bordered_after_residual(
    tr: &mut Tracker<'_>,
    w: &mut Work,
    x: &[f64],
    lambda: f64,
    t: &[f64],
    sx: f64,
    sl: f64,
) -> Result<()> {
    let nd = x.len();
    debug_assert_eq!(tr.lambda, lambda);
    tr.sys
        .jacobian_after_residual(w.ext.as_mut().submatrix_mut(0, 0, nd, nd));
    tr.parameter_derivative(x, lambda, sl, &w.r, &mut w.rp)?;
    for i in 0..nd {
        w.ext[(i, nd)] = w.rp[i] * sl / sx;
    }
    set_border_row(w, t);
    border_blocks(&tr.sys, w);
    Ok(())
}

/// The bordered matrix's last row, `t`.
fn set_border_row(w: &mut Work, t: &[f64]) {
    let nd = t.len() - 1;
    for (j, tj) in t.iter().enumerate() {
        w.ext[(nd, j)] = *tj;
    }
}

/// The unit tangent at (x, lambda) continuing the direction `t_old`, into `t`.
#[allow(clippy::too_many_arguments)]
fn tangent(
    tr: &mut Tracker<'_>,
    w: &mut Work,
    x: &[f64],
    lambda: f64,
    t_old: &[f64],
    t: &mut [f64],
    sx: f64,
    sl: f64,
) -> Result<()> {
    bordered(tr, w, x, lambda, t_old, sx, sl)?;
    tangent_from_bordered(w, lambda, t, false)
}

/// As [`tangent`] when `w.ext` already holds the (unfactored) bordered Jacobian at the point
/// with last row `t_old`: the corrector's converged iterate leaves it there.
/// `factored`: the last solve of `w.lu` was with this very matrix, whose factors then serve.
fn tangent_from_bordered(w: &mut Work, lambda: f64, t: &mut [f64], factored: bool) -> Result<()> {
    let nd = t.len() - 1;
    w.rhs.fill(0.0);
    w.rhs[nd] = 1.0;
    let reused = if factored {
        w.lu.resolve_in_place(&mut w.rhs)
    } else {
        None
    };
    let ok = reused.unwrap_or_else(|| {
        w.lu.solve_blocks_in_place(w.ext.as_ref(), &mut w.rhs, Some(&w.labels))
    });
    if !ok {
        return Err(Error::numerical(
            "harmonic_balance continuation",
            format!("singular bordered Jacobian at parameter {lambda:.6e} (a branch point?)"),
        ));
    }
    let nrm = norm(&w.rhs);
    for (ti, zi) in t.iter_mut().zip(&w.rhs) {
        *ti = zi / nrm;
    }
    Ok(())
}

/// What a converged corrector left: its chord iterations and the fundamental at its parameter.
struct Corrected {
    iterations: usize,
    omega: f64,
}

/// The corrector of [`continue_branch`] from the prediction `y_pred` (scaled unknowns) on the
/// hyperplane through it normal to `t`: chord iterations on the bordered matrix (fresh at the
/// predicted point, Broyden-updated, refreshed at an iterate whose residual fell by less than
/// [`CHORD_RATE`]), into `xc`, `lc`. Converged when `||R|| <= tolerance ||P F||` with `P F`
/// at the iterate's own parameter (see [`residual_scale`]): a tolerance relative to the current
/// point, so a curve whose forcing grows along it (unbalance ~ speed^2) does not ask for a
/// residual below round-off. `None` (with `last_error` set) when it did not converge; on
/// convergence `w.ext` holds the matrix of the last step, factored in `w.lu` when
/// `iterations > 0`.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn correct(
    tr: &mut Tracker<'_>,
    w: &mut Work,
    xc: &mut [f64],
    lc: &mut f64,
    y_pred: &[f64],
    t: &[f64],
    sx: f64,
    sl: f64,
    max_iterations: usize,
    tolerance: f64,
    last_error: &mut String,
) -> Option<Corrected> {
    let nd = xc.len();
    xc.iter_mut().zip(y_pred).for_each(|(a, b)| *a = b * sx);
    *lc = y_pred[nd] * sl;
    let mut prev_rel = f64::INFINITY;
    for it in 0..=max_iterations {
        if let Err(e) = tr.set(*lc) {
            *last_error = e.to_string();
            return None;
        }
        tr.sys.residual(xc, &mut w.r);
        // At the iterate's parameter (the border below moves the tracker on by h).
        let omega = tr.sys.omega();
        let sr = residual_scale(&mut tr.sys, xc);
        if it == 0 {
            // The bordered matrix at the predicted point: the first step's, and the
            // tangent's when the prediction already converged.
            if let Err(e) = bordered_after_residual(tr, w, xc, *lc, t, sx, sl) {
                *last_error = e.to_string();
                return None;
            }
        }
        let rel = norm(&w.r) / sr;
        if !rel.is_finite() {
            *last_error = "non-finite residual".into();
            return None;
        }
        if rel <= tolerance {
            return Some(Corrected {
                iterations: it,
                omega,
            });
        }
        if it == max_iterations {
            *last_error = format!(
                "corrector did not converge in {it} iterations (relative residual {rel:.3e})"
            );
            return None;
        }
        if it > 0 {
            if rel > CHORD_RATE * prev_rel {
                if let Err(e) = bordered_after_residual(tr, w, xc, *lc, t, sx, sl) {
                    *last_error = e.to_string();
                    return None;
                }
            } else {
                broyden_update(w, sx);
            }
        }
        prev_rel = rel;
        // Rows 0..nd of the bordered system are stored times s_R / s_x (see `bordered`).
        for i in 0..nd {
            w.rhs[i] = -w.r[i] / sx;
        }
        let arc: f64 = (0..nd)
            .map(|i| t[i] * (xc[i] / sx - y_pred[i]))
            .sum::<f64>()
            + t[nd] * (*lc / sl - y_pred[nd]);
        w.rhs[nd] = -arc;
        if !w
            .lu
            .solve_blocks_in_place(w.ext.as_ref(), &mut w.rhs, Some(&w.labels))
        {
            *last_error = format!("singular bordered Jacobian (relative residual {rel:.3e})");
            return None;
        }
        for i in 0..nd {
            xc[i] += w.rhs[i] * sx;
        }
        *lc += w.rhs[nd] * sl;
        w.delta.copy_from_slice(&w.rhs);
    }
    None
}

/// A turning point (fold) of the branch, located between two computed points and refined.
#[derive(Clone, Debug)]
pub struct Fold {
    /// The computed point just past it: its entry of [`Branch::turning_points`].
    pub index: usize,
    /// rad/s.
    pub parameter: f64,
    pub fundamental: f64,
    pub x: Vec<f64>,
    /// d lambda / ds of the unit tangent there (scaled): zero at the exact fold; below
    /// [`FOLD_TANGENT_TOLERANCE`] when `refined`.
    pub tangent_parameter: f64,
    /// False when the refinement failed: then the point is the last converged iterate of it
    /// (between the two computed points, closer to the fold than either) and a note says why.
    pub refined: bool,
}

/// The fold refinement stops when the parameter component of the unit tangent (scaled) is
/// below this: near a fold `lambda(s) = lambda* - kappa (s - s*)^2 / 2` and `t_lambda =
/// -kappa (s - s*)`, so the parameter is then within `t_lambda^2 / (2 kappa)` ~ 1e-14 / kappa
/// (scaled by the range) of the fold's.
pub const FOLD_TANGENT_TOLERANCE: f64 = 1e-7;

/// Most corrector solves of one fold refinement (each is one point's work; 2-3 suffice).
const FOLD_ITERATIONS: usize = 8;

/// One end of the arc that brackets a fold: a point (scaled unknowns) and its unit tangent.
struct ArcEnd {
    y: Vec<f64>,
    t: Vec<f64>,
}

/// The cubic Hermite `p(u)`, u in [0, 1], from `a` to `b` with the end tangents times the chord
/// length `d`, and its derivative, into `p`, `dp`.
fn hermite(a: &ArcEnd, b: &ArcEnd, d: f64, u: f64, p: &mut [f64], dp: &mut [f64]) {
    let (u2, u3) = (u * u, u * u * u);
    let (h00, h10, h01, h11) = (
        2.0 * u3 - 3.0 * u2 + 1.0,
        u3 - 2.0 * u2 + u,
        -2.0 * u3 + 3.0 * u2,
        u3 - u2,
    );
    let (g00, g10, g01, g11) = (
        6.0 * u2 - 6.0 * u,
        3.0 * u2 - 4.0 * u + 1.0,
        -6.0 * u2 + 6.0 * u,
        3.0 * u2 - 2.0 * u,
    );
    for i in 0..p.len() {
        p[i] = h00 * a.y[i] + h10 * d * a.t[i] + h01 * b.y[i] + h11 * d * b.t[i];
        dp[i] = g00 * a.y[i] + g10 * d * a.t[i] + g01 * b.y[i] + g11 * d * b.t[i];
    }
}

/// Where the parameter component of [`hermite`] has its extremum on (0, 1): the root of the
/// quadratic `dp_lambda(u)` between the ends (where it changes sign); the secant root of the
/// end tangents' parameter components if the quadratic has none there.
fn hermite_extremum(a: &ArcEnd, b: &ArcEnd, d: f64) -> f64 {
    let l = a.y.len() - 1;
    let (ya, yb, ta, tb) = (a.y[l], b.y[l], d * a.t[l], d * b.t[l]);
    // dp/du = c2 u^2 + c1 u + c0.
    let c2 = 6.0 * ya + 3.0 * ta - 6.0 * yb + 3.0 * tb;
    let c1 = -6.0 * ya - 4.0 * ta + 6.0 * yb - 2.0 * tb;
    let c0 = ta;
    let secant = ta / (ta - tb);
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if c2.abs() > 1e-12 * (c1.abs() + c0.abs()) && disc >= 0.0 {
        let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
        for u in [q / c2, c0 / q] {
            if u > 0.0 && u < 1.0 {
                return u;
            }
        }
    } else if c1 != 0.0 {
        let u = -c0 / c1;
        if u > 0.0 && u < 1.0 {
            return u;
        }
    }
    secant
}

/// Locates the fold between the computed points `a` and `b` (scaled unknowns and unit tangents
/// whose parameter components have opposite signs): regula falsi in the arc length on
/// `t_lambda`, each guess the extremum in lambda of the cubic Hermite through the bracket's
/// ends ([`hermite_extremum`]), corrected on the hyperplane normal to the cubic's tangent
/// there (which lies along x at the fold: the bordered matrix stays regular there, as
/// `R_lambda` is outside the range of the singular `J`), its tangent from the corrector's
/// matrix; the new point replaces the end whose `t_lambda` has its sign. Stops when
/// `|t_lambda| <= FOLD_TANGENT_TOLERANCE`. Returns the point (x, lambda, fundamental,
/// t_lambda) and whether it met the tolerance; `Err` with the reason when no corrector
/// converged.
#[allow(clippy::too_many_arguments)]
fn refine_fold(
    tr: &mut Tracker<'_>,
    w: &mut Work,
    mut a: ArcEnd,
    mut b: ArcEnd,
    sx: f64,
    sl: f64,
    params: &ContinuationParams,
    newton: &NewtonParams,
) -> std::result::Result<(Vec<f64>, f64, f64, f64, bool), String> {
    let nd = a.y.len() - 1;
    let (mut p, mut dp) = (vec![0.0; nd + 1], vec![0.0; nd + 1]);
    let mut xc = vec![0.0; nd];
    let mut lc = 0.0;
    let mut t_new = vec![0.0; nd + 1];
    let mut last_error = String::new();
    let mut best: Option<(Vec<f64>, f64, f64, f64)> = None;
    for _ in 0..FOLD_ITERATIONS {
        let d = norm(
            &a.y.iter()
                .zip(&b.y)
                .map(|(u, v)| v - u)
                .collect::<Vec<f64>>(),
        );
        let u = hermite_extremum(&a, &b, d);
        hermite(&a, &b, d, u, &mut p, &mut dp);
        let nrm = norm(&dp);
        if !(nrm > 0.0) {
            break;
        }
        dp.iter_mut().for_each(|v| *v /= nrm);
        let Some(c) = correct(
            tr,
            w,
            &mut xc,
            &mut lc,
            &p,
            &dp,
            sx,
            sl,
            params.corrector_iterations,
            newton.tolerance,
            &mut last_error,
        ) else {
            break;
        };
        if let Err(e) = tangent_from_bordered(w, lc, &mut t_new, c.iterations > 0) {
            last_error = e.to_string();
            break;
        }
        let tl = t_new[nd];
        best = Some((xc.clone(), lc, c.omega, tl));
        if tl.abs() <= FOLD_TANGENT_TOLERANCE {
            return Ok((xc, lc, c.omega, tl, true));
        }
        let end = ArcEnd {
            y: xc
                .iter()
                .map(|v| v / sx)
                .chain(std::iter::once(lc / sl))
                .collect(),
            t: t_new.clone(),
        };
        if (tl > 0.0) == (a.t[nd] > 0.0) {
            a = end;
        } else {
            b = end;
        }
    }
    match best {
        Some((x, l, om, tl)) => Ok((x, l, om, tl, false)),
        None => Err(last_error),
    }
}

/// Continues from the converged solution `x0` at `start` towards `stop` (rad/s).
/// `to_user(lambda)` converts a parameter value to config units for messages.
///
/// The last point is exactly `stop`: a step that passes it is accepted only when a Newton solve
/// at `stop` (from the interpolation between its ends) converges; otherwise the step is halved
/// as for a failed corrector. A turning point between two points is refined
/// (`refine_fold`) into [`Branch::folds`].
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
pub fn continue_branch(
    tr: &mut Tracker<'_>,
    x0: Vec<f64>,
    start: f64,
    stop: f64,
    params: &ContinuationParams,
    newton: &NewtonParams,
    to_user: &dyn Fn(f64) -> f64,
    lu: LuKind,
) -> Result<Branch> {
    let nd = x0.len();
    let dir = (stop - start).signum();
    let sl = (stop - start).abs();
    let mut sx = x0.iter().fold(0.0, |m: f64, v| m.max(v.abs())).max(1e-300);
    let unit = |user_step: f64| params.parameter.to_si(user_step) / sl;
    let (mut ds, ds_min, ds_max) = (
        unit(params.step),
        unit(params.min_step()),
        unit(params.max_step()),
    );
    let mut w = Work {
        r: vec![0.0; nd],
        rp: vec![0.0; nd],
        ext: Mat::zeros(nd + 1, nd + 1),
        rhs: vec![0.0; nd + 1],
        lu: Lu::new(nd + 1, lu),
        labels: vec![0; nd + 1],
        touched: vec![false; nd + 1],
        delta: vec![0.0; nd + 1],
    };
    let mut t = vec![0.0; nd + 1];
    let mut t_old = vec![0.0; nd + 1];
    t_old[nd] = dir;
    let mut x = x0;
    let mut lambda = start;
    tr.set(start)?;
    let omega_start = tr.sys.omega();
    tangent(tr, &mut w, &x, lambda, &t_old.clone(), &mut t, sx, sl)?;
    let mut branch = Branch {
        points: vec![BranchPoint {
            parameter: start,
            fundamental: omega_start,
            x: x.clone(),
            iterations: 0,
            tangent_parameter: t[nd],
        }],
        turning_points: Vec::new(),
        folds: Vec::new(),
        complete: false,
        notes: Vec::new(),
    };
    // The previous accepted point (x, lambda) and its tangent, for the predictor.
    let mut previous: Option<(Vec<f64>, f64, Vec<f64>)> = None;
    let mut y_pred = vec![0.0; nd + 1];
    let mut xc = vec![0.0; nd];
    let mut lc = 0.0;
    let mut t_new = vec![0.0; nd + 1];
    let mut last_error = String::new();
    let mut landing = Newton::new(nd, lu);
    while branch.points.len() < params.max_points {
        whirl_core::cancel::check("harmonic_balance continuation")?;
        // Predictor: the cubic through the previous point and this one with their tangents
        // (Hermite, in the arc length s, extrapolated to ds: an error O(ds^4) where the
        // tangent alone leaves O(ds^2)); along the tangent at the first point.
        for i in 0..nd {
            y_pred[i] = x[i] / sx + ds * t[i];
        }
        y_pred[nd] = lambda / sl + ds * t[nd];
        if let Some((xp, lp, tp)) = &previous {
            // y_prev - y in the current scaling, its length d (~ the arc length back).
            let back = |i: usize| {
                if i < nd {
                    (xp[i] - x[i]) / sx
                } else {
                    (lp - lambda) / sl
                }
            };
            let d = (0..=nd).map(|i| back(i) * back(i)).sum::<f64>().sqrt();
            if d > 0.0 {
                // p(s) = y + s t + a s^2 + b s^3 with p(-d) = y_prev, p'(-d) = t_prev.
                let (r, r2) = (ds / d, (ds / d) * (ds / d));
                for (i, yi) in y_pred.iter_mut().enumerate() {
                    let ai = back(i) + d * t[i];
                    let bi = d * (tp[i] - t[i]);
                    // a s^2 = (3A + dB) (s/d)^2, b s^3 = (B d + 2A) (s/d)^3.
                    *yi += (3.0 * ai + bi) * r2 + (bi + 2.0 * ai) * r2 * r;
                }
            }
        }
        let corrected = correct(
            tr,
            &mut w,
            &mut xc,
            &mut lc,
            &y_pred,
            &t,
            sx,
            sl,
            params.corrector_iterations,
            newton.tolerance,
            &mut last_error,
        );
        // At a converged iterate: the tangent from the bordered matrix of the last step (the
        // Jacobian at the predicted point, Broyden-updated; its factors reused), one step of
        // size ~ the predictor's error away from the point.
        let mut accepted = match corrected {
            Some(c) => {
                // The matrix of the last corrector step (unchanged since it was factored).
                tangent_from_bordered(&mut w, lc, &mut t_new, c.iterations > 0)?;
                let cos: f64 = t.iter().zip(&t_new).map(|(a, b)| a * b).sum();
                if cos < 0.9 && ds > ds_min {
                    last_error = format!("the tangent turned too fast (cos {cos:.3})");
                    None
                } else {
                    Some(c)
                }
            }
            None => None,
        };
        // Past the end: land exactly on `stop` by a Newton solve from the interpolation, or
        // take a shorter step.
        if accepted.is_some() && dir * (lc - stop) >= 0.0 {
            let a = (stop - lambda) / (lc - lambda);
            let mut xs: Vec<f64> = x.iter().zip(&xc).map(|(p, q)| p + a * (q - p)).collect();
            tr.set(stop)?;
            match landing.solve(&mut tr.sys, &mut xs, newton, "harmonic_balance") {
                Ok(st) => {
                    branch.points.push(BranchPoint {
                        parameter: stop,
                        fundamental: tr.sys.omega(),
                        x: xs,
                        iterations: st.iterations,
                        tangent_parameter: t_new[nd],
                    });
                    branch.complete = true;
                    return Ok(branch);
                }
                Err(e) => {
                    last_error = format!("the solve at stop from a step past it failed: {e}");
                    accepted = None;
                }
            }
        }
        let Some(c) = accepted else {
            ds *= 0.5;
            if ds < ds_min {
                let p = branch.points.last().map_or(start, |p| p.parameter);
                return Err(Error::numerical(
                    "harmonic_balance continuation",
                    format!(
                        "stuck at {} = {:.6} after {} points: no step down to min_step {} \
                         converged ({last_error}); lower min_step, raise corrector_iterations or \
                         harmonics",
                        tr.family.describe(),
                        to_user(p),
                        branch.points.len(),
                        params.min_step()
                    ),
                ));
            }
            continue;
        };
        if c.iterations <= CHORD_GROW_ITERATIONS {
            ds = (ds * 1.5).min(ds_max);
        }
        if t_new[nd] * t[nd] < 0.0 {
            let index = branch.points.len();
            branch.turning_points.push(index);
            let scaled = |x: &[f64], l: f64| -> Vec<f64> {
                x.iter()
                    .map(|v| v / sx)
                    .chain(std::iter::once(l / sl))
                    .collect()
            };
            let a = ArcEnd {
                y: scaled(&x, lambda),
                t: t.clone(),
            };
            let b = ArcEnd {
                y: scaled(&xc, lc),
                t: t_new.clone(),
            };
            let (fold_x, parameter, fundamental, tangent_parameter, refined) =
                match refine_fold(tr, &mut w, a, b, sx, sl, params, newton) {
                    Ok((xf, lf, omega, tl, refined)) => {
                        if !refined {
                            branch.notes.push(format!(
                                "the turning point near {} = {:.6} was refined only to a tangent \
                                 parameter component {tl:.1e}",
                                tr.family.describe(),
                                to_user(lf)
                            ));
                        }
                        (xf, lf, omega, tl, refined)
                    }
                    Err(e) => {
                        // The nearer computed point stands in.
                        let (xf, lf, omega, tl) = if t[nd].abs() < t_new[nd].abs() {
                            let p = branch.points.last().expect("the start point is there");
                            (p.x.clone(), lambda, p.fundamental, t[nd])
                        } else {
                            (xc.clone(), lc, c.omega, t_new[nd])
                        };
                        branch.notes.push(format!(
                            "the turning point near {} = {:.6} could not be refined ({e}): the \
                             nearest computed point stands in",
                            tr.family.describe(),
                            to_user(lf)
                        ));
                        (xf, lf, omega, tl, false)
                    }
                };
            let fold = Fold {
                index,
                parameter,
                fundamental,
                x: fold_x,
                tangent_parameter,
                refined,
            };
            branch.folds.push(fold);
        }
        let prev_lambda = lambda;
        let prev_x = std::mem::replace(&mut x, xc.clone());
        lambda = lc;
        match &mut previous {
            Some((xp, lp, tp)) => {
                xp.copy_from_slice(&prev_x);
                *lp = prev_lambda;
                tp.copy_from_slice(&t);
            }
            None => previous = Some((prev_x, prev_lambda, t.clone())),
        }
        t.copy_from_slice(&t_new);
        // The coefficient scale follows the largest amplitude met so far (the tangent is
        // re-expressed in the new scaling), so a resonance peak does not cost a thousand steps.
        let amp = x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        if amp > sx {
            let tp = &mut previous.as_mut().expect("set above").2;
            for v in [&mut t, tp] {
                for ti in v.iter_mut().take(nd) {
                    *ti *= sx / amp;
                }
                let nrm = norm(v);
                v.iter_mut().for_each(|ti| *ti /= nrm);
            }
            sx = amp;
        }
        branch.points.push(BranchPoint {
            parameter: lambda,
            fundamental: c.omega,
            x: x.clone(),
            iterations: c.iterations,
            tangent_parameter: t[nd],
        });
        if dir * (lambda - start) < -0.01 * sl {
            branch.notes.push(format!(
                "the branch turned back and left the range through start at {} = {:.6}",
                tr.family.describe(),
                to_user(lambda)
            ));
            branch.complete = true;
            return Ok(branch);
        }
    }
    branch.notes.push(format!(
        "stopped after max_points = {} points at {} = {:.6}, before stop",
        params.max_points,
        tr.family.describe(),
        to_user(lambda)
    ));
    Ok(branch)
}
