//! Paper Fig. 8: six times the damping (zeta 0.0001 -> 0.0006) lowers the 500 rpm peaks about six
//! times and does not move them.
//!
//! Peak heights are taken from the refined peak (golden-section search between the grid
//! neighbours): at zeta = 0.0001 the half-power width of the f1B peak, 2 zeta f = 0.0024 Hz, is
//! a quarter of the 0.01 Hz grid step, so the grid maximum alone under-reads it by a factor ~2.

use whirl_core::analysis::sweep::refined_peaks;
use whirl_core::{units, BaseDof};
use whirl_validation::paper;

#[test]
fn six_fold_damping_lowers_peaks_five_to_six_and_a_half_fold() {
    let run = |zeta: f64| {
        let fr = paper::sweep(BaseDof::TranslationX, zeta, &[500.0], (1.0, 60.0, 0.01)).unwrap();
        let model = paper::table1_rotor(
            1000.0,
            zeta,
            &[paper::base_excitation(BaseDof::TranslationX, 2e-4, 0.5)],
        )
        .unwrap();
        refined_peaks(model.as_ref(), 0, &fr, 0, 0).unwrap()
    };
    let (light, heavier) = (run(0.0001), run(0.0006));
    assert_eq!(light.len(), 4);
    assert_eq!(heavier.len(), 4);
    for (a, b) in light.iter().zip(&heavier) {
        let ratio = a.amplitude / b.amplitude;
        let shift_hz = units::rad_s_to_hz((a.frequency - b.frequency).abs());
        println!(
            "{:.4} Hz: {:.4e} -> {:.4e}, ratio {ratio:.3}, shift {shift_hz:.2e} Hz",
            units::rad_s_to_hz(a.frequency),
            a.amplitude,
            b.amplitude
        );
        assert!(
            (5.0..=6.5).contains(&ratio),
            "ratio {ratio} at {} Hz",
            units::rad_s_to_hz(a.frequency)
        );
        assert!(shift_hz <= 0.01, "peak moved {shift_hz} Hz");
        assert!(units::rad_s_to_hz((a.grid_frequency - b.grid_frequency).abs()) <= 0.01 + 1e-9);
    }
}
