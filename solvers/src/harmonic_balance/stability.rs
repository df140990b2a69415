//! Stability of a periodic solution by Hill's method.
//!
//! A perturbation `e^{s t} u(t)` (u periodic, in the same Fourier basis) of the periodic
//! solution satisfies the quadratic eigenvalue problem `(s^2 D2 + s D1 + J) u = 0`, J the HB
//! Jacobian and D1, D2 from [`HbSystem::hill_matrices`]. It is solved through its companion
//! linearization `[[0, I], [-D2^-1 J, -D2^-1 D1]]` (size 2 n (2H + 1)), whose eigenvalues
//! come from the small dense eigen kernel of the Campbell diagram
//! ([`whirl_core::analysis::small_eigen`], faer's solver if its QR iteration stalls). Each true Floquet
//! exponent appears 2H + 1 times, shifted by `i k w`; the 2n with the smallest `|Im s|` are
//! kept, as in the literature (e.g. Peletan et al. 2013, Lazarus & Thomas 2010), one per
//! Floquet multiplier ([`select`]): at a period doubling the critical exponents sit exactly on
//! `|Im s| = w/2`, each with its conjugate there, which is the same multiplier (`e^{sT}` real
//! and negative) and not a second exponent, so a conjugate is skipped there. Sorting by `|Im s|`
//! alone lets round-off decide which pairs fill the 2n places (on a damped Mathieu oscillator
//! at principal parametric resonance it kept the stable pair twice at some H and reported the
//! unstable solution stable; the central-harmonic weight of the eigenvectors does not help
//! either: a pair and its conjugate weigh the same). The Floquet multipliers are `exp(s T)`,
//! `T = 2 pi / w`; the solution is stable when every kept exponent has `Re s < tol w` (default
//! tol 1e-7: round-off on an undamped system).
//!
//! The eigenproblem is solved block by block over the uncoupled groups of unknowns (see
//! [`hill`]): the same eigenvalues, at every point, for far less than one dense
//! `2 n (2H + 1)` eigenproblem when the system decouples.

use super::aft::HbSystem;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use whirl_core::analysis::small_eigen::eigenvalues_in_place;
use whirl_core::{Error, Result};

/// Stability of one periodic solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    pub stable: bool,
    /// The largest real part of a kept exponent, `max Re s` (1/s): finite, the growth rate of
    /// the least stable perturbation.
    pub leading_exponent: f64,
    /// The largest |Floquet multiplier| `exp(max Re s * T)`; `None` when it overflows a
    /// double (`max Re s * T > 709`: a perturbation grows by more than 1e308 in a period),
    /// and then [`Stability::leading_exponent`] tells the growth.
    pub leading_multiplier: Option<f64>,
    /// The 2n kept Floquet exponents `(Re s, Im s)` (1/s, rad/s), by decreasing real part.
    pub exponents: Vec<(f64, f64)>,
}

impl Stability {
    /// `|Im s|` of the leading exponent (rad/s): what kind of Floquet multiplier leaves the
    /// unit circle first (0: real, > 1; `w/2`: real, < -1; else a complex pair).
    pub fn leading_exponent_imag(&self) -> f64 {
        self.exponents.first().map_or(0.0, |e| e.1.abs())
    }
}

/// The connected components of the coupling graph of the `nd` unknowns: i and j are coupled
/// when any of `mats` has a nonzero (i, j) or (j, i) entry. Each component's unknowns are in
/// increasing order; the components are ordered by their first unknown.
pub fn components(nd: usize, mats: &[MatRef<'_, f64>]) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..nd).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut col = vec![0.0; nd];
    for m in mats {
        for c in 0..nd {
            match m.col(c).try_as_col_major() {
                Some(v) => col.copy_from_slice(v.as_slice()),
                None => col.iter_mut().enumerate().for_each(|(r, v)| *v = m[(r, c)]),
            }
            for (r, &v) in col.iter().enumerate() {
                if r != c && v != 0.0 {
                    let (a, b) = (root(&mut parent, r), root(&mut parent, c));
                    if a != b {
                        parent[a.max(b)] = a.min(b);
                    }
                }
            }
        }
    }
    let mut index = vec![usize::MAX; nd];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for i in 0..nd {
        let r = root(&mut parent, i);
        if index[r] == usize::MAX {
            index[r] = out.len();
            out.push(Vec::new());
        }
        out[index[r]].push(i);
    }
    out
}

/// Hill's method at the solution `x` of `sys`; `tolerance` on `Re s / w`.
///
/// The quadratic problem is split into the connected components of the coupling of the
/// unknowns in J, D1 and D2 ([`components`]) and each is linearized and solved on its own:
/// after a permutation the three matrices are block diagonal, so the spectrum is exactly the
/// union of the blocks' spectra, at a fraction of the cost of the `2 n (2H + 1)` eigenproblem.
/// Blocks appear where DOFs do not interact (the axial DOF of a rotor whose bearings act per
/// axis) and where the solution does not reach a DOF (its Jacobian is then constant over the
/// period, which decouples the harmonics: one block per harmonic).
///
/// A group of DOFs that no term couples across harmonics (their matrices are constant over the
/// period: DOFs the solution does not reach) falls apart into one block per harmonic k, and
/// the block of harmonic k is the time-invariant problem of the constant block with every
/// exponent shifted by `+- i k w`. Those blocks are not solved: their exponents are the
/// constant block's, shifted ([`hill_reference`] solves every block, for checks).
pub fn hill(sys: &mut HbSystem, x: &[f64], tolerance: f64) -> Result<Stability> {
    hill_blocks(sys, x, tolerance, true)
}

/// As [`hill`], with every block solved (no shifted copies): the reference the shortcut is
/// tested against.
pub fn hill_reference(sys: &mut HbSystem, x: &[f64], tolerance: f64) -> Result<Stability> {
    hill_blocks(sys, x, tolerance, false)
}

/// The harmonic of unknown `u` (`n` DOFs per block): 0 for the constant, k for a_k and b_k.
fn harmonic_of(u: usize, n: usize) -> usize {
    (u / n).div_ceil(2)
}

/// What [`hill`] does with a component of the unknowns.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    /// Its eigenproblem is solved.
    Solve,
    /// Solved, and it is the constant block of a time-invariant DOF group: its exponents are
    /// also pushed shifted by `+- i k w` for k = 1..=H.
    SolveAndShift,
    /// The harmonic-k block of such a group: not solved (its exponents are the shifted ones).
    Skip,
}

/// The role of each component: a DOF group whose constant block is a component and whose every
/// harmonic 1..=H is a component of its own (cos and sin of exactly the group's DOFs) is
/// time-invariant, and only its constant block is solved.
fn roles(comps: &[Vec<usize>], n: usize, h: usize) -> Vec<Role> {
    let mut out = vec![Role::Solve; comps.len()];
    let single = |c: &Vec<usize>| {
        let k = harmonic_of(c[0], n);
        c.iter().all(|&u| harmonic_of(u, n) == k).then_some(k)
    };
    let dofs = |c: &Vec<usize>| {
        let mut d: Vec<usize> = c.iter().map(|&u| u % n).collect();
        d.sort_unstable();
        d.dedup();
        d
    };
    for (i0, c0) in comps.iter().enumerate() {
        if single(c0) != Some(0) {
            continue;
        }
        let g = dofs(c0);
        // The harmonic-k blocks of the same DOFs, each with cos and sin of every DOF.
        let blocks: Vec<Option<usize>> = (1..=h)
            .map(|k| {
                comps
                    .iter()
                    .position(|c| single(c) == Some(k) && c.len() == 2 * g.len() && dofs(c) == g)
            })
            .collect();
        if blocks.iter().all(Option::is_some) {
            out[i0] = Role::SolveAndShift;
            for i in blocks.into_iter().flatten() {
                out[i] = Role::Skip;
            }
        }
    }
    out
}

fn hill_blocks(sys: &mut HbSystem, x: &[f64], tolerance: f64, shortcut: bool) -> Result<Stability> {
    let nd = sys.size();
    let n = sys.ndof();
    let h = sys.basis.harmonics;
    let w = sys.omega();
    let mut j = Mat::<f64>::zeros(nd, nd);
    let mut r = vec![0.0; nd];
    sys.residual_jacobian(x, &mut r, j.as_mut());
    let (mut d1, mut d2) = (Mat::<f64>::zeros(nd, nd), Mat::<f64>::zeros(nd, nd));
    sys.hill_matrices(x, d1.as_mut(), d2.as_mut());
    let mut s: Vec<(f64, f64)> = Vec::with_capacity(2 * nd);
    // Workspace of the eigen kernel, grown to the largest block.
    let (mut cbuf, mut wr, mut wi) = (Vec::new(), Vec::new(), Vec::new());
    let comps = components(nd, &[j.as_ref(), d1.as_ref(), d2.as_ref()]);
    let roles = if shortcut {
        roles(&comps, n, h)
    } else {
        vec![Role::Solve; comps.len()]
    };
    for (idx, role) in comps.into_iter().zip(roles) {
        if role == Role::Skip {
            continue;
        }
        let first = s.len();
        let m = idx.len();
        let sub = |a: &Mat<f64>| Mat::from_fn(m, m, |r, c| a[(idx[r], idx[c])]);
        let (jb, d1b, d2b) = (sub(&j), sub(&d1), sub(&d2));
        let lu = d2b.partial_piv_lu();
        let a = lu.solve(&jb);
        let b = lu.solve(&d1b);
        if !a.norm_max().is_finite() || !b.norm_max().is_finite() {
            return Err(Error::numerical(
                "hill stability",
                "the mass matrix is singular",
            ));
        }
        let companion = |i: usize, k: usize| match (i < m, k < m) {
            (true, true) => 0.0,
            (true, false) => (k - m == i) as u8 as f64,
            (false, true) => -a[(i - m, k)],
            (false, false) => -b[(i - m, k - m)],
        };
        let mm = 2 * m;
        cbuf.clear();
        cbuf.extend((0..mm * mm).map(|e| companion(e / mm, e % mm)));
        wr.resize(mm, 0.0);
        wi.resize(mm, 0.0);
        if eigenvalues_in_place(&mut cbuf, mm, &mut wr, &mut wi).is_ok() {
            s.extend(wr.iter().zip(&wi).map(|(&re, &im)| (re, im)));
        } else {
            // The QR iteration stalled (rare): faer's solver on the same matrix.
            let c = Mat::from_fn(mm, mm, companion);
            let ev = c.eigenvalues().map_err(|e| {
                Error::numerical(
                    "hill stability",
                    format!("the eigenvalue solver did not converge: {e:?}"),
                )
            })?;
            s.extend(ev.iter().map(|z| (z.re, z.im)));
        }
        if role == Role::SolveAndShift {
            // The harmonic-k blocks of this time-invariant group: the same exponents shifted
            // by +- i k w.
            let base: Vec<(f64, f64)> = s[first..].to_vec();
            for k in 1..=h {
                let kw = k as f64 * w;
                for &(re, im) in &base {
                    s.push((re, im + kw));
                    s.push((re, im - kw));
                }
            }
        }
    }
    select(&mut s, 2 * n, w);
    s.sort_by(|p, q| q.0.total_cmp(&p.0));
    let Some(&(max_re, _)) = s.first() else {
        return Err(Error::numerical("hill stability", "no Floquet exponents"));
    };
    if !max_re.is_finite() {
        return Err(Error::numerical(
            "hill stability",
            format!("a Floquet exponent is not finite ({max_re})"),
        ));
    }
    let period = 2.0 * std::f64::consts::PI / w;
    let mult = (max_re * period).exp();
    Ok(Stability {
        stable: max_re < tolerance * w,
        leading_exponent: max_re,
        leading_multiplier: mult.is_finite().then_some(mult),
        exponents: s,
    })
}

/// Relative width (of w) of the band around `|Im s| = w/2` in which [`select`] pairs
/// conjugates: the critical exponents of a period doubling come out of the eigen solver there
/// to ~1e-12 w (measured on the Mathieu oscillator, H = 3..10).
const HALF_BAND: f64 = 1e-6;

/// Keeps `count` of the Hill eigenvalues `s` (all copies `s + i k w` of each exponent): by
/// increasing `|Im s|`, one per Floquet multiplier. On the band `|Im s| = w/2` (width
/// `HALF_BAND`) an exponent and its conjugate are the same multiplier `-e^{Re s T}` (they
/// differ by `i w`), so a conjugate (real part equal to round-off) of a kept band exponent is
/// skipped, once per kept exponent
/// (a double multiplier keeps its two). Off the band the smallest `|Im s|` are the distinct
/// exponents of the central strip, as in the literature.
pub fn select(s: &mut Vec<(f64, f64)>, count: usize, w: f64) {
    s.sort_by(|p, q| p.1.abs().total_cmp(&q.1.abs()));
    let on_band = |im: f64| (im.abs() - 0.5 * w).abs() <= HALF_BAND * w;
    let tol = HALF_BAND * w;
    // Kept band exponents whose conjugate has not been skipped yet.
    let mut open: Vec<(f64, f64)> = Vec::new();
    let mut kept = 0;
    for i in 0..s.len() {
        if kept == count {
            break;
        }
        let e = s[i];
        if on_band(e.1) {
            // A conjugate: the real parts agree to round-off (the eigen solver returns
            // complex pairs as exact conjugates).
            let conjugate = |o: &(f64, f64)| {
                (o.0 - e.0).abs() <= 1e-10 * (w + e.0.abs()) && (o.1 + e.1).abs() <= 2.0 * tol
            };
            if let Some(k) = open.iter().position(conjugate) {
                open.swap_remove(k);
                continue;
            }
            open.push(e);
        }
        s[kept] = e;
        kept += 1;
    }
    s.truncate(kept);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_of_a_block_pattern() {
        // Unknowns {0, 2} coupled through a, {1, 3} through b (transposed entry), 4 alone.
        let mut a = Mat::<f64>::zeros(5, 5);
        let mut b = Mat::<f64>::zeros(5, 5);
        a[(0, 2)] = 1.0;
        b[(3, 1)] = -2.0;
        for i in 0..5 {
            a[(i, i)] = 1.0;
        }
        let c = components(5, &[a.as_ref(), b.as_ref()]);
        assert_eq!(c, vec![vec![0, 2], vec![1, 3], vec![4]]);
    }
}
