//! Rapier cross-check, paper Fig. 5: unbalance only at 1000 rpm, zeta = 0.005
//! (`examples/crosscheck_fig5_unbalance.toml`). The disk orbit is a circle; rapier, started on
//! the analytical steady state, must converge to it linearly in dt.

use whirl_validation::rapier::CrosscheckCase;

#[test]
fn rapier_converges_to_the_unbalance_orbit() {
    let case = CrosscheckCase::from_toml(
        include_str!("../../examples/crosscheck_fig5_unbalance.toml"),
        "examples/crosscheck_fig5_unbalance.toml",
    )
    .unwrap();
    let report = case.run().unwrap();
    println!("{}", report.table());
    let s = &report.summary;
    assert!(s.max_relative_error < 5e-3, "{s:?}");
    assert!((s.observed_order - 1.0).abs() < 0.2, "{s:?}");
}
