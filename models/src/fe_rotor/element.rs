//! The Timoshenko shaft element with rotary inertia, shear deformation and gyroscopic terms
//! (Nelson 1980; Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*, 2010, ch. 5),
//! written as ROSS 2.3 writes it (`ross/shaft_element.py`, `ShaftElement.M`, `.K`, `.G` with
//! `shear_effects = rotary_inertia = gyroscopic = True` and the Cowper shear coefficient), for
//! a uniform (possibly hollow) section, so that whirl and ROSS agree to round-off on the same
//! mesh.
//!
//! Element DOFs, in this order (node 1 at the element's left end, node 2 at its right end):
//! `[x1, y1, theta_x1, theta_y1, x2, y2, theta_x2, theta_y2]`, the rigid rotor's sign
//! conventions (spin-axis direction `(theta_y, -theta_x, 1)`, spec section 1): the slope of the
//! deflected shaft is `x' = theta_y` in the x-z plane and `y' = -theta_x` in the y-z plane. ROSS's
//! `alpha` (rotation about x) is `theta_x` and its `beta` (about y) is `theta_y`; ROSS's node
//! order `[x, y, z, alpha, beta, theta]` maps to these 8 through its indices
//! `[0, 1, 3, 4, 6, 7, 9, 10]` (lateral) and `[2, 8]` (axial).
//!
//! In each bending plane the element is the classical 4-DOF Timoshenko beam in `(w1, s1, w2, s2)`
//! (deflection and slope): the x-z plane is `(x1, theta_y1, x2, theta_y2)`, the y-z plane
//! `(y1, -theta_x1, y2, -theta_x2)`. With `phi = 12 E I / (kappa G A L^2)` (shear parameter),
//! Cowper's (1966) coefficient for a hollow circular section of diameter ratio `r = d_i / d_o`,
//! Poisson ratio `nu = E / (2 G) - 1`:
//!
//! ```text
//! kappa = 6 (1 + nu) (1 + r^2)^2 / ((1 + r^2)^2 (7 + 6 nu) + r^2 (20 + 12 nu))
//! ```
//!
//! the plane matrices are (ROSS's factorisation; Friswell et al. 2010, eqs. 5.45-5.49):
//!
//! ```text
//! K = E I / (L^3 (1 + phi)) [[12, 6L, -12, 6L], [6L, (4 + phi) L^2, -6L, (2 - phi) L^2],
//!                             [-12, -6L, 12, -6L], [6L, (2 - phi) L^2, -6L, (4 + phi) L^2]]
//! M_t = rho A L / (1260 (1 + phi)^2) [[m1, m2, m3, -m4], [m2, m5, m4, -m7],
//!                                      [m3, m4, m1, -m2], [-m4, -m7, -m2, m5]]
//!   m1 = 468 + 882 phi + 420 phi^2,          m2 = (66 + 115.5 phi + 52.5 phi^2) L,
//!   m3 = 162 + 378 phi + 210 phi^2,          m4 = (39 + 94.5 phi + 52.5 phi^2) L,
//!   m5 = (12 + 21 phi + 10.5 phi^2) L^2,     m7 = (9 + 21 phi + 10.5 phi^2) L^2
//! M_r = rho I / (210 L (1 + phi)^2) [[252, r2, -252, r2], [r2, r4, -r2, -r5],
//!                                     [-252, -r2, 252, -r2], [r2, -r5, -r2, r4]]
//!   r2 = (21 - 105 phi) L,  r4 = (28 + 35 phi + 70 phi^2) L^2,  r5 = (7 + 35 phi - 35 phi^2) L^2
//! ```
//!
//! `M = T_x^T (M_t + M_r) T_x + T_y^T (M_t + M_r) T_y` (likewise K), `T_x`, `T_y` the maps from the
//! 8 element DOFs to the two planes' `(w1, s1, w2, s2)`; the gyroscopic matrix per unit speed
//! couples the planes through the rotary inertia, the polar moment `2 I` per length:
//!
//! ```text
//! G = T_x^T (2 M_r) T_y - T_y^T (2 M_r) T_x        (M q'' + (C + Omega G) q' + K q = F)
//! ```
//!
//! which is ROSS's `G` and, for a disk, `G[theta_x][theta_y] = +Ip` (spec section 3). The
//! optional axial bar: `M_a = rho A L / 6 [[2, 1], [1, 2]]`, `K_a = E A / L [[1, -1], [-1, 1]]`.

use nalgebra::{Matrix2, Matrix4, SMatrix};

/// An 8x8 element matrix in the element DOF order (module doc).
pub type Mat8 = SMatrix<f64, 8, 8>;

/// The shaft material: density (kg/m^3), Young's modulus E and shear modulus G (Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub density: f64,
    pub youngs_modulus: f64,
    pub shear_modulus: f64,
}

impl Material {
    /// Poisson's ratio `nu = E / (2 G) - 1` (ROSS's `Material.Poisson`).
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }
}

/// One uniform Timoshenko shaft element (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShaftElement {
    /// m.
    pub length: f64,
    /// m.
    pub outer_diameter: f64,
    /// m (0 for a solid section).
    pub inner_diameter: f64,
    pub material: Material,
}

impl ShaftElement {
    /// Cross-section area `A = pi (d_o^2 - d_i^2) / 4` (m^2).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) / 4.0
    }

    /// Second moment of area `I = pi (d_o^4 - d_i^4) / 64` (m^4).
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 64.0
    }

    /// The element's mass `rho A L` (kg).
    pub fn mass_kg(&self) -> f64 {
        self.material.density * self.area() * self.length
    }

    /// Cowper's shear coefficient of a hollow circular section (module doc; ROSS's
    /// `shear_method_calc = "cowper"`, its default).
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.material.poisson_ratio();
        let r = self.inner_diameter / self.outer_diameter;
        let r2 = r * r;
        let r12 = (1.0 + r2) * (1.0 + r2);
        6.0 * r12 * ((1.0 + nu) / (r12 * (7.0 + 6.0 * nu) + r2 * (20.0 + 12.0 * nu)))
    }

    /// The shear parameter `phi = 12 E I / (kappa G A L^2)` (0 for an Euler-Bernoulli beam).
    pub fn shear_parameter(&self) -> f64 {
        let m = &self.material;
        12.0 * m.youngs_modulus * self.second_moment()
            / (m.shear_modulus * self.shear_coefficient() * self.area() * self.length.powi(2))
    }

    /// Plane stiffness in `(w1, s1, w2, s2)`, as ROSS sums it:
    /// `E / (L^3 (1 + phi)^2) (I K1 / 105 + I phi K2)`.
    fn plane_stiffness(&self) -> Matrix4<f64> {
        let (l, phi, i) = (self.length, self.shear_parameter(), self.second_moment());
        let k1 = 1260.0;
        let k2 = 630.0 * l;
        let k4 = (420.0 + 210.0 * phi + 105.0 * phi * phi) * l * l;
        let k5 = (210.0 - 210.0 * phi - 105.0 * phi * phi) * l * l;
        let a = Matrix4::new(
            k1, k2, -k1, k2, //
            k2, k4, -k2, k5, //
            -k1, -k2, k1, -k2, //
            k2, k5, -k2, k4,
        ) * (i / 105.0);
        let (k7, k8, k9) = (12.0, 6.0 * l, 3.0 * l * l);
        let b = Matrix4::new(
            k7, k8, -k7, k8, //
            k8, k9, -k8, k9, //
            -k7, -k8, k7, -k8, //
            k8, k9, -k8, k9,
        ) * (i * phi);
        (a + b) * (self.material.youngs_modulus * l.powi(-3) * (1.0 + phi).powi(-2))
    }

    /// Plane translational mass `M_t` (module doc).
    fn plane_translational_mass(&self) -> Matrix4<f64> {
        let (l, phi) = (self.length, self.shear_parameter());
        let p2 = phi * phi;
        let m1 = 468.0 + 882.0 * phi + 420.0 * p2;
        let m2 = (66.0 + 115.5 * phi + 52.5 * p2) * l;
        let m3 = 162.0 + 378.0 * phi + 210.0 * p2;
        let m4 = (39.0 + 94.5 * phi + 52.5 * p2) * l;
        let m5 = (12.0 + 21.0 * phi + 10.5 * p2) * l * l;
        let m7 = (9.0 + 21.0 * phi + 10.5 * p2) * l * l;
        Matrix4::new(
            m1, m2, m3, -m4, //
            m2, m5, m4, -m7, //
            m3, m4, m1, -m2, //
            -m4, -m7, -m2, m5,
        ) * (self.material.density * self.area() * l / (1260.0 * (1.0 + phi).powi(2)))
    }

    /// Plane rotary-inertia pattern `M_r` (module doc), without its factor.
    fn plane_rotary_pattern(&self) -> Matrix4<f64> {
        let (l, phi) = (self.length, self.shear_parameter());
        let p2 = phi * phi;
        let r1 = 252.0;
        let r2 = (21.0 - 105.0 * phi) * l;
        let r4 = (28.0 + 35.0 * phi + 70.0 * p2) * l * l;
        let r5 = (7.0 + 35.0 * phi - 35.0 * p2) * l * l;
        Matrix4::new(
            r1, r2, -r1, r2, //
            r2, r4, -r2, -r5, //
            -r1, -r2, r1, -r2, //
            r2, -r5, -r2, r4,
        )
    }

    fn rotary_factor(&self) -> f64 {
        self.material.density * self.second_moment()
            / (210.0 * self.length * (1.0 + self.shear_parameter()).powi(2))
    }

    /// The 8x8 lateral mass matrix (translational and rotary inertia, consistent).
    pub fn mass(&self) -> Mat8 {
        let p =
            self.plane_translational_mass() + self.plane_rotary_pattern() * self.rotary_factor();
        both_planes(&p)
    }

    /// The translational part alone (`T^T M_t T` in both planes): the distributed mass of the
    /// rigid-body motions (base motion, gravity).
    pub fn translational_mass(&self) -> Mat8 {
        both_planes(&self.plane_translational_mass())
    }

    /// The 8x8 lateral stiffness matrix (bending and shear).
    pub fn stiffness(&self) -> Mat8 {
        both_planes(&self.plane_stiffness())
    }

    /// The 8x8 gyroscopic matrix per unit spin speed (skew-symmetric).
    pub fn gyroscopic(&self) -> Mat8 {
        let p = self.plane_rotary_pattern() * (2.0 * self.rotary_factor());
        let mut g = Mat8::zeros();
        for a in 0..4 {
            for b in 0..4 {
                let (xa, sa) = X_PLANE[a];
                let (yb, sb) = Y_PLANE[b];
                let v = sa * sb * p[(a, b)];
                g[(xa, yb)] += v;
                g[(yb, xa)] -= v;
            }
        }
        g
    }

    /// Axial bar mass `rho A L / 6 [[2, 1], [1, 2]]` on `(z1, z2)`.
    pub fn axial_mass(&self) -> Matrix2<f64> {
        Matrix2::new(2.0, 1.0, 1.0, 2.0) * (self.material.density * self.area() * self.length / 6.0)
    }

    /// Axial bar stiffness `E A / L [[1, -1], [-1, 1]]` on `(z1, z2)`.
    pub fn axial_stiffness(&self) -> Matrix2<f64> {
        Matrix2::new(1.0, -1.0, -1.0, 1.0)
            * (self.material.youngs_modulus * self.area() / self.length)
    }

    /// The Timoshenko displacement shape functions at `xi = s / L` in `[0, 1]` for the plane
    /// DOFs `(w1, s1, w2, s2)` (Friswell et al. 2010, eq. 5.59; they reduce to Hermite's cubics
    /// for `phi = 0`): `w(xi) = N . (w1, s1, w2, s2)`. They represent exactly the static
    /// deflection of an element loaded at its ends.
    pub fn shape_functions(&self, xi: f64) -> [f64; 4] {
        let (l, phi) = (self.length, self.shear_parameter());
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let d = 1.0 + phi;
        [
            (2.0 * x3 - 3.0 * x2 - phi * xi + 1.0 + phi) / d,
            l * (x3 - (2.0 + phi / 2.0) * x2 + (1.0 + phi / 2.0) * xi) / d,
            (-2.0 * x3 + 3.0 * x2 + phi * xi) / d,
            l * (x3 - (1.0 - phi / 2.0) * x2 - (phi / 2.0) * xi) / d,
        ]
    }
}

/// The x-z plane's `(w1, s1, w2, s2)` as (element DOF, sign): `(x1, theta_y1, x2, theta_y2)`.
pub(crate) const X_PLANE: [(usize, f64); 4] = [(0, 1.0), (3, 1.0), (4, 1.0), (7, 1.0)];
/// The y-z plane's `(w1, s1, w2, s2)`: `(y1, -theta_x1, y2, -theta_x2)`.
pub(crate) const Y_PLANE: [(usize, f64); 4] = [(1, 1.0), (2, -1.0), (5, 1.0), (6, -1.0)];

/// `T_x^T p T_x + T_y^T p T_y`.
fn both_planes(p: &Matrix4<f64>) -> Mat8 {
    let mut m = Mat8::zeros();
    for plane in [&X_PLANE, &Y_PLANE] {
        for a in 0..4 {
            for b in 0..4 {
                let (ia, sa) = plane[a];
                let (ib, sb) = plane[b];
                m[(ia, ib)] += sa * sb * p[(a, b)];
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn steel() -> Material {
        Material {
            density: 7810.0,
            youngs_modulus: 211e9,
            shear_modulus: 81.2e9,
        }
    }

    /// ROSS's docstring values (shaft_element.py, v2.3.0) for `ShaftElement(L=0.25, idl=0,
    /// odl=0.05, material=steel)` are checked against ROSS's own matrices in the
    /// `ross_element` test; here: M, K symmetric, G skew, rigid-body modes free of strain.
    #[test]
    fn symmetry_and_rigid_modes() {
        let e = ShaftElement {
            length: 0.25,
            outer_diameter: 0.05,
            inner_diameter: 0.02,
            material: steel(),
        };
        let (m, k, g) = (e.mass(), e.stiffness(), e.gyroscopic());
        for i in 0..8 {
            for j in 0..8 {
                assert!((m[(i, j)] - m[(j, i)]).abs() <= 1e-15 * m.amax());
                assert!((k[(i, j)] - k[(j, i)]).abs() <= 1e-15 * k.amax());
                assert!((g[(i, j)] + g[(j, i)]).abs() <= 1e-15 * g.amax());
            }
        }
        // Rigid translation x and rigid rotation theta_y (x = z theta_y): no strain energy.
        let l = e.length;
        let tx = nalgebra::SVector::<f64, 8>::from_column_slice(&[1., 0., 0., 0., 1., 0., 0., 0.]);
        let ry = nalgebra::SVector::<f64, 8>::from_column_slice(&[0., 0., 0., 1., l, 0., 0., 1.]);
        let rx = nalgebra::SVector::<f64, 8>::from_column_slice(&[0., 0., 1., 0., 0., -l, 1., 0.]);
        for v in [tx, ry, rx] {
            assert!((k * v).amax() <= 1e-9 * k.amax(), "{}", (k * v).amax());
        }
        // The mass of a rigid translation is the element's mass.
        let mt = (tx.transpose() * m * tx)[(0, 0)];
        assert!(
            (mt - e.mass_kg()).abs() <= 1e-13 * mt,
            "{mt} {}",
            e.mass_kg()
        );
        // Rotary inertia of a rigid rotation theta_y about the left end: rho A L^3 / 3 + rho I L.
        let jr = (ry.transpose() * m * ry)[(0, 0)];
        let want = e.mass_kg() * l * l / 3.0 + e.material.density * e.second_moment() * l;
        assert!((jr - want).abs() <= 1e-13 * want, "{jr} {want}");
        // The polar moment of a rigid tilt: ry^T G rx = rho (2 I) L (Ip per length times L).
        let gp = (ry.transpose() * g * rx)[(0, 0)];
        let want = -e.material.density * 2.0 * e.second_moment() * l;
        assert!((gp - want).abs() <= 1e-13 * want.abs(), "{gp} {want}");
    }

    /// The shape functions interpolate the nodal values and slopes, and sum to 1 (rigid
    /// translation).
    #[test]
    fn shape_functions_interpolate() {
        let e = ShaftElement {
            length: 0.3,
            outer_diameter: 0.2,
            inner_diameter: 0.05,
            material: steel(),
        };
        let n0 = e.shape_functions(0.0);
        let n1 = e.shape_functions(1.0);
        assert!((n0[0] - 1.0).abs() < 1e-15 && n0[1].abs() < 1e-15 && n0[2].abs() < 1e-15);
        assert!((n1[2] - 1.0).abs() < 1e-15 && n1[3].abs() < 1e-15 && n1[0].abs() < 1e-15);
        for xi in [0.1, 0.37, 0.8] {
            let n = e.shape_functions(xi);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
            // Rigid rotation w = s1 * L xi for s1 = s2 = 1, w1 = 0, w2 = L.
            let w = n[1] + e.length * n[2] + n[3];
            assert!((w - e.length * xi).abs() < 1e-14, "{w}");
        }
    }
}
