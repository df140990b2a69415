//! Rapier cross-check, paper Fig. 14: cubic bearings (K1 = 1e8 N/m, K3 = 1e16 N/m^3 on every
//! axis), zeta = 0.005, unbalance at 1000 rpm (`examples/crosscheck_fig14_cubic.toml`).
//!
//! The analytical steady state does not apply to a nonlinear model, so the ODE reference is a
//! time integration plugged in as a `ClosureReference`. `whirl_solvers::Dopri5` is not merged
//! yet: until it is, this test integrates the model with a test-local classical RK4 at a fixed
//! step of at most 5e-6 s (error ~ (w h)^4, below 1e-9 here), sampled at rapier's times. Both start
//! from the same state, the linear rotor's steady state (k3 = 0), so the window holds the
//! nonlinear transient from identical initial states. Replace `rk4_history` by Dopri5 (tight
//! tolerances, dense output) when it lands.

#![allow(clippy::needless_range_loop)]

use whirl_core::faer::Mat;
use whirl_core::{Model, Result};
use whirl_validation::paper;
use whirl_validation::rapier::{
    ClosureReference, CrosscheckCase, Reference, State, SteadyStateReference,
};

const CONFIG: &str = include_str!("../../examples/crosscheck_fig14_cubic.toml");
const PATH: &str = "examples/crosscheck_fig14_cubic.toml";
const N: usize = 5;

/// q'' from `M q'' + (C + G) q' + K q + f_nl = F` at `t`.
fn acceleration(model: &dyn Model, t: f64, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
    let (mut m, mut c, mut g, mut k) = (
        Mat::<f64>::zeros(N, N),
        Mat::<f64>::zeros(N, N),
        Mat::<f64>::zeros(N, N),
        Mat::<f64>::zeros(N, N),
    );
    model.mass(t, m.as_mut());
    model.damping(t, c.as_mut());
    model.gyroscopic(t, g.as_mut());
    model.stiffness(t, k.as_mut());
    let (mut f, mut fnl) = ([0.0; N], [0.0; N]);
    model.forcing(t, &mut f);
    model.nonlinear_force(t, q, qd, &mut fnl);
    let mut a = [[0.0; N + 1]; N];
    for i in 0..N {
        let mut r = f[i] - fnl[i];
        for j in 0..N {
            r -= (c[(i, j)] + g[(i, j)]) * qd[j] + k[(i, j)] * q[j];
            a[i][j] = m[(i, j)];
        }
        a[i][N] = r;
    }
    // Gaussian elimination with partial pivoting on the 5x5 mass matrix.
    for col in 0..N {
        let p = (col..N)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, p);
        for row in col + 1..N {
            let factor = a[row][col] / a[col][col];
            for j in col..=N {
                a[row][j] -= factor * a[col][j];
            }
        }
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let s: f64 = (i + 1..N).map(|j| a[i][j] * x[j]).sum();
        x[i] = (a[i][N] - s) / a[i][i];
    }
    x
}

/// Classical RK4 from `initial` at t = 0, q at the uniformly spaced `times`.
fn rk4_history(
    model: &dyn Model,
    initial: &State,
    times: &[f64],
    out: &mut Vec<[f64; N]>,
) -> Result<()> {
    out.clear();
    out.push(initial.q);
    if times.len() < 2 {
        return Ok(());
    }
    let spacing = times[1] - times[0];
    let sub = (spacing / 5e-6).ceil() as usize;
    let h = spacing / sub as f64;
    let (mut q, mut v) = (initial.q, initial.qd);
    let add = |a: &[f64; N], b: &[f64; N], s: f64| {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = a[i] + s * b[i];
        }
        r
    };
    for k in 1..times.len() {
        for j in 0..sub {
            let t = ((k - 1) * sub + j) as f64 * h;
            let a1 = acceleration(model, t, &q, &v);
            let (q2, v2) = (add(&q, &v, h / 2.0), add(&v, &a1, h / 2.0));
            let a2 = acceleration(model, t + h / 2.0, &q2, &v2);
            let (q3, v3) = (add(&q, &v2, h / 2.0), add(&v, &a2, h / 2.0));
            let a3 = acceleration(model, t + h / 2.0, &q3, &v3);
            let (q4, v4) = (add(&q, &v3, h), add(&v, &a3, h));
            let a4 = acceleration(model, t + h, &q4, &v4);
            for i in 0..N {
                q[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
        if q.iter().any(|x| !x.is_finite()) {
            return Err(whirl_core::Error::Solver {
                solver: "rk4 (test-local)".into(),
                t: times[k],
                message: "non-finite state".into(),
            });
        }
        out.push(q);
    }
    Ok(())
}

#[test]
fn rapier_converges_to_the_cubic_bearing_response() {
    let case = CrosscheckCase::from_toml(CONFIG, PATH).unwrap();
    let (_, model) = case.build().unwrap();
    assert!(!model.is_linear());
    // The steady-state reference refuses the nonlinear model, naming why.
    let e = case.run().unwrap_err().to_string();
    assert!(e.contains("nonlinear bearings"), "{e}");

    let linear = paper::table1_rotor(1000.0, 0.005, &[]).unwrap();
    let initial = SteadyStateReference::new(linear.as_ref())
        .unwrap()
        .initial_state()
        .unwrap();
    let reference = ClosureReference {
        description:
            "test-local RK4, h <= 5e-6 s (stand-in for Dopri5), from the linear steady state".into(),
        initial,
        f: |init: &State, times: &[f64], out: &mut Vec<[f64; N]>| {
            rk4_history(model.as_ref(), init, times, out)
        },
    };
    let report = case.run_with(&reference).unwrap();
    println!("{}", report.table());
    let s = &report.summary;
    assert!(s.max_relative_error < 5e-3, "{s:?}");
    assert!((s.observed_order - 1.0).abs() < 0.2, "{s:?}");
    // The 3 fs tone of the cubic law is among the compared quantities.
    assert!(report
        .rows_at(0.0)
        .any(|r| r.quantity == "disk.x tone 50.000 Hz amplitude"));
}
