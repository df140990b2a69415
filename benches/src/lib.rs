//! Shared setup for the criterion benchmarks in `benches/benches/` (built outside the timed
//! closures) and the side-by-side comparisons with peer tools (`benches/scipy/`).

use whirl_core::{units, Model};
use whirl_validation::paper;

/// The paper's Table 1 rotor, undamped, at rest (the Campbell benchmark sweeps its speed).
pub fn campbell_rotor() -> Box<dyn Model> {
    paper::table1_rotor(0.0, 0.0, &[]).expect("Table 1 rotor")
}

/// Speeds 0..=1300 rpm at 1 rpm (1301 eigenproblems), rad/s.
pub fn campbell_speeds() -> Vec<f64> {
    (0..=1300).map(|r| units::rpm_to_rad_s(r as f64)).collect()
}

/// The Fig. 7 sweep setup: the rotor with a base translation X, zeta = 0.001; frequencies
/// 1..60 Hz at 0.01 Hz (5901) and six speeds, all rad/s.
pub fn fig7_setup() -> (Box<dyn Model>, Vec<f64>, Vec<f64>) {
    let exc = paper::base_excitation(whirl_core::BaseDof::TranslationX, 2e-4, 0.5);
    let model = paper::table1_rotor(1000.0, 0.001, &[exc]).expect("Table 1 rotor");
    let freqs = (0..=5900)
        .map(|k| units::hz_to_rad_s(1.0 + 0.01 * k as f64))
        .collect();
    let speeds = [0.0, 100.0, 300.0, 500.0, 1000.0, 1300.0]
        .iter()
        .map(|&r| units::rpm_to_rad_s(r))
        .collect();
    (model, freqs, speeds)
}

/// The Fig. 14 integration span (s) of every time-domain benchmark.
pub const FIG14_T_END: f64 = 2.0;

/// The Fig. 14 case (cubic bearings K1 = 1e8, K3 = 1e16, zeta 0.005, unbalance, 1000 rpm),
/// the model of `benches/scipy/fig14.py`.
pub fn fig14_model() -> Box<dyn Model> {
    whirl_validation::time_domain::fig14().expect("Fig. 14 rotor")
}

/// DOPRI5 at the tolerances, rtol 1e-9, atol 1e-12 (those of `fig14.py`).
pub fn fig14_dopri5() -> whirl_solvers::Dopri5Params {
    whirl_solvers::Dopri5Params {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    }
}

/// DOP853 at the same tolerances, rtol 1e-9, atol 1e-12 (those of `fig14.py`, the step-control
/// defaults of `dop853.f`).
pub fn fig14_dop853() -> whirl_solvers::Dop853Params {
    whirl_solvers::Dop853Params {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    }
}

/// The RK4 step (s) at which RK4's error on the Fig. 14 run matches DOPRI5's at rtol 1e-9 /
/// atol 1e-12 (measured by `cargo run --release -p whirl-benches --example fig14_accuracy`).
pub const FIG14_RK4_STEP: f64 = RK4_STEP;
/// The Newmark (average acceleration) step (s) matching the same accuracy (same measurement).
pub const FIG14_NEWMARK_STEP: f64 = NEWMARK_STEP;

const RK4_STEP: f64 = 5.0e-5;
const NEWMARK_STEP: f64 = 2.0e-7;

/// One Fig. 14 run with `solver`: from rest to [`FIG14_T_END`], no observers.
pub fn fig14_run(
    solver: &dyn whirl_core::solver::Solver,
    model: &dyn Model,
) -> whirl_core::solver::SolverStats {
    whirl_core::solver::integrate(solver, model, 0.0, &[0.0; 10], FIG14_T_END, &mut [])
        .expect("the Fig. 14 run")
}

/// A state in the Fig. 14 steady state's range (displacements ~1e-5 m, velocities ~1e-3 m/s),
/// for timing the right-hand side alone.
pub fn fig14_typical_state() -> Vec<f64> {
    vec![
        1.2e-5, -0.8e-5, 1e-7, 2e-6, -3e-6, 1.3e-3, 0.9e-3, 1e-5, 2e-4, -1e-4,
    ]
}

/// The steady-state span (s) of the time-marching comparison of the fold curve: the axial
/// mode (zeta 0.005, ~30 Hz) decays as exp(-0.94 t), below 1e-6 of the start after 15 s.
pub const FOLD_STEADY_STATE_T: f64 = 15.0;

/// Every this many points of the HB fold curve is time-marched (`benches/hb_fold.rs`, the
/// `hb_fold_instructions` example's `march` mode); `benches/compare.sh` scales to the curve.
pub const FOLD_MARCH_STRIDE: usize = 20;

/// Time-marches the fold case at base frequency `hz` from rest to [`FOLD_STEADY_STATE_T`]
/// with DOPRI5 (rtol 1e-9, atol 1e-12) and returns the z amplitude over the last period.
pub fn fold_time_march(model: &dyn Model, hz: f64) -> f64 {
    use whirl_core::solver::{integrate, Observer};
    struct Peak {
        from: f64,
        zmax: f64,
    }
    impl Observer for Peak {
        fn accepted(&mut self, _t_prev: f64, t: f64, x: &[f64]) {
            if t >= self.from {
                self.zmax = self.zmax.max(x[2].abs());
            }
        }
    }
    let mut peak = Peak {
        from: FOLD_STEADY_STATE_T - 1.0 / hz,
        zmax: 0.0,
    };
    integrate(
        &fig14_dopri5(),
        model,
        0.0,
        &[0.0; 10],
        FOLD_STEADY_STATE_T,
        &mut [&mut peak],
    )
    .expect("fold time-marching");
    peak.zmax
}

/// The state vector `ode_solvers` integrates for the rigid rotor: `[q, q']`, 10 entries.
pub type OdeSolversState = ode_solvers::SVector<f64, 10>;

/// `ode_solvers`' view of whirl's right-hand side (`Problem::rhs`), for the side-by-side runs.
pub struct OdeSolversRhs<'a>(pub std::cell::RefCell<whirl_core::solver::Problem<'a>>);

impl ode_solvers::System<f64, OdeSolversState> for OdeSolversRhs<'_> {
    fn system(&self, t: f64, y: &OdeSolversState, dy: &mut OdeSolversState) {
        self.0
            .borrow_mut()
            .rhs(t, y.as_slice(), dy.as_mut_slice())
            .expect("finite right-hand side");
    }
}

/// `ode_solvers`' Dopri5 on the Fig. 14 run: from rest to [`FIG14_T_END`], rtol 1e-9,
/// atol 1e-12 (the tolerances of [`fig14_dopri5`]), output at the end only.
pub fn fig14_ode_solvers(
    model: &dyn Model,
) -> ode_solvers::Dopri5<f64, OdeSolversState, OdeSolversRhs<'_>> {
    let rhs = OdeSolversRhs(std::cell::RefCell::new(
        whirl_core::solver::Problem::new(model).expect("problem"),
    ));
    ode_solvers::Dopri5::new(
        rhs,
        0.0,
        FIG14_T_END,
        FIG14_T_END,
        OdeSolversState::zeros(),
        1e-9,
        1e-12,
    )
}

/// The bare eigenvalue loop of the Campbell diagram, the reference of `campbell_1301_speeds`:
/// per speed the model at that speed, its matrices, `A = [[0, I], [-M^-1 K, -M^-1 G]]` and its
/// eigenvalues by the small kernel (no eigenvectors, no whirl, no sorting, no tracking), one
/// thread. Returns the sum of the positive imaginary parts (so nothing is optimised away).
pub fn bare_campbell_eigenvalues(model: &dyn Model, speeds: &[f64]) -> f64 {
    use faer::Mat;
    use whirl_core::analysis::small_eigen::eigenvalues_in_place;
    use whirl_core::solver::lu::{lu_factor_in_place, lu_solve_in_place};
    let n = model.ndof();
    let n2 = 2 * n;
    let (mut m, mut g, mut k) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    let (mut m_lu, mut piv, mut col) = (vec![0.0; n * n], vec![0; n], vec![0.0; n]);
    let (mut a, mut wr, mut wi) = (vec![0.0; n2 * n2], vec![0.0; n2], vec![0.0; n2]);
    let mut sum = 0.0;
    for &w in speeds {
        let at = model.at_speed(w);
        at.mass(0.0, m.as_mut());
        at.gyroscopic(0.0, g.as_mut());
        at.stiffness(0.0, k.as_mut());
        for i in 0..n {
            for j in 0..n {
                m_lu[i * n + j] = m[(i, j)];
            }
        }
        lu_factor_in_place(&mut m_lu, n, &mut piv).expect("M regular");
        a.fill(0.0);
        for i in 0..n {
            a[i * n2 + n + i] = 1.0;
        }
        for (b, off) in [(&k, 0), (&g, n)] {
            for j in 0..n {
                for i in 0..n {
                    col[i] = b[(i, j)];
                }
                lu_solve_in_place(&m_lu, n, &piv, &mut col);
                for i in 0..n {
                    a[(n + i) * n2 + off + j] = -col[i];
                }
            }
        }
        eigenvalues_in_place(&mut a, n2, &mut wr, &mut wi).expect("QR converges");
        sum += wi.iter().filter(|v| **v > 0.0).sum::<f64>();
    }
    sum
}

/// Time-marches a model from rest with DOPRI5 (rtol 1e-9, atol 1e-12) to [`FE_STEADY_STATE_T`]
/// and returns the largest |q_0| over the last revolution of its spin (the steady state of
/// the FE benches, `benches/benches/fe_hb.rs`).
pub fn fe_time_march(model: &dyn Model) -> f64 {
    use whirl_core::solver::{integrate, Observer};
    struct Peak {
        from: f64,
        max: f64,
    }
    impl Observer for Peak {
        fn accepted(&mut self, _t_prev: f64, t: f64, x: &[f64]) {
            if t >= self.from {
                self.max = self.max.max(x[0].abs());
            }
        }
    }
    let period = 2.0 * std::f64::consts::PI / model.speed().abs();
    let mut peak = Peak {
        from: FE_STEADY_STATE_T - period,
        max: 0.0,
    };
    let x0 = vec![0.0; 2 * model.ndof()];
    integrate(
        &fig14_dopri5(),
        model,
        0.0,
        &x0,
        FE_STEADY_STATE_T,
        &mut [&mut peak],
    )
    .expect("FE time-marching");
    peak.max
}

/// Time to steady state of the FE benches (s): the first bending mode's decay time constant is
/// about 0.2 s (zeta near 2 % at 40 Hz), so 3 s leaves a transient below 1e-6 of the start.
pub const FE_STEADY_STATE_T: f64 = 3.0;
