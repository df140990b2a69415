//! Post-processing of a run-up or coast-down (docs/run-up.md): order tracking and the
//! waterfall (cascade) of short-time spectra against speed.
//!
//! **Order tracking** (the 1x vector against speed) demodulates a channel `x(t)` with the spin
//! angle `phi(t)` over windows of a whole number `N` of revolutions:
//!
//! ```text
//! Z = integral w(phi) x e^{-i k phi} dphi / integral w(phi) dphi,   A = 2 |Z|,   lag = -arg Z
//! ```
//!
//! with `w` a Hann window over the `N` revolutions (in the angle: it zeroes the `e^{-2 i phi}`
//! image of `A cos(phi - lag)` exactly for `N >= 2` and makes the leakage of the other orders
//! small), the integral by the trapezoidal rule in phi on the samples. So a steady
//! `x = A cos(k phi - lag)` gives back `A` and `lag`: the phase convention of the unbalance
//! response (`d(t) = A cos(Omega t - phi)`, lag in degrees in [0, 360), behind the keyphasor,
//! [`crate::analysis::unbalance`]) so the two overlay. Each window is labelled with its
//! window-weighted mean speed and time. Windows advance by half a window (50 % overlap).
//! Within a window the amplitude varies with the speed; the estimate is its window average
//! (a bias of the order of the curvature of A over the window: choose N small against the
//! number of revolutions the resonance takes to pass).
//!
//! **Waterfall**: Hann-windowed amplitude spectra ([`super::amplitude_spectrum`]) of
//! consecutive time windows (50 % overlap), each labelled with the mean speed over it.

use super::{amplitude_spectrum, Spectrum};
use std::f64::consts::PI;

/// The 1x (or k-x) vector of one window ([`order_track`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderPoint {
    /// Window-weighted mean time (s).
    pub t: f64,
    /// Window-weighted mean speed (rad/s).
    pub speed: f64,
    /// Amplitude A (the signal's unit).
    pub amplitude: f64,
    /// Phase lag behind the spin angle (deg, [0, 360)).
    pub phase_deg: f64,
}

/// Order tracking of `x` (samples at times `t`, spin angles `phi` (rad, increasing), speeds
/// `speed` (rad/s)) for order `order` (1 for 1x) over windows of `revolutions` revolutions (>=
/// 2) advancing by half a window (see the module doc). Windows need at least 8 samples per
/// revolution of the order, else they are skipped; an empty list when the record turns less
/// than one window. `phi` must increase (a run that stops turning ends the tracking there).
pub fn order_track(
    t: &[f64],
    phi: &[f64],
    speed: &[f64],
    x: &[f64],
    order: f64,
    revolutions: f64,
) -> Vec<OrderPoint> {
    let n = t.len().min(phi.len()).min(speed.len()).min(x.len());
    let mut out = Vec::new();
    if n < 3 {
        return out;
    }
    let span = 2.0 * PI * revolutions;
    let hop = 0.5 * span;
    let mut start = phi[0];
    let mut i0 = 0;
    while start + span <= phi[n - 1] {
        let end = start + span;
        while i0 < n && phi[i0] < start {
            i0 += 1;
        }
        let mut i1 = i0;
        while i1 + 1 < n && phi[i1 + 1] <= end {
            i1 += 1;
        }
        let count = i1 + 1 - i0;
        if count as f64 >= 8.0 * revolutions * order {
            let (mut zr, mut zi, mut wsum, mut tw, mut sw) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for j in i0..=i1 {
                // Trapezoidal weight in phi.
                let lo = if j > i0 { phi[j - 1] } else { phi[j] };
                let hi = if j < i1 { phi[j + 1] } else { phi[j] };
                let dphi = 0.5 * (hi - lo);
                let w = 0.5 * (1.0 - (2.0 * PI * (phi[j] - start) / span).cos()) * dphi;
                let (s, c) = (order * phi[j]).sin_cos();
                zr += w * x[j] * c;
                zi -= w * x[j] * s;
                wsum += w;
                tw += w * t[j];
                sw += w * speed[j];
            }
            if wsum > 0.0 {
                let (zr, zi) = (zr / wsum, zi / wsum);
                let amplitude = 2.0 * zr.hypot(zi);
                let mut phase_deg = if amplitude > 0.0 {
                    (-zi.atan2(zr)).to_degrees()
                } else {
                    0.0
                };
                if phase_deg < 0.0 {
                    phase_deg += 360.0;
                }
                if phase_deg >= 360.0 {
                    phase_deg -= 360.0;
                }
                out.push(OrderPoint {
                    t: tw / wsum,
                    speed: sw / wsum,
                    amplitude,
                    phase_deg,
                });
            }
        }
        start += hop;
    }
    out
}

/// One spectrum of a waterfall ([`waterfall`]).
#[derive(Clone, Debug, PartialEq)]
pub struct WaterfallSlice {
    /// Mean time of the window (s).
    pub t: f64,
    /// Mean speed over the window (rad/s).
    pub speed: f64,
    pub spectrum: Spectrum,
}

/// The waterfall of `x` sampled every `dt` (speeds `speed`, rad/s): `slices` spectra of
/// windows of `2 len / (slices + 1)` samples at 50 % overlap (see the module doc). Fewer
/// slices when the record is shorter than 8 samples a window.
pub fn waterfall(speed: &[f64], x: &[f64], dt: f64, slices: usize) -> Vec<WaterfallSlice> {
    let n = speed.len().min(x.len());
    if slices == 0 || n < 8 {
        return Vec::new();
    }
    let window = ((2 * n) / (slices + 1)).max(8).min(n);
    let hop = (window / 2).max(1);
    let mut out = Vec::new();
    let mut i = 0;
    while i + window <= n && out.len() < slices {
        let seg = &x[i..i + window];
        let mean_speed = speed[i..i + window].iter().sum::<f64>() / window as f64;
        out.push(WaterfallSlice {
            t: (i as f64 + 0.5 * (window - 1) as f64) * dt,
            speed: mean_speed,
            spectrum: amplitude_spectrum(seg, dt),
        });
        i += hop;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A signal `A(t) cos(phi - lag) + 0.3 A cos(2 phi)` under a linear run-up: order tracking
    /// gives back A at the window's mean time and the lag (1e-3 relative for a slowly varying
    /// A; the 2x tone rejected), and the 2x tone for order 2.
    #[test]
    fn tracks_amplitude_and_lag_under_a_ramp() {
        let (dt, t_end) = (2e-4, 4.0);
        let n = (t_end / dt) as usize;
        let (w0, alpha) = (20.0, 60.0);
        let lag = 1.2_f64;
        let amp = |t: f64| 1.0 + 0.05 * t;
        let (mut t, mut phi, mut sp, mut x) = (vec![], vec![], vec![], vec![]);
        for k in 0..n {
            let tk = k as f64 * dt;
            let p = w0 * tk + 0.5 * alpha * tk * tk;
            t.push(tk);
            phi.push(p);
            sp.push(w0 + alpha * tk);
            x.push(amp(tk) * (p - lag).cos() + 0.3 * amp(tk) * (2.0 * p).cos());
        }
        let r = order_track(&t, &phi, &sp, &x, 1.0, 4.0);
        assert!(r.len() > 20);
        for p in &r {
            assert!(
                (p.amplitude - amp(p.t)).abs() < 1e-3 * amp(p.t),
                "{p:?} vs {}",
                amp(p.t)
            );
            assert!((p.phase_deg - lag.to_degrees()).abs() < 0.05, "{p:?}");
        }
        let r2 = order_track(&t, &phi, &sp, &x, 2.0, 4.0);
        for p in &r2 {
            assert!((p.amplitude - 0.3 * amp(p.t)).abs() < 1e-3, "{p:?}");
            assert!(p.phase_deg.min(360.0 - p.phase_deg) < 0.05, "{p:?}");
        }
    }

    /// A 12.5 Hz tone: each slice of the waterfall peaks at 12.5 Hz with its amplitude; the
    /// slices' speeds are the window means.
    #[test]
    fn waterfall_slices_peak_at_the_tone() {
        let dt = 1e-3;
        let n = 4000;
        let x: Vec<f64> = (0..n)
            .map(|k| 0.7 * (2.0 * PI * 12.5 * k as f64 * dt).sin())
            .collect();
        let speed: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let w = waterfall(&speed, &x, dt, 9);
        assert_eq!(w.len(), 9);
        for s in &w {
            let (k, a) = s
                .spectrum
                .amplitude
                .iter()
                .enumerate()
                .fold((0, 0.0), |b, (k, a)| if *a > b.1 { (k, *a) } else { b });
            assert!((s.spectrum.frequency_hz[k] - 12.5).abs() < 1e-9);
            assert!((a - 0.7).abs() < 1e-9, "{a}");
        }
        // Window of 800 samples, hop 400: the first slice's mean speed is 399.5.
        assert!((w[0].speed - 399.5).abs() < 1e-9);
    }
}
