//! Issue 12, honest verdicts in the time domain: a periodic orbit approached from rest is
//! periodic with a decaying transient, not quasi-periodic.
//!
//! Fig. 14's rotor (cubic K1 = 1e8, K3 = 1e16, zeta = 0.005, 1000 rpm) as
//! `examples/paper_fig14.toml` gives it, but from rest and recorded over 4-24 s: at 4 s the
//! transient is still a few percent of the orbit (2.4% by the verdict's scaled distance, 0.3%
//! of the orbit radius in x, y alone), so the 334 Poincare points spiral into the one
//! point of the periodic orbit (before the fix: "quasi-periodic on 4 closed curves"). The
//! verdict's rate (fitted on the distances between successive returns) is checked against the
//! decay of each return's distance from the settled orbit's point, computed by a second run.

use whirl_core::signal::Verdict;
use whirl_core::solver::{time_response, InitialState, TimeResponseParams};
use whirl_solvers::Dopri5Params;
use whirl_validation::time_domain::fig14;

#[test]
fn fig14_from_rest_is_periodic_with_a_decaying_transient() {
    let model = fig14().unwrap();
    let params = TimeResponseParams {
        t_end: 24.0,
        output_from: 4.0,
        output_step: 1e-4,
        initial_state: InitialState::Rest,
        solver: Box::new(Dopri5Params {
            rtol: 1e-9,
            atol: 1e-12,
            ..Default::default()
        }),
        peaks: Default::default(),
        verdict: Default::default(),
        speeds_rpm: None,
        reduction: None,
    };
    let r = time_response(model.as_ref(), &params).unwrap();
    println!("verdict: {}", r.verdict_text());
    let Verdict::Converging {
        points,
        rate_per_s,
        start_distance,
    } = r.verdict.clone().expect("a section")
    else {
        panic!("{}", r.verdict_text());
    };
    assert_eq!(points, 1);

    // Independently: the distance of each return from the settled orbit's point (a run from
    // the linear steady state to t = 24 s = 400 revolutions, whose own transient is below
    // 1e-7 there), its decay rate fitted on ln e_k while e_k is above 1e-5 of the orbit.
    let settled = time_response(
        model.as_ref(),
        &TimeResponseParams {
            t_end: 24.0,
            output_from: 24.0,
            initial_state: InitialState::LinearSteadyState,
            ..params.clone()
        },
    )
    .unwrap();
    assert_eq!(settled.poincare.rows(), 1);
    let cols = ["x", "y", "x_dot", "y_dot"];
    let star: Vec<f64> = cols
        .iter()
        .map(|c| settled.poincare.column(c).unwrap()[0])
        .collect();
    let size: Vec<f64> = cols
        .iter()
        .map(|c| {
            let v = r.history.column(c).unwrap();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        })
        .collect();
    let e: Vec<f64> = (0..r.poincare.rows())
        .map(|k| {
            cols.iter()
                .zip(&star)
                .zip(&size)
                .map(|((c, s), w)| ((r.poincare.column(c).unwrap()[k] - s) / w).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let t = r.poincare.column("t").unwrap();
    let fit: Vec<(f64, f64)> = t
        .iter()
        .zip(&e)
        .filter(|(_, e)| **e > 1e-5)
        .map(|(t, e)| (*t, e.ln()))
        .collect();
    let n = fit.len() as f64;
    let (mt, me) = (
        fit.iter().map(|p| p.0).sum::<f64>() / n,
        fit.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let rate = fit.iter().map(|p| (p.0 - mt) * (p.1 - me)).sum::<f64>()
        / fit.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    // The transient at the window start, relative to the orbit's radius (half its range).
    let radius = 0.5 * size[0];
    let start = ((r.poincare.column("x").unwrap()[0] - star[0]).powi(2)
        + (r.poincare.column("y").unwrap()[0] - star[1]).powi(2))
    .sqrt()
        / radius;
    println!(
        "verdict rate {rate_per_s} 1/s; decay of the distance to the settled point {rate} 1/s over {} returns; transient at 4 s: {:.1}% of the orbit radius; start_distance {start_distance}",
        fit.len(),
        100.0 * start
    );
    assert!(fit.len() > 100);
    assert!(
        (rate_per_s / rate - 1.0).abs() < 0.03,
        "{rate_per_s} vs {rate}"
    );
    // Above the clusters' tolerance (1e-3): why the section is not plainly periodic.
    assert!(start > 1e-3, "{start}");
    assert!((0.01..0.5).contains(&start_distance), "{start_distance}");
}
