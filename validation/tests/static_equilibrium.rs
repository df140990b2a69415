//! Static equilibrium under gravity and the linear analyses about it, against closed forms
//! (docs/static-equilibrium.md):
//!
//! - the paper's rotor (Table 1) on cubic bearings `f = k1 delta + k3 delta^3` under its own
//!   weight: statics gives each bearing's load `W_i` (`W_l = W Lr / L`, `W_r = W Ll / L`), the
//!   bearing's sag is the real root of `k1 delta + k3 delta^3 = W_i` (Cardano), the disk's
//!   deflection and tilt follow from the two sags; the tangent stiffness is
//!   `k_eff = k1 + 3 k3 delta^2` vertically, `k1` horizontally;
//! - the natural frequencies about that equilibrium at rest: the vertical and the horizontal
//!   plane's 2x2 problems (bounce and tilt, `K = sum k_i [[1, -s_i], [-s_i, s_i^2]]`,
//!   `M = diag(m, Idd)`; spec section 4's Table 2 formula with `k_eff`) and the axial
//!   `sqrt(2 k1z / m)`; at speed, the Campbell diagram about the equilibrium equals the one of
//!   the same rotor on linear bearings of stiffness `[k1, k_eff,i, k1]`;
//! - an FE shaft simply supported on stiff bearings under its own weight and a midspan disk:
//!   `5 w L^4 / (384 E I) + w L^2 / (8 kappa G A) + P L^3 / (48 E I) + P L / (4 kappa G A)`.

use whirl_core::analysis::campbell::{campbell, modes, CampbellParams};
use whirl_core::analysis::static_equilibrium::{static_equilibrium, Linearised, StaticParams};
use whirl_core::{Model, ModelConfig};
use whirl_models::{FeRotorConfig, RigidRotorConfig};

const G: f64 = 9.81;
const M: f64 = 5670.0;
const IDD: f64 = 3550.0;
const S: [f64; 2] = [-0.33, 0.67];

fn paper_rotor(law: &str, damping: &str) -> Box<dyn Model> {
    let src = format!(
        r#"
        mass = {M}
        diametral_inertia = {IDD}
        polar_inertia = 7100.0
        center_of_mass = [0.0, 0.0, 0.33]
        speed_rpm = 1000.0
        gravity = [0.0, -{G}, 0.0]
        {damping}
        [[bearings]]
        name = "left"
        position = -0.33
        law = {law}
        [[bearings]]
        name = "right"
        position = 0.67
        law = {law}
    "#
    );
    let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
    cfg.build(&[]).unwrap()
}

fn cubic_law(k1: f64, k3: f64) -> String {
    format!("{{ type = \"cubic\", k1 = [{k1:e}, {k1:e}, 1.0e8], k3 = [{k3:e}, {k3:e}, 1.0e16] }}")
}

/// The real root of `k1 d + k3 d^3 = w` (Cardano; one real root for k1, k3 > 0).
fn cubic_root(k1: f64, k3: f64, w: f64) -> f64 {
    let (p, q) = (k1 / k3, -w / k3);
    let disc = (q / 2.0).powi(2) + (p / 3.0).powi(3);
    // u v = -p / 3 for the two cube roots of Cardano's formula: the second as -p / (3 u)
    // keeps its digits when p is small (no cancellation in -q/2 - sqrt(disc)).
    let u = (-q / 2.0 + disc.sqrt()).cbrt();
    u - p / (3.0 * u)
}

/// Each bearing's load (N, upwards) from statics: force and moment balance about the disk.
fn bearing_loads() -> [f64; 2] {
    let w = M * G;
    let l = S[1] - S[0];
    [w * S[1] / l, -w * S[0] / l]
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The sag of the paper's rotor on cubic bearings (K1 = 1e8 N/m, K3 = 1e16 N/m^3 of Fig. 14,
/// and a soft K1 = 1e3 N/m where the cubic term carries nearly all the load): the bearings' sags
/// are the roots of their cubics, the disk's deflection and tilt follow, the reactions balance
/// the weight, the tangent stiffness is k1 + 3 k3 delta^2; tolerance 1e-9 relative (the solve
/// stops at a relative residual of 1e-10).
#[test]
fn rigid_rotor_sag_on_cubic_bearings_is_the_root_of_each_bearings_cubic() {
    for (k1, k3) in [(1.0e8, 1.0e16), (1.0e3, 1.0e16), (1.0e8, 0.0)] {
        let law = if k3 > 0.0 {
            cubic_law(k1, k3)
        } else {
            format!("{{ type = \"linear\", k = [{k1:e}, {k1:e}, 1.0e8] }}")
        };
        let model = paper_rotor(&law, "");
        let eq = static_equilibrium(model.as_ref(), &StaticParams::default()).unwrap();
        let w = bearing_loads();
        let d: Vec<f64> = w
            .iter()
            .map(|wi| {
                if k3 > 0.0 {
                    cubic_root(k1, k3, *wi)
                } else {
                    wi / k1
                }
            })
            .collect();
        // Bearing i moves down by d_i: y - s_i theta_x = -d_i.
        let theta_x = (d[1] - d[0]) / (S[1] - S[0]);
        let y = -d[0] + S[0] * theta_x;
        let q = &eq.q;
        eprintln!(
            "k1 {k1:e}, k3 {k3:e}: {} iterations, {} load steps; y {:.1e}, theta_x {:.1e} relative",
            eq.iterations,
            eq.load_steps,
            rel(q[1], y),
            rel(q[3], theta_x)
        );
        // The solve stops at a relative residual of 1e-10.
        assert!(rel(q[1], y) < 1e-9, "{k1} {k3}: y {} vs {y}", q[1]);
        assert!(rel(q[3], theta_x) < 1e-9, "theta_x {} vs {theta_x}", q[3]);
        for i in [0, 2, 4] {
            assert!(q[i].abs() < 1e-18, "q[{i}] = {}", q[i]);
        }
        assert!(eq.relative_residual <= 1e-10);
        let reactions = model.rotor().unwrap().bearing_reactions(q);
        assert_eq!(reactions.len(), 2);
        for (i, r) in reactions.iter().enumerate() {
            assert!(rel(r.deflection[1], -d[i]) < 1e-9);
            assert!(rel(r.force[1], w[i]) < 1e-9, "{} {}", r.force[1], w[i]);
            let k_eff = k1 + 3.0 * k3 * d[i] * d[i];
            assert!(rel(r.tangent_stiffness[1][1], k_eff) < 1e-9);
            assert!(rel(r.tangent_stiffness[0][0], k1) < 1e-15);
        }
        let sum: f64 = reactions.iter().map(|r| r.force[1]).sum();
        assert!(
            rel(sum, M * G) < 1e-9,
            "reactions {sum} vs weight {}",
            M * G
        );
    }
}

/// `sqrt` of the two roots of `det(K - w^2 M) = 0` for `K = sum k_i [[1, c s_i], [c s_i, s_i^2]]`
/// (c = -1 vertically, +1 horizontally), `M = diag(m, Idd)`, in Hz.
fn plane_frequencies(k: [f64; 2], sign: f64) -> [f64; 2] {
    let k11 = k[0] + k[1];
    let k12 = sign * (k[0] * S[0] + k[1] * S[1]);
    let k22 = k[0] * S[0] * S[0] + k[1] * S[1] * S[1];
    let (a, b) = (k11 / M, k22 / IDD);
    let det = (k11 * k22 - k12 * k12) / (M * IDD);
    let disc = ((a + b) * (a + b) / 4.0 - det).sqrt();
    let f = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    [f((a + b) / 2.0 - disc), f((a + b) / 2.0 + disc)]
}

/// At rest, the undamped natural frequencies about the equilibrium are the closed forms of the
/// two planes with k_eff vertically and k1 horizontally, and the axial one, to 1e-9 relative;
/// the horizontal bounce stays Table 2's 18.230170 Hz. Gravity, balanced at q0, leaves the
/// linearised model's forcing and loads.
#[test]
fn frequencies_about_the_equilibrium_are_the_closed_forms_with_k_eff() {
    let (k1, k3) = (1.0e8, 1.0e16);
    let model = paper_rotor(&cubic_law(k1, k3), "").at_speed(0.0);
    let (lin, eq) = Linearised::new(model.as_ref(), &StaticParams::default()).unwrap();
    assert!(eq.iterations > 0);
    // Gravity, balanced at q0, leaves the loads of the motion about it.
    assert!(model
        .harmonic_loads()
        .unwrap()
        .iter()
        .any(|l| l.source == "gravity"));
    assert!(lin.harmonic_loads().unwrap().is_empty());
    let mut f = vec![1.0; 5];
    lin.forcing(0.3, &mut f);
    assert!(f.iter().all(|v| *v == 0.0), "{f:?}");
    let params = CampbellParams {
        damped: false,
        ..Default::default()
    };
    let ours: Vec<f64> = modes(&lin, &params)
        .unwrap()
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let w = bearing_loads();
    let k_eff: Vec<f64> = w
        .iter()
        .map(|wi| {
            let d = cubic_root(k1, k3, *wi);
            k1 + 3.0 * k3 * d * d
        })
        .collect();
    let mut exact = Vec::new();
    exact.extend(plane_frequencies([k1, k1], 1.0));
    exact.extend(plane_frequencies([k_eff[0], k_eff[1]], -1.0));
    exact.push((2.0 * 1.0e8 / M).sqrt() / (2.0 * std::f64::consts::PI));
    exact.sort_by(f64::total_cmp);
    assert_eq!(ours.len(), 5, "{ours:?}");
    for (o, e) in ours.iter().zip(&exact) {
        assert!(
            rel(*o, *e) < 1e-9,
            "{o} Hz vs closed form {e} Hz ({ours:?} vs {exact:?})"
        );
    }
    // The vertical bounce is well above the horizontal one (Table 2's f1 = 18.23 Hz).
    assert!((ours[0] - 18.230170).abs() < 1e-5, "{ours:?}");
    assert!(exact.iter().any(|f| *f > 35.0), "{exact:?}");
}

/// At speed (0 to 3000 rpm, gyroscopic coupling), the Campbell diagram of the cubic-bearing
/// rotor about its equilibrium equals that of the rotor on linear bearings of stiffness
/// [k1, k_eff,i, k1z] with the same damping: frequencies to 1e-9 relative; damping
/// ratios to 1e-9 absolute.
#[test]
fn campbell_about_the_equilibrium_is_the_rotor_on_linear_k_eff_bearings() {
    let (k1, k3) = (1.0e8, 1.0e16);
    let damping = "damping_ratio = 0.005";
    let model = paper_rotor(&cubic_law(k1, k3), damping);
    let (lin, _) = Linearised::new(model.as_ref(), &StaticParams::default()).unwrap();
    let d: Vec<f64> = bearing_loads()
        .iter()
        .map(|wi| cubic_root(k1, k3, *wi))
        .collect();
    // The damping rule takes the axial k (1e8 either way): the same c in both.
    let linear = |i: usize| {
        let k = k1 + 3.0 * k3 * d[i] * d[i];
        format!("{{ type = \"linear\", k = [{k1:e}, {k:e}, 1.0e8] }}")
    };
    let src = format!(
        r#"
        mass = {M}
        diametral_inertia = {IDD}
        polar_inertia = 7100.0
        center_of_mass = [0.0, 0.0, 0.33]
        speed_rpm = 1000.0
        {damping}
        [[bearings]]
        name = "left"
        position = -0.33
        law = {}
        [[bearings]]
        name = "right"
        position = 0.67
        law = {}
    "#,
        linear(0),
        linear(1)
    );
    let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
    let reference = cfg.build(&[]).unwrap();
    let speeds: Vec<f64> = [0.0, 500.0, 1000.0, 2000.0, 3000.0]
        .iter()
        .map(|r| whirl_core::units::rpm_to_rad_s(*r))
        .collect();
    let params = CampbellParams::default();
    let a = campbell(&lin, &speeds, &params).unwrap();
    let b = campbell(reference.as_ref(), &speeds, &params).unwrap();
    for (ma, mb) in a.modes.iter().zip(&b.modes) {
        assert_eq!(ma.len(), mb.len());
        for (x, y) in ma.iter().zip(mb) {
            assert!(rel(x.frequency_hz, y.frequency_hz) < 1e-9, "{x:?} vs {y:?}");
            assert!((x.damping_ratio - y.damping_ratio).abs() < 1e-9);
            assert_eq!(x.whirl, y.whirl);
        }
    }
    // The default (q = 0) is the k1 rotor: its first vertical bounce is the Table 2 value.
    let about_zero = campbell(model.as_ref(), &speeds[..1], &params).unwrap();
    assert!(
        rel(
            about_zero.modes[0][0].frequency_hz,
            a.modes[0][0].frequency_hz
        ) < 1e-6
    );
    assert!(
        a.modes[0].last().unwrap().frequency_hz
            > 1.5 * about_zero.modes[0].last().unwrap().frequency_hz
    );
}

/// A uniform steel shaft (L = 1 m, d = 50 mm, 40 Timoshenko elements) on stiff bearings
/// (1e12 N/m) at its ends, under its own weight and a 20 kg disk at midspan: the midspan sag
/// relative to the bearings equals `5 w L^4 / (384 E I) + w L^2 / (8 kappa G A) + P L^3 /
/// (48 E I) + P L / (4 kappa G A)` (Timoshenko beam, Cowper's kappa): measured 1.4e-12
/// relative (the element's shape functions solve the static beam exactly), tolerance 1e-9.
#[test]
fn fe_shaft_sag_is_the_simply_supported_timoshenko_beams() {
    let (l, d, rho, e, gm): (f64, f64, f64, f64, f64) = (1.0, 0.05, 7810.0, 2.11e11, 8.12e10);
    let disk = 20.0;
    let src = format!(
        r#"
        material = {{ density = {rho}, youngs_modulus = {e:e}, shear_modulus = {gm:e} }}
        gravity = [0.0, -{G}, 0.0]
        [[shaft]]
        length = {l}
        outer_diameter = {d}
        elements = 40
        [[disks]]
        name = "disk"
        node = 20
        mass = {disk}
        diametral_inertia = 0.0
        polar_inertia = 0.0
        [[bearings]]
        name = "left"
        node = 0
        law = {{ type = "linear", k = [1.0e12, 1.0e12, 0.0] }}
        [[bearings]]
        name = "right"
        node = 40
        law = {{ type = "linear", k = [1.0e12, 1.0e12, 0.0] }}
    "#
    );
    let cfg: FeRotorConfig = toml::from_str(&src).unwrap();
    let model = cfg.build(&[]).unwrap();
    let eq = static_equilibrium(model.as_ref(), &StaticParams::default()).unwrap();
    let line = model.rotor().unwrap().shaft_line();
    let y = |n: usize| eq.q[line[n].y];
    let sag = y(20) - 0.5 * (y(0) + y(40));
    let a = std::f64::consts::PI * d * d / 4.0;
    let i = std::f64::consts::PI * d.powi(4) / 64.0;
    let nu = e / (2.0 * gm) - 1.0;
    let kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu);
    let w = rho * a * G;
    let p = disk * G;
    let exact = -(5.0 * w * l.powi(4) / (384.0 * e * i)
        + w * l * l / (8.0 * kappa * gm * a)
        + p * l.powi(3) / (48.0 * e * i)
        + p * l / (4.0 * kappa * gm * a));
    let err = rel(sag, exact);
    eprintln!("FE sag {sag:e} m vs closed form {exact:e} m: {err:e}");
    assert!(err < 1e-9, "sag {sag} vs {exact}: {err}");
    // The bearings carry the weight: shaft plus disk.
    let sum: f64 = model
        .rotor()
        .unwrap()
        .bearing_reactions(&eq.q)
        .iter()
        .map(|r| r.force[1])
        .sum();
    assert!(rel(sum, w * l + p) < 1e-9, "{sum} vs {}", w * l + p);
}

/// Too few iterations and load steps: the error names the load factor reached.
#[test]
fn a_solve_that_cannot_finish_says_where_it_stopped() {
    let model = paper_rotor(&cubic_law(1.0e3, 1.0e16), "");
    let p = StaticParams {
        max_iterations: 2,
        max_load_steps: 3,
        ..Default::default()
    };
    let e = static_equilibrium(model.as_ref(), &p)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("static_equilibrium: no equilibrium within max_load_steps = 3 load steps: reached load factor"),
        "{e}"
    );
}
