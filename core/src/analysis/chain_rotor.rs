//! A lumped flexible rotor for tests and benchmarks of the linear analyses at any size: `nodes`
//! stations, each a disk (mass, diametral and polar inertia) with 4 DOFs (x, y, theta_x,
//! theta_y, the rigid rotor's sign conventions), consecutive stations joined by springs in
//! translation and tilt, the two end stations on anisotropic damped bearings (with moment springs). Not a beam
//! model (that is the `fe_rotor` plugin): only the sizes and the gyroscopic structure matter.

use crate::{Model, Rotor, WhirlPair};
use faer::MatMut;

/// See the module doc.
#[derive(Clone, Debug)]
pub struct ChainRotor {
    nodes: usize,
    speed: f64,
    names: Vec<String>,
}

impl ChainRotor {
    /// `nodes` stations (>= 2) at spin speed `speed` (rad/s).
    pub fn new(nodes: usize, speed: f64) -> Self {
        let names = (0..nodes)
            .flat_map(|i| ["x", "y", "theta_x", "theta_y"].map(|d| format!("{d}_{i}")))
            .collect();
        ChainRotor {
            nodes,
            speed,
            names,
        }
    }

    fn mass_of(i: usize) -> (f64, f64, f64) {
        let s = 1.0 + 0.3 * ((i * 7) % 5) as f64;
        (10.0 * s, 0.05 * s, 0.1 * s)
    }
}

impl Model for ChainRotor {
    fn dof_names(&self) -> &[String] {
        &self.names
    }

    fn mass(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in 0..self.nodes {
            let (m, id, _) = Self::mass_of(i);
            for (d, v) in [m, m, id, id].into_iter().enumerate() {
                out[(4 * i + d, 4 * i + d)] = v;
            }
        }
    }

    fn damping(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in [0, self.nodes - 1] {
            out[(4 * i, 4 * i)] += 200.0;
            out[(4 * i + 1, 4 * i + 1)] += 300.0;
        }
    }

    fn gyroscopic(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        for i in 0..self.nodes {
            let (_, _, ip) = Self::mass_of(i);
            out[(4 * i + 2, 4 * i + 3)] = self.speed * ip;
            out[(4 * i + 3, 4 * i + 2)] = -self.speed * ip;
        }
    }

    fn stiffness(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        let (k, kt) = (1e6, 1e4);
        for i in 0..self.nodes - 1 {
            for d in 0..4 {
                let kk = if d < 2 { k } else { kt };
                let (a, b) = (4 * i + d, 4 * (i + 1) + d);
                out[(a, a)] += kk;
                out[(b, b)] += kk;
                out[(a, b)] -= kk;
                out[(b, a)] -= kk;
            }
        }
        for i in [0, self.nodes - 1] {
            out[(4 * i, 4 * i)] += 2e5;
            out[(4 * i + 1, 4 * i + 1)] += 3e5;
            out[(4 * i + 2, 4 * i + 2)] += 2e3;
            out[(4 * i + 3, 4 * i + 3)] += 3e3;
        }
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn rotor(&self) -> Option<&dyn Rotor> {
        Some(self)
    }
}

impl Rotor for ChainRotor {
    fn spin_speed(&self) -> f64 {
        self.speed
    }

    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        Box::new(ChainRotor {
            speed,
            ..self.clone()
        })
    }

    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        (0..self.nodes)
            .flat_map(|i| {
                [
                    WhirlPair {
                        u: 4 * i,
                        v: 4 * i + 1,
                        v_sign: 1.0,
                    },
                    WhirlPair {
                        u: 4 * i + 3,
                        v: 4 * i + 2,
                        v_sign: -1.0,
                    },
                ]
            })
            .collect()
    }
}
