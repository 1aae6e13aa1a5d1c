//! Equilibria and relative equilibria, their spectra and stability.
//!
//! - [`Equilibrium`]: f(x) = 0 by damped [`Newton`].
//! - [`RelativeEquilibrium`]: a state rotating rigidly under the phase rotation,
//!   x(t) = e^{i omega t} x_0, found as f(x) - omega T x = 0 with the frequency omega unknown
//!   and the phase condition <T x_guess, x - x_guess> = 0 fixing the point on the group orbit
//!   (T x is the generator of the rotation, i W for each complex coordinate).
//! - [`NewtonKrylov`]: relative equilibria of large fields with any number of frozen
//!   generators, matrix-free, and [`LeadingSpectrum`]: their rightmost eigenvalues by
//!   shift-invert Krylov-Schur with the neutral modes deflated.
//! - [`ClusterState`]: a (relative) equilibrium inside the fixed subspace of a partition, with
//!   its full stability: system-orbit exponents (within the cluster subspace) and cluster
//!   integrity exponents (transverse to it), see [`crate::exponents`].
//! - [`GridPointSolver`]: a cluster state at one point of a parameter grid, from the start
//!   guess and a neighbour's solution, accepted only if it is the state asked for.
//!
//! Neutral modes: a relative equilibrium of a field with S^1 symmetry has the eigenvalue 0 in
//! the co-rotating frame, with eigenvector T x along its group orbit; moving along the orbit
//! changes nothing, so that direction is neither stable nor unstable. The count of unstable
//! directions removes exactly one eigenvalue per continuous symmetry (the one closest to 0).
//! Permutations are discrete and force no neutral modes.

mod cluster_state;
mod grid_point;
mod leading_spectrum;
mod newton;
mod newton_krylov;
mod spectrum;

pub use cluster_state::{related_clusters, ClusterIntegrity, ClusterStability, ClusterState};
pub use grid_point::{Absence, GridPoint, GridPointSolver, StartGuess};
pub use leading_spectrum::{LeadingEigenvalues, LeadingSpectrum};
pub(crate) use newton::NewtonSystem;
pub use newton::{Newton, NewtonError, NewtonSolution};
pub(crate) use newton_krylov::{
    bordered_solve, frame_shift, relative_equilibrium_residual, tangents, Bordered, KrylovSystem,
};
pub use newton_krylov::{NewtonKrylov, NewtonKrylovError, RelativeEquilibriumSolution};
pub use spectrum::{Spectrum, DEFAULT_TOLERANCE};

use crate::linalg::{eigenvalues, DMatrix, EigenvalueFailure, SmallVector};
use crate::model::{FieldError, Model, VectorField};
use crate::reduce::ReductionError;
use crate::symmetry::phase_rotation;

/// Why an equilibrium could not be found or analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// Newton's method failed.
    #[error(transparent)]
    Newton(#[from] NewtonError),
    /// The eigenvalue computation failed.
    #[error(transparent)]
    Eigenvalues(#[from] EigenvalueFailure),
    /// The field could not be evaluated.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// The reduction to the cluster subspace does not apply.
    #[error(transparent)]
    Reduction(#[from] ReductionError),
    /// The transverse exponents of a field without S_N could not be formed.
    #[error(transparent)]
    Transverse(crate::exponents::TransverseError),
    /// The model has no such named state, or it does not exist at these parameters.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// A guess of the wrong length.
    #[error("the guess has {found} components, expected {expected}")]
    GuessLength {
        /// Expected length.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// Newton converged, but to a state of larger isotropy than the partition asks for: two of
    /// its clusters coincide (the state lies in the fixed subspace of a coarser partition).
    #[error(
        "the solution has clusters {first} and {second} merged (distance {distance:.1e}): a state \
         of larger symmetry than the {partition} state asked for; try another guess"
    )]
    MergedClusters {
        /// The partition asked for.
        partition: String,
        /// The two clusters, numbered from 1.
        first: usize,
        /// The second cluster, numbered from 1.
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// Newton converged to the origin, which the phase rotation fixes: an equilibrium with the
    /// whole rotation group as isotropy, not a relative equilibrium with a frequency.
    #[error(
        "the solution is the origin (largest coordinate {size:.1e}), which the phase rotation \
         fixes: not a rotating {partition} state; try another guess"
    )]
    AtTheOrigin {
        /// The partition asked for.
        partition: String,
        /// The largest |coordinate| of the solution.
        size: f64,
    },
    /// A relative equilibrium needs the phase rotation.
    #[error("model `{0}` has no phase rotation, so it has no relative equilibria to solve for")]
    NoPhaseRotation(String),
}

/// An equilibrium f(x; p) = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The state.
    pub state: Vec<f64>,
    /// max |f(x)|.
    pub residual: f64,
}

impl Equilibrium {
    /// Newton from `guess`.
    pub fn solve(
        field: &dyn VectorField,
        p: &[f64],
        guess: &[f64],
        newton: &Newton,
    ) -> Result<Self, EquilibriumError> {
        check_length(field.dimension(), guess)?;
        let solution = newton.solve(guess, |x, g, jacobian| {
            field.eval(x, p, g)?;
            if let Some(j) = jacobian {
                field.jacobian(x, p, j)?;
            }
            Ok(())
        })?;
        Ok(Self {
            state: solution.z,
            residual: solution.residual,
        })
    }

    /// Eigenvalues of the Jacobian at the equilibrium.
    pub fn spectrum(
        &self,
        field: &dyn VectorField,
        p: &[f64],
    ) -> Result<Spectrum, EquilibriumError> {
        let n = field.dimension();
        let mut jacobian = DMatrix::zeros(n, n);
        field.jacobian(&self.state, p, &mut jacobian)?;
        Ok(Spectrum::new(eigenvalues(&jacobian)?))
    }
}

/// A relative equilibrium x(t) = e^{i omega t} x of a field with the phase rotation.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibrium {
    /// The state at t = 0 (the point of the group orbit nearest the guess).
    pub state: Vec<f64>,
    /// Its rotation frequency omega.
    pub frequency: f64,
    /// max |f(x) - omega T x|.
    pub residual: f64,
}

/// The matrix of the phase-rotation generator T on a model's state space.
pub fn rotation_generator(model: &dyn Model) -> DMatrix<f64> {
    phase_rotation::generator_matrix(model.layout())
}

impl RelativeEquilibrium {
    /// Newton on (x, omega) from `guess`; with no frequency guess, omega starts at the
    /// projection of f(guess) onto the group direction, <T x, f(x)> / |T x|^2.
    pub fn solve(
        model: &dyn Model,
        p: &[f64],
        guess: &[f64],
        frequency_guess: Option<f64>,
        newton: &Newton,
    ) -> Result<Self, EquilibriumError> {
        let n = model.dimension();
        check_length(n, guess)?;
        if !model.symmetry().has_phase_rotation() {
            return Err(EquilibriumError::NoPhaseRotation(model.info().name.clone()));
        }
        let layout = model.layout();
        // Cluster reductions are solved at every point of a scan: no heap temporaries.
        let mut tangent_at_guess = SmallVector::<16>::zeros(n);
        phase_rotation::generator(layout, guess, &mut tangent_at_guess);
        let omega = match frequency_guess {
            Some(omega) => omega,
            None => {
                let mut f = SmallVector::<16>::zeros(n);
                model.eval(guess, p, &mut f)?;
                let norm: f64 = tangent_at_guess.iter().map(|v| v * v).sum();
                if norm > 0.0 {
                    tangent_at_guess
                        .iter()
                        .zip(f.iter())
                        .map(|(a, b)| a * b)
                        .sum::<f64>()
                        / norm
                } else {
                    0.0
                }
            }
        };
        let mut z0 = SmallVector::<17>::zeros(n + 1);
        z0[..n].copy_from_slice(guess);
        z0[n] = omega;
        let mut jacobian_x: Option<DMatrix<f64>> = None;
        let mut tangent = SmallVector::<16>::zeros(n);
        let solution = newton.solve(&z0, |z, g, jacobian| {
            let (x, omega) = (&z[..n], z[n]);
            model.eval(x, p, &mut g[..n])?;
            phase_rotation::generator(layout, x, &mut tangent);
            for i in 0..n {
                g[i] -= omega * tangent[i];
            }
            g[n] = tangent_at_guess
                .iter()
                .zip(x)
                .zip(guess)
                .map(|((t, a), b)| t * (a - b))
                .sum();
            if let Some(j) = jacobian {
                let jacobian_x = jacobian_x.get_or_insert_with(|| DMatrix::zeros(n, n));
                model.jacobian(x, p, jacobian_x)?;
                phase_rotation::co_rotate(layout, omega, jacobian_x);
                for c in 0..n {
                    for r in 0..n {
                        j[(r, c)] = jacobian_x[(r, c)];
                    }
                    j[(c, n)] = -tangent[c];
                    j[(n, c)] = tangent_at_guess[c];
                }
                j[(n, n)] = 0.0;
            }
            Ok(())
        })?;
        let frequency = solution.z[n];
        let mut state = solution.z;
        state.truncate(n);
        Ok(Self {
            state,
            frequency,
            residual: solution.residual,
        })
    }

    /// Eigenvalues of the co-rotating Jacobian J - omega T (including the neutral 0).
    pub fn spectrum(&self, model: &dyn Model, p: &[f64]) -> Result<Spectrum, EquilibriumError> {
        let n = model.dimension();
        let mut jacobian = DMatrix::zeros(n, n);
        model.jacobian(&self.state, p, &mut jacobian)?;
        phase_rotation::co_rotate(model.layout(), self.frequency, &mut jacobian);
        Ok(Spectrum::new(eigenvalues(&jacobian)?))
    }
}

fn check_length(expected: usize, guess: &[f64]) -> Result<(), EquilibriumError> {
    if guess.len() == expected {
        Ok(())
    } else {
        Err(EquilibriumError::GuessLength {
            expected,
            found: guess.len(),
        })
    }
}
