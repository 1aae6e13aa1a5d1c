//! The bialternate sum 2A (.) I, whose eigenvalues are the pairwise sums of A's.

use nalgebra::DMatrix;

/// The bialternate sum B = 2A (.) I of an n x n matrix A: an m x m matrix, m = n (n - 1) / 2,
/// whose eigenvalues are lambda_i + lambda_j for i < j (Kuznetsov, Elements of Applied
/// Bifurcation Theory, section 10.2).
///
/// det B vanishes exactly where two eigenvalues of A sum to zero: at a Hopf point (a pair
/// +- i omega), and also where a real pair +- mu passes (a neutral saddle) or two zero
/// eigenvalues meet. It is the classical scalar test function of Hopf curves. Rows and
/// columns are indexed by the pairs (p, q), p > q, in the order (1, 0), (2, 0), (2, 1), ...;
/// with a_pq the entries of A,
///
/// ```text
/// B[(p,q),(r,s)] = -a_ps           if r = q
///                =  a_pr           if r != p and s = q
///                =  a_pp + a_qq    if r = p and s = q
///                =  a_qs           if r = p and s != q
///                = -a_qr           if s = p
///                =  0              otherwise.
/// ```
pub fn bialternate_sum(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let pairs: Vec<(usize, usize)> = (1..n).flat_map(|p| (0..p).map(move |q| (p, q))).collect();
    let m = pairs.len();
    let mut b = DMatrix::zeros(m, m);
    for (row, &(p, q)) in pairs.iter().enumerate() {
        for (column, &(r, s)) in pairs.iter().enumerate() {
            b[(row, column)] = if r == q {
                -a[(p, s)]
            } else if r != p && s == q {
                a[(p, r)]
            } else if r == p && s == q {
                a[(p, p)] + a[(q, q)]
            } else if r == p {
                a[(q, s)]
            } else if s == p {
                -a[(q, r)]
            } else {
                0.0
            };
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::bialternate_sum;
    use crate::linalg::eigenvalues;
    use nalgebra::DMatrix;

    #[test]
    fn eigenvalues_are_the_pairwise_sums() {
        for n in [2, 3, 4, 5] {
            // A fixed, non-symmetric matrix with complex and real eigenvalues.
            let a = DMatrix::from_fn(n, n, |i, j| {
                ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 0.3 * i as f64 } else { 0.0 }
                    - if j == i + 1 { 1.5 } else { 0.0 }
            });
            let lambda = eigenvalues(&a).unwrap();
            let mut expected = Vec::new();
            for i in 0..n {
                for j in 0..i {
                    let s = lambda[i] + lambda[j];
                    expected.push((s.re, s.im));
                }
            }
            let found: Vec<(f64, f64)> = eigenvalues(&bialternate_sum(&a))
                .unwrap()
                .iter()
                .map(|z| (z.re, z.im))
                .collect();
            assert_eq!(expected.len(), found.len());
            // Match each expected sum to its nearest unused eigenvalue (sorting would be fragile
            // where real parts tie).
            let mut unused = found.clone();
            for e in &expected {
                let (k, distance) = unused
                    .iter()
                    .map(|f| (e.0 - f.0).hypot(e.1 - f.1))
                    .enumerate()
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .unwrap();
                assert!(distance < 1e-9, "n = {n}: {e:?} not among {found:?}");
                unused.remove(k);
            }
        }
    }
}
