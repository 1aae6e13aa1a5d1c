//! Cooperative interruption: Ctrl-C sets a flag that long loops poll.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A shared stop flag. The CLI sets it on Ctrl-C; analyses check it between steps, stop,
/// and write what they have computed, marked as interrupted. Clones share one flag; two
/// flags are equal when they are the same flag.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl PartialEq for Interrupt {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Interrupt {
    /// A flag that is not set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every analysis holding a clone of this flag to stop.
    pub fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// True once a stop was requested.
    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::Interrupt;

    /// Clones share one flag and are equal; a flag made apart is another one.
    #[test]
    fn clones_share_the_flag_and_only_they_are_equal() {
        let flag = Interrupt::new();
        let clone = flag.clone();
        let other = Interrupt::new();
        assert_eq!(flag, clone);
        assert_ne!(flag, other);
        assert!(!clone.is_requested());
        flag.request();
        assert!(clone.is_requested() && !other.is_requested());
    }
}
