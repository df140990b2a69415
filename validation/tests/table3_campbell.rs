//! Paper Table 3: natural frequencies versus speed, the authors' own-code column (spec section 6).

use whirl_core::analysis::campbell::{campbell, CampbellParams, Whirl};
use whirl_core::units;
use whirl_validation::paper;

/// Every entry to the printed digits: relative 2e-6.
#[test]
fn table3_own_code_to_printed_digits() {
    let printed = paper::printed_table3();
    let speeds: Vec<f64> = printed.rows.iter().map(|r| r.0.parse().unwrap()).collect();
    let ours = paper::table3(&speeds).unwrap();
    for ((label, row), f) in printed.rows.iter().zip(&ours) {
        for (k, (p, o)) in row.iter().zip(f).enumerate() {
            let rel = (o - p).abs() / p;
            assert!(
                rel <= 2e-6,
                "{label} rpm {}: printed {p}, whirl {o:.7} (relative {rel:.2e})",
                printed.columns[k]
            );
        }
    }
}

/// The whirl directions behind the table: at every speed > 0 two backward and two forward
/// lateral modes and one axial mode; forward frequencies rise and backward ones fall with speed
/// (the gyroscopic sign of spec section 3).
#[test]
fn whirl_directions_and_gyroscopic_trend() {
    let r = paper::table1_rotor(0.0, 0.0, &[]).unwrap();
    let speeds: Vec<f64> = (0..=13)
        .map(|k| units::rpm_to_rad_s(100.0 * k as f64))
        .collect();
    let c = campbell(
        r.as_ref(),
        &speeds,
        &CampbellParams {
            damped: false,
            ..Default::default()
        },
    )
    .unwrap();
    for (i, ms) in c.modes.iter().enumerate().skip(1) {
        let count = |w| ms.iter().filter(|m| m.whirl == w).count();
        assert_eq!(
            (
                count(Whirl::Backward),
                count(Whirl::Forward),
                count(Whirl::None)
            ),
            (2, 2, 1),
            "speed {i}"
        );
        let prev = &c.modes[i - 1];
        let f = |ms: &[whirl_core::analysis::campbell::Mode], w, k| {
            ms.iter()
                .filter(|m| m.whirl == w)
                .nth(k)
                .unwrap()
                .frequency_hz
        };
        if i > 1 {
            for k in 0..2 {
                assert!(f(ms, Whirl::Forward, k) > f(prev, Whirl::Forward, k));
                assert!(f(ms, Whirl::Backward, k) < f(prev, Whirl::Backward, k));
            }
        }
    }
    // At rest the lateral modes are degenerate pairs, f1 = f2 and f4 = f5, with no whirl
    // direction.
    let m0 = &c.modes[0];
    assert!(m0.iter().all(|m| m.whirl == Whirl::None), "{m0:?}");
    assert!((m0[0].frequency_hz - m0[1].frequency_hz).abs() < 1e-9);
    assert!((m0[3].frequency_hz - m0[4].frequency_hz).abs() < 1e-9);
}

/// With the paper's light damping (zeta = 0.001) the damped frequencies stay within 1e-5 of
/// Table 3 (the shift is of order zeta^2; measured 2.1e-6 on f2B at 1000 rpm) and every damping
/// ratio is positive.
#[test]
fn damped_campbell_is_close_and_stable() {
    let r = paper::table1_rotor(0.0, 0.001, &[]).unwrap();
    let c = campbell(
        r.as_ref(),
        &[units::rpm_to_rad_s(1000.0)],
        &CampbellParams::default(),
    )
    .unwrap();
    let undamped = paper::table3(&[1000.0]).unwrap()[0];
    let mut ours: Vec<f64> = c.modes[0].iter().map(|m| m.frequency_hz).collect();
    let mut want = undamped.to_vec();
    ours.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    for (o, w) in ours.iter().zip(&want) {
        assert!((o - w).abs() / w < 1e-5, "{o} vs {w}");
    }
    assert!(c.modes[0]
        .iter()
        .all(|m| m.damping_ratio > 0.0 && m.damping_ratio < 0.01));
}
