//! The HB fold curve of `benches/benches/hb_fold.rs` once, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/hb_fold_instructions [stability]`.
//! Prints the points, the turning points, the largest z amplitude and the Newton iterations (a
//! check that a change to the continuation left the curve as it was).
use whirl_core::ModelConfig;
use whirl_solvers::harmonic_balance::run;
use whirl_validation::hb_cases::{fold_config, fold_params};

fn main() {
    let stability = std::env::args().nth(1).as_deref() == Some("stability");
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
}
