//! Global matrices of the FE rotor: the DOF layout, node positions, and the assembly of the
//! shaft elements, disks and point masses into M, K and G per unit speed (faer, dense).
//!
//! DOFs per node `i`: `x_i, y_i, theta_x_i, theta_y_i` and, with `axial = true`, `z_i` after
//! them (stride 4 or 5); node 0 at the shaft's left end, node `e + 1` at the right end of
//! element `e`. Element `e`'s 8 lateral DOFs are node `e`'s four then node `e + 1`'s four
//! (the element order of [`super::element`]).

use super::disk::{Disk, PointMass};
use super::element::ShaftElement;
use faer::Mat;

/// Where each node's DOFs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub nodes: usize,
    pub axial: bool,
}

impl Layout {
    /// DOFs per node.
    pub fn stride(&self) -> usize {
        if self.axial {
            5
        } else {
            4
        }
    }
    pub fn ndof(&self) -> usize {
        self.nodes * self.stride()
    }
    pub fn x(&self, node: usize) -> usize {
        node * self.stride()
    }
    pub fn y(&self, node: usize) -> usize {
        node * self.stride() + 1
    }
    pub fn theta_x(&self, node: usize) -> usize {
        node * self.stride() + 2
    }
    pub fn theta_y(&self, node: usize) -> usize {
        node * self.stride() + 3
    }
    /// The axial DOF, when the model has them.
    pub fn z(&self, node: usize) -> Option<usize> {
        self.axial.then(|| node * self.stride() + 4)
    }
    /// The global indices of element `e`'s 8 lateral DOFs.
    pub fn element_dofs(&self, e: usize) -> [usize; 8] {
        let (a, b) = (e * self.stride(), (e + 1) * self.stride());
        [a, a + 1, a + 2, a + 3, b, b + 1, b + 2, b + 3]
    }
    /// DOF names `x_0, y_0, theta_x_0, theta_y_0[, z_0], x_1, ...`.
    pub fn dof_names(&self) -> Vec<String> {
        let mut v = Vec::with_capacity(self.ndof());
        for n in 0..self.nodes {
            for d in ["x", "y", "theta_x", "theta_y"] {
                v.push(format!("{d}_{n}"));
            }
            if self.axial {
                v.push(format!("z_{n}"));
            }
        }
        v
    }
}

/// The assembled constant matrices.
#[derive(Clone, Debug)]
pub struct Matrices {
    /// Shaft, disks and point masses.
    pub mass: Mat<f64>,
    /// The shaft's (bearings not included).
    pub stiffness: Mat<f64>,
    /// Shaft and disks, per unit spin speed (skew-symmetric).
    pub gyroscopic: Mat<f64>,
}

/// Node positions along the shaft (m), node 0 at 0.
pub fn node_positions(elements: &[ShaftElement]) -> Vec<f64> {
    let mut z = Vec::with_capacity(elements.len() + 1);
    z.push(0.0);
    let mut s = 0.0;
    for e in elements {
        s += e.length;
        z.push(s);
    }
    z
}

/// Adds the shaft elements' M, K, G (lateral and, if axial, the bar) into `m`, `k`, `g`.
pub fn add_shaft(
    layout: &Layout,
    elements: &[ShaftElement],
    m: &mut Mat<f64>,
    k: &mut Mat<f64>,
    g: &mut Mat<f64>,
) {
    for (e, el) in elements.iter().enumerate() {
        let dofs = layout.element_dofs(e);
        let (me, ke, ge) = (el.mass(), el.stiffness(), el.gyroscopic());
        for (a, &i) in dofs.iter().enumerate() {
            for (b, &j) in dofs.iter().enumerate() {
                m[(i, j)] += me[(a, b)];
                k[(i, j)] += ke[(a, b)];
                g[(i, j)] += ge[(a, b)];
            }
        }
        if let (Some(z1), Some(z2)) = (layout.z(e), layout.z(e + 1)) {
            let (ma, ka) = (el.axial_mass(), el.axial_stiffness());
            let zd = [z1, z2];
            for a in 0..2 {
                for b in 0..2 {
                    m[(zd[a], zd[b])] += ma[(a, b)];
                    k[(zd[a], zd[b])] += ka[(a, b)];
                }
            }
        }
    }
}

/// Adds the disks' and point masses' inertia into `m` and the disks' polar inertia into `g`.
pub fn add_disks(
    layout: &Layout,
    disks: &[Disk],
    point_masses: &[PointMass],
    m: &mut Mat<f64>,
    g: &mut Mat<f64>,
) {
    for d in disks {
        let n = d.node;
        for i in [Some(layout.x(n)), Some(layout.y(n)), layout.z(n)]
            .into_iter()
            .flatten()
        {
            m[(i, i)] += d.mass;
        }
        m[(layout.theta_x(n), layout.theta_x(n))] += d.diametral_inertia;
        m[(layout.theta_y(n), layout.theta_y(n))] += d.diametral_inertia;
        g[(layout.theta_x(n), layout.theta_y(n))] += d.polar_inertia;
        g[(layout.theta_y(n), layout.theta_x(n))] -= d.polar_inertia;
    }
    for p in point_masses {
        let n = p.node;
        for i in [Some(layout.x(n)), Some(layout.y(n)), layout.z(n)]
            .into_iter()
            .flatten()
        {
            m[(i, i)] += p.mass;
        }
    }
}

/// M, K (shaft) and G per unit speed of the whole rotor.
pub fn assemble(
    layout: &Layout,
    elements: &[ShaftElement],
    disks: &[Disk],
    point_masses: &[PointMass],
) -> Matrices {
    let n = layout.ndof();
    let (mut m, mut k, mut g) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
    add_shaft(layout, elements, &mut m, &mut k, &mut g);
    add_disks(layout, disks, point_masses, &mut m, &mut g);
    Matrices {
        mass: m,
        stiffness: k,
        gyroscopic: g,
    }
}

/// The element containing axial position `z` (m) and the local coordinate `xi` in [0, 1] there
/// (the last element for the right end); `None` outside the shaft.
pub fn locate(node_z: &[f64], z: f64) -> Option<(usize, f64)> {
    let ne = node_z.len() - 1;
    let (z0, z1) = (node_z[0], node_z[ne]);
    if !(z >= z0 && z <= z1) {
        return None;
    }
    let e = node_z[1..].partition_point(|zz| *zz < z).min(ne - 1);
    let xi = ((z - node_z[e]) / (node_z[e + 1] - node_z[e])).clamp(0.0, 1.0);
    Some((e, xi))
}
