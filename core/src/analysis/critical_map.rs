//! Synchronous critical speeds of an undamped rotor, and the undamped critical speed map
//! (critical speeds against a bearing stiffness).
//!
//! A rotor `M q'' + Omega G1 q' + K q = 0` (undamped; M and K independent of the speed, the
//! gyroscopic matrix proportional to it, `G = Omega G1`) whirls synchronously,
//! `q = Re(u e^{i Omega t})`, when
//!
//! ```text
//! K u = Omega^2 (M - i G1) u
//! ```
//!
//! a Hermitian pencil (G1 is skew-symmetric, so `i G1` is Hermitian) with K positive definite:
//! with `K = L L^T`, the eigenvalues `mu` of `L^-1 (M - i G1) L^-T` are real and each `mu > 0`
//! is a synchronous critical speed `Omega = 1 / sqrt(mu)`; a mode with `mu <= 0` (negative
//! effective inertia, a forward tilting mode with polar above diametral inertia) has none.
//! The whirl direction of `u` is classified as the Campbell diagram's
//! ([`super::campbell`]). These are exactly the undamped Campbell diagram's crossings of the
//! 1x line, found without a speed sweep.

use super::campbell::Whirl;
use crate::{Error, Model, Result};
use faer::{c64, Mat, Side};

/// A synchronous critical speed ([`synchronous_critical_speeds`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SynchronousCritical {
    /// rad/s (> 0).
    pub speed: f64,
    pub whirl: Whirl,
    /// Forward share of the planar motion, -1 .. +1.
    pub whirl_ratio: f64,
}

/// The synchronous critical speeds of `model` (its time-invariant part, undamped, nonlinear
/// forces dropped), ascending: see the module doc. M and K are taken at the model's speed,
/// `G1` as the gyroscopic matrix at 1 rad/s. An error when K is not positive definite (the
/// rotor is not restrained).
pub fn synchronous_critical_speeds(model: &dyn Model) -> Result<Vec<SynchronousCritical>> {
    let base = model.time_invariant_part();
    let n = base.ndof();
    let (mut m, mut k, mut g1) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    base.mass(0.0, m.as_mut());
    base.stiffness(0.0, k.as_mut());
    base.at_speed(1.0).gyroscopic(0.0, g1.as_mut());
    let llt = k.llt(Side::Lower).map_err(|_| {
        Error::numerical(
            "critical speeds",
            "the stiffness matrix is not positive definite (the rotor is not restrained)",
        )
    })?;
    // L^-1 (M - i G1) L^-T, through X = L^-1 (M - i G1) and (L^-1 X^H)^H.
    let l = Mat::<c64>::from_fn(n, n, |i, j| c64::new(llt.L()[(i, j)], 0.0));
    let mut x = Mat::<c64>::from_fn(n, n, |i, j| c64::new(m[(i, j)], -g1[(i, j)]));
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut s = x.adjoint().to_owned();
    l.solve_lower_triangular_in_place(s.as_mut());
    let s = Mat::<c64>::from_fn(n, n, |i, j| (s[(i, j)] + s[(j, i)].conj()) * 0.5);
    let evd = s
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::numerical("critical speeds", "the eigen-solver did not converge"))?;
    let pairs = base.rotor().map(|r| r.whirl_pairs()).unwrap_or_default();
    let scale = (0..n).map(|i| evd.S()[i].re.abs()).fold(0.0, f64::max);
    let mut out = Vec::new();
    for j in 0..n {
        let mu = evd.S()[j].re;
        if !(mu > 1e-12 * scale) {
            continue;
        }
        // u = L^-T w.
        let mut u = Mat::<c64>::from_fn(n, 1, |i, _| evd.U()[(i, j)]);
        l.adjoint().solve_upper_triangular_in_place(u.as_mut());
        let (mut fwd, mut bwd) = (0.0, 0.0);
        for p in &pairs {
            let (a, b) = (u[(p.u, 0)], u[(p.v, 0)] * p.v_sign);
            let i = c64::new(0.0, 1.0);
            fwd += (a + i * b).norm_sqr();
            bwd += (a - i * b).norm_sqr();
        }
        let ratio = if fwd + bwd > 0.0 {
            (fwd - bwd) / (fwd + bwd)
        } else {
            0.0
        };
        let total: f64 = (0..n).map(|i| u[(i, 0)].norm_sqr()).sum();
        let planar = (fwd + bwd) / 2.0 > 1e-12 * total;
        let whirl = if !planar {
            Whirl::None
        } else if ratio > 1e-3 {
            Whirl::Forward
        } else if ratio < -1e-3 {
            Whirl::Backward
        } else {
            Whirl::None
        };
        out.push((
            SynchronousCritical {
                speed: 1.0 / mu.sqrt(),
                whirl,
                whirl_ratio: ratio,
            },
            planar,
        ));
    }
    out.sort_by(|a, b| a.0.speed.total_cmp(&b.0.speed));
    // A degenerate pair (equal speeds, as an axisymmetric rotor's translation on isotropic
    // bearings) spans both circular senses, whatever basis the solver picked: one forward and
    // one backward critical speed.
    for i in 1..out.len() {
        let (a, b) = (out[i - 1].0.speed, out[i].0.speed);
        if (b - a).abs() <= 1e-9 * b && out[i - 1].1 && out[i].1 {
            out[i - 1].0.whirl = Whirl::Forward;
            out[i - 1].0.whirl_ratio = 1.0;
            out[i].0.whirl = Whirl::Backward;
            out[i].0.whirl_ratio = -1.0;
        }
    }
    Ok(out.into_iter().map(|(c, _)| c).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::campbell::{campbell, CampbellParams};
    use crate::analysis::chain_rotor::ChainRotor;

    /// Each synchronous critical speed of an undamped chain rotor lies on the 1x line of its
    /// undamped Campbell diagram: a mode there has frequency Omega / 2 pi (to 1e-9) and the
    /// same whirl.
    #[test]
    fn on_the_campbell_diagrams_1x_line() {
        let r = ChainRotor::new(3, 0.0);
        let crit = synchronous_critical_speeds(&r).unwrap();
        assert!(crit.len() >= 4, "{crit:?}");
        let params = CampbellParams {
            damped: false,
            ..Default::default()
        };
        for c in &crit {
            let modes = &campbell(&r, &[c.speed], &params).unwrap().modes[0];
            let f = c.speed / (2.0 * std::f64::consts::PI);
            let m = modes
                .iter()
                .min_by(|a, b| {
                    (a.frequency_hz - f)
                        .abs()
                        .total_cmp(&(b.frequency_hz - f).abs())
                })
                .unwrap();
            assert!((m.frequency_hz - f).abs() < 1e-9 * f, "{c:?}: {m:?}");
            assert_eq!(m.whirl, c.whirl, "{c:?}: {m:?}");
        }
    }
}
