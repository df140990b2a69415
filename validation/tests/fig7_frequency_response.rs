//! Paper Fig. 7: A_max/X0 of the disk versus base-translation frequency (spec section 6);
//! zeta = 0.001, 1..60 Hz in steps of 0.01 Hz.

use whirl_core::{units, BaseDof};
use whirl_validation::paper;

const STEP: f64 = 0.01;

/// At each Table 3 speed exactly four peaks, each within one step of f1B, f1F, f2B, f2F (never
/// fa: the axial mode is not excited by a lateral base motion); at 0 rpm exactly two, at
/// f1 = f2 and f4 = f5.
#[test]
fn peaks_sit_on_the_table3_frequencies() {
    let printed = paper::printed_table3();
    let mut speeds: Vec<f64> = vec![0.0];
    speeds.extend(printed.rows.iter().map(|r| r.0.parse::<f64>().unwrap()));
    let fr = paper::sweep(BaseDof::TranslationX, 0.001, &speeds, (1.0, 60.0, STEP)).unwrap();
    assert_eq!(fr.points[0], "disk");
    let at_rest = paper::sweep_peaks(&fr, 0, 0);
    let t2 = paper::table2_closed_form();
    assert_eq!(at_rest.len(), 2, "{at_rest:?}");
    assert!(
        (at_rest[0].0 - t2[0]).abs() <= STEP && (at_rest[1].0 - t2[3]).abs() <= STEP,
        "{at_rest:?}"
    );
    for (i, (label, row)) in printed.rows.iter().enumerate() {
        let peaks = paper::sweep_peaks(&fr, i + 1, 0);
        let want = [row[0], row[1], row[3], row[4]]; // f1B, f1F, f2B, f2F
        assert_eq!(peaks.len(), 4, "{label} rpm: {peaks:?}");
        for (p, w) in peaks.iter().zip(want) {
            assert!(
                (p.0 - w).abs() <= STEP,
                "{label} rpm: peak {} Hz vs Table 3 {w}",
                p.0
            );
        }
        assert!(
            peaks.iter().all(|p| (p.0 - row[2]).abs() > 0.2),
            "fa shows at {label} rpm"
        );
    }
    // The amplitudes are normalised by X0 and grid-independent of it.
    assert_eq!(fr.amplitude, 2e-4);
    // The grid is 1, 1.01, ..., 60 Hz: 5901 points, the last at 60 Hz.
    assert_eq!(fr.frequencies.len(), 5901);
    let last = units::rad_s_to_hz(fr.frequencies[5900]);
    assert!((last - 60.0).abs() < 1e-9, "{last}");
}
