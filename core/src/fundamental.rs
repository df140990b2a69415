//! The fundamental frequency of a periodic model: the common divisor of its excitation
//! frequencies (the spin for the unbalance, each harmonic excitation, base motion or force).
//! Harmonic balance takes its fundamental from here, and the time response its Poincare
//! section (`crate::solver::time_response`).
//!
//! Two frequencies are commensurate when their ratio is a rational `p/q` with `q <=
//! max_denominator` to within a relative tolerance [`RATIO_TOLERANCE`]; the fundamental is then
//! their greatest common divisor (spin 870 rpm and base 290 rpm give 290 rpm; spin 1000 rpm and
//! base 500 rpm give 500 rpm). Anything else is quasi-periodic and rejected, naming the pair.

use crate::{excitation_field, units, Error, HarmonicLoad, Model, Result};

/// Relative tolerance on a frequency ratio being the rational `p/q`.
pub const RATIO_TOLERANCE: f64 = 1e-8;

/// One periodic source: its name (`unbalance`, `excitations[0]`) and frequency (rad/s).
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    pub name: String,
    pub omega: f64,
}

/// The fundamental `w` (rad/s) and each source as an integer multiple of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Fundamental {
    pub omega: f64,
    pub sources: Vec<Source>,
    /// `sources[i].omega = multiples[i] * omega`.
    pub multiples: Vec<u32>,
}

impl Fundamental {
    /// The highest multiple (0 when there is no periodic source).
    pub fn max_multiple(&self) -> u32 {
        self.multiples.iter().copied().max().unwrap_or(0)
    }
}

/// The periodic sources of `model`: every harmonic load at a non-zero frequency (divided by its
/// harmonic order: a 2x centripetal load belongs to its excitation) and every excitation with a
/// non-zero amplitude, which also drives time-varying matrices. A non-harmonic excitation is an
/// error: it is not periodic.
pub fn sources(model: &dyn Model) -> Result<Vec<Source>> {
    sources_with(model, &model.harmonic_loads()?)
}

/// As [`sources`], with the model's harmonic loads already at hand.
pub fn sources_with(model: &dyn Model, loads: &[HarmonicLoad]) -> Result<Vec<Source>> {
    let mut out = Vec::new();
    sources_into(model, loads, &mut out)?;
    Ok(out)
}

/// As [`sources_with`], into `out` (overwritten; unspecified after an error), reusing its
/// entries' names: a continuation's parameter moves find the sources again without allocating.
pub fn sources_into(
    model: &dyn Model,
    loads: &[HarmonicLoad],
    out: &mut Vec<Source>,
) -> Result<()> {
    let mut len = 0;
    let mut push = |name: &str, omega: f64| {
        if omega > 0.0 && !out[..len].iter().any(|s| s.name == name) {
            match out.get_mut(len) {
                Some(s) => {
                    s.name.clear();
                    s.name.push_str(name);
                    s.omega = omega;
                }
                None => out.push(Source {
                    name: name.to_owned(),
                    omega,
                }),
            }
            len += 1;
        }
    };
    for (i, e) in model.excitations().iter().enumerate() {
        // Either kind: a base motion's harmonic description, or a force's.
        let harmonic = match e.force() {
            // A constant force has no frequency: a 0-harmonic load.
            Some(f) if f.constant().is_some() => Some((0.0, 0.0)),
            Some(f) => f.harmonic(model.speed()).map(|h| (h.amplitude, h.omega)),
            None => e.harmonic(model.speed()).map(|h| (h.amplitude, h.omega)),
        };
        match harmonic {
            Some((a, w)) if a != 0.0 => push(&excitation_field(i), w.abs()),
            Some(_) => {}
            None => {
                return Err(Error::not_applicable(
                    "harmonic_balance",
                    format!(
                        "excitations[{i}] ({}) is not harmonic, so the response is not periodic",
                        e.describe()
                    ),
                ))
            }
        }
    }
    for l in loads {
        if l.omega > 0.0 && l.harmonic > 0 && l.fc.iter().chain(&l.fs).any(|v| *v != 0.0) {
            push(&l.source, l.omega / l.harmonic as f64);
        }
    }
    out.truncate(len);
    Ok(())
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// `r ~ p/q` with the smallest `q <= max_q`, within [`RATIO_TOLERANCE`].
fn rational(r: f64, max_q: u32) -> Option<(u64, u64)> {
    (1..=max_q as u64).find_map(|q| {
        let p = (r * q as f64).round();
        (p >= 1.0 && (r - p / q as f64).abs() <= RATIO_TOLERANCE * r).then_some((p as u64, q))
    })
}

fn describe(s: &Source) -> String {
    format!(
        "{} at {:.6} Hz ({:.4} rpm)",
        s.name,
        units::rad_s_to_hz(s.omega),
        units::rad_s_to_rpm(s.omega)
    )
}

/// The fundamental of `sources`: `given` (rad/s) if set, checking every source is a multiple of
/// it; otherwise their common divisor. Errors name the offending sources.
pub fn fundamental(
    sources: &[Source],
    given: Option<f64>,
    max_denominator: u32,
) -> Result<Fundamental> {
    if let Some(w) = given {
        let multiples = sources
            .iter()
            .map(|s| {
                let m = (s.omega / w).round();
                if m >= 1.0 && (s.omega / w - m).abs() <= RATIO_TOLERANCE * (s.omega / w) {
                    Ok(m as u32)
                } else {
                    Err(Error::invalid(
                        "fundamental_hz",
                        format!(
                            "{} is not an integer multiple of the fundamental {:.6} Hz (ratio {:.9})",
                            describe(s),
                            units::rad_s_to_hz(w),
                            s.omega / w
                        ),
                    ))
                }
            })
            .collect::<Result<Vec<_>>>()?;
        return Ok(Fundamental {
            omega: w,
            sources: sources.to_vec(),
            multiples,
        });
    }
    let Some(first) = sources.first() else {
        return Err(Error::not_applicable(
            "harmonic_balance",
            "the model has no periodic excitation (no unbalance, no harmonic base motion): \
             give fundamental_hz",
        ));
    };
    // s_i / s_0 = p_i / q_i; with L = lcm(q_i), s_i = (p_i L / q_i) (s_0 / L).
    let mut ratios = Vec::with_capacity(sources.len());
    for s in sources {
        let r = s.omega / first.omega;
        let (p, q) = rational(r, max_denominator).ok_or_else(|| {
            Error::not_applicable(
                "harmonic_balance",
                format!(
                    "incommensurate excitation frequencies: {} and {} (ratio {:.9} is not p/q with \
                     q <= {max_denominator}), so the response is quasi-periodic; harmonic balance \
                     needs a periodic response (use a time response, or raise max_denominator)",
                    describe(first),
                    describe(s),
                    r
                ),
            )
        })?;
        ratios.push((p, q));
    }
    let lcm = ratios.iter().fold(1u64, |l, &(_, q)| l / gcd(l, q) * q);
    let mut multiples: Vec<u64> = ratios.iter().map(|&(p, q)| p * lcm / q).collect();
    let g = multiples.iter().fold(0u64, |g, &m| gcd(g, m)).max(1);
    multiples.iter_mut().for_each(|m| *m /= g);
    Ok(Fundamental {
        omega: first.omega * g as f64 / lcm as f64,
        sources: sources.to_vec(),
        multiples: multiples.into_iter().map(|m| m as u32).collect(),
    })
}

/// The fundamental of `sources` when each must stay the multiple `reference` says (along a
/// continuation): `w = sources[0] / multiples[0]`, and every other source is checked.
pub fn locked_fundamental(sources: &[Source], reference: &Fundamental) -> Result<Fundamental> {
    Ok(Fundamental {
        omega: locked_omega(sources, reference)?,
        sources: sources.to_vec(),
        multiples: reference.multiples.clone(),
    })
}

/// The fundamental of [`locked_fundamental`] alone (nothing allocated unless it fails).
pub fn locked_omega(sources: &[Source], reference: &Fundamental) -> Result<f64> {
    let same = sources.len() == reference.sources.len()
        && sources
            .iter()
            .zip(&reference.sources)
            .all(|(a, b)| a.name == b.name);
    if !same {
        let names: Vec<&str> = reference.sources.iter().map(|s| s.name.as_str()).collect();
        let now: Vec<&str> = sources.iter().map(|s| s.name.as_str()).collect();
        return Err(Error::not_applicable(
            "harmonic_balance",
            format!(
                "the periodic sources changed along the continuation: [{}] became [{}]",
                names.join(", "),
                now.join(", ")
            ),
        ));
    }
    let w = sources[0].omega / reference.multiples[0] as f64;
    for (s, &m) in sources.iter().zip(&reference.multiples) {
        let r = s.omega / w;
        if (r - m as f64).abs() > RATIO_TOLERANCE * r {
            return Err(Error::not_applicable(
                "harmonic_balance",
                format!(
                    "along the continuation {} is no longer {m} x the fundamental {:.6} Hz (ratio \
                     {r:.9}): its frequency must follow the parameter (use frequency_ratio for a \
                     base excitation when the parameter is the speed)",
                    describe(s),
                    units::rad_s_to_hz(w)
                ),
            ));
        }
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str, rpm: f64) -> Source {
        Source {
            name: name.into(),
            omega: units::rpm_to_rad_s(rpm),
        }
    }

    #[test]
    fn common_divisor() {
        let f = fundamental(&[s("unbalance", 870.0), s("base", 290.0)], None, 16).unwrap();
        assert!((units::rad_s_to_rpm(f.omega) - 290.0).abs() < 1e-9);
        assert_eq!(f.multiples, vec![3, 1]);
        let f = fundamental(&[s("unbalance", 1000.0), s("base", 500.0)], None, 16).unwrap();
        assert_eq!(f.multiples, vec![2, 1]);
        let f = fundamental(&[s("a", 600.0), s("b", 400.0)], None, 16).unwrap();
        assert!((units::rad_s_to_rpm(f.omega) - 200.0).abs() < 1e-9);
        assert_eq!(f.multiples, vec![3, 2]);
    }

    #[test]
    fn incommensurate_is_named() {
        let e = fundamental(
            &[
                s("unbalance", 1000.0),
                s("excitations[0]", 1000.0 / 2f64.sqrt()),
            ],
            None,
            16,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("incommensurate") && e.contains("unbalance") && e.contains("excitations[0]"),
            "{e}"
        );
    }
}
