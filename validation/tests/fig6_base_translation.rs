//! Fig. 6 (spec section 6): Fig. 5 plus base translation X, X0 = 2e-4 m at wb = Omega / 2,
//! 1000 rpm, zeta = 0.005. The orbit is no longer circular; the peak amplitudes grow over
//! Fig. 5 (the paper: about 2 in X and 1.8 in Y); the FFT of x shows fb = 8.33 Hz and
//! fs = 16.67 Hz.
//!
//! Both runs start from the analytical steady state (no transient) and record 3.0 s = 25
//! base periods = 50 shaft periods, so both tones sit on FFT bins (resolution 1/3 Hz; the peak
//! frequencies are interpolated). dopri5, rtol 1e-10, atol 1e-14.

use whirl_core::analysis::harmonic::steady_state;
use whirl_core::solver::{time_response, TimeResponse};
use whirl_core::Model;
use whirl_validation::time_domain::{fig5, fig6, settled};

fn run(model: &dyn Model) -> TimeResponse {
    time_response(model, &settled(3.0, 0.0, 1e-3)).unwrap()
}

fn peak_abs(r: &TimeResponse, col: &str) -> f64 {
    r.history
        .column(col)
        .unwrap()
        .iter()
        .fold(0.0, |a, v| a.max(v.abs()))
}

/// max |q_i(t)| of the analytical steady state, sampled finely over 0.12 s (one common period).
fn analytical_peak(model: &dyn Model, i: usize) -> f64 {
    let ss = steady_state(model).unwrap();
    let mut q = [0.0; 5];
    (0..120_000)
        .map(|k| {
            ss.response(k as f64 * 1e-6, &mut q);
            q[i].abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn fig6_amplitude_ratios_and_fft_peaks() {
    let (m5, m6) = (fig5().unwrap(), fig6().unwrap());
    let (r5, r6) = (run(m5.as_ref()), run(m6.as_ref()));
    let ratio_x = peak_abs(&r6, "x") / peak_abs(&r5, "x");
    let ratio_y = peak_abs(&r6, "y") / peak_abs(&r5, "y");
    let ana_x = analytical_peak(m6.as_ref(), 0) / analytical_peak(m5.as_ref(), 0);
    let ana_y = analytical_peak(m6.as_ref(), 1) / analytical_peak(m5.as_ref(), 1);
    println!(
        "peak amplitude ratio Fig. 6 / Fig. 5: X {ratio_x:.4} (analytical {ana_x:.4}, paper ~2), Y {ratio_y:.4} (analytical {ana_y:.4}, paper ~1.8)"
    );
    // The time-domain ratios equal the analytical ones (sampling at 1 ms loses < 1e-3 of a peak).
    assert!((ratio_x - ana_x).abs() < 2e-3 * ana_x);
    assert!((ratio_y - ana_y).abs() < 2e-3 * ana_y);
    // The paper's reading of its plot: "about 2" and "about 1.8"; the model's are within 10%.
    assert!((ratio_x - 2.0).abs() < 0.2, "{ratio_x}");
    assert!((ratio_y - 1.8).abs() < 0.18, "{ratio_y}");

    let peaks = r6.peaks_of("x");
    println!("Fig. 6 x peaks: {peaks:?}");
    let round2 = |f: f64| (f * 100.0).round() / 100.0;
    let found: Vec<f64> = peaks
        .iter()
        .take(2)
        .map(|p| round2(p.frequency_hz))
        .collect();
    assert!(found.contains(&8.33), "{found:?}");
    assert!(found.contains(&16.67), "{found:?}");
}
