//! Counting eigenvalues in a half plane without computing them: the Routh-Hurwitz criterion.

use nalgebra::DMatrix;

use super::{eigenvalues, quotient_by_null_direction, EigenvalueFailure};

/// Largest matrix handled through the characteristic polynomial; larger ones are counted from
/// their eigenvalues (Faddeev-LeVerrier loses accuracy as n grows).
const LARGEST: usize = 6;

/// The number of eigenvalues of `a` with real part greater than `shift`.
///
/// For n <= 6 the characteristic polynomial of a - shift I comes from the Faddeev-LeVerrier
/// recursion and the count is the number of sign changes in the first column of its Routh
/// array: a few dozen operations instead of a Schur decomposition, which is what a stability
/// map of 10^5 points needs. When a leading entry of the array is zero to rounding (an
/// eigenvalue on or next to the line Re = shift, or a pair symmetric about it) the criterion
/// cannot decide, and the eigenvalues are counted instead; so are larger matrices (whose
/// Schur decomposition may fail).
pub fn unstable_count(a: &DMatrix<f64>, shift: f64) -> Result<usize, EigenvalueFailure> {
    let n = a.nrows();
    if n == 0 {
        return Ok(0);
    }
    if n <= LARGEST {
        if let Some(count) = routh_count(a, shift) {
            return Ok(count);
        }
    }
    let values = eigenvalues(a)?;
    Ok(values.iter().filter(|z| z.re > shift).count())
}

/// Coefficients c_0 = 1, c_1, ..., c_degree of det(s I - B) = s^n + c_1 s^(n-1) + ... + c_n
/// with B = a - shift I (degree <= n <= LARGEST), by Faddeev-LeVerrier on the stack:
/// M_1 = I, c_k = -tr(B M_k) / k, M_(k+1) = B M_k + c_k I. B M_1 = B needs no product, and for
/// the last coefficient only the diagonal of B M_k is formed.
///
/// Dispatched to a copy compiled for each size, whose loops the compiler unrolls: a stability
/// map calls this once per grid point.
fn characteristic_polynomial(a: &DMatrix<f64>, shift: f64, degree: usize) -> [f64; LARGEST + 1] {
    match a.nrows() {
        1 => faddeev_leverrier::<1>(a, shift, degree),
        2 => faddeev_leverrier::<2>(a, shift, degree),
        3 => faddeev_leverrier::<3>(a, shift, degree),
        4 => principal_minors_4(a, shift, degree),
        5 => faddeev_leverrier::<5>(a, shift, degree),
        6 => faddeev_leverrier::<6>(a, shift, degree),
        n => unreachable!("characteristic polynomials are formed for n <= {LARGEST}, not {n}"),
    }
}

/// [`characteristic_polynomial`] for a 4 x 4 matrix (the Cartesian two-cluster reduction of
/// a stability map), from sums of principal minors: c_k = (-1)^k E_k(B), E_k the sum of the
/// k x k principal minors of B. About half the products of Faddeev-LeVerrier at this size.
fn principal_minors_4(a: &DMatrix<f64>, shift: f64, degree: usize) -> [f64; LARGEST + 1] {
    let b: [[f64; 4]; 4] = std::array::from_fn(|i| {
        std::array::from_fn(|j| a[(i, j)] - if i == j { shift } else { 0.0 })
    });
    let mut c = [0.0; LARGEST + 1];
    c[0] = 1.0;
    c[1] = -(b[0][0] + b[1][1] + b[2][2] + b[3][3]);
    // 2 x 2 minors of rows (0, 1) and of rows (2, 3), by column pair: they give the principal
    // 2 x 2 minors and, by Laplace expansion along rows 0 and 1, the determinant.
    let minor = |r: usize, p: usize, q: usize| b[r][p] * b[r + 1][q] - b[r][q] * b[r + 1][p];
    let principal = |i: usize, j: usize| b[i][i] * b[j][j] - b[i][j] * b[j][i];
    if degree >= 2 {
        c[2] = principal(0, 1)
            + principal(0, 2)
            + principal(0, 3)
            + principal(1, 2)
            + principal(1, 3)
            + principal(2, 3);
    }
    if degree >= 3 {
        let principal_3 = |i: usize, j: usize, k: usize| {
            b[i][i] * (b[j][j] * b[k][k] - b[j][k] * b[k][j])
                - b[i][j] * (b[j][i] * b[k][k] - b[j][k] * b[k][i])
                + b[i][k] * (b[j][i] * b[k][j] - b[j][j] * b[k][i])
        };
        c[3] = -(principal_3(0, 1, 2)
            + principal_3(0, 1, 3)
            + principal_3(0, 2, 3)
            + principal_3(1, 2, 3));
    }
    if degree >= 4 {
        c[4] = minor(0, 0, 1) * minor(2, 2, 3) - minor(0, 0, 2) * minor(2, 1, 3)
            + minor(0, 0, 3) * minor(2, 1, 2)
            + minor(0, 1, 2) * minor(2, 0, 3)
            - minor(0, 1, 3) * minor(2, 0, 2)
            + minor(0, 2, 3) * minor(2, 0, 1);
    }
    c
}

/// [`characteristic_polynomial`] for an N x N matrix.
fn faddeev_leverrier<const N: usize>(
    a: &DMatrix<f64>,
    shift: f64,
    degree: usize,
) -> [f64; LARGEST + 1] {
    let mut b = [[0.0; N]; N];
    for (i, row) in b.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            *entry = a[(i, j)];
        }
        row[i] -= shift;
    }
    let mut c = [0.0; LARGEST + 1];
    c[0] = 1.0;
    // B M_k, starting from B M_1 = B.
    let mut product = b;
    for k in 1..=degree {
        let trace: f64 = (0..N).map(|i| product[i][i]).sum();
        c[k] = -trace / k as f64;
        if k == degree {
            break;
        }
        let mut m = product;
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += c[k];
        }
        if k + 1 == degree {
            for i in 0..N {
                product[i][i] = (0..N).map(|l| b[i][l] * m[l][i]).sum();
            }
        } else {
            product = [[0.0; N]; N];
            for i in 0..N {
                for l in 0..N {
                    let factor = b[i][l];
                    for j in 0..N {
                        product[i][j] += factor * m[l][j];
                    }
                }
            }
        }
    }
    c
}

fn routh_count(a: &DMatrix<f64>, shift: f64) -> Option<usize> {
    let n = a.nrows();
    roots_in_right_half_plane(&characteristic_polynomial(a, shift, n)[..=n])
}

/// The number of eigenvalues of `a` with real part greater than `shift`, the zero eigenvalue
/// of the null direction `v` (a v = 0) not counted: the count for the map `a` induces on
/// R^n / span(v) (see [`quotient_by_null_direction`]).
///
/// For n <= 6 without forming the quotient: the characteristic polynomial of a - shift I is
/// (s + shift) times that of the quotient map minus shift, so one synthetic division by
/// (s + shift) gives the polynomial the Routh array is built from. Where the criterion cannot
/// decide, and for larger matrices, the quotient's eigenvalues are counted.
pub fn unstable_count_without_null(
    a: &DMatrix<f64>,
    v: &[f64],
    shift: f64,
) -> Result<usize, EigenvalueFailure> {
    let n = a.nrows();
    if (2..=LARGEST).contains(&n) {
        // c_n belongs to the null direction (it is the remainder of the division): not needed.
        let c = characteristic_polynomial(a, shift, n - 1);
        let mut reduced = [0.0; LARGEST];
        reduced[0] = c[0];
        for k in 1..n {
            reduced[k] = c[k] - shift * reduced[k - 1];
        }
        if let Some(count) = roots_in_right_half_plane(&reduced[..n]) {
            return Ok(count);
        }
    }
    unstable_count(&quotient_by_null_direction(a, v), shift)
}

/// Roots with positive real part of c_0 s^m + c_1 s^(m-1) + ... + c_m (c_0 = 1, m <= 6): the
/// sign changes in the first column of the Routh array; `None` where a leading entry vanishes
/// to rounding and the criterion cannot decide.
fn roots_in_right_half_plane(c: &[f64]) -> Option<usize> {
    const WIDTH: usize = LARGEST / 2 + 1;
    let n = c.len() - 1;
    // The first two rows hold the even- and odd-numbered coefficients.
    let (mut previous, mut current) = ([0.0; WIDTH], [0.0; WIDTH]);
    for (k, &coefficient) in c.iter().enumerate() {
        if k % 2 == 0 {
            previous[k / 2] = coefficient;
        } else {
            current[k / 2] = coefficient;
        }
    }
    let scale = c.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let mut changes = 0;
    let mut positive = previous[0] > 0.0;
    for _ in 0..n {
        let lead = current[0];
        if lead.abs() <= 1e-9 * scale {
            return None;
        }
        if (lead > 0.0) != positive {
            changes += 1;
            positive = !positive;
        }
        // Next row: r_j = previous_(j+1) - (previous_0 / lead) current_(j+1).
        let factor = previous[0] / lead;
        let mut next = [0.0; WIDTH];
        for j in 0..WIDTH - 1 {
            next[j] = previous[j + 1] - factor * current[j + 1];
        }
        previous = current;
        current = next;
    }
    Some(changes)
}

#[cfg(test)]
mod tests {
    use super::{
        faddeev_leverrier, principal_minors_4, routh_count, unstable_count,
        unstable_count_without_null,
    };
    use crate::linalg::eigenvalues;
    use crate::linalg::quotient_by_null_direction;
    use nalgebra::DMatrix;

    #[test]
    fn agrees_with_counting_eigenvalues() {
        // Matrices of sizes 1..6 with real and complex eigenvalues, many shifts.
        let mut decided = 0;
        let mut total = 0;
        for n in 1..=6 {
            for seed in 0..20u64 {
                let a = DMatrix::from_fn(n, n, |i, j| {
                    let k = (seed * 31 + (i * 7 + j * 13) as u64) % 17;
                    k as f64 / 4.0 - 2.0 + if i == j { -0.5 } else { 0.0 }
                });
                let values = eigenvalues(&a).unwrap();
                for shift in [-3.0, -1.1, -0.3, 0.0, 0.2, 0.77, 2.5] {
                    let expected = values.iter().filter(|z| z.re > shift).count();
                    assert_eq!(
                        unstable_count(&a, shift).unwrap(),
                        expected,
                        "n {n} seed {seed}"
                    );
                    total += 1;
                    if let Some(count) = routh_count(&a, shift) {
                        assert_eq!(count, expected, "n {n} seed {seed} shift {shift}");
                        decided += 1;
                    }
                }
            }
        }
        // The polynomial path must decide almost everywhere, or it saves nothing.
        assert!(decided * 10 >= total * 9, "{decided} of {total}");
    }

    #[test]
    fn principal_minors_give_the_faddeev_leverrier_coefficients() {
        // The 4 x 4 shortcut against the general recursion, every degree, several shifts.
        for seed in 0..40u64 {
            let a = DMatrix::from_fn(4, 4, |i, j| {
                let k = (seed * 37 + (i * 11 + j * 5) as u64) % 23;
                k as f64 / 3.0 - 3.5 + if i == j { 0.7 } else { 0.0 }
            });
            for shift in [0.0, 1e-8, -0.6, 2.25] {
                for degree in 1..=4 {
                    let general = faddeev_leverrier::<4>(&a, shift, degree);
                    let shortcut = principal_minors_4(&a, shift, degree);
                    let scale = general.iter().fold(1.0f64, |m, c| m.max(c.abs()));
                    for k in 0..=degree {
                        assert!(
                            (general[k] - shortcut[k]).abs() <= 1e-13 * scale,
                            "seed {seed} shift {shift} c_{k}: {} vs {}",
                            general[k],
                            shortcut[k]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_null_direction_is_left_out_exactly() {
        // a = B - B v w^T / (w^T v) has a v = 0; the count without the null direction must
        // equal the count of the quotient map's eigenvalues, for shifts on both sides of 0.
        for n in 2..=6 {
            for seed in 0..10u64 {
                let b = DMatrix::from_fn(n, n, |i, j| {
                    let k = (seed * 29 + (i * 5 + j * 11) as u64) % 19;
                    k as f64 / 5.0 - 1.8 + if i == j { 0.3 } else { 0.0 }
                });
                let v: Vec<f64> = (0..n).map(|i| 1.0 + 0.3 * i as f64).collect();
                let w: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
                let bv = &b * nalgebra::DVector::from_column_slice(&v);
                let wv: f64 = w.iter().zip(&v).map(|(a, b)| a * b).sum();
                let a = DMatrix::from_fn(n, n, |i, j| b[(i, j)] - bv[i] * w[j] / wv);
                let quotient = quotient_by_null_direction(&a, &v);
                let values = eigenvalues(&quotient).unwrap();
                for shift in [-1.3, -0.2, 1e-8, 0.6] {
                    let expected = values.iter().filter(|z| z.re > shift).count();
                    assert_eq!(
                        unstable_count_without_null(&a, &v, shift).unwrap(),
                        expected,
                        "n {n} seed {seed} shift {shift}"
                    );
                }
            }
        }
    }
}
