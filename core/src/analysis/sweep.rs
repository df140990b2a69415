//! Frequency-response sweeps (spec section 4; paper Figs. 7-9, 11-12): for each rotor speed and
//! each base-excitation frequency, the steady-state amplitude
//! `A_max = max over a cycle of sqrt(x^2 + y^2)` of every orbit point (disk, each bearing),
//! divided by the excitation's amplitude `X0`.
//!
//! Only the response at the excitation frequency is kept (first order in the base amplitude);
//! the 0x/2x centripetal loads of a base rotation and the periodic matrices are left out, and
//! the result says so in its notes.

use super::harmonic::{dot, ellipse_max_radius, LinearMatrices};
use crate::{Error, Model, Result};
use rayon::prelude::*;
use serde::Serialize;

/// `A_max / X0` over speeds, orbit points and frequencies.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyResponse {
    /// rad/s.
    pub speeds: Vec<f64>,
    /// Excitation frequencies, rad/s.
    pub frequencies: Vec<f64>,
    /// Orbit point names (disk first, then bearings).
    pub points: Vec<String>,
    /// The excitation amplitude X0 the amplitudes are divided by (m or rad).
    pub amplitude: f64,
    /// `amax[speed][point][frequency]`, divided by `amplitude`.
    pub amax: Vec<Vec<Vec<f64>>>,
    pub notes: Vec<String>,
}

/// Sweeps excitation `excitation` (an index into the model's excitations) over `frequencies`
/// (rad/s) at each of `speeds` (rad/s). Parallel over speeds and frequencies.
pub fn frequency_response(
    model: &dyn Model,
    excitation: usize,
    frequencies: &[f64],
    speeds: &[f64],
) -> Result<FrequencyResponse> {
    let (lin, note) = super::linear_part(model, "frequency_response")?;
    let exc = model.excitations().get(excitation).ok_or_else(|| {
        Error::invalid(
            "excitation",
            format!(
                "index {excitation} is out of range: the config has {} excitations",
                model.excitations().len()
            ),
        )
    })?;
    let h = exc.harmonic(model.speed()).ok_or_else(|| {
        Error::not_applicable(
            "frequency_response",
            format!(
                "excitation {excitation} ({}) is not harmonic",
                exc.describe()
            ),
        )
    })?;
    if h.amplitude == 0.0 {
        return Err(Error::invalid(
            "excitation",
            format!("excitation {excitation} has zero amplitude"),
        ));
    }
    let points = lin.orbit_points();
    let source = format!("excitations[{excitation}]");
    let amax = speeds
        .par_iter()
        .map(|&speed| {
            let m = lin.at_speed(speed);
            let mats = LinearMatrices::of(m.as_ref());
            let per_freq = frequencies
                .par_iter()
                .map(|&w| {
                    let e = exc.with_frequency(w).ok_or_else(|| {
                        Error::not_applicable(
                            "frequency_response",
                            "the excitation cannot change its frequency",
                        )
                    })?;
                    let loads = m.excitation_loads(e.as_ref(), &source)?;
                    let load = loads.iter().find(|l| l.harmonic == 1).ok_or_else(|| {
                        Error::numerical(
                            "frequency_response",
                            "the excitation produced no load at its frequency",
                        )
                    })?;
                    let (qc, qs) = mats.solve(w, &load.fc, &load.fs)?;
                    Ok(points
                        .iter()
                        .map(|p| {
                            ellipse_max_radius(
                                dot(&p.x_row, &qc),
                                dot(&p.x_row, &qs),
                                dot(&p.y_row, &qc),
                                dot(&p.y_row, &qs),
                            ) / h.amplitude.abs()
                        })
                        .collect::<Vec<f64>>())
                })
                .collect::<Result<Vec<_>>>()?;
            // Transpose to [point][frequency].
            Ok((0..points.len())
                .map(|p| per_freq.iter().map(|v| v[p]).collect())
                .collect::<Vec<Vec<f64>>>())
        })
        .collect::<Result<Vec<_>>>()?;
    let mut notes: Vec<String> = note.into_iter().collect();
    notes.push(
        "response at the excitation frequency only (first order in the base amplitude)".into(),
    );
    Ok(FrequencyResponse {
        speeds: speeds.to_vec(),
        frequencies: frequencies.to_vec(),
        points: points.iter().map(|p| p.name.clone()).collect(),
        amplitude: h.amplitude,
        amax,
        notes,
    })
}

/// Indices of the strict local maxima of `curve` (interior points only).
pub fn peaks(curve: &[f64]) -> Vec<usize> {
    (1..curve.len().saturating_sub(1))
        .filter(|&i| curve[i] > curve[i - 1] && curve[i] > curve[i + 1])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_are_strict_interior_maxima() {
        assert_eq!(peaks(&[0.0, 1.0, 0.5, 0.5, 2.0, 1.0, 3.0]), vec![1, 4]);
        assert!(peaks(&[1.0, 1.0]).is_empty());
    }
}
