//! The harmonic-balance residual's derivatives against central differences, on the model that
//! exercises every part of the residual: the Table 1 rotor on cubic bearings (K1 = 1e8 N/m,
//! K3 = 1e16 N/m^3, nonlinear), spinning at 870 rpm, under base rotation about Y at 290 rpm
//! with th0 = 2 pi / 3600 (time-varying D_b(t), K_b(t) through AFT; the fundamental is the
//! base frequency, the eccentricity zero).

use whirl_core::faer::Mat;
use whirl_core::{BaseDof, Excitation, ModelConfig};
use whirl_solvers::harmonic_balance::aft::{Basis, HbSystem};
use whirl_solvers::harmonic_balance::continuation::{
    ExcitationFrequencyFamily, ParameterFamily, Tracker,
};
use whirl_solvers::harmonic_balance::{default_samples, fundamental};
use whirl_validation::hb_cases::{base_rpm, cubic_config, FIG10_THETA0};

const H: usize = 5;

fn config() -> (whirl_models::RigidRotorConfig, Vec<Box<dyn Excitation>>) {
    let mut c = cubic_config(1e8, 1e16);
    c.eccentricity = [0.0, 0.0];
    c.damping_ratio = Some(0.005);
    c.speed_rpm = 870.0;
    (c, vec![base_rpm(BaseDof::RotationY, FIG10_THETA0, 290.0)])
}

/// splitmix64: a seeded uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Random coefficients: translations up to 1e-5 m (the cubic term 3 K3 q^2 is then up to 3x
/// K1), rotations up to 1e-5 rad, every harmonic.
fn random_point(rng: &mut Rng, n: usize) -> Vec<f64> {
    (0..n * (2 * H + 1)).map(|_| rng.next() * 1e-5).collect()
}

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|x| x * x).sum::<f64>().sqrt()
}

/// dR/dx from [`HbSystem::residual_jacobian`] (linear, time-varying and nonlinear parts by
/// AFT) against central differences `(R(x + h e_j) - R(x - h e_j)) / 2h`, h = 1e-4 of the
/// point's scale 1e-5, at 5 seeded random points: every column to 1e-6 of its norm. The
/// residual is cubic in x, so the central difference's error is exactly `h^2 R'''/6`: ~1e-8 of
/// the cubic part's column, with round-off ~1e-16 ||R|| / h ~ 1e-11 (measured worst: printed).
#[test]
fn jacobian_equals_central_differences() {
    let (c, exc) = config();
    let model = c.build(&exc).unwrap();
    let f =
        fundamental::fundamental(&fundamental::sources(model.as_ref()).unwrap(), None, 16).unwrap();
    assert!(!model.is_time_invariant() && !model.is_linear());
    let samples = default_samples(model.as_ref(), H, f.omega);
    let mut sys = HbSystem::new(Basis::new(H, samples), model, f.omega);
    let nd = sys.size();
    let mut rng = Rng(12);
    let mut worst: f64 = 0.0;
    for _ in 0..5 {
        let x = random_point(&mut rng, sys.ndof());
        let mut r = vec![0.0; nd];
        let mut jac = Mat::<f64>::zeros(nd, nd);
        sys.residual_jacobian(&x, &mut r, jac.as_mut());
        let (mut rp, mut rm) = (vec![0.0; nd], vec![0.0; nd]);
        for j in 0..nd {
            let h = 1e-4 * 1e-5;
            let mut xp = x.clone();
            xp[j] += h;
            sys.residual(&xp, &mut rp);
            xp[j] = x[j] - h;
            sys.residual(&xp, &mut rm);
            let col = norm((0..nd).map(|i| jac[(i, j)]));
            let err = norm((0..nd).map(|i| (rp[i] - rm[i]) / (2.0 * h) - jac[(i, j)]));
            assert!(col > 0.0);
            worst = worst.max(err / col);
            assert!(err <= 1e-6 * col, "column {j}: {:e} relative", err / col);
        }
    }
    println!("dR/dx: worst column relative error {worst:.2e} ({nd} unknowns, samples {samples})");
}

/// dR/dlambda, lambda the base frequency, as the continuation's bordered matrix takes it
/// ([`Tracker::parameter_derivative`]: a forward difference through the in-place parameter
/// move, `Model::set_excitation_frequency` with `P F` from the harmonic loads) against central
/// differences through models rebuilt from the config at lambda +- h (h = 1e-4 lambda:
/// truncation ~1e-8 relative), at the same 5 seeded random points: to 1e-6 of the norm.
#[test]
fn parameter_derivative_equals_central_differences() {
    let (c, exc) = config();
    let model = c.build(&exc).unwrap();
    let family = ExcitationFrequencyFamily {
        config: &c,
        excitations: &exc,
        index: 0,
        speed: model.speed(),
    };
    let f =
        fundamental::fundamental(&fundamental::sources(model.as_ref()).unwrap(), None, 16).unwrap();
    let lambda = f.omega;
    let samples = default_samples(model.as_ref(), H, f.omega);
    let basis = Basis::new(H, samples);
    let rebuilt = |l: f64, x: &[f64], r: &mut [f64]| {
        let m = family.at(l).unwrap();
        let w = fundamental::locked_fundamental(&fundamental::sources(m.as_ref()).unwrap(), &f)
            .unwrap()
            .omega;
        assert!(
            (w - l).abs() <= 1e-14 * l,
            "the fundamental is the base frequency"
        );
        HbSystem::new(basis.clone(), m, w).residual(x, r);
    };
    let mut tr = Tracker::new(
        &family,
        f.clone(),
        HbSystem::new(basis.clone(), model, lambda),
        lambda,
    );
    let nd = tr.sys.size();
    let mut rng = Rng(12);
    let mut worst: f64 = 0.0;
    for _ in 0..5 {
        let x = random_point(&mut rng, tr.sys.ndof());
        let mut r = vec![0.0; nd];
        tr.set(lambda).unwrap();
        tr.sys.residual(&x, &mut r);
        let mut d = vec![0.0; nd];
        tr.parameter_derivative(&x, lambda, lambda, &r, &mut d)
            .unwrap();
        let h = 1e-4 * lambda;
        let (mut rp, mut rm) = (vec![0.0; nd], vec![0.0; nd]);
        rebuilt(lambda + h, &x, &mut rp);
        rebuilt(lambda - h, &x, &mut rm);
        let fd: Vec<f64> = (0..nd).map(|i| (rp[i] - rm[i]) / (2.0 * h)).collect();
        let err = norm(fd.iter().zip(&d).map(|(a, b)| a - b));
        let size = norm(fd.iter().copied());
        worst = worst.max(err / size);
        assert!(err <= 1e-6 * size, "{:e} relative", err / size);
    }
    println!("dR/dlambda: worst relative error {worst:.2e}");
}
