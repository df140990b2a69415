//! FE rotor cases shared by tests and benches.

use whirl_core::{build_model, Model, Result};

/// The rotor of `examples/fe_cubic_hb.toml` (a 1 m steel shaft of 40 mm with a 10 kg disk at
/// mid-span carrying 50 g mm, on two cubic bearings k1 = 2e6 N/m, k3 = 2e14 N/m^3, c = 300
/// N s/m) meshed with `elements` (even) Timoshenko elements, at `rpm`; the disk is output point
/// `disk`.
pub fn cubic_fe_rotor(rpm: f64, elements: usize) -> Result<Box<dyn Model>> {
    let mid = elements / 2;
    let text = format!(
        r#"
speed_rpm = {rpm}
material = {{ density = 7810.0, youngs_modulus = 2.11e11, shear_modulus = 8.12e10 }}
shaft = [{{ length = 1.0, outer_diameter = 0.04, elements = {elements} }}]
disks = [{{ name = "disk", node = {mid}, width = 0.04, outer_diameter = 0.2, inner_diameter = 0.04, unbalance = {{ magnitude_g_mm = 50.0, angle_deg = 0.0 }} }}]
bearings = [
  {{ name = "left", node = 0, law = {{ type = "cubic", k1 = [2.0e6, 2.0e6, 0.0], k3 = [2.0e14, 2.0e14, 0.0], c = [300.0, 300.0, 0.0] }} }},
  {{ name = "right", node = {elements}, law = {{ type = "cubic", k1 = [2.0e6, 2.0e6, 0.0], k3 = [2.0e14, 2.0e14, 0.0], c = [300.0, 300.0, 0.0] }} }},
]
"#
    );
    let config: whirl_models::FeRotorConfig = toml::from_str(&text)
        .map_err(|e| whirl_core::Error::invalid("model", e.message().to_string()))?;
    build_model(&config, &[])
}
