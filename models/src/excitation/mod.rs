//! Excitation plugins, one kind per file: prescribed base motion (spec section 3) and forces on
//! named DOFs or output points.

pub mod base_harmonic;
pub mod base_random;
pub mod base_time_history;
pub mod constant_force;
pub mod force_time_history;
pub mod harmonic_force;
pub mod record;
pub mod ship_motion;

pub use base_harmonic::BaseHarmonic;
pub use base_random::BaseRandom;
pub use base_time_history::BaseTimeHistory;
pub use constant_force::ConstantForceConfig;
pub use force_time_history::ForceTimeHistory;
pub use harmonic_force::HarmonicForceConfig;
pub use ship_motion::ShipMotion;

/// The target of a force excitation from its `dof` / `point` / `direction` fields (checked by
/// [`validate_force_target`]): the DOF, or the point's `x` (0) or `y` (1) row.
pub(crate) fn force_target(
    dof: &Option<String>,
    point: &Option<String>,
    direction: &Option<String>,
) -> whirl_core::ForceTarget {
    match (dof, point) {
        (Some(d), _) => whirl_core::ForceTarget::Dof(d.clone()),
        (None, p) => whirl_core::ForceTarget::Point {
            point: p.clone().unwrap_or_default(),
            direction: usize::from(direction.as_deref() == Some("y")),
        },
    }
}

/// Checks the target fields every force excitation has: exactly one of `dof` or `point`, not
/// empty, and `direction` (`x` or `y`) only with a point. Errors name `field` or
/// `field.direction`.
pub(crate) fn validate_force_target(
    field: &str,
    dof: &Option<String>,
    point: &Option<String>,
    direction: &Option<String>,
) -> whirl_core::Result<()> {
    use whirl_core::Error;
    match (dof, point) {
        (Some(_), None) if direction.is_some() => {
            return Err(Error::invalid(
                format!("{field}.direction"),
                "direction goes with point, not with dof",
            ))
        }
        (Some(d), None) | (None, Some(d)) if d.trim().is_empty() => {
            return Err(Error::invalid(field, "the dof or point name is empty"))
        }
        (Some(_), None) | (None, Some(_)) => {}
        _ => {
            return Err(Error::invalid(
                field,
                "give exactly one of dof (a DOF name) or point (an output point name)",
            ))
        }
    }
    if let Some(d) = direction {
        if d != "x" && d != "y" {
            return Err(Error::invalid(
                format!("{field}.direction"),
                format!("must be \"x\" or \"y\", got \"{d}\""),
            ));
        }
    }
    Ok(())
}

/// The frequency fields every harmonic excitation has (`frequency_ratio`, `frequency_hz`,
/// `frequency_rpm`; exactly one given): the circular frequency at rotor speed `speed` (rad/s).
pub(crate) fn omega(ratio: Option<f64>, hz: Option<f64>, rpm: Option<f64>, speed: f64) -> f64 {
    match (ratio, hz, rpm) {
        (Some(r), _, _) => r * speed,
        (_, Some(hz), _) => 2.0 * std::f64::consts::PI * hz,
        (_, _, Some(rpm)) => whirl_core::units::rpm_to_rad_s(rpm),
        _ => 0.0,
    }
}

/// Checks that exactly one of the frequency fields is given and that it is finite and > 0;
/// errors name `field` or `field.<name>`. The usual case allocates nothing: harmonic-balance
/// continuation moves the frequency and validates it at every step.
pub(crate) fn validate_frequency(
    field: &str,
    ratio: Option<f64>,
    hz: Option<f64>,
    rpm: Option<f64>,
) -> whirl_core::Result<()> {
    use whirl_core::Error;
    let all = [
        ("frequency_ratio", ratio),
        ("frequency_hz", hz),
        ("frequency_rpm", rpm),
    ];
    let mut set = all.iter().filter(|(_, v)| v.is_some());
    if let (Some((_, Some(v))), None) = (set.next(), set.next()) {
        if v.is_finite() && *v > 0.0 {
            return Ok(());
        }
    }
    let given: Vec<(&str, f64)> = all
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n, v)))
        .collect();
    match given.as_slice() {
        [(name, v)] => whirl_core::error::require_positive(&format!("{field}.{name}"), *v),
        [] => Err(Error::invalid(
            field,
            "give the frequency as one of frequency_ratio, frequency_hz, frequency_rpm",
        )),
        _ => Err(Error::invalid(
            field,
            format!(
                "give only one of frequency_ratio, frequency_hz, frequency_rpm (got {})",
                given.iter().map(|g| g.0).collect::<Vec<_>>().join(", ")
            ),
        )),
    }
}

/// The frequency as a config user wrote it (`0.5 x rotor speed`, `7 Hz`, `300 rpm`).
pub(crate) fn describe_frequency(ratio: Option<f64>, hz: Option<f64>, rpm: Option<f64>) -> String {
    match (ratio, hz, rpm) {
        (Some(r), _, _) => format!("{r} x rotor speed"),
        (_, Some(hz), _) => format!("{hz} Hz"),
        (_, _, Some(rpm)) => format!("{rpm} rpm"),
        _ => "no frequency".into(),
    }
}

/// `excitations[index]` moved to frequency `omega` (rad/s) by
/// [`whirl_core::Excitation::with_frequency`] and validated as a rebuild validates it: `None`
/// when the excitation does not exist or has no frequency to move. The base-motion models'
/// `set_excitation_frequency` (rigid rotor, FE rotor) share it.
pub(crate) fn moved_excitation(
    excitations: &[Box<dyn whirl_core::Excitation>],
    index: usize,
    omega: f64,
) -> whirl_core::Result<Option<Box<dyn whirl_core::Excitation>>> {
    let Some(e) = excitations.get(index).and_then(|e| e.with_frequency(omega)) else {
        return Ok(None);
    };
    e.validate(&whirl_core::excitation_field(index))?;
    Ok(Some(e))
}
