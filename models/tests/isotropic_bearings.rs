//! The rigid rotor's bearing capabilities for the undamped critical speed map
//! (`Rotor::bearing_coefficients`, `Rotor::with_isotropic_bearings`) against the closed form of
//! a symmetric rigid rotor on isotropic bearings (bearings at +-L from the disk, stiffness k
//! each): bounce `Omega^2 = 2 k / m` (forward and backward), rocking
//! `Omega^2 = 2 k L^2 / (Idd -+ Ipd)` (forward exists only for Idd > Ipd), axial
//! `Omega^2 = 2 kz / m`.

use whirl_core::analysis::campbell::Whirl;
use whirl_core::analysis::critical_map::synchronous_critical_speeds;
use whirl_core::ModelConfig;
use whirl_models::RigidRotorConfig;

fn rotor(ipd: f64) -> Box<dyn whirl_core::Model> {
    let text = format!(
        r#"
        mass = 100.0
        diametral_inertia = 4.0
        polar_inertia = {ipd}
        speed_rpm = 3000.0
        damping_ratio = 0.01
        [[bearings]]
        name = "left"
        position = -0.5
        law = {{ type = "linear", k = [2.0e6, 3.0e6, 1.0e6] }}
        [[bearings]]
        name = "right"
        position = 0.5
        law = {{ type = "linear", k = [[2.0e6, 1.0e5, 0.0], [0.0, 3.0e6, 0.0], [0.0, 0.0, 1.0e6]] }}
    "#
    );
    let c: RigidRotorConfig = toml::from_str(&text).unwrap();
    c.build(&[]).unwrap()
}

#[test]
fn bearing_coefficients_are_the_direct_terms() {
    let r = rotor(2.0);
    let ks = r.rotor().unwrap().bearing_coefficients();
    assert_eq!(ks.len(), 2);
    assert_eq!(ks[0].name, "left");
    assert_eq!((ks[0].k_xx(), ks[0].k_yy()), (2.0e6, 3.0e6));
    assert_eq!((ks[1].k_xx(), ks[1].k_yy()), (2.0e6, 3.0e6));
}

#[test]
fn isotropic_bearings_give_the_closed_form_critical_speeds() {
    let (m, idd, l, kz) = (100.0, 4.0, 0.5, 1.0e6);
    for ipd in [2.0, 6.0] {
        for k in [1e5, 1e7, 1e9] {
            let r = rotor(ipd)
                .rotor()
                .unwrap()
                .with_isotropic_bearings(k)
                .unwrap();
            assert!(r.is_linear());
            let ks = r.rotor().unwrap().bearing_coefficients();
            assert!(ks.iter().all(|b| b.k_xx() == k && b.k_yy() == k));
            let crit = synchronous_critical_speeds(r.as_ref()).unwrap();
            let mut expected = vec![
                ((2.0 * k / m).sqrt(), Whirl::Forward),
                ((2.0 * k / m).sqrt(), Whirl::Backward),
                ((2.0 * k * l * l / (idd + ipd)).sqrt(), Whirl::Backward),
                ((2.0 * kz / m).sqrt(), Whirl::None),
            ];
            if idd > ipd {
                expected.push(((2.0 * k * l * l / (idd - ipd)).sqrt(), Whirl::Forward));
            }
            assert_eq!(crit.len(), expected.len(), "{crit:?}");
            for (w, whirl) in expected {
                assert!(
                    crit.iter()
                        .any(|c| (c.speed - w).abs() < 1e-9 * w && c.whirl == whirl),
                    "ipd {ipd}, k {k}: {w} rad/s {whirl:?} not in {crit:?}"
                );
            }
        }
    }
    assert!(rotor(2.0)
        .rotor()
        .unwrap()
        .with_isotropic_bearings(-1.0)
        .is_none());
}
