//! Random base motion (issue 16 item 2; docs/random.md): for the paper's Table 1 rotor
//! (damping ratio raised to 0.05, at rest) under a Kanai-Tajimi base acceleration along Xb, the
//! RMS displacement of the disk and the bearings from the response PSD (`G_y = |H|^2 G_a`
//! through the frequency response functions, trapezoidal rule on a 0.005 Hz grid) equals the
//! Monte Carlo estimate over 24 seeded time responses (rk4, 1 ms, records [0.6, 2.6] s) within 3
//! standard errors of the estimator (its standard error from the per-seed spread). The same
//! check rejects a PSD off by the one-/two-sided factor 2, so it can fail.
//!
//! Two channels with a velocity part, the loads `k x + c x'` of a damped bearing at each
//! bearing (k = 1e8 N/m, c = 5e6 N s/m: `c w / k` is 0.8 at the 2.5 Hz ground frequency, 9 at
//! the 30 Hz modes): their PSD is `(k^2 + w^2 c^2) G_x` at every grid point (to 1e-12), the
//! Monte Carlo (which reads the recorded velocities) agrees with it within 3 standard errors,
//! and rejects the spring part `k x` alone (measured: 1.54e4 N RMS against 4.3e3 N).

use whirl_core::analysis::random::{monte_carlo, response_psd, rms_estimate, Channel};
use whirl_core::solver::time_response::TimeResponseParams;
use whirl_core::{build_model, Excitation, HarmonicMotion, Model, ModelConfig};

const MODEL: &str = r#"
type = "rigid_rotor"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
center_of_mass = [0.0, 0.0, 0.33]
speed_rpm = 0.0
damping_ratio = 0.05
bearings = [
  { name = "left", position = -0.33, law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] } },
  { name = "right", position = 0.67, law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] } },
]
"#;

const EXCITATION: &str = r#"
type = "base_random"
motion = "translation_x"
spectrum = "kanai_tajimi"
rms_acceleration = 1.0
ground_frequency_hz = 2.5
ground_damping = 0.6
frequency_min_hz = 0.2
frequency_max_hz = 60.0
frequency_count = 400
"#;

fn unit(h: HarmonicMotion) -> Box<dyn Excitation> {
    Box::new(whirl_models::BaseHarmonic {
        motion: h.dof,
        amplitude: h.amplitude,
        frequency_ratio: None,
        frequency_hz: Some(h.omega / std::f64::consts::TAU),
        frequency_rpm: None,
        phase: h.phase,
    })
}

#[test]
fn response_psd_rms_equals_the_monte_carlo_estimate() {
    let _ = whirl_solvers::ensure_linked();
    let config: Box<dyn ModelConfig> = toml::from_str(MODEL).unwrap();
    let excitation: Box<dyn Excitation> = toml::from_str(EXCITATION).unwrap();
    let model = build_model(config.as_ref(), std::slice::from_ref(&excitation)).unwrap();
    assert!(model.is_linear() && model.is_time_invariant());
    let points = whirl_core::reported_points(model.as_ref());
    let mut channels: Vec<Channel> = points
        .iter()
        .map(|p| Channel::of_rows(p.name.clone(), vec![p.x_row.clone()]))
        .collect();
    assert_eq!(channels.len(), 3, "disk, left, right");
    let (kb, cb) = (1.0e8, 5.0e6);
    let scaled = |row: &[f64], s: f64| row.iter().map(|v| s * v).collect::<Vec<f64>>();
    for p in &points[1..] {
        channels.push(Channel {
            name: format!("fx_{}", p.name),
            rows: vec![scaled(&p.x_row, kb)],
            velocity_rows: vec![scaled(&p.x_row, cb)],
        });
    }

    // The PSD side: a 0.005 Hz grid over the band (the modes' half-power bandwidths are 2 Hz).
    let (lo, hi) = (0.2 * std::f64::consts::TAU, 60.0 * std::f64::consts::TAU);
    let n = 11_960;
    let omega: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let psd = response_psd(
        model.as_ref(),
        excitation.as_ref(),
        &unit,
        &channels,
        &omega,
    )
    .unwrap();
    let input_rms = whirl_core::analysis::random::trapezoid(&omega, &psd.input).sqrt();
    assert!((input_rms - 1.0).abs() < 1e-4, "input rms {input_rms}");
    // The load channels: |k + i w c|^2 times the displacement's PSD.
    for (j, x) in [(3, 1), (4, 2)] {
        for (i, w) in omega.iter().enumerate() {
            let want = (kb * kb + w * w * cb * cb) * psd.psd[x][i];
            let got = psd.psd[j][i];
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "{} at {w} rad/s: {got} vs {want}",
                channels[j].name
            );
        }
    }

    // The Monte Carlo side.
    let params: TimeResponseParams = toml::from_str(
        r#"
t_end = 2.6
output_from = 0.6
output_step = 2.0e-3
solver = { type = "rk4", step = 1.0e-3 }
"#,
    )
    .unwrap();
    let build = |seed: u64| -> whirl_core::Result<Box<dyn Model>> {
        let e = excitation.with_seed(seed).unwrap();
        build_model(config.as_ref(), &[e])
    };
    let seeds: Vec<u64> = (1000..1024).collect();
    let runs = monte_carlo(&build, &seeds, &params, &channels, &Default::default()).unwrap();
    for (k, c) in channels.iter().enumerate() {
        let per_seed: Vec<f64> = runs.iter().map(|r| r.rms[k]).collect();
        let (mc, se) = rms_estimate(&per_seed);
        let p = psd.rms[k];
        let u = if c.name.starts_with("fx_") { "N" } else { "m" };
        println!(
            "{}: PSD rms {p:.5e} {u}, Monte Carlo {mc:.5e} +- {se:.2e} {u} ({:+.2} standard errors)",
            c.name,
            (mc - p) / se
        );
        // A meaningful standard error: a few percent of the RMS.
        assert!(se < 0.06 * mc, "{}: standard error {se} of {mc}", c.name);
        assert!(
            (mc - p).abs() < 3.0 * se,
            "{}: Monte Carlo {mc} +- {se}, PSD {p}",
            c.name
        );
        // A PSD off by the one-/two-sided factor 2 is rejected.
        assert!(
            (mc - p * 2f64.sqrt()).abs() > 3.0 * se && (mc - p / 2f64.sqrt()).abs() > 3.0 * se,
            "{}: the check would not see a factor 2 in the PSD",
            c.name
        );
        // The damping part is seen: the spring part alone is rejected.
        if c.name.starts_with("fx_") {
            let spring = kb * psd.rms[k - 2];
            assert!(
                (mc - spring).abs() > 3.0 * se,
                "{}: the check would not see the damping force ({mc} vs k x {spring})",
                c.name
            );
        }
        // The peaks exceed the RMS (a peak factor of 2 to 5 for a Gaussian record).
        let peak: f64 = runs.iter().map(|r| r.peak[k]).sum::<f64>() / runs.len() as f64;
        assert!(
            peak > 2.0 * mc && peak < 5.0 * mc,
            "{}: peak {peak}",
            c.name
        );
    }
}
