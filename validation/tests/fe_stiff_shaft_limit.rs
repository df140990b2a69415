//! The stiff-shaft limit of the FE rotor (issue 14): the paper's rotor (Table 1) as an
//! `fe_rotor` with a very stiff, nearly massless shaft reproduces the rigid rotor plugin.
//!
//! The mapping and the two shaft designs are in `fe_common/mod.rs`: node 0 at the left bearing,
//! the disk at node 1 (z = 0.33 m), the right bearing at node 2; a thin tube (0.8 / 0.77 m) with
//! E = 200 x steel's carrying 3e-5 of the mass ([`fe_common::TABLE3_SHAFT`], for the
//! eigenvalues) or E = 4000 x steel's carrying 1e-6 of it ([`fe_common::MASSLESS_SHAFT`], for
//! the responses); the shaft's centre of mass at the disk and the disk with the rest of Table
//! 1's mass and inertias, so that the rotor as a whole is the rigid rotor's rigid body; the
//! bearings' k and c corrected for the shaft's series compliance, so that the departure from
//! the rigid rotor is of second order in it.

use whirl_core::analysis::campbell::{campbell, CampbellParams, Whirl};
use whirl_core::analysis::harmonic::LinearMatrices;
use whirl_core::analysis::sweep::frequency_response;
mod fe_common;

use fe_common::{base, disk_dofs, rigid, stiff_fe, Shaft, MASSLESS_SHAFT, SPANS, TABLE3_SHAFT};
use whirl_core::{units, BaseDof, Model};
use whirl_models::fe_rotor::FeRotor;
use whirl_validation::paper;

fn fe(
    shaft: Shaft,
    speed_rpm: f64,
    zeta: f64,
    origin: [f64; 3],
    exc: &[Box<dyn whirl_core::Excitation>],
) -> FeRotor {
    stiff_fe(shaft, speed_rpm, zeta, origin, exc)
}

/// Both designs are Table 1's rigid body: the FE mass and gyroscopic matrices projected on the
/// rigid-body fields of the disk's five DOFs (`T^T M T`, `T^T G1 T`) are the rigid rotor's
/// `diag(m, m, m, Idd, Idd)` and `Ipd` to 1e-12 relative.
#[test]
fn the_fe_rotor_is_the_rigid_body_of_table1() {
    for shaft in [TABLE3_SHAFT, MASSLESS_SHAFT] {
        let r = fe(shaft, 0.0, 0.0, [0.0; 3], &[]);
        let (m, g) = (r.mass_matrix(), r.gyroscopic_per_speed());
        let n = r.ndof();
        let l = r.layout();
        // Rigid-body field of the disk's DOF k (x, y, z, theta_x, theta_y) about the disk at 0.33.
        let field = |k: usize| {
            let mut v = vec![0.0; n];
            for node in 0..3 {
                let s = [0.0, 0.33, 1.0][node] - 0.33;
                match k {
                    0 => v[l.x(node)] = 1.0,
                    1 => v[l.y(node)] = 1.0,
                    2 => v[l.z(node).unwrap()] = 1.0,
                    3 => {
                        v[l.theta_x(node)] = 1.0;
                        v[l.y(node)] = -s;
                    }
                    _ => {
                        v[l.theta_y(node)] = 1.0;
                        v[l.x(node)] = s;
                    }
                }
            }
            v
        };
        let quad = |a: &dyn Fn(usize, usize) -> f64, i: usize, j: usize| {
            let (u, v) = (field(i), field(j));
            (0..n)
                .map(|p| (0..n).map(|q| u[p] * a(p, q) * v[q]).sum::<f64>())
                .sum::<f64>()
        };
        let (m, g) = (|p, q| m[(p, q)], |p, q| g[(p, q)]);
        let (m, g): (&dyn Fn(usize, usize) -> f64, &dyn Fn(usize, usize) -> f64) = (&m, &g);
        let want = [5670.0, 5670.0, 5670.0, 3550.0, 3550.0];
        for i in 0..5 {
            for j in 0..5 {
                let w = if i == j { want[i] } else { 0.0 };
                assert!(
                    (quad(m, i, j) - w).abs() <= 1e-12 * 5670.0,
                    "{shaft:?} M[{i}][{j}] {}",
                    quad(m, i, j)
                );
            }
        }
        assert!(
            (quad(g, 3, 4) - 7100.0).abs() <= 1e-12 * 7100.0,
            "{}",
            quad(g, 3, 4)
        );
        assert!((quad(g, 4, 3) + 7100.0).abs() <= 1e-12 * 7100.0);
        println!(
            "{shaft:?}: shaft mass {:.4e} kg, disk {:?}",
            5670.0 - shaft.disk()[0],
            shaft.disk()
        );
    }
}

/// The five lowest undamped natural frequencies at the Table 3 speeds equal the rigid
/// rotor's to 1e-7 relative (measured: see the printout) and the printed Table 3 to its
/// printed digits (2e-6 relative, the rigid rotor's own test), with the same whirl directions.
#[test]
fn table3_campbell() {
    let printed = paper::printed_table3();
    let speeds_rpm: Vec<f64> = printed.rows.iter().map(|r| r.0.parse().unwrap()).collect();
    let speeds: Vec<f64> = speeds_rpm.iter().map(|s| units::rpm_to_rad_s(*s)).collect();
    let params = CampbellParams {
        damped: false,
        ..Default::default()
    };
    let cf = campbell(&fe(TABLE3_SHAFT, 0.0, 0.0, [0.0; 3], &[]), &speeds, &params).unwrap();
    let cr = campbell(rigid(0.0, 0.0, [0.0; 3], &[]).as_ref(), &speeds, &params).unwrap();
    let mut worst: f64 = 0.0;
    for (i, (label, row)) in printed.rows.iter().enumerate() {
        let (mf, mr) = (&cf.modes[i], &cr.modes[i]);
        // Table 3's columns f1B, f1F, fa, f2B, f2F are the five lowest modes, by whirl.
        let pick = |ms: &[whirl_core::analysis::campbell::Mode], w: Whirl, k: usize| {
            ms[..5]
                .iter()
                .filter(|m| m.whirl == w)
                .nth(k)
                .map_or(f64::NAN, |m| m.frequency_hz)
        };
        let cols = [
            (Whirl::Backward, 0),
            (Whirl::Forward, 0),
            (Whirl::None, 0),
            (Whirl::Backward, 1),
            (Whirl::Forward, 1),
        ];
        for (k, (w, n)) in cols.iter().enumerate() {
            let (f, r, p) = (pick(mf, *w, *n), pick(mr, *w, *n), row[k]);
            let rel = (f - r).abs() / r;
            worst = worst.max(rel);
            assert!(
                rel <= 1e-7,
                "{label} rpm {}: FE {f:.9} vs rigid {r:.9} ({rel:.2e})",
                printed.columns[k]
            );
            let rp = (f - p).abs() / p;
            assert!(
                rp <= 2e-6,
                "{label} rpm {}: FE {f:.7} vs printed {p} ({rp:.2e})",
                printed.columns[k]
            );
        }
    }
    println!("Table 3: FE against rigid, largest relative difference {worst:.3e}");
}

/// For every base DOF (translation x, y, z, rotation x, y, z), at three speeds and a spread of
/// base frequencies through the resonances, with the base origin on the shaft axis and off it
/// (so that a yaw, rotation z, loads the rotor laterally): the harmonic loads (1x and the
/// centripetal 0x and 2x of a rotation) produce the rigid rotor's steady state at the disk,
/// DOF by DOF, to 1e-6 of the largest disk amplitude.
#[test]
fn steady_state_of_every_base_dof_equals_the_rigid_rotor() {
    let mut worst: f64 = 0.0;
    for (shaft, origin) in [
        (MASSLESS_SHAFT, [0.0; 3]),
        (MASSLESS_SHAFT, [0.05, -0.08, 0.1]),
    ] {
        for speed_rpm in [0.0, 500.0, 1300.0] {
            for dof in BaseDof::ALL {
                let amp = if dof.index() < 3 { 2e-4 } else { 1e-4 };
                let exc = [base(dof, amp, 0.5)];
                let r = rigid(speed_rpm, 0.001, origin, &exc);
                let f = fe(shaft, speed_rpm, 0.001, origin, &exc);
                let map = disk_dofs(&f);
                let (lr, lf) = (
                    LinearMatrices::of(r.time_invariant_part().as_ref()),
                    LinearMatrices::of(f.time_invariant_part().as_ref()),
                );
                for hz in [3.0, 7.0, 12.1, 18.0, 22.9, 29.9, 30.5, 31.2, 40.0, 55.0] {
                    let e = exc[0].with_frequency(units::hz_to_rad_s(hz)).unwrap();
                    let loads_r = r.excitation_loads(e.as_ref(), "e").unwrap();
                    let loads_f = f.excitation_loads(e.as_ref(), "e").unwrap();
                    assert_eq!(loads_r.len(), loads_f.len(), "{dof:?} {origin:?}");
                    for (a, b) in loads_r.iter().zip(&loads_f) {
                        assert_eq!((a.harmonic, a.omega), (b.harmonic, b.omega));
                        let (qc, qs) = lr.solve(a.omega, &a.fc, &a.fs).unwrap();
                        let (pc, ps) = lf.solve(b.omega, &b.fc, &b.fs).unwrap();
                        let scale = qc.iter().chain(&qs).fold(0.0f64, |m, v| m.max(v.abs()));
                        if scale == 0.0 {
                            assert!(pc.iter().chain(&ps).all(|v| v.abs() < 1e-300));
                            continue;
                        }
                        for (i, &j) in map.iter().enumerate() {
                            let d = (qc[i] - pc[j]).abs().max((qs[i] - ps[j]).abs()) / scale;
                            worst = worst.max(d);
                            assert!(
                                d <= 1e-6,
                                "{dof:?} origin {origin:?} {speed_rpm} rpm {hz} Hz harmonic {} dof {i}: \
                                 rigid ({}, {}) FE ({}, {}) ({d:.2e})",
                                a.harmonic,
                                qc[i],
                                qs[i],
                                pc[j],
                                ps[j]
                            );
                        }
                    }
                }
            }
        }
    }
    println!("every base DOF: largest difference {worst:.3e} of the largest disk amplitude");
}

/// The frequency-response sweep of `motion` (the paper's `paper::sweep` setting: zeta 0.001,
/// 1..60 Hz every 0.01 Hz, amplitude 2e-4 m or 1e-4 rad at the given speeds) of the FE rotor
/// against the rigid rotor's, every point (disk, left, right) and frequency: the largest
/// relative difference.
fn sweep_difference(shaft: Shaft, motion: BaseDof, speeds_rpm: &[f64]) -> f64 {
    let amp = if motion.index() < 3 { 2e-4 } else { 1e-4 };
    let exc = [base(motion, amp, 0.5)];
    let freqs: Vec<f64> = (0..=5900)
        .map(|k| units::hz_to_rad_s(1.0 + 0.01 * k as f64))
        .collect();
    let speeds: Vec<f64> = speeds_rpm.iter().map(|s| units::rpm_to_rad_s(*s)).collect();
    let r = frequency_response(
        rigid(1000.0, 0.001, [0.0; 3], &exc).as_ref(),
        0,
        &freqs,
        &speeds,
    )
    .unwrap();
    let f = frequency_response(
        &fe(shaft, 1000.0, 0.001, [0.0; 3], &exc),
        0,
        &freqs,
        &speeds,
    )
    .unwrap();
    assert_eq!(r.points, ["disk", "left", "right"]);
    assert_eq!(r.points, f.points);
    assert_eq!(r.amplitude, f.amplitude);
    // The FE bearing points are the bearing nodes: they move by the bearing spring's deflection,
    // (1 - y) of the rigid rotor's deflection at the bearing (y = k c_s, the rest is the
    // shaft's series compliance; fe_common's Shaft::bearing_law).
    let y = |l: f64| 1.0e8 * shaft.series_compliance(l).0;
    let scale = [1.0, 1.0 / (1.0 - y(SPANS[0])), 1.0 / (1.0 - y(SPANS[1]))];
    let mut worst: f64 = 0.0;
    for (s, (cr, cf)) in r.amax.iter().zip(&f.amax).enumerate() {
        for (p, (a, b)) in cr.iter().zip(cf).enumerate() {
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                let y = y * scale[p];
                let d = (x - y).abs() / x.abs();
                assert!(
                    d <= 1e-6,
                    "{motion:?} {} rpm point {} at {:.2} Hz: rigid {x} FE {y} ({d:.2e})",
                    speeds_rpm[s],
                    r.points[p],
                    units::rad_s_to_hz(freqs[k])
                );
                worst = worst.max(d);
            }
        }
    }
    worst
}

/// Fig. 7 (base translation X, A_max / X0 at 0, 100, ..., 500, 1000, 1200, 1300 rpm): the FE
/// rotor's sweep equals the rigid rotor's to 1e-6 relative at every point and frequency.
#[test]
fn fig7_sweep_equals_the_rigid_rotor() {
    for shaft in [MASSLESS_SHAFT] {
        let d = sweep_difference(
            shaft,
            BaseDof::TranslationX,
            &[
                0.0, 100.0, 200.0, 300.0, 400.0, 500.0, 1000.0, 1200.0, 1300.0,
            ],
        );
        println!("Fig. 7, {shaft:?}: largest relative difference {d:.3e}");
    }
}

/// Fig. 11 (base rotation Y, A_max / th0 at the Table 3 speeds): the same to 1e-6 relative.
#[test]
fn fig11_sweep_equals_the_rigid_rotor() {
    for shaft in [MASSLESS_SHAFT] {
        let d = sweep_difference(
            shaft,
            BaseDof::RotationY,
            &[100.0, 200.0, 300.0, 400.0, 500.0, 1000.0, 1200.0, 1300.0],
        );
        println!("Fig. 11, {shaft:?}: largest relative difference {d:.3e}");
    }
}
