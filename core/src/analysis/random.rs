//! Stationary random base motion: target spectra, seeded sample paths, the response PSD of a
//! linear model through its frequency response functions, and sample statistics
//! (docs/random.md).
//!
//! **Spectra** (one-sided, per rad/s: the variance is `int_0^inf G(w) dw`):
//!
//! - Kanai-Tajimi ground acceleration (Kanai 1957, Tajimi 1960), a white bedrock acceleration
//!   `S0` through the soil filter `(w_g, zeta_g)`:
//!   `G(w) = S0 (w_g^4 + 4 zeta_g^2 w_g^2 w^2) / ((w_g^2 - w^2)^2 + 4 zeta_g^2 w_g^2 w^2)`.
//!   It is non-zero at `w -> 0`, so the displacement PSD `G / w^4` is not integrable: the sample
//!   path is cut below `w_min > 0` (the band of [`CosineSum`]).
//! - Clough-Penzien (Clough & Penzien, *Dynamics of Structures*, 1975, the filtered
//!   Kanai-Tajimi spectrum): Kanai-Tajimi times the high-pass
//!   `w^4 / ((w_f^2 - w^2)^2 + 4 zeta_f^2 w_f^2 w^2)`, which makes the displacement PSD finite
//!   at `w = 0`.
//! - JONSWAP wave elevation (Hasselmann et al. 1973; DNV-RP-C205 (2010) sec. 3.5.5):
//!   `S(w) = A_gamma 5/16 H_s^2 w_p^4 w^-5 exp(-5/4 (w/w_p)^-4) gamma^exp(-(w - w_p)^2 / (2
//!   sigma^2 w_p^2))`, `A_gamma = 1 - 0.287 ln(gamma)`, `sigma = 0.07` for `w <= w_p`, 0.09 above.
//!
//! **Sample paths** (spectral representation, Shinozuka & Deodatis 1991, Eq. 45):
//! `s(t) = sum_k sqrt(2 G(w_k) dw) cos(w_k t + phi_k)` on `N` lines at the midpoints `w_k = w_min
//! + (k + 1/2) dw` of the band, with phases `phi_k` uniform on `[0, 2 pi)` from a ChaCha8
//! generator seeded by the excitation's `seed` (reproducible on every platform). The lines
//! differ by multiples of `dw`, so the path repeats after `T0 = 2 pi / dw` up to one phase
//! shift common to all lines (its envelope and spectrum repeat); its ensemble variance is `sum_k G(w_k) dw` exactly (the
//! midpoint rule of the target's integral) and it is Gaussian as `N` grows. Displacement,
//! velocity and acceleration are the analytic derivatives of the one cosine sum.

use crate::excitation::{BaseDof, BaseMotion, SpectralLine};
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use std::f64::consts::{PI, TAU};

/// The one-sided Kanai-Tajimi acceleration PSD at `w` (rad/s) for a unit bedrock intensity
/// (`S0 = 1`), soil frequency `wg` (rad/s) and damping `zg` (see the module doc).
pub fn kanai_tajimi(w: f64, wg: f64, zg: f64) -> f64 {
    let (w2, wg2) = (w * w, wg * wg);
    let d = 4.0 * zg * zg * wg2 * w2;
    (wg2 * wg2 + d) / ((wg2 - w2).powi(2) + d)
}

/// The Clough-Penzien high-pass factor `w^4 / ((wf^2 - w^2)^2 + 4 zf^2 wf^2 w^2)` at `w`.
pub fn clough_penzien_filter(w: f64, wf: f64, zf: f64) -> f64 {
    let (w2, wf2) = (w * w, wf * wf);
    w2 * w2 / ((wf2 - w2).powi(2) + 4.0 * zf * zf * wf2 * w2)
}

/// The one-sided JONSWAP wave-elevation PSD (m^2 per rad/s) at `w` (rad/s) for significant
/// height `hs` (m), peak period `tp` (s) and peakedness `gamma` (DNV-RP-C205 Eq. 3.5.5.5;
/// `gamma = 1` is Pierson-Moskowitz).
pub fn jonswap(w: f64, hs: f64, tp: f64, gamma: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let wp = TAU / tp;
    let r = wp / w;
    let pm = 5.0 / 16.0 * hs * hs * wp.powi(4) * w.powi(-5) * (-1.25 * r.powi(4)).exp();
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    let a = 1.0 - 0.287 * gamma.ln();
    a * pm * gamma.powf((-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp())
}

/// The integral of `f` over `[a, b]` by composite Simpson's rule on `n` (made even) intervals.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let n = (n.max(2) + 1) / 2 * 2;
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The trapezoidal integral of samples `y` on abscissae `x`.
pub fn trapezoid(x: &[f64], y: &[f64]) -> f64 {
    x.windows(2)
        .zip(y.windows(2))
        .map(|(x, y)| 0.5 * (x[1] - x[0]) * (y[0] + y[1]))
        .sum()
}

/// The most lines a sample path may have (a config's `frequency_count`): 24 bytes each per
/// driven DOF, and one `sin_cos` each per evaluation.
pub const MAX_LINES: usize = 100_000;

/// A seeded sample path of a stationary random base motion: `N` cosines shared by the driven
/// base DOFs (see the module doc). Built once per excitation; evaluation allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct CosineSum {
    omega: Vec<f64>,
    phase: Vec<f64>,
    /// The driven base DOFs (indices into [`BaseDof::ALL`]).
    dofs: Vec<usize>,
    /// Per line, per driven DOF: the complex displacement amplitude `(re, im)`, m or rad.
    z: Vec<(f64, f64)>,
}

impl CosineSum {
    /// The sample path of `line` (the excitation's [`SpectralLine`] at each `w`) on `n` lines
    /// over `[w_min, w_max]` (rad/s) with phases from `seed`: line `k` of DOF `d` has the
    /// displacement amplitude `sqrt(2 G(w_k) dw) transfer_d(w_k)`. Errors name `field`.
    pub fn new(
        field: &str,
        w_min: f64,
        w_max: f64,
        n: usize,
        seed: u64,
        line: impl Fn(f64) -> SpectralLine,
    ) -> Result<CosineSum> {
        if !(w_min.is_finite() && w_max.is_finite() && 0.0 < w_min && w_min < w_max) {
            return Err(Error::invalid(
                field,
                format!("the band needs 0 < w_min < w_max, got {w_min} to {w_max} rad/s"),
            ));
        }
        if n == 0 || n > MAX_LINES {
            return Err(Error::invalid(
                format!("{field}.frequency_count"),
                format!("must be 1 to {MAX_LINES}, got {n}"),
            ));
        }
        let dw = (w_max - w_min) / n as f64;
        let omega: Vec<f64> = (0..n).map(|k| w_min + (k as f64 + 0.5) * dw).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let phase: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * TAU).collect();
        let lines: Vec<SpectralLine> = omega.iter().map(|w| line(*w)).collect();
        let dofs: Vec<usize> = (0..6)
            .filter(|d| lines.iter().any(|l| l.transfer[*d] != (0.0, 0.0)))
            .collect();
        let mut z = Vec::with_capacity(n * dofs.len());
        for l in &lines {
            let a = (2.0 * l.psd.max(0.0) * dw).sqrt();
            for d in &dofs {
                let (re, im) = l.transfer[*d];
                z.push((a * re, a * im));
            }
        }
        if z.iter().any(|(a, b)| !(a.is_finite() && b.is_finite())) {
            return Err(Error::invalid(
                field,
                "the spectrum or a transfer function is not finite in the band",
            ));
        }
        Ok(CosineSum {
            omega,
            phase,
            dofs,
            z,
        })
    }

    /// The line spacing `dw` (rad/s); the path repeats after `2 pi / dw`.
    pub fn spacing(&self) -> f64 {
        match self.omega.as_slice() {
            [a, b, ..] => b - a,
            [a] => 2.0 * a,
            [] => 0.0,
        }
    }

    /// The period `2 pi / dw` (s) after which the path repeats.
    pub fn period(&self) -> f64 {
        TAU / self.spacing()
    }

    /// Adds the base kinematics at `t` (s): `u = Re(z e^{i psi})`, `v = du/dt`, `a = dv/dt`
    /// with `psi = w_k t + phi_k`, summed over the lines. Allocates nothing.
    pub fn add_to(&self, t: f64, out: &mut BaseMotion) {
        let nd = self.dofs.len();
        let mut acc = [[0.0f64; 3]; 6];
        for (k, (w, p)) in self.omega.iter().zip(&self.phase).enumerate() {
            let (s, c) = crate::math::sin_cos(w * t + p);
            for (j, (re, im)) in self.z[k * nd..(k + 1) * nd].iter().enumerate() {
                let d = self.dofs[j];
                let u = re * c - im * s;
                let v = -w * (re * s + im * c);
                acc[d][0] += u;
                acc[d][1] += v;
                acc[d][2] -= w * w * u;
            }
        }
        for d in &self.dofs {
            let [u, v, a] = acc[*d];
            if *d < 3 {
                out.displacement[*d] += u;
                out.velocity[*d] += v;
                out.acceleration[*d] += a;
            } else {
                out.rotation[*d - 3] += u;
                out.angular_velocity[*d - 3] += v;
                out.angular_acceleration[*d - 3] += a;
            }
        }
    }

    /// The ensemble variance of DOF `dof`'s displacement, velocity and acceleration:
    /// `sum_k |z_k|^2 / 2 (1, w_k^2, w_k^4)`.
    pub fn variance(&self, dof: BaseDof) -> [f64; 3] {
        let Some(j) = self.dofs.iter().position(|d| *d == dof.index()) else {
            return [0.0; 3];
        };
        let nd = self.dofs.len();
        let mut v = [0.0; 3];
        for (k, w) in self.omega.iter().enumerate() {
            let (re, im) = self.z[k * nd + j];
            let m = 0.5 * (re * re + im * im);
            v[0] += m;
            v[1] += m * w * w;
            v[2] += m * w.powi(4);
        }
        v
    }
}

/// Sample statistics of one quantity over the Monte Carlo samples.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Statistics {
    pub mean: f64,
    /// Sample standard deviation (`n - 1`); 0 for one sample.
    pub std: f64,
    /// Standard error of the mean, `std / sqrt(n)`.
    pub std_error: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub min: f64,
    pub max: f64,
}

impl Statistics {
    /// The statistics of `x` (not empty); percentiles by linear interpolation between order
    /// statistics (Hyndman & Fan 1996, definition 7, numpy's default).
    pub fn of(x: &[f64]) -> Statistics {
        let n = x.len().max(1) as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = if x.len() > 1 {
            x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        let mut s = x.to_vec();
        s.sort_by(|a, b| a.total_cmp(b));
        let q = |p: f64| {
            if s.is_empty() {
                return 0.0;
            }
            let h = (s.len() - 1) as f64 * p;
            let (i, f) = (h.floor() as usize, h - h.floor());
            let j = (i + 1).min(s.len() - 1);
            s[i] + f * (s[j] - s[i])
        };
        Statistics {
            mean,
            std: var.sqrt(),
            std_error: var.sqrt() / n.sqrt(),
            p50: q(0.5),
            p90: q(0.9),
            p99: q(0.99),
            min: s.first().copied().unwrap_or(0.0),
            max: s.last().copied().unwrap_or(0.0),
        }
    }
}

/// The harmonic base motion `A sin(w t + p)` of one DOF that equals `Re(T e^{i w t})` for the
/// complex amplitude `T = (re, im)`: `A = |T|`, `p = arg T + pi / 2`.
pub fn harmonic_of(dof: BaseDof, omega: f64, t: (f64, f64)) -> crate::HarmonicMotion {
    crate::HarmonicMotion {
        dof,
        amplitude: t.0.hypot(t.1),
        omega,
        phase: t.1.atan2(t.0) + PI / 2.0,
    }
}

/// A response quantity: `y = row . q + velocity_row . q'` for one row, the radius
/// `sqrt(sum y_i^2)` for two (an orbit's distance from the centre, a bearing's radial load
/// `|k delta + c delta'|`).
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    pub name: String,
    pub rows: Vec<Vec<f64>>,
    /// Per row its velocity part (a bearing's damping force), or empty: displacement only.
    pub velocity_rows: Vec<Vec<f64>>,
}

impl Channel {
    /// A displacement-only channel.
    pub fn of_rows(name: impl Into<String>, rows: Vec<Vec<f64>>) -> Channel {
        Channel {
            name: name.into(),
            rows,
            velocity_rows: Vec::new(),
        }
    }
    fn component(&self, i: usize, q: &[f64], qd: &[f64]) -> f64 {
        let y = super::harmonic::dot(&self.rows[i], q);
        match self.velocity_rows.get(i) {
            Some(v) => y + super::harmonic::dot(v, qd),
            None => y,
        }
    }
    fn value(&self, q: &[f64], qd: &[f64]) -> f64 {
        match self.rows.len() {
            1 => self.component(0, q, qd),
            n => (0..n)
                .map(|i| self.component(i, q, qd).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }
    /// The complex amplitude `(y_c, y_s)` of row `i` for the harmonic motion
    /// `q = q_c cos(w t) + q_s sin(w t)` (so `q' = w (q_s cos - q_c sin)`).
    fn harmonic(&self, i: usize, w: f64, qc: &[f64], qs: &[f64]) -> (f64, f64) {
        let r = &self.rows[i];
        let (mut yc, mut ys) = (super::harmonic::dot(r, qc), super::harmonic::dot(r, qs));
        if let Some(v) = self.velocity_rows.get(i) {
            yc += w * super::harmonic::dot(v, qs);
            ys -= w * super::harmonic::dot(v, qc);
        }
        (yc, ys)
    }
    fn uses_velocity(&self) -> bool {
        self.velocity_rows
            .iter()
            .any(|v| v.iter().any(|x| *x != 0.0))
    }
}

/// The response PSD of a linear model to a random base motion (see [`response_psd`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ResponsePsd {
    /// The frequency grid (rad/s).
    pub omega: Vec<f64>,
    /// The driving process's one-sided PSD on the grid (its unit^2 per rad/s).
    pub input: Vec<f64>,
    /// Per channel (one row each), its one-sided PSD on the grid (unit^2 per rad/s).
    pub psd: Vec<Vec<f64>>,
    /// Per channel, `sqrt(int G dw)` by the trapezoidal rule on the grid.
    pub rms: Vec<f64>,
}

/// The one-sided response PSD `G_y(w) = |H_y(w)|^2 G_s(w)` of each single-row channel of
/// `model`'s linear time-invariant part under the random base motion `excitation` (its
/// [`Excitation::spectral_density`]), on the grid `omega` (rad/s, > 0, increasing), and the
/// RMS `sqrt(int G_y dw)` by the trapezoidal rule on that grid.
///
/// `H_y(w)` is the complex amplitude of `y = row . q` for a unit driving process: the base
/// motion `Re(T_d e^{i w t})` of every driven DOF `d`, as the harmonic excitations `make`
/// builds ([`harmonic_of`]), whose harmonic loads at `w` ([`crate::Model::excitation_loads`];
/// their 0 and 2w parts from base rotation are second order and dropped) are superposed and
/// solved once (spec section 4, Eq. 46-47). `q` is the motion relative to the base.
pub fn response_psd(
    model: &dyn crate::Model,
    excitation: &dyn crate::Excitation,
    make: &dyn Fn(crate::HarmonicMotion) -> Box<dyn crate::Excitation>,
    channels: &[Channel],
    omega: &[f64],
) -> Result<ResponsePsd> {
    let (lin, _) = super::linear_part(model, "random_response")?;
    let mats = super::harmonic::LinearMatrices::of(lin.as_ref());
    let n = lin.ndof();
    let mut work = super::harmonic::HarmonicWork::new(n);
    let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
    let mut loads = Vec::new();
    let mut input = Vec::with_capacity(omega.len());
    let mut psd = vec![Vec::with_capacity(omega.len()); channels.len()];
    for &w in omega {
        let line = excitation.spectral_density(w).ok_or_else(|| {
            Error::not_applicable(
                "random_response",
                format!("{} is not a random excitation", excitation.describe()),
            )
        })?;
        fc.fill(0.0);
        fs.fill(0.0);
        for (d, t) in line.transfer.iter().enumerate() {
            if *t == (0.0, 0.0) {
                continue;
            }
            let e = make(harmonic_of(BaseDof::ALL[d], w, *t));
            lin.excitation_loads_into(e.as_ref(), "random_response", &mut loads)?;
            for l in loads.iter().filter(|l| l.harmonic == 1) {
                for i in 0..n {
                    fc[i] += l.fc[i];
                    fs[i] += l.fs[i];
                }
            }
        }
        let (qc, qs) = mats.solve_into(w, &fc, &fs, &mut work)?;
        for (c, out) in channels.iter().zip(psd.iter_mut()) {
            let (yc, ys) = c.harmonic(0, w, qc, qs);
            out.push((yc * yc + ys * ys) * line.psd);
        }
        input.push(line.psd);
    }
    let rms = psd.iter().map(|g| trapezoid(omega, g).sqrt()).collect();
    Ok(ResponsePsd {
        omega: omega.to_vec(),
        input,
        psd,
        rms,
    })
}

/// One Monte Carlo sample: a seed's RMS (over the recorded window) and peak `max |value|` of
/// each channel.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedResult {
    pub seed: u64,
    pub rms: Vec<f64>,
    pub peak: Vec<f64>,
}

/// Runs the time response of the model `build(seed)` gives for each seed of `seeds`, in
/// parallel (rayon), and reduces each record (`params.output_from` to `t_end`) to the RMS and
/// peak of every channel; the records themselves are dropped as soon as they are reduced.
/// Results in the order of `seeds`; a failure names its seed.
pub fn monte_carlo(
    build: &(dyn Fn(u64) -> Result<Box<dyn crate::Model>> + Sync),
    seeds: &[u64],
    params: &crate::solver::time_response::TimeResponseParams,
    channels: &[Channel],
    budget: &crate::Budget,
) -> Result<Vec<SeedResult>> {
    use rayon::prelude::*;
    seeds
        .par_iter()
        .map(|&seed| {
            let tag = |e: Error| match e {
                Error::Solver { solver, t, message } => Error::Solver {
                    solver,
                    t,
                    message: format!("seed {seed}: {message}"),
                },
                Error::Numerical { context, message } => Error::Numerical {
                    context: format!("{context} (seed {seed})"),
                    message,
                },
                other => other,
            };
            let model = build(seed).map_err(tag)?;
            let r =
                crate::solver::time_response::time_response_within(model.as_ref(), params, budget)
                    .map_err(tag)?;
            let names = model.dof_names();
            let cols: Vec<&[f64]> = names
                .iter()
                .map(|d| r.history.column(d).unwrap_or(&[]))
                .collect();
            // The velocities `<dof>_dot`, only when a channel has a velocity part.
            let vcols: Vec<&[f64]> = if channels.iter().any(Channel::uses_velocity) {
                names
                    .iter()
                    .map(|d| {
                        r.history.column(&format!("{d}_dot")).ok_or_else(|| {
                            Error::not_applicable(
                                "monte_carlo",
                                format!("the time response has no velocity column {d}_dot"),
                            )
                        })
                    })
                    .collect::<Result<_>>()?
            } else {
                Vec::new()
            };
            let rows = r.history.rows();
            let mut q = vec![0.0; cols.len()];
            let mut qd = vec![0.0; cols.len()];
            let (mut ms, mut peak) = (vec![0.0; channels.len()], vec![0.0f64; channels.len()]);
            for i in 0..rows {
                for (qj, c) in q.iter_mut().zip(&cols) {
                    *qj = c.get(i).copied().unwrap_or(0.0);
                }
                for (qj, c) in qd.iter_mut().zip(&vcols) {
                    *qj = c.get(i).copied().unwrap_or(0.0);
                }
                for (k, ch) in channels.iter().enumerate() {
                    let v = ch.value(&q, &qd);
                    ms[k] += v * v;
                    peak[k] = peak[k].max(v.abs());
                }
            }
            let rms = ms.iter().map(|s| (s / rows.max(1) as f64).sqrt()).collect();
            Ok(SeedResult { seed, rms, peak })
        })
        .collect()
}

/// The Monte Carlo estimate of an RMS from per-seed RMS values `r_i` (each over the same
/// record length): `sqrt(mean(r_i^2))`, and its standard error by the delta method,
/// `std(r_i^2) / (2 sqrt(n) rms)`.
pub fn rms_estimate(per_seed: &[f64]) -> (f64, f64) {
    let sq: Vec<f64> = per_seed.iter().map(|r| r * r).collect();
    let s = Statistics::of(&sq);
    let rms = s.mean.sqrt();
    let se = if rms > 0.0 {
        s.std_error / (2.0 * rms)
    } else {
        0.0
    };
    (rms, se)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kt_line(w: f64) -> SpectralLine {
        let mut l = SpectralLine {
            psd: 0.2 * kanai_tajimi(w, 15.0, 0.6),
            ..Default::default()
        };
        l.transfer[0] = (-1.0 / (w * w), 0.0);
        l
    }

    /// Velocity and acceleration are the derivatives of the displacement (central differences,
    /// relative 1e-6), and the path is reproducible from its seed and changes with it.
    #[test]
    fn sample_path_is_consistent_and_seeded() {
        let p = CosineSum::new("e", 0.5, 80.0, 400, 7, kt_line).unwrap();
        let at = |t| {
            let mut m = BaseMotion::default();
            p.add_to(t, &mut m);
            m
        };
        let (t, h) = (1.37, 1e-5);
        let (m, a, b) = (at(t), at(t + h), at(t - h));
        let v_fd = (a.displacement[0] - b.displacement[0]) / (2.0 * h);
        let a_fd = (a.velocity[0] - b.velocity[0]) / (2.0 * h);
        assert!((v_fd - m.velocity[0]).abs() < 1e-6 * m.velocity[0].abs().max(1e-3));
        assert!((a_fd - m.acceleration[0]).abs() < 1e-5 * m.acceleration[0].abs().max(1e-1));
        let q = CosineSum::new("e", 0.5, 80.0, 400, 7, kt_line).unwrap();
        assert_eq!(p, q);
        let r = CosineSum::new("e", 0.5, 80.0, 400, 8, kt_line).unwrap();
        assert_ne!(p.phase, r.phase);
        assert_eq!(m.displacement[1], 0.0);
        assert_eq!(m.rotation, [0.0; 3]);
    }

    /// The time-average acceleration variance over one period 2 pi / dw equals the ensemble
    /// variance sum G dw (orthogonality of the lines, 1e-3 relative), which equals the target
    /// integral int G dw over the band within 1e-4 (midpoint rule on 4000 lines).
    #[test]
    fn sample_variance_matches_the_target_spectrum() {
        let (lo, hi) = (0.5, 150.0);
        let p = CosineSum::new("e", lo, hi, 4000, 3, kt_line).unwrap();
        let target = simpson(|w| kt_line(w).psd, lo, hi, 20_000);
        let ens = p.variance(BaseDof::TranslationX)[2];
        assert!((ens / target - 1.0).abs() < 1e-4, "{ens} {target}");
        let n = 40_000; // > 2 samples per period of the highest line
        let dt = p.period() / n as f64;
        let mut s2 = 0.0;
        for i in 0..n {
            let mut m = BaseMotion::default();
            p.add_to(i as f64 * dt, &mut m);
            s2 += m.acceleration[0].powi(2);
        }
        let time_avg = s2 / n as f64;
        // The cross terms vanish over T0 exactly; each line's own cos^2 leaves O(1 / (w_k T0)).
        assert!((time_avg / ens - 1.0).abs() < 1e-3, "{time_avg} {ens}");
    }

    /// The ensemble over seeds at a fixed time: the mean square of 400 paths is within 3
    /// standard errors of the target variance (a Gaussian-like process: kurtosis near 3).
    #[test]
    fn ensemble_over_seeds_matches_the_variance() {
        let (lo, hi) = (0.5, 150.0);
        let seeds = 400;
        let x: Vec<f64> = (0..seeds)
            .map(|s| {
                let p = CosineSum::new("e", lo, hi, 300, s, kt_line).unwrap();
                let mut m = BaseMotion::default();
                p.add_to(0.81, &mut m);
                m.acceleration[0].powi(2)
            })
            .collect();
        let target = CosineSum::new("e", lo, hi, 300, 0, kt_line)
            .unwrap()
            .variance(BaseDof::TranslationX)[2];
        let st = Statistics::of(&x);
        assert!(
            (st.mean - target).abs() < 3.0 * st.std_error,
            "{} +- {} vs {target}",
            st.mean,
            st.std_error
        );
    }

    /// JONSWAP: the variance is H_s^2 / 16 (the definition of H_s, within 1% for gamma = 3.3,
    /// DNV-RP-C205 sec. 3.5.5.5), peaking at w_p.
    #[test]
    fn jonswap_variance_is_hs_squared_over_16() {
        let (hs, tp) = (4.0, 10.0);
        for gamma in [1.0, 3.3] {
            let m0 = simpson(|w| jonswap(w, hs, tp, gamma), 0.05, 6.0, 40_000);
            assert!((m0 / (hs * hs / 16.0) - 1.0).abs() < 0.01, "{gamma}: {m0}");
        }
        let wp = TAU / tp;
        assert!(jonswap(wp, hs, tp, 3.3) > jonswap(wp * 1.05, hs, tp, 3.3));
        assert!(jonswap(wp, hs, tp, 3.3) > jonswap(wp * 0.95, hs, tp, 3.3));
    }

    /// Kanai-Tajimi: 1 at w = 0, (1 + 4 zeta^2) / (4 zeta^2) at w = w_g; Clough-Penzien's
    /// filter -> 0 as w^4 and -> 1 at high frequency.
    #[test]
    fn seismic_spectra_closed_forms() {
        assert_eq!(kanai_tajimi(0.0, 15.0, 0.6), 1.0);
        let z: f64 = 0.6;
        let at_wg = kanai_tajimi(15.0, 15.0, z);
        assert!((at_wg - (1.0 + 4.0 * z * z) / (4.0 * z * z)).abs() < 1e-12);
        assert!(clough_penzien_filter(1e-3, 1.5, 0.6) < 1e-11);
        assert!((clough_penzien_filter(1e4, 1.5, 0.6) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn statistics_of_a_known_sample() {
        let s = Statistics::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(s.mean, 3.0);
        assert!((s.std - 2.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(s.p50, 3.0);
        assert!((s.p90 - 4.6).abs() < 1e-12);
        assert!((s.p99 - 4.96).abs() < 1e-12);
    }

    /// `harmonic_of` reproduces Re(T e^{iwt}) as A sin(wt + p).
    #[test]
    fn harmonic_of_complex_amplitude() {
        let (t, w) = ((0.3, -1.2), 2.0);
        let h = harmonic_of(BaseDof::TranslationY, w, t);
        for k in 0..10 {
            let x = 0.1 * k as f64;
            let re = t.0 * (w * x).cos() - t.1 * (w * x).sin();
            assert!((re - h.amplitude * (w * x + h.phase).sin()).abs() < 1e-14);
        }
    }
}
