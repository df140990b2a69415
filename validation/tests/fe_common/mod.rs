//! Test-only helpers of the FE stiff-shaft tests: the paper's rotor (Table 1) as an FE rotor
//! with a very stiff, nearly massless shaft, and the rigid rotor of the same data.
//!
//! The mapping: two shaft elements, node 0 at the left bearing, node 1 at the disk
//! (z = Ll = 0.33 m), node 2 at the right bearing (z = 1.0 m); the disk's mass 5670 kg,
//! Idd = 3550, Ipd = 7100 kg m^2 lumped at node 1; the bearings' laws as the rigid rotor's
//! (k = 1e8 N/m in x, y, z; the paper's damping rule c = 2 zeta sqrt(m (aKl + aKr)) written out
//! as each bearing's c); axial DOFs on; base origin at node 0, so the disk sits at
//! r0 = (0, 0, 0.33) as the rigid rotor's `center_of_mass`. The unbalance e = (1e-4, 1e-4) m is
//! m |e| = 5670 sqrt(2) 1e-4 kg m at 45 degrees.
#![allow(dead_code)]

use whirl_core::{BaseDof, Excitation, Model, ModelConfig};
use whirl_models::fe_rotor::{FeRotor, FeRotorConfig};
use whirl_models::BaseHarmonic;
use whirl_validation::paper;

/// A stiff shaft: Young's modulus over steel's (2.11e11 Pa; G = E / 2.6, Poisson 0.3), the
/// fraction of the rotor's 5670 kg it carries and its section (a tube). Its two
/// segments get densities that put its centre of mass at the disk, and the disk keeps the rest
/// of Table 1's mass, diametral and polar inertia ([`Shaft::disk`]): the FE rotor as a whole has
/// the rigid rotor's mass, centre of mass and inertias, which is all that counts in the rigid
/// limit (the shape functions carry rigid-body fields exactly, so `T^T M T` and `T^T G T` are
/// the rigid body's).
#[derive(Clone, Copy, Debug)]
pub struct Shaft {
    pub stiffness_factor: f64,
    pub mass_fraction: f64,
    /// m.
    pub outer_diameter: f64,
    /// m.
    pub inner_diameter: f64,
}

/// The Table 3 design: a thin tube 0.8 / 0.77 m (so that its axial stiffness is not far above
/// its bending stiffness), E = 2.11e11 x 200 Pa, 3e-5 of the mass in the shaft (0.17 kg). Its
/// series compliance is `k c_s` = 1.3e-3 of a bearing's (corrected, [`Shaft::bearing_law`]).
/// A stiffer or lighter shaft loses digits in the eigenvalues of the state matrix, whose stiff
/// modes reach `(k_shaft / m_node)^(1/2)`; a heavier one departs more from the rigid rotor
/// (the departure goes as the shaft's mass times its compliance): measured, the five Table 3
/// frequencies at the eight speeds agree with the rigid rotor's to 4.4e-9 here, and to
/// 2e-6 at 4000 x steel and 1e-6 of the mass.
pub const TABLE3_SHAFT: Shaft = Shaft {
    stiffness_factor: 2.0e2,
    mass_fraction: 3.0e-5,
    outer_diameter: 0.8,
    inner_diameter: 0.77,
};

/// A nearly massless shaft for the responses: E = 2.11e11 x 4000 Pa, 1e-6 of the mass (5.7 g).
/// Linear solves keep their digits on it (the worst disk DOF through the resonances at 500 rpm
/// agrees with the rigid rotor's to 6e-8 of its amplitude); eigenvalues do not (see
/// [`TABLE3_SHAFT`]).
pub const MASSLESS_SHAFT: Shaft = Shaft {
    stiffness_factor: 4.0e3,
    mass_fraction: 1.0e-6,
    outer_diameter: 0.8,
    inner_diameter: 0.77,
};

/// Left and right span (m): the disk at node 1, z = 0.33.
pub const SPANS: [f64; 2] = [0.33, 0.67];

impl Shaft {
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) / 4.0
    }

    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 64.0
    }

    /// The two segments' densities (kg/m^3): `m_l (Ll / 2) = m_r (Lr / 2)` (centre of mass at
    /// the disk), `m_l + m_r = mass_fraction 5670`.
    pub fn densities(&self) -> [f64; 2] {
        let a = self.area();
        let ms = self.mass_fraction * 5670.0;
        let (hl, hr) = (SPANS[0] / 2.0, SPANS[1] / 2.0);
        let mr = ms * hl / (hl + hr);
        let ml = ms - mr;
        [ml / (a * SPANS[0]), mr / (a * SPANS[1])]
    }

    /// The disk's mass, diametral and polar inertia: Table 1's less the shaft's (about the disk,
    /// `rho A L^3 / 3 + rho I L` per segment for the diametral one, `2 rho I L` the polar).
    pub fn disk(&self) -> [f64; 3] {
        let (a, i) = (self.area(), self.second_moment());
        let (mut m, mut id, mut ip) = (0.0, 0.0, 0.0);
        for (rho, l) in self.densities().iter().zip(SPANS) {
            m += rho * a * l;
            id += rho * a * l.powi(3) / 3.0 + rho * i * l;
            ip += 2.0 * rho * i * l;
        }
        [5670.0 - m, 3550.0 - id, 7100.0 - ip]
    }
}

impl Shaft {
    /// Young's and shear modulus (Pa).
    pub fn moduli(&self) -> (f64, f64) {
        let e = 2.11e11 * self.stiffness_factor;
        (e, e / 2.6)
    }

    /// The compliance of the shaft between the disk and a bearing `l` away, in series with the
    /// bearing: the tip of a cantilever clamped at the disk, free to rotate at the bearing
    /// (`l^3 / (3 E I) + l / (kappa G A)`, Cowper's kappa as the element's), and the bar
    /// (`l / (E A)`), laterally and axially (m/N). The Timoshenko and bar elements are exact
    /// for these static loads.
    pub fn series_compliance(&self, l: f64) -> (f64, f64) {
        let (e, g) = self.moduli();
        let nu = e / (2.0 * g) - 1.0;
        let r2 = (self.inner_diameter / self.outer_diameter).powi(2);
        let r12 = (1.0 + r2) * (1.0 + r2);
        let kappa = 6.0 * r12 * (1.0 + nu) / (r12 * (7.0 + 6.0 * nu) + r2 * (20.0 + 12.0 * nu));
        let (a, i) = (self.area(), self.second_moment());
        (l.powi(3) / (3.0 * e * i) + l / (kappa * g * a), l / (e * a))
    }

    /// A bearing's law `(k, c)` per direction (x, y, z) whose series combination with the shaft
    /// ([`Shaft::series_compliance`]) is the rigid rotor's `(k, c)`: with `y = k c_s`,
    /// `k' = k / (1 - y)`, `c' = c / (1 - y)^2` (then `F / delta = k + i w c + O((w c)^2 c_s / k)`).
    /// Without it the shaft's compliance shifts the natural frequencies by about `y / 2`,
    /// which a lightly damped resonance multiplies by 1 / (2 zeta).
    pub fn bearing_law(&self, l: f64, k: f64, c: f64) -> [(f64, f64); 3] {
        let (cl, ca) = self.series_compliance(l);
        let law = |cs: f64| {
            let y = k * cs;
            (k / (1.0 - y), c / ((1.0 - y) * (1.0 - y)))
        };
        [law(cl), law(cl), law(ca)]
    }
}

/// Bearing damping of the paper's rule at zeta: `2 zeta sqrt(m (aKl + aKr))` (N s/m).
pub fn rule_damping(zeta: f64) -> f64 {
    2.0 * zeta * (5670.0f64 * 2.0e8).sqrt()
}

/// The paper's rotor as an FE rotor (module doc) with shaft `shaft`, at `speed_rpm` with damping
/// ratio `zeta` (the paper's rule), base origin `origin` relative to node 0.
pub fn fe_config(shaft: Shaft, speed_rpm: f64, zeta: f64, origin: [f64; 3]) -> FeRotorConfig {
    let (e, g) = shaft.moduli();
    let c = rule_damping(zeta);
    let law = |l: f64| {
        let [(kx, cx), (ky, cy), (kz, cz)] = shaft.bearing_law(l, 1.0e8, c);
        format!(
            "{{ type = \"linear\", k = [{kx:?}, {ky:?}, {kz:?}], c = [{cx:?}, {cy:?}, {cz:?}] }}"
        )
    };
    let (left, right) = (law(SPANS[0]), law(SPANS[1]));
    let [rl, rr] = shaft.densities();
    let [m, id, ip] = shaft.disk();
    let (od, id_) = (shaft.outer_diameter, shaft.inner_diameter);
    let src = format!(
        r#"
        speed_rpm = {speed_rpm:?}
        axial = true
        base_origin = [{:?}, {:?}, {:?}]
        material = {{ density = {rl:?}, youngs_modulus = {e:?}, shear_modulus = {g:?} }}
        [[shaft]]
        length = {:?}
        outer_diameter = {od:?}
        inner_diameter = {id_:?}
        [[shaft]]
        length = {:?}
        outer_diameter = {od:?}
        inner_diameter = {id_:?}
        material = {{ density = {rr:?}, youngs_modulus = {e:?}, shear_modulus = {g:?} }}
        [[disks]]
        name = "disk"
        node = 1
        mass = {m:?}
        diametral_inertia = {id:?}
        polar_inertia = {ip:?}
        unbalance = {{ magnitude = {:?}, angle_deg = 45.0 }}
        [[bearings]]
        name = "left"
        node = 0
        law = {left}
        [[bearings]]
        name = "right"
        node = 2
        law = {right}
        "#,
        origin[0],
        origin[1],
        origin[2],
        SPANS[0],
        SPANS[1],
        5670.0 * 2.0f64.sqrt() * 1e-4,
    );
    toml::from_str(&src).expect("the stiff-shaft config parses")
}

/// The rigid rotor of the same data (`paper::TABLE1_MODEL`), its disk centre at
/// `origin + (0, 0, 0.33)`.
pub fn rigid(
    speed_rpm: f64,
    zeta: f64,
    origin: [f64; 3],
    exc: &[Box<dyn Excitation>],
) -> Box<dyn Model> {
    let mut c = paper::table1_config();
    c.speed_rpm = speed_rpm;
    c.damping_ratio = (zeta > 0.0).then_some(zeta);
    c.center_of_mass = [origin[0], origin[1], origin[2] + 0.33];
    c.build(exc).unwrap()
}

pub fn stiff_fe(
    shaft: Shaft,
    speed_rpm: f64,
    zeta: f64,
    origin: [f64; 3],
    exc: &[Box<dyn Excitation>],
) -> FeRotor {
    FeRotor::new(&fe_config(shaft, speed_rpm, zeta, origin), exc).unwrap()
}

pub fn base(motion: BaseDof, amplitude: f64, ratio: f64) -> Box<dyn Excitation> {
    Box::new(BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: Some(ratio),
        frequency_hz: None,
        frequency_rpm: None,
        phase: 0.3,
    })
}

/// The disk node's DOFs in the rigid rotor's order x, y, z, theta_x, theta_y.
pub fn disk_dofs(r: &FeRotor) -> [usize; 5] {
    let l = r.layout();
    [l.x(1), l.y(1), l.z(1).unwrap(), l.theta_x(1), l.theta_y(1)]
}
