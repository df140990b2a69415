//! Stability of a periodic solution by Hill's method.
//!
//! A perturbation `e^{s t} u(t)` (u periodic, in the same Fourier basis) of the periodic
//! solution satisfies the quadratic eigenvalue problem `(s^2 D2 + s D1 + J) u = 0`, J the HB
//! Jacobian and D1, D2 from [`HbSystem::hill_matrices`]. It is solved through its companion
//! linearization `[[0, I], [-D2^-1 J, -D2^-1 D1]]` (size 2 n (2H + 1)). Each true Floquet
//! exponent appears 2H + 1 times, shifted by `i k w`; the 2n with the smallest `|Im s|` are
//! kept, as in the literature (e.g. Peletan et al. 2013, Lazarus & Thomas 2010). The Floquet
//! multipliers are `exp(s T)`, `T = 2 pi / w`; the solution is stable when every kept exponent
//! has `Re s < tol w` (default tol 1e-7: round-off on an undamped system).

use super::aft::HbSystem;
use faer::linalg::solvers::Solve;
use faer::Mat;
use whirl_core::{Error, Result};

/// Stability of one periodic solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    pub stable: bool,
    /// The largest |Floquet multiplier| `exp(max Re s * T)`.
    pub leading_multiplier: f64,
    /// The 2n kept Floquet exponents `(Re s, Im s)` (1/s, rad/s), by decreasing real part.
    pub exponents: Vec<(f64, f64)>,
}

/// Hill's method at the solution `x` of `sys`; `tolerance` on `Re s / w`.
pub fn hill(sys: &mut HbSystem, x: &[f64], tolerance: f64) -> Result<Stability> {
    let nd = sys.size();
    let n = sys.ndof();
    let w = sys.omega();
    let mut j = Mat::<f64>::zeros(nd, nd);
    let mut r = vec![0.0; nd];
    sys.residual_jacobian(x, &mut r, j.as_mut());
    let (mut d1, mut d2) = (Mat::<f64>::zeros(nd, nd), Mat::<f64>::zeros(nd, nd));
    sys.hill_matrices(x, d1.as_mut(), d2.as_mut());
    let lu = d2.partial_piv_lu();
    let a = lu.solve(&j);
    let b = lu.solve(&d1);
    if a.norm_max().is_nan() || b.norm_max().is_nan() || !a.norm_max().is_finite() {
        return Err(Error::numerical(
            "hill stability",
            "the mass matrix is singular",
        ));
    }
    let mut c = Mat::<f64>::zeros(2 * nd, 2 * nd);
    for i in 0..nd {
        c[(i, nd + i)] = 1.0;
        for k in 0..nd {
            c[(nd + i, k)] = -a[(i, k)];
            c[(nd + i, nd + k)] = -b[(i, k)];
        }
    }
    let ev = c.eigenvalues().map_err(|e| {
        Error::numerical(
            "hill stability",
            format!("the eigenvalue solver did not converge: {e:?}"),
        )
    })?;
    let mut s: Vec<(f64, f64)> = ev.iter().map(|z| (z.re, z.im)).collect();
    s.sort_by(|p, q| p.1.abs().total_cmp(&q.1.abs()));
    s.truncate(2 * n);
    s.sort_by(|p, q| q.0.total_cmp(&p.0));
    let max_re = s.first().map_or(f64::NEG_INFINITY, |p| p.0);
    let period = 2.0 * std::f64::consts::PI / w;
    Ok(Stability {
        stable: max_re < tolerance * w,
        leading_multiplier: (max_re * period).exp(),
        exponents: s,
    })
}
