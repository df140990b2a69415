//! Test-only helpers for the harmonic-balance tests: a fixed-step classical RK4 integrator of
//! `M q'' + (C + G)(t) q' + K(t) q + f_nl = F(t)` (M assumed constant, as for the rigid rotor),
//! and the comparison of its last period with an HB solution.
//!
// TODO: replace with whirl_solvers::Dopri5 once merged (issue 3); the time-domain cross-checks
// of issue 4 name DOPRI5.
#![allow(dead_code)]

use whirl_core::faer::linalg::solvers::Solve;
use whirl_core::faer::Mat;
use whirl_core::Model;
use whirl_solvers::harmonic_balance::HbPoint;

/// Classical RK4 on the first-order form, fixed step `dt`, `steps` steps from `(t0, q, qd)`
/// (updated in place); `observe(t, q)` after every step.
pub fn rk4(
    model: &dyn Model,
    t0: f64,
    dt: f64,
    steps: usize,
    q: &mut [f64],
    qd: &mut [f64],
    mut observe: impl FnMut(f64, &[f64]),
) {
    let n = model.ndof();
    let mut m = Mat::<f64>::zeros(n, n);
    model.mass(0.0, m.as_mut());
    let minv = m.partial_piv_lu().solve(Mat::<f64>::identity(n, n));
    let (mut c, mut g, mut k) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    let tv = !model.is_time_invariant();
    model.damping(0.0, c.as_mut());
    model.gyroscopic(0.0, g.as_mut());
    model.stiffness(0.0, k.as_mut());
    let (mut f, mut fnl, mut rhs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut accel = |t: f64, q: &[f64], qd: &[f64], out: &mut [f64]| {
        if tv {
            model.damping(t, c.as_mut());
            model.gyroscopic(t, g.as_mut());
            model.stiffness(t, k.as_mut());
        }
        model.forcing(t, &mut f);
        model.nonlinear_force(t, q, qd, &mut fnl);
        for i in 0..n {
            let mut s = f[i] - fnl[i];
            for j in 0..n {
                s -= (c[(i, j)] + g[(i, j)]) * qd[j] + k[(i, j)] * q[j];
            }
            rhs[i] = s;
        }
        for i in 0..n {
            out[i] = (0..n).map(|j| minv[(i, j)] * rhs[j]).sum();
        }
    };
    let mut kq = vec![vec![0.0; n]; 4];
    let mut kv = vec![vec![0.0; n]; 4];
    let (mut qs, mut vs) = (vec![0.0; n], vec![0.0; n]);
    for s in 0..steps {
        let t = t0 + s as f64 * dt;
        for stage in 0..4 {
            let (a, ts) = match stage {
                0 => (0.0, t),
                3 => (1.0, t + dt),
                _ => (0.5, t + 0.5 * dt),
            };
            for i in 0..n {
                let (pq, pv) = if stage == 0 {
                    (0.0, 0.0)
                } else {
                    (kq[stage - 1][i], kv[stage - 1][i])
                };
                qs[i] = q[i] + a * dt * pq;
                vs[i] = qd[i] + a * dt * pv;
            }
            kq[stage].copy_from_slice(&vs);
            let mut acc = vec![0.0; n];
            accel(ts, &qs, &vs, &mut acc);
            kv[stage] = acc;
        }
        for i in 0..n {
            q[i] += dt / 6.0 * (kq[0][i] + 2.0 * kq[1][i] + 2.0 * kq[2][i] + kq[3][i]);
            qd[i] += dt / 6.0 * (kv[0][i] + 2.0 * kv[1][i] + 2.0 * kv[2][i] + kv[3][i]);
        }
        observe(t + dt, q);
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

/// Integrates from `(q, qd)` at t = 0 over `periods` periods of the HB fundamental
/// (`steps_per_period` RK4 steps each) and returns, per DOF, the max |q_rk - q_hb| over the
/// last period and the HB amplitude of that DOF.
pub fn last_period_error(
    model: &dyn Model,
    p: &HbPoint,
    mut q: Vec<f64>,
    mut qd: Vec<f64>,
    periods: usize,
    steps_per_period: usize,
) -> Vec<(f64, f64)> {
    let n = model.ndof();
    let period = 2.0 * std::f64::consts::PI / p.fundamental;
    let dt = period / steps_per_period as f64;
    let total = periods * steps_per_period;
    let mut err = vec![0.0f64; n];
    let mut step = 0usize;
    let mut qh = vec![0.0; n];
    rk4(model, 0.0, dt, total, &mut q, &mut qd, |t, qr| {
        step += 1;
        if step > total - steps_per_period {
            p.response(t, &mut qh);
            for i in 0..n {
                err[i] = err[i].max((qr[i] - qh[i]).abs());
            }
        }
    });
    err.into_iter()
        .zip(p.dof_amplitude.iter().copied())
        .collect()
}
