//! Passing a critical speed at a constant angular acceleration (Lewis 1932): whirl's run-up
//! (the `SpeedVarying` wrapper: the tangential unbalance load m e Omega', the spin angle as
//! the integral of Omega) of a Jeffcott rotor against
//!
//! - an independent scipy integration of the dimensionless Jeffcott run-up
//!   (validation/data/run_up/jeffcott_run_up.py, its output reference.csv): the peak orbit
//!   radius to 1e-4 relative (measured at most 5e-6; flipping the sign of the tangential load
//!   m e Omega' moves the eta = 1e-2 peak by 4.3e-4, so the check sees it) and the speed at the
//!   peak to 1e-3 omega_n (the sample at the peak: 64 samples per period);
//! - the near-resonance asymptotics of Lewis's solution (validation/data/run_up/README.md):
//!   the peak ratio A_max / A_steady = R(kappa), kappa = zeta sqrt(pi / eta), and the peak speed
//!   1 + u* sqrt(pi eta), within their accuracy: O(sqrt(eta)) on the ratio (tolerance 1.2
//!   sqrt(eta) relative, 3.8 % at eta = 1e-3; the scipy table's deviations are 0.3 to 0.65
//!   sqrt(eta)), O(eta + zeta^2) on the peak speed (tolerance 1.5 eta + 1.2 zeta^2: the
//!   asymptotics take the forcing Omega^2 as omega_n^2 and so miss the steady peak's own shift
//!   1 / sqrt(1 - 2 zeta^2) - 1 ~ zeta^2);
//! - their limits: a slow ramp (kappa >> 1) gives the steady peak (ratio within 1/kappa^2 of 1),
//!   a fast one a lower peak that comes later (the ratio falls and the delay grows with eta).

use whirl_core::faer::MatMut;
use whirl_core::model::{OutputPoint, Rotor, WhirlPair};
use whirl_core::run_up::{run_up, RunUpParams, RunUpStart};
use whirl_core::speed_profile::SpeedProfile;
use whirl_core::{units, HarmonicLoad, LoadList, Model, Result};

/// The Jeffcott (Laval) rotor: a disk of mass m on a massless shaft of stiffness k, viscous
/// damping c, unbalance m e; no gyroscopic effect.
#[derive(Clone, Debug)]
struct Jeffcott {
    names: Vec<String>,
    m: f64,
    k: f64,
    c: f64,
    e: f64,
    speed: f64,
}

const OMEGA_N: f64 = 100.0;
const ECC: f64 = 1.0e-4;

fn jeffcott(zeta: f64) -> Jeffcott {
    Jeffcott {
        names: vec!["x".into(), "y".into()],
        m: 1.0,
        k: OMEGA_N * OMEGA_N,
        c: 2.0 * zeta * OMEGA_N,
        e: ECC,
        speed: 50.0,
    }
}

fn diag(v: f64, mut out: MatMut<'_, f64>) {
    out.fill(0.0);
    out[(0, 0)] = v;
    out[(1, 1)] = v;
}

impl Model for Jeffcott {
    fn dof_names(&self) -> &[String] {
        &self.names
    }
    fn mass(&self, _t: f64, out: MatMut<'_, f64>) {
        diag(self.m, out)
    }
    fn damping(&self, _t: f64, out: MatMut<'_, f64>) {
        diag(self.c, out)
    }
    fn stiffness(&self, _t: f64, out: MatMut<'_, f64>) {
        diag(self.k, out)
    }
    /// m e Omega^2 (cos Omega t, sin Omega t) at constant speed.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        let f = self.m * self.e * self.speed * self.speed;
        out[0] = f * (self.speed * t).cos();
        out[1] = f * (self.speed * t).sin();
    }
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        let mut list = LoadList::new(out, 2);
        let l = list.push("unbalance", 1, self.speed);
        self.unbalance_load_into(self.speed, &mut l.fc, &mut l.fs);
        list.finish();
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn rotor(&self) -> Option<&dyn Rotor> {
        Some(self)
    }
    fn output_points(&self) -> Vec<OutputPoint> {
        vec![OutputPoint {
            name: "disk".into(),
            x_row: vec![1.0, 0.0],
            y_row: vec![0.0, 1.0],
        }]
    }
}

impl Rotor for Jeffcott {
    fn spin_speed(&self) -> f64 {
        self.speed
    }
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        Box::new(Jeffcott {
            speed,
            ..self.clone()
        })
    }
    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        vec![WhirlPair {
            u: 0,
            v: 1,
            v_sign: 1.0,
        }]
    }
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        let f = self.m * self.e * speed * speed;
        fc.copy_from_slice(&[f, 0.0]);
        fs.copy_from_slice(&[0.0, f]);
        true
    }
}

/// One row of reference.csv.
#[derive(Debug)]
struct Reference {
    zeta: f64,
    eta: f64,
    kappa: f64,
    peak_over_e: f64,
    nu_peak: f64,
    /// A_max / A_steady by the asymptotics (for zeta = 0: A_max / e).
    asymptotic: f64,
    nu_peak_asymptotic: f64,
}

fn references() -> Vec<Reference> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/run_up/reference.csv");
    let text = std::fs::read_to_string(path).expect("reference.csv");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Reference {
                zeta: v[0],
                eta: v[1],
                kappa: v[2],
                peak_over_e: v[3],
                nu_peak: v[4],
                asymptotic: v[6],
                nu_peak_asymptotic: v[7],
            }
        })
        .collect()
}

/// The run-up of the Jeffcott rotor from rest at 0 rpm to 1.6 omega_n at eta omega_n^2:
/// (max orbit radius / e, speed ratio at that maximum).
fn simulate(zeta: f64, eta: f64) -> (f64, f64) {
    let alpha = eta * OMEGA_N * OMEGA_N;
    let top = 1.6 * OMEGA_N;
    let t_end = top / alpha;
    let params = RunUpParams {
        speed_profile: SpeedProfile::Linear {
            from_rpm: 0.0,
            to_rpm: units::rad_s_to_rpm(top),
            t_start: 0.0,
            t_end,
        },
        t_end,
        // 64 samples per natural period.
        output_step: 2.0 * std::f64::consts::PI / OMEGA_N / 64.0,
        initial_state: RunUpStart::Rest,
        solver: Box::new(whirl_solvers::Dopri5Params {
            rtol: 1e-9,
            atol: 1e-14,
            max_steps: 10_000_000,
            ..Default::default()
        }),
        revolutions: 8,
        waterfall_spectra: 10,
    };
    let r = run_up(&jeffcott(zeta), &params).unwrap();
    let (mut best, mut at) = (0.0, 0.0);
    for (x, w) in r.states.iter().zip(&r.speed) {
        let radius = x[0].hypot(x[1]);
        if radius > best {
            best = radius;
            at = *w;
        }
    }
    (best / ECC, at / OMEGA_N)
}

#[test]
fn run_up_peak_against_scipy_and_lewis_asymptotics() {
    let refs = references();
    assert!(refs.len() >= 6, "reference.csv has {} rows", refs.len());
    let mut ratios = Vec::new();
    for r in &refs {
        let (peak, nu) = simulate(r.zeta, r.eta);
        // Against the independent scipy integration of the same equations.
        let rel = (peak - r.peak_over_e).abs() / r.peak_over_e;
        println!(
            "zeta {} eta {:e} kappa {:.3}: peak/e {peak:.5} (scipy {:.5}, rel {rel:.2e}), nu_peak {nu:.5} (scipy {:.5})",
            r.zeta, r.eta, r.kappa, r.peak_over_e, r.nu_peak
        );
        assert!(rel < 1e-4, "{r:?}: whirl {peak}");
        assert!((nu - r.nu_peak).abs() < 1e-3, "{r:?}: whirl nu {nu}");
        // Against the asymptotics, within their O(sqrt(eta)) accuracy.
        let measured = if r.zeta == 0.0 {
            peak
        } else {
            peak * 2.0 * r.zeta * (1.0 - r.zeta * r.zeta).sqrt()
        };
        let rel_a = (measured - r.asymptotic).abs() / r.asymptotic;
        println!(
            "   ratio {measured:.5} vs asymptotic {:.5} (rel {rel_a:.2e}, tolerance {:.2e}); nu_peak vs asymptotic {:.5}",
            r.asymptotic,
            1.2 * r.eta.sqrt(),
            r.nu_peak_asymptotic
        );
        assert!(rel_a < 1.2 * r.eta.sqrt(), "{r:?}: measured {measured}");
        assert!(
            (nu - r.nu_peak_asymptotic).abs() < 1.5 * r.eta + 1.2 * r.zeta * r.zeta,
            "{r:?}: nu {nu}"
        );
        ratios.push((r.zeta, r.eta, measured, nu));
    }
    // Lewis's trend at one damping: a faster ramp lowers the peak and delays it.
    let at = |z: f64| {
        let mut v: Vec<_> = ratios.iter().filter(|r| r.0 == z).copied().collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v
    };
    let z05 = at(0.05);
    assert!(z05.len() >= 3);
    for w in z05.windows(2) {
        assert!(w[1].2 < w[0].2 && w[1].3 > w[0].3, "{w:?}");
    }
    // The slowest ramp of zeta = 0.05 (kappa = 8.9) is within 1/kappa^2 of the steady peak.
    let slow = z05[0];
    let kappa = 0.05 * (std::f64::consts::PI / slow.1).sqrt();
    assert!((1.0 - slow.2).abs() < 1.0 / (kappa * kappa), "{slow:?}");
}
