//! Closed forms of the Ginzburg-Landau equation that tests and named states use.
//!
//! All with the parameters (c2, alpha, beta, d_re, d_im) of the model and d = d_re + i d_im.

use clusterfold_framework::nalgebra::Complex;

/// A uniform field W(x, t) = R(t) e^{i theta(t)} feels neither diffusion nor the global
/// coupling, so it is one Stuart-Landau oscillator, R' = R (1 - R^2), theta' = -c2 R^2:
///
/// ```text
/// R(t)^2 = R0^2 e^{2t} / (1 - R0^2 + R0^2 e^{2t}),
/// theta(t) = theta0 - (c2 / 2) ln(1 - R0^2 + R0^2 e^{2t}).
/// ```
///
/// Returns W(t) from W(0) = `w0` (w0 != 0).
pub fn uniform_oscillator(w0: Complex<f64>, c2: f64, t: f64) -> Complex<f64> {
    let r0_squared = w0.norm_sqr();
    let growth = (2.0 * t).exp();
    let denominator = 1.0 - r0_squared + r0_squared * growth;
    let r = (r0_squared * growth / denominator).sqrt();
    let theta = w0.arg() - 0.5 * c2 * denominator.ln();
    Complex::from_polar(r, theta)
}

/// The plane wave W = R e^{i (k x - omega t)} without global coupling (alpha = beta = 0):
/// R^2 = 1 - d_re k^2 and omega = c2 R^2 + d_im k^2. Returns (R^2, omega), `None` when
/// R^2 <= 0 (no wave of that wavenumber).
pub fn plane_wave(c2: f64, d_re: f64, d_im: f64, k: f64) -> Option<(f64, f64)> {
    let r_squared = 1.0 - d_re * k * k;
    (r_squared > 0.0).then_some((r_squared, c2 * r_squared + d_im * k * k))
}

/// The two exponents of a perturbation u e^{i k x} (k != 0) of the uniform state W = e^{-i c2 t}
/// in its co-rotating frame. With A = alpha + d_re k^2 and B = beta + d_im k^2 the linearised
/// equation for (Re u, Im u) has the matrix [[-2 - A, B], [-2 c2 - B, -A]]: diffusion shifts
/// alpha by d_re k^2 and beta by d_im k^2 in the ensemble's synchronisation exponents,
///
/// ```text
/// lambda = -(1 + A) +- sqrt(1 - B^2 - 2 B c2).
/// ```
pub fn uniform_mode_exponents(p: &[f64], k: f64) -> [Complex<f64>; 2] {
    let (c2, alpha, beta, d_re, d_im) = (p[0], p[1], p[2], p[3], p[4]);
    let (a, b) = (alpha + d_re * k * k, beta + d_im * k * k);
    let root = Complex::new(1.0 - b * b - 2.0 * b * c2, 0.0).sqrt();
    let centre = Complex::new(-(1.0 + a), 0.0);
    [centre + root, centre - root]
}

/// The matrix of [`uniform_mode_exponents`], acting on (Re u, Im u).
pub fn uniform_mode_matrix(p: &[f64], k: f64) -> [[f64; 2]; 2] {
    let (c2, alpha, beta, d_re, d_im) = (p[0], p[1], p[2], p[3], p[4]);
    let (a, b) = (alpha + d_re * k * k, beta + d_im * k * k);
    [[-2.0 - a, b], [-2.0 * c2 - b, -a]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_uniform_oscillator_solves_its_equation() {
        // R' = R (1 - R^2) and theta' = -c2 R^2, by central differences of the closed form.
        let (w0, c2, h) = (Complex::new(0.3, -0.2), 1.7, 1e-5);
        for t in [0.1, 0.8, 3.0] {
            let (before, after) = (
                uniform_oscillator(w0, c2, t - h),
                uniform_oscillator(w0, c2, t + h),
            );
            let w = uniform_oscillator(w0, c2, t);
            let derivative = (after - before) / (2.0 * h);
            let expected = w - Complex::new(1.0, c2) * w.norm_sqr() * w;
            assert!((derivative - expected).norm() < 1e-8, "t = {t}");
        }
        assert!((uniform_oscillator(w0, c2, 0.0) - w0).norm() < 1e-15);
    }

    #[test]
    fn the_mode_exponents_are_the_eigenvalues_of_the_mode_matrix() {
        let p = [2.0, 0.3, -1.6, 0.01, 0.004];
        let m = uniform_mode_matrix(&p, 6.0);
        let (trace, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
        for lambda in uniform_mode_exponents(&p, 6.0) {
            let residual = lambda * lambda - trace * lambda + det;
            assert!(residual.norm() < 1e-12, "{lambda}: {residual}");
        }
    }
}
