//! [`Problem`]: a [`Model`] in first-order form, set up once per run.
//!
//! With `x = [q, q']` (length `2 n`) the model `M q'' + D q' + K q + f_nl(q, q', t) = F(t)`,
//! `D = C + G`, becomes
//!
//! ```text
//! x' = f(t, x) = [ q',  M^-1 (F(t) - D q' - K q - f_nl(q, q', t)) ]
//! ```
//!
//! All buffers are sized in [`Problem::new`]. When the model is time-invariant the matrices are
//! evaluated once and the columns of `[M^-1, -M^-1 D, -M^-1 K]` are precomputed; otherwise D and K are
//! re-evaluated at each new time and M is refactorized only if it changed. Evaluating
//! [`Problem::rhs`] allocates nothing. Evaluations are counted for the run statistics.
//!
//! Second-order solvers (Newmark) use the same object through [`Problem::update_matrices`],
//! [`Problem::mass`], [`Problem::damping`], [`Problem::stiffness`], [`Problem::forcing`],
//! [`Problem::nonlinear_force`] and [`Problem::jacobian`].

use super::lu::{lu_factor_in_place, lu_solve_in_place};
use crate::{Error, Model, Result};
use faer::Mat;

/// Models up to this many DOFs get a right-hand side unrolled at compile time.
pub const FIXED_SIZE_MAX: usize = 8;

/// `dq = q'`, `dqd = M^-1 (f - f_nl) - (M^-1 D) q' - (M^-1 K) q` for N DOFs, from the fused matrix
/// `A = [M^-1, -M^-1 D, -M^-1 K]` stored by columns (3N columns of N) and sizes known at compile
/// time: no bounds checks, unrolled, vectorized over the rows.
#[inline(always)]
fn first_order<const N: usize>(
    a_cols: &[f64],
    f: &[f64],
    fnl: &[f64],
    q: &[f64],
    qd: &[f64],
    dq: &mut [f64],
    dqd: &mut [f64],
) {
    let (cols, _) = a_cols.as_chunks::<N>();
    let f: &[f64; N] = f.try_into().expect("n forces");
    let fnl: &[f64; N] = fnl.try_into().expect("n nonlinear forces");
    let q: &[f64; N] = q.try_into().expect("n coordinates");
    let qd: &[f64; N] = qd.try_into().expect("n velocities");
    let dq: &mut [f64; N] = dq.try_into().expect("n rates");
    let dqd: &mut [f64; N] = dqd.try_into().expect("n accelerations");
    let (cf, rest) = cols.split_at(N);
    let (cd, ck) = rest.split_at(N);
    let (cf, cd, ck) = (&cf[..N], &cd[..N], &ck[..N]);
    *dq = *qd;
    let mut acc = [0.0; N];
    for j in 0..N {
        let (vf, vd, vk) = (f[j] - fnl[j], qd[j], q[j]);
        for i in 0..N {
            acc[i] += cf[j][i] * vf + cd[j][i] * vd + ck[j][i] * vk;
        }
    }
    *dqd = acc;
}

/// M, D = C + G, K and the nonlinear-force Jacobians, row-major (from [`Problem::jacobian`]).
pub struct NewtonMatrices<'p> {
    pub m: &'p [f64],
    pub d: &'p [f64],
    pub k: &'p [f64],
    pub jq: &'p [f64],
    pub jqd: &'p [f64],
}

/// A model in first-order form with its workspace (see the module doc).
pub struct Problem<'a> {
    model: &'a dyn Model,
    n: usize,
    time_invariant: bool,
    linear: bool,
    buf: Mat<f64>,
    buf2: Mat<f64>,
    /// Row-major M, D = C + G, K at `matrices_t`.
    m: Vec<f64>,
    d: Vec<f64>,
    k: Vec<f64>,
    m_lu: Vec<f64>,
    m_piv: Vec<usize>,
    /// `[M^-1, -M^-1 D, -M^-1 K]` by columns (3n columns of n), for [`first_order`].
    a_cols: Vec<f64>,
    matrices_t: f64,
    /// F(t) at `forcing_t` (see [`Problem::rhs`]).
    f_cached: Vec<f64>,
    forcing_t: f64,
    /// F - f_nl of the current evaluation.
    f: Vec<f64>,
    fnl: Vec<f64>,
    r: Vec<f64>,
    jq: Vec<f64>,
    jqd: Vec<f64>,
    rhs_evaluations: u64,
    jacobian_evaluations: u64,
}

impl<'a> Problem<'a> {
    /// Sets up the workspace for `model`; an error if M is singular.
    pub fn new(model: &'a dyn Model) -> Result<Self> {
        let n = model.ndof();
        let nn = n * n;
        let mut p = Problem {
            model,
            n,
            time_invariant: model.is_time_invariant(),
            linear: model.is_linear(),
            buf: Mat::zeros(n, n),
            buf2: Mat::zeros(n, n),
            m: vec![0.0; nn],
            d: vec![0.0; nn],
            k: vec![0.0; nn],
            m_lu: vec![0.0; nn],
            m_piv: vec![0; n],
            a_cols: vec![0.0; 3 * nn],
            matrices_t: f64::NAN,
            f_cached: vec![0.0; n],
            forcing_t: f64::NAN,
            f: vec![0.0; n],
            fnl: vec![0.0; n],
            r: vec![0.0; n],
            jq: vec![0.0; nn],
            jqd: vec![0.0; nn],
            rhs_evaluations: 0,
            jacobian_evaluations: 0,
        };
        p.evaluate_matrices(0.0, true)?;
        if p.time_invariant {
            // The columns of [M^-1, -M^-1 D, -M^-1 K]: M solved for e_j, -D e_j and -K e_j.
            for c in 0..3 * n {
                let (block, j) = (c / n, c % n);
                let col = &mut p.a_cols[c * n..(c + 1) * n];
                for (i, v) in col.iter_mut().enumerate() {
                    *v = match block {
                        0 => (i == j) as u8 as f64,
                        1 => -p.d[i * n + j],
                        _ => -p.k[i * n + j],
                    };
                }
                lu_solve_in_place(&p.m_lu, n, &p.m_piv, col);
            }
        }
        Ok(p)
    }

    fn copy_buf(buf: &Mat<f64>, out: &mut [f64], n: usize) {
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = buf[(i, j)];
            }
        }
    }

    /// Evaluates M, D, K at `t`; refactorizes M when it changed (or `force`).
    fn evaluate_matrices(&mut self, t: f64, force: bool) -> Result<()> {
        let n = self.n;
        self.model.damping(t, self.buf.as_mut());
        self.model.gyroscopic(t, self.buf2.as_mut());
        for i in 0..n {
            for j in 0..n {
                self.d[i * n + j] = self.buf[(i, j)] + self.buf2[(i, j)];
            }
        }
        self.model.stiffness(t, self.buf.as_mut());
        Self::copy_buf(&self.buf, &mut self.k, n);
        self.model.mass(t, self.buf.as_mut());
        let mut changed = force;
        for i in 0..n {
            for j in 0..n {
                if self.m[i * n + j] != self.buf[(i, j)] {
                    changed = true;
                    self.m[i * n + j] = self.buf[(i, j)];
                }
            }
        }
        if changed {
            self.m_lu.copy_from_slice(&self.m);
            lu_factor_in_place(&mut self.m_lu, n, &mut self.m_piv).map_err(|j| {
                Error::numerical(
                    "time integration",
                    format!(
                        "the mass matrix is singular at t = {t} s (pivot {j}, DOF {})",
                        self.model.dof_names().get(j).map_or("?", |s| s.as_str())
                    ),
                )
            })?;
        }
        self.matrices_t = t;
        Ok(())
    }

    /// Number of DOFs n (the state has 2 n entries).
    pub fn ndof(&self) -> usize {
        self.n
    }
    /// Length of the first-order state, 2 n.
    pub fn dim(&self) -> usize {
        2 * self.n
    }
    /// The model.
    pub fn model(&self) -> &'a dyn Model {
        self.model
    }
    /// Whether the model's matrices are constant (cached once).
    pub fn is_time_invariant(&self) -> bool {
        self.time_invariant
    }
    /// Whether the model has no nonlinear force.
    pub fn is_linear(&self) -> bool {
        self.linear
    }

    /// Makes [`Problem::mass`], [`Problem::damping`], [`Problem::stiffness`] valid at `t`
    /// (no-op for time-invariant models).
    pub fn update_matrices(&mut self, t: f64) -> Result<()> {
        if self.time_invariant || self.matrices_t == t {
            return Ok(());
        }
        self.evaluate_matrices(t, false)
    }
    /// M, row-major, at the last [`Problem::update_matrices`] time.
    pub fn mass(&self) -> &[f64] {
        &self.m
    }
    /// D = C + G, row-major.
    pub fn damping(&self) -> &[f64] {
        &self.d
    }
    /// K, row-major.
    pub fn stiffness(&self) -> &[f64] {
        &self.k
    }
    /// Solves `M y = b` in place (M at the last update time).
    pub fn solve_mass_in_place(&self, b: &mut [f64]) {
        lu_solve_in_place(&self.m_lu, self.n, &self.m_piv, b);
    }
    /// F(t) into `out`.
    pub fn forcing(&self, t: f64, out: &mut [f64]) {
        self.model.forcing(t, out);
    }
    /// f_nl(q, q', t) into `out` (zero for linear models, without calling the model).
    pub fn nonlinear_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        if self.linear {
            out.fill(0.0);
        } else {
            self.model.nonlinear_force(t, q, qd, out);
        }
    }
    /// Evaluates the Jacobians of f_nl (`d f_nl / d q`, `d f_nl / d q'`) at `(t, q, q')`
    /// (counted; zero without a model call for linear models) and returns them with M, D, K,
    /// all row-major: what a Newton iteration needs.
    pub fn jacobian(&mut self, t: f64, q: &[f64], qd: &[f64]) -> NewtonMatrices<'_> {
        let n = self.n;
        if self.linear {
            self.jq.fill(0.0);
            self.jqd.fill(0.0);
        } else {
            self.jacobian_evaluations += 1;
            self.model
                .nonlinear_jacobian(t, q, qd, self.buf.as_mut(), self.buf2.as_mut());
            Self::copy_buf(&self.buf, &mut self.jq, n);
            Self::copy_buf(&self.buf2, &mut self.jqd, n);
        }
        NewtonMatrices {
            m: &self.m,
            d: &self.d,
            k: &self.k,
            jq: &self.jq,
            jqd: &self.jqd,
        }
    }

    /// `dx = f(t, x)` (see the module doc); allocates nothing; counted.
    ///
    /// F(t) is cached for the last time asked: an explicit Runge-Kutta step evaluates the
    /// right-hand side twice at the same time (dopri5's stages 6 and 7 both sit at `t + h`), and
    /// the forcing depends on `t` alone ([`Model::forcing`]). The time-invariant case is one
    /// fused product `q'' = M^-1 (F - f_nl) - (M^-1 D) q' - (M^-1 K) q`, unrolled for
    /// n <= [`FIXED_SIZE_MAX`] DOFs.
    pub fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
        let n = self.n;
        self.rhs_evaluations += 1;
        let (q, qd) = x.split_at(n);
        let (dq, dqd) = dx.split_at_mut(n);
        if t != self.forcing_t {
            self.model.forcing(t, &mut self.f_cached);
            self.forcing_t = t;
        }
        // f_nl stays zero for linear models (set in `new`, never written).
        if !self.linear {
            self.model.nonlinear_force(t, q, qd, &mut self.fnl);
        }
        if self.time_invariant {
            let (a, f, fnl) = (&self.a_cols, &self.f_cached, &self.fnl);
            match n {
                1 => first_order::<1>(a, f, fnl, q, qd, dq, dqd),
                2 => first_order::<2>(a, f, fnl, q, qd, dq, dqd),
                3 => first_order::<3>(a, f, fnl, q, qd, dq, dqd),
                4 => first_order::<4>(a, f, fnl, q, qd, dq, dqd),
                5 => first_order::<5>(a, f, fnl, q, qd, dq, dqd),
                6 => first_order::<6>(a, f, fnl, q, qd, dq, dqd),
                7 => first_order::<7>(a, f, fnl, q, qd, dq, dqd),
                8 => first_order::<8>(a, f, fnl, q, qd, dq, dqd),
                // The same product with the size known at run time only.
                _ => {
                    dq.copy_from_slice(qd);
                    dqd.fill(0.0);
                    for j in 0..n {
                        let (vf, vd, vk) = (f[j] - fnl[j], qd[j], q[j]);
                        let cf = &a[j * n..(j + 1) * n];
                        let cd = &a[(n + j) * n..(n + j + 1) * n];
                        let ck = &a[(2 * n + j) * n..(2 * n + j + 1) * n];
                        for (i, out) in dqd.iter_mut().enumerate() {
                            *out += cf[i] * vf + cd[i] * vd + ck[i] * vk;
                        }
                    }
                }
            }
        } else {
            for ((fj, fc), fnl) in self.f.iter_mut().zip(&self.f_cached).zip(&self.fnl) {
                *fj = fc - fnl;
            }
            dq.copy_from_slice(qd);
            self.update_matrices(t)?;
            for i in 0..n {
                let row = i * n;
                let mut s = self.f[i];
                for j in 0..n {
                    s -= self.d[row + j] * qd[j] + self.k[row + j] * q[j];
                }
                self.r[i] = s;
            }
            lu_solve_in_place(&self.m_lu, n, &self.m_piv, &mut self.r);
            dqd.copy_from_slice(&self.r);
        }
        Ok(())
    }

    /// Right-hand-side evaluations so far.
    pub fn rhs_evaluations(&self) -> u64 {
        self.rhs_evaluations
    }
    /// Jacobian evaluations so far.
    pub fn jacobian_evaluations(&self) -> u64 {
        self.jacobian_evaluations
    }
}
