//! Configs the rapier cross-check cannot represent or compare are refused with an error that
//! names the feature; none panics.

use whirl_validation::rapier::{CrosscheckCase, CrosscheckParams, Window};

const FIG5: &str = include_str!("../../examples/crosscheck_fig5_unbalance.toml");

fn with_excitations(extra: &str) -> String {
    format!("{FIG5}\n{extra}")
}

fn err(text: &str) -> String {
    let case = CrosscheckCase::from_toml(text, "test.toml");
    match case {
        Err(e) => e.to_string(),
        Ok(c) => c.run().unwrap_err().to_string(),
    }
}

#[test]
fn base_yaw_is_refused() {
    let e = err(&with_excitations(
        "[[excitations]]\ntype = \"base_harmonic\"\nmotion = \"rotation_z\"\namplitude = 1e-4\nfrequency_ratio = 0.5\n",
    ));
    assert!(
        e.starts_with("rapier_crosscheck: base yaw (rotation_z)"),
        "{e}"
    );
}

#[test]
fn rotation_about_two_axes_is_refused() {
    let one = "[[excitations]]\ntype = \"base_harmonic\"\nmotion = \"rotation_x\"\namplitude = 1e-4\nfrequency_ratio = 0.5\n";
    let two = one.replace("rotation_x", "rotation_y");
    let e = err(&with_excitations(&format!("{one}\n{two}")));
    assert!(e.contains("base rotation about more than one axis"), "{e}");
}

#[test]
fn unknown_model_type_is_an_error() {
    let e = err(&FIG5.replace("type = \"rigid_rotor\"", "type = \"flexible_shaft\""));
    assert!(e.contains("flexible_shaft"), "{e}");
}

#[test]
fn bad_parameters_name_their_field() {
    let mut case = CrosscheckCase::from_toml(FIG5, "fig5").unwrap();
    case.params = CrosscheckParams {
        dts: vec![1e-5, 2e-5],
        ..Default::default()
    };
    let e = case.run().unwrap_err().to_string();
    assert!(e.starts_with("rapier_crosscheck.dts[1]"), "{e}");
    case.params = CrosscheckParams {
        dts: vec![1e-4],
        ..Default::default()
    };
    assert!(case
        .run()
        .unwrap_err()
        .to_string()
        .starts_with("rapier_crosscheck.dts"));
    case.params = CrosscheckParams {
        window: Window::Seconds(-1.0),
        ..Default::default()
    };
    let e = case.run().unwrap_err().to_string();
    assert!(e.starts_with("rapier_crosscheck.window"), "{e}");
    let bad = FIG5.replace("window = {", "windw = {");
    let e = CrosscheckCase::from_toml(&bad, "x")
        .unwrap_err()
        .to_string();
    assert!(e.contains("windw"), "{e}");
}

#[test]
fn a_time_step_too_large_is_a_solver_error() {
    let mut case = CrosscheckCase::from_toml(FIG5, "fig5").unwrap();
    case.params = CrosscheckParams {
        dts: vec![2e-2, 1e-2],
        window: Window::Seconds(20.0),
        ..Default::default()
    };
    let e = case.run().unwrap_err().to_string();
    assert!(e.starts_with("solver rapier (dt = 2e-2 s)"), "{e}");
}
