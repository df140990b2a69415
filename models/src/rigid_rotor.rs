//! The rigid rotor on a moving base (El-Saeidy & Sticher 2010; `shared/spec/rigid-rotor-on-moving-base.md`,
//! sections 1-3, cited below as "spec").
//!
//! Degrees of freedom, relative to the base frame (spec 1): `q = [x, y, z, theta_x, theta_y]`.
//!
//! ```text
//! M q'' + (C + G + D_b(t)) q' + (K + K_b(t)) q + f_nl(q, q') = F_u(t) + F_b(t) (+ gravity)
//! ```
//!
//! - `M = diag(m, m, m, Idd, Idd)`.
//! - Bearings at signed axial positions `s_i` (negative behind the disk), deflection
//!   `delta_i = B_i q` with `B_i = [[1,0,0,0,s],[0,1,0,-s,0],[0,0,1,0,0]]` (spec 2);
//!   `K = sum B^T k_i B`, `C = sum B^T c_i B`, `f_nl = sum B^T f_nl,i(B q, B q')`.
//! - Gyroscopic (spec 3): `G[theta_x][theta_y] = +Omega Ipd`, `G[theta_y][theta_x] = -Omega Ipd`;
//!   with this sign forward whirl stiffens with speed (Table 3).
//! - Unbalance (paper Eq. 32-33, spec 3), spin angle `phi = Omega t`:
//!   `F_u = m Omega^2 [ea cos phi - eb sin phi, ea sin phi + eb cos phi, 0, 0, 0]`.
//! - Base motion (spec 3), base kinematics `a_b` (origin acceleration), `w` (angular velocity),
//!   `a` (angular acceleration), all in base axes; `r0` = `center_of_mass`:
//!   - translational load `F_b,t = -m (a_b + a x r0 + w x (w x r0))` on rows x, y, z;
//!   - Coriolis damping `D_b = 2 m [w]x` on the translational block;
//!   - base stiffness `K_b = m ([a]x + [w]x [w]x)` on the translational block;
//!   - rotational load `F_b,r = -Idd (a_x, a_y) - Omega Ipd (w_y, -w_x)` on rows theta_x, theta_y.
//!     This is the spec's sign of the gyroscopic term (the printed paper's F1 has the opposite
//!     sign; a full rigid-body simulation agrees with the spec).
//!
//! - Gravity `g` is fixed in inertial space (the config's `gravity`: the base axes at
//!   `theta_b = 0`); in base axes it is `R^T g`, which the linearised kinematics take to first
//!   order, `g - theta_b x g`, and the finite ones exactly: load `m g_b` on rows x, y, z
//!   ([`RigidRotor::gravity_load`]).
//!
//! `base_kinematics` ([`BaseKinematics`], `docs/large-rotations.md`) says where `a_b`, `w`, `a`
//! and `g_b` come from: the linearised kinematics of spec 1 (small angles, `w = theta_b'`), or
//! the finite rotation `R = exp([theta_b]x)` with the exact body rates, `a_b = R^T a_Ob` and
//! `R^T g`. The translational rows above are exact for any base rotation (a rigid base frame,
//! linear in q); with finite kinematics the rotational load is the exact moment that carries
//! the disk spinning at `Omega` relative to the base along at `q = 0`:
//! `-Idd a_x - Ipd Omega w_y - (Ipd - Idd) w_y w_z` on theta_x and
//! `-Idd a_y + Ipd Omega w_x + (Ipd - Idd) w_x w_z` on theta_y (Euler's equations in the base
//! frame; the `w_z` terms are second order and dropped by the linearised kinematics).
//!
//! Dropped, as the spec allows, with either kinematics: terms of second order in the base motion
//! times q in the tilt rows (e.g. base yaw rate `w_z` coupling the tilts and the spin; base
//! rates times the tilts, `Idd w^2 theta`, 1e-5 of the tilt stiffness at a ship's 20 degree
//! roll), and the change of the spin speed by `w_z`.

use crate::base_kinematics::{BaseKinematics, FrameMotion};
use faer::reborrow::ReborrowMut;
use faer::MatMut;
use serde::{Deserialize, Serialize};
use whirl_core::error::{require_finite, require_non_negative, require_positive};
use whirl_core::{
    excitation_field, units, BaseMotion, BearingLaw, Connection, Connections, DenseMut, Error,
    Excitation, HarmonicLoad, LateralBearingCoefficients, LoadList, Model, ModelConfig,
    OutputPoint, Parameter, RestraintWording, Result, Rotor, StationMap, WhirlPair,
};

/// Number of DOFs of the rigid rotor.
pub const NDOF: usize = 5;
type Mat5 = [[f64; NDOF]; NDOF];

/// One bearing: a name (used in outputs), its signed axial position relative to the disk
/// (m; the paper's left bearing at `-Ll`, right at `+Lr`) and its law.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct BearingConfig {
    /// names the bearing in outputs (`amax_<name>`); unique, not "disk"
    pub name: String,
    /// signed axial position from the disk centre along the shaft (the paper's left bearing at -Ll,
    /// right at +Lr)
    #[schemars(extend("x-unit" = "m"))]
    pub position: f64,
    /// the bearing law, an inline table with its `type` (see Bearing laws)
    pub law: Box<dyn BearingLaw>,
}

/// Rigid disk on a massless shaft in any number of bearings, on a moving base (El-Saeidy & Sticher
/// 2010). 5 DOF relative to the base: x, y, z, theta_x, theta_y.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RigidRotorConfig {
    /// disk mass m (> 0)
    #[schemars(extend("x-unit" = "kg"))]
    pub mass: f64,
    /// diametral moment of inertia Idd (> 0)
    #[schemars(extend("x-unit" = "kg m^2"))]
    pub diametral_inertia: f64,
    /// polar moment of inertia Ipd (> 0)
    #[schemars(extend("x-unit" = "kg m^2"))]
    pub polar_inertia: f64,
    /// [ea, eb], eccentricity of the centre of mass along the body axes a, b: the unbalance
    #[serde(default)]
    #[schemars(extend("x-unit" = "m"))]
    pub eccentricity: [f64; 2],
    /// r0, the disk centre relative to the base origin in base axes (undeflected); the paper's base
    /// origin is at the left bearing: [0, 0, Ll]
    #[serde(default)]
    #[schemars(extend("x-unit" = "m"))]
    pub center_of_mass: [f64; 3],
    /// rotor spin speed Omega: the speed of harmonic_response and the reference of
    /// `frequency_ratio`
    #[serde(default)]
    #[schemars(extend("x-unit" = "rpm"))]
    pub speed_rpm: f64,
    /// the paper's damping rule: every bearing gets c = 2 zeta sqrt(m sum(k_axial)) in all three
    /// directions; an alternative to per-bearing `c` (not both)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub damping_ratio: Option<f64>,
    /// gravity vector, fixed in inertial space: its components in base axes at theta_b = 0,
    /// e.g. [0.0, -9.81, 0.0]; it turns with the base (base axes: g - theta_b x g linearised,
    /// R^T g finite; docs/large-rotations.md)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m/s^2", "x-default" = "none (off)"))]
    pub gravity: Option<[f64; 3]>,
    /// "linearised" (small base angles, spec 3) or "finite" (base attitude exp([theta_b]x),
    /// theta_b a rotation vector: exact angular rates, R^T a_Ob, R^T g; time integration only,
    /// docs/large-rotations.md)
    #[serde(default, skip_serializing_if = "crate::base_kinematics::is_linearised")]
    #[schemars(extend("x-default" = "linearised"))]
    pub base_kinematics: BaseKinematics,
    /// array of tables `[[model.bearings]]`, at least one; together they must restrain all five
    /// DOFs
    pub bearings: Vec<BearingConfig>,
}

/// A built rigid rotor at one spin speed (see the module doc for the equations).
#[derive(Debug, Clone)]
pub struct RigidRotor {
    mass: f64,
    diametral_inertia: f64,
    polar_inertia: f64,
    eccentricity: [f64; 2],
    center_of_mass: [f64; 3],
    /// Inertial gravity (the base axes at theta_b = 0), m/s^2; zero when off.
    gravity: [f64; 3],
    kinematics: BaseKinematics,
    speed: f64,
    bearings: Vec<Bearing>,
    /// The bearings as connection elements (station `B_i`, law with `damping_ratio` applied),
    /// in config order.
    connections: Connections<BearingStation>,
    excitations: Vec<Box<dyn Excitation>>,
    /// False in [`Model::time_invariant_part`]: the base-rotation matrices D_b, K_b are dropped.
    time_varying_terms: bool,
    has_rotation: bool,
    nonlinear: bool,
    dof_names: Vec<String>,
    /// Assembled bearing stiffness and damping at this speed.
    k: Mat5,
    c: Mat5,
}

/// A bearing's name and axial position; its station and law are in [`RigidRotor::connections`].
#[derive(Debug, Clone)]
struct Bearing {
    name: String,
    position: f64,
}

impl Bearing {
    /// The 3x5 matrix B (spec 2).
    fn b(&self) -> [[f64; NDOF]; 3] {
        BearingStation(self.position).b()
    }
}

/// The station of a bearing at signed axial position `s` (the tuple's field): `delta = B q`
/// with `B = [[1, 0, 0, 0, s], [0, 1, 0, -s, 0], [0, 0, 1, 0, 0]]` (spec 2), in closed form for
/// the right-hand side: the library's sparse [`whirl_core::Station`] of the same `B` gives the
/// same numbers, bit for bit (a test compares them), but its index loads made the Fig. 14
/// `f_nl` about 2.5 times slower (38 ns instead of 15 ns per call, two cubic bearings).
#[derive(Debug, Clone, Copy)]
struct BearingStation(f64);

impl BearingStation {
    /// The 3x5 matrix B.
    fn b(&self) -> [[f64; NDOF]; 3] {
        let s = self.0;
        [
            [1.0, 0.0, 0.0, 0.0, s],
            [0.0, 1.0, 0.0, -s, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0],
        ]
    }
}

impl StationMap for BearingStation {
    fn ndof(&self) -> usize {
        NDOF
    }

    fn axes(&self) -> [bool; 3] {
        [true; 3]
    }

    fn dense_row(&self, r: usize) -> Vec<f64> {
        self.b()[r].to_vec()
    }

    #[inline]
    fn deflection(&self, q: &[f64]) -> [f64; 3] {
        let s = self.0;
        [q[0] + s * q[4], q[1] - s * q[3], q[2]]
    }

    #[inline]
    fn add_transpose(&self, f: &[f64; 3], out: &mut [f64]) {
        let s = self.0;
        out[0] += f[0];
        out[1] += f[1];
        out[2] += f[2];
        out[3] -= s * f[1];
        out[4] += s * f[0];
    }

    /// From B's structure: `a B` has the columns `a_0, a_1, a_2, -s a_1, s a_0`, and `B^T` maps
    /// rows the same way (40 multiply-adds instead of the dense 450).
    fn add_congruence(&self, a: &[[f64; 3]; 3], out: &mut impl DenseMut) {
        let s = self.0;
        // ab[r][j] = (a B)[r][j].
        let mut ab = [[0.0; NDOF]; 3];
        for r in 0..3 {
            ab[r] = [a[r][0], a[r][1], a[r][2], -s * a[r][1], s * a[r][0]];
        }
        for j in 0..NDOF {
            out.add_at(0, j, ab[0][j]);
            out.add_at(1, j, ab[1][j]);
            out.add_at(2, j, ab[2][j]);
            out.add_at(3, j, -(s * ab[1][j]));
            out.add_at(4, j, s * ab[0][j]);
        }
    }
}

/// `[v]x`, the cross-product matrix: `[v]x u = v x u`.
fn cross_matrix(v: &[f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn write(m: &Mat5, mut out: MatMut<'_, f64>) {
    for j in 0..NDOF {
        match out.rb_mut().col_mut(j).try_as_col_major_mut() {
            Some(col) => {
                for (i, v) in col.as_slice_mut().iter_mut().enumerate() {
                    *v = m[i][j];
                }
            }
            None => (0..NDOF).for_each(|i| out[(i, j)] = m[i][j]),
        }
    }
}

impl RigidRotorConfig {
    /// Validates every field; errors name `model.<field>`.
    pub fn validate(&self) -> Result<()> {
        require_positive("model.mass", self.mass)?;
        require_positive("model.diametral_inertia", self.diametral_inertia)?;
        require_positive("model.polar_inertia", self.polar_inertia)?;
        require_finite("model.eccentricity", &self.eccentricity)?;
        require_finite("model.center_of_mass", &self.center_of_mass)?;
        require_finite("model.speed_rpm", &[self.speed_rpm])?;
        if let Some(g) = &self.gravity {
            require_finite("model.gravity", g)?;
        }
        if let Some(z) = self.damping_ratio {
            require_non_negative("model.damping_ratio", z)?;
        }
        if self.bearings.is_empty() {
            return Err(Error::invalid(
                "model.bearings",
                "at least one bearing is needed",
            ));
        }
        for (i, b) in self.bearings.iter().enumerate() {
            let field = format!("model.bearings[{i}]");
            if b.name.trim().is_empty() {
                return Err(Error::invalid(format!("{field}.name"), "must not be empty"));
            }
            if let Some(j) = self.bearings[..i].iter().position(|o| o.name == b.name) {
                return Err(Error::invalid(
                    format!("{field}.name"),
                    format!("\"{}\" is already the name of model.bearings[{j}]", b.name),
                ));
            }
            if b.name == "disk" {
                return Err(Error::invalid(
                    format!("{field}.name"),
                    "\"disk\" is reserved for the disk centre",
                ));
            }
            require_finite(&format!("{field}.position"), &[b.position])?;
            b.law.validate(&format!("{field}.law"))?;
            if self.damping_ratio.is_some()
                && b.law
                    .coefficients(0.0)
                    .c
                    .iter()
                    .flatten()
                    .any(|v| *v != 0.0)
            {
                return Err(Error::invalid(
                    format!("{field}.law.c"),
                    "give either model.damping_ratio (the paper's rule) or per-bearing c, not both",
                ));
            }
        }
        Ok(())
    }
}

whirl_core::register_plugin!(Model, "rigid_rotor", RigidRotorConfig);

#[typetag::serde(name = "rigid_rotor")]
impl ModelConfig for RigidRotorConfig {
    fn build(&self, excitations: &[Box<dyn Excitation>]) -> Result<Box<dyn Model>> {
        Ok(Box::new(RigidRotor::new(self, excitations)?))
    }

    fn takes_base_motion(&self) -> bool {
        true
    }

    fn describe(&self) -> String {
        format!(
            "rigid rotor, m = {} kg, Idd = {} kg m^2, Ipd = {} kg m^2, {} bearings, {} rpm",
            self.mass,
            self.diametral_inertia,
            self.polar_inertia,
            self.bearings.len(),
            self.speed_rpm
        )
    }
}

impl RigidRotor {
    /// Validates `config` and `excitations` and builds the model.
    pub fn new(config: &RigidRotorConfig, excitations: &[Box<dyn Excitation>]) -> Result<Self> {
        config.validate()?;
        for (i, e) in excitations.iter().enumerate() {
            e.validate(&excitation_field(i))?;
        }
        let bearings: Vec<Bearing> = config
            .bearings
            .iter()
            .map(|b| Bearing {
                name: b.name.clone(),
                position: b.position,
            })
            .collect();
        let law_field = |i: usize| format!("model.bearings[{i}].law");
        let mut connections = Connections::new();
        for b in &config.bearings {
            connections.push(Connection::new(
                b.name.clone(),
                BearingStation(b.position),
                b.law.clone(),
            ));
        }
        connections.validate(law_field)?;
        if let Some(zeta) = config.damping_ratio {
            // Spec 2: Cr = Cl = aCr = aCl = 2 zeta sqrt(m (aKr + aKl)), summed over all bearings
            // (each law's `damping_rule_stiffness`, its axial stiffness).
            connections.apply_damping_rule(zeta, config.mass, "model.damping_ratio", law_field)?;
        }
        let mut rotor = RigidRotor {
            mass: config.mass,
            diametral_inertia: config.diametral_inertia,
            polar_inertia: config.polar_inertia,
            eccentricity: config.eccentricity,
            center_of_mass: config.center_of_mass,
            gravity: config.gravity.unwrap_or([0.0; 3]),
            kinematics: config.base_kinematics,
            speed: units::rpm_to_rad_s(config.speed_rpm),
            nonlinear: connections.is_nonlinear(),
            bearings,
            connections,
            excitations: excitations.to_vec(),
            time_varying_terms: true,
            has_rotation: false,
            dof_names: ["x", "y", "z", "theta_x", "theta_y"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            k: [[0.0; NDOF]; NDOF],
            c: [[0.0; NDOF]; NDOF],
        };
        rotor.has_rotation = rotor.base_rotates();
        rotor.assemble();
        rotor.check_restrained()?;
        Ok(rotor)
    }

    /// True when an excitation can rotate the base (a rotation DOF with nonzero amplitude, or
    /// an excitation that is not harmonic): the base-rotation terms D_b, K_b are then needed.
    fn base_rotates(&self) -> bool {
        self.excitations.iter().any(|e| e.rotates_base(self.speed))
    }

    /// K and C from the bearings at the current speed (spec 2).
    fn assemble(&mut self) {
        let (mut k, mut c) = ([[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        self.connections.add_linear(self.speed, &mut k, &mut c);
        self.k = k;
        self.c = c;
    }

    /// The bearings must restrain all five DOFs: the symmetric part of the bearings' tangent
    /// stiffness at rest (q = 0, the linear K plus the nonlinear laws' `d f_nl / d delta` there)
    /// must be positive definite; otherwise the rotor is free in some direction. The bearings
    /// are the rigid rotor's only restraint, so a set of clearance laws alone is refused.
    fn check_restrained(&self) -> Result<()> {
        self.connections.check_restrained(
            None,
            self.speed,
            &[0.0; NDOF],
            &self.dof_names,
            &RestraintWording {
                field: "model.bearings",
                elements: "bearings",
                model: "rotor",
            },
        )
    }

    /// The base kinematics at time `t`, summed over the excitations.
    #[inline]
    fn base(&self, t: f64) -> BaseMotion {
        let mut m = BaseMotion::default();
        for e in &self.excitations {
            e.base_motion(t, self.speed, &mut m);
        }
        m
    }

    /// The base frame's motion at `t` (base axes) under the model's kinematics.
    #[inline]
    fn frame(&self, t: f64) -> FrameMotion {
        self.kinematics.frame(&self.base(t), &self.gravity)
    }

    /// The gravity load `m g_b` on rows x, y, z, for gravity `g_b` in base axes (spec 3; the
    /// load at `theta_b = 0` is `m g`, the static part).
    #[inline]
    pub fn gravity_load(&self, g_b: &[f64; 3]) -> [f64; 3] {
        [self.mass * g_b[0], self.mass * g_b[1], self.mass * g_b[2]]
    }

    /// The base kinematics option of the model.
    pub fn base_kinematics(&self) -> BaseKinematics {
        self.kinematics
    }

    /// Refuses harmonic loads of a finite base rotation: its loads (gravity `R^T g`, ...) are
    /// not a finite sum of harmonics.
    fn check_harmonic_loads(&self, source: &str) -> Result<()> {
        if self.kinematics == BaseKinematics::Finite && self.has_rotation {
            return Err(finite_not_harmonic(source));
        }
        Ok(())
    }

    /// Disk mass m (kg).
    pub fn mass_kg(&self) -> f64 {
        self.mass
    }

    /// The bearing names, in config order.
    pub fn bearing_names(&self) -> Vec<&str> {
        self.bearings.iter().map(|b| b.name.as_str()).collect()
    }

    /// The bearings as the model uses them, in config order: name, axial position (m) and law,
    /// with `damping_ratio` already applied (spec 2).
    pub fn bearings(&self) -> impl Iterator<Item = (&str, f64, &dyn BearingLaw)> {
        self.bearings
            .iter()
            .zip(&self.connections)
            .map(|(b, c)| (b.name.as_str(), b.position, c.law()))
    }

    /// The assembled bearing stiffness K (spec 2).
    pub fn bearing_stiffness(&self) -> [[f64; NDOF]; NDOF] {
        self.k
    }

    /// The assembled bearing damping C (spec 2).
    pub fn bearing_damping(&self) -> [[f64; NDOF]; NDOF] {
        self.c
    }

    /// Loads of a harmonic base motion on one DOF (spec 3), as harmonic loads at 1x (first order
    /// in the amplitude) and, for rotations, the centripetal term `-m w x (w x r0)` at 0x and 2x
    /// (in that order), pushed onto `out`.
    fn write_base_loads(&self, h: &whirl_core::HarmonicMotion, source: &str, out: &mut LoadList) {
        let (m, idd, ipd, w) = (
            self.mass,
            self.diametral_inertia,
            self.polar_inertia,
            h.omega,
        );
        // u = A sin(w t + p) = uc cos(w t) + us sin(w t).
        let (uc, us) = (h.amplitude * h.phase.sin(), h.amplitude * h.phase.cos());
        let i = h.dof.index();
        let l = out.push(source, 1, w);
        let (fc, fs) = (&mut l.fc, &mut l.fs);
        if i >= 3 {
            // Gravity turning with the base, first order: m (g_b - g) = -m theta_b x g.
            let mut e = [0.0; 3];
            e[i - 3] = 1.0;
            let dg = self.gravity_load(&cross(&e, &self.gravity));
            for r in 0..3 {
                fc[r] -= uc * dg[r];
                fs[r] -= us * dg[r];
            }
        }
        if i < 3 {
            // F = -m a_b = m w^2 u  (paper Eq. 42-43 for x).
            fc[i] = m * w * w * uc;
            fs[i] = m * w * w * us;
            return;
        }
        let d = i - 3;
        // Angular velocity w_d = u' = w (-uc sin + us cos); acceleration a_d = -w^2 u.
        // Cos/sin amplitudes of the vector quantities along axis d:
        let (vel_c, vel_s) = (w * us, -w * uc);
        let (acc_c, acc_s) = (-w * w * uc, -w * w * us);
        let mut e = [0.0; 3];
        e[d] = 1.0;
        let axr0 = cross(&e, &self.center_of_mass);
        for r in 0..3 {
            // -m a x r0
            fc[r] -= m * acc_c * axr0[r];
            fs[r] -= m * acc_s * axr0[r];
        }
        // Rotational rows: -Idd (a_x, a_y) - Omega Ipd (w_y, -w_x).
        let (gx, gy) = match d {
            0 => (0.0, 1.0),  // w_x enters row theta_y with +Omega Ipd
            1 => (-1.0, 0.0), // w_y enters row theta_x with -Omega Ipd
            _ => (0.0, 0.0),
        };
        if d < 2 {
            fc[3 + d] -= idd * acc_c;
            fs[3 + d] -= idd * acc_s;
        }
        fc[3] += gx * self.speed * ipd * vel_c;
        fs[3] += gx * self.speed * ipd * vel_s;
        fc[4] += gy * self.speed * ipd * vel_c;
        fs[4] += gy * self.speed * ipd * vel_s;
        // Centripetal: -m w x (w x r0) with w = W cos(w t + p) e, W = A w:
        // = -m W^2 / 2 (1 + cos(2 w t + 2 p)) (e (e . r0) - r0).
        let big_w = h.amplitude * w;
        let mut v = [0.0; 3];
        for r in 0..3 {
            v[r] = e[r] * self.center_of_mass[d] - self.center_of_mass[r];
        }
        if big_w != 0.0 && v.iter().any(|x| *x != 0.0) {
            let a = -m * big_w * big_w / 2.0;
            let (s2, c2) = (2.0 * h.phase).sin_cos();
            let f0 = out.push(source, 0, 0.0);
            for r in 0..3 {
                f0.fc[r] = a * v[r];
            }
            let f2 = out.push(source, 2, 2.0 * w);
            for r in 0..3 {
                f2.fc[r] = a * v[r] * c2;
                f2.fs[r] = -a * v[r] * s2;
            }
        }
    }

    /// [`Model::excitation_loads`] pushed onto `out`.
    fn write_excitation_loads(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut LoadList,
    ) -> Result<()> {
        let h = excitation.harmonic(self.speed).ok_or_else(|| {
            Error::not_applicable(source, format!("{} is not harmonic", excitation.describe()))
        })?;
        if self.kinematics == BaseKinematics::Finite && h.dof.index() >= 3 && h.amplitude != 0.0 {
            return Err(finite_not_harmonic(source));
        }
        self.write_base_loads(&h, source, out);
        Ok(())
    }
}

impl Model for RigidRotor {
    fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    fn ndof(&self) -> usize {
        NDOF
    }

    /// `M = diag(m, m, m, Idd, Idd)` (spec 3).
    fn mass(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in 0..3 {
            out[(i, i)] = self.mass;
        }
        out[(3, 3)] = self.diametral_inertia;
        out[(4, 4)] = self.diametral_inertia;
    }

    /// `C + D_b(t)`, `D_b = 2 m [w]x` on the translational block (spec 3).
    fn damping(&self, t: f64, out: MatMut<'_, f64>) {
        let mut c = self.c;
        if self.time_varying_terms && self.has_rotation {
            let w = cross_matrix(&self.frame(t).angular_velocity);
            for i in 0..3 {
                for j in 0..3 {
                    c[i][j] += 2.0 * self.mass * w[i][j];
                }
            }
        }
        write(&c, out);
    }

    /// `G[theta_x][theta_y] = +Omega Ipd`, `G[theta_y][theta_x] = -Omega Ipd` (spec 3).
    fn gyroscopic(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        out[(3, 4)] = self.speed * self.polar_inertia;
        out[(4, 3)] = -self.speed * self.polar_inertia;
    }

    /// `K + K_b(t)`, `K_b = m ([a]x + [w]x [w]x)` on the translational block (spec 3).
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>) {
        let mut k = self.k;
        if self.time_varying_terms && self.has_rotation {
            let b = self.frame(t);
            let a = cross_matrix(&b.angular_acceleration);
            let w = cross_matrix(&b.angular_velocity);
            for i in 0..3 {
                for j in 0..3 {
                    let ww: f64 = (0..3).map(|p| w[i][p] * w[p][j]).sum();
                    k[i][j] += self.mass * (a[i][j] + ww);
                }
            }
        }
        write(&k, out);
    }

    /// `F_u(t) + F_b,t(t) + F_b,r(t)` and gravity `m g_b` (spec 3; module doc).
    fn forcing(&self, t: f64, out: &mut [f64]) {
        let (m, om) = (self.mass, self.speed);
        let (s, c) = whirl_core::math::sin_cos(om * t);
        let [ea, eb] = self.eccentricity;
        // Unbalance, paper Eq. 32-33.
        out[0] = m * om * om * (ea * c - eb * s);
        out[1] = m * om * om * (ea * s + eb * c);
        out[2] = 0.0;
        out[3] = 0.0;
        out[4] = 0.0;
        if self.excitations.is_empty() {
            let g = self.gravity_load(&self.gravity);
            for i in 0..3 {
                out[i] += g[i];
            }
            return;
        }
        let b = self.frame(t);
        let g = self.gravity_load(&b.gravity);
        for i in 0..3 {
            out[i] += g[i];
        }
        let r0 = &self.center_of_mass;
        let axr = cross(&b.angular_acceleration, r0);
        let wxr = cross(&b.angular_velocity, r0);
        let wwxr = cross(&b.angular_velocity, &wxr);
        for i in 0..3 {
            out[i] -= m * (b.acceleration[i] + axr[i] + wwxr[i]);
        }
        let (idd, ipd) = (self.diametral_inertia, self.polar_inertia);
        let (a, w) = (&b.angular_acceleration, &b.angular_velocity);
        out[3] -= idd * a[0] + om * ipd * w[1];
        out[4] -= idd * a[1] - om * ipd * w[0];
        if self.kinematics == BaseKinematics::Finite {
            // Euler's equations of the disk carried along at q = 0 (module doc).
            out[3] -= (ipd - idd) * w[1] * w[2];
            out[4] += (ipd - idd) * w[0] * w[2];
        }
    }

    /// Gravity `m g` on x, y, z (spec 3): the time-invariant part of `F`.
    fn static_load_into(&self, out: &mut [f64]) {
        out.fill(0.0);
        for i in 0..3 {
            out[i] = self.mass * self.gravity[i];
        }
    }

    fn is_time_invariant(&self) -> bool {
        !(self.time_varying_terms && self.has_rotation)
    }

    /// The model without D_b, K_b; with finite base kinematics, the linearised model's part
    /// (its harmonic loads first order in the base angles): the linear time-invariant
    /// approximation, e.g. for a starting state.
    fn time_invariant_part(&self) -> Box<dyn Model> {
        let mut r = self.clone();
        r.time_varying_terms = false;
        r.kinematics = BaseKinematics::Linearised;
        Box::new(r)
    }

    fn time_varying_note(&self) -> Option<String> {
        (!self.is_time_invariant()).then(|| {
            let mut s = "base rotation: the periodic matrices D_b(t) = 2m[w]x and K_b(t) = m([a]x + [w]x[w]x) are \
             dropped (their effect is second order in the base amplitude); loads are kept"
                .to_string();
            if self.kinematics == BaseKinematics::Finite {
                s.push_str(
                    "; base_kinematics = \"finite\" is replaced by the linearised kinematics \
                     (loads first order in the base angles)",
                );
            }
            s
        })
    }

    fn is_linear(&self) -> bool {
        !self.nonlinear
    }

    /// `f_nl = sum_i B_i^T f_nl,i(B_i q, B_i q')` (spec 2).
    fn nonlinear_force(&self, _t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        // Fixed sizes up front: no bounds checks below.
        let q: &[f64; NDOF] = q[..NDOF].try_into().expect("5 coordinates");
        let qd: &[f64; NDOF] = qd[..NDOF].try_into().expect("5 velocities");
        let out: &mut [f64; NDOF] = (&mut out[..NDOF]).try_into().expect("5 forces");
        *out = [0.0; NDOF];
        self.connections.add_nonlinear_force(q, qd, out);
    }

    /// `sum_i B_i^T (d f_nl,i / d delta) B_i`, and likewise for the velocity (spec 2).
    fn nonlinear_jacobian(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        d_q: MatMut<'_, f64>,
        d_qd: MatMut<'_, f64>,
    ) {
        let (mut jq, mut jqd) = ([[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        self.connections
            .add_nonlinear_jacobian(q, qd, &mut jq, &mut jqd);
        write(&jq, d_q);
        write(&jqd, d_qd);
    }

    fn harmonic_loads_into(&self, loads: &mut Vec<HarmonicLoad>) -> Result<()> {
        self.check_harmonic_loads("model.base_kinematics")?;
        let om = self.speed;
        let [ea, eb] = self.eccentricity;
        let mut out = LoadList::new(loads, NDOF);
        if om != 0.0 && (ea != 0.0 || eb != 0.0) {
            let l = out.push("unbalance", 1, om.abs());
            self.unbalance_load_into(om, &mut l.fc, &mut l.fs);
        }
        if self.gravity.iter().any(|g| *g != 0.0) {
            let l = out.push("gravity", 0, 0.0);
            l.fc[..3].copy_from_slice(&self.gravity_load(&self.gravity));
        }
        for (i, e) in self.excitations.iter().enumerate() {
            // Force excitations are applied by `whirl_core::forced::Forced`.
            if e.force().is_none() {
                self.write_excitation_loads(e.as_ref(), &excitation_field(i), &mut out)?;
            }
        }
        out.finish();
        Ok(())
    }

    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        loads: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        let mut out = LoadList::new(loads, NDOF);
        self.write_excitation_loads(excitation, source, &mut out)?;
        out.finish();
        Ok(())
    }

    fn excitations(&self) -> &[Box<dyn Excitation>] {
        &self.excitations
    }

    /// Replaces excitation `index` by its [`Excitation::with_frequency`] copy, validated as
    /// [`RigidRotor::new`] validates it: the same model a rebuild would give.
    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        let Some(e) = crate::excitation::moved_excitation(&self.excitations, index, omega)? else {
            return Ok(false);
        };
        self.excitations[index] = e;
        self.has_rotation = self.base_rotates();
        Ok(true)
    }

    /// The disk centre, then each bearing: `x = x + s theta_y`, `y = y - s theta_x` (spec 4).
    fn output_points(&self) -> Vec<OutputPoint> {
        let mut pts = vec![OutputPoint {
            name: "disk".into(),
            x_row: vec![1.0, 0.0, 0.0, 0.0, 0.0],
            y_row: vec![0.0, 1.0, 0.0, 0.0, 0.0],
        }];
        for b in &self.bearings {
            let br = b.b();
            pts.push(OutputPoint {
                name: b.name.clone(),
                x_row: br[0].to_vec(),
                y_row: br[1].to_vec(),
            });
        }
        pts
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn rotor(&self) -> Option<&dyn Rotor> {
        Some(self)
    }

    /// `speed` (rad/s), `eccentricity_a`, `eccentricity_b` (m) and each base excitation's
    /// parameters as `excitations[i].<name>`.
    fn parameters(&self) -> Vec<Parameter> {
        let mut p = vec![
            Parameter {
                name: "speed".into(),
                unit: "rad/s",
                value: self.speed,
                meaning: "spin speed Omega".into(),
            },
            Parameter {
                name: "eccentricity_a".into(),
                unit: "m",
                value: self.eccentricity[0],
                meaning: "unbalance eccentricity ea along body axis a (spec 3)".into(),
            },
            Parameter {
                name: "eccentricity_b".into(),
                unit: "m",
                value: self.eccentricity[1],
                meaning: "unbalance eccentricity eb along body axis b (spec 3)".into(),
            },
        ];
        for (i, e) in self.excitations.iter().enumerate() {
            if e.force().is_some() {
                continue;
            }
            p.extend(whirl_core::excitation::excitation_parameters(i, e.as_ref()));
        }
        p
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let field = "parameter";
        match name {
            "speed" => {
                require_finite(field, &[value])?;
                self.speed = value;
                self.assemble();
                return Ok(());
            }
            "eccentricity_a" | "eccentricity_b" => {
                require_finite(field, &[value])?;
                self.eccentricity[usize::from(name == "eccentricity_b")] = value;
                return Ok(());
            }
            _ => {}
        }
        let moved = whirl_core::excitation::split_excitation_parameter(name).and_then(|(i, p)| {
            let e = self.excitations.get(i)?;
            e.force().is_none().then(|| (i, e.with_parameter(p, value)))
        });
        match moved {
            Some((i, Some(e))) => {
                e.validate(&excitation_field(i))?;
                self.excitations[i] = e;
                self.has_rotation = self.base_rotates();
                Ok(())
            }
            _ => Err(whirl_core::model::unknown_parameter(
                field,
                name,
                &self.parameters(),
            )),
        }
    }
}

/// The error of a frequency-domain request on a finite base rotation, naming `source`.
pub(crate) fn finite_not_harmonic(source: &str) -> Error {
    Error::not_applicable(
        source,
        "base_kinematics = \"finite\": the loads of a finite base rotation (gravity R^T g, R^T a_Ob) \
         are not a finite sum of harmonics, so frequency-domain analyses (harmonic response, \
         harmonic balance, the linear steady state) do not apply; integrate in time, or use \
         base_kinematics = \"linearised\"",
    )
}

impl Rotor for RigidRotor {
    fn spin_speed(&self) -> f64 {
        self.speed
    }

    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        let mut r = self.clone();
        r.speed = speed;
        r.assemble();
        Box::new(r)
    }

    /// `m Omega^2 (ea cos(Omega t) - eb sin(Omega t), ea sin(Omega t) + eb cos(Omega t))` on
    /// x, y: the centre of mass at `(ea, eb)` in the body axes turning with the spin angle
    /// (paper Eq. 32-33; spec 3).
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        fc.fill(0.0);
        fs.fill(0.0);
        let [ea, eb] = self.eccentricity;
        if ea == 0.0 && eb == 0.0 {
            return false;
        }
        let f = self.mass * speed * speed;
        fc[..2].copy_from_slice(&[f * ea, f * eb]);
        fs[..2].copy_from_slice(&[-f * eb * speed.signum(), f * ea * speed.signum()]);
        true
    }

    /// Each bearing's lateral `k`, `c` at the model's speed (a nonlinear law's linear part).
    fn bearing_coefficients(&self) -> Vec<LateralBearingCoefficients> {
        self.bearings
            .iter()
            .zip(&self.connections)
            .map(|(b, c)| {
                let l = c.law().coefficients(self.speed);
                LateralBearingCoefficients::lateral(b.name.clone(), &l.k, &l.c, 1.0)
            })
            .collect()
    }

    /// Each bearing's deflection `B_i q`, force on the rotor `-(k_i delta + f_nl,i(delta, 0))`
    /// and tangent stiffness (spec 2).
    fn bearing_reactions(&self, q: &[f64]) -> Vec<whirl_core::BearingReaction> {
        self.connections.reactions(self.speed, q, 1.0)
    }

    /// Each bearing at `r0 + s e_z` in base axes (the shaft along Zb, `s` its signed position).
    fn bearing_positions(&self) -> Vec<(String, [f64; 3])> {
        let r0 = self.center_of_mass;
        self.bearings
            .iter()
            .map(|b| (b.name.clone(), [r0[0], r0[1], r0[2] + b.position]))
            .collect()
    }

    /// Every bearing a linear law `k` in x and y, no damping, no cross-coupling, its axial
    /// stiffness kept (the law's `k_zz` at the model's speed, so z stays restrained).
    /// `None` for `k` not finite and positive.
    fn with_isotropic_bearings(&self, k: f64) -> Option<Box<dyn Model>> {
        if !(k.is_finite() && k > 0.0) {
            return None;
        }
        let mut connections = Connections::new();
        for (b, c) in self.bearings.iter().zip(&self.connections) {
            let kz = c.law().coefficients(self.speed).k[2][2];
            connections.push(Connection::new(
                b.name.clone(),
                BearingStation(b.position),
                Box::new(crate::bearing::linear::Linear {
                    k: crate::bearing::Coefficients::Diagonal([k, k, kz]),
                    c: crate::bearing::Coefficients::default(),
                }),
            ));
        }
        let mut r = self.clone();
        r.connections = connections;
        r.nonlinear = false;
        r.assemble();
        Some(Box::new(r))
    }

    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        vec![
            WhirlPair {
                u: 0,
                v: 1,
                v_sign: 1.0,
            },
            WhirlPair {
                u: 4,
                v: 3,
                v_sign: -1.0,
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;
    use whirl_core::Station;

    const PAPER: &str = r#"
        mass = 5670.0
        diametral_inertia = 3550.0
        polar_inertia = 7100.0
        eccentricity = [1.0e-4, 1.0e-4]
        center_of_mass = [0.0, 0.0, 0.33]
        speed_rpm = 1000.0
        damping_ratio = 0.001
        [[bearings]]
        name = "left"
        position = -0.33
        law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }
        [[bearings]]
        name = "right"
        position = 0.67
        law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }
    "#;

    /// The structured `B^T a B` equals the dense triple product for a full, unsymmetric `a`.
    #[test]
    fn congruence_matches_the_dense_product() {
        let a = [[1.0, 2.0, -3.0], [0.5, -4.0, 6.0], [7.0, 8.0, 9.5]];
        for s in [-0.33, 0.67, 1.7] {
            let b = BearingStation(s);
            let mut out = [[0.25; NDOF]; NDOF];
            b.add_congruence(&a, &mut out);
            let bm = b.b();
            for i in 0..NDOF {
                for j in 0..NDOF {
                    let mut d = 0.25;
                    for r in 0..3 {
                        for c in 0..3 {
                            d += bm[r][i] * a[r][c] * bm[c][j];
                        }
                    }
                    assert!((out[i][j] - d).abs() <= 1e-14 * d.abs().max(1.0), "{i} {j}");
                }
            }
        }
    }

    /// The bearing formulas of the rigid rotor before the connection library, written out:
    /// `delta = B q`, `B^T f` and the structured `B^T a B` (spec 2).
    mod old {
        use super::NDOF;
        pub fn deflection(s: f64, q: &[f64]) -> [f64; 3] {
            [q[0] + s * q[4], q[1] - s * q[3], q[2]]
        }
        pub fn add_transpose(s: f64, f: &[f64; 3], out: &mut [f64; NDOF]) {
            out[0] += f[0];
            out[1] += f[1];
            out[2] += f[2];
            out[3] -= s * f[1];
            out[4] += s * f[0];
        }
        pub fn add_congruence(s: f64, a: &[[f64; 3]; 3], out: &mut [[f64; NDOF]; NDOF]) {
            let mut ab = [[0.0; NDOF]; 3];
            for r in 0..3 {
                ab[r] = [a[r][0], a[r][1], a[r][2], -s * a[r][1], s * a[r][0]];
            }
            for j in 0..NDOF {
                out[0][j] += ab[0][j];
                out[1][j] += ab[1][j];
                out[2][j] += ab[2][j];
                out[3][j] -= s * ab[1][j];
                out[4][j] += s * ab[0][j];
            }
        }
    }

    /// K, C, f_nl and its Jacobians of a rotor with a cross-coupled linear bearing and a cubic
    /// one equal the formulas before the connection library bit for bit, and the dense
    /// products `sum B^T a B`, `sum B^T f` to 1e-14 relative; the library's sparse `Station`
    /// of the same B gives the same numbers bit for bit.
    #[test]
    fn bearing_terms_equal_the_formulas_before_the_library() {
        let src = PAPER
            .replace("damping_ratio = 0.001\n", "")
            .replace(
                "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }\n        [[bearings]]",
                "law = { type = \"linear\", k = [[1.1e8, 2.0e7, -3.0e6], [-1.5e7, 0.9e8, 4.0e6], [1.0e6, 2.0e6, 1.2e8]], c = [[1.0e4, 3.0e3, 0.0], [-2.0e3, 1.5e4, 0.0], [0.0, 1.0e2, 2.0e4]] }\n        [[bearings]]",
            )
            .replace(
                "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }\n",
                "law = { type = \"cubic\", k1 = [0.8e8, 1.0e8, 0.7e8], k3 = [1.0e16, 2.0e16, 3.0e15], c = [1.0e4, 2.0e4, 3.0e4] }\n",
            );
        let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
        assert!(cfg.bearings[1].law.is_nonlinear() && !cfg.bearings[0].law.is_nonlinear());
        let r = RigidRotor::new(&cfg, &[]).unwrap();
        let laws: Vec<(f64, &dyn BearingLaw)> = cfg
            .bearings
            .iter()
            .map(|b| (b.position, b.law.as_ref()))
            .collect();
        let (mut k0, mut c0) = ([[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        for (s, law) in &laws {
            let co = law.coefficients(r.speed());
            old::add_congruence(*s, &co.k, &mut k0);
            old::add_congruence(*s, &co.c, &mut c0);
        }
        let k = mat(|o| r.stiffness(0.0, o));
        let c = mat(|o| r.damping(0.0, o));
        let q = [1e-4, -5e-5, 2e-5, 3e-4, -1e-4];
        let qd = [2e-3, 1e-3, -4e-4, 5e-3, 1e-3];
        let (mut f0, mut j0, mut jd0) = ([0.0; NDOF], [[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        for (s, law) in &laws {
            let (d, dd) = (old::deflection(*s, &q), old::deflection(*s, &qd));
            let mut f = [0.0; 3];
            law.nonlinear_force(&d, &dd, &mut f);
            old::add_transpose(*s, &f, &mut f0);
            let (mut a, mut ad) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
            law.nonlinear_jacobian(&d, &dd, &mut a, &mut ad);
            old::add_congruence(*s, &a, &mut j0);
            old::add_congruence(*s, &ad, &mut jd0);
        }
        let mut f = [0.0; NDOF];
        r.nonlinear_force(0.0, &q, &qd, &mut f);
        let (mut j, mut jd) = (Mat::zeros(NDOF, NDOF), Mat::zeros(NDOF, NDOF));
        r.nonlinear_jacobian(0.0, &q, &qd, j.as_mut(), jd.as_mut());
        assert_eq!(f, f0);
        // The library's sparse station of the same B, and the dense products.
        let sparse: Vec<Station> = laws
            .iter()
            .map(|(s, _)| {
                Station::new(
                    "b",
                    NDOF,
                    &[(0, 1.0), (4, *s)],
                    &[(1, 1.0), (3, -*s)],
                    Some(&[(2, 1.0)]),
                )
                .unwrap()
            })
            .collect();
        let mut fs = [0.0; NDOF];
        for ((_, law), st) in laws.iter().zip(&sparse) {
            let (d, dd) = st.deflection_pair(&q, &qd);
            let mut fl = [0.0; 3];
            law.nonlinear_force(&d, &dd, &mut fl);
            st.add_transpose(&fl, &mut fs);
        }
        assert_eq!(fs, f0);
        let mut fd = [0.0; NDOF];
        for (s, law) in &laws {
            let b = BearingStation(*s).b();
            let d: Vec<f64> = (0..3)
                .map(|r| (0..NDOF).map(|i| b[r][i] * q[i]).sum())
                .collect();
            let dd: Vec<f64> = (0..3)
                .map(|r| (0..NDOF).map(|i| b[r][i] * qd[i]).sum())
                .collect();
            let mut fl = [0.0; 3];
            law.nonlinear_force(&[d[0], d[1], d[2]], &[dd[0], dd[1], dd[2]], &mut fl);
            for i in 0..NDOF {
                fd[i] += (0..3).map(|r| b[r][i] * fl[r]).sum::<f64>();
            }
        }
        for i in 0..NDOF {
            assert!(
                (f[i] - fd[i]).abs() <= 1e-14 * fd[i].abs().max(1e-300) * 4.0,
                "f[{i}]"
            );
        }
        for (name, got, want) in [
            ("K", &k, k0),
            ("C", &c, c0),
            ("J", &j, j0),
            ("Jd", &jd, jd0),
        ] {
            let mut dense = [[0.0; NDOF]; NDOF];
            let mut sp = [[0.0; NDOF]; NDOF];
            for ((s, law), st) in laws.iter().zip(&sparse) {
                let a = match name {
                    "K" => law.coefficients(0.0).k,
                    "C" => law.coefficients(0.0).c,
                    _ => {
                        let (mut a, mut ad) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
                        let d = old::deflection(*s, &q);
                        law.nonlinear_jacobian(&d, &old::deflection(*s, &qd), &mut a, &mut ad);
                        if name == "J" {
                            a
                        } else {
                            ad
                        }
                    }
                };
                st.add_congruence(&a, &mut sp);
                let b = BearingStation(*s).b();
                for i in 0..NDOF {
                    for jj in 0..NDOF {
                        for p in 0..3 {
                            for m in 0..3 {
                                dense[i][jj] += b[p][i] * a[p][m] * b[m][jj];
                            }
                        }
                    }
                }
            }
            let scale = want.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..NDOF {
                for jj in 0..NDOF {
                    assert_eq!(got[(i, jj)], want[i][jj], "{name}[{i}][{jj}]");
                    assert_eq!(sp[i][jj], want[i][jj], "sparse {name}[{i}][{jj}]");
                    assert!(
                        (want[i][jj] - dense[i][jj]).abs() <= 1e-14 * scale,
                        "dense {name}[{i}][{jj}]"
                    );
                }
            }
        }
    }

    /// The paper's damping rule through the laws gives the C of the rule written out before
    /// the library (`c = 2 zeta sqrt(m (aKl + aKr))` in all three directions, spec 2), bit for
    /// bit, and the same K.
    #[test]
    fn damping_rule_equals_the_formula_before_the_library() {
        let r = paper(&[]);
        let c = 2.0 * 0.001 * (5670.0f64 * (1e8 + 1e8)).sqrt();
        let cm = [[c, 0.0, 0.0], [0.0, c, 0.0], [0.0, 0.0, c]];
        let (mut k0, mut c0) = ([[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        for s in [-0.33, 0.67] {
            old::add_congruence(
                s,
                &[[1e8, 0.0, 0.0], [0.0, 1e8, 0.0], [0.0, 0.0, 1e8]],
                &mut k0,
            );
            old::add_congruence(s, &cm, &mut c0);
        }
        assert_eq!(r.bearing_damping(), c0);
        assert_eq!(r.bearing_stiffness(), k0);
        for (_, _, law) in r.bearings() {
            assert_eq!(law.coefficients(0.0).c, cm);
        }
    }

    /// Bearings that all have zero tangent stiffness at rest (a cubic law without k1, as a
    /// clearance law) are refused: they are the rigid rotor's only restraint.
    #[test]
    fn all_clearance_bearings_are_refused() {
        let src = PAPER.replace(
            "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }",
            "law = { type = \"cubic\", k1 = [0.0, 0.0, 0.0], k3 = [1.0e16, 1.0e16, 1.0e16] }",
        );
        let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
        let e = RigidRotor::new(&cfg, &[]).unwrap_err().to_string();
        assert_eq!(
            e,
            "model.bearings: the bearings leave the rotor free: its x motion is not restrained \
             by any stiffness (bearings with zero tangent stiffness at rest, e.g. a clearance \
             law: left, right); nothing but its bearings restrains the rotor, and a clearance \
             law holds nothing at rest"
        );
        // With one stiff bearing beside it, it restrains.
        let src = src.replacen(
            "law = { type = \"cubic\", k1 = [0.0, 0.0, 0.0]",
            "law = { type = \"cubic\", k1 = [1.0e8, 1.0e8, 1.0e8]",
            1,
        );
        let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
        let e = RigidRotor::new(&cfg, &[]).unwrap_err().to_string();
        // One bearing cannot hold the tilts: theta_x is named, the clearance bearing hinted.
        assert!(e.contains("its theta_x motion"), "{e}");
        assert!(e.contains("clearance law: right"), "{e}");
    }

    fn paper(exc: &[Box<dyn Excitation>]) -> RigidRotor {
        let cfg: RigidRotorConfig = toml::from_str(PAPER).unwrap();
        RigidRotor::new(&cfg, exc).unwrap()
    }

    fn mat(f: impl Fn(MatMut<'_, f64>)) -> Mat<f64> {
        let mut m = Mat::zeros(NDOF, NDOF);
        f(m.as_mut());
        m
    }

    /// K equals the spec's printed matrix (spec 2) for the paper's two bearings.
    #[test]
    fn stiffness_matches_spec_closed_form() {
        let r = paper(&[]);
        let k = mat(|o| r.stiffness(0.0, o));
        let (kk, ll, lr) = (1e8, 0.33, 0.67);
        let expect = [
            [2.0 * kk, 0.0, 0.0, 0.0, lr * kk - ll * kk],
            [0.0, 2.0 * kk, 0.0, ll * kk - lr * kk, 0.0],
            [0.0, 0.0, 2.0 * kk, 0.0, 0.0],
            [
                0.0,
                ll * kk - lr * kk,
                0.0,
                lr * lr * kk + ll * ll * kk,
                0.0,
            ],
            [
                lr * kk - ll * kk,
                0.0,
                0.0,
                0.0,
                lr * lr * kk + ll * ll * kk,
            ],
        ];
        for i in 0..NDOF {
            for j in 0..NDOF {
                assert!(
                    (k[(i, j)] - expect[i][j]).abs() <= 1e-6,
                    "K[{i}][{j}] = {} vs {}",
                    k[(i, j)],
                    expect[i][j]
                );
            }
        }
        // The paper's damping rule: c = 2 zeta sqrt(m (aKr + aKl)).
        let c = mat(|o| r.damping(0.0, o));
        let cb = 2.0 * 0.001 * (5670.0f64 * 2e8).sqrt();
        assert!((c[(0, 0)] - 2.0 * cb).abs() < 1e-9 * cb);
        assert!((c[(4, 0)] - (lr - ll) * cb).abs() < 1e-9 * cb);
    }

    /// The gyroscopic matrix is skew and proportional to the speed.
    #[test]
    fn gyroscopic_is_skew() {
        let r = paper(&[]);
        let g = mat(|o| r.gyroscopic(0.0, o));
        let om = units::rpm_to_rad_s(1000.0);
        assert_eq!(g[(3, 4)], om * 7100.0);
        assert_eq!(g[(4, 3)], -om * 7100.0);
        let r2 = r.at_speed(2.0 * om);
        let g2 = mat(|o| r2.gyroscopic(0.0, o));
        assert_eq!(g2[(3, 4)], 2.0 * g[(3, 4)]);
    }

    /// The unbalance force rotates with the shaft at m Omega^2 |e| (paper Eq. 32-33).
    #[test]
    fn unbalance_force_magnitude_and_phase() {
        let r = paper(&[]);
        let om = r.speed();
        let mut f = [0.0; NDOF];
        for k in 0..8 {
            let t = 0.013 * k as f64;
            r.forcing(t, &mut f);
            let mag = (f[0] * f[0] + f[1] * f[1]).sqrt();
            let expect = 5670.0 * om * om * (2.0f64).sqrt() * 1e-4;
            assert!((mag - expect).abs() < 1e-10 * expect);
            // The force direction leads the spin angle by atan(eb/ea) = 45 degrees.
            let ang = f[1].atan2(f[0]);
            let d =
                (ang - om * t - std::f64::consts::FRAC_PI_4).rem_euclid(2.0 * std::f64::consts::PI);
            assert!(d < 1e-9 || (2.0 * std::f64::consts::PI - d) < 1e-9, "{d}");
        }
        // The harmonic description reproduces the time function.
        let loads = r.harmonic_loads().unwrap();
        let t = 0.0371;
        r.forcing(t, &mut f);
        for i in 0..NDOF {
            let h: f64 = loads
                .iter()
                .map(|l| l.fc[i] * (l.omega * t).cos() + l.fs[i] * (l.omega * t).sin())
                .sum();
            assert!((h - f[i]).abs() < 1e-9 * 5670.0 * om * om * 1e-4, "dof {i}");
        }
        // The rotor capability's unbalance at another speed (and the reverse spin) is the
        // forcing of the same rotor rebuilt at that speed.
        for speed in [0.5 * om, -0.7 * om] {
            let (mut fc, mut fs) = ([0.0; NDOF], [0.0; NDOF]);
            assert!(r
                .rotor()
                .unwrap()
                .unbalance_load_into(speed, &mut fc, &mut fs));
            let moved = r.at_speed(speed);
            for t in [0.0, 0.0123, 0.05] {
                moved.forcing(t, &mut f);
                let w = speed.abs() * t;
                for i in 0..NDOF {
                    let h = fc[i] * w.cos() + fs[i] * w.sin();
                    assert!(
                        (h - f[i]).abs() < 1e-9 * 5670.0 * om * om * 1e-4,
                        "dof {i} at {speed}"
                    );
                }
            }
        }
    }

    fn base(motion: whirl_core::BaseDof, amp: f64, phase: f64) -> Box<dyn Excitation> {
        Box::new(crate::BaseHarmonic {
            motion,
            amplitude: amp,
            frequency_ratio: Some(0.5),
            frequency_hz: None,
            frequency_rpm: None,
            phase,
        })
    }

    /// For every base DOF, the harmonic loads (0x, 1x, 2x) sum to the time-domain forcing,
    /// and a pure translation gives F = m X0 wb^2 sin(wb t) (paper Eq. 42-43).
    #[test]
    fn harmonic_base_loads_equal_time_forcing() {
        for dof in whirl_core::BaseDof::ALL {
            let r = paper(&[base(dof, 2e-4, 0.4)]);
            let loads = r.harmonic_loads().unwrap();
            let mut f = [0.0; NDOF];
            for k in 0..13 {
                let t = 0.0173 * k as f64;
                r.forcing(t, &mut f);
                for i in 0..NDOF {
                    let h: f64 = loads
                        .iter()
                        .map(|l| l.fc[i] * (l.omega * t).cos() + l.fs[i] * (l.omega * t).sin())
                        .sum();
                    assert!(
                        (h - f[i]).abs() < 1e-9 * (1.0 + f[i].abs()),
                        "{dof:?} dof {i} t {t}: {h} vs {}",
                        f[i]
                    );
                }
            }
        }
        let r = paper(&[base(whirl_core::BaseDof::TranslationX, 2e-4, 0.0)]);
        let wb = r.speed() / 2.0;
        let t = 0.021;
        let mut f = [0.0; NDOF];
        r.forcing(t, &mut f);
        let mut f0 = [0.0; NDOF];
        paper(&[]).forcing(t, &mut f0);
        assert!((f[0] - f0[0] - 5670.0 * 2e-4 * wb * wb * (wb * t).sin()).abs() < 1e-9);
    }

    fn with_gravity(kinematics: &str, exc: &[Box<dyn Excitation>]) -> RigidRotor {
        let src = PAPER.replace(
            "speed_rpm = 1000.0\n",
            &format!(
                "speed_rpm = 1000.0\ngravity = [0.3, -9.81, 0.7]\nbase_kinematics = \"{kinematics}\"\n"
            ),
        );
        let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
        RigidRotor::new(&cfg, exc).unwrap()
    }

    /// Gravity turns with the base: with the linearised kinematics the harmonic loads (the
    /// first-order `-m theta_b x g` at 1x) still sum to the time-domain forcing for every base
    /// DOF, and the forcing's turning part is `-m theta_b(t) x g` exactly (spec 3).
    #[test]
    fn turning_gravity_harmonic_loads_equal_time_forcing() {
        let g = [0.3, -9.81, 0.7];
        for dof in whirl_core::BaseDof::ALL {
            let r = with_gravity("linearised", &[base(dof, 2e-3, 0.4)]);
            let mut plain = r.clone();
            plain.gravity = [0.0; 3];
            let loads = r.harmonic_loads().unwrap();
            let (mut f, mut fp) = ([0.0; NDOF], [0.0; NDOF]);
            for k in 0..13 {
                let t = 0.0173 * k as f64;
                r.forcing(t, &mut f);
                for i in 0..NDOF {
                    let h: f64 = loads
                        .iter()
                        .map(|l| l.fc[i] * (l.omega * t).cos() + l.fs[i] * (l.omega * t).sin())
                        .sum();
                    assert!(
                        (h - f[i]).abs() < 1e-9 * (1.0 + f[i].abs()),
                        "{dof:?} {i} {t}"
                    );
                }
                plain.forcing(t, &mut fp);
                let txg = cross(&r.base(t).rotation, &g);
                for i in 0..NDOF {
                    let want = if i < 3 { 5670.0 * (g[i] - txg[i]) } else { 0.0 };
                    assert!(
                        (f[i] - fp[i] - want).abs() < 1e-9 * want.abs().max(1.0),
                        "{dof:?} {i}"
                    );
                }
            }
        }
    }

    /// Finite kinematics: the harmonic loads of a rotating base are refused naming the field; at
    /// a 20 degree roll about x the gravity load is `m R^T g` (closed form), the loads otherwise
    /// those of the linearised model (rotation about one axis: exact rates either way); and
    /// without rotation, or at small angles, the two options agree.
    #[test]
    fn finite_kinematics_turn_gravity_exactly() {
        let th0 = 20f64.to_radians();
        let roll = [base(whirl_core::BaseDof::RotationX, th0, 0.0)];
        let f = with_gravity("finite", &roll);
        let e = f.harmonic_loads().unwrap_err().to_string();
        assert!(
            e.starts_with("model.base_kinematics") && e.contains("finite"),
            "{e}"
        );
        let e = f
            .excitation_loads(f.excitations()[0].as_ref(), "excitations[0]")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("excitations[0]"), "{e}");
        // The time-invariant part is the linearised one and has loads.
        assert!(f.time_invariant_part().harmonic_loads().is_ok());
        assert!(f.time_varying_note().unwrap().contains("linearised"));
        let l = with_gravity("linearised", &roll);
        let g = [0.3, -9.81, 0.7];
        for t in [0.0, 0.11, 0.27, 0.5] {
            let th = f.base(t).rotation[0];
            let (c, s) = (th.cos(), th.sin());
            // R^T g for R the rotation about x by th.
            let gb = [g[0], c * g[1] + s * g[2], -s * g[1] + c * g[2]];
            let (mut ff, mut fl) = ([0.0; NDOF], [0.0; NDOF]);
            f.forcing(t, &mut ff);
            l.forcing(t, &mut fl);
            let glin = [g[0], g[1] + th * g[2], g[2] - th * g[1]];
            for i in 0..3 {
                let d = ff[i] - fl[i] - 5670.0 * (gb[i] - glin[i]);
                assert!(d.abs() < 1e-8, "t {t} row {i}: {d}");
            }
            assert_eq!((ff[3], ff[4]), (fl[3], fl[4]));
            assert_eq!(mat(|o| f.stiffness(t, o)), mat(|o| l.stiffness(t, o)));
            assert_eq!(mat(|o| f.damping(t, o)), mat(|o| l.damping(t, o)));
        }
        // No rotation: the same model.
        let tr = [base(whirl_core::BaseDof::TranslationY, 1e-4, 0.3)];
        let (a, b) = (with_gravity("finite", &tr), with_gravity("linearised", &tr));
        assert_eq!(a.harmonic_loads().unwrap(), b.harmonic_loads().unwrap());
        let (mut fa, mut fb) = ([0.0; NDOF], [0.0; NDOF]);
        a.forcing(0.3, &mut fa);
        b.forcing(0.3, &mut fb);
        assert_eq!(fa, fb);
    }

    /// Loads written into a reused list (left longer, with other names and values, by another
    /// model) equal a fresh list: the in-place writer leaves nothing stale, whether the list
    /// grows or shrinks (5, 2 and 1 loads: a base rotation with its centripetal 0x and 2x loads
    /// and a translation, an axial translation, the unbalance alone); the same for one
    /// excitation's loads (`excitation_loads_into`).
    #[test]
    fn loads_into_a_reused_list_equal_fresh() {
        use whirl_core::BaseDof::{RotationX, TranslationY, TranslationZ};
        let models = [
            paper(&[base(RotationX, 2e-4, 0.4), base(TranslationY, 1e-4, 0.3)]),
            paper(&[base(TranslationZ, 1e-4, 0.2)]),
            paper(&[]),
        ];
        let mut list = Vec::new();
        for (m, len) in models
            .iter()
            .zip([5, 2, 1])
            .chain(models.iter().zip([5, 2, 1]).rev())
        {
            m.harmonic_loads_into(&mut list).unwrap();
            assert_eq!(list.len(), len);
            assert_eq!(list, m.harmonic_loads().unwrap());
            for (i, e) in m.excitations().iter().enumerate() {
                let name = excitation_field(i);
                m.excitation_loads_into(e.as_ref(), &name, &mut list)
                    .unwrap();
                assert_eq!(list, m.excitation_loads(e.as_ref(), &name).unwrap());
                assert!(list.iter().all(|l| l.source == format!("excitations[{i}]")));
            }
        }
    }

    /// Moving an excitation's frequency in place gives the model a rebuild gives (forcing,
    /// damping, stiffness at several times), for a translation and for a rotation; a frequency
    /// the excitation rejects is an error naming it.
    #[test]
    fn excitation_frequency_in_place_equals_rebuild() {
        let cfg: RigidRotorConfig = toml::from_str(PAPER).unwrap();
        for dof in [
            whirl_core::BaseDof::TranslationZ,
            whirl_core::BaseDof::RotationY,
        ] {
            let exc = [base(dof, 2e-4, 0.4)];
            let omega = 2.0 * std::f64::consts::PI * 31.7;
            let mut r = RigidRotor::new(&cfg, &exc).unwrap();
            assert!(r.set_excitation_frequency(0, omega).unwrap());
            let rebuilt = RigidRotor::new(&cfg, &[exc[0].with_frequency(omega).unwrap()]).unwrap();
            for t in [0.0, 0.013, 0.41] {
                let (mut f, mut g) = ([0.0; NDOF], [0.0; NDOF]);
                r.forcing(t, &mut f);
                rebuilt.forcing(t, &mut g);
                assert_eq!(f, g, "{dof:?} t {t}");
                assert_eq!(mat(|o| r.damping(t, o)), mat(|o| rebuilt.damping(t, o)));
                assert_eq!(mat(|o| r.stiffness(t, o)), mat(|o| rebuilt.stiffness(t, o)));
            }
            assert_eq!(r.is_time_invariant(), rebuilt.is_time_invariant());
            assert!(!r.set_excitation_frequency(3, omega).unwrap());
            let e = r
                .set_excitation_frequency(0, f64::NAN)
                .unwrap_err()
                .to_string();
            assert!(e.contains("excitations[0]"), "{e}");
        }
    }

    /// Base rotation about Y makes C and K periodic (spec 3); the time-invariant part drops them.
    #[test]
    fn base_rotation_terms() {
        let r = paper(&[base(whirl_core::BaseDof::RotationY, 1e-3, 0.0)]);
        assert!(!r.is_time_invariant());
        let wb = r.speed() / 2.0;
        let t = 0.3;
        let wy = 1e-3 * wb * (wb * t).cos();
        let ay = -1e-3 * wb * wb * (wb * t).sin();
        let c = mat(|o| r.damping(t, o));
        let c0 = paper(&[]).bearing_damping();
        // D_b = 2 m [w]x: entry (0, 2) = 2 m w_y, (2, 0) = -2 m w_y.
        assert!((c[(0, 2)] - c0[0][2] - 2.0 * 5670.0 * wy).abs() < 1e-9);
        assert!((c[(2, 0)] - c0[2][0] + 2.0 * 5670.0 * wy).abs() < 1e-9);
        let k = mat(|o| r.stiffness(t, o));
        let k0 = paper(&[]).bearing_stiffness();
        // K_b = m ([a]x + [w]x^2): (0,0) = -m w_y^2, (0,2) = m a_y.
        assert!((k[(0, 0)] - k0[0][0] + 5670.0 * wy * wy).abs() < 1e-6);
        assert!((k[(0, 2)] - k0[0][2] - 5670.0 * ay).abs() < 1e-6);
        // Rotational load on theta_x: -Omega Ipd w_y (gyroscopic, the spec's sign).
        let mut f = [0.0; NDOF];
        r.forcing(t, &mut f);
        let mut fu = [0.0; NDOF];
        paper(&[]).forcing(t, &mut fu);
        assert!((f[3] - fu[3] + r.speed() * 7100.0 * wy).abs() < 1e-9);
        assert!((f[4] - fu[4] + 3550.0 * ay).abs() < 1e-9);
        let lti = r.time_invariant_part();
        assert!(lti.is_time_invariant());
        let c_lti = mat(|o| lti.damping(t, o));
        assert_eq!(c_lti[(0, 2)], c0[0][2]);
    }

    /// f_nl and its Jacobian for cubic bearings (spec 2), checked by finite differences.
    #[test]
    fn cubic_nonlinear_force_and_jacobian() {
        let cfg: RigidRotorConfig = toml::from_str(&PAPER.replace(
            "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }",
            "law = { type = \"cubic\", k1 = [1.0e8, 1.0e8, 1.0e8], k3 = [1.0e16, 1.0e16, 1.0e16] }",
        ))
        .unwrap();
        let r = RigidRotor::new(&cfg, &[]).unwrap();
        assert!(!r.is_linear());
        let q = [1e-4, -5e-5, 2e-5, 3e-4, -1e-4];
        let mut j = Mat::zeros(NDOF, NDOF);
        let mut jd = Mat::zeros(NDOF, NDOF);
        r.nonlinear_jacobian(0.0, &q, &[0.0; NDOF], j.as_mut(), jd.as_mut());
        for k in 0..NDOF {
            let h = 1e-9;
            let (mut p, mut m) = (q, q);
            p[k] += h;
            m[k] -= h;
            let (mut fp, mut fm) = ([0.0; NDOF], [0.0; NDOF]);
            r.nonlinear_force(0.0, &p, &[0.0; NDOF], &mut fp);
            r.nonlinear_force(0.0, &m, &[0.0; NDOF], &mut fm);
            for i in 0..NDOF {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - j[(i, k)]).abs() < 1e-5 * j[(k, k)].abs().max(1.0),
                    "J[{i}][{k}]"
                );
            }
        }
        // Left bearing x deflection x - Ll theta_y: its cube enters rows x and theta_y.
        let mut f = [0.0; NDOF];
        r.nonlinear_force(0.0, &q, &[0.0; NDOF], &mut f);
        let dl = q[0] - 0.33 * q[4];
        let dr = q[0] + 0.67 * q[4];
        assert!((f[0] - 1e16 * (dl.powi(3) + dr.powi(3))).abs() < 1e-9);
        assert!((f[4] - 1e16 * (-0.33 * dl.powi(3) + 0.67 * dr.powi(3))).abs() < 1e-9);
    }

    /// Through the plugin registry: `type` selects the model; a misspelt field is named.
    #[test]
    fn typetag_config_and_misspelt_field() {
        #[derive(serde::Deserialize)]
        struct Wrap {
            model: Box<dyn ModelConfig>,
        }
        let src = format!(
            "[model]\ntype = \"rigid_rotor\"\n{}",
            PAPER.replace("[[bearings]]", "[[model.bearings]]")
        );
        let w: Wrap = toml::from_str(&src).unwrap();
        assert_eq!(w.model.build(&[]).unwrap().ndof(), 5);
        let e = toml::from_str::<Wrap>(&src.replace("polar_inertia", "polar_inertai"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("polar_inertai"), "{e}");
        let e = toml::from_str::<Wrap>(&src.replace("rigid_rotor", "rigid_rotr"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("rigid_rotr"), "{e}");
    }

    #[test]
    fn bad_input_names_the_field() {
        let err = |src: &str| {
            let cfg: RigidRotorConfig = toml::from_str(src).unwrap();
            RigidRotor::new(&cfg, &[]).unwrap_err().to_string()
        };
        assert!(err(&PAPER.replace("mass = 5670.0", "mass = -1.0")).starts_with("model.mass:"));
        assert!(
            err(&PAPER.replace("polar_inertia = 7100.0", "polar_inertia = 0.0"))
                .starts_with("model.polar_inertia:")
        );
        let e = err(&PAPER.replace(
            "k = [1.0e8, 1.0e8, 1.0e8] }\n        [[bearings]]",
            "k = [0.0, 0.0, 0.0] }\n        [[bearings]]",
        ));
        assert!(
            e.starts_with("model.bearings: the bearings leave the rotor free"),
            "{e}"
        );
        assert!(e.contains("left"), "{e}");
        let e = err(&PAPER.replace("name = \"right\"", "name = \"left\""));
        assert!(e.starts_with("model.bearings[1].name"), "{e}");
        let e = err(&PAPER.replace("law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }\n        [[bearings]]",
            "law = { type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8], c = [1.0, 1.0, 1.0] }\n        [[bearings]]"));
        assert!(e.starts_with("model.bearings[0].law.c"), "{e}");
        // No axial stiffness at all: z is free.
        let e = err(&PAPER.replace("k = [1.0e8, 1.0e8, 1.0e8]", "k = [1.0e8, 1.0e8, 0.0]"));
        assert!(e.contains("its z motion"), "{e}");
    }
}
