//! Shared setup for the criterion benchmarks in `benches/benches/` (built outside the timed
//! closures) and the side-by-side comparisons with peer tools (`benches/scipy/`).

use whirl_core::{units, Model};
use whirl_validation::paper;

/// The paper's Table 1 rotor, undamped, at rest (the Campbell benchmark sweeps its speed).
pub fn campbell_rotor() -> Box<dyn Model> {
    paper::table1_rotor(0.0, 0.0, &[]).expect("Table 1 rotor")
}

/// Speeds 0..=1300 rpm at 1 rpm (1301 eigenproblems), rad/s.
pub fn campbell_speeds() -> Vec<f64> {
    (0..=1300).map(|r| units::rpm_to_rad_s(r as f64)).collect()
}

/// The Fig. 7 sweep setup: the rotor with a base translation X, zeta = 0.001; frequencies
/// 1..60 Hz at 0.01 Hz (5901) and six speeds, all rad/s.
pub fn fig7_setup() -> (Box<dyn Model>, Vec<f64>, Vec<f64>) {
    let exc = paper::base_excitation(whirl_core::BaseDof::TranslationX, 2e-4, 0.5);
    let model = paper::table1_rotor(1000.0, 0.001, &[exc]).expect("Table 1 rotor");
    let freqs = (0..=5900)
        .map(|k| units::hz_to_rad_s(1.0 + 0.01 * k as f64))
        .collect();
    let speeds = [0.0, 100.0, 300.0, 500.0, 1000.0, 1300.0]
        .iter()
        .map(|&r| units::rpm_to_rad_s(r))
        .collect();
    (model, freqs, speeds)
}
