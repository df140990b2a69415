//! The FE rotor's element and global matrices against ROSS 2.3's
//! (`validation/data/ross/element_matrices.json`, written by `element_matrices.py` from ROSS's
//! `ShaftElement`, `DiskElement` and `rotor_example()`), after the DOF mapping: ROSS's node
//! DOFs `(x, y, z, alpha, beta, theta)` are whirl's `(x, y, -, theta_x, theta_y, -)` for the
//! lateral part (indices 0, 1, 3, 4 of each node's 6) and `z` (index 2) for the axial bar.
//!
//! Tolerance: every entry within 1e-12 of the largest entry of the ROSS matrix, and every
//! entry larger than 1e-9 of it within 1e-12 relative to itself.

use serde_json::Value;
use whirl_core::ModelConfig;
use whirl_models::fe_rotor::element::{Material, ShaftElement};

fn data() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../validation/data/ross/element_matrices.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).expect("the ROSS data file")).unwrap()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// Compares `got(i, j)` with `want[map[i]][map[j]]` (the tolerance of the module doc).
fn compare(name: &str, want: &[Vec<f64>], map: &[usize], got: impl Fn(usize, usize) -> f64) {
    let scale = map
        .iter()
        .flat_map(|&i| map.iter().map(move |&j| (i, j)))
        .map(|(i, j)| want[i][j].abs())
        .fold(0.0, f64::max);
    assert!(scale > 0.0, "{name}: empty");
    let mut worst = 0.0f64;
    for (a, &i) in map.iter().enumerate() {
        for (b, &j) in map.iter().enumerate() {
            let (w, g) = (want[i][j], got(a, b));
            let err = (g - w).abs();
            worst = worst.max(err / scale);
            assert!(
                err <= 1e-12 * scale,
                "{name}[{a}][{b}] = {g}, ROSS {w} (scale {scale})"
            );
            if w.abs() > 1e-9 * scale {
                assert!(err <= 1e-12 * w.abs(), "{name}[{a}][{b}] = {g}, ROSS {w}");
            }
        }
    }
    eprintln!("{name}: largest difference {worst:.2e} of the largest entry");
}

fn element(d: &Value) -> ShaftElement {
    let data = &d["data"];
    let m = &data["material"];
    ShaftElement {
        length: data["L_m"].as_f64().unwrap(),
        outer_diameter: data["outer_diameter_m"].as_f64().unwrap(),
        inner_diameter: data["inner_diameter_m"].as_f64().unwrap(),
        material: Material {
            density: m["density"].as_f64().unwrap(),
            youngs_modulus: m["youngs_modulus"].as_f64().unwrap(),
            shear_modulus: m["shear_modulus"].as_f64().unwrap(),
        },
    }
}

/// The solid and the hollow element: kappa, phi, and the lateral M, K, G (8x8) and the axial
/// bar's M, K (2x2) equal ROSS's.
#[test]
fn element_matrices_equal_ross() {
    let d = data();
    for key in ["solid_element", "hollow_element"] {
        let ross = &d[key];
        let e = element(ross);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(e.shear_coefficient(), ross["kappa"].as_f64().unwrap()) < 1e-14);
        assert!(rel(e.shear_parameter(), ross["phi"].as_f64().unwrap()) < 1e-14);
        assert!(rel(e.area(), ross["A_m2"].as_f64().unwrap()) < 1e-15);
        assert!(rel(e.second_moment(), ross["Ie_m4"].as_f64().unwrap()) < 1e-15);
        let lateral = [0, 1, 3, 4, 6, 7, 9, 10];
        let (m, k, g) = (e.mass(), e.stiffness(), e.gyroscopic());
        compare(
            &format!("{key}.M"),
            &matrix(&ross["M"]),
            &lateral,
            |i, j| m[(i, j)],
        );
        compare(
            &format!("{key}.K"),
            &matrix(&ross["K"]),
            &lateral,
            |i, j| k[(i, j)],
        );
        compare(
            &format!("{key}.G"),
            &matrix(&ross["G"]),
            &lateral,
            |i, j| g[(i, j)],
        );
        let (ma, ka) = (e.axial_mass(), e.axial_stiffness());
        compare(
            &format!("{key}.M axial"),
            &matrix(&ross["M"]),
            &[2, 8],
            |i, j| ma[(i, j)],
        );
        compare(
            &format!("{key}.K axial"),
            &matrix(&ross["K"]),
            &[2, 8],
            |i, j| ka[(i, j)],
        );
    }
}

/// ROSS's `rotor_example()`: 6 steel elements (L = 0.25 m, d = 0.05 m), disks from geometry
/// (width 0.07 m, 0.05 m bore, 0.28 m outer) at nodes 2 and 4, bearings kxx = 1e6, kyy = 8e5
/// N/m at nodes 0 and 6.
pub const ROTOR_EXAMPLE: &str = r#"
type = "fe_rotor"
material = { density = 7810.0, youngs_modulus = 211.0e9, shear_modulus = 81.2e9 }
[[shaft]]
length = 1.5
outer_diameter = 0.05
elements = 6
[[disks]]
node = 2
width = 0.07
inner_diameter = 0.05
outer_diameter = 0.28
[[disks]]
node = 4
width = 0.07
inner_diameter = 0.05
outer_diameter = 0.28
[[bearings]]
name = "b0"
node = 0
law = { type = "linear", k = [1.0e6, 8.0e5, 0.0] }
[[bearings]]
name = "b1"
node = 6
law = { type = "linear", k = [1.0e6, 8.0e5, 0.0] }
"#;

/// The global lateral M, K (shaft and bearings), C and G of `rotor_example()` equal ROSS's
/// (its lateral 28x28, per node `x, y, alpha, beta`), and the node positions.
#[test]
fn rotor_example_global_matrices_equal_ross() {
    let d = data();
    let ross = &d["rotor_example_global"];
    let cfg: Box<dyn ModelConfig> = toml::from_str(ROTOR_EXAMPLE).unwrap();
    let model = cfg.build(&[]).unwrap();
    let n = model.ndof();
    assert_eq!(n, 28);
    let r = model.rotor().unwrap();
    let z: Vec<f64> = r.shaft_line().iter().map(|s| s.z).collect();
    let zr: Vec<f64> = ross["nodes_pos_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (a, b) in z.iter().zip(&zr) {
        assert!((a - b).abs() < 1e-15, "{z:?} {zr:?}");
    }
    let map: Vec<usize> = (0..n).collect();
    let lat = &ross["lateral"];
    let mut buf = faer::Mat::<f64>::zeros(n, n);
    model.mass(0.0, buf.as_mut());
    compare("M", &matrix(&lat["M"]), &map, |i, j| buf[(i, j)]);
    model.stiffness(0.0, buf.as_mut());
    compare("K", &matrix(&lat["K"]), &map, |i, j| buf[(i, j)]);
    // C is zero in rotor_example (cxx = 0): compare entry by entry.
    model.damping(0.0, buf.as_mut());
    let c = matrix(&lat["C"]);
    for i in 0..n {
        for j in 0..n {
            assert_eq!(buf[(i, j)], c[i][j]);
        }
    }
    let unit = model.at_speed(1.0);
    unit.gyroscopic(0.0, buf.as_mut());
    compare("G", &matrix(&lat["G"]), &map, |i, j| buf[(i, j)]);
}
