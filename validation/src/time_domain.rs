//! The paper's time-domain cases (Figs. 5, 6, 13-16; spec section 6) as library code: the
//! rotors with their excitations, built exactly as `examples/paper_fig*.toml` state them, and
//! a loader for those example files.
//!
//! All cases use the Table 1 rotor ([`crate::paper::TABLE1_MODEL`]) with the paper's damping
//! rule at zeta = 0.005 (the paper's value "in most figures"; Figs. 13 and 16 do not print
//! theirs). Cubic cases put the same law `f = k1 delta + k3 delta^3` on all three axes of both
//! bearings (spec section 2).

use serde::Deserialize;
use whirl_core::solver::{InitialState, Solver, TimeResponseParams};
use whirl_core::{BaseDof, Error, Excitation, Model, ModelConfig, Result};
use whirl_models::{BaseHarmonic, Coefficients, Cubic, RigidRotorConfig};

/// Damping ratio of every time-domain case.
pub const ZETA: f64 = 0.005;
/// Base translation amplitude X0 of Figs. 6, 15, 16 (m).
pub const X0: f64 = 2.0e-4;

/// The reference integrator of the paper's time-domain cases: dopri5, rtol 1e-10, atol 1e-14
/// (amplitudes are ~1e-5 m, so atol sits ~1e-9 below them).
pub fn reference_dopri5() -> Box<dyn Solver> {
    Box::new(whirl_solvers::Dopri5Params {
        rtol: 1e-10,
        atol: 1e-14,
        ..Default::default()
    })
}

/// A steady-state run of a paper case: [`reference_dopri5`] from the linear part's steady state
/// (`InitialState::LinearSteadyState`) to `t_end`, recorded from `output_from` every
/// `output_step` (s); default peak and verdict settings.
pub fn settled(t_end: f64, output_from: f64, output_step: f64) -> TimeResponseParams {
    TimeResponseParams {
        t_end,
        output_from,
        output_step,
        initial_state: InitialState::LinearSteadyState,
        solver: reference_dopri5(),
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    }
}

/// The Table 1 rotor config at `speed_rpm`, zeta = [`ZETA`], linear bearings.
pub fn linear_config(speed_rpm: f64) -> RigidRotorConfig {
    let mut c = crate::paper::table1_config();
    c.speed_rpm = speed_rpm;
    c.damping_ratio = Some(ZETA);
    c
}

/// The Table 1 rotor config with cubic bearings `(k1, k3)` on all axes.
pub fn cubic_config(speed_rpm: f64, k1: f64, k3: f64) -> RigidRotorConfig {
    let mut c = linear_config(speed_rpm);
    for b in &mut c.bearings {
        b.law = Box::new(Cubic {
            k1: [k1; 3],
            k3: [k3; 3],
            c: Coefficients::default(),
        });
    }
    c
}

/// Harmonic base motion on `motion` with the frequency as a ratio of the rotor speed.
pub fn base_ratio(motion: BaseDof, amplitude: f64, ratio: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: Some(ratio),
        frequency_hz: None,
        frequency_rpm: None,
        phase: 0.0,
    })
}

/// Harmonic base motion on `motion` at `rpm`.
pub fn base_rpm(motion: BaseDof, amplitude: f64, rpm: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: None,
        frequency_hz: None,
        frequency_rpm: Some(rpm),
        phase: 0.0,
    })
}

/// Fig. 5: unbalance only, 1000 rpm, linear bearings.
pub fn fig5() -> Result<Box<dyn Model>> {
    linear_config(1000.0).build(&[])
}

/// Fig. 6: Fig. 5 plus base translation X, X0 = 2e-4 m at wb = Omega / 2.
pub fn fig6() -> Result<Box<dyn Model>> {
    linear_config(1000.0).build(&[base_ratio(BaseDof::TranslationX, X0, 0.5)])
}

/// The three bearing pairs `(K1, K3)` of Fig. 13 (N/m, N/m^3).
pub const FIG13_BEARINGS: [(f64, f64); 3] = [(1e8, 1e17), (1e8, 6e16), (6e7, 6e16)];

/// Fig. 13: cubic bearings `(k1, k3)`, unbalance only, 1000 rpm.
pub fn fig13(k1: f64, k3: f64) -> Result<Box<dyn Model>> {
    cubic_config(1000.0, k1, k3).build(&[])
}

/// Fig. 14: cubic bearings K1 = 1e8, K3 = 1e16, unbalance only, 1000 rpm.
pub fn fig14() -> Result<Box<dyn Model>> {
    cubic_config(1000.0, 1e8, 1e16).build(&[])
}

/// Fig. 15: Fig. 14 plus base translation X, X0 = 2e-4 m at 240 rpm.
pub fn fig15() -> Result<Box<dyn Model>> {
    cubic_config(1000.0, 1e8, 1e16).build(&[base_rpm(BaseDof::TranslationX, X0, 240.0)])
}

/// Fig. 16: cubic K1 = 1e8, K3 = 2e13, 700 rpm; base translation X (X0 = 2e-4 m, 440 rpm) and
/// base rotation about Y at wb = Omega / 6 with th0 = 2 pi / 360 rad.
pub fn fig16() -> Result<Box<dyn Model>> {
    cubic_config(700.0, 1e8, 2e13).build(&[
        base_rpm(BaseDof::TranslationX, X0, 440.0),
        base_ratio(
            BaseDof::RotationY,
            2.0 * std::f64::consts::PI / 360.0,
            1.0 / 6.0,
        ),
    ])
}

/// The `[model]` and `[[excitations]]` of a whirl config; `[[analyses]]` (the CLI's) ignored.
#[derive(Debug, Deserialize)]
pub struct ModelFile {
    pub model: Box<dyn ModelConfig>,
    #[serde(default)]
    pub excitations: Vec<Box<dyn Excitation>>,
    #[serde(default)]
    pub analyses: Vec<toml::Table>,
}

impl ModelFile {
    /// Parses a config's text.
    pub fn parse(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::invalid("config", e.to_string()))
    }
    /// Builds the model with its excitations.
    pub fn build(&self) -> Result<Box<dyn Model>> {
        whirl_core::build_model(self.model.as_ref(), &self.excitations)
    }
    /// The `time_response` analyses, parsed into their parameters.
    pub fn time_responses(&self) -> Result<Vec<(String, whirl_core::solver::TimeResponseParams)>> {
        // The solvers register through typetag at link time.
        let _ = whirl_solvers::ensure_linked();
        self.analyses
            .iter()
            .enumerate()
            .filter(|(_, a)| a.get("type").and_then(|t| t.as_str()) == Some("time_response"))
            .map(|(i, a)| {
                let mut a = a.clone();
                a.remove("type");
                let name = a
                    .remove("name")
                    .and_then(|n| n.as_str().map(str::to_string))
                    .unwrap_or_else(|| format!("analyses[{i}]"));
                let p: whirl_core::solver::TimeResponseParams =
                    a.try_into().map_err(|e: toml::de::Error| {
                        Error::invalid(format!("analyses[{i}]"), e.to_string())
                    })?;
                p.validate(&format!("analyses[{i}]"))?;
                Ok((name, p))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use whirl_core::faer::Mat;

    const EXAMPLES: [(&str, &str); 6] = [
        ("paper_fig5", include_str!("../../examples/paper_fig5.toml")),
        ("paper_fig6", include_str!("../../examples/paper_fig6.toml")),
        (
            "paper_fig13",
            include_str!("../../examples/paper_fig13.toml"),
        ),
        (
            "paper_fig14",
            include_str!("../../examples/paper_fig14.toml"),
        ),
        (
            "paper_fig15",
            include_str!("../../examples/paper_fig15.toml"),
        ),
        (
            "paper_fig16",
            include_str!("../../examples/paper_fig16.toml"),
        ),
    ];

    fn library(name: &str) -> Box<dyn Model> {
        match name {
            "paper_fig5" => fig5(),
            "paper_fig6" => fig6(),
            "paper_fig13" => fig13(FIG13_BEARINGS[0].0, FIG13_BEARINGS[0].1),
            "paper_fig14" => fig14(),
            "paper_fig15" => fig15(),
            "paper_fig16" => fig16(),
            _ => unreachable!(),
        }
        .unwrap()
    }

    /// Each example parses into the model and excitations of the library case (same matrices,
    /// forcing and nonlinear force at sample times and states) and one valid time_response.
    #[test]
    fn examples_parse_into_the_library_cases() {
        for (name, text) in EXAMPLES {
            let file = ModelFile::parse(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            let m = file.build().unwrap_or_else(|e| panic!("{name}: {e}"));
            let l = library(name);
            assert_eq!(m.excitations().len(), l.excitations().len(), "{name}");
            assert_eq!(m.is_linear(), l.is_linear(), "{name}");
            let q = [3e-5, -2e-5, 1e-5, 4e-5, -6e-5];
            let qd = [1e-3, 2e-3, -1e-3, 3e-3, 0.0];
            for t in [0.0, 0.0371, 1.234] {
                let mut fa = [0.0; 5];
                let mut fb = [0.0; 5];
                m.forcing(t, &mut fa);
                l.forcing(t, &mut fb);
                assert_eq!(fa, fb, "{name} forcing at {t}");
                m.nonlinear_force(t, &q, &qd, &mut fa);
                l.nonlinear_force(t, &q, &qd, &mut fb);
                assert_eq!(fa, fb, "{name} f_nl at {t}");
                type Eval = fn(&dyn Model, f64, whirl_core::faer::MatMut<'_, f64>);
                let evals: [Eval; 4] = [
                    |m, t, o| m.mass(t, o),
                    |m, t, o| m.damping(t, o),
                    |m, t, o| m.gyroscopic(t, o),
                    |m, t, o| m.stiffness(t, o),
                ];
                for e in evals {
                    let (mut a, mut b) = (Mat::<f64>::zeros(5, 5), Mat::<f64>::zeros(5, 5));
                    e(m.as_ref(), t, a.as_mut());
                    e(l.as_ref(), t, b.as_mut());
                    assert_eq!(a, b, "{name} matrices at {t}");
                }
            }
            let tr = file
                .time_responses()
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(tr.len(), 1, "{name}");
            assert_eq!(tr[0].0, "orbit");
            assert_eq!(tr[0].1.solver.name(), "dopri5");
        }
    }

    /// A time_response entry with a bad field names it.
    #[test]
    fn bad_time_response_fields_are_named() {
        let base = EXAMPLES[0].1;
        for (from, to, field) in [
            (
                "output_step = 1.0e-4",
                "output_step = 0.0",
                "analyses[0].output_step",
            ),
            (
                "output_from = 0.0",
                "output_from = 1.0",
                "analyses[0].output_from",
            ),
            ("t_end = 0.3", "t_end = -0.3", "analyses[0].t_end"),
            ("rtol = 1.0e-10", "rtol = 0.0", "analyses[0].solver.rtol"),
        ] {
            let text = base.replace(from, to);
            assert_ne!(text, base, "{from}");
            let e = ModelFile::parse(&text)
                .unwrap()
                .time_responses()
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(field), "{e}");
        }
    }
}
