//! Unit tests of the FE rotor's assembly, config validation and capabilities.

use super::*;
use faer::Mat;

/// A 4-element rotor with a hollow segment, a disk with unbalance, a cross-coupled linear
/// bearing and a cubic one, and probes at a node and between nodes.
const ROTOR: &str = r#"
speed_rpm = 3000.0
material = { density = 7810.0, youngs_modulus = 2.11e11, shear_modulus = 8.12e10 }
[[shaft]]
length = 0.4
outer_diameter = 0.05
elements = 2
[[shaft]]
length = 0.3
outer_diameter = 0.06
inner_diameter = 0.02
elements = 2
[[disks]]
name = "wheel"
node = 2
mass = 10.0
diametral_inertia = 0.05
polar_inertia = 0.09
unbalance = { magnitude_g_mm = 200.0, angle_deg = 30.0 }
[[point_masses]]
node = 4
mass = 1.5
[[bearings]]
name = "left"
node = 0
law = { type = "linear", k = [[1.0e7, 2.0e6, 0.0], [-1.0e6, 8.0e6, 0.0], [0.0, 0.0, 0.0]], c = [300.0, 200.0, 0.0] }
[[bearings]]
name = "right"
node = 4
law = { type = "cubic", k1 = [5.0e6, 5.0e6, 0.0], k3 = [1.0e15, 1.0e15, 0.0] }
[[probes]]
name = "mid"
node = 1
[[probes]]
name = "between"
z = 0.475
"#;

fn config(src: &str) -> FeRotorConfig {
    toml::from_str(src).unwrap()
}

fn rotor() -> FeRotor {
    FeRotor::new(&config(ROTOR), &[]).unwrap()
}

fn err(src: &str) -> String {
    match FeRotor::new(&config(src), &[]) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

fn mat(f: impl Fn(MatMut<'_, f64>), n: usize) -> Mat<f64> {
    let mut m = Mat::zeros(n, n);
    f(m.as_mut());
    m
}

/// Layout, names, output points and the shaft line.
#[test]
fn layout_names_and_points() {
    let r = rotor();
    assert_eq!(r.ndof(), 20);
    assert_eq!(
        &r.dof_names()[4..8],
        &["x_1", "y_1", "theta_x_1", "theta_y_1"]
    );
    let names: Vec<String> = r.output_points().into_iter().map(|p| p.name).collect();
    assert_eq!(names, ["wheel", "left", "right", "mid", "between"]);
    let line = r.shaft_line();
    assert_eq!(line.len(), 5);
    assert!((line[3].z - 0.55).abs() < 1e-15 && line[3].x == 12 && line[3].tilt == Some((14, 15)));
    assert_eq!(r.nonlinear_dofs(), vec![16, 17]);
    assert!(!r.is_linear());
    let pairs = r.whirl_pairs();
    assert_eq!(pairs.len(), 10);
    assert_eq!((pairs[3].u, pairs[3].v, pairs[3].v_sign), (7, 6, -1.0));
    // The axial layout: z after the four lateral DOFs of each node.
    let axial = ROTOR
        .replace("speed_rpm = 3000.0", "speed_rpm = 3000.0\naxial = true")
        .replace(
            "k = [[1.0e7, 2.0e6, 0.0], [-1.0e6, 8.0e6, 0.0], [0.0, 0.0, 0.0]]",
            "k = [[1.0e7, 2.0e6, 0.0], [-1.0e6, 8.0e6, 0.0], [0.0, 0.0, 3.0e7]]",
        );
    let a = FeRotor::new(&config(&axial), &[]).unwrap();
    assert_eq!(a.ndof(), 25);
    assert_eq!(
        &a.dof_names()[5..10],
        &["x_1", "y_1", "theta_x_1", "theta_y_1", "z_1"]
    );
    assert_eq!(a.nonlinear_dofs(), vec![20, 21, 24]);
}

/// A probe between nodes reads the shaft's deflection through the element's shape functions:
/// on a rigid-body motion of the shaft (translation plus tilt) it gives that motion's value
/// at its position, exactly.
#[test]
fn probe_between_nodes_interpolates_a_rigid_motion() {
    let r = rotor();
    let p = r
        .output_points()
        .into_iter()
        .find(|p| p.name == "between")
        .unwrap();
    // x(z) = a + b z (theta_y = b), y(z) = c + d z (theta_x = -d).
    let (a, b, c, d) = (1e-4, -3e-4, 2e-5, 5e-4);
    let mut q = vec![0.0; r.ndof()];
    for (n, z) in r.node_positions().iter().enumerate() {
        q[r.layout.x(n)] = a + b * z;
        q[r.layout.theta_y(n)] = b;
        q[r.layout.y(n)] = c + d * z;
        q[r.layout.theta_x(n)] = -d;
    }
    let dot = |row: &[f64]| row.iter().zip(&q).map(|(u, v)| u * v).sum::<f64>();
    assert!((dot(&p.x_row) - (a + b * 0.475)).abs() < 1e-18);
    assert!((dot(&p.y_row) - (c + d * 0.475)).abs() < 1e-18);
}

/// M carries the whole mass: a rigid translation's kinetic-energy mass is the total mass
/// (shaft elements, disk, point mass); G is speed times a constant skew matrix.
#[test]
fn mass_and_gyroscopic_matrix() {
    let r = rotor();
    let n = r.ndof();
    let m = mat(|o| r.mass(0.0, o), n);
    let mut u = vec![0.0; n];
    for node in 0..r.layout.nodes {
        u[r.layout.y(node)] = 1.0;
    }
    let mut mu = 0.0;
    for i in 0..n {
        for j in 0..n {
            mu += u[i] * m[(i, j)] * u[j];
        }
    }
    let shaft = 7810.0 * std::f64::consts::PI / 4.0
        * (0.05f64.powi(2) * 0.4 + (0.06f64.powi(2) - 0.02f64.powi(2)) * 0.3);
    let want = shaft + 10.0 + 1.5;
    assert!((mu - want).abs() < 1e-12 * want, "{mu} {want}");
    assert!((r.total_mass() - want).abs() < 1e-12 * want);
    let g = mat(|o| r.gyroscopic(0.0, o), n);
    let g2 = mat(|o| r.at_spin_speed(2.0 * r.speed).gyroscopic(0.0, o), n);
    for i in 0..n {
        for j in 0..n {
            assert!((g[(i, j)] + g[(j, i)]).abs() <= 1e-15 * g[(i, j)].abs().max(1.0));
            assert!((g2[(i, j)] - 2.0 * g[(i, j)]).abs() <= 1e-15 * g2[(i, j)].abs());
        }
    }
    // The disk's polar inertia sits at its node's (theta_x, theta_y).
    let om = r.speed;
    let (tx, ty) = (r.layout.theta_x(2), r.layout.theta_y(2));
    let shaft_only = r.matrices.gyroscopic[(tx, ty)] - 0.09;
    assert!((g[(tx, ty)] / om - 0.09 - shaft_only).abs() < 1e-15);
}

/// K and C hold the bearings' linear parts at their nodes (the cross-coupled terms as given:
/// row = force, column = displacement); f_nl and its Jacobian are the cubic bearing's.
#[test]
fn bearings_at_nodes() {
    let r = rotor();
    let n = r.ndof();
    let k = mat(|o| r.stiffness(0.0, o), n);
    let c = mat(|o| r.damping(0.0, o), n);
    let ks = &r.matrices.stiffness;
    let (x0, y0) = (r.layout.x(0), r.layout.y(0));
    assert_eq!(k[(x0, y0)] - ks[(x0, y0)], 2.0e6);
    assert_eq!(k[(y0, x0)] - ks[(y0, x0)], -1.0e6);
    assert_eq!(k[(y0, y0)] - ks[(y0, y0)], 8.0e6);
    assert_eq!(c[(x0, x0)], 300.0);
    let x4 = r.layout.x(4);
    assert_eq!(k[(x4, x4)] - ks[(x4, x4)], 5.0e6);
    let mut q = vec![0.0; n];
    q[x4] = 2e-4;
    q[x4 + 1] = -1e-4;
    let mut f = vec![0.0; n];
    r.nonlinear_force(0.0, &q, &vec![0.0; n], &mut f);
    assert!((f[x4] - 1e15 * 8e-12).abs() < 1e-6);
    assert!((f[x4 + 1] + 1e15 * 1e-12).abs() < 1e-6);
    let (mut jq, mut jqd) = (Mat::zeros(n, n), Mat::zeros(n, n));
    r.nonlinear_jacobian(0.0, &q, &vec![0.0; n], jq.as_mut(), jqd.as_mut());
    assert!((jq[(x4, x4)] - 3e15 * 4e-8).abs() < 1e-3);
    // bearing_coefficients and the isotropic replacement.
    let bs = r.bearing_coefficients();
    assert_eq!(
        (bs[0].k_xx(), bs[0].k_yy(), bs[1].k_xx()),
        (1.0e7, 8.0e6, 5.0e6)
    );
    let iso = r.with_isotropic_bearings(3e6).unwrap();
    assert!(iso.is_linear());
    let ki = mat(|o| iso.stiffness(0.0, o), n);
    assert_eq!(ki[(x0, y0)] - ks[(x0, y0)], 0.0);
    assert_eq!(ki[(y0, y0)] - ks[(y0, y0)], 3e6);
    let ci = mat(|o| iso.damping(0.0, o), n);
    assert_eq!(ci[(x0, x0)], 0.0);
}

/// Unbalance: 200 g mm at 30 deg on the disk node, `m e w^2 (cos(w t + a), sin(w t + a))`;
/// the harmonic load and the time forcing agree.
#[test]
fn unbalance_load_and_forcing() {
    let r = rotor();
    let n = r.ndof();
    let loads = r.harmonic_loads().unwrap();
    assert_eq!(loads.len(), 1);
    let l = &loads[0];
    assert_eq!((l.source.as_str(), l.harmonic), ("unbalance", 1));
    let om = r.speed;
    let mut f = vec![0.0; n];
    for t in [0.0, 1.3e-3, 7.1e-3] {
        r.forcing(t, &mut f);
        let (s, c) = (om * t).sin_cos();
        for i in 0..n {
            let h = l.fc[i] * c + l.fs[i] * s;
            assert!((f[i] - h).abs() < 1e-12 * 200e-6 * om * om, "dof {i}");
        }
        let ph = om * t + 30f64.to_radians();
        let x = r.layout.x(2);
        assert!((f[x] - 200e-6 * om * om * ph.cos()).abs() < 1e-9);
        assert!((f[x + 1] - 200e-6 * om * om * ph.sin()).abs() < 1e-9);
    }
    // The parameters move it.
    let mut r2 = r.clone();
    r2.set_parameter("disks[0].unbalance_magnitude", 400e-6)
        .unwrap();
    let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
    assert!(r2.unbalance_load_into(om, &mut fc, &mut fs));
    assert!((fc[8] - 2.0 * l.fc[8]).abs() < 1e-12 * fc[8].abs());
    let e = r2
        .set_parameter("disks[1].unbalance_angle", 1.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown parameter \"disks[1].unbalance_angle\""),
        "{e}"
    );
    assert!(e.contains("disks[0].unbalance_angle"), "{e}");
}

/// Gravity is the static load M g: its total is the rotor's weight, and it is a 0x load.
#[test]
fn gravity_is_m_g() {
    let src = ROTOR.replace(
        "speed_rpm = 3000.0",
        "speed_rpm = 0.0\ngravity = [0.0, -9.81, 0.0]",
    );
    let r = FeRotor::new(&config(&src), &[]).unwrap();
    let loads = r.harmonic_loads().unwrap();
    assert_eq!(loads.len(), 1);
    assert_eq!(
        (loads[0].source.as_str(), loads[0].harmonic),
        ("gravity", 0)
    );
    let fy: f64 = (0..r.layout.nodes)
        .map(|n| loads[0].fc[r.layout.y(n)])
        .sum();
    let w = -9.81 * r.total_mass();
    assert!((fy - w).abs() < 1e-12 * w.abs(), "{fy} {w}");
    let mut f = vec![0.0; r.ndof()];
    r.forcing(0.3, &mut f);
    assert_eq!(f, loads[0].fc);
}

/// Refused input names the field.
#[test]
fn validation_names_the_field() {
    let cases: [(&str, &str, &str); 12] = [
        ("outer_diameter = 0.06", "outer_diameter = -0.06", "model.shaft[1].outer_diameter: must be a finite number > 0, got -0.06"),
        ("inner_diameter = 0.02", "inner_diameter = 0.07", "model.shaft[1].inner_diameter: must be less than outer_diameter (0.06 m), got 0.07"),
        ("elements = 2\n[[disks]]", "elements = 0\n[[disks]]", "model.shaft[1].elements: must be at least 1"),
        ("elements = 2\n[[shaft]]", "elements = 199\n[[shaft]]", "model.shaft[1].elements: the shaft would have 201 or more elements; at most 200 are allowed"),
        ("node = 2\nmass", "node = 5\nmass", "model.disks[0].node: node 5 does not exist: the shaft has nodes 0 to 4"),
        ("polar_inertia = 0.09\n", "", "model.disks[0]: give all three of mass, diametral_inertia and polar_inertia"),
        ("magnitude_g_mm = 200.0", "magnitude = 1e-4, magnitude_g_mm = 200.0", "model.disks[0].unbalance: give exactly one of magnitude (kg m) and magnitude_g_mm (g mm)"),
        ("name = \"right\"", "name = \"wheel\"", "model.bearings[1].name: \"wheel\" is already the name of model.disks[0]"),
        ("name = \"between\"\nz = 0.475", "name = \"between\"\nz = 0.8", "model.probes[1].z: must lie on the shaft, 0 to 0.7000000000000001 m, got 0.8"),
        ("name = \"mid\"\nnode = 1", "name = \"mid\"", "model.probes[0]: give exactly one of node and z"),
        ("shear_modulus = 8.12e10", "shear_modulus = 5.0e10", "model.material.shear_modulus: gives Poisson's ratio E / (2 G) - 1 = 1.1100, outside (-1, 0.5]"),
        ("c = [300.0, 200.0, 0.0]", "c = [-300.0, 200.0, 0.0]", "model.bearings[0].law.c: diagonal entry x = -300 is negative"),
    ];
    for (from, to, want) in cases {
        assert!(ROTOR.contains(from), "{from}");
        let e = err(&ROTOR.replacen(from, to, 1));
        assert!(e.starts_with(want), "{e}\nwant {want}");
    }
    // Values out of floating-point range.
    let e = err(&ROTOR.replacen("length = 0.4", "length = 1e308", 1));
    assert!(
        e.starts_with("model.shaft[0]: the element (length 5e307 m, A = 1.963495408493621e-3 m^2"),
        "{e}"
    );
    assert!(e.contains("out of floating-point range"), "{e}");
    let e = err(&ROTOR.replacen("outer_diameter = 0.05", "outer_diameter = 1e-308", 1));
    assert!(e.starts_with("model.shaft[0]: the element"), "{e}");
    let geo = ROTOR.replace(
        "mass = 10.0\ndiametral_inertia = 0.05\npolar_inertia = 0.09",
        "width = 1e308\nouter_diameter = 0.2",
    );
    let e = err(&geo);
    assert!(
        e.starts_with("model.disks[0]: the geometry gives m = inf kg"),
        "{e}"
    );
    // A rotor the bearings leave free: one bearing at node 0 only (tilt free).
    let one = ROTOR.replace(
        "[[bearings]]\nname = \"right\"\nnode = 4\nlaw = { type = \"cubic\", k1 = [5.0e6, 5.0e6, 0.0], k3 = [1.0e15, 1.0e15, 0.0] }\n",
        "",
    );
    let e = err(&one);
    assert!(
        e.starts_with("model.bearings: the bearings leave the rotor free: its"),
        "{e}"
    );
    // Axial DOFs with no axial bearing stiffness: the rigid axial motion is free (the
    // factorization meets it at the last node).
    let e = err(&ROTOR.replace("speed_rpm = 3000.0", "axial = true"));
    assert!(e.contains("its z_4 motion is not restrained"), "{e}");
}
