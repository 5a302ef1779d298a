//! Small dense and banded symmetric positive definite factorisations for the interior point's
//! structured KKT solve (`kkt.rs`). Written out because the blocks are tiny (a block's jerks,
//! K ≈ 6–20) and are factored thousands of times per plan: allocation-free loops over
//! preallocated row-major buffers. Both are checked against nalgebra's Cholesky in the tests.

/// In-place Cholesky `A = L Lᵀ` of the `n × n` row-major SPD matrix `a` (lower triangle read,
/// `L` written there). `false` when a pivot is not positive (the matrix is not SPD).
pub(super) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i * n + j];
            for k in 0..j {
                sum -= a[i * n + k] * a[j * n + k];
            }
            if i == j {
                if !(sum > 0.0) {
                    return false;
                }
                a[i * n + i] = sum.sqrt();
            } else {
                a[i * n + j] = sum / a[j * n + j];
            }
        }
    }
    true
}

/// `P v` for a symmetric 3 × 3 `P` packed by rows of its lower triangle
/// (`[p00, p10, p11, p20, p21, p22]`; only the first six entries of `p` are read).
pub(super) fn packed_times(p: &[f64], v: &[f64; 3]) -> [f64; 3] {
    [
        p[0] * v[0] + p[1] * v[1] + p[3] * v[2],
        p[1] * v[0] + p[2] * v[1] + p[4] * v[2],
        p[3] * v[0] + p[4] * v[1] + p[5] * v[2],
    ]
}

/// `v vᵀ`, packed as [`packed_times`] reads it.
pub(super) fn packed_outer(v: &[f64; 3]) -> [f64; 6] {
    [
        v[0] * v[0],
        v[1] * v[0],
        v[1] * v[1],
        v[2] * v[0],
        v[2] * v[1],
        v[2] * v[2],
    ]
}

/// Solve `L y = b` in place (forward substitution), `l` from [`cholesky`].
pub(super) fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let s = b[i] - row.iter().zip(&b[..i]).map(|(a, c)| a * c).sum::<f64>();
        b[i] = s / l[i * n + i];
    }
}

/// Solve `Lᵀ x = y` in place (back substitution), `l` from [`cholesky`].
pub(super) fn backward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Solve `L Lᵀ x = b` in place, `l` from [`cholesky`].
pub(super) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    forward(l, n, b);
    backward(l, n, b);
}

/// A symmetric banded matrix of half-bandwidth `bw`, stored by rows of its lower band:
/// `at(i, j)` for `i − bw ≤ j ≤ i`.
#[derive(Clone, Debug)]
pub(super) struct Band {
    pub n: usize,
    pub bw: usize,
    data: Vec<f64>,
}

impl Band {
    pub fn new(n: usize, bw: usize) -> Band {
        Band {
            n,
            bw,
            data: vec![0.0; n * (bw + 1)],
        }
    }
    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
    }
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(
            j <= i && i - j <= self.bw,
            "({i}, {j}) outside the band {}",
            self.bw
        );
        i * (self.bw + 1) + (self.bw + j - i)
    }
    /// Add `v` to entry `(i, j)` of the symmetric matrix (either triangle).
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if j > i { (j, i) } else { (i, j) };
        let k = self.idx(i, j);
        self.data[k] += v;
    }
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if j > i { (j, i) } else { (i, j) };
        if i - j > self.bw {
            0.0
        } else {
            self.data[self.idx(i, j)]
        }
    }
    /// In-place banded Cholesky; `false` when a pivot is not positive.
    pub fn cholesky(&mut self) -> bool {
        let bw = self.bw;
        let w = bw + 1;
        for i in 0..self.n {
            let j0 = i.saturating_sub(bw);
            for j in j0..=i {
                let mut sum = self.data[i * w + bw + j - i];
                let k0 = j0.max(j.saturating_sub(bw));
                for k in k0..j {
                    sum -= self.data[i * w + bw + k - i] * self.data[j * w + bw + k - j];
                }
                if i == j {
                    if !(sum > 0.0) {
                        return false;
                    }
                    self.data[i * w + bw] = sum.sqrt();
                } else {
                    self.data[i * w + bw + j - i] = sum / self.data[j * w + bw];
                }
            }
        }
        true
    }
    /// Solve with the factor of [`Band::cholesky`], in place.
    pub fn solve(&self, b: &mut [f64]) {
        let (bw, w) = (self.bw, self.bw + 1);
        for i in 0..self.n {
            let mut s = b[i];
            for k in i.saturating_sub(bw)..i {
                s -= self.data[i * w + bw + k - i] * b[k];
            }
            b[i] = s / self.data[i * w + bw];
        }
        for i in (0..self.n).rev() {
            let mut s = b[i];
            for k in i + 1..(i + bw + 1).min(self.n) {
                s -= self.data[k * w + bw + i - k] * b[k];
            }
            b[i] = s / self.data[i * w + bw];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn spd(n: usize, bw: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut b = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in i.saturating_sub(bw / 2)..=i {
                b[(i, j)] = rnd();
            }
        }
        // B Bᵀ has half-bandwidth ≤ bw when B's is bw/2; the diagonal makes it well conditioned
        let mut a = &b * b.transpose();
        for i in 0..n {
            a[(i, i)] += 0.1;
        }
        a
    }

    #[test]
    fn dense_cholesky_agrees_with_nalgebra() {
        for (n, seed) in [(1, 1), (3, 2), (9, 3), (17, 4)] {
            let a = spd(n, 2 * n, seed);
            let rhs = DVector::from_fn(n, |i, _| (i as f64).sin());
            let want = a.clone().cholesky().unwrap().solve(&rhs);
            let mut l: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
            assert!(cholesky(&mut l, n));
            let mut x: Vec<f64> = rhs.iter().copied().collect();
            cholesky_solve(&l, n, &mut x);
            for i in 0..n {
                assert!((x[i] - want[i]).abs() < 1e-10 * want.amax().max(1.0));
            }
        }
        let mut not_spd = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut not_spd, 2));
    }

    #[test]
    fn banded_cholesky_agrees_with_nalgebra() {
        for (n, bw, seed) in [(1, 0, 5), (12, 3, 6), (40, 13, 7), (30, 29, 8)] {
            let a = spd(n, bw, seed);
            let mut band = Band::new(n, bw);
            for i in 0..n {
                for j in i.saturating_sub(bw)..=i {
                    band.add(i, j, a[(i, j)]);
                }
            }
            assert_eq!(
                band.get(n - 1, 0),
                if bw + 1 >= n { a[(n - 1, 0)] } else { 0.0 }
            );
            let rhs = DVector::from_fn(n, |i, _| (0.3 * i as f64).cos());
            let want = a.clone().cholesky().unwrap().solve(&rhs);
            assert!(band.cholesky());
            let mut x: Vec<f64> = rhs.iter().copied().collect();
            band.solve(&mut x);
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).abs() < 1e-10 * want.amax().max(1.0),
                    "{n} {bw}"
                );
            }
        }
    }
}
