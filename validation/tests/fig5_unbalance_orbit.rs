//! Fig. 5 (spec section 6): unbalance only, 1000 rpm, zeta = 0.005, linear bearings. The
//! time-domain orbit equals the analytical steady state (spec section 4) to 1e-6 relative, for
//! dopri5, rk4 and newmark at the stated settings, and the orbit is circular.
//!
//! The run starts from the analytical steady state at t = 0 (`initial_state =
//! "linear_steady_state"`), so there is no transient to wait for (the rotor is lightly damped:
//! from rest it would take ~20 s to settle to 1e-6); then 0.3 s = 5 shaft revolutions are
//! compared sample by sample (output step 1e-4 s, dense output). Error measure: the largest
//! deviation of any DOF at any sample divided by the largest amplitude of that DOF.

use whirl_core::analysis::harmonic::steady_state;
use whirl_core::solver::{time_response, InitialState, Solver, TimeResponseParams};
use whirl_solvers::{NewmarkParams, Rk4Params};
use whirl_validation::time_domain::{fig5, reference_dopri5};

fn params(solver: Box<dyn Solver>) -> TimeResponseParams {
    TimeResponseParams {
        t_end: 0.3,
        output_from: 0.0,
        output_step: 1e-4,
        initial_state: InitialState::LinearSteadyState,
        solver,
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    }
}

#[test]
fn fig5_orbit_equals_analytical_steady_state() {
    let model = fig5().unwrap();
    let ss = steady_state(model.as_ref()).unwrap();
    let cases: Vec<(Box<dyn Solver>, &str)> = vec![
        (reference_dopri5(), "dopri5 rtol 1e-10 atol 1e-14"),
        (Box::new(Rk4Params::new(1e-4)), "rk4 h = 1e-4 s"),
        (Box::new(NewmarkParams::new(1e-5)), "newmark h = 1e-5 s"),
    ];
    for (solver, label) in cases {
        let r = time_response(model.as_ref(), &params(solver)).unwrap();
        let t = r.history.column("t").unwrap();
        let names = ["x", "y", "z", "theta_x", "theta_y"];
        let mut q = [0.0; 5];
        let mut worst: f64 = 0.0;
        for (i, name) in names.iter().enumerate() {
            let col = r.history.column(name).unwrap();
            let amp = col.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if amp == 0.0 {
                continue;
            }
            let mut dev: f64 = 0.0;
            for (k, tk) in t.iter().enumerate() {
                ss.response(*tk, &mut q);
                dev = dev.max((col[k] - q[i]).abs());
            }
            worst = worst.max(dev / amp);
        }
        // Circular orbit: the disk radius is constant.
        let (x, y) = (
            r.history.column("x").unwrap(),
            r.history.column("y").unwrap(),
        );
        let radii: Vec<f64> = x.iter().zip(y).map(|(a, b)| a.hypot(*b)).collect();
        let (rmin, rmax) = radii
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(*r), h.max(*r)));
        println!(
            "{label}: max relative deviation from the analytical orbit {worst:.3e}; disk radius {rmin:.6e}..{rmax:.6e} m; {} steps, {} rhs evaluations",
            r.stats.accepted_steps, r.stats.rhs_evaluations
        );
        assert!(worst < 1e-6, "{label}: {worst}");
        assert!((rmax - rmin) / rmax < 1e-6, "{label}: orbit not circular");
    }
}
