//! Steady-state response to harmonic loads (spec section 4, paper Eq. 46-47).
//!
//! For `F(t) = F_c cos(w t) + F_s sin(w t)` the steady state `q = q_c cos(w t) + q_s sin(w t)` solves
//!
//! ```text
//! [[K - w^2 M,  w (C + G)], [-w (C + G), K - w^2 M]] [q_c; q_s] = [F_c; F_s]
//! ```
//!
//! one real 2n x 2n solve per excitation frequency; loads at different frequencies superpose.

use crate::solver::lu::{lu_factor_in_place, lu_solve_in_place};
use crate::{Error, HarmonicLoad, Model, Result};
use faer::Mat;
use serde::Serialize;

/// The constant matrices of a linear time-invariant model, captured once.
#[derive(Clone, Debug)]
pub struct LinearMatrices {
    pub m: Mat<f64>,
    /// C + G.
    pub d: Mat<f64>,
    pub k: Mat<f64>,
}

impl LinearMatrices {
    /// M, C + G and K of `model` (at t = 0: the model is assumed time-invariant).
    pub fn of(model: &dyn Model) -> Self {
        let n = model.ndof();
        let (mut m, mut c, mut g, mut k) = (
            Mat::zeros(n, n),
            Mat::zeros(n, n),
            Mat::zeros(n, n),
            Mat::zeros(n, n),
        );
        model.mass(0.0, m.as_mut());
        model.damping(0.0, c.as_mut());
        model.gyroscopic(0.0, g.as_mut());
        model.stiffness(0.0, k.as_mut());
        LinearMatrices { m, d: &c + &g, k }
    }

    /// Solves Eq. 46-47 at `omega` (rad/s) for the cos/sin load amplitudes `fc`, `fs`; returns
    /// `(q_c, q_s)`. An error if the system is singular (an undamped resonance).
    pub fn solve(&self, omega: f64, fc: &[f64], fs: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        let mut work = HarmonicWork::new(self.m.nrows());
        let (qc, qs) = self.solve_into(omega, fc, fs, &mut work)?;
        Ok((qc.to_vec(), qs.to_vec()))
    }

    /// [`LinearMatrices::solve`] in `work` (no allocation): `(q_c, q_s)` borrow its solution.
    pub fn solve_into<'w>(
        &self,
        omega: f64,
        fc: &[f64],
        fs: &[f64],
        work: &'w mut HarmonicWork,
    ) -> Result<(&'w [f64], &'w [f64])> {
        // A 2n x 2n system per frequency (10 x 10 for the rigid rotor): the small in-place LU
        // of `solver::lu`, not a general library's (whose set-up costs more at this size).
        let n = self.m.nrows();
        let n2 = 2 * n;
        let HarmonicWork { a, x, piv } = work;
        assert!(
            a.len() == n2 * n2,
            "HarmonicWork is for {} DOFs, not {n}",
            x.len() / 2
        );
        for i in 0..n {
            for j in 0..n {
                let dyn_k = self.k[(i, j)] - omega * omega * self.m[(i, j)];
                let wd = omega * self.d[(i, j)];
                a[i * n2 + j] = dyn_k;
                a[(n + i) * n2 + n + j] = dyn_k;
                a[i * n2 + n + j] = wd;
                a[(n + i) * n2 + j] = -wd;
            }
            x[i] = fc[i];
            x[n + i] = fs[i];
        }
        if !a.iter().chain(x.iter()).all(|v| v.is_finite()) {
            return Err(Error::numerical(
                "harmonic response",
                format!(
                    "the dynamic stiffness or the load overflows at {:e} Hz (w^2 M, w (C + G) or the load is not finite: the frequency or the speed is too large)",
                    omega / (2.0 * std::f64::consts::PI)
                ),
            ));
        }
        if lu_factor_in_place(a, n2, piv).is_ok() {
            lu_solve_in_place(a, n2, piv, x);
        } else {
            x.fill(f64::NAN);
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical(
                "harmonic response",
                format!(
                    "the dynamic stiffness is singular at {} Hz (an undamped resonance)",
                    hz_text(omega / (2.0 * std::f64::consts::PI))
                ),
            ));
        }
        Ok(x.split_at(n))
    }
}

/// A frequency for a message: 6 decimals in the usual range, otherwise in exponent form.
fn hz_text(f: f64) -> String {
    if (1e-3..1e9).contains(&f.abs()) {
        format!("{f:.6}")
    } else {
        format!("{f:e}")
    }
}

/// The buffers of [`LinearMatrices::solve_into`] for n DOFs: the 2n x 2n system, its pivots
/// and the solution `[q_c; q_s]`; set up once per sweep job.
#[derive(Clone, Debug)]
pub struct HarmonicWork {
    a: Vec<f64>,
    x: Vec<f64>,
    piv: Vec<usize>,
}

impl HarmonicWork {
    pub fn new(n: usize) -> Self {
        HarmonicWork {
            a: vec![0.0; 4 * n * n],
            x: vec![0.0; 2 * n],
            piv: vec![0; 2 * n],
        }
    }
}

/// The steady-state response to one harmonic load.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HarmonicSolution {
    pub source: String,
    pub harmonic: u32,
    /// rad/s.
    pub omega: f64,
    pub qc: Vec<f64>,
    pub qs: Vec<f64>,
}

/// The superposed steady state of a linear model under all its harmonic loads.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SteadyState {
    pub solutions: Vec<HarmonicSolution>,
    /// The eigenvalues with positive real part at the model's speed
    /// ([`super::campbell::instabilities`]): when not empty the system is unstable and this
    /// steady state is a particular solution only, not what the system does.
    pub unstable: Vec<super::campbell::Instability>,
    /// What was dropped from the model (time-varying terms).
    pub notes: Vec<String>,
}

impl SteadyState {
    /// q(t), the superposition of every solution, into `q`.
    pub fn response(&self, t: f64, q: &mut [f64]) {
        q.fill(0.0);
        for s in &self.solutions {
            let (sn, cs) = (s.omega * t).sin_cos();
            for (i, qi) in q.iter_mut().enumerate() {
                *qi += s.qc[i] * cs + s.qs[i] * sn;
            }
        }
    }
}

/// The steady state of `model` under its harmonic loads (unbalance, base excitations, gravity).
/// A nonlinear model is refused; time-varying matrix terms are dropped and noted.
pub fn steady_state(model: &dyn Model) -> Result<SteadyState> {
    let (lin, note) = super::linear_part(model, "harmonic_response")?;
    let mats = LinearMatrices::of(lin.as_ref());
    let loads = model.harmonic_loads()?;
    let solutions = loads
        .iter()
        .map(|l: &HarmonicLoad| {
            let (qc, qs) = mats.solve(l.omega, &l.fc, &l.fs)?;
            Ok(HarmonicSolution {
                source: l.source.clone(),
                harmonic: l.harmonic,
                omega: l.omega,
                qc,
                qs,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut notes: Vec<String> = note.into_iter().collect();
    let unstable = stability(lin.as_ref(), &mut notes);
    Ok(SteadyState {
        solutions,
        unstable,
        notes,
    })
}

/// The instabilities of `lin` at its speed; an eigen-solve that fails (a speed so large the
/// matrices overflow) is noted, not an error: the response itself may still be computable.
pub(crate) fn stability(
    lin: &dyn Model,
    notes: &mut Vec<String>,
) -> Vec<super::campbell::Instability> {
    match super::campbell::instabilities(lin, &Default::default()) {
        Ok(u) => u,
        Err(e) => {
            notes.push(format!(
                "stability not checked at {:e} rad/s ({e})",
                lin.speed()
            ));
            Vec::new()
        }
    }
}

/// The largest radius `max_t sqrt(x^2 + y^2)` of the ellipse `x = xc cos + xs sin`,
/// `y = yc cos + ys sin` over one cycle (closed form: the larger eigenvalue of its Gram matrix).
pub fn ellipse_max_radius(xc: f64, xs: f64, yc: f64, ys: f64) -> f64 {
    let a = xc * xc + yc * yc;
    let b = xs * xs + ys * ys;
    let c = xc * xs + yc * ys;
    ((a + b) / 2.0 + (((a - b) / 2.0).powi(2) + c * c).sqrt()).sqrt()
}

/// Dot product of a row and a vector.
pub fn dot(row: &[f64], v: &[f64]) -> f64 {
    row.iter().zip(v).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_radius_by_sampling() {
        let (xc, xs, yc, ys) = (1.0, 0.3, -0.4, 2.0);
        let sampled = (0..100_000)
            .map(|k| {
                let p = k as f64 * 2.0 * std::f64::consts::PI / 100_000.0;
                let (x, y) = (xc * p.cos() + xs * p.sin(), yc * p.cos() + ys * p.sin());
                (x * x + y * y).sqrt()
            })
            .fold(0.0, f64::max);
        let exact = ellipse_max_radius(xc, xs, yc, ys);
        assert!(
            exact >= sampled && exact - sampled < 1e-8,
            "{exact} {sampled}"
        );
        assert!((ellipse_max_radius(1.0, 0.0, 0.0, 1.0) - 1.0).abs() < 1e-15);
    }

    /// One DOF: the solve equals the closed form x = F / (k - w^2 m + i w c).
    #[test]
    fn single_dof_closed_form() {
        let (m, c, k, w) = (2.0, 0.3, 50.0, 4.0);
        let mats = LinearMatrices {
            m: Mat::from_fn(1, 1, |_, _| m),
            d: Mat::from_fn(1, 1, |_, _| c),
            k: Mat::from_fn(1, 1, |_, _| k),
        };
        let (qc, qs) = mats.solve(w, &[1.0], &[0.0]).unwrap();
        let (re, im) = (k - w * w * m, w * c);
        let den = re * re + im * im;
        // F cos(wt) = Re(e^{iwt}) -> X = 1/(re + i im): qc = Re X, qs = -Im X.
        assert!((qc[0] - re / den).abs() < 1e-15);
        assert!((qs[0] - im / den).abs() < 1e-15);
    }
}
