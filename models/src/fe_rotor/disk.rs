//! Rigid disks and point masses at nodes, and the disks' unbalances.
//!
//! A disk at node `n` adds its mass `m` to the node's x, y (and z when axial) DOFs, its
//! diametral inertia `Id` to theta_x and theta_y, and its polar inertia to the gyroscopic matrix
//! per unit speed: `G[theta_x][theta_y] = +Ip`, `G[theta_y][theta_x] = -Ip` (spec section 3,
//! ROSS's `DiskElement.G`). From its geometry (Friswell et al. 2010, appendix 1; ROSS's
//! `DiskElement.from_geometry`), a hollow cylinder of width `w`, diameters `d_o`, `d_i`:
//!
//! ```text
//! m = rho pi w (d_o^2 - d_i^2) / 4,   Ip = m (d_o^2 + d_i^2) / 8,   Id = Ip / 2 + m w^2 / 12
//! ```
//!
//! An unbalance `m e` (kg m) at angle `a` (from the rotor's reference mark, in the sense of the
//! spin) on a disk gives, at spin speed Omega and spin angle `Omega t` (0 along +x at t = 0),
//! the force `m e Omega^2 (cos(Omega t + a), sin(Omega t + a))` on the disk node's x, y
//! (the rigid rotor's Eq. 32-33; ROSS's `_unbalance_force`).

/// A built disk.
#[derive(Clone, Debug, PartialEq)]
pub struct Disk {
    /// The output point's name (the config's `name`, or `disk_<i>`).
    pub name: String,
    pub node: usize,
    /// kg.
    pub mass: f64,
    /// kg m^2.
    pub diametral_inertia: f64,
    /// kg m^2.
    pub polar_inertia: f64,
    /// Unbalance magnitude `m e` (kg m), 0 for none.
    pub unbalance: f64,
    /// Unbalance angle (rad).
    pub unbalance_angle: f64,
}

/// A point mass at a node (translational inertia only).
#[derive(Clone, Debug, PartialEq)]
pub struct PointMass {
    pub node: usize,
    /// kg.
    pub mass: f64,
}

/// Mass and inertias `(m, Id, Ip)` of a hollow cylinder of width `w`, diameters `d_o`, `d_i`
/// and density `rho` (module doc).
pub fn cylinder_inertia(width: f64, outer: f64, inner: f64, density: f64) -> (f64, f64, f64) {
    let m = density * std::f64::consts::PI * width * (outer * outer - inner * inner) / 4.0;
    let ip = m * (outer * outer + inner * inner) / 8.0;
    let id = ip / 2.0 + m * width * width / 12.0;
    (m, id, ip)
}

impl Disk {
    /// Adds the unbalance force of this disk at spin speed `speed` (rad/s) to `fc`, `fs`
    /// (`F = fc cos(|speed| t) + fs sin(|speed| t)`), on DOFs `x`, `y`.
    pub fn add_unbalance(&self, speed: f64, x: usize, y: usize, fc: &mut [f64], fs: &mut [f64]) {
        if self.unbalance == 0.0 {
            return;
        }
        let f = self.unbalance * speed * speed;
        let (s, c) = self.unbalance_angle.sin_cos();
        let sg = speed.signum();
        fc[x] += f * c;
        fc[y] += f * s;
        fs[x] -= sg * f * s;
        fs[y] += sg * f * c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ROSS's docstring: `DiskElement.from_geometry(0, steel, 0.07, 0.05, 0.28)` has
    /// `Ip = 0.32956362089137037` (and the rotor example's m = 32.58972765, Id = 0.17808928).
    #[test]
    fn geometry_matches_ross() {
        let (m, id, ip) = cylinder_inertia(0.07, 0.28, 0.05, 7810.0);
        assert!((ip - 0.32956362089137037).abs() <= 1e-15 * ip, "{ip}");
        assert!((m - 32.58972765).abs() <= 1e-8, "{m}");
        assert!((id - 0.17808928).abs() <= 1e-8, "{id}");
    }

    /// The unbalance force is `m e w^2 (cos(w t + a), sin(w t + a))` at a few times, both spin
    /// directions.
    #[test]
    fn unbalance_force_rotates_with_the_spin() {
        let d = Disk {
            name: "d".into(),
            node: 0,
            mass: 1.0,
            diametral_inertia: 1.0,
            polar_inertia: 1.0,
            unbalance: 2e-4,
            unbalance_angle: 0.7,
        };
        for speed in [300.0, -300.0] {
            let (mut fc, mut fs) = ([0.0; 2], [0.0; 2]);
            d.add_unbalance(speed, 0, 1, &mut fc, &mut fs);
            for t in [0.0, 1e-3, 3.7e-3] {
                let w: f64 = speed;
                let ph = w * t + 0.7;
                let f = 2e-4 * w * w;
                let (s, c) = (w.abs() * t).sin_cos();
                assert!((fc[0] * c + fs[0] * s - f * ph.cos()).abs() < 1e-12 * f);
                assert!((fc[1] * c + fs[1] * s - f * ph.sin()).abs() < 1e-12 * f);
            }
        }
    }
}
