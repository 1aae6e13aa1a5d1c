//! Newton-Krylov for relative equilibria of large fields, with any number of frozen
//! continuous symmetries.
//!
//! Unknowns z = (x, omega_1, ..., omega_k); equations
//!
//! ```text
//! G(z) = ( f(x) - sum_j omega_j T_j x ,  <T_j x_0, x - x_0> for j = 1..k )
//! ```
//!
//! where x_0 is the guess: one phase condition per generator fixes the point on the group
//! orbit. Each Newton step solves G'(z) dz = -G(z) by right-preconditioned GMRES on the
//! bordered operator
//!
//! ```text
//! G'(z) (v, dw) = ( J v - sum_j omega_j T_j v - sum_j dw_j T_j x ,  <T_j x_0, v> ),
//! ```
//!
//! with J v from [`JacobianOperator`] (analytic where the model has it, else one evaluation
//! per product) and the model's preconditioner of J - sum_j omega_j T_j on the state block.
//! The inner tolerance follows the outer residual (an inexact Newton method with forcing
//! term eta = min(1e-2, |G|), kept above 1e-12 and above what the last step needs,
//! tolerance / (10 |G|_2)), so convergence stays superlinear while early and final steps
//! cost few products. Steps are damped by backtracking on |G|.

use nalgebra::Complex;

use super::Newton;
use crate::linalg::{
    axpy, dot, max_norm, norm, Gmres, Identity, JacobianOperator, KrylovError, LinearOperator,
    Preconditioner,
};
use crate::model::{FieldError, Model};
use crate::symmetry::Generator;

/// Newton-Krylov: [`Newton`]'s options for the outer iteration, [`Gmres`] for the inner one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NewtonKrylov {
    /// Outer tolerance (max |G_i|), iteration limit and smallest damping.
    pub newton: Newton,
    /// The inner solver; its tolerance is replaced at each step by the forcing term.
    pub linear: Gmres,
}

/// A relative equilibrium found by Newton-Krylov.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibriumSolution {
    /// The state x.
    pub state: Vec<f64>,
    /// omega_j per frozen generator, in the order given.
    pub frequencies: Vec<f64>,
    /// max |G(z)| at the solution.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Operator products of all inner solves.
    pub products: usize,
}

/// Why Newton-Krylov stopped without a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewtonKrylovError {
    /// The outer iteration limit was reached.
    #[error("Newton-Krylov did not converge in {iterations} iterations (residual {residual:e})")]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// max |G| at the last iterate.
        residual: f64,
    },
    /// No damped step reduced the residual.
    #[error("Newton-Krylov stalled after {iterations} iterations at residual {residual:e}")]
    Stalled {
        /// Iterations done.
        iterations: usize,
        /// max |G| at the last iterate.
        residual: f64,
    },
    /// The guess has another number of rates than there are generators.
    #[error("{rates} rate guesses for {generators} frozen generators")]
    RateCount {
        /// Rates given.
        rates: usize,
        /// Generators frozen.
        generators: usize,
    },
    /// G is NaN or infinite at the guess: the field cannot be evaluated there.
    #[error("Newton-Krylov: the residual at the guess is not finite")]
    NonFiniteGuess,
    /// The inner linear solve failed.
    #[error("Newton-Krylov, iteration {iteration}: {source}")]
    Linear {
        /// The outer iteration.
        iteration: usize,
        /// What GMRES reported.
        source: KrylovError,
    },
    /// The field could not be evaluated.
    #[error(transparent)]
    Field(#[from] FieldError),
}

/// G'(z) of the relative-equilibrium system, matrix-free; with a parameter column and a
/// border row, the square system of a point of a branch (see
/// [`continuation::relative_equilibria`](crate::continuation)):
///
/// ```text
/// (v, dw, dl) -> ( J v - sum_j omega_j T_j v - sum_j dw_j T_j x + f_l dl ,  <T_j x_0, v> ,
///                  border . (v, dw, dl) )
/// ```
pub(crate) struct Bordered<'a, M: Model + ?Sized> {
    jacobian: JacobianOperator<'a, M>,
    tangents: Vec<Vec<f64>>,
    conditions: &'a [Vec<f64>],
    parameter: Option<(Vec<f64>, &'a [f64])>,
}

impl<'a, M: Model + ?Sized> Bordered<'a, M> {
    /// G'(z) at z = (x, omega) for the frozen `generators` and phase-condition rows
    /// `conditions`.
    pub(crate) fn new(
        model: &'a M,
        x: &'a [f64],
        p: &'a [f64],
        generators: &'a [Generator],
        omega: &[f64],
        conditions: &'a [Vec<f64>],
    ) -> Result<Self, FieldError> {
        Ok(Self {
            jacobian: co_rotating_jacobian(model, x, p, generators, omega)?,
            tangents: tangents(model, generators, x),
            conditions,
            parameter: None,
        })
    }

    /// Adds the column `derivative` = df/dl of a parameter and the row `border` (of length
    /// n + k + 1): the square system of a branch point.
    pub(crate) fn with_parameter(mut self, derivative: Vec<f64>, border: &'a [f64]) -> Self {
        self.parameter = Some((derivative, border));
        self
    }
}

impl<M: Model + ?Sized> LinearOperator for Bordered<'_, M> {
    fn dimension(&self) -> usize {
        self.jacobian.dimension() + self.tangents.len() + usize::from(self.parameter.is_some())
    }

    fn apply(&self, v: &[f64], out: &mut [f64]) -> Result<(), KrylovError> {
        let n = self.jacobian.dimension();
        let k = self.tangents.len();
        let (state, rest) = v.split_at(n);
        let (out_state, out_rest) = out.split_at_mut(n);
        self.jacobian.apply(state, out_state)?;
        for ((dw, tangent), (condition, o)) in rest[..k]
            .iter()
            .zip(&self.tangents)
            .zip(self.conditions.iter().zip(out_rest.iter_mut()))
        {
            axpy(-dw, tangent, out_state);
            *o = dot(condition, state);
        }
        if let Some((derivative, border)) = &self.parameter {
            axpy(rest[k], derivative, out_state);
            out_rest[k] = dot(border, v);
        }
        Ok(())
    }
}

/// A square system F(z) = 0 for [`NewtonKrylov::solve_system`]: its residual, and the
/// preconditioned GMRES solve of its linearisation at z.
pub(crate) trait KrylovSystem {
    /// The number of unknowns (and equations).
    fn size(&self) -> usize;
    /// F(z).
    fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError>;
    /// Solves F'(z) dz = rhs with `gmres` into `out`; returns the operator products spent.
    fn solve_linear(
        &self,
        z: &[f64],
        rhs: &[f64],
        gmres: &Gmres,
        out: &mut [f64],
    ) -> Result<usize, KrylovError>;
}

/// Solves `operator` y = rhs by GMRES right-preconditioned with the model's preconditioner of
/// J - shift on the first n unknowns (the identity on the rest, and everywhere when the model
/// has none); returns the products spent.
#[allow(clippy::too_many_arguments)]
pub(crate) fn bordered_solve<M: Model + ?Sized, A: LinearOperator + ?Sized>(
    model: &M,
    x: &[f64],
    p: &[f64],
    shift: Complex<f64>,
    operator: &A,
    gmres: &Gmres,
    rhs: &[f64],
    out: &mut [f64],
) -> Result<usize, KrylovError> {
    let n = model.dimension();
    let solved = match model.preconditioner(x, p, shift) {
        Some(state) => gmres.solve(operator, &BorderedPreconditioner { state, n }, rhs, out),
        None => gmres.solve(operator, &Identity, rhs, out),
    }?;
    Ok(solved.iterations)
}

/// The relative-equilibrium system G(z) = 0 of the module docs.
struct RelativeEquilibriumSystem<'a, M: Model + ?Sized> {
    model: &'a M,
    p: &'a [f64],
    generators: &'a [Generator],
    conditions: Vec<Vec<f64>>,
    guess: &'a [f64],
}

impl<M: Model + ?Sized> KrylovSystem for RelativeEquilibriumSystem<'_, M> {
    fn size(&self) -> usize {
        self.model.dimension() + self.generators.len()
    }

    fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        relative_equilibrium_residual(
            self.model,
            self.p,
            self.generators,
            &self.conditions,
            self.guess,
            z,
            out,
        )
    }

    fn solve_linear(
        &self,
        z: &[f64],
        rhs: &[f64],
        gmres: &Gmres,
        out: &mut [f64],
    ) -> Result<usize, KrylovError> {
        let (x, omega) = z.split_at(self.model.dimension());
        let operator = Bordered::new(
            self.model,
            x,
            self.p,
            self.generators,
            omega,
            &self.conditions,
        )?;
        let shift = frame_shift(self.generators, omega, 0.0);
        bordered_solve(self.model, x, self.p, shift, &operator, gmres, rhs, out)
    }
}

/// G(z) = (f(x) - sum_j omega_j T_j x, <c_j, x - x_0>) at z = (x, omega): the first n + k
/// equations of a relative equilibrium with phase-condition rows c_j about `anchor` x_0.
pub(crate) fn relative_equilibrium_residual<M: Model + ?Sized>(
    model: &M,
    p: &[f64],
    generators: &[Generator],
    conditions: &[Vec<f64>],
    anchor: &[f64],
    z: &[f64],
    out: &mut [f64],
) -> Result<(), FieldError> {
    let n = model.dimension();
    let layout = model.layout();
    let (x, omega) = z.split_at(n);
    let (state, phase) = out.split_at_mut(n);
    model.eval(x, p, state)?;
    let mut tangent = vec![0.0; n];
    for ((g, w), (condition, o)) in generators
        .iter()
        .zip(omega)
        .zip(conditions.iter().zip(phase))
    {
        g.apply(layout, x, &mut tangent);
        axpy(-w, &tangent, state);
        *o = x
            .iter()
            .zip(anchor)
            .zip(condition)
            .map(|((x, x0), c)| c * (x - x0))
            .sum();
    }
    Ok(())
}

/// The model's preconditioner on the state block, the identity on the frequencies.
struct BorderedPreconditioner<P> {
    state: P,
    n: usize,
}

impl<P: Preconditioner> Preconditioner for BorderedPreconditioner<P> {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        self.state.apply(&r[..self.n], &mut out[..self.n]);
        out[self.n..].copy_from_slice(&r[self.n..]);
    }
}

/// Where [`NewtonKrylov::solve_system`] ended.
#[derive(Debug)]
pub(crate) struct KrylovIterate {
    pub z: Vec<f64>,
    pub residual: f64,
    pub iterations: usize,
    pub products: usize,
}

impl NewtonKrylov {
    /// Damped inexact Newton on `system` from `z`: each step solves F'(z) dz = -F(z) to the
    /// forcing tolerance min(1e-2, |F|) (kept above 1e-12) and is halved until |F| decreases.
    pub(crate) fn solve_system<S: KrylovSystem + ?Sized>(
        &self,
        system: &S,
        mut z: Vec<f64>,
    ) -> Result<KrylovIterate, NewtonKrylovError> {
        let size = system.size();
        let mut g = vec![0.0; size];
        system.residual(&z, &mut g)?;
        let mut residual = max_norm(&g);
        if !residual.is_finite() {
            return Err(NewtonKrylovError::NonFiniteGuess);
        }
        let mut products = 0;
        let mut trial = vec![0.0; size];
        let mut g_trial = vec![0.0; size];
        for iteration in 0..self.newton.max_iterations {
            if residual <= self.newton.tolerance {
                return Ok(KrylovIterate {
                    z,
                    residual,
                    iterations: iteration,
                    products,
                });
            }
            // Forcing: eta = |F| (quadratic convergence) far from the solution, but never a
            // tighter solve than the step needs to end within a tenth of the tolerance,
            // eta |F|_2 = tolerance / 10: asking GMRES for 1e-10 relative at |F| = 1e-10 buys
            // nothing and fails on an ill-conditioned pattern.
            let sufficient = 0.1 * self.newton.tolerance / norm(&g);
            let inner = self
                .linear
                .with_tolerance(residual.max(sufficient).clamp(1e-12, 1e-2))
                .map_err(|source| NewtonKrylovError::Linear { iteration, source })?;
            let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
            let mut step = vec![0.0; size];
            products += system
                .solve_linear(&z, &rhs, &inner, &mut step)
                .map_err(|source| NewtonKrylovError::Linear { iteration, source })?;
            // Backtracking on the Euclidean norm of F.
            let current = norm(&g);
            let mut damping = 1.0;
            loop {
                for ((t, z), s) in trial.iter_mut().zip(&z).zip(&step) {
                    *t = z + damping * s;
                }
                let accepted = system.residual(&trial, &mut g_trial).is_ok()
                    && norm(&g_trial) < (1.0 - 1e-4 * damping) * current;
                if accepted {
                    break;
                }
                damping /= 2.0;
                if damping < self.newton.min_damping {
                    return Err(NewtonKrylovError::Stalled {
                        iterations: iteration,
                        residual,
                    });
                }
            }
            std::mem::swap(&mut z, &mut trial);
            std::mem::swap(&mut g, &mut g_trial);
            residual = max_norm(&g);
        }
        if residual <= self.newton.tolerance {
            return Ok(KrylovIterate {
                z,
                residual,
                iterations: self.newton.max_iterations,
                products,
            });
        }
        Err(NewtonKrylovError::NotConverged {
            iterations: self.newton.max_iterations,
            residual,
        })
    }

    /// Solves f(x) - sum_j omega_j T_j x = 0 for the `generators` (usually
    /// `model.symmetry().generators()`, or a subset of them) from the guess (x_0, omega_0).
    pub fn solve_relative_equilibrium<M: Model + ?Sized>(
        &self,
        model: &M,
        p: &[f64],
        generators: &[Generator],
        guess: &[f64],
        frequencies: &[f64],
    ) -> Result<RelativeEquilibriumSolution, NewtonKrylovError> {
        if frequencies.len() != generators.len() {
            return Err(NewtonKrylovError::RateCount {
                rates: frequencies.len(),
                generators: generators.len(),
            });
        }
        let n = model.dimension();
        let system = RelativeEquilibriumSystem {
            model,
            p,
            generators,
            conditions: tangents(model, generators, guess),
            guess,
        };
        let z: Vec<f64> = guess.iter().chain(frequencies).copied().collect();
        let end = self.solve_system(&system, z)?;
        Ok(RelativeEquilibriumSolution {
            state: end.z[..n].to_vec(),
            frequencies: end.z[n..].to_vec(),
            residual: end.residual,
            iterations: end.iterations,
            products: end.products,
        })
    }
}

/// J - sum_j omega_j T_j at (x; p): the Jacobian in the frame moving with the generators.
pub(crate) fn co_rotating_jacobian<'a, M: Model + ?Sized>(
    model: &'a M,
    x: &'a [f64],
    p: &'a [f64],
    generators: &'a [Generator],
    frequencies: &[f64],
) -> Result<JacobianOperator<'a, M>, FieldError> {
    let layout = model.layout();
    let mut jacobian = JacobianOperator::new(model, x, p)?;
    for (g, &omega) in generators.iter().zip(frequencies) {
        jacobian = jacobian.co_moving(omega, move |v: &[f64], out: &mut [f64]| {
            g.apply(layout, v, out)
        });
    }
    Ok(jacobian)
}

/// T_j x for each generator: the neutral modes of a relative equilibrium at x.
pub(crate) fn tangents<M: Model + ?Sized>(
    model: &M,
    generators: &[Generator],
    x: &[f64],
) -> Vec<Vec<f64>> {
    generators
        .iter()
        .map(|g| {
            let mut t = vec![0.0; x.len()];
            g.apply(model.layout(), x, &mut t);
            t
        })
        .collect()
}

/// `base` plus the complex shifts of the generators that act as one (see
/// [`Generator::frame_shift`]): the shift a model's preconditioner is asked for.
pub(crate) fn frame_shift(
    generators: &[Generator],
    frequencies: &[f64],
    base: f64,
) -> Complex<f64> {
    generators
        .iter()
        .zip(frequencies)
        .filter_map(|(g, &omega)| g.frame_shift(omega))
        .fold(Complex::new(base, 0.0), |a, b| a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parameter_adds_one_column_and_one_border_row_to_the_bordered_operator() {
        use crate::model::VectorField;
        use crate::testing::models::StuartLandauRing;
        let ring = StuartLandauRing::new(4);
        let p = [1.0, 0.5, 0.4];
        let (x, omega) = ring.plane_wave(0, &p);
        let generators = ring.symmetry().generators();
        let (n, k) = (ring.dimension(), generators.len());
        assert_eq!(k, 1, "the ring's one continuous generator, its phase");
        let conditions = vec![vec![0.25; n]];
        let plain = Bordered::new(&ring, &x, &p, &generators, &[omega], &conditions).unwrap();
        assert_eq!(plain.dimension(), n + k);
        // The parameter's column df/dl and the border row, told apart by their entries.
        let derivative: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let border: Vec<f64> = (0..=n + k).map(|i| 0.5 * i as f64).collect();
        let bordered = plain.with_parameter(derivative.clone(), &border);
        assert_eq!(bordered.dimension(), n + k + 1);
        // The unit vector of the parameter: the state rows get the column, the phase row
        // nothing (it reads the state only), the border row its last entry.
        let mut unit = vec![0.0; n + k + 1];
        unit[n + k] = 1.0;
        let mut out = vec![f64::NAN; n + k + 1];
        bordered.apply(&unit, &mut out).unwrap();
        assert_eq!(&out[..n], derivative.as_slice());
        assert_eq!(out[n], 0.0);
        assert_eq!(out[n + k], border[n + k]);
    }

    /// F(z) = atan(z), component by component, with exact linear solves (one product each),
    /// or with solves of the wrong sign. Full Newton steps on atan diverge from |z| > 1.39.
    struct Arctangent {
        wrong_sign: bool,
    }

    impl KrylovSystem for Arctangent {
        fn size(&self) -> usize {
            2
        }

        fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
            for (o, z) in out.iter_mut().zip(z) {
                *o = z.atan();
            }
            Ok(())
        }

        fn solve_linear(
            &self,
            z: &[f64],
            rhs: &[f64],
            _gmres: &Gmres,
            out: &mut [f64],
        ) -> Result<usize, KrylovError> {
            let sign = if self.wrong_sign { -1.0 } else { 1.0 };
            for ((o, z), r) in out.iter_mut().zip(z).zip(rhs) {
                *o = sign * r * (1.0 + z * z);
            }
            Ok(1)
        }
    }

    #[test]
    fn damped_steps_converge_from_where_full_newton_steps_diverge() {
        let solver = NewtonKrylov::default();
        let end = solver
            .solve_system(&Arctangent { wrong_sign: false }, vec![3.0, -2.0])
            .unwrap();
        assert!(end.z.iter().all(|z| z.abs() < 1e-11), "{:?}", end.z);
        assert!(end.residual <= solver.newton.tolerance);
        // One exact solve, so one product, per iteration; full steps from 3 overshoot to
        // -9.5, so the damped iteration needs several.
        assert_eq!(end.products, end.iterations);
        assert!((4..=20).contains(&end.iterations), "{}", end.iterations);
        // Undamped (the smallest damping 1), the same start diverges.
        let mut undamped = NewtonKrylov::default();
        undamped.newton.min_damping = 1.0;
        assert!(matches!(
            undamped.solve_system(&Arctangent { wrong_sign: false }, vec![3.0, -2.0]),
            Err(NewtonKrylovError::Stalled { iterations: 0, .. })
        ));
    }

    #[test]
    fn steps_that_never_lower_the_residual_stall_and_say_where() {
        let stalled = NewtonKrylov::default()
            .solve_system(&Arctangent { wrong_sign: true }, vec![0.5, 0.25])
            .unwrap_err();
        assert_eq!(
            stalled,
            NewtonKrylovError::Stalled {
                iterations: 0,
                residual: 0.5_f64.atan()
            }
        );
        assert_eq!(
            NewtonKrylov::default()
                .solve_system(&Arctangent { wrong_sign: false }, vec![f64::NAN, 0.0])
                .unwrap_err(),
            NewtonKrylovError::NonFiniteGuess
        );
    }

    /// F(z) = z with a linear solve that returns `0` times the Newton step -z: with 0 every
    /// trial point is z itself; with c the trial at damping d is (1 - d c) z.
    struct ScaledStep(f64);

    impl KrylovSystem for ScaledStep {
        fn size(&self) -> usize {
            2
        }

        fn residual(&self, z: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
            out.copy_from_slice(z);
            Ok(())
        }

        fn solve_linear(
            &self,
            _z: &[f64],
            rhs: &[f64],
            _gmres: &Gmres,
            out: &mut [f64],
        ) -> Result<usize, KrylovError> {
            for (o, r) in out.iter_mut().zip(rhs) {
                *o = self.0 * r;
            }
            Ok(1)
        }
    }

    #[test]
    fn a_step_that_leaves_the_residual_as_it_was_is_not_accepted() {
        // Sufficient decrease asks |F| < (1 - 1e-4 damping) |F|: an unchanged residual fails
        // it at every damping, so the solve stalls at once instead of repeating the same point.
        assert_eq!(
            NewtonKrylov::default()
                .solve_system(&ScaledStep(0.0), vec![1.0, -0.5])
                .unwrap_err(),
            NewtonKrylovError::Stalled {
                iterations: 0,
                residual: 1.0
            }
        );
    }

    #[test]
    fn the_sufficient_decrease_asked_of_a_damped_step_shrinks_with_its_damping() {
        // Steps of 3.9997 times Newton's on F(z) = z: the full step triples |F|, half of it
        // leaves 0.99985 |F|, which passes 1 - 1e-4 x 0.5 = 0.99995 (a decrease asked in
        // proportion to the damping) though not 1 - 2e-4. One iteration shows which was taken.
        let mut solver = NewtonKrylov::default();
        solver.newton.max_iterations = 1;
        let Err(NewtonKrylovError::NotConverged { residual, .. }) =
            solver.solve_system(&ScaledStep(3.9997), vec![1.0, -0.5])
        else {
            panic!("one iteration does not converge");
        };
        assert!((residual - 0.99985).abs() < 1e-12, "{residual}");
    }

    #[test]
    fn the_smallest_damping_allowed_is_itself_tried() {
        // Steps of 1500 Newton steps on F(z) = z: (1 - d 1500) z shrinks |F| first at
        // d = 2^-10, the default smallest damping, which must be tried before giving up.
        let mut solver = NewtonKrylov::default();
        assert_eq!(solver.newton.min_damping, 1.0 / 1024.0);
        solver.newton.max_iterations = 1;
        let Err(NewtonKrylovError::NotConverged { residual, .. }) =
            solver.solve_system(&ScaledStep(1500.0), vec![1.0, -0.5])
        else {
            panic!("the step at the smallest damping is taken, and one iteration ends the solve");
        };
        assert!(
            (residual - (1500.0 / 1024.0 - 1.0)).abs() < 1e-12,
            "{residual}"
        );
    }

    #[test]
    fn the_iteration_limit_ends_the_solve_with_the_residual_reached() {
        let mut solver = NewtonKrylov::default();
        solver.newton.max_iterations = 2;
        let Err(NewtonKrylovError::NotConverged {
            iterations,
            residual,
        }) = solver.solve_system(&Arctangent { wrong_sign: false }, vec![0.5, 0.0])
        else {
            panic!("two Newton steps from 0.5 do not reach 1e-11");
        };
        assert_eq!(iterations, 2);
        // Newton on atan from 0.5: z1 = 0.5 - atan(0.5) 1.25 = -0.0795, z2 = 3.3e-4.
        let mut z: f64 = 0.5;
        for _ in 0..2 {
            z -= z.atan() * (1.0 + z * z);
        }
        assert!(
            (residual - z.atan().abs()).abs() < 1e-15,
            "{residual} vs {}",
            z.atan()
        );
        // Already converged at the guess: no iteration, no product.
        let end = NewtonKrylov::default()
            .solve_system(&Arctangent { wrong_sign: false }, vec![0.0, 1e-13])
            .unwrap();
        assert_eq!((end.iterations, end.products), (0, 0));
    }
}
