//! # The rapier cross-check (issue 5)
//!
//! The rigid rotor of `whirl_models::rigid_rotor` simulated a second, independent way: as a full
//! rigid-body simulation in `rapier3d-f64`, with nothing linearised and no load derived by hand,
//! then compared with the ODE model over the same time window at a series of time steps.
//!
//! ## The rapier world ([`RapierRotor`], `build.rs`)
//!
//! - The disk is one dynamic body with explicit mass properties: mass m, principal inertias
//!   (Idd, Idd, Ipd) about its centre of mass, no colliders (they would add mass). Its body frame
//!   sits on the shaft axis at the disk (the ODE coordinates' point); its centre of mass is offset
//!   by the eccentricity (ea, eb) along body x, y. That offset is the unbalance: no unbalance force
//!   is applied. The body spins at Omega about its z axis; gyroscopic forces on, fast rotation
//!   allowed, sleeping off, linear and angular damping 0, one solver substep, CCD off.
//! - The base is a kinematic body posed exactly each step from the excitations' `base_motion`:
//!   translation r_b, rotation `exp([theta_b]x)` (the rotation vector theta_b; exact for rotation
//!   about one axis, which is why two rotation axes at once are refused).
//! - Each bearing is a spring between the shaft point `p + s a` (p the shaft centre, a the spin
//!   axis, s the bearing's axial position) and the housing point `r_b + R_b (r0 + s e_z)`. Its
//!   deflection in base axes `delta = R_b^T (shaft point - housing point)` and deflection rate
//!   `R_b^T (v_shaft point - v_housing) - w_b x delta` (rate of change seen in the base frame) go
//!   through the bearing law itself ([`whirl_core::BearingLaw`]: `k delta + c delta' +
//!   f_nl(delta, delta')`), and the force `-R_b f` acts at the shaft point as an external force and
//!   torque about the centre of mass. So any law is the exact law, linear or not.
//! - Gravity (the configured vector, base axes at rest) only when configured.
//!
//! Rapier's integrator is symplectic Euler with an explicit gyroscopic update: first order, so
//! results converge linearly in dt and are extrapolated to dt -> 0 (Richardson).
//!
//! ## Like with like
//!
//! The ODE coordinates are the shaft centre at the disk, relative to its undeflected place
//! `r_b + R_b r0`, in base axes, and the tilts of the spin axis (spec section 1). From rapier:
//! `q_xyz = R_b^T (p - r_b) - r0`, spin axis in base axes `a = R_b^T a_world`,
//! `theta_y = a_x / a_z`, `theta_x = -a_y / a_z`; bearing deflections from the rigid-body
//! kinematics above, not from the linear `B q`.
//!
//! ## The comparison ([`crosscheck`], `compare.rs`)
//!
//! Both start from the same state at t = 0 (for a linear model the analytical steady state, so
//! no transient arises) and are sampled at `t_n = n dt` over a window: orbit half-ranges of the
//! disk and each bearing (x, y), Hann-windowed DFT peaks at the known tones (frequency and
//! amplitude), and the RMS difference of the time histories. The reference is a [`Reference`]:
//! today [`SteadyStateReference`] (`whirl_core::analysis::harmonic::steady_state`, linear
//! models); a time-integrated one (DOPRI5, when merged) plugs in as a [`ClosureReference`].
//!
//! ## What the build cannot represent
//!
//! Model types other than `rigid_rotor`, and base rotation about two or more axes at once, are
//! refused with a [`whirl_core::Error`] naming the feature. Base yaw (`rotation_z`) is
//! representable but the ODE model drops its couplings (spec section 3), so [`crosscheck`]
//! refuses to compare it.

// Index loops over 3-vectors and DOFs read like the equations they implement.
#![allow(clippy::needless_range_loop)]

mod build;
mod compare;
mod reference;
mod run;

pub use build::{BearingSpec, RapierRotor, RotorSpec, ANALYSIS};
pub use compare::{
    crosscheck, hann_amplitude, CrosscheckCase, CrosscheckParams, CrosscheckReport, CrosscheckRow,
    CrosscheckSummary, Quantity, Signals, Window,
};
pub use reference::{ClosureReference, History, Reference, State, SteadyStateReference};
pub use run::run;
