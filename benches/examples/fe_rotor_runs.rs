//! Runs the FE rotor's benchmark problems `N` times, for counting with `perf stat` (instructions
//! and task-clock do not depend on the machine's load as wall time does):
//!
//! ```text
//! cargo build --release -p whirl-benches --example fe_rotor_runs
//! RAYON_NUM_THREADS=1 perf stat -e instructions:u,task-clock target/release/examples/fe_rotor_runs campbell 50
//! ```
//!
//! `campbell`: the Campbell diagram of ROSS's rotor_example() at 51 speeds (0..10000 rpm);
//! `unbalance`: the bare unbalance solves at 1000 speeds; `analysis`: the unbalance_response
//! analysis at 1000 speeds; `setup`: the model only. The peer is
//! `validation/data/ross/ross_runs.py` (the same problems in ROSS).

use whirl_core::analysis::campbell::{campbell, CampbellParams};
use whirl_core::analysis::harmonic::{HarmonicWork, LinearMatrices};
use whirl_core::analysis::unbalance::unbalance_response;
use whirl_core::units;
use whirl_validation::fe_ross;

fn speeds(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| units::rpm_to_rad_s(10000.0 * k as f64 / (n - 1) as f64))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map(String::as_str).unwrap_or("setup");
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let model = fe_ross::model(fe_ross::ROTOR_EXAMPLE).expect("rotor_example");
    let mut check = 0.0;
    for _ in 0..runs {
        match kind {
            "campbell" => {
                let c = campbell(model.as_ref(), &speeds(51), &CampbellParams::default()).unwrap();
                check += c.modes[25][0].frequency_hz;
            }
            "unbalance" => {
                let n = model.ndof();
                let (mut fc, mut fs) = (vec![0.0; n], vec![0.0; n]);
                let mut work = HarmonicWork::new(n);
                for w in speeds(1000) {
                    let m = model.at_speed(w);
                    m.rotor().unwrap().unbalance_load_into(w, &mut fc, &mut fs);
                    let (qc, _) = LinearMatrices::of(m.as_ref())
                        .solve_into(w, &fc, &fs, &mut work)
                        .unwrap();
                    check += qc[0];
                }
            }
            "analysis" => {
                let r = unbalance_response(model.as_ref(), &speeds(1000)).unwrap();
                check += r.response[500][0].x.amplitude;
            }
            _ => {}
        }
    }
    println!("{kind} x {runs}: check {check:e}");
}
