//! Spectra of linearisations, and counting unstable directions.

use crate::linalg::Complex;

/// Real parts above this count as unstable (and within it of zero as neutral candidates):
/// [`tolerance::STABILITY`](crate::tolerance::STABILITY).
pub const DEFAULT_TOLERANCE: f64 = crate::tolerance::STABILITY;

/// Eigenvalues sorted by decreasing real part (serialised as `[[re, im], ...]`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrum {
    /// The eigenvalues.
    pub eigenvalues: Vec<Complex<f64>>,
}

impl Spectrum {
    /// A spectrum from eigenvalues in any order.
    pub fn new(mut eigenvalues: Vec<Complex<f64>>) -> Self {
        eigenvalues.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        Self { eigenvalues }
    }

    /// Removes the `count` eigenvalues closest to zero (the neutral modes a continuous
    /// symmetry forces), returning them.
    pub fn remove_neutral(&mut self, count: usize) -> Vec<Complex<f64>> {
        let mut removed = Vec::with_capacity(count);
        for _ in 0..count.min(self.eigenvalues.len()) {
            let (index, _) = self
                .eigenvalues
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
                .expect("non-empty");
            removed.push(self.eigenvalues.remove(index));
        }
        removed
    }

    /// Number of eigenvalues with real part above `tolerance`.
    pub fn unstable(&self, tolerance: f64) -> usize {
        self.eigenvalues.iter().filter(|z| z.re > tolerance).count()
    }

    /// The largest real part (-infinity for an empty spectrum).
    pub fn leading_real_part(&self) -> f64 {
        self.eigenvalues.first().map_or(f64::NEG_INFINITY, |z| z.re)
    }

    /// Eigenvalues as `[re, im]` pairs, for output.
    pub fn pairs(&self) -> Vec<[f64; 2]> {
        self.eigenvalues.iter().map(|z| [z.re, z.im]).collect()
    }
}

impl serde::Serialize for Spectrum {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.pairs().serialize(serializer)
    }
}
