//! Stationary random base acceleration on one base DOF: filtered white noise with the
//! Kanai-Tajimi spectrum (Kanai 1957, Tajimi 1960) or the Clough-Penzien spectrum (Clough &
//! Penzien 1975), as a seeded sum of cosines (Shinozuka & Deodatis 1991;
//! [`whirl_core::analysis::random`], docs/random.md).

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::sync::OnceLock;
use whirl_core::analysis::random::{
    clough_penzien_filter, kanai_tajimi, simpson, CosineSum, MAX_LINES,
};
use whirl_core::error::require_positive;
use whirl_core::{BaseDof, BaseMotion, Error, Excitation, Result, SpectralLine};

/// The target acceleration spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SeismicSpectrum {
    /// G(w) = S0 (wg^4 + 4 zg^2 wg^2 w^2) / ((wg^2 - w^2)^2 + 4 zg^2 wg^2 w^2)
    KanaiTajimi,
    /// Kanai-Tajimi times the high-pass w^4 / ((wf^2 - w^2)^2 + 4 zf^2 wf^2 w^2)
    CloughPenzien,
}

/// Stationary random base acceleration on one base DOF (filtered white noise, seeded): the
/// one-sided Kanai-Tajimi or Clough-Penzien spectrum G(w), sampled as a sum of frequency_count
/// cosines with random phases over [frequency_min_hz, frequency_max_hz] (Shinozuka & Deodatis
/// 1991). The band's lower edge is the low-frequency cut-off the Kanai-Tajimi spectrum needs
/// (its displacement PSD G / w^4 is not integrable at 0). Give the intensity as exactly one of s0
/// and rms_acceleration. The path repeats after 1 / df, df = band / frequency_count.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseRandom {
    /// translation_x | translation_y | translation_z | rotation_x | rotation_y | rotation_z (base
    /// axes)
    pub motion: BaseDof,
    /// kanai_tajimi | clough_penzien
    pub spectrum: SeismicSpectrum,
    /// one-sided bedrock white-noise intensity S0, per rad/s ((m/s^2)^2 s/rad for translations,
    /// (rad/s^2)^2 s/rad for rotations), > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "(m/s^2)^2/(rad/s)", "x-default" = "none"))]
    pub s0: Option<f64>,
    /// the RMS base acceleration over the band (S0 scaled to it), > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "m/s^2 or rad/s^2", "x-default" = "none"))]
    pub rms_acceleration: Option<f64>,
    /// soil filter frequency w_g / (2 pi), > 0
    #[schemars(extend("x-unit" = "Hz"))]
    pub ground_frequency_hz: f64,
    /// soil filter damping ratio zeta_g, > 0
    pub ground_damping: f64,
    /// Clough-Penzien high-pass frequency w_f / (2 pi), > 0 (clough_penzien only)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "none"))]
    pub filter_frequency_hz: Option<f64>,
    /// Clough-Penzien high-pass damping ratio zeta_f, > 0 (clough_penzien only)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-default" = "none"))]
    pub filter_damping: Option<f64>,
    /// lower edge of the sampled band (the low-frequency cut-off), > 0
    #[serde(default = "default_f_min")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "0.1"))]
    pub frequency_min_hz: f64,
    /// upper edge of the sampled band, > frequency_min_hz
    #[serde(default = "default_f_max")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "50"))]
    pub frequency_max_hz: f64,
    /// number of cosines, 1 to 100000 (one sin_cos each per evaluation)
    #[serde(default = "default_count")]
    #[schemars(extend("x-default" = "1000"))]
    pub frequency_count: usize,
    /// seed of the random phases (ChaCha8: the same path on every platform)
    #[serde(default)]
    #[schemars(extend("x-default" = "0"))]
    pub seed: u64,
    /// The scale S0 and the sample path, built on first use.
    #[serde(skip)]
    #[schemars(skip)]
    prepared: OnceLock<Prepared>,
}

#[derive(Clone, Debug)]
struct Prepared {
    s0: f64,
    path: Option<CosineSum>,
}

fn default_f_min() -> f64 {
    0.1
}
fn default_f_max() -> f64 {
    50.0
}
fn default_count() -> usize {
    1000
}

impl BaseRandom {
    /// The band (rad/s).
    fn band(&self) -> (f64, f64) {
        (TAU * self.frequency_min_hz, TAU * self.frequency_max_hz)
    }

    /// The spectrum's shape at `w` for S0 = 1.
    fn shape(&self, w: f64) -> f64 {
        let g = kanai_tajimi(w, TAU * self.ground_frequency_hz, self.ground_damping);
        match self.spectrum {
            SeismicSpectrum::KanaiTajimi => g,
            SeismicSpectrum::CloughPenzien => {
                g * clough_penzien_filter(
                    w,
                    TAU * self.filter_frequency_hz.unwrap_or(0.0),
                    self.filter_damping.unwrap_or(0.0),
                )
            }
        }
    }

    /// The bedrock intensity S0: given, or scaled so that the band's variance is
    /// rms_acceleration^2 (Simpson's rule, 20000 intervals).
    fn s0(&self) -> f64 {
        self.prepared().s0
    }

    fn prepared(&self) -> &Prepared {
        self.prepared.get_or_init(|| {
            let (lo, hi) = self.band();
            let s0 = match (self.s0, self.rms_acceleration) {
                (Some(s), _) => s,
                (None, Some(r)) => r * r / simpson(|w| self.shape(w), lo, hi, 20_000),
                _ => 0.0,
            };
            let line = |w: f64| self.line(w, s0);
            let path =
                CosineSum::new("base_random", lo, hi, self.frequency_count, self.seed, line).ok();
            Prepared { s0, path }
        })
    }

    fn line(&self, w: f64, s0: f64) -> SpectralLine {
        let (lo, hi) = self.band();
        let mut l = SpectralLine::default();
        if w >= lo && w <= hi && w > 0.0 {
            l.psd = s0 * self.shape(w);
            // The base displacement of a unit acceleration Re(e^{iwt}): -1/w^2.
            l.transfer[self.motion.index()] = (-1.0 / (w * w), 0.0);
        }
        l
    }
}

whirl_core::register_plugin!(Excitation, "base_random", BaseRandom);

#[typetag::serde(name = "base_random")]
impl Excitation for BaseRandom {
    fn validate(&self, field: &str) -> Result<()> {
        let f = |n: &str| format!("{field}.{n}");
        match (self.s0, self.rms_acceleration) {
            (Some(s), None) => require_positive(&f("s0"), s)?,
            (None, Some(r)) => require_positive(&f("rms_acceleration"), r)?,
            _ => {
                return Err(Error::invalid(
                    field,
                    "give the intensity as exactly one of s0 and rms_acceleration",
                ))
            }
        }
        require_positive(&f("ground_frequency_hz"), self.ground_frequency_hz)?;
        require_positive(&f("ground_damping"), self.ground_damping)?;
        match self.spectrum {
            SeismicSpectrum::CloughPenzien => {
                for (name, v) in [
                    ("filter_frequency_hz", self.filter_frequency_hz),
                    ("filter_damping", self.filter_damping),
                ] {
                    match v {
                        Some(v) => require_positive(&f(name), v)?,
                        None => {
                            return Err(Error::invalid(
                                f(name),
                                "the clough_penzien spectrum needs it",
                            ))
                        }
                    }
                }
            }
            SeismicSpectrum::KanaiTajimi => {
                if self.filter_frequency_hz.is_some() || self.filter_damping.is_some() {
                    return Err(Error::invalid(
                        f("spectrum"),
                        "filter_frequency_hz and filter_damping belong to spectrum = \"clough_penzien\"",
                    ));
                }
            }
        }
        require_positive(&f("frequency_min_hz"), self.frequency_min_hz)?;
        require_positive(&f("frequency_max_hz"), self.frequency_max_hz)?;
        if self.frequency_max_hz <= self.frequency_min_hz || !self.frequency_max_hz.is_finite() {
            return Err(Error::invalid(
                f("frequency_max_hz"),
                format!(
                    "must be finite and above frequency_min_hz = {} Hz, got {} Hz",
                    self.frequency_min_hz, self.frequency_max_hz
                ),
            ));
        }
        if self.frequency_count == 0 || self.frequency_count > MAX_LINES {
            return Err(Error::invalid(
                f("frequency_count"),
                format!("must be 1 to {MAX_LINES}, got {}", self.frequency_count),
            ));
        }
        let s0 = self.s0();
        if !(s0.is_finite() && s0 > 0.0) || self.prepared().path.is_none() {
            return Err(Error::invalid(
                field,
                format!("the spectrum is not finite over the band (S0 = {s0})"),
            ));
        }
        Ok(())
    }

    fn base_motion(&self, t: f64, _speed: f64, out: &mut BaseMotion) {
        if let Some(p) = &self.prepared().path {
            p.add_to(t, out);
        }
    }

    fn rotates_base(&self, _speed: f64) -> bool {
        self.motion.index() >= 3
    }

    fn spectral_density(&self, omega: f64) -> Option<SpectralLine> {
        Some(self.line(omega, self.s0()))
    }

    fn spectral_band(&self) -> Option<(f64, f64, String, &'static str)> {
        let (lo, hi) = self.band();
        let unit = if self.motion.index() < 3 {
            "m/s^2"
        } else {
            "rad/s^2"
        };
        Some((
            lo,
            hi,
            format!("base acceleration {}", self.motion.name()),
            unit,
        ))
    }

    fn seed(&self) -> Option<u64> {
        Some(self.seed)
    }

    fn with_seed(&self, seed: u64) -> Option<Box<dyn Excitation>> {
        Some(Box::new(BaseRandom {
            seed,
            prepared: OnceLock::new(),
            ..self.clone()
        }))
    }

    fn with_frequency(&self, _omega: f64) -> Option<Box<dyn Excitation>> {
        None
    }

    fn describe(&self) -> String {
        let intensity = match (self.s0, self.rms_acceleration) {
            (Some(s), _) => format!("S0 {s}"),
            (_, Some(r)) => format!("rms {r}"),
            _ => "no intensity".into(),
        };
        format!(
            "base_random {} {:?} ({intensity}, {} to {} Hz, {} lines, seed {})",
            self.motion.name(),
            self.spectrum,
            self.frequency_min_hz,
            self.frequency_max_hz,
            self.frequency_count,
            self.seed
        )
    }

    fn clone_box(&self) -> Box<dyn Excitation> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kt(toml_extra: &str) -> BaseRandom {
        toml::from_str(&format!(
            "motion = \"translation_x\"\nspectrum = \"kanai_tajimi\"\nground_frequency_hz = 2.5\nground_damping = 0.6\n{toml_extra}"
        ))
        .unwrap()
    }

    /// rms_acceleration scales S0 so that the sample path's variance is its square (1e-3, the
    /// midpoint rule on 1000 lines against Simpson), and S0 given gives G(0+) = S0 (1 + 2 r^2).
    #[test]
    fn intensity_by_rms_or_s0() {
        let e = kt("rms_acceleration = 1.5");
        e.validate("excitations[0]").unwrap();
        let v = e
            .prepared()
            .path
            .as_ref()
            .unwrap()
            .variance(BaseDof::TranslationX)[2];
        assert!((v / 2.25 - 1.0).abs() < 1e-3, "{v}");
        let e = kt("s0 = 0.02");
        // At 0.1 Hz, f / f_g = 0.04: G = S0 (1 + 2 (f / f_g)^2 + ...) = 1.0032 S0.
        let g = e.spectral_density(TAU * 0.1000001).unwrap().psd;
        assert!((g / 0.02 - 1.0032).abs() < 1e-4, "{g}");
        assert_eq!(e.spectral_density(TAU * 60.0).unwrap().psd, 0.0);
    }

    #[test]
    fn bad_fields_are_named() {
        let e = kt("s0 = 0.02\nrms_acceleration = 1.0")
            .validate("excitations[1]")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("excitations[1]: give the intensity"), "{e}");
        let e = kt("s0 = 0.02\nfrequency_count = 0")
            .validate("excitations[0]")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("excitations[0].frequency_count"), "{e}");
        let mut c = kt("s0 = 0.02");
        c.spectrum = SeismicSpectrum::CloughPenzien;
        let e = c.validate("excitations[0]").unwrap_err().to_string();
        assert!(e.starts_with("excitations[0].filter_frequency_hz"), "{e}");
        let e = kt("s0 = 0.02\nfrequency_max_hz = 0.05")
            .validate("excitations[0]")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("excitations[0].frequency_max_hz"), "{e}");
    }

    /// A new seed is a new path; the same seed the same path.
    #[test]
    fn seeds_move_the_path() {
        let e = kt("s0 = 0.02\nseed = 4");
        let at = |e: &dyn Excitation| {
            let mut m = BaseMotion::default();
            e.base_motion(0.7, 0.0, &mut m);
            m.acceleration[0]
        };
        let same = e.with_seed(4).unwrap();
        let other = e.with_seed(5).unwrap();
        assert_eq!(at(&e), at(same.as_ref()));
        assert_ne!(at(&e), at(other.as_ref()));
        assert_eq!(other.seed(), Some(5));
        assert!(!e.rotates_base(0.0));
    }
}
