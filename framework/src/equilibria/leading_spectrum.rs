//! The leading eigenvalues of a large relative equilibrium, matrix-free.
//!
//! The co-rotating Jacobian A = J - sum_j omega_j T_j of a relative equilibrium has one
//! eigenvalue 0 per frozen generator, with eigenvector T_j x. Those neutral modes are moved to
//! -(sigma + `neutral_offset`) by Wielandt deflation ([`Deflated`]), then the eigenvalues of A
//! nearest the real shift sigma are found by [`KrylovSchur`] on the shift-invert transform
//! (A - sigma)^-1, whose inner solves are GMRES preconditioned by the model's approximation
//! of (J - sigma - sum_j omega_j T_j)^-1. With sigma to the right of the spectrum, the
//! eigenvalues nearest sigma are the rightmost ones that decide stability (for the spectra of
//! dissipative fields, whose rightmost part is not far from the real axis).

use nalgebra::Complex;

use super::newton_krylov::{co_rotating_jacobian, frame_shift, tangents};
use super::RelativeEquilibriumSolution;
use crate::linalg::{
    Deflated, Gmres, Identity, KrylovError, KrylovSchur, Preconditioner, ShiftInvert, Target,
};
use crate::model::Model;
use crate::symmetry::Generator;

/// Options of the matrix-free leading spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeadingSpectrum {
    /// How many eigenvalues.
    pub count: usize,
    /// The real shift sigma; choose it right of the eigenvalues wanted.
    pub shift: f64,
    /// Where the neutral modes go: -(sigma + this), at distance 2 sigma + this from sigma (far,
    /// so they are not found).
    pub neutral_offset: f64,
    /// The eigensolver's relative tolerance.
    pub tolerance: f64,
    /// The inner GMRES solves (their tolerance should be below `tolerance`).
    pub inner: Gmres,
}

impl Default for LeadingSpectrum {
    /// Six eigenvalues nearest sigma = 0.5, eigensolver tolerance 1e-12, inner GMRES(60) to
    /// 1e-13.
    fn default() -> Self {
        Self {
            count: 6,
            shift: 0.5,
            neutral_offset: 1e6,
            tolerance: 1e-12,
            inner: Gmres::new(60, 5000, 1e-13).expect("valid defaults"),
        }
    }
}

/// The eigenvalues found, sorted by decreasing real part, and what they cost.
#[derive(Debug, Clone, PartialEq)]
pub struct LeadingEigenvalues {
    /// The eigenvalues of the co-rotating Jacobian, neutral modes excluded.
    pub values: Vec<Complex<f64>>,
    /// Neutral modes deflated (one per frozen generator).
    pub deflated: usize,
    /// Applications of the shift-invert operator (each one GMRES solve).
    pub solves: usize,
}

impl LeadingSpectrum {
    /// The leading eigenvalues at the relative equilibrium `solution` of `model` for the
    /// frozen `generators` it was solved with (one rate in `solution.frequencies` each, or an
    /// error).
    pub fn compute<M: Model + ?Sized>(
        &self,
        model: &M,
        p: &[f64],
        generators: &[Generator],
        solution: &RelativeEquilibriumSolution,
    ) -> Result<LeadingEigenvalues, KrylovError> {
        if solution.frequencies.len() != generators.len() {
            return Err(KrylovError::InvalidOption {
                option: "frequencies",
                value: solution.frequencies.len() as f64,
                requirement: "one rate per frozen generator",
            });
        }
        let x = &solution.state;
        let jacobian = co_rotating_jacobian(model, x, p, generators, &solution.frequencies)?;
        let modes = tangents(model, generators, x);
        let deflated = Deflated::new(&jacobian, &modes, -self.neutral_offset - self.shift);
        let frame = frame_shift(generators, &solution.frequencies, self.shift);
        let preconditioner: Box<dyn Preconditioner + '_> = model
            .preconditioner(x, p, frame)
            .unwrap_or_else(|| Box::new(Identity));
        let transform = ShiftInvert::new(&deflated, &preconditioner, self.shift, self.inner);
        let pairs = KrylovSchur::new(self.count, Target::LargestMagnitude)?
            .with_tolerance(self.tolerance)?
            .eigenvalues(&transform)?;
        let mut values: Vec<Complex<f64>> = pairs
            .values
            .iter()
            .map(|&theta| transform.eigenvalue_of_operator(theta))
            .collect();
        values.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        Ok(LeadingEigenvalues {
            values,
            deflated: deflated.deflated(),
            solves: pairs.products,
        })
    }
}
