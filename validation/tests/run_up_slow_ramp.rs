//! The slow-ramp limit of a run-up: on the paper's rigid rotor (Table 1, El-Saeidy & Sticher
//! 2010, with zeta = 0.05 by the paper's damping rule and its gyroscopic term following the
//! speed), a run-up from 1000 to 2500 rpm at 0.68 rad/s^2 through the forward critical near
//! 1760 rpm (kappa = zeta sqrt(pi / eta) ~ 20, eta = alpha / omega_c^2 ~ 2e-5) tracked at 1x
//! (8-revolution windows) gives the steady unbalance response (unbalance_response's
//! `UnbalanceSolver`, the same phase convention) at the window's mean speed:
//!
//! - amplitude within 0.5 % of the steady peak at every window (measured 0.13 %: the
//!   quasi-static lag of the envelope, a speed shift of about alpha / (zeta omega_c) = 0.07
//!   rad/s against a half-power band of 2 zeta omega_c = 18 rad/s);
//! - phase lag within 0.5 degrees wherever the amplitude exceeds 10 % of the peak (measured
//!   0.12 degrees);
//! - the tracked peak's speed within 0.5 % of the steady critical speed, and its amplitude
//!   within 1 % of the steady peak.
//!
//! The run starts from the steady response at 1000 rpm (`initial_state = "steady_state"`).

use whirl_core::analysis::unbalance::UnbalanceSolver;
use whirl_core::run_up::{run_up, RunUpParams, RunUpStart};
use whirl_core::signal::order_tracking::order_track;
use whirl_core::speed_profile::SpeedProfile;
use whirl_core::{reported_points, units};

#[test]
fn slow_run_up_tracks_the_steady_unbalance_response() {
    let model = whirl_validation::paper::table1_rotor(1000.0, 0.05, &[]).unwrap();
    let (from, to) = (1000.0, 2500.0);
    let alpha = 0.68;
    let t_end = units::rpm_to_rad_s(to - from) / alpha;
    let params = RunUpParams {
        speed_profile: SpeedProfile::Linear {
            from_rpm: from,
            to_rpm: to,
            t_start: 0.0,
            t_end,
        },
        t_end,
        output_step: 2.0e-3,
        initial_state: RunUpStart::SteadyState,
        solver: Box::new(whirl_solvers::Dopri5Params {
            rtol: 1e-8,
            atol: 1e-13,
            ..Default::default()
        }),
        revolutions: 8,
        waterfall_spectra: 10,
    };
    let r = run_up(model.as_ref(), &params).unwrap();
    let steady = UnbalanceSolver::new(model.as_ref()).unwrap();
    let points = reported_points(model.as_ref());
    let disk = points.iter().position(|p| p.name == "disk").unwrap();
    for (dir, row) in [("x", &points[disk].x_row), ("y", &points[disk].y_row)] {
        let x = r.series(row);
        let tracked = order_track(&r.t, &r.angle, &r.speed, &x, 1.0, 8.0);
        assert!(tracked.len() > 1000, "{} windows", tracked.len());
        let reference: Vec<_> = tracked
            .iter()
            .map(|p| {
                let s = &steady.response(p.speed).unwrap()[disk];
                if dir == "x" {
                    s.x
                } else {
                    s.y
                }
            })
            .collect();
        let peak = reference.iter().map(|p| p.amplitude).fold(0.0, f64::max);
        let (mut worst_a, mut worst_p) = (0.0_f64, 0.0_f64);
        for (p, s) in tracked.iter().zip(&reference) {
            worst_a = worst_a.max((p.amplitude - s.amplitude).abs() / peak);
            if s.amplitude > 0.1 * peak {
                let d = (p.phase_deg - s.phase_deg).rem_euclid(360.0);
                worst_p = worst_p.max(d.min(360.0 - d));
            }
        }
        let (kt, pt) = tracked.iter().enumerate().fold((0, 0.0), |b, (k, p)| {
            if p.amplitude > b.1 {
                (k, p.amplitude)
            } else {
                b
            }
        });
        let (ks, _) = reference.iter().enumerate().fold((0, 0.0), |b, (k, p)| {
            if p.amplitude > b.1 {
                (k, p.amplitude)
            } else {
                b
            }
        });
        let (nt, ns) = (
            units::rad_s_to_rpm(tracked[kt].speed),
            units::rad_s_to_rpm(tracked[ks].speed),
        );
        println!(
            "disk {dir}: worst amplitude error {:.3} % of the peak, worst phase error {worst_p:.3} deg; tracked peak {pt:.4e} m at {nt:.1} rpm, steady {peak:.4e} m at {ns:.1} rpm",
            100.0 * worst_a
        );
        assert!(worst_a < 0.005, "amplitude error {worst_a}");
        assert!(worst_p < 0.5, "phase error {worst_p} deg");
        assert!((nt - ns).abs() < 0.005 * ns, "peak at {nt} vs {ns} rpm");
        assert!((pt - peak).abs() < 0.01 * peak, "peak {pt} vs {peak}");
    }
}
