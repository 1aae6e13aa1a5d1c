//! Counting eigenvalues in a half plane without computing them: the Routh-Hurwitz criterion.

use nalgebra::DMatrix;

use super::{eigenvalues, EigenvalueFailure};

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

/// Coefficients c_0 = 1, c_1, ..., c_n of det(s I - B) = s^n + c_1 s^(n-1) + ... + c_n with
/// B = a - shift I, by Faddeev-LeVerrier on the stack (n <= LARGEST): M_1 = I,
/// c_k = -tr(B M_k) / k, M_(k+1) = B M_k + c_k I.
fn characteristic_polynomial(a: &DMatrix<f64>, shift: f64) -> [f64; LARGEST + 1] {
    let n = a.nrows();
    let at = |i: usize, j: usize| a[(i, j)] - if i == j { shift } else { 0.0 };
    let mut c = [0.0; LARGEST + 1];
    c[0] = 1.0;
    let mut m = [[0.0; LARGEST]; LARGEST];
    for (i, row) in m.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for k in 1..=n {
        let mut bm = [[0.0; LARGEST]; LARGEST];
        for i in 0..n {
            for j in 0..n {
                bm[i][j] = (0..n).map(|l| at(i, l) * m[l][j]).sum();
            }
        }
        c[k] = -(0..n).map(|i| bm[i][i]).sum::<f64>() / k as f64;
        for i in 0..n {
            bm[i][i] += c[k];
        }
        m = bm;
    }
    c
}

fn routh_count(a: &DMatrix<f64>, shift: f64) -> Option<usize> {
    const WIDTH: usize = LARGEST / 2 + 1;
    let n = a.nrows();
    let c = characteristic_polynomial(a, shift);
    let coefficient = |k: usize| if k <= n { c[k] } else { 0.0 };
    let row =
        |start: usize| -> [f64; WIDTH] { std::array::from_fn(|j| coefficient(start + 2 * j)) };
    let (mut previous, mut current) = (row(0), row(1));
    let scale = c[..=n].iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let mut changes = 0;
    let mut sign = previous[0].signum();
    for _ in 0..n {
        if current[0].abs() <= 1e-9 * scale {
            return None;
        }
        if current[0].signum() != sign {
            changes += 1;
            sign = current[0].signum();
        }
        let next: [f64; WIDTH] = std::array::from_fn(|j| {
            let p = previous.get(j + 1).copied().unwrap_or(0.0);
            let q = current.get(j + 1).copied().unwrap_or(0.0);
            (current[0] * p - previous[0] * q) / current[0]
        });
        previous = current;
        current = next;
    }
    Some(changes)
}

#[cfg(test)]
mod tests {
    use super::{routh_count, unstable_count};
    use crate::linalg::eigenvalues;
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
}
