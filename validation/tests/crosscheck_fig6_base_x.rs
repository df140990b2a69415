//! Rapier cross-check, paper Fig. 6: unbalance + base translation X (X0 = 2e-4 m, wb = Omega/2)
//! at 1000 rpm, zeta = 0.005 (`examples/crosscheck_fig6_base_x.toml`). The base is a kinematic
//! rapier body moved along x; the bearings' housings move with it, so the base load
//! `-m a_b` of the ODE model arises in rapier from the housings alone.

use whirl_validation::rapier::CrosscheckCase;

#[test]
fn rapier_converges_to_the_base_excited_orbit() {
    let case = CrosscheckCase::from_toml(
        include_str!("../../examples/crosscheck_fig6_base_x.toml"),
        "examples/crosscheck_fig6_base_x.toml",
    )
    .unwrap();
    let report = case.run().unwrap();
    println!("{}", report.table());
    let s = &report.summary;
    assert!(s.max_relative_error < 5e-3, "{s:?}");
    assert!((s.observed_order - 1.0).abs() < 0.2, "{s:?}");
    // Both tones are compared on the disk: fb = 8.33 Hz and fs = 16.67 Hz.
    for tone in ["8.333 Hz", "16.667 Hz"] {
        assert!(
            report
                .rows_at(0.0)
                .any(|r| r.quantity == format!("disk.x tone {tone} amplitude")),
            "{tone}"
        );
    }
}
