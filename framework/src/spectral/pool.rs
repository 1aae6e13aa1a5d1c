//! A pool of equally sized complex buffers, lent out and returned on drop.
//!
//! Fields and transforms are shared (`&self`) across threads, yet an FFT needs scratch space
//! and a pseudo-spectral evaluation a buffer for the transformed state. The pool hands out
//! buffers allocated once and reused: after the first use at a given level of concurrency, a
//! step allocates nothing.

use std::ops::{Deref, DerefMut};
use std::sync::Mutex;

use nalgebra::Complex;

/// Buffers of `len` complex numbers, created on demand and reused.
#[derive(Debug)]
pub struct BufferPool {
    len: usize,
    free: Mutex<Vec<Vec<Complex<f64>>>>,
}

impl BufferPool {
    /// An empty pool of buffers of `len` entries.
    pub fn new(len: usize) -> Self {
        Self {
            len,
            free: Mutex::new(Vec::new()),
        }
    }

    /// The length of every buffer.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the buffers hold nothing.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// A buffer of `len` entries (contents unspecified), returned to the pool when dropped.
    pub fn take(&self) -> Buffer<'_> {
        let reused = self
            .free
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .pop();
        Buffer {
            data: reused.unwrap_or_else(|| vec![Complex::new(0.0, 0.0); self.len]),
            pool: self,
        }
    }
}

impl Clone for BufferPool {
    /// A new, empty pool of the same length: buffers are never shared between pools.
    fn clone(&self) -> Self {
        Self::new(self.len)
    }
}

/// A buffer lent by a [`BufferPool`].
#[derive(Debug)]
pub struct Buffer<'a> {
    data: Vec<Complex<f64>>,
    pool: &'a BufferPool,
}

impl Deref for Buffer<'_> {
    type Target = [Complex<f64>];
    fn deref(&self) -> &Self::Target {
        &self.data
    }
}

impl DerefMut for Buffer<'_> {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.data
    }
}

impl Drop for Buffer<'_> {
    fn drop(&mut self) {
        let data = std::mem::take(&mut self.data);
        self.pool
            .free
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .push(data);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_returned_buffer_is_lent_again() {
        let pool = BufferPool::new(8);
        let address = {
            let buffer = pool.take();
            assert_eq!(buffer.len(), 8);
            buffer.as_ptr()
        };
        let again = pool.take();
        assert_eq!(
            again.as_ptr(),
            address,
            "the pool allocated a second buffer"
        );
        let other = pool.take();
        assert_ne!(other.as_ptr(), address, "one buffer lent twice at once");
    }
}
