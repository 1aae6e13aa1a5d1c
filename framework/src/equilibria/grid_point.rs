//! A cluster state at one point of a parameter grid, solved from the guesses a sweep has.
//!
//! A sweep over a grid knows, at each point, the guess it started from (the model's closed
//! form for a named state, or one explicit guess) and the solution at a neighbouring point.
//! [`GridPointSolver::solve`] tries them in a fixed order, then seeded random guesses, and
//! accepts a solution only if it is the state asked for: its clusters stay apart (it is not a
//! state of larger isotropy), it did not jump away from its guess (Newton did not land on
//! another branch), and it keeps the symmetry type of the guess (which clusters are related by
//! a group element; an asymmetric branch running into a pitchfork with a more symmetric state
//! would otherwise be followed onto that state).

use super::{related_clusters, ClusterState, EquilibriumError, Newton, DEFAULT_TOLERANCE};
use crate::model::{ClusterGuess, Model};
use crate::random::Random;
use crate::reduce::{ClusterField, ReductionError};
use crate::tolerance::{LARGEST_JUMP, RELATED};

/// Where a sweep's start guess comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum StartGuess {
    /// The model's named state, asked for again at every point (its closed form, where the
    /// model has one), with an optional frequency guess replacing the model's.
    Named {
        /// The state's name.
        name: String,
        /// A frequency guess to use instead of the model's.
        frequency: Option<f64>,
    },
    /// One partition and guess for every point.
    Explicit(ClusterGuess),
}

/// Solves for the state of a sweep at one grid point.
pub struct GridPointSolver<'m> {
    /// The model.
    pub model: &'m dyn Model,
    /// The start guess.
    pub start: StartGuess,
    /// Newton's options (a sweep keeps the iteration limit low: neighbouring points are close).
    pub newton: Newton,
    /// Seeded random guesses to try where every other guess fails.
    pub multistart: usize,
}

/// The state found at a grid point, with its unstable directions (system-orbit, integrity) or
/// why they could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// The state.
    pub state: ClusterState,
    /// Unstable system-orbit and integrity directions.
    pub unstable: Result<(usize, usize), EquilibriumError>,
}

/// Why a grid point has no state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Absence {
    /// The model has no guess for its named state here (it does not exist here), or there is
    /// neither a guess nor a neighbour to start from.
    #[error("no guess for the state here")]
    NoGuess,
    /// The partition does not give a reduction of this model.
    #[error(transparent)]
    Reduction(#[from] ReductionError),
    /// No guess led Newton to an acceptable solution.
    #[error("no guess converged to the state")]
    NotFound,
}

impl GridPointSolver<'_> {
    /// max |a - b| relative to 1 + max |b|.
    fn distance(a: &[f64], b: &[f64]) -> f64 {
        let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / scale
    }

    /// The state at parameters `p`, from the start guess and the solution at a neighbouring
    /// point. For a named state the model's guess comes first and the neighbour second, and
    /// where the model has no guess the state is taken not to exist (carrying a neighbour's
    /// solution there would only find some other state, another root say); for an explicit
    /// guess the neighbour comes first. Then `multistart` random guesses from `rng`.
    ///
    /// `field` caches the reduction between calls; it is rebuilt only when the partition
    /// changes.
    pub fn solve<'f>(
        &'f self,
        p: &[f64],
        neighbour: Option<&ClusterState>,
        rng: &mut Random,
        field: &mut Option<ClusterField<'f>>,
    ) -> Result<GridPoint, Absence> {
        let (start, named) = match &self.start {
            StartGuess::Named { name, frequency } => (
                self.model.named_state(name, p).ok().map(|mut guess| {
                    guess.frequency = frequency.or(guess.frequency);
                    guess
                }),
                true,
            ),
            StartGuess::Explicit(guess) => (Some(guess.clone()), false),
        };
        let partition = neighbour
            .map(|c| &c.partition)
            .or(start.as_ref().map(|s| &s.partition))
            .ok_or(Absence::NoGuess)?;
        if field.as_ref().is_none_or(|f| f.partition() != partition) {
            *field = Some(ClusterField::new(self.model, partition.clone())?);
        }
        let field = field.as_ref().expect("just filled");
        // A guess that already solves the equations comes back unchanged (Newton takes no
        // step, as at every point of a named state's closed form): it cannot have jumped or
        // changed its symmetry type.
        // (A solve that merged clusters is an error: `ClusterState::solve_reduced` refuses it.)
        let accept = |state: &ClusterState, from: &[f64]| {
            state.clusters == from
                || Self::distance(&state.clusters, from) < LARGEST_JUMP
                    && state.related_clusters(self.model, RELATED)
                        == related_clusters(self.model, state.partition.sizes(), from, RELATED)
        };
        let start_candidate = start.as_ref().map(|s| (s.clusters.as_slice(), s.frequency));
        let neighbour_candidate = neighbour.map(|c| (c.clusters.as_slice(), c.frequency));
        let candidates = if named {
            if start_candidate.is_none() {
                return Err(Absence::NoGuess);
            }
            [start_candidate, neighbour_candidate]
        } else {
            [neighbour_candidate, start_candidate]
        };
        let mut found = None;
        for (guess, frequency) in candidates.into_iter().flatten() {
            if let Ok(state) = ClusterState::solve_reduced(field, guess, frequency, p, &self.newton)
            {
                if accept(&state, guess) {
                    found = Some(state);
                    break;
                }
            }
        }
        for _ in 0..self.multistart {
            if found.is_some() {
                break;
            }
            let guess: Vec<f64> = (0..field.dimension())
                .map(|_| rng.uniform_in(-1.5, 1.5))
                .collect();
            if let Ok(state) = ClusterState::solve_reduced(field, &guess, None, p, &self.newton) {
                found = Some(state);
            }
        }
        let state = found.ok_or(Absence::NotFound)?;
        Ok(GridPoint {
            unstable: state.unstable_counts(field, p, DEFAULT_TOLERANCE),
            state,
        })
    }
}

use crate::model::VectorField as _;
