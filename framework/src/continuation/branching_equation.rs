//! Branch switching at a simple branch point of any branch: the algebraic branching equation.
//!
//! At a simple branch point z0 of G(z) = 0 (m equations, m + 1 unknowns), dG/dz has rank
//! m - 1: a two-dimensional kernel spanned by phi_1, phi_2 and one left null vector psi. Every
//! branch through z0 leaves along a direction tau = a phi_1 + b phi_2 with
//!
//! ```text
//! psi . G_zz(tau, tau) = c11 a^2 + 2 c12 a b + c22 b^2 = 0,   c_ij = psi . G_zz(phi_i, phi_j),
//! ```
//!
//! which has two real roots where the branches cross transversally (c12^2 > c11 c22). One root
//! is the branch already followed; the other, the one farther from its tangent, is the new
//! branch. The second derivatives are central second differences of G along the kernel
//! vectors (exact up to rounding for fields of degree three or less). The equivariant
//! switching at transverse points of cluster states is in `switching.rs`.

use super::{
    continue_branch_until, step_onto_branch, Branch, BranchStops, ClusterBranchProblem,
    Continuation, Refinement, SpecialKind, SpecialPoint,
};
use crate::linalg::{corank_one_kernel, max_difference, DMatrix};
use crate::model::FieldError;

/// Why no branch could be started at a branch point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BranchSwitchError {
    /// The point is not a branch point.
    #[error("a {kind} point is not a branch point")]
    NotBranchPoint {
        /// Its label (LP, HB, T).
        kind: &'static str,
    },
    /// The field could not be evaluated near the point.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// dG/dz at the point has no two-dimensional kernel to work in.
    #[error("the kernel of dG/dz at the branch point could not be computed")]
    NoKernel,
    /// dG/dz has full rank at the point: it is no branch point (a saved point at other
    /// parameters, say). `defect` is |dG/dz phi_2| / max(|dG/dz|, 1) for the second kernel
    /// candidate phi_2.
    #[error("dG/dz has full rank here (defect {defect:.1e} of the second kernel vector): not a branch point at these parameters")]
    NotSingular {
        /// The relative defect of the second kernel vector.
        defect: f64,
    },
    /// The branching equation has no second real root: the branches do not cross
    /// transversally there (c12^2 - c11 c22 = `discriminant`, relative to the coefficients).
    #[error("the branching equation has no second real root (discriminant {discriminant:.3e}): the branches do not cross transversally")]
    NotTransversal {
        /// c12^2 - c11 c22 over max |c_ij|^2.
        discriminant: f64,
    },
    /// The corrector did not reach the new branch from the branch point.
    #[error("no point of the new branch was found at distance {distance} from the branch point")]
    NoPointOnBranch {
        /// The distance tried.
        distance: f64,
    },
}

/// The largest defect |dG/dz phi_2| / max(|dG/dz|, 1) of a two-dimensional kernel: far above
/// that of a branch point located to 1e-10, far below a regular point's.
const KERNEL_DEFECT: f64 = 1e-6;

/// The step of the second differences: the kernel vectors have unit length, and the fields
/// continued are of order one near their branch points (h^2 truncation against eps/h^2
/// rounding: both about 1e-6 at worst for a quartic term, exact for cubic fields).
const SECOND_DIFFERENCE_STEP: f64 = 1e-3;

/// The direction of the other branch through the branch point `point` of a branch of
/// `problem` (whose phase-condition reference should be the point itself; see
/// [`switch_at_branch_point`]): the root of the branching equation farther from the branch's
/// own tangent, as a unit vector in z.
pub fn branching_direction(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
) -> Result<Vec<f64>, BranchSwitchError> {
    if point.kind != SpecialKind::BranchPoint {
        return Err(BranchSwitchError::NotBranchPoint {
            kind: point.kind.label(),
        });
    }
    let along_branch = |tau: &[f64]| {
        tau.iter()
            .zip(&point.tangent)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            .abs()
    };
    let [first, second] = branching_roots(problem, &point.z)?;
    Ok(if along_branch(&first) <= along_branch(&second) {
        first
    } else {
        second
    })
}

/// The two roots of the algebraic branching equation at the branch point z of `problem`: the
/// tangents of the two branches through it, as unit vectors in z (signs arbitrary).
fn branching_roots(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
) -> Result<[Vec<f64>; 2], BranchSwitchError> {
    let m = problem.unknowns();
    let mut jacobian = DMatrix::zeros(m, m + 1);
    problem.jacobian(z, &mut jacobian)?;
    let ([phi_1, phi_2], psi) = corank_one_kernel(&jacobian).ok_or(BranchSwitchError::NoKernel)?;
    // At a branch point located to the corrector's tolerance the defect is of that order;
    // at a regular point it is the second smallest singular value, of the order of dG/dz
    // (relative to |dG/dz|, or absolute where dG/dz is small: at the branch point of a
    // one-unit normal form dG/dz vanishes).
    let defect = (&jacobian * nalgebra::DVector::from_column_slice(&phi_2)).norm()
        / jacobian.norm().max(1.0);
    if defect > KERNEL_DEFECT {
        return Err(BranchSwitchError::NotSingular { defect });
    }
    let combine = |a: f64, b: f64| -> Vec<f64> {
        phi_1
            .iter()
            .zip(&phi_2)
            .map(|(u, v)| a * u + b * v)
            .collect()
    };
    let (mut centre, mut plus, mut minus) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    problem.residual(z, &mut centre)?;
    let mut quadratic = |v: &[f64]| -> Result<f64, FieldError> {
        let h = SECOND_DIFFERENCE_STEP;
        let shifted: Vec<f64> = z.iter().zip(v).map(|(z, v)| z + h * v).collect();
        problem.residual(&shifted, &mut plus)?;
        let shifted: Vec<f64> = z.iter().zip(v).map(|(z, v)| z - h * v).collect();
        problem.residual(&shifted, &mut minus)?;
        Ok((0..m)
            .map(|i| psi[i] * (plus[i] + minus[i] - 2.0 * centre[i]))
            .sum::<f64>()
            / (h * h))
    };
    let c11 = quadratic(&phi_1)?;
    let c22 = quadratic(&phi_2)?;
    // Polarisation: q(u + v) - q(u - v) = 4 B(u, v).
    let c12 = (quadratic(&combine(1.0, 1.0))? - quadratic(&combine(1.0, -1.0))?) / 4.0;
    let scale = c11.abs().max(c22.abs()).max(c12.abs());
    let discriminant = c12 * c12 - c11 * c22;
    if !(scale > 0.0 && discriminant > 1e-12 * scale * scale) {
        return Err(BranchSwitchError::NotTransversal {
            // 0 where every coefficient vanishes.
            discriminant: discriminant / (scale * scale).max(f64::MIN_POSITIVE),
        });
    }
    // On the unit circle (a, b) = (cos theta, sin theta) the equation is
    // A cos 2 theta + B sin 2 theta + C = 0 with A = (c11 - c22)/2, B = c12, C = (c11 + c22)/2,
    // whose roots 2 theta = atan2(B, A) +- acos(-C / R), R = sqrt(A^2 + B^2) > |C|, need no
    // division by a leading coefficient that may vanish (as in the pitchfork's normal form).
    let (big_a, big_b, big_c) = (0.5 * (c11 - c22), c12, 0.5 * (c11 + c22));
    let radius = big_a.hypot(big_b);
    let (centre_angle, half_width) = (
        big_b.atan2(big_a),
        (-big_c / radius).clamp(-1.0, 1.0).acos(),
    );
    let roots = [
        0.5 * (centre_angle + half_width),
        0.5 * (centre_angle - half_width),
    ]
    .map(|theta: f64| (theta.cos(), theta.sin()));
    let unit = |(a, b): (f64, f64)| {
        let tau = combine(a, b);
        let norm = tau.iter().map(|v| v * v).sum::<f64>().sqrt();
        tau.into_iter().map(|v| v / norm).collect::<Vec<f64>>()
    };
    Ok(roots.map(unit))
}

/// Both halves of the other branch through the branch point `point` of a branch of `problem`:
/// from the point at distance `options.step` along +tau and along -tau (tau from
/// [`branching_direction`]), each followed away from the branch point with `options` and
/// `stops`; a half that starts beyond the parameter bounds is left out.
pub fn switch_at_branch_point(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
    options: &Continuation,
    stops: &BranchStops,
) -> Result<Vec<Branch>, BranchSwitchError> {
    let mut problem = problem.clone();
    problem.set_reference(&point.z);
    let tau = branching_direction(&problem, point)?;
    both_halves(&problem, &point.z, &tau, options, stops)
}

/// Every branch through a branch point z of `problem` known only by its location (a point
/// saved by an earlier run, without the tangent of the branch it was found on): both roots of
/// the branching equation, each followed both ways from z, so the branch it was found on
/// comes back with the crossing one (up to four halves; those starting beyond the bounds are
/// left out).
pub fn branches_through_branch_point(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    options: &Continuation,
    stops: &BranchStops,
) -> Result<Vec<Branch>, BranchSwitchError> {
    let mut problem = problem.clone();
    problem.set_reference(z);
    let mut branches = Vec::new();
    for tau in branching_roots(&problem, z)? {
        branches.extend(both_halves(&problem, z, &tau, options, stops)?);
    }
    Ok(branches)
}

/// The branch through z along +tau and along -tau, from the points at distance `options.step`,
/// each followed away from z; a half that starts beyond the parameter bounds is left out.
fn both_halves(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    tau: &[f64],
    options: &Continuation,
    stops: &BranchStops,
) -> Result<Vec<Branch>, BranchSwitchError> {
    let mut branches = Vec::new();
    for sign in [1.0, -1.0] {
        let direction: Vec<f64> = tau.iter().map(|v| sign * v).collect();
        let start = step_onto_branch(problem, z, &direction, options.step, options).ok_or(
            BranchSwitchError::NoPointOnBranch {
                distance: options.step,
            },
        )?;
        let lambda = start[start.len() - 1];
        if lambda < options.bounds.0 || lambda > options.bounds.1 {
            continue;
        }
        let mut half = problem.clone();
        half.set_reference(&start);
        branches.push(continue_branch_until(
            &mut half, &start, &direction, options, stops,
        ));
    }
    Ok(branches)
}

/// A branch found by [`continue_through_branch_points`]: the branch, and where it was born.
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchedBranch {
    /// The branch.
    pub branch: Branch,
    /// The index (in the returned list) of the branch it was switched from and the index of
    /// the branch point among that branch's special points; `None` for the first branches.
    pub parent: Option<(usize, usize)>,
    /// How many switches led to it (0 for the first branches).
    pub depth: usize,
}

/// The branches `first` and every branch through each branch point found on them, switched at
/// by [`switch_at_branch_point`] (followed with `options` and `stops`), to `depth` switches; a
/// branch point met again (within `1e-6` of one already switched at, as the crossing branch
/// finds it, or within the bracket of a point the search could not refine) is not switched
/// at twice. Branch points that cannot be switched at are returned
/// with their parameter value and the reason.
pub fn continue_through_branch_points(
    problem: &ClusterBranchProblem<'_>,
    first: Vec<Branch>,
    depth: usize,
    options: &Continuation,
    stops: &BranchStops,
) -> (Vec<SwitchedBranch>, Vec<(f64, BranchSwitchError)>) {
    let mut branches: Vec<SwitchedBranch> = first
        .into_iter()
        .map(|branch| SwitchedBranch {
            branch,
            parent: None,
            depth: 0,
        })
        .collect();
    let mut visited: Vec<Vec<f64>> = Vec::new();
    let mut failures = Vec::new();
    let mut next = 0;
    while next < branches.len() && !stops.interrupted() {
        let (at_depth, points) = (branches[next].depth, branches[next].branch.special.clone());
        if at_depth < depth {
            for (index, point) in points.iter().enumerate() {
                if point.kind != SpecialKind::BranchPoint {
                    continue;
                }
                // Met again: within 1e-6, or for a point the search could not refine, within
                // the bracket that holds it.
                let reach = match point.refinement {
                    Refinement::Converged => 1e-6,
                    Refinement::Unrefined { bracket, .. } => bracket + 1e-6,
                };
                let near = |z: &Vec<f64>| max_difference(z, &point.z) < reach;
                if visited.iter().any(near) {
                    continue;
                }
                visited.push(point.z.clone());
                match switch_at_branch_point(problem, point, options, stops) {
                    Ok(born) => branches.extend(born.into_iter().map(|branch| SwitchedBranch {
                        branch,
                        parent: Some((next, index)),
                        depth: at_depth + 1,
                    })),
                    Err(e) => failures.push((point.parameter, e)),
                }
            }
        }
        next += 1;
    }
    (branches, failures)
}
