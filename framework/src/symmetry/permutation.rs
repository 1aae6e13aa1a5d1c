//! Permutations of N identical units: elements of the symmetric group S_N.

use crate::random::Random;

/// A permutation sigma of {0, ..., N-1}, acting on states by (sigma x)_{sigma(k)} = x_k:
/// unit k moves to position sigma(k).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Permutation {
    image: Vec<usize>,
}

impl Permutation {
    /// The identity on N points.
    pub fn identity(n: usize) -> Self {
        Self {
            image: (0..n).collect(),
        }
    }

    /// The permutation k -> `image[k]`; `None` unless `image` is a bijection of 0..len.
    pub fn from_images(image: Vec<usize>) -> Option<Self> {
        let mut seen = vec![false; image.len()];
        for &i in &image {
            if i >= image.len() || std::mem::replace(&mut seen[i], true) {
                return None;
            }
        }
        Some(Self { image })
    }

    /// A uniformly random permutation (Fisher-Yates).
    pub fn random(n: usize, rng: &mut Random) -> Self {
        let mut image: Vec<usize> = (0..n).collect();
        for k in (1..n).rev() {
            image.swap(k, rng.below(k + 1));
        }
        Self { image }
    }

    /// Number of points N.
    pub fn len(&self) -> usize {
        self.image.len()
    }

    /// True for the permutation of no points.
    pub fn is_empty(&self) -> bool {
        self.image.is_empty()
    }

    /// sigma(k).
    pub fn image(&self, k: usize) -> usize {
        self.image[k]
    }

    /// The inverse permutation.
    pub fn inverse(&self) -> Self {
        let mut inverse = vec![0; self.image.len()];
        for (k, &i) in self.image.iter().enumerate() {
            inverse[i] = k;
        }
        Self { image: inverse }
    }

    /// The composition "self, then `next`": k -> next(self(k)).
    pub fn then(&self, next: &Permutation) -> Self {
        Self {
            image: self.image.iter().map(|&i| next.image[i]).collect(),
        }
    }

    /// Moves each block of `block` reals: `out[sigma(k)] = x[k]` blockwise.
    pub fn act_on_blocks(&self, block: usize, x: &[f64], out: &mut [f64]) {
        for (k, &target) in self.image.iter().enumerate() {
            out[target * block..(target + 1) * block]
                .copy_from_slice(&x[k * block..(k + 1) * block]);
        }
    }
}
