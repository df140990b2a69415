//! Rapier cross-check, paper Fig. 14: cubic bearings (K1 = 1e8 N/m, K3 = 1e16 N/m^3 on every
//! axis), zeta = 0.005, unbalance at 1000 rpm (`examples/crosscheck_fig14_cubic.toml`).
//!
//! The analytical steady state does not apply to a nonlinear model, so the ODE reference is a
//! time integration plugged in as a `ClosureReference`: `whirl_solvers`' DOPRI5 at rtol 1e-11
//! (error far below rapier's ~1e-3), sampled at rapier's times through its dense output. Both
//! start from the same state, the linear rotor's steady state (k3 = 0), so the window holds the
//! nonlinear transient from identical initial states.

use whirl_core::solver::{integrate, Sampler};
use whirl_core::{Model, Result};
use whirl_solvers::Dopri5Params;
use whirl_validation::paper;
use whirl_validation::rapier::{
    ClosureReference, CrosscheckCase, Reference, State, SteadyStateReference,
};

const CONFIG: &str = include_str!("../../examples/crosscheck_fig14_cubic.toml");
const PATH: &str = "examples/crosscheck_fig14_cubic.toml";
const N: usize = 5;

/// DOPRI5 (rtol 1e-11, atol 1e-15) from `initial` at t = 0, q at the ascending `times`
/// (`times[0]` = 0).
fn dopri5_history(
    model: &dyn Model,
    initial: &State,
    times: &[f64],
    out: &mut Vec<[f64; N]>,
) -> Result<()> {
    out.clear();
    out.push(initial.q);
    if times.len() < 2 {
        return Ok(());
    }
    let solver = Dopri5Params {
        rtol: 1e-11,
        atol: 1e-15,
        max_steps: 10_000_000,
        ..Default::default()
    };
    let x0: Vec<f64> = initial.q.iter().chain(&initial.qd).copied().collect();
    let mut sampler = Sampler::new(times[1..].to_vec());
    let t_end = *times.last().unwrap();
    integrate(&solver, model, 0.0, &x0, t_end, &mut [&mut sampler])?;
    for x in &sampler.states {
        let mut q = [0.0; N];
        q.copy_from_slice(&x[..N]);
        out.push(q);
    }
    Ok(())
}

#[test]
fn rapier_converges_to_the_cubic_bearing_response() {
    let case = CrosscheckCase::from_toml(CONFIG, PATH).unwrap();
    let (_, model) = case.build().unwrap();
    assert!(!model.is_linear());
    // The steady-state reference refuses the nonlinear model, naming why.
    let e = case.run().unwrap_err().to_string();
    assert!(e.contains("nonlinear bearings"), "{e}");

    let linear = paper::table1_rotor(1000.0, 0.005, &[]).unwrap();
    let initial = SteadyStateReference::new(linear.as_ref())
        .unwrap()
        .initial_state()
        .unwrap();
    let reference = ClosureReference {
        description: "whirl dopri5, rtol 1e-11, atol 1e-15, from the linear steady state".into(),
        initial,
        f: |init: &State, times: &[f64], out: &mut Vec<[f64; N]>| {
            dopri5_history(model.as_ref(), init, times, out)
        },
    };
    let report = case.run_with(&reference).unwrap();
    println!("{}", report.table());
    let s = &report.summary;
    assert!(s.max_relative_error < 5e-3, "{s:?}");
    assert!((s.observed_order - 1.0).abs() < 0.2, "{s:?}");
    // The 3 fs tone of the cubic law is among the compared quantities.
    assert!(report
        .rows_at(0.0)
        .any(|r| r.quantity == "disk.x tone 50.000 Hz amplitude"));
}
