//! Finding non-finite values fast: every integration step and every plugin call checks.

/// Index and value of the first NaN or infinite entry, if any.
///
/// v * 0 is (plus or minus) 0 for a finite v and NaN otherwise, so a sum of such products decides;
/// eight independent partial sums let it vectorise. Only a failing slice is searched.
pub fn first_non_finite(x: &[f64]) -> Option<(usize, f64)> {
    let (chunks, rest) = x.as_chunks::<8>();
    let mut partial = [0.0f64; 8];
    for chunk in chunks {
        for j in 0..8 {
            partial[j] += chunk[j] * 0.0;
        }
    }
    let total = partial.iter().sum::<f64>() + rest.iter().map(|v| v * 0.0).sum::<f64>();
    if total == 0.0 {
        return None;
    }
    x.iter().copied().enumerate().find(|(_, v)| !v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nan_and_infinity_but_not_large_finite_values() {
        assert_eq!(first_non_finite(&[1.0, f64::MAX, -f64::MAX, 0.0]), None);
        assert_eq!(
            first_non_finite(&[1.0, f64::NEG_INFINITY]),
            Some((1, f64::NEG_INFINITY))
        );
        assert!(matches!(first_non_finite(&[0.0, 2.0, f64::NAN]), Some((2, v)) if v.is_nan()));
    }
}
