//! The one table of every plugin a config can name by `type`, with its fields: what
//! `whirl plugins` prints and `docs/config-reference.md` embeds (`whirl plugins --markdown`).
//!
//! `typetag` registers plugins but knows nothing of their fields, so the descriptions live
//! here. Tests keep the table honest: the registered `type` names of each plugin trait (read
//! from the "expected one of ..." list of a failed lookup, [`registered`]) must equal the
//! table's, and each plugin's field names (read from serde's "unknown field, expected one of"
//! list) must equal the documented ones.

use crate::analyses::Analysis;
use whirl_core::{BearingLaw, Excitation, ModelConfig};

/// The plugin traits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Model,
    BearingLaw,
    Excitation,
    Solver,
    Analysis,
}

impl Kind {
    /// Every kind, in listing order.
    pub const ALL: [Kind; 5] = [
        Kind::Model,
        Kind::BearingLaw,
        Kind::Excitation,
        Kind::Solver,
        Kind::Analysis,
    ];

    /// Heading for listings.
    pub fn title(self) -> &'static str {
        match self {
            Kind::Model => "Models",
            Kind::BearingLaw => "Bearing laws",
            Kind::Excitation => "Excitations",
            Kind::Solver => "Solvers",
            Kind::Analysis => "Analyses",
        }
    }

    /// Where in a config a plugin of this kind goes.
    pub fn location(self) -> &'static str {
        match self {
            Kind::Model => "[model] type = \"...\"",
            Kind::BearingLaw => "[[model.bearings]] law = { type = \"...\", ... }",
            Kind::Excitation => "[[excitations]] type = \"...\"",
            Kind::Solver => "(used by time-domain analyses)",
            Kind::Analysis => "[[analyses]] name = \"...\", type = \"...\"",
        }
    }
}

/// One field of a plugin's table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldDoc {
    /// The key; `parent[].key` for keys of a nested array of tables (`bearings[].name`).
    pub name: &'static str,
    /// SI unit, rpm or Hz; `-` for dimensionless or non-numeric values.
    pub unit: &'static str,
    /// The default; `None` when the field is required.
    pub default: Option<&'static str>,
    pub meaning: &'static str,
}

/// One plugin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PluginDoc {
    pub kind: Kind,
    /// The `type` it is registered under.
    pub type_name: &'static str,
    pub summary: &'static str,
    pub fields: &'static [FieldDoc],
}

const fn req(name: &'static str, unit: &'static str, meaning: &'static str) -> FieldDoc {
    FieldDoc {
        name,
        unit,
        default: None,
        meaning,
    }
}

const fn opt(
    name: &'static str,
    unit: &'static str,
    default: &'static str,
    meaning: &'static str,
) -> FieldDoc {
    FieldDoc {
        name,
        unit,
        default: Some(default),
        meaning,
    }
}

/// The top-level tables of a config.
pub const TOP_LEVEL: &[FieldDoc] = &[
    req("model", "-", "the model table `[model]`; its `type` picks the model plugin"),
    opt(
        "excitations",
        "-",
        "[]",
        "array of tables `[[excitations]]`, each with a `type`; analyses refer to them by index (0 is the first)",
    ),
    req(
        "analyses",
        "-",
        "array of tables `[[analyses]]`, each with a `name` (unique; names its output files) and a `type`; run in order",
    ),
];

/// Every plugin, by kind.
pub const PLUGINS: &[PluginDoc] = &[
    PluginDoc {
        kind: Kind::Model,
        type_name: "rigid_rotor",
        summary: "Rigid disk on a massless shaft in any number of bearings, on a moving base \
                  (El-Saeidy & Sticher 2010). 5 DOF relative to the base: x, y, z, theta_x, theta_y.",
        fields: &[
            req("mass", "kg", "disk mass m (> 0)"),
            req("diametral_inertia", "kg m^2", "diametral moment of inertia Idd (> 0)"),
            req("polar_inertia", "kg m^2", "polar moment of inertia Ipd (> 0)"),
            opt(
                "eccentricity",
                "m",
                "[0.0, 0.0]",
                "[ea, eb], eccentricity of the centre of mass along the body axes a, b: the unbalance",
            ),
            opt(
                "center_of_mass",
                "m",
                "[0.0, 0.0, 0.0]",
                "r0, the disk centre relative to the base origin in base axes (undeflected); the paper's base origin is at the left bearing: [0, 0, Ll]",
            ),
            opt(
                "speed_rpm",
                "rpm",
                "0.0",
                "rotor spin speed Omega: the speed of harmonic_response and the reference of `frequency_ratio`",
            ),
            opt(
                "damping_ratio",
                "-",
                "none",
                "the paper's damping rule: every bearing gets c = 2 zeta sqrt(m sum(k_axial)) in all three directions; an alternative to per-bearing `c` (not both)",
            ),
            opt(
                "gravity",
                "m/s^2",
                "none (off)",
                "gravity vector in base axes, e.g. [0.0, -9.81, 0.0]",
            ),
            req(
                "bearings",
                "-",
                "array of tables `[[model.bearings]]`, at least one; together they must restrain all five DOFs",
            ),
            req(
                "bearings[].name",
                "-",
                "names the bearing in outputs (`amax_<name>`); unique, not \"disk\"",
            ),
            req(
                "bearings[].position",
                "m",
                "signed axial position from the disk centre along the shaft (the paper's left bearing at -Ll, right at +Lr)",
            ),
            req(
                "bearings[].law",
                "-",
                "the bearing law, an inline table with its `type` (see Bearing laws)",
            ),
        ],
    },
    PluginDoc {
        kind: Kind::BearingLaw,
        type_name: "linear",
        summary: "Linear bearing: f = k delta + c delta', in bearing axes (lateral x, lateral y, axial z).",
        fields: &[
            req(
                "k",
                "N/m",
                "stiffness: [kx, ky, kz] (diagonal) or a 3x3 matrix [[..], [..], [..]] with cross-coupling; diagonal >= 0",
            ),
            opt("c", "N s/m", "0", "damping, the same two forms as `k`"),
        ],
    },
    PluginDoc {
        kind: Kind::BearingLaw,
        type_name: "cubic",
        summary: "Cubic-stiffness bearing (paper section 5): per axis f = k1 delta + k3 delta^3 + c delta'.",
        fields: &[
            req("k1", "N/m", "linear stiffness per axis [x, y, z], each >= 0"),
            req("k3", "N/m^3", "cubic stiffness per axis [x, y, z]"),
            opt("c", "N s/m", "0", "damping: [cx, cy, cz] or a 3x3 matrix"),
        ],
    },
    PluginDoc {
        kind: Kind::Excitation,
        type_name: "base_harmonic",
        summary: "Harmonic motion of the base on one of its six DOFs: u(t) = amplitude sin(w t + phase). \
                  Give the frequency as exactly one of frequency_ratio, frequency_hz, frequency_rpm.",
        fields: &[
            req(
                "motion",
                "-",
                "translation_x | translation_y | translation_z | rotation_x | rotation_y | rotation_z (base axes)",
            ),
            req(
                "amplitude",
                "m or rad",
                "X0 (translations, m) or th0 (rotations, rad); frequency responses are divided by it",
            ),
            opt(
                "frequency_ratio",
                "-",
                "none",
                "w = frequency_ratio x Omega (locked to the rotor speed), > 0",
            ),
            opt("frequency_hz", "Hz", "none", "w = 2 pi frequency_hz, > 0"),
            opt("frequency_rpm", "rpm", "none", "w = 2 pi frequency_rpm / 60, > 0"),
            opt("phase", "rad", "0.0", "phase of the sine"),
        ],
    },
    PluginDoc {
        kind: Kind::Analysis,
        type_name: "campbell",
        summary: "Natural frequencies (Hz), damping ratios and forward/backward whirl versus rotor speed, \
                  and the critical speeds where a mode crosses the 1x line. Writes <name>.csv \
                  (speed_rpm, f1_hz..fN_hz, whirl_1..whirl_N, zeta_1..zeta_N) and the Campbell diagram.",
        fields: &[
            req("name", "-", "names the output files and the summary entry"),
            req("speeds_rpm", "rpm", "rotor speeds: a list [0.0, 100.0] or a range { start, stop, step }"),
            opt(
                "damped",
                "-",
                "true",
                "keep the bearing damping (damped natural frequencies); false gives the undamped ones (the paper's Tables 2-3)",
            ),
        ],
    },
    PluginDoc {
        kind: Kind::Analysis,
        type_name: "frequency_response",
        summary: "A_max / X0 of the disk and each bearing versus the frequency of one base excitation, \
                  at several rotor speeds (paper Figs. 7-9, 11-12). Writes <name>.csv (speed_rpm, \
                  frequency_hz, amax_disk, amax_<bearing>...), the response plot and the peaks.",
        fields: &[
            req("name", "-", "names the output files and the summary entry"),
            req(
                "excitation",
                "-",
                "index into [[excitations]] (0 is the first) of the harmonic excitation to sweep; its own frequency is replaced by the swept one",
            ),
            req(
                "frequency_hz",
                "Hz",
                "excitation frequencies, each > 0: a list or a range { start, stop, step }",
            ),
            req("speeds_rpm", "rpm", "rotor speeds: a list or a range { start, stop, step }"),
        ],
    },
    PluginDoc {
        kind: Kind::Analysis,
        type_name: "harmonic_response",
        summary: "Linear steady state at the model's speed under unbalance and every excitation: \
                  amplitude and phase of each harmonic, and A_max of the superposed orbit per point. \
                  Writes <name>.csv, <name>_orbit.csv and the orbit plot.",
        fields: &[
            req("name", "-", "names the output files and the summary entry"),
            opt(
                "samples_per_period",
                "-",
                "256",
                "orbit samples per period of the fastest harmonic (A_max search and orbit CSV), 8..100000",
            ),
            opt(
                "window_periods",
                "-",
                "200.0",
                "when the harmonics have no common period: the sampled window, in periods of the slowest one (>= 1)",
            ),
        ],
    },
];

/// The registered `type` names of plugin trait `T`, as `typetag` lists them when asked for
/// an unknown one.
pub fn registered<T: ?Sized>() -> Vec<String>
where
    Box<T>: serde::de::DeserializeOwned,
{
    match toml::from_str::<Box<T>>("type = \"__no_such_plugin\"") {
        Ok(_) => Vec::new(),
        Err(e) => backticked_after_expected(e.message()),
    }
}

/// The registered names of `kind` (none for solvers yet).
pub fn registered_names(kind: Kind) -> Vec<String> {
    match kind {
        Kind::Model => registered::<dyn ModelConfig>(),
        Kind::BearingLaw => registered::<dyn BearingLaw>(),
        Kind::Excitation => registered::<dyn Excitation>(),
        Kind::Solver => Vec::new(),
        Kind::Analysis => registered::<dyn Analysis>(),
    }
}

/// The `` `a` `` tokens after "expected" in a serde message ("expected one of `a`, `b`").
pub fn backticked_after_expected(message: &str) -> Vec<String> {
    let Some(i) = message.find("expected") else {
        return Vec::new();
    };
    message[i..]
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The plugins of one kind.
pub fn of_kind(kind: Kind) -> impl Iterator<Item = &'static PluginDoc> {
    PLUGINS.iter().filter(move |p| p.kind == kind)
}

/// The listing `whirl plugins` prints.
pub fn listing() -> String {
    let mut s = String::new();
    s.push_str("Config top level\n");
    fields_text(&mut s, TOP_LEVEL);
    for kind in Kind::ALL {
        s.push_str(&format!("\n{} ({})\n", kind.title(), kind.location()));
        let docs: Vec<_> = of_kind(kind).collect();
        if docs.is_empty() {
            s.push_str("  none registered yet\n");
        }
        for p in &docs {
            s.push_str(&format!("\n  type = \"{}\"\n", p.type_name));
            for line in wrap(p.summary, 92) {
                s.push_str(&format!("    {line}\n"));
            }
            fields_text(&mut s, p.fields);
        }
        // Registered but not documented: listed, so nothing is hidden.
        for name in registered_names(kind) {
            if !docs.iter().any(|p| p.type_name == name) {
                s.push_str(&format!(
                    "\n  type = \"{name}\" (registered; not yet described)\n"
                ));
            }
        }
    }
    s
}

fn fields_text(s: &mut String, fields: &[FieldDoc]) {
    let w = fields
        .iter()
        .map(|f| f.name.len())
        .max()
        .unwrap_or(4)
        .max(5);
    let u = fields
        .iter()
        .map(|f| f.unit.len())
        .max()
        .unwrap_or(4)
        .max(4);
    let d = fields
        .iter()
        .map(|f| f.default.unwrap_or("required").len())
        .max()
        .unwrap_or(8);
    s.push_str(&format!(
        "    {:w$}  {:u$}  {:d$}  meaning\n",
        "field", "unit", "default"
    ));
    for f in fields {
        let lines = wrap(f.meaning, 70);
        let indent = 4 + w + 2 + u + 2 + d + 2;
        for (i, line) in lines.iter().enumerate() {
            if i == 0 {
                s.push_str(&format!(
                    "    {:w$}  {:u$}  {:d$}  {line}\n",
                    f.name,
                    f.unit,
                    f.default.unwrap_or("required")
                ));
            } else {
                s.push_str(&format!("{:indent$}{line}\n", ""));
            }
        }
    }
}

/// Splits `text` into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        if !cur.is_empty() && cur.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// The field tables as Markdown (embedded in `docs/config-reference.md`).
pub fn markdown() -> String {
    let mut s = String::new();
    s.push_str("### Top level\n\n");
    fields_md(&mut s, TOP_LEVEL);
    for kind in Kind::ALL {
        s.push_str(&format!(
            "\n### {}\n\n`{}`\n",
            kind.title(),
            kind.location()
        ));
        let docs: Vec<_> = of_kind(kind).collect();
        if docs.is_empty() {
            s.push_str("\nNone registered yet.\n");
        }
        for p in docs {
            s.push_str(&format!(
                "\n#### `type = \"{}\"`\n\n{}\n\n",
                p.type_name, p.summary
            ));
            fields_md(&mut s, p.fields);
        }
    }
    s
}

fn fields_md(s: &mut String, fields: &[FieldDoc]) {
    s.push_str("| field | unit | default | meaning |\n| --- | --- | --- | --- |\n");
    for f in fields {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            f.name,
            f.unit,
            f.default
                .map_or("required".to_string(), |d| format!("`{d}`")),
            f.meaning.replace('|', "\\|")
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn documented(kind: Kind) -> Vec<String> {
        let mut v: Vec<String> = of_kind(kind).map(|p| p.type_name.to_string()).collect();
        v.sort();
        v
    }

    #[test]
    fn registered_types_equal_the_table() {
        for kind in Kind::ALL {
            let mut reg = registered_names(kind);
            reg.sort();
            assert_eq!(
                reg,
                documented(kind),
                "{kind:?}: registry vs plugins::PLUGINS"
            );
            if kind != Kind::Solver {
                assert!(!reg.is_empty(), "{kind:?}: nothing registered");
            }
        }
    }

    /// serde's list of a struct's fields, from the error for an unknown one.
    fn serde_fields<T: serde::de::DeserializeOwned>(toml_text: &str) -> Vec<String> {
        let text = format!("__no_such_field = 1\n{toml_text}");
        match toml::from_str::<T>(&text) {
            Ok(_) => panic!("an unknown field was accepted"),
            Err(e) => {
                assert!(e.message().contains("unknown field"), "{}", e.message());
                let mut v = backticked_after_expected(e.message());
                v.sort();
                v
            }
        }
    }

    fn documented_fields(type_name: &str, nested: Option<&str>) -> Vec<String> {
        let p = PLUGINS.iter().find(|p| p.type_name == type_name).unwrap();
        let mut v: Vec<String> = p
            .fields
            .iter()
            .filter_map(|f| match (nested, f.name.split_once("[].")) {
                (None, None) => Some(f.name.to_string()),
                (Some(parent), Some((pp, child))) if pp == parent => Some(child.to_string()),
                _ => None,
            })
            .collect();
        v.sort();
        v
    }

    #[test]
    fn documented_fields_equal_the_structs() {
        use whirl_models::{BaseHarmonic, BearingConfig, Cubic, Linear, RigidRotorConfig};
        assert_eq!(
            serde_fields::<RigidRotorConfig>(""),
            documented_fields("rigid_rotor", None)
        );
        assert_eq!(
            serde_fields::<BearingConfig>(""),
            documented_fields("rigid_rotor", Some("bearings"))
        );
        assert_eq!(
            serde_fields::<Linear>(""),
            documented_fields("linear", None)
        );
        assert_eq!(serde_fields::<Cubic>(""), documented_fields("cubic", None));
        assert_eq!(
            serde_fields::<BaseHarmonic>(""),
            documented_fields("base_harmonic", None)
        );
        use crate::analyses::{Campbell, FrequencyResponse, HarmonicResponse};
        assert_eq!(
            serde_fields::<Campbell>(""),
            documented_fields("campbell", None)
        );
        assert_eq!(
            serde_fields::<FrequencyResponse>(""),
            documented_fields("frequency_response", None)
        );
        assert_eq!(
            serde_fields::<HarmonicResponse>(""),
            documented_fields("harmonic_response", None)
        );
        let mut top: Vec<String> = TOP_LEVEL.iter().map(|f| f.name.to_string()).collect();
        top.sort();
        assert_eq!(serde_fields::<crate::Config>(""), top);
    }

    #[test]
    fn listing_names_every_plugin_and_field() {
        let l = listing();
        for p in PLUGINS {
            assert!(l.contains(&format!("type = \"{}\"", p.type_name)));
            for f in p.fields {
                assert!(l.contains(f.name), "{}", f.name);
            }
        }
        assert!(l.contains("Solvers") && l.contains("none registered yet"));
        assert!(!l.contains("not yet described"), "{l}");
    }

    #[test]
    fn expected_list_parsing() {
        assert_eq!(
            backticked_after_expected("unknown variant `x`, expected one of `a`, `b`, `c`"),
            vec!["a", "b", "c"]
        );
        assert_eq!(
            backticked_after_expected("unknown variant `x`, expected `a`"),
            vec!["a"]
        );
        assert_eq!(
            backticked_after_expected("unknown variant `x`, expected `a` or `b`"),
            vec!["a", "b"]
        );
    }
}
