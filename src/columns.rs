//! Column names and their units: every numeric column of every CSV whirl writes ends in a unit
//! suffix (`t_s`, `x_m`, `theta_x_rad`, `x_dot_m_per_s`, `frequency_hz`, `amax_disk_m`) or is a
//! dimensionless quantity that says so (`amax_over_x0_disk`, `zeta_1`, `stable`).
//!
//! [`unit`] reads the unit back from a name; `summary.json` lists it for every column of every
//! CSV ([`csv_units`], under each analysis' `columns`), and the header tests refuse a numeric
//! column [`unit`] does not know (`tests/columns.rs`).

/// Unit suffixes and the unit they name, longest first (a name is matched against the first
/// suffix it ends with).
const SUFFIXES: &[(&str, &str)] = &[
    ("_m2_per_s4_per_hz", "(m/s^2)^2/Hz"),
    ("_rad2_per_s4_per_hz", "(rad/s^2)^2/Hz"),
    ("_m2_per_hz", "m^2/Hz"),
    ("_rad2_per_hz", "rad^2/Hz"),
    ("_N2_per_hz", "N^2/Hz"),
    ("_m_per_s2", "m/s^2"),
    ("_rad_per_s2", "rad/s^2"),
    ("_m_per_rad", "m/rad"),
    ("_m_per_N", "m/N"),
    ("_rad_per_s", "rad/s"),
    ("_m_per_s", "m/s"),
    ("_N_per_m", "N/m"),
    ("_N_s_per_m", "N s/m"),
    ("_1_s", "1/s"),
    ("_rpm", "rpm"),
    ("_hz", "Hz"),
    ("_deg", "deg"),
    ("_rad", "rad"),
    ("_kg_m", "kg m"),
    ("_g_mm", "g mm"),
    ("_kg", "kg"),
    ("_s", "s"),
    ("_m", "m"),
    ("_N", "N"),
];

/// Dimensionless columns: exact names.
const DIMENSIONLESS: &[&str] = &[
    "harmonic",
    "stable",
    "leading_multiplier",
    "relative_difference",
    "mode",
    "order",
    "zeta",
    "log_dec",
    "seed",
];

/// Dimensionless columns: name prefixes (`amax_over_x0_<point>`, `zeta_<k>`).
const DIMENSIONLESS_PREFIXES: &[&str] = &["amax_over_x0_", "zeta_", "log_dec_", "mac_", "af_"];

/// The unit of column `name`: `"s"`, `"m"`, `"m/N"`, ..., `"-"` for a dimensionless one
/// (an exact name of the list, a prefix such as `amax_over_x0_`, or a `_ratio` or `_norm`
/// (normalised: a mode shape) suffix), `None`
/// for a name that names no unit.
pub fn unit(name: &str) -> Option<&'static str> {
    if DIMENSIONLESS.contains(&name)
        || DIMENSIONLESS_PREFIXES.iter().any(|p| name.starts_with(p))
        || name.ends_with("_ratio")
        || name.ends_with("_norm")
    {
        return Some("-");
    }
    SUFFIXES
        .iter()
        .find(|(s, _)| name.len() > s.len() && name.ends_with(s))
        .map(|(_, u)| *u)
}

/// The unit suffix of a DOF named `name`: `rad` for an angle (`theta_x`, `phi`, `psi`, a name
/// with `tilt` or `angle`), `m` otherwise. The models' DOFs are lateral and axial
/// displacements and tilts (spec section 2: `x, y, z, theta_x, theta_y`).
pub fn dof_unit(name: &str) -> &'static str {
    let n = name.to_ascii_lowercase();
    let angle = ["theta", "phi", "psi", "alpha", "beta", "gamma"]
        .iter()
        .any(|p| n.starts_with(p))
        || n.contains("tilt")
        || n.contains("angle");
    if angle {
        "rad"
    } else {
        "m"
    }
}

/// `<dof>_<unit>`: `x_m`, `theta_x_rad`.
pub fn dof_column(name: &str) -> String {
    format!("{name}_{}", dof_unit(name))
}

/// `<dof>_dot_<unit>_per_s`: `x_dot_m_per_s`, `theta_x_dot_rad_per_s`.
pub fn velocity_column(name: &str) -> String {
    format!("{name}_dot_{}_per_s", dof_unit(name))
}

/// The header of a CSV document (its first line not starting with `#`).
fn header_and_rows(csv: &[u8]) -> (Vec<String>, Vec<Vec<String>>) {
    let text = String::from_utf8_lossy(csv);
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .map(|l| crate::output::split_csv_line(l))
        .unwrap_or_default();
    let rows = lines.map(crate::output::split_csv_line).collect();
    (header, rows)
}

/// True when every non-empty cell of column `c` is a number (an all-empty column counts as
/// numeric: it has no text).
fn numeric(rows: &[Vec<String>], c: usize) -> bool {
    rows.iter().all(|r| {
        r.get(c)
            .is_none_or(|v| v.is_empty() || v.trim().parse::<f64>().is_ok())
    })
}

/// The units of a CSV's columns, in header order: `(name, unit)`, `unit` `None` for a text
/// column (`source`, `whirl_1`) and `Some("?")` for a numeric column without a unit (a bug the
/// header tests catch).
pub fn csv_units(csv: &[u8]) -> Vec<(String, Option<&'static str>)> {
    let (header, rows) = header_and_rows(csv);
    header
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let u = if numeric(&rows, c) {
                Some(unit(name).unwrap_or("?"))
            } else {
                None
            };
            (name.clone(), u)
        })
        .collect()
}

/// The numeric columns of a CSV without a unit ([`csv_units`] `"?"`).
pub fn columns_without_unit(csv: &[u8]) -> Vec<String> {
    csv_units(csv)
        .into_iter()
        .filter(|(_, u)| *u == Some("?"))
        .map(|(n, _)| n)
        .collect()
}

/// `summary.json`'s `columns` entry of one analysis: per CSV file, per column its unit (`"-"`
/// dimensionless, `"text"` for a text column).
pub fn units_json(files: &[crate::analyses::OutputFile]) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for f in files.iter().filter(|f| f.name.ends_with(".csv")) {
        let cols: serde_json::Map<String, serde_json::Value> = csv_units(&f.bytes)
            .into_iter()
            .map(|(n, u)| (n, serde_json::json!(u.unwrap_or("text"))))
            .collect();
        m.insert(f.name.clone(), serde_json::Value::Object(cols));
    }
    serde_json::Value::Object(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_read_from_the_suffix() {
        for (name, u) in [
            ("t_s", Some("s")),
            ("x_m", Some("m")),
            ("theta_x_rad", Some("rad")),
            ("x_dot_m_per_s", Some("m/s")),
            ("theta_y_dot_rad_per_s", Some("rad/s")),
            ("frequency_hz", Some("Hz")),
            ("speed_rpm", Some("rpm")),
            ("amax_disk_m", Some("m")),
            ("amax_over_x0_disk", Some("-")),
            ("amax_over_f0_disk_m_per_N", Some("m/N")),
            ("amax_over_theta0_disk_m_per_rad", Some("m/rad")),
            ("leading_exponent_1_s", Some("1/s")),
            ("excitations_0_amplitude_N", Some("N")),
            ("phase_x_disk_deg", Some("deg")),
            ("zeta_1", Some("-")),
            ("stable", Some("-")),
            ("amplitude", None),
            ("x", None),
            ("amax_disk", None),
            ("t", None),
            ("dt", None),
            ("_m", None),
        ] {
            assert_eq!(unit(name), u, "{name}");
        }
    }

    #[test]
    fn dof_units_follow_the_names() {
        assert_eq!(dof_column("x"), "x_m");
        assert_eq!(dof_column("theta_y"), "theta_y_rad");
        assert_eq!(velocity_column("theta_x"), "theta_x_dot_rad_per_s");
        assert_eq!(velocity_column("q0"), "q0_dot_m_per_s");
    }

    #[test]
    fn text_columns_have_no_unit_and_unitless_numbers_are_caught() {
        let csv = b"source,harmonic,amplitude_m,phase_rad,bad\nunbalance,1,1e-6,,3\n";
        let u = csv_units(csv);
        assert_eq!(u[0], ("source".to_string(), None));
        assert_eq!(u[1].1, Some("-"));
        assert_eq!(u[3].1, Some("rad"));
        assert_eq!(columns_without_unit(csv), ["bad"]);
    }
}
