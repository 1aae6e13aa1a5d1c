//! Twisted pairs: two clusters of equal size held half a turn apart.
//!
//! A cluster reduction of an S_N x S^1-equivariant model keeps part of the symmetry: swapping
//! two clusters of equal size i and j maps cluster states to cluster states, and so does the
//! phase rotation. Their composition s = (swap i, j) R_pi is an involution,
//!
//! ```text
//! s(y)_i = R_pi y_j,   s(y)_j = R_pi y_i,   s(y)_l = y_l otherwise,
//! ```
//!
//! (R_pi negates every complex coordinate and keeps the real ones). Its fixed points are the
//! states with y_j = R_pi y_i, the anti-phase state of two clusters being the simplest. At such
//! a state the Jacobian commutes with s, so it splits into a part on Fix(s) and a part on the
//! -1 eigenspace {delta_i = a, delta_j = -R_pi a, delta_l = 0}; a real eigenvalue of the latter
//! crossing zero is the symmetry-breaking pitchfork where asymmetric states branch off. Both
//! parts are regular there, which is what lets such a branch point be continued in two
//! parameters: impose y_j = R_pi y_i and ask the -1 part to be singular.

use nalgebra::DMatrix;

use crate::model::StateLayout;

/// Clusters `first` and `second` (of equal size) of a cluster state related by
/// y_second = R_pi y_first.
#[derive(Debug, Clone, PartialEq)]
pub struct TwistedPair {
    /// The first cluster of the pair.
    pub first: usize,
    /// The second cluster, half a turn from the first.
    pub second: usize,
    /// R_pi on one unit, as the diagonal of signs (-1 on complex coordinates, +1 on real ones).
    half_turn: Vec<f64>,
}

impl TwistedPair {
    /// The pair (`first`, `second`) of a reduction with unit layout `layout`.
    pub fn new(layout: &StateLayout, first: usize, second: usize) -> Self {
        let mut half_turn = vec![1.0; layout.unit_dimension];
        for &o in &layout.complex_offsets {
            half_turn[o] = -1.0;
            half_turn[o + 1] = -1.0;
        }
        Self {
            first,
            second,
            half_turn,
        }
    }

    /// The first pair of clusters of equal size with |y_j - R_pi y_i| <= `tolerance`
    /// (1 + max |y|), in a layout with complex coordinates (without them R_pi is the identity and
    /// the pair would be one merged cluster). `None` if there is none, or if the two clusters of
    /// every such pair are also within `tolerance` of each other (merged, not twisted).
    pub fn find(
        layout: &StateLayout,
        sizes: &[usize],
        clusters: &[f64],
        tolerance: f64,
    ) -> Option<Self> {
        if layout.complex_offsets.is_empty() {
            return None;
        }
        let d = layout.unit_dimension;
        let scale = 1.0 + clusters.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let unit = |k: usize| &clusters[k * d..(k + 1) * d];
        for i in 0..sizes.len() {
            for j in i + 1..sizes.len() {
                if sizes[i] != sizes[j] {
                    continue;
                }
                let pair = Self::new(layout, i, j);
                let merged = unit(i)
                    .iter()
                    .zip(unit(j))
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                if pair.defect(clusters) <= tolerance * scale && merged > tolerance * scale {
                    return Some(pair);
                }
            }
        }
        None
    }

    fn d(&self) -> usize {
        self.half_turn.len()
    }

    /// max |y_j - R_pi y_i|: zero on Fix(s).
    pub fn defect(&self, y: &[f64]) -> f64 {
        let d = self.d();
        (0..d)
            .map(|c| (y[self.second * d + c] - self.half_turn[c] * y[self.first * d + c]).abs())
            .fold(0.0, f64::max)
    }

    /// The nearest point of Fix(s): y_i <- (y_i + R_pi y_j) / 2, y_j <- R_pi y_i.
    pub fn symmetrize(&self, y: &mut [f64]) {
        let d = self.d();
        for c in 0..d {
            let (i, j) = (self.first * d + c, self.second * d + c);
            let mean = 0.5 * (y[i] + self.half_turn[c] * y[j]);
            y[i] = mean;
            y[j] = self.half_turn[c] * mean;
        }
    }

    /// The equations of a cluster state restricted to Fix(s): given G(y) in `g` (one block of d
    /// rows per cluster), the rows of the pair become the symmetric part (G_i + R_pi G_j) / 2
    /// and the constraint y_j - R_pi y_i. The antisymmetric part (G_i - R_pi G_j) / 2, dropped,
    /// vanishes identically on Fix(s) and is what makes the unrestricted equations singular at a
    /// symmetry-breaking branch point.
    pub fn restrict_equations(&self, y: &[f64], g: &mut [f64]) {
        let d = self.d();
        for c in 0..d {
            let (i, j) = (self.first * d + c, self.second * d + c);
            g[i] = 0.5 * (g[i] + self.half_turn[c] * g[j]);
            g[j] = y[j] - self.half_turn[c] * y[i];
        }
    }

    /// The d x d matrix of `m` (a Jacobian of the cluster reduction, k d x k d) on the -1
    /// eigenspace of s, in the coordinate a of delta = (a at i, -R_pi a at j):
    ///
    /// ```text
    /// A_- = ( (M_ii - M_ij R_pi) - R_pi (M_ji - M_jj R_pi) ) / 2.
    /// ```
    ///
    /// At a point of Fix(s) its eigenvalues are the eigenvalues of `m` on that eigenspace.
    pub fn antisymmetric_block(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let d = self.d();
        let (i, j) = (self.first * d, self.second * d);
        let r = &self.half_turn;
        DMatrix::from_fn(d, d, |row, col| {
            let top = m[(i + row, i + col)] - m[(i + row, j + col)] * r[col];
            let bottom = m[(j + row, i + col)] - m[(j + row, j + col)] * r[col];
            0.5 * (top - r[row] * bottom)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn antisymmetric_block_carries_the_eigenvalues_off_the_fixed_subspace() {
        // Two complex units: M = s-equivariant block matrix [[P, Q], [R Q R, R P R]] with
        // R = -I; on delta = (a, -R a) = (a, a) it acts as P + Q (up to the sign pattern), on
        // (a, R a) = (a, -a) as P - Q.
        let layout = StateLayout::complex_units(2, "W");
        let pair = TwistedPair::new(&layout, 0, 1);
        let p = DMatrix::from_row_slice(2, 2, &[0.3, -1.2, 0.7, -0.4]);
        let q = DMatrix::from_row_slice(2, 2, &[0.5, 0.1, -0.2, 0.9]);
        let mut m = DMatrix::zeros(4, 4);
        m.view_mut((0, 0), (2, 2)).copy_from(&p);
        m.view_mut((0, 2), (2, 2)).copy_from(&q);
        m.view_mut((2, 0), (2, 2)).copy_from(&q);
        m.view_mut((2, 2), (2, 2)).copy_from(&p);
        let block = pair.antisymmetric_block(&m);
        let expected = &p + &q;
        assert!((block - expected).abs().max() < 1e-15);
        // The equations' constraint rows vanish on Fix(s) and the symmetrised state is on it.
        let mut y = [0.4, -0.1, -0.41, 0.12];
        assert!(pair.defect(&y) > 0.01);
        pair.symmetrize(&mut y);
        assert!(pair.defect(&y) < 1e-15);
        let mut g = [1.0, 2.0, 3.0, 4.0];
        pair.restrict_equations(&y, &mut g);
        assert_eq!(g, [0.5 * (1.0 - 3.0), 0.5 * (2.0 - 4.0), 0.0, 0.0]);
    }

    #[test]
    fn finds_the_anti_phase_pair_and_not_a_merged_one() {
        let layout = StateLayout::complex_units(3, "W");
        let anti_phase = [0.8, 0.3, 0.2, 0.1, -0.8, -0.3];
        let pair = TwistedPair::find(&layout, &[2, 1, 2], &anti_phase, 1e-9).unwrap();
        assert_eq!((pair.first, pair.second), (0, 2));
        assert!(TwistedPair::find(&layout, &[2, 2, 1], &anti_phase, 1e-9).is_none());
        let merged = [0.0, 0.0, 0.0, 0.0, 0.5, 0.5];
        assert!(TwistedPair::find(&layout, &[1, 1, 1], &merged, 1e-9).is_none());
    }
}
