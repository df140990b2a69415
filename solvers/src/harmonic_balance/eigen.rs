//! Eigenvalues of a small dense real matrix (the blocks of Hill's companion matrix): balancing
//! by powers of 2, reduction to upper Hessenberg form by stabilized elementary similarity
//! transformations, and the Francis double-shift QR iteration on the Hessenberg matrix
//! (EISPACK `balanc`, `elmhes`, `hqr`; the formulation of Press et al., Numerical Recipes,
//! 2nd ed., section 11.5-11.6). Eigenvalues only, no vectors: about `10 n^3` flops, without the
//! per-call overhead of a general library for the sizes Hill's method meets (n = 8..100).

/// A reusable workspace; [`Eigen::eigenvalues`] allocates only when a larger matrix comes.
#[derive(Debug, Default)]
pub struct Eigen {
    /// The matrix, 1-based row-major `(n + 1) x (n + 1)` (row and column 0 unused).
    a: Vec<f64>,
    dim: usize,
}

impl Eigen {
    #[inline]
    fn at(&self, i: isize, j: isize) -> f64 {
        self.a[i as usize * self.dim + j as usize]
    }
    #[inline]
    fn set(&mut self, i: isize, j: isize, v: f64) {
        self.a[i as usize * self.dim + j as usize] = v;
    }

    /// The eigenvalues `(re, im)` of the `n x n` matrix with entries `entry(i, j)` (0-based),
    /// appended to `out` (complex pairs as conjugates). `None` when the QR iteration does not
    /// converge (60 iterations for one eigenvalue).
    pub fn eigenvalues(
        &mut self,
        n: usize,
        entry: impl Fn(usize, usize) -> f64,
        out: &mut Vec<(f64, f64)>,
    ) -> Option<()> {
        self.dim = n + 1;
        self.a.clear();
        self.a.resize(self.dim * self.dim, 0.0);
        for i in 0..n {
            for j in 0..n {
                self.set(i as isize + 1, j as isize + 1, entry(i, j));
            }
        }
        let n = n as isize;
        self.balance(n);
        self.hessenberg(n);
        self.hqr(n, out)
    }

    /// Similarity scaling by powers of 2 (exact) so that rows and columns have comparable norms.
    fn balance(&mut self, n: isize) {
        const RADIX: f64 = 2.0;
        let sqrdx = RADIX * RADIX;
        let mut done = false;
        while !done {
            done = true;
            for i in 1..=n {
                let (mut r, mut c) = (0.0, 0.0);
                for j in 1..=n {
                    if j != i {
                        c += self.at(j, i).abs();
                        r += self.at(i, j).abs();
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
                        for j in 1..=n {
                            self.set(i, j, self.at(i, j) * g);
                        }
                        for j in 1..=n {
                            self.set(j, i, self.at(j, i) * f);
                        }
                    }
                }
            }
        }
    }

    /// Reduction to upper Hessenberg form by elimination with partial pivoting; the part below
    /// the subdiagonal is zeroed.
    fn hessenberg(&mut self, n: isize) {
        for m in 2..n {
            let mut x = 0.0f64;
            let mut i = m;
            for j in m..=n {
                if self.at(j, m - 1).abs() > x.abs() {
                    x = self.at(j, m - 1);
                    i = j;
                }
            }
            if i != m {
                for j in m - 1..=n {
                    let (p, q) = (self.at(i, j), self.at(m, j));
                    self.set(i, j, q);
                    self.set(m, j, p);
                }
                for j in 1..=n {
                    let (p, q) = (self.at(j, i), self.at(j, m));
                    self.set(j, i, q);
                    self.set(j, m, p);
                }
            }
            if x != 0.0 {
                for i in m + 1..=n {
                    let mut y = self.at(i, m - 1);
                    if y != 0.0 {
                        y /= x;
                        self.set(i, m - 1, y);
                        // Row i -= y row m over columns m..=n (m < i: split between them).
                        let (d, mu, iu, nu) = (self.dim, m as usize, i as usize, n as usize);
                        let (top, bottom) = self.a.split_at_mut(iu * d);
                        let (rm, ri) = (&top[mu * d..(mu + 1) * d], &mut bottom[..d]);
                        for (v, w) in ri[mu..=nu].iter_mut().zip(&rm[mu..=nu]) {
                            *v -= y * w;
                        }
                        for j in 1..=n {
                            self.set(j, m, self.at(j, m) + y * self.at(j, i));
                        }
                    }
                }
            }
        }
        for i in 3..=n {
            for j in 1..i - 1 {
                self.set(i, j, 0.0);
            }
        }
    }

    /// Francis double-shift QR on the upper Hessenberg matrix; eigenvalues into `out`.
    #[allow(clippy::many_single_char_names)]
    fn hqr(&mut self, n: isize, out: &mut Vec<(f64, f64)>) -> Option<()> {
        let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
        let mut anorm = 0.0;
        for i in 1..=n {
            for j in (i - 1).max(1)..=n {
                anorm += self.at(i, j).abs();
            }
        }
        let mut nn = n;
        let mut t = 0.0;
        let (mut p, mut q, mut r) = (0.0, 0.0, 0.0);
        let (mut x, mut y, mut z, mut w);
        while nn >= 1 {
            let mut its = 0;
            loop {
                let mut l = nn;
                while l >= 2 {
                    let mut s = self.at(l - 1, l - 1).abs() + self.at(l, l).abs();
                    if s == 0.0 {
                        s = anorm;
                    }
                    if self.at(l, l - 1).abs() + s == s {
                        self.set(l, l - 1, 0.0);
                        break;
                    }
                    l -= 1;
                }
                x = self.at(nn, nn);
                if l == nn {
                    out.push((x + t, 0.0));
                    nn -= 1;
                } else {
                    y = self.at(nn - 1, nn - 1);
                    w = self.at(nn, nn - 1) * self.at(nn - 1, nn);
                    if l == nn - 1 {
                        p = 0.5 * (y - x);
                        q = p * p + w;
                        z = q.abs().sqrt();
                        x += t;
                        if q >= 0.0 {
                            z = p + sign(z, p);
                            let a = x + z;
                            let b = if z != 0.0 { x - w / z } else { a };
                            out.push((a, 0.0));
                            out.push((b, 0.0));
                        } else {
                            out.push((x + p, z));
                            out.push((x + p, -z));
                        }
                        nn -= 2;
                    } else {
                        if its == 60 {
                            return None;
                        }
                        if its % 10 == 0 && its > 0 {
                            // Exceptional shift.
                            t += x;
                            for i in 1..=nn {
                                self.set(i, i, self.at(i, i) - x);
                            }
                            let s = self.at(nn, nn - 1).abs() + self.at(nn - 1, nn - 2).abs();
                            x = 0.75 * s;
                            y = x;
                            w = -0.4375 * s * s;
                        }
                        its += 1;
                        let mut m = nn - 2;
                        while m >= l {
                            z = self.at(m, m);
                            r = x - z;
                            let s = y - z;
                            p = (r * s - w) / self.at(m + 1, m) + self.at(m, m + 1);
                            q = self.at(m + 1, m + 1) - z - r - s;
                            r = self.at(m + 2, m + 1);
                            let s = p.abs() + q.abs() + r.abs();
                            p /= s;
                            q /= s;
                            r /= s;
                            if m == l {
                                break;
                            }
                            let u = self.at(m, m - 1).abs() * (q.abs() + r.abs());
                            let v = p.abs()
                                * (self.at(m - 1, m - 1).abs()
                                    + z.abs()
                                    + self.at(m + 1, m + 1).abs());
                            if u + v == v {
                                break;
                            }
                            m -= 1;
                        }
                        for i in m + 2..=nn {
                            self.set(i, i - 2, 0.0);
                            if i != m + 2 {
                                self.set(i, i - 3, 0.0);
                            }
                        }
                        let mut k = m;
                        while k < nn {
                            if k != m {
                                p = self.at(k, k - 1);
                                q = self.at(k + 1, k - 1);
                                r = 0.0;
                                if k != nn - 1 {
                                    r = self.at(k + 2, k - 1);
                                }
                                x = p.abs() + q.abs() + r.abs();
                                if x != 0.0 {
                                    p /= x;
                                    q /= x;
                                    r /= x;
                                }
                            }
                            let s = sign((p * p + q * q + r * r).sqrt(), p);
                            if s != 0.0 {
                                if k == m {
                                    if l != m {
                                        self.set(k, k - 1, -self.at(k, k - 1));
                                    }
                                } else {
                                    self.set(k, k - 1, -s * x);
                                }
                                p += s;
                                x = p / s;
                                y = q / s;
                                z = r / s;
                                q /= p;
                                r /= p;
                                // Rows k, k + 1 (, k + 2), columns k..=nn: contiguous slices.
                                let (d, ku, nu) = (self.dim, k as usize, nn as usize);
                                let (r0, rest) = self.a[ku * d..].split_at_mut(d);
                                let (r1, rest) = rest.split_at_mut(d);
                                if k != nn - 1 {
                                    let r2 = &mut rest[..d];
                                    for ((a0, a1), a2) in r0[ku..=nu]
                                        .iter_mut()
                                        .zip(&mut r1[ku..=nu])
                                        .zip(&mut r2[ku..=nu])
                                    {
                                        let p = *a0 + q * *a1 + r * *a2;
                                        *a2 -= p * z;
                                        *a1 -= p * y;
                                        *a0 -= p * x;
                                    }
                                } else {
                                    for (a0, a1) in r0[ku..=nu].iter_mut().zip(&mut r1[ku..=nu]) {
                                        let p = *a0 + q * *a1;
                                        *a1 -= p * y;
                                        *a0 -= p * x;
                                    }
                                }
                                let mmin = if nn < k + 3 { nn } else { k + 3 };
                                for i in l..=mmin {
                                    p = x * self.at(i, k) + y * self.at(i, k + 1);
                                    if k != nn - 1 {
                                        p += z * self.at(i, k + 2);
                                        self.set(i, k + 2, self.at(i, k + 2) - p * r);
                                    }
                                    self.set(i, k + 1, self.at(i, k + 1) - p * q);
                                    self.set(i, k, self.at(i, k) - p);
                                }
                            }
                            k += 1;
                        }
                    }
                }
                if l + 1 >= nn {
                    break;
                }
            }
        }
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    fn sorted(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    }

    /// Same eigenvalues as faer on random matrices and on a badly scaled companion matrix.
    #[test]
    fn agrees_with_faer() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut eig = Eigen::default();
        for n in [1usize, 2, 3, 5, 8, 16, 22, 40, 88] {
            let a = Mat::from_fn(n, n, |_, _| rnd());
            // A companion-like matrix: [[0, I], [-K, -D]] with K ~ 1e4, D ~ 1.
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
                let mut mine = Vec::new();
                eig.eigenvalues(k, |i, j| m[(i, j)], &mut mine).unwrap();
                let theirs: Vec<(f64, f64)> = m
                    .eigenvalues()
                    .unwrap()
                    .iter()
                    .map(|z| (z.re, z.im))
                    .collect();
                assert_eq!(mine.len(), k);
                let scale = theirs.iter().fold(1.0f64, |s, z| s.max(z.0.hypot(z.1)));
                // Match each of faer's eigenvalues to the nearest of ours.
                for z in &theirs {
                    let d = mine
                        .iter()
                        .map(|w| (w.0 - z.0).hypot(w.1 - z.1))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        d < 1e-9 * scale,
                        "n = {k}: {z:?} vs {:?}",
                        sorted(mine.clone())
                    );
                }
            }
        }
    }
}
