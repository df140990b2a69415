//! The configured rigid rotor as a rapier world: [`RotorSpec`] (what is built) and
//! [`RapierRotor`] (the world, one step, one measurement). See the module doc for the mapping.

use super::reference::State;
use rapier3d_f64::prelude::{
    MassProperties, PhysicsWorld, Pose, Real, RigidBodyBuilder, RigidBodyHandle, Rotation, Vector,
};
use whirl_core::{units, BaseMotion, BearingLaw, Error, Excitation, Model, ModelConfig, Result};
use whirl_models::rigid_rotor::NDOF;
use whirl_models::{RigidRotor, RigidRotorConfig};

/// The analysis name used in errors and reports.
pub const ANALYSIS: &str = "rapier_crosscheck";

/// One bearing as built: name, signed axial position from the disk (m) and its law, with the
/// paper's damping rule already applied.
#[derive(Debug, Clone)]
pub struct BearingSpec {
    pub name: String,
    /// m, along the shaft axis from the disk centre.
    pub position: f64,
    pub law: Box<dyn BearingLaw>,
}

/// Everything the rapier build needs, in SI units (speed in rad/s).
#[derive(Debug, Clone)]
pub struct RotorSpec {
    /// kg.
    pub mass: f64,
    /// Idd, kg m^2 (about the centre of mass).
    pub diametral_inertia: f64,
    /// Ipd, kg m^2.
    pub polar_inertia: f64,
    /// (ea, eb), m, body axes.
    pub eccentricity: [f64; 2],
    /// r0: the disk centre relative to the base origin, undeflected, base axes (m).
    pub center_of_mass: [f64; 3],
    /// Omega, rad/s.
    pub speed: f64,
    /// m/s^2; zero when not configured.
    pub gravity: [f64; 3],
    pub bearings: Vec<BearingSpec>,
    pub excitations: Vec<Box<dyn Excitation>>,
}

impl RotorSpec {
    /// The spec of a `rigid_rotor` config. Validates through [`RigidRotor::new`] (the same
    /// checks, the same messages) and takes the bearings as the model holds them (damping rule
    /// applied); the assembled bearing K and C are checked against the model's.
    pub fn from_config(
        config: &RigidRotorConfig,
        excitations: &[Box<dyn Excitation>],
    ) -> Result<Self> {
        let model = RigidRotor::new(config, excitations)?;
        // The bearings as the model assembled them: the damping rule (spec 2) is the model's.
        let bearings: Vec<BearingSpec> = model
            .bearings()
            .map(|(name, position, law)| BearingSpec {
                name: name.to_string(),
                position,
                law: law.clone_box(),
            })
            .collect();
        let spec = RotorSpec {
            mass: config.mass,
            diametral_inertia: config.diametral_inertia,
            polar_inertia: config.polar_inertia,
            eccentricity: config.eccentricity,
            center_of_mass: config.center_of_mass,
            speed: units::rpm_to_rad_s(config.speed_rpm),
            gravity: config.gravity.unwrap_or([0.0; 3]),
            bearings,
            excitations: excitations.to_vec(),
        };
        spec.check_against(&model)?;
        spec.check_representable()?;
        Ok(spec)
    }

    /// The spec of any model config: only `type = "rigid_rotor"` is representable.
    pub fn from_model_config(
        config: &dyn ModelConfig,
        excitations: &[Box<dyn Excitation>],
    ) -> Result<Self> {
        let value = toml::Value::try_from(config).map_err(|e| {
            Error::not_applicable(ANALYSIS, format!("cannot read the model config: {e}"))
        })?;
        let kind = value
            .get("type")
            .and_then(|t| t.as_str())
            .unwrap_or("?")
            .to_string();
        if kind != "rigid_rotor" {
            return Err(Error::not_applicable(
                ANALYSIS,
                format!(
                    "model type \"{kind}\" is not supported: the rapier build represents only \
                     type = \"rigid_rotor\""
                ),
            ));
        }
        let mut table = value;
        if let Some(t) = table.as_table_mut() {
            t.remove("type");
        }
        let rigid: RigidRotorConfig = table.try_into().map_err(|e| {
            Error::not_applicable(ANALYSIS, format!("cannot read the rigid_rotor config: {e}"))
        })?;
        Self::from_config(&rigid, excitations)
    }

    /// The bearings assembled as the model assembles them must give the model's K and C.
    fn check_against(&self, model: &RigidRotor) -> Result<()> {
        let (mut k, mut c) = ([[0.0; NDOF]; NDOF], [[0.0; NDOF]; NDOF]);
        for b in &self.bearings {
            let co = b.law.coefficients(self.speed);
            let s = b.position;
            let bm = [
                [1.0, 0.0, 0.0, 0.0, s],
                [0.0, 1.0, 0.0, -s, 0.0],
                [0.0, 0.0, 1.0, 0.0, 0.0],
            ];
            for i in 0..NDOF {
                for j in 0..NDOF {
                    for r in 0..3 {
                        for q in 0..3 {
                            k[i][j] += bm[r][i] * co.k[r][q] * bm[q][j];
                            c[i][j] += bm[r][i] * co.c[r][q] * bm[q][j];
                        }
                    }
                }
            }
        }
        let (mk, mc) = (model.bearing_stiffness(), model.bearing_damping());
        let close = |a: &[[f64; NDOF]; NDOF], b: &[[f64; NDOF]; NDOF]| {
            let scale = a.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
            a.iter()
                .flatten()
                .zip(b.iter().flatten())
                .all(|(x, y)| (x - y).abs() <= 1e-12 * scale.max(1.0))
        };
        if close(&k, &mk) && close(&c, &mc) {
            Ok(())
        } else {
            Err(Error::numerical(
                ANALYSIS,
                "the rapier build's bearings do not assemble to the model's K and C (the damping \
                 rule in validation/src/rapier/build.rs has drifted from models/src/rigid_rotor.rs)",
            ))
        }
    }

    /// Refuses what the rapier build cannot pose exactly.
    fn check_representable(&self) -> Result<()> {
        let mut axes: Vec<&str> = Vec::new();
        for e in &self.excitations {
            if let Some(h) = e.harmonic(self.speed) {
                if h.dof.index() >= 3 && h.amplitude != 0.0 && !axes.contains(&h.dof.name()) {
                    axes.push(h.dof.name());
                }
            }
        }
        if axes.len() > 1 {
            return Err(multi_axis_error(&axes.join(" and ")));
        }
        Ok(())
    }

    /// The base kinematics at `t`, summed over the excitations.
    pub fn base_motion(&self, t: f64) -> BaseMotion {
        let mut m = BaseMotion::default();
        for e in &self.excitations {
            e.base_motion(t, self.speed, &mut m);
        }
        m
    }

    /// The exact base pose: translation r_b and rotation `exp([theta_b]x)`. An error when the
    /// base rotates about more than one axis at `t` (a non-harmonic excitation can).
    pub fn base_pose(&self, base: &BaseMotion) -> Result<Pose> {
        let n = base.rotation.iter().filter(|v| **v != 0.0).count();
        if n > 1 {
            return Err(multi_axis_error("rotation_x, rotation_y, rotation_z"));
        }
        Ok(Pose::from_parts(
            vec3(base.displacement),
            Rotation::from_scaled_axis(vec3(base.rotation)),
        ))
    }

    /// True when some excitation rotates the base about Zb (yaw).
    pub fn has_base_yaw(&self) -> bool {
        self.excitations
            .iter()
            .any(|e| match e.harmonic(self.speed) {
                Some(h) => h.dof.index() == 5 && h.amplitude != 0.0,
                None => false,
            })
    }
}

fn multi_axis_error(axes: &str) -> Error {
    Error::not_applicable(
        ANALYSIS,
        format!(
            "base rotation about more than one axis at once ({axes}): the rapier build poses the \
             base by the rotation vector theta_b, which is the base's rotation only for rotation \
             about one axis"
        ),
    )
}

pub(crate) fn vec3(v: [f64; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

/// What one measurement gives: the ODE coordinates and every bearing's deflection, base axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    pub q: [f64; NDOF],
    pub deflections: Vec<[f64; 3]>,
}

/// The rapier world of one rotor at one time step.
pub struct RapierRotor<'a> {
    spec: &'a RotorSpec,
    world: PhysicsWorld,
    disk: RigidBodyHandle,
    base: RigidBodyHandle,
    dt: f64,
    steps: u64,
}

impl<'a> RapierRotor<'a> {
    /// The world at t = 0 with the disk in `initial` (ODE coordinates relative to the base).
    pub fn new(spec: &'a RotorSpec, initial: &State, dt: f64) -> Result<Self> {
        whirl_core::error::require_positive("rapier_crosscheck.dt", dt)?;
        let mut world = PhysicsWorld::new();
        world.gravity = vec3(spec.gravity);
        let ip = &mut world.integration_parameters;
        ip.dt = dt;
        // One substep: rapier's step is then exactly one symplectic Euler step.
        ip.num_solver_iterations = 1;
        ip.max_ccd_substeps = 0;
        ip.normalized_max_linear_velocity = Real::MAX;

        let bm = spec.base_motion(0.0);
        let pb = spec.base_pose(&bm)?;
        let base = world.bodies.insert(
            RigidBodyBuilder::kinematic_position_based()
                .pose(pb)
                .can_sleep(false)
                .build(),
        );

        let (q, qd) = (&initial.q, &initial.qd);
        let rb = pb.rotation;
        let wb = rb * vec3(bm.angular_velocity);
        // Tilt: the scaled axis (theta_x, theta_y, 0) sends e_z to (theta_y, -theta_x, 1) to
        // first order (spec 1); spin angle 0 at t = 0.
        let tilt = Rotation::from_scaled_axis(Vector::new(q[3], q[4], 0.0));
        let rd = rb * tilt;
        let axis_base = tilt * Vector::Z;
        let p = pb.transform_point(vec3(spec.center_of_mass) + Vector::new(q[0], q[1], q[2]));
        let omega = wb + rb * (Vector::new(qd[3], qd[4], 0.0) + axis_base * spec.speed);
        let v_p = vec3(bm.velocity)
            + wb.cross(p - pb.translation)
            + rb * Vector::new(qd[0], qd[1], qd[2]);
        let local_com = Vector::new(spec.eccentricity[0], spec.eccentricity[1], 0.0);
        let com = p + rd * local_com;
        let v_com = v_p + omega.cross(com - p);
        let disk = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(p, rd))
                .linvel(v_com)
                .angvel(omega)
                .additional_mass_properties(MassProperties::new(
                    local_com,
                    spec.mass,
                    Vector::new(
                        spec.diametral_inertia,
                        spec.diametral_inertia,
                        spec.polar_inertia,
                    ),
                ))
                .gyroscopic_forces_enabled(true)
                .allow_fast_rotation(true)
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0)
                .build(),
        );
        Ok(RapierRotor {
            spec,
            world,
            disk,
            base,
            dt,
            steps: 0,
        })
    }

    /// The current time `n dt` (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The rapier world (read only).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The disk's spin rate about its own axis (rad/s): the disk is free to spin, so this shows
    /// how far the bearing forces' small axial torque (eccentricity x force) moved it.
    pub fn spin_rate(&self) -> f64 {
        let d = &self.world.bodies[self.disk];
        d.angvel().dot(d.position().rotation * Vector::Z)
    }

    /// The bearing forces at the current state: the total force and the torque about the
    /// centre of mass (world axes), and each bearing's deflection and rate (base axes).
    fn bearing_loads(
        &self,
        base: &BaseMotion,
        pb: &Pose,
        deflections: Option<&mut Vec<[f64; 3]>>,
    ) -> (Vector, Vector) {
        let d = &self.world.bodies[self.disk];
        let pd = d.position();
        let axis = pd.rotation * Vector::Z;
        let local_com = Vector::new(self.spec.eccentricity[0], self.spec.eccentricity[1], 0.0);
        let com = pd.transform_point(local_com);
        let (v, w) = (d.linvel(), d.angvel());
        let rb_inv = pb.rotation.inverse();
        let wb_base = vec3(base.angular_velocity);
        let wb = pb.rotation * wb_base;
        let r0 = vec3(self.spec.center_of_mass);
        let (mut force, mut torque) = (Vector::ZERO, Vector::ZERO);
        let mut out = deflections;
        if let Some(o) = out.as_deref_mut() {
            o.clear();
        }
        for b in &self.spec.bearings {
            let s = b.position;
            let pt = pd.translation + axis * s;
            let housing = pb.transform_point(r0 + Vector::Z * s);
            let delta = rb_inv * (pt - housing);
            let v_pt = v + w.cross(pt - com);
            let v_h = vec3(base.velocity) + wb.cross(housing - pb.translation);
            let rate = rb_inv * (v_pt - v_h) - wb_base.cross(delta);
            let (dl, dr) = (delta.to_array(), rate.to_array());
            let co = b.law.coefficients(self.spec.speed);
            let mut f = [0.0; 3];
            b.law.nonlinear_force(&dl, &dr, &mut f);
            for i in 0..3 {
                for j in 0..3 {
                    f[i] += co.k[i][j] * dl[j] + co.c[i][j] * dr[j];
                }
            }
            let fw = -(pb.rotation * vec3(f));
            force += fw;
            torque += (pt - com).cross(fw);
            if let Some(o) = out.as_deref_mut() {
                o.push(dl);
            }
        }
        (force, torque)
    }

    /// One rapier step from `n dt` to `(n + 1) dt`: bearing forces from the state at `n dt`,
    /// base posed at `(n + 1) dt`.
    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        let bm = self.spec.base_motion(t);
        let pb = self.spec.base_pose(&bm)?;
        let (force, torque) = self.bearing_loads(&bm, &pb, None);
        {
            let d = &mut self.world.bodies[self.disk];
            d.reset_forces(false);
            d.reset_torques(false);
            d.add_force(force, true);
            d.add_torque(torque, true);
        }
        let next = self
            .spec
            .base_pose(&self.spec.base_motion((self.steps + 1) as f64 * self.dt))?;
        self.world.bodies[self.base].set_next_kinematic_position(next);
        self.world.step();
        self.steps += 1;
        // Divergence guard: a disk a metre off its undeflected place (or tilted past 60 degrees)
        // has left its bearings; symplectic Euler is stable only for omega_max dt < 2.
        let d = &self.world.bodies[self.disk];
        let pb = self.world.bodies[self.base].position();
        let off = d.translation() - pb.transform_point(vec3(self.spec.center_of_mass));
        let axis = pb.rotation.inverse() * (d.position().rotation * Vector::Z);
        let finite = off.is_finite() && d.linvel().is_finite() && d.angvel().is_finite();
        if !finite || off.length() > 1.0 || axis.z < 0.5 {
            return Err(Error::Solver {
                solver: format!("rapier (dt = {:e} s)", self.dt),
                t: self.time(),
                message: format!(
                    "the disk diverged ({:.3e} m off its undeflected place): the time step is \
                     too large for the stiffest mode",
                    off.length()
                ),
            });
        }
        Ok(())
    }

    /// The ODE coordinates and bearing deflections at the current time (see the module doc).
    pub fn measure(&self, out: &mut Measurement) -> Result<()> {
        let bm = self.spec.base_motion(self.time());
        let pb = self.spec.base_pose(&bm)?;
        // The kinematic base must sit where the excitations put it.
        let pk = self.world.bodies[self.base].position();
        debug_assert!((pk.translation - pb.translation).length() < 1e-12);
        let d = &self.world.bodies[self.disk];
        let pd = d.position();
        let rb_inv = pb.rotation.inverse();
        let x = rb_inv * (pd.translation - pb.translation) - vec3(self.spec.center_of_mass);
        let a = rb_inv * (pd.rotation * Vector::Z);
        out.q = [x.x, x.y, x.z, -a.y / a.z, a.x / a.z];
        self.bearing_loads(&bm, &pb, Some(&mut out.deflections));
        Ok(())
    }
}

/// The ODE model the spec came from, rebuilt (for callers holding only the spec's config).
pub(crate) fn rebuild_check(model: &dyn Model) -> Result<()> {
    if model.ndof() != NDOF {
        return Err(Error::not_applicable(
            ANALYSIS,
            format!(
                "the model has {} DOFs; the rapier build is the {NDOF}-DOF rigid rotor",
                model.ndof()
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper;
    use whirl_core::BaseDof;

    fn spec(excitations: &[Box<dyn Excitation>]) -> RotorSpec {
        let mut c = paper::table1_config();
        c.damping_ratio = Some(0.005);
        RotorSpec::from_config(&c, excitations).unwrap()
    }

    /// Building the world from a state and measuring it gives the state back, on a tilted,
    /// displaced base; the bearing deflections are `B q` to second order.
    #[test]
    fn initial_state_round_trips() {
        // Phases so that the base is displaced and tilted at t = 0.
        let harmonic = |motion, amplitude, phase| -> Box<dyn Excitation> {
            Box::new(whirl_models::BaseHarmonic {
                motion,
                amplitude,
                frequency_ratio: Some(0.5),
                frequency_hz: None,
                frequency_rpm: None,
                phase,
            })
        };
        let rot = harmonic(BaseDof::RotationY, 1e-3, 0.7);
        let tr = harmonic(BaseDof::TranslationX, 2e-4, 1.1);
        let s = spec(&[rot, tr]);
        assert!(s.base_motion(0.0).rotation[1].abs() > 1e-4);
        let state = State {
            q: [3e-5, -2e-5, 1e-6, 4e-5, -6e-5],
            qd: [1e-3, 2e-3, 0.0, -1e-3, 3e-3],
        };
        let r = RapierRotor::new(&s, &state, 1e-5).unwrap();
        let mut m = Measurement {
            q: [0.0; NDOF],
            deflections: Vec::new(),
        };
        r.measure(&mut m).unwrap();
        for i in 0..NDOF {
            assert!((m.q[i] - state.q[i]).abs() < 1e-12, "{i}: {:?}", m.q);
        }
        for (b, d) in s.bearings.iter().zip(&m.deflections) {
            let q = &state.q;
            let bq = [q[0] + b.position * q[4], q[1] - b.position * q[3], q[2]];
            // Second order: the axial s (1 - cos theta).
            let tol = b.position.abs() * (q[3] * q[3] + q[4] * q[4]) + 1e-13;
            for i in 0..3 {
                assert!((d[i] - bq[i]).abs() < tol, "{}: {d:?} vs {bq:?}", b.name);
            }
        }
    }

    #[test]
    fn two_rotation_axes_are_refused_by_name() {
        let c = paper::table1_config();
        let e = RotorSpec::from_config(
            &c,
            &[
                paper::base_excitation(BaseDof::RotationX, 1e-4, 0.5),
                paper::base_excitation(BaseDof::RotationY, 1e-4, 0.5),
            ],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("rapier_crosscheck: base rotation about more than one axis"),
            "{e}"
        );
        assert!(e.contains("rotation_x and rotation_y"), "{e}");
    }

    #[test]
    fn config_errors_keep_the_models_field_names() {
        let mut c = paper::table1_config();
        c.mass = -1.0;
        let e = RotorSpec::from_config(&c, &[]).unwrap_err().to_string();
        assert!(e.starts_with("model.mass"), "{e}");
    }
}
