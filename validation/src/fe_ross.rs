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
    build(example, 0)
}

/// The same model with a probe `n<k>` at every node `k < nodes` in place of the example's
/// probes (the output points of the unbalance-response analysis, compared with ROSS's
/// response at every node).
pub fn model_with_node_probes(example: &str, nodes: usize) -> Result<Box<dyn Model>> {
    build(example, nodes)
}

fn build(example: &str, node_probes: usize) -> Result<Box<dyn Model>> {
    let path = format!("{}/../examples/{example}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::invalid("example", format!("{path}: {e}")))?;
    let mut file: toml::Table =
        toml::from_str(&text).map_err(|e| Error::invalid("example", format!("{path}: {e}")))?;
    if node_probes > 0 {
        let probes: toml::value::Array = (0..node_probes)
            .map(|k| {
                let mut t = toml::Table::new();
                t.insert("name".into(), format!("n{k}").into());
                t.insert("node".into(), (k as i64).into());
                toml::Value::Table(t)
            })
            .collect();
        if let Some(toml::Value::Table(m)) = file.get_mut("model") {
            m.insert("probes".into(), probes.into());
        }
    }
    let cfg: ConfigFile = toml::Value::Table(file)
        .try_into()
        .map_err(|e| Error::invalid("example", format!("{path}: {e}")))?;
    whirl_core::build_model(cfg.model.as_ref(), &[])
}
