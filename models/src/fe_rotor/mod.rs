//! The finite-element rotor (issue 14). Placeholder until the `fe` branch's model lands:
//! only its base motion ([`base_motion`]) is here.

pub mod base_motion;
