//! Modal reduction of any [`Model`]: Craig-Bampton on its nonlinear DOFs, with static
//! correction for its loads.
//!
//! A reduced model replaces `q` (n DOFs) by `q = T p` (r << n coordinates) and projects the
//! equations of motion (Craig & Bampton 1968; Craig & Kurdila, *Fundamentals of Structural
//! Dynamics*, 2006, sec. 18.3; Geradin & Rixen, *Mechanical Vibrations*, 2015, sec. 6.4):
//!
//! ```text
//! (T^T M T) p'' + T^T (C + G) T p' + (T^T K T) p + T^T f_nl(T p) = T^T F(t)
//! ```
//!
//! The basis `T` partitions q into boundary DOFs `b` (the DOFs the nonlinear forces act on,
//! [`Model::nonlinear_dofs`]: the nonlinear bearings' stations) and interior DOFs `i`:
//!
//! ```text
//!        [ q_b ]   [ I       0       0   ] [ p_b ]
//!  q  =  [     ] = [                     ] [ eta ]
//!        [ q_i ]   [ Psi_ib  Phi_i   X_i ] [ xi  ]
//! ```
//!
//! - constraint modes `Psi_ib = -K_ii^-1 K_ib`: the static shape of the interior when one
//!   boundary DOF moves by 1 and the others are held;
//! - fixed-interface normal modes `Phi_i`: the lowest `modes` eigenvectors of
//!   `K_ii phi = w^2 M_ii phi` (boundary held), each scaled to a displacement of 1 at the
//!   output point it moves most (so its coordinate `mode_<k>` is that displacement, m);
//! - static correction vectors `X_i` (modal truncation augmentation, Dickens, Nakagawa &
//!   Wittbrodt 1997): for each load direction `f` of the model (its harmonic loads and its
//!   unbalance), the static response of the held interior to the part of `f` the kept modes do
//!   not carry, `K_ii^-1 (f_i - M_ii Phi Phi^T f_i)`, M-orthogonalised against the modes and
//!   each other; a direction the modes already span adds nothing.
//!
//! With no nonlinear DOFs (a linear model) the boundary is empty and `Phi` are the free
//! normal modes. The boundary DOFs stay physical (`q_b = p_b`), so the nonlinear force needs no
//! projection: it is evaluated on the boundary DOFs alone (by [`Model::nonlinear_dofs`]'s
//! contract it depends on no other) and acts only on them.
//!
//! The basis comes from the model's time-invariant M and K at the speed it is built for; the
//! gyroscopic and damping matrices, time-varying base terms, loads and output points are
//! projected on it. [`Reduced::report`] gives the error against the full model: the undamped
//! natural frequencies of both (nonlinear forces linearised at q = 0), and the static response
//! to each load direction.

use crate::analysis::harmonic::dot;
use crate::model::{HarmonicLoad, OutputPoint, Parameter, Rotor, ShaftStation, WhirlPair};
use crate::{Error, Excitation, Model, Result};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatMut, MatRef, Side};
use serde::Serialize;
use std::sync::{Arc, Mutex};

/// Largest model the reduction takes (DOFs): its dense eigen solve is O(n^3).
pub const MAX_REDUCTION_DOFS: usize = 2000;

/// What to keep in a reduction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReductionOptions {
    /// Fixed-interface (free, for a linear model) normal modes to keep.
    pub modes: usize,
    /// Add the static correction vectors of the model's loads.
    pub static_correction: bool,
}

/// The `reduction` table of the analyses that take one (time response, harmonic balance).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReductionConfig {
    /// fixed-interface normal modes kept (free modes for a linear model), 1 ..= interior DOFs
    /// (at most 1000); the nonlinear bearings' DOFs are kept physical (Craig-Bampton)
    pub modes: usize,
    /// add the static correction vector of each load direction (harmonic loads, unbalance)
    #[serde(default = "yes")]
    #[schemars(extend("x-default" = true))]
    pub static_correction: bool,
}

fn yes() -> bool {
    true
}

/// Most modes a reduction config may ask for (before anything is allocated).
pub const MAX_REDUCTION_MODES: usize = 1000;

impl ReductionConfig {
    /// The options, checked (errors name `field.modes`).
    pub fn options(&self, field: &str) -> Result<ReductionOptions> {
        if self.modes == 0 || self.modes > MAX_REDUCTION_MODES {
            return Err(Error::invalid(
                format!("{field}.modes"),
                format!(
                    "must be 1 to {MAX_REDUCTION_MODES} (and at most the model's interior DOFs), got {}",
                    self.modes
                ),
            ));
        }
        Ok(ReductionOptions {
            modes: self.modes,
            static_correction: self.static_correction,
        })
    }

    /// `model` reduced with these settings; errors name `field`.
    pub fn reduce(&self, model: &dyn Model, field: &str) -> Result<Reduced> {
        Reduced::new(model.clone_box(), self.options(field)?, field)
    }
}

/// One natural frequency of the full and the reduced model ([`ReductionReport`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyError {
    pub full_hz: f64,
    pub reduced_hz: f64,
    /// `|reduced - full| / full` (the reduced frequency is an upper bound: Rayleigh-Ritz).
    pub relative_error: f64,
}

/// The reduction's error against the full model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReductionReport {
    pub full_dofs: usize,
    pub reduced_dofs: usize,
    /// The boundary DOFs kept physical (the model's nonlinear DOFs), by name.
    pub boundary_dofs: Vec<String>,
    pub modes: usize,
    pub static_vectors: usize,
    /// The lowest undamped natural frequencies (nonlinear forces linearised at q = 0) below
    /// the highest kept fixed-interface mode, full against reduced; empty when the
    /// linearised system is not restrained (e.g. bearings with no linear stiffness).
    pub frequencies: Vec<FrequencyError>,
    /// Largest relative error of the static response `K^-1 f` over the load directions, at
    /// the output points (or all DOFs when the model has none); `None` without loads or when
    /// K is singular.
    pub static_relative_error: Option<f64>,
}

/// The basis and the names of the reduced coordinates, shared by every copy of a reduced model.
#[derive(Debug)]
struct Basis {
    /// n x r.
    t: Mat<f64>,
    /// Boundary DOFs (indices into the full q), ascending: reduced coordinates 0..nb.
    boundary: Vec<usize>,
    names: Vec<String>,
    report: ReductionReport,
}

/// Per-call buffers of the full size (the projections need one full matrix or vector).
#[derive(Debug, Clone)]
struct Scratch {
    full: Mat<f64>,
    full2: Mat<f64>,
    tmp: Mat<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    f: Vec<f64>,
    fs: Vec<f64>,
}

/// A model reduced on a Craig-Bampton basis (see the module doc). It is a [`Model`] like any
/// other: time integration and harmonic balance run on it unchanged, and its output points
/// report the physical motion (`x_row T`).
#[derive(Debug)]
pub struct Reduced {
    inner: Box<dyn Model>,
    basis: Arc<Basis>,
    /// Projected M, C, G, K, cached when the model is time invariant.
    m: Mat<f64>,
    c: Mat<f64>,
    g: Mat<f64>,
    k: Mat<f64>,
    scratch: Mutex<Scratch>,
}

fn scratch(n: usize, r: usize) -> Scratch {
    Scratch {
        full: Mat::zeros(n, n),
        full2: Mat::zeros(n, n),
        tmp: Mat::zeros(n, r),
        q: vec![0.0; n],
        qd: vec![0.0; n],
        f: vec![0.0; n],
        fs: vec![0.0; n],
    }
}

/// `out = T^T A T` with `tmp = A T` (n x r).
fn project(t: MatRef<'_, f64>, a: MatRef<'_, f64>, tmp: &mut Mat<f64>, out: MatMut<'_, f64>) {
    faer::linalg::matmul::matmul(
        tmp.as_mut(),
        faer::Accum::Replace,
        a,
        t,
        1.0,
        faer::Par::Seq,
    );
    faer::linalg::matmul::matmul(
        out,
        faer::Accum::Replace,
        t.transpose(),
        tmp.as_ref(),
        1.0,
        faer::Par::Seq,
    );
}

/// `out = T^T v`.
fn project_vector(t: MatRef<'_, f64>, v: &[f64], out: &mut [f64]) {
    for (j, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (i, vi) in v.iter().enumerate() {
            s += t[(i, j)] * vi;
        }
        *o = s;
    }
}

/// `row T`.
fn project_row(t: MatRef<'_, f64>, row: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; t.ncols()];
    project_vector(t, row, &mut out);
    out
}

fn submatrix(a: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
}

/// The generalised symmetric eigenproblem `K phi = w^2 M phi` (M positive definite): the
/// eigenvalues ascending and the M-normalised eigenvectors, through `M = L L^T`,
/// `L^-1 K L^-T u = w^2 u`, `phi = L^-T u`.
fn generalized_eigen(k: &Mat<f64>, m: &Mat<f64>, what: &str) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = k.nrows();
    let llt = m.llt(Side::Lower).map_err(|_| {
        Error::numerical(
            "reduction",
            format!("the mass matrix of the {what} is not positive definite"),
        )
    })?;
    let l = llt.L();
    // A = L^-1 K L^-T: solve L X = K, then L A^T = X^T (A symmetric).
    let mut x = k.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, x.as_mut(), faer::Par::Seq);
    let mut a = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, a.as_mut(), faer::Par::Seq);
    // Symmetrise against round-off.
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a.self_adjoint_eigen(Side::Lower).map_err(|_| {
        Error::numerical(
            "reduction",
            format!("the eigenvalue solve of the {what} did not converge"),
        )
    })?;
    let s = evd.S().column_vector();
    let values: Vec<f64> = (0..n).map(|i| s[i]).collect();
    let mut phi = evd.U().to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        phi.as_mut(),
        faer::Par::Seq,
    );
    Ok((values, phi))
}

fn matrices(model: &dyn Model, t: f64) -> [Mat<f64>; 4] {
    let n = model.ndof();
    let mut out = [
        Mat::zeros(n, n),
        Mat::zeros(n, n),
        Mat::zeros(n, n),
        Mat::zeros(n, n),
    ];
    let [m, c, g, k] = &mut out;
    model.mass(t, m.as_mut());
    model.damping(t, c.as_mut());
    model.gyroscopic(t, g.as_mut());
    model.stiffness(t, k.as_mut());
    out
}

/// The load directions of `model` that static correction covers: its harmonic loads' cos
/// and sin parts and its unbalance (at unit speed), nonzero ones only.
fn load_directions(model: &dyn Model) -> Result<Vec<Vec<f64>>> {
    let n = model.ndof();
    let mut dirs = Vec::new();
    for l in model.harmonic_loads()? {
        dirs.push(l.fc);
        dirs.push(l.fs);
    }
    if let Some(r) = model.rotor() {
        let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
        if r.unbalance_load_into(1.0, &mut fc, &mut fs) {
            dirs.push(fc);
            dirs.push(fs);
        }
    }
    dirs.retain(|d| d.iter().any(|v| *v != 0.0));
    Ok(dirs)
}

impl Reduced {
    /// Reduces `model` (see the module doc). Errors name `field` (the analysis's `reduction`
    /// table): too few DOFs to reduce, an interior that is not restrained with the boundary
    /// held, more modes asked than there are interior DOFs.
    pub fn new(model: Box<dyn Model>, options: ReductionOptions, field: &str) -> Result<Self> {
        let n = model.ndof();
        if n > MAX_REDUCTION_DOFS {
            return Err(Error::invalid(
                field,
                format!("the model has {n} DOFs; the reduction takes at most {MAX_REDUCTION_DOFS}"),
            ));
        }
        let boundary = model.nonlinear_dofs();
        if boundary.iter().any(|&b| b >= n) || boundary.windows(2).any(|w| w[0] >= w[1]) {
            return Err(Error::numerical(
                field,
                "the model's nonlinear_dofs are not ascending DOF indices",
            ));
        }
        let interior: Vec<usize> = (0..n)
            .filter(|i| boundary.binary_search(i).is_err())
            .collect();
        let ni = interior.len();
        if ni == 0 {
            return Err(Error::invalid(
                field,
                format!(
                    "the model's nonlinear forces act on all its {n} DOFs: nothing is left to reduce (use the full model)"
                ),
            ));
        }
        if options.modes == 0 || options.modes > ni {
            return Err(Error::invalid(
                format!("{field}.modes"),
                format!(
                    "{} modes asked; the model has {ni} interior DOFs (1 to {ni})",
                    options.modes
                ),
            ));
        }
        let lti = model.time_invariant_part();
        let [m, _, _, k] = matrices(lti.as_ref(), 0.0);
        let (m_ii, k_ii) = (
            submatrix(&m, &interior, &interior),
            submatrix(&k, &interior, &interior),
        );
        let k_ib = submatrix(&k, &interior, &boundary);
        let held = if boundary.is_empty() {
            "model"
        } else {
            "model with its nonlinear DOFs held"
        };
        let llt = k_ii.llt(Side::Lower).map_err(|_| {
            Error::invalid(
                field,
                format!(
                    "the {held} is not restrained (its stiffness is not positive definite): a reduction needs supports that hold it"
                ),
            )
        })?;
        // Constraint modes Psi = -K_ii^-1 K_ib.
        let psi = -llt.solve(&k_ib);
        let (w2, phi) = generalized_eigen(&k_ii, &m_ii, held)?;
        let modes = options.modes;
        let mut kept: Vec<Vec<f64>> = (0..modes)
            .map(|j| (0..ni).map(|i| phi[(i, j)]).collect())
            .collect();
        // Static correction vectors, M_ii-orthonormalised against the modes and each other.
        let mut statics = 0;
        if options.static_correction {
            let m_dot = |a: &[f64], b: &[f64]| -> f64 {
                let mut s = 0.0;
                for i in 0..ni {
                    let mut mi = 0.0;
                    for j in 0..ni {
                        mi += m_ii[(i, j)] * b[j];
                    }
                    s += a[i] * mi;
                }
                s
            };
            for f in load_directions(model.as_ref())? {
                let fi = Mat::from_fn(ni, 1, |i, _| f[interior[i]]);
                let x = llt.solve(&fi);
                let mut v: Vec<f64> = (0..ni).map(|i| x[(i, 0)]).collect();
                let norm0 = m_dot(&v, &v).sqrt();
                if norm0 == 0.0 {
                    continue;
                }
                // Two Gram-Schmidt passes (Kahan's "twice is enough").
                for _ in 0..2 {
                    for u in &kept {
                        let a = m_dot(u, &v);
                        for (vi, ui) in v.iter_mut().zip(u) {
                            *vi -= a * ui;
                        }
                    }
                }
                let norm = m_dot(&v, &v).sqrt();
                if norm <= 1e-8 * norm0 {
                    continue;
                }
                v.iter_mut().for_each(|vi| *vi /= norm);
                kept.push(v);
                statics += 1;
            }
        }
        let nb = boundary.len();
        let r = nb + kept.len();
        let mut t = Mat::<f64>::zeros(n, r);
        for (j, &b) in boundary.iter().enumerate() {
            t[(b, j)] = 1.0;
            for (ii, &i) in interior.iter().enumerate() {
                t[(i, j)] = psi[(ii, j)];
            }
        }
        // Each mode and static vector scaled to 1 at the output point it moves most (its
        // coordinate is then that point's displacement, m), or to a largest entry of 1 when it
        // barely moves any output point.
        let points = model.output_points();
        for (j, v) in kept.iter().enumerate() {
            let mut col = vec![0.0; n];
            for (ii, &i) in interior.iter().enumerate() {
                col[i] = v[ii];
            }
            let largest = col.iter().fold(0.0f64, |a, c| a.max(c.abs()));
            let at_points = points
                .iter()
                .flat_map(|p| [dot(&p.x_row, &col).abs(), dot(&p.y_row, &col).abs()])
                .fold(0.0f64, f64::max);
            // A mode with a node at every output point (the antisymmetric bending mode of a
            // rotor with its disk at mid-span) keeps its largest entry as the scale.
            let scale = if at_points > 1e-3 * largest {
                at_points
            } else {
                largest
            };
            for (i, c) in col.iter().enumerate() {
                t[(i, nb + j)] = c / scale;
            }
        }
        let full_names = model.dof_names();
        let mut names: Vec<String> = boundary.iter().map(|&b| full_names[b].clone()).collect();
        names.extend((1..=modes).map(|j| format!("mode_{j}")));
        names.extend((1..=statics).map(|j| format!("static_{j}")));
        let report = ReductionReport {
            full_dofs: n,
            reduced_dofs: r,
            boundary_dofs: boundary.iter().map(|&b| full_names[b].clone()).collect(),
            modes,
            static_vectors: statics,
            frequencies: Vec::new(),
            static_relative_error: None,
        };
        let basis = Arc::new(Basis {
            t,
            boundary,
            names,
            report,
        });
        let mut reduced = Reduced::with_basis(model, basis)?;
        let report = reduced.error_report(w2[modes - 1].max(0.0).sqrt())?;
        Arc::get_mut(&mut reduced.basis)
            .expect("the basis is not shared yet")
            .report = report;
        Ok(reduced)
    }

    fn with_basis(inner: Box<dyn Model>, basis: Arc<Basis>) -> Result<Self> {
        let (n, r) = (inner.ndof(), basis.t.ncols());
        if n != basis.t.nrows() {
            return Err(Error::numerical(
                "reduction",
                format!("the model changed size ({} to {n} DOFs)", basis.t.nrows()),
            ));
        }
        let mut out = Reduced {
            inner,
            basis,
            m: Mat::zeros(r, r),
            c: Mat::zeros(r, r),
            g: Mat::zeros(r, r),
            k: Mat::zeros(r, r),
            scratch: Mutex::new(scratch(n, r)),
        };
        out.refresh();
        Ok(out)
    }

    /// Re-projects the cached matrices (after the inner model moved).
    fn refresh(&mut self) {
        if !self.inner.is_time_invariant() {
            return;
        }
        let s = self.scratch.get_mut().expect("scratch lock");
        let t = self.basis.t.as_ref();
        self.inner.mass(0.0, s.full.as_mut());
        project(t, s.full.as_ref(), &mut s.tmp, self.m.as_mut());
        self.inner.damping(0.0, s.full.as_mut());
        project(t, s.full.as_ref(), &mut s.tmp, self.c.as_mut());
        self.inner.gyroscopic(0.0, s.full.as_mut());
        project(t, s.full.as_ref(), &mut s.tmp, self.g.as_mut());
        self.inner.stiffness(0.0, s.full.as_mut());
        project(t, s.full.as_ref(), &mut s.tmp, self.k.as_mut());
    }

    /// The reduction's error against the full model ([`ReductionReport`]), frequencies up to
    /// `f_max` (rad/s).
    fn error_report(&self, w_max: f64) -> Result<ReductionReport> {
        let mut report = self.basis.report.clone();
        let full = self.inner.time_invariant_part();
        let red = self.time_invariant_part();
        let linearised = |model: &dyn Model| -> (Mat<f64>, Mat<f64>) {
            let n = model.ndof();
            let [m, _, _, mut k] = matrices(model, 0.0);
            if !model.is_linear() {
                let (mut jq, mut jqd) = (Mat::zeros(n, n), Mat::zeros(n, n));
                let z = vec![0.0; n];
                model.nonlinear_jacobian(0.0, &z, &z, jq.as_mut(), jqd.as_mut());
                k += &jq;
            }
            (m, k)
        };
        let (mf, kf) = linearised(full.as_ref());
        let (mr, kr) = linearised(red.as_ref());
        let (Ok((wf, _)), Ok((wr, _))) = (
            generalized_eigen(&kf, &mf, "full model"),
            generalized_eigen(&kr, &mr, "reduced model"),
        ) else {
            return Ok(report);
        };
        let restrained = wf
            .first()
            .is_some_and(|w| *w > 1e-9 * wf[wf.len() - 1].abs());
        if restrained {
            for (a, b) in wf.iter().zip(&wr) {
                let (ff, fr) = (a.sqrt(), b.max(0.0).sqrt());
                if ff > w_max * (1.0 + 1e-9) {
                    break;
                }
                report.frequencies.push(FrequencyError {
                    full_hz: ff / (2.0 * std::f64::consts::PI),
                    reduced_hz: fr / (2.0 * std::f64::consts::PI),
                    relative_error: (fr - ff).abs() / ff,
                });
            }
            // Static response to every load direction, at the reported points.
            let dirs = load_directions(full.as_ref())?;
            if let (Ok(lf), Ok(lr)) = (kf.llt(Side::Lower), kr.llt(Side::Lower)) {
                let points = crate::reported_points(full.as_ref());
                let mut worst: Option<f64> = None;
                let t = self.basis.t.as_ref();
                for f in &dirs {
                    let xf = lf.solve(&Mat::from_fn(f.len(), 1, |i, _| f[i]));
                    let mut fr = vec![0.0; t.ncols()];
                    project_vector(t, f, &mut fr);
                    let p = lr.solve(&Mat::from_fn(fr.len(), 1, |i, _| fr[i]));
                    let xr = &self.basis.t * &p;
                    let (xf, xr): (Vec<f64>, Vec<f64>) =
                        (0..f.len()).map(|i| (xf[(i, 0)], xr[(i, 0)])).unzip();
                    let (mut num, mut den) = (0.0f64, 0.0f64);
                    for pt in &points {
                        for row in [&pt.x_row, &pt.y_row] {
                            let (a, b) = (dot(row, &xf), dot(row, &xr));
                            num = num.max((a - b).abs());
                            den = den.max(a.abs());
                        }
                    }
                    if den > 0.0 {
                        worst = Some(worst.unwrap_or(0.0).max(num / den));
                    }
                }
                report.static_relative_error = worst;
            }
        }
        Ok(report)
    }

    /// The reduction's error against the full model.
    pub fn report(&self) -> &ReductionReport {
        &self.basis.report
    }

    /// The full model's q from the reduced coordinates: `q = T p`.
    pub fn expand(&self, p: &[f64], q: &mut [f64]) {
        let t = &self.basis.t;
        for (i, qi) in q.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, pj) in p.iter().enumerate() {
                s += t[(i, j)] * pj;
            }
            *qi = s;
        }
    }

    /// The reduced coordinates closest to a full state `q` in the mass norm:
    /// `p = (T^T M T)^-1 T^T M q` (exact when q lies in the basis; boundary DOFs keep their
    /// values in Craig-Bampton only when q is in the basis). For initial conditions.
    pub fn reduce_state(&self, q: &[f64]) -> Result<Vec<f64>> {
        let n = self.inner.ndof();
        let mut m = Mat::zeros(n, n);
        self.inner.mass(0.0, m.as_mut());
        let mq = &m * Mat::from_fn(n, 1, |i, _| q[i]);
        let rhs = self.basis.t.transpose() * &mq;
        let mut mr = Mat::zeros(self.basis.t.ncols(), self.basis.t.ncols());
        self.mass(0.0, mr.as_mut());
        let p = mr
            .llt(Side::Lower)
            .map_err(|_| Error::numerical("reduction", "the reduced mass matrix is singular"))?
            .solve(&rhs);
        Ok((0..p.nrows()).map(|i| p[(i, 0)]).collect())
    }

    /// The full model.
    pub fn inner(&self) -> &dyn Model {
        self.inner.as_ref()
    }

    fn rewrap(&self, inner: Box<dyn Model>) -> Box<dyn Model> {
        Box::new(
            Reduced::with_basis(inner, self.basis.clone()).expect("a moved model keeps its size"),
        )
    }

    fn project_matrix(
        &self,
        t: f64,
        eval: impl Fn(&dyn Model, f64, MatMut<'_, f64>),
        cached: &Mat<f64>,
        mut out: MatMut<'_, f64>,
    ) {
        if self.inner.is_time_invariant() {
            out.copy_from(cached);
            return;
        }
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        eval(self.inner.as_ref(), t, s.full.as_mut());
        project(self.basis.t.as_ref(), s.full.as_ref(), &mut s.tmp, out);
    }

    fn project_loads(&self, loads: &mut [HarmonicLoad]) {
        let t = self.basis.t.as_ref();
        let r = t.ncols();
        for l in loads {
            let (fc, fs) = (std::mem::take(&mut l.fc), std::mem::take(&mut l.fs));
            l.fc = vec![0.0; r];
            l.fs = vec![0.0; r];
            project_vector(t, &fc, &mut l.fc);
            project_vector(t, &fs, &mut l.fs);
        }
    }
}

impl Model for Reduced {
    fn dof_names(&self) -> &[String] {
        &self.basis.names
    }
    fn mass(&self, t: f64, out: MatMut<'_, f64>) {
        self.project_matrix(t, |m, t, o| m.mass(t, o), &self.m, out);
    }
    fn damping(&self, t: f64, out: MatMut<'_, f64>) {
        self.project_matrix(t, |m, t, o| m.damping(t, o), &self.c, out);
    }
    fn gyroscopic(&self, t: f64, out: MatMut<'_, f64>) {
        self.project_matrix(t, |m, t, o| m.gyroscopic(t, o), &self.g, out);
    }
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>) {
        self.project_matrix(t, |m, t, o| m.stiffness(t, o), &self.k, out);
    }
    fn forcing(&self, t: f64, out: &mut [f64]) {
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        self.inner.forcing(t, &mut s.f);
        project_vector(self.basis.t.as_ref(), &s.f, out);
    }
    /// `T^T F_s`.
    fn static_load_into(&self, out: &mut [f64]) {
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        self.inner.static_load_into(&mut s.f);
        project_vector(self.basis.t.as_ref(), &s.f, out);
    }
    fn is_time_invariant(&self) -> bool {
        self.inner.is_time_invariant()
    }
    fn time_invariant_part(&self) -> Box<dyn Model> {
        self.rewrap(self.inner.time_invariant_part())
    }
    fn time_varying_note(&self) -> Option<String> {
        self.inner.time_varying_note()
    }
    fn is_linear(&self) -> bool {
        self.inner.is_linear()
    }
    fn nonlinear_dofs(&self) -> Vec<usize> {
        (0..self.basis.boundary.len()).collect()
    }
    /// The boundary coordinates are the physical nonlinear DOFs: scattered into a zero full
    /// q, the force gathered back (it acts on them alone).
    fn nonlinear_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        if self.inner.is_linear() {
            return;
        }
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        s.q.fill(0.0);
        s.qd.fill(0.0);
        for (j, &b) in self.basis.boundary.iter().enumerate() {
            s.q[b] = q[j];
            s.qd[b] = qd[j];
        }
        self.inner.nonlinear_force(t, &s.q, &s.qd, &mut s.f);
        for (j, &b) in self.basis.boundary.iter().enumerate() {
            out[j] = s.f[b];
        }
    }
    fn nonlinear_jacobian(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        mut d_q: MatMut<'_, f64>,
        mut d_qd: MatMut<'_, f64>,
    ) {
        d_q.fill(0.0);
        d_qd.fill(0.0);
        if self.inner.is_linear() {
            return;
        }
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        s.q.fill(0.0);
        s.qd.fill(0.0);
        let b = &self.basis.boundary;
        for (j, &bj) in b.iter().enumerate() {
            s.q[bj] = q[j];
            s.qd[bj] = qd[j];
        }
        self.inner
            .nonlinear_jacobian(t, &s.q, &s.qd, s.full.as_mut(), s.full2.as_mut());
        for (i, &bi) in b.iter().enumerate() {
            for (j, &bj) in b.iter().enumerate() {
                d_q[(i, j)] = s.full[(bi, bj)];
                d_qd[(i, j)] = s.full2[(bi, bj)];
            }
        }
    }
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        self.inner.harmonic_loads_into(out)?;
        self.project_loads(out);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        self.rewrap(self.inner.clone_box())
    }
    fn rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor().map(|_| self as &dyn Rotor)
    }
    fn output_points(&self) -> Vec<OutputPoint> {
        let t = self.basis.t.as_ref();
        crate::reported_points(self.inner.as_ref())
            .into_iter()
            .map(|p| OutputPoint {
                x_row: project_row(t, &p.x_row),
                y_row: project_row(t, &p.y_row),
                name: p.name,
            })
            .collect()
    }
    fn parameters(&self) -> Vec<Parameter> {
        self.inner.parameters()
    }
    /// Moves the full model's parameter and re-projects on the same basis (the basis is the
    /// model's at the value it was reduced at).
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        self.inner.set_parameter(name, value)?;
        self.refresh();
        Ok(())
    }
    fn excitations(&self) -> &[Box<dyn Excitation>] {
        self.inner.excitations()
    }
    fn breakpoints(&self, out: &mut Vec<f64>) {
        self.inner.breakpoints(out)
    }
    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        self.inner.excitation_loads_into(excitation, source, out)?;
        self.project_loads(out);
        Ok(())
    }
    /// Moves the full model's excitation in place; a model that can only be rebuilt from its
    /// config is refused (the rebuilt model would not be reduced).
    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        if !self.inner.set_excitation_frequency(index, omega)? {
            return Err(Error::not_applicable(
                "reduction",
                "this model cannot move its excitation frequency in place, so a continuation in it cannot run on the reduced model; leave out `reduction`",
            ));
        }
        self.refresh();
        Ok(true)
    }
}

impl Rotor for Reduced {
    fn spin_speed(&self) -> f64 {
        self.inner.speed()
    }
    /// The full model at the new speed on the same basis (the basis does not depend on the
    /// speed: it is built from M and K).
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        self.rewrap(self.inner.at_speed(speed))
    }
    fn wrapped_rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor()
    }
    /// The full model's whirl pairs whose two DOFs are both boundary DOFs.
    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        let b = &self.basis.boundary;
        let pairs = self
            .inner
            .rotor()
            .map(|r| r.whirl_pairs())
            .unwrap_or_default();
        pairs
            .into_iter()
            .filter_map(|p| {
                Some(WhirlPair {
                    u: b.binary_search(&p.u).ok()?,
                    v: b.binary_search(&p.v).ok()?,
                    v_sign: p.v_sign,
                })
            })
            .collect()
    }
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        let Some(r) = self.inner.rotor() else {
            fc.fill(0.0);
            fs.fill(0.0);
            return false;
        };
        let mut guard = self.scratch.lock().expect("scratch lock");
        let s = &mut *guard;
        let any = r.unbalance_load_into(speed, &mut s.f, &mut s.fs);
        let t = self.basis.t.as_ref();
        project_vector(t, &s.f, fc);
        project_vector(t, &s.fs, fs);
        any
    }
    fn shaft_line(&self) -> Vec<ShaftStation> {
        Vec::new()
    }
    /// The full model's reactions at `q = T p`.
    fn bearing_reactions(&self, p: &[f64]) -> Vec<crate::model::BearingReaction> {
        let Some(r) = self.inner.rotor() else {
            return Vec::new();
        };
        let mut q = vec![0.0; self.inner.ndof()];
        self.expand(p, &mut q);
        r.bearing_reactions(&q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::harmonic::LinearMatrices;
    use crate::LoadList;

    /// A clamped-free chain of `n` masses `m_i` and springs `k` (a discretised bar), damping
    /// `c = beta K`, a cubic spring `k3` from the free end to ground, a harmonic load at mass
    /// `load_at`; output point "tip" at the free end, "mid" at n / 2.
    #[derive(Clone, Debug)]
    struct Chain {
        n: usize,
        k: f64,
        beta: f64,
        k3: f64,
        f0: f64,
        omega: f64,
        load_at: usize,
        names: Vec<String>,
    }

    impl Chain {
        fn new(n: usize, k3: f64, load_at: usize) -> Self {
            Chain {
                n,
                k: 1e5,
                beta: 1e-4,
                k3,
                f0: 10.0,
                omega: 30.0,
                load_at,
                names: (0..n).map(|i| format!("u{i}")).collect(),
            }
        }
        fn mass_of(&self, i: usize) -> f64 {
            1.0 + 0.1 * i as f64
        }
        fn k_matrix(&self, mut out: MatMut<'_, f64>) {
            out.fill(0.0);
            for i in 0..self.n {
                out[(i, i)] += self.k;
                if i + 1 < self.n {
                    out[(i, i)] += self.k;
                    out[(i, i + 1)] -= self.k;
                    out[(i + 1, i)] -= self.k;
                }
            }
        }
    }

    impl Model for Chain {
        fn dof_names(&self) -> &[String] {
            &self.names
        }
        fn mass(&self, _t: f64, mut out: MatMut<'_, f64>) {
            out.fill(0.0);
            for i in 0..self.n {
                out[(i, i)] = self.mass_of(i);
            }
        }
        fn damping(&self, _t: f64, mut out: MatMut<'_, f64>) {
            self.k_matrix(out.as_mut());
            for i in 0..self.n {
                for j in 0..self.n {
                    out[(i, j)] *= self.beta;
                }
            }
        }
        fn stiffness(&self, _t: f64, out: MatMut<'_, f64>) {
            self.k_matrix(out);
        }
        fn forcing(&self, t: f64, out: &mut [f64]) {
            out.fill(0.0);
            out[self.load_at] = self.f0 * (self.omega * t).cos();
        }
        fn is_linear(&self) -> bool {
            self.k3 == 0.0
        }
        fn nonlinear_dofs(&self) -> Vec<usize> {
            if self.is_linear() {
                vec![]
            } else {
                vec![self.n - 1]
            }
        }
        fn nonlinear_force(&self, _t: f64, q: &[f64], _qd: &[f64], out: &mut [f64]) {
            out.fill(0.0);
            out[self.n - 1] = self.k3 * q[self.n - 1].powi(3);
        }
        fn nonlinear_jacobian(
            &self,
            _t: f64,
            q: &[f64],
            _qd: &[f64],
            mut d_q: MatMut<'_, f64>,
            mut d_qd: MatMut<'_, f64>,
        ) {
            d_q.fill(0.0);
            d_qd.fill(0.0);
            d_q[(self.n - 1, self.n - 1)] = 3.0 * self.k3 * q[self.n - 1].powi(2);
        }
        fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
            let mut list = LoadList::new(out, self.n);
            list.push("load", 1, self.omega).fc[self.load_at] = self.f0;
            list.finish();
            Ok(())
        }
        fn output_points(&self) -> Vec<OutputPoint> {
            let row = |i: usize| {
                let mut r = vec![0.0; self.n];
                r[i] = 1.0;
                r
            };
            vec![
                OutputPoint {
                    name: "tip".into(),
                    x_row: row(self.n - 1),
                    y_row: vec![0.0; self.n],
                },
                OutputPoint {
                    name: "mid".into(),
                    x_row: row(self.n / 2),
                    y_row: vec![0.0; self.n],
                },
            ]
        }
        fn clone_box(&self) -> Box<dyn Model> {
            Box::new(self.clone())
        }
    }

    fn opts(modes: usize) -> ReductionOptions {
        ReductionOptions {
            modes,
            static_correction: true,
        }
    }

    /// Keeping every mode is a change of coordinates: the frequencies and the harmonic
    /// response are the full model's to round-off.
    #[test]
    fn all_modes_reproduce_the_full_model() {
        let chain = Chain::new(12, 0.0, 5);
        let red = Reduced::new(Box::new(chain.clone()), opts(12), "reduction").unwrap();
        let rep = red.report();
        assert_eq!((rep.reduced_dofs, rep.static_vectors), (12, 0));
        assert_eq!(rep.frequencies.len(), 12);
        for f in &rep.frequencies {
            assert!(f.relative_error < 1e-10, "{f:?}");
        }
        let (full, lin) = (LinearMatrices::of(&chain), LinearMatrices::of(&red));
        let l = &chain.harmonic_loads().unwrap()[0];
        let lr = &red.harmonic_loads().unwrap()[0];
        let (qc, qs) = full.solve(l.omega, &l.fc, &l.fs).unwrap();
        let (pc, ps) = lin.solve(lr.omega, &lr.fc, &lr.fs).unwrap();
        let (mut xc, mut xs) = (vec![0.0; 12], vec![0.0; 12]);
        red.expand(&pc, &mut xc);
        red.expand(&ps, &mut xs);
        for i in 0..12 {
            assert!((xc[i] - qc[i]).abs() < 1e-10 * qc[11].abs(), "{i}");
            assert!((xs[i] - qs[i]).abs() < 1e-10 * qc[11].abs(), "{i}");
        }
    }

    /// Static correction makes the static response to the model's load exact whatever the
    /// number of modes (K^-1 f lies in the basis); without it, a truncated basis misses it.
    /// The reduced frequencies bound the full ones from above (Rayleigh-Ritz) and the first
    /// converge as modes are added.
    #[test]
    fn static_correction_is_exact_and_frequencies_are_upper_bounds() {
        let chain = Chain::new(40, 0.0, 17);
        let red = Reduced::new(Box::new(chain.clone()), opts(3), "reduction").unwrap();
        let rep = red.report().clone();
        assert_eq!((rep.reduced_dofs, rep.static_vectors), (4, 1));
        assert!(rep.static_relative_error.unwrap() < 1e-10, "{rep:?}");
        assert_eq!(rep.frequencies.len(), 3);
        for f in &rep.frequencies {
            assert!(f.reduced_hz >= f.full_hz * (1.0 - 1e-12), "{f:?}");
        }
        let bare = Reduced::new(
            Box::new(chain.clone()),
            ReductionOptions {
                modes: 3,
                static_correction: false,
            },
            "reduction",
        )
        .unwrap();
        // Without the static vector the free modes alone are exact in frequency (they are
        // eigenvectors) but the static response to a load at mass 17 is off by percents.
        assert!(bare.report().static_relative_error.unwrap() > 1e-3);
        for f in &bare.report().frequencies {
            assert!(f.relative_error < 1e-10, "{f:?}");
        }
        // The harmonic response at 30 rad/s (between the third and fourth modes): the error
        // falls by more than 5x as modes are added.
        let full = LinearMatrices::of(&chain);
        let l = &chain.harmonic_loads().unwrap()[0];
        let (qc, _) = full.solve(l.omega, &l.fc, &l.fs).unwrap();
        let mut last = f64::INFINITY;
        for modes in [1, 3, 8, 16] {
            let red = Reduced::new(Box::new(chain.clone()), opts(modes), "r").unwrap();
            let lr = &red.harmonic_loads().unwrap()[0];
            let (pc, ps) = LinearMatrices::of(&red)
                .solve(lr.omega, &lr.fc, &lr.fs)
                .unwrap();
            let mut x = vec![0.0; 40];
            red.expand(&pc, &mut x);
            let _ = ps;
            let err = (x[39] - qc[39]).abs() / qc[39].abs();
            // Measured: 0.29, 2.7e-2, 2.9e-4, 2.6e-5 for 1, 3, 8, 16 modes.
            assert!(err < 0.2 * last, "{modes} modes: {err} after {last}");
            last = err;
        }
        assert!(last < 1e-4, "{last}");
    }

    /// Craig-Bampton on the cubic spring's DOF: the boundary stays physical, the nonlinear
    /// force acts on it alone, and the static nonlinear equilibrium under the load (Newton on
    /// both models) is the full model's to round-off, since static condensation with the
    /// static correction of the load is exact.
    #[test]
    fn craig_bampton_keeps_the_nonlinear_dof_and_the_static_equilibrium() {
        let mut chain = Chain::new(30, 1e12, 11);
        chain.f0 = 2e3;
        let red = Reduced::new(Box::new(chain.clone()), opts(4), "reduction").unwrap();
        assert_eq!(red.dof_names()[0], "u29");
        assert_eq!(red.nonlinear_dofs(), vec![0]);
        assert_eq!(red.report().boundary_dofs, vec!["u29".to_string()]);
        let newton = |model: &dyn Model| -> Vec<f64> {
            let n = model.ndof();
            let mut k = Mat::zeros(n, n);
            model.stiffness(0.0, k.as_mut());
            let mut f = vec![0.0; n];
            model.forcing(0.0, &mut f);
            let mut q = vec![0.0; n];
            let z = vec![0.0; n];
            for _ in 0..60 {
                let mut fnl = vec![0.0; n];
                model.nonlinear_force(0.0, &q, &z, &mut fnl);
                let (mut jq, mut jqd) = (Mat::zeros(n, n), Mat::zeros(n, n));
                model.nonlinear_jacobian(0.0, &q, &z, jq.as_mut(), jqd.as_mut());
                let r = Mat::from_fn(n, 1, |i, _| {
                    f[i] - fnl[i] - (0..n).map(|j| k[(i, j)] * q[j]).sum::<f64>()
                });
                let dq = (&k + &jq).partial_piv_lu().solve(&r);
                for i in 0..n {
                    q[i] += dq[(i, 0)];
                }
            }
            q
        };
        let qf = newton(&chain);
        let p = newton(&red);
        let mut q = vec![0.0; 30];
        red.expand(&p, &mut q);
        // The cubic spring carries a real share: the tip moves less than it would without it.
        let mut lin = chain.clone();
        lin.k3 = 0.0;
        assert!(
            qf[29] < 0.9 * newton(&lin)[29],
            "{} vs {}",
            qf[29],
            newton(&lin)[29]
        );
        for i in 0..30 {
            assert!(
                (q[i] - qf[i]).abs() < 1e-10 * qf[29].abs(),
                "{i}: {} vs {}",
                q[i],
                qf[i]
            );
        }
        // The output points project: the tip's row selects the boundary coordinate.
        let pts = red.output_points();
        assert_eq!(pts[0].name, "tip");
        assert!((dot(&pts[0].x_row, &p) - qf[29]).abs() < 1e-10 * qf[29].abs());
    }

    #[test]
    fn refuses_what_it_cannot_reduce() {
        let chain = Chain::new(6, 0.0, 2);
        let e = Reduced::new(Box::new(chain.clone()), opts(0), "analyses[0].reduction")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("analyses[0].reduction.modes") && e.contains("1 to 6"),
            "{e}"
        );
        let e = Reduced::new(Box::new(chain.clone()), opts(7), "analyses[0].reduction")
            .unwrap_err()
            .to_string();
        assert!(e.contains("7 modes asked"), "{e}");
        let one = Chain::new(1, 1e9, 0);
        let e = Reduced::new(Box::new(one), opts(1), "analyses[0].reduction")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nothing is left to reduce"), "{e}");
    }
}
