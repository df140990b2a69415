//! Frequency-response sweeps (spec section 4; paper Figs. 7-9, 11-12): for each rotor speed and
//! each base-excitation frequency, the steady-state amplitude
//! `A_max = max over a cycle of sqrt(x^2 + y^2)` of every orbit point (disk, each bearing),
//! divided by the excitation's amplitude `X0`.
//!
//! Only the response at the excitation frequency is kept (first order in the base amplitude);
//! the 0x/2x centripetal loads of a base rotation and the periodic matrices are left out, and
//! the result says so in its notes.

use super::harmonic::{dot, ellipse_max_radius, HarmonicWork, LinearMatrices};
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
    /// The excitation amplitude X0 the amplitudes are divided by (m or rad of a base motion,
    /// N or N m of a force).
    pub amplitude: f64,
    /// `amax[speed][point][frequency]`, divided by `amplitude`.
    pub amax: Vec<Vec<Vec<f64>>>,
    /// The eigenvalues with positive real part at each speed (none when stable at every
    /// speed): the steady state there is a particular solution only, not what the system does.
    pub unstable: Vec<super::campbell::Instability>,
    pub notes: Vec<String>,
}

/// One speed of a sweep: the model at that speed, its matrices, the swept excitation and the
/// orbit points, set up once; [`SpeedSweep::amax`] evaluates one frequency.
struct SpeedSweep<'a> {
    model: Box<dyn Model>,
    mats: LinearMatrices,
    excitation: &'a dyn crate::Excitation,
    source: String,
    points: Vec<crate::OutputPoint>,
    amplitude: f64,
}

impl<'a> SpeedSweep<'a> {
    fn new(
        lin: &dyn Model,
        speed: f64,
        excitation: &'a dyn crate::Excitation,
        index: usize,
        amplitude: f64,
    ) -> Self {
        let model = lin.at_speed(speed);
        let mats = LinearMatrices::of(model.as_ref());
        let points = crate::reported_points(model.as_ref());
        SpeedSweep {
            model,
            mats,
            excitation,
            source: crate::excitation_field(index).into_owned(),
            points,
            amplitude,
        }
    }

    /// `A_max / X0` of every orbit point at excitation frequency `w` (rad/s).
    fn amax(&self, w: f64) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.points.len()];
        self.amax_into(w, &mut SweepWork::new(self.model.ndof()), &mut out)?;
        Ok(out)
    }

    /// [`SpeedSweep::amax`] into `out` (one entry per orbit point), with the buffers of `work`:
    /// the excitation's copy at `w` is the only allocation per frequency.
    fn amax_into(&self, w: f64, work: &mut SweepWork, out: &mut [f64]) -> Result<()> {
        let e = self.excitation.with_frequency(w).ok_or_else(|| {
            Error::not_applicable(
                "frequency_response",
                "the excitation cannot change its frequency",
            )
        })?;
        self.model
            .excitation_loads_into(e.as_ref(), &self.source, &mut work.loads)?;
        let load = work.loads.iter().find(|l| l.harmonic == 1).ok_or_else(|| {
            Error::numerical(
                "frequency_response",
                "the excitation produced no load at its frequency",
            )
        })?;
        let (qc, qs) = self
            .mats
            .solve_into(w, &load.fc, &load.fs, &mut work.solve)?;
        for (o, p) in out.iter_mut().zip(&self.points) {
            *o = ellipse_max_radius(
                dot(&p.x_row, qc),
                dot(&p.x_row, qs),
                dot(&p.y_row, qc),
                dot(&p.y_row, qs),
            ) / self.amplitude.abs();
        }
        Ok(())
    }
}

/// The buffers of one sweep job: the loads and the harmonic solve.
struct SweepWork {
    loads: Vec<crate::HarmonicLoad>,
    solve: HarmonicWork,
}

impl SweepWork {
    fn new(n: usize) -> Self {
        SweepWork {
            loads: Vec::new(),
            solve: HarmonicWork::new(n),
        }
    }
}

/// The swept excitation of `model` and its amplitude, checked.
fn swept(model: &dyn Model, excitation: usize) -> Result<(&dyn crate::Excitation, f64)> {
    let exc = model.excitations().get(excitation).ok_or_else(|| {
        Error::invalid(
            "excitation",
            format!(
                "index {excitation} is out of range: the config has {} excitations",
                model.excitations().len()
            ),
        )
    })?;
    let amplitude = harmonic_amplitude(exc.as_ref(), model.speed()).ok_or_else(|| {
        Error::not_applicable(
            "frequency_response",
            format!(
                "excitation {excitation} ({}) is not harmonic",
                exc.describe()
            ),
        )
    })?;
    if amplitude == 0.0 {
        return Err(Error::invalid(
            "excitation",
            format!("excitation {excitation} has zero amplitude"),
        ));
    }
    Ok((exc.as_ref(), amplitude))
}

/// The amplitude of a harmonic excitation of either kind at rotor speed `speed` (m or rad of a
/// base motion, N or N m of a force); `None` when it is not harmonic.
pub fn harmonic_amplitude(exc: &dyn crate::Excitation, speed: f64) -> Option<f64> {
    match exc.force() {
        Some(f) => f.harmonic(speed).map(|h| h.amplitude),
        None => exc.harmonic(speed).map(|h| h.amplitude),
    }
}

/// Sweeps excitation `excitation` (an index into the model's excitations) over `frequencies`
/// (rad/s) at each of `speeds` (rad/s). Parallel over speeds and frequencies.
pub fn frequency_response(
    model: &dyn Model,
    excitation: usize,
    frequencies: &[f64],
    speeds: &[f64],
) -> Result<FrequencyResponse> {
    for &w in speeds {
        crate::require_rotor(model, "speeds_rpm", w)?;
    }
    let (lin, note) = super::linear_part(model, "frequency_response")?;
    let (exc, amplitude) = swept(model, excitation)?;
    let points = crate::reported_points(lin.as_ref());
    let amax = speeds
        .par_iter()
        .map(|&speed| {
            let sw = SpeedSweep::new(lin.as_ref(), speed, exc, excitation, amplitude);
            let np = points.len();
            // [frequency][point], one row per frequency, each rayon job with its own buffers.
            let mut per_freq = vec![0.0; frequencies.len() * np.max(1)];
            per_freq
                .par_chunks_mut(np.max(1))
                .zip(frequencies.par_iter())
                .try_for_each_init(
                    || SweepWork::new(lin.ndof()),
                    |work, (row, &w)| sw.amax_into(w, work, row),
                )?;
            // Transpose to [point][frequency].
            Ok((0..np)
                .map(|p| per_freq.iter().skip(p).step_by(np).copied().collect())
                .collect::<Vec<Vec<f64>>>())
        })
        .collect::<Result<Vec<_>>>()?;
    let mut notes: Vec<String> = note.into_iter().collect();
    let unstable = speeds
        .iter()
        .flat_map(|&w| super::harmonic::stability(lin.at_speed(w).as_ref(), &mut notes))
        .collect();
    notes.push(if exc.force().is_some() {
        "response at the excitation frequency only".into()
    } else {
        "response at the excitation frequency only (first order in the base amplitude)".into()
    });
    Ok(FrequencyResponse {
        speeds: speeds.to_vec(),
        frequencies: frequencies.to_vec(),
        points: points.iter().map(|p| p.name.clone()).collect(),
        amplitude,
        amax,
        unstable,
        notes,
    })
}

/// A resonance peak of one curve of a sweep: the grid maximum and the maximum refined between its
/// grid neighbours (golden-section search on the exact response), so that peak heights do not
/// depend on how close a grid point happens to fall to a sharp, lightly damped resonance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Peak {
    /// Grid frequency of the local maximum (rad/s) and its amplitude.
    pub grid_frequency: f64,
    pub grid_amplitude: f64,
    /// Refined frequency (rad/s) and amplitude (divided by X0, like the sweep).
    pub frequency: f64,
    pub amplitude: f64,
}

/// The peaks of curve `amax[speed][point]` of `fr`, each refined on the exact response of
/// `model` (the same model and excitation index the sweep was computed with).
pub fn refined_peaks(
    model: &dyn Model,
    excitation: usize,
    fr: &FrequencyResponse,
    speed: usize,
    point: usize,
) -> Result<Vec<Peak>> {
    let (lin, _) = super::linear_part(model, "frequency_response")?;
    let (exc, amplitude) = swept(model, excitation)?;
    let sw = SpeedSweep::new(lin.as_ref(), fr.speeds[speed], exc, excitation, amplitude);
    if point >= sw.points.len() {
        return Err(Error::invalid(
            "point",
            format!("index {point} is out of range"),
        ));
    }
    let response = |w: f64| -> Result<f64> { Ok(sw.amax(w)?[point]) };
    let curve = &fr.amax[speed][point];
    peaks(curve)
        .into_iter()
        .map(|i| {
            // Golden-section search for the maximum on [w_{i-1}, w_{i+1}].
            let (w, amp) = crate::math::golden_section_max(
                &mut |w| response(w),
                fr.frequencies[i - 1],
                fr.frequencies[i + 1],
                1e-12,
            )?;
            let (w, amp) = if amp >= curve[i] {
                (w, amp)
            } else {
                (fr.frequencies[i], curve[i])
            };
            Ok(Peak {
                grid_frequency: fr.frequencies[i],
                grid_amplitude: curve[i],
                frequency: w,
                amplitude: amp,
            })
        })
        .collect()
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
