//! Floquet multipliers: the monodromy matrix of a linear periodic system, condensed from its
//! collocation, and the multipliers with the trivial ones of the symmetry set apart.
//!
//! The variational equation d delta / dtau = A(tau) delta over one rescaled period is
//! discretised by the same collocation as the orbit. On interval j the m collocation equations
//! tie the node values delta_(j,1..m) to delta_(j,0):
//!
//! ```text
//! B_j (delta_(j,1), ..., delta_(j,m)) = -C_j delta_(j,0)
//! ```
//!
//! so delta_(j,m) = P_j delta_(j,0) with P_j the last n rows of -B_j^-1 C_j, and the monodromy is
//! M = P_(N-1) ... P_1 P_0. Its eigenvalues are the Floquet multipliers (AUTO-07p computes the
//! same matrix by a condensation of the whole collocation system).

use crate::linalg::{eigenvalues, Complex, DMatrix, EigenvalueFailure, LuFactorization};

use super::mesh::CollocationMesh;

/// Why the monodromy or its spectrum could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloquetError {
    /// The collocation block of one interval is singular (a step of the variational equation
    /// too large for its mesh).
    #[error("the collocation block of mesh interval {interval} is singular")]
    SingularInterval {
        /// The interval.
        interval: usize,
    },
    /// The eigenvalue iteration failed.
    #[error(transparent)]
    Eigenvalues(#[from] EigenvalueFailure),
}

/// The collocation of d delta / dtau = A delta on interval j of `mesh`, condensed: the node
/// values delta_(j,1..m) = S_j delta_(j,0), S_j = -B_j^-1 C_j (n m x n), from A at the
/// interval's m collocation points.
fn interval_solution(
    mesh: &CollocationMesh,
    matrices: &[DMatrix<f64>],
    interval: usize,
    lu: &mut LuFactorization,
) -> Result<DMatrix<f64>, FloquetError> {
    let n = matrices.first().map_or(0, |a| a.nrows());
    let m = mesh.degree();
    let h = mesh.width(interval);
    let mut first = DMatrix::zeros(n * m, n);
    {
        let block = lu.matrix_mut();
        block.fill(0.0);
        for i in 0..m {
            let a = &matrices[interval * m + i];
            for k in 0..=m {
                let (basis, slope) = (mesh.basis(i, k), mesh.slope(i, k) / h);
                for r in 0..n {
                    for c in 0..n {
                        let identity = if r == c { slope } else { 0.0 };
                        let entry = identity - basis * a[(r, c)];
                        if k == 0 {
                            first[(i * n + r, c)] = entry;
                        } else {
                            block[(i * n + r, (k - 1) * n + c)] = entry;
                        }
                    }
                }
            }
        }
    }
    lu.factor()
        .map_err(|_| FloquetError::SingularInterval { interval })?;
    let mut solution = DMatrix::zeros(n * m, n);
    let mut column = vec![0.0; n * m];
    for c in 0..n {
        for (r, value) in column.iter_mut().enumerate() {
            *value = -first[(r, c)];
        }
        lu.solve_in_place(&mut column);
        for (r, value) in column.iter().enumerate() {
            solution[(r, c)] = *value;
        }
    }
    Ok(solution)
}

/// The monodromy matrix of d delta / dtau = A(tau) delta over tau in [0, 1], from A at every
/// collocation point of `mesh` (interval by interval, m per interval, each n x n).
pub fn monodromy(
    mesh: &CollocationMesh,
    matrices: &[DMatrix<f64>],
) -> Result<DMatrix<f64>, FloquetError> {
    let n = matrices.first().map_or(0, |a| a.nrows());
    let m = mesh.degree();
    let mut product = DMatrix::<f64>::identity(n, n);
    let mut lu = LuFactorization::new(n * m);
    for j in 0..mesh.intervals() {
        let solution = interval_solution(mesh, matrices, j, &mut lu)?;
        product = solution.rows((m - 1) * n, n) * product;
    }
    Ok(product)
}

/// The solution of d delta / dtau = A(tau) delta with delta(0) = `start` at every node of
/// `mesh` over one period (n values per node; delta(1) = M start is not among them, the last
/// node being tau = 0): a Floquet mode when `start` is an eigenvector of the monodromy.
pub fn propagate(
    mesh: &CollocationMesh,
    matrices: &[DMatrix<f64>],
    start: &[f64],
) -> Result<Vec<f64>, FloquetError> {
    let n = start.len();
    let m = mesh.degree();
    let mut lu = LuFactorization::new(n * m);
    let mut nodes = vec![0.0; mesh.nodes() * n];
    let mut current = nalgebra::DVector::from_column_slice(start);
    for j in 0..mesh.intervals() {
        nodes[j * m * n..(j * m + 1) * n].copy_from_slice(current.as_slice());
        let inner = interval_solution(mesh, matrices, j, &mut lu)? * &current;
        for k in 1..m {
            let node = j * m + k;
            nodes[node * n..(node + 1) * n].copy_from_slice(&inner.as_slice()[(k - 1) * n..k * n]);
        }
        current = inner.rows((m - 1) * n, n).into_owned();
    }
    Ok(nodes)
}

/// The Floquet multipliers of a periodic orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct Multipliers {
    /// The non-trivial multipliers, by decreasing modulus.
    pub values: Vec<Complex<f64>>,
    /// The trivial ones set apart (1 for the time shift along the orbit, 1 for the phase
    /// rotation of a relative periodic orbit): how far they are from 1 measures the accuracy
    /// of the orbit and its mesh.
    pub trivial: Vec<Complex<f64>>,
}

impl Multipliers {
    /// The eigenvalues of the monodromy `monodromy` with the `trivial` multipliers closest to 1
    /// set apart.
    pub fn of(monodromy: &DMatrix<f64>, trivial: usize) -> Result<Self, FloquetError> {
        let mut values = eigenvalues(monodromy)?;
        let mut set_apart = Vec::with_capacity(trivial);
        for _ in 0..trivial.min(values.len()) {
            let nearest = values
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
                .map(|(i, _)| i)
                .expect("a multiplier is left");
            set_apart.push(values.remove(nearest));
        }
        values.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        Ok(Self {
            values,
            trivial: set_apart,
        })
    }

    /// Largest distance of a trivial multiplier from 1.
    pub fn trivial_defect(&self) -> f64 {
        self.trivial
            .iter()
            .map(|mu| (mu - 1.0).norm())
            .fold(0.0, f64::max)
    }

    /// How many non-trivial multipliers lie outside the unit circle by more than `margin`.
    pub fn unstable(&self, margin: f64) -> usize {
        self.values
            .iter()
            .filter(|mu| mu.norm() > 1.0 + margin)
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant A gives M = exp(A): a rotation with decay, exp([[a, -b], [b, a]]) has
    /// eigenvalues exp(a +- i b); collocation of degree m is accurate to O(h^(2m)).
    #[test]
    fn the_monodromy_of_a_constant_system_is_its_exponential() {
        let (a, b) = (-0.3, 2.0 * std::f64::consts::PI * 0.7);
        let matrix = DMatrix::from_row_slice(2, 2, &[a, -b, b, a]);
        for (intervals, degree, tolerance) in [(20, 4, 2e-12), (8, 3, 2e-6)] {
            let mesh = CollocationMesh::uniform(intervals, degree).unwrap();
            let matrices = vec![matrix.clone(); intervals * degree];
            let monodromy = monodromy(&mesh, &matrices).unwrap();
            let exact = (b.cos() * a.exp(), b.sin() * a.exp());
            assert!((monodromy[(0, 0)] - exact.0).abs() < tolerance);
            assert!((monodromy[(1, 0)] - exact.1).abs() < tolerance);
            assert!((monodromy[(0, 1)] + exact.1).abs() < tolerance);
            assert!((monodromy[(1, 1)] - exact.0).abs() < tolerance);
        }
    }

    /// The error of degree m collocation at the mesh points falls as h^(2m): halving h divides
    /// it by about 2^(2m).
    #[test]
    fn the_monodromy_converges_at_order_2m() {
        let matrix = DMatrix::from_row_slice(2, 2, &[0.0, -6.0, 6.0, -1.0]);
        let exact = (matrix.clone()).exp();
        let error = |intervals: usize| {
            let mesh = CollocationMesh::uniform(intervals, 2).unwrap();
            let matrices = vec![matrix.clone(); intervals * 2];
            (monodromy(&mesh, &matrices).unwrap() - &exact).abs().max()
        };
        let ratio = error(16) / error(32);
        assert!(
            (12.0..20.0).contains(&ratio),
            "ratio {ratio}, order 4 gives 16"
        );
    }

    /// Propagation reproduces exp(A tau) v at every node: to O(h^(m+1)) inside an interval
    /// (1.6e-6 on these intervals of up to 0.25 at degree 5), to O(h^(2m)) at the breakpoints.
    #[test]
    fn a_propagated_mode_is_the_solution_at_every_node() {
        let (a, b) = (-0.3, 2.0 * std::f64::consts::PI * 0.7);
        let matrix = DMatrix::from_row_slice(2, 2, &[a, -b, b, a]);
        let mesh = CollocationMesh::new(vec![0.0, 0.1, 0.35, 0.6, 0.8, 1.0], 5).unwrap();
        let matrices = vec![matrix.clone(); mesh.intervals() * 5];
        let nodes = propagate(&mesh, &matrices, &[1.0, 0.5]).unwrap();
        for node in 0..mesh.nodes() {
            let tau = mesh.node_time(node);
            let exact = (matrix.clone() * tau).exp() * nalgebra::DVector::from_vec(vec![1.0, 0.5]);
            for c in 0..2 {
                let tolerance = if node % 5 == 0 { 1e-9 } else { 1e-5 };
                assert!(
                    (nodes[node * 2 + c] - exact[c]).abs() < tolerance,
                    "node {node} at {tau}: {} vs {}",
                    nodes[node * 2 + c],
                    exact[c]
                );
            }
        }
    }

    #[test]
    fn trivial_multipliers_are_set_apart_and_the_rest_counted() {
        let monodromy = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            0.5,
            1.0 + 1e-9,
            -1.5,
            1.0 - 1e-8,
        ]));
        let multipliers = Multipliers::of(&monodromy, 2).unwrap();
        assert_eq!(multipliers.values.len(), 2);
        assert!((multipliers.values[0].re + 1.5).abs() < 1e-15);
        assert!((multipliers.values[1].re - 0.5).abs() < 1e-15);
        assert!((multipliers.trivial_defect() - 1e-8).abs() < 1e-15);
        assert_eq!(multipliers.unstable(1e-6), 1);
        // the margin: within 1e-6 of the circle on either side is not unstable
        let near = Multipliers {
            values: [1.0 - 5e-7, 1.0 + 5e-7, 1.0 + 2e-6, -1.0 - 2e-6]
                .map(|re| Complex::new(re, 0.0))
                .to_vec(),
            trivial: Vec::new(),
        };
        assert_eq!(near.unstable(1e-6), 2);
        let one_trivial = Multipliers::of(&monodromy, 1).unwrap();
        assert_eq!(one_trivial.values.len(), 3);
        assert!((one_trivial.trivial_defect() - 1e-9).abs() < 1e-15);
    }
}
