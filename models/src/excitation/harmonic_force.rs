//! A harmonic force on a named DOF or output point:
//! `f(t) = amplitude sin(omega t + phase)` (the convention of `base_harmonic`), with `omega`
//! given as a ratio of the rotor speed, in Hz or in rpm. It acts on any model: the library adds
//! `f(t) b` to the model's forcing (`whirl_core::forced`), `b` the DOF's unit vector or the
//! point's `x`/`y` row.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use whirl_core::{Error, Excitation, ForceExcitation, ForceTarget, HarmonicForce, Result};

/// A harmonic force f(t) = amplitude sin(w t + phase) on a named DOF or output point, for any
/// model (the library adds f(t) b to the forcing, b the DOF's unit vector or the point's row).
/// Give the target as dof, or point with direction, and the frequency as exactly one of
/// frequency_ratio, frequency_hz, frequency_rpm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HarmonicForceConfig {
    /// the model DOF it acts on (x, theta_y, ...)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub dof: Option<String>,
    /// the output point it acts on (disk, a bearing name, ...)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub point: Option<String>,
    /// x | y: the point's row the force acts along
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "x"))]
    pub direction: Option<String>,
    /// force amplitude (N m on a rotation DOF); frequency responses are divided by it
    #[schemars(extend("x-unit" = "N"))]
    pub amplitude: f64,
    /// w = frequency_ratio x Omega (locked to the rotor speed), > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub frequency_ratio: Option<f64>,
    /// w = 2 pi frequency_hz, > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "none"))]
    pub frequency_hz: Option<f64>,
    /// w = 2 pi frequency_rpm / 60, > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "none"))]
    pub frequency_rpm: Option<f64>,
    /// phase of the sine
    #[serde(default)]
    #[schemars(extend("x-unit" = "rad"))]
    pub phase: f64,
}

impl HarmonicForceConfig {
    /// The circular frequency omega (rad/s) at rotor speed `speed` (rad/s).
    pub fn omega(&self, speed: f64) -> f64 {
        super::omega(
            self.frequency_ratio,
            self.frequency_hz,
            self.frequency_rpm,
            speed,
        )
    }
}

whirl_core::register_plugin!(Excitation, "harmonic_force", HarmonicForceConfig);

#[typetag::serde(name = "harmonic_force")]
impl Excitation for HarmonicForceConfig {
    fn validate(&self, field: &str) -> Result<()> {
        super::validate_force_target(field, &self.dof, &self.point, &self.direction)?;
        for (name, v) in [("amplitude", self.amplitude), ("phase", self.phase)] {
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("{field}.{name}"),
                    format!("must be finite, got {v}"),
                ));
            }
        }
        super::validate_frequency(
            field,
            self.frequency_ratio,
            self.frequency_hz,
            self.frequency_rpm,
        )
    }

    fn force(&self) -> Option<&dyn ForceExcitation> {
        Some(self)
    }

    fn with_frequency(&self, omega: f64) -> Option<Box<dyn Excitation>> {
        Some(Box::new(HarmonicForceConfig {
            frequency_ratio: None,
            frequency_hz: Some(omega / (2.0 * PI)),
            frequency_rpm: None,
            ..self.clone()
        }))
    }

    /// `amplitude` (N) and `phase` (rad).
    fn parameters(&self) -> Vec<(&'static str, &'static str, f64)> {
        vec![
            ("amplitude", "N", self.amplitude),
            ("phase", "rad", self.phase),
        ]
    }

    fn with_parameter(&self, name: &str, value: f64) -> Option<Box<dyn Excitation>> {
        let mut e = self.clone();
        match name {
            "amplitude" => e.amplitude = value,
            "phase" => e.phase = value,
            _ => return None,
        }
        Some(Box::new(e))
    }

    fn describe(&self) -> String {
        let f =
            super::describe_frequency(self.frequency_ratio, self.frequency_hz, self.frequency_rpm);
        format!(
            "harmonic_force {} N on {} at {f}, phase {} rad",
            self.amplitude,
            self.target(),
            self.phase
        )
    }

    fn clone_box(&self) -> Box<dyn Excitation> {
        Box::new(self.clone())
    }
}

impl ForceExcitation for HarmonicForceConfig {
    fn target(&self) -> ForceTarget {
        super::force_target(&self.dof, &self.point, &self.direction)
    }

    fn value(&self, t: f64, speed: f64) -> f64 {
        self.amplitude * whirl_core::math::sin_cos(self.omega(speed) * t + self.phase).0
    }

    fn harmonic(&self, speed: f64) -> Option<HarmonicForce> {
        Some(HarmonicForce {
            amplitude: self.amplitude,
            omega: self.omega(speed),
            phase: self.phase,
        })
    }
}
