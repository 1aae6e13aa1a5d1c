//! The spatial domain of a field discretised on a grid.

/// A periodic grid [0, L)^D of n points per axis whose points are the units of a model's
/// layout (unit k is grid point k, x fastest in 2D). Outputs use it to draw space-time plots
/// and images, and cluster detection to count domain walls.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// Points per axis, one entry per spatial dimension.
    pub shape: Vec<usize>,
    /// The domain length L of every axis.
    pub length: f64,
}

impl Domain {
    /// The spatial dimension D.
    pub fn dimension(&self) -> usize {
        self.shape.len()
    }

    /// The number of grid points.
    pub fn points(&self) -> usize {
        self.shape.iter().product()
    }

    /// The spacing L / n of the first axis.
    pub fn spacing(&self) -> f64 {
        self.length / self.shape[0] as f64
    }
}
