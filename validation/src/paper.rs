//! The paper's rotor (Table 1), its printed Tables 2 and 3, the closed forms of spec section 4,
//! and the side-by-side comparison of whirl's numbers with the printed ones.

use whirl_core::analysis::campbell::{campbell, modes, CampbellParams};
use whirl_core::{units, Excitation, Model, ModelConfig, Result};
use whirl_models::RigidRotorConfig;

/// The paper's Table 1 rotor as a config (`shared/data/paper_table1_rotor.toml` restated):
/// base origin at the left bearing, so the disk centre sits at r0 = (0, 0, Ll).
pub const TABLE1_MODEL: &str = r#"
mass = 5670.0
diametral_inertia = 3550.0
polar_inertia = 7100.0
eccentricity = [1.0e-4, 1.0e-4]
center_of_mass = [0.0, 0.0, 0.33]
speed_rpm = 1000.0

[[bearings]]
name = "left"
position = -0.33
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }

[[bearings]]
name = "right"
position = 0.67
law = { type = "linear", k = [1.0e8, 1.0e8, 1.0e8] }
"#;

/// The Table 1 rotor's config, undamped.
pub fn table1_config() -> RigidRotorConfig {
    toml::from_str(TABLE1_MODEL).expect("the built-in Table 1 config parses")
}

/// The Table 1 rotor at `speed_rpm` with damping ratio `zeta` (the paper's rule; 0 for none)
/// and the given excitations.
pub fn table1_rotor(
    speed_rpm: f64,
    zeta: f64,
    excitations: &[Box<dyn Excitation>],
) -> Result<Box<dyn Model>> {
    let mut c = table1_config();
    c.speed_rpm = speed_rpm;
    c.damping_ratio = (zeta > 0.0).then_some(zeta);
    c.build(excitations)
}

/// A printed table: rows of (speed or mode label) and values.
#[derive(Clone, Debug, PartialEq)]
pub struct PrintedTable {
    pub columns: Vec<String>,
    pub rows: Vec<(String, Vec<f64>)>,
}

fn parse_csv(text: &str) -> PrintedTable {
    let mut lines = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| {
            let mut f = l.split(',').map(str::trim);
            let label = f.next().unwrap_or("").to_string();
            (
                label,
                f.map(|v| v.parse().expect("numeric table entry")).collect(),
            )
        })
        .collect();
    PrintedTable {
        columns: header[1..].to_vec(),
        rows,
    }
}

/// Table 2 as printed (`mode, exact, jacobi, qr, matlab`), Hz.
pub fn printed_table2() -> PrintedTable {
    parse_csv(include_str!("../data/paper_table2.csv"))
}

/// Table 3, the authors' own-code column (`speed_rpm, f1B, f1F, fa, f2B, f2F`), Hz.
pub fn printed_table3() -> PrintedTable {
    parse_csv(include_str!("../data/paper_table3_own_code.csv"))
}

/// Table 3, the MATLAB column, Hz.
pub fn printed_table3_matlab() -> PrintedTable {
    parse_csv(include_str!("../data/paper_table3_matlab.csv"))
}

/// Closed-form natural frequencies at Omega = 0 (spec section 4): `[f1, f2, fa, f4, f5]` in Hz.
pub fn table2_closed_form() -> [f64; 5] {
    let (m, idd) = (5670.0_f64, 3550.0_f64);
    let (kr, kl, akr, akl, lr, ll) = (1e8_f64, 1e8_f64, 1e8_f64, 1e8_f64, 0.67_f64, 0.33_f64);
    let fa = ((akr + akl) / m).sqrt() / (2.0 * std::f64::consts::PI);
    let p = m * (kr * lr * lr + kl * ll * ll) + idd * (kr + kl);
    let disc = (p * p - 4.0 * m * idd * kr * kl * (lr + ll).powi(2)).sqrt();
    let f = |lam2: f64| lam2.sqrt() / (2.0 * std::f64::consts::PI);
    let (f1, f4) = (
        f((p - disc) / (2.0 * m * idd)),
        f((p + disc) / (2.0 * m * idd)),
    );
    [f1, f1, fa, f4, f4]
}

/// whirl's Table 2: the five undamped natural frequencies at 0 rpm, ascending (Hz).
pub fn table2() -> Result<Vec<f64>> {
    let r = table1_rotor(0.0, 0.0, &[])?;
    Ok(modes(
        r.as_ref(),
        &CampbellParams {
            damped: false,
            ..Default::default()
        },
    )?
    .iter()
    .map(|m| m.frequency_hz)
    .collect())
}

/// whirl's Table 3 at the given speeds: `[f1B, f1F, fa, f2B, f2F]` per speed (Hz), undamped, each
/// mode picked by its whirl direction (the axial mode has none).
pub fn table3(speeds_rpm: &[f64]) -> Result<Vec<[f64; 5]>> {
    let r = table1_rotor(0.0, 0.0, &[])?;
    let speeds: Vec<f64> = speeds_rpm.iter().map(|&s| units::rpm_to_rad_s(s)).collect();
    let c = campbell(
        r.as_ref(),
        &speeds,
        &CampbellParams {
            damped: false,
            ..Default::default()
        },
    )?;
    use whirl_core::analysis::campbell::Whirl;
    Ok(c.modes
        .iter()
        .map(|ms| {
            let pick = |w: Whirl, k: usize| {
                ms.iter()
                    .filter(|m| m.whirl == w)
                    .nth(k)
                    .map_or(f64::NAN, |m| m.frequency_hz)
            };
            [
                pick(Whirl::Backward, 0),
                pick(Whirl::Forward, 0),
                pick(Whirl::None, 0),
                pick(Whirl::Backward, 1),
                pick(Whirl::Forward, 1),
            ]
        })
        .collect())
}

/// A harmonic base excitation on `motion` with amplitude `amplitude` at `frequency_ratio` x the
/// rotor speed (the sweeps replace the frequency).
pub fn base_excitation(
    motion: whirl_core::BaseDof,
    amplitude: f64,
    frequency_ratio: f64,
) -> Box<dyn Excitation> {
    Box::new(whirl_models::BaseHarmonic {
        motion,
        amplitude,
        frequency_ratio: Some(frequency_ratio),
        frequency_hz: None,
        frequency_rpm: None,
        phase: 0.0,
    })
}

/// The paper's frequency-response sweep (Figs. 7-9, 11-12): base excitation on `motion`, damping
/// ratio `zeta`, frequencies `f_start..=f_stop` Hz in steps of `f_step`, at `speeds_rpm`.
pub fn sweep(
    motion: whirl_core::BaseDof,
    zeta: f64,
    speeds_rpm: &[f64],
    (f_start, f_stop, f_step): (f64, f64, f64),
) -> Result<whirl_core::analysis::sweep::FrequencyResponse> {
    let amplitude = if motion.index() < 3 { 2e-4 } else { 1e-4 };
    let r = table1_rotor(1000.0, zeta, &[base_excitation(motion, amplitude, 0.5)])?;
    let freqs: Vec<f64> = whirl_core::Range {
        start: f_start,
        stop: f_stop,
        step: f_step,
    }
    .values("frequency_hz")?
    .into_iter()
    .map(units::hz_to_rad_s)
    .collect();
    let speeds: Vec<f64> = speeds_rpm.iter().map(|&s| units::rpm_to_rad_s(s)).collect();
    whirl_core::analysis::sweep::frequency_response(r.as_ref(), 0, &freqs, &speeds)
}

/// The peaks of one curve of a sweep: `(frequency_hz, amplitude)` of each strict local maximum.
pub fn sweep_peaks(
    fr: &whirl_core::analysis::sweep::FrequencyResponse,
    speed: usize,
    point: usize,
) -> Vec<(f64, f64)> {
    let curve = &fr.amax[speed][point];
    whirl_core::analysis::sweep::peaks(curve)
        .into_iter()
        .map(|i| (units::rad_s_to_hz(fr.frequencies[i]), curve[i]))
        .collect()
}
