//! The modal reduction on the FE rotor (issue 14): a 20-element steel rotor on two cubic
//! bearings (examples/fe_cubic_hb.toml refined to 20 elements, 84 DOFs) reduced by
//! Craig-Bampton on the bearings' DOFs (8 boundary DOFs: x, y at each bearing node's station
//! and their tilts are interior) against the full model: harmonic balance at a speed near
//! the first critical and the reduction's own report.

use whirl_core::reduction::{Reduced, ReductionOptions};
use whirl_core::Model;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams};

fn rotor(rpm: f64) -> Box<dyn Model> {
    whirl_validation::fe_cases::cubic_fe_rotor(rpm, 20).unwrap()
}

fn disk_amplitude(model: &dyn Model, params: &HarmonicBalanceParams) -> f64 {
    let sol = solve(model, params).unwrap();
    let i = sol.orbit_points.iter().position(|p| p == "disk").unwrap();
    sol.points[0].orbit_amplitude[i]
}

#[test]
fn harmonic_balance_on_the_reduced_fe_rotor_converges_to_the_full_one() {
    let full = rotor(2200.0);
    assert_eq!(full.ndof(), 84);
    // The bearings' stations: x, y at nodes 0 and 20.
    assert_eq!(full.nonlinear_dofs().len(), 4);
    // Without Hill stability: at 84 DOFs its 1176 x 1176 eigenproblem is what the time goes to
    // (23 s against 74 ms for the point itself on this machine; 97 ms on the 22-DOF model).
    let mut params = HarmonicBalanceParams::new(3);
    params.stability = false;
    let a_full = disk_amplitude(full.as_ref(), &params);
    let mut last = f64::INFINITY;
    // Measured: 1.7e-5, 2.0e-6, 1.2e-7 with 2, 8, 16 modes (8, 14, 22 DOFs). Modes come in
    // x/y pairs; the second pair (the antisymmetric bending mode) has a node at the disk, so
    // 4 modes add nothing to 2 here.
    for (modes, bound) in [(2, 5e-5), (8, 5e-6), (16, 5e-7)] {
        let r = Reduced::new(
            full.clone(),
            ReductionOptions {
                modes,
                static_correction: true,
            },
            "reduction",
        )
        .unwrap();
        let a = disk_amplitude(&r, &params);
        let err = (a - a_full).abs() / a_full;
        assert_eq!(
            r.ndof(),
            4 + modes + 2,
            "boundary, modes, one static vector per unbalance part"
        );
        assert!(
            err < bound && err < 0.5 * last,
            "{modes} modes: {err:e} after {last:e}"
        );
        last = err;
        // The report: the first bending pair (40.26 Hz) within 3e-6, the static response
        // to the unbalance exact.
        let rep = r.report();
        assert_eq!(rep.boundary_dofs, ["x_0", "y_0", "x_20", "y_20"]);
        assert!((rep.frequencies[0].full_hz - 40.26).abs() < 0.01, "{rep:?}");
        assert!(rep.frequencies[0].relative_error < 3e-6, "{rep:?}");
        assert!(rep.static_relative_error.unwrap() < 1e-10, "{rep:?}");
    }
}
