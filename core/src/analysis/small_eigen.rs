//! Eigenvalues of a small dense real matrix, in place, without allocation: the kernel of the
//! Campbell diagram (a 2n x 2n state matrix per speed, 10 x 10 for the rigid rotor, where a
//! general-purpose library's per-call set-up costs more than the arithmetic).
//!
//! The three classical steps of EISPACK (Wilkinson & Reinsch, *Handbook for Automatic
//! Computation II: Linear Algebra*, Springer 1971; as written in Press et al., *Numerical
//! Recipes*, 2nd ed., sections 11.5-11.6):
//!
//! 1. [`balance_in_place`]: diagonal similarity by powers of 2 so that rows and columns have
//!    comparable norms (Parlett & Reinsch 1969; `balanc`): the state matrix mixes `1` and
//!    `K/M ~ 1e4`;
//! 2. [`hessenberg_in_place`]: reduction to upper Hessenberg form by stabilized elementary
//!    similarity transformations (`elmhes`);
//! 3. [`hessenberg_eigenvalues_in_place`]: the Francis double-shift QR iteration with
//!    exceptional shifts after 10 and 20 iterations (`hqr`).
//!
//! Matrices are row-major `n x n` slices.

/// Balances `a` (row-major, `n x n`) in place by a diagonal similarity with powers of 2.
pub fn balance_in_place(a: &mut [f64], n: usize) {
    balance(a, n, None);
}

/// [`balance_in_place`], recording the similarity: `a` becomes `D^-1 a D` with
/// `D = diag(scale)` (`scale`, length n, overwritten), so an eigenvector `v` of the balanced
/// matrix is `D v` for the original.
pub fn balance_in_place_scaled(a: &mut [f64], n: usize, scale: &mut [f64]) {
    scale[..n].fill(1.0);
    balance(a, n, Some(scale));
}

fn balance(a: &mut [f64], n: usize, mut scale: Option<&mut [f64]>) {
    const RADIX: f64 = 2.0;
    let sqrdx = RADIX * RADIX;
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let mut g = r / RADIX;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= RADIX;
                    c *= sqrdx;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= sqrdx;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[i * n + j] *= g;
                    }
                    for j in 0..n {
                        a[j * n + i] *= f;
                    }
                    if let Some(d) = scale.as_deref_mut() {
                        d[i] *= f;
                    }
                }
            }
        }
    }
}

/// Reduces `a` (row-major, `n x n`) to upper Hessenberg form in place by elementary
/// similarity transformations with partial pivoting; the entries below the subdiagonal are
/// set to zero.
pub fn hessenberg_in_place(a: &mut [f64], n: usize) {
    for m in 1..n.saturating_sub(1) {
        let mut x = 0.0f64;
        let mut i = m;
        for j in m..n {
            if a[j * n + m - 1].abs() > x.abs() {
                x = a[j * n + m - 1];
                i = j;
            }
        }
        if i != m {
            for j in m - 1..n {
                a.swap(i * n + j, m * n + j);
            }
            for j in 0..n {
                a.swap(j * n + i, j * n + m);
            }
        }
        if x != 0.0 {
            for i in m + 1..n {
                let mut y = a[i * n + m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i * n + m - 1] = 0.0;
                    for j in m..n {
                        a[i * n + j] -= y * a[m * n + j];
                    }
                    for j in 0..n {
                        a[j * n + m] += y * a[j * n + i];
                    }
                }
            }
        }
    }
}

/// The eigenvalues `wr + i wi` of the upper Hessenberg matrix `a` (row-major, `n x n`,
/// destroyed) by the Francis double-shift QR iteration. Complex pairs come out adjacent,
/// positive imaginary part first. `Err(k)` if eigenvalue `k` did not converge.
pub fn hessenberg_eigenvalues_in_place(
    a: &mut [f64],
    n: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> Result<(), usize> {
    const MAX_ITERATIONS: usize = 60;
    let eps = f64::EPSILON;
    let at = |i: usize, j: usize| i * n + j;
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += a[at(i, j)].abs();
        }
    }
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let nu = nn as usize;
            // Look for a single small subdiagonal element.
            let mut l = nu;
            while l > 0 {
                let mut s = a[at(l - 1, l - 1)].abs() + a[at(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[at(l, l - 1)].abs() <= eps * s {
                    a[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[at(nu, nu)];
            if l == nu {
                // One root found.
                wr[nu] = x + t;
                wi[nu] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[at(nu - 1, nu - 1)];
            let mut w = a[at(nu, nu - 1)] * a[at(nu - 1, nu)];
            if l == nu - 1 {
                // Two roots found.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    wr[nu - 1] = x + z;
                    wr[nu] = if z != 0.0 { x - w / z } else { x + z };
                    wi[nu - 1] = 0.0;
                    wi[nu] = 0.0;
                } else {
                    wr[nu - 1] = x + p;
                    wr[nu] = x + p;
                    wi[nu - 1] = z;
                    wi[nu] = -z;
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITERATIONS {
                return Err(nu);
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=nu {
                    a[at(i, i)] -= x;
                }
                let s = a[at(nu, nu - 1)].abs() + a[at(nu - 1, nu - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Form the shift and look for two consecutive small subdiagonal elements.
            let (mut p, mut q, mut r);
            let mut m = nu - 2;
            loop {
                let z = a[at(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[at(m + 1, m)] + a[at(m, m + 1)];
                q = a[at(m + 1, m + 1)] - z - rr - ss;
                r = a[at(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[at(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[at(m - 1, m - 1)].abs() + z.abs() + a[at(m + 1, m + 1)].abs());
                if u <= eps * v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nu {
                a[at(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[at(i, i - 3)] = 0.0;
                }
            }
            // Double QR step on rows l..=nn and columns m..=nn.
            for k in m..nu {
                if k != m {
                    p = a[at(k, k - 1)];
                    q = a[at(k + 1, k - 1)];
                    r = if k + 1 != nu {
                        a[at(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[at(k, k - 1)] = -a[at(k, k - 1)];
                        }
                    } else {
                        a[at(k, k - 1)] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    let z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nu {
                        let mut pp = a[at(k, j)] + q * a[at(k + 1, j)];
                        if k + 1 != nu {
                            pp += r * a[at(k + 2, j)];
                            a[at(k + 2, j)] -= pp * z;
                        }
                        a[at(k + 1, j)] -= pp * y;
                        a[at(k, j)] -= pp * x;
                    }
                    let mmin = nu.min(k + 3);
                    for i in l..=mmin {
                        let mut pp = x * a[at(i, k)] + y * a[at(i, k + 1)];
                        if k + 1 != nu {
                            pp += z * a[at(i, k + 2)];
                            a[at(i, k + 2)] -= pp * r;
                        }
                        a[at(i, k + 1)] -= pp * q;
                        a[at(i, k)] -= pp;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Eigenvalues of the general real matrix `a` (row-major, `n x n`, destroyed):
/// [`balance_in_place`], [`hessenberg_in_place`], [`hessenberg_eigenvalues_in_place`].
pub fn eigenvalues_in_place(
    a: &mut [f64],
    n: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> Result<(), usize> {
    balance_in_place(a, n);
    hessenberg_in_place(a, n);
    hessenberg_eigenvalues_in_place(a, n, wr, wi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// Seeded random matrices of sizes 1..=12 against faer's eigenvalues, sorted, to a
    /// tolerance scaled by eps, size and norm.
    #[test]
    fn matches_faer_on_random_matrices() {
        let mut seed = 12345u64;
        let mut rnd = || crate::test_uniform(&mut seed) * 2.0 - 1.0;
        for n in 1..=12 {
            for _ in 0..20 {
                let mut a = vec![0.0; n * n];
                for v in a.iter_mut() {
                    *v = rnd();
                }
                let fm = Mat::from_fn(n, n, |i, j| a[i * n + j]);
                let mut theirs: Vec<(f64, f64)> = fm
                    .eigenvalues()
                    .unwrap()
                    .iter()
                    .map(|z| (z.re, z.im))
                    .collect();
                let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
                eigenvalues_in_place(&mut a, n, &mut wr, &mut wi).unwrap();
                let mut ours: Vec<(f64, f64)> = wr.into_iter().zip(wi).collect();
                let key =
                    |z: &(f64, f64)| (z.0 * 1e6).round() as i64 * 1000 + (z.1 * 1e3).round() as i64;
                ours.sort_by_key(key);
                theirs.sort_by_key(key);
                for (x, y) in ours.iter().zip(&theirs) {
                    let d = ((x.0 - y.0).powi(2) + (x.1 - y.1).powi(2)).sqrt();
                    assert!(
                        d < 1e3 * f64::EPSILON * n as f64 * 4.0,
                        "n {n}: {x:?} vs {y:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn rotation_and_repeated_roots() {
        // [[0, 1], [-1, 0]]: +-i.
        let mut a = vec![0.0, 1.0, -1.0, 0.0];
        let (mut wr, mut wi) = (vec![0.0; 2], vec![0.0; 2]);
        eigenvalues_in_place(&mut a, 2, &mut wr, &mut wi).unwrap();
        assert!(wr.iter().all(|v| v.abs() < 1e-15));
        assert!((wi[0] - 1.0).abs() < 1e-15 && (wi[1] + 1.0).abs() < 1e-15);
        // Two identical oscillators (a degenerate pair, as a rotor at rest).
        let n = 4;
        let mut a = vec![0.0; 16];
        a[2] = 1.0;
        a[7] = 1.0;
        a[8] = -4.0;
        a[13] = -4.0;
        let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
        eigenvalues_in_place(&mut a, n, &mut wr, &mut wi).unwrap();
        let mut im: Vec<f64> = wi.clone();
        im.sort_by(f64::total_cmp);
        for (x, y) in im.iter().zip([-2.0, -2.0, 2.0, 2.0]) {
            assert!((x - y).abs() < 1e-12, "{wi:?}");
        }
    }

    /// The sizes of Hill's blocks (up to 88): random matrices and badly scaled companion
    /// matrices `[[0, I], [-K, -D]]` (K ~ 1e4, D ~ 0.1), each of faer's eigenvalues matched
    /// by one of ours to 1e-9 of the spectral radius.
    #[test]
    fn matches_faer_up_to_hill_block_sizes() {
        let mut seed = 12345u64;
        let mut rnd = || crate::test_uniform(&mut seed) - 0.5;
        for n in [16usize, 22, 40, 88] {
            let a = Mat::from_fn(n, n, |_, _| rnd());
            let h = n.div_ceil(2);
            let c = Mat::from_fn(2 * h, 2 * h, |i, j| {
                if i < h {
                    (j == i + h) as u8 as f64
                } else if j < h {
                    -1e4 * (1.0 + (i + 3 * j) as f64 % 7.0) * ((i == j + h) as u8 as f64 + 0.01)
                } else {
                    -0.1 * ((i * j) % 5) as f64
                }
            });
            for m in [a, c] {
                let k = m.nrows();
                let mut buf: Vec<f64> = (0..k * k).map(|e| m[(e / k, e % k)]).collect();
                let (mut wr, mut wi) = (vec![0.0; k], vec![0.0; k]);
                eigenvalues_in_place(&mut buf, k, &mut wr, &mut wi).unwrap();
                let theirs = m.eigenvalues().unwrap();
                let scale = theirs.iter().fold(1.0f64, |s, z| s.max(z.re.hypot(z.im)));
                for z in theirs.iter() {
                    let d = wr
                        .iter()
                        .zip(&wi)
                        .map(|(re, im)| (re - z.re).hypot(im - z.im))
                        .fold(f64::INFINITY, f64::min);
                    assert!(d < 1e-9 * scale, "n = {k}: {z:?} not found");
                }
            }
        }
    }
}
