//! Rapier cross-check at a large base rotation (issue 16 item 5,
//! `examples/crosscheck_large_roll.toml`): the paper's rotor (Table 1, zeta = 0.005, not
//! spinning) on a base rolling 20 degrees about Xb at 0.5 Hz, gravity (0, -9.81, 0) on.
//!
//! Rapier poses the base exactly (`exp([theta_b]x)`) and applies gravity in inertial axes; it
//! knows nothing of either kinematics option. The same case is run with the ODE model's
//! `base_kinematics = "finite"` (R^T g, R^T a_Ob, exact rates: docs/large-rotations.md) and
//! `"linearised"` (g - theta_b x g), each against DOPRI5 (rtol 1e-10) from the same initial
//! state, the linearised model's linear steady state at t = 0 (theta_b(0) = 0, so the two
//! models' loads agree there). The linearised model misses `m g (1 - cos theta_b)` in y
//! (6 % of the gravity sag at 20 degrees) and `m g (theta_b - sin theta_b)` in z: an error of
//! second order in the angle, in the y signals (x stays at rest and is not compared); the
//! finite one should agree with rapier as the small-angle cross-checks do.

use whirl_core::solver::time_response::linear_steady_state;
use whirl_core::solver::{integrate, Sampler};
use whirl_core::{Model, Result};
use whirl_solvers::Dopri5Params;
use whirl_validation::rapier::{ClosureReference, CrosscheckCase, CrosscheckReport, State};

const CONFIG: &str = include_str!("../../examples/crosscheck_large_roll.toml");
const PATH: &str = "examples/crosscheck_large_roll.toml";
const N: usize = 5;

/// DOPRI5 (rtol 1e-10) from `initial` at t = 0, q at the ascending `times` (`times[0]` = 0).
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
        rtol: 1e-10,
        atol: 1e-15,
        max_steps: 10_000_000,
        ..Default::default()
    };
    let x0: Vec<f64> = initial.q.iter().chain(&initial.qd).copied().collect();
    let mut sampler = Sampler::new(times[1..].to_vec());
    integrate(
        &solver,
        model,
        0.0,
        &x0,
        *times.last().unwrap(),
        &mut [&mut sampler],
    )?;
    for x in &sampler.states {
        let mut q = [0.0; N];
        q.copy_from_slice(&x[..N]);
        out.push(q);
    }
    Ok(())
}

/// The cross-check of `config` against DOPRI5 on its own model, from the linear steady state of
/// the model's linear time-invariant part (the linearised model's) at t = 0.
fn run(config: &str) -> CrosscheckReport {
    let case = CrosscheckCase::from_toml(config, PATH).unwrap();
    let (_, model) = case.build().unwrap();
    let x0 = linear_steady_state(model.time_invariant_part().as_ref(), 0.0).unwrap();
    let mut initial = State {
        q: [0.0; N],
        qd: [0.0; N],
    };
    initial.q.copy_from_slice(&x0[..N]);
    initial.qd.copy_from_slice(&x0[N..]);
    let reference = ClosureReference {
        description: "whirl dopri5, rtol 1e-10, from the linearised linear steady state".into(),
        initial,
        f: |init: &State, times: &[f64], out: &mut Vec<[f64; N]>| {
            dopri5_history(model.as_ref(), init, times, out)
        },
    };
    case.run_with(&reference).unwrap()
}

fn linearised(config: &str) -> String {
    let s = config.replace(
        "base_kinematics = \"finite\"",
        "base_kinematics = \"linearised\"",
    );
    assert_ne!(s, config);
    s
}

/// The linearised model's RMS history difference at a `degrees` roll, two coarse dts (its
/// difference from rapier is the model's, not the step's: it does not change with dt).
fn linearised_rms_at(degrees: f64) -> f64 {
    let text = linearised(CONFIG)
        .replace(
            "amplitude = 0.3490658503988659",
            &format!("amplitude = {:?}", degrees.to_radians()),
        )
        .replace("dts = [2.0e-4, 1.0e-4, 5.0e-5]", "dts = [2.0e-4, 1.0e-4]");
    assert!(text.contains("dts = [2.0e-4, 1.0e-4]") && !text.contains("0.3490658503988659"));
    *run(&text).summary.rms_relative_difference.last().unwrap()
}

/// 20 degrees at 0.5 Hz, rapier extrapolated to dt -> 0 (measured: finite 3.4e-4 amplitudes,
/// 2.9e-5 RMS, order 1.00; linearised 1.19 (disk.y half-range: the 2x tone of the turning
/// gravity is missing), 3.7e-2 RMS, and 9.3e-3 RMS at 10 degrees: theta^2).
#[test]
fn finite_kinematics_agree_with_rapier_at_20_degrees_the_linearised_do_not() {
    let finite = run(CONFIG);
    println!("finite:\n{}", finite.table());
    let lin = run(&linearised(CONFIG));
    println!("linearised:\n{}", lin.table());
    let (f, l) = (&finite.summary, &lin.summary);
    let (f_rms, l_rms) = (
        *f.rms_relative_difference.last().unwrap(),
        *l.rms_relative_difference.last().unwrap(),
    );
    let l_rms_10 = linearised_rms_at(10.0);
    println!(
        "20 deg roll, extrapolated to dt -> 0: max relative amplitude error {:.3e} (finite), \
         {:.3e} (linearised); RMS history difference {f_rms:.3e} (finite), {l_rms:.3e} \
         (linearised), {l_rms_10:.3e} (linearised at 10 deg; ratio {:.2})",
        f.max_relative_error,
        l.max_relative_error,
        l_rms / l_rms_10
    );
    if let Ok(path) = std::env::var("WHIRL_LARGE_ROLL_CSV") {
        // Time histories for the plot in docs/large-rotations.md (rapier at the finest dt).
        let (sf, sl) = (&finite.signals, &lin.signals);
        let mut s = String::from("t_s");
        for n in &sf.names {
            s.push_str(&format!(",{n}_rapier_m,{n}_finite_m,{n}_linearised_m"));
        }
        s.push('\n');
        for j in 0..sf.times.len() {
            s.push_str(&format!("{:e}", sf.times[j]));
            for i in 0..sf.names.len() {
                s.push_str(&format!(
                    ",{:e},{:e},{:e}",
                    sf.rapier[i][j], sf.ode[i][j], sl.ode[i][j]
                ));
            }
            s.push('\n');
        }
        std::fs::write(path, s).unwrap();
    }
    // The finite kinematics agree with rapier as the small-angle cross-checks do.
    assert!(f.max_relative_error < 2e-3, "{f:?}");
    assert!(f_rms < 5e-4, "{f:?}");
    assert!((f.observed_order - 1.0).abs() < 0.2, "{f:?}");
    // The linearised ones miss the second-order part of the turning gravity.
    assert!(l.max_relative_error > 0.5, "{l:?}");
    assert!(l_rms > 1e-2 && l_rms > 100.0 * f_rms, "{l_rms} {f_rms}");
    // ... which halving the angle divides by four.
    let ratio = l_rms / l_rms_10;
    assert!((3.5..4.5).contains(&ratio), "{ratio}");
}
