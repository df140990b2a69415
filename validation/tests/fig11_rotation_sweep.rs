//! Paper Figs. 11-12: lateral frequency response to a base rotation about Y (th0 = 1e-4 rad) with
//! the rotor spinning. The paper says f2B is not excited at 100-300 rpm and all four lateral
//! modes show at 400-1300 rpm. f2B and f2F lie only 0.36 Hz apart at 100 rpm, so what shows
//! depends on the damping; this test records what the model gives at zeta 0.001 and 0.005.

use whirl_core::BaseDof;
use whirl_validation::paper;

const STEP: f64 = 0.01;

fn near(peaks: &[(f64, f64)], f: f64) -> Option<(f64, f64)> {
    peaks
        .iter()
        .copied()
        .find(|p| (p.0 - f).abs() <= STEP + 1e-9)
}

#[test]
fn f2b_is_excited_at_light_damping_and_merges_at_heavier() {
    let speeds = [100.0, 200.0, 300.0, 400.0, 500.0, 1000.0, 1200.0, 1300.0];
    let table = paper::table3(&speeds).unwrap();
    let light = paper::sweep(BaseDof::RotationY, 0.001, &speeds, (1.0, 60.0, STEP)).unwrap();
    let heavy = paper::sweep(BaseDof::RotationY, 0.005, &speeds, (1.0, 60.0, STEP)).unwrap();
    for (i, s) in speeds.iter().enumerate() {
        let [f1b, f1f, _fa, f2b, f2f] = table[i];
        let pl = paper::sweep_peaks(&light, i, 0);
        let ph = paper::sweep_peaks(&heavy, i, 0);
        println!("{s} rpm, zeta 0.001: {pl:.2?}\n{s} rpm, zeta 0.005: {ph:.2?}");
        // zeta = 0.001: f1B, f2B and f2F are resonance peaks of the disk at every speed.
        for f in [f1b, f2b, f2f] {
            assert!(
                near(&pl, f).is_some(),
                "{s} rpm: no peak at {f} Hz in {pl:?}"
            );
        }
        let top = pl.iter().map(|p| p.1).fold(0.0, f64::max);
        if *s == 500.0 {
            // At 500 rpm the rotation_y load is nearly orthogonal to the f1F mode: its peak is
            // split by an antiresonance and below 3% of the largest.
            assert!(near(&pl, f1f).is_none());
            assert!(pl
                .iter()
                .filter(|p| (p.0 - f1f).abs() < 0.3)
                .all(|p| p.1 < 0.03 * top));
        } else {
            assert!(near(&pl, f1f).is_some(), "{s} rpm: no f1F peak");
        }
    }
    // zeta = 0.005, 100 rpm: f2B and f2F (0.36 Hz apart) merge into one peak between them.
    let ph = paper::sweep_peaks(&heavy, 0, 0);
    let [_, _, _, f2b, f2f] = table[0];
    let between: Vec<_> = ph
        .iter()
        .filter(|p| p.0 > f2b - 0.2 && p.0 < f2f + 0.2)
        .collect();
    assert_eq!(between.len(), 1, "{ph:?}");
    // ... and at 200 rpm they are resolved again.
    let ph = paper::sweep_peaks(&heavy, 1, 0);
    let [_, _, _, f2b, f2f] = table[1];
    assert_eq!(
        ph.iter()
            .filter(|p| p.0 > f2b - 0.2 && p.0 < f2f + 0.2)
            .count(),
        2,
        "{ph:?}"
    );
}
