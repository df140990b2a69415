//! The HB fold curve of `benches/benches/hb_fold.rs` once, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/hb_fold_instructions [stability|fig14|march]`
//! (`march`: the curve, then dopri5 to steady state at every `FOLD_MARCH_STRIDE`-th of its
//! points as the bench does; subtract the curve's count for the time-marching's).
//! Prints the points, the turning points, the largest z amplitude and the Newton iterations (a
//! check that a change to the continuation left the curve as it was).
use whirl_core::ModelConfig;
use whirl_solvers::harmonic_balance::run;
use whirl_validation::hb_cases::{fold_config, fold_params};

fn main() {
    let arg = std::env::args().nth(1);
    if arg.as_deref() == Some("fig14") {
        // The Fig. 14 point of the bench (H = 11, no stability).
        let m = whirl_validation::hb_cases::fig14_rotor().unwrap();
        let p = whirl_solvers::harmonic_balance::HarmonicBalanceParams {
            stability: false,
            ..whirl_solvers::harmonic_balance::HarmonicBalanceParams::new(11)
        };
        let s = whirl_solvers::harmonic_balance::solve(m.as_ref(), &p).unwrap();
        println!(
            "fig14 point: disk A_max {:.9e} m",
            s.points[0].orbit_amplitude[0]
        );
        return;
    }
    let stability = arg.as_deref() == Some("stability");
    let (config, exc) = fold_config();
    let model = config.build(&exc).unwrap();
    let curve = run(model.as_ref(), Some(&config), &fold_params(stability)).unwrap();
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    let turning: Vec<String> = curve
        .turning_points
        .iter()
        .map(|&i| format!("{:.6}", hz(curve.points[i].parameter)))
        .collect();
    let zmax = curve
        .points
        .iter()
        .map(|p| p.dof_amplitude[2])
        .fold(0.0, f64::max);
    let iterations: usize = curve.points.iter().map(|p| p.newton_iterations).sum();
    let unstable = curve
        .points
        .iter()
        .filter(|p| p.stable == Some(false))
        .count();
    println!(
        "{} points, turning points at [{}] Hz, max |z| {zmax:.9e} m, {iterations} corrector \
         iterations, {unstable} unstable",
        curve.points.len(),
        turning.join(", ")
    );
    if arg.as_deref() == Some("march") {
        let freqs: Vec<f64> = curve
            .points
            .iter()
            .step_by(whirl_benches::FOLD_MARCH_STRIDE)
            .map(|p| hz(p.fundamental))
            .collect();
        let models: Vec<_> = freqs
            .iter()
            .map(|&f| whirl_validation::hb_cases::fold_rotor(f).unwrap())
            .collect();
        let s: f64 = models
            .iter()
            .zip(&freqs)
            .map(|(m, &f)| whirl_benches::fold_time_march(m.as_ref(), f))
            .sum();
        println!(
            "time-marched {} of the points (sum of amplitudes {s:.6e})",
            freqs.len()
        );
    }
}
