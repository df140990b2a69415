//! Every `examples/paper_fig*.toml` of the time-domain figures runs as it is through the
//! library API the CLI calls (`ModelFile` here stands in for the CLI's parsing), and gives
//! the verdict its figure test asserts.

use whirl_core::signal::Verdict;
use whirl_core::solver::time_response;
use whirl_validation::time_domain::ModelFile;

#[test]
fn examples_run_with_their_verdicts() {
    let cases: [(&str, &str, Option<Verdict>); 6] = [
        ("fig5", include_str!("../../examples/paper_fig5.toml"), None),
        ("fig6", include_str!("../../examples/paper_fig6.toml"), None),
        (
            "fig13",
            include_str!("../../examples/paper_fig13.toml"),
            None,
        ),
        (
            "fig14",
            include_str!("../../examples/paper_fig14.toml"),
            Some(Verdict::Periodic { points: 1 }),
        ),
        (
            "fig15",
            include_str!("../../examples/paper_fig15.toml"),
            Some(Verdict::QuasiPeriodic {
                curves: 1,
                points: 25,
            }),
        ),
        (
            "fig16",
            include_str!("../../examples/paper_fig16.toml"),
            Some(Verdict::QuasiPeriodic {
                curves: 6,
                points: 210,
            }),
        ),
    ];
    for (name, text, expect) in cases {
        let file = ModelFile::parse(text).unwrap();
        let model = file.build().unwrap();
        for (aname, params) in file.time_responses().unwrap() {
            let r = time_response(model.as_ref(), &params).unwrap();
            println!(
                "{name}/{aname}: {} samples, {} Poincare points, verdict {}; {} steps, {} rhs, {:.3} s",
                r.history.rows(),
                r.poincare.rows(),
                r.verdict.describe(),
                r.stats.accepted_steps,
                r.stats.rhs_evaluations,
                r.stats.wall_time_s
            );
            if let Some(v) = &expect {
                assert_eq!(&r.verdict, v, "{name}");
            }
        }
    }
}
