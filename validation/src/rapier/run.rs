//! One rapier run: the world stepped from t = 0 to `steps dt`, measured at every step.

use super::build::{Measurement, RapierRotor, RotorSpec};
use super::reference::{History, State};
use whirl_core::Result;

/// Runs rapier from `initial` at t = 0 for `steps` steps of `dt` and returns the measurements at
/// `t_n = n dt`, n = 0..=steps, and the disk's spin rate at the end (rad/s).
pub fn run(spec: &RotorSpec, initial: &State, dt: f64, steps: usize) -> Result<(History, f64)> {
    let mut rotor = RapierRotor::new(spec, initial, dt)?;
    let nb = spec.bearings.len();
    let mut h = History {
        times: Vec::with_capacity(steps + 1),
        q: Vec::with_capacity(steps + 1),
        deflections: vec![Vec::with_capacity(steps + 1); nb],
    };
    let mut m = Measurement {
        q: [0.0; 5],
        deflections: Vec::with_capacity(nb),
    };
    for n in 0..=steps {
        if n > 0 {
            rotor.step()?;
        }
        rotor.measure(&mut m)?;
        h.times.push(n as f64 * dt);
        h.q.push(m.q);
        for (i, d) in m.deflections.iter().enumerate() {
            h.deflections[i].push(*d);
        }
    }
    Ok((h, rotor.spin_rate()))
}
