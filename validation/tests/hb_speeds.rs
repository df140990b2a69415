//! Harmonic balance at a list of rotor speeds (`speeds_rpm`), run in parallel: each speed's
//! solution is the one a separate run at that speed gives, the axial fold curve does not depend
//! on the speed (no gyroscopic coupling to z), the Fig. 14 unbalance response does, and bad
//! lists are refused by field.

use whirl_core::{units, ModelConfig};
use whirl_solvers::harmonic_balance::{run, run_speeds, solve, HarmonicBalanceParams};
use whirl_validation::hb_cases::{fig14_rotor, fold_config, fold_params};

/// The fold continuation at 600 and 1000 rpm: bitwise the separate runs; the two curves equal
/// to 1e-9 of the peak (the axial Duffing mode does not see the speed).
#[test]
fn fold_curves_at_two_speeds() {
    let (config, exc) = fold_config();
    let model = config.build(&exc).unwrap();
    let params = HarmonicBalanceParams {
        speeds_rpm: Some(vec![600.0, 1000.0]),
        ..fold_params(false)
    };
    let count = std::sync::atomic::AtomicUsize::new(0);
    let sols = run_speeds(model.as_ref(), Some(&config), &params, &|| {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(count.into_inner(), 2);
    assert_eq!(sols.len(), 2);
    for (sol, rpm) in sols.iter().zip([600.0, 1000.0]) {
        let m = model.at_speed(units::rpm_to_rad_s(rpm));
        let alone = run(m.as_ref(), Some(&config), &fold_params(false)).unwrap();
        assert_eq!(sol, &alone, "{rpm} rpm");
    }
    let (a, b) = (&sols[0], &sols[1]);
    assert_eq!(a.points.len(), b.points.len());
    let peak = a
        .points
        .iter()
        .map(|p| p.dof_amplitude[2])
        .fold(0.0, f64::max);
    assert!(peak > 5e-5, "peak {peak}");
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!((p.parameter - q.parameter).abs() <= 1e-9 * p.parameter);
        assert!((p.dof_amplitude[2] - q.dof_amplitude[2]).abs() <= 1e-9 * peak);
    }
    println!(
        "fold at 600 and 1000 rpm: {} points each, peak |z| {peak:.6e} m",
        a.points.len()
    );
}

/// Single points (Fig. 14 bearings, unbalance) at three speeds: each the separate solve at that
/// speed; the disk amplitude grows with the speed below the first critical.
#[test]
fn fig14_points_at_three_speeds() {
    let model = fig14_rotor().unwrap();
    let speeds = [600.0, 800.0, 1000.0];
    let params = HarmonicBalanceParams {
        stability: true,
        speeds_rpm: Some(speeds.to_vec()),
        ..HarmonicBalanceParams::new(7)
    };
    let sols = run_speeds(model.as_ref(), None, &params, &|| {}).unwrap();
    let mut last = 0.0;
    for (sol, rpm) in sols.iter().zip(speeds) {
        let m = model.at_speed(units::rpm_to_rad_s(rpm));
        let alone = solve(
            m.as_ref(),
            &HarmonicBalanceParams {
                stability: true,
                ..HarmonicBalanceParams::new(7)
            },
        )
        .unwrap();
        assert_eq!(sol, &alone, "{rpm} rpm");
        let disk = sol.points[0].orbit_amplitude[0];
        println!("{rpm} rpm: disk A_max {disk:.6e} m");
        assert!(disk > last, "{rpm} rpm: {disk} after {last}");
        last = disk;
    }
}

/// Refusals, each naming `speeds_rpm`.
#[test]
fn bad_speed_lists_are_refused() {
    let model = fig14_rotor().unwrap();
    let with = |speeds: Vec<f64>, base: HarmonicBalanceParams| HarmonicBalanceParams {
        speeds_rpm: Some(speeds),
        ..base
    };
    let mut speed_cont = fold_params(false);
    if let Some(c) = speed_cont.continuation.as_mut() {
        c.parameter = whirl_solvers::harmonic_balance::ContinuationParameter::Speed;
        c.start = 200.0;
        c.stop = 1300.0;
        c.step = 20.0;
        c.max_step = Some(100.0);
    }
    for (params, what) in [
        (with(vec![], HarmonicBalanceParams::new(3)), "at least one"),
        (
            with(vec![500.0, -1.0], HarmonicBalanceParams::new(3)),
            ">= 0",
        ),
        (
            with(vec![f64::NAN], HarmonicBalanceParams::new(3)),
            "finite",
        ),
        (with(vec![500.0], speed_cont), "one or the other"),
    ] {
        let e = run_speeds(model.as_ref(), None, &params, &|| {})
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("speeds_rpm") && e.contains(what), "{e}");
    }
    let e = run(
        model.as_ref(),
        None,
        &with(vec![500.0], HarmonicBalanceParams::new(3)),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("run_speeds"), "{e}");
}
