//! Finite base kinematics of the FE rotor (issue 16 item 5): the stiff-shaft FE rotor of
//! `fe_stiff_shaft_limit.rs` (`fe_common::TABLE3_SHAFT`) with `base_kinematics = "finite"` on a
//! base rolling 20 degrees about Xb at 0.5 Hz, gravity on, equals the rigid rotor with the same
//! option (which `crosscheck_large_roll.rs` checks against rapier): the same solver (Newmark,
//! 1e-5 s) from rest over 0.5 s, the roll reaching its 20 degrees at the end, the rotor spinning
//! at 1000 rpm (so the gyroscopic base loads, which tilt the shaft by about 1e-2 rad here, are
//! in the comparison too). Measured: 4.5e-7 of the largest disk amplitude (translations and
//! tilts each against their own; bound 1e-5). The FE rotor's linearised kinematics are off from
//! its finite ones by the turning gravity's second-order part, 3.4e-3, far above that
//! agreement.

mod fe_common;

use whirl_core::solver::{integrate, Observer};
use whirl_core::{BaseDof, Excitation, Model};
use whirl_models::fe_rotor::FeRotor;
use whirl_models::{BaseHarmonic, BaseKinematics};
use whirl_solvers::NewmarkParams;
use whirl_validation::paper;

const G: [f64; 3] = [0.0, -9.81, 0.0];

/// Records the chosen DOFs at the given times.
struct Record {
    times: Vec<f64>,
    dofs: Vec<usize>,
    out: Vec<Vec<f64>>,
}

impl Observer for Record {
    fn next_time(&self) -> Option<f64> {
        self.times.get(self.out.len()).copied()
    }
    fn sample(&mut self, _t: f64, x: &[f64]) {
        self.out.push(self.dofs.iter().map(|&i| x[i]).collect());
    }
}

fn roll() -> Vec<Box<dyn Excitation>> {
    vec![Box::new(BaseHarmonic {
        motion: BaseDof::RotationX,
        amplitude: 20f64.to_radians(),
        frequency_ratio: None,
        frequency_hz: Some(0.5),
        frequency_rpm: None,
        phase: 0.0,
    })]
}

fn fe(kinematics: BaseKinematics) -> FeRotor {
    let mut c = fe_common::fe_config(fe_common::TABLE3_SHAFT, 1000.0, 0.005, [0.0; 3]);
    c.gravity = Some(G);
    c.base_kinematics = kinematics;
    FeRotor::new(&c, &roll()).unwrap()
}

fn rigid(kinematics: BaseKinematics) -> Box<dyn Model> {
    let mut c = paper::table1_config();
    c.speed_rpm = 1000.0;
    c.damping_ratio = Some(0.005);
    c.gravity = Some(G);
    c.base_kinematics = kinematics;
    whirl_core::ModelConfig::build(&c, &roll()).unwrap()
}

/// The largest difference of the translations and of the tilts, each against its largest
/// amplitude in `b`.
fn diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let (mut per, mut amp) = ([0.0f64; 5], [0.0f64; 5]);
    for (x, y) in a.iter().zip(b) {
        for i in 0..5 {
            per[i] = per[i].max((x[i] - y[i]).abs());
            amp[i] = amp[i].max(y[i].abs());
        }
    }
    let t = per[..3].iter().fold(0.0f64, |m, v| m.max(*v))
        / amp[..3].iter().fold(0.0f64, |m, v| m.max(*v));
    let r = per[3..].iter().fold(0.0f64, |m, v| m.max(*v))
        / amp[3..].iter().fold(0.0f64, |m, v| m.max(*v));
    t.max(r)
}

#[test]
fn stiff_shaft_fe_rotor_with_finite_kinematics_equals_the_rigid_rotor() {
    let times: Vec<f64> = (1..=500).map(|k| k as f64 * 1e-3).collect();
    let newmark = NewmarkParams::new(1e-5);
    let hist = |m: &dyn Model, dofs: &[usize]| {
        let mut rec = Record {
            times: times.clone(),
            dofs: dofs.to_vec(),
            out: Vec::new(),
        };
        let n = m.ndof();
        integrate(&newmark, m, 0.0, &vec![0.0; 2 * n], 0.5, &mut [&mut rec]).unwrap();
        rec.out
    };
    let (fe_f, fe_l) = (fe(BaseKinematics::Finite), fe(BaseKinematics::Linearised));
    let map = fe_common::disk_dofs(&fe_f);
    let f = hist(&fe_f, &map);
    let l = hist(&fe_l, &map);
    let r = hist(rigid(BaseKinematics::Finite).as_ref(), &[0, 1, 2, 3, 4]);
    let (fe_vs_rigid, finite_vs_linearised) = (diff(&f, &r), diff(&l, &f));
    let last = f.last().unwrap();
    println!(
        "20 deg roll, finite kinematics: stiff-shaft FE vs rigid {fe_vs_rigid:.3e}; FE linearised \
         vs finite {finite_vs_linearised:.3e}; disk at 0.5 s (20 deg): y {:.4e} m, z {:.4e} m",
        last[1], last[2]
    );
    // Gravity turned by 20 degrees pushes the disk along +z (m g sin / K_axial, 1.4e-4 m).
    assert!(last[2] > 1e-4, "{last:?}");
    assert!(fe_vs_rigid < 1e-5, "{fe_vs_rigid}");
    assert!(
        finite_vs_linearised > 1e-3 && finite_vs_linearised > 1000.0 * fe_vs_rigid,
        "{finite_vs_linearised}"
    );
}
