//! Response spectra of a base acceleration record: the peak relative displacement `S_d(T)` of
//! single-DOF oscillators `u'' + 2 zeta w u' + w^2 u = -a_g(t)`, `w = 2 pi / T`, and the
//! pseudo-acceleration `S_pa = w^2 S_d` (Chopra, *Dynamics of Structures*, 4th ed., sec. 6.6).
//!
//! The oscillators are integrated by the exact recursion for a piecewise-linear excitation
//! (Nigam & Jennings 1969; Chopra sec. 5.2, Table 5.2.1): between samples the record is linear
//! and the recursion is the closed-form solution, so the only error is the record's own
//! interpolation (no stability limit on the step).

/// The recursion coefficients of one oscillator (Chopra Table 5.2.1, with `k = w^2`, `m = 1`):
/// `u_{i+1} = A u_i + B v_i + C p_i + D p_{i+1}`, `v_{i+1} = A' u_i + B' v_i + C' p_i + D'
/// p_{i+1}` for the load `p = -a_g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recursion {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    ap: f64,
    bp: f64,
    cp: f64,
    dp: f64,
}

impl Recursion {
    /// For circular frequency `w` (rad/s, > 0), damping ratio `zeta` (0 <= zeta < 1) and step
    /// `dt` (s, > 0).
    pub fn new(w: f64, zeta: f64, dt: f64) -> Recursion {
        let k = w * w;
        let sq = (1.0 - zeta * zeta).sqrt();
        let wd = w * sq;
        let e = (-zeta * w * dt).exp();
        let (s, c) = (wd * dt).sin_cos();
        let z = zeta / sq;
        let wdt = w * dt;
        Recursion {
            a: e * (z * s + c),
            b: e * s / wd,
            c: (2.0 * zeta / wdt
                + e * (((1.0 - 2.0 * zeta * zeta) / (wd * dt) - z) * s
                    - (1.0 + 2.0 * zeta / wdt) * c))
                / k,
            d: (1.0 - 2.0 * zeta / wdt
                + e * ((2.0 * zeta * zeta - 1.0) / (wd * dt) * s + 2.0 * zeta / wdt * c))
                / k,
            ap: -e * w / sq * s,
            bp: e * (c - z * s),
            cp: (-1.0 / dt + e * ((w / sq + zeta / (dt * sq)) * s + c / dt)) / k,
            dp: (1.0 - e * (z * s + c)) / (k * dt),
        }
    }

    /// One step from `(u, v)` under loads `p0` at the start and `p1` at the end.
    #[inline]
    pub fn step(&self, u: f64, v: f64, p0: f64, p1: f64) -> (f64, f64) {
        (
            self.a * u + self.b * v + self.c * p0 + self.d * p1,
            self.ap * u + self.bp * v + self.cp * p0 + self.dp * p1,
        )
    }
}

/// The peak `max |u|` (m) of the oscillator `(w, zeta)` from rest under the base acceleration
/// samples `ag` (m/s^2) at step `dt` (s), linear between samples.
pub fn peak_displacement(ag: &[f64], dt: f64, w: f64, zeta: f64) -> f64 {
    let r = Recursion::new(w, zeta, dt);
    let (mut u, mut v, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for pair in ag.windows(2) {
        (u, v) = r.step(u, v, -pair[0], -pair[1]);
        peak = peak.max(u.abs());
    }
    peak
}

/// The displacement response spectrum `S_d(T)` (m) of `ag` at each period of `periods` (s).
pub fn displacement_spectrum(ag: &[f64], dt: f64, periods: &[f64], zeta: f64) -> Vec<f64> {
    periods
        .iter()
        .map(|t| peak_displacement(ag, dt, std::f64::consts::TAU / t, zeta))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step and a ramp of load from rest (piecewise linear, so the recursion is exact): the
    /// closed forms to 1e-12 relative at a coarse step (dt = T / 7).
    #[test]
    fn exact_for_steps_and_ramps() {
        let (w, zeta): (f64, f64) = (7.0, 0.05);
        let dt = std::f64::consts::TAU / w / 7.0;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let r = Recursion::new(w, zeta, dt);
        // Step p = 1: u = (1 - e^{-zwt}(cos wd t + zeta/sqrt(1 - zeta^2) sin wd t)) / w^2.
        let (mut u, mut v) = (0.0, 0.0);
        for i in 1..=60 {
            (u, v) = r.step(u, v, 1.0, 1.0);
            let t = i as f64 * dt;
            let e = (-zeta * w * t).exp();
            let exact = (1.0
                - e * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()))
                / (w * w);
            assert!((u - exact).abs() < 1e-12 / (w * w), "step {i}: {u} {exact}");
        }
        // Ramp p = t: u = (t - 2 zeta / w) / w^2 + e^{-zwt}(2 zeta / w^3 cos wd t + (2 zeta^2 - 1)
        // / (w^2 wd) sin wd t).
        let (mut u, mut v) = (0.0, 0.0);
        for i in 1..=60 {
            let t = i as f64 * dt;
            (u, v) = r.step(u, v, t - dt, t);
            let e = (-zeta * w * t).exp();
            let exact = (t - 2.0 * zeta / w) / (w * w)
                + e * (2.0 * zeta / w.powi(3) * (wd * t).cos()
                    + (2.0 * zeta * zeta - 1.0) / (w * w * wd) * (wd * t).sin());
            let v_exact = 1.0 / (w * w)
                + e * (-zeta
                    * w
                    * (2.0 * zeta / w.powi(3) * (wd * t).cos()
                        + (2.0 * zeta * zeta - 1.0) / (w * w * wd) * (wd * t).sin())
                    + wd * (-2.0 * zeta / w.powi(3) * (wd * t).sin()
                        + (2.0 * zeta * zeta - 1.0) / (w * w * wd) * (wd * t).cos()));
            assert!(
                (u - exact).abs() < 1e-12 * t / (w * w),
                "ramp {i}: {u} {exact}"
            );
            assert!(
                (v - v_exact).abs() < 1e-12 / (w * w),
                "ramp {i}: {v} {v_exact}"
            );
        }
    }

    /// A long harmonic record at the oscillator's own frequency: the steady-state peak is the
    /// resonant amplification a / (2 zeta w^2) (within 1% after 40 time constants), and a very
    /// stiff oscillator follows the ground: S_pa -> max |a_g| (the zero-period acceleration).
    #[test]
    fn resonance_and_zero_period_limits() {
        let (w, zeta, a0): (f64, f64, f64) = (10.0, 0.05, 2.0);
        let dt = 0.002;
        let n = (40.0 / (zeta * w) / dt) as usize;
        let ag: Vec<f64> = (0..n).map(|i| a0 * (w * i as f64 * dt).sin()).collect();
        let sd = peak_displacement(&ag, dt, w, zeta);
        let exact = a0 / (2.0 * zeta * w * w);
        assert!((sd / exact - 1.0).abs() < 0.01, "{sd} {exact}");
        let stiff = 2000.0;
        let psa = stiff * stiff * peak_displacement(&ag, dt, stiff, zeta);
        assert!((psa / a0 - 1.0).abs() < 0.01, "{psa}");
    }
}
