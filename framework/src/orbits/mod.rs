//! Periodic and relative periodic orbits: orthogonal collocation, Floquet multipliers and the
//! continuation of orbit branches with their bifurcations.
//!
//! - [`CollocationMesh`] (`mesh.rs`): Gauss-Legendre collocation of degree m on N intervals of
//!   the rescaled period, as in AUTO-07p;
//! - [`PeriodicOrbitProblem`] (`problem.rs`): the collocation equations of an orbit of a
//!   cluster reduction, in the rest frame or co-rotating with the phase rotation (relative
//!   periodic orbits), with the period (and the frame's frequency) as unknowns and integral
//!   phase conditions;
//! - the condensed solution of the bordered collocation systems (`condensation.rs`) and the
//!   tangent and corrector on it (`corrector.rs`);
//! - [`monodromy`] and [`Multipliers`] (`floquet.rs`): the monodromy matrix condensed from the
//!   collocation of the variational equation, the multipliers with the trivial ones set
//!   apart, and the integrity multipliers of a periodic cluster state (the transverse stability
//!   of a time-dependent cluster);
//! - [`orbit_from_hopf`] (`hopf.rs`): the first orbit of the branch born at a Hopf point;
//! - [`orbit_from_period_doubling`] (`period_doubling.rs`): the first orbit of twice the period
//!   born at a period doubling;
//! - [`ShootingProblem`] (`shooting.rs`): the same orbits by multiple shooting (RK4 with the
//!   variational equations along each segment), for systems where collocation fits poorly,
//!   with the monodromy as the product of the segments' transition matrices;
//! - [`continue_orbits`] (`branch.rs`): the branch of orbits on the framework's
//!   pseudo-arclength engine, with folds of cycles (LPC), period doublings (PD), branch
//!   points of cycles (BPC), Neimark-Sacker points (NS) and transverse points of periodic cluster states (T) detected
//!   and located.

mod branch;
mod condensation;
mod corrector;
mod floquet;
mod hopf;
mod mesh;
mod period_doubling;
mod problem;
mod shooting;

pub use branch::{
    continue_orbits, OrbitBranch, OrbitOptions, OrbitPoint, OrbitSpecialKind, OrbitSpecialPoint,
    OrbitStop,
};
pub use floquet::{monodromy, propagate, FloquetError, Multipliers};
pub use hopf::orbit_from_hopf;
pub use mesh::{CollocationMesh, MeshError};
pub use period_doubling::orbit_from_period_doubling;
pub use problem::PeriodicOrbitProblem;
pub use shooting::{ShootingProblem, ShootingStop, ShotOrbit};

use crate::continuation::arclength::CurveEquations;
use crate::continuation::ContinuationError;
use crate::model::FieldError;

/// Why an orbit computation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// The field could not be evaluated on the orbit.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// The multipliers could not be computed.
    #[error(transparent)]
    Floquet(#[from] FloquetError),
    /// The mesh is unusable.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The continuation could not go on (a singular bordered matrix, bad options).
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    /// Newton's method did not converge onto an orbit from the guess.
    #[error(
        "no periodic orbit found near the guess at parameter {lambda} (Newton did not converge)"
    )]
    NotConverged {
        /// The parameter held.
        lambda: f64,
    },
    /// No orbit could be started at the period doubling.
    #[error("no period-doubled orbit could be started at {lambda}: {reason}")]
    PeriodDoublingStart {
        /// The parameter of the period doubling.
        lambda: f64,
        /// What failed.
        reason: String,
    },
    /// The shooting discretisation cannot work with these settings.
    #[error("{0}")]
    Shooting(String),
    /// No orbit could be started at the Hopf point.
    #[error("no periodic orbit could be started at the Hopf point at {lambda}: {reason}")]
    HopfStart {
        /// The parameter of the Hopf point.
        lambda: f64,
        /// What failed.
        reason: String,
    },
}

/// Outputs write the failure as its message.
impl serde::Serialize for OrbitError {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// The orbit of `problem` at the parameter of `guess` nearest to `guess` (z as
/// [`PeriodicOrbitProblem::pack`] builds it), by Newton's method on the collocation equations
/// with the parameter held; the phase conditions' reference is moved to the guess first.
pub fn solve_orbit(
    problem: &mut PeriodicOrbitProblem<'_>,
    guess: &[f64],
    tolerance: f64,
) -> Result<Vec<f64>, OrbitError> {
    problem.set_reference(guess);
    let mut hold = vec![0.0; guess.len()];
    hold[guess.len() - 1] = 1.0;
    let (z, _) =
        problem
            .correct(guess, &hold, tolerance, false)
            .ok_or(OrbitError::NotConverged {
                lambda: guess[guess.len() - 1],
            })?;
    problem.set_reference(&z);
    Ok(z)
}
