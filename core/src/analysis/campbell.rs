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
//! [`Whirl::None`]. Forward and backward are relative to the sense of spin: for a negative
//! speed (clockwise spin about the shaft axis) a clockwise whirl is forward.
//!
//! Stability: any eigenvalue with `Re lambda > 1e-9 max |lambda|` (oscillatory or real) makes
//! the linear system unstable at that speed; [`Campbell::unstable`] lists them (free motion
//! grows as `exp(Re(lambda) t)`, so a steady-state response there is not what the system does).

use super::small_eigen::eigenvalues_in_place;
use crate::solver::lu::{lu_factor_in_place, lu_solve_in_place};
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Mode {
    /// Natural frequency (Hz): `Im(lambda) / 2 pi`.
    pub frequency_hz: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`.
    pub damping_ratio: f64,
    pub whirl: Whirl,
    /// Forward share of the planar motion, -1 (pure backward) .. +1 (pure forward).
    pub whirl_ratio: f64,
    /// Logarithmic decrement `delta = 2 pi zeta / sqrt(1 - zeta^2) = -2 pi Re(lambda) /
    /// Im(lambda)`: the log of the ratio of successive peaks of the free motion (API 684's
    /// stability measure); negative when the mode grows.
    pub log_dec: f64,
    /// `Re(lambda) > 1e-9 max |lambda|`: the mode grows (the test of [`Campbell::unstable`]).
    pub unstable: bool,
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

/// An eigenvalue with positive real part at one speed: the linear system is unstable there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Instability {
    /// Rotor speed, rad/s.
    pub speed: f64,
    /// `Re(lambda)` (1/s, > 0): free motion grows as `exp(Re(lambda) t)`.
    pub real_part: f64,
    /// `Im(lambda) / 2 pi` (Hz, >= 0; 0 for a real eigenvalue, a divergence).
    pub frequency_hz: f64,
}

/// The Campbell diagram: modes at each speed, ascending in frequency, and the same modes
/// tracked across speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Campbell {
    /// rad/s.
    pub speeds: Vec<f64>,
    /// `modes[i]` at `speeds[i]`, ascending in frequency.
    pub modes: Vec<Vec<Mode>>,
    /// `tracked[i][k]`: tracked mode `k` at `speeds[i]` (`None` where it is not oscillatory).
    /// A mode keeps its number across speeds, also where frequencies cross: each speed's
    /// modes are matched to the previous speed's by the modal assurance criterion of their
    /// eigenvectors ([`mac`], [`Tracker`]). Numbered in ascending frequency at the first
    /// speed; every row has the same length.
    pub tracked: Vec<Vec<Option<Mode>>>,
    /// Every eigenvalue with positive real part, by speed (empty when stable at every speed).
    pub unstable: Vec<Instability>,
    /// Whether the modes have a whirl direction: false for a model without whirl pairs (no
    /// rotor capability), whose [`Mode::whirl`] is then [`Whirl::None`] throughout and
    /// outputs leave it out.
    pub has_whirl: bool,
    /// What the analysis dropped from the model (time-varying terms, nonlinear forces).
    pub notes: Vec<String>,
}

/// The modes of `model` at its own speed, ascending in frequency. Time-varying terms are
/// dropped; nonlinear forces are linearised about q = 0 (their Jacobian there is added).
pub fn modes(model: &dyn Model, params: &CampbellParams) -> Result<Vec<Mode>> {
    ModesWorkspace::new(model.ndof()).modes(model, params)
}

/// The eigenvalues of `model` at its own speed with positive real part (see the module doc;
/// the model's time-invariant part, as [`campbell`] takes it), largest real part first.
pub fn instabilities(model: &dyn Model, params: &CampbellParams) -> Result<Vec<Instability>> {
    let mut ws = ModesWorkspace::new(model.ndof());
    if model.is_time_invariant() {
        ws.modes(model, params)?;
    } else {
        ws.modes(model.time_invariant_part().as_ref(), params)?;
    }
    Ok(ws.unstable(model.speed()))
}

/// State sizes `2n` above which the eigenvectors come from faer's eigendecomposition of the
/// state matrix (all at once, blocked) rather than from the small kernel's eigenvalues and one
/// inverse iteration per mode (`O(n^3)` each, `O(n^4)` in all): measured
/// (`cargo bench -p whirl-benches --bench linear -- eigen_switch`, benches/RESULTS.md).
pub const SMALL_EIGEN_MAX_DOFS: usize = 40;

/// The modes of one speed with their eigenvectors ([`mode_shapes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ModeShape {
    pub mode: Mode,
    /// The displacement part `u` of the eigenvector `[u, lambda u]` (length ndof), scaled to
    /// largest |u_i| = 1: free motion `q(t) = Re(u e^{lambda t})`.
    pub shape: Vec<faer::c64>,
}

/// The modes of `model` at its own speed with their eigenvectors, ascending in frequency
/// (the model as [`modes`] takes it).
pub fn mode_shapes(model: &dyn Model, params: &CampbellParams) -> Result<Vec<ModeShape>> {
    let mut ws = ModesWorkspace::new(model.ndof());
    let modes = ws.modes(model, params)?;
    let n = model.ndof();
    Ok(modes
        .into_iter()
        .enumerate()
        .map(|(j, mode)| ModeShape {
            mode,
            shape: (0..n)
                .map(|i| faer::c64::new(ws.shape_re[j * n + i], ws.shape_im[j * n + i]))
                .collect(),
        })
        .collect())
}

/// [`mode_shapes`] through the small kernel (`large = false`, any size) or faer's
/// eigendecomposition (`large = true`): for the tests and the measurement of
/// [`SMALL_EIGEN_MAX_DOFS`].
#[doc(hidden)]
pub fn mode_shapes_via(
    model: &dyn Model,
    params: &CampbellParams,
    large: bool,
) -> Result<Vec<ModeShape>> {
    let n = model.ndof();
    let mut ws = ModesWorkspace::with_path(n, !large);
    let modes = ws.modes(model, params)?;
    Ok(modes
        .into_iter()
        .enumerate()
        .map(|(j, mode)| ModeShape {
            mode,
            shape: (0..n)
                .map(|i| faer::c64::new(ws.shape_re[j * n + i], ws.shape_im[j * n + i]))
                .collect(),
        })
        .collect())
}

/// The modal assurance criterion of two complex vectors (re, im parts):
/// `|a^H b|^2 / ((a^H a)(b^H b))`, 1 for parallel vectors, 0 for orthogonal ones (Allemang &
/// Brown 1982). 0 when either is zero.
pub fn mac(ar: &[f64], ai: &[f64], br: &[f64], bi: &[f64]) -> f64 {
    let (mut pr, mut pi, mut aa, mut bb) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..ar.len() {
        // conj(a) b
        pr += ar[i] * br[i] + ai[i] * bi[i];
        pi += ar[i] * bi[i] - ai[i] * br[i];
        aa += ar[i] * ar[i] + ai[i] * ai[i];
        bb += br[i] * br[i] + bi[i] * bi[i];
    }
    if aa > 0.0 && bb > 0.0 {
        (pr * pr + pi * pi) / (aa * bb)
    } else {
        0.0
    }
}

/// Mode tracking across speeds by MAC: each tracked mode keeps a reference eigenvector (its
/// last one that was well defined); the modes of a new speed are matched to the tracks
/// greedily by descending MAC with those references. A mode of a degenerate pair (equal
/// frequencies, as at rest on isotropic bearings: any combination of the two is a mode) does
/// not update its track's reference, and a track without a reference yet (it started
/// degenerate) takes the lowest unmatched mode; modes left over start new tracks.
#[derive(Clone, Debug, Default)]
pub struct Tracker {
    n: usize,
    /// Per track: its reference eigenvector (re then im, 2n values), when defined.
    refs: Vec<Option<Vec<f64>>>,
    pairs: Vec<(f64, usize, usize)>,
    taken: Vec<bool>,
}

impl Tracker {
    /// A tracker for eigenvectors of length `n`.
    pub fn new(n: usize) -> Self {
        Tracker {
            n,
            ..Default::default()
        }
    }

    /// Number of tracks so far.
    pub fn len(&self) -> usize {
        self.refs.len()
    }

    /// True before the first speed.
    pub fn is_empty(&self) -> bool {
        self.refs.is_empty()
    }

    /// Matches one speed's modes (eigenvectors `shape_re[j n..]`, `shape_im[j n..]`, mode j
    /// flagged in `degenerate`, modes ascending in frequency) to the tracks, adding tracks for
    /// modes left over: `out[k]` the mode index on track k (length [`Tracker::len`] after).
    pub fn step(
        &mut self,
        shape_re: &[f64],
        shape_im: &[f64],
        degenerate: &[bool],
        out: &mut Vec<Option<usize>>,
    ) {
        let n = self.n;
        let count = degenerate.len();
        let v = |j: usize| (&shape_re[j * n..(j + 1) * n], &shape_im[j * n..(j + 1) * n]);
        self.pairs.clear();
        for (k, r) in self.refs.iter().enumerate() {
            if let Some(r) = r {
                for j in 0..count {
                    let (br, bi) = v(j);
                    self.pairs.push((mac(&r[..n], &r[n..], br, bi), k, j));
                }
            }
        }
        out.clear();
        out.resize(self.refs.len(), None);
        self.taken.clear();
        self.taken.resize(count, false);
        // Greedy by descending MAC; ties by track then mode, so the result does not depend on
        // the order of the search.
        let before = |a: &(f64, usize, usize), b: &(f64, usize, usize)| {
            b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
        };
        if self.pairs.len() <= 256 {
            // Few modes (the small models): repeated selection of the best free pair.
            loop {
                let mut best: Option<(f64, usize, usize)> = None;
                for p in &self.pairs {
                    if out[p.1].is_none()
                        && !self.taken[p.2]
                        && best.is_none_or(|b| before(p, &b).is_lt())
                    {
                        best = Some(*p);
                    }
                }
                let Some((_, k, j)) = best else { break };
                out[k] = Some(j);
                self.taken[j] = true;
            }
        } else {
            self.pairs.sort_by(before);
            for &(_, k, j) in &self.pairs {
                if out[k].is_none() && !self.taken[j] {
                    out[k] = Some(j);
                    self.taken[j] = true;
                }
            }
        }
        // Tracks without a reference, in track order, take the lowest modes left.
        let mut next = 0;
        for k in 0..self.refs.len() {
            if self.refs[k].is_none() {
                while next < count && self.taken[next] {
                    next += 1;
                }
                if next < count {
                    out[k] = Some(next);
                    self.taken[next] = true;
                }
            }
        }
        for j in 0..count {
            if !self.taken[j] {
                self.refs.push(None);
                out.push(Some(j));
            }
        }
        for (k, j) in out.iter().enumerate() {
            if let Some(j) = *j {
                if !degenerate[j] {
                    let (br, bi) = v(j);
                    let r = self.refs[k].get_or_insert_with(|| vec![0.0; 2 * n]);
                    r[..n].copy_from_slice(br);
                    r[n..].copy_from_slice(bi);
                }
            }
        }
    }
}

/// faer's buffers for the large-model path (state size above 2 [`SMALL_EIGEN_MAX_DOFS`]).
struct LargeEigen {
    a: Mat<f64>,
    u: Mat<f64>,
    s_re: faer::diag::Diag<f64>,
    s_im: faer::diag::Diag<f64>,
    scale: Vec<f64>,
    mem: faer::dyn_stack::MemBuffer,
}

impl LargeEigen {
    fn new(n2: usize) -> Self {
        use faer::linalg::evd;
        LargeEigen {
            a: Mat::zeros(n2, n2),
            u: Mat::zeros(n2, n2),
            s_re: faer::diag::Diag::zeros(n2),
            s_im: faer::diag::Diag::zeros(n2),
            scale: vec![1.0; n2],
            mem: faer::dyn_stack::MemBuffer::new(evd::evd_scratch::<f64>(
                n2,
                evd::ComputeEigenvectors::No,
                evd::ComputeEigenvectors::Yes,
                faer::Par::Seq,
                Default::default(),
            )),
        }
    }
}

/// Buffers of [`modes`] for one DOF count, set up once and reused across speeds.
///
/// Up to [`SMALL_EIGEN_MAX_DOFS`] DOFs the eigenvalues come from the small dense kernel of
/// [`super::small_eigen`] on the 2n x 2n state matrix, and the eigenvector of each `lambda`
/// with `Im lambda > 0` is `[u, lambda u]` with `u` the null vector of the n x n quadratic
/// pencil `lambda^2 I + lambda M^-1 (C + G) + M^-1 K`, found by two steps of inverse iteration
/// (complex LU with partial pivoting). Above, faer's real eigendecomposition of the balanced
/// state matrix gives both (one sequential call per speed; the speeds run in parallel).
struct ModesWorkspace {
    n: usize,
    mats: [Mat<f64>; 6],
    /// Row-major M (then its LU), M^-1 K, M^-1 (C + G), state matrix A.
    m_lu: Vec<f64>,
    piv: Vec<usize>,
    bk: Vec<f64>,
    bd: Vec<f64>,
    a: Vec<f64>,
    wr: Vec<f64>,
    wi: Vec<f64>,
    /// Complex pencil (re, im) and the inverse-iteration vector.
    pr: Vec<f64>,
    pi: Vec<f64>,
    cpiv: Vec<usize>,
    ur: Vec<f64>,
    ui: Vec<f64>,
    col: Vec<f64>,
    /// The eigenvectors `u` of the last call's modes, in their order (mode j at `j n..`).
    shape_re: Vec<f64>,
    shape_im: Vec<f64>,
    /// Per mode of the last call: one of a degenerate pair.
    degenerate: Vec<bool>,
    /// Unsorted eigenvectors and the sort permutation.
    raw_re: Vec<f64>,
    raw_im: Vec<f64>,
    order: Vec<usize>,
    /// The unsorted modes of the last call.
    unsorted: Vec<Mode>,
    /// The model's whirl pairs (the same at every speed), from the first call.
    pairs: Option<Vec<crate::WhirlPair>>,
    large: Option<LargeEigen>,
}

impl ModesWorkspace {
    fn new(n: usize) -> Self {
        Self::with_path(n, n <= SMALL_EIGEN_MAX_DOFS)
    }

    fn with_path(n: usize, small: bool) -> Self {
        let z = |len: usize| vec![0.0; len];
        let zs = |len: usize| if small { vec![0.0; len] } else { Vec::new() };
        ModesWorkspace {
            n,
            mats: std::array::from_fn(|_| Mat::zeros(n, n)),
            m_lu: z(n * n),
            piv: vec![0; n],
            bk: z(n * n),
            bd: z(n * n),
            a: z(4 * n * n),
            wr: z(2 * n),
            wi: z(2 * n),
            pr: zs(n * n),
            pi: zs(n * n),
            cpiv: vec![0; n],
            ur: z(n),
            ui: z(n),
            col: z(n),
            shape_re: z(n * n),
            shape_im: z(n * n),
            degenerate: Vec::with_capacity(n),
            raw_re: z(n * n),
            raw_im: z(n * n),
            order: Vec::with_capacity(n),
            unsorted: Vec::with_capacity(n),
            pairs: None,
            large: (!small).then(|| LargeEigen::new(2 * n)),
        }
    }

    /// The eigenvalues of the last [`ModesWorkspace::modes`] with positive real part (above
    /// 1e-9 of the spectral radius; one of each conjugate pair), largest first.
    fn unstable(&self, speed: f64) -> Vec<Instability> {
        let radius = self.radius();
        let mut out: Vec<Instability> = self
            .wr
            .iter()
            .zip(&self.wi)
            .filter(|(r, i)| **r > 1e-9 * radius && **i >= 0.0)
            .map(|(r, i)| Instability {
                speed,
                real_part: *r,
                frequency_hz: i / (2.0 * PI),
            })
            .collect();
        out.sort_by(|a, b| b.real_part.total_cmp(&a.real_part));
        out
    }

    /// The spectral radius of the last call's eigenvalues.
    fn radius(&self) -> f64 {
        self.wr
            .iter()
            .zip(&self.wi)
            .map(|(r, i)| (r * r + i * i).sqrt())
            .fold(0.0, f64::max)
    }

    fn modes(&mut self, model: &dyn Model, params: &CampbellParams) -> Result<Vec<Mode>> {
        let n = self.n;
        let t = 0.0;
        let [m, c, g, k, jq, jqd] = &mut self.mats;
        model.mass(t, m.as_mut());
        model.gyroscopic(t, g.as_mut());
        model.stiffness(t, k.as_mut());
        if params.damped {
            model.damping(t, c.as_mut());
        } else {
            c.fill(0.0);
        }
        let nonlinear = !model.is_linear();
        if nonlinear {
            let zero = vec![0.0; n];
            model.nonlinear_jacobian(t, &zero, &zero, jq.as_mut(), jqd.as_mut());
        }
        for i in 0..n {
            for j in 0..n {
                self.m_lu[i * n + j] = m[(i, j)];
                let mut kk = k[(i, j)];
                let mut dd = c[(i, j)] + g[(i, j)];
                if nonlinear {
                    kk += jq[(i, j)];
                    if params.damped {
                        dd += jqd[(i, j)];
                    }
                }
                self.bk[i * n + j] = kk;
                self.bd[i * n + j] = dd;
            }
        }
        let singular = || Error::numerical("eigenvalues", "the mass matrix is singular");
        lu_factor_in_place(&mut self.m_lu, n, &mut self.piv).map_err(|_| singular())?;
        // M^-1 K and M^-1 (C + G), column by column.
        for (b, _) in [(&mut self.bk, 0), (&mut self.bd, 1)] {
            for j in 0..n {
                for i in 0..n {
                    self.col[i] = b[i * n + j];
                }
                lu_solve_in_place(&self.m_lu, n, &self.piv, &mut self.col);
                for i in 0..n {
                    b[i * n + j] = self.col[i];
                }
            }
        }
        if !self.bk.iter().chain(&self.bd).all(|v| v.is_finite()) {
            return Err(Error::numerical(
                "eigenvalues",
                format!(
                    "M^-1 K or M^-1 (C + G) is not finite at {:e} rad/s (the speed is too large for the gyroscopic terms, or the mass matrix is singular)",
                    model.speed()
                ),
            ));
        }
        let n2 = 2 * n;
        self.a.fill(0.0);
        for i in 0..n {
            self.a[i * n2 + n + i] = 1.0;
            for j in 0..n {
                self.a[(n + i) * n2 + j] = -self.bk[i * n + j];
                self.a[(n + i) * n2 + n + j] = -self.bd[i * n + j];
            }
        }
        let not_converged = |k: usize| {
            Error::numerical(
                "eigenvalues",
                format!("the QR iteration did not converge (eigenvalue {k})"),
            )
        };
        if let Some(large) = self.large.as_mut() {
            // Balanced state matrix D^-1 A D; its eigenvectors v give A's as D v.
            super::small_eigen::balance_in_place_scaled(&mut self.a, n2, &mut large.scale);
            for j in 0..n2 {
                for i in 0..n2 {
                    large.a[(i, j)] = self.a[i * n2 + j];
                }
            }
            faer::linalg::evd::evd_real(
                large.a.as_ref(),
                large.s_re.as_mut(),
                large.s_im.as_mut(),
                None,
                Some(large.u.as_mut()),
                faer::Par::Seq,
                faer::dyn_stack::MemStack::new(&mut large.mem),
                Default::default(),
            )
            .map_err(|_| not_converged(0))?;
            for j in 0..n2 {
                self.wr[j] = large.s_re[j];
                self.wi[j] = large.s_im[j];
            }
        } else {
            eigenvalues_in_place(&mut self.a, n2, &mut self.wr, &mut self.wi)
                .map_err(not_converged)?;
        }
        let radius = self.radius();
        let pairs = self
            .pairs
            .take()
            .unwrap_or_else(|| model.rotor().map(|r| r.whirl_pairs()).unwrap_or_default());
        // Forward is the sense of spin: counter-clockwise in the pairs' planes for a positive
        // speed, clockwise for a negative one.
        let spin_sense = if model.speed() < 0.0 { -1.0 } else { 1.0 };
        let mut modes = std::mem::take(&mut self.unsorted);
        modes.clear();
        for j in 0..n2 {
            let (re, im) = (self.wr[j], self.wi[j]);
            if !(re.is_finite() && im.is_finite()) {
                return Err(Error::numerical("eigenvalues", "non-finite eigenvalue"));
            }
            let mag = (re * re + im * im).sqrt();
            // Oscillatory modes only, each counted once (Im > 0); the tolerance keeps real
            // (overdamped) eigenvalues out.
            if im <= 1e-9 * mag.max(1e-300) {
                continue;
            }
            if let Some(large) = &self.large {
                // faer stores a complex pair's vector as columns (Re v, Im v) at the first of
                // the pair (its eigenvalue re + i s_im[j]); the second is the conjugate.
                let (c0, sign) = if j + 1 < n2 && large.s_im[j] == im && large.s_im[j + 1] == -im {
                    (j, 1.0)
                } else {
                    (j - 1, -1.0)
                };
                for i in 0..n {
                    let d = large.scale[i];
                    self.ur[i] = d * large.u[(i, c0)];
                    self.ui[i] = sign * d * large.u[(i, c0 + 1)];
                }
                let s = self
                    .ur
                    .iter()
                    .zip(&self.ui)
                    .fold(0.0f64, |m, (a, b)| m.max((a * a + b * b).sqrt()));
                if s > 0.0 {
                    for v in self.ur.iter_mut().chain(self.ui.iter_mut()) {
                        *v /= s;
                    }
                }
            } else {
                self.eigenvector(re, im);
            }
            let (ur, ui) = (&self.ur, &self.ui);
            let (mut fwd, mut bwd) = (0.0, 0.0);
            for p in &pairs {
                let (uu_re, uu_im) = (ur[p.u], ui[p.u]);
                let (vv_re, vv_im) = (ur[p.v] * p.v_sign, ui[p.v] * p.v_sign);
                // z = u + i v = (U + iV)/2 e^{i w t} + conj(U - iV)/2 e^{-i w t}: forward
                // |U + iV|, backward |U - iV|.
                let f = (uu_re - vv_im).powi(2) + (uu_im + vv_re).powi(2);
                let b = (uu_re + vv_im).powi(2) + (uu_im - vv_re).powi(2);
                fwd += f;
                bwd += b;
            }
            let ratio = if fwd + bwd > 0.0 {
                spin_sense * (fwd - bwd) / (fwd + bwd)
            } else {
                0.0
            };
            // The planar share of the mode: if the pairs hold almost none of it, the mode is
            // axial.
            let total: f64 = (0..n).map(|i| ur[i] * ur[i] + ui[i] * ui[i]).sum();
            let planar = (fwd + bwd) / 2.0;
            let whirl = if planar <= 1e-12 * total || ratio.abs() < params.whirl_threshold {
                Whirl::None
            } else if ratio > 0.0 {
                Whirl::Forward
            } else {
                Whirl::Backward
            };
            let slot = modes.len();
            self.raw_re[slot * n..(slot + 1) * n].copy_from_slice(ur);
            self.raw_im[slot * n..(slot + 1) * n].copy_from_slice(ui);
            modes.push(Mode {
                frequency_hz: im / (2.0 * PI),
                damping_ratio: -re / mag,
                whirl,
                whirl_ratio: if whirl == Whirl::None && planar <= 1e-12 * total {
                    0.0
                } else {
                    ratio
                },
                log_dec: -2.0 * PI * re / im,
                unstable: re > 1e-9 * radius,
            });
        }
        self.order.clear();
        self.order.extend(0..modes.len());
        self.order
            .sort_by(|a, b| modes[*a].frequency_hz.total_cmp(&modes[*b].frequency_hz));
        for (slot, &j) in self.order.iter().enumerate() {
            self.shape_re[slot * n..(slot + 1) * n]
                .copy_from_slice(&self.raw_re[j * n..(j + 1) * n]);
            self.shape_im[slot * n..(slot + 1) * n]
                .copy_from_slice(&self.raw_im[j * n..(j + 1) * n]);
        }
        let sorted: Vec<Mode> = self.order.iter().map(|&j| modes[j]).collect();
        self.unsorted = modes;
        self.pairs = Some(pairs);
        let mut modes = sorted;
        self.degenerate.clear();
        self.degenerate.resize(modes.len(), false);
        // A degenerate pair (equal frequencies, as at rest on isotropic bearings) has no whirl
        // direction: any combination of its two modes is a mode, forward, backward or planar,
        // and the eigen-solver's pick is arbitrary.
        for i in 1..modes.len() {
            let (a, b) = (modes[i - 1].frequency_hz, modes[i].frequency_hz);
            if (b - a).abs() <= 1e-9 * b.abs() {
                for m in &mut modes[i - 1..=i] {
                    m.whirl = Whirl::None;
                    m.whirl_ratio = 0.0;
                }
                self.degenerate[i - 1] = true;
                self.degenerate[i] = true;
            }
        }
        Ok(modes)
    }

    /// The null vector `u` (into `ur + i ui`) of `P = lambda^2 I + lambda Bd + Bk` at
    /// `lambda = re + i im`: complex LU of P with partial pivoting (an exactly zero pivot is
    /// replaced by eps |P|), then two inverse-iteration solves from a vector of ones.
    fn eigenvector(&mut self, re: f64, im: f64) {
        let n = self.n;
        let (l2r, l2i) = (re * re - im * im, 2.0 * re * im);
        let mut norm = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let d = self.bd[i * n + j];
                let mut pr = re * d + self.bk[i * n + j];
                let mut pi = im * d;
                if i == j {
                    pr += l2r;
                    pi += l2i;
                }
                self.pr[i * n + j] = pr;
                self.pi[i * n + j] = pi;
                norm = norm.max(pr.abs() + pi.abs());
            }
        }
        let tiny = f64::EPSILON * norm.max(f64::MIN_POSITIVE);
        let (pr, pi) = (&mut self.pr, &mut self.pi);
        // LU with partial pivoting, in place (unit lower L below the diagonal).
        for col in 0..n {
            let mut p = col;
            let mut best = -1.0;
            for r in col..n {
                let v = pr[r * n + col].abs() + pi[r * n + col].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            self.cpiv[col] = p;
            if p != col {
                for j in 0..n {
                    pr.swap(p * n + j, col * n + j);
                    pi.swap(p * n + j, col * n + j);
                }
            }
            if pr[col * n + col] == 0.0 && pi[col * n + col] == 0.0 {
                pr[col * n + col] = tiny;
            }
            let (dr, di) = (pr[col * n + col], pi[col * n + col]);
            let dd = dr * dr + di * di;
            for r in col + 1..n {
                let (ar, ai) = (pr[r * n + col], pi[r * n + col]);
                // factor = a / d
                let fr = (ar * dr + ai * di) / dd;
                let fi = (ai * dr - ar * di) / dd;
                pr[r * n + col] = fr;
                pi[r * n + col] = fi;
                for j in col + 1..n {
                    let (br, bi) = (pr[col * n + j], pi[col * n + j]);
                    pr[r * n + j] -= fr * br - fi * bi;
                    pi[r * n + j] -= fr * bi + fi * br;
                }
            }
        }
        let (ur, ui) = (&mut self.ur, &mut self.ui);
        ur.fill(1.0);
        ui.fill(0.0);
        for pass in 0..2 {
            // Forward substitution with the row swaps, then back substitution.
            for col in 0..n {
                let p = self.cpiv[col];
                ur.swap(p, col);
                ui.swap(p, col);
            }
            for i in 0..n {
                let (mut sr, mut si) = (ur[i], ui[i]);
                for j in 0..i {
                    let (lr, li) = (pr[i * n + j], pi[i * n + j]);
                    sr -= lr * ur[j] - li * ui[j];
                    si -= lr * ui[j] + li * ur[j];
                }
                ur[i] = sr;
                ui[i] = si;
            }
            for i in (0..n).rev() {
                let (mut sr, mut si) = (ur[i], ui[i]);
                for j in i + 1..n {
                    let (ar, ai) = (pr[i * n + j], pi[i * n + j]);
                    sr -= ar * ur[j] - ai * ui[j];
                    si -= ar * ui[j] + ai * ur[j];
                }
                let (dr, di) = (pr[i * n + i], pi[i * n + i]);
                let dd = dr * dr + di * di;
                ur[i] = (sr * dr + si * di) / dd;
                ui[i] = (si * dr - sr * di) / dd;
            }
            let s = ur
                .iter()
                .chain(ui.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if s > 0.0 && s.is_finite() {
                for v in ur.iter_mut().chain(ui.iter_mut()) {
                    *v /= s;
                }
            }
            // One solve from the ones vector grows by about 1 / (eps |P|) along the null
            // vector (an accurate eigenvalue) and by about 1 / (g |P|) along another
            // eigenvector, g the relative gap to its eigenvalue: a growth s above 1e12 / |P|
            // leaves the others below 1e-12 / g relative (1e-8 for modes 1e-4 apart).
            // Otherwise a second solve.
            if pass == 0 && s.is_finite() && s * norm > 1e12 {
                break;
            }
        }
        // Largest |u_i| = 1.
        let s = ur
            .iter()
            .zip(ui.iter())
            .fold(0.0f64, |m, (a, b)| m.max((a * a + b * b).sqrt()));
        if s > 0.0 && s.is_finite() {
            for v in ur.iter_mut().chain(ui.iter_mut()) {
                *v /= s;
            }
        }
    }
}

/// The Campbell diagram of `model` over `speeds` (rad/s), computed in parallel (one
/// workspace per worker).
pub fn campbell(model: &dyn Model, speeds: &[f64], params: &CampbellParams) -> Result<Campbell> {
    for &w in speeds {
        crate::require_rotor(model, "speeds_rpm", w)?;
    }
    let has_whirl = model.rotor().is_some_and(|r| !r.whirl_pairs().is_empty());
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
    let n = base.ndof();
    // Speeds in chunks, each in parallel, then tracked in order: the eigenvectors of at most
    // 2^22 complex entries (64 MiB) are held at once.
    let chunk = ((1usize << 22) / (n * n).max(1)).clamp(64, 1 << 16);
    let mut modes = Vec::with_capacity(speeds.len());
    let mut tracked: Vec<Vec<Option<Mode>>> = Vec::with_capacity(speeds.len());
    let mut unstable = Vec::new();
    let mut tracker = Tracker::new(n);
    let mut on_track = Vec::new();
    // Each speed's eigenvectors and degenerate flags, written in place by the workers.
    let nn = (n * n).max(1);
    let rows = chunk.min(speeds.len());
    let (mut shape_re, mut shape_im) = (vec![0.0; rows * nn], vec![0.0; rows * nn]);
    let mut degenerate = vec![false; rows * n.max(1)];
    for block in speeds.chunks(chunk) {
        let len = block.len();
        let per_speed = block
            .par_iter()
            .zip(shape_re[..len * nn].par_chunks_mut(nn))
            .zip(shape_im[..len * nn].par_chunks_mut(nn))
            .zip(degenerate[..len * n.max(1)].par_chunks_mut(n.max(1)))
            .with_min_len(16)
            .map_init(
                || ModesWorkspace::new(n),
                |ws, (((&w, sr), si), dg)| {
                    crate::cancel::check("campbell")?;
                    let modes = ws.modes(base.at_speed(w).as_ref(), params)?;
                    let m = modes.len();
                    sr[..m * n].copy_from_slice(&ws.shape_re[..m * n]);
                    si[..m * n].copy_from_slice(&ws.shape_im[..m * n]);
                    dg[..m].copy_from_slice(&ws.degenerate);
                    Ok((modes, ws.unstable(w)))
                },
            )
            .collect::<Result<Vec<_>>>()?;
        for (i, (ms, u)) in per_speed.into_iter().enumerate() {
            let m = ms.len();
            tracker.step(
                &shape_re[i * nn..i * nn + m * n],
                &shape_im[i * nn..i * nn + m * n],
                &degenerate[i * n.max(1)..i * n.max(1) + m],
                &mut on_track,
            );
            tracked.push(on_track.iter().map(|j| j.map(|j| ms[j])).collect());
            modes.push(ms);
            unstable.extend(u);
        }
    }
    let tracks = tracker.len();
    for row in &mut tracked {
        row.resize(tracks, None);
    }
    Ok(Campbell {
        speeds: speeds.to_vec(),
        modes,
        tracked,
        unstable,
        has_whirl,
        notes,
    })
}
