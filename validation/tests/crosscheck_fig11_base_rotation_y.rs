//! Rapier cross-check, paper Fig. 11 setting: unbalance + base rotation about Y (wb = Omega/2,
//! 1000 rpm, zeta = 0.005) with th0 = 1e-4 rad (`examples/crosscheck_fig11_base_rotation_y.toml`),
//! and the sign of the gyroscopic base-rotation load (spec section 3).
//!
//! The ODE model carries `F_b,r = -Idd (a_x, a_y) - Omega Ipd (w_y, -w_x)` (the spec's sign); the
//! printed paper's F1 has the opposite sign. Rapier knows neither: it spins a rigid body on a
//! tilting kinematic base. The same rapier runs are compared with the ODE steady state for both
//! signs; the paper's variant is the spec's steady state plus the response to the difference of
//! the two loads, `+2 Omega Ipd (w_y, -w_x)` (the steady state is linear in the loads).

use whirl_core::analysis::harmonic::{steady_state, HarmonicSolution, LinearMatrices};
use whirl_core::{BaseDof, Model};
use whirl_validation::rapier::{ClosureReference, CrosscheckCase, Reference, SteadyStateReference};

const CONFIG: &str = include_str!("../../examples/crosscheck_fig11_base_rotation_y.toml");
const PATH: &str = "examples/crosscheck_fig11_base_rotation_y.toml";

/// The ODE steady state with the printed paper's sign of the gyroscopic base-rotation load.
fn paper_sign_reference(model: &dyn Model, polar_inertia: f64) -> SteadyStateReference {
    let mut ss = steady_state(model).unwrap();
    let mats = LinearMatrices::of(model.time_invariant_part().as_ref());
    let g = 2.0 * model.speed() * polar_inertia;
    for e in model.excitations() {
        let h = e.harmonic(model.speed()).unwrap();
        // u = A sin(w t + p) = uc cos + us sin; w_b = u' has cos/sin amplitudes (w us, -w uc).
        let (uc, us) = (h.amplitude * h.phase.sin(), h.amplitude * h.phase.cos());
        let (vc, vs) = (h.omega * us, -h.omega * uc);
        let (mut fc, mut fs) = (vec![0.0; 5], vec![0.0; 5]);
        match h.dof {
            BaseDof::RotationY => {
                fc[3] = g * vc;
                fs[3] = g * vs;
            }
            BaseDof::RotationX => {
                fc[4] = -g * vc;
                fs[4] = -g * vs;
            }
            _ => continue,
        }
        let (qc, qs) = mats.solve(h.omega, &fc, &fs).unwrap();
        ss.solutions.push(HarmonicSolution {
            source: "paper's sign of F1 minus the spec's".into(),
            harmonic: 1,
            omega: h.omega,
            qc,
            qs,
        });
    }
    ss.notes
        .push("gyroscopic base-rotation load with the printed paper's sign".into());
    SteadyStateReference::from_steady_state(ss)
}

#[test]
fn rapier_confirms_the_spec_sign_of_the_gyroscopic_base_load() {
    let case = CrosscheckCase::from_toml(CONFIG, PATH).unwrap();
    let (_, model) = case.build().unwrap();
    let spec_sign = case.run().unwrap();
    println!("spec's sign:\n{}", spec_sign.table());
    let paper = paper_sign_reference(model.as_ref(), 7100.0);
    let paper_sign = case.run_with(&paper).unwrap();
    println!("paper's sign:\n{}", paper_sign.table());

    // The same rapier runs as for the spec's sign (started on the spec's steady state, which
    // rapier keeps) against the paper's steady state: steady state against steady state.
    let spec_ref = SteadyStateReference::new(model.as_ref()).unwrap();
    let on_spec_state = ClosureReference {
        description: "the paper's-sign steady state; rapier started on the spec's".into(),
        initial: spec_ref.initial_state().unwrap(),
        f: |_: &_, times: &[f64], out: &mut Vec<[f64; 5]>| paper.history(times, out),
    };
    let paper_steady = case.run_with(&on_spec_state).unwrap();
    println!("paper's sign, steady states:\n{}", paper_steady.table());

    let (s, p, q) = (
        &spec_sign.summary,
        &paper_sign.summary,
        &paper_steady.summary,
    );
    println!(
        "sign study (extrapolated to dt -> 0): max relative amplitude error {:.3e} (spec's sign), \
         {:.3e} (paper's sign, both started on its steady state), {:.3e} (paper's steady state \
         against rapier's); RMS history difference {:.3e}, {:.3e}, {:.3e}",
        s.max_relative_error,
        p.max_relative_error,
        q.max_relative_error,
        s.rms_relative_difference.last().unwrap(),
        p.rms_relative_difference.last().unwrap(),
        q.rms_relative_difference.last().unwrap()
    );
    assert!(q.max_relative_error > 0.1, "{q:?}");
    assert!(s.max_relative_error < 5e-3, "{s:?}");
    assert!((s.observed_order - 1.0).abs() < 0.2, "{s:?}");
    assert!(p.max_relative_error > 0.1, "{p:?}");
    assert!(*p.rms_relative_difference.last().unwrap() > 0.1, "{p:?}");
}
