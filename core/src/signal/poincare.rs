//! Poincare sections sampled once per shaft revolution (`t = k 2 pi / Omega`, spec section 4)
//! and their classification.
//!
//! [`classify`] looks at the section's points (each a state vector, scaled per component by
//! the signal's range so that every component counts alike):
//!
//! 1. **periodic (k points)**: the points fall into `k <= max_period` clusters of diameter
//!    `point_tolerance` (relative), each visited at least twice;
//! 2. **quasi-periodic (m closed curves)**: for a count `m <= max_curves` such that every
//!    subsequence of every m-th point (points j, j+m, j+2m, ...) lies on a closed curve: in the
//!    plane of its two principal components, the points sorted by angle around their centroid
//!    cover the full turn (no angular gap above `max_angle_gap`) and their radius, as a function
//!    of the angle, is smooth: its total variation around the turn is at most `max_variation`
//!    times its range `r_max - r_min` (an ellipse scores 4; interleaved curves or a cloud
//!    score in proportion to the number of points), and the polygon through them in angular
//!    order is at most 1.5 times the circumference of their largest radius. Of the counts that
//!    pass, the best-scoring one (worst curve's score) is reported, or its smallest divisor
//!    scoring within 1.5 times it (one curve split into m subsequences scores alike);
//! 3. **unclassified** otherwise (too few points, a cloud, or a curve that is not star-shaped
//!    in its principal plane), with the reason.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The Poincare times `k 2 pi / speed` in `[from, to]` (none if `speed` is 0), generated one
/// at a time: a long span (`t_end = 1e12` s) costs nothing until sampled. Their number is
/// [`PoincareTimes::count_estimate`], for a budget check before the run.
pub fn poincare_times(speed: f64, from: f64, to: f64) -> PoincareTimes {
    let period = if speed == 0.0 || !speed.is_finite() {
        f64::INFINITY
    } else {
        2.0 * PI / speed.abs()
    };
    // k0 as f64 first: from / period may exceed u64 (it is then past any reachable k).
    let k0 = (from / period - 1e-9).ceil().max(0.0);
    PoincareTimes {
        period,
        k: if k0.is_finite() && k0 < u64::MAX as f64 {
            k0 as u64
        } else {
            u64::MAX
        },
        from,
        to,
    }
}

/// The iterator of [`poincare_times`].
#[derive(Clone, Debug, PartialEq)]
pub struct PoincareTimes {
    period: f64,
    k: u64,
    from: f64,
    to: f64,
}

impl PoincareTimes {
    /// How many times the iterator yields (to within one; infinite when it does not fit a
    /// float, 0 when the rotor does not spin).
    pub fn count_estimate(&self) -> f64 {
        if !self.period.is_finite() || self.to < self.from {
            return 0.0;
        }
        ((self.to - self.from) / self.period).floor() + 1.0
    }
}

impl Iterator for PoincareTimes {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        if !self.period.is_finite() {
            return None;
        }
        while self.k < u64::MAX {
            let t = self.k as f64 * self.period;
            if t > self.to * (1.0 + 1e-12) {
                return None;
            }
            self.k += 1;
            if t >= self.from {
                return Some(t.min(self.to));
            }
        }
        None
    }
}

/// How a Poincare section looks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// `points` distinct points, revisited: the motion repeats every `points` revolutions.
    Periodic { points: usize },
    /// The points lie on `curves` closed curves (visited in turn); `points` is how many
    /// distinct points were seen.
    QuasiPeriodic { curves: usize, points: usize },
    /// Neither; `reason` says what was seen.
    Unclassified { reason: String },
}

impl Verdict {
    /// One line for summaries.
    pub fn describe(&self) -> String {
        match self {
            Verdict::Periodic { points } => {
                format!("periodic, {points} point(s) per revolution cycle")
            }
            Verdict::QuasiPeriodic { curves, points } => {
                format!("quasi-periodic, {points} distinct points on {curves} closed curve(s)")
            }
            Verdict::Unclassified { reason } => format!("unclassified: {reason}"),
        }
    }
}

/// Thresholds of [`classify`] (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VerdictParams {
    /// Two points closer than this (max-norm, relative to each component's range) are one.
    pub point_tolerance: f64,
    /// Most points a periodic section may have (default 12).
    pub max_period: usize,
    /// Most closed curves looked for (default 8).
    pub max_curves: usize,
    /// Fewest distinct points per curve (default 12).
    pub min_curve_points: usize,
    /// Largest angular gap along a curve (rad, default pi/2).
    pub max_angle_gap: f64,
    /// Largest total variation of the radius around a curve, relative to its range
    /// `max(r_max - r_min, 0.05 r_max)` (default 8).
    pub max_variation: f64,
}

impl Default for VerdictParams {
    fn default() -> Self {
        VerdictParams {
            point_tolerance: 1e-3,
            max_period: 12,
            max_curves: 8,
            min_curve_points: 12,
            max_angle_gap: PI / 2.0,
            max_variation: 8.0,
        }
    }
}

/// Greedy clustering (max-norm): one representative per cluster and the visit counts.
fn clusters(points: &[Vec<f64>], tol: f64) -> (Vec<usize>, Vec<usize>) {
    let mut reps: Vec<usize> = Vec::new();
    let mut counts = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let hit = reps
            .iter()
            .position(|&r| points[r].iter().zip(p).all(|(a, b)| (a - b).abs() <= tol));
        match hit {
            Some(c) => counts[c] += 1,
            None => {
                reps.push(i);
                counts.push(1);
            }
        }
    }
    (reps, counts)
}

/// The two leading principal directions of `pts` (power iteration with deflation).
fn principal_plane(pts: &[&Vec<f64>], mean: &[f64]) -> [Vec<f64>; 2] {
    let d = mean.len();
    let mut cov = vec![0.0; d * d];
    for p in pts {
        for i in 0..d {
            for j in 0..d {
                cov[i * d + j] += (p[i] - mean[i]) * (p[j] - mean[j]);
            }
        }
    }
    let mut dirs: [Vec<f64>; 2] = [vec![0.0; d], vec![0.0; d]];
    for (k, dir) in dirs.iter_mut().enumerate() {
        let mut v: Vec<f64> = (0..d)
            .map(|i| 1.0 + 0.37 * i as f64 + k as f64 * (i % 3) as f64)
            .collect();
        for _ in 0..200 {
            let mut w = vec![0.0; d];
            for i in 0..d {
                for j in 0..d {
                    w[i] += cov[i * d + j] * v[j];
                }
            }
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm == 0.0 {
                break;
            }
            v = w.iter().map(|x| x / norm).collect();
        }
        // Deflate: remove this direction's variance.
        let mut lam = 0.0;
        for i in 0..d {
            for j in 0..d {
                lam += v[i] * cov[i * d + j] * v[j];
            }
        }
        for i in 0..d {
            for j in 0..d {
                cov[i * d + j] -= lam * v[i] * v[j];
            }
        }
        *dir = v;
    }
    dirs
}

/// Whether the points lie on one closed curve (see the module doc); `Err` says why not.
fn closed_curve(pts: &[&Vec<f64>], params: &VerdictParams) -> Result<f64, String> {
    let d = pts[0].len();
    let mean: Vec<f64> = (0..d)
        .map(|i| pts.iter().map(|p| p[i]).sum::<f64>() / pts.len() as f64)
        .collect();
    let [e1, e2] = principal_plane(pts, &mean);
    let mut polar: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| {
            let (mut u, mut v) = (0.0, 0.0);
            for i in 0..d {
                u += (p[i] - mean[i]) * e1[i];
                v += (p[i] - mean[i]) * e2[i];
            }
            (v.atan2(u), (u * u + v * v).sqrt())
        })
        .collect();
    polar.sort_by(|a, b| a.0.total_cmp(&b.0));
    let rmax = polar.iter().map(|p| p.1).fold(0.0, f64::max);
    let rmin = polar.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let n = polar.len();
    let mut gap: f64 = 0.0;
    let mut variation = 0.0;
    let mut length = 0.0;
    for i in 0..n {
        let (a, b) = (polar[i], polar[(i + 1) % n]);
        let da = if i + 1 == n {
            b.0 + 2.0 * PI - a.0
        } else {
            b.0 - a.0
        };
        gap = gap.max(da);
        variation += (b.1 - a.1).abs();
        let (xa, ya, xb, yb) = (
            a.1 * a.0.cos(),
            a.1 * a.0.sin(),
            b.1 * b.0.cos(),
            b.1 * b.0.sin(),
        );
        length += (xb - xa).hypot(yb - ya);
    }
    if gap > params.max_angle_gap {
        return Err(format!(
            "the points leave an angular gap of {:.0} deg",
            gap.to_degrees()
        ));
    }
    let score = variation / (rmax - rmin).max(0.05 * rmax);
    if score > params.max_variation {
        return Err(format!(
            "the radius around the centroid varies {score:.1} times its range (a cloud or several curves)"
        ));
    }
    if length > 1.5 * 2.0 * PI * rmax {
        return Err(format!(
            "the points in angular order make a polygon {:.1} times the circumference of their largest radius (a cloud)",
            length / (2.0 * PI * rmax)
        ));
    }
    Ok(score)
}

/// Classifies a Poincare section (see the module doc). `scale[i]` is the range of component
/// `i` (components with zero range are ignored).
pub fn classify(points: &[Vec<f64>], scale: &[f64], params: &VerdictParams) -> Verdict {
    if points.len() < 2 {
        return Verdict::Unclassified {
            reason: format!("{} Poincare point(s): too few", points.len()),
        };
    }
    let keep: Vec<usize> = (0..scale.len())
        .filter(|&i| scale[i] > 0.0 && scale[i].is_finite())
        .collect();
    let scaled: Vec<Vec<f64>> = points
        .iter()
        .map(|p| keep.iter().map(|&i| p[i] / scale[i]).collect())
        .collect();
    let (reps, counts) = clusters(&scaled, params.point_tolerance);
    let k = reps.len();
    if k <= params.max_period && counts.iter().all(|&c| c >= 2) {
        return Verdict::Periodic { points: k };
    }
    let mut last_reason = String::new();
    // Score every curve count; take the smallest count whose score is within 1.5 times the
    // best (splitting one curve into m subsequences scores about the same as the whole).
    let mut scores: Vec<(usize, f64)> = Vec::new();
    for m in 1..=params.max_curves {
        let mut worst = 0.0f64;
        let mut ok = true;
        for j in 0..m {
            let sub: Vec<Vec<f64>> = scaled.iter().skip(j).step_by(m).cloned().collect();
            let (r, _) = clusters(&sub, params.point_tolerance);
            if r.len() < params.min_curve_points {
                ok = false;
                last_reason = format!(
                    "{k} distinct points; with {m} curve(s) one has only {} distinct points",
                    r.len()
                );
                break;
            }
            let pts: Vec<&Vec<f64>> = r.iter().map(|&i| &sub[i]).collect();
            match closed_curve(&pts, params) {
                Ok(score) => worst = worst.max(score),
                Err(e) => {
                    ok = false;
                    last_reason = format!("{k} distinct points; as {m} curve(s): {e}");
                    break;
                }
            }
        }
        if ok {
            scores.push((m, worst));
        }
    }
    if let Some(&(m_best, best)) = scores.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
        // Splitting c curves into m = j c subsequences scores about as well as c itself: take
        // the smallest divisor of the best count that scores within 1.5 times the best.
        let m = scores
            .iter()
            .find(|s| m_best % s.0 == 0 && s.1 <= 1.5 * best)
            .map_or(m_best, |s| s.0);
        return Verdict::QuasiPeriodic {
            curves: m,
            points: k,
        };
    }
    Verdict::Unclassified {
        reason: last_reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(a: f64, b: f64) -> Vec<f64> {
        vec![a, b, 0.5 * a]
    }

    #[test]
    fn periodic_points_and_closed_curves() {
        let scale = [1.0, 1.0, 1.0];
        let p = VerdictParams::default();
        let two: Vec<Vec<f64>> = (0..20)
            .map(|k| {
                if k % 2 == 0 {
                    pt(0.1, 0.2)
                } else {
                    pt(-0.3, 0.0)
                }
            })
            .collect();
        assert_eq!(classify(&two, &scale, &p), Verdict::Periodic { points: 2 });
        // An irrational rotation on an ellipse.
        let rot = 0.5 * (5f64.sqrt() - 1.0) * 2.0 * PI;
        let curve: Vec<Vec<f64>> = (0..200)
            .map(|k| {
                let a = k as f64 * rot;
                pt(0.3 * a.cos() + 0.05, 0.1 * a.sin())
            })
            .collect();
        assert_eq!(
            classify(&curve, &scale, &p),
            Verdict::QuasiPeriodic {
                curves: 1,
                points: 200
            }
        );
        // Three curves visited in turn.
        let three: Vec<Vec<f64>> = (0..300)
            .map(|k| {
                let a = (k / 3) as f64 * rot;
                let c = (k % 3) as f64;
                pt(c + 0.1 * a.cos(), c * 0.5 + 0.1 * a.sin())
            })
            .collect();
        assert_eq!(
            classify(&three, &scale, &p),
            Verdict::QuasiPeriodic {
                curves: 3,
                points: 300
            }
        );
        // A cloud.
        let mut s = 7u64;
        let cloud: Vec<Vec<f64>> = (0..300)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
                let a = (s >> 11) as f64 / (1u64 << 53) as f64;
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
                let b = (s >> 11) as f64 / (1u64 << 53) as f64;
                pt(a, b)
            })
            .collect();
        assert!(matches!(
            classify(&cloud, &scale, &p),
            Verdict::Unclassified { .. }
        ));
    }

    #[test]
    fn revolution_times() {
        let t = poincare_times(2.0 * PI, 0.5, 3.0);
        assert_eq!(t.count_estimate(), 3.0);
        assert_eq!(t.collect::<Vec<_>>(), vec![1.0, 2.0, 3.0]);
        assert_eq!(poincare_times(0.0, 0.0, 1.0).count(), 0);
        assert_eq!(poincare_times(0.0, 0.0, 1.0).count_estimate(), 0.0);
    }

    #[test]
    fn revolution_times_are_lazy() {
        // 1.6e13 revolutions at 1000 rpm over 1e12 s: built up front they took 128 TB; the
        // iterator holds four numbers and counts them without building them.
        let speed = 1000.0 * PI / 30.0;
        let mut t = poincare_times(speed, 0.0, 1e12);
        assert!((t.count_estimate() - 1e12 / 0.06).abs() < 2.0);
        assert_eq!(t.next(), Some(0.0));
        assert!((t.next().unwrap() - 0.06).abs() < 1e-15);
        // A start beyond any u64 revolution index yields nothing (and does not spin).
        assert_eq!(poincare_times(speed, 1e300, 2e300).next(), None);
    }
}
