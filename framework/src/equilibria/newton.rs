//! Damped Newton iteration for square nonlinear systems G(z) = 0.

use crate::linalg::{DMatrix, LuFactorization, SmallVector};

/// Systems up to this size keep Newton's vectors on the stack (reduced fields, scans).
const INLINE: usize = 16;
use crate::model::FieldError;

/// Options of the damped Newton method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newton {
    /// Converged when max |G_i(z)| is below this.
    pub tolerance: f64,
    /// Most iterations before giving up.
    pub max_iterations: usize,
    /// Smallest damping factor of the backtracking line search.
    pub min_damping: f64,
    /// Keep the factored Jacobian from one iteration to the next while the residual at least
    /// halves per step (the chord method), refreshing it when convergence slows. For correctors
    /// started from a good prediction, where the Jacobian hardly changes over the iteration,
    /// this saves most Jacobian evaluations; off by default.
    pub reuse_jacobian: bool,
}

impl Default for Newton {
    fn default() -> Self {
        Self {
            tolerance: 1e-11,
            max_iterations: 60,
            min_damping: 1.0 / 1024.0,
            reuse_jacobian: false,
        }
    }
}

/// Why Newton's method stopped without a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewtonError {
    /// The iteration limit was reached.
    #[error("Newton did not converge in {iterations} iterations (residual {residual:e})")]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// max |G| at the last iterate.
        residual: f64,
    },
    /// The Jacobian was singular.
    #[error("Newton: singular Jacobian after {iterations} iterations (residual {residual:e})")]
    Singular {
        /// Iterations done.
        iterations: usize,
        /// max |G| at the last iterate.
        residual: f64,
    },
    /// No damped step reduced the residual.
    #[error(
        "Newton stalled after {iterations} iterations: no step reduces the residual {residual:e}"
    )]
    Stalled {
        /// Iterations done.
        iterations: usize,
        /// max |G| at the last iterate.
        residual: f64,
    },
    /// The system could not be evaluated.
    #[error("Newton: {0}")]
    Field(#[from] FieldError),
}

/// A converged Newton iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonSolution {
    /// The solution z.
    pub z: Vec<f64>,
    /// max |G(z)|.
    pub residual: f64,
    /// Iterations used.
    pub iterations: usize,
}

fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// A square system G(z) = 0 that factors its own Jacobian: Newton asks for residuals, for a
/// factorization of dG/dz at an iterate, and for solves with the last one. Dense systems use
/// LU ([`Newton::solve`]); periodic orbits condense their collocation blocks.
pub(crate) trait NewtonSystem {
    /// G(z) into `g`.
    fn residual(&mut self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError>;
    /// Factors dG/dz at z for the solves that follow; false where it is singular. `g` holds
    /// G(z); a system that evaluates G with its Jacobian may write it again.
    fn factor(&mut self, z: &[f64], g: &mut [f64]) -> Result<bool, FieldError>;
    /// Overwrites `b` with (dG/dz)^-1 b, by the last factorization.
    fn solve_in_place(&self, b: &mut [f64]);
}

/// A closure writing G(z) and, when asked, the dense dG/dz, with its LU workspace.
struct DenseSystem<S> {
    system: S,
    lu: Option<LuFactorization>,
}

impl<S> NewtonSystem for DenseSystem<S>
where
    S: FnMut(&[f64], &mut [f64], Option<&mut DMatrix<f64>>) -> Result<(), FieldError>,
{
    fn residual(&mut self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        (self.system)(z, g, None)
    }

    fn factor(&mut self, z: &[f64], g: &mut [f64]) -> Result<bool, FieldError> {
        let n = z.len();
        let lu = self.lu.get_or_insert_with(|| LuFactorization::new(n));
        (self.system)(z, g, Some(lu.matrix_mut()))?;
        Ok(lu.factor().is_ok())
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        self.lu
            .as_ref()
            .expect("factored before solving")
            .solve_in_place(b);
    }
}

impl Newton {
    /// Solves G(z) = 0 from `z0`. `system(z, g, jacobian)` writes G(z) into `g` and, when
    /// `jacobian` is `Some`, dG/dz into it.
    pub fn solve<S>(&self, z0: &[f64], system: S) -> Result<NewtonSolution, NewtonError>
    where
        S: FnMut(&[f64], &mut [f64], Option<&mut DMatrix<f64>>) -> Result<(), FieldError>,
    {
        self.solve_system(z0, &mut DenseSystem { system, lu: None })
    }

    /// Solves G(z) = 0 from `z0` for a system that factors its own Jacobian.
    pub(crate) fn solve_system<S: NewtonSystem>(
        &self,
        z0: &[f64],
        system: &mut S,
    ) -> Result<NewtonSolution, NewtonError> {
        let n = z0.len();
        let converged = |residual: f64| residual.is_finite() && residual <= self.tolerance;
        let solution = |z: &[f64], residual, iterations| NewtonSolution {
            z: z.to_vec(),
            residual,
            iterations,
        };
        let mut z = SmallVector::<INLINE>::from_slice(z0);
        let mut g = SmallVector::<INLINE>::zeros(n);
        system.residual(&z, &mut g)?;
        let mut residual = max_norm(&g);
        if converged(residual) {
            // The guess solves the system (a closed form, say): no step, nothing to set up.
            return Ok(solution(&z, residual, 0));
        }
        let mut trial = SmallVector::<INLINE>::zeros(n);
        let mut g_trial = SmallVector::<INLINE>::zeros(n);
        let mut step = SmallVector::<INLINE>::zeros(n);
        // Whether the system holds a factored Jacobian that may be used again.
        let mut factored = false;
        for iteration in 0..self.max_iterations {
            if converged(residual) {
                return Ok(solution(&z, residual, iteration));
            }
            let fresh = !factored;
            if fresh {
                if !system.factor(&z, &mut g)? {
                    return Err(NewtonError::Singular {
                        iterations: iteration,
                        residual,
                    });
                }
                factored = self.reuse_jacobian;
            }
            step.copy_from_slice(&g);
            system.solve_in_place(&mut step);
            let mut damping = 1.0;
            loop {
                for i in 0..n {
                    trial[i] = z[i] - damping * step[i];
                }
                let evaluated = system.residual(&trial, &mut g_trial);
                let trial_residual = match evaluated {
                    Ok(()) => max_norm(&g_trial),
                    Err(FieldError::Domain(_)) => f64::INFINITY,
                    Err(e) => return Err(e.into()),
                };
                let contracting =
                    trial_residual <= 0.5 * residual || trial_residual <= self.tolerance;
                if !fresh && !contracting {
                    // The reused Jacobian no longer contracts well: refresh it and retry.
                    factored = false;
                    break;
                }
                // Accept full steps freely near convergence (quadratic phase); otherwise
                // require a decrease.
                if trial_residual.is_finite()
                    && (trial_residual < residual
                        || (damping == 1.0 && trial_residual < 10.0 * self.tolerance))
                {
                    std::mem::swap(&mut z, &mut trial);
                    std::mem::swap(&mut g, &mut g_trial);
                    residual = trial_residual;
                    break;
                }
                damping *= 0.5;
                if damping < self.min_damping {
                    return Err(NewtonError::Stalled {
                        iterations: iteration,
                        residual,
                    });
                }
            }
        }
        if converged(residual) {
            return Ok(solution(&z, residual, self.max_iterations));
        }
        Err(NewtonError::NotConverged {
            iterations: self.max_iterations,
            residual,
        })
    }
}
