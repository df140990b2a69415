//! Excitation sources, of two kinds:
//!
//! - **base motion**: prescribed motion of the base (platform) the bearings sit on. The
//!   excitation gives the base's six-DOF kinematics at any time ([`Excitation::base_motion`])
//!   and, when it is harmonic, its harmonic description ([`Excitation::harmonic`]) for the
//!   linear frequency-domain analyses. A model with the base-motion capability turns base
//!   kinematics into loads and time-varying matrices (spec section 3).
//! - **force**: a force `f(t)` on a named DOF or on an output point in one direction
//!   ([`ForceExcitation`], through [`Excitation::force`]); [`crate::forced::Forced`] applies it
//!   to any model, `F(t) += f(t) b` with `b` the DOF's unit vector or the point's row.
//!
//! An excitation is a plugin (`typetag`, named by `type` in `[[excitations]]`).

use crate::Result;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::fmt::Debug;

/// The config path of excitation `index`, `excitations[index]`, as errors and harmonic loads
/// name it; borrowed from a table for the first eight, so that parameter moves (harmonic-balance
/// continuation, sweeps) neither format nor allocate.
pub fn excitation_field(index: usize) -> Cow<'static, str> {
    const NAMES: [&str; 8] = [
        "excitations[0]",
        "excitations[1]",
        "excitations[2]",
        "excitations[3]",
        "excitations[4]",
        "excitations[5]",
        "excitations[6]",
        "excitations[7]",
    ];
    match NAMES.get(index) {
        Some(s) => Cow::Borrowed(s),
        None => Cow::Owned(format!("excitations[{index}]")),
    }
}

/// The named parameters of excitation `index` as a model lists them
/// (`excitations[<index>].<name>`, [`crate::Model::parameters`]).
pub fn excitation_parameters(index: usize, e: &dyn Excitation) -> Vec<crate::Parameter> {
    e.parameters()
        .into_iter()
        .map(|(name, unit, value)| crate::Parameter {
            name: format!("{}.{name}", excitation_field(index)),
            unit,
            value,
            meaning: format!("{name} of {}", e.describe()),
        })
        .collect()
}

/// A model parameter name `excitations[<index>].<name>` split into `(index, name)`; `None`
/// for any other name.
pub fn split_excitation_parameter(name: &str) -> Option<(usize, &str)> {
    let (i, p) = name.strip_prefix("excitations[")?.split_once("].")?;
    Some((i.parse().ok()?, p))
}

/// One of the six base degrees of freedom, in base axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BaseDof {
    TranslationX,
    TranslationY,
    TranslationZ,
    RotationX,
    RotationY,
    RotationZ,
}

impl BaseDof {
    /// All six, in the order translation x, y, z, rotation x, y, z.
    pub const ALL: [BaseDof; 6] = [
        BaseDof::TranslationX,
        BaseDof::TranslationY,
        BaseDof::TranslationZ,
        BaseDof::RotationX,
        BaseDof::RotationY,
        BaseDof::RotationZ,
    ];
    /// Index 0..6 in the order of [`BaseDof::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// The config spelling (`translation_x`, ...).
    pub fn name(self) -> &'static str {
        [
            "translation_x",
            "translation_y",
            "translation_z",
            "rotation_x",
            "rotation_y",
            "rotation_z",
        ][self as usize]
    }
}

/// Kinematics of the base at one instant, in base axes (spec section 1).
///
/// `rotation` are the small rotation angles theta_b about Xb, Yb, Zb (rad); `angular_velocity`
/// w = d(theta_b)/dt and `angular_acceleration` a = dw/dt. Translations are those of the base
/// origin Ob (m, m/s, m/s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseMotion {
    pub displacement: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    pub rotation: [f64; 3],
    pub angular_velocity: [f64; 3],
    pub angular_acceleration: [f64; 3],
}

impl BaseMotion {
    /// True when every rotation quantity is zero (no time-varying matrices arise).
    pub fn is_rotation_free(&self) -> bool {
        self.rotation
            .iter()
            .chain(&self.angular_velocity)
            .chain(&self.angular_acceleration)
            .all(|v| *v == 0.0)
    }
}

/// A harmonic base motion `u_dof(t) = amplitude sin(omega t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarmonicMotion {
    pub dof: BaseDof,
    /// m for translations, rad for rotations.
    pub amplitude: f64,
    /// rad/s.
    pub omega: f64,
    /// rad.
    pub phase: f64,
}

/// One frequency of a stationary random base motion ([`Excitation::spectral_density`]): the
/// base motion is a linear filter of one scalar stationary process `s(t)` (the bedrock-filtered
/// ground acceleration of a seismic spectrum, the wave elevation of a sea state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpectralLine {
    /// The one-sided PSD `G_s(w)` of the driving process at `w`, in its unit squared per rad/s,
    /// so that its variance is `int_0^inf G_s(w) dw`.
    pub psd: f64,
    /// The complex base displacement per unit of the driving process, `(re, im)` per base DOF
    /// in the order of [`BaseDof::ALL`] (m or rad per unit): for `s(t) = Re(e^{i w t})` the
    /// base DOF `d` moves as `Re(transfer[d] e^{i w t})`. Zero for a DOF it does not drive.
    pub transfer: [(f64, f64); 6],
}

/// Where a force excitation acts.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceTarget {
    /// On the model's DOF of this name (a force, or a moment on a rotation DOF).
    Dof(String),
    /// On the output point of this name, along its `x` (`direction = 0`) or `y` (1) row.
    Point { point: String, direction: usize },
}

impl std::fmt::Display for ForceTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ForceTarget::Dof(d) => write!(f, "DOF {d}"),
            ForceTarget::Point { point, direction } => {
                write!(f, "point {point} along {}", ["x", "y"][*direction])
            }
        }
    }
}

/// A harmonic force `f(t) = amplitude sin(omega t + phase)` (the same convention as
/// [`HarmonicMotion`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarmonicForce {
    /// N (or N m on a rotation DOF).
    pub amplitude: f64,
    /// rad/s.
    pub omega: f64,
    /// rad.
    pub phase: f64,
}

/// The force kind of excitation: a scalar time function on one target.
pub trait ForceExcitation: Send + Sync + Debug {
    /// Where it acts.
    fn target(&self) -> ForceTarget;
    /// The force at time `t` (N) with the rotor at spin speed `speed` (rad/s). Allocates
    /// nothing: it is called at every right-hand-side evaluation.
    fn value(&self, t: f64, speed: f64) -> f64;
    /// The force's value when it is constant in time (N), `None` otherwise (the default): a
    /// constant force is part of the model's static load ([`crate::Model::static_load_into`])
    /// and a 0-harmonic load.
    fn constant(&self) -> Option<f64> {
        None
    }
    /// The harmonic description at rotor speed `speed`, if it is harmonic.
    fn harmonic(&self, speed: f64) -> Option<HarmonicForce> {
        let _ = speed;
        None
    }
}

/// An excitation, registered with `typetag` under its config `type`.
///
/// Base-motion implementations add their contribution to a [`BaseMotion`], so any number of
/// excitations superpose; force implementations return themselves from
/// [`Excitation::force`]. `speed` is the rotor spin speed Omega (rad/s), for excitations whose
/// frequency is locked to it (`frequency_ratio`).
#[typetag::serde(tag = "type")]
pub trait Excitation: Send + Sync + Debug {
    /// Checks the parameters; `field` is the config path of this excitation (`excitations[0]`).
    fn validate(&self, field: &str) -> Result<()>;
    /// Adds the base kinematics at time `t` (s) to `out`. Allocates nothing. Default: nothing
    /// (a force excitation).
    fn base_motion(&self, t: f64, speed: f64, out: &mut BaseMotion) {
        let _ = (t, speed, out);
    }
    /// The harmonic description of the base motion at rotor speed `speed`, if the excitation
    /// is a harmonic base motion. Default: `None`.
    fn harmonic(&self, speed: f64) -> Option<HarmonicMotion> {
        let _ = speed;
        None
    }
    /// The force kind: `Some` for a force excitation. Default: `None` (base motion).
    fn force(&self) -> Option<&dyn ForceExcitation> {
        None
    }
    /// The circular frequency (rad/s) at rotor speed `speed` of a harmonic excitation of
    /// either kind; `None` when it is not harmonic.
    fn frequency(&self, speed: f64) -> Option<f64> {
        match self.force() {
            Some(f) => f.harmonic(speed).map(|h| h.omega),
            None => self.harmonic(speed).map(|h| h.omega),
        }
    }
    /// The same excitation at another frequency `omega` (rad/s), for frequency sweeps; `None`
    /// if it is not harmonic.
    fn with_frequency(&self, omega: f64) -> Option<Box<dyn Excitation>>;
    /// The named scalars [`Excitation::with_parameter`] can move (`amplitude`, ...), SI.
    /// Default: none.
    fn parameters(&self) -> Vec<(&'static str, &'static str, f64)> {
        Vec::new()
    }
    /// The same excitation with parameter `name` (one of [`Excitation::parameters`]) at
    /// `value`; `None` for a name it does not have.
    fn with_parameter(&self, name: &str, value: f64) -> Option<Box<dyn Excitation>> {
        let _ = (name, value);
        None
    }
    /// True when this excitation can rotate the base (the base-rotation terms `D_b`, `K_b` of
    /// spec section 3 are then needed). Default: a harmonic motion of a rotation DOF with a
    /// nonzero amplitude; never a force; any other base motion (not harmonic) may.
    fn rotates_base(&self, speed: f64) -> bool {
        if self.force().is_some() {
            return false;
        }
        match self.harmonic(speed) {
            Some(h) => h.dof.index() >= 3 && h.amplitude != 0.0,
            None => true,
        }
    }
    /// For a stationary random base motion: the driving process's one-sided PSD and the base
    /// DOFs' transfer functions at circular frequency `omega` (rad/s), [`SpectralLine`].
    /// Allocates nothing. Default: `None` (not a random excitation).
    fn spectral_density(&self, omega: f64) -> Option<SpectralLine> {
        let _ = omega;
        None
    }
    /// For a random excitation: the band `(w_min, w_max)` (rad/s) its sample paths contain
    /// (and outside which its [`Excitation::spectral_density`] is zero), and the name and unit
    /// of its driving process (`base acceleration translation_x`, `m/s^2`). Default: `None`.
    fn spectral_band(&self) -> Option<(f64, f64, String, &'static str)> {
        None
    }
    /// The seed of a random excitation's sample path; `None` for a deterministic one (the
    /// default).
    fn seed(&self) -> Option<u64> {
        None
    }
    /// The same random excitation with another sample path, `seed`; `None` for a
    /// deterministic one (the default). Monte Carlo analyses move it.
    fn with_seed(&self, seed: u64) -> Option<Box<dyn Excitation>> {
        let _ = seed;
        None
    }
    /// Reads the files the excitation names (a recorded time history's `file`), relative to
    /// `config_dir`, the directory of the config file (the current directory for a config given
    /// as text). Called once, where the config is parsed, before [`Excitation::validate`];
    /// errors name `field.<name>` (`excitations[0].file`). Default: nothing to read.
    fn load_files(&mut self, field: &str, config_dir: &std::path::Path) -> Result<()> {
        let _ = (field, config_dir);
        Ok(())
    }
    /// Appends the times (s) where the excitation is not smooth (the sample times of a
    /// recorded history, its end) to `out`: the time integration driver stops and restarts
    /// there rather than step across them ([`crate::solver::integrate`]). At a breakpoint the
    /// excitation gives its limit from the left (the driver restarts one ulp after it, so the
    /// step after a jump sees the value after it). Default: none.
    fn breakpoints(&self, out: &mut Vec<f64>) {
        let _ = out;
    }
    /// One line for listings and summaries.
    fn describe(&self) -> String;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Excitation>;
}

impl Clone for Box<dyn Excitation> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

#[cfg(test)]
mod field_tests {
    use super::excitation_field;

    /// The table and the formatted fallback both give the config path.
    #[test]
    fn excitation_field_is_the_config_path() {
        for i in 0..20 {
            assert_eq!(excitation_field(i), format!("excitations[{i}]"));
        }
    }
}
