//! Ship motion of the base: a long-crested sea state with the JONSWAP spectrum (Hasselmann et
//! al. 1973; DNV-RP-C205 sec. 3.5.5) turned into roll, pitch, heave (any base DOFs) by response
//! amplitude operators, as a seeded sum of cosines (Shinozuka & Deodatis 1991;
//! [`whirl_core::analysis::random`], docs/random.md).

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::sync::OnceLock;
use whirl_core::analysis::random::{jonswap, CosineSum, MAX_LINES};
use whirl_core::error::require_positive;
use whirl_core::{BaseDof, BaseMotion, Error, Excitation, Result, SpectralLine};

/// The response amplitude operator of one base DOF: the motion per metre of wave amplitude,
/// interpolated linearly in frequency between the table's points and zero outside them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Rao {
    /// the base DOF it moves (heave: translation_z for a vertical Zb; roll, pitch: rotation_x,
    /// rotation_y)
    pub motion: BaseDof,
    /// wave frequencies of the table, increasing, > 0
    #[schemars(extend("x-unit" = "Hz"))]
    pub frequency_hz: Vec<f64>,
    /// motion amplitude per wave amplitude at each frequency, >= 0 (m/m for translations, rad/m
    /// for rotations)
    #[schemars(extend("x-unit" = "m/m or rad/m"))]
    pub amplitude: Vec<f64>,
    /// phase lead of the motion over the wave elevation at the base origin at each frequency
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-unit" = "deg", "x-default" = "zeros"))]
    pub phase_deg: Vec<f64>,
}

impl Rao {
    /// The complex RAO `(re, im)` at `f` (Hz).
    fn at(&self, f: f64) -> (f64, f64) {
        let x = &self.frequency_hz;
        let (Some(first), Some(last)) = (x.first(), x.last()) else {
            return (0.0, 0.0);
        };
        if f < *first || f > *last {
            return (0.0, 0.0);
        }
        let i = x.partition_point(|v| *v <= f).clamp(1, x.len().max(2) - 1);
        let (amp, ph) = if x.len() == 1 {
            (self.amplitude[0], self.phase(0))
        } else {
            let s = (f - x[i - 1]) / (x[i] - x[i - 1]);
            (
                self.amplitude[i - 1] + s * (self.amplitude[i] - self.amplitude[i - 1]),
                self.phase(i - 1) + s * (self.phase(i) - self.phase(i - 1)),
            )
        };
        let p = ph.to_radians();
        (amp * p.cos(), amp * p.sin())
    }

    fn phase(&self, i: usize) -> f64 {
        self.phase_deg.get(i).copied().unwrap_or(0.0)
    }
}

/// Ship motion of the base from a long-crested JONSWAP sea state (seeded): the wave elevation's
/// one-sided spectrum S(w) (Hasselmann et al. 1973, DNV-RP-C205 Eq. 3.5.5.5) sampled as a sum of
/// frequency_count cosines with random phases over [frequency_min_hz, frequency_max_hz], each
/// base DOF moving by its response amplitude operator (raos). The path repeats after 1 / df.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShipMotion {
    /// significant wave height H_s (4 sqrt(m0)), > 0
    #[schemars(extend("x-unit" = "m"))]
    pub hs: f64,
    /// spectral peak period T_p, > 0
    #[schemars(extend("x-unit" = "s"))]
    pub tp: f64,
    /// JONSWAP peakedness gamma, 1 to 7 (1: Pierson-Moskowitz; DNV-RP-C205 recommends 3.3
    /// when unknown)
    #[serde(default = "default_gamma")]
    #[schemars(extend("x-default" = "3.3"))]
    pub gamma: f64,
    /// the RAO table of each driven base DOF, at least one, each DOF at most once
    pub raos: Vec<Rao>,
    /// lower edge of the sampled band, > 0
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "0.5 / tp"))]
    pub frequency_min_hz: Option<f64>,
    /// upper edge of the sampled band
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "Hz", "x-default" = "4 / tp"))]
    pub frequency_max_hz: Option<f64>,
    /// number of cosines, 1 to 100000
    #[serde(default = "default_count")]
    #[schemars(extend("x-default" = "400"))]
    pub frequency_count: usize,
    /// seed of the random phases (ChaCha8)
    #[serde(default)]
    #[schemars(extend("x-default" = "0"))]
    pub seed: u64,
    #[serde(skip)]
    #[schemars(skip)]
    path: OnceLock<Option<CosineSum>>,
}

fn default_gamma() -> f64 {
    3.3
}
fn default_count() -> usize {
    400
}

impl ShipMotion {
    fn band(&self) -> (f64, f64) {
        (
            TAU * self.frequency_min_hz.unwrap_or(0.5 / self.tp),
            TAU * self.frequency_max_hz.unwrap_or(4.0 / self.tp),
        )
    }

    fn line(&self, w: f64) -> SpectralLine {
        let (lo, hi) = self.band();
        let mut l = SpectralLine::default();
        if w >= lo && w <= hi {
            l.psd = jonswap(w, self.hs, self.tp, self.gamma);
            for r in &self.raos {
                l.transfer[r.motion.index()] = r.at(w / TAU);
            }
        }
        l
    }

    fn path(&self) -> Option<&CosineSum> {
        self.path
            .get_or_init(|| {
                let (lo, hi) = self.band();
                CosineSum::new(
                    "ship_motion",
                    lo,
                    hi,
                    self.frequency_count,
                    self.seed,
                    |w| self.line(w),
                )
                .ok()
            })
            .as_ref()
    }
}

whirl_core::register_plugin!(Excitation, "ship_motion", ShipMotion);

#[typetag::serde(name = "ship_motion")]
impl Excitation for ShipMotion {
    fn validate(&self, field: &str) -> Result<()> {
        let f = |n: &str| format!("{field}.{n}");
        require_positive(&f("hs"), self.hs)?;
        require_positive(&f("tp"), self.tp)?;
        if !(1.0..=7.0).contains(&self.gamma) {
            return Err(Error::invalid(
                f("gamma"),
                format!("must be 1 to 7 (DNV-RP-C205), got {}", self.gamma),
            ));
        }
        if self.raos.is_empty() {
            return Err(Error::invalid(f("raos"), "give at least one RAO table"));
        }
        for (i, r) in self.raos.iter().enumerate() {
            let g = |n: &str| format!("{field}.raos[{i}].{n}");
            if let Some(j) = self.raos[..i].iter().position(|o| o.motion == r.motion) {
                return Err(Error::invalid(
                    g("motion"),
                    format!("{} already has raos[{j}]", r.motion.name()),
                ));
            }
            let n = r.frequency_hz.len();
            if n == 0
                || r.amplitude.len() != n
                || !(r.phase_deg.is_empty() || r.phase_deg.len() == n)
            {
                return Err(Error::invalid(
                    format!("{field}.raos[{i}]"),
                    format!(
                        "frequency_hz, amplitude (and phase_deg if given) need the same length, at least 1; got {}, {}, {}",
                        n,
                        r.amplitude.len(),
                        r.phase_deg.len()
                    ),
                ));
            }
            if r.frequency_hz.iter().any(|v| !(v.is_finite() && *v > 0.0))
                || r.frequency_hz.windows(2).any(|w| w[1] <= w[0])
            {
                return Err(Error::invalid(
                    g("frequency_hz"),
                    "must be finite, > 0 and increasing",
                ));
            }
            if r.amplitude.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(Error::invalid(g("amplitude"), "must be finite and >= 0"));
            }
            whirl_core::error::require_finite(&g("phase_deg"), &r.phase_deg)?;
        }
        let (lo, hi) = self.band();
        if let Some(v) = self.frequency_min_hz {
            require_positive(&f("frequency_min_hz"), v)?;
        }
        if !(hi.is_finite() && hi > lo) {
            return Err(Error::invalid(
                f("frequency_max_hz"),
                format!(
                    "must be finite and above the lower edge {} Hz, got {} Hz",
                    lo / TAU,
                    hi / TAU
                ),
            ));
        }
        if self.frequency_count == 0 || self.frequency_count > MAX_LINES {
            return Err(Error::invalid(
                f("frequency_count"),
                format!("must be 1 to {MAX_LINES}, got {}", self.frequency_count),
            ));
        }
        if self.path().is_none() {
            return Err(Error::invalid(
                field,
                "the spectrum is not finite over the band",
            ));
        }
        Ok(())
    }

    fn base_motion(&self, t: f64, _speed: f64, out: &mut BaseMotion) {
        if let Some(p) = self.path() {
            p.add_to(t, out);
        }
    }

    fn rotates_base(&self, _speed: f64) -> bool {
        self.raos
            .iter()
            .any(|r| r.motion.index() >= 3 && r.amplitude.iter().any(|a| *a != 0.0))
    }

    fn spectral_density(&self, omega: f64) -> Option<SpectralLine> {
        Some(self.line(omega))
    }

    fn spectral_band(&self) -> Option<(f64, f64, String, &'static str)> {
        let (lo, hi) = self.band();
        Some((lo, hi, "wave elevation".into(), "m"))
    }

    fn seed(&self) -> Option<u64> {
        Some(self.seed)
    }

    fn with_seed(&self, seed: u64) -> Option<Box<dyn Excitation>> {
        Some(Box::new(ShipMotion {
            seed,
            path: OnceLock::new(),
            ..self.clone()
        }))
    }

    fn with_frequency(&self, _omega: f64) -> Option<Box<dyn Excitation>> {
        None
    }

    fn describe(&self) -> String {
        format!(
            "ship_motion JONSWAP Hs {} m, Tp {} s, gamma {} ({}; seed {})",
            self.hs,
            self.tp,
            self.gamma,
            self.raos
                .iter()
                .map(|r| r.motion.name())
                .collect::<Vec<_>>()
                .join(", "),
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

    fn ship() -> ShipMotion {
        toml::from_str(
            r#"
hs = 3.0
tp = 9.0
frequency_count = 2000
frequency_min_hz = 0.03
frequency_max_hz = 1.0
raos = [
  { motion = "translation_z", frequency_hz = [0.03, 0.2, 1.0], amplitude = [1.0, 0.5, 0.0] },
  { motion = "rotation_x", frequency_hz = [0.03, 1.0], amplitude = [0.05, 0.05], phase_deg = [90.0, 90.0] },
]
"#,
        )
        .unwrap()
    }

    /// With a unit, in-phase RAO the heave variance is the wave variance H_s^2 / 16 (1%, the
    /// band [0.03, 1] Hz); a constant RAO of 0.05 rad/m scales the roll variance by 0.05^2;
    /// the RAO interpolates linearly and is zero outside its table.
    #[test]
    fn variances_follow_the_raos() {
        let mut s = ship();
        s.raos[0] = Rao {
            motion: BaseDof::TranslationZ,
            frequency_hz: vec![0.03, 1.0],
            amplitude: vec![1.0, 1.0],
            phase_deg: vec![],
        };
        s.validate("excitations[0]").unwrap();
        let p = s.path().unwrap();
        let heave = p.variance(BaseDof::TranslationZ)[0];
        assert!((heave / (9.0 / 16.0) - 1.0).abs() < 0.01, "{heave}");
        let roll = p.variance(BaseDof::RotationX)[0];
        assert!((roll / heave / 0.0025 - 1.0).abs() < 1e-12, "{roll}");
        let r = &ship().raos[0];
        let (re, im) = r.at(0.6);
        assert!((re - 0.25).abs() < 1e-12 && im.abs() < 1e-15);
        assert_eq!(r.at(1.5), (0.0, 0.0));
        let (re, im) = ship().raos[1].at(0.1);
        assert!(re.abs() < 1e-15 && (im - 0.05).abs() < 1e-15);
        assert!(s.rotates_base(0.0));
    }

    #[test]
    fn bad_tables_are_named() {
        let mut s = ship();
        s.raos[1].amplitude.pop();
        let e = s.validate("excitations[0]").unwrap_err().to_string();
        assert!(e.starts_with("excitations[0].raos[1]:"), "{e}");
        let mut s = ship();
        s.raos[1].motion = BaseDof::TranslationZ;
        let e = s.validate("excitations[0]").unwrap_err().to_string();
        assert!(e.starts_with("excitations[0].raos[1].motion"), "{e}");
        let mut s = ship();
        s.gamma = 9.0;
        let e = s.validate("excitations[2]").unwrap_err().to_string();
        assert!(e.starts_with("excitations[2].gamma"), "{e}");
    }
}
