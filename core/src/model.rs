//! The [`Model`] trait: a second-order system
//!
//! ```text
//! M(t) q'' + (C(t) + G(t)) q' + K(t) q + f_nl(q, q', t) = F(t)
//! ```
//!
//! and [`ModelConfig`], the plugin that builds one from a TOML `[model]` table.
//!
//! A model is built for one rotor spin speed Omega ([`Model::speed`]); [`Model::at_speed`] gives
//! the same machine at another speed (gyroscopic matrix, unbalance and speed-locked excitations
//! follow). Matrices may depend on time (base rotation makes C and K periodic, spec section 3):
//! [`Model::is_time_invariant`] says whether they do, and [`Model::time_invariant_part`] drops
//! the time-varying terms for the linear frequency-domain analyses.
//!
//! Evaluation is allocation-free: every matrix and vector is written into a caller-provided
//! buffer (`faer::MatMut`, `&mut [f64]`) of size `ndof`, overwritten entirely.

use crate::{Excitation, Result};
use faer::MatMut;
use std::fmt::Debug;

/// A harmonic load `F(t) = fc cos(omega t) + fs sin(omega t)` (N, N m per DOF).
#[derive(Clone, Debug, PartialEq)]
pub struct HarmonicLoad {
    /// Where the load comes from (`unbalance`, `excitations[0]`).
    pub source: String,
    /// Multiple of the source's own frequency (1 for the fundamental; 0 and 2 arise from the
    /// centripetal term of a base rotation).
    pub harmonic: u32,
    /// rad/s.
    pub omega: f64,
    pub fc: Vec<f64>,
    pub fs: Vec<f64>,
}

/// Harmonic loads written into a reused list: each [`LoadList::push`] overwrites the next
/// entry in place (its name and vectors keep their capacity), and [`LoadList::finish`] drops
/// the entries left over from a longer list. A model that writes its loads through it
/// ([`Model::harmonic_loads_into`]) allocates nothing once the list has grown to size, so a
/// continuation or a sweep that moves a parameter thousands of times does not allocate per move.
pub struct LoadList<'a> {
    out: &'a mut Vec<HarmonicLoad>,
    len: usize,
    ndof: usize,
}

impl<'a> LoadList<'a> {
    /// Writes over `out`, loads of `ndof` entries.
    pub fn new(out: &'a mut Vec<HarmonicLoad>, ndof: usize) -> Self {
        LoadList { out, len: 0, ndof }
    }

    /// The next load, named `source`, with `fc` and `fs` zeroed.
    pub fn push(&mut self, source: &str, harmonic: u32, omega: f64) -> &mut HarmonicLoad {
        if self.len == self.out.len() {
            self.out.push(HarmonicLoad {
                source: String::new(),
                harmonic,
                omega,
                fc: Vec::new(),
                fs: Vec::new(),
            });
        }
        let l = &mut self.out[self.len];
        self.len += 1;
        l.source.clear();
        l.source.push_str(source);
        l.harmonic = harmonic;
        l.omega = omega;
        for v in [&mut l.fc, &mut l.fs] {
            v.clear();
            v.resize(self.ndof, 0.0);
        }
        l
    }

    /// Ends the list: `out` holds exactly the loads pushed.
    pub fn finish(self) {
        self.out.truncate(self.len);
    }
}

/// A point whose lateral motion is a linear function of q: `x = x_row . q`, `y = y_row . q`
/// (the disk centre, each bearing; spec section 4, "orbit").
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitPoint {
    pub name: String,
    pub x_row: Vec<f64>,
    pub y_row: Vec<f64>,
}

/// A pair of DOFs that whirl in a plane: forward whirl is rotation from `u` towards `v_sign * v`
/// in the sense of the spin. For the rigid rotor: (x, y, +1) and (theta_y, theta_x, -1), since the
/// spin-axis direction is (theta_y, -theta_x, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhirlPair {
    pub u: usize,
    pub v: usize,
    pub v_sign: f64,
}

/// A second-order model `M q'' + (C + G) q' + K q + f_nl(q, q', t) = F(t)` (see the module doc).
pub trait Model: Send + Sync + Debug {
    /// Names of the degrees of freedom, in the order of q (`x, y, z, theta_x, theta_y`).
    fn dof_names(&self) -> &[String];
    /// Number of degrees of freedom.
    fn ndof(&self) -> usize {
        self.dof_names().len()
    }
    /// The rotor spin speed Omega (rad/s) this model is built for.
    fn speed(&self) -> f64;
    /// The same machine at spin speed `speed` (rad/s).
    fn at_speed(&self, speed: f64) -> Box<dyn Model>;

    /// Mass matrix M(t) into `out` (ndof x ndof).
    fn mass(&self, t: f64, out: MatMut<'_, f64>);
    /// Damping matrix C(t) into `out`, time-varying parts (base Coriolis D_b) included.
    fn damping(&self, t: f64, out: MatMut<'_, f64>);
    /// Gyroscopic matrix G(t) into `out` (skew-symmetric, proportional to the speed).
    fn gyroscopic(&self, t: f64, out: MatMut<'_, f64>);
    /// Stiffness matrix K(t) into `out`, time-varying parts (base stiffness K_b) included.
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>);
    /// The forcing F(t) into `out` (length ndof). A function of `t` alone: solvers cache it
    /// per time ([`crate::solver::Problem::rhs`]).
    fn forcing(&self, t: f64, out: &mut [f64]);

    /// True when M, C, G and K do not depend on time.
    fn is_time_invariant(&self) -> bool;
    /// The model with its time-varying matrix terms dropped (a copy if it has none). Linear
    /// frequency-domain analyses use this and say so.
    fn time_invariant_part(&self) -> Box<dyn Model>;
    /// A note on what [`Model::time_invariant_part`] drops, for analysis summaries.
    fn time_varying_note(&self) -> Option<String> {
        None
    }

    /// True when `f_nl` is identically zero.
    fn is_linear(&self) -> bool {
        true
    }
    /// The nonlinear force f_nl(q, q', t) into `out` (it stands on the left-hand side).
    fn nonlinear_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let _ = (t, q, qd);
        out.fill(0.0);
    }
    /// Jacobians of f_nl with respect to q (`d_q`) and q' (`d_qd`).
    fn nonlinear_jacobian(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        mut d_q: MatMut<'_, f64>,
        mut d_qd: MatMut<'_, f64>,
    ) {
        let _ = (t, q, qd);
        d_q.fill(0.0);
        d_qd.fill(0.0);
    }

    /// The forcing as a sum of harmonic loads (unbalance and every attached excitation), linear
    /// in the excitation amplitudes, into `out` (overwritten): used by the steady-state harmonic
    /// response, and by harmonic-balance continuation at every parameter move. Writing through
    /// a [`LoadList`] reuses `out`'s storage, so nothing is allocated once it has grown.
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()>;
    /// [`Model::harmonic_loads_into`] into a new list.
    fn harmonic_loads(&self) -> Result<Vec<HarmonicLoad>> {
        let mut out = Vec::new();
        self.harmonic_loads_into(&mut out)?;
        Ok(out)
    }
    /// The harmonic loads a harmonic `excitation` would produce on this model (it need not be
    /// attached), into `out` (overwritten, reusing its storage as
    /// [`Model::harmonic_loads_into`] does); used by frequency-response sweeps, once per
    /// frequency. `source` names it in the result.
    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut Vec<HarmonicLoad>,
    ) -> Result<()>;
    /// [`Model::excitation_loads_into`] into a new list.
    fn excitation_loads(
        &self,
        excitation: &dyn Excitation,
        source: &str,
    ) -> Result<Vec<HarmonicLoad>> {
        let mut out = Vec::new();
        self.excitation_loads_into(excitation, source, &mut out)?;
        Ok(out)
    }
    /// The excitations attached to the model, in config order.
    fn excitations(&self) -> &[Box<dyn Excitation>];
    /// Moves attached excitation `index` to frequency `omega` (rad/s) in place, as
    /// [`Excitation::with_frequency`] would and rebuilding the model from its config with it
    /// would: harmonic-balance continuation in an excitation frequency moves it three times per
    /// corrector iteration. `Ok(false)` when the model cannot (the default), and then the caller
    /// rebuilds it from its config; an error names the excitation when the new one is invalid.
    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        let _ = (index, omega);
        Ok(false)
    }

    /// Points whose lateral motion is reported (disk first, then each bearing).
    fn orbit_points(&self) -> Vec<OrbitPoint>;
    /// DOF pairs for forward/backward whirl classification.
    fn whirl_pairs(&self) -> Vec<WhirlPair>;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Model>;
}

impl Clone for Box<dyn Model> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Builds a [`Model`] from its `[model]` table; registered with `typetag` under its `type`.
#[typetag::serde(tag = "type")]
pub trait ModelConfig: Send + Sync + Debug {
    /// Validates every field (errors name `model.<field>`) and builds the model with the
    /// excitations attached.
    fn build(&self, excitations: &[Box<dyn Excitation>]) -> Result<Box<dyn Model>>;
    /// One line for listings and summaries.
    fn describe(&self) -> String;
}
