//! The FE rotor on a moving base (issue 14), in the time domain:
//!
//! - a flexible rotor (steel, stepped hollow shaft of 6 elements, two disks, damped bearings,
//!   axial DOFs): the steady harmonic response to a harmonic base motion (harmonic_response's
//!   superposed loads for a base translation; harmonic balance, which keeps the periodic D_b(t),
//!   K_b(t), for a base rotation) against DOPRI5 time integration of the same from rest, once the
//!   transient has decayed;
//! - the stiff-shaft FE rotor of `fe_stiff_shaft_limit.rs` in the rapier cross-check's role: its
//!   time response to the Fig. 11 base rotation equals the rigid rotor's (which the rapier
//!   cross-check confirms, `crosscheck_fig11_base_rotation_y.rs`).

mod fe_common;

use whirl_core::analysis::harmonic::{steady_state, SteadyState};
use whirl_core::solver::{integrate, Observer, Solver};
use whirl_core::{BaseDof, Excitation, Model};
use whirl_models::fe_rotor::{FeRotor, FeRotorConfig};
use whirl_models::BaseHarmonic;
use whirl_solvers::harmonic_balance::{solve, HarmonicBalanceParams};
use whirl_solvers::{Dopri5Params, NewmarkParams};

/// A flexible rotor: 1.5 m steel shaft, 50 mm at the ends and a hollow 80/30 mm middle
/// segment, one element per segment (nodes 0-3); disks at nodes 1 and 2; bearings at the ends
/// (k 2e6 N/m, c 4000 N s/m in x, y, z), soft enough that every mode moves them: the slowest
/// mode (25.6 Hz, zeta 0.064) decays at 10.3 /s, so a transient from rest is below 1e-10 of
/// itself after 2.3 s. Axial DOFs on; the base origin 0.4 m below node 0.
const FLEXIBLE: &str = r#"
speed_rpm = 3000.0
axial = true
base_origin = [0.0, -0.4, 0.0]
material = { density = 7810.0, youngs_modulus = 2.11e11, shear_modulus = 8.12e10 }
[[shaft]]
length = 0.5
outer_diameter = 0.05
[[shaft]]
length = 0.5
outer_diameter = 0.08
inner_diameter = 0.03
[[shaft]]
length = 0.5
outer_diameter = 0.05
[[disks]]
name = "impeller"
node = 1
mass = 20.0
diametral_inertia = 0.12
polar_inertia = 0.22
unbalance = { magnitude = 2.0e-4, angle_deg = 0.0 }
[[disks]]
name = "coupling"
node = 2
mass = 12.0
diametral_inertia = 0.05
polar_inertia = 0.09
[[bearings]]
name = "drive_end"
node = 0
law = { type = "linear", k = [2.0e6, 2.0e6, 2.0e6], c = [4.0e3, 4.0e3, 4.0e3] }
[[bearings]]
name = "free_end"
node = 3
law = { type = "linear", k = [2.0e6, 2.0e6, 2.0e6], c = [4.0e3, 4.0e3, 4.0e3] }
"#;

fn flexible(exc: &[Box<dyn Excitation>]) -> FeRotor {
    let cfg: FeRotorConfig = toml::from_str(FLEXIBLE).unwrap();
    FeRotor::new(&cfg, exc).unwrap()
}

fn base_hz(motion: BaseDof, amplitude: f64, hz: f64, phase: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: None,
        frequency_hz: Some(hz),
        frequency_rpm: None,
        phase,
    })
}

fn dopri5() -> Dopri5Params {
    Dopri5Params {
        rtol: 1e-10,
        atol: 1e-16,
        max_steps: 20_000_000,
        ..Default::default()
    }
}

/// Samples a run at given times and records the largest |q_i(t) - reference_i(t)|.
struct Against<'a> {
    reference: &'a dyn Fn(f64, &mut [f64]),
    times: Vec<f64>,
    next: usize,
    buf: Vec<f64>,
    err: Vec<f64>,
    amp: Vec<f64>,
}

impl Observer for Against<'_> {
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }
    fn sample(&mut self, t: f64, x: &[f64]) {
        self.next += 1;
        (self.reference)(t, &mut self.buf);
        for i in 0..self.buf.len() {
            self.err[i] = self.err[i].max((x[i] - self.buf[i]).abs());
            self.amp[i] = self.amp[i].max(self.buf[i].abs());
        }
    }
}

/// Integrates `model` with `solver` from rest to `t_end` and compares q with `reference` at
/// `samples` uniform times in `[t_from, t_end]`: the largest difference over all DOFs divided by
/// the largest reference amplitude.
fn run_against(
    solver: &dyn Solver,
    model: &dyn Model,
    reference: &dyn Fn(f64, &mut [f64]),
    t_from: f64,
    t_end: f64,
    samples: usize,
) -> f64 {
    let n = model.ndof();
    let dt = (t_end - t_from) / samples as f64;
    let mut obs = Against {
        reference,
        times: (1..=samples).map(|k| t_from + k as f64 * dt).collect(),
        next: 0,
        buf: vec![0.0; n],
        err: vec![0.0; n],
        amp: vec![0.0; n],
    };
    let stats = integrate(
        solver,
        model,
        0.0,
        &vec![0.0; 2 * n],
        t_end,
        &mut [&mut obs],
    )
    .unwrap();
    assert_eq!(obs.next, samples);
    println!(
        "  {} steps ({} rejected), {:.2} s",
        stats.accepted_steps, stats.rejected_steps, stats.wall_time_s
    );
    let amp = obs.amp.iter().fold(0.0f64, |m, v| m.max(*v));
    obs.err.iter().fold(0.0f64, |m, v| m.max(*v)) / amp
}

/// Base translation (y at 37 Hz, z at 23 Hz) with the unbalance at 50 Hz: the time-invariant
/// system's steady state (harmonic_response's superposition of the 1x loads) against DOPRI5
/// (rtol 1e-10) from rest over 2.5 s, compared on the last 0.1 s: within 1e-9 of the largest
/// amplitude (measured 1e-11: the transient has decayed to below 1e-10 by then).
#[test]
fn flexible_rotor_translation_steady_state_equals_time_integration() {
    let exc = [
        base_hz(BaseDof::TranslationY, 5e-5, 37.0, 0.2),
        base_hz(BaseDof::TranslationZ, 3e-5, 23.0, 0.0),
    ];
    let model = flexible(&exc);
    assert!(model.is_time_invariant());
    let ss: SteadyState = steady_state(&model).unwrap();
    assert_eq!(ss.solutions.len(), 3, "unbalance and two base loads");
    let reference = |t: f64, q: &mut [f64]| ss.response(t, q);
    let e = run_against(&dopri5(), &model, &reference, 2.4, 2.5, 400);
    println!("translation: time integration vs steady state, {e:.3e} of the largest amplitude");
    assert!(e < 1e-9, "{e}");
}

/// Base rotation about x (pitch, 1e-3 rad at half the spin frequency, 25 Hz) with the unbalance:
/// harmonic balance (H = 4, the periodic D_b, K_b kept) against DOPRI5 from rest over 2.5 s,
/// the last 0.1 s: within 1e-9 of the largest amplitude (measured 8e-12). The linear steady
/// state without D_b, K_b (harmonic_response) differs from it by a term of the order of the
/// base amplitude (measured 4.3e-4 at 1e-3 rad); at 1e-7 rad without the unbalance the two
/// agree to 1e-6, which checks the harmonic loads of the rotation against the time forcing.
#[test]
fn flexible_rotor_rotation_harmonic_balance_equals_time_integration() {
    let pitch = |amplitude: f64| BaseHarmonic {
        motion: BaseDof::RotationX,
        amplitude,
        frequency_ratio: Some(0.5),
        frequency_hz: None,
        frequency_rpm: None,
        phase: 0.0,
    };
    let exc = [Box::new(pitch(1e-3)) as Box<dyn Excitation>];
    let model = flexible(&exc);
    assert!(!model.is_time_invariant());
    let hb = solve(&model, &HarmonicBalanceParams::new(4)).unwrap();
    let p = &hb.points[0];
    assert!((p.fundamental - model.speed() / 2.0).abs() < 1e-9 * p.fundamental);
    let reference = |t: f64, q: &mut [f64]| p.response(t, q);
    let e = run_against(&dopri5(), &model, &reference, 2.4, 2.5, 400);
    println!("rotation: time integration vs harmonic balance, {e:.3e} of the largest amplitude");
    assert!(e < 1e-9, "{e}");
    let ss = steady_state(&model).unwrap();
    let (mut a, mut b) = (vec![0.0; model.ndof()], vec![0.0; model.ndof()]);
    let (mut d, mut amp) = (0.0f64, 0.0f64);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        p.response(t, &mut a);
        ss.response(t, &mut b);
        for (x, y) in a.iter().zip(&b) {
            d = d.max((x - y).abs());
            amp = amp.max(x.abs());
        }
    }
    println!(
        "rotation: harmonic_response (D_b, K_b dropped) vs harmonic balance, {:.3e}",
        d / amp
    );
    // D_b, K_b matter (harmonic balance keeps them) and are of the order of the base amplitude.
    assert!(d / amp > 1e-5 && d / amp < 1e-2, "{}", d / amp);
    // At 1e-7 rad, without the unbalance, D_b and K_b are negligible: harmonic_response's
    // superposed 0x, 1x, 2x loads (`harmonic_loads_into`) give harmonic balance's response.
    let small_exc = [Box::new(pitch(1e-7)) as Box<dyn Excitation>];
    let mut small = flexible(&small_exc);
    small
        .set_parameter("disks[0].unbalance_magnitude", 0.0)
        .unwrap();
    let hb = solve(&small, &HarmonicBalanceParams::new(4)).unwrap();
    let p = &hb.points[0];
    let ss = steady_state(&small).unwrap();
    let (mut d, mut amp) = (0.0f64, 0.0f64);
    for k in 0..200 {
        let t = k as f64 * 2e-4;
        p.response(t, &mut a);
        ss.response(t, &mut b);
        for (x, y) in a.iter().zip(&b) {
            d = d.max((x - y).abs());
            amp = amp.max(x.abs());
        }
    }
    println!(
        "rotation 1e-7 rad: harmonic_response vs harmonic balance, {:.3e}",
        d / amp
    );
    assert!(d / amp < 1e-6, "{}", d / amp);
}

/// The stiff-shaft FE rotor (`fe_common::TABLE3_SHAFT`: a 0.8 / 0.77 m tube, E = 200 x steel's,
/// 3e-5 of the mass in the shaft) at the rapier Fig. 11 setting
/// (`examples/crosscheck_fig11_base_rotation_y.toml`: unbalance and a base rotation about Y of
/// 1e-4 rad at half the spin, 1000 rpm, zeta 0.005), from rest over 0.5 s: its disk (x, y, z,
/// theta_x, theta_y) follows the rigid rotor's, which the rapier cross-check confirms. Newmark
/// (average acceleration, 1e-5 s) for both, since the stiff shaft's own modes rule out an
/// explicit integrator: the two agree to 1e-6 of the largest disk amplitude (translations and
/// tilts each against their own; measured 4.3e-7); against the rigid rotor's DOPRI5 reference
/// (rtol 1e-10) the FE Newmark run is off by Newmark's own phase error, as the rigid rotor's
/// Newmark run is (both measured 3e-6), bounded at 1e-5.
#[test]
fn stiff_shaft_time_response_to_base_rotation_equals_the_rigid_rotor() {
    let exc = [Box::new(BaseHarmonic {
        motion: BaseDof::RotationY,
        amplitude: 1e-4,
        frequency_ratio: Some(0.5),
        frequency_hz: None,
        frequency_rpm: None,
        phase: 0.0,
    }) as Box<dyn Excitation>];
    let fe = fe_common::stiff_fe(fe_common::TABLE3_SHAFT, 1000.0, 0.005, [0.0; 3], &exc);
    let rigid = fe_common::rigid(1000.0, 0.005, [0.0; 3], &exc);
    let map = fe_common::disk_dofs(&fe);
    let t_end = 0.5;
    let times: Vec<f64> = (1..=500).map(|k| k as f64 * 1e-3).collect();
    let newmark = NewmarkParams::new(1e-5);
    let hist = |solver: &dyn Solver, m: &dyn Model, dofs: &[usize]| {
        let mut rec = Record {
            times: times.clone(),
            dofs: dofs.to_vec(),
            out: Vec::new(),
        };
        let n = m.ndof();
        integrate(solver, m, 0.0, &vec![0.0; 2 * n], t_end, &mut [&mut rec]).unwrap();
        rec.out
    };
    let f = hist(&newmark, &fe, &map);
    let r = hist(&newmark, rigid.as_ref(), &[0, 1, 2, 3, 4]);
    let r_ref = hist(&dopri5(), rigid.as_ref(), &[0, 1, 2, 3, 4]);
    let diff = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        let mut per = [0.0f64; 5];
        let mut amp = [0.0f64; 5];
        for (x, y) in a.iter().zip(b) {
            for i in 0..5 {
                per[i] = per[i].max((x[i] - y[i]).abs());
                amp[i] = amp[i].max(y[i].abs());
            }
        }
        // Translations and tilts separately, each against its largest amplitude.
        let t = per[..3].iter().fold(0.0f64, |m, v| m.max(*v))
            / amp[..3].iter().fold(0.0f64, |m, v| m.max(*v));
        let r = per[3..].iter().fold(0.0f64, |m, v| m.max(*v))
            / amp[3..].iter().fold(0.0f64, |m, v| m.max(*v));
        t.max(r)
    };
    let same_solver = diff(&f, &r);
    let against_ref = diff(&f, &r_ref);
    let rigid_newmark = diff(&r, &r_ref);
    println!(
        "stiff shaft vs rigid, both Newmark 1e-5 s: {same_solver:.3e}; FE Newmark vs rigid DOPRI5: \
         {against_ref:.3e} (rigid Newmark vs rigid DOPRI5: {rigid_newmark:.3e})"
    );
    assert!(same_solver < 1e-6, "{same_solver}");
    assert!(against_ref < 1e-5, "{against_ref}");
}

/// Records the chosen DOFs at the given times.
struct Record {
    times: Vec<f64>,
    dofs: Vec<usize>,
    out: Vec<Vec<f64>>,
}

impl Observer for Record {
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.out.len()).copied()
    }
    fn sample(&mut self, _t: f64, x: &[f64]) {
        self.out.push(self.dofs.iter().map(|&i| x[i]).collect());
    }
}
