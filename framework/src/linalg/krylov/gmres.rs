//! Restarted GMRES with right preconditioning.
//!
//! Solves A x = b by minimising |b - A x| over x0 + M^-1 K_m(A M^-1, r0), restarting every m
//! iterations. The Arnoldi basis is orthogonalised by modified Gram-Schmidt with one
//! reorthogonalisation pass where the new vector lost most of its length; the small least
//! squares problem is kept triangular by Givens rotations, so the residual norm is known at
//! every iteration without forming x.
//!
//! A solve stops when that norm, the least-squares residual of the Krylov problem, reaches
//! the tolerance; the true residual b - A x is formed only at the start of each cycle. The two
//! agree in exact arithmetic. In floating point the true residual cannot fall much below
//! eps |A| |x| / |b|, while the recursive estimate can: on a stiff operator ask for a tolerance
//! above that floor where the true value matters. (scipy's GMRES, which checks the true
//! residual at every restart, stalled at 4e-12 to 8e-12 on the Stuart-Landau ring of 1024 units
//! with the test models' diffusion, |A| about 7e4, and could not reach 1e-11 at 16,384 units;
//! docs/benchmarks.md.)

use super::{check_count, check_tolerance, KrylovError};
use crate::linalg::{axpy, dot, norm};
use crate::linalg::{LinearOperator, Preconditioner};

/// Options of restarted GMRES(m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gmres {
    restart: usize,
    max_iterations: usize,
    tolerance: f64,
}

impl Default for Gmres {
    /// GMRES(40), at most 2000 iterations, relative residual 1e-10.
    fn default() -> Self {
        Self {
            restart: 40,
            max_iterations: 2000,
            tolerance: 1e-10,
        }
    }
}

/// A converged GMRES solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmresSolution {
    /// Matrix-vector products spent (one per iteration, plus one per restart).
    pub iterations: usize,
    /// |b - A x| / |b| reached, as the Givens rotations estimate it (exact at a restart, and
    /// below the true value where rounding sets a floor: see the module docs).
    pub residual: f64,
}

impl Gmres {
    /// GMRES(`restart`) stopping at relative residual `tolerance` or after `max_iterations`.
    pub fn new(restart: usize, max_iterations: usize, tolerance: f64) -> Result<Self, KrylovError> {
        Self::default()
            .with_restart(restart)?
            .with_max_iterations(max_iterations)?
            .with_tolerance(tolerance)
    }

    /// The Krylov dimension between restarts, at least 1.
    pub fn with_restart(mut self, restart: usize) -> Result<Self, KrylovError> {
        check_count("restart", restart)?;
        self.restart = restart;
        Ok(self)
    }

    /// The iteration limit, at least 1.
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Result<Self, KrylovError> {
        check_count("max_iterations", max_iterations)?;
        self.max_iterations = max_iterations;
        Ok(self)
    }

    /// The relative residual |b - A x| / |b| to reach, in (0, 1).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self, KrylovError> {
        check_tolerance("tolerance", tolerance)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// The relative residual asked for.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Solves A x = b, starting from the `x` given (zeros are a fine start), preconditioned on
    /// the right by `preconditioner`.
    pub fn solve<A, P>(
        &self,
        operator: &A,
        preconditioner: &P,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<GmresSolution, KrylovError>
    where
        A: LinearOperator + ?Sized,
        P: Preconditioner + ?Sized,
    {
        let n = operator.dimension();
        let m = self.restart.min(n.max(1));
        let b_norm = norm(b);
        if b_norm == 0.0 {
            x.fill(0.0);
            return Ok(GmresSolution {
                iterations: 0,
                residual: 0.0,
            });
        }
        let target = self.tolerance * b_norm;
        let mut basis: Vec<Vec<f64>> = (0..=m).map(|_| vec![0.0; n]).collect();
        let mut hessenberg = vec![0.0; (m + 1) * m];
        let h = |i: usize, j: usize| i + j * (m + 1);
        let (mut cosines, mut sines) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        let (mut z, mut w) = (vec![0.0; n], vec![0.0; n]);
        let mut iterations = 0;
        loop {
            // r0 = b - A x
            operator.apply(x, &mut w)?;
            iterations += 1;
            for ((r, b), ax) in basis[0].iter_mut().zip(b).zip(&w) {
                *r = b - ax;
            }
            let beta = norm(&basis[0]);
            if beta <= target {
                return Ok(GmresSolution {
                    iterations,
                    residual: beta / b_norm,
                });
            }
            basis[0].iter_mut().for_each(|v| *v /= beta);
            g.fill(0.0);
            g[0] = beta;
            let mut k = 0;
            let mut residual = beta;
            while k < m && iterations < self.max_iterations {
                preconditioner.apply(&basis[k], &mut z);
                operator.apply(&z, &mut w)?;
                iterations += 1;
                let before = norm(&w);
                for pass in 0..2 {
                    for i in 0..=k {
                        let c = dot(&w, &basis[i]);
                        hessenberg[h(i, k)] += c;
                        axpy(-c, &basis[i], &mut w);
                    }
                    // A second pass only where cancellation took most of the vector.
                    if pass == 0 && norm(&w) > 0.5 * before {
                        break;
                    }
                }
                let next = norm(&w);
                hessenberg[h(k + 1, k)] = next;
                if next > 0.0 {
                    for (v, w) in basis[k + 1].iter_mut().zip(&w) {
                        *v = w / next;
                    }
                }
                // Earlier rotations, then a new one zeroing H[k+1, k].
                for i in 0..k {
                    let (a, c) = (hessenberg[h(i, k)], hessenberg[h(i + 1, k)]);
                    hessenberg[h(i, k)] = cosines[i] * a + sines[i] * c;
                    hessenberg[h(i + 1, k)] = -sines[i] * a + cosines[i] * c;
                }
                let (a, c) = (hessenberg[h(k, k)], hessenberg[h(k + 1, k)]);
                let r = a.hypot(c);
                (cosines[k], sines[k]) = if r == 0.0 { (1.0, 0.0) } else { (a / r, c / r) };
                hessenberg[h(k, k)] = r;
                hessenberg[h(k + 1, k)] = 0.0;
                g[k + 1] = -sines[k] * g[k];
                g[k] *= cosines[k];
                residual = g[k + 1].abs();
                k += 1;
                if residual <= target || next == 0.0 {
                    break;
                }
            }
            // y = R^-1 g, then x += M^-1 (V y).
            let mut y = g[..k].to_vec();
            for i in (0..k).rev() {
                for j in i + 1..k {
                    y[i] -= hessenberg[h(i, j)] * y[j];
                }
                y[i] /= hessenberg[h(i, i)];
            }
            w.fill(0.0);
            for (yi, v) in y.iter().zip(&basis) {
                axpy(*yi, v, &mut w);
            }
            preconditioner.apply(&w, &mut z);
            axpy(1.0, &z, x);
            hessenberg.fill(0.0);
            if residual <= target {
                return Ok(GmresSolution {
                    iterations,
                    residual: residual / b_norm,
                });
            }
            if iterations >= self.max_iterations {
                return Err(KrylovError::NotConverged {
                    iterations,
                    residual: residual / b_norm,
                    target: self.tolerance,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::Identity;
    use nalgebra::DMatrix;

    /// diag(1, 2, 3, 1, 2, 3): three distinct eigenvalues, so the Krylov space of any b has
    /// dimension at most 3 and GMRES is exact in 3 steps.
    fn three_eigenvalues() -> DMatrix<f64> {
        DMatrix::from_fn(6, 6, |i, j| if i == j { (i % 3 + 1) as f64 } else { 0.0 })
    }

    #[test]
    fn gmres_is_exact_after_as_many_steps_as_distinct_eigenvalues() {
        let a = three_eigenvalues();
        let b = [1.0, 1.0, 1.0, 2.0, -1.0, 0.5];
        let mut x = vec![0.0; 6];
        let solution = Gmres::default().solve(&a, &Identity, &b, &mut x).unwrap();
        // One product for r0, then one per Arnoldi step: the third ends the space.
        assert_eq!(solution.iterations, 4);
        assert!(solution.residual < 1e-14, "{}", solution.residual);
        for (i, (x, b)) in x.iter().zip(&b).enumerate() {
            let exact = b / (i % 3 + 1) as f64;
            assert!((x - exact).abs() < 1e-14, "x[{i}] = {x}, not {exact}");
        }
        // Restarted every 2 steps it needs more products but reaches the same solution: each
        // cycle costs one product for its residual and at most 2 for its steps.
        let mut restarted = vec![0.0; 6];
        let cycles = Gmres::new(2, 100, 1e-12)
            .unwrap()
            .solve(&a, &Identity, &b, &mut restarted)
            .unwrap();
        assert!(cycles.iterations > 4, "{}", cycles.iterations);
        assert!(cycles.residual <= 1e-12);
        for (x, r) in x.iter().zip(&restarted) {
            assert!((x - r).abs() < 1e-11);
        }
        // Started at the solution, one product confirms it.
        let at_solution = Gmres::default().solve(&a, &Identity, &b, &mut x).unwrap();
        assert_eq!(at_solution.iterations, 1);
        // Started within the tolerance of it, too: the residual reported is that start's,
        // relative to |b| (2.78 here).
        let mut near: Vec<f64> = (0..6).map(|i| b[i] / (i % 3 + 1) as f64 + 1e-9).collect();
        let start = &a * nalgebra::DVector::from_column_slice(&near);
        let relative = (nalgebra::DVector::from_column_slice(&b) - start).norm() / norm(&b);
        let confirmed = Gmres::new(40, 100, 1e-6)
            .unwrap()
            .solve(&a, &Identity, &b, &mut near)
            .unwrap();
        assert_eq!(confirmed.iterations, 1);
        assert!(
            (confirmed.residual - relative).abs() < 1e-6 * relative,
            "{confirmed:?}"
        );
    }

    /// The tridiagonal matrix tridiag(-1, 2.5, -1) of size `n`: its eigenvalues spread over
    /// (0.5, 4.5), so GMRES converges over several steps rather than exactly.
    fn spread_spectrum(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 2.5,
            1 => -1.0,
            _ => 0.0,
        })
    }

    #[test]
    fn the_tolerance_is_relative_to_the_right_hand_side() {
        // The same system with b scaled by 1e8 and by 1e-8 takes the same steps to the same
        // relative residual; the stop comes once that residual is below the tolerance, and
        // not long after (a product earlier it was above).
        let a = spread_spectrum(40);
        let gmres = Gmres::new(40, 200, 1e-6).unwrap();
        let b: Vec<f64> = (0..40).map(|i| ((i * 7 % 11) as f64 - 5.0) / 5.0).collect();
        let solve = |scale: f64| {
            let scaled: Vec<f64> = b.iter().map(|v| v * scale).collect();
            let mut x = vec![0.0; 40];
            let solution = gmres.solve(&a, &Identity, &scaled, &mut x).unwrap();
            let ax = &a * nalgebra::DVector::from_column_slice(&x);
            let true_residual =
                (nalgebra::DVector::from_column_slice(&scaled) - ax).norm() / norm(&scaled);
            (solution, true_residual)
        };
        let (unit, unit_true) = solve(1.0);
        assert!(unit.iterations > 5, "{}", unit.iterations);
        assert!(
            unit.residual <= 1e-6 && unit.residual > 1e-9,
            "{}",
            unit.residual
        );
        assert!((unit_true - unit.residual).abs() < 1e-9, "{unit_true}");
        let fewer = Gmres::new(40, unit.iterations - 1, 1e-6).unwrap();
        let mut x = vec![0.0; 40];
        assert!(fewer.solve(&a, &Identity, &b, &mut x).is_err());
        for scale in [1e8, 1e-8] {
            let (scaled, scaled_true) = solve(scale);
            assert_eq!(scaled.iterations, unit.iterations, "scale {scale}");
            assert!((scaled.residual - unit.residual).abs() < 1e-9 * unit.residual);
            assert!(scaled_true <= 1e-6, "scale {scale}: {scaled_true}");
        }
    }

    #[test]
    fn a_zero_right_hand_side_gives_zero_at_no_cost() {
        let mut x = vec![5.0; 6];
        let solution = Gmres::default()
            .solve(&three_eigenvalues(), &Identity, &[0.0; 6], &mut x)
            .unwrap();
        assert_eq!(x, vec![0.0; 6]);
        assert_eq!((solution.iterations, solution.residual), (0, 0.0));
    }

    #[test]
    fn gmres_one_stagnates_on_a_rotation_and_says_how_far_it_got() {
        // [[0, 1], [-1, 0]] b is orthogonal to b: the best multiple of it is zero, so GMRES(1)
        // never moves and the residual stays |b|; 5 products are all it may spend.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let mut x = vec![0.0; 2];
        let error = Gmres::new(1, 5, 1e-8)
            .unwrap()
            .solve(&a, &Identity, &[1.0, 0.0], &mut x)
            .unwrap_err();
        let KrylovError::NotConverged {
            iterations,
            residual,
            target,
        } = error
        else {
            panic!("{error}");
        };
        assert_eq!(iterations, 5);
        assert!((residual - 1.0).abs() < 1e-15, "{residual}");
        assert_eq!(target, 1e-8);
        assert_eq!(x, vec![0.0; 2]);
    }

    #[test]
    fn options_are_refused_by_name_and_value() {
        let refused = |result: Result<Gmres, KrylovError>| match result {
            Err(KrylovError::InvalidOption { option, value, .. }) => (option, value),
            other => panic!("{other:?}"),
        };
        assert_eq!(refused(Gmres::new(0, 10, 1e-8)), ("restart", 0.0));
        assert_eq!(refused(Gmres::new(5, 0, 1e-8)), ("max_iterations", 0.0));
        assert_eq!(refused(Gmres::new(5, 10, 1.5)), ("tolerance", 1.5));
        let gmres = Gmres::new(1, 1, 0.25).unwrap();
        assert_eq!(gmres.tolerance(), 0.25);
        assert_eq!((gmres.restart, gmres.max_iterations), (1, 1));
    }
}
