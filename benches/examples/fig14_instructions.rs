//! One Fig. 14 run (or a batch of bare right-hand-side evaluations) for instruction counting
//! under valgrind: counts do not depend on the machine's load, unlike wall time.
//!
//!     cargo build --release -p whirl-benches --example fig14_instructions
//!     valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out \
//!         target/release/examples/fig14_instructions whirl_dopri5
//!
//! Arguments: `setup` (the model only: subtract it), `whirl_dopri5`, `whirl_dop853`,
//! `ode_solvers_dopri5`, `rhs` (44336 evaluations, the dopri5 run's count).

use whirl_benches::{fig14_dop853, fig14_dopri5, fig14_model};
use whirl_core::solver::Problem;

fn main() {
    let what = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "whirl_dopri5".into());
    let model = fig14_model();
    match what.as_str() {
        "setup" => {}
        "whirl_dopri5" => {
            let st = whirl_benches::fig14_run(&fig14_dopri5(), model.as_ref());
            println!("rhs evaluations {}", st.rhs_evaluations);
        }
        "whirl_dop853" => {
            let st = whirl_benches::fig14_run(&fig14_dop853(), model.as_ref());
            println!("rhs evaluations {}", st.rhs_evaluations);
        }
        "ode_solvers_dopri5" => {
            let mut s = whirl_benches::fig14_ode_solvers(model.as_ref());
            let st = s.integrate().unwrap();
            println!("rhs evaluations {}", st.num_eval);
        }
        "rhs" => {
            let mut problem = Problem::new(model.as_ref()).unwrap();
            let x = whirl_benches::fig14_typical_state();
            let mut dx = vec![0.0; 10];
            for i in 0..44336 {
                problem
                    .rhs(std::hint::black_box(i as f64 * 4.5e-5), &x, &mut dx)
                    .unwrap();
                std::hint::black_box(&dx);
            }
        }
        other => {
            eprintln!(
                "unknown case {other}: setup, whirl_dopri5, whirl_dop853, ode_solvers_dopri5, rhs"
            );
            std::process::exit(2);
        }
    }
}
