//! One generic harness for every solver on the reference problems of `whirl_solvers::test_models`:
//! orders of accuracy (fitted slope of log error vs log step within 0.2 of the order), Newmark's
//! energy conservation, and the errors a user sees on bad input or a failing run.

use whirl_core::solver::{integrate, Observer, Solver};
use whirl_core::Error;
use whirl_solvers::test_models::Oscillator;
use whirl_solvers::{Dop853Params, Dopri5Params, NewmarkParams, Rk4Params};

const T: f64 = 2.0;

fn oscillator() -> Oscillator {
    let w = 2.0 * std::f64::consts::PI;
    Oscillator::damped(1.0, 0.4, w * w)
}

/// Global error at t = T of `solver` on the damped oscillator from q = 1, q' = 0.
fn final_error(solver: &dyn Solver) -> f64 {
    let m = oscillator();
    let mut x = Vec::new();
    struct Last<'a>(&'a mut Vec<f64>);
    impl Observer for Last<'_> {
        fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
            self.0.clear();
            self.0.extend_from_slice(x);
        }
    }
    integrate(solver, &m, 0.0, &[1.0, 0.0], T, &mut [&mut Last(&mut x)]).unwrap();
    let (q, v) = m.exact_damped(1.0, 0.0, T);
    (x[0] - q)
        .abs()
        .max((x[1] - v).abs() / (2.0 * std::f64::consts::PI))
}

/// Least-squares slope of log(err) against log(h).
fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Every solver, as a function of the step it is to take.
fn solvers() -> Vec<(
    &'static str,
    f64,
    Vec<usize>,
    Box<dyn Fn(f64) -> Box<dyn Solver>>,
)> {
    vec![
        (
            "rk4",
            4.0,
            vec![40, 80, 160, 320],
            Box::new(|h| Box::new(Rk4Params::new(h))),
        ),
        (
            "dopri5 (steps pinned by h0 = h_max = h, tolerances loose)",
            5.0,
            vec![20, 40, 80, 160],
            Box::new(|h| {
                Box::new(Dopri5Params {
                    rtol: 1e3,
                    atol: 1e3,
                    h0: Some(h),
                    h_max: Some(h),
                    ..Default::default()
                })
            }),
        ),
        (
            "dop853 (steps pinned by h0 = h_max = h, tolerances loose)",
            8.0,
            vec![10, 14, 20, 28],
            Box::new(|h| {
                Box::new(Dop853Params {
                    rtol: 1e3,
                    atol: 1e3,
                    h0: Some(h),
                    h_max: Some(h),
                    ..Default::default()
                })
            }),
        ),
        (
            "newmark average acceleration",
            2.0,
            vec![100, 200, 400, 800],
            Box::new(|h| Box::new(NewmarkParams::new(h))),
        ),
        (
            "newmark HHT alpha = -0.1",
            2.0,
            vec![100, 200, 400, 800],
            Box::new(|h| {
                Box::new(NewmarkParams {
                    alpha: -0.1,
                    ..NewmarkParams::new(h)
                })
            }),
        ),
    ]
}

#[test]
fn orders_of_accuracy() {
    for (name, order, ns, make) in solvers() {
        let hs: Vec<f64> = ns.iter().map(|n| T / *n as f64).collect();
        let errs: Vec<f64> = hs.iter().map(|h| final_error(make(*h).as_ref())).collect();
        let p = slope(&hs, &errs);
        println!("{name}: h = {hs:?}, errors = {errs:?}, fitted order {p:.3}");
        assert!(
            (p - order).abs() < 0.2,
            "{name}: fitted order {p} vs {order}"
        );
    }
}

/// Average acceleration conserves the energy of an undamped linear system to round-off.
#[test]
fn newmark_conserves_energy_over_1e5_steps() {
    let m = Oscillator::two_dof_undamped();
    let x0 = [1.0, 0.5, 0.0, 0.3];
    let e0 = m.energy(&x0);
    struct Drift<'a>(&'a Oscillator, f64, f64, u64);
    impl Observer for Drift<'_> {
        fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
            self.2 = self.2.max((self.0.energy(x) - self.1).abs() / self.1);
            self.3 += 1;
        }
    }
    let mut d = Drift(&m, e0, 0.0, 0);
    let stats = integrate(
        &NewmarkParams::new(0.01),
        &m,
        0.0,
        &x0,
        1000.0,
        &mut [&mut d],
    )
    .unwrap();
    println!("energy drift over {} steps: {:e}", d.3, d.2);
    assert_eq!(stats.accepted_steps, 100_000);
    assert!(d.2 < 1e-12, "relative energy drift {}", d.2);
}

/// dopri5 with tolerances: the error follows the tolerance, the counts are consistent
/// (6 evaluations per step plus 2 to start, as dopri5.f).
#[test]
fn dopri5_tolerance_and_counts() {
    let m = oscillator();
    for rtol in [1e-6, 1e-9] {
        let s = Dopri5Params {
            rtol,
            atol: rtol,
            ..Default::default()
        };
        let e = final_error(&s);
        let st = integrate(&s, &m, 0.0, &[1.0, 0.0], T, &mut []).unwrap();
        println!("rtol {rtol}: error {e:e}, {st:?}");
        assert!(e < 100.0 * rtol, "{e}");
        assert_eq!(
            st.rhs_evaluations,
            2 + 6 * (st.accepted_steps + st.rejected_steps)
        );
    }
}

/// dop853 with tolerances: the error follows the tolerance and the counts are dop853.f's (2 to
/// start, 11 per step and 1 more per accepted step; with output inside every step, 3 more per
/// accepted step for the dense output).
#[test]
fn dop853_tolerance_and_counts() {
    use whirl_core::solver::Sampler;
    let m = oscillator();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let s = Dop853Params {
            rtol,
            atol: rtol,
            ..Default::default()
        };
        let e = final_error(&s);
        let st = integrate(&s, &m, 0.0, &[1.0, 0.0], T, &mut []).unwrap();
        println!("rtol {rtol}: error {e:e}, {st:?}");
        assert!(e < 100.0 * rtol, "{e}");
        let steps = st.accepted_steps + st.rejected_steps;
        assert_eq!(st.rhs_evaluations, 2 + 11 * steps + st.accepted_steps);
        // A grid finer than every step: dense output in each.
        let mut grid = Sampler::uniform(0.0, T, 1e-3);
        let sd = integrate(&s, &m, 0.0, &[1.0, 0.0], T, &mut [&mut grid]).unwrap();
        assert!(sd.h_min_used > 2e-3, "{sd:?}");
        assert_eq!(sd.accepted_steps, st.accepted_steps);
        assert_eq!(
            sd.rhs_evaluations,
            st.rhs_evaluations + 3 * st.accepted_steps
        );
        // Output only from T/2 on: the dense stages only for the steps there.
        let mut late = Sampler::uniform(T / 2.0, T, 1e-3);
        let sl = integrate(&s, &m, 0.0, &[1.0, 0.0], T, &mut [&mut late]).unwrap();
        assert!(sl.rhs_evaluations > st.rhs_evaluations);
        assert!(sl.rhs_evaluations < sd.rhs_evaluations);
        assert_eq!((sl.rhs_evaluations - st.rhs_evaluations) % 3, 0);
    }
}

/// dop853's dense output is of order 7: over one step of size h from the exact state, the
/// interpolant's error inside the step falls as h^8 (fitted slope within 0.3 of 8), while the
/// step's end point, the 8th-order solution, falls as h^9.
#[test]
fn dop853_dense_output_is_of_order_7() {
    use whirl_core::solver::Sampler;
    let m = oscillator();
    let hs = [0.2, 0.15, 0.1, 0.075];
    let (mut inner, mut end) = (Vec::new(), Vec::new());
    for h in hs {
        let s = Dop853Params {
            rtol: 1e3,
            atol: 1e3,
            h0: Some(h),
            h_max: Some(h),
            ..Default::default()
        };
        let thetas = [0.2, 0.5, 0.7, 0.9];
        let mut grid = Sampler::new(thetas.iter().map(|th| th * h).collect());
        let mut x_end = Vec::new();
        struct Last<'a>(&'a mut Vec<f64>);
        impl Observer for Last<'_> {
            fn accepted(&mut self, _: f64, _: f64, x: &[f64]) {
                self.0.clear();
                self.0.extend_from_slice(x);
            }
        }
        let st = integrate(
            &s,
            &m,
            0.0,
            &[1.0, 0.0],
            h,
            &mut [&mut grid, &mut Last(&mut x_end)],
        )
        .unwrap();
        assert_eq!(st.accepted_steps, 1);
        let err_at = |t: f64, x: &[f64]| {
            let (q, v) = m.exact_damped(1.0, 0.0, t);
            (x[0] - q)
                .abs()
                .max((x[1] - v).abs() / (2.0 * std::f64::consts::PI))
        };
        inner.push(
            grid.times()
                .iter()
                .zip(&grid.states)
                .map(|(t, x)| err_at(*t, x))
                .fold(0.0, f64::max),
        );
        end.push(err_at(h, &x_end));
    }
    let (p_inner, p_end) = (slope(&hs, &inner), slope(&hs, &end));
    println!(
        "h = {hs:?}: dense-output errors {inner:?} (fitted order {p_inner:.3}), end-point errors {end:?} (fitted order {p_end:.3})"
    );
    assert!((p_inner - 8.0).abs() < 0.3, "dense output: {p_inner}");
    assert!((p_end - 9.0).abs() < 0.3, "end point: {p_end}");
}

fn solver_err(e: Error) -> (String, f64, String) {
    match e {
        Error::Solver { solver, t, message } => (solver, t, message),
        other => panic!("expected a solver error, got {other}"),
    }
}

#[test]
fn bad_parameters_name_the_field() {
    let m = oscillator();
    let cases: Vec<(Box<dyn Solver>, &str)> = vec![
        (Box::new(Rk4Params::new(0.0)), "solver.step"),
        (Box::new(NewmarkParams::new(-1.0)), "solver.step"),
        (
            Box::new(Dopri5Params {
                rtol: 0.0,
                ..Default::default()
            }),
            "solver.rtol",
        ),
        (
            Box::new(Dopri5Params {
                atol: -1.0,
                ..Default::default()
            }),
            "solver.atol",
        ),
        (
            Box::new(Dop853Params {
                rtol: -1e-9,
                ..Default::default()
            }),
            "solver.rtol",
        ),
        (
            Box::new(Dop853Params {
                atol: 0.0,
                ..Default::default()
            }),
            "solver.atol",
        ),
        (
            Box::new(Dop853Params {
                h0: Some(-1e-3),
                ..Default::default()
            }),
            "solver.h0",
        ),
        (
            Box::new(Dop853Params {
                max_steps: 0,
                ..Default::default()
            }),
            "solver.max_steps",
        ),
        (
            Box::new(Dop853Params {
                safety: 1.0,
                ..Default::default()
            }),
            "solver.safety",
        ),
        (
            Box::new(Dop853Params {
                fac_min: 0.0,
                ..Default::default()
            }),
            "solver.fac_min",
        ),
        (
            Box::new(Dop853Params {
                fac_max: 0.5,
                ..Default::default()
            }),
            "solver.fac_max",
        ),
        (
            Box::new(Dop853Params {
                beta: 0.3,
                ..Default::default()
            }),
            "solver.beta",
        ),
        (
            Box::new(NewmarkParams {
                newton_tol: 0.0,
                ..NewmarkParams::new(1e-3)
            }),
            "solver.newton_tol",
        ),
    ];
    for (s, field) in cases {
        let e = integrate(s.as_ref(), &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err();
        assert!(e.to_string().starts_with(field), "{e}");
    }
}

#[test]
fn failing_runs_name_solver_and_time() {
    // Explicit RK4 far beyond its stability limit: the state overflows to inf/NaN.
    let stiff = Oscillator::damped(1.0, 0.0, 1e8);
    let (s, t, msg) = solver_err(
        integrate(
            &Rk4Params::new(0.01),
            &stiff,
            0.0,
            &[1.0, 0.0],
            100.0,
            &mut [],
        )
        .unwrap_err(),
    );
    println!("rk4: {msg} at {t}");
    assert_eq!(s, "rk4");
    assert!(t > 0.0 && t < 100.0 && msg.contains("non-finite"), "{msg}");

    // dopri5: max_steps and step underflow (h_min).
    let few = Dopri5Params {
        max_steps: 10,
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let (s, t, msg) =
        solver_err(integrate(&few, &stiff, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err());
    assert_eq!(s, "dopri5");
    assert!(msg.contains("max_steps") && t > 0.0, "{msg}");
    let floor = Dopri5Params {
        h_min: 1e-3,
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let (_, _, msg) =
        solver_err(integrate(&floor, &stiff, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err());
    assert!(msg.contains("step size too small"), "{msg}");

    // dop853: the same three failures (max_steps, h_min, and the non-finite error estimate of
    // a right-hand side that overflows).
    let few = Dop853Params {
        max_steps: 10,
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let (s, t, msg) =
        solver_err(integrate(&few, &stiff, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err());
    println!("dop853: {msg} at {t}");
    assert_eq!(s, "dop853");
    assert!(msg.contains("max_steps") && t > 0.0, "{msg}");
    let floor = Dop853Params {
        h_min: 1e-3,
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let (s, t, msg) =
        solver_err(integrate(&floor, &stiff, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err());
    println!("dop853: {msg} at {t}");
    assert_eq!(s, "dop853");
    assert!(msg.contains("step size too small"), "{msg}");
    let mut blow_up = Oscillator::damped(1.0, 0.0, 1.0);
    blow_up.k3 = vec![-1e300];
    let (s, t, msg) = solver_err(
        integrate(
            &Dop853Params {
                h0: Some(0.1),
                ..Default::default()
            },
            &blow_up,
            0.0,
            &[1e3, 0.0],
            1.0,
            &mut [],
        )
        .unwrap_err(),
    );
    println!("dop853: {msg} at {t}");
    assert_eq!(s, "dop853");
    assert!(msg.contains("non-finite"), "{msg}");

    // Newmark: a hardening spring hit hard with a huge step, two Newton iterations allowed.
    let mut duffing = Oscillator::damped(1.0, 0.0, 1.0);
    duffing.k3 = vec![1e6];
    let nm = NewmarkParams {
        max_iterations: 2,
        ..NewmarkParams::new(0.5)
    };
    let (s, t, msg) =
        solver_err(integrate(&nm, &duffing, 0.0, &[10.0, 0.0], 10.0, &mut []).unwrap_err());
    println!("newmark: {msg} at {t}");
    assert_eq!(s, "newmark");
    assert!(msg.contains("Newton did not converge"), "{msg}");
}

/// `solver = { type = ..., ... }` selects the solver through the typetag registry.
#[test]
fn solvers_parse_from_config() {
    #[derive(serde::Deserialize)]
    struct Cfg {
        solver: Box<dyn Solver>,
    }
    for (src, name) in [
        (
            "solver = { type = \"dopri5\", rtol = 1e-9, atol = 1e-12 }",
            "dopri5",
        ),
        (
            "solver = { type = \"dop853\", rtol = 1e-9, atol = 1e-12, h0 = 0.0 }",
            "dop853",
        ),
        ("solver = { type = \"rk4\", step = 1e-5 }", "rk4"),
        (
            "solver = { type = \"newmark\", step = 1e-5, alpha = -0.05 }",
            "newmark",
        ),
    ] {
        let c: Cfg = toml::from_str(src).unwrap();
        assert_eq!(c.solver.name(), name);
        c.solver.validate("solver").unwrap();
    }
    let e = toml::from_str::<Cfg>("solver = { type = \"dopri8\" }")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("dopri8"), "{e}");
    let e = toml::from_str::<Cfg>("solver = { type = \"dopri5\", rtoll = 1e-9 }")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("rtoll"), "{e}");
}

/// The time_response analysis: bad parameters are named, a diverging run is a solver error
/// naming the solver and the time, and a good run fills every table.
#[test]
fn time_response_errors_and_tables() {
    use whirl_core::solver::{time_response, InitialState, TimeResponseParams};
    let params = |solver: Box<dyn Solver>, t_end: f64, from: f64, step: f64| TimeResponseParams {
        t_end,
        output_from: from,
        output_step: step,
        initial_state: InitialState::State {
            q: vec![1.0],
            qd: vec![0.0],
        },
        solver,
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    };
    let m = oscillator();
    let d5 = || -> Box<dyn Solver> { Box::new(Dopri5Params::default()) };
    for (p, field) in [
        (params(d5(), 1.0, 2.0, 0.01), "output_from"),
        (params(d5(), 1.0, 0.0, 0.0), "output_step"),
        (params(d5(), 0.0, 0.0, 0.01), "t_end"),
        (
            params(Box::new(Rk4Params::new(-1.0)), 1.0, 0.0, 0.01),
            "solver.step",
        ),
    ] {
        let e = time_response(&m, &p).unwrap_err().to_string();
        assert!(e.starts_with(field), "{e}");
    }
    let mut wrong = params(d5(), 1.0, 0.0, 0.01);
    wrong.initial_state = InitialState::State {
        q: vec![1.0, 2.0],
        qd: vec![0.0],
    };
    assert!(time_response(&m, &wrong)
        .unwrap_err()
        .to_string()
        .starts_with("initial_state"));
    let stiff = Oscillator::damped(1.0, 0.0, 1e8);
    let e = time_response(
        &stiff,
        &params(Box::new(Rk4Params::new(0.01)), 100.0, 0.0, 0.01),
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Solver { ref solver, t, .. } if solver == "rk4" && t > 0.0),
        "{e}"
    );

    let r = time_response(&m, &params(d5(), 2.0, 1.0, 0.01)).unwrap();
    assert_eq!(r.history.columns, ["t", "q0", "q0_dot"]);
    assert_eq!(r.history.rows(), 101);
    assert_eq!(r.spectrum.columns, ["frequency_hz", "q0", "q0_dot"]);
    assert_eq!(r.poincare.rows(), 0);
    let (q, _) = m.exact_damped(1.0, 0.0, 1.5);
    let k = 50;
    assert!((r.history.column("t").unwrap()[k] - 1.5).abs() < 1e-12);
    assert!((r.history.column("q0").unwrap()[k] - q).abs() < 1e-5);
    let json = serde_json::to_string(&r.summary()).unwrap();
    assert!(json.contains("\"rhs_evaluations\""), "{json}");
}

/// dopri5's stiffness detection (as in dopri5.f) is reported as a warning, not ignored: a
/// heavily damped stiff mode (eigenvalues -10 and -1e5) pins the step at the stability limit.
#[test]
fn dopri5_reports_stiffness() {
    let m = Oscillator::damped(1.0, 1e5 + 10.0, 1e6);
    let s = Dopri5Params {
        rtol: 1e-6,
        atol: 1e-9,
        ..Default::default()
    };
    let st = integrate(&s, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap();
    println!("{st:?}");
    assert!(
        st.warnings.iter().any(|w| w.contains("stiff")),
        "{:?}",
        st.warnings
    );
    // A non-stiff run says nothing.
    let st = integrate(&s, &oscillator(), 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap();
    assert!(st.warnings.is_empty());
}

/// dop853's stiffness detection (as in dop853.f, h lambda > 6.1) is reported as a warning.
#[test]
fn dop853_reports_stiffness() {
    let m = Oscillator::damped(1.0, 1e5 + 10.0, 1e6);
    let s = Dop853Params {
        rtol: 1e-6,
        atol: 1e-9,
        ..Default::default()
    };
    let st = integrate(&s, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap();
    println!("{st:?}");
    assert!(
        st.warnings
            .iter()
            .any(|w| w.contains("dop853") && w.contains("stiff")),
        "{:?}",
        st.warnings
    );
    let st = integrate(&s, &oscillator(), 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap();
    assert!(st.warnings.is_empty());
}

/// Dense output between steps: dopri5's 4th-order interpolant, dop853's 7th-order one and rk4's / newmark's Hermite
/// interpolants against the exact solution on a grid finer than the steps.
#[test]
fn dense_output_between_steps() {
    use whirl_core::solver::Sampler;
    let m = oscillator();
    let cases: Vec<(Box<dyn Solver>, f64)> = vec![
        (
            Box::new(Dopri5Params {
                rtol: 1e-10,
                atol: 1e-12,
                ..Default::default()
            }),
            1e-8,
        ),
        (
            Box::new(Dop853Params {
                rtol: 1e-10,
                atol: 1e-12,
                ..Default::default()
            }),
            1e-9,
        ),
        (Box::new(Rk4Params::new(1e-3)), 1e-9),
        (Box::new(NewmarkParams::new(1e-4)), 1e-6),
    ];
    for (s, tol) in cases {
        let mut grid = Sampler::uniform(0.0, T, 1.234e-4);
        let st = integrate(s.as_ref(), &m, 0.0, &[1.0, 0.0], T, &mut [&mut grid]).unwrap();
        assert_eq!(grid.states.len(), grid.times().len());
        let worst = grid
            .times()
            .iter()
            .zip(&grid.states)
            .map(|(t, x)| (x[0] - m.exact_damped(1.0, 0.0, *t).0).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: {} steps, dense-output error {worst:e}",
            s.name(),
            st.accepted_steps
        );
        assert!(worst < tol, "{}: {worst}", s.name());
    }
}

/// A fixed-step solver that does not say its step count in advance (as an adaptive one): the
/// driver alone must stop it at `max_steps`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct Unannounced {
    step: f64,
    max_steps: u64,
}

struct UnannouncedStepper {
    h: f64,
    t: f64,
    t_prev: f64,
    t_end: f64,
    x: Vec<f64>,
}

impl whirl_core::solver::Stepper for UnannouncedStepper {
    fn step(
        &mut self,
        _: &mut whirl_core::solver::Problem<'_>,
    ) -> whirl_core::Result<whirl_core::solver::Step> {
        self.t_prev = self.t;
        self.t = (self.t + self.h).min(self.t_end);
        Ok(whirl_core::solver::Step::Accepted {
            last: self.t >= self.t_end,
        })
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn state(&self) -> &[f64] {
        &self.x
    }
    fn previous_time(&self) -> f64 {
        self.t_prev
    }
    fn dense_output(&self, _: f64, out: &mut [f64]) {
        out.copy_from_slice(&self.x);
    }
    fn add_stats(&self, _: &mut whirl_core::solver::SolverStats) {}
}

#[typetag::serde(name = "test_unannounced")]
impl Solver for Unannounced {
    fn name(&self) -> &'static str {
        "test_unannounced"
    }
    fn validate(&self, _: &str) -> whirl_core::Result<()> {
        Ok(())
    }
    fn max_steps(&self) -> u64 {
        self.max_steps
    }
    fn start(
        &self,
        _: &mut whirl_core::solver::Problem<'_>,
        t0: f64,
        x0: &[f64],
        t_end: f64,
    ) -> whirl_core::Result<Box<dyn whirl_core::solver::Stepper>> {
        Ok(Box::new(UnannouncedStepper {
            h: self.step,
            t: t0,
            t_prev: t0,
            t_end,
            x: x0.to_vec(),
        }))
    }
    fn describe(&self) -> String {
        "test".into()
    }
    fn clone_box(&self) -> Box<dyn Solver> {
        Box::new(self.clone())
    }
}

#[test]
fn the_driver_stops_every_solver_at_max_steps() {
    let m = oscillator();
    // 1000 steps of 1e-3 s to t = 1 s; allowed 100: stopped at t = 0.1 s, the time named.
    let s = Unannounced {
        step: 1e-3,
        max_steps: 100,
    };
    let (name, t, msg) = solver_err(integrate(&s, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err());
    assert_eq!(name, "test_unannounced");
    assert!((t - 0.1).abs() < 1e-12, "{t}");
    assert!(msg.contains("reached max_steps = 100"), "{msg}");
    // Enough steps: the run completes.
    let s = Unannounced {
        step: 1e-3,
        max_steps: 1000,
    };
    assert!(integrate(&s, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).is_ok());
    // The adaptive solvers have no count of their own (the driver's is Hairer's NMAX): 5 steps
    // do not reach t = 100 s at rtol 1e-9; the error names the time reached, before t_end.
    let adaptive: [(Box<dyn Solver>, &str); 2] = [
        (
            Box::new(Dopri5Params {
                max_steps: 5,
                ..Default::default()
            }),
            "dopri5",
        ),
        (
            Box::new(Dop853Params {
                max_steps: 5,
                ..Default::default()
            }),
            "dop853",
        ),
    ];
    for (s, solver) in adaptive {
        let (name, t, msg) =
            solver_err(integrate(s.as_ref(), &m, 0.0, &[1.0, 0.0], 100.0, &mut []).unwrap_err());
        assert_eq!(name, solver);
        assert!(t > 0.0 && t < 100.0, "{solver}: {t}");
        assert!(msg.contains("reached max_steps = 5"), "{solver}: {msg}");
    }
}

#[test]
fn fixed_step_runs_beyond_max_steps_are_refused_before_they_start() {
    let m = oscillator();
    // rk4 and newmark at 1e-12 s over 3 s: 3e12 steps ran for hours; refused at once.
    let cases: [(Box<dyn Solver>, &str); 2] = [
        (Box::new(Rk4Params::new(1e-12)), "rk4"),
        (Box::new(NewmarkParams::new(1e-12)), "newmark"),
    ];
    for (s, name) in cases {
        let e = integrate(s.as_ref(), &m, 0.0, &[1.0, 0.0], 3.0, &mut []).unwrap_err();
        assert_eq!(
            e.to_string(),
            "solver.step: 3.0e12 steps over 3 s; the limit is solver.max_steps = 1.0e7",
            "{name}"
        );
    }
    // The limit is the config's: 1000 steps of 1e-3 s pass with max_steps = 1000, not 999.
    let ok = Rk4Params {
        max_steps: 1000,
        ..Rk4Params::new(1e-3)
    };
    assert!(integrate(&ok, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).is_ok());
    let tight = NewmarkParams {
        max_steps: 999,
        ..NewmarkParams::new(1e-3)
    };
    let e = integrate(&tight, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err();
    assert!(e.to_string().contains("1.0e3 steps"), "{e}");
    // max_steps = 0 is refused by validation.
    let zero = Rk4Params {
        max_steps: 0,
        ..Rk4Params::new(1e-3)
    };
    let e = integrate(&zero, &m, 0.0, &[1.0, 0.0], 1.0, &mut []).unwrap_err();
    assert!(e.to_string().starts_with("solver.max_steps"), "{e}");
}
