//! The map a matrix induces on the quotient by one of its null directions.

use nalgebra::DMatrix;

use super::SmallVector;

/// Q^T M Q, where the columns of Q are an orthonormal basis of the complement of `v`: for
/// M v = 0 this is the matrix of the map M induces on R^n / span(v), whose eigenvalues are
/// those of M with the zero belonging to v removed (the characteristic polynomial of M is
/// lambda times that of the quotient map).
///
/// For a relative equilibrium this removes the neutral mode T y of the co-rotating Jacobian
/// exactly, without deciding which computed eigenvalue is the neutral one. Q is taken from
/// the Householder reflector H that maps v to a multiple of e_1: Q^T M Q is H M H without its
/// first row and column (H itself is never formed).
pub fn quotient_by_null_direction(m: &DMatrix<f64>, v: &[f64]) -> DMatrix<f64> {
    let n = m.nrows();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut w = SmallVector::<32>::from_slice(v);
    w[0] += if v[0] >= 0.0 { norm } else { -norm };
    let w_norm2: f64 = w.iter().map(|x| x * x).sum();
    if w_norm2 == 0.0 {
        return m.view((1, 1), (n - 1, n - 1)).into_owned();
    }
    // H M H with H = I - beta w w^T, beta = 2 / |w|^2, without forming H:
    // (H M H)_ij = m_ij - beta w_i (w^T M)_j - beta (M w)_i w_j + beta^2 (w^T M w) w_i w_j.
    let beta = 2.0 / w_norm2;
    let (mut row, mut column) = (SmallVector::<32>::zeros(n), SmallVector::<32>::zeros(n));
    for j in 0..n {
        for i in 0..n {
            row[j] += w[i] * m[(i, j)];
            column[i] += m[(i, j)] * w[j];
        }
    }
    let quadratic: f64 = (0..n).map(|i| w[i] * column[i]).sum();
    DMatrix::from_fn(n - 1, n - 1, |a, b| {
        let (i, j) = (a + 1, b + 1);
        m[(i, j)] - beta * w[i] * row[j] - beta * column[i] * w[j]
            + beta * beta * quadratic * w[i] * w[j]
    })
}

#[cfg(test)]
mod tests {
    use super::quotient_by_null_direction;
    use crate::linalg::eigenvalues;
    use nalgebra::DMatrix;

    #[test]
    fn keeps_every_eigenvalue_but_the_null_one() {
        // M = S D S^-1 with D = diag(0, -1, 2) and a 2 x 2 rotation block (0.5 +- 3i).
        let d = DMatrix::from_row_slice(
            5,
            5,
            &[
                0.0, 0.0, 0.0, 0.0, 0.0, //
                0.0, -1.0, 0.0, 0.0, 0.0, //
                0.0, 0.0, 2.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, 0.5, 3.0, //
                0.0, 0.0, 0.0, -3.0, 0.5,
            ],
        );
        let s = DMatrix::from_fn(5, 5, |i, j| {
            1.0 / (1.0 + i as f64 + 2.0 * j as f64) + if i == j { 1.0 } else { 0.0 }
        });
        let m = &s * d * s.clone().try_inverse().unwrap();
        let v: Vec<f64> = s.column(0).iter().copied().collect();
        let reduced = quotient_by_null_direction(&m, &v);
        let mut found: Vec<(f64, f64)> = eigenvalues(&reduced)
            .unwrap()
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let expected = [(-1.0, 0.0), (0.5, -3.0), (0.5, 3.0), (2.0, 0.0)];
        for (f, e) in found.iter().zip(&expected) {
            assert!(
                (f.0 - e.0).abs() < 1e-10 && (f.1 - e.1).abs() < 1e-10,
                "{found:?}"
            );
        }
    }
}
