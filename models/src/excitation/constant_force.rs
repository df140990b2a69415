//! A constant force on a named DOF or output point, `f(t) = value`: a static load (a belt
//! pull, a gear's mean tooth force, a magnetic pull), part of the model's static load `F_s`
//! that the static equilibrium balances (docs/static-equilibrium.md) and a 0-harmonic load of
//! the frequency-domain analyses. It acts on any model (`whirl_core::forced`).

use serde::{Deserialize, Serialize};
use whirl_core::{Error, Excitation, ForceExcitation, ForceTarget, Result};

/// A constant force f(t) = value on a named DOF or output point, for any model: a static load
/// (the static equilibrium balances it) and a 0-harmonic load. Give the target as dof, or point
/// with direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstantForceConfig {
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
    /// the force (N m on a rotation DOF), signed along the DOF or direction
    #[schemars(extend("x-unit" = "N"))]
    pub value: f64,
}

whirl_core::register_plugin!(Excitation, "constant_force", ConstantForceConfig);

#[typetag::serde(name = "constant_force")]
impl Excitation for ConstantForceConfig {
    fn validate(&self, field: &str) -> Result<()> {
        super::validate_force_target(field, &self.dof, &self.point, &self.direction)?;
        if !self.value.is_finite() {
            return Err(Error::invalid(
                format!("{field}.value"),
                format!("must be finite, got {}", self.value),
            ));
        }
        Ok(())
    }

    fn force(&self) -> Option<&dyn ForceExcitation> {
        Some(self)
    }

    /// `None`: a constant has no frequency to move.
    fn with_frequency(&self, _omega: f64) -> Option<Box<dyn Excitation>> {
        None
    }

    /// `value` (N).
    fn parameters(&self) -> Vec<(&'static str, &'static str, f64)> {
        vec![("value", "N", self.value)]
    }

    fn with_parameter(&self, name: &str, value: f64) -> Option<Box<dyn Excitation>> {
        (name == "value").then(|| {
            Box::new(ConstantForceConfig {
                value,
                ..self.clone()
            }) as Box<dyn Excitation>
        })
    }

    fn describe(&self) -> String {
        format!("constant_force {} N on {}", self.value, self.target())
    }

    fn clone_box(&self) -> Box<dyn Excitation> {
        Box::new(self.clone())
    }
}

impl ForceExcitation for ConstantForceConfig {
    fn target(&self) -> ForceTarget {
        super::force_target(&self.dof, &self.point, &self.direction)
    }

    fn value(&self, _t: f64, _speed: f64) -> f64 {
        self.value
    }

    fn constant(&self) -> Option<f64> {
        Some(self.value)
    }
}
