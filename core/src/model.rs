//! The [`Model`] trait: a second-order system
//!
//! ```text
//! M(t) q'' + (C(t) + G(t)) q' + K(t) q + f_nl(q, q', t) = F(t)
//! ```
//!
//! and [`ModelConfig`], the plugin that builds one from a TOML `[model]` table.
//!
//! The trait is the system itself (DOF names, M, C, G, K, forcing, the nonlinear force and its
//! Jacobians, time invariance) plus optional capabilities, each with a default that says "not
//! this kind of model", so that a plain oscillator implements only the system:
//!
//! - **rotor** ([`Model::rotor`], a [`Rotor`]): a spin speed Omega, the same machine at another
//!   speed ([`Rotor::at_spin_speed`]: gyroscopic matrix, unbalance and speed-locked excitations
//!   follow), whirl pairs, the spin angle (keyphasor);
//! - **output points** ([`Model::output_points`]): named points whose motion in a plane is a
//!   linear combination of q (a disk centre, a bearing, a probe);
//! - **named parameters** ([`Model::parameters`], [`Model::set_parameter`]): scalars that
//!   continuation and sweeps move (a bearing stiffness, the unbalance, a base amplitude);
//! - **base motion** ([`Model::excitations`], [`Model::excitation_loads_into`]): the model turns
//!   base kinematics into loads and matrices (spec section 3). Force excitations
//!   ([`crate::ForceExcitation`]) need nothing from the model: [`build_model`] applies them
//!   to any model through its DOF names and output points ([`crate::forced`]).
//!
//! Matrices may depend on time (base rotation makes C and K periodic, spec section 3):
//! [`Model::is_time_invariant`] says whether they do, and [`Model::time_invariant_part`] drops
//! the time-varying terms for the linear frequency-domain analyses.
//!
//! Evaluation is allocation-free: every matrix and vector is written into a caller-provided
//! buffer (`faer::MatMut`, `&mut [f64]`) of size `ndof`, overwritten entirely.

use crate::{Error, Excitation, Result};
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

    /// Appends to `out`: the loads already there stay, [`LoadList::push`] writes after them.
    pub fn append(out: &'a mut Vec<HarmonicLoad>, ndof: usize) -> Self {
        let len = out.len();
        LoadList { out, len, ndof }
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

/// A named point whose motion in a plane is a linear function of q: `x = x_row . q`,
/// `y = y_row . q` (a disk centre, a bearing, a probe; spec section 4, "orbit"). Outputs name
/// its columns `x_<name>_m`, `y_<name>_m` and plot its orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPoint {
    pub name: String,
    pub x_row: Vec<f64>,
    pub y_row: Vec<f64>,
}

/// A named scalar of a model that continuation and sweeps can move ([`Model::set_parameter`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The name a config gives (`eccentricity_a`, `bearings.left.k_xx`, `excitations[0].amplitude`).
    pub name: String,
    /// Its SI unit (`m`, `N/m`, `rad/s`; `-` for a ratio).
    pub unit: &'static str,
    /// Its current value (SI).
    pub value: f64,
    /// One line: what it is.
    pub meaning: String,
}

/// The error for a parameter name a model does not have, listing those it has.
pub fn unknown_parameter(field: &str, name: &str, known: &[Parameter]) -> Error {
    let names: Vec<&str> = known.iter().map(|p| p.name.as_str()).collect();
    Error::invalid(
        field,
        if names.is_empty() {
            format!("unknown parameter \"{name}\": this model has no named parameters")
        } else {
            format!(
                "unknown parameter \"{name}\"; the model's parameters are {}",
                names.join(", ")
            )
        },
    )
}

/// The rotor capability of a [`Model`] ([`Model::rotor`]).
pub trait Rotor {
    /// The spin speed Omega (rad/s) the model is built for ([`Model::speed`] on any model).
    fn spin_speed(&self) -> f64;
    /// The same machine at spin speed `speed` (rad/s) ([`Model::at_speed`] on any model).
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model>;
    /// DOF pairs for forward/backward whirl classification.
    fn whirl_pairs(&self) -> Vec<WhirlPair>;
    /// The rotor a wrapper stands for: a model built around another one (forcing added,
    /// reduced, linearised about an equilibrium, speed-varying) that keeps its geometry and
    /// bearings. Every provided method below but [`Rotor::with_isotropic_bearings`] defaults
    /// to the wrapped rotor's, so a wrapper implements only what it changes, and a capability
    /// added here reaches every wrapper at once. A wrapper whose DOFs are not the wrapped
    /// rotor's (a reduced model) overrides the methods that index DOFs. Default: `None`, a
    /// rotor of its own.
    fn wrapped_rotor(&self) -> Option<&dyn Rotor> {
        None
    }
    /// The spin angle at time `t` (rad), 0 at t = 0: the keyphasor reference of phases and
    /// Poincare sections. Default: the wrapped rotor's, or `speed t` (constant speed).
    fn spin_angle(&self, t: f64) -> f64 {
        match self.wrapped_rotor() {
            Some(r) => r.spin_angle(t),
            None => self.spin_speed() * t,
        }
    }
    /// The unbalance load at spin speed `speed` (rad/s), whatever speed the model is built
    /// for: `F(t) = fc cos(|speed| t) + fs sin(|speed| t)` written into `fc` and `fs` (length
    /// ndof, overwritten), the spin angle 0 along +x at t = 0 ([`Rotor::spin_angle`]). It grows
    /// as speed^2 (an unbalance `m e` at angle `a` gives `m e speed^2 (cos(speed t + a),
    /// sin(speed t + a))` on the x, y DOFs of its plane). `false` (and zeros) when the rotor
    /// has no unbalance. The unbalance-response analysis sweeps speed with it, without
    /// rebuilding the loads. Default: the wrapped rotor's, or no unbalance.
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        if let Some(r) = self.wrapped_rotor() {
            return r.unbalance_load_into(speed, fc, fs);
        }
        fc.fill(0.0);
        fs.fill(0.0);
        false
    }
    /// The shaft line, for mode shapes and deflected shapes along the rotor: stations in
    /// axial order, each its axial position and the DOFs of its lateral motion (FE nodes).
    /// Default: the wrapped rotor's, or none (a rigid rotor reports its output points instead).
    fn shaft_line(&self) -> Vec<ShaftStation> {
        self.wrapped_rotor()
            .map(|r| r.shaft_line())
            .unwrap_or_default()
    }
    /// The bearings' linear stiffness and damping at the model's speed (a nonlinear law's
    /// linear part; about an operating point, the tangent coefficients there), in config
    /// order: the undamped critical speed map's bearing lines (`k_xx`, `k_yy`) and the bearing
    /// loads of the random analyses. Default: the wrapped rotor's, or none.
    fn bearing_coefficients(&self) -> Vec<LateralBearingCoefficients> {
        self.wrapped_rotor()
            .map(|r| r.bearing_coefficients())
            .unwrap_or_default()
    }
    /// Each bearing's force on the rotor and its tangent stiffness with the rotor at `q` (at
    /// rest, q' = 0), in config order: the static bearing reactions at an equilibrium. Default:
    /// the wrapped rotor's, or none.
    fn bearing_reactions(&self, q: &[f64]) -> Vec<BearingReaction> {
        self.wrapped_rotor()
            .map(|r| r.bearing_reactions(q))
            .unwrap_or_default()
    }
    /// Each bearing's name and its position in base axes (m, undeflected), where the base
    /// motion reaches the rotor: the floor response spectra of `response_spectrum`. Default:
    /// the wrapped rotor's, or none.
    fn bearing_positions(&self) -> Vec<(String, [f64; 3])> {
        self.wrapped_rotor()
            .map(|r| r.bearing_positions())
            .unwrap_or_default()
    }
    /// The same rotor with every bearing replaced by an isotropic, undamped linear spring of
    /// stiffness `k` (N/m) in x and y, nothing else changed (the undamped critical speed map).
    /// `None` when the rotor cannot (the default).
    fn with_isotropic_bearings(&self, k: f64) -> Option<Box<dyn Model>> {
        let _ = k;
        None
    }
}

/// A bearing's linear lateral coefficients ([`Rotor::bearing_coefficients`]): its dynamic load
/// `f = k delta + c delta'` for the deflection `delta = (x, y)` at the bearing (local axes), the
/// eight coefficients of the usual bearing model (Lund, "Review of the concept of dynamic
/// coefficients for fluid film journal bearings", J. Tribology 109, 1987, 37-41; ROSS's
/// `kxx ... cyy`).
#[derive(Clone, Debug, PartialEq)]
pub struct LateralBearingCoefficients {
    pub name: String,
    /// `[[k_xx, k_xy], [k_yx, k_yy]]` (N/m).
    pub k: [[f64; 2]; 2],
    /// `[[c_xx, c_xy], [c_yx, c_yy]]` (N s/m).
    pub c: [[f64; 2]; 2],
}

impl LateralBearingCoefficients {
    /// The coefficients' lateral 2x2 blocks of a law's 3x3 `k` and `c` (x, y, z), `k` times
    /// `stiffness_scale`.
    pub fn lateral(
        name: impl Into<String>,
        k: &[[f64; 3]; 3],
        c: &[[f64; 3]; 3],
        stiffness_scale: f64,
    ) -> LateralBearingCoefficients {
        let block =
            |m: &[[f64; 3]; 3], s: f64| [[s * m[0][0], s * m[0][1]], [s * m[1][0], s * m[1][1]]];
        LateralBearingCoefficients {
            name: name.into(),
            k: block(k, stiffness_scale),
            c: block(c, 1.0),
        }
    }
    /// The direct stiffness in x (N/m).
    pub fn k_xx(&self) -> f64 {
        self.k[0][0]
    }
    /// The direct stiffness in y (N/m).
    pub fn k_yy(&self) -> f64 {
        self.k[1][1]
    }
}

/// A bearing's reaction at a rotor position ([`Rotor::bearing_reactions`]).
#[derive(Clone, Debug, PartialEq)]
pub struct BearingReaction {
    pub name: String,
    /// The bearing's deflection `delta = B q` (m), local x, y, z (z 0 without an axial DOF).
    pub deflection: [f64; 3],
    /// The force of the bearing on the rotor, `-(k delta + f_nl(delta, 0))` (N), local x, y, z:
    /// under gravity along -y it points up (+y).
    pub force: [f64; 3],
    /// The tangent stiffness `k + d f_nl / d delta (delta, 0)` (N/m), local axes.
    pub tangent_stiffness: [[f64; 3]; 3],
    /// The tangent damping `c + d f_nl / d delta' (delta, 0)` (N s/m), local axes.
    pub tangent_damping: [[f64; 3]; 3],
}

/// A station of the shaft line ([`Rotor::shaft_line`]): a node of an FE rotor.
#[derive(Clone, Debug, PartialEq)]
pub struct ShaftStation {
    /// Axial position from the rotor's left end (m).
    pub z: f64,
    /// DOF index of the lateral displacement x.
    pub x: usize,
    /// DOF index of the lateral displacement y.
    pub y: usize,
    /// DOF indices of the rotations theta_x, theta_y, when the station has them.
    pub tilt: Option<(usize, usize)>,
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
    // ---- The second-order system. ----

    /// Names of the degrees of freedom, in the order of q (`x, y, z, theta_x, theta_y`).
    fn dof_names(&self) -> &[String];
    /// Number of degrees of freedom.
    fn ndof(&self) -> usize {
        self.dof_names().len()
    }

    /// Mass matrix M(t) into `out` (ndof x ndof).
    fn mass(&self, t: f64, out: MatMut<'_, f64>);
    /// Damping matrix C(t) into `out`, time-varying parts (base Coriolis D_b) included.
    fn damping(&self, t: f64, out: MatMut<'_, f64>);
    /// Gyroscopic matrix G(t) into `out` (skew-symmetric, proportional to the speed).
    /// Default: zero (a model that does not spin).
    fn gyroscopic(&self, t: f64, mut out: MatMut<'_, f64>) {
        let _ = t;
        out.fill(0.0);
    }
    /// Stiffness matrix K(t) into `out`, time-varying parts (base stiffness K_b) included.
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>);
    /// The forcing F(t) into `out` (length ndof). A function of `t` alone: solvers cache it
    /// per time ([`crate::solver::Problem::rhs`]). Default: zero (forces come from force
    /// excitations, which [`build_model`] adds).
    fn forcing(&self, t: f64, out: &mut [f64]) {
        let _ = t;
        out.fill(0.0);
    }

    /// The time-invariant part of the forcing, `F_s` (length ndof, overwritten): gravity `M g`,
    /// constant forces; what the static equilibrium `K q + f_nl(q, 0) = F_s` balances
    /// ([`crate::analysis::static_equilibrium`]). It is also in [`Model::forcing`] (and among
    /// the 0-harmonic loads of [`Model::harmonic_loads_into`]); unbalance and base motion are not
    /// part of it. Default: zero.
    fn static_load_into(&self, out: &mut [f64]) {
        out.fill(0.0);
    }

    /// True when M, C, G and K do not depend on time. Default: true.
    fn is_time_invariant(&self) -> bool {
        true
    }
    /// The model with its time-varying matrix terms dropped (a copy if it has none). Linear
    /// frequency-domain analyses use this and say so.
    fn time_invariant_part(&self) -> Box<dyn Model> {
        self.clone_box()
    }
    /// A note on what [`Model::time_invariant_part`] drops, for analysis summaries.
    fn time_varying_note(&self) -> Option<String> {
        None
    }

    /// True when `f_nl` is identically zero.
    fn is_linear(&self) -> bool {
        true
    }
    /// The DOFs `f_nl` depends on and acts on, ascending (the DOFs of the nonlinear bearings'
    /// stations): a modal reduction keeps them as physical coordinates (Craig-Bampton
    /// boundary). Default: every DOF for a nonlinear model, none for a linear one.
    fn nonlinear_dofs(&self) -> Vec<usize> {
        if self.is_linear() {
            Vec::new()
        } else {
            (0..self.ndof()).collect()
        }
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
    /// Default: none (a model whose own [`Model::forcing`] is zero).
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        out.clear();
        Ok(())
    }
    /// [`Model::harmonic_loads_into`] into a new list.
    fn harmonic_loads(&self) -> Result<Vec<HarmonicLoad>> {
        let mut out = Vec::new();
        self.harmonic_loads_into(&mut out)?;
        Ok(out)
    }

    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Model>;

    // ---- Capabilities: the defaults say "not this kind of model". ----

    /// The rotor capability: `Some(self)` for a model that spins.
    fn rotor(&self) -> Option<&dyn Rotor> {
        None
    }
    /// The spin speed (rad/s): the rotor's, 0 for a model that does not spin.
    fn speed(&self) -> f64 {
        self.rotor().map_or(0.0, |r| r.spin_speed())
    }
    /// The same machine at spin speed `speed` (rad/s): [`Rotor::at_spin_speed`]; a copy for a model
    /// that does not spin (analyses refuse a nonzero speed for it first, [`require_rotor`]).
    fn at_speed(&self, speed: f64) -> Box<dyn Model> {
        match self.rotor() {
            Some(r) => r.at_spin_speed(speed),
            None => self.clone_box(),
        }
    }
    /// Named points whose planar motion outputs report (any number, any names). Default: none.
    fn output_points(&self) -> Vec<OutputPoint> {
        Vec::new()
    }

    /// The named scalar parameters [`Model::set_parameter`] can move. Default: none.
    fn parameters(&self) -> Vec<Parameter> {
        Vec::new()
    }
    /// Moves parameter `name` to `value` (SI) in place, the same model a rebuild with that
    /// value gives; an error names `name` when the model has no such parameter or the value is
    /// invalid. Continuation calls it at every corrector iteration: it should not allocate.
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let _ = value;
        Err(unknown_parameter("parameter", name, &self.parameters()))
    }

    /// The excitations attached to the model, in config order. Default: none.
    fn excitations(&self) -> &[Box<dyn Excitation>] {
        &[]
    }
    /// Appends the times (s) where the model's forcing is not smooth to `out`, unsorted: the
    /// time integration driver does not step across them ([`crate::solver::integrate`]).
    /// Default: those of its excitations ([`Excitation::breakpoints`]), so wrappers that pass
    /// [`Model::excitations`] through (`Forced`, `Reduced`) pass them through too.
    fn breakpoints(&self, out: &mut Vec<f64>) {
        for e in self.excitations() {
            e.breakpoints(out);
        }
    }
    /// The harmonic loads a harmonic `excitation` would produce on this model (it need not be
    /// attached), into `out` (overwritten, reusing its storage as
    /// [`Model::harmonic_loads_into`] does); used by frequency-response sweeps, once per
    /// frequency. `source` names it in the result. Default: an error (the model takes no base
    /// motion; force excitations are handled by [`crate::forced::Forced`]).
    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        let _ = out;
        Err(Error::not_applicable(
            source,
            format!("{}: this model takes no base motion", excitation.describe()),
        ))
    }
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
    /// Moves attached excitation `index` to frequency `omega` (rad/s) in place, as
    /// [`Excitation::with_frequency`] would and rebuilding the model from its config with it
    /// would: harmonic-balance continuation in an excitation frequency moves it three times per
    /// corrector iteration. `Ok(false)` when the model cannot (the default), and then the caller
    /// rebuilds it from its config; an error names the excitation when the new one is invalid.
    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        let _ = (index, omega);
        Ok(false)
    }
}

/// The points an amplitude output reports: the model's [`Model::output_points`], or, for a
/// model without any (a Duffing oscillator), one point per DOF named by it and moving along
/// its own axis (`x_row` the DOF's unit vector, `y_row` zero), so that every analysis reports
/// something under the model's own names.
pub fn reported_points(model: &dyn Model) -> Vec<OutputPoint> {
    let points = model.output_points();
    if !points.is_empty() {
        return points;
    }
    let n = model.ndof();
    model
        .dof_names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut x_row = vec![0.0; n];
            x_row[i] = 1.0;
            OutputPoint {
                name: name.clone(),
                x_row,
                y_row: vec![0.0; n],
            }
        })
        .collect()
}

/// Refuses a nonzero spin speed for a model without the rotor capability; `field` names the
/// config value (`analyses[0].speeds_rpm`).
pub fn require_rotor(model: &dyn Model, field: &str, speed: f64) -> Result<()> {
    if speed != 0.0 && model.rotor().is_none() {
        return Err(Error::invalid(
            field,
            format!(
                "a spin speed of {speed} rad/s needs a rotor model; this model does not spin (give 0 or leave it out)"
            ),
        ));
    }
    Ok(())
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
    /// True when the model turns base motion into loads (the base-motion capability): a base
    /// excitation on a model without it is refused by [`build_model`]. Default: false.
    fn takes_base_motion(&self) -> bool {
        false
    }
}

/// Builds the model of `config` with its excitations, as every caller should: refuses base
/// motion on a model that takes none (naming the excitation), builds the model with all the
/// excitations (config order; it uses the base-motion ones), and applies the force
/// excitations through [`crate::forced::Forced`] (the model itself unchanged when there are
/// none).
pub fn build_model(
    config: &dyn ModelConfig,
    excitations: &[Box<dyn Excitation>],
) -> Result<Box<dyn Model>> {
    for (i, e) in excitations.iter().enumerate() {
        e.validate(&crate::excitation_field(i))?;
        if e.force().is_none() && !config.takes_base_motion() {
            return Err(Error::invalid(
                crate::excitation_field(i),
                format!(
                    "{} moves the base, but this model ({}) takes no base motion; use a force excitation (e.g. type = \"harmonic_force\")",
                    e.describe(),
                    config.describe()
                ),
            ));
        }
    }
    let model = config.build(excitations)?;
    crate::forced::Forced::wrap(model, excitations)
}
