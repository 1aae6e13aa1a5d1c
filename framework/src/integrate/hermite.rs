//! Cubic Hermite interpolation: the dense output of methods without a native one.
//!
//! Between (t0, x0, f0) and (t1, x1, f1), with h = t1 - t0 and s = (t - t0)/h,
//! x(t) = h00(s) x0 + h10(s) h f0 + h01(s) x1 + h11(s) h f1, with the Hermite basis
//! h00 = 2s^3 - 3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2.
//! The interpolation error is O(h^4), below the global error of the 4th-order methods here.

/// Writes the Hermite interpolant at time t into `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn interpolate(
    t0: f64,
    x0: &[f64],
    f0: &[f64],
    t1: f64,
    x1: &[f64],
    f1: &[f64],
    t: f64,
    out: &mut [f64],
) {
    let h = t1 - t0;
    if h == 0.0 {
        out.copy_from_slice(x1);
        return;
    }
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = (s3 - 2.0 * s2 + s) * h;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = (s3 - s2) * h;
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
    }
}
