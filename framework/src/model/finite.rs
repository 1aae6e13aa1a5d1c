//! Finding non-finite values fast: every integration step and every plugin call checks.

/// Index and value of the first NaN or infinite entry, if any.
///
/// The plain sum of the entries is finite whenever they all are, unless it overflows; so a sum
/// decides the common case, and only a slice whose sum is not finite is searched (an overflow
/// then finds nothing and passes). The sum runs in 32 independent lanes, so that it is bound by
/// load throughput rather than by the latency of one addition chain, and with AVX where the
/// processor has it: this check runs on every plugin output, and at N = 100 its cost is most of
/// what the dynamic call boundary adds.
///
/// A slice shorter than the lanes (a unit's few components, a small reduced state) is
/// searched directly: there the reduction of 32 lanes would cost more than the search.
pub fn first_non_finite(x: &[f64]) -> Option<(usize, f64)> {
    if x.len() >= LANES && sum(x).is_finite() {
        return None;
    }
    x.iter().copied().enumerate().find(|(_, v)| !v.is_finite())
}

const LANES: usize = 32;

/// The sum in `LANES` partial sums (not the correctly rounded sum: only its finiteness is used).
#[inline(always)]
fn lane_sum(x: &[f64]) -> f64 {
    let (chunks, rest) = x.as_chunks::<LANES>();
    let mut partial = [0.0f64; LANES];
    for chunk in chunks {
        for j in 0..LANES {
            partial[j] += chunk[j];
        }
    }
    // Pairwise, halving the width: a sequential sum of the lanes would be a chain of 32
    // dependent additions, slower than the loop above.
    let mut width = LANES / 2;
    while width > 0 {
        for j in 0..width {
            partial[j] += partial[j + width];
        }
        width /= 2;
    }
    partial[0] + rest.iter().sum::<f64>()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn lane_sum_avx(x: &[f64]) -> f64 {
    lane_sum(x)
}

#[cfg(target_arch = "x86_64")]
fn sum(x: &[f64]) -> f64 {
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor supports AVX, checked just above.
        unsafe { lane_sum_avx(x) }
    } else {
        lane_sum(x)
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn sum(x: &[f64]) -> f64 {
    lane_sum(x)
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

    #[test]
    fn an_overflowing_sum_of_finite_values_passes() {
        let x = vec![f64::MAX; 100];
        assert_eq!(first_non_finite(&x), None);
    }

    #[test]
    fn finds_the_entry_in_every_lane_and_the_remainder() {
        for n in [1, 31, 32, 33, 200, 257] {
            for bad in 0..n {
                let mut x: Vec<f64> = (0..n).map(|i| i as f64 - 7.5).collect();
                x[bad] = if bad % 2 == 0 {
                    f64::INFINITY
                } else {
                    f64::NAN
                };
                assert_eq!(first_non_finite(&x).map(|(i, _)| i), Some(bad), "n = {n}");
            }
        }
    }
}
