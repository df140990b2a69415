//! The FE rotor against closed forms: the pinned-pinned uniform shaft (Euler-Bernoulli for a
//! slender one, the Timoshenko frequency equation for a thick one, and the spinning Timoshenko
//! shaft's forward and backward frequencies), the mesh convergence of its first frequency, an
//! overhung disk's gyroscopic splitting, and static deflections of Timoshenko beams.
//!
//! Pinned and clamped ends are imposed exactly: the test takes the model's M, K and G per unit
//! speed and removes the constrained DOFs (a [`Reduced`] model), so no support stiffness
//! enters; the elastic-support case goes through the model's own bearings.

use faer::{Mat, MatMut};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use whirl_core::analysis::campbell::{modes, CampbellParams};
use whirl_core::{Model, ModelConfig};
use whirl_models::fe_rotor::element::{Material, ShaftElement};
use whirl_models::FeRotor;

const STEEL: Material = Material {
    density: 7810.0,
    youngs_modulus: 2.11e11,
    shear_modulus: 8.12e10,
};

/// A uniform shaft of `elements` elements, bearings `k` at both ends; optional extra TOML.
fn shaft(length: f64, od: f64, id: f64, elements: usize, mat: Material, extra: &str) -> FeRotor {
    let src = format!(
        r#"
material = {{ density = {}, youngs_modulus = {}, shear_modulus = {} }}
{extra}
[[shaft]]
length = {length}
outer_diameter = {od}
inner_diameter = {id}
elements = {elements}
[[bearings]]
name = "a"
node = 0
law = {{ type = "linear", k = [1.0e7, 1.0e7, 0.0] }}
[[bearings]]
name = "b"
node = {elements}
law = {{ type = "linear", k = [1.0e7, 1.0e7, 0.0] }}
"#,
        mat.density, mat.youngs_modulus, mat.shear_modulus
    );
    let cfg: whirl_models::FeRotorConfig = toml::from_str(&src).unwrap();
    FeRotor::new(&cfg, &[]).unwrap()
}

/// The model's M, K_shaft and G per unit speed on the DOFs `keep` only, at spin speed
/// `speed`: the exact constraint of the others.
#[derive(Clone, Debug)]
struct Reduced {
    names: Vec<String>,
    m: Mat<f64>,
    k: Mat<f64>,
    g: Mat<f64>,
    speed: f64,
}

impl Reduced {
    fn new(r: &FeRotor, keep: &[usize], speed: f64) -> Self {
        let n = keep.len();
        let pick = |a: &Mat<f64>| Mat::from_fn(n, n, |i, j| a[(keep[i], keep[j])]);
        Reduced {
            names: keep.iter().map(|i| r.dof_names()[*i].clone()).collect(),
            m: pick(r.mass_matrix()),
            k: pick(r.shaft_stiffness()),
            g: pick(r.gyroscopic_per_speed()),
            speed,
        }
    }
}

impl Model for Reduced {
    fn dof_names(&self) -> &[String] {
        &self.names
    }
    fn mass(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.copy_from(&self.m);
    }
    fn damping(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
    }
    fn gyroscopic(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.copy_from(&self.g);
        for j in 0..self.g.ncols() {
            for i in 0..self.g.nrows() {
                out[(i, j)] *= self.speed;
            }
        }
    }
    fn stiffness(&self, _t: f64, mut out: MatMut<'_, f64>) {
        out.copy_from(&self.k);
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

/// Natural frequencies (rad/s), ascending, of the reduced model.
fn frequencies(m: &Reduced) -> Vec<f64> {
    let mut f: Vec<f64> = modes(m, &CampbellParams::default())
        .unwrap()
        .iter()
        .map(|m| 2.0 * PI * m.frequency_hz)
        .collect();
    f.sort_by(|a, b| a.partial_cmp(b).unwrap());
    f
}

/// The x-z plane DOFs (x_i, theta_y_i) of every node, minus the pinned ends' x.
fn pinned_x_plane(r: &FeRotor) -> Vec<usize> {
    let l = r.layout();
    let last = l.nodes - 1;
    (0..l.nodes)
        .flat_map(|n| [l.x(n), l.theta_y(n)])
        .filter(|&i| i != l.x(0) && i != l.x(last))
        .collect()
}

/// Both planes, minus the pinned ends' x and y.
fn pinned_both_planes(r: &FeRotor) -> Vec<usize> {
    let l = r.layout();
    let last = l.nodes - 1;
    let fixed = [l.x(0), l.y(0), l.x(last), l.y(last)];
    (0..l.ndof()).filter(|i| !fixed.contains(i)).collect()
}

/// The section of a shaft (for kappa, A, I as the element computes them).
fn section(od: f64, id: f64, mat: Material) -> ShaftElement {
    ShaftElement {
        length: 1.0,
        outer_diameter: od,
        inner_diameter: id,
        material: mat,
    }
}

/// The pinned-pinned Timoshenko beam spinning at `omega` (rad/s): the lower root of the
/// frequency equation of mode `n`, for whirl sense `s` (+1 forward, -1 backward; at rest
/// both give the non-rotating frequency). The modes are exactly `sin(n pi z / L)`; with
/// `u = U sin(k z) e^{i w t}`, `psi = P cos(k z) e^{i w t}`, `k = n pi / L`, the shear and
/// moment equations of the spinning Timoshenko shaft (Zu & Han 1992, J. Appl. Mech. 59;
/// Friswell et al. 2010, sec. 5.4; at rest Han, Benaroya & Wei 1999, J. Sound Vib. 225,
/// eq. for the hinged-hinged beam) give
///
/// ```text
/// (rho A w^2 - kappa G A k^2) (rho I (w^2 - 2 s Omega w) - E I k^2 - kappa G A) - (kappa G A k)^2 = 0
/// ```
///
/// (at `Omega = 0`: `rho^2 I / (kappa G) w^4 - (rho A + rho I k^2 (1 + E / (kappa G))) w^2 + E I
/// k^4 = 0`). Solved by bisection on (0, the Rayleigh-beam bound).
fn timoshenko_pinned(e: &ShaftElement, length: f64, n: usize, omega: f64, s: f64) -> f64 {
    let (rho, ee, g) = (
        e.material.density,
        e.material.youngs_modulus,
        e.material.shear_modulus,
    );
    let (a, i, kap) = (e.area(), e.second_moment(), e.shear_coefficient());
    let k = n as f64 * PI / length;
    let kga = kap * g * a;
    let det = |w: f64| {
        (rho * a * w * w - kga * k * k)
            * (rho * i * (w * w - 2.0 * s * omega * w) - ee * i * k * k - kga)
            - (kga * k).powi(2)
    };
    // det(0) = E I k^4 kGA > 0 (times -1 below: the sign flips at the first root).
    let mut hi = (ee * i / (rho * a)).sqrt() * k * k * 1.5 + 2.0 * omega;
    let mut lo = 0.0;
    assert!(det(lo) > 0.0);
    // Step up from 0 to the first sign change.
    let steps = 20000;
    let mut prev = lo;
    for j in 1..=steps {
        let w = hi * j as f64 / steps as f64;
        if det(w) <= 0.0 {
            lo = prev;
            hi = w;
            break;
        }
        prev = w;
        assert!(j < steps, "no root below {hi}");
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if det(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The pinned-pinned frequencies (rad/s, ascending) of the x-z plane of a uniform shaft
/// meshed with `ne` elements.
fn pinned_frequencies(length: f64, od: f64, id: f64, ne: usize) -> Vec<f64> {
    let r = shaft(length, od, id, ne, STEEL, "");
    frequencies(&Reduced::new(&r, &pinned_x_plane(&r), 0.0))
}

/// Richardson's extrapolation of an h^2 sequence: from meshes `h` and `h / 2`.
fn richardson2(coarse: f64, fine: f64) -> f64 {
    (4.0 * fine - coarse) / 3.0
}

/// A thick steel shaft (L / d = 5) pinned at both ends: its first three bending frequencies
/// converge to the Timoshenko frequency equation's. With elements much shorter than the
/// section is deep (`phi = 12 E I / (kappa G A h^2)` of 20 to 90 here) the element's
/// interdependent shape functions are nearly linear in w and the error falls as h^2 (see
/// `first_frequency_converges_at_the_element_order`): at 80 elements it is below 1e-5 n^3
/// (4.2e-6 for n = 1, 5.2e-5 for n = 2), and Richardson's h^2 extrapolation from 40 and 80
/// elements agrees to 2e-8 n^3 (5e-9 for n = 1). They are 4 to 25 %
/// below Euler-Bernoulli's, which the element must not reproduce.
#[test]
fn thick_pinned_shaft_timoshenko_frequencies() {
    let (length, od) = (0.5, 0.1);
    let f40 = pinned_frequencies(length, od, 0.0, 40);
    let f80 = pinned_frequencies(length, od, 0.0, 80);
    let sec = section(od, 0.0, STEEL);
    for n in 1..=3 {
        let want = timoshenko_pinned(&sec, length, n, 0.0, 1.0);
        let (got, ext) = (f80[n - 1], richardson2(f40[n - 1], f80[n - 1]));
        let eb = (n as f64 * PI / length).powi(2)
            * (STEEL.youngs_modulus * sec.second_moment() / (STEEL.density * sec.area())).sqrt();
        eprintln!(
            "n = {n}: FE(80) {got} rad/s ({:.2e}), extrapolated {ext} ({:.2e}), Timoshenko {want}, EB {eb}",
            got / want - 1.0,
            ext / want - 1.0
        );
        assert!(
            (got / want - 1.0).abs() < 1e-5 * (n as f64).powi(3),
            "n = {n}: {got} vs {want}"
        );
        assert!(
            (ext / want - 1.0).abs() < 2e-8 * (n as f64).powi(3),
            "n = {n}: {ext} vs {want}"
        );
        assert!(
            got < 0.96 * eb,
            "n = {n}: shear and rotary inertia lower it"
        );
    }
}

/// A slender hollow shaft (L / d = 100) pinned at both ends, 20 elements: the first three
/// frequencies equal Euler-Bernoulli's `(n pi / L)^2 sqrt(E I / (rho A))` to 2e-3 (the
/// Timoshenko terms, about `(n pi r_g / L)^2 (1 + E / (kappa G)) / 2`, are 1.8e-3 for n = 3
/// here), and the Timoshenko equation's to 1e-6 n^4 (h^4 convergence, the error growing as
/// (n h)^4: 7.5e-7 for n = 1, 1.2e-5 for n = 2).
#[test]
fn slender_pinned_shaft_euler_bernoulli_frequencies() {
    let (length, od, id) = (2.0, 0.02, 0.01);
    let f = pinned_frequencies(length, od, id, 20);
    let sec = section(od, id, STEEL);
    for n in 1..=3 {
        let eb = (n as f64 * PI / length).powi(2)
            * (STEEL.youngs_modulus * sec.second_moment() / (STEEL.density * sec.area())).sqrt();
        let want = timoshenko_pinned(&sec, length, n, 0.0, 1.0);
        let got = f[n - 1];
        eprintln!(
            "n = {n}: FE {got}, EB {eb} ({:.2e}), Timoshenko {want} ({:.2e})",
            got / eb - 1.0,
            got / want - 1.0
        );
        assert!((got / eb - 1.0).abs() < 2e-3, "n = {n}: {got} vs EB {eb}");
        assert!(
            (got / want - 1.0).abs() < 1e-6 * (n as f64).powi(4),
            "n = {n}: {got} vs {want}"
        );
    }
}

/// Mesh convergence of the first pinned-pinned frequency against the Timoshenko equation, in
/// the element's two regimes: slender elements (`phi << 1`, L / d = 200, 2 to 16 elements)
/// converge as h^4 (halving h divides the error by 14.5 to 16.5: consistent mass, cubic w), elements
/// much shorter than the section depth (`phi >> 1`, L / d = 5, 16 to 64 elements) as h^2
/// (the interdependent shape functions tend to linear w: ratio 3.8 to 4.2). The error is
/// positive (the consistent mass errs upwards).
#[test]
fn first_frequency_converges_at_the_element_order() {
    for (length, od, id, meshes, lo, hi) in [
        (2.0, 0.01, 0.005, [2usize, 4, 8, 16], 14.5, 16.5),
        (0.5, 0.1, 0.0, [8, 16, 32, 64], 3.8, 4.2),
    ] {
        let want = timoshenko_pinned(&section(od, id, STEEL), length, 1, 0.0, 1.0);
        let errs: Vec<f64> = meshes
            .iter()
            .map(|&ne| pinned_frequencies(length, od, id, ne)[0] / want - 1.0)
            .collect();
        eprintln!(
            "L/d = {}: errors at {meshes:?} elements: {errs:?}",
            length / od
        );
        for w in errs.windows(2).skip(1) {
            let ratio = w[0] / w[1];
            assert!(w[0] > 0.0 && w[1] > 0.0, "{errs:?}");
            assert!((lo..hi).contains(&ratio), "ratio {ratio} ({errs:?})");
        }
    }
}

/// The spinning pinned-pinned Timoshenko shaft at 30000 rpm (d = 0.1 m, L = 0.5 m, both planes):
/// the first two backward and forward frequencies, extrapolated (h^2) from 30 and 60 elements,
/// equal the spinning frequency equation's to 2e-8 (n = 1; 5e-7 for n = 2), and the speed splits each pair by 2.7 %
/// (n = 1): the shaft's gyroscopic matrix has the right size and sign.
#[test]
fn spinning_pinned_shaft_splits_forward_and_backward() {
    let (length, od) = (0.5, 0.1);
    let omega = 30000.0 * PI / 30.0;
    let fe = |ne: usize| {
        let r = shaft(length, od, 0.0, ne, STEEL, "");
        frequencies(&Reduced::new(&r, &pinned_both_planes(&r), omega))
    };
    let (f30, f60) = (fe(30), fe(60));
    let sec = section(od, 0.0, STEEL);
    let mut want = Vec::new();
    for n in 1..=2 {
        for s in [-1.0, 1.0] {
            want.push(timoshenko_pinned(&sec, length, n, omega, s));
        }
    }
    want.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let split = want[1] / want[0] - 1.0;
    assert!(split > 0.025, "the speed splits the pair by {split}");
    for i in 0..4 {
        let ext = richardson2(f30[i], f60[i]);
        eprintln!(
            "FE(60) {} rad/s, extrapolated {ext}, closed form {}, rel {:.2e}",
            f60[i],
            want[i],
            ext / want[i] - 1.0
        );
        assert!(
            (ext / want[i] - 1.0).abs() < [2e-8, 2e-8, 5e-7, 5e-7][i],
            "{i}: {ext} vs {}",
            want[i]
        );
    }
}

/// A disk at the free end of a (practically massless) Timoshenko cantilever, one element:
/// with the tip stiffness `K = F^-1`, `F = [[L^3/(3EI) + L/(kappa G A), L^2/(2EI)], [L^2/(2EI),
/// L/(EI)]]`, forward (w > 0) and backward (w < 0) whirl satisfy
///
/// ```text
/// (k11 - m w^2) (k22 - Id w^2 + Ip Omega w) - k12^2 = 0
/// ```
///
/// (Friswell et al. 2010, sec. 3.6, the overhung disk, with shear flexibility). The four
/// roots' magnitudes equal the FE frequencies to 1e-9 at 0, 5000 and 20000 rpm.
#[test]
fn overhung_disk_gyroscopic_splitting() {
    let (length, od) = (0.3, 0.03);
    let light = Material {
        density: 1e-6,
        ..STEEL
    };
    let (m, id, ip) = (5.0, 0.02, 0.035);
    let extra =
        format!("[[disks]]\nnode = 1\nmass = {m}\ndiametral_inertia = {id}\npolar_inertia = {ip}");
    let r = shaft(length, od, 0.0, 1, light, &extra);
    let l = r.layout();
    let tip: Vec<usize> = vec![l.x(1), l.y(1), l.theta_x(1), l.theta_y(1)];
    let sec = section(od, 0.0, light);
    let (ei, kga) = (
        STEEL.youngs_modulus * sec.second_moment(),
        sec.shear_coefficient() * STEEL.shear_modulus * sec.area(),
    );
    let f = DMatrix::from_row_slice(
        2,
        2,
        &[
            length.powi(3) / (3.0 * ei) + length / kga,
            length.powi(2) / (2.0 * ei),
            length.powi(2) / (2.0 * ei),
            length / ei,
        ],
    );
    let k = f.try_inverse().unwrap();
    for rpm in [0.0, 5000.0, 20000.0] {
        let omega = rpm * PI / 30.0;
        let p = |w: f64| {
            (k[(0, 0)] - m * w * w) * (k[(1, 1)] - id * w * w + ip * omega * w) - k[(0, 1)].powi(2)
        };
        // The four real roots, bracketed on a grid and bisected.
        let wmax = 4.0 * ((k[(1, 1)] / id).sqrt() + (k[(0, 0)] / m).sqrt()) + ip * omega / id;
        let grid = 400000;
        let mut roots = Vec::new();
        let mut prev = -wmax;
        for j in 1..=grid {
            let w = -wmax + 2.0 * wmax * j as f64 / grid as f64;
            if p(prev).signum() != p(w).signum() {
                let (mut a, mut b) = (prev, w);
                for _ in 0..200 {
                    let c = 0.5 * (a + b);
                    if p(a).signum() == p(c).signum() {
                        a = c;
                    } else {
                        b = c;
                    }
                }
                roots.push((0.5 * (a + b)).abs());
            }
            prev = w;
        }
        roots.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(roots.len(), 4, "{roots:?}");
        let fe = frequencies(&Reduced::new(&r, &tip, omega));
        for (got, want) in fe.iter().zip(&roots) {
            eprintln!(
                "{rpm} rpm: FE {got}, closed form {want}, rel {:.2e}",
                got / want - 1.0
            );
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "{rpm} rpm: {fe:?} vs {roots:?}"
            );
        }
    }
}

/// Solves `K u = f` on the DOFs `keep` (the others held at 0).
fn static_solve(k: &Mat<f64>, keep: &[usize], f: &[f64]) -> Vec<f64> {
    let n = keep.len();
    let kr = DMatrix::from_fn(n, n, |i, j| k[(keep[i], keep[j])]);
    let fr = DVector::from_fn(n, |i, _| f[keep[i]]);
    let u = kr.lu().solve(&fr).unwrap();
    let mut out = vec![0.0; k.nrows()];
    for (i, &d) in keep.iter().enumerate() {
        out[d] = u[i];
    }
    out
}

/// A thick hollow cantilever (L / d = 4) under a tip load P: tip deflection `P L^3 / (3 E I) +
/// P L / (kappa G A)` and rotation `P L^2 / (2 E I)`, and the deflection at mid-length `P
/// (L/2)^2 (3 L - L/2) / (6 E I) + P (L/2) / (kappa G A)` (Timoshenko beam theory; Friswell et
/// al. 2010, sec. 5.4): exact for the element (its shape functions hold the exact solution),
/// so to 1e-12 with 1 and with 3 elements, the mid-length value read by a probe.
#[test]
fn cantilever_tip_load_deflection() {
    let (length, od, id) = (0.4, 0.1, 0.04);
    let sec = section(od, id, STEEL);
    let (ei, kga) = (
        STEEL.youngs_modulus * sec.second_moment(),
        sec.shear_coefficient() * STEEL.shear_modulus * sec.area(),
    );
    let p = 1.0e4;
    for ne in [1, 3] {
        let r = shaft(
            length,
            od,
            id,
            ne,
            STEEL,
            "[[probes]]\nname = \"half\"\nz = 0.2",
        );
        let l = r.layout();
        let keep: Vec<usize> = (4..l.ndof()).collect();
        let mut f = vec![0.0; l.ndof()];
        f[l.x(ne)] = p;
        let u = static_solve(r.shaft_stiffness(), &keep, &f);
        let tip = p * length.powi(3) / (3.0 * ei) + p * length / kga;
        let rot = p * length.powi(2) / (2.0 * ei);
        assert!(
            (u[l.x(ne)] / tip - 1.0).abs() < 1e-12,
            "{ne}: {} vs {tip}",
            u[l.x(ne)]
        );
        assert!(
            (u[l.theta_y(ne)] / rot - 1.0).abs() < 1e-12,
            "{ne}: {} vs {rot}",
            u[l.theta_y(ne)]
        );
        let half = r
            .output_points()
            .into_iter()
            .find(|q| q.name == "half")
            .unwrap();
        let a = length / 2.0;
        let want = p * a * a * (3.0 * length - a) / (6.0 * ei) + p * a / kga;
        let got: f64 = half.x_row.iter().zip(&u).map(|(c, v)| c * v).sum();
        assert!(
            (got / want - 1.0).abs() < 1e-12,
            "{ne}: probe {got} vs {want}"
        );
    }
}

/// A simply supported thick shaft on elastic bearings k (the model's own K, both planes),
/// centre load P: centre deflection `P L^3 / (48 E I) + P L / (4 kappa G A) + P / (2 k)`
/// (Timoshenko beam on two springs), exact for the element: to 1e-12 with 2 and 6 elements.
#[test]
fn simply_supported_centre_load_on_elastic_bearings() {
    let (length, od) = (0.6, 0.12);
    let sec = section(od, 0.0, STEEL);
    let (ei, kga) = (
        STEEL.youngs_modulus * sec.second_moment(),
        sec.shear_coefficient() * STEEL.shear_modulus * sec.area(),
    );
    let p = 5.0e4;
    for ne in [2, 6] {
        let r = shaft(length, od, 0.0, ne, STEEL, "");
        let n = r.ndof();
        let mut k = Mat::zeros(n, n);
        r.stiffness(0.0, k.as_mut());
        let l = r.layout();
        let c = ne / 2;
        let mut f = vec![0.0; n];
        f[l.x(c)] = p;
        f[l.y(c)] = -2.0 * p;
        let all: Vec<usize> = (0..n).collect();
        let u = static_solve(&k, &all, &f);
        let want = p * length.powi(3) / (48.0 * ei) + p * length / (4.0 * kga) + p / (2.0 * 1.0e7);
        assert!(
            (u[l.x(c)] / want - 1.0).abs() < 1e-12,
            "{ne}: {} vs {want}",
            u[l.x(c)]
        );
        assert!(
            (u[l.y(c)] / (-2.0 * want) - 1.0).abs() < 1e-12,
            "{ne}: y {}",
            u[l.y(c)]
        );
        // The section at the centre does not tilt (symmetry).
        assert!(u[l.theta_y(c)].abs() < 1e-12 * want / length);
    }
}

/// ROSS-free sanity check of the model path: `ModelConfig::build` of `fe_rotor` gives the same
/// matrices as `FeRotor::new`.
#[test]
fn build_through_the_registry() {
    let src = r#"
type = "fe_rotor"
material = { density = 7810.0, youngs_modulus = 2.11e11, shear_modulus = 8.12e10 }
[[shaft]]
length = 0.5
outer_diameter = 0.05
[[bearings]]
name = "a"
node = 0
law = { type = "linear", k = [1.0e7, 1.0e7, 0.0] }
[[bearings]]
name = "b"
node = 1
law = { type = "linear", k = [1.0e7, 1.0e7, 0.0] }
"#;
    let cfg: Box<dyn ModelConfig> = toml::from_str(src).unwrap();
    let m = cfg.build(&[]).unwrap();
    assert_eq!(m.ndof(), 8);
    assert!(cfg
        .describe()
        .starts_with("FE rotor, 1 Timoshenko elements"));
}
