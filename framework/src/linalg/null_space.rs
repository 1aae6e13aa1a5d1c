//! Approximate null vectors of a square matrix, and the kernel of a wide one at a branch point.

use nalgebra::DMatrix;

/// The right and left singular vectors (v, w) of the smallest singular value of `a` (of its
/// min(rows, columns) ones, so for a wide matrix w is its left null vector where it has one):
/// unit vectors with a v ~ 0 and a^T w ~ 0 when a square `a` is (nearly) singular. Their signs are
/// arbitrary. `None` for an empty matrix or when the SVD does not converge.
pub fn null_vectors(a: &DMatrix<f64>) -> Option<(Vec<f64>, Vec<f64>)> {
    let svd = a.clone().svd(true, true);
    let (index, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))?;
    let right = svd.v_t?.row(index).iter().copied().collect();
    let left = svd.u?.column(index).iter().copied().collect();
    Some((right, left))
}

/// For an m x (m + 1) matrix `a` (a curve's dG/dz): the right singular vectors of its two
/// smallest singular values, counting the structural zero of a wide matrix, and the left
/// singular vector w of its smallest. Where `a` has rank m - 1 (a simple branch point of the
/// curve G = 0) the two are an orthonormal basis of its kernel and w^T a = 0. `None` for a
/// matrix that is not m x (m + 1) or when the SVD does not converge.
pub fn corank_one_kernel(a: &DMatrix<f64>) -> Option<([Vec<f64>; 2], Vec<f64>)> {
    let (m, columns) = a.shape();
    if m == 0 || columns != m + 1 {
        return None;
    }
    // Padded with a zero row the matrix is square and its SVD gives the whole right basis.
    let padded = a.clone().insert_row(m, 0.0);
    let svd = padded.svd(false, true);
    let mut order: Vec<usize> = (0..=m).collect();
    order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let v_t = svd.v_t?;
    let row = |k: usize| v_t.row(order[k]).iter().copied().collect::<Vec<f64>>();
    let kernel = [row(0), row(1)];
    // The left singular vector of the smallest singular value of `a` itself (m of them).
    let (_, w) = null_vectors(a)?;
    Some((kernel, w))
}

#[cfg(test)]
mod tests {
    use super::{corank_one_kernel, null_vectors};
    use nalgebra::DMatrix;

    #[test]
    fn finds_both_null_vectors_of_a_singular_matrix() {
        // Rank 2: the third row is the sum of the first two, the third column their difference.
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, -1.0, 3.0, -1.0, 4.0, 4.0, 1.0, 3.0]);
        let (v, w) = null_vectors(&a).unwrap();
        let av = &a * DMatrix::from_column_slice(3, 1, &v);
        let wa = DMatrix::from_row_slice(1, 3, &w) * &a;
        assert!(av.norm() < 1e-12 && wa.norm() < 1e-12, "{av} {wa}");
        assert!((v.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_kernel_of_a_wide_matrix_of_rank_m_minus_one() {
        // 2 x 3 of rank 1: rows (1, 2, -1) and twice it; kernel spanned by (2, -1, 0), (1, 0, 1).
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, -1.0, 2.0, 4.0, -2.0]);
        let ([u, v], w) = corank_one_kernel(&a).unwrap();
        for k in [&u, &v] {
            let ak = &a * DMatrix::from_column_slice(3, 1, k);
            assert!(ak.norm() < 1e-12, "{ak}");
        }
        let uv: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
        assert!(uv.abs() < 1e-12);
        let wa = DMatrix::from_row_slice(1, 2, &w) * &a;
        assert!(wa.norm() < 1e-12, "{wa}");
        // Full rank: the second vector is no null vector; a square matrix is refused.
        let full = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let ([u, v], _) = corank_one_kernel(&full).unwrap();
        assert!((u[2].abs() - 1.0).abs() < 1e-12);
        assert!((&full * DMatrix::from_column_slice(3, 1, &v)).norm() > 0.5);
        assert!(corank_one_kernel(&DMatrix::zeros(2, 2)).is_none());
    }
}
