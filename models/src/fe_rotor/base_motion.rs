//! Base motion of the FE rotor: the rigid rotor's six-DOF base motion (spec section 3,
//! `shared/spec/rigid-rotor-on-moving-base.md`; paper Eq. 12-14, 29-31, 37-39, 42-52)
//! generalised to the FE mass distribution. The derivation is in `docs/fe-rotor.md`,
//! section "Base motion"; in short:
//!
//! Every mass point of the rotor (a shaft cross-section at axial position `s`, a disk, a point
//! mass) sits in the undeflected state at `r0(s) = origin + s e_z` in base axes and moves by
//! `u(s) = N_t(s) q` (translation) and tilts by `psi(s) = N_r(s) q` relative to the base, with
//! the element's own shape functions (Timoshenko, Nelson 1980; unit shape functions at a node
//! for a disk). The spec's Newton-Euler terms of the rigid disk, applied to each mass point
//! (`dm` per unit length `rho A ds`, rotary `rho I_d ds`, polar `rho I_p ds`) and integrated
//! with the shape functions (virtual work), give
//!
//! ```text
//! F_b = - int rho A N_t^T (a_b + a x r0 + w x (w x r0)) ds
//!       - int rho I_d N_r^T (a_x, a_y) ds - Omega int rho I_p N_r^T (w_y, -w_x) ds   (+ disks)
//! D_b = 2 sum_ij [w]x_ij  M_ij,            M_ij = int rho A N_i^T N_j ds  (+ disks m P_i^T P_j)
//! K_b =   sum_ij ([a]x + [w]x [w]x)_ij M_ij
//! ```
//!
//! with `i, j` over the translation directions x, y, z (`N_x`, `N_y`, `N_z` the rows of
//! `N_t`). For one rigid disk these are exactly the spec's `F_b,t`, `F_b,r`, `D_b`, `K_b` (a test
//! builds the rigid rotor's terms from a single lumped mass and compares them bit for bit
//! in spirit: to round-off). The first-order loads equal `-M T [a_b; a] - G T_r w`, `T` the
//! nodal rigid-body field of the base (exactly represented by the elements' shape functions).
//!
//! Gravity turns with the base: the config's `gravity` is inertial (base axes at
//! `theta_b = 0`), its load `M T g` at rest is the model's static gravity load, and these terms
//! add `M T (g_b - g)` with `g_b = g - theta_b x g` (linearised) or `R^T g` (finite).
//! `base_kinematics` ([`BaseKinematics`], `docs/large-rotations.md`) gives `a_b`, `w`, `a`, `g_b`
//! to first order in the base angles or exactly for the finite rotation `R = exp([theta_b]x)`;
//! with finite kinematics the rotational load also has the exact `w_z` terms of the disks'
//! and sections' Euler equations, `-(int (rho I_p - rho I_d) N_r^T (w_y, -w_x) ds) w_z`.
//!
//! Dropped, as in the rigid rotor (spec 3): terms of second order in the base motion times q in
//! the tilt rows (base yaw rate coupling the tilts and the spin), the change of spin speed by
//! `w_z`. Without axial DOFs (`axial = false`) the z rows do not exist: the axial loads and the
//! x-z, y-z couplings of `D_b`, `K_b` are left out with them.
//!
//! Everything here works on plain data ([`MassData`]): nodes with their DOF indices and axial
//! positions, elements (length, `rho A`, `rho I_d`, `rho I_p`, shear parameter `phi`) and lumped
//! masses. [`BaseMotionTerms`] precomputes the integrals once (4-point Gauss-Legendre, exact for
//! the cubic shape functions) and evaluates loads and matrices without allocating.

use super::assembly::Layout;
use super::disk::{Disk, PointMass};
use super::element::ShaftElement;
use crate::base_kinematics::{BaseKinematics, FrameMotion};
use std::collections::BTreeMap;
use std::sync::Arc;
use whirl_core::error::require_finite;
use whirl_core::{
    excitation_field, BaseMotion, DenseMut, Error, Excitation, HarmonicMotion, LoadList, Parameter,
    Result,
};

/// A node's DOF indices and undeflected axial position (m, from node 0's side: the rotor's
/// own axial coordinate, the one the elements' lengths add up along).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeDofs {
    pub z: f64,
    pub x: usize,
    pub y: usize,
    pub theta_x: usize,
    pub theta_y: usize,
    /// The axial displacement, when the model has axial DOFs.
    pub axial: Option<usize>,
}

/// One shaft element's distributed mass: nodes `left` and `right` (indices into
/// [`MassData::nodes`]), length (m), mass per length `rho A` (kg/m), diametral and polar
/// rotary inertia per length `rho I_d`, `rho I_p` (kg m), and the Timoshenko shear parameter
/// `phi = 12 E I / (kappa G A L^2)` of its shape functions (0: Euler-Bernoulli).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementMass {
    pub left: usize,
    pub right: usize,
    pub length: f64,
    pub rho_a: f64,
    pub rho_id: f64,
    pub rho_ip: f64,
    pub phi: f64,
}

/// A disk or point mass at a node (kg, kg m^2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LumpedMass {
    pub node: usize,
    pub mass: f64,
    pub diametral_inertia: f64,
    pub polar_inertia: f64,
}

/// What the base-motion terms need of an FE rotor.
#[derive(Clone, Debug, PartialEq)]
pub struct MassData {
    pub ndof: usize,
    pub nodes: Vec<NodeDofs>,
    pub elements: Vec<ElementMass>,
    pub lumped: Vec<LumpedMass>,
    /// The undeflected position of the rotor's axial origin (z = 0 of [`NodeDofs::z`]) relative
    /// to the base origin, in base axes (m): the spec's `r0` of a mass point at axial position
    /// `s` is `origin + s e_z`.
    pub origin: [f64; 3],
}

/// Timoshenko beam shape functions in one plane (Nelson 1980; Friswell et al. 2010, eq. 5.95):
/// displacement `w(s) = n . (w1, b1, w2, b2)` and cross-section rotation
/// `beta(s) = r . (w1, b1, w2, b2)` at `xi = s / L`, with `b` the rotation for which
/// `w' = b` in a shear-free state. They reproduce every rigid-body field exactly.
pub fn timoshenko_shape(xi: f64, length: f64, phi: f64) -> ([f64; 4], [f64; 4]) {
    let (l, p) = (length, phi);
    let d = 1.0 / (1.0 + p);
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let n = [
        d * (1.0 - 3.0 * x2 + 2.0 * x3 + p * (1.0 - xi)),
        d * l * (xi - 2.0 * x2 + x3 + 0.5 * p * (xi - x2)),
        d * (3.0 * x2 - 2.0 * x3 + p * xi),
        d * l * (-x2 + x3 + 0.5 * p * (x2 - xi)),
    ];
    let r = [
        d * 6.0 / l * (x2 - xi),
        d * (1.0 - 4.0 * xi + 3.0 * x2 + p * (1.0 - xi)),
        d * 6.0 / l * (xi - x2),
        d * (-2.0 * xi + 3.0 * x2 + p * xi),
    ];
    (n, r)
}

/// 4-point Gauss-Legendre on [0, 1]: exact to degree 7 (the products of two cubic shape
/// functions and a linear position are of degree 7 at most).
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// One DOF's shape-function values at a mass point: translation (x, y, z) and tilt
/// (psi_x, psi_y) per unit of the DOF.
#[derive(Clone, Copy, Debug)]
struct Shape {
    dof: usize,
    t: [f64; 3],
    r: [f64; 2],
}

/// The integrals over the rotor's mass, computed once and shared by the copies of a model at
/// other speeds.
#[derive(Debug)]
struct Integrals {
    /// `ra[k][i] = (int rho A N_i ds)[k]`: load per unit base acceleration along i.
    ra: Vec<[f64; 3]>,
    /// `rc[k][i][j] = (int rho A N_i r0_j ds)[k]`.
    rc: Vec<[[f64; 3]; 3]>,
    /// `rr[k][c] = (int rho I_d N_psi_c ds)[k]`, `rp` the same with `rho I_p` (c = x, y).
    rr: Vec<[f64; 2]>,
    rp: Vec<[f64; 2]>,
    /// `(k, l, m)` with `m[i][j] = (M_ij)[k][l]`, the translational mass couplings.
    pairs: Vec<(usize, usize, [[f64; 3]; 3])>,
    /// The mass, rotary and gyroscopic (per unit speed) matrices these integrals imply, as
    /// `(k, l, m_t, m_r, g)` (for checks against the model's own matrices).
    check: Vec<(usize, usize, f64, f64, f64)>,
}

/// The precomputed integrals and the attached base excitations (see the module doc).
#[derive(Debug, Clone)]
pub struct BaseMotionTerms {
    ndof: usize,
    int: Arc<Integrals>,
    excitations: Vec<Box<dyn Excitation>>,
    /// False once [`BaseMotionTerms::drop_time_varying`] has dropped D_b, K_b.
    time_varying_terms: bool,
    has_rotation: bool,
    kinematics: BaseKinematics,
    /// Inertial gravity (m/s^2; zero when off): the terms add the turning part `M T (g_b - g)`.
    gravity: [f64; 3],
}

/// Accumulates the integrals over mass points.
#[derive(Default)]
struct Acc {
    pairs: BTreeMap<(usize, usize), [[f64; 3]; 3]>,
    check: BTreeMap<(usize, usize), [f64; 3]>,
}

impl MassData {
    /// Checks the indices and values (a programming error in the caller otherwise; returned
    /// as an error naming `model`).
    fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::invalid("model", what));
        for (i, n) in self.nodes.iter().enumerate() {
            let dofs = [
                Some(n.x),
                Some(n.y),
                Some(n.theta_x),
                Some(n.theta_y),
                n.axial,
            ];
            if dofs.iter().flatten().any(|d| *d >= self.ndof) || !n.z.is_finite() {
                return bad(format!(
                    "base motion: node {i} has a DOF index out of range"
                ));
            }
        }
        for (i, e) in self.elements.iter().enumerate() {
            let vals = [e.length, e.rho_a, e.rho_id, e.rho_ip, e.phi];
            if e.left >= self.nodes.len()
                || e.right >= self.nodes.len()
                || vals.iter().any(|v| !v.is_finite() || *v < 0.0)
                || e.length <= 0.0
            {
                return bad(format!("base motion: element {i} is invalid"));
            }
        }
        for (i, d) in self.lumped.iter().enumerate() {
            let vals = [d.mass, d.diametral_inertia, d.polar_inertia];
            if d.node >= self.nodes.len() || vals.iter().any(|v| !v.is_finite()) {
                return bad(format!("base motion: lumped mass {i} is invalid"));
            }
        }
        require_finite("model.base_origin", &self.origin)
    }

    /// Every mass point: its translational, rotary and polar weights, axial position and the
    /// shape values of the DOFs it moves, passed to `f`.
    fn for_each_point(&self, mut f: impl FnMut(f64, f64, f64, f64, &[Shape])) {
        let mut shapes: Vec<Shape> = Vec::with_capacity(10);
        for e in &self.elements {
            let (a, b) = (&self.nodes[e.left], &self.nodes[e.right]);
            for (xi, w) in GAUSS4 {
                let (n, r) = timoshenko_shape(xi, e.length, e.phi);
                shapes.clear();
                for (k, node) in [a, b].iter().enumerate() {
                    let (nw, nb, rw, rb) = (n[2 * k], n[2 * k + 1], r[2 * k], r[2 * k + 1]);
                    // x-plane (x, theta_y): x = n . (x, theta_y), psi_y = r . (x, theta_y);
                    // y-plane with (y, -theta_x): y = n . (y, -theta_x), psi_x = -r . (y, -theta_x).
                    shapes.push(Shape {
                        dof: node.x,
                        t: [nw, 0.0, 0.0],
                        r: [0.0, rw],
                    });
                    shapes.push(Shape {
                        dof: node.theta_y,
                        t: [nb, 0.0, 0.0],
                        r: [0.0, rb],
                    });
                    shapes.push(Shape {
                        dof: node.y,
                        t: [0.0, nw, 0.0],
                        r: [-rw, 0.0],
                    });
                    shapes.push(Shape {
                        dof: node.theta_x,
                        t: [0.0, -nb, 0.0],
                        r: [rb, 0.0],
                    });
                    if let Some(z) = node.axial {
                        let lin = if k == 0 { 1.0 - xi } else { xi };
                        shapes.push(Shape {
                            dof: z,
                            t: [0.0, 0.0, lin],
                            r: [0.0, 0.0],
                        });
                    }
                }
                let s = a.z + xi * (b.z - a.z);
                let wl = w * e.length;
                f(e.rho_a * wl, e.rho_id * wl, e.rho_ip * wl, s, &shapes);
            }
        }
        for d in &self.lumped {
            let n = &self.nodes[d.node];
            shapes.clear();
            shapes.extend([
                Shape {
                    dof: n.x,
                    t: [1.0, 0.0, 0.0],
                    r: [0.0; 2],
                },
                Shape {
                    dof: n.y,
                    t: [0.0, 1.0, 0.0],
                    r: [0.0; 2],
                },
                Shape {
                    dof: n.theta_x,
                    t: [0.0; 3],
                    r: [1.0, 0.0],
                },
                Shape {
                    dof: n.theta_y,
                    t: [0.0; 3],
                    r: [0.0, 1.0],
                },
            ]);
            if let Some(z) = n.axial {
                shapes.push(Shape {
                    dof: z,
                    t: [0.0, 0.0, 1.0],
                    r: [0.0; 2],
                });
            }
            f(d.mass, d.diametral_inertia, d.polar_inertia, n.z, &shapes);
        }
    }
}

/// `[v]x`, the cross-product matrix: `[v]x u = v x u`.
fn cross_matrix(v: &[f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]
}

/// `[w]x [w]x = w w^T - |w|^2 I`.
fn cross_squared(w: &[f64; 3]) -> [[f64; 3]; 3] {
    let n2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let mut s = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            s[i][j] = w[i] * w[j] - if i == j { n2 } else { 0.0 };
        }
    }
    s
}

fn contract(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            s += a[i][j] * b[i][j];
        }
    }
    s
}

impl BaseMotionTerms {
    /// Precomputes the integrals of `data` and attaches `excitations` (validated, errors naming
    /// `excitations[i]`; force excitations are kept but ignored here: the `Forced` wrapper
    /// applies them).
    pub fn new(data: &MassData, excitations: &[Box<dyn Excitation>]) -> Result<Self> {
        data.validate()?;
        for (i, e) in excitations.iter().enumerate() {
            e.validate(&excitation_field(i))?;
        }
        let n = data.ndof;
        let mut ra = vec![[0.0; 3]; n];
        let mut rc = vec![[[0.0; 3]; 3]; n];
        let mut rr = vec![[0.0; 2]; n];
        let mut rp = vec![[0.0; 2]; n];
        let mut acc = Acc::default();
        let o = data.origin;
        data.for_each_point(|wa, wd, wp, s, shapes| {
            let r0 = [o[0], o[1], o[2] + s];
            for sh in shapes {
                let k = sh.dof;
                for i in 0..3 {
                    ra[k][i] += wa * sh.t[i];
                    for j in 0..3 {
                        rc[k][i][j] += wa * sh.t[i] * r0[j];
                    }
                }
                for c in 0..2 {
                    rr[k][c] += wd * sh.r[c];
                    rp[k][c] += wp * sh.r[c];
                }
                for sl in shapes {
                    let l = sl.dof;
                    if sh.t.iter().any(|v| *v != 0.0) && sl.t.iter().any(|v| *v != 0.0) {
                        let m = acc.pairs.entry((k, l)).or_insert([[0.0; 3]; 3]);
                        for i in 0..3 {
                            for j in 0..3 {
                                m[i][j] += wa * sh.t[i] * sl.t[j];
                            }
                        }
                    }
                    let c = acc.check.entry((k, l)).or_insert([0.0; 3]);
                    c[0] += wa * (sh.t[0] * sl.t[0] + sh.t[1] * sl.t[1] + sh.t[2] * sl.t[2]);
                    c[1] += wd * (sh.r[0] * sl.r[0] + sh.r[1] * sl.r[1]);
                    c[2] += wp * (sh.r[0] * sl.r[1] - sh.r[1] * sl.r[0]);
                }
            }
        });
        let int = Integrals {
            ra,
            rc,
            rr,
            rp,
            pairs: acc
                .pairs
                .into_iter()
                .filter(|(_, m)| m.iter().flatten().any(|v| *v != 0.0))
                .map(|((k, l), m)| (k, l, m))
                .collect(),
            check: acc
                .check
                .into_iter()
                .map(|((k, l), c)| (k, l, c[0], c[1], c[2]))
                .collect(),
        };
        let mut terms = BaseMotionTerms {
            ndof: n,
            int: Arc::new(int),
            excitations: excitations.to_vec(),
            time_varying_terms: true,
            has_rotation: false,
            kinematics: BaseKinematics::Linearised,
            gravity: [0.0; 3],
        };
        terms.has_rotation = terms.base_rotates();
        Ok(terms)
    }

    /// Sets the base kinematics and the inertial gravity vector (m/s^2, zero when off) whose
    /// turning part `M T (g_b - g)` these terms add (module doc).
    pub fn set_frame(&mut self, kinematics: BaseKinematics, gravity: [f64; 3]) {
        self.kinematics = kinematics;
        self.gravity = gravity;
    }

    /// The base kinematics option.
    pub fn kinematics(&self) -> BaseKinematics {
        self.kinematics
    }

    /// The attached excitations, in config order.
    pub fn excitations(&self) -> &[Box<dyn Excitation>] {
        &self.excitations
    }

    /// True when an excitation can rotate the base (a rotation DOF with nonzero amplitude, or
    /// a base motion that is not harmonic): D_b and K_b are then needed.
    fn base_rotates(&self) -> bool {
        self.excitations.iter().any(|e| e.rotates_base(0.0))
    }

    /// True while the periodic matrices D_b(t), K_b(t) are kept and some excitation rotates
    /// the base ([`whirl_core::Model::is_time_invariant`] is its negation).
    pub fn is_time_varying(&self) -> bool {
        self.time_varying_terms && self.has_rotation
    }

    /// Drops D_b and K_b (for [`whirl_core::Model::time_invariant_part`]); loads are kept,
    /// and finite kinematics become linearised (loads first order in the base angles).
    pub fn drop_time_varying(&mut self) {
        self.time_varying_terms = false;
        self.kinematics = BaseKinematics::Linearised;
    }

    /// What [`BaseMotionTerms::drop_time_varying`] drops, when something is dropped.
    pub fn time_varying_note(&self) -> Option<String> {
        self.is_time_varying().then(|| {
            let mut s =
                "base rotation: the periodic matrices D_b(t) = 2 sum [w]x_ij M_ij and K_b(t) = \
             sum ([a]x + [w]x[w]x)_ij M_ij are dropped (their effect is second order in the \
             base amplitude); loads are kept"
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

    /// The base kinematics at time `t`, summed over the excitations (rotor speed `speed`).
    #[inline]
    pub fn base(&self, t: f64, speed: f64) -> BaseMotion {
        let mut m = BaseMotion::default();
        for e in &self.excitations {
            e.base_motion(t, speed, &mut m);
        }
        m
    }

    /// The base frame's motion at `t` (base axes) under the kinematics option.
    #[inline]
    pub fn frame(&self, t: f64, speed: f64) -> FrameMotion {
        self.kinematics.frame(&self.base(t, speed), &self.gravity)
    }

    /// Adds the base loads `F_b(t)` at spin speed `speed` to `out` (length ndof), with the
    /// turning part of gravity `M T (g_b - g)`.
    pub fn add_forcing(&self, t: f64, speed: f64, out: &mut [f64]) {
        if self.excitations.iter().all(|e| e.force().is_some()) {
            return;
        }
        let b = self.frame(t, speed);
        let (a, w) = (&b.angular_acceleration, &b.angular_velocity);
        // a_b - (g_b - g): gravity's turning part acts as a base acceleration.
        let ab = [
            b.acceleration[0] - (b.gravity[0] - self.gravity[0]),
            b.acceleration[1] - (b.gravity[1] - self.gravity[1]),
            b.acceleration[2] - (b.gravity[2] - self.gravity[2]),
        ];
        let finite = self.kinematics == BaseKinematics::Finite;
        // -int rho A N^T ([a]x r0 + [w]x[w]x r0).
        let mut s = cross_matrix(a);
        let ww = cross_squared(w);
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += ww[i][j];
            }
        }
        for (k, o) in out.iter_mut().enumerate().take(self.ndof) {
            let ra = &self.int.ra[k];
            let mut f = ra[0] * ab[0] + ra[1] * ab[1] + ra[2] * ab[2];
            f += contract(&s, &self.int.rc[k]);
            f += self.int.rr[k][0] * a[0] + self.int.rr[k][1] * a[1];
            f += speed * (self.int.rp[k][0] * w[1] - self.int.rp[k][1] * w[0]);
            if finite {
                let (rp, rr) = (&self.int.rp[k], &self.int.rr[k]);
                f += w[2] * ((rp[0] - rr[0]) * w[1] - (rp[1] - rr[1]) * w[0]);
            }
            *o -= f;
        }
    }

    /// Adds `D_b(t) = 2 sum_ij [w]x_ij M_ij` to `out` (nothing when no excitation rotates the
    /// base or the terms are dropped).
    pub fn add_damping(&self, t: f64, speed: f64, out: &mut impl DenseMut) {
        if !self.is_time_varying() {
            return;
        }
        let w = cross_matrix(&self.frame(t, speed).angular_velocity);
        for (k, l, m) in &self.int.pairs {
            out.add_at(*k, *l, 2.0 * contract(&w, m));
        }
    }

    /// Adds `K_b(t) = sum_ij ([a]x + [w]x[w]x)_ij M_ij` to `out`.
    pub fn add_stiffness(&self, t: f64, speed: f64, out: &mut impl DenseMut) {
        if !self.is_time_varying() {
            return;
        }
        let b = self.frame(t, speed);
        let mut s = cross_matrix(&b.angular_acceleration);
        let ww = cross_squared(&b.angular_velocity);
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += ww[i][j];
            }
        }
        for (k, l, m) in &self.int.pairs {
            out.add_at(*k, *l, contract(&s, m));
        }
    }

    /// Pushes the harmonic loads of every attached base excitation onto `out` (force
    /// excitations are the `Forced` wrapper's), named `excitations[i]`.
    pub fn push_loads(&self, speed: f64, out: &mut LoadList) -> Result<()> {
        if self.kinematics == BaseKinematics::Finite && self.has_rotation {
            return Err(crate::rigid_rotor::finite_not_harmonic(
                "model.base_kinematics",
            ));
        }
        for (i, e) in self.excitations.iter().enumerate() {
            if e.force().is_none() {
                self.push_excitation_loads(e.as_ref(), speed, &excitation_field(i), out)?;
            }
        }
        Ok(())
    }

    /// Pushes the harmonic loads of one harmonic base `excitation` (attached or not) onto
    /// `out`: 1x (first order in the amplitude) and, for a rotation, the centripetal
    /// `-int rho A N^T w x (w x r0)` at 0x and 2x (in that order, when nonzero), as the rigid
    /// rotor gives them (paper Eq. 43, 49-52).
    pub fn push_excitation_loads(
        &self,
        excitation: &dyn Excitation,
        speed: f64,
        source: &str,
        out: &mut LoadList,
    ) -> Result<()> {
        let h = excitation.harmonic(speed).ok_or_else(|| {
            Error::not_applicable(source, format!("{} is not harmonic", excitation.describe()))
        })?;
        if self.kinematics == BaseKinematics::Finite && h.dof.index() >= 3 && h.amplitude != 0.0 {
            return Err(crate::rigid_rotor::finite_not_harmonic(source));
        }
        self.push_harmonic(&h, speed, source, out);
        Ok(())
    }

    fn push_harmonic(&self, h: &HarmonicMotion, speed: f64, source: &str, out: &mut LoadList) {
        let w = h.omega;
        // u = A sin(w t + p) = uc cos(w t) + us sin(w t).
        let (uc, us) = (h.amplitude * h.phase.sin(), h.amplitude * h.phase.cos());
        let i = h.dof.index();
        let l = out.push(source, 1, w);
        if i < 3 {
            // F = -int rho A N_i a_b = w^2 u int rho A N_i (paper Eq. 42-43 for x).
            for k in 0..self.ndof {
                l.fc[k] = w * w * uc * self.int.ra[k][i];
                l.fs[k] = w * w * us * self.int.ra[k][i];
            }
            return;
        }
        let d = i - 3;
        // Angular velocity and acceleration along axis d: cos/sin amplitudes.
        let (vel_c, vel_s) = (w * us, -w * uc);
        let (acc_c, acc_s) = (-w * w * uc, -w * w * us);
        let mut e = [0.0; 3];
        e[d] = 1.0;
        let ex = cross_matrix(&e);
        // Gravity turning with the base, first order: M T (g_b - g) = -u M T (e x g).
        let exg = crate::base_kinematics::cross(&e, &self.gravity);
        for k in 0..self.ndof {
            let ra = &self.int.ra[k];
            let fg = -(ra[0] * exg[0] + ra[1] * exg[1] + ra[2] * exg[2]);
            // Per unit angular acceleration: [e]x r0 and the rotary inertia.
            let mut fa = contract(&ex, &self.int.rc[k]);
            if d < 2 {
                fa += self.int.rr[k][d];
            }
            // Per unit angular velocity: Omega int rho I_p N_r^T (w_y, -w_x).
            let fv = match d {
                0 => -speed * self.int.rp[k][1],
                1 => speed * self.int.rp[k][0],
                _ => 0.0,
            };
            l.fc[k] = -(acc_c * fa + vel_c * fv) + uc * fg;
            l.fs[k] = -(acc_s * fa + vel_s * fv) + us * fg;
        }
        // Centripetal: [w]x[w]x = W^2 cos^2(w t + p) (e e^T - I), W = A w,
        // cos^2 = (1 + cos(2 w t + 2 p)) / 2.
        let big_w = h.amplitude * w;
        let v = |k: usize| {
            let r = &self.int.rc[k];
            r[d][d] - (r[0][0] + r[1][1] + r[2][2])
        };
        if big_w != 0.0 && (0..self.ndof).any(|k| v(k) != 0.0) {
            let a = -big_w * big_w / 2.0;
            let (s2, c2) = (2.0 * h.phase).sin_cos();
            let f0 = out.push(source, 0, 0.0);
            for k in 0..self.ndof {
                f0.fc[k] = a * v(k);
            }
            let f2 = out.push(source, 2, 2.0 * w);
            for k in 0..self.ndof {
                f2.fc[k] = a * v(k) * c2;
                f2.fs[k] = -a * v(k) * s2;
            }
        }
    }

    /// Moves attached excitation `index` to frequency `omega` (rad/s) in place
    /// ([`whirl_core::Model::set_excitation_frequency`]): `Ok(false)` when it cannot.
    pub fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        let Some(e) = crate::excitation::moved_excitation(&self.excitations, index, omega)? else {
            return Ok(false);
        };
        self.excitations[index] = e;
        self.has_rotation = self.base_rotates();
        Ok(true)
    }

    /// The base excitations' named parameters, `excitations[i].<name>`.
    pub fn parameters(&self) -> Vec<Parameter> {
        self.excitations
            .iter()
            .enumerate()
            .filter(|(_, e)| e.force().is_none())
            .flat_map(|(i, e)| whirl_core::excitation::excitation_parameters(i, e.as_ref()))
            .collect()
    }

    /// Moves `excitations[i].<name>` of a base excitation: `None` when `name` is not one of
    /// them (the caller then tries its own names), else the result of the move.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Option<Result<()>> {
        let (i, p) = whirl_core::excitation::split_excitation_parameter(name)?;
        let e = self.excitations.get(i)?;
        if e.force().is_some() {
            return None;
        }
        let e = e.with_parameter(p, value)?;
        Some(e.validate(&excitation_field(i)).map(|()| {
            self.excitations[i] = e;
            self.has_rotation = self.base_rotates();
        }))
    }

    /// The translational mass, rotary mass and gyroscopic matrix (per unit speed) these
    /// integrals imply, added to `mt`, `mr`, `g` (ndof x ndof): the model's own M and G must be
    /// `mt + mr` and `speed g` for the base loads to be consistent with them (tests check it).
    pub fn implied_matrices(
        &self,
        mt: &mut impl DenseMut,
        mr: &mut impl DenseMut,
        g: &mut impl DenseMut,
    ) {
        for (k, l, t, r, p) in &self.int.check {
            mt.add_at(*k, *l, *t);
            mr.add_at(*k, *l, *r);
            g.add_at(*k, *l, *p);
        }
    }

    /// The rigid-body load per unit base acceleration, `int rho A N_i ds` (+ lumped masses) on
    /// each DOF, for base translation direction `i` (0, 1, 2): `M T_i` of the module doc.
    pub fn translation_influence(&self, i: usize) -> Vec<f64> {
        self.int.ra.iter().map(|r| r[i]).collect()
    }
}

/// The [`MassData`] of an FE rotor's parts: each node's axial position and DOFs (`layout`), each
/// element's mass per length `rho A`, rotary inertias `rho I` (diametral) and `2 rho I` (polar)
/// and shear parameter, each disk and point mass; `origin` the config's `base_origin`.
pub(super) fn mass_data(
    layout: &Layout,
    elements: &[ShaftElement],
    node_z: &[f64],
    disks: &[Disk],
    point_masses: &[PointMass],
    origin: [f64; 3],
) -> MassData {
    MassData {
        ndof: layout.ndof(),
        nodes: (0..layout.nodes)
            .map(|n| NodeDofs {
                z: node_z[n],
                x: layout.x(n),
                y: layout.y(n),
                theta_x: layout.theta_x(n),
                theta_y: layout.theta_y(n),
                axial: layout.z(n),
            })
            .collect(),
        elements: elements
            .iter()
            .enumerate()
            .map(|(e, el)| {
                let rho = el.material.density;
                ElementMass {
                    left: e,
                    right: e + 1,
                    length: el.length,
                    rho_a: rho * el.area(),
                    rho_id: rho * el.second_moment(),
                    rho_ip: 2.0 * rho * el.second_moment(),
                    phi: el.shear_parameter(),
                }
            })
            .collect(),
        lumped: disks
            .iter()
            .map(|d| LumpedMass {
                node: d.node,
                mass: d.mass,
                diametral_inertia: d.diametral_inertia,
                polar_inertia: d.polar_inertia,
            })
            .chain(point_masses.iter().map(|p| LumpedMass {
                node: p.node,
                mass: p.mass,
                diametral_inertia: 0.0,
                polar_inertia: 0.0,
            }))
            .collect(),
        origin,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BaseHarmonic, RigidRotor, RigidRotorConfig};
    use faer::Mat;
    use whirl_core::{BaseDof, Model};

    const RIGID: &str = r#"
        mass = 5670.0
        diametral_inertia = 3550.0
        polar_inertia = 7100.0
        eccentricity = [0.0, 0.0]
        center_of_mass = [0.01, -0.02, 0.33]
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

    /// The rigid rotor as a single lumped mass at one node with DOFs x, y, z, theta_x, theta_y
    /// = 0..5, its centre at `center_of_mass`.
    fn lumped_disk() -> MassData {
        MassData {
            ndof: 5,
            nodes: vec![NodeDofs {
                z: 0.33,
                x: 0,
                y: 1,
                theta_x: 3,
                theta_y: 4,
                axial: Some(2),
            }],
            elements: vec![],
            lumped: vec![LumpedMass {
                node: 0,
                mass: 5670.0,
                diametral_inertia: 3550.0,
                polar_inertia: 7100.0,
            }],
            origin: [0.01, -0.02, 0.0],
        }
    }

    fn base(motion: BaseDof, amp: f64, phase: f64, ratio: f64) -> Box<dyn Excitation> {
        Box::new(BaseHarmonic {
            motion,
            amplitude: amp,
            frequency_ratio: Some(ratio),
            frequency_hz: None,
            frequency_rpm: None,
            phase,
        })
    }

    fn mat(n: usize, f: impl Fn(&mut Mat<f64>)) -> Mat<f64> {
        let mut m = Mat::zeros(n, n);
        f(&mut m);
        m
    }

    /// A single lumped mass reproduces the rigid rotor's base terms (spec 3) to round-off:
    /// forcing, D_b, K_b at several times for every base DOF, all six at once, and the
    /// harmonic loads (0x, 1x, 2x) of each DOF.
    #[test]
    fn lumped_mass_equals_the_rigid_rotor() {
        let cfg: RigidRotorConfig = toml::from_str(RIGID).unwrap();
        let all: Vec<Box<dyn Excitation>> = BaseDof::ALL
            .iter()
            .enumerate()
            .map(|(i, d)| {
                base(
                    *d,
                    1e-3 * (1.0 + i as f64),
                    0.3 * i as f64,
                    0.5 + 0.1 * i as f64,
                )
            })
            .collect();
        let mut cases: Vec<Vec<Box<dyn Excitation>>> =
            all.iter().map(|e| vec![e.clone()]).collect();
        cases.push(all.clone());
        for exc in &cases {
            let rigid = RigidRotor::new(&cfg, exc).unwrap();
            let terms = BaseMotionTerms::new(&lumped_disk(), exc).unwrap();
            let om = rigid.speed();
            let c0 = mat(5, |m| rigid.time_invariant_part().damping(0.0, m.as_mut()));
            let k0 = mat(5, |m| {
                rigid.time_invariant_part().stiffness(0.0, m.as_mut())
            });
            for t in [0.0, 0.0137, 0.29] {
                let mut f = [0.0; 5];
                rigid.forcing(t, &mut f);
                let mut g = [0.0; 5];
                terms.add_forcing(t, om, &mut g);
                for i in 0..5 {
                    assert!(
                        (f[i] - g[i]).abs() <= 1e-12 * f.iter().fold(1.0f64, |a, v| a.max(v.abs())),
                        "{} f[{i}] {} vs {}",
                        exc.len(),
                        f[i],
                        g[i]
                    );
                }
                let c = mat(5, |m| rigid.damping(t, m.as_mut()));
                let mut d = c0.clone();
                terms.add_damping(t, om, &mut d.as_mut());
                let k = mat(5, |m| rigid.stiffness(t, m.as_mut()));
                let mut kk = k0.clone();
                terms.add_stiffness(t, om, &mut kk.as_mut());
                for i in 0..5 {
                    for j in 0..5 {
                        assert!((c[(i, j)] - d[(i, j)]).abs() <= 1e-9, "C[{i}][{j}]");
                        assert!((k[(i, j)] - kk[(i, j)]).abs() <= 1e-6, "K[{i}][{j}]");
                    }
                }
            }
            if exc.len() == 1 {
                let want = rigid.excitation_loads(exc[0].as_ref(), "e").unwrap();
                let mut got = Vec::new();
                let mut list = LoadList::new(&mut got, 5);
                terms
                    .push_excitation_loads(exc[0].as_ref(), om, "e", &mut list)
                    .unwrap();
                list.finish();
                assert_eq!(got.len(), want.len(), "{:?}", exc[0]);
                for (a, b) in got.iter().zip(&want) {
                    assert_eq!((a.harmonic, a.omega), (b.harmonic, b.omega));
                    for i in 0..5 {
                        let tol = 1e-12
                            * b.fc
                                .iter()
                                .chain(&b.fs)
                                .fold(1e-300f64, |m, v| m.max(v.abs()));
                        assert!((a.fc[i] - b.fc[i]).abs() <= tol, "{:?} fc[{i}]", exc[0]);
                        assert!((a.fs[i] - b.fs[i]).abs() <= tol, "{:?} fs[{i}]", exc[0]);
                    }
                }
            }
        }
    }

    /// Friswell et al. (2010) eq. 5.? / Nelson (1980): the Timoshenko element's translational
    /// and rotary mass matrices in closed form, in the x-plane DOFs (x1, theta_y1, x2, theta_y2).
    fn nelson_mass(l: f64, rho_a: f64, rho_i: f64, p: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let ct = rho_a * l / (840.0 * (1.0 + p).powi(2));
        let (m1, m2, m3, m4, m5, m6) = (
            312.0 + 588.0 * p + 280.0 * p * p,
            (44.0 + 77.0 * p + 35.0 * p * p) * l,
            108.0 + 252.0 * p + 140.0 * p * p,
            -(26.0 + 63.0 * p + 35.0 * p * p) * l,
            (8.0 + 14.0 * p + 7.0 * p * p) * l * l,
            -(6.0 + 14.0 * p + 7.0 * p * p) * l * l,
        );
        let t = [
            [m1, m2, m3, m4],
            [m2, m5, -m4, m6],
            [m3, -m4, m1, -m2],
            [m4, m6, -m2, m5],
        ]
        .map(|r| r.map(|v| v * ct));
        let cr = rho_i / (30.0 * (1.0 + p).powi(2) * l);
        let (r1, r2, r3, r4) = (
            36.0,
            (3.0 - 15.0 * p) * l,
            (4.0 + 5.0 * p + 10.0 * p * p) * l * l,
            (-1.0 - 5.0 * p + 5.0 * p * p) * l * l,
        );
        let r = [
            [r1, r2, -r1, r2],
            [r2, r3, -r2, r4],
            [-r1, -r2, r1, -r2],
            [r2, r4, -r2, r3],
        ]
        .map(|r| r.map(|v| v * cr));
        (t, r)
    }

    fn one_element(phi: f64, axial: bool) -> MassData {
        let node = |z: f64, o: usize| NodeDofs {
            z,
            x: o,
            y: o + 1,
            theta_x: o + 2,
            theta_y: o + 3,
            axial: axial.then_some(8 + o / 4),
        };
        MassData {
            ndof: if axial { 10 } else { 8 },
            nodes: vec![node(0.2, 0), node(0.45, 4)],
            elements: vec![ElementMass {
                left: 0,
                right: 1,
                length: 0.25,
                rho_a: 15.3,
                rho_id: 2.4e-3,
                rho_ip: 4.8e-3,
                phi,
            }],
            lumped: vec![],
            origin: [0.0, 0.0, 0.1],
        }
    }

    /// The quadrature of the Timoshenko shape functions gives Nelson's closed-form M_T and M_R
    /// in both planes (x-plane with theta_y, y-plane with -theta_x), and the gyroscopic matrix
    /// `G = Omega (M_R with rho I_p)` skew between the planes; the axial bar mass
    /// `rho A L / 6 [[2, 1], [1, 2]]`.
    #[test]
    fn element_integrals_equal_nelson() {
        for phi in [0.0, 0.37] {
            let data = one_element(phi, true);
            let terms = BaseMotionTerms::new(&data, &[]).unwrap();
            let (mut mt, mut mr, mut g) =
                (Mat::zeros(10, 10), Mat::zeros(10, 10), Mat::zeros(10, 10));
            terms.implied_matrices(&mut mt.as_mut(), &mut mr.as_mut(), &mut g.as_mut());
            let (t, r) = nelson_mass(0.25, 15.3, 2.4e-3, phi);
            let (_, rp) = nelson_mass(0.25, 15.3, 4.8e-3, phi);
            let xp = [(0, 1.0), (3, 1.0), (4, 1.0), (7, 1.0)];
            let yp = [(1, 1.0), (2, -1.0), (5, 1.0), (6, -1.0)];
            for a in 0..4 {
                for b in 0..4 {
                    for plane in [&xp, &yp] {
                        let (i, si) = plane[a];
                        let (j, sj) = plane[b];
                        let tol = 1e-13 * t[0][0].abs();
                        assert!(
                            (mt[(i, j)] - si * sj * t[a][b]).abs() < tol,
                            "MT {phi} {a}{b}"
                        );
                        assert!(
                            (mr[(i, j)] - si * sj * r[a][b]).abs() < 1e-12 * r[0][0],
                            "MR {phi} {a}{b}"
                        );
                    }
                    // G[y-plane][x-plane]: psi_x = -r.p_y, psi_y = r.p_x, G = Ip (psi_x^T psi_y - psi_y^T psi_x).
                    let (i, si) = yp[a];
                    let (j, sj) = xp[b];
                    assert!(
                        (g[(i, j)] + si * sj * rp[a][b]).abs() < 1e-12 * rp[0][0],
                        "G {phi} {a}{b}: {} vs {}",
                        g[(i, j)],
                        -si * sj * rp[a][b]
                    );
                    assert!((g[(j, i)] - si * sj * rp[a][b]).abs() < 1e-12 * rp[0][0]);
                }
            }
            let bar = 15.3 * 0.25 / 6.0;
            assert!((mt[(8, 8)] - 2.0 * bar).abs() < 1e-13 && (mt[(8, 9)] - bar).abs() < 1e-13);
        }
    }

    /// The base loads are the rigid-body loads `-M T [a_b; a] - G T_r w`: for a unit base
    /// acceleration along each direction (and a unit angular acceleration and velocity about
    /// x and y) the loads equal the implied M (and G) times the rigid-body field, which the
    /// shape functions represent exactly.
    #[test]
    fn first_order_loads_are_mass_times_rigid_field() {
        let data = one_element(0.37, true);
        let speed = 123.0;
        let (mut mm, mut mr, mut g) = (Mat::zeros(10, 10), Mat::zeros(10, 10), Mat::zeros(10, 10));
        let terms = BaseMotionTerms::new(&data, &[]).unwrap();
        terms.implied_matrices(&mut mm.as_mut(), &mut mr.as_mut(), &mut g.as_mut());
        let mm = &mm + &mr;
        // Rigid-body fields of the six base DOFs on the nodal DOFs.
        let field = |d: usize| {
            let mut v = [0.0; 10];
            for n in &data.nodes {
                let r0 = [data.origin[0], data.origin[1], data.origin[2] + n.z];
                let mut e = [0.0; 3];
                let (u, tilt) = if d < 3 {
                    e[d] = 1.0;
                    (e, [0.0; 2])
                } else {
                    e[d - 3] = 1.0;
                    let u = [
                        e[1] * r0[2] - e[2] * r0[1],
                        e[2] * r0[0] - e[0] * r0[2],
                        e[0] * r0[1] - e[1] * r0[0],
                    ];
                    (u, [e[0], e[1]])
                };
                v[n.x] = u[0];
                v[n.y] = u[1];
                v[n.axial.unwrap()] = u[2];
                v[n.theta_x] = tilt[0];
                v[n.theta_y] = tilt[1];
            }
            v
        };
        for d in [0, 1, 2, 3, 4] {
            let t = field(d);
            let mt: Vec<f64> = (0..10)
                .map(|k| (0..10).map(|l| mm[(k, l)] * t[l]).sum())
                .collect();
            let gt: Vec<f64> = (0..10)
                .map(|k| (0..10).map(|l| g[(k, l)] * t[l]).sum())
                .collect();
            // A unit acceleration (t = 0 of a sine of amplitude 1 at w = 1 rad/s, phase -pi/2:
            // u = -cos t, a = cos t = 1, w = sin t = 0) and then a unit velocity (phase 0).
            let motion = BaseDof::ALL[d];
            for (phase, acc) in [(-std::f64::consts::FRAC_PI_2, true), (0.0, false)] {
                let e = Box::new(BaseHarmonic {
                    motion,
                    amplitude: 1.0,
                    frequency_ratio: None,
                    frequency_hz: Some(1.0 / (2.0 * std::f64::consts::PI)),
                    frequency_rpm: None,
                    phase,
                }) as Box<dyn Excitation>;
                let terms = BaseMotionTerms::new(&data, &[e]).unwrap();
                let mut f = [0.0; 10];
                terms.add_forcing(0.0, speed, &mut f);
                for k in 0..10 {
                    let want = if acc {
                        -mt[k]
                    } else {
                        // velocity 1, no acceleration; the centripetal -[w]x^2 r0 is in `f` too.
                        -speed * gt[k] + centripetal(&terms, d, k)
                    };
                    assert!(
                        (f[k] - want).abs() < 1e-12 * (1.0 + want.abs()) * 10.0,
                        "base dof {d} acc {acc} k {k}: {} vs {want}",
                        f[k]
                    );
                }
            }
        }
    }

    /// `-int rho A N_k (e x (e x r0))` for a unit angular velocity about axis `d - 3`.
    fn centripetal(terms: &BaseMotionTerms, d: usize, k: usize) -> f64 {
        if d < 3 {
            return 0.0;
        }
        let mut e = [0.0; 3];
        e[d - 3] = 1.0;
        -contract(&cross_squared(&e), &terms.int.rc[k])
    }

    /// D_b is skew (a gyroscopic-like Coriolis term) and K_b for a pure angular velocity is
    /// symmetric; both vanish without base rotation or once dropped.
    #[test]
    fn coriolis_skew_and_dropped() {
        let data = one_element(0.2, true);
        let e = base(BaseDof::RotationY, 1e-3, 0.2, 0.5);
        let mut terms =
            BaseMotionTerms::new(&data, &[e, base(BaseDof::RotationZ, 2e-3, 0.1, 0.3)]).unwrap();
        assert!(terms.is_time_varying());
        let mut d = Mat::zeros(10, 10);
        terms.add_damping(0.1, 100.0, &mut d.as_mut());
        let scale = d.norm_max();
        assert!(scale > 0.0);
        for i in 0..10 {
            for j in 0..10 {
                assert!((d[(i, j)] + d[(j, i)]).abs() <= 1e-14 * scale, "{i} {j}");
            }
        }
        terms.drop_time_varying();
        assert!(!terms.is_time_varying());
        let mut d = Mat::zeros(10, 10);
        terms.add_damping(0.1, 100.0, &mut d.as_mut());
        assert_eq!(d.norm_max(), 0.0);
        let t =
            BaseMotionTerms::new(&data, &[base(BaseDof::TranslationX, 1e-3, 0.0, 0.5)]).unwrap();
        assert!(!t.is_time_varying());
    }

    /// For every base DOF the harmonic loads (0x, 1x, 2x) of a distributed FE mass sum to the
    /// time-domain forcing.
    #[test]
    fn harmonic_loads_equal_time_forcing() {
        let data = one_element(0.3, true);
        for (dof, gravity) in BaseDof::ALL
            .iter()
            .flat_map(|d| [(*d, [0.0; 3]), (*d, [0.3, -9.81, 0.7])])
        {
            let e = base(dof, 2e-3, 0.4, 0.5);
            let mut terms = BaseMotionTerms::new(&data, std::slice::from_ref(&e)).unwrap();
            // Gravity turning with the base (first order) is among the loads.
            terms.set_frame(BaseKinematics::Linearised, gravity);
            let speed = 150.0;
            let mut loads = Vec::new();
            let mut list = LoadList::new(&mut loads, 10);
            terms.push_loads(speed, &mut list).unwrap();
            list.finish();
            assert!(!loads.is_empty());
            for k in 0..9 {
                let t = 0.0173 * k as f64;
                let mut f = [0.0; 10];
                terms.add_forcing(t, speed, &mut f);
                let scale = 1.0 + f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..10 {
                    let h: f64 = loads
                        .iter()
                        .map(|l| l.fc[i] * (l.omega * t).cos() + l.fs[i] * (l.omega * t).sin())
                        .sum();
                    assert!(
                        (h - f[i]).abs() < 1e-12 * scale,
                        "{dof:?} dof {i} t {t}: {h} vs {}",
                        f[i]
                    );
                }
            }
        }
    }

    /// A lumped disk's finite-kinematics forcing at a 20 degree roll about x (gravity on)
    /// equals the rigid rotor's minus its static gravity `m g` (the FE rotor's constant
    /// gravity load is apart): `m (R^T g - g)` turned, the rest as the spec writes it; and the
    /// finite option refuses harmonic loads of a rotating base, naming the field.
    #[test]
    fn finite_lumped_mass_equals_the_rigid_rotor() {
        let g = [0.3, -9.81, 0.7];
        let e = base(BaseDof::RotationX, 20f64.to_radians(), 0.4, 0.5);
        let mut terms = BaseMotionTerms::new(&lumped_disk(), std::slice::from_ref(&e)).unwrap();
        terms.set_frame(BaseKinematics::Finite, g);
        let src = format!(
            "mass = 5670.0\ndiametral_inertia = 3550.0\npolar_inertia = 7100.0\n\
             center_of_mass = [0.01, -0.02, 0.33]\nspeed_rpm = {}\ngravity = {g:?}\n\
             base_kinematics = \"finite\"\n[[bearings]]\nname = \"b\"\nposition = 0.0\n\
             law = {{ type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }}\n\
             [[bearings]]\nname = \"c\"\nposition = 0.5\n\
             law = {{ type = \"linear\", k = [1.0e8, 1.0e8, 1.0e8] }}\n",
            150.0 * 60.0 / (2.0 * std::f64::consts::PI)
        );
        let cfg: crate::RigidRotorConfig = toml::from_str(&src).unwrap();
        let rigid = crate::RigidRotor::new(&cfg, std::slice::from_ref(&e)).unwrap();
        let speed = rigid.speed();
        for t in [0.0, 0.05, 0.21] {
            let mut f = [0.0; 5];
            terms.add_forcing(t, speed, &mut f);
            let mut r = [0.0; 5];
            whirl_core::Model::forcing(&rigid, t, &mut r);
            let mut ru = [0.0; 5];
            // The rigid rotor's static gravity: the same rotor on a still base.
            let still = crate::RigidRotor::new(&cfg, &[]).unwrap();
            whirl_core::Model::forcing(&still, t, &mut ru);
            for i in 0..5 {
                let want = r[i] - ru[i];
                assert!(
                    (f[i] - want).abs() < 1e-9 * want.abs().max(1.0),
                    "t {t} dof {i}: {} vs {want}",
                    f[i]
                );
            }
        }
        let mut loads = Vec::new();
        let mut list = LoadList::new(&mut loads, 5);
        let err = terms.push_loads(speed, &mut list).unwrap_err().to_string();
        assert!(err.starts_with("model.base_kinematics"), "{err}");
    }

    /// In-place moves equal a rebuild; bad input is refused naming the field.
    #[test]
    fn frequency_and_parameter_moves() {
        let data = one_element(0.0, false);
        let exc = [base(BaseDof::RotationX, 1e-3, 0.0, 0.5)];
        let mut terms = BaseMotionTerms::new(&data, &exc).unwrap();
        assert!(terms.set_excitation_frequency(0, 40.0).unwrap());
        assert!(!terms.set_excitation_frequency(1, 40.0).unwrap());
        let rebuilt = BaseMotionTerms::new(&data, &[exc[0].with_frequency(40.0).unwrap()]).unwrap();
        let (mut f, mut g) = ([0.0; 8], [0.0; 8]);
        terms.add_forcing(0.3, 10.0, &mut f);
        rebuilt.add_forcing(0.3, 10.0, &mut g);
        assert_eq!(f, g);
        let e = terms
            .set_excitation_frequency(0, -1.0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("excitations[0]"), "{e}");
        assert!(terms
            .set_parameter("excitations[0].amplitude", 0.0)
            .unwrap()
            .is_ok());
        assert!(!terms.is_time_varying());
        assert!(terms.set_parameter("speed", 1.0).is_none());
        assert!(terms.set_parameter("excitations[0].nothing", 1.0).is_none());
        assert_eq!(terms.parameters().len(), 2);
    }

    /// The integrals over a real FE rotor (stepped hollow shaft, Timoshenko elements with
    /// shear, disks, a point mass, axial DOFs) give back the model's own M and G per unit
    /// speed to round-off: the base loads are consistent with the matrices they act with.
    #[test]
    fn integrals_equal_the_fe_rotors_matrices() {
        for axial in [true, false] {
            let src = format!(
                r#"
                speed_rpm = 3000.0
                axial = {axial}
                base_origin = [0.1, -0.2, 0.3]
                material = {{ density = 7810.0, youngs_modulus = 2.11e11, shear_modulus = 8.12e10 }}
                [[shaft]]
                length = 0.3
                outer_diameter = 0.05
                elements = 2
                [[shaft]]
                length = 0.4
                outer_diameter = 0.12
                inner_diameter = 0.04
                elements = 3
                [[disks]]
                node = 2
                mass = 20.0
                diametral_inertia = 0.12
                polar_inertia = 0.22
                [[point_masses]]
                node = 4
                mass = 3.0
                [[bearings]]
                name = "a"
                node = 0
                law = {{ type = "linear", k = [1.0e7, 1.0e7, 1.0e7] }}
                [[bearings]]
                name = "b"
                node = 5
                law = {{ type = "linear", k = [1.0e7, 1.0e7, 1.0e7] }}
                "#
            );
            let cfg: crate::FeRotorConfig = toml::from_str(&src).unwrap();
            let r = crate::FeRotor::new(&cfg, &[]).unwrap();
            let n = r.ndof();
            let (mut mt, mut mr, mut g) = (Mat::zeros(n, n), Mat::zeros(n, n), Mat::zeros(n, n));
            r.base
                .implied_matrices(&mut mt.as_mut(), &mut mr.as_mut(), &mut g.as_mut());
            let m = &mt + &mr;
            let (fm, fg) = (r.mass_matrix(), r.gyroscopic_per_speed());
            let (sm, sg) = (fm.norm_max(), fg.norm_max());
            for i in 0..n {
                for j in 0..n {
                    assert!(
                        (m[(i, j)] - fm[(i, j)]).abs() <= 1e-13 * sm,
                        "axial {axial} M[{i}][{j}]: {} vs {}",
                        m[(i, j)],
                        fm[(i, j)]
                    );
                    assert!(
                        (g[(i, j)] - fg[(i, j)]).abs() <= 1e-13 * sg,
                        "axial {axial} G[{i}][{j}]: {} vs {}",
                        g[(i, j)],
                        fg[(i, j)]
                    );
                }
            }
        }
    }

    /// A non-finite `base_origin` is refused naming the entry.
    #[test]
    fn bad_base_origin_names_the_field() {
        let mut data = one_element(0.0, true);
        data.origin = [0.0, f64::INFINITY, 0.0];
        let e = BaseMotionTerms::new(&data, &[]).unwrap_err().to_string();
        assert_eq!(e, "model.base_origin[1]: must be finite, got inf");
    }
}
