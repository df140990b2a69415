//! The FE rotor against ROSS 2.3 (issue 14 checks; issue 15's unbalance response against ROSS's
//! `run_unbalance_response`): `ross.rotor_example()` and a hollow stepped rotor with three disks
//! and cross-coupled damped bearings, on the same meshes. The ROSS side is
//! `validation/data/ross/ross_reference.py` (its numbers in `rotor_example.json` and
//! `stepped_rotor.json`, its conventions in `validation/data/ross/README.md`); whirl's side is
//! built from `examples/fe_ross_rotor_example.toml` and `examples/fe_stepped_rotor.toml` and
//! goes through the library: `campbell::modes` for frequencies, log decrements and whirl,
//! `campbell::mode_shapes` for the eigenvectors,
//! `Rotor::unbalance_load_into` and `LinearMatrices::solve` for the unbalance response, and the
//! `unbalance_response` analysis (issue 15) with a probe at every node.
//!
//! Both use the same element (Timoshenko with shear, rotary inertia and gyroscopics, Cowper's
//! shear coefficient), so the tolerances are round-off bounds, not modelling ones: 1e-6
//! relative on frequencies, log decrements and complex unbalance amplitudes, MAC > 0.999 (the
//! issue's bounds; the measured differences are printed with `--nocapture`).

use serde_json::Value;
use std::f64::consts::PI;
use whirl_core::analysis::campbell::{mode_shapes, modes, CampbellParams, Whirl};
use whirl_core::analysis::harmonic::LinearMatrices;
use whirl_core::analysis::unbalance::unbalance_response;
use whirl_core::{units, Model};
use whirl_validation::fe_ross;

fn model_of(example: &str) -> Box<dyn Model> {
    fe_ross::model(example).unwrap_or_else(|e| panic!("examples/{example}: {e}"))
}

fn reference(name: &str) -> Value {
    let path = format!("{}/data/ross/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn complex(v: &Value) -> Vec<(f64, f64)> {
    floats(&v["re"]).into_iter().zip(floats(&v["im"])).collect()
}

/// ROSS's log decrement from a damping ratio: `2 pi zeta / sqrt(1 - zeta^2)` (run_modal).
fn log_dec(zeta: f64) -> f64 {
    2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt()
}

/// The lateral DOFs of every FE node in ROSS's order (x, y, theta_x = alpha, theta_y = beta),
/// checking that the nodes sit where ROSS's do.
fn lateral_dofs(model: &dyn Model, ross: &Value) -> Vec<usize> {
    let line = model.rotor().expect("a rotor").shaft_line();
    let z_ross = floats(&ross["rotor"]["nodes_pos_m"]);
    assert_eq!(line.len(), z_ross.len(), "FE nodes vs ROSS nodes");
    let mut dofs = Vec::with_capacity(4 * line.len());
    for (s, z) in line.iter().zip(&z_ross) {
        assert!((s.z - z).abs() <= 1e-12, "node at z = {} vs ROSS {z}", s.z);
        let (tx, ty) = s.tilt.expect("FE nodes have tilts");
        dofs.extend([s.x, s.y, tx, ty]);
    }
    dofs
}

/// The lateral modes at each reference speed: damped natural frequency and log decrement to
/// 1e-6 relative (absolute 1e-9 on the log decrement: rotor_example is undamped and ROSS's log
/// decs there are round-off, |log dec| < 1e-11), and the whirl direction where ROSS gives one
/// (Forward or Backward at every node, speed > 0).
fn check_modes(example: &str, json: &str) {
    let ross = reference(json);
    let base = model_of(example);
    let params = CampbellParams::default();
    let (mut worst_f, mut worst_ld, mut whirl_checked) = (0.0f64, 0.0f64, 0);
    for entry in ross["modal"].as_array().unwrap() {
        let rpm = entry["speed_rpm"].as_f64().unwrap();
        let model = base.at_speed(units::rpm_to_rad_s(rpm));
        let ours = modes(model.as_ref(), &params).unwrap();
        let f_r = floats(&entry["lateral"]["frequency_hz"]);
        let ld_r = floats(&entry["lateral"]["log_dec"]);
        let whirl_r = entry["lateral"]["whirl"].as_array().unwrap();
        assert!(
            ours.len() >= f_r.len(),
            "{example} at {rpm} rpm: {} modes, ROSS {}",
            ours.len(),
            f_r.len()
        );
        for (i, m) in ours.iter().take(f_r.len()).enumerate() {
            let rel = (m.frequency_hz - f_r[i]).abs() / f_r[i];
            worst_f = worst_f.max(rel);
            assert!(
                rel <= 1e-6,
                "{example} at {rpm} rpm, lateral mode {}: {} Hz, ROSS {} Hz (relative {rel:.2e})",
                i + 1,
                m.frequency_hz,
                f_r[i]
            );
            let ld = m.log_dec;
            assert!((ld - log_dec(m.damping_ratio)).abs() <= 1e-12 * ld.abs().max(1.0));
            let err = (ld - ld_r[i]).abs();
            worst_ld = worst_ld.max(err / ld_r[i].abs().max(1e-3));
            assert!(
                err <= 1e-6 * ld_r[i].abs() + 1e-9,
                "{example} at {rpm} rpm, lateral mode {}: log dec {ld}, ROSS {} (difference {err:.2e})",
                i + 1,
                ld_r[i]
            );
            let expected = match (rpm > 0.0, whirl_r[i].as_str().unwrap()) {
                (true, "Forward") => Some(Whirl::Forward),
                (true, "Backward") => Some(Whirl::Backward),
                _ => None,
            };
            if let Some(w) = expected {
                whirl_checked += 1;
                assert_eq!(
                    m.whirl,
                    w,
                    "{example} at {rpm} rpm, lateral mode {} ({} Hz): whirl ratio {}",
                    i + 1,
                    m.frequency_hz,
                    m.whirl_ratio
                );
            }
        }
    }
    println!(
        "{example}: worst frequency difference {worst_f:.2e} (relative), worst log dec difference {worst_ld:.2e}, {whirl_checked} whirl directions checked"
    );
    assert!(whirl_checked > 0);
}

#[test]
fn rotor_example_modes_match_ross() {
    check_modes(fe_ross::ROTOR_EXAMPLE, "rotor_example.json");
}

#[test]
fn stepped_rotor_modes_match_ross() {
    check_modes(fe_ross::STEPPED_ROTOR, "stepped_rotor.json");
}

/// `|u^H v|^2 / (u^H u v^H v)`.
fn mac(u: &[(f64, f64)], v: &[(f64, f64)]) -> f64 {
    let (mut re, mut im, mut uu, mut vv) = (0.0, 0.0, 0.0, 0.0);
    for (a, b) in u.iter().zip(v) {
        // conj(a) b
        re += a.0 * b.0 + a.1 * b.1;
        im += a.0 * b.1 - a.1 * b.0;
        uu += a.0 * a.0 + a.1 * a.1;
        vv += b.0 * b.0 + b.1 * b.1;
    }
    (re * re + im * im) / (uu * vv)
}

/// The first 8 lateral mode shapes at 0 and 3000 rpm: MAC > 0.999 against ROSS's complex
/// shapes (x, y, theta_x, theta_y at every node), the same mode by frequency.
fn check_shapes(example: &str, json: &str) {
    let ross = reference(json);
    let base = model_of(example);
    let dofs = lateral_dofs(base.as_ref(), &ross);
    let mut worst = 1.0f64;
    let mut checked = 0;
    for entry in ross["modal"].as_array().unwrap() {
        let Some(shapes) = entry.get("shapes") else {
            continue;
        };
        let rpm = entry["speed_rpm"].as_f64().unwrap();
        let model = base.at_speed(units::rpm_to_rad_s(rpm));
        let ours = mode_shapes(model.as_ref(), &CampbellParams::default()).unwrap();
        for (i, shape) in shapes.as_array().unwrap().iter().enumerate() {
            let f_r = shape["frequency_hz"].as_f64().unwrap();
            let f = ours[i].mode.frequency_hz;
            assert!(
                (f - f_r).abs() <= 1e-6 * f_r,
                "{example} at {rpm} rpm, mode {}: {f} Hz, ROSS {f_r} Hz",
                i + 1
            );
            let v = &ours[i].shape;
            let ours_lat: Vec<(f64, f64)> = dofs.iter().map(|&d| (v[d].re, v[d].im)).collect();
            let theirs = complex(&shape["lateral_vector"]);
            let m = mac(&ours_lat, &theirs);
            worst = worst.min(m);
            checked += 1;
            assert!(
                m > 0.999,
                "{example} at {rpm} rpm, mode {} ({f_r} Hz): MAC {m}",
                i + 1
            );
        }
    }
    println!(
        "{example}: {checked} shapes, lowest MAC {worst:.15} (1 - MAC = {:.2e})",
        1.0 - worst
    );
    assert_eq!(checked, 16);
}

#[test]
fn rotor_example_mode_shapes_match_ross() {
    check_shapes(fe_ross::ROTOR_EXAMPLE, "rotor_example.json");
}

#[test]
fn stepped_rotor_mode_shapes_match_ross() {
    check_shapes(fe_ross::STEPPED_ROTOR, "stepped_rotor.json");
}

/// The unbalance response over 0..10000 rpm (101 speeds) at every node, x and y: the complex
/// amplitude `X = q_c - i q_s` (so that `d(t) = Re(X e^{i Omega t}) = |X| cos(Omega t - lag)`)
/// against ROSS's `forced_resp`, to 1e-6 of |X| (entries below 1e-6 of the speed's largest
/// are compared to 1e-12 of it: round-off in a sum near a node of the shape); then amplitude
/// (relative 1e-6) and phase lag (1e-6 rad) where |X| is at least 1e-3 of the largest, and
/// ROSS's own probe phase (`data_phase`, 360 - mod(arg X, 360)) at the first unbalance node.
fn check_unbalance(example: &str, json: &str) {
    let ross = reference(json);
    let base = model_of(example);
    let dofs = lateral_dofs(base.as_ref(), &ross);
    let n = base.ndof();
    let resp = &ross["unbalance_response"];
    let speeds = floats(&resp["speeds_rpm"]);
    let nodes = ross["rotor"]["nodes"].as_array().unwrap().len();
    let series: Vec<[Vec<(f64, f64)>; 2]> = (0..nodes)
        .map(|k| {
            let e = &resp["nodes"][k.to_string()];
            [complex(&e["x"]), complex(&e["y"])]
        })
        .collect();
    let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
    let (mut worst_x, mut worst_amp, mut worst_phase) = (0.0f64, 0.0f64, 0.0f64);
    let probe_node = ross["unbalance_response"]["ross_probe_check"]["node"]
        .as_u64()
        .unwrap() as usize;
    let ross_probe = floats(&resp["ross_probe_check"]["ross_phase_deg"]);
    for (s, &rpm) in speeds.iter().enumerate() {
        let w = units::rpm_to_rad_s(rpm);
        let model = base.at_speed(w);
        let has = model
            .rotor()
            .unwrap()
            .unbalance_load_into(w, &mut fc, &mut fs);
        assert!(has, "{example} has an unbalance");
        let (qc, qs) = LinearMatrices::of(model.as_ref())
            .solve(w, &fc, &fs)
            .unwrap();
        let scale = series
            .iter()
            .flat_map(|xy| xy.iter().map(|v| v[s].0.hypot(v[s].1)))
            .fold(0.0, f64::max);
        for (k, xy) in series.iter().enumerate() {
            for (d, v) in xy.iter().enumerate() {
                let dof = dofs[4 * k + d];
                let ours = (qc[dof], -qs[dof]);
                let theirs = v[s];
                let mag = theirs.0.hypot(theirs.1);
                let err = (ours.0 - theirs.0).hypot(ours.1 - theirs.1);
                let tol = if mag >= 1e-6 * scale {
                    1e-6 * mag
                } else {
                    1e-12 * scale
                };
                if scale > 0.0 {
                    worst_x = worst_x.max(err / mag.max(1e-6 * scale));
                }
                assert!(
                    err <= tol,
                    "{example} at {rpm} rpm, node {k} {}: X = {ours:?}, ROSS {theirs:?} (|difference| {err:.3e}, tolerance {tol:.3e})",
                    ["x", "y"][d]
                );
                if mag >= 1e-3 * scale && scale > 0.0 {
                    let amp = ours.0.hypot(ours.1);
                    worst_amp = worst_amp.max((amp - mag).abs() / mag);
                    let lag = (-ours.1.atan2(ours.0)).rem_euclid(2.0 * PI);
                    let lag_r = (-theirs.1.atan2(theirs.0)).rem_euclid(2.0 * PI);
                    let mut dphi = (lag - lag_r).abs();
                    dphi = dphi.min(2.0 * PI - dphi);
                    worst_phase = worst_phase.max(dphi);
                    assert!((amp - mag).abs() <= 1e-6 * mag);
                    assert!(dphi <= 1e-6, "{example} at {rpm} rpm: lag {lag} vs {lag_r}");
                    if k == probe_node && d == 0 {
                        // ROSS's reported phase is the same lag, in (0, 360].
                        let p = ross_probe[s].to_radians().rem_euclid(2.0 * PI);
                        let mut dp = (lag - p).abs();
                        dp = dp.min(2.0 * PI - dp);
                        assert!(
                            dp <= 1e-6,
                            "{example} at {rpm} rpm: lag {lag}, ROSS data_phase {p}"
                        );
                    }
                }
            }
        }
    }
    println!(
        "{example}: {} speeds, worst |X - X_ross| / |X_ross| {worst_x:.2e}, amplitude {worst_amp:.2e}, phase {worst_phase:.2e} rad",
        speeds.len()
    );
}

#[test]
fn rotor_example_unbalance_response_matches_ross() {
    check_unbalance(fe_ross::ROTOR_EXAMPLE, "rotor_example.json");
}

#[test]
fn stepped_rotor_unbalance_response_matches_ross() {
    check_unbalance(fe_ross::STEPPED_ROTOR, "stepped_rotor.json");
}

/// Issue 15's check: the `unbalance_response` analysis (core/src/analysis/unbalance.rs) with a
/// probe at every node against ROSS's `run_unbalance_response`: amplitude to 1e-6 relative and
/// phase lag to 1e-6 rad wherever the amplitude is at least 1e-3 of the speed's largest (below
/// it, the amplitude to 1e-9 of the largest), and the phase lag equal to ROSS's own reported
/// phase (`data_phase`) at the first unbalance node. Speed 0 (no unbalance force; ROSS gives 0
/// and the analysis the static limit of the phase) is compared by amplitude only.
fn check_unbalance_analysis(example: &str, json: &str) {
    let ross = reference(json);
    let nodes = ross["rotor"]["nodes"].as_array().unwrap().len();
    let model = fe_ross::model_with_node_probes(example, nodes)
        .unwrap_or_else(|e| panic!("examples/{example}: {e}"));
    let resp = &ross["unbalance_response"];
    let rpm = floats(&resp["speeds_rpm"]);
    let speeds: Vec<f64> = rpm.iter().map(|&r| units::rpm_to_rad_s(r)).collect();
    let ours = unbalance_response(model.as_ref(), &speeds).unwrap();
    let probe_node = resp["ross_probe_check"]["node"].as_u64().unwrap() as usize;
    let ross_probe = floats(&resp["ross_probe_check"]["ross_phase_deg"]);
    let (mut worst_amp, mut worst_phase, mut compared) = (0.0f64, 0.0f64, 0);
    for k in 0..nodes {
        let p = ours
            .points
            .iter()
            .position(|n| *n == format!("n{k}"))
            .unwrap_or_else(|| panic!("no output point n{k} in {:?}", ours.points));
        for (d, dir) in ["x", "y"].iter().enumerate() {
            let amp_r = floats(&resp["nodes"][k.to_string()][dir]["amp_m"]);
            let lag_r = floats(&resp["nodes"][k.to_string()][dir]["phase_lag_deg"]);
            for s in 0..speeds.len() {
                let scale = (0..nodes)
                    .flat_map(|j| {
                        ["x", "y"].map(|e| {
                            resp["nodes"][j.to_string()][e]["amp_m"][s]
                                .as_f64()
                                .unwrap()
                        })
                    })
                    .fold(0.0, f64::max);
                let ph = if d == 0 {
                    ours.response[s][p].x
                } else {
                    ours.response[s][p].y
                };
                let err = (ph.amplitude - amp_r[s]).abs();
                if amp_r[s] >= 1e-3 * scale && s > 0 {
                    worst_amp = worst_amp.max(err / amp_r[s]);
                    assert!(
                        err <= 1e-6 * amp_r[s],
                        "{example} at {} rpm, n{k} {dir}: amplitude {}, ROSS {}",
                        rpm[s],
                        ph.amplitude,
                        amp_r[s]
                    );
                    let mut dphi = (ph.phase_deg - lag_r[s]).abs().to_radians();
                    dphi = dphi.min(2.0 * PI - dphi);
                    worst_phase = worst_phase.max(dphi);
                    assert!(
                        dphi <= 1e-6,
                        "{example} at {} rpm, n{k} {dir}: phase {} deg, ROSS {} deg",
                        rpm[s],
                        ph.phase_deg,
                        lag_r[s]
                    );
                    if k == probe_node && d == 0 {
                        let mut dp = (ph.phase_deg - ross_probe[s]).abs().to_radians();
                        dp = dp.min(2.0 * PI - dp);
                        assert!(
                            dp <= 1e-6,
                            "ROSS data_phase {} vs {}",
                            ross_probe[s],
                            ph.phase_deg
                        );
                    }
                    compared += 1;
                } else {
                    assert!(
                        err <= 1e-9 * scale.max(f64::MIN_POSITIVE),
                        "{example} at {} rpm, n{k} {dir}: amplitude {}, ROSS {}",
                        rpm[s],
                        ph.amplitude,
                        amp_r[s]
                    );
                }
            }
        }
    }
    println!(
        "{example} unbalance_response analysis: {compared} amplitudes and phases, worst amplitude {worst_amp:.2e} (relative), worst phase {worst_phase:.2e} rad"
    );
    assert!(compared > 1000);
}

#[test]
fn rotor_example_unbalance_analysis_matches_ross() {
    check_unbalance_analysis(fe_ross::ROTOR_EXAMPLE, "rotor_example.json");
}

#[test]
fn stepped_rotor_unbalance_analysis_matches_ross() {
    check_unbalance_analysis(fe_ross::STEPPED_ROTOR, "stepped_rotor.json");
}
