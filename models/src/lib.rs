//! # whirl-models
//!
//! Model plugins for whirl, each registered with `typetag` so a config names it by `type`:
//!
//! - [`rigid_rotor`]: the rigid rotor on a moving base (El-Saeidy & Sticher 2010; spec sections
//!   1-3), `type = "rigid_rotor"`;
//! - [`fe_rotor`]: the flexible rotor, Timoshenko shaft elements with disks, bearings and probes
//!   at nodes, `type = "fe_rotor"`;
//! - [`bearing`]: bearing laws, `law = { type = "linear" | "cubic", ... }`;
//! - [`base_kinematics`]: the base angles linearised (spec 3) or finite (docs/large-rotations.md);
//! - [`excitation`]: excitations, `[[excitations]] type = "base_harmonic" | "harmonic_force" |
//!   "base_time_history" | "force_time_history" | "constant_force" | "base_random" | "ship_motion"`.
//!
//! Depends on `whirl-core` (the traits) and nothing else of whirl.

pub mod base_kinematics;
pub mod bearing;
pub mod excitation;
pub mod fe_rotor;
pub mod rigid_rotor;

pub use base_kinematics::{BaseKinematics, FrameMotion};
pub use bearing::{Coefficients, Cubic, Linear};
pub use excitation::{BaseHarmonic, BaseRandom, HarmonicForceConfig, ShipMotion};
pub use fe_rotor::{FeRotor, FeRotorConfig};
pub use rigid_rotor::{BearingConfig, RigidRotor, RigidRotorConfig};
