//! The discretized harmonic-balance system of one model at one fundamental frequency, and its
//! alternating frequency-time (AFT) evaluation.
//!
//! Unknowns: `x = [c_0; a_1; b_1; ...; a_H; b_H]` (blocks of `n`), `q(t) = c_0 + sum_k a_k
//! cos(k w t) + b_k sin(k w t)`. Residual (the Galerkin projection of the equation of motion):
//!
//! ```text
//! R(x) = A(w) x + P f_nl(Q x, Q' x, t) - P F(t)
//! ```
//!
//! - `Q`, `Q'`: synthesis of q(t_j), q'(t_j) at `N` samples `t_j = j T / N` (inverse DFT);
//!   `P`: the projection (DFT), weights `1/N` for the constant and `2/N` for cos and sin.
//! - `A(w)`: the linear part. The time-invariant matrices (from
//!   [`Model::time_invariant_part`]) go in directly, block by block:
//!   `[[K - (kw)^2 M, kw D], [-kw D, K - (kw)^2 M]]` for harmonic k, `K` for the constant,
//!   `D = C + G`. The time-varying remainders `dM(t)`, `dD(t)`, `dK(t)` (base rotation) go in
//!   through AFT once per parameter value: their sampled DFT coefficients `G_m` (m = 0..2H)
//!   give every Galerkin block by the product-to-sum identities
//!   `sum_j cos(k t_j) G_j cos(l t_j) = (G^c_{k-l} + G^c_{k+l}) / 2` (and the three like it),
//!   which hold exactly at the samples, so the blocks are exactly `P dK Q` (likewise `P dD Q'`,
//!   `P dM Q''`).
//! - The Jacobian of the nonlinear term is `P J(t) Q + P J_d(t) Q'` with `J = df_nl/dq`,
//!   `J_d = df_nl/dq'` from [`Model::nonlinear_jacobian`], built by the same identities from
//!   the DFT coefficients of the sampled Jacobians: the exact derivative of the discrete
//!   residual.
//!
//! The DFTs are direct sums over a table of `cos(2 pi r / N)`: for the sizes harmonic balance
//! uses (2H + 1 <= ~60, n small) this is cheaper than FFT plans and exact to round-off.
//!
//! Cost, and the structure it exploits (nothing here allocates after [`HbSystem::new`]):
//! - a residual: one synthesis and one projection (`N (2H + 1)` multiply-adds per DOF, DOFs
//!   whose coefficients or samples are all zero skipped), N model evaluations, and `A(w) x` from
//!   the `n x n` blocks of M, D, K (the dense A(w) only for time-varying models);
//! - a Jacobian: N model Jacobians; DFT sums only of the entries of `df/dq`, `df/dq'` that are
//!   nonzero in some sample (bearings couple few DOFs: 9 of 25 on the rigid rotor), entries
//!   constant over the period summed exactly (`N v` at m = 0, zero above, not sums that cancel
//!   to round-off, so uncoupled harmonics stay exactly uncoupled); the Galerkin blocks from
//!   those entries only, by the product-to-sum identities below.
//!
//! Aliasing: the projection is exact (no aliasing) when `N > 2H + p` for matrices with harmonics
//! up to p, `N > 4H` for a cubic nonlinearity, `N > H + p_F` for forcing with harmonics up to
//! `p_F` ([`bandwidth`] measures p and p_F).

use faer::reborrow::ReborrowMut;
use faer::{Mat, MatMut, MatRef};
use whirl_core::{HarmonicLoad, Model};

/// The kind of basis function of block `b`: 0 constant, `2k - 1` cos(k w t), `2k` sin(k w t).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Cos,
    Sin,
}

#[inline]
fn kind(b: usize) -> (Kind, usize) {
    if b == 0 {
        (Kind::Cos, 0)
    } else if b % 2 == 1 {
        (Kind::Cos, b.div_ceil(2))
    } else {
        (Kind::Sin, b / 2)
    }
}

/// One block pair of [`Basis::add_galerkin`]: `sum_j phi_rb(t_j) G(t_j) phi_cb^(deriv)(t_j)`
/// = `coef w^deriv (alpha G_lo + beta G_hi)` from the DFT sums of G (sine sums when `use_s`).
#[derive(Clone, Copy, Debug)]
struct GalerkinTerm {
    rb: u32,
    cb: u32,
    lo: u32,
    hi: u32,
    use_s: bool,
    alpha: f64,
    beta: f64,
    coef: f64,
}

/// The Fourier tables: `N` samples, `H` harmonics.
#[derive(Clone, Debug)]
pub struct Basis {
    pub harmonics: usize,
    pub samples: usize,
    cos: Vec<f64>,
    sin: Vec<f64>,
    /// `phi_t[b * N + j]`: basis function of block b at sample j.
    phi_t: Vec<f64>,
    /// `dphi_t[b * N + j]`: its time derivative divided by w.
    dphi_t: Vec<f64>,
    /// The block pairs of the Galerkin matrices of `G q`, `G q'`, `G q''` (built once).
    galerkin: [Vec<GalerkinTerm>; 3],
}

impl Basis {
    pub fn new(harmonics: usize, samples: usize) -> Self {
        let mut b = Self::fourier(harmonics, samples);
        for deriv in 0..3 {
            b.galerkin[deriv] = b.galerkin_terms(deriv as u32);
        }
        b
    }

    /// The sample tables alone: no Galerkin terms ([`Basis::add_galerkin`] needs
    /// [`Basis::new`]).
    fn fourier(harmonics: usize, samples: usize) -> Self {
        let n = samples as f64;
        let (sin, cos) = (0..samples)
            .map(|r| (2.0 * std::f64::consts::PI * r as f64 / n).sin_cos())
            .unzip();
        let mut b = Basis {
            harmonics,
            samples,
            cos,
            sin,
            phi_t: Vec::new(),
            dphi_t: Vec::new(),
            galerkin: Default::default(),
        };
        let nb = b.blocks();
        b.phi_t = (0..nb * samples)
            .map(|i| b.phi(i / samples, i % samples))
            .collect();
        b.dphi_t = (0..nb * samples)
            .map(|i| b.dphi(i / samples, i % samples))
            .collect();
        b
    }

    /// The block pairs of [`Basis::add_galerkin`] for derivative `deriv` of the column basis
    /// function: `phi_rb phi_cb^(deriv)` is a sum of two harmonics `lo = |k - l|`, `hi = k + l`
    /// of the product, with the factor the derivative brings (w^deriv apart).
    fn galerkin_terms(&self, deriv: u32) -> Vec<GalerkinTerm> {
        let sgn = |d: isize| d.signum() as f64;
        let mut out = Vec::new();
        for rb in 0..self.blocks() {
            let (rk, k) = kind(rb);
            for cb in 0..self.blocks() {
                let (ck0, l) = kind(cb);
                let lf = l as f64;
                // The deriv-th derivative of the column basis function: a factor and a kind.
                let (ck, fac) = match (deriv, ck0) {
                    (0, c) => (c, 1.0),
                    (_, _) if l == 0 => continue,
                    (1, Kind::Cos) => (Kind::Sin, -lf),
                    (1, Kind::Sin) => (Kind::Cos, lf),
                    (_, c) => (c, -lf * lf),
                };
                let d = k as isize - l as isize;
                // sum_j phi_row G phi_col = (alpha G_lo + beta G_hi) / 2, each from gc or gs.
                let (use_s, alpha, beta) = match (rk, ck) {
                    (Kind::Cos, Kind::Cos) => (false, 1.0, 1.0),
                    (Kind::Sin, Kind::Sin) => (false, 1.0, -1.0),
                    (Kind::Cos, Kind::Sin) => (true, -sgn(d), 1.0),
                    (Kind::Sin, Kind::Cos) => (true, sgn(d), 1.0),
                };
                out.push(GalerkinTerm {
                    rb: rb as u32,
                    cb: cb as u32,
                    lo: d.unsigned_abs() as u32,
                    hi: (k + l) as u32,
                    use_s,
                    alpha,
                    beta,
                    coef: 0.5 * self.weight(rb) * fac,
                });
            }
        }
        out
    }
    /// Number of blocks, 2H + 1.
    pub fn blocks(&self) -> usize {
        2 * self.harmonics + 1
    }
    #[inline]
    fn c(&self, m: usize, j: usize) -> f64 {
        self.cos[(m * j) % self.samples]
    }
    #[inline]
    fn s(&self, m: usize, j: usize) -> f64 {
        self.sin[(m * j) % self.samples]
    }
    /// Basis function of block `b` at sample `j`.
    #[inline]
    fn phi(&self, b: usize, j: usize) -> f64 {
        match kind(b) {
            (Kind::Cos, k) => self.c(k, j),
            (Kind::Sin, k) => self.s(k, j),
        }
    }
    /// Its time derivative divided by w.
    #[inline]
    fn dphi(&self, b: usize, j: usize) -> f64 {
        match kind(b) {
            (Kind::Cos, k) => -(k as f64) * self.s(k, j),
            (Kind::Sin, k) => k as f64 * self.c(k, j),
        }
    }
    #[inline]
    fn weight(&self, b: usize) -> f64 {
        if b == 0 {
            1.0 / self.samples as f64
        } else {
            2.0 / self.samples as f64
        }
    }

    /// `q(t_j)` and `q'(t_j)` of the coefficients `x` (n per block) into `q`, `qd` (n per
    /// sample): the inverse DFT.
    pub fn synthesize(&self, n: usize, omega: f64, x: &[f64], q: &mut [f64], qd: &mut [f64]) {
        let ns = self.samples;
        q.fill(0.0);
        qd.fill(0.0);
        for i in 0..n {
            // DOFs whose coefficients are all zero (the excitation does not reach them) stay 0.
            if (0..self.blocks()).all(|b| x[b * n + i] == 0.0) {
                continue;
            }
            for b in 0..self.blocks() {
                let xb = x[b * n + i];
                if xb == 0.0 {
                    continue;
                }
                let (pb, dpb) = (
                    &self.phi_t[b * ns..(b + 1) * ns],
                    &self.dphi_t[b * ns..(b + 1) * ns],
                );
                for j in 0..ns {
                    q[j * n + i] += pb[j] * xb;
                    qd[j * n + i] += omega * dpb[j] * xb;
                }
            }
        }
    }

    /// Adds the projection (DFT) of the samples `f` (n per sample) times `scale` to `r`.
    pub fn project_add(&self, n: usize, f: &[f64], scale: f64, r: &mut [f64]) {
        let ns = self.samples;
        for i in 0..n {
            // DOFs with zero samples add nothing.
            if (0..ns).all(|j| f[j * n + i] == 0.0) {
                continue;
            }
            for b in 0..self.blocks() {
                let w = scale * self.weight(b);
                let pb = &self.phi_t[b * ns..(b + 1) * ns];
                let mut acc = r[b * n + i];
                for j in 0..ns {
                    acc += w * pb[j] * f[j * n + i];
                }
                r[b * n + i] = acc;
            }
        }
    }

    /// The DFT sums of sampled matrices (see [`Basis::accumulate`]) from all N samples at once:
    /// `g[j * n * n + e]` is entry e (column-major) of sample j. Only the entries listed in
    /// `entries` are summed and written (the others must be zero in every sample, and readers
    /// of `gc`, `gs` must visit only `entries`, as [`Basis::add_galerkin`] does); an entry
    /// equal in every sample gets its exact sums (N v at m = 0, zero above) instead of sums
    /// that cancel to round-off.
    pub fn dft_sums(
        &self,
        nn: usize,
        g: &[f64],
        entries: &[usize],
        gc: &mut [f64],
        gs: &mut [f64],
    ) {
        let ns = self.samples;
        for &e in entries {
            let v0 = g[e];
            if (1..ns).all(|j| g[j * nn + e] == v0) {
                gc[e] = ns as f64 * v0;
                gs[e] = 0.0;
                for m in 1..=2 * self.harmonics {
                    gc[m * nn + e] = 0.0;
                    gs[m * nn + e] = 0.0;
                }
                continue;
            }
            for m in 0..=2 * self.harmonics {
                let (mut c, mut s) = (0.0, 0.0);
                // r = m j mod N, stepped.
                let mut r = 0;
                for j in 0..ns {
                    let v = g[j * nn + e];
                    c += self.cos[r] * v;
                    s += self.sin[r] * v;
                    r += m;
                    if r >= ns {
                        r -= ns;
                    }
                }
                gc[m * nn + e] = c;
                gs[m * nn + e] = s;
            }
        }
    }

    /// Adds sample `j` of a matrix function `g` to its DFT sums `gc[m] += g cos(m t_j)`,
    /// `gs[m] += g sin(m t_j)`, m = 0..2H (flat, `n x n` column-major per m).
    pub fn accumulate(&self, j: usize, g: MatRef<'_, f64>, gc: &mut [f64], gs: &mut [f64]) {
        let n = g.nrows();
        for m in 0..=2 * self.harmonics {
            let (c, s) = (self.c(m, j), self.s(m, j));
            let (gcm, gsm) = (
                &mut gc[m * n * n..(m + 1) * n * n],
                &mut gs[m * n * n..(m + 1) * n * n],
            );
            for col in 0..n {
                for row in 0..n {
                    let v = g[(row, col)];
                    if v != 0.0 {
                        gcm[col * n + row] += c * v;
                        gsm[col * n + row] += s * v;
                    }
                }
            }
        }
    }

    /// Adds `scale P G(t) Q^(deriv)` to `out` from the DFT sums `gc`, `gs` of G (see
    /// [`Basis::accumulate`]): the Galerkin matrix of the term `G(t) q^(deriv)(t)`, deriv = 0,
    /// 1, 2, at fundamental `omega`. Only the entries `e = col * n + row` of G listed in
    /// `entries` are visited (the others must have zero sums, see [`nonzero_entries`]): the
    /// nonlinear forces of bearings touch a few DOFs each, so their Jacobian is block-sparse.
    #[allow(clippy::too_many_arguments)]
    pub fn add_galerkin(
        &self,
        n: usize,
        gc: &[f64],
        gs: &[f64],
        entries: &[usize],
        deriv: u32,
        omega: f64,
        scale: f64,
        mut out: MatMut<'_, f64>,
    ) {
        let nn = n * n;
        if entries.is_empty() {
            return;
        }
        let wpow = scale * omega.powi(deriv as i32);
        if wpow == 0.0 {
            return;
        }
        for term in &self.galerkin[deriv as usize] {
            let g = if term.use_s { gs } else { gc };
            let (lo, hi) = (term.lo as usize * nn, term.hi as usize * nn);
            let (glo, ghi) = (&g[lo..lo + nn], &g[hi..hi + nn]);
            let f = term.coef * wpow;
            let (r0, c0) = (term.rb as usize * n, term.cb as usize * n);
            for &e in entries {
                let v = term.alpha * glo[e] + term.beta * ghi[e];
                if v != 0.0 {
                    out[(r0 + e % n, c0 + e / n)] += f * v;
                }
            }
        }
    }
}

/// The entries `e` of the `nn`-entry matrix samples `g` (`g[j * nn + e]`) nonzero in some sample,
/// into `out`: one pass over the samples ORing the bit patterns without the sign bit (zero
/// only for +-0), with `bits` (nn) as the accumulator.
fn nonzero_in_some_sample(nn: usize, g: &[f64], bits: &mut [u64], out: &mut Vec<usize>) {
    bits.fill(0);
    for sample in g.chunks_exact(nn) {
        for (b, v) in bits.iter_mut().zip(sample) {
            *b |= v.to_bits() << 1;
        }
    }
    out.clear();
    out.extend((0..nn).filter(|&e| bits[e] != 0));
}

/// The entries `e` (column-major in an `nn`-entry matrix) with a nonzero DFT sum in `gc` or
/// `gs` (any m), into `out`.
pub fn nonzero_entries(nn: usize, gc: &[f64], gs: &[f64], out: &mut Vec<usize>) {
    out.clear();
    let nm = gc.len() / nn;
    out.extend(
        (0..nn).filter(|&e| (0..nm).any(|m| gc[m * nn + e] != 0.0 || gs[m * nn + e] != 0.0)),
    );
}

/// The highest harmonic (of `omega`) in the time-varying matrices and in the forcing of
/// `model`, measured from 64 samples (harmonics below 1e-10 of the largest are ignored).
/// `(p_matrices, p_forcing)`; 32 means "not band-limited below 32".
pub fn bandwidth(model: &dyn Model, omega: f64) -> (usize, usize) {
    const NP: usize = 64;
    let n = model.ndof();
    let basis = Basis::fourier(NP / 2 - 1, NP);
    let highest = |spec: &[f64]| {
        let max = spec.iter().cloned().fold(0.0, f64::max);
        if max == 0.0 {
            return 0;
        }
        (0..spec.len())
            .rev()
            .find(|&m| spec[m] > 1e-10 * max)
            .unwrap_or(0)
    };
    let t = |j: usize| 2.0 * std::f64::consts::PI * j as f64 / (NP as f64 * omega);
    // Forcing.
    let mut spec_f = vec![0.0; NP / 2 + 1];
    let mut f = vec![0.0; n * NP];
    for j in 0..NP {
        model.forcing(t(j), &mut f[j * n..(j + 1) * n]);
    }
    for (m, s) in spec_f.iter_mut().enumerate() {
        for i in 0..n {
            let (c, sn) = (0..NP).fold((0.0, 0.0), |(c, sn), j| {
                (
                    c + basis.c(m, j) * f[j * n + i],
                    sn + basis.s(m, j) * f[j * n + i],
                )
            });
            *s = f64::max(*s, (c * c + sn * sn).sqrt());
        }
    }
    let pf = highest(&spec_f);
    if model.is_time_invariant() {
        return (0, pf);
    }
    let lti = model.time_invariant_part();
    let mut spec_m = vec![0.0; NP / 2 + 1];
    let (mut a, mut b) = (Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
    let mut samples = vec![0.0; n * n * NP];
    type Eval = fn(&dyn Model, f64, MatMut<'_, f64>);
    let evals: [Eval; 4] = [
        |m, t, o| m.mass(t, o),
        |m, t, o| m.damping(t, o),
        |m, t, o| m.gyroscopic(t, o),
        |m, t, o| m.stiffness(t, o),
    ];
    for ev in evals {
        for j in 0..NP {
            ev(model, t(j), a.as_mut());
            ev(lti.as_ref(), t(j), b.as_mut());
            for c in 0..n {
                for r in 0..n {
                    samples[j * n * n + c * n + r] = a[(r, c)] - b[(r, c)];
                }
            }
        }
        for (m, s) in spec_m.iter_mut().enumerate() {
            for e in 0..n * n {
                let (c, sn) = (0..NP).fold((0.0, 0.0), |(c, sn), j| {
                    let v = samples[j * n * n + e];
                    (c + basis.c(m, j) * v, sn + basis.s(m, j) * v)
                });
                *s = f64::max(*s, (c * c + sn * sn).sqrt());
            }
        }
    }
    (highest(&spec_m), pf)
}

/// The harmonic-balance system of one model at one fundamental, with its workspaces.
#[derive(Debug)]
pub struct HbSystem {
    pub basis: Basis,
    n: usize,
    model: Box<dyn Model>,
    omega: f64,
    time_varying: bool,
    nonlinear: bool,
    /// The linear part A(w), including the time-varying matrices.
    a_lin: Mat<f64>,
    /// P F(t).
    f_hat: Vec<f64>,
    // Workspaces.
    m0: Mat<f64>,
    d0: Mat<f64>,
    k0: Mat<f64>,
    tmp: Mat<f64>,
    tmp2: Mat<f64>,
    gc: Vec<f64>,
    gs: Vec<f64>,
    gc2: Vec<f64>,
    gs2: Vec<f64>,
    q_t: Vec<f64>,
    qd_t: Vec<f64>,
    f_t: Vec<f64>,
    /// False when `a_lin` is not assembled for the current model (time-invariant models
    /// assemble it on demand: the residual applies the blocks of M, D, K directly).
    a_ready: bool,
    /// Samples of the nonlinear Jacobians (`n x n` column-major per sample) and the entries
    /// nonzero in some sample.
    j_t: Vec<f64>,
    jd_t: Vec<f64>,
    pat: Vec<usize>,
    pat2: Vec<usize>,
    bits: Vec<u64>,
    /// DOF couplings (`n x n`, column-major): by M, D, K and the time-varying matrices
    /// (`static_coupling`, set with the model) and by the last nonlinear Jacobian
    /// (`nl_coupling`); see [`HbSystem::dof_blocks`].
    static_coupling: Vec<bool>,
    nl_coupling: Vec<bool>,
    /// `P F` may be taken from the harmonic loads ([`HbSystem::refresh_with_loads`]).
    forcing_from_loads: bool,
}

impl HbSystem {
    /// The system of `model` at fundamental `omega` (rad/s) on `basis`.
    pub fn new(basis: Basis, model: Box<dyn Model>, omega: f64) -> Self {
        let n = model.ndof();
        let nd = n * basis.blocks();
        let ns = basis.samples;
        let nm = (2 * basis.harmonics + 1) * n * n;
        let mut s = HbSystem {
            n,
            time_varying: false,
            nonlinear: false,
            a_lin: Mat::zeros(nd, nd),
            f_hat: vec![0.0; nd],
            m0: Mat::zeros(n, n),
            d0: Mat::zeros(n, n),
            k0: Mat::zeros(n, n),
            tmp: Mat::zeros(n, n),
            tmp2: Mat::zeros(n, n),
            gc: vec![0.0; nm],
            gs: vec![0.0; nm],
            gc2: vec![0.0; nm],
            gs2: vec![0.0; nm],
            q_t: vec![0.0; n * ns],
            qd_t: vec![0.0; n * ns],
            f_t: vec![0.0; n * ns],
            a_ready: false,
            j_t: vec![0.0; n * n * ns],
            jd_t: vec![0.0; n * n * ns],
            pat: Vec::with_capacity(n * n),
            pat2: Vec::with_capacity(n * n),
            bits: vec![0; n * n],
            static_coupling: vec![true; n * n],
            nl_coupling: vec![false; n * n],
            forcing_from_loads: false,
            basis,
            model: model.clone_box(),
            omega,
        };
        s.set_model(model, omega);
        s
    }

    pub fn ndof(&self) -> usize {
        self.n
    }
    /// Number of unknowns n (2H + 1).
    pub fn size(&self) -> usize {
        self.n * self.basis.blocks()
    }
    pub fn omega(&self) -> f64 {
        self.omega
    }
    pub fn model(&self) -> &dyn Model {
        self.model.as_ref()
    }
    /// True when `P F` is taken from the model's harmonic loads on a parameter move
    /// ([`HbSystem::refresh_with_loads`]): they gave the sampled projection at
    /// [`HbSystem::set_model`].
    pub fn forcing_from_loads(&self) -> bool {
        self.forcing_from_loads
    }
    /// P F(t), the projected forcing.
    pub fn forcing(&self) -> &[f64] {
        &self.f_hat
    }
    /// A(w), the linear part (time-varying matrices included); assembled here if it is not.
    pub fn linear_part(&mut self) -> MatRef<'_, f64> {
        self.assemble_linear();
        self.a_lin.as_ref()
    }

    /// Assembles the time-invariant blocks of `A(w)` into `a_lin` (zeroing it) unless it holds
    /// them: `[[K - (kw)^2 M, kw D], [-kw D, K - (kw)^2 M]]` per harmonic k, `K` for the
    /// constant.
    fn assemble_linear(&mut self) {
        if self.a_ready {
            return;
        }
        let mut a = std::mem::replace(&mut self.a_lin, Mat::new());
        self.write_linear(a.as_mut());
        self.a_lin = a;
        self.a_ready = true;
    }

    /// The time-invariant blocks of `A(w)` (see [`Self::assemble_linear`]) into `a`, zeroed
    /// first.
    fn write_linear(&self, mut a: MatMut<'_, f64>) {
        let (n, omega) = (self.n, self.omega);
        a.fill(0.0);
        for c in 0..n {
            fn slice(m: &Mat<f64>, c: usize) -> &[f64] {
                m.col(c)
                    .try_as_col_major()
                    .expect("owned matrices are column-major")
                    .as_slice()
            }
            let (k0, m0, d0) = (slice(&self.k0, c), slice(&self.m0, c), slice(&self.d0, c));
            // Column c of the constant block: K.
            if let Some(dst) = a.rb_mut().col_mut(c).try_as_col_major_mut() {
                dst.as_slice_mut()[..n].copy_from_slice(k0);
            }
            for k in 1..=self.basis.harmonics {
                let kw = k as f64 * omega;
                let (ic, is) = ((2 * k - 1) * n, 2 * k * n);
                // Column (cos k, c): K - (kw)^2 M in the cos rows, -kw D in the sin rows;
                // column (sin k, c): kw D in the cos rows, K - (kw)^2 M in the sin rows.
                for (col, dk_row, d_row, d_sign) in [(ic + c, ic, is, -1.0), (is + c, is, ic, 1.0)]
                {
                    let Some(dst) = a.rb_mut().col_mut(col).try_as_col_major_mut() else {
                        unreachable!("HB matrices are column-major")
                    };
                    let dst = dst.as_slice_mut();
                    for r in 0..n {
                        dst[dk_row + r] = k0[r] - kw * kw * m0[r];
                        dst[d_row + r] = d_sign * (kw * d0[r]);
                    }
                }
            }
        }
    }

    #[inline]
    fn t(&self, j: usize) -> f64 {
        2.0 * std::f64::consts::PI * j as f64 / (self.basis.samples as f64 * self.omega)
    }

    /// Replaces the model and fundamental and reassembles `A(w)` and `P F`. Allocates only in
    /// [`Model::time_invariant_part`] for a time-varying model and in the check of
    /// [`HbSystem::refresh_with_loads`].
    pub fn set_model(&mut self, model: Box<dyn Model>, omega: f64) {
        self.model = model;
        self.refresh(omega);
        // Can `P F` come from the model's harmonic loads? Only if they give the sampled
        // projection (to round-off) here.
        self.forcing_from_loads = false;
        if let Ok(loads) = self.model.harmonic_loads() {
            let sampled = std::mem::take(&mut self.f_hat);
            let mut from_loads = vec![0.0; sampled.len()];
            let scale = sampled.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            self.forcing_from_loads = self.project_loads(&loads, &mut from_loads)
                && sampled
                    .iter()
                    .zip(&from_loads)
                    .all(|(a, b)| (a - b).abs() <= 1e-12 * scale);
            self.f_hat = sampled;
        }
    }

    /// `P F` of the harmonic loads `loads` at the fundamental into `f` (zeroed first): the
    /// load at k w is `fc` in block cos k and `fs` in block sin k (exact: no sampling); loads
    /// above H are dropped, as the projection drops them. False when a load is not at an
    /// integer multiple of the fundamental.
    fn project_loads(&self, loads: &[HarmonicLoad], f: &mut [f64]) -> bool {
        let n = self.n;
        f.fill(0.0);
        for l in loads {
            let r = l.omega / self.omega;
            let k = r.round();
            if !(k >= 0.0 && (r - k).abs() <= 1e-9 * r.max(1.0)) {
                return false;
            }
            let k = k as usize;
            if k > self.basis.harmonics {
                continue;
            }
            if k == 0 {
                for i in 0..n {
                    f[i] += l.fc[i];
                }
            } else {
                let (ic, is) = ((2 * k - 1) * n, 2 * k * n);
                for i in 0..n {
                    f[ic + i] += l.fc[i];
                    f[is + i] += l.fs[i];
                }
            }
        }
        true
    }

    /// As [`HbSystem::refresh`] with the model's harmonic loads `loads` at hand: `P F` from
    /// them without sampling the forcing when [`HbSystem::set_model`] found that they give it.
    pub fn refresh_with_loads(&mut self, omega: f64, loads: &[HarmonicLoad]) {
        if !self.forcing_from_loads {
            return self.refresh(omega);
        }
        self.omega = omega;
        self.refresh_matrices();
        let mut f = std::mem::take(&mut self.f_hat);
        let exact = self.project_loads(loads, &mut f);
        self.f_hat = f;
        if !exact {
            self.sample_forcing();
        }
    }

    /// The model, to change it in place (then [`HbSystem::refresh`]).
    pub fn model_mut(&mut self) -> &mut dyn Model {
        self.model.as_mut()
    }

    /// Reassembles `A(w)` and `P F` for the current model at fundamental `omega` (after the
    /// model changed in place, or to move the fundamental).
    pub fn refresh(&mut self, omega: f64) {
        self.omega = omega;
        self.refresh_matrices();
        self.sample_forcing();
    }

    /// `P F` by sampling the forcing over a period.
    fn sample_forcing(&mut self) {
        let n = self.n;
        for j in 0..self.basis.samples {
            let t = self.t(j);
            self.model.forcing(t, &mut self.f_t[j * n..(j + 1) * n]);
        }
        self.f_hat.fill(0.0);
        self.basis.project_add(n, &self.f_t, 1.0, &mut self.f_hat);
    }

    /// The matrix part of [`HbSystem::refresh`] at the current `omega`.
    fn refresh_matrices(&mut self) {
        let (n, omega) = (self.n, self.omega);
        self.time_varying = !self.model.is_time_invariant();
        self.nonlinear = !self.model.is_linear();
        // Time-invariant part, directly.
        {
            let lti_box;
            let lti: &dyn Model = if self.time_varying {
                lti_box = self.model.time_invariant_part();
                lti_box.as_ref()
            } else {
                self.model.as_ref()
            };
            lti.mass(0.0, self.m0.as_mut());
            lti.damping(0.0, self.d0.as_mut());
            lti.gyroscopic(0.0, self.tmp.as_mut());
            self.d0 += &self.tmp;
            lti.stiffness(0.0, self.k0.as_mut());
            self.a_ready = false;
            for c in 0..n {
                for r in 0..n {
                    self.static_coupling[c * n + r] =
                        self.m0[(r, c)] != 0.0 || self.d0[(r, c)] != 0.0 || self.k0[(r, c)] != 0.0;
                }
            }
            // Time-varying remainders through AFT: dM q'', (dC + dG) q', dK q.
            if self.time_varying {
                self.assemble_linear();
                type Eval = fn(&dyn Model, f64, MatMut<'_, f64>);
                let terms: [(Eval, Eval, u32); 3] = [
                    (|m, t, o| m.mass(t, o), |m, t, o| m.mass(t, o), 2),
                    (|m, t, o| m.damping(t, o), |m, t, o| m.gyroscopic(t, o), 1),
                    (|m, t, o| m.stiffness(t, o), |_, _, mut o| o.fill(0.0), 0),
                ];
                for (idx, (e1, e2, deriv)) in terms.into_iter().enumerate() {
                    self.gc.fill(0.0);
                    self.gs.fill(0.0);
                    for j in 0..self.basis.samples {
                        let t = self.t(j);
                        e1(self.model.as_ref(), t, self.tmp.as_mut());
                        if idx == 1 {
                            e2(self.model.as_ref(), t, self.tmp2.as_mut());
                            self.tmp += &self.tmp2;
                        }
                        let base = [&self.m0, &self.d0, &self.k0][idx];
                        self.tmp -= base;
                        self.basis
                            .accumulate(j, self.tmp.as_ref(), &mut self.gc, &mut self.gs);
                    }
                    nonzero_entries(n * n, &self.gc, &self.gs, &mut self.pat);
                    for &e in &self.pat {
                        self.static_coupling[e] = true;
                    }
                    self.basis.add_galerkin(
                        n,
                        &self.gc,
                        &self.gs,
                        &self.pat,
                        deriv,
                        omega,
                        1.0,
                        self.a_lin.as_mut(),
                    );
                }
            }
        }
    }

    /// `r = R(x)`.
    pub fn residual(&mut self, x: &[f64], r: &mut [f64]) {
        let (n, nd) = (self.n, self.size());
        for (ri, fi) in r[..nd].iter_mut().zip(&self.f_hat) {
            *ri = -fi;
        }
        if self.time_varying {
            // The assembled A(w), by columns, skipping zero unknowns.
            for (c, &xc) in x.iter().enumerate().take(nd) {
                if xc != 0.0 {
                    for (i, ri) in r.iter_mut().enumerate().take(nd) {
                        *ri += self.a_lin[(i, c)] * xc;
                    }
                }
            }
        } else {
            // The blocks of A(w) from M, D, K (see `assemble_linear`), in the same order of
            // summation as the assembled matrix; zero unknowns skipped.
            let (k0, m0, d0) = (&self.k0, &self.m0, &self.d0);
            for c in 0..n {
                let xc = x[c];
                if xc != 0.0 {
                    for i in 0..n {
                        r[i] += k0[(i, c)] * xc;
                    }
                }
            }
            for k in 1..=self.basis.harmonics {
                let kw = k as f64 * self.omega;
                let (ic, is) = ((2 * k - 1) * n, 2 * k * n);
                for c in 0..n {
                    let xc = x[ic + c];
                    if xc != 0.0 {
                        for i in 0..n {
                            let dk = k0[(i, c)] - kw * kw * m0[(i, c)];
                            r[ic + i] += dk * xc;
                            r[is + i] += -(kw * d0[(i, c)]) * xc;
                        }
                    }
                }
                for c in 0..n {
                    let xs = x[is + c];
                    if xs != 0.0 {
                        for i in 0..n {
                            let dk = k0[(i, c)] - kw * kw * m0[(i, c)];
                            r[ic + i] += kw * d0[(i, c)] * xs;
                            r[is + i] += dk * xs;
                        }
                    }
                }
            }
        }
        if self.nonlinear {
            self.nonlinear_samples(x);
            self.basis.project_add(self.n, &self.f_t, 1.0, r);
        }
    }

    fn nonlinear_samples(&mut self, x: &[f64]) {
        let n = self.n;
        self.basis
            .synthesize(n, self.omega, x, &mut self.q_t, &mut self.qd_t);
        for j in 0..self.basis.samples {
            let t = self.t(j);
            let (a, b) = (j * n, (j + 1) * n);
            self.model
                .nonlinear_force(t, &self.q_t[a..b], &self.qd_t[a..b], &mut self.f_t[a..b]);
        }
    }

    /// The DFT sums of `J = df_nl/dq` into (gc, gs) and of `J_d = df_nl/dq'` into (gc2, gs2)
    /// along the solution `x`; `q_t`, `qd_t` must hold its samples.
    /// Only the entries nonzero in some sample are transformed (`pat`, `pat2`), and entries
    /// constant over the period get exact sums (see [`Basis::dft_sums`]).
    fn jacobian_sums(&mut self) {
        let n = self.n;
        let nn = n * n;
        for j in 0..self.basis.samples {
            let t = self.t(j);
            let (a, b) = (j * n, (j + 1) * n);
            // Straight into the sample's column-major n x n slots.
            self.model.nonlinear_jacobian(
                t,
                &self.q_t[a..b],
                &self.qd_t[a..b],
                MatMut::from_column_major_slice_mut(&mut self.j_t[j * nn..(j + 1) * nn], n, n),
                MatMut::from_column_major_slice_mut(&mut self.jd_t[j * nn..(j + 1) * nn], n, n),
            );
        }
        nonzero_in_some_sample(nn, &self.j_t, &mut self.bits, &mut self.pat);
        nonzero_in_some_sample(nn, &self.jd_t, &mut self.bits, &mut self.pat2);
        self.nl_coupling.fill(false);
        for &e in self.pat.iter().chain(&self.pat2) {
            self.nl_coupling[e] = true;
        }
        self.basis
            .dft_sums(nn, &self.j_t, &self.pat, &mut self.gc, &mut self.gs);
        self.basis
            .dft_sums(nn, &self.jd_t, &self.pat2, &mut self.gc2, &mut self.gs2);
    }

    /// Labels each of the `n (2H + 1)` unknowns with the smallest DOF of its group of coupled
    /// DOFs: the connected components of the DOF graph with an edge for every entry of M, C + G,
    /// K, the time-varying matrices or the last nonlinear Jacobian ([`Self::residual_jacobian`])
    /// that is nonzero. dR/dx has no entry between groups, at any harmonic: with per-axis
    /// bearings the axial and the lateral DOFs of a rigid rotor are two blocks, and one of
    /// them at rest needs no factoring ([`super::linsolve::Lu::solve_blocks_in_place`]).
    pub fn dof_blocks(&self, labels: &mut [usize]) {
        let n = self.n;
        debug_assert_eq!(labels.len(), self.size());
        // Union-find on the n DOFs, in the first n labels; smallest DOF as the root.
        let dof = &mut labels[..n];
        for (i, l) in dof.iter_mut().enumerate() {
            *l = i;
        }
        fn root(l: &[usize], mut i: usize) -> usize {
            while l[i] != i {
                i = l[i];
            }
            i
        }
        for c in 0..n {
            for r in 0..n {
                let e = c * n + r;
                if r != c && (self.static_coupling[e] || self.nl_coupling[e]) {
                    let (a, b) = (root(dof, r), root(dof, c));
                    if a != b {
                        dof[a.max(b)] = a.min(b);
                    }
                }
            }
        }
        for i in 0..n {
            dof[i] = root(dof, i);
        }
        for u in n..labels.len() {
            labels[u] = labels[u % n];
        }
    }

    /// `r = R(x)` and `jac = dR/dx` (exact: the derivative of the discrete residual).
    pub fn residual_jacobian(&mut self, x: &[f64], r: &mut [f64], jac: MatMut<'_, f64>) {
        self.residual(x, r);
        self.jacobian_after_residual(jac);
    }

    /// `jac = dR/dx` at the `x` of the last [`Self::residual`] call, whose samples of q(t) and
    /// q'(t) it reuses (the model and fundamental unchanged since): a corrector checks the
    /// residual first and needs the Jacobian only when it has not converged.
    pub fn jacobian_after_residual(&mut self, mut jac: MatMut<'_, f64>) {
        if self.time_varying {
            self.assemble_linear();
            jac.copy_from(&self.a_lin);
        } else {
            // Straight into jac: no A(w) copy.
            self.write_linear(jac.rb_mut());
        }
        if self.nonlinear {
            // `residual` left q(t_j), q'(t_j) of x in q_t, qd_t.
            self.jacobian_sums();
            let (n, w) = (self.n, self.omega);
            self.basis
                .add_galerkin(n, &self.gc, &self.gs, &self.pat, 0, w, 1.0, jac.rb_mut());
            self.basis
                .add_galerkin(n, &self.gc2, &self.gs2, &self.pat2, 1, w, 1.0, jac.rb_mut());
        }
    }

    /// The matrices of Hill's quadratic eigenvalue problem `(s^2 D2 + s D1 + J) u = 0` about the
    /// periodic solution `x`, for a perturbation `e^{s t} u(t)` with `u` periodic: `D2 = P M Q`,
    /// `D1 = 2 P M Q' + P (C + G + J_d) Q`.
    pub fn hill_matrices(&mut self, x: &[f64], mut d1: MatMut<'_, f64>, mut d2: MatMut<'_, f64>) {
        let (n, w) = (self.n, self.omega);
        d1.fill(0.0);
        d2.fill(0.0);
        for b in 0..self.basis.blocks() {
            for r in 0..n {
                for c in 0..n {
                    d2[(b * n + r, b * n + c)] = self.m0[(r, c)];
                    d1[(b * n + r, b * n + c)] = self.d0[(r, c)];
                }
            }
        }
        for k in 1..=self.basis.harmonics {
            let kw = k as f64 * w;
            let (ic, is) = ((2 * k - 1) * n, 2 * k * n);
            for r in 0..n {
                for c in 0..n {
                    // 2 M q': (cos row, sin col) = kw M, (sin row, cos col) = -kw M.
                    d1[(ic + r, is + c)] += 2.0 * kw * self.m0[(r, c)];
                    d1[(is + r, ic + c)] -= 2.0 * kw * self.m0[(r, c)];
                }
            }
        }
        if self.time_varying {
            // dM into D2 and 2 dM Q' into D1.
            self.gc.fill(0.0);
            self.gs.fill(0.0);
            self.gc2.fill(0.0);
            self.gs2.fill(0.0);
            for j in 0..self.basis.samples {
                let t = self.t(j);
                self.model.mass(t, self.tmp.as_mut());
                self.tmp -= &self.m0;
                self.basis
                    .accumulate(j, self.tmp.as_ref(), &mut self.gc, &mut self.gs);
                self.model.damping(t, self.tmp.as_mut());
                self.model.gyroscopic(t, self.tmp2.as_mut());
                self.tmp += &self.tmp2;
                self.tmp -= &self.d0;
                self.basis
                    .accumulate(j, self.tmp.as_ref(), &mut self.gc2, &mut self.gs2);
            }
            nonzero_entries(n * n, &self.gc, &self.gs, &mut self.pat);
            nonzero_entries(n * n, &self.gc2, &self.gs2, &mut self.pat2);
            self.basis
                .add_galerkin(n, &self.gc, &self.gs, &self.pat, 0, w, 1.0, d2.rb_mut());
            self.basis
                .add_galerkin(n, &self.gc, &self.gs, &self.pat, 1, w, 2.0, d1.rb_mut());
            self.basis
                .add_galerkin(n, &self.gc2, &self.gs2, &self.pat2, 0, w, 1.0, d1.rb_mut());
        }
        if self.nonlinear {
            self.basis
                .synthesize(n, w, x, &mut self.q_t, &mut self.qd_t);
            self.jacobian_sums();
            self.basis
                .add_galerkin(n, &self.gc2, &self.gs2, &self.pat2, 0, w, 1.0, d1.rb_mut());
        }
    }
}

/// `q(theta)` of coefficients `x` at phase `theta = w t` into `q` (n values).
pub fn evaluate(n: usize, harmonics: usize, x: &[f64], theta: f64, q: &mut [f64]) {
    q.copy_from_slice(&x[..n]);
    for k in 1..=harmonics {
        let (s, c) = (k as f64 * theta).sin_cos();
        for i in 0..n {
            q[i] += c * x[(2 * k - 1) * n + i] + s * x[2 * k * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Galerkin blocks from product-to-sum equal the direct sums P G Q^(d), for a random
    /// periodic G and every derivative order.
    #[test]
    fn galerkin_equals_direct_sums() {
        let (n, h, ns, w) = (2, 3, 11, 1.7);
        let basis = Basis::new(h, ns);
        let g = |j: usize| {
            let th = 2.0 * std::f64::consts::PI * j as f64 / ns as f64;
            Mat::from_fn(n, n, |r, c| {
                (1.0 + r as f64) * (th * (1 + c) as f64).cos() + 0.3 * (2.0 * th + r as f64).sin()
            })
        };
        let nm = (2 * h + 1) * n * n;
        let (mut gc, mut gs) = (vec![0.0; nm], vec![0.0; nm]);
        for j in 0..ns {
            basis.accumulate(j, g(j).as_ref(), &mut gc, &mut gs);
        }
        let nd = n * basis.blocks();
        for deriv in 0..3u32 {
            let mut fast = Mat::<f64>::zeros(nd, nd);
            let all: Vec<usize> = (0..n * n).collect();
            basis.add_galerkin(n, &gc, &gs, &all, deriv, w, 1.0, fast.as_mut());
            let mut direct = Mat::<f64>::zeros(nd, nd);
            for cb in 0..basis.blocks() {
                for col in 0..n {
                    // Column: the samples of G(t) times the deriv-th derivative of e_col phi_cb.
                    let mut f = vec![0.0; n * ns];
                    for j in 0..ns {
                        let d = match deriv {
                            0 => basis.phi(cb, j),
                            1 => w * basis.dphi(cb, j),
                            _ => {
                                let (_, l) = kind(cb);
                                -(l as f64 * w).powi(2) * basis.phi(cb, j)
                            }
                        };
                        let gj = g(j);
                        for r in 0..n {
                            f[j * n + r] = gj[(r, col)] * d;
                        }
                    }
                    let mut r = vec![0.0; nd];
                    basis.project_add(n, &f, 1.0, &mut r);
                    for (i, v) in r.iter().enumerate() {
                        direct[(i, cb * n + col)] = *v;
                    }
                }
            }
            let err = (&fast - &direct).norm_max();
            assert!(
                err < 1e-13 * direct.norm_max().max(1.0),
                "deriv {deriv}: {err}"
            );
        }
    }
}
