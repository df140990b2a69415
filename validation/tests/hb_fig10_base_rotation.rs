//! Fig. 10 by harmonic balance: base rotation about Y (th0 = 2 pi / 3600 rad, wb = 290 rpm),
//! spin 870 rpm, zeta 0.005. The periodic matrices D_b(t), K_b(t) couple the harmonics (the
//! paper's Eq. 53-55 is this HB with H = 3: 5 x 7 = 35 unknowns).

mod hb_common;

use whirl_core::units;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams, HbSolution};
use whirl_validation::hb_cases::fig10_rotor;

fn harmonic(s: &HbSolution, dof: usize, k: usize) -> f64 {
    s.points[0].harmonic_amplitude[dof][k]
}

/// Eccentricity zero: the fundamental is wb; the axial z response has 2 fb (and a constant) but
/// no fb (nor any odd harmonic); the lateral x has the odd ones.
#[test]
fn axial_response_has_2fb_and_no_fb() {
    let model = fig10_rotor(false).unwrap();
    let s = solve(model.as_ref(), &HarmonicBalanceParams::new(3)).unwrap();
    assert_eq!(s.sources, vec![("excitations[0]".to_string(), 1)]);
    assert!((units::rad_s_to_rpm(s.points[0].fundamental) - 290.0).abs() < 1e-9);
    assert_eq!(s.points[0].coefficients.len(), 35);
    let z2 = harmonic(&s, 2, 2);
    let (z1, z3) = (harmonic(&s, 2, 1), harmonic(&s, 2, 3));
    println!(
        "z: |c0| = {:.4e}, |1fb| = {z1:.3e}, |2fb| = {z2:.4e}, |3fb| = {z3:.3e}; x: |1fb| = {:.4e}, |2fb| = {:.3e}",
        harmonic(&s, 2, 0),
        harmonic(&s, 0, 1),
        harmonic(&s, 0, 2)
    );
    assert!(z2 > 0.0);
    assert!(
        z1 <= 1e-12 * z2 && z3 <= 1e-12 * z2,
        "z odd harmonics {z1} {z3} vs {z2}"
    );
    assert!(
        harmonic(&s, 0, 2) <= 1e-12 * harmonic(&s, 0, 1),
        "x even harmonic"
    );
    // z is periodic with period pi / wb.
    assert!(s.points[0].stable == Some(true));
}

/// HB (H = 3, and H = 5) against a long DOPRI5 run from rest (90 s: the slowest mode decays at ~0.28 /s, so the
/// transient is below 1e-10; last period sampled at 1000 points):
/// the last period agrees to 1e-6 relative per DOF.
#[test]
fn agrees_with_time_integration() {
    let model = fig10_rotor(false).unwrap();
    for h in [3, 5] {
        let s = solve(model.as_ref(), &HarmonicBalanceParams::new(h)).unwrap();
        let p = &s.points[0];
        let periods = (90.0 * p.fundamental / (2.0 * std::f64::consts::PI)).ceil() as usize;
        let errs = hb_common::last_period_error(
            model.as_ref(),
            p,
            vec![0.0; 5],
            vec![0.0; 5],
            periods,
            1000,
        );
        for (i, (e, a)) in errs.iter().enumerate() {
            println!(
                "H = {h}, {}: amplitude {a:.6e}, max |dopri5 - hb| {e:.3e} ({:.2e} relative)",
                s.dof_names[i],
                e / a
            );
            assert!(*e <= 1e-6 * a, "H = {h} dof {i}: {e} vs amplitude {a}");
        }
    }
}

/// With the unbalance back in (spin 870 rpm = 3 x 290 rpm), the fundamental is their common
/// divisor 290 rpm, the unbalance sits at harmonic 3, Newton converges and the result (H = 7: z
/// carries products of harmonics 1 and 3) agrees with DOPRI5 from rest to 1e-6 relative.
#[test]
fn unbalance_plus_rotation_common_divisor() {
    let model = fig10_rotor(true).unwrap();
    let s = solve(model.as_ref(), &HarmonicBalanceParams::new(7)).unwrap();
    assert_eq!(
        s.sources,
        vec![
            ("excitations[0]".to_string(), 1),
            ("unbalance".to_string(), 3)
        ]
    );
    assert!((units::rad_s_to_rpm(s.points[0].fundamental) - 290.0).abs() < 1e-9);
    let p = &s.points[0];
    println!(
        "Newton iterations {}, x harmonics {:?}",
        p.newton_iterations, p.harmonic_amplitude[0]
    );
    // The unbalance adds x at 3 x 290 rpm (the base rotation alone gives ~1e-11 there).
    assert!(
        p.harmonic_amplitude[0][3] > 1e-5,
        "{:?}",
        p.harmonic_amplitude[0]
    );
    let periods = (90.0 * p.fundamental / (2.0 * std::f64::consts::PI)).ceil() as usize;
    let errs =
        hb_common::last_period_error(model.as_ref(), p, vec![0.0; 5], vec![0.0; 5], periods, 1000);
    for (i, (e, a)) in errs.iter().enumerate() {
        println!(
            "{}: amplitude {a:.6e}, max |dopri5 - hb| {e:.3e} ({:.2e} relative)",
            s.dof_names[i],
            e / a
        );
        assert!(*e <= 1e-6 * a, "dof {i}: {e} vs amplitude {a}");
    }
}

/// `P F` from the model's harmonic loads (unbalance at 3 fb; the base rotation's loads at 0, 1
/// and 2 times its frequency) equals the sampled projection of F(t), also after the base
/// frequency moves in place (to 2 fb: loads up to 4 fb, all within H = 5); at a fundamental the
/// loads are not multiples of, the move falls back to sampling.
#[test]
fn forcing_from_harmonic_loads_equals_sampling() {
    use whirl_solvers::harmonic_balance::aft::{Basis, HbSystem};
    let w = units::rpm_to_rad_s(290.0);
    let mut sys = HbSystem::new(Basis::new(5, 64), fig10_rotor(true).unwrap(), w);
    assert!(sys.forcing_from_loads());
    let compare = |sys: &mut HbSystem, w: f64| {
        let loads = sys.model().harmonic_loads().unwrap();
        sys.refresh_with_loads(w, &loads);
        let from_loads = sys.forcing().to_vec();
        sys.refresh(w);
        let sampled = sys.forcing().to_vec();
        let scale = sampled.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        let err = sampled
            .iter()
            .zip(&from_loads)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "fundamental {:.3} rpm: |P F| {scale:.4e}, loads vs sampled {err:.3e}",
            units::rad_s_to_rpm(w)
        );
        assert!(scale > 0.0 && err <= 1e-12 * scale, "{err} vs {scale}");
    };
    compare(&mut sys, w);
    assert!(sys
        .model_mut()
        .set_excitation_frequency(0, units::rpm_to_rad_s(580.0))
        .unwrap());
    compare(&mut sys, w);
    // 870 rpm is 4.5 x 193.3 rpm: no load projection, sampling instead (the same numbers).
    compare(&mut sys, units::rpm_to_rad_s(580.0 / 3.0));
}

/// The sources a continuation refinds at each parameter move, into a buffer left by another
/// model (more sources, other names), equal the sources found afresh: Fig. 10's rotor with and
/// without unbalance (the excitation and its 2x centripetal load: one source or two), in both
/// orders.
#[test]
fn sources_into_a_reused_buffer_equal_fresh() {
    use whirl_solvers::harmonic_balance::fundamental::{sources, sources_into, Source};
    let models = [fig10_rotor(true).unwrap(), fig10_rotor(false).unwrap()];
    let mut buf = vec![
        Source {
            name: "stale, longer than any source's name".into(),
            omega: -1.0,
        };
        3
    ];
    let mut loads = Vec::new();
    for (m, n) in models
        .iter()
        .zip([2, 1])
        .chain(models.iter().zip([2, 1]).rev())
    {
        m.harmonic_loads_into(&mut loads).unwrap();
        assert_eq!(loads, m.harmonic_loads().unwrap());
        sources_into(m.as_ref(), &loads, &mut buf).unwrap();
        let fresh = sources(m.as_ref()).unwrap();
        assert_eq!(buf, fresh);
        assert_eq!(fresh.len(), n);
    }
}
