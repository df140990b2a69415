//! Paper Fig. 9: disk, left and right bearing responses at 1000 rpm, zeta = 0.005, base
//! translation X. The paper says the right bearing dominates at peak 2; its left/right labels may
//! not follow its own equations (spec section 6), so this test records what the model gives:
//! the left bearing (0.33 m from the disk) dominates at peaks 1 and 2, the right bearing
//! (0.67 m) at peaks 3 and 4. With the paper's labels swapped, that is its statement for peak 2.

use whirl_core::analysis::sweep::{refined_peaks, Peak};
use whirl_core::{units, BaseDof};
use whirl_validation::paper;

#[test]
fn which_point_dominates_at_each_peak() {
    let fr = paper::sweep(BaseDof::TranslationX, 0.005, &[1000.0], (1.0, 60.0, 0.01)).unwrap();
    let model = paper::table1_rotor(
        1000.0,
        0.005,
        &[paper::base_excitation(BaseDof::TranslationX, 2e-4, 0.5)],
    )
    .unwrap();
    assert_eq!(fr.points, ["disk", "left", "right"]);
    let peaks: Vec<Vec<Peak>> = (0..3)
        .map(|p| refined_peaks(model.as_ref(), 0, &fr, 0, p).unwrap())
        .collect();
    let disk = &peaks[0];
    assert_eq!(disk.len(), 4, "{disk:?}");
    let mut dominant = Vec::new();
    for (k, d) in disk.iter().enumerate() {
        // Each point's own peak nearest to the disk's (the peaks of a damped curve sit slightly
        // apart from point to point).
        let amp: Vec<f64> = peaks
            .iter()
            .map(|ps| {
                let p = ps
                    .iter()
                    .min_by(|a, b| {
                        (a.frequency - d.frequency)
                            .abs()
                            .total_cmp(&(b.frequency - d.frequency).abs())
                    })
                    .unwrap();
                assert!(units::rad_s_to_hz((p.frequency - d.frequency).abs()) < 0.3);
                p.amplitude
            })
            .collect();
        let top = (0..3).max_by(|&a, &b| amp[a].total_cmp(&amp[b])).unwrap();
        println!(
            "peak {} at {:.2} Hz: disk {:.2}, left {:.2}, right {:.2} -> {}",
            k + 1,
            units::rad_s_to_hz(d.frequency),
            amp[0],
            amp[1],
            amp[2],
            fr.points[top]
        );
        dominant.push(fr.points[top].clone());
    }
    assert_eq!(dominant, ["left", "left", "right", "right"]);
}
