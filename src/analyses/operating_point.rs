//! The `operating_point` field of the linear analyses (campbell, mode_shapes,
//! unbalance_response, harmonic_response): which state a nonlinear model is linearised about.
//!
//! - `"undeflected"` (the default, the behaviour before the field existed): the model as
//!   built; campbell, mode_shapes and unbalance_response add the nonlinear forces' Jacobian at
//!   q = 0 (for cubic bearings: the linear part k1 alone), harmonic_response refuses a
//!   nonlinear model; constant loads such as gravity do not move the state the eigenvalues are
//!   taken about.
//! - `"static_equilibrium"`: the model linearised about its static equilibrium under gravity
//!   and the constant loads ([`whirl_core::analysis::static_equilibrium`], default Newton
//!   options: relative tolerance 1e-10, 50 iterations per load step, 64 load steps): K and C
//!   take the nonlinear forces' Jacobian there, and the static load, balanced, leaves the
//!   forcing. The equilibrium is re-solved at every speed where it moves (speed-dependent
//!   bearing coefficients); the summary's `static_equilibrium` entry gives it at the model's
//!   speed and says whether it moved.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use whirl_core::analysis::static_equilibrium::{
    static_equilibrium_from, Equilibrium, Linearised, StaticParams,
};
use whirl_core::{units, Error, Model, Result};

/// The state a linear analysis linearises the model about.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum OperatingPoint {
    /// q = 0, the model as built (nonlinear forces by their Jacobian at q = 0)
    #[default]
    Undeflected,
    /// the static equilibrium under gravity and the constant loads (Newton)
    StaticEquilibrium,
}

impl OperatingPoint {
    /// True for the default (serde's `skip_serializing_if`).
    pub fn is_default(&self) -> bool {
        *self == OperatingPoint::Undeflected
    }
}

/// The model an analysis works on, and the equilibrium when it is linearised about one.
pub struct AtOperatingPoint {
    pub model: Box<dyn Model>,
    pub equilibrium: Option<Equilibrium>,
    /// For `static_equilibrium`: the largest change of the equilibrium over the speeds checked
    /// (`|q0(speed) - q0|_inf`, SI), 0 when it does not move with speed.
    pub speed_variation: f64,
}

impl AtOperatingPoint {
    /// The summary entry (`static_equilibrium`): iterations, residual, q0 per DOF.
    pub fn summary(&self, model: &dyn Model) -> Option<Value> {
        let eq = self.equilibrium.as_ref()?;
        let q: serde_json::Map<String, Value> = model
            .dof_names()
            .iter()
            .zip(&eq.q)
            .map(|(n, v)| (crate::columns::dof_column(n), json!(v)))
            .collect();
        Some(json!({
            "iterations": eq.iterations,
            "load_steps": eq.load_steps,
            "residual": eq.residual,
            "relative_residual": eq.relative_residual,
            "q0": q,
            "speed_variation": self.speed_variation,
        }))
    }

    /// One note line for the analysis.
    pub fn note(&self) -> Option<String> {
        let eq = self.equilibrium.as_ref()?;
        Some(format!(
            "linearised about the static equilibrium under gravity and the constant loads \
             (Newton: {} iterations, {} load steps, relative residual {:.1e}){}",
            eq.iterations,
            eq.load_steps,
            eq.relative_residual,
            if self.speed_variation > 0.0 {
                format!(
                    "; the equilibrium moves with speed (by up to {:.3e} in q), re-solved at each",
                    self.speed_variation
                )
            } else {
                "; the same at every speed".to_string()
            }
        ))
    }
}

/// `model` at operating point `op`, its equilibrium checked at every speed of `speeds_rpm`
/// (errors name `field` and the speed where no equilibrium is found).
pub fn at_operating_point(
    op: OperatingPoint,
    model: &dyn Model,
    speeds_rpm: &[f64],
    field: &str,
) -> Result<AtOperatingPoint> {
    if op == OperatingPoint::Undeflected {
        return Ok(AtOperatingPoint {
            model: model.clone_box(),
            equilibrium: None,
            speed_variation: 0.0,
        });
    }
    let params = StaticParams::default();
    let (lin, eq) = Linearised::new(model, &params).map_err(|e| {
        Error::numerical(
            field,
            format!("operating_point = \"static_equilibrium\": {e}"),
        )
    })?;
    let mut variation = 0.0f64;
    let mut last = eq.q.clone();
    for &rpm in speeds_rpm {
        let w = units::rpm_to_rad_s(rpm);
        if w == model.speed() {
            continue;
        }
        let at = model.at_speed(w);
        let e = static_equilibrium_from(at.as_ref(), Some(&last), &params).map_err(|e| {
            Error::numerical(
                field,
                format!("operating_point = \"static_equilibrium\" at {rpm} rpm: {e}"),
            )
        })?;
        for (a, b) in e.q.iter().zip(&eq.q) {
            variation = variation.max((a - b).abs());
        }
        last = e.q;
    }
    Ok(AtOperatingPoint {
        model: Box::new(lin),
        equilibrium: Some(eq),
        speed_variation: variation,
    })
}
