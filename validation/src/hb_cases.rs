//! The harmonic-balance cases (issue 4) on the paper's Table 1 rotor: builders shared by the
//! tests in `validation/tests/hb_*.rs`, the examples `examples/hb_*.toml` and the benchmark.

use crate::paper::{table1_config, table1_rotor};
use whirl_core::{BaseDof, Excitation, Model, ModelConfig, Result};
use whirl_models::BaseHarmonic;

/// Harmonic base motion on `motion` with amplitude `amplitude` (m or rad) at `frequency_rpm`.
pub fn base_rpm(motion: BaseDof, amplitude: f64, frequency_rpm: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: None,
        frequency_hz: None,
        frequency_rpm: Some(frequency_rpm),
        phase: 0.0,
    })
}

/// Harmonic base motion at `frequency_hz`.
pub fn base_hz(motion: BaseDof, amplitude: f64, frequency_hz: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: None,
        frequency_hz: Some(frequency_hz),
        frequency_rpm: None,
        phase: 0.0,
    })
}

/// Fig. 10 base rotation amplitude th0 = 2 pi / 3600 rad.
pub const FIG10_THETA0: f64 = 2.0 * std::f64::consts::PI / 3600.0;

/// Fig. 10: spin 870 rpm, base rotation about Y at 290 rpm with th0 = 2 pi / 3600, zeta 0.005;
/// `unbalance` keeps the Table 1 eccentricity (1e-4 m each), otherwise it is zero (fundamental
/// = wb either way: the unbalance is at 3 wb).
pub fn fig10_rotor(unbalance: bool) -> Result<Box<dyn Model>> {
    let mut c = table1_config();
    c.speed_rpm = 870.0;
    c.damping_ratio = Some(0.005);
    if !unbalance {
        c.eccentricity = [0.0, 0.0];
    }
    c.build(&[base_rpm(BaseDof::RotationY, FIG10_THETA0, 290.0)])
}

/// The Table 1 rotor with cubic bearings `k1`, `k3` on all three axes (spec section 2).
pub fn cubic_config(k1: f64, k3: f64) -> whirl_models::RigidRotorConfig {
    let src = crate::paper::TABLE1_MODEL.replace(
        "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }",
        &format!("law = {{ type = \"cubic\", k1 = [{k1:e}, {k1:e}, {k1:e}], k3 = [{k3:e}, {k3:e}, {k3:e}] }}"),
    );
    toml::from_str(&src).expect("the cubic Table 1 config parses")
}

/// Fig. 14: K1 = 1e8, K3 = 1e16, zeta 0.005, unbalance (Table 1), 1000 rpm.
pub fn fig14_rotor() -> Result<Box<dyn Model>> {
    let mut c = cubic_config(1e8, 1e16);
    c.damping_ratio = Some(0.005);
    c.speed_rpm = 1000.0;
    c.build(&[])
}

/// The fold curve's continuation: H = 5, excitation frequency 25 -> 40 Hz, step 0.1 Hz (at most
/// 0.5 Hz), with or without Hill stability (the test and the benchmark share it).
pub fn fold_params(stability: bool) -> whirl_solvers::harmonic_balance::HarmonicBalanceParams {
    use whirl_solvers::harmonic_balance::{
        ContinuationParameter, ContinuationParams, HarmonicBalanceParams,
    };
    HarmonicBalanceParams {
        stability,
        continuation: Some(ContinuationParams {
            parameter: ContinuationParameter::ExcitationFrequency,
            excitation: 0,
            start: 25.0,
            stop: 40.0,
            step: 0.1,
            min_step: None,
            max_step: Some(0.5),
            max_points: 2000,
            corrector_iterations: 10,
        }),
        ..HarmonicBalanceParams::new(5)
    }
}

/// The fold case: cubic bearings K1 = 1e8, K3 = 1e16 (per bearing and axis), zeta 0.005, no
/// unbalance, 1000 rpm, base translation along Z with X0 = [`FOLD_X0`] at 25 Hz (the frequency is
/// the continuation parameter). The axial mode is a single-DOF Duffing oscillator:
/// `m z'' + c z' + 2 aK z + 2 K3 z^3 = m X0 wb^2 sin(wb t)`, linear natural frequency
/// fa = 29.89 Hz, and the response bends to the right with two turning points.
pub fn fold_config() -> (whirl_models::RigidRotorConfig, Vec<Box<dyn Excitation>>) {
    let mut c = cubic_config(1e8, 1e16);
    c.eccentricity = [0.0, 0.0];
    c.damping_ratio = Some(0.005);
    c.speed_rpm = 1000.0;
    (c, vec![base_hz(BaseDof::TranslationZ, FOLD_X0, 25.0)])
}

/// The fold case's base amplitude (m).
pub const FOLD_X0: f64 = 1.0e-6;

/// The single-DOF Duffing backbone of the axial mode: `w^2 = w0^2 + (3/4) k3_eff a^2 / m_eff`
/// with `m_eff = m`, `k3_eff = 2 K3` (both bearings), `w0^2 = 2 aK / m`; returns w (rad/s) at
/// first-harmonic amplitude `a` (m).
pub fn fold_backbone(a: f64) -> f64 {
    let (m, k, k3) = (5670.0, 2.0e8, 2.0e16);
    (k / m + 0.75 * k3 * a * a / m).sqrt()
}

/// The fold case's model at base frequency `hz`.
pub fn fold_rotor(hz: f64) -> Result<Box<dyn Model>> {
    let (c, _) = fold_config();
    c.build(&[base_hz(BaseDof::TranslationZ, FOLD_X0, hz)])
}

/// The linear Table 1 rotor with unbalance at `rpm`, zeta `zeta`, and `excitations`.
pub fn linear_rotor(
    rpm: f64,
    zeta: f64,
    excitations: &[Box<dyn Excitation>],
) -> Result<Box<dyn Model>> {
    table1_rotor(rpm, zeta, excitations)
}

/// The lateral curves of `examples/hb_speeds.toml` (the fold case's rotor under base
/// translation X, X0 = [`FOLD_X0`], 10 -> 40 Hz, H = 5) at `speeds_rpm`, without stability
/// unless asked: the model, its config and the params (the benchmark of the parallel speeds).
pub fn lateral_speeds_case(
    speeds_rpm: &[f64],
    stability: bool,
) -> Result<(
    Box<dyn Model>,
    whirl_models::RigidRotorConfig,
    whirl_solvers::harmonic_balance::HarmonicBalanceParams,
)> {
    let (c, _) = fold_config();
    let model = c.build(&[base_hz(BaseDof::TranslationX, FOLD_X0, 10.0)])?;
    let mut p = fold_params(stability);
    if let Some(cont) = p.continuation.as_mut() {
        cont.start = 10.0;
        cont.stop = 40.0;
    }
    p.speeds_rpm = Some(speeds_rpm.to_vec());
    Ok((model, c, p))
}
