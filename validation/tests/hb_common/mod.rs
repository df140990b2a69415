//! Test-only helpers for the harmonic-balance tests: time-marching with `whirl_solvers`'
//! DOPRI5 (tight tolerances, dense output) and the comparison of its last period with an HB
//! solution.
#![allow(dead_code)]

use whirl_core::solver::{integrate, Observer};
use whirl_core::Model;
use whirl_solvers::harmonic_balance::HbPoint;
use whirl_solvers::Dopri5Params;

/// The reference integrator: DOPRI5 at rtol 1e-11. `atol` 1e-15 is far below the smallest
/// recorded amplitude (~1e-7 m, ~1e-9 rad), so the relative tolerance governs.
pub fn reference_solver() -> Dopri5Params {
    Dopri5Params {
        rtol: 1e-11,
        atol: 1e-15,
        max_steps: 10_000_000,
        ..Default::default()
    }
}

/// q and q' of an HB point at time t.
pub fn hb_state(p: &HbPoint, n: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
    let mut q = vec![0.0; n];
    p.response(t, &mut q);
    let h = 1e-7 / p.fundamental;
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    p.response(t + h, &mut a);
    p.response(t - h, &mut b);
    // Exact velocity from the coefficients would be nicer; a central difference of the
    // trigonometric polynomial at h = 1e-7 / w is accurate to ~1e-13 relative.
    let qd = a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * h)).collect();
    (q, qd)
}

/// Max |q - q_hb| per DOF over uniformly spaced sample times, from the dense output.
struct LastPeriod<'a> {
    p: &'a HbPoint,
    times: Vec<f64>,
    next: usize,
    qh: Vec<f64>,
    err: Vec<f64>,
}

impl Observer for LastPeriod<'_> {
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }
    fn sample(&mut self, t: f64, x: &[f64]) {
        self.next += 1;
        self.p.response(t, &mut self.qh);
        for (i, e) in self.err.iter_mut().enumerate() {
            *e = e.max((x[i] - self.qh[i]).abs());
        }
    }
}

/// Integrates with [`reference_solver`] from `(q, qd)` at t = 0 over `periods` periods of the
/// HB fundamental and returns, per DOF, the max |q_dopri5 - q_hb| over the last period
/// (sampled at `samples_per_period` uniform times by dense output) and the HB amplitude of
/// that DOF.
pub fn last_period_error(
    model: &dyn Model,
    p: &HbPoint,
    q: Vec<f64>,
    qd: Vec<f64>,
    periods: usize,
    samples_per_period: usize,
) -> Vec<(f64, f64)> {
    let n = model.ndof();
    let period = 2.0 * std::f64::consts::PI / p.fundamental;
    let t_end = periods as f64 * period;
    let t_from = (periods - 1) as f64 * period;
    let dt = period / samples_per_period as f64;
    let mut obs = LastPeriod {
        p,
        times: (1..=samples_per_period)
            .map(|k| t_from + k as f64 * dt)
            .collect(),
        next: 0,
        qh: vec![0.0; n],
        err: vec![0.0; n],
    };
    let x0: Vec<f64> = q.into_iter().chain(qd).collect();
    integrate(&reference_solver(), model, 0.0, &x0, t_end, &mut [&mut obs]).unwrap();
    assert_eq!(obs.next, samples_per_period, "every sample taken");
    obs.err
        .into_iter()
        .zip(p.dof_amplitude.iter().copied())
        .collect()
}
