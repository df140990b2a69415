//! Speed profiles Omega(t) for run-up and coast-down ([`crate::run_up`], docs/run-up.md): the
//! spin speed magnitude against time, its derivative Omega' and the spin angle
//! `phi(t) = integral_0^t Omega dt`, all in closed form (no quadrature error in the angle the
//! unbalance load and the order tracking use).
//!
//! - `linear`: Omega constant at `from_rpm` until `t_start`, then a ramp at the constant angular
//!   acceleration `alpha = (to - from) / (t_end - t_start)` (a coast-down when `to_rpm <
//!   from_rpm`), then constant at `to_rpm`;
//! - `table`: `(t_s, rpm)` pairs, linear interpolation (constant acceleration on each interval,
//!   so phi is piecewise quadratic), constant before the first and after the last time;
//! - `motor_torque`: the rotor driven by a motor torque `T` against a viscous drag `b Omega`,
//!   `I_p Omega' = T - b Omega` (a drive with a linear
//!   torque-speed characteristic), integrated in closed form:
//!   `Omega(t) = Omega_inf + (Omega_0 - Omega_inf) e^{-t/tau}`, `Omega_inf = T / b`,
//!   `tau = I_p / b` (`Omega = Omega_0 + T t / I_p` without drag). `T = 0` with drag is a
//!   coast-down. The rotor's vibration does not load the drive (the drive is ideal with
//!   respect to it: no Sommerfeld effect), which is said in the analysis notes.
//!
//! All speeds are magnitudes (>= 0); the spin sense is the model's.

use crate::error::{require_finite, require_non_negative, require_positive};
use crate::units::rpm_to_rad_s;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Most points of a `table` profile.
pub const MAX_TABLE_POINTS: usize = 100_000;

/// A speed profile (see the module doc); an inline table with its `type`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfile {
    /// A constant angular acceleration from `from_rpm` to `to_rpm` over `[t_start, t_end]`
    /// (s), constant speed outside it.
    Linear {
        /// speed before and at t_start (rpm, >= 0)
        from_rpm: f64,
        /// speed at and after t_end (rpm, >= 0; below from_rpm for a coast-down)
        to_rpm: f64,
        /// start of the ramp (s, >= 0; default 0)
        #[serde(default)]
        t_start: f64,
        /// end of the ramp (s, > t_start)
        t_end: f64,
    },
    /// Speeds at times, linearly interpolated (constant acceleration between the points),
    /// constant outside them.
    Table {
        /// times (s), strictly increasing, at least 2
        t_s: Vec<f64>,
        /// speeds at those times (rpm, >= 0)
        rpm: Vec<f64>,
    },
    /// A motor torque against a viscous drag, `I_p Omega' = T - b Omega`, closed form.
    MotorTorque {
        /// speed at t = 0 (rpm, >= 0)
        from_rpm: f64,
        /// motor torque T (N m, >= 0)
        torque_n_m: f64,
        /// viscous drag coefficient b (N m s/rad, >= 0; default 0)
        #[serde(default)]
        drag_n_m_s: f64,
        /// polar moment of inertia I_p of the rotor and the drive (kg m^2, > 0)
        polar_inertia_kg_m2: f64,
    },
}

/// The runtime form of a [`SpeedProfile`] (SI; the table's angles at its points precomputed):
/// [`Schedule::speed`], [`Schedule::acceleration`] and [`Schedule::angle`] allocate nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    kind: Kind,
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    /// Piecewise constant acceleration: times, speeds (rad/s), angles (rad) at the points.
    Piecewise {
        t: Vec<f64>,
        w: Vec<f64>,
        phi: Vec<f64>,
    },
    /// `Omega_inf + (Omega_0 - Omega_inf) e^{-t / tau}`; `tau = inf` for no drag (then
    /// `accel` is T / I_p).
    Exponential {
        w0: f64,
        w_inf: f64,
        tau: f64,
        accel: f64,
    },
}

impl SpeedProfile {
    /// Checks the fields (errors name `<field>.<name>`) and builds the [`Schedule`].
    pub fn schedule(&self, field: &str) -> Result<Schedule> {
        let f = |n: &str| format!("{field}.{n}");
        let kind = match self {
            SpeedProfile::Linear {
                from_rpm,
                to_rpm,
                t_start,
                t_end,
            } => {
                require_non_negative(&f("from_rpm"), *from_rpm)?;
                require_non_negative(&f("to_rpm"), *to_rpm)?;
                require_non_negative(&f("t_start"), *t_start)?;
                require_finite(&f("t_end"), &[*t_end])?;
                if *t_end <= *t_start {
                    return Err(Error::invalid(
                        f("t_end"),
                        format!("must exceed t_start = {t_start} s, got {t_end} s"),
                    ));
                }
                piecewise(
                    &[*t_start, *t_end],
                    &[rpm_to_rad_s(*from_rpm), rpm_to_rad_s(*to_rpm)],
                )
            }
            SpeedProfile::Table { t_s, rpm } => {
                if t_s.len() != rpm.len() {
                    return Err(Error::invalid(
                        f("rpm"),
                        format!(
                            "needs one speed per time: {} times, {} speeds",
                            t_s.len(),
                            rpm.len()
                        ),
                    ));
                }
                if t_s.len() < 2 || t_s.len() > MAX_TABLE_POINTS {
                    return Err(Error::invalid(
                        f("t_s"),
                        format!("needs 2 to {MAX_TABLE_POINTS} points, got {}", t_s.len()),
                    ));
                }
                require_finite(&f("t_s"), t_s)?;
                for (i, r) in rpm.iter().enumerate() {
                    require_non_negative(&format!("{field}.rpm[{i}]"), *r)?;
                }
                if let Some(i) = (1..t_s.len()).find(|&i| t_s[i] <= t_s[i - 1]) {
                    return Err(Error::invalid(
                        format!("{field}.t_s[{i}]"),
                        format!(
                            "times must increase strictly: {} s after {} s",
                            t_s[i],
                            t_s[i - 1]
                        ),
                    ));
                }
                if t_s[0] < 0.0 {
                    return Err(Error::invalid(
                        format!("{field}.t_s[0]"),
                        format!("must be >= 0 s, got {} s", t_s[0]),
                    ));
                }
                let w: Vec<f64> = rpm.iter().map(|r| rpm_to_rad_s(*r)).collect();
                piecewise(t_s, &w)
            }
            SpeedProfile::MotorTorque {
                from_rpm,
                torque_n_m,
                drag_n_m_s,
                polar_inertia_kg_m2,
            } => {
                require_non_negative(&f("from_rpm"), *from_rpm)?;
                require_non_negative(&f("torque_n_m"), *torque_n_m)?;
                require_non_negative(&f("drag_n_m_s"), *drag_n_m_s)?;
                require_positive(&f("polar_inertia_kg_m2"), *polar_inertia_kg_m2)?;
                let w0 = rpm_to_rad_s(*from_rpm);
                if *drag_n_m_s > 0.0 {
                    Kind::Exponential {
                        w0,
                        w_inf: torque_n_m / drag_n_m_s,
                        tau: polar_inertia_kg_m2 / drag_n_m_s,
                        accel: 0.0,
                    }
                } else {
                    Kind::Exponential {
                        w0,
                        w_inf: 0.0,
                        tau: f64::INFINITY,
                        accel: torque_n_m / polar_inertia_kg_m2,
                    }
                }
            }
        };
        let schedule = Schedule { kind };
        let ramp = if matches!(self, SpeedProfile::Table { .. }) {
            "t_s"
        } else {
            "t_end"
        };
        schedule.check_finite(field, ramp)?;
        Ok(schedule)
    }
}

/// The piecewise-constant-acceleration schedule through `(t, w)`, constant before and after.
fn piecewise(t: &[f64], w: &[f64]) -> Kind {
    let mut phi = Vec::with_capacity(t.len());
    // Constant speed w[0] from 0 to t[0].
    phi.push(w[0] * t[0]);
    for i in 1..t.len() {
        let dt = t[i] - t[i - 1];
        phi.push(phi[i - 1] + 0.5 * (w[i - 1] + w[i]) * dt);
    }
    Kind::Piecewise {
        t: t.to_vec(),
        w: w.to_vec(),
        phi,
    }
}

impl Schedule {
    /// Refuses a profile whose acceleration or angle overflows (a ramp over 1e-308 s, a drag
    /// or an inertia so small that `T / b` or `T / I_p` is not a finite number).
    fn check_finite(&self, field: &str, ramp: &str) -> Result<()> {
        let bad = |name: &str, what: &str| {
            Err(Error::invalid(
                format!("{field}.{name}"),
                format!("{what} is not a finite number: the profile cannot be followed"),
            ))
        };
        match &self.kind {
            Kind::Piecewise { t, w, phi } => {
                for i in 1..t.len() {
                    let a = (w[i] - w[i - 1]) / (t[i] - t[i - 1]);
                    if !a.is_finite() || !phi[i].is_finite() {
                        return bad(ramp, "the angular acceleration between two of its times");
                    }
                }
            }
            Kind::Exponential {
                w0,
                w_inf,
                tau,
                accel,
            } => {
                if tau.is_infinite() {
                    if !accel.is_finite() {
                        return bad("polar_inertia_kg_m2", "the acceleration T / I_p");
                    }
                } else if !(w_inf.is_finite() && *tau > 0.0 && *tau <= 1e15)
                    || !((w0 - w_inf) / tau).is_finite()
                {
                    return bad(
                        "drag_n_m_s",
                        "the final speed T / b, the time constant I_p / b or the acceleration",
                    );
                }
            }
        }
        Ok(())
    }

    /// The interval of a piecewise schedule holding `t`: `None` before the first point, `Some(i)`
    /// for `[t_i, t_{i+1})`, `Some(last)` after the last.
    fn interval(t: &[f64], at: f64) -> Option<usize> {
        if at < t[0] {
            return None;
        }
        // partition_point: the first index with t[i] > at.
        let k = t.partition_point(|&ti| ti <= at);
        Some(k - 1)
    }

    /// `(Omega, Omega', phi)` at time `at` (rad/s, rad/s^2, rad).
    pub fn state(&self, at: f64) -> (f64, f64, f64) {
        match &self.kind {
            Kind::Piecewise { t, w, phi } => match Self::interval(t, at) {
                None => (w[0], 0.0, w[0] * at),
                Some(i) if i + 1 == t.len() => (w[i], 0.0, phi[i] + w[i] * (at - t[i])),
                Some(i) => {
                    let a = (w[i + 1] - w[i]) / (t[i + 1] - t[i]);
                    let dt = at - t[i];
                    (w[i] + a * dt, a, phi[i] + w[i] * dt + 0.5 * a * dt * dt)
                }
            },
            Kind::Exponential {
                w0,
                w_inf,
                tau,
                accel,
            } => {
                if tau.is_infinite() {
                    (w0 + accel * at, *accel, w0 * at + 0.5 * accel * at * at)
                } else {
                    let e = (-at / tau).exp();
                    let d = w0 - w_inf;
                    (
                        w_inf + d * e,
                        -d * e / tau,
                        w_inf * at + d * tau * (1.0 - e),
                    )
                }
            }
        }
    }

    /// Omega(t) (rad/s, >= 0).
    pub fn speed(&self, t: f64) -> f64 {
        self.state(t).0
    }
    /// Omega'(t) (rad/s^2).
    pub fn acceleration(&self, t: f64) -> f64 {
        self.state(t).1
    }
    /// phi(t) = integral_0^t Omega (rad).
    pub fn angle(&self, t: f64) -> f64 {
        self.state(t).2
    }

    /// The largest speed over `[0, t_end]` (rad/s): the profile is monotone between its points
    /// (a table's maximum is at a point, the exponential's at an end).
    pub fn max_speed(&self, t_end: f64) -> f64 {
        let mut m = self.speed(0.0).max(self.speed(t_end));
        if let Kind::Piecewise { t, w, .. } = &self.kind {
            for (ti, wi) in t.iter().zip(w) {
                if *ti <= t_end {
                    m = m.max(*wi);
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The angle is the integral of the speed and the acceleration its derivative (central
    /// differences and Simpson's rule, to 1e-9 relative), for each kind of profile.
    #[test]
    fn angle_integrates_speed_and_acceleration_differentiates_it() {
        let profiles = [
            SpeedProfile::Linear {
                from_rpm: 100.0,
                to_rpm: 3000.0,
                t_start: 0.5,
                t_end: 2.0,
            },
            SpeedProfile::Linear {
                from_rpm: 3000.0,
                to_rpm: 0.0,
                t_start: 0.0,
                t_end: 2.5,
            },
            SpeedProfile::Table {
                t_s: vec![0.2, 1.0, 1.5, 2.2],
                rpm: vec![0.0, 1200.0, 1000.0, 2400.0],
            },
            SpeedProfile::MotorTorque {
                from_rpm: 200.0,
                torque_n_m: 5.0,
                drag_n_m_s: 0.02,
                polar_inertia_kg_m2: 0.1,
            },
            SpeedProfile::MotorTorque {
                from_rpm: 200.0,
                torque_n_m: 5.0,
                drag_n_m_s: 0.0,
                polar_inertia_kg_m2: 0.1,
            },
        ];
        for p in &profiles {
            let s = p.schedule("p").unwrap();
            // Simpson's rule on a fine grid (exact for the piecewise quadratics when the
            // grid has the breakpoints; 1e-9 for the exponential).
            let n = 30_000;
            let (a, b) = (0.0, 3.0);
            let h = (b - a) / n as f64;
            let mut integral = 0.0;
            for k in 0..n {
                let (t0, t1) = (a + k as f64 * h, a + (k + 1) as f64 * h);
                integral += h / 6.0 * (s.speed(t0) + 4.0 * s.speed(0.5 * (t0 + t1)) + s.speed(t1));
            }
            let phi = s.angle(b);
            assert!(
                (integral - phi).abs() <= 1e-9 * phi.abs(),
                "{p:?}: {integral} vs {phi}"
            );
            for t in [0.3, 0.77, 1.23, 1.9, 2.7] {
                let d = 1e-6;
                let fd = (s.speed(t + d) - s.speed(t - d)) / (2.0 * d);
                let a = s.acceleration(t);
                assert!(
                    (fd - a).abs() <= 1e-6 * (1.0 + a.abs()),
                    "{p:?} at {t}: {fd} vs {a}"
                );
            }
        }
    }

    #[test]
    fn linear_ramp_values_and_max_speed() {
        let s = SpeedProfile::Linear {
            from_rpm: 600.0,
            to_rpm: 0.0,
            t_start: 1.0,
            t_end: 3.0,
        }
        .schedule("p")
        .unwrap();
        let w = rpm_to_rad_s(600.0);
        assert_eq!(s.speed(0.5), w);
        assert!((s.speed(2.0) - 0.5 * w).abs() < 1e-12 * w);
        assert!((s.acceleration(2.0) + w / 2.0).abs() < 1e-12 * w);
        assert_eq!(s.speed(4.0), 0.0);
        // phi(3) = w * 1 + w * 2 / 2.
        assert!((s.angle(3.0) - 2.0 * w).abs() < 1e-12 * w);
        assert_eq!(s.max_speed(5.0), w);
    }

    #[test]
    fn bad_profiles_name_their_field() {
        let bad = [
            (
                SpeedProfile::Linear {
                    from_rpm: -1.0,
                    to_rpm: 1.0,
                    t_start: 0.0,
                    t_end: 1.0,
                },
                "p.from_rpm",
            ),
            (
                SpeedProfile::Linear {
                    from_rpm: 0.0,
                    to_rpm: 1.0,
                    t_start: 1.0,
                    t_end: 1.0,
                },
                "p.t_end",
            ),
            (
                SpeedProfile::Table {
                    t_s: vec![0.0, 1.0, 1.0],
                    rpm: vec![0.0, 1.0, 2.0],
                },
                "p.t_s[2]",
            ),
            (
                SpeedProfile::Table {
                    t_s: vec![0.0, 1.0],
                    rpm: vec![0.0],
                },
                "p.rpm",
            ),
            (
                SpeedProfile::MotorTorque {
                    from_rpm: 0.0,
                    torque_n_m: 1.0,
                    drag_n_m_s: 0.0,
                    polar_inertia_kg_m2: 0.0,
                },
                "p.polar_inertia_kg_m2",
            ),
        ];
        let more = [(
            SpeedProfile::Linear {
                from_rpm: 0.0,
                to_rpm: 1000.0,
                t_start: 0.0,
                t_end: 1e-308,
            },
            "p.t_end",
        )];
        for (p, field) in bad.into_iter().chain(more) {
            let e = p.schedule("p").unwrap_err().to_string();
            assert!(e.starts_with(field), "{e}");
        }
    }
}
