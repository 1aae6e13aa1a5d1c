//! Finding non-finite values fast: every integration step and every plugin call checks.

/// Exponent bits of an f64; all set means infinity or NaN.
const EXPONENT: u64 = 0x7ff0_0000_0000_0000;

/// Index and value of the first NaN or infinite entry, if any.
///
/// A branch-free pass over the exponent bits (integer operations, which vectorise) decides;
/// only a failing slice is searched.
pub fn first_non_finite(x: &[f64]) -> Option<(usize, f64)> {
    let bad = x.iter().fold(0u64, |acc, v| {
        acc | u64::from(v.to_bits() & EXPONENT == EXPONENT)
    });
    if bad == 0 {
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
