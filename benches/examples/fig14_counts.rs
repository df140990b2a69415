//! Right-hand-side evaluation counts of whirl's solvers (dopri5, dop853, rk4, newmark) and `ode_solvers`' Dopri5 on the
//! Fig. 14 run of `benches/benches/time_domain.rs` (the table of `benches/compare.sh`), JSON.
//!
//!     cargo run --release -p whirl-benches --example fig14_counts

use whirl_benches::{fig14_dop853, fig14_dopri5, fig14_model, FIG14_NEWMARK_STEP, FIG14_RK4_STEP};
use whirl_core::solver::Solver;
use whirl_solvers::{NewmarkParams, Rk4Params};

fn main() {
    let model = fig14_model();
    let mut out = Vec::new();
    let solvers: Vec<(&str, Box<dyn Solver>)> = vec![
        ("whirl_dopri5", Box::new(fig14_dopri5())),
        ("whirl_dop853", Box::new(fig14_dop853())),
        ("whirl_rk4", Box::new(Rk4Params::new(FIG14_RK4_STEP))),
        (
            "whirl_newmark",
            Box::new(NewmarkParams::new(FIG14_NEWMARK_STEP)),
        ),
    ];
    for (name, s) in &solvers {
        let st = whirl_benches::fig14_run(s.as_ref(), model.as_ref());
        out.push(format!(
            "\"{name}\": {{\"rhs_evaluations\": {}, \"accepted_steps\": {}, \"rejected_steps\": {}, \"newton_iterations\": {}}}",
            st.rhs_evaluations, st.accepted_steps, st.rejected_steps, st.newton_iterations
        ));
    }
    let mut s = whirl_benches::fig14_ode_solvers(model.as_ref());
    let st = s.integrate().unwrap();
    out.push(format!(
        "\"ode_solvers_dopri5\": {{\"rhs_evaluations\": {}, \"accepted_steps\": {}, \"rejected_steps\": {}}}",
        st.num_eval, st.accepted_steps, st.rejected_steps
    ));
    println!("{{{}}}", out.join(", "));
}
