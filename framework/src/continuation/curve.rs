//! Two-parameter continuation: curves of folds and transverse points in a parameter plane.
//!
//! A codimension-one point of a cluster branch is continued in two parameters by adding one
//! scalar test function to the branch equations: with Z = (y, omega, lambda_1, lambda_2),
//!
//! ```text
//! G(y, omega; lambda_1, lambda_2) = 0,   tau(Z) = 0,
//! ```
//!
//! m + 1 equations in m + 2 unknowns, followed by pseudo-arclength continuation. For a fold tau is
//! the minimally augmented test function g of Govaerts: with A = dG/d(y, omega) and bordering
//! vectors b, c (the left and right null vectors of A at the starting fold),
//! [[A, b], [c^T, 0]] [v; g] = [0; 1]; g vanishes exactly where A is singular. For a transverse
//! point tau is det(A_j - omega T), the determinant of the co-rotating integrity matrix of the
//! cluster (d x d).

use super::{ClusterBranchProblem, SpecialKind, SpecialPoint};
use crate::equilibria::Newton;
use crate::exponents::integrity_matrix;
use crate::linalg::{DMatrix, LuFactorization};
use crate::model::FieldError;

/// A curve of special points in the plane of two parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialCurve {
    /// What kind of point is continued.
    pub kind: SpecialKind,
    /// The points as (first parameter, second parameter).
    pub points: Vec<(f64, f64)>,
}

/// The extended system of one curve.
struct Extended<'p, 'a> {
    problem: &'p ClusterBranchProblem<'a>,
    second: usize,
    kind: SpecialKind,
    /// Bordering vectors of the fold test function.
    border: Option<(Vec<f64>, Vec<f64>)>,
}

impl Extended<'_, '_> {
    /// The branch unknowns z = (y, omega, lambda_1) and the parameters at Z.
    fn split<'z>(&self, z: &'z [f64]) -> (&'z [f64], f64) {
        (&z[..z.len() - 1], z[z.len() - 1])
    }

    fn residual(&self, big: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let m = self.problem.unknowns();
        let (z, second) = self.split(big);
        let problem = self.problem.with_parameter(self.second, second);
        problem.residual(z, &mut out[..m])?;
        out[m] = self.test(&problem, z)?;
        Ok(())
    }

    fn test(&self, problem: &ClusterBranchProblem<'_>, z: &[f64]) -> Result<f64, FieldError> {
        let m = problem.unknowns();
        match &self.kind {
            SpecialKind::Transverse { cluster, .. } => {
                let state = problem.state(z);
                let model = problem.model();
                let p = problem.parameters_at(z);
                let q = problem.field().model_parameters(&p);
                let weights = problem.field().weights(&p);
                let (mut a, _) = integrity_matrix(
                    model,
                    &state.partition,
                    &weights,
                    &state.clusters,
                    q,
                    *cluster,
                )?;
                if let Some(omega) = state.frequency {
                    for &o in &model.layout().complex_offsets {
                        a[(o, o + 1)] += omega;
                        a[(o + 1, o)] -= omega;
                    }
                }
                Ok(a.determinant())
            }
            _ => {
                let (b, c) = self.border.as_ref().expect("folds carry bordering vectors");
                let mut jacobian = DMatrix::zeros(m, m + 1);
                problem.jacobian(z, &mut jacobian)?;
                let mut lu = LuFactorization::new(m + 1);
                {
                    let a = lu.matrix_mut();
                    for j in 0..m {
                        for i in 0..m {
                            a[(i, j)] = jacobian[(i, j)];
                        }
                        a[(m, j)] = c[j];
                    }
                    for i in 0..m {
                        a[(i, m)] = b[i];
                    }
                    a[(m, m)] = 0.0;
                }
                lu.factor().map_err(|e| FieldError::Domain(e.to_string()))?;
                let mut rhs = vec![0.0; m + 1];
                rhs[m] = 1.0;
                lu.solve_in_place(&mut rhs);
                Ok(rhs[m])
            }
        }
    }

    fn jacobian(&self, big: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let rows = self.problem.unknowns() + 1;
        let mut shifted = big.to_vec();
        let (mut plus, mut minus) = (vec![0.0; rows], vec![0.0; rows]);
        for j in 0..big.len() {
            let h = 6.055_454_452_393_339_5e-6 * big[j].abs().max(1.0);
            shifted[j] = big[j] + h;
            self.residual(&shifted, &mut plus)?;
            shifted[j] = big[j] - h;
            self.residual(&shifted, &mut minus)?;
            shifted[j] = big[j];
            for i in 0..rows {
                out[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(())
    }
}

/// Follows the curve through the solution `start` of the extended system, leaving towards
/// increasing (`sign` = 1) or decreasing (-1) second parameter.
fn follow(
    system: &Extended<'_, '_>,
    start: &[f64],
    sign: f64,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Vec<Vec<f64>> {
    let n = start.len();
    let rows = n - 1;
    let first = n - 2;
    let mut points = vec![start.to_vec()];
    let mut jacobian = DMatrix::zeros(rows, n);
    let tangent = |z: &[f64], previous: &[f64], jacobian: &mut DMatrix<f64>| -> Option<Vec<f64>> {
        system.jacobian(z, jacobian).ok()?;
        let mut lu = LuFactorization::new(n);
        {
            let a = lu.matrix_mut();
            for j in 0..n {
                for i in 0..rows {
                    a[(i, j)] = jacobian[(i, j)];
                }
                a[(rows, j)] = previous[j];
            }
        }
        lu.factor().ok()?;
        let mut t = vec![0.0; n];
        t[rows] = 1.0;
        lu.solve_in_place(&mut t);
        let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
        let sign = if t.iter().zip(previous).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            -1.0
        } else {
            1.0
        };
        Some(t.iter().map(|v| sign * v / norm).collect())
    };
    let mut hint = vec![0.0; n];
    hint[n - 1] = sign;
    let Some(mut t) = tangent(start, &hint, &mut jacobian) else {
        return points;
    };
    let mut ds = step;
    let newton = Newton {
        tolerance: 1e-10,
        max_iterations: 12,
        ..Newton::default()
    };
    while points.len() < max_points {
        let z = points.last().expect("non-empty").clone();
        let predicted: Vec<f64> = z.iter().zip(&t).map(|(a, b)| a + ds * b).collect();
        let mut inner = DMatrix::zeros(rows, n);
        let corrected = newton.solve(&predicted, |w, g, full| {
            system.residual(w, &mut g[..rows])?;
            g[rows] = t
                .iter()
                .zip(w)
                .zip(&predicted)
                .map(|((a, b), c)| a * (b - c))
                .sum();
            if let Some(full) = full {
                system.jacobian(w, &mut inner)?;
                for j in 0..n {
                    for i in 0..rows {
                        full[(i, j)] = inner[(i, j)];
                    }
                    full[(rows, j)] = t[j];
                }
            }
            Ok(())
        });
        let Ok(solution) = corrected else {
            ds *= 0.5;
            if ds < 1e-6 {
                break;
            }
            continue;
        };
        let w = solution.z;
        let Some(next) = tangent(&w, &t, &mut jacobian) else {
            break;
        };
        let inside = (bounds[0].0..=bounds[0].1).contains(&w[first])
            && (bounds[1].0..=bounds[1].1).contains(&w[n - 1]);
        points.push(w);
        if !inside {
            break;
        }
        t = next;
        ds = if solution.iterations <= 3 {
            (ds * 1.3).min(4.0 * step)
        } else {
            ds
        };
    }
    points
}

/// The curve through the special point `point` of a branch of `problem` (an LP or a real T),
/// in the plane of the branch's parameter and parameter number `second`, both directions,
/// within `bounds` (first, second).
pub fn special_curve(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
    second: usize,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Option<SpecialCurve> {
    let m = problem.unknowns();
    let border = match point.kind {
        SpecialKind::Fold => {
            let mut jacobian = DMatrix::zeros(m, m + 1);
            problem.jacobian(&point.z, &mut jacobian).ok()?;
            let a = jacobian.columns(0, m).into_owned();
            let svd = a.svd(true, true);
            let (index, _) = svd
                .singular_values
                .iter()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(y.1))?;
            let c: Vec<f64> = svd.v_t?.row(index).iter().copied().collect();
            let b: Vec<f64> = svd.u?.column(index).iter().copied().collect();
            Some((b, c))
        }
        SpecialKind::Transverse { frequency: 0.0, .. } => None,
        _ => return None,
    };
    let system = Extended {
        problem,
        second,
        kind: point.kind.clone(),
        border,
    };
    let mut start = point.z.clone();
    start.push(problem.parameters_at(&point.z)[second]);
    let up = follow(&system, &start, 1.0, bounds, step, max_points);
    let down = follow(&system, &start, -1.0, bounds, step, max_points);
    let first = start.len() - 2;
    let mut points: Vec<(f64, f64)> = down
        .iter()
        .rev()
        .map(|z| (z[first], z[z.len() - 1]))
        .collect();
    points.extend(up.iter().skip(1).map(|z| (z[first], z[z.len() - 1])));
    Some(SpecialCurve {
        kind: point.kind.clone(),
        points,
    })
}
