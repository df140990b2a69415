//! A recorded base acceleration drives the linear rotor (issue 16, item 1):
//! `examples/base_time_history.toml`, the paper's Table 1 rotor with linear bearings on a base
//! shaken in x and y by the synthetic accelerogram `examples/data/synthetic_accelerogram.csv`
//! (natural cubic spline of the acceleration, baseline `rest`), 11 s from rest. The reference is
//! an independent integration of the same equations by scipy (`solve_ivp(method="DOP853",
//! rtol=1e-10, atol=1e-15)` on `CubicSpline(..., bc_type="natural")` of the same record with the
//! same baseline, `validation/data/time_history/scipy_reference.py`, stored every 10 ms in
//! `reference.csv`). whirl's dop853 (the example's own rtol 1e-8, atol 1e-12) and dopri5 (rtol
//! 1e-9, atol 1e-13) must match it at every stored time to 1e-4 of each DOF's peak.

use std::path::Path;
use whirl_core::solver::{integrate, Sampler, Solver};
use whirl_solvers::{Dop853Params, Dopri5Params};
use whirl_validation::time_domain::ModelFile;

/// The reference: times and the columns x, y, theta_x, theta_y.
fn reference() -> (Vec<f64>, Vec<[f64; 4]>) {
    let text = include_str!("../data/time_history/reference.csv");
    let mut t = Vec::new();
    let mut q = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        t.push(v[0]);
        q.push([v[1], v[2], v[3], v[4]]);
    }
    (t, q)
}

fn model() -> Box<dyn whirl_core::Model> {
    let mut file = ModelFile::parse(include_str!("../../examples/base_time_history.toml")).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    for (i, e) in file.excitations.iter_mut().enumerate() {
        e.load_files(&whirl_core::excitation_field(i), &dir)
            .unwrap();
    }
    file.build().unwrap()
}

#[test]
fn recorded_base_acceleration_matches_scipy_dop853() {
    let (t, r) = reference();
    assert_eq!(t.len(), 1101);
    assert!((t[t.len() - 1] - 11.0).abs() < 1e-12);
    let model = model();
    assert_eq!(model.dof_names(), ["x", "y", "z", "theta_x", "theta_y"]);
    let mut peak = [0.0f64; 4];
    for row in &r {
        for k in 0..4 {
            peak[k] = peak[k].max(row[k].abs());
        }
    }
    // The record must move the rotor visibly: peaks of 0.1 mm and 0.1 mrad or more.
    assert!(peak.iter().all(|p| *p > 1e-4), "{peak:?}");
    let solvers: [Box<dyn Solver>; 2] = [
        Box::new(Dop853Params {
            rtol: 1e-8,
            atol: 1e-12,
            ..Default::default()
        }),
        Box::new(Dopri5Params {
            rtol: 1e-9,
            atol: 1e-13,
            ..Default::default()
        }),
    ];
    for s in &solvers {
        let mut sampler = Sampler::new(t.clone());
        let stats = integrate(
            s.as_ref(),
            model.as_ref(),
            0.0,
            &[0.0; 10],
            11.0,
            &mut [&mut sampler],
        )
        .unwrap();
        assert_eq!(sampler.states.len(), t.len());
        let mut worst = [0.0f64; 4];
        for (x, row) in sampler.states.iter().zip(&r) {
            assert_eq!(x[2], 0.0, "no axial motion");
            for (k, i) in [0, 1, 3, 4].into_iter().enumerate() {
                worst[k] = worst[k].max((x[i] - row[k]).abs() / peak[k]);
            }
        }
        println!(
            "{}: worst |whirl - scipy| / peak (x, y, theta_x, theta_y) = {:?}; {} accepted, {} rejected, {} rhs",
            s.name(),
            worst.map(|w| format!("{w:.2e}")),
            stats.accepted_steps,
            stats.rejected_steps,
            stats.rhs_evaluations
        );
        for (k, w) in worst.iter().enumerate() {
            assert!(*w < 1e-4, "{}: DOF {k}: {w:e} of the peak", s.name());
        }
    }
}
