//! Approximate null vectors of a square matrix.

use nalgebra::DMatrix;

/// The right and left singular vectors (v, w) of the smallest singular value of `a`: unit
/// vectors with a v ~ 0 and a^T w ~ 0 when `a` is (nearly) singular. Their signs are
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

#[cfg(test)]
mod tests {
    use super::null_vectors;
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
}
