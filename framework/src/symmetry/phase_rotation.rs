//! The phase rotation S^1 acting on complex coordinates: W -> e^{i phi} W.

use crate::linalg::DMatrix;
use crate::model::StateLayout;

/// Rotates every complex coordinate of the layout by the angle `phi`, in place.
pub fn rotate(layout: &StateLayout, phi: f64, x: &mut [f64]) {
    let (s, c) = phi.sin_cos();
    for unit in x.chunks_exact_mut(layout.unit_dimension) {
        for &o in &layout.complex_offsets {
            let (re, im) = (unit[o], unit[o + 1]);
            unit[o] = c * re - s * im;
            unit[o + 1] = s * re + c * im;
        }
    }
}

/// Subtracts omega T from `matrix`, a linear map on states of `layout`'s units (any number of
/// them: `matrix` is (units d) x (units d)). A Jacobian J becomes J - omega T, the
/// linearisation in the frame rotating with frequency omega, where a relative equilibrium is
/// an equilibrium.
pub fn co_rotate(layout: &StateLayout, omega: f64, matrix: &mut DMatrix<f64>) {
    let d = layout.unit_dimension;
    for unit in 0..matrix.nrows() / d {
        for &o in &layout.complex_offsets {
            let i = unit * d + o;
            matrix[(i, i + 1)] += omega;
            matrix[(i + 1, i)] -= omega;
        }
    }
}

/// The infinitesimal generator T x = d/dphi (e^{i phi} x) at phi = 0, i.e. i W for each complex
/// coordinate W; real coordinates are left at zero. T x spans the neutral direction of a
/// relative equilibrium along its group orbit.
pub fn generator(layout: &StateLayout, x: &[f64], out: &mut [f64]) {
    if 2 * layout.complex_offsets.len() != layout.unit_dimension {
        // Only units with real coordinates have entries the loop below leaves alone.
        out.fill(0.0);
    }
    for (unit, tangent) in x
        .chunks_exact(layout.unit_dimension)
        .zip(out.chunks_exact_mut(layout.unit_dimension))
    {
        for &o in &layout.complex_offsets {
            tangent[o] = -unit[o + 1];
            tangent[o + 1] = unit[o];
        }
    }
}
