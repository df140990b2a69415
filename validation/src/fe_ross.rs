//! The FE rotors of the ROSS comparison (issue 14): `examples/fe_ross_rotor_example.toml`
//! (ROSS's `rotor_example()`) and `examples/fe_stepped_rotor.toml` (a hollow stepped rotor with
//! three disks and cross-coupled damped bearings), built from the example configs themselves so
//! that the test (`validation/tests/fe_vs_ross.rs`), the benchmark (`benches/benches/fe_rotor.rs`)
//! and a user's `whirl run` see the same model. The ROSS side: `validation/data/ross/`.

use serde::Deserialize;
use whirl_core::{Error, Model, ModelConfig, Result};

/// ROSS's `rotor_example()`.
pub const ROTOR_EXAMPLE: &str = "fe_ross_rotor_example.toml";
/// The hollow stepped rotor.
pub const STEPPED_ROTOR: &str = "fe_stepped_rotor.toml";

#[derive(Deserialize)]
struct ConfigFile {
    model: Box<dyn ModelConfig>,
}

/// The `[model]` of `examples/<example>`, built (no excitations).
pub fn model(example: &str) -> Result<Box<dyn Model>> {
    let path = format!("{}/../examples/{example}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::invalid("example", format!("{path}: {e}")))?;
    let cfg: ConfigFile =
        toml::from_str(&text).map_err(|e| Error::invalid("example", format!("{path}: {e}")))?;
    whirl_core::build_model(cfg.model.as_ref(), &[])
}
