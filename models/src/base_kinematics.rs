//! Base kinematics of the rotors on a moving base: linearised in the base angles (spec section
//! 3, `shared/spec/rigid-rotor-on-moving-base.md`) or finite (`docs/large-rotations.md`).
//!
//! Both the rigid rotor and the FE rotor write their base-motion terms (spec 3: `F_b`, `D_b`,
//! `K_b`, gravity) from one [`FrameMotion`]: the base origin's acceleration, the base's angular
//! velocity and acceleration and gravity, all in base axes. Only how these follow from the
//! excitations' [`BaseMotion`] differs:
//!
//! - **linearised** (`base_kinematics = "linearised"`, the default; spec 1 and 3): the rotation
//!   angles `theta_b` are small, `w = theta_b'`, `a = theta_b''`, the origin's acceleration is
//!   taken as given in base axes, and gravity in base axes is `R^T g ~ g - theta_b x g`
//!   (first order in the angles; the constant part `g` is the load at `theta_b = 0`).
//! - **finite** (`base_kinematics = "finite"`): the base attitude is `R = exp([theta_b]x)`, the
//!   rotation angles taken as a rotation vector (axis times angle; for rotation about one axis,
//!   the angle about it, exactly as the rapier cross-check poses the base). Then, exactly
//!   (Bullo & Murray 1995; Sola, Deray & Atchuthan 2018, eq. 143-145, the right Jacobian):
//!
//!   ```text
//!   w   = J_r(theta) theta'                          (body angular velocity, base axes)
//!   a   = J_r(theta) theta'' + (d/dt J_r) theta'
//!   J_r = I - A(phi) [theta]x + B(phi) [theta]x^2,   phi = |theta|,
//!   A = (1 - cos phi) / phi^2,  B = (phi - sin phi) / phi^3
//!   a_b = R^T a_Ob    (the excitations' translation is Ob's, in inertial axes)
//!   g_b = R^T g       (gravity fixed in inertial space)
//!   ```
//!
//!   For rotation about one fixed axis `[theta]x theta' = 0`, so `w = theta'` and
//!   `a = theta''`: the linearised model's angular rates are then already exact, and what the
//!   finite kinematics changes is gravity and the axes of the base translation.
//!
//! The config's `gravity` is the inertial vector: gravity in base axes at `theta_b = 0`.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use whirl_core::BaseMotion;

/// How the base angles enter the equations of motion (module doc; docs/large-rotations.md).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum BaseKinematics {
    /// small base angles (spec 1, 3): w = theta_b', a = theta_b'', gravity g - theta_b x g
    #[default]
    Linearised,
    /// finite base rotation R = exp([theta_b]x) (theta_b a rotation vector): exact w, a,
    /// R^T a_Ob and R^T g
    Finite,
}

impl BaseKinematics {
    /// The config spelling.
    pub fn name(self) -> &'static str {
        match self {
            BaseKinematics::Linearised => "linearised",
            BaseKinematics::Finite => "finite",
        }
    }

    /// The base frame's motion at one instant from the excitations' kinematics `b` and the
    /// inertial gravity vector `gravity` (m/s^2; zero when off). No allocation.
    #[inline]
    pub fn frame(self, b: &BaseMotion, gravity: &[f64; 3]) -> FrameMotion {
        match self {
            BaseKinematics::Linearised => {
                let txg = cross(&b.rotation, gravity);
                FrameMotion {
                    acceleration: b.acceleration,
                    angular_velocity: b.angular_velocity,
                    angular_acceleration: b.angular_acceleration,
                    gravity: [
                        gravity[0] - txg[0],
                        gravity[1] - txg[1],
                        gravity[2] - txg[2],
                    ],
                }
            }
            BaseKinematics::Finite => finite_frame(b, gravity),
        }
    }
}

/// For `skip_serializing_if`: the default is not written back.
pub(crate) fn is_linearised(k: &BaseKinematics) -> bool {
    *k == BaseKinematics::Linearised
}

/// The base frame's motion as the equations of motion use it, all in base axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameMotion {
    /// Acceleration of the base origin Ob (m/s^2).
    pub acceleration: [f64; 3],
    /// Angular velocity w of the base (rad/s).
    pub angular_velocity: [f64; 3],
    /// Angular acceleration a = w' of the base (rad/s^2).
    pub angular_acceleration: [f64; 3],
    /// Gravity (m/s^2).
    pub gravity: [f64; 3],
}

pub(crate) fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `A(phi) = (1 - cos phi) / phi^2`, `B(phi) = (phi - sin phi) / phi^3` and their derivatives
/// divided by `phi`, `A'/phi`, `B'/phi` (finite at 0), from `phi^2`. Taylor series to `phi^6`
/// below `phi = 0.2` (the first omitted term is below 3e-13 relative there); above, the closed
/// forms with `1 - cos phi = 2 sin^2(phi / 2)`, whose cancellation costs about `180 eps / phi^4`
/// in `B'` (1e-11 at 0.2).
fn jacobian_coefficients(phi2: f64) -> (f64, f64, f64, f64) {
    if phi2 < 0.2 * 0.2 {
        let (p4, p6) = (phi2 * phi2, phi2 * phi2 * phi2);
        (
            0.5 - phi2 / 24.0 + p4 / 720.0 - p6 / 40320.0,
            1.0 / 6.0 - phi2 / 120.0 + p4 / 5040.0 - p6 / 362880.0,
            -1.0 / 12.0 + phi2 / 180.0 - p4 / 6720.0 + p6 / 453600.0,
            -1.0 / 60.0 + phi2 / 1260.0 - p4 / 60480.0 + p6 / 4989600.0,
        )
    } else {
        let phi = phi2.sqrt();
        let s = phi.sin();
        let h = (0.5 * phi).sin();
        let omc = 2.0 * h * h;
        let a = omc / phi2;
        let b = (phi - s) / (phi2 * phi);
        // A' = (phi sin phi - 2 (1 - cos phi)) / phi^3, B' = ((1 - cos phi) phi - 3 (phi - sin phi)) / phi^4.
        let da = (phi * s - 2.0 * omc) / (phi2 * phi2);
        let db = (omc * phi - 3.0 * (phi - s)) / (phi2 * phi2 * phi);
        (a, b, da, db)
    }
}

/// `J_r(theta) v = v - A theta x v + B theta x (theta x v)`.
fn right_jacobian(theta: &[f64; 3], a: f64, b: f64, v: &[f64; 3]) -> [f64; 3] {
    let tv = cross(theta, v);
    let ttv = cross(theta, &tv);
    [
        v[0] - a * tv[0] + b * ttv[0],
        v[1] - a * tv[1] + b * ttv[1],
        v[2] - a * tv[2] + b * ttv[2],
    ]
}

/// The exact frame of the rotation vector `b.rotation` (module doc).
fn finite_frame(b: &BaseMotion, gravity: &[f64; 3]) -> FrameMotion {
    let (th, thd, thdd) = (&b.rotation, &b.angular_velocity, &b.angular_acceleration);
    let (ca, cb, da, db) = jacobian_coefficients(dot(th, th));
    let w = right_jacobian(th, ca, cb, thd);
    let jdd = right_jacobian(th, ca, cb, thdd);
    // (d/dt J_r) theta' = -A' phi' theta x theta' + B' phi' theta x (theta x theta')
    //                     + B theta' x (theta x theta'),  phi' phi = theta . theta'.
    let tdt = dot(th, thd);
    let txd = cross(th, thd);
    let ttxd = cross(th, &txd);
    let dtxd = cross(thd, &txd);
    let mut alpha = [0.0; 3];
    for i in 0..3 {
        alpha[i] = jdd[i] - da * tdt * txd[i] + db * tdt * ttxd[i] + cb * dtxd[i];
    }
    let r = UnitQuaternion::from_scaled_axis(Vector3::new(th[0], th[1], th[2]));
    let to_base = |v: &[f64; 3]| -> [f64; 3] {
        let u = r.inverse_transform_vector(&Vector3::new(v[0], v[1], v[2]));
        [u.x, u.y, u.z]
    };
    FrameMotion {
        acceleration: to_base(&b.acceleration),
        angular_velocity: w,
        angular_acceleration: alpha,
        gravity: to_base(gravity),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// A smooth rotation vector about three axes at once, with its exact derivatives.
    fn motion(t: f64) -> BaseMotion {
        let amp = [0.35, -0.2, 0.5];
        let w = [1.3, 0.7, 2.1];
        let p = [0.3, 1.1, -0.4];
        let mut m = BaseMotion::default();
        for i in 0..3 {
            let (s, c) = (w[i] * t + p[i]).sin_cos();
            m.rotation[i] = amp[i] * s;
            m.angular_velocity[i] = amp[i] * w[i] * c;
            m.angular_acceleration[i] = -amp[i] * w[i] * w[i] * s;
        }
        m
    }

    fn rot(t: f64) -> Matrix3<f64> {
        let th = motion(t).rotation;
        *UnitQuaternion::from_scaled_axis(Vector3::new(th[0], th[1], th[2]))
            .to_rotation_matrix()
            .matrix()
    }

    /// The body angular velocity `[w]x = R^T R'` and its derivative, by central differences
    /// (h = 1e-5 s: truncation ~1e-10, round-off ~1e-11), equal the closed forms to 1e-8.
    #[test]
    fn finite_rates_equal_finite_differences_of_the_attitude() {
        let h = 1e-5;
        for &t in &[0.0, 0.37, 1.9, 4.2] {
            let f = BaseKinematics::Finite.frame(&motion(t), &[0.0; 3]);
            let omega_at = |t: f64| {
                let rd = (rot(t + h) - rot(t - h)) / (2.0 * h);
                let s = rot(t).transpose() * rd;
                [s[(2, 1)], s[(0, 2)], s[(1, 0)]]
            };
            let w = omega_at(t);
            for i in 0..3 {
                assert!(
                    (f.angular_velocity[i] - w[i]).abs() < 1e-8,
                    "t {t}: {:?} {w:?}",
                    f.angular_velocity
                );
            }
            let (wp, wm) = (
                BaseKinematics::Finite
                    .frame(&motion(t + h), &[0.0; 3])
                    .angular_velocity,
                BaseKinematics::Finite
                    .frame(&motion(t - h), &[0.0; 3])
                    .angular_velocity,
            );
            for i in 0..3 {
                let a = (wp[i] - wm[i]) / (2.0 * h);
                assert!(
                    (f.angular_acceleration[i] - a).abs() < 1e-8,
                    "t {t}: {:?} {a}",
                    f.angular_acceleration
                );
            }
        }
    }

    /// Small angles: the series branch equals the closed forms at the switch, and both
    /// kinematics agree to second order in the angle.
    #[test]
    fn series_and_linearised_limit() {
        let (lo, hi) = (
            jacobian_coefficients(0.2f64.powi(2) * (1.0 - 1e-12)),
            jacobian_coefficients(0.2f64.powi(2) * (1.0 + 1e-12)),
        );
        for (x, y) in [(lo.0, hi.0), (lo.1, hi.1), (lo.2, hi.2), (lo.3, hi.3)] {
            assert!((x - y).abs() < 1e-10 * x.abs(), "{x} {y}");
        }
        let g = [0.0, -9.81, 0.0];
        for eps in [1e-3, 1e-4] {
            let mut b = motion(0.8);
            for v in [
                &mut b.rotation,
                &mut b.angular_velocity,
                &mut b.angular_acceleration,
            ] {
                v.iter_mut().for_each(|x| *x *= eps);
            }
            b.acceleration = [0.1, 0.2, -0.3];
            let (l, f) = (
                BaseKinematics::Linearised.frame(&b, &g),
                BaseKinematics::Finite.frame(&b, &g),
            );
            for i in 0..3 {
                // Second order: |theta|^2 g, |theta| |a_Ob|, |theta| |theta'|.
                assert!(
                    (l.gravity[i] - f.gravity[i]).abs() < 10.0 * eps * eps,
                    "{l:?} {f:?}"
                );
                assert!(
                    (l.acceleration[i] - f.acceleration[i]).abs() < 1.0 * eps,
                    "{l:?} {f:?}"
                );
                assert!((l.angular_velocity[i] - f.angular_velocity[i]).abs() < 5.0 * eps * eps);
            }
        }
    }

    /// Rotation about one axis: w = theta', a = theta'' exactly; gravity turns by the angle:
    /// roll about x by 20 degrees turns g = (0, -g, 0) into (0, -g cos, g sin) in base axes.
    #[test]
    fn one_axis_is_exact_in_the_rates_and_turns_gravity() {
        let th = 20f64.to_radians();
        let b = BaseMotion {
            rotation: [th, 0.0, 0.0],
            angular_velocity: [0.4, 0.0, 0.0],
            angular_acceleration: [-0.3, 0.0, 0.0],
            acceleration: [0.0, 1.0, 0.0],
            ..Default::default()
        };
        let g = [0.0, -9.81, 0.0];
        let f = BaseKinematics::Finite.frame(&b, &g);
        assert_eq!(f.angular_velocity, [0.4, 0.0, 0.0]);
        assert_eq!(f.angular_acceleration, [-0.3, 0.0, 0.0]);
        let want = [0.0, -9.81 * th.cos(), 9.81 * th.sin()];
        let acc = [0.0, th.cos(), -th.sin()];
        for i in 0..3 {
            assert!((f.gravity[i] - want[i]).abs() < 1e-14, "{:?}", f.gravity);
            assert!(
                (f.acceleration[i] - acc[i]).abs() < 1e-15,
                "{:?}",
                f.acceleration
            );
        }
        let l = BaseKinematics::Linearised.frame(&b, &g);
        assert_eq!(l.gravity, [0.0, -9.81, 9.81 * th]);
    }
}
