//! A recorded time history (a sampled acceleration, velocity or displacement) as one
//! piecewise polynomial that gives displacement, velocity and acceleration consistently.
//!
//! The samples `(t_i, y_i)` are interpolated by the natural cubic spline (second derivative zero
//! at both ends; de Boor, *A Practical Guide to Splines*, 2001, ch. IV; the same spline as scipy's
//! `CubicSpline(t, y, bc_type="natural")`) of the recorded quantity, and the other two quantities
//! are its exact piecewise integrals or derivatives:
//!
//! - `acceleration`: `a` is the spline (C2); `v` and `u` are its integrals from rest at the first
//!   sample, piece by piece in closed form (quartic and quintic pieces, C3 and C4);
//! - `velocity`: `v` is the spline, `a = v'` (piecewise quadratic, C1), `u` its integral from 0;
//! - `displacement`: `u` is the spline, `v = u'`, `a = u''` (piecewise linear, C0).
//!
//! Each interval `[t_i, t_{i+1}]` stores the quintic `u(t_i + s) = sum_k c_k s^k`, so
//! [`TimeHistory::eval`] is one interval lookup (O(1) for uniform sampling, a binary search
//! otherwise) and a Horner evaluation, with no allocation.
//!
//! **Baseline correction** (strong-motion practice: Boore & Bommer, "Processing of strong-motion
//! accelerograms: needs, options and consequences", Soil Dyn. Earthq. Eng. 25, 2005, section 4):
//! a recorded accelerogram integrates to a drifting velocity and displacement. A low-order
//! polynomial `P(t)` is subtracted from the displacement (its derivatives from velocity and
//! acceleration), keeping the three consistent:
//!
//! - [`Baseline::Rest`]: `P` is the cubic Hermite polynomial matching `u` and `v` at the first and
//!   last samples, so the corrected motion starts and ends at rest (`u = v = 0` at both ends;
//!   the acceleration changes by the straight line `P''`);
//! - [`Baseline::QuadraticVelocity`]: the least-squares quadratic fit of the velocity at the
//!   samples (Boore & Bommer's quadratic fit to velocity) is subtracted from `v` (its integral from
//!   `0` from `u`, its derivative from `a`).
//!
//! Outside the record, before the first sample and after the last, the motion is zero.

use serde::{Deserialize, Serialize};

/// Which quantity the samples are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Acceleration,
    Velocity,
    Displacement,
}

impl Quantity {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Acceleration => "acceleration",
            Quantity::Velocity => "velocity",
            Quantity::Displacement => "displacement",
        }
    }
}

/// The baseline correction of a record (see the module doc).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    /// None: the record as interpolated.
    #[default]
    None,
    /// Subtract the cubic that brings `u` and `v` to zero at both ends of the record.
    Rest,
    /// Subtract the least-squares quadratic fit of the velocity.
    QuadraticVelocity,
}

impl Baseline {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            Baseline::None => "none",
            Baseline::Rest => "rest",
            Baseline::QuadraticVelocity => "quadratic_velocity",
        }
    }
}

/// Relative spread of the sample intervals below which the sampling counts as uniform.
const UNIFORM_TOL: f64 = 1e-9;

/// A sampled record as one piecewise quintic displacement (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct TimeHistory {
    /// The sample times, strictly increasing, at least two.
    times: Vec<f64>,
    /// Per interval `i`, `u(t_i + s) = sum_k coef[i][k] s^k`.
    coef: Vec<[f64; 6]>,
    /// The sample interval when the sampling is uniform.
    uniform: Option<f64>,
}

/// `sum_k c_k s^k` and its first two derivatives.
#[inline]
fn horner(c: &[f64; 6], s: f64) -> (f64, f64, f64) {
    let u = ((((c[5] * s + c[4]) * s + c[3]) * s + c[2]) * s + c[1]) * s + c[0];
    let v = (((5.0 * c[5] * s + 4.0 * c[4]) * s + 3.0 * c[3]) * s + 2.0 * c[2]) * s + c[1];
    let a = ((20.0 * c[5] * s + 12.0 * c[4]) * s + 6.0 * c[3]) * s + 2.0 * c[2];
    (u, v, a)
}

/// The natural cubic spline of `(t, y)` (n >= 2): per interval `[y_i, b_i, c_i, d_i]` with
/// `y(t_i + s) = y_i + b_i s + c_i s^2 + d_i s^3` (de Boor ch. IV; the tridiagonal system for
/// the second derivatives `m_i`, `m_0 = m_{n-1} = 0`, solved by the Thomas algorithm).
fn natural_spline(t: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut m = vec![0.0; n];
    if n > 2 {
        // Rows i = 1..n-1: h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = r_i.
        let k = n - 2;
        let mut diag = vec![0.0; k];
        let mut rhs = vec![0.0; k];
        for j in 0..k {
            let i = j + 1;
            diag[j] = 2.0 * (h[i - 1] + h[i]);
            rhs[j] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
        }
        for j in 1..k {
            let w = h[j] / diag[j - 1];
            diag[j] -= w * h[j];
            rhs[j] -= w * rhs[j - 1];
        }
        m[k] = rhs[k - 1] / diag[k - 1];
        for j in (0..k - 1).rev() {
            m[j + 1] = (rhs[j] - h[j + 1] * m[j + 2]) / diag[j];
        }
    }
    (0..n - 1)
        .map(|i| {
            let hi = h[i];
            [
                y[i],
                (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0,
                m[i] / 2.0,
                (m[i + 1] - m[i]) / (6.0 * hi),
            ]
        })
        .collect()
}

impl TimeHistory {
    /// The record of `values` (SI: m/s^2, m/s or m, or rad/s^2, rad/s, rad) sampled at the
    /// strictly increasing times `t` (s), interpolated and baseline-corrected as the module doc
    /// says. Errors (a plain message; the caller names the field and file): fewer than two
    /// samples, lengths differing, a time or value not finite, times not strictly increasing
    /// (naming the 0-based sample).
    pub fn from_samples(
        t: &[f64],
        values: &[f64],
        quantity: Quantity,
        baseline: Baseline,
    ) -> std::result::Result<TimeHistory, String> {
        if t.len() != values.len() {
            return Err(format!("{} times but {} values", t.len(), values.len()));
        }
        if t.len() < 2 {
            return Err(format!(
                "a record needs at least two samples, got {}",
                t.len()
            ));
        }
        for (i, (ti, yi)) in t.iter().zip(values).enumerate() {
            if !ti.is_finite() {
                return Err(format!("sample {i}: the time is not finite ({ti})"));
            }
            if !yi.is_finite() {
                return Err(format!("sample {i}: the value is not finite ({yi})"));
            }
            if i > 0 && *ti <= t[i - 1] {
                return Err(format!(
                    "sample {i}: the times must increase strictly, got {ti} s after {} s",
                    t[i - 1]
                ));
            }
        }
        let spline = natural_spline(t, values);
        let mut coef = Vec::with_capacity(spline.len());
        // Running displacement and velocity at the start of each interval (from rest).
        let (mut u0, mut v0) = (0.0, 0.0);
        for (i, p) in spline.iter().enumerate() {
            let c = match quantity {
                Quantity::Acceleration => {
                    [u0, v0, p[0] / 2.0, p[1] / 6.0, p[2] / 12.0, p[3] / 20.0]
                }
                Quantity::Velocity => [u0, p[0], p[1] / 2.0, p[2] / 3.0, p[3] / 4.0, 0.0],
                Quantity::Displacement => [p[0], p[1], p[2], p[3], 0.0, 0.0],
            };
            let (u, v, _) = horner(&c, t[i + 1] - t[i]);
            (u0, v0) = (u, v);
            coef.push(c);
        }
        let h0 = t[1] - t[0];
        let uniform = t
            .windows(2)
            .all(|w| ((w[1] - w[0]) - h0).abs() <= UNIFORM_TOL * h0)
            .then_some(h0);
        let mut th = TimeHistory {
            times: t.to_vec(),
            coef,
            uniform,
        };
        th.correct(baseline);
        Ok(th)
    }

    /// Subtracts the baseline polynomial of `baseline` (module doc).
    fn correct(&mut self, baseline: Baseline) {
        let (t0, t1) = (self.start(), self.end());
        let span = t1 - t0;
        // P(tau) = sum_k p_k tau^k, tau = t - t0, degree <= 3.
        let p: [f64; 4] = match baseline {
            Baseline::None => return,
            Baseline::Rest => {
                let (ua, va, _) = horner(&self.coef[0], 0.0);
                let (ub, vb, _) = self.eval_inside(t1);
                // Cubic Hermite: P(0) = ua, P'(0) = va, P(T) = ub, P'(T) = vb.
                let (du, t2) = (ub - ua - va * span, span * span);
                let c2 = (3.0 * du - (vb - va) * span) / t2;
                let c3 = ((vb - va) * span - 2.0 * du) / (t2 * span);
                [ua, va, c2, c3]
            }
            Baseline::QuadraticVelocity => {
                // Least squares v(tau_i) ~ b0 + b1 tau + b2 tau^2 on scaled x = tau / T.
                let mut ata = [[0.0; 3]; 3];
                let mut atb = [0.0; 3];
                for &ti in &self.times {
                    let v = self.eval_inside(ti).1;
                    let x = (ti - t0) / span;
                    let phi = [1.0, x, x * x];
                    for r in 0..3 {
                        atb[r] += phi[r] * v;
                        for c in 0..3 {
                            ata[r][c] += phi[r] * phi[c];
                        }
                    }
                }
                let b = solve3(ata, atb);
                // P' = b0 + b1 tau / T + b2 tau^2 / T^2, P(0) = 0.
                [0.0, b[0], b[1] / (2.0 * span), b[2] / (3.0 * span * span)]
            }
        };
        for (i, c) in self.coef.iter_mut().enumerate() {
            let d = self.times[i] - t0;
            // Taylor coefficients of P at d: P(d + s) = sum_k P^(k)(d)/k! s^k.
            let q0 = ((p[3] * d + p[2]) * d + p[1]) * d + p[0];
            let q1 = (3.0 * p[3] * d + 2.0 * p[2]) * d + p[1];
            let q2 = 3.0 * p[3] * d + p[2];
            let q3 = p[3];
            c[0] -= q0;
            c[1] -= q1;
            c[2] -= q2;
            c[3] -= q3;
        }
    }

    /// The first sample time (s).
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// The last sample time (s): the record ends there.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The sample times (s), where the pieces join: the breakpoints a time integration
    /// should not step across.
    pub fn knots(&self) -> &[f64] {
        &self.times
    }

    /// The sample interval (s) when the sampling is uniform (within 1e-9 relative).
    pub fn uniform_step(&self) -> Option<f64> {
        self.uniform
    }

    /// The interval `i` holding `t` (`t_i <= t <= t_{i+1}`), `t` inside the record.
    #[inline]
    fn interval(&self, t: f64) -> usize {
        let last = self.coef.len() - 1;
        match self.uniform {
            Some(h) => {
                let guess = ((t - self.times[0]) / h).floor();
                let mut i = if guess > 0.0 {
                    (guess as usize).min(last)
                } else {
                    0
                };
                // Round-off of the division: step to the right interval.
                if i > 0 && t < self.times[i] {
                    i -= 1;
                } else if i < last && t >= self.times[i + 1] {
                    i += 1;
                }
                i
            }
            None => self
                .times
                .partition_point(|&ti| ti <= t)
                .saturating_sub(1)
                .min(last),
        }
    }

    #[inline]
    fn eval_inside(&self, t: f64) -> (f64, f64, f64) {
        let i = self.interval(t);
        horner(&self.coef[i], t - self.times[i])
    }

    /// Displacement, velocity and acceleration `(u, v, a)` at time `t` (s): zero up to the
    /// first sample and after the last, so the record is left-continuous at both ends (its
    /// value at a breakpoint is the limit from the left, as the time integration driver
    /// expects: `whirl_core::Excitation::breakpoints`). Allocates nothing.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        if !(t > self.start() && t <= self.end()) {
            return (0.0, 0.0, 0.0);
        }
        self.eval_inside(t)
    }
}

/// `A x = b` for a symmetric positive definite 3x3 `A` (Gaussian elimination).
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for k in 0..3 {
        for r in k + 1..3 {
            let w = a[r][k] / a[k][k];
            for c in k..3 {
                a[r][c] -= w * a[k][c];
            }
            b[r] -= w * b[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let s: f64 = (k + 1..3).map(|c| a[k][c] * x[c]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|i| i as f64 * dt).collect()
    }

    /// The natural spline reproduces a straight line exactly, and a cubic whose second
    /// derivative vanishes at both ends... only approximately; check the known closed form on
    /// three points instead: y = [0, 1, 0] at t = [0, 1, 2] gives m_1 = -3, so y(0.5) = 0.6875.
    #[test]
    fn natural_spline_closed_forms() {
        let th = TimeHistory::from_samples(
            &[0.0, 1.0, 2.0],
            &[0.0, 1.0, 0.0],
            Quantity::Displacement,
            Baseline::None,
        )
        .unwrap();
        // y = 1.5 s - 0.5 s^3 on [0, 1].
        let (u, v, a) = th.eval(0.5);
        assert!((u - 0.6875).abs() < 1e-15, "{u}");
        assert!((v - (1.5 - 1.5 * 0.25)).abs() < 1e-15, "{v}");
        assert!((a - (-3.0 * 0.5)).abs() < 1e-15, "{a}");
        // A straight line of acceleration a = 2 + 3 t integrates to v = 2t + 1.5t^2,
        // u = t^2 + t^3 / 2 exactly, on a non-uniform grid.
        let t = [0.0, 0.1, 0.35, 0.4, 1.0, 1.7];
        let a: Vec<f64> = t.iter().map(|t| 2.0 + 3.0 * t).collect();
        let th = TimeHistory::from_samples(&t, &a, Quantity::Acceleration, Baseline::None).unwrap();
        assert!(th.uniform_step().is_none());
        for &tt in &[1e-300, 0.05, 0.37, 0.99, 1.3, 1.7] {
            let (u, v, a) = th.eval(tt);
            assert!((a - (2.0 + 3.0 * tt)).abs() < 1e-13, "{tt}: {a}");
            assert!((v - (2.0 * tt + 1.5 * tt * tt)).abs() < 1e-13, "{tt}: {v}");
            assert!(
                (u - (tt * tt + 0.5 * tt.powi(3))).abs() < 1e-13,
                "{tt}: {u}"
            );
        }
        // Zero outside, left-continuous at both ends.
        assert_eq!(th.eval(1.7001), (0.0, 0.0, 0.0));
        assert_eq!(th.eval(-1e-9), (0.0, 0.0, 0.0));
        assert_eq!(th.eval(0.0), (0.0, 0.0, 0.0));
    }

    /// u, v, a are consistent derivatives of one another everywhere inside the record, for
    /// every quantity and baseline, and the pieces join continuously (C1 in a at least for
    /// acceleration records).
    #[test]
    fn quantities_are_consistent_derivatives() {
        let t = grid(201, 0.01);
        let y: Vec<f64> = t
            .iter()
            .map(|t| (7.0 * t).sin() * (-t).exp() + 0.3 * (23.0 * t).cos())
            .collect();
        for q in [
            Quantity::Acceleration,
            Quantity::Velocity,
            Quantity::Displacement,
        ] {
            for b in [Baseline::None, Baseline::Rest, Baseline::QuadraticVelocity] {
                let th = TimeHistory::from_samples(&t, &y, q, b).unwrap();
                assert_eq!(th.uniform_step(), Some(0.01));
                let h = 1e-6;
                // Inside the pieces (a displacement record's acceleration has kinks at the
                // samples, where a central difference of v would not be a).
                for k in 0..199 {
                    let tt = 0.01 * k as f64 + 0.0037 + 0.002 * (k % 3) as f64;
                    let (p, m, c) = (th.eval(tt + h), th.eval(tt - h), th.eval(tt));
                    let v_fd = (p.0 - m.0) / (2.0 * h);
                    let a_fd = (p.1 - m.1) / (2.0 * h);
                    assert!(
                        (v_fd - c.1).abs() < 1e-6,
                        "{q:?} {b:?} t {tt}: v {} vs {v_fd}",
                        c.1
                    );
                    assert!(
                        (a_fd - c.2).abs() < 1e-4,
                        "{q:?} {b:?} t {tt}: a {} vs {a_fd}",
                        c.2
                    );
                }
                // The recorded quantity is interpolated at the samples (no baseline).
                if b == Baseline::None {
                    for (i, &ti) in t.iter().enumerate().skip(1) {
                        let e = th.eval(ti);
                        let got = match q {
                            Quantity::Acceleration => e.2,
                            Quantity::Velocity => e.1,
                            Quantity::Displacement => e.0,
                        };
                        assert!((got - y[i]).abs() < 1e-12, "{q:?} sample {i}");
                    }
                }
            }
        }
    }

    /// `rest` brings u and v to zero at both ends; `quadratic_velocity` leaves a velocity with
    /// no quadratic trend (its least-squares fit is zero).
    #[test]
    fn baselines_do_what_they_say() {
        let t = grid(501, 0.02);
        // A record with an offset: integrates to a parabolic drift.
        let y: Vec<f64> = t.iter().map(|t| 0.05 + (3.0 * t).sin()).collect();
        let raw =
            TimeHistory::from_samples(&t, &y, Quantity::Acceleration, Baseline::None).unwrap();
        assert!(raw.eval(10.0).0.abs() > 1.0, "the raw record drifts");
        let th = TimeHistory::from_samples(&t, &y, Quantity::Acceleration, Baseline::Rest).unwrap();
        for tt in [1e-12, 10.0] {
            let (u, v, _) = th.eval(tt);
            assert!(u.abs() < 1e-12 && v.abs() < 1e-12, "t {tt}: u {u} v {v}");
        }
        let th =
            TimeHistory::from_samples(&t, &y, Quantity::Acceleration, Baseline::QuadraticVelocity)
                .unwrap();
        let mut m = [0.0; 3];
        for &ti in &t {
            let v = th.eval_inside(ti).1;
            let x = ti / 10.0;
            m[0] += v;
            m[1] += v * x;
            m[2] += v * x * x;
        }
        for k in m {
            assert!(k.abs() < 1e-10, "{m:?}");
        }
    }

    #[test]
    fn bad_samples_are_refused_by_index() {
        let e = TimeHistory::from_samples(&[0.0], &[1.0], Quantity::Velocity, Baseline::None)
            .unwrap_err();
        assert!(e.contains("at least two"), "{e}");
        let e = TimeHistory::from_samples(
            &[0.0, 0.1, 0.1],
            &[1.0, 2.0, 3.0],
            Quantity::Velocity,
            Baseline::None,
        )
        .unwrap_err();
        assert!(e.starts_with("sample 2:"), "{e}");
        let e = TimeHistory::from_samples(
            &[0.0, 0.1, 0.2],
            &[1.0, f64::NAN, 3.0],
            Quantity::Velocity,
            Baseline::None,
        )
        .unwrap_err();
        assert!(e.starts_with("sample 1:"), "{e}");
    }
}
