//! Amplitude spectrum of a uniformly sampled signal: mean removed, Hann window, one-sided and
//! amplitude-correct, so that `a cos(2 pi f t)` with `f` on a frequency bin shows amplitude `a`
//! at `f`: `A_k = 2 |X_k| / sum(w)` (`A_0 = |X_0| / sum(w)`, and the Nyquist bin likewise).
//!
//! Leakage-free peaks need a record of a whole number of periods of each tone; otherwise the
//! Hann window loses up to 15% of a tone's amplitude (scalloping), its frequency is still
//! recovered by [`crate::signal::peaks`]' interpolation.

use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;
use std::f64::consts::PI;

/// One-sided amplitude spectrum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spectrum {
    /// Hz, `k / (N dt)` for `k = 0..=N/2`.
    pub frequency_hz: Vec<f64>,
    /// Amplitude, in the unit of the signal.
    pub amplitude: Vec<f64>,
}

/// The Hann window `w_j = 0.5 (1 - cos(2 pi j / N))` (periodic form, for spectra).
pub fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 0.5 * (1.0 - (2.0 * PI * j as f64 / n as f64).cos()))
        .collect()
}

/// The spectrum of `signal` sampled every `dt` seconds (see the module doc).
pub fn amplitude_spectrum(signal: &[f64], dt: f64) -> Spectrum {
    let n = signal.len();
    if n < 2 {
        return Spectrum {
            frequency_hz: vec![0.0; n.min(1)],
            amplitude: vec![0.0; n.min(1)],
        };
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let w = hann(n);
    let wsum: f64 = w.iter().sum();
    let mut buf: Vec<Complex<f64>> = signal
        .iter()
        .zip(&w)
        .map(|(s, w)| Complex::new((s - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    let frequency_hz = (0..=half).map(|k| k as f64 / (n as f64 * dt)).collect();
    let amplitude = (0..=half)
        .map(|k| {
            let scale = if k == 0 || (n.is_multiple_of(2) && k == half) {
                1.0
            } else {
                2.0
            };
            scale * buf[k].norm() / wsum
        })
        .collect();
    Spectrum {
        frequency_hz,
        amplitude,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two on-bin tones and an offset: amplitudes exact, offset removed.
    #[test]
    fn amplitude_correct_on_bin() {
        let (n, dt) = (1000, 1e-3);
        let s: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 * dt;
                3.0 + 2.0 * (2.0 * PI * 10.0 * t).cos() + 0.5 * (2.0 * PI * 37.0 * t + 0.3).sin()
            })
            .collect();
        let sp = amplitude_spectrum(&s, dt);
        assert!((sp.frequency_hz[10] - 10.0).abs() < 1e-12);
        assert!(
            (sp.amplitude[10] - 2.0).abs() < 1e-12,
            "{}",
            sp.amplitude[10]
        );
        assert!((sp.amplitude[37] - 0.5).abs() < 1e-12);
        assert!(sp.amplitude[0] < 1e-12);
        assert!(sp.amplitude[20] < 1e-12);
    }
}
