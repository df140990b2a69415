//! Campbell mode tracking by MAC (issue 15 item 3) on the paper's rotor (spec section 5),
//! -500..500 rpm: at rest the modes come in degenerate pairs (f1 = f2 = 18.23 Hz,
//! f4 = f5 = 30.97 Hz, Table 2); a spin one way splits each pair into backward and forward
//! (Table 3), the other way the same frequencies go to the other whirl sense. So the mode
//! whirling counter-clockwise in the fixed frame runs through 0 rpm with a smooth slope while
//! its partner runs the other way: the two curves cross at 0 rpm. Sorted by frequency the
//! 4th and 5th modes bend at the crossing (a kink); tracked, each curve stays smooth and keeps
//! its fixed-frame whirl sense.

use whirl_core::analysis::campbell::{campbell, CampbellParams, Mode, Whirl};
use whirl_core::units;
use whirl_validation::paper;

fn second_difference(f: &[f64], i: usize) -> f64 {
    (f[i + 1] - 2.0 * f[i] + f[i - 1]).abs()
}

#[test]
fn tracked_modes_run_smoothly_through_the_crossing_at_rest() {
    let r = paper::table1_rotor(0.0, 0.0, &[]).unwrap();
    let rpm: Vec<f64> = (-50..=50).map(|k| 10.0 * k as f64).collect();
    let speeds: Vec<f64> = rpm.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
    let c = campbell(
        r.as_ref(),
        &speeds,
        &CampbellParams {
            damped: false,
            ..Default::default()
        },
    )
    .unwrap();
    let zero = rpm.iter().position(|r| *r == 0.0).unwrap();
    assert_eq!(c.tracked[0].len(), 5, "five tracks");
    assert!(c.tracked.iter().flatten().all(Option::is_some));
    let track = |k: usize| -> Vec<f64> {
        c.tracked
            .iter()
            .map(|row| row[k].as_ref().unwrap().frequency_hz)
            .collect()
    };
    let sorted = |k: usize| -> Vec<f64> { c.modes.iter().map(|ms| ms[k].frequency_hz).collect() };
    // The bend of a curve at rest: its second difference there against the largest one
    // of its neighbours two steps away (about 1 for a smooth curve).
    let bend = |f: &[f64]| {
        second_difference(f, zero)
            / second_difference(f, zero - 2).max(second_difference(f, zero + 2))
    };
    // Without tracking: the sorted modes of each pair bend at 0 rpm (the lower falls on
    // both sides, the upper rises on both sides).
    for k in [0, 1, 3, 4] {
        let b = bend(&sorted(k));
        eprintln!("sorted {}: bend {b}", k + 1);
        assert!(b > 30.0, "sorted mode {}: bend {b}", k + 1);
    }
    // Tracked: every curve is smooth through 0 rpm and the pairs cross there, each mode
    // keeping its fixed-frame whirl sense.
    let mut crossing = 0;
    for k in 0..5 {
        let f = track(k);
        let b = bend(&f);
        eprintln!("track {}: bend {b}", k + 1);
        assert!(
            b < 1.5 || f.iter().all(|v| (v - f[0]).abs() < 1e-9 * f[0]),
            "track {}: bend {b}",
            k + 1
        );
        let (lo, hi) = (f[0], f[f.len() - 1]);
        if (hi - lo).abs() > 1.0 {
            crossing += 1;
        }
        // Fixed-frame whirl sense: forward at positive speed <=> backward at negative speed.
        let w = |i: usize| c.tracked[i][k].as_ref().map(|m: &Mode| m.whirl).unwrap();
        let (neg, pos) = (w(0), w(rpm.len() - 1));
        match pos {
            Whirl::Forward => assert_eq!(neg, Whirl::Backward, "track {}", k + 1),
            Whirl::Backward => assert_eq!(neg, Whirl::Forward, "track {}", k + 1),
            Whirl::None => assert_eq!(neg, Whirl::None, "track {}", k + 1),
        }
        for i in 1..rpm.len() {
            if i != zero && i != zero + 1 {
                assert_eq!(w(i), w(i - 1), "track {} at {} rpm", k + 1, rpm[i]);
            }
        }
    }
    // Both lateral pairs cross: four tracks whose frequency differs end to end (the axial
    // mode stays at 29.89 Hz).
    assert_eq!(crossing, 4);
    // The tracked modes are the same set as the sorted ones at every speed.
    for (row, ms) in c.tracked.iter().zip(&c.modes) {
        let mut a: Vec<f64> = row.iter().flatten().map(|m| m.frequency_hz).collect();
        a.sort_by(f64::total_cmp);
        let b: Vec<f64> = ms.iter().map(|m| m.frequency_hz).collect();
        assert_eq!(a, b);
    }
}

/// Log decrement beside zeta: `delta = 2 pi zeta / sqrt(1 - zeta^2)` for every mode of the
/// damped paper rotor (damping rule zeta = 0.03), positive (stable).
#[test]
fn log_decrement_from_the_damping_ratio() {
    let r = paper::table1_rotor(1000.0, 0.03, &[]).unwrap();
    let speeds: Vec<f64> = (0..=13)
        .map(|k| units::rpm_to_rad_s(100.0 * k as f64))
        .collect();
    let c = campbell(r.as_ref(), &speeds, &CampbellParams::default()).unwrap();
    for m in c.modes.iter().flatten() {
        let z = m.damping_ratio;
        let delta = 2.0 * std::f64::consts::PI * z / (1.0 - z * z).sqrt();
        assert!((m.log_dec - delta).abs() <= 1e-12 * delta, "{m:?}");
        assert!(m.log_dec > 0.0 && !m.unstable);
    }
}
