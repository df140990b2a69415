//! Reference problems with closed forms, for the generic solver harness (`solvers/tests/`) and
//! anyone checking an integrator: a small second-order system
//!
//! ```text
//! M q'' + C q' + K q + k3 .* q.^3 = f0 cos(omega t)
//! ```
//!
//! with dense `M`, `C`, `K` (row-major), a diagonal cubic stiffness `k3` and a harmonic load;
//! optionally a parametric stiffness `K + Kp cos(omega_p t)` (a Mathieu equation,
//! [`Oscillator::mathieu`]). [`Oscillator::damped`] is the free damped oscillator with its exact solution
//! ([`Oscillator::exact_damped`]); [`Oscillator::two_dof_undamped`] a coupled conservative
//! system with its energy ([`Oscillator::energy`]).

use faer::MatMut;
use whirl_core::{HarmonicLoad, Model, Result};

/// See the module doc.
#[derive(Clone, Debug)]
pub struct Oscillator {
    pub n: usize,
    pub m: Vec<f64>,
    pub c: Vec<f64>,
    pub k: Vec<f64>,
    pub k3: Vec<f64>,
    pub f0: Vec<f64>,
    pub omega: f64,
    /// The amplitude of the parametric stiffness `Kp` (row-major; zero: time-invariant).
    pub kp: Vec<f64>,
    /// Its frequency (rad/s).
    pub omega_p: f64,
    names: Vec<String>,
}

impl Oscillator {
    /// A general system (matrices row-major, `n x n`).
    pub fn new(n: usize, m: Vec<f64>, c: Vec<f64>, k: Vec<f64>) -> Self {
        Oscillator {
            n,
            m,
            c,
            k,
            k3: vec![0.0; n],
            f0: vec![0.0; n],
            omega: 0.0,
            kp: vec![0.0; n * n],
            omega_p: 0.0,
            names: (0..n).map(|i| format!("q{i}")).collect(),
        }
    }
    /// `m q'' + c q' + k q = 0`, one DOF.
    pub fn damped(m: f64, c: f64, k: f64) -> Self {
        Self::new(1, vec![m], vec![c], vec![k])
    }
    /// The damped Mathieu equation `m q'' + c q' + k0 (1 + eps cos(omega_p t)) q = 0`: no
    /// forcing, `q = 0` is the periodic solution (period `2 pi / omega_p`), unstable in the
    /// tongues near `omega_p = 2 sqrt(k0 / m) / j` (principal parametric resonance j = 1:
    /// Floquet multipliers real and negative, a period doubling).
    pub fn mathieu(m: f64, c: f64, k0: f64, eps: f64, omega_p: f64) -> Self {
        let mut o = Self::damped(m, c, k0);
        o.kp = vec![eps * k0];
        o.omega_p = omega_p;
        o
    }
    /// `q(t)`, `q'(t)` of [`Oscillator::damped`] from `q(0) = q0`, `q'(0) = v0` (underdamped).
    pub fn exact_damped(&self, q0: f64, v0: f64, t: f64) -> (f64, f64) {
        let (m, c, k) = (self.m[0], self.c[0], self.k[0]);
        let s = c / (2.0 * m);
        let wd = (k / m - s * s).sqrt();
        let (a, b) = (q0, (v0 + s * q0) / wd);
        let e = (-s * t).exp();
        let (sn, cs) = (wd * t).sin_cos();
        let q = e * (a * cs + b * sn);
        let v = -s * q + e * (-a * wd * sn + b * wd * cs);
        (q, v)
    }
    /// A coupled undamped two-DOF system: `M = diag(1, 2)`, `K = [[3, -1], [-1, 2]]`.
    pub fn two_dof_undamped() -> Self {
        Self::new(
            2,
            vec![1.0, 0.0, 0.0, 2.0],
            vec![0.0; 4],
            vec![3.0, -1.0, -1.0, 2.0],
        )
    }
    /// `1/2 q'^T M q' + 1/2 q^T K q + 1/4 sum k3 q^4`.
    pub fn energy(&self, x: &[f64]) -> f64 {
        let n = self.n;
        let (q, v) = x.split_at(n);
        let mut e = 0.0;
        for i in 0..n {
            for j in 0..n {
                e += 0.5 * (v[i] * self.m[i * n + j] * v[j] + q[i] * self.k[i * n + j] * q[j]);
            }
            e += 0.25 * self.k3[i] * q[i].powi(4);
        }
        e
    }
    fn write(&self, a: &[f64], mut out: MatMut<'_, f64>) {
        for i in 0..self.n {
            for j in 0..self.n {
                out[(i, j)] = a[i * self.n + j];
            }
        }
    }
}

impl Model for Oscillator {
    fn dof_names(&self) -> &[String] {
        &self.names
    }
    fn mass(&self, _t: f64, out: MatMut<'_, f64>) {
        self.write(&self.m, out)
    }
    fn damping(&self, _t: f64, out: MatMut<'_, f64>) {
        self.write(&self.c, out)
    }
    fn stiffness(&self, t: f64, mut out: MatMut<'_, f64>) {
        self.write(&self.k, out.as_mut());
        if !self.is_time_invariant() {
            let c = (self.omega_p * t).cos();
            for i in 0..self.n {
                for j in 0..self.n {
                    out[(i, j)] += self.kp[i * self.n + j] * c;
                }
            }
        }
    }
    fn forcing(&self, t: f64, out: &mut [f64]) {
        let c = (self.omega * t).cos();
        for i in 0..self.n {
            out[i] = self.f0[i] * c;
        }
    }
    fn is_time_invariant(&self) -> bool {
        self.kp.iter().all(|v| *v == 0.0)
    }
    fn time_invariant_part(&self) -> Box<dyn Model> {
        let mut o = self.clone();
        o.kp.fill(0.0);
        Box::new(o)
    }
    fn is_linear(&self) -> bool {
        self.k3.iter().all(|v| *v == 0.0)
    }
    /// The DOFs with a cubic stiffness.
    fn nonlinear_dofs(&self) -> Vec<usize> {
        (0..self.n).filter(|&i| self.k3[i] != 0.0).collect()
    }
    fn nonlinear_force(&self, _t: f64, q: &[f64], _qd: &[f64], out: &mut [f64]) {
        for i in 0..self.n {
            out[i] = self.k3[i] * q[i] * q[i] * q[i];
        }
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
        for i in 0..self.n {
            d_q[(i, i)] = 3.0 * self.k3[i] * q[i] * q[i];
        }
    }
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        let mut list = whirl_core::LoadList::new(out, self.n);
        list.push("load", 1, self.omega)
            .fc
            .copy_from_slice(&self.f0);
        list.finish();
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use whirl_core::solver::{lu, Problem};

    /// `Problem::rhs` against `M^-1 (F - f_nl - C q' - K q)` solved directly, for sizes on the
    /// compile-time path (n <= 8) and past it (n = 11): full M, C, K, cubic terms and forcing.
    #[test]
    fn rhs_matches_the_first_order_form_on_both_paths() {
        for n in [1usize, 5, 8, 9, 11] {
            let e = |i: usize, j: usize, s: f64| s * (1.0 + ((3 * i + 7 * j) % 5) as f64);
            let m = (0..n * n)
                .map(|x| {
                    let (i, j) = (x / n, x % n);
                    if i == j {
                        10.0 + i as f64
                    } else {
                        e(i, j, 0.1)
                    }
                })
                .collect();
            let c = (0..n * n).map(|x| e(x / n, x % n, 0.3)).collect();
            let k = (0..n * n).map(|x| e(x / n, x % n, 50.0)).collect();
            let mut o = Oscillator::new(n, m, c, k);
            o.k3 = (0..n).map(|i| 1e3 * (i + 1) as f64).collect();
            o.f0 = (0..n).map(|i| 2.0 - i as f64).collect();
            o.omega = 3.0;
            let x: Vec<f64> = (0..2 * n).map(|i| 0.1 * (i as f64 - 3.5)).collect();
            let t = 0.7;
            let mut dx = vec![0.0; 2 * n];
            let mut p = Problem::new(&o).unwrap();
            p.rhs(t, &x, &mut dx).unwrap();
            // Again at the same time (the cached forcing) with another state.
            let x2: Vec<f64> = x.iter().map(|v| -0.5 * v).collect();
            let mut dx2 = vec![0.0; 2 * n];
            p.rhs(t, &x2, &mut dx2).unwrap();
            for (x, dx) in [(&x, &dx), (&x2, &dx2)] {
                let (q, qd) = x.split_at(n);
                let mut b: Vec<f64> = (0..n)
                    .map(|i| {
                        let mut s = o.f0[i] * (o.omega * t).cos() - o.k3[i] * q[i].powi(3);
                        for j in 0..n {
                            s -= o.c[i * n + j] * qd[j] + o.k[i * n + j] * q[j];
                        }
                        s
                    })
                    .collect();
                let mut a = o.m.clone();
                let mut piv = vec![0; n];
                lu::lu_factor_in_place(&mut a, n, &mut piv).unwrap();
                lu::lu_solve_in_place(&a, n, &piv, &mut b);
                assert_eq!(&dx[..n], qd, "n = {n}: dq = q'");
                let scale = b.iter().fold(1e-300f64, |s, v| s.max(v.abs()));
                for i in 0..n {
                    assert!(
                        (dx[n + i] - b[i]).abs() <= 1e-12 * scale,
                        "n = {n}, i = {i}: {} vs {}",
                        dx[n + i],
                        b[i]
                    );
                }
            }
        }
    }
}
