//! Short temporary vectors without a heap allocation.

use std::ops::{Deref, DerefMut};

/// A vector of f64 that lives on the stack when it holds at most `N` values and on the heap
/// otherwise.
///
/// For the temporaries of inner loops (a Newton residual, a Jacobian column, a parameter vector
/// with one entry changed): at the sizes of cluster reductions an allocation per call costs
/// more than the arithmetic around it.
#[derive(Debug, Clone)]
pub struct SmallVector<const N: usize> {
    inline: [f64; N],
    heap: Vec<f64>,
    len: usize,
}

impl<const N: usize> SmallVector<N> {
    /// `len` zeros.
    pub fn zeros(len: usize) -> Self {
        Self {
            inline: [0.0; N],
            heap: if len > N { vec![0.0; len] } else { Vec::new() },
            len,
        }
    }

    /// A copy of `values`.
    pub fn from_slice(values: &[f64]) -> Self {
        let mut vector = Self::zeros(values.len());
        vector.copy_from_slice(values);
        vector
    }
}

impl<const N: usize> Deref for SmallVector<N> {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        if self.len > N {
            &self.heap
        } else {
            &self.inline[..self.len]
        }
    }
}

impl<const N: usize> DerefMut for SmallVector<N> {
    fn deref_mut(&mut self) -> &mut [f64] {
        if self.len > N {
            &mut self.heap
        } else {
            &mut self.inline[..self.len]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::SmallVector;

    #[test]
    fn holds_its_values_below_and_above_the_inline_size() {
        for len in [0, 3, 4, 5, 40] {
            let values: Vec<f64> = (0..len).map(|i| i as f64 * 0.5).collect();
            let mut v = SmallVector::<4>::from_slice(&values);
            assert_eq!(&v[..], &values[..]);
            if len > 0 {
                v[len - 1] = -1.0;
                assert_eq!(v[len - 1], -1.0);
            }
            assert_eq!(SmallVector::<4>::zeros(len).len(), len);
        }
    }
}
