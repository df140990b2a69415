//! Bearing laws: the restoring force a bearing exerts as a function of its deflection.
//!
//! A bearing's deflection relative to its housing is `delta = B q` (spec section 2), in bearing
//! axes (lateral x, lateral y, axial z). A law returns the restoring force
//! `f(delta, delta_dot) = k delta + c delta_dot + f_nl(delta, delta_dot)`: the linear part is
//! assembled into the model's K and C (`K = sum B^T k B`), the remainder `f_nl` is the model's
//! nonlinear force (`sum B^T f_nl`), with Jacobians for Newton-type solvers.

use crate::Result;
use std::fmt::Debug;

/// Linear bearing coefficients in bearing axes: `f = k delta + c delta_dot` (N/m, N s/m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BearingCoefficients {
    pub k: [[f64; 3]; 3],
    pub c: [[f64; 3]; 3],
}

/// A bearing law, registered with `typetag` under its config `type` (`law = { type = "linear", ... }`).
#[typetag::serde(tag = "type")]
pub trait BearingLaw: Send + Sync + Debug {
    /// Checks the parameters; `field` is the config path of this law.
    fn validate(&self, field: &str) -> Result<()>;
    /// The linear coefficients at rotor speed `speed` (rad/s).
    fn coefficients(&self, speed: f64) -> BearingCoefficients;
    /// True when the law has a nonlinear remainder.
    fn is_nonlinear(&self) -> bool {
        false
    }
    /// The nonlinear remainder of the restoring force, `f - k delta - c delta_dot`. Allocates
    /// nothing. Default: zero.
    fn nonlinear_force(&self, delta: &[f64; 3], delta_dot: &[f64; 3], f: &mut [f64; 3]) {
        let _ = (delta, delta_dot);
        *f = [0.0; 3];
    }
    /// Jacobians of [`BearingLaw::nonlinear_force`] with respect to `delta` and `delta_dot`.
    /// Default: zero.
    fn nonlinear_jacobian(
        &self,
        delta: &[f64; 3],
        delta_dot: &[f64; 3],
        d_delta: &mut [[f64; 3]; 3],
        d_delta_dot: &mut [[f64; 3]; 3],
    ) {
        let _ = (delta, delta_dot);
        *d_delta = [[0.0; 3]; 3];
        *d_delta_dot = [[0.0; 3]; 3];
    }
    /// The same law with its damping matrix replaced by `c` (used by the paper's damping rule,
    /// spec section 2). `None` if the law cannot take a damping matrix.
    fn with_damping(&self, c: [[f64; 3]; 3]) -> Option<Box<dyn BearingLaw>>;
    /// One line for listings and summaries.
    fn describe(&self) -> String;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn BearingLaw>;
}

impl Clone for Box<dyn BearingLaw> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}
