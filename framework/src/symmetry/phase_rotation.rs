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
    if layout.is_all_complex() {
        // T is block diagonal with [[0, -1], [1, 0]] on every (re, im) pair.
        for i in (0..matrix.nrows()).step_by(2) {
            matrix[(i, i + 1)] += omega;
            matrix[(i + 1, i)] -= omega;
        }
        return;
    }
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
    if layout.is_all_complex() {
        for (tangent, w) in out.chunks_exact_mut(2).zip(x.chunks_exact(2)) {
            tangent[0] = -w[1];
            tangent[1] = w[0];
        }
        return;
    }
    out.fill(0.0);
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

/// The matrix of the generator T on states of `layout`, entry by entry from the offsets:
/// T (re, im) = (-im, re) on each complex coordinate, zero on real ones.
pub fn generator_matrix(layout: &StateLayout) -> DMatrix<f64> {
    let n = layout.dimension();
    let mut t = DMatrix::zeros(n, n);
    for unit in 0..layout.units {
        for &o in &layout.complex_offsets {
            let i = unit * layout.unit_dimension + o;
            t[(i, i + 1)] = -1.0;
            t[(i + 1, i)] = 1.0;
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::{co_rotate, generator, generator_matrix};
    use crate::linalg::DMatrix;
    use crate::model::StateLayout;

    #[test]
    fn generator_and_co_rotation_are_t_for_every_layout() {
        let layouts = [
            StateLayout::complex_units(3, "W"),
            // Two complex coordinates per unit, back to back (all complex).
            StateLayout {
                units: 2,
                unit_dimension: 4,
                complex_offsets: vec![0, 2],
                component_names: ["a", "b", "c", "d"].map(String::from).to_vec(),
            },
            // A real coordinate before a complex one.
            StateLayout {
                units: 2,
                unit_dimension: 3,
                complex_offsets: vec![1],
                component_names: ["r", "a", "b"].map(String::from).to_vec(),
            },
            StateLayout::real_units(2, &["x", "y"]),
        ];
        let expected_all_complex = [true, true, false, false];
        for (layout, all_complex) in layouts.iter().zip(expected_all_complex) {
            assert_eq!(layout.is_all_complex(), all_complex, "{layout:?}");
            let n = layout.dimension();
            let t = generator_matrix(layout);
            let x: Vec<f64> = (0..n).map(|i| 0.5 + i as f64 * 0.75).collect();
            let mut tangent = vec![f64::NAN; n];
            generator(layout, &x, &mut tangent);
            let expected = &t * nalgebra::DVector::from_column_slice(&x);
            assert_eq!(tangent, expected.as_slice(), "{layout:?}");
            let j = DMatrix::from_fn(n, n, |r, c| (r * n + c) as f64 * 0.1 - 1.0);
            let mut rotated = j.clone();
            co_rotate(layout, 0.3, &mut rotated);
            let difference = (rotated - (&j - &t * 0.3)).abs().max();
            assert!(difference < 1e-15, "{layout:?}: {difference}");
        }
    }
}
