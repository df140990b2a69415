//! The ODE side of the cross-check: a [`Reference`] gives the common initial state and the ODE
//! model's q(t) at the sample times. [`SteadyStateReference`] is the analytical linear steady
//! state; [`ClosureReference`] wraps any time integration (DOPRI5 when it is merged).

use whirl_core::analysis::harmonic::{steady_state, SteadyState};
use whirl_core::{Model, Result};
use whirl_models::rigid_rotor::NDOF;

/// A state (q, q') of the ODE model at t = 0: positions relative to the base (m, rad) and their
/// rates in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub q: [f64; NDOF],
    pub qd: [f64; NDOF],
}

/// Time histories of q at the sample times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    /// s.
    pub times: Vec<f64>,
    pub q: Vec<[f64; NDOF]>,
    /// `[bearing][sample]` deflection in base axes (m).
    pub deflections: Vec<Vec<[f64; 3]>>,
}

/// The ODE model's solution to compare rapier against.
pub trait Reference {
    /// One line for reports (`analytical linear steady state`, `dopri5 rtol 1e-10`).
    fn describe(&self) -> String;
    /// The state both runs start from at t = 0.
    fn initial_state(&self) -> Result<State>;
    /// q at each of `times` (ascending, from 0), into `out` (resized to `times.len()`).
    fn history(&self, times: &[f64], out: &mut Vec<[f64; NDOF]>) -> Result<()>;
}

/// The analytical steady state of a linear model (`steady_state`, spec section 4). Both runs
/// start on it, so the window has no transient.
#[derive(Clone, Debug)]
pub struct SteadyStateReference {
    pub steady: SteadyState,
}

impl SteadyStateReference {
    /// The steady state of `model` (a linear model; the time-varying base-rotation matrices are
    /// dropped, as `steady_state` notes).
    pub fn new(model: &dyn Model) -> Result<Self> {
        Ok(SteadyStateReference {
            steady: steady_state(model)?,
        })
    }

    /// From a steady state built elsewhere (e.g. with a load added for a sign study).
    pub fn from_steady_state(steady: SteadyState) -> Self {
        SteadyStateReference { steady }
    }

    fn state(&self, t: f64) -> State {
        let (mut q, mut qd) = ([0.0; NDOF], [0.0; NDOF]);
        for s in &self.steady.solutions {
            let (sn, cs) = (s.omega * t).sin_cos();
            for i in 0..NDOF {
                q[i] += s.qc[i] * cs + s.qs[i] * sn;
                qd[i] += s.omega * (-s.qc[i] * sn + s.qs[i] * cs);
            }
        }
        State { q, qd }
    }
}

impl Reference for SteadyStateReference {
    fn describe(&self) -> String {
        let mut d = "analytical linear steady state (harmonic::steady_state)".to_string();
        for n in &self.steady.notes {
            d.push_str("; ");
            d.push_str(n);
        }
        d
    }

    fn initial_state(&self) -> Result<State> {
        Ok(self.state(0.0))
    }

    fn history(&self, times: &[f64], out: &mut Vec<[f64; NDOF]>) -> Result<()> {
        out.clear();
        out.extend(times.iter().map(|&t| self.state(t).q));
        Ok(())
    }
}

/// A reference from any integration: `f(initial, times, out)` fills q at `times` starting from
/// `initial` at t = 0 (e.g. `whirl_solvers::Dopri5` with tight tolerances and dense output).
pub struct ClosureReference<F> {
    pub description: String,
    pub initial: State,
    pub f: F,
}

impl<F> Reference for ClosureReference<F>
where
    F: Fn(&State, &[f64], &mut Vec<[f64; NDOF]>) -> Result<()>,
{
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn initial_state(&self) -> Result<State> {
        Ok(self.initial.clone())
    }

    fn history(&self, times: &[f64], out: &mut Vec<[f64; NDOF]>) -> Result<()> {
        (self.f)(&self.initial, times, out)
    }
}
