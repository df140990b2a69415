//! Issue 12: whirl direction is relative to the sense of spin. The paper's rotor (Table 1,
//! undamped and at the paper's zeta = 0.005) spun at -n rpm is the mirror image of +n rpm: the
//! same natural frequencies and damping ratios, and the same forward/backward labels (before
//! the fix the labels swapped, since the forward share was measured counter-clockwise whatever
//! the spin). Independent of the labelling code: a forward mode's frequency rises with |n| and
//! a backward one's falls (gyroscopic stiffening, spec section 3), at either sign.

use whirl_core::analysis::campbell::{campbell, CampbellParams, Whirl};
use whirl_core::units;
use whirl_validation::paper;

#[test]
fn negative_speed_keeps_frequencies_and_whirl_labels() {
    for zeta in [0.0, 0.005] {
        let r = paper::table1_rotor(0.0, zeta, &[]).unwrap();
        let rpm: Vec<f64> = (1..=13).map(|k| 100.0 * k as f64).collect();
        let speeds =
            |sign: f64| -> Vec<f64> { rpm.iter().map(|n| units::rpm_to_rad_s(sign * n)).collect() };
        let params = CampbellParams::default();
        let pos = campbell(r.as_ref(), &speeds(1.0), &params).unwrap();
        let neg = campbell(r.as_ref(), &speeds(-1.0), &params).unwrap();
        let rest = campbell(r.as_ref(), &[0.0], &params).unwrap();
        for (i, n) in rpm.iter().enumerate() {
            let (p, m) = (&pos.modes[i], &neg.modes[i]);
            assert_eq!(p.len(), m.len());
            for (k, (a, b)) in p.iter().zip(m).enumerate() {
                assert!(
                    (a.frequency_hz - b.frequency_hz).abs() <= 1e-9 * a.frequency_hz,
                    "zeta {zeta}, {n} rpm, mode {k}: {} vs {} Hz",
                    a.frequency_hz,
                    b.frequency_hz
                );
                assert!((a.damping_ratio - b.damping_ratio).abs() <= 1e-9);
                assert_eq!(
                    a.whirl, b.whirl,
                    "zeta {zeta}, {n} rpm, mode {k}: {a:?} / {b:?}"
                );
                assert!(
                    (a.whirl_ratio - b.whirl_ratio).abs() <= 1e-6,
                    "{a:?} / {b:?}"
                );
                // Forward rises, backward falls, against the rest frequency of the same
                // lateral mode (sorted order: the 1st and 2nd lateral pairs).
                let f0 = rest.modes[0][k].frequency_hz;
                match b.whirl {
                    Whirl::Forward => assert!(b.frequency_hz > f0, "{n} rpm mode {k}: {b:?}"),
                    Whirl::Backward => assert!(b.frequency_hz < f0, "{n} rpm mode {k}: {b:?}"),
                    Whirl::None => {}
                }
            }
            let count = |w: Whirl| m.iter().filter(|x| x.whirl == w).count();
            assert_eq!((count(Whirl::Forward), count(Whirl::Backward)), (2, 2));
        }
    }
}
