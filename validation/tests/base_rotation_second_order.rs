//! An independent check of the second-order base-rotation matrices of the rigid rotor (spec
//! section 3): the Coriolis damping `D_b = 2 m [w]x` and the base stiffness
//! `K_b = m ([a]x + [w]x [w]x)` on the translational rows (`models/src/rigid_rotor.rs`).
//!
//! The reference is a full nonlinear rigid-body simulation written here, sharing no code with
//! the model: the disk as a 6-DOF rigid body in inertial axes (centre-of-mass position and
//! velocity, a unit quaternion, body angular velocity; Newton for the centre of mass, Euler's
//! equations `I w' + w x I w = tau` in body axes), spinning at Omega about its axis, carried by
//! two bearings that are spring-dampers between a journal point on the shaft axis (at `s`
//! along the body axis) and a housing point fixed to the base, acting along the base axes. The
//! base rotates about Y by the exact pose `R_y(th0 sin(wb t))` about its origin (the left
//! bearing; `r0 = (0, 0, Ll)`). Integrated with a fine fixed-step RK4; the disk's displacement
//! relative to the base is `R_b^T P - r0`, in base axes.
//!
//! What is compared: the axial displacement `z(t)` over the first 2 s from the same state
//! (the disk at rest relative to the base), transient included. Axial motion is second order
//! in the base amplitude: the centripetal load `m w_y^2 zo` (a load, kept in both model
//! variants below) and the Coriolis and `[a]x` couplings `2 m w_y x' + m a_y x` of the lateral
//! response into z, which exist only through `D_b` and `K_b`. So whirl's model (integrated by
//! whirl's rk4) must follow the reference, and its time-invariant part (`D_b`, `K_b` dropped,
//! loads kept) must not.
//!
//! Setting: the paper's rotor (Table 1: m, Idd, Ipd, Ll = 0.33, Lr = 0.67, lateral K = 1e8 N/m)
//! at 1000 rpm, base rotation about Y with th0 = 0.02 rad at fb = 12 Hz. The axial stiffness is
//! split so that `sum_i k_axial,i s_i = 0` (1.34e8 N/m left, 0.66e8 right; the paper's total):
//! then the axial bearing forces get no contribution from the second-order geometric shortening
//! `-s |theta|^2 / 2` of the journal's axial position, which the linear model drops by design
//! (it is second order in q, not a base-rotation term). Damping per bearing is proportional to
//! its stiffness (axial zeta about 0.02), for the same reason.
//!
//! Tolerance: what remains between the model and the reference are the terms of higher order
//! in the base amplitude that the linear model drops (linearised base and tilt kinematics);
//! measured 2.2e-3 of the peak |z| at th0 = 0.02 and 5.4e-4 at th0 = 0.01, falling as th0^2.
//! The test allows 2e-2 at th0 = 0.02 and checks that the error falls by more than 3 when th0
//! is halved. Dropping D_b and K_b changes z by O(1) relative, independent of th0 (measured
//! 0.735 of the peak at both amplitudes); the test requires the dropped variant to be off by
//! more than 10x the tolerance (0.2). Lateral x is first order and must agree for both
//! variants to 2e-2 (measured 1.8e-3 and 1.9e-3).
//!
//! Checked by breaking the model: halving D_b gives a z error of 0.29, flipping the sign of the
//! `[a]x` part of K_b 0.66; both fail. Not resolved: the `[w]x [w]x` part of K_b, a change of
//! the lateral stiffness by `m w_y^2 / K ~ 6e-5` here (it acts on z only at third order);
//! flipping its sign passes.
//!
//! Not covered, found with this simulation: with the paper's equal axial stiffnesses
//! (`sum k_axial s = 0.34e8 N`) the journal's axial shortening gives the reference an axial
//! load of the same order as the second-order terms, which the linear model lacks: z is then
//! 0.91 of its peak off at this setting, with or without D_b and K_b.

use std::f64::consts::PI;
use whirl_core::solver::{integrate, Sampler};
use whirl_core::{BaseDof, Excitation, Model};
use whirl_models::{BaseHarmonic, RigidRotor, RigidRotorConfig};
use whirl_solvers::Rk4Params;

const MASS: f64 = 5670.0;
const IDD: f64 = 3550.0;
const IPD: f64 = 7100.0;
const SPEED_RPM: f64 = 1000.0;
const LL: f64 = 0.33;
const LR: f64 = 0.67;
const K_LATERAL: f64 = 1e8;
/// Axial stiffness per bearing, split so that `sum k_axial s = 0` (see the module doc).
const K_AXIAL: [f64; 2] = [2e8 * LR, 2e8 * LL];
/// Damping per unit stiffness (s): c = BETA k, axial zeta = BETA sqrt(2e8 / m) / 2 ~ 0.019.
const BETA: f64 = 2e-4;
const FB_HZ: f64 = 12.0;
const T_END: f64 = 2.0;
const DT: f64 = 2e-5;
const SAMPLE: f64 = 1e-3;

/// The bearings: signed position s, diagonal stiffness (x, y, z) in base axes.
fn bearings() -> [(f64, [f64; 3]); 2] {
    [
        (-LL, [K_LATERAL, K_LATERAL, K_AXIAL[0]]),
        (LR, [K_LATERAL, K_LATERAL, K_AXIAL[1]]),
    ]
}

fn model(th0: f64) -> RigidRotor {
    let [(sl, kl), (sr, kr)] = bearings();
    let src = format!(
        r#"
        mass = {MASS:e}
        diametral_inertia = {IDD:e}
        polar_inertia = {IPD:e}
        center_of_mass = [0.0, 0.0, {LL:e}]
        speed_rpm = {SPEED_RPM:e}
        [[bearings]]
        name = "left"
        position = {sl:e}
        law = {{ type = "linear", k = [{:e}, {:e}, {:e}], c = [{:e}, {:e}, {:e}] }}
        [[bearings]]
        name = "right"
        position = {sr:e}
        law = {{ type = "linear", k = [{:e}, {:e}, {:e}], c = [{:e}, {:e}, {:e}] }}
        "#,
        kl[0],
        kl[1],
        kl[2],
        BETA * kl[0],
        BETA * kl[1],
        BETA * kl[2],
        kr[0],
        kr[1],
        kr[2],
        BETA * kr[0],
        BETA * kr[1],
        BETA * kr[2],
    );
    let cfg: RigidRotorConfig = toml::from_str(&src).unwrap();
    let base: Box<dyn Excitation> = Box::new(BaseHarmonic {
        motion: BaseDof::RotationY,
        amplitude: th0,
        frequency_ratio: None,
        frequency_hz: Some(FB_HZ),
        frequency_rpm: None,
        phase: 0.0,
    });
    RigidRotor::new(&cfg, &[base]).unwrap()
}

/// The model's displacement history `q(t)` on the sample grid, from rest relative to the base.
fn model_history(model: &dyn Model) -> Vec<[f64; 5]> {
    let mut sampler = Sampler::uniform(0.0, T_END, SAMPLE);
    integrate(
        &Rk4Params::new(1e-4),
        model,
        0.0,
        &[0.0; 10],
        T_END,
        &mut [&mut sampler],
    )
    .unwrap();
    sampler
        .states
        .iter()
        .map(|s| [s[0], s[1], s[2], s[3], s[4]])
        .collect()
}

// ---- The reference: a rigid body in inertial axes (no code shared with the model). ----

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(k: f64, a: V3) -> V3 {
    [k * a[0], k * a[1], k * a[2]]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn mul(m: &M3, v: V3) -> V3 {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}
fn mul_t(m: &M3, v: V3) -> V3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// Rotation matrix (body to inertial) of the quaternion `[w, x, y, z]`, normalised first.
fn rotation(q: &[f64]) -> M3 {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let (w, x, y, z) = (q[0] / n, q[1] / n, q[2] / n, q[3] / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// The exact base pose about Y: rotation angle, rate.
fn base_pose(t: f64, th0: f64) -> (M3, f64) {
    let wb = 2.0 * PI * FB_HZ;
    let th = th0 * (wb * t).sin();
    let (s, c) = th.sin_cos();
    (
        [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        th0 * wb * (wb * t).cos(),
    )
}

/// State: P (3), V (3), quaternion (4), body angular velocity (3).
fn rigid_body_rhs(t: f64, th0: f64, x: &[f64; 13], dx: &mut [f64; 13]) {
    let (rb, thd) = base_pose(t, th0);
    // Base angular velocity: about the fixed Y axis, the same in base and inertial axes.
    let wbase = [0.0, thd, 0.0];
    let p = [x[0], x[1], x[2]];
    let v = [x[3], x[4], x[5]];
    let r = rotation(&x[6..10]);
    let om_body = [x[10], x[11], x[12]];
    let om = mul(&r, om_body);
    let r0 = [0.0, 0.0, LL];
    let (mut force, mut torque) = ([0.0; 3], [0.0; 3]);
    for (s, k) in bearings() {
        let arm = mul(&r, [0.0, 0.0, s]);
        let journal = add(p, arm);
        let housing = mul(&rb, add(r0, [0.0, 0.0, s]));
        let journal_v = add(v, cross(om, arm));
        let housing_v = cross(wbase, housing);
        // Deflection and its rate as seen from the base, in base axes.
        let d = mul_t(&rb, sub(journal, housing));
        let dd = sub(mul_t(&rb, sub(journal_v, housing_v)), cross(wbase, d));
        let f_base = [
            -k[0] * (d[0] + BETA * dd[0]),
            -k[1] * (d[1] + BETA * dd[1]),
            -k[2] * (d[2] + BETA * dd[2]),
        ];
        let f = mul(&rb, f_base);
        force = add(force, f);
        torque = add(torque, cross(arm, f));
    }
    let tau = mul_t(&r, torque);
    let inertia = [IDD, IDD, IPD];
    let h = [
        inertia[0] * om_body[0],
        inertia[1] * om_body[1],
        inertia[2] * om_body[2],
    ];
    let gyro = cross(om_body, h);
    let acc = scale(1.0 / MASS, force);
    dx[..3].copy_from_slice(&v);
    dx[3..6].copy_from_slice(&acc);
    // q' = q (0, w_body) / 2.
    let (qw, qx, qy, qz) = (x[6], x[7], x[8], x[9]);
    let (a, b, c) = (om_body[0], om_body[1], om_body[2]);
    dx[6] = 0.5 * (-qx * a - qy * b - qz * c);
    dx[7] = 0.5 * (qw * a + qy * c - qz * b);
    dx[8] = 0.5 * (qw * b - qx * c + qz * a);
    dx[9] = 0.5 * (qw * c + qx * b - qy * a);
    for i in 0..3 {
        dx[10 + i] = (tau[i] - gyro[i]) / inertia[i];
    }
}

/// The reference history: `[x, y, z]` of the disk relative to the base (base axes) on the
/// sample grid, from the disk at rest relative to the base at t = 0 (the base then has the
/// angle 0 and the rate th0 wb).
fn rigid_body_history(th0: f64) -> Vec<[f64; 3]> {
    let omega = SPEED_RPM * 2.0 * PI / 60.0;
    let (_, thd0) = base_pose(0.0, th0);
    let r0 = [0.0, 0.0, LL];
    let v0 = cross([0.0, thd0, 0.0], r0);
    let mut x = [
        r0[0], r0[1], r0[2], v0[0], v0[1], v0[2], 1.0, 0.0, 0.0, 0.0, 0.0, thd0, omega,
    ];
    let per_sample = (SAMPLE / DT).round() as usize;
    let n = (T_END / SAMPLE).round() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; 13], [0.0; 13], [0.0; 13], [0.0; 13]);
    let mut t = 0.0;
    for i in 0..n {
        if i > 0 {
            for _ in 0..per_sample {
                let mut y = x;
                rigid_body_rhs(t, th0, &x, &mut k1);
                (0..13).for_each(|j| y[j] = x[j] + 0.5 * DT * k1[j]);
                rigid_body_rhs(t + 0.5 * DT, th0, &y, &mut k2);
                (0..13).for_each(|j| y[j] = x[j] + 0.5 * DT * k2[j]);
                rigid_body_rhs(t + 0.5 * DT, th0, &y, &mut k3);
                (0..13).for_each(|j| y[j] = x[j] + DT * k3[j]);
                rigid_body_rhs(t + DT, th0, &y, &mut k4);
                (0..13)
                    .for_each(|j| x[j] += DT / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
                let n = (x[6..10].iter().map(|v| v * v).sum::<f64>()).sqrt();
                x[6..10].iter_mut().for_each(|v| *v /= n);
                t += DT;
            }
            t = i as f64 * SAMPLE;
        }
        let (rb, _) = base_pose(t, th0);
        out.push(sub(mul_t(&rb, [x[0], x[1], x[2]]), r0));
    }
    out
}

/// max |a - b| / max |b| over the grid, for component `c` (every value finite: `f64::max`
/// would skip a NaN).
fn relative_error(a: &[[f64; 5]], b: &[[f64; 3]], c: usize) -> f64 {
    assert!(a
        .iter()
        .flatten()
        .chain(b.iter().flatten())
        .all(|v| v.is_finite()));
    let diff = a
        .iter()
        .zip(b)
        .map(|(a, b)| (a[c] - b[c]).abs())
        .fold(0.0, f64::max);
    let peak = b.iter().map(|b| b[c].abs()).fold(0.0, f64::max);
    diff / peak
}

/// Relative errors of whirl's model against the reference at base amplitude `th0`:
/// `(z with D_b and K_b, z without, x with, x without)`.
fn errors(th0: f64) -> [f64; 4] {
    let full = model(th0);
    assert!(!full.is_time_invariant());
    let dropped = full.time_invariant_part();
    assert!(dropped.is_time_invariant());
    let reference = rigid_body_history(th0);
    let with_terms = model_history(&full);
    let without = model_history(dropped.as_ref());
    assert_eq!(with_terms.len(), reference.len());
    let peak_z = reference.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    let peak_x = reference.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
    let e = [
        relative_error(&with_terms, &reference, 2),
        relative_error(&without, &reference, 2),
        relative_error(&with_terms, &reference, 0),
        relative_error(&without, &reference, 0),
    ];
    println!(
        "th0 = {th0}: peak |x| {peak_x:.3e} m, peak |z| {peak_z:.3e} m; z off by {:.3e} with \
         D_b, K_b, {:.3e} without; x off by {:.3e} with, {:.3e} without",
        e[0], e[1], e[2], e[3]
    );
    e
}

#[test]
fn second_order_base_rotation_terms_match_a_rigid_body_simulation() {
    const TOL: f64 = 2e-2;
    let [ez, ez_dropped, ex, ex_dropped] = errors(0.02);
    assert!(ez <= TOL, "z with D_b, K_b off by {ez:.3e} > {TOL}");
    assert!(
        ez_dropped > 10.0 * TOL,
        "z without D_b, K_b off by only {ez_dropped:.3e}: the test does not resolve them"
    );
    assert!(ex <= TOL, "x with D_b, K_b off by {ex:.3e} > {TOL}");
    assert!(
        ex_dropped <= TOL,
        "x without D_b, K_b off by {ex_dropped:.3e} > {TOL}"
    );
    // Half the amplitude: the remaining error is of higher order (it falls as th0^2, a factor
    // 4), while a wrong or missing second-order term leaves a relative error in z that does not
    // fall with th0 (dropping both stays at the same relative error).
    let [ez_half, ez_dropped_half, _, _] = errors(0.01);
    assert!(
        ez / ez_half > 3.0,
        "z error {ez_half:.3e} at th0 = 0.01 vs {ez:.3e} at 0.02: not of higher order"
    );
    assert!(
        (ez_dropped_half / ez_dropped - 1.0).abs() < 0.05,
        "dropped-terms error {ez_dropped_half:.3e} vs {ez_dropped:.3e}"
    );
}
