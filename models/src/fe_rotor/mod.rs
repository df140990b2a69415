//! The flexible rotor, `type = "fe_rotor"`: a shaft of Timoshenko beam elements with rotary
//! inertia, shear deformation and gyroscopic terms ([`element`]; Nelson 1980; Friswell et al.
//! 2010, ch. 5; the element of ROSS 2.3), rigid disks and point masses at nodes ([`disk`]),
//! any number of bearings at nodes with any [`BearingLaw`] (connection elements at the nodes'
//! stations), and named probes. Assembled in [`assembly`]; `docs/fe-rotor.md` has the equations.
//!
//! ```text
//! M q'' + (C + Omega G1) q' + (K_shaft + K_bearings) q + f_nl(q, q') = F_unbalance(t) + M g
//! ```
//!
//! DOFs per node `i`: `x_i, y_i, theta_x_i, theta_y_i` (and `z_i` with `axial = true`), in the
//! rigid rotor's sign conventions (spin-axis direction `(theta_y, -theta_x, 1)`, spec section 1).
//! M, K_shaft and G1 (per unit speed) are assembled once per model; a new speed changes only
//! `Omega G1` and the bearings' speed-dependent coefficients.

pub mod assembly;
pub mod base_motion;
pub mod disk;
pub mod element;

use assembly::{Layout, Matrices};
use disk::{Disk, PointMass};
use element::{Material, ShaftElement};
use faer::{Mat, MatMut};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use whirl_core::error::{require_finite, require_non_negative, require_positive};
use whirl_core::{
    units, BearingLaw, Connection, Connections, Error, Excitation, HarmonicLoad,
    LateralBearingCoefficients, LoadList, Model, ModelConfig, OutputPoint, Parameter,
    RestraintWording, Result, Rotor, ShaftStation, Station, WhirlPair,
};

/// The largest number of shaft elements a config may ask for (in total).
pub const MAX_ELEMENTS: usize = 200;
/// The largest number of disks, point masses, bearings or probes (each).
pub const MAX_ITEMS: usize = 1000;

/// The shaft material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// density rho (> 0)
    #[schemars(extend("x-unit" = "kg/m^3"))]
    pub density: f64,
    /// Young's modulus E (> 0)
    #[schemars(extend("x-unit" = "Pa"))]
    pub youngs_modulus: f64,
    /// shear modulus G (> 0); Poisson's ratio E / (2 G) - 1 enters the shear coefficient and
    /// must lie in (-1, 0.5]
    #[schemars(extend("x-unit" = "Pa"))]
    pub shear_modulus: f64,
}

/// A shaft segment: a uniform (solid or hollow) section split into equal elements.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct SegmentConfig {
    /// segment length (> 0)
    #[schemars(extend("x-unit" = "m"))]
    pub length: f64,
    /// outer diameter (> 0)
    #[schemars(extend("x-unit" = "m"))]
    pub outer_diameter: f64,
    /// inner diameter (>= 0, < outer_diameter): 0 for a solid section
    #[serde(default)]
    #[schemars(extend("x-unit" = "m", "x-default" = "0"))]
    pub inner_diameter: f64,
    /// number of equal elements the segment is split into (>= 1; at most 200 in all)
    #[serde(default = "one")]
    #[schemars(extend("x-default" = "1"))]
    pub elements: usize,
    /// the segment's own material, instead of model.material
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "model.material"))]
    pub material: Option<MaterialConfig>,
}

fn one() -> usize {
    1
}

/// A disk's unbalance: magnitude (kg m, or g mm) and angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UnbalanceConfig {
    /// unbalance m e (>= 0); give this or magnitude_g_mm
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "kg m", "x-default" = "none"))]
    pub magnitude: Option<f64>,
    /// unbalance m e in g mm (>= 0; 1 g mm = 1e-6 kg m); give this or magnitude
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "g mm", "x-default" = "none"))]
    pub magnitude_g_mm: Option<f64>,
    /// angle of the heavy spot from the rotor's reference (+x at t = 0), in the sense of the
    /// spin
    #[serde(default)]
    #[schemars(extend("x-unit" = "deg", "x-default" = "0"))]
    pub angle_deg: f64,
}

/// A rigid disk at a node: give mass, diametral_inertia and polar_inertia, or width and
/// outer_diameter (a hollow cylinder: inner_diameter, density).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct DiskConfig {
    /// names the disk's output point; unique among disks, bearings and probes
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "disk_<i>"))]
    pub name: Option<String>,
    /// the node it sits at (0 = left end of the shaft)
    pub node: usize,
    /// disk mass (> 0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "kg", "x-default" = "from the geometry"))]
    pub mass: Option<f64>,
    /// diametral moment of inertia Id (>= 0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "kg m^2", "x-default" = "from the geometry"))]
    pub diametral_inertia: Option<f64>,
    /// polar moment of inertia Ip (>= 0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "kg m^2", "x-default" = "from the geometry"))]
    pub polar_inertia: Option<f64>,
    /// axial width of a cylindrical disk (> 0): m = rho pi w (do^2 - di^2) / 4, Ip = m (do^2 +
    /// di^2) / 8, Id = Ip / 2 + m w^2 / 12
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m", "x-default" = "none"))]
    pub width: Option<f64>,
    /// outer diameter of a cylindrical disk (> 0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m", "x-default" = "none"))]
    pub outer_diameter: Option<f64>,
    /// inner (bore) diameter of a cylindrical disk (>= 0, < outer_diameter)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m", "x-default" = "0"))]
    pub inner_diameter: Option<f64>,
    /// density of a cylindrical disk (> 0)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "kg/m^3", "x-default" = "model.material.density"))]
    pub density: Option<f64>,
    /// the disk's unbalance, an inline table { magnitude = kg m | magnitude_g_mm = g mm,
    /// angle_deg }
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub unbalance: Option<UnbalanceConfig>,
}

/// A point mass at a node (translational inertia only).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct PointMassConfig {
    /// the node it sits at
    pub node: usize,
    /// its mass (> 0)
    #[schemars(extend("x-unit" = "kg"))]
    pub mass: f64,
}

/// A bearing at a node: its law acts on the node's x, y (and z with axial = true).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct FeBearingConfig {
    /// names the bearing in outputs; unique among disks, bearings and probes
    pub name: String,
    /// the node it sits at
    pub node: usize,
    /// the bearing law, an inline table with its `type` (see Bearing laws); its axial (z) row
    /// and column are ignored unless model.axial = true
    pub law: Box<dyn BearingLaw>,
}

/// A named output point on the shaft: at a node, or at an axial position (interpolated with
/// the element's shape functions).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(transform = whirl_core::plugin::table::<Self>)]
pub struct ProbeConfig {
    /// names the output point; unique among disks, bearings and probes
    pub name: String,
    /// the node; give this or z
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub node: Option<usize>,
    /// axial position from the shaft's left end (0 to the shaft's length); give this or node
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m", "x-default" = "none"))]
    pub z: Option<f64>,
}

/// Flexible rotor: Timoshenko shaft elements (rotary inertia, shear, gyroscopic; ROSS's element),
/// disks, point masses, bearings with any law and probes at nodes. DOFs per node: x_i, y_i,
/// theta_x_i, theta_y_i (and z_i with axial = true).
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FeRotorConfig {
    /// rotor spin speed Omega
    #[serde(default)]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "0"))]
    pub speed_rpm: f64,
    /// the shaft material, an inline table { density, youngs_modulus, shear_modulus }
    pub material: MaterialConfig,
    /// axial DOFs z_i (bar elements) and the bearings' axial rows
    #[serde(default)]
    #[schemars(extend("x-default" = "false"))]
    pub axial: bool,
    /// gravity vector, fixed in inertial space: its components in base axes at theta_b = 0,
    /// e.g. [0.0, -9.81, 0.0]; a load M g on every node's translations that turns with the base
    /// (base axes: g - theta_b x g linearised, R^T g finite; docs/large-rotations.md)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m/s^2", "x-default" = "none (off)"))]
    pub gravity: Option<[f64; 3]>,
    /// "linearised" (small base angles, spec 3) or "finite" (base attitude exp([theta_b]x),
    /// theta_b a rotation vector: exact angular rates, R^T a_Ob, R^T g; time integration only,
    /// docs/large-rotations.md)
    #[serde(default, skip_serializing_if = "crate::base_kinematics::is_linearised")]
    #[schemars(extend("x-default" = "linearised"))]
    pub base_kinematics: crate::base_kinematics::BaseKinematics,
    /// array of tables `[[model.shaft]]`: the segments from the left end; node 0 at the first
    /// one's start, node i+1 at the end of element i
    pub shaft: Vec<SegmentConfig>,
    /// array of tables `[[model.disks]]`
    #[serde(default)]
    #[schemars(extend("x-default" = "none"))]
    pub disks: Vec<DiskConfig>,
    /// array of tables `[[model.point_masses]]`
    #[serde(default)]
    #[schemars(extend("x-default" = "none"))]
    pub point_masses: Vec<PointMassConfig>,
    /// array of tables `[[model.bearings]]`, at least one; with the shaft they must restrain
    /// every DOF
    pub bearings: Vec<FeBearingConfig>,
    /// array of tables `[[model.probes]]`: output points on the shaft
    #[serde(default)]
    #[schemars(extend("x-default" = "none"))]
    pub probes: Vec<ProbeConfig>,
    /// undeflected position of node 0 relative to the base origin (the point base rotations
    /// turn about), in base axes; the shaft runs along +z from it (docs/fe-rotor.md, Base motion)
    #[serde(default)]
    #[schemars(extend("x-unit" = "m", "x-default" = "[0, 0, 0]"))]
    pub base_origin: [f64; 3],
}

fn material_of(field: &str, m: &MaterialConfig) -> Result<Material> {
    require_positive(&format!("{field}.density"), m.density)?;
    require_positive(&format!("{field}.youngs_modulus"), m.youngs_modulus)?;
    require_positive(&format!("{field}.shear_modulus"), m.shear_modulus)?;
    let mat = Material {
        density: m.density,
        youngs_modulus: m.youngs_modulus,
        shear_modulus: m.shear_modulus,
    };
    let nu = mat.poisson_ratio();
    if !(nu > -1.0 && nu <= 0.5) {
        return Err(Error::invalid(
            format!("{field}.shear_modulus"),
            format!(
                "gives Poisson's ratio E / (2 G) - 1 = {nu:.4}, outside (-1, 0.5]; check the moduli"
            ),
        ));
    }
    Ok(mat)
}

fn check_count(field: &str, n: usize, max: usize) -> Result<()> {
    if n > max {
        return Err(Error::invalid(
            field,
            format!("{n} entries; at most {max} are allowed"),
        ));
    }
    Ok(())
}

/// The element's section and matrices must be representable: positive finite `A`, `I`, a
/// finite `phi`, finite matrix entries (a length or diameter of 1e308 or 1e-308 is not).
fn check_element(field: &str, e: &ShaftElement) -> Result<()> {
    let (a, i, phi) = (e.area(), e.second_moment(), e.shear_parameter());
    let finite = |m: &[f64]| m.iter().all(|v| v.is_finite());
    let ok = a.is_finite()
        && a > 0.0
        && i.is_finite()
        && i > 0.0
        && phi.is_finite()
        && finite(e.mass().as_slice())
        && finite(e.stiffness().as_slice())
        && finite(e.gyroscopic().as_slice())
        && finite(e.axial_mass().as_slice())
        && finite(e.axial_stiffness().as_slice());
    if !ok {
        return Err(Error::invalid(
            field,
            format!(
                "the element (length {:e} m, A = {a:e} m^2, I = {i:e} m^4, phi = {phi:e}) is out of \
                 floating-point range: its matrices would not be finite",
                e.length
            ),
        ));
    }
    Ok(())
}

fn check_node(field: &str, node: usize, nodes: usize) -> Result<()> {
    if node >= nodes {
        return Err(Error::invalid(
            field,
            format!(
                "node {node} does not exist: the shaft has nodes 0 to {}",
                nodes - 1
            ),
        ));
    }
    Ok(())
}

/// What a validated config holds, before the matrices.
struct Parts {
    elements: Vec<ShaftElement>,
    disks: Vec<Disk>,
    point_masses: Vec<PointMass>,
}

impl FeRotorConfig {
    /// Validates every field (errors name `model.<field>`), sizes first, and returns the
    /// elements, disks and point masses.
    fn parts(&self) -> Result<Parts> {
        require_finite("model.speed_rpm", &[self.speed_rpm])?;
        if let Some(g) = &self.gravity {
            require_finite("model.gravity", g)?;
        }
        let material = material_of("model.material", &self.material)?;
        if self.shaft.is_empty() {
            return Err(Error::invalid(
                "model.shaft",
                "at least one segment is needed",
            ));
        }
        check_count("model.shaft", self.shaft.len(), MAX_ELEMENTS)?;
        let mut total = 0usize;
        for (i, s) in self.shaft.iter().enumerate() {
            if s.elements == 0 {
                return Err(Error::invalid(
                    format!("model.shaft[{i}].elements"),
                    "must be at least 1",
                ));
            }
            total = total.saturating_add(s.elements);
            if total > MAX_ELEMENTS {
                return Err(Error::invalid(
                    format!("model.shaft[{i}].elements"),
                    format!("the shaft would have {total} or more elements; at most {MAX_ELEMENTS} are allowed"),
                ));
            }
        }
        for (field, n) in [
            ("model.disks", self.disks.len()),
            ("model.point_masses", self.point_masses.len()),
            ("model.bearings", self.bearings.len()),
            ("model.probes", self.probes.len()),
        ] {
            check_count(field, n, MAX_ITEMS)?;
        }
        let mut elements = Vec::with_capacity(total);
        for (i, s) in self.shaft.iter().enumerate() {
            let f = format!("model.shaft[{i}]");
            require_positive(&format!("{f}.length"), s.length)?;
            require_positive(&format!("{f}.outer_diameter"), s.outer_diameter)?;
            require_non_negative(&format!("{f}.inner_diameter"), s.inner_diameter)?;
            if s.inner_diameter >= s.outer_diameter {
                return Err(Error::invalid(
                    format!("{f}.inner_diameter"),
                    format!(
                        "must be less than outer_diameter ({} m), got {}",
                        s.outer_diameter, s.inner_diameter
                    ),
                ));
            }
            let mat = match &s.material {
                Some(m) => material_of(&format!("{f}.material"), m)?,
                None => material,
            };
            let length = s.length / s.elements as f64;
            let el = ShaftElement {
                length,
                outer_diameter: s.outer_diameter,
                inner_diameter: s.inner_diameter,
                material: mat,
            };
            check_element(&f, &el)?;
            elements.extend(std::iter::repeat_n(el, s.elements));
        }
        let nodes = elements.len() + 1;
        let mut disks = Vec::with_capacity(self.disks.len());
        for (i, d) in self.disks.iter().enumerate() {
            disks.push(self.disk(i, d, nodes, &material)?);
        }
        let mut point_masses = Vec::with_capacity(self.point_masses.len());
        for (i, p) in self.point_masses.iter().enumerate() {
            let f = format!("model.point_masses[{i}]");
            check_node(&format!("{f}.node"), p.node, nodes)?;
            require_positive(&format!("{f}.mass"), p.mass)?;
            point_masses.push(PointMass {
                node: p.node,
                mass: p.mass,
            });
        }
        if self.bearings.is_empty() {
            return Err(Error::invalid(
                "model.bearings",
                "at least one bearing is needed",
            ));
        }
        // Output point names: disks, bearings, probes, all distinct.
        let mut names: Vec<(String, String)> = disks
            .iter()
            .enumerate()
            .map(|(i, d)| (d.name.clone(), format!("model.disks[{i}]")))
            .collect();
        for (i, b) in self.bearings.iter().enumerate() {
            let f = format!("model.bearings[{i}]");
            check_node(&format!("{f}.node"), b.node, nodes)?;
            check_name(&format!("{f}.name"), &b.name, &names)?;
            names.push((b.name.clone(), f.clone()));
            b.law.validate(&format!("{f}.law"))?;
        }
        let shaft_length: f64 = elements.iter().map(|e| e.length).sum();
        for (i, p) in self.probes.iter().enumerate() {
            let f = format!("model.probes[{i}]");
            check_name(&format!("{f}.name"), &p.name, &names)?;
            names.push((p.name.clone(), f.clone()));
            match (p.node, p.z) {
                (Some(n), None) => check_node(&format!("{f}.node"), n, nodes)?,
                (None, Some(z)) => {
                    if !(z.is_finite() && (0.0..=shaft_length).contains(&z)) {
                        return Err(Error::invalid(
                            format!("{f}.z"),
                            format!("must lie on the shaft, 0 to {shaft_length} m, got {z}"),
                        ));
                    }
                }
                _ => return Err(Error::invalid(&f, "give exactly one of node and z")),
            }
        }
        Ok(Parts {
            elements,
            disks,
            point_masses,
        })
    }

    fn disk(&self, i: usize, d: &DiskConfig, nodes: usize, material: &Material) -> Result<Disk> {
        let f = format!("model.disks[{i}]");
        check_node(&format!("{f}.node"), d.node, nodes)?;
        let name = match &d.name {
            Some(n) => n.clone(),
            None => format!("disk_{i}"),
        };
        if name.trim().is_empty() {
            return Err(Error::invalid(format!("{f}.name"), "must not be empty"));
        }
        if let Some(j) = self.disks[..i]
            .iter()
            .enumerate()
            .position(|(j, o)| o.name.clone().unwrap_or_else(|| format!("disk_{j}")) == name)
        {
            return Err(Error::invalid(
                format!("{f}.name"),
                format!("\"{name}\" is already the name of model.disks[{j}]"),
            ));
        }
        let given = [d.mass, d.diametral_inertia, d.polar_inertia];
        let geometry = d.width.is_some()
            || d.outer_diameter.is_some()
            || d.inner_diameter.is_some()
            || d.density.is_some();
        let (mass, id, ip) = if given.iter().all(Option::is_some) {
            if geometry {
                return Err(Error::invalid(
                    &f,
                    "give mass, diametral_inertia and polar_inertia, or the geometry (width, outer_diameter, inner_diameter, density), not both",
                ));
            }
            require_positive(&format!("{f}.mass"), d.mass.unwrap_or_default())?;
            require_non_negative(
                &format!("{f}.diametral_inertia"),
                d.diametral_inertia.unwrap_or_default(),
            )?;
            require_non_negative(
                &format!("{f}.polar_inertia"),
                d.polar_inertia.unwrap_or_default(),
            )?;
            (
                d.mass.unwrap_or_default(),
                d.diametral_inertia.unwrap_or_default(),
                d.polar_inertia.unwrap_or_default(),
            )
        } else if given.iter().any(Option::is_some) {
            return Err(Error::invalid(
                &f,
                "give all three of mass, diametral_inertia and polar_inertia (or the geometry instead)",
            ));
        } else {
            let (Some(w), Some(od)) = (d.width, d.outer_diameter) else {
                return Err(Error::invalid(
                    &f,
                    "give mass, diametral_inertia and polar_inertia, or width and outer_diameter",
                ));
            };
            require_positive(&format!("{f}.width"), w)?;
            require_positive(&format!("{f}.outer_diameter"), od)?;
            let id_ = d.inner_diameter.unwrap_or(0.0);
            require_non_negative(&format!("{f}.inner_diameter"), id_)?;
            if id_ >= od {
                return Err(Error::invalid(
                    format!("{f}.inner_diameter"),
                    format!("must be less than outer_diameter ({od} m), got {id_}"),
                ));
            }
            let rho = d.density.unwrap_or(material.density);
            require_positive(&format!("{f}.density"), rho)?;
            let (m, id, ip) = disk::cylinder_inertia(w, od, id_, rho);
            if !(m.is_finite() && m > 0.0 && id.is_finite() && ip.is_finite()) {
                return Err(Error::invalid(
                    &f,
                    format!(
                        "the geometry gives m = {m:e} kg, Id = {id:e} kg m^2, Ip = {ip:e} kg m^2: \
                         out of floating-point range"
                    ),
                ));
            }
            (m, id, ip)
        };
        let (unbalance, angle) = match &d.unbalance {
            None => (0.0, 0.0),
            Some(u) => {
                let uf = format!("{f}.unbalance");
                let m = match (u.magnitude, u.magnitude_g_mm) {
                    (Some(m), None) => {
                        require_non_negative(&format!("{uf}.magnitude"), m)?;
                        m
                    }
                    (None, Some(g)) => {
                        require_non_negative(&format!("{uf}.magnitude_g_mm"), g)?;
                        g * 1e-6
                    }
                    _ => {
                        return Err(Error::invalid(
                            &uf,
                            "give exactly one of magnitude (kg m) and magnitude_g_mm (g mm)",
                        ))
                    }
                };
                require_finite(&format!("{uf}.angle_deg"), &[u.angle_deg])?;
                (m, u.angle_deg.to_radians())
            }
        };
        Ok(Disk {
            name,
            node: d.node,
            mass,
            diametral_inertia: id,
            polar_inertia: ip,
            unbalance,
            unbalance_angle: angle,
        })
    }
}

fn check_name(field: &str, name: &str, taken: &[(String, String)]) -> Result<()> {
    if name.trim().is_empty() {
        return Err(Error::invalid(field, "must not be empty"));
    }
    if let Some((_, by)) = taken.iter().find(|(n, _)| n == name) {
        return Err(Error::invalid(
            field,
            format!("\"{name}\" is already the name of {by}"),
        ));
    }
    Ok(())
}

whirl_core::register_plugin!(Model, "fe_rotor", FeRotorConfig);

#[typetag::serde(name = "fe_rotor")]
impl ModelConfig for FeRotorConfig {
    fn build(&self, excitations: &[Box<dyn Excitation>]) -> Result<Box<dyn Model>> {
        Ok(Box::new(FeRotor::new(self, excitations)?))
    }

    /// The rigid rotor's six-DOF base motion over the FE mass ([`base_motion`]).
    fn takes_base_motion(&self) -> bool {
        true
    }

    fn describe(&self) -> String {
        let elements: usize = self.shaft.iter().map(|s| s.elements).sum();
        format!(
            "FE rotor, {elements} Timoshenko elements, {} disks, {} bearings, {} rpm{}",
            self.disks.len(),
            self.bearings.len(),
            self.speed_rpm,
            if self.axial { ", axial DOFs" } else { "" }
        )
    }
}

/// A bearing's name and node; its station and law are in [`FeRotor::connections`].
#[derive(Debug, Clone)]
pub(crate) struct BearingInfo {
    pub name: String,
    pub node: usize,
}

/// A built FE rotor at one spin speed (see the module doc).
#[derive(Debug, Clone)]
pub struct FeRotor {
    pub(crate) layout: Layout,
    pub(crate) dof_names: Vec<String>,
    pub(crate) elements: Vec<ShaftElement>,
    /// Node positions (m), node 0 at 0.
    pub(crate) node_z: Vec<f64>,
    pub(crate) disks: Vec<Disk>,
    pub(crate) point_masses: Vec<PointMass>,
    pub(crate) bearings: Vec<BearingInfo>,
    pub(crate) connections: Connections<Station>,
    /// Output points: disks, bearings, probes (config order within each).
    pub(crate) points: Vec<OutputPoint>,
    /// M, K_shaft, G per unit speed: constant, shared between copies at other speeds.
    pub(crate) matrices: Arc<Matrices>,
    /// K_shaft + scale * K_bearings(speed), and C_bearings(speed).
    k: Mat<f64>,
    c: Mat<f64>,
    pub(crate) speed: f64,
    bearing_scale: f64,
    /// M g on the translations, when gravity is on.
    gravity_load: Option<Vec<f64>>,
    nonlinear: bool,
    nonlinear_dofs: Vec<usize>,
    /// The base motion: the excitations and the integrals of its loads and matrices over the
    /// rotor's mass ([`base_motion`]).
    pub(crate) base: base_motion::BaseMotionTerms,
    /// The config's `base_origin`: node 0's undeflected position in base axes (m).
    base_origin: [f64; 3],
}

impl FeRotor {
    /// Validates `config` and builds the model (base excitations are refused by
    /// `build_model` before this is called; force excitations are applied around it).
    pub fn new(config: &FeRotorConfig, excitations: &[Box<dyn Excitation>]) -> Result<Self> {
        let Parts {
            elements,
            disks,
            point_masses,
        } = config.parts()?;
        let layout = Layout {
            nodes: elements.len() + 1,
            axial: config.axial,
        };
        let ndof = layout.ndof();
        let node_z = assembly::node_positions(&elements);
        let mut connections = Connections::new();
        let mut bearings = Vec::with_capacity(config.bearings.len());
        for (i, b) in config.bearings.iter().enumerate() {
            let n = b.node;
            let z = layout.z(n).map(|z| [(z, 1.0)]);
            let station = Station::new(
                &format!("model.bearings[{i}]"),
                ndof,
                &[(layout.x(n), 1.0)],
                &[(layout.y(n), 1.0)],
                z.as_ref().map(|z| &z[..]),
            )?;
            connections.push(Connection::new(b.name.clone(), station, b.law.clone()));
            bearings.push(BearingInfo {
                name: b.name.clone(),
                node: n,
            });
        }
        let matrices = assembly::assemble(&layout, &elements, &disks, &point_masses);
        for (name, m) in [
            ("mass", &matrices.mass),
            ("stiffness", &matrices.stiffness),
            ("gyroscopic", &matrices.gyroscopic),
        ] {
            if !(0..ndof).all(|j| (0..ndof).all(|i| m[(i, j)].is_finite())) {
                return Err(Error::invalid(
                    "model",
                    format!("the assembled {name} matrix is not finite (values out of floating-point range)"),
                ));
            }
        }
        let mut points = Vec::new();
        let node_rows = |n: usize| {
            let (mut xr, mut yr) = (vec![0.0; ndof], vec![0.0; ndof]);
            xr[layout.x(n)] = 1.0;
            yr[layout.y(n)] = 1.0;
            (xr, yr)
        };
        for d in &disks {
            let (x_row, y_row) = node_rows(d.node);
            points.push(OutputPoint {
                name: d.name.clone(),
                x_row,
                y_row,
            });
        }
        for b in &bearings {
            let (x_row, y_row) = node_rows(b.node);
            points.push(OutputPoint {
                name: b.name.clone(),
                x_row,
                y_row,
            });
        }
        for p in &config.probes {
            let (x_row, y_row) = match (p.node, p.z) {
                (Some(n), _) => node_rows(n),
                (None, Some(z)) => {
                    let (e, xi) = assembly::locate(&node_z, z)
                        .expect("validated: the probe lies on the shaft");
                    probe_rows(&layout, &elements[e], e, xi)
                }
                (None, None) => unreachable!("validated: node or z"),
            };
            points.push(OutputPoint {
                name: p.name.clone(),
                x_row,
                y_row,
            });
        }
        let gravity_load = config
            .gravity
            .filter(|g| g.iter().any(|v| *v != 0.0))
            .map(|g| {
                let mut r = vec![0.0; ndof];
                for n in 0..layout.nodes {
                    r[layout.x(n)] = g[0];
                    r[layout.y(n)] = g[1];
                    if let Some(z) = layout.z(n) {
                        r[z] = g[2];
                    }
                }
                let m = &matrices.mass;
                (0..ndof)
                    .map(|i| (0..ndof).map(|j| m[(i, j)] * r[j]).sum())
                    .collect()
            });
        let nonlinear = connections.is_nonlinear();
        let mut nonlinear_dofs: Vec<usize> = connections
            .iter()
            .filter(|c| c.law().is_nonlinear())
            .flat_map(|c| (0..3).flat_map(|r| c.station.row(r).iter().map(|e| e.0)))
            .collect();
        nonlinear_dofs.sort_unstable();
        nonlinear_dofs.dedup();
        let mut base = base_motion::BaseMotionTerms::new(
            &base_motion::mass_data(
                &layout,
                &elements,
                &node_z,
                &disks,
                &point_masses,
                config.base_origin,
            ),
            excitations,
        )?;
        base.set_frame(config.base_kinematics, config.gravity.unwrap_or([0.0; 3]));
        let mut rotor = FeRotor {
            layout,
            dof_names: layout.dof_names(),
            elements,
            node_z,
            disks,
            point_masses,
            bearings,
            connections,
            points,
            matrices: Arc::new(matrices),
            k: Mat::zeros(ndof, ndof),
            c: Mat::zeros(ndof, ndof),
            speed: units::rpm_to_rad_s(config.speed_rpm),
            bearing_scale: 1.0,
            gravity_load,
            nonlinear,
            nonlinear_dofs,
            base,
            base_origin: config.base_origin,
        };
        rotor.assemble_bearings();
        rotor.connections.check_restrained(
            Some(rotor.matrices.stiffness.as_ref()),
            rotor.speed,
            &vec![0.0; ndof],
            &rotor.dof_names,
            &RestraintWording {
                field: "model.bearings",
                elements: "bearings",
                model: "rotor",
            },
        )?;
        Ok(rotor)
    }

    /// `K = K_shaft + scale K_bearings(speed)`, `C = C_bearings(speed)`.
    fn assemble_bearings(&mut self) {
        let n = self.layout.ndof();
        let mut kb = Mat::<f64>::zeros(n, n);
        self.c.fill(0.0);
        self.connections
            .add_linear(self.speed, &mut kb.as_mut(), &mut self.c.as_mut());
        let ks = &self.matrices.stiffness;
        let s = self.bearing_scale;
        for j in 0..n {
            for i in 0..n {
                self.k[(i, j)] = ks[(i, j)] + s * kb[(i, j)];
            }
        }
    }

    /// The DOF layout (node stride, axial).
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The shaft elements, left to right.
    pub fn elements(&self) -> &[ShaftElement] {
        &self.elements
    }

    /// Node positions along the shaft (m), node 0 at 0.
    pub fn node_positions(&self) -> &[f64] {
        &self.node_z
    }

    /// The disks as built (inertias from the geometry resolved, unbalances in kg m and rad).
    pub fn disks(&self) -> &[Disk] {
        &self.disks
    }

    /// The assembled mass matrix (shaft, disks, point masses).
    pub fn mass_matrix(&self) -> &Mat<f64> {
        &self.matrices.mass
    }

    /// The shaft's stiffness matrix (bearings not included).
    pub fn shaft_stiffness(&self) -> &Mat<f64> {
        &self.matrices.stiffness
    }

    /// The gyroscopic matrix per unit spin speed (shaft and disks).
    pub fn gyroscopic_per_speed(&self) -> &Mat<f64> {
        &self.matrices.gyroscopic
    }

    /// The bearings as the model uses them, in config order: name, node and law.
    pub fn bearings(&self) -> impl Iterator<Item = (&str, usize, &dyn BearingLaw)> {
        self.bearings
            .iter()
            .zip(&self.connections)
            .map(|(b, c)| (b.name.as_str(), b.node, c.law()))
    }

    /// The rotor's total mass (kg): shaft, disks and point masses.
    pub fn total_mass(&self) -> f64 {
        self.elements.iter().map(|e| e.mass_kg()).sum::<f64>()
            + self.disks.iter().map(|d| d.mass).sum::<f64>()
            + self.point_masses.iter().map(|p| p.mass).sum::<f64>()
    }

    fn has_unbalance(&self) -> bool {
        self.disks.iter().any(|d| d.unbalance != 0.0)
    }

    fn disk_parameter(name: &str) -> Option<(usize, &str)> {
        let rest = name.strip_prefix("disks[")?;
        let (i, p) = rest.split_once("].")?;
        Some((i.parse().ok()?, p))
    }
}

/// The rows of a probe in element `e` at local coordinate `xi`: `x = N . (x1, theta_y1, x2,
/// theta_y2)`, `y = N . (y1, -theta_x1, y2, -theta_x2)` (the plane DOFs of [`element`]).
fn probe_rows(layout: &Layout, el: &ShaftElement, e: usize, xi: f64) -> (Vec<f64>, Vec<f64>) {
    let n = layout.ndof();
    let (mut xr, mut yr) = (vec![0.0; n], vec![0.0; n]);
    let sf = el.shape_functions(xi);
    let dofs = layout.element_dofs(e);
    for (k, ((ix, sx), (iy, sy))) in element::X_PLANE
        .iter()
        .zip(element::Y_PLANE.iter())
        .enumerate()
    {
        xr[dofs[*ix]] += sx * sf[k];
        yr[dofs[*iy]] += sy * sf[k];
    }
    (xr, yr)
}

fn write(m: &Mat<f64>, mut out: MatMut<'_, f64>) {
    out.copy_from(m);
}

impl Model for FeRotor {
    fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    fn ndof(&self) -> usize {
        self.layout.ndof()
    }

    /// Shaft (consistent, rotary inertia included), disks and point masses.
    fn mass(&self, _t: f64, out: MatMut<'_, f64>) {
        write(&self.matrices.mass, out);
    }

    /// The bearings' damping at the current speed, and the base rotation's Coriolis `D_b(t)`.
    fn damping(&self, t: f64, mut out: MatMut<'_, f64>) {
        write(&self.c, out.as_mut());
        self.base.add_damping(t, self.speed, &mut out);
    }

    /// `Omega G1`: shaft and disks.
    fn gyroscopic(&self, _t: f64, mut out: MatMut<'_, f64>) {
        let g = &self.matrices.gyroscopic;
        let s = self.speed;
        let n = self.layout.ndof();
        for j in 0..n {
            for i in 0..n {
                out[(i, j)] = s * g[(i, j)];
            }
        }
    }

    /// `K_shaft + K_bearings` (the bearings' linear parts at the current speed), and the base
    /// rotation's `K_b(t)`.
    fn stiffness(&self, t: f64, mut out: MatMut<'_, f64>) {
        write(&self.k, out.as_mut());
        self.base.add_stiffness(t, self.speed, &mut out);
    }

    /// The unbalance of every disk at the current speed, gravity `M g` and the base loads.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        match &self.gravity_load {
            Some(g) => out.copy_from_slice(g),
            None => out.fill(0.0),
        }
        self.base.add_forcing(t, self.speed, out);
        let om = self.speed;
        if om == 0.0 {
            return;
        }
        for d in &self.disks {
            if d.unbalance == 0.0 {
                continue;
            }
            let f = d.unbalance * om * om;
            let (s, c) = whirl_core::math::sin_cos(om * t + d.unbalance_angle);
            out[self.layout.x(d.node)] += f * c;
            out[self.layout.y(d.node)] += f * s;
        }
    }

    /// Gravity `M g` (the consistent load of the shaft's distributed weight, the disks' and
    /// point masses' weights): the time-invariant part of `F`.
    fn static_load_into(&self, out: &mut [f64]) {
        match &self.gravity_load {
            Some(g) => out.copy_from_slice(g),
            None => out.fill(0.0),
        }
    }

    fn is_linear(&self) -> bool {
        !self.nonlinear
    }

    /// The DOFs of the nonlinear bearings' stations (x, y, and z when axial).
    fn nonlinear_dofs(&self) -> Vec<usize> {
        self.nonlinear_dofs.clone()
    }

    /// `f_nl = sum_i B_i^T f_nl,i(B_i q, B_i q')` over the bearings.
    fn nonlinear_force(&self, _t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        self.connections.add_nonlinear_force(q, qd, out);
    }

    fn nonlinear_jacobian(
        &self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        mut d_q: MatMut<'_, f64>,
        mut d_qd: MatMut<'_, f64>,
    ) {
        d_q.fill(0.0);
        d_qd.fill(0.0);
        self.connections
            .add_nonlinear_jacobian(q, qd, &mut d_q, &mut d_qd);
    }

    fn is_time_invariant(&self) -> bool {
        !self.base.is_time_varying()
    }

    fn time_invariant_part(&self) -> Box<dyn Model> {
        let mut r = self.clone();
        r.base.drop_time_varying();
        Box::new(r)
    }

    fn time_varying_note(&self) -> Option<String> {
        self.base.time_varying_note()
    }

    /// `unbalance` (1x the spin), `gravity` (0x) and each base excitation's (0x, 1x, 2x).
    fn harmonic_loads_into(&self, loads: &mut Vec<HarmonicLoad>) -> Result<()> {
        let n = self.layout.ndof();
        let mut out = LoadList::new(loads, n);
        let om = self.speed;
        if om != 0.0 && self.has_unbalance() {
            let l = out.push("unbalance", 1, om.abs());
            self.unbalance_load_into(om, &mut l.fc, &mut l.fs);
        }
        if let Some(g) = &self.gravity_load {
            let l = out.push("gravity", 0, 0.0);
            l.fc.copy_from_slice(g);
        }
        self.base.push_loads(om, &mut out)?;
        out.finish();
        Ok(())
    }

    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        loads: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        let mut out = LoadList::new(loads, self.layout.ndof());
        self.base
            .push_excitation_loads(excitation, self.speed, source, &mut out)?;
        out.finish();
        Ok(())
    }

    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        self.base.set_excitation_frequency(index, omega)
    }

    fn excitations(&self) -> &[Box<dyn Excitation>] {
        self.base.excitations()
    }

    /// Disks, then bearings, then probes.
    fn output_points(&self) -> Vec<OutputPoint> {
        self.points.clone()
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn rotor(&self) -> Option<&dyn Rotor> {
        Some(self)
    }

    /// `speed` (rad/s), `bearing_stiffness_scale` (-), per disk
    /// `disks[i].unbalance_magnitude` (kg m) and `disks[i].unbalance_angle` (rad), and each base
    /// excitation's parameters as `excitations[i].<name>`.
    fn parameters(&self) -> Vec<Parameter> {
        let mut p = vec![
            Parameter {
                name: "speed".into(),
                unit: "rad/s",
                value: self.speed,
                meaning: "spin speed Omega".into(),
            },
            Parameter {
                name: "bearing_stiffness_scale".into(),
                unit: "-",
                value: self.bearing_scale,
                meaning:
                    "factor on every bearing's linear stiffness k (not on nonlinear remainders)"
                        .into(),
            },
        ];
        for (i, d) in self.disks.iter().enumerate() {
            p.push(Parameter {
                name: format!("disks[{i}].unbalance_magnitude"),
                unit: "kg m",
                value: d.unbalance,
                meaning: format!("unbalance m e of disk {}", d.name),
            });
            p.push(Parameter {
                name: format!("disks[{i}].unbalance_angle"),
                unit: "rad",
                value: d.unbalance_angle,
                meaning: format!("unbalance angle of disk {} from the reference", d.name),
            });
        }
        p.extend(self.base.parameters());
        p
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let field = "parameter";
        if let Some(moved) = self.base.set_parameter(name, value) {
            return moved;
        }
        match name {
            "speed" => {
                require_finite(field, &[value])?;
                self.speed = value;
                self.assemble_bearings();
                return Ok(());
            }
            "bearing_stiffness_scale" => {
                require_non_negative(field, value)?;
                self.bearing_scale = value;
                self.assemble_bearings();
                return Ok(());
            }
            _ => {}
        }
        if let Some((i, p)) = Self::disk_parameter(name) {
            if let Some(d) = self.disks.get_mut(i) {
                match p {
                    "unbalance_magnitude" => {
                        require_non_negative(field, value)?;
                        d.unbalance = value;
                        return Ok(());
                    }
                    "unbalance_angle" => {
                        require_finite(field, &[value])?;
                        d.unbalance_angle = value;
                        return Ok(());
                    }
                    _ => {}
                }
            }
        }
        Err(whirl_core::model::unknown_parameter(
            field,
            name,
            &self.parameters(),
        ))
    }
}

impl Rotor for FeRotor {
    fn spin_speed(&self) -> f64 {
        self.speed
    }

    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        let mut r = self.clone();
        r.speed = speed;
        r.assemble_bearings();
        Box::new(r)
    }

    /// `(x_i, y_i, +1)` and `(theta_y_i, theta_x_i, -1)` for every node.
    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        let l = &self.layout;
        (0..l.nodes)
            .flat_map(|n| {
                [
                    WhirlPair {
                        u: l.x(n),
                        v: l.y(n),
                        v_sign: 1.0,
                    },
                    WhirlPair {
                        u: l.theta_y(n),
                        v: l.theta_x(n),
                        v_sign: -1.0,
                    },
                ]
            })
            .collect()
    }

    /// The sum of every disk's unbalance (module [`disk`]).
    fn unbalance_load_into(&self, speed: f64, fc: &mut [f64], fs: &mut [f64]) -> bool {
        fc.fill(0.0);
        fs.fill(0.0);
        for d in &self.disks {
            d.add_unbalance(speed, self.layout.x(d.node), self.layout.y(d.node), fc, fs);
        }
        self.has_unbalance()
    }

    /// Every node: its axial position and its x, y, theta_x, theta_y DOFs.
    fn shaft_line(&self) -> Vec<ShaftStation> {
        let l = &self.layout;
        (0..l.nodes)
            .map(|n| ShaftStation {
                z: self.node_z[n],
                x: l.x(n),
                y: l.y(n),
                tilt: Some((l.theta_x(n), l.theta_y(n))),
            })
            .collect()
    }

    /// Each bearing's lateral `k` (times `bearing_stiffness_scale`, as in K) and `c` at the
    /// current speed.
    fn bearing_coefficients(&self) -> Vec<LateralBearingCoefficients> {
        self.connections
            .iter()
            .map(|c| {
                let l = c.law().coefficients(self.speed);
                LateralBearingCoefficients::lateral(c.name.clone(), &l.k, &l.c, self.bearing_scale)
            })
            .collect()
    }

    /// Each bearing at its node's undeflected position `base_origin + z_node e_z` in base axes
    /// (the shaft along +z from node 0; docs/fe-rotor.md, Base motion).
    fn bearing_positions(&self) -> Vec<(String, [f64; 3])> {
        let o = self.base_origin;
        self.bearings
            .iter()
            .map(|b| (b.name.clone(), [o[0], o[1], o[2] + self.node_z[b.node]]))
            .collect()
    }

    /// Each bearing's deflection, force on the rotor and tangent stiffness at `q`, its linear
    /// stiffness times `bearing_stiffness_scale` as in K.
    fn bearing_reactions(&self, q: &[f64]) -> Vec<whirl_core::BearingReaction> {
        self.connections
            .reactions(self.speed, q, self.bearing_scale)
    }

    /// Every bearing replaced by `k` in x and y (no damping, no axial stiffness unless the
    /// model is axial, where the bearing keeps its axial stiffness so z stays restrained).
    fn with_isotropic_bearings(&self, k: f64) -> Option<Box<dyn Model>> {
        let mut r = self.clone();
        let mut set = Connections::new();
        for c in &self.connections {
            let kz = if self.layout.axial {
                c.law().coefficients(self.speed).k[2][2]
            } else {
                0.0
            };
            let law = crate::bearing::Linear {
                k: crate::bearing::Coefficients::Diagonal([k, k, kz]),
                c: crate::bearing::Coefficients::default(),
            };
            set.push(Connection::new(
                c.name.clone(),
                c.station.clone(),
                Box::new(law),
            ));
        }
        r.connections = set;
        r.nonlinear = false;
        r.nonlinear_dofs.clear();
        r.bearing_scale = 1.0;
        r.assemble_bearings();
        Some(Box::new(r))
    }
}

#[cfg(test)]
mod tests;
