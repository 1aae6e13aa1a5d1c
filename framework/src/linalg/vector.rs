//! Vector primitives of the matrix-free methods: inner products, norms, updates.

/// The Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}
/// The Euclidean inner product, summed in four lanes (vectorises, and rounds no worse than a
/// sequential sum).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let (a4, a_rest) = a.split_at(a.len() - a.len() % 4);
    let (b4, b_rest) = b.split_at(a4.len());
    for (x, y) in a4.chunks_exact(4).zip(b4.chunks_exact(4)) {
        for l in 0..4 {
            lanes[l] += x[l] * y[l];
        }
    }
    let tail: f64 = a_rest.iter().zip(b_rest).map(|(x, y)| x * y).sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// y += a x.
pub fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

/// max_i |v_i|, NaN when any entry is NaN (`f64::max` alone would skip it, and a residual
/// of NaN would read as converged).
pub fn max_norm(v: &[f64]) -> f64 {
    largest(v.iter().map(|x| x.abs()))
}

/// max_i |a_i - b_i|, NaN when any difference is NaN.
pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    largest(a.iter().zip(b).map(|(x, y)| (x - y).abs()))
}

fn largest(values: impl Iterator<Item = f64>) -> f64 {
    let mut largest = 0.0_f64;
    for v in values {
        if v.is_nan() {
            return f64::NAN;
        }
        largest = largest.max(v);
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maxima_report_nan_instead_of_skipping_it() {
        assert_eq!(max_norm(&[1.0, -3.0, 2.0]), 3.0);
        assert_eq!(max_difference(&[1.0, 2.0], &[1.5, -1.0]), 3.0);
        assert!(max_norm(&[1.0, f64::NAN, 2.0]).is_nan());
        assert!(max_difference(&[f64::NAN], &[0.0]).is_nan());
        assert_eq!(max_norm(&[]), 0.0);
    }

    #[test]
    fn dot_sums_every_lane_and_the_tail() {
        let a: Vec<f64> = (1..=7).map(f64::from).collect();
        assert_eq!(dot(&a, &a), 140.0);
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        let mut y = vec![1.0, 1.0];
        axpy(2.0, &[1.0, -1.0], &mut y);
        assert_eq!(y, [3.0, -1.0]);
    }
}
