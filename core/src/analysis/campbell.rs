//! Eigenvalues, natural frequencies and Campbell diagrams (spec section 4).
//!
//! The state matrix of `M q'' + (C + G) q' + K q = 0` in first-order form `x = [q, q']`:
//!
//! ```text
//! A = [[0, I], [-M^-1 K, -M^-1 (C + G)]]
//! ```
//!
//! Each eigenvalue `lambda = -zeta w_n + i w_d` with `Im lambda > 0` is a mode: natural frequency
//! `f = Im(lambda) / 2 pi` (damped when C is kept, undamped when it is dropped), damping ratio
//! `zeta = -Re(lambda) / |lambda|`. Whirl direction from the eigenvector: in each
//! [`crate::WhirlPair`] `(u, v)` the planar motion `(u, v_sign v)` splits into forward and
//! backward circular parts `|U + i V|/2` and `|U - i V|/2` (for `Im lambda > 0`); the mode
//! whirls forward when the forward part carries more of the motion. A degenerate pair (equal
//! frequencies, e.g. at rest on isotropic bearings) has no whirl direction and is marked
//! [`Whirl::None`].

use crate::{Error, Model, Result};
use faer::Mat;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Whirl direction of a mode relative to the spin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Whirl {
    Forward,
    Backward,
    /// No planar motion in any whirl pair (an axial mode), or a planar (non-whirling) mode.
    None,
}

impl Whirl {
    /// `forward`, `backward` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::None => "none",
        }
    }
}

/// One mode at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode {
    /// Natural frequency (Hz): `Im(lambda) / 2 pi`.
    pub frequency_hz: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`.
    pub damping_ratio: f64,
    pub whirl: Whirl,
    /// Forward share of the planar motion, -1 (pure backward) .. +1 (pure forward).
    pub whirl_ratio: f64,
}

/// Options of [`modes`] and [`campbell`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampbellParams {
    /// Keep the damping matrix C (damped natural frequencies). Default true.
    pub damped: bool,
    /// |whirl_ratio| below this counts as [`Whirl::None`]. Default 1e-3.
    pub whirl_threshold: f64,
}

impl Default for CampbellParams {
    fn default() -> Self {
        CampbellParams {
            damped: true,
            whirl_threshold: 1e-3,
        }
    }
}

/// The Campbell diagram: modes at each speed, ascending in frequency.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Campbell {
    /// rad/s.
    pub speeds: Vec<f64>,
    /// `modes[i]` at `speeds[i]`, ascending in frequency.
    pub modes: Vec<Vec<Mode>>,
    /// What the analysis dropped from the model (time-varying terms, nonlinear forces).
    pub notes: Vec<String>,
}

/// The modes of `model` at its own speed, ascending in frequency. Time-varying terms are
/// dropped; nonlinear forces are linearised about q = 0 (their Jacobian there is added).
pub fn modes(model: &dyn Model, params: &CampbellParams) -> Result<Vec<Mode>> {
    let n = model.ndof();
    let t = 0.0;
    let (mut m, mut c, mut g, mut k) = (
        Mat::zeros(n, n),
        Mat::zeros(n, n),
        Mat::zeros(n, n),
        Mat::zeros(n, n),
    );
    model.mass(t, m.as_mut());
    model.gyroscopic(t, g.as_mut());
    model.stiffness(t, k.as_mut());
    if params.damped {
        model.damping(t, c.as_mut());
    }
    if !model.is_linear() {
        let zero = vec![0.0; n];
        let (mut jq, mut jqd) = (Mat::zeros(n, n), Mat::zeros(n, n));
        model.nonlinear_jacobian(t, &zero, &zero, jq.as_mut(), jqd.as_mut());
        k += &jq;
        if params.damped {
            c += &jqd;
        }
    }
    let lu = m.partial_piv_lu();
    let minv_k = lu_solve(&lu, &k);
    let minv_cg = lu_solve(&lu, &(&c + &g));
    if !all_finite(&minv_k) || !all_finite(&minv_cg) {
        return Err(Error::numerical(
            "eigenvalues",
            "the mass matrix is singular",
        ));
    }
    let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -minv_k[(i, j)];
            a[(n + i, n + j)] = -minv_cg[(i, j)];
        }
    }
    let evd = a.eigen().map_err(|e| {
        Error::numerical(
            "eigenvalues",
            format!("the eigen-decomposition did not converge: {e:?}"),
        )
    })?;
    let (s, u) = (evd.S().column_vector(), evd.U());
    let pairs = model.whirl_pairs();
    let mut modes = Vec::with_capacity(n);
    for j in 0..2 * n {
        let lam = s[j];
        if !(lam.re.is_finite() && lam.im.is_finite()) {
            return Err(Error::numerical("eigenvalues", "non-finite eigenvalue"));
        }
        let mag = (lam.re * lam.re + lam.im * lam.im).sqrt();
        // Oscillatory modes only, each counted once (Im > 0); the tolerance keeps real
        // (overdamped) eigenvalues out.
        if lam.im <= 1e-9 * mag.max(1e-300) {
            continue;
        }
        let (mut fwd, mut bwd) = (0.0, 0.0);
        for p in &pairs {
            let (uu, vv) = (u[(p.u, j)], u[(p.v, j)] * p.v_sign);
            // z = u + i v = (U + iV)/2 e^{i w t} + conj(U - iV)/2 e^{-i w t}: forward |U + iV|,
            // backward |U - iV|.
            let f = ((uu.re - vv.im).powi(2) + (uu.im + vv.re).powi(2)).sqrt();
            let b = ((uu.re + vv.im).powi(2) + (uu.im - vv.re).powi(2)).sqrt();
            fwd += f * f;
            bwd += b * b;
        }
        let ratio = if fwd + bwd > 0.0 {
            (fwd - bwd) / (fwd + bwd)
        } else {
            0.0
        };
        // The planar share of the mode: if the pairs hold almost none of it, the mode is axial.
        let total: f64 = (0..n)
            .map(|i| u[(i, j)].re.powi(2) + u[(i, j)].im.powi(2))
            .sum();
        let planar = (fwd + bwd) / 2.0;
        let whirl = if planar <= 1e-12 * total || ratio.abs() < params.whirl_threshold {
            Whirl::None
        } else if ratio > 0.0 {
            Whirl::Forward
        } else {
            Whirl::Backward
        };
        modes.push(Mode {
            frequency_hz: lam.im / (2.0 * PI),
            damping_ratio: -lam.re / mag,
            whirl,
            whirl_ratio: if whirl == Whirl::None && planar <= 1e-12 * total {
                0.0
            } else {
                ratio
            },
        });
    }
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    // A degenerate pair (equal frequencies, as at rest on isotropic bearings) has no whirl
    // direction: any combination of its two modes is a mode, forward, backward or planar, and
    // the eigen-solver's pick is arbitrary.
    for i in 1..modes.len() {
        let (a, b) = (modes[i - 1].frequency_hz, modes[i].frequency_hz);
        if (b - a).abs() <= 1e-9 * b.abs() {
            for m in &mut modes[i - 1..=i] {
                m.whirl = Whirl::None;
                m.whirl_ratio = 0.0;
            }
        }
    }
    Ok(modes)
}

/// The Campbell diagram of `model` over `speeds` (rad/s), computed in parallel.
pub fn campbell(model: &dyn Model, speeds: &[f64], params: &CampbellParams) -> Result<Campbell> {
    let mut notes = Vec::new();
    let base = if model.is_time_invariant() {
        model.clone_box()
    } else {
        notes.extend(model.time_varying_note());
        model.time_invariant_part()
    };
    if !model.is_linear() {
        notes.push("nonlinear forces linearised about q = 0".into());
    }
    let modes = speeds
        .par_iter()
        .map(|&w| modes(base.at_speed(w).as_ref(), params))
        .collect::<Result<Vec<_>>>()?;
    Ok(Campbell {
        speeds: speeds.to_vec(),
        modes,
        notes,
    })
}

fn lu_solve(lu: &faer::linalg::solvers::PartialPivLu<f64>, rhs: &Mat<f64>) -> Mat<f64> {
    use faer::linalg::solvers::Solve;
    lu.solve(rhs)
}

fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.nrows()).all(|i| (0..m.ncols()).all(|j| m[(i, j)].is_finite()))
}
