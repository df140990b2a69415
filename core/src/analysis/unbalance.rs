//! Unbalance response against speed (the Bode and polar plots of rotordynamics) and the API 684
//! figures of its peaks: critical speed, amplification factor, separation margins.
//!
//! # The response
//!
//! At each speed Omega the rotor's unbalance load ([`crate::Rotor::unbalance_load_into`],
//! `F(t) = F_c cos(Omega t) + F_s sin(Omega t)`, growing as Omega^2) drives the linear
//! time-invariant part of the model at that speed ([`Model::at_speed`]): one steady-state solve of
//! spec section 4, Eq. 46-47, in complex form
//!
//! ```text
//! (K - Omega^2 M + i Omega (C + G)) Q = F_c - i F_s,   q(t) = Re(Q e^{i Omega t}) = q_c cos + q_s sin
//! ```
//!
//! (`q_c = Re Q`, `q_s = -Im Q`). Time-varying matrix terms (a base rotation's) are dropped and
//! nonlinear forces linearised about q = 0 (their Jacobian there added to K and C), as the Campbell
//! diagram does; both are noted. Only the unbalance is applied: other loads superpose.
//!
//! # Phase convention
//!
//! For each output point P and direction d (x or y), `d(t) = A cos(Omega t - phi)`: `A >= 0` the
//! amplitude (m), `phi` the phase lag in degrees in [0, 360) behind the rotor's reference angle
//! (the spin angle, 0 along +x at t = 0, [`crate::Rotor::spin_angle`]). So `A cos(phi) = d_c`,
//! `A sin(phi) = d_s`. A direction with zero amplitude has phase 0, except at Omega = 0, where
//! the amplitude is 0 and the phase is its limit as Omega -> 0 (the static deflection under the
//! unbalance's direction: `K q = F(1 rad/s)`). The orbit of P is an ellipse; its semi-major axis
//! is [`super::harmonic::ellipse_max_radius`].
//!
//! # API 684 figures
//!
//! Per point, each strict interior local maximum of the semi-major axis over the speed grid is a
//! response peak; its critical speed `N_c` is refined by golden-section search on the exact
//! response between its grid neighbours. The half-power points `N_1 < N_c < N_2` are where the
//! response falls to `A_peak / sqrt(2)` (API 684's "0.707 x peak"), refined by bisection on the
//! exact response; the amplification factor is `AF = N_c / (N_2 - N_1)` (API RP 684 and API 617,
//! the clauses ross-report's `report/analysis.py` cites as API 684 SP6.8.2.1). A half-power point that is not reached inside the speed
//! range, or not before the response rises to another peak, leaves AF undefined, and the result
//! says which.
//!
//! Separation margins against an operating range `[N_min, N_max]` ([`separation_margin`]; API
//! RP 684 and API 617, cited by ross-report as API 684 SP6.8.2.10; the actual margin below the
//! range as a percentage of the minimum speed, as API 617 words it, where ross-report divides by
//! `N_c`):
//!
//! - `AF < 2.5`: the response is critically damped; no separation margin is required;
//! - `AF >= 2.5`, `N_c` below `N_min`: required `SM = min(16, 17 (1 - 1 / (AF - 1.5)))` % of
//!   `N_min`, actual `SM = 100 (N_min - N_c) / N_min`;
//! - `AF >= 2.5`, `N_c` above `N_max` (the maximum continuous speed): required
//!   `SM = min(26, 10 + 17 (1 - 1 / (AF - 1.5)))` % of `N_max`, actual
//!   `SM = 100 (N_c - N_max) / N_max`;
//! - `AF >= 2.5`, `N_c` inside the range: fails.
//!
//! A peak passes when its actual margin is at least the required one. Since the required margin
//! is at most 16 % (below) or 26 % (above), a peak whose AF is undefined still passes when its
//! actual margin is at least that cap; otherwise its verdict is undetermined. The overall verdict
//! also needs the sweep to cover the band where a critical speed could fail,
//! `[0.84 N_min, 1.26 N_max]` ([`coverage_band`]), since a peak outside the swept speeds is not
//! seen.
//!
//! # Calling it
//!
//! ```text
//! let solver = UnbalanceSolver::new(model.as_ref())?;      // refuses non-rotors, no unbalance
//! let r = solver.sweep(&speeds_rad_s)?;                    // r.response[speed][point]
//! let at = solver.response(speed)?;                        // one speed: at[point].x.amplitude, .phase_deg
//! let (qc, qs) = solver.dof_response(speed)?;              // every DOF: q = qc cos + qs sin
//! let peaks = solver.peaks(&r, point)?;                    // N_c, N_1, N_2, AF per peak
//! let m = separation_margin(n_c_rpm, peaks[0].amplification_factor, (min_rpm, max_rpm));
//! ```

use super::campbell::Instability;
use super::harmonic::{dot, ellipse_max_radius, HarmonicWork, LinearMatrices};
use crate::{Error, Model, OutputPoint, Result};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{c64, Mat, Par};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::FRAC_1_SQRT_2;

/// The name errors and notes give this analysis.
pub const ANALYSIS: &str = "unbalance_response";

/// From this many DOFs on, each speed is one complex n x n LU of faer (blocked); below it the
/// real 2n x 2n system of [`LinearMatrices::solve_into`] with the small in-place LU (the rigid
/// rotor's 5 DOFs). Both give the same response (a test checks them against each other).
pub const FAER_MIN_NDOF: usize = 24;

/// The stability of the linear system is checked at every speed (an eigenvalue solve) for models
/// of at most this many DOFs; larger ones are noted (run a `campbell` analysis for them).
pub const STABILITY_MAX_NDOF: usize = 60;

/// One direction of a point: `d(t) = amplitude cos(Omega t - phase)` (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Phasor {
    /// m (or the unit of the DOF for a point that is a DOF).
    pub amplitude: f64,
    /// Phase lag behind the reference angle, degrees in [0, 360).
    pub phase_deg: f64,
}

impl Phasor {
    /// The phasor of `d(t) = c cos(Omega t) + s sin(Omega t)`.
    pub fn from_cos_sin(c: f64, s: f64) -> Self {
        Phasor {
            amplitude: c.hypot(s),
            phase_deg: lag_deg(c, s),
        }
    }
    /// `(d_c, d_s)`: the cos and sin coefficients.
    pub fn cos_sin(&self) -> (f64, f64) {
        let (s, c) = self.phase_deg.to_radians().sin_cos();
        (self.amplitude * c, self.amplitude * s)
    }
}

/// `atan2(s, c)` in degrees, in [0, 360).
fn lag_deg(c: f64, s: f64) -> f64 {
    let p = s.atan2(c).to_degrees();
    let p = if p < 0.0 { p + 360.0 } else { p };
    if p >= 360.0 {
        0.0
    } else {
        p
    }
}

/// The response of one output point at one speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PointResponse {
    pub x: Phasor,
    pub y: Phasor,
}

impl PointResponse {
    /// Semi-major axis of the orbit ellipse (m): the largest `sqrt(x^2 + y^2)` over a cycle.
    pub fn major(&self) -> f64 {
        let (xc, xs) = self.x.cos_sin();
        let (yc, ys) = self.y.cos_sin();
        ellipse_max_radius(xc, xs, yc, ys)
    }
    /// Semi-minor axis of the orbit ellipse (m).
    pub fn minor(&self) -> f64 {
        let (xc, xs) = self.x.cos_sin();
        let (yc, ys) = self.y.cos_sin();
        let (a, b, c) = (xc * xc + yc * yc, xs * xs + ys * ys, xc * xs + yc * ys);
        ((a + b) / 2.0 - (((a - b) / 2.0).powi(2) + c * c).sqrt())
            .max(0.0)
            .sqrt()
    }
}

/// The unbalance response over a list of speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnbalanceResponse {
    /// rad/s, as given.
    pub speeds: Vec<f64>,
    /// The output points ([`crate::reported_points`]) in order.
    pub points: Vec<String>,
    /// Per point, whether it moves in y at all (a point that is a DOF moves along x only).
    pub has_y: Vec<bool>,
    /// `response[speed][point]`.
    pub response: Vec<Vec<PointResponse>>,
    /// Eigenvalues with positive real part at any speed (the steady state there is a particular
    /// solution only, not what the system does).
    pub unstable: Vec<Instability>,
    /// What was dropped or linearised.
    pub notes: Vec<String>,
}

impl UnbalanceResponse {
    /// The semi-major axis of point `p` at every speed.
    pub fn major(&self, p: usize) -> Vec<f64> {
        self.response.iter().map(|r| r[p].major()).collect()
    }
}

/// The unbalance response of `model` at `speeds` (rad/s, each >= 0), in parallel over speeds:
/// [`UnbalanceSolver::new`] then [`UnbalanceSolver::sweep`].
pub fn unbalance_response(model: &dyn Model, speeds: &[f64]) -> Result<UnbalanceResponse> {
    UnbalanceSolver::new(model)?.sweep(speeds)
}

/// A model set up for unbalance responses at any speed: what the sweep, the peak refinement and
/// a caller comparing against another code at chosen speeds use.
#[derive(Debug)]
pub struct UnbalanceSolver {
    /// The time-invariant part of the model (its rotor at the config's speed).
    base: Box<dyn Model>,
    points: Vec<OutputPoint>,
    notes: Vec<String>,
}

impl UnbalanceSolver {
    /// Refuses a model without the rotor capability or without unbalance (one line naming the
    /// analysis); drops time-varying terms and notes it; notes the linearisation of nonlinear
    /// forces.
    pub fn new(model: &dyn Model) -> Result<Self> {
        let rotor = model.rotor().ok_or_else(|| {
            Error::not_applicable(
                ANALYSIS,
                "the model does not spin (no rotor capability): an unbalance response needs a rotor model",
            )
        })?;
        let n = model.ndof();
        let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
        if !rotor.unbalance_load_into(1.0, &mut fc, &mut fs)
            || fc.iter().chain(&fs).all(|v| *v == 0.0)
        {
            return Err(Error::not_applicable(
                ANALYSIS,
                "the rotor has no unbalance (give the model an eccentricity or unbalance masses)",
            ));
        }
        let mut notes = Vec::new();
        let base = if model.is_time_invariant() {
            model.clone_box()
        } else {
            notes.extend(model.time_varying_note());
            model.time_invariant_part()
        };
        if base.rotor().is_none() {
            return Err(Error::not_applicable(
                ANALYSIS,
                "the model's time-invariant part has no rotor capability",
            ));
        }
        if !model.is_linear() {
            notes.push(
                "nonlinear forces linearised about q = 0 (their Jacobian there added to K and C)"
                    .into(),
            );
        }
        let points = crate::reported_points(base.as_ref());
        Ok(UnbalanceSolver {
            base,
            points,
            notes,
        })
    }

    /// The output points the response is reported at.
    pub fn points(&self) -> &[OutputPoint] {
        &self.points
    }

    /// The number of DOFs.
    pub fn ndof(&self) -> usize {
        self.base.ndof()
    }

    /// What the solver dropped or linearised.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Buffers for [`UnbalanceSolver::response_into`]: one per thread.
    pub fn work(&self) -> UnbalanceWork {
        UnbalanceWork::new(self.ndof(), None)
    }

    /// The steady-state DOF response `(q_c, q_s)` at `speed` (rad/s, >= 0):
    /// `q(t) = q_c cos(speed t) + q_s sin(speed t)`. At speed 0 it is zero.
    pub fn dof_response(&self, speed: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        let mut work = self.work();
        self.solve(speed, &mut work)?;
        let n = self.ndof();
        let scale = if speed == 0.0 { 0.0 } else { 1.0 };
        Ok((
            work.qc[..n].iter().map(|v| v * scale).collect(),
            work.qs[..n].iter().map(|v| v * scale).collect(),
        ))
    }

    /// The response of every point at `speed` (rad/s, >= 0).
    pub fn response(&self, speed: f64) -> Result<Vec<PointResponse>> {
        let mut out = vec![PointResponse::default(); self.points.len()];
        self.response_into(speed, &mut self.work(), &mut out)?;
        Ok(out)
    }

    /// [`UnbalanceSolver::response`] into `out` (one entry per point) with the buffers of `work`.
    pub fn response_into(
        &self,
        speed: f64,
        work: &mut UnbalanceWork,
        out: &mut [PointResponse],
    ) -> Result<()> {
        self.solve(speed, work)?;
        let zero = speed == 0.0;
        for (o, p) in out.iter_mut().zip(&self.points) {
            let mut x = Phasor::from_cos_sin(dot(&p.x_row, &work.qc), dot(&p.x_row, &work.qs));
            let mut y = Phasor::from_cos_sin(dot(&p.y_row, &work.qc), dot(&p.y_row, &work.qs));
            if zero {
                // The limit phase of the unit-speed load's static deflection; amplitude 0.
                x.amplitude = 0.0;
                y.amplitude = 0.0;
            }
            *o = PointResponse { x, y };
        }
        Ok(())
    }

    /// The semi-major axis of point `point` at `speed`.
    fn major_at(&self, speed: f64, point: usize, work: &mut UnbalanceWork) -> Result<f64> {
        self.solve(speed, work)?;
        let p = &self.points[point];
        let (qc, qs) = (&work.qc, &work.qs);
        let r = ellipse_max_radius(
            dot(&p.x_row, qc),
            dot(&p.x_row, qs),
            dot(&p.y_row, qc),
            dot(&p.y_row, qs),
        );
        Ok(if speed == 0.0 { 0.0 } else { r })
    }

    /// Solves for `(q_c, q_s)` into `work.qc`, `work.qs` at `speed`; at speed 0 the static
    /// deflection under the unit-speed load (the phase limit, see the module doc).
    fn solve(&self, speed: f64, work: &mut UnbalanceWork) -> Result<()> {
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(Error::not_applicable(
                ANALYSIS,
                format!("speed {speed} rad/s: speeds must be finite and >= 0"),
            ));
        }
        let n = self.ndof();
        let model = self.base.at_speed(speed);
        let rotor = model.rotor().or(self.base.rotor()).ok_or_else(|| {
            Error::not_applicable(ANALYSIS, "the model at this speed does not spin")
        })?;
        let load_speed = if speed == 0.0 { 1.0 } else { speed };
        rotor.unbalance_load_into(load_speed, &mut work.fc, &mut work.fs);
        let mats = &mut work.mats;
        model.mass(0.0, mats.m.as_mut());
        model.damping(0.0, work.c.as_mut());
        model.gyroscopic(0.0, work.g.as_mut());
        model.stiffness(0.0, mats.k.as_mut());
        if !model.is_linear() {
            model.nonlinear_jacobian(
                0.0,
                &work.zero,
                &work.zero,
                work.jq.as_mut(),
                work.jqd.as_mut(),
            );
        } else {
            work.jq.fill(0.0);
            work.jqd.fill(0.0);
        }
        for j in 0..n {
            for i in 0..n {
                mats.d[(i, j)] = work.c[(i, j)] + work.g[(i, j)] + work.jqd[(i, j)];
                mats.k[(i, j)] += work.jq[(i, j)];
            }
        }
        let rpm = crate::units::rad_s_to_rpm(speed);
        if work.use_faer {
            let a = work.a.as_mut();
            let mut a = a;
            for j in 0..n {
                for i in 0..n {
                    a[(i, j)] = c64::new(
                        mats.k[(i, j)] - speed * speed * mats.m[(i, j)],
                        speed * mats.d[(i, j)],
                    );
                }
            }
            for i in 0..n {
                work.rhs[(i, 0)] = c64::new(work.fc[i], -work.fs[i]);
            }
            if !(0..n).all(|j| (0..n).all(|i| a[(i, j)].re.is_finite() && a[(i, j)].im.is_finite()))
            {
                return Err(overflow(rpm));
            }
            let stack = MemStack::new(&mut work.buf);
            let (_, perm) = factor::lu_in_place(
                a.rb_mut(),
                &mut work.perm,
                &mut work.perm_inv,
                Par::Seq,
                stack,
                Default::default(),
            );
            let stack = MemStack::new(&mut work.buf);
            solve::solve_in_place(a.rb(), a.rb(), perm, work.rhs.as_mut(), Par::Seq, stack);
            for i in 0..n {
                let v = work.rhs[(i, 0)];
                work.qc[i] = v.re;
                work.qs[i] = -v.im;
            }
            if !work.qc.iter().chain(&work.qs).all(|v| v.is_finite()) {
                return Err(singular(rpm));
            }
        } else {
            let (qc, qs) = mats
                .solve_into(speed, &work.fc, &work.fs, &mut work.small)
                .map_err(|e| match e.to_string().contains("singular") {
                    true => singular(rpm),
                    false => overflow(rpm),
                })?;
            work.qc.copy_from_slice(qc);
            work.qs.copy_from_slice(qs);
        }
        Ok(())
    }

    /// The response at every one of `speeds` (rad/s, each >= 0), in parallel (buffers per
    /// thread), with the stability of the linear system at each speed
    /// ([`STABILITY_MAX_NDOF`]).
    pub fn sweep(&self, speeds: &[f64]) -> Result<UnbalanceResponse> {
        self.sweep_checked(speeds, self.ndof() <= STABILITY_MAX_NDOF)
    }

    /// [`UnbalanceSolver::sweep`] without the stability check (`unstable` empty, not noted):
    /// for extra samples of a sweep whose stability is already known (a plot's dense speeds).
    pub fn sweep_unchecked(&self, speeds: &[f64]) -> Result<UnbalanceResponse> {
        let mut r = self.sweep_checked(speeds, false)?;
        r.notes.retain(|n| !n.starts_with("stability not checked"));
        Ok(r)
    }

    fn sweep_checked(&self, speeds: &[f64], check_stability: bool) -> Result<UnbalanceResponse> {
        if let Some((i, w)) = speeds
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
        {
            return Err(Error::invalid(
                format!("speeds_rpm[{i}]"),
                format!(
                    "must be finite and >= 0, got {} rpm",
                    crate::units::rad_s_to_rpm(*w)
                ),
            ));
        }
        let np = self.points.len();
        let per_speed = speeds
            .par_iter()
            .with_min_len(8)
            .map_init(
                || self.work(),
                |work, &w| {
                    crate::cancel::check("unbalance_response")?;
                    let mut row = vec![PointResponse::default(); np];
                    self.response_into(w, work, &mut row)?;
                    let unstable = if check_stability {
                        let mut notes = Vec::new();
                        let m = self.base.at_speed(w);
                        let u = super::harmonic::stability(m.as_ref(), &mut notes);
                        (u, notes)
                    } else {
                        (Vec::new(), Vec::new())
                    };
                    Ok((row, unstable))
                },
            )
            .collect::<Result<Vec<_>>>()?;
        let mut notes = self.notes.clone();
        if !check_stability && self.ndof() > STABILITY_MAX_NDOF {
            notes.push(format!(
                "stability not checked ({} DOFs > {STABILITY_MAX_NDOF}): run a campbell analysis for the log decrements",
                self.ndof()
            ));
        }
        let mut response = Vec::with_capacity(per_speed.len());
        let mut unstable = Vec::new();
        for (row, (u, n)) in per_speed {
            response.push(row);
            unstable.extend(u);
            for note in n {
                if !notes.contains(&note) {
                    notes.push(note);
                }
            }
        }
        Ok(UnbalanceResponse {
            speeds: speeds.to_vec(),
            points: self.points.iter().map(|p| p.name.clone()).collect(),
            has_y: self
                .points
                .iter()
                .map(|p| p.y_row.iter().any(|v| *v != 0.0))
                .collect(),
            response,
            unstable,
            notes,
        })
    }

    /// The response peaks of point `point`'s semi-major axis in `r` (a sweep of this solver),
    /// each refined on the exact response, with its half-power points and amplification factor
    /// (see the module doc).
    pub fn peaks(&self, r: &UnbalanceResponse, point: usize) -> Result<Vec<ResponsePeak>> {
        if point >= self.points.len() {
            return Err(Error::invalid(
                "point",
                format!("index {point} is out of range"),
            ));
        }
        let curve = r.major(point);
        let speeds = &r.speeds;
        let mut work = self.work();
        let mut f = |s: f64| self.major_at(s, point, &mut work);
        let mut out = Vec::new();
        for i in super::sweep::peaks(&curve) {
            let (speed, amplitude) =
                crate::math::golden_section_max(&mut f, speeds[i - 1], speeds[i + 1], 1e-10)?;
            let (speed, amplitude) = if amplitude >= curve[i] {
                (speed, amplitude)
            } else {
                (speeds[i], curve[i])
            };
            let level = amplitude * FRAC_1_SQRT_2;
            let lower = half_power(&mut f, speeds, &curve, i, speed, level, Side::Below)?;
            let upper = half_power(&mut f, speeds, &curve, i, speed, level, Side::Above)?;
            let amplification_factor = match (lower, upper) {
                (HalfPower::At(n1), HalfPower::At(n2)) if n2 > n1 => Some(speed / (n2 - n1)),
                _ => None,
            };
            out.push(ResponsePeak {
                point,
                speed,
                amplitude,
                grid_speed: speeds[i],
                grid_amplitude: curve[i],
                lower,
                upper,
                amplification_factor,
            });
        }
        Ok(out)
    }
}

/// A speed for a message: 6 significant decimals in the usual range, else in exponent form.
fn rpm_text(rpm: f64) -> String {
    if (1e-3..1e9).contains(&rpm.abs()) {
        format!("{rpm:.6}")
    } else {
        format!("{rpm:e}")
    }
}

fn singular(rpm: f64) -> Error {
    Error::numerical(
        ANALYSIS,
        format!(
            "the dynamic stiffness is singular at {} rpm (an undamped critical speed on the grid: add damping or move the speeds)",
            rpm_text(rpm)
        ),
    )
}

fn overflow(rpm: f64) -> Error {
    Error::numerical(
        ANALYSIS,
        format!(
            "the dynamic stiffness or the unbalance load overflows at {} rpm (the speed is too large)",
            rpm_text(rpm)
        ),
    )
}

/// The buffers of one thread of an unbalance sweep: the matrices, the load, the solution and
/// the LU workspace (small real or faer complex, by size).
pub struct UnbalanceWork {
    mats: LinearMatrices,
    c: Mat<f64>,
    g: Mat<f64>,
    jq: Mat<f64>,
    jqd: Mat<f64>,
    zero: Vec<f64>,
    fc: Vec<f64>,
    fs: Vec<f64>,
    qc: Vec<f64>,
    qs: Vec<f64>,
    use_faer: bool,
    small: HarmonicWork,
    a: Mat<c64>,
    rhs: Mat<c64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buf: MemBuffer,
}

impl std::fmt::Debug for UnbalanceWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UnbalanceWork")
            .field("ndof", &self.qc.len())
            .field("use_faer", &self.use_faer)
            .finish()
    }
}

impl UnbalanceWork {
    /// Buffers for `n` DOFs; `faer` forces the solver kind (tests), else by [`FAER_MIN_NDOF`].
    fn new(n: usize, faer: Option<bool>) -> Self {
        let use_faer = faer.unwrap_or(n >= FAER_MIN_NDOF);
        let z = || Mat::zeros(n, n);
        let (fn_, sn) = if use_faer { (n, 0) } else { (0, n) };
        let req = if use_faer {
            StackReq::any_of(&[
                factor::lu_in_place_scratch::<usize, c64>(n, n, Par::Seq, Default::default()),
                solve::solve_in_place_scratch::<usize, c64>(n, 1, Par::Seq),
            ])
        } else {
            StackReq::EMPTY
        };
        UnbalanceWork {
            mats: LinearMatrices {
                m: z(),
                d: z(),
                k: z(),
            },
            c: z(),
            g: z(),
            jq: z(),
            jqd: z(),
            zero: vec![0.0; n],
            fc: vec![0.0; n],
            fs: vec![0.0; n],
            qc: vec![0.0; n],
            qs: vec![0.0; n],
            use_faer,
            small: HarmonicWork::new(sn),
            a: Mat::zeros(fn_, fn_),
            rhs: Mat::zeros(fn_, 1),
            perm: vec![0; fn_],
            perm_inv: vec![0; fn_],
            buf: MemBuffer::new(req),
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Side {
    Below,
    Above,
}

/// A half-power point of a response peak.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "speed")]
pub enum HalfPower {
    /// The speed (rad/s) where the response crosses `A_peak / sqrt(2)`.
    At(f64),
    /// The response does not fall to `A_peak / sqrt(2)` inside the speed range on this side.
    OutsideRange,
    /// The response rises to another peak before it falls to `A_peak / sqrt(2)` (peaks too
    /// close for the half-power method).
    Merged,
}

impl HalfPower {
    /// The speed, when the point was found.
    pub fn speed(&self) -> Option<f64> {
        match self {
            HalfPower::At(s) => Some(*s),
            _ => None,
        }
    }
}

/// The half-power point of the peak at grid index `i` (refined at `peak`) on one side:
/// the first grid speed past which the response is below `level`, then bisection on the exact
/// response between it and its neighbour towards the peak.
fn half_power(
    f: &mut impl FnMut(f64) -> Result<f64>,
    speeds: &[f64],
    curve: &[f64],
    i: usize,
    peak: f64,
    level: f64,
    side: Side,
) -> Result<HalfPower> {
    let step = |j: usize| -> Option<usize> {
        match side {
            Side::Below => j.checked_sub(1),
            Side::Above => (j + 1 < curve.len()).then_some(j + 1),
        }
    };
    let mut j = i;
    loop {
        let Some(next) = step(j) else {
            return Ok(HalfPower::OutsideRange);
        };
        if curve[next] < level {
            // Bracket: [speeds[next], inner] with the response >= level at `inner`.
            let inner = if j == i || curve[j] < level {
                peak
            } else {
                speeds[j]
            };
            let (mut lo, mut hi) = (speeds[next], inner);
            // f(lo) < level <= f(hi) (lo, hi in either order).
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if (hi - lo).abs() <= 1e-12 * hi.abs().max(lo.abs()) || mid == lo || mid == hi {
                    break;
                }
                if f(mid)? < level {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Ok(HalfPower::At(0.5 * (lo + hi)));
        }
        if curve[next] > curve[j] && j != i {
            // Rising again towards another peak before reaching the level.
            return Ok(HalfPower::Merged);
        }
        j = next;
    }
}

/// One response peak of one point (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ResponsePeak {
    /// Index of the point.
    pub point: usize,
    /// Refined critical speed N_c (rad/s) and semi-major axis there (m).
    pub speed: f64,
    pub amplitude: f64,
    /// The grid's maximum.
    pub grid_speed: f64,
    pub grid_amplitude: f64,
    /// Half-power points N_1 (below) and N_2 (above).
    pub lower: HalfPower,
    pub upper: HalfPower,
    /// `N_c / (N_2 - N_1)`, when both half-power points were found.
    pub amplification_factor: Option<f64>,
}

/// Where a critical speed lies relative to the operating range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Position {
    Below,
    Inside,
    Above,
}

/// The verdict on one peak, or on a whole sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Fail,
    /// The data cannot decide (AF undefined and the margin below the largest requirement, or a
    /// sweep that does not cover the band where a critical speed could fail).
    Undetermined,
}

/// The separation-margin figures of one critical speed against an operating range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margin {
    pub position: Position,
    /// Required SM (%): `None` when none is required (AF < 2.5), or when AF is undefined.
    pub required_pct: Option<f64>,
    /// Actual SM (%): `100 (N_min - N_c) / N_min` below, `100 (N_c - N_max) / N_max` above;
    /// `None` inside the range.
    pub actual_pct: Option<f64>,
    pub verdict: Verdict,
    /// One line: why.
    pub reason: String,
}

/// The largest required SM (%) below the operating range (API 684: 16 %).
pub const MAX_SM_BELOW_PCT: f64 = 16.0;
/// The largest required SM (%) above the operating range (API 684: 26 %).
pub const MAX_SM_ABOVE_PCT: f64 = 26.0;
/// Below this AF a response is critically damped and needs no separation margin (API 684).
pub const AF_CRITICALLY_DAMPED: f64 = 2.5;

/// The required separation margin (%) of a critical speed with amplification factor `af` on
/// `position`'s side of the operating range (API 684, see the module doc): `None` when none is
/// required (`af < 2.5`) and for a critical speed inside the range (which fails for `af >= 2.5`).
pub fn required_separation_margin(af: f64, position: Position) -> Option<f64> {
    if af < AF_CRITICALLY_DAMPED {
        return None;
    }
    let base = 17.0 * (1.0 - 1.0 / (af - 1.5));
    match position {
        Position::Below => Some(base.min(MAX_SM_BELOW_PCT)),
        Position::Above => Some((10.0 + base).min(MAX_SM_ABOVE_PCT)),
        Position::Inside => None,
    }
}

/// The separation-margin verdict of critical speed `nc` with amplification factor `af` (`None`
/// when undefined) against the operating range `[min, max]` (same units as `nc`).
pub fn separation_margin(nc: f64, af: Option<f64>, (min, max): (f64, f64)) -> Margin {
    let (position, actual) = if nc < min {
        (Position::Below, Some(100.0 * (min - nc) / min))
    } else if nc > max {
        (Position::Above, Some(100.0 * (nc - max) / max))
    } else {
        (Position::Inside, None)
    };
    let cap = match position {
        Position::Below => MAX_SM_BELOW_PCT,
        _ => MAX_SM_ABOVE_PCT,
    };
    let (required, verdict, reason) = match (af, actual) {
        (Some(af), _) if af < AF_CRITICALLY_DAMPED => (
            None,
            Verdict::Pass,
            format!("AF {af:.3} < 2.5: critically damped, no separation margin required"),
        ),
        (Some(af), None) => (
            None,
            Verdict::Fail,
            format!("AF {af:.3} >= 2.5 inside the operating range"),
        ),
        (Some(af), Some(sm)) => {
            let req = required_separation_margin(af, position).unwrap_or(cap);
            if sm >= req {
                (
                    Some(req),
                    Verdict::Pass,
                    format!("AF {af:.3}: actual SM {sm:.2} % >= required {req:.2} %"),
                )
            } else {
                (
                    Some(req),
                    Verdict::Fail,
                    format!("AF {af:.3}: actual SM {sm:.2} % < required {req:.2} %"),
                )
            }
        }
        (None, Some(sm)) if sm >= cap => (
            None,
            Verdict::Pass,
            format!(
                "AF undefined, but the actual SM {sm:.2} % is at least the largest required ({cap} %)"
            ),
        ),
        (None, Some(sm)) => (
            None,
            Verdict::Undetermined,
            format!(
                "AF undefined (a half-power point is not in the data) and the actual SM {sm:.2} % is below the largest required ({cap} %)"
            ),
        ),
        (None, None) => (
            None,
            Verdict::Undetermined,
            "AF undefined (a half-power point is not in the data) for a peak inside the operating range".into(),
        ),
    };
    Margin {
        position,
        required_pct: required,
        actual_pct: actual,
        verdict,
        reason,
    }
}

/// The speed band where a critical speed could fail the separation-margin check for the
/// operating range `[min, max]`: `[(1 - 0.16) min, (1 + 0.26) max]` (the largest required
/// margins). A sweep that does not reach past both ends cannot clear a machine.
pub fn coverage_band((min, max): (f64, f64)) -> (f64, f64) {
    (
        (1.0 - MAX_SM_BELOW_PCT / 100.0) * min,
        (1.0 + MAX_SM_ABOVE_PCT / 100.0) * max,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Rotor, WhirlPair};
    use faer::MatMut;

    /// A Jeffcott rotor (x, y), optionally with a third DOF count padding it to `n` DOFs of
    /// uncoupled springs (to exercise the faer path): m x'' + c x' + k_x x = m e Omega^2 cos.
    #[derive(Clone, Debug)]
    struct Jeffcott {
        names: Vec<String>,
        m: f64,
        c: f64,
        kx: f64,
        ky: f64,
        e: f64,
        speed: f64,
        spin: bool,
    }

    impl Jeffcott {
        fn new(n: usize, kx: f64, ky: f64, c: f64) -> Self {
            Jeffcott {
                names: (0..n).map(|i| format!("q{i}")).collect(),
                m: 2.0,
                c,
                kx,
                ky,
                e: 1e-4,
                speed: 0.0,
                spin: true,
            }
        }
        fn diag(&self, out: &mut MatMut<'_, f64>, v: [f64; 2], rest: f64) {
            out.fill(0.0);
            for i in 0..self.names.len() {
                out[(i, i)] = if i < 2 { v[i] } else { rest };
            }
        }
    }

    impl Model for Jeffcott {
        fn dof_names(&self) -> &[String] {
            &self.names
        }
        fn mass(&self, _t: f64, mut out: MatMut<'_, f64>) {
            self.diag(&mut out, [self.m, self.m], 1.0);
            // Couple the padding DOFs weakly among themselves (a dense block for faer).
            let n = self.names.len();
            for i in 2..n {
                for j in 2..n {
                    if i != j {
                        out[(i, j)] = 0.01;
                    }
                }
            }
        }
        fn damping(&self, _t: f64, mut out: MatMut<'_, f64>) {
            self.diag(&mut out, [self.c, self.c], 0.1);
        }
        fn stiffness(&self, _t: f64, mut out: MatMut<'_, f64>) {
            self.diag(&mut out, [self.kx, self.ky], 50.0);
        }
        fn clone_box(&self) -> Box<dyn Model> {
            Box::new(self.clone())
        }
        fn rotor(&self) -> Option<&dyn Rotor> {
            self.spin.then_some(self as &dyn Rotor)
        }
        fn output_points(&self) -> Vec<OutputPoint> {
            let n = self.names.len();
            let mut x_row = vec![0.0; n];
            let mut y_row = vec![0.0; n];
            x_row[0] = 1.0;
            y_row[1] = 1.0;
            vec![OutputPoint {
                name: "disk".into(),
                x_row,
                y_row,
            }]
        }
    }

    impl Rotor for Jeffcott {
        fn spin_speed(&self) -> f64 {
            self.speed
        }
        fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
            Box::new(Jeffcott {
                speed,
                ..self.clone()
            })
        }
        fn whirl_pairs(&self) -> Vec<WhirlPair> {
            vec![WhirlPair {
                u: 0,
                v: 1,
                v_sign: 1.0,
            }]
        }
        fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
            fc.fill(0.0);
            fs.fill(0.0);
            if self.e == 0.0 {
                return false;
            }
            let f = self.m * self.e * speed * speed;
            fc[0] = f;
            fs[1] = f;
            true
        }
    }

    /// x: X = m e W^2 / (k_x - m W^2 + i W c) (lag phi = -arg X); y = m e W^2 sin: Y = -i (..).
    fn closed_form(j: &Jeffcott, w: f64) -> (Phasor, Phasor) {
        let f = j.m * j.e * w * w;
        let x = c64::new(f, 0.0) / c64::new(j.kx - j.m * w * w, w * j.c);
        let y = c64::new(0.0, -f) / c64::new(j.ky - j.m * w * w, w * j.c);
        let ph = |z: c64| Phasor {
            amplitude: z.norm(),
            phase_deg: lag_deg(z.re, -z.im),
        };
        (ph(x), ph(y))
    }

    #[test]
    fn jeffcott_matches_closed_form_on_both_solvers() {
        for (n, faer) in [(2, false), (2, true), (30, true), (30, false)] {
            let j = Jeffcott::new(n, 800.0, 1250.0, 1.5);
            let s = UnbalanceSolver::new(&j).unwrap();
            let mut work = UnbalanceWork::new(n, Some(faer));
            let mut out = vec![PointResponse::default(); 1];
            for w in [3.0, 19.9, 20.0, 25.0, 40.0, 200.0] {
                s.response_into(w, &mut work, &mut out).unwrap();
                let (x, y) = closed_form(&j, w);
                let r = out[0];
                let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
                assert!(rel(r.x.amplitude, x.amplitude) < 1e-12, "{n} {faer} {w}");
                assert!(rel(r.y.amplitude, y.amplitude) < 1e-12, "{n} {faer} {w}");
                assert!((r.x.phase_deg - x.phase_deg).abs() < 1e-9, "{w}");
                assert!((r.y.phase_deg - y.phase_deg).abs() < 1e-9, "{w}");
                assert!((0.0..360.0).contains(&r.x.phase_deg));
            }
        }
    }

    #[test]
    fn phase_at_rest_is_the_static_limit() {
        let j = Jeffcott::new(2, 800.0, 1250.0, 1.5);
        let r = UnbalanceSolver::new(&j).unwrap().response(0.0).unwrap()[0];
        // x = m e W^2 cos / k_x in phase (lag 0); y = m e W^2 sin / k_y: lag 90 deg.
        assert_eq!((r.x.amplitude, r.y.amplitude), (0.0, 0.0));
        assert!(r.x.phase_deg.abs() < 1e-12 && (r.y.phase_deg - 90.0).abs() < 1e-12);
        // Far above the critical speed the mass centre stays put: lag 180 deg, amplitude e.
        let r = UnbalanceSolver::new(&j).unwrap().response(1e4).unwrap()[0];
        assert!((r.x.phase_deg - 180.0).abs() < 0.1, "{}", r.x.phase_deg);
        assert!((r.x.amplitude / j.e - 1.0).abs() < 1e-4);
    }

    #[test]
    fn refuses_non_rotors_and_rotors_without_unbalance() {
        let mut j = Jeffcott::new(2, 800.0, 800.0, 1.0);
        j.spin = false;
        let e = UnbalanceSolver::new(&j).unwrap_err().to_string();
        assert_eq!(
            e,
            "unbalance_response: the model does not spin (no rotor capability): an unbalance response needs a rotor model"
        );
        let mut j = Jeffcott::new(2, 800.0, 800.0, 1.0);
        j.e = 0.0;
        let e = UnbalanceSolver::new(&j).unwrap_err().to_string();
        assert!(
            e.starts_with("unbalance_response: the rotor has no unbalance") && !e.contains('\n'),
            "{e}"
        );
        let j = Jeffcott::new(2, 800.0, 800.0, 1.0);
        let e = unbalance_response(&j, &[1.0, -2.0])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("speeds_rpm[1]: must be finite and >= 0"),
            "{e}"
        );
        // An undamped resonance on the grid is an error naming the speed, not inf.
        let j = Jeffcott::new(2, 800.0, 800.0, 0.0);
        let e = unbalance_response(&j, &[20.0]).unwrap_err().to_string();
        assert!(e.contains("singular at 190.98"), "{e}");
    }

    /// AF of a single mode: the exact half-power AF of m e W^2 / (k - m W^2 + i W c) (bisection
    /// on the closed form) to 1e-7, and 1/(2 zeta) to within the half-power method's own error,
    /// -4 zeta^2 relative (computed: -4.0e-4 at zeta = 0.01), bounded here by 5 zeta^2.
    #[test]
    fn amplification_factor_is_one_over_two_zeta() {
        let (m, k, zeta): (f64, f64, f64) = (2.0, 800.0, 0.01);
        let c = 2.0 * zeta * (k * m).sqrt();
        let j = Jeffcott::new(2, k, k, c);
        let s = UnbalanceSolver::new(&j).unwrap();
        let speeds: Vec<f64> = (0..=400).map(|i| i as f64 * 0.1).collect();
        let r = s.sweep(&speeds).unwrap();
        let peaks = s.peaks(&r, 0).unwrap();
        assert_eq!(peaks.len(), 1);
        let p = peaks[0];
        let wn = (k / m).sqrt();
        // Closed form: A(r) = e r^2 / sqrt((1 - r^2)^2 + (2 zeta r)^2), peak at r = 1/sqrt(1 - 2 zeta^2).
        let a = |w: f64| {
            let r = w / wn;
            j.e * r * r / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
        };
        let rp = 1.0 / (1.0 - 2.0 * zeta * zeta).sqrt();
        assert!((p.speed / (rp * wn) - 1.0).abs() < 1e-7, "{}", p.speed);
        assert!((p.amplitude / a(rp * wn) - 1.0).abs() < 1e-12);
        let level = a(rp * wn) * FRAC_1_SQRT_2;
        let bisect = |mut lo: f64, mut hi: f64| {
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if (a(mid) < level) == (a(lo) < level) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let (n1, n2) = (bisect(0.5 * wn, rp * wn), bisect(2.0 * wn, rp * wn));
        let exact = rp * wn / (n2 - n1);
        let af = p.amplification_factor.unwrap();
        println!(
            "AF {af}, exact half-power {exact}, 1/(2 zeta) {}",
            0.5 / zeta
        );
        assert!((af / exact - 1.0).abs() < 1e-7, "{af} {exact}");
        assert!((af * 2.0 * zeta - 1.0).abs() < 5.0 * zeta * zeta, "{af}");
        // Ranges that miss a half-power point say so.
        let short: Vec<f64> = (0..=201).map(|i| i as f64 * 0.1).collect();
        let r = s.sweep(&short).unwrap();
        let p = s.peaks(&r, 0).unwrap()[0];
        assert_eq!(p.upper, HalfPower::OutsideRange);
        assert_eq!(p.amplification_factor, None);
        assert!(p.lower.speed().is_some());
        // A grid ending at the maximum has no peak: a maximum at the end is not a critical speed.
        let r = s.sweep(&speeds[..150]).unwrap();
        assert!(s.peaks(&r, 0).unwrap().is_empty());
    }

    /// Two peaks closer than their half-power bands: the half-power method is refused on the side
    /// where the response rises to the other peak before falling to 0.707 of this one.
    #[test]
    fn merged_peaks_have_no_af() {
        // zeta = 0.06 on k_x = 800, k_y = 1100: peaks at 20.1 and 23.4 rad/s, the valley between
        // them at 0.82 of the first peak and 0.70 of the second (computed on the closed form).
        let c = 2.0 * 0.06 * (800.0f64 * 2.0).sqrt();
        let j = Jeffcott::new(2, 800.0, 1100.0, c);
        let s = UnbalanceSolver::new(&j).unwrap();
        let speeds: Vec<f64> = (0..=600).map(|i| i as f64 * 0.1).collect();
        let r = s.sweep(&speeds).unwrap();
        let peaks = s.peaks(&r, 0).unwrap();
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        assert_eq!(peaks[0].upper, HalfPower::Merged);
        assert_eq!(peaks[0].amplification_factor, None);
        assert!(peaks[1].lower.speed().is_some() && peaks[1].amplification_factor.is_some());
    }

    /// Hand calculations of the API 684 separation margins.
    #[test]
    fn separation_margins_by_hand() {
        // AF = 5.5: 17 (1 - 1/4) = 12.75 % below, 22.75 % above.
        assert_eq!(
            required_separation_margin(5.5, Position::Below),
            Some(12.75)
        );
        assert_eq!(
            required_separation_margin(5.5, Position::Above),
            Some(22.75)
        );
        // AF = 2.5: 0 % below, 10 % above; AF = 2.49: none.
        assert_eq!(required_separation_margin(2.5, Position::Below), Some(0.0));
        assert_eq!(required_separation_margin(2.5, Position::Above), Some(10.0));
        assert_eq!(required_separation_margin(2.49, Position::Above), None);
        // AF = 101.5: 17 (1 - 1/100) = 16.83 -> capped at 16 %; 26.83 -> 26 %.
        assert_eq!(
            required_separation_margin(101.5, Position::Below),
            Some(16.0)
        );
        assert_eq!(
            required_separation_margin(101.5, Position::Above),
            Some(26.0)
        );
        let range = (3000.0, 5000.0);
        // Below: N_c = 2700, SM = 100 (3000 - 2700) / 3000 = 10 % < 12.75 %: fail.
        let m = separation_margin(2700.0, Some(5.5), range);
        assert_eq!(m.position, Position::Below);
        assert!((m.actual_pct.unwrap() - 10.0).abs() < 1e-12);
        assert_eq!((m.required_pct, m.verdict), (Some(12.75), Verdict::Fail));
        // N_c = 2550: 15 % >= 12.75 %: pass.
        assert_eq!(
            separation_margin(2550.0, Some(5.5), range).verdict,
            Verdict::Pass
        );
        // Above: N_c = 6200: 100 (6200 - 5000) / 5000 = 24 % >= 22.75: pass; 6100 (22 %) fails.
        let m = separation_margin(6200.0, Some(5.5), range);
        assert!((m.actual_pct.unwrap() - 24.0).abs() < 1e-12);
        assert_eq!((m.position, m.verdict), (Position::Above, Verdict::Pass));
        assert_eq!(
            separation_margin(6100.0, Some(5.5), range).verdict,
            Verdict::Fail
        );
        // Inside: fails unless critically damped.
        assert_eq!(
            separation_margin(4000.0, Some(5.5), range).verdict,
            Verdict::Fail
        );
        let m = separation_margin(4000.0, Some(2.0), range);
        assert_eq!((m.verdict, m.required_pct), (Verdict::Pass, None));
        // AF unknown: pass only past the largest requirement (26 % above: 6300 rpm).
        assert_eq!(
            separation_margin(6300.0, None, range).verdict,
            Verdict::Pass
        );
        assert_eq!(
            separation_margin(6200.0, None, range).verdict,
            Verdict::Undetermined
        );
        assert_eq!(
            separation_margin(4000.0, None, range).verdict,
            Verdict::Undetermined
        );
        assert_eq!(coverage_band(range), (2520.0, 6300.0));
    }
}
