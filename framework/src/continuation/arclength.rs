//! Pseudo-arclength continuation: tangent predictor, Newton corrector on the arclength
//! hyperplane, adaptive steps, and detection of special points between steps.

use super::detection::{bracketed_zero, events, Probe, Test};
use super::junction::junction_point;
use super::ContinuationError;
use super::{Branch, BranchPoint, ClusterBranchProblem, Continuation, SpecialPoint, StopReason};
use crate::equilibria::Newton;
use crate::linalg::{DMatrix, LuFactorization};

use crate::tolerance::{JUNCTION, MERGED_ALONG_BRANCH as MERGED};

/// m equations G(z) = 0 in m + 1 unknowns, whose solutions form a curve: a branch of cluster
/// states (z = (y, omega, lambda)), or a curve of special points in two parameters. The
/// tangent predictor and the corrector below serve both.
pub(super) trait CurveEquations {
    /// m, the number of equations.
    fn equations(&self) -> usize;
    /// G(z), m values.
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError>;
    /// dG/dz, an m x (m + 1) matrix.
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError>;
}

impl CurveEquations for ClusterBranchProblem<'_> {
    fn equations(&self) -> usize {
        self.unknowns()
    }
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError> {
        Ok(ClusterBranchProblem::residual(self, z, g)?)
    }
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError> {
        Ok(ClusterBranchProblem::jacobian(self, z, out)?)
    }
}

/// The unit tangent t with [dG; previous^T] t = [0; 1] at z, and the determinant of that
/// bordered matrix.
pub(super) fn tangent<S: CurveEquations + ?Sized>(
    system: &S,
    z: &[f64],
    previous: &[f64],
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let m = system.equations();
    let mut jacobian = DMatrix::zeros(m, m + 1);
    system.jacobian(z, &mut jacobian)?;
    let mut lu = LuFactorization::new(m + 1);
    {
        let a = lu.matrix_mut();
        for j in 0..=m {
            for i in 0..m {
                a[(i, j)] = jacobian[(i, j)];
            }
            a[(m, j)] = previous[j];
        }
    }
    if lu.factor().is_err() {
        return Err(ContinuationError::Singular {
            matrix: "bordered Jacobian [dG; t^T]",
        });
    }
    let determinant = lu.determinant();
    let mut t = vec![0.0; m + 1];
    t[m] = 1.0;
    lu.solve_in_place(&mut t);
    let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
    t.iter_mut().for_each(|v| *v /= norm);
    if t.iter().zip(previous).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    Ok((t, determinant))
}

/// Newton on G(w) = 0, t . (w - predicted) = 0 from the predicted point, to `tolerance` (the
/// chord method with `chord`: from the tangent predictor the Jacobian hardly changes over the
/// correction, and each one costs 2 (m + 1) residuals).
pub(super) fn correct<S: CurveEquations + ?Sized>(
    system: &S,
    predicted: &[f64],
    t: &[f64],
    tolerance: f64,
    chord: bool,
) -> Option<(Vec<f64>, usize)> {
    let m = system.equations();
    let mut jacobian = DMatrix::zeros(m, m + 1);
    let newton = Newton {
        tolerance,
        max_iterations: 12,
        reuse_jacobian: chord,
        ..Newton::default()
    };
    let solution = newton
        .solve(predicted, |w, g, full| {
            system.residual(w, &mut g[..m]).map_err(newton_view)?;
            g[m] = t
                .iter()
                .zip(w)
                .zip(predicted)
                .map(|((a, b), c)| a * (b - c))
                .sum();
            if let Some(full) = full {
                system.jacobian(w, &mut jacobian).map_err(newton_view)?;
                for j in 0..=m {
                    for i in 0..m {
                        full[(i, j)] = jacobian[(i, j)];
                    }
                    full[(m, j)] = t[j];
                }
            }
            Ok(())
        })
        .ok()?;
    Some((solution.z, solution.iterations))
}

/// A failure inside the corrector as Newton sees it. Newton halves a step that lands where the
/// equations cannot be evaluated (outside the domain of the field); a point where a test
/// function's matrix is singular is treated the same way, so the corrector steps back from it.
fn newton_view(error: ContinuationError) -> crate::model::FieldError {
    match error {
        ContinuationError::Field(e) => e,
        other => crate::model::FieldError::Domain(other.to_string()),
    }
}

/// True when some pair of clusters swapped sides between two points: the branch passed through
/// a state in which they coincide (a transcritical crossing of sync, say) within one step.
fn crossed_merger(a: &[f64], b: &[f64], d: usize, unknowns: usize) -> bool {
    let k = (unknowns - unknowns % d) / d;
    let cluster = |z: &[f64], i: usize| z[i * d..(i + 1) * d].to_vec();
    for i in 0..k {
        for j in i + 1..k {
            let (ai, aj, bi, bj) = (cluster(a, i), cluster(a, j), cluster(b, i), cluster(b, j));
            let dot: f64 = (0..d).map(|c| (aj[c] - ai[c]) * (bj[c] - bi[c])).sum();
            if dot < 0.0 {
                return true;
            }
        }
    }
    false
}

/// Everything known at one point of the branch.
struct Step {
    z: Vec<f64>,
    t: Vec<f64>,
    probe: Probe,
}

fn probe(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
    t: &[f64],
    determinant: f64,
) -> Result<Probe, ContinuationError> {
    let stability = problem.stability(z)?;
    Ok(Probe::new(t[t.len() - 1], determinant, &stability))
}

fn point(problem: &ClusterBranchProblem<'_>, step: &Step) -> BranchPoint {
    BranchPoint {
        parameter: step.z[step.z.len() - 1],
        state: problem.state(&step.z),
        unstable_reduced: step.probe.unstable_reduced,
        unstable_integrity: step.probe.unstable_integrity,
        unstable: step.probe.unstable(),
    }
}

/// Follows the branch through the solution `start` of `problem`, in the direction of the
/// tangent closest to `direction` (for example (0, ..., 0, 1): increasing parameter).
///
/// Options that fail [`Continuation::validate`] give an empty branch whose stop reason names
/// the bad option.
pub fn continue_branch(
    problem: &mut ClusterBranchProblem<'_>,
    start: &[f64],
    direction: &[f64],
    options: &Continuation,
) -> Branch {
    let d = problem.model().layout().unit_dimension;
    let mut branch = Branch {
        points: Vec::new(),
        special: Vec::new(),
        stop: StopReason::PointLimit,
    };
    if let Err(e) = options.validate() {
        branch.stop = StopReason::Failure(e.into());
        return branch;
    }
    let first = tangent(problem, start, direction).and_then(|(t, det)| {
        let probe = probe(problem, start, &t, det)?;
        Ok(Step {
            z: start.to_vec(),
            t,
            probe,
        })
    });
    let mut current = match first {
        Ok(step) => step,
        Err(message) => {
            branch.stop = StopReason::Failure(message);
            return branch;
        }
    };
    branch.points.push(point(problem, &current));
    let mut ds = options.step;
    let merged_at_start = problem.state(start).cluster_separation(d) < MERGED;
    while branch.points.len() < options.max_points {
        let predicted: Vec<f64> = current
            .z
            .iter()
            .zip(&current.t)
            .map(|(z, t)| z + ds * t)
            .collect();
        let Some((z, iterations)) =
            correct(problem, &predicted, &current.t, options.tolerance, true)
        else {
            ds *= 0.5;
            if ds < options.min_step {
                branch.stop = StopReason::StepTooSmall;
                break;
            }
            continue;
        };
        let next = tangent(problem, &z, &current.t)
            .and_then(|(t, det)| Ok((probe(problem, &z, &t, det)?, t)));
        let (probe_next, t) = match next {
            Ok(value) => value,
            Err(message) => {
                branch.stop = StopReason::Failure(message);
                break;
            }
        };
        let step = Step {
            z,
            t,
            probe: probe_next,
        };
        locate(
            problem,
            &current,
            &step,
            ds,
            options,
            !merged_at_start,
            &mut branch.special,
        );
        let lambda = step.z[step.z.len() - 1];
        branch.points.push(point(problem, &step));
        if lambda < options.bounds.0 || lambda > options.bounds.1 {
            branch.stop = StopReason::ParameterBound;
            break;
        }
        let separation = problem.state(&step.z).cluster_separation(d);
        if !merged_at_start
            && (separation < MERGED || crossed_merger(&current.z, &step.z, d, problem.unknowns()))
        {
            branch.stop = StopReason::ClustersMerged;
            if options.record_junctions {
                // The last point before the merger, or this one if it is closer to it.
                let closer = if separation < problem.state(&current.z).cluster_separation(d) {
                    &step
                } else {
                    &current
                };
                branch
                    .special
                    .extend(junction_point(problem, &closer.z, current.probe.unstable()));
            }
            break;
        }
        problem.set_reference(&step.z);
        current = step;
        // Thresholds for the chord corrector, which converges linearly: 4 iterations or
        // fewer is an easy step.
        ds = if iterations <= 4 {
            (ds * 1.4).min(options.max_step)
        } else if iterations >= 9 {
            (ds * 0.6).max(options.min_step)
        } else {
            ds
        };
    }
    branch
}

/// Locates every event between two consecutive points by a bracketed zero search along the
/// secant arclength from `a`.
fn locate(
    problem: &ClusterBranchProblem<'_>,
    a: &Step,
    b: &Step,
    ds: f64,
    options: &Continuation,
    skip_junctions: bool,
    found: &mut Vec<SpecialPoint>,
) {
    let mut located = Vec::new();
    for test in events(&a.probe, &b.probe, false) {
        let evaluate = |theta: f64| -> Option<(Vec<f64>, Probe)> {
            if theta == 0.0 {
                return Some((a.z.clone(), a.probe.clone()));
            }
            if theta == ds {
                // The corrector from the same prediction on the same hyperplane gave b.
                return Some((b.z.clone(), b.probe.clone()));
            }
            let predicted: Vec<f64> = a.z.iter().zip(&a.t).map(|(z, t)| z + theta * t).collect();
            let (z, _) = correct(problem, &predicted, &a.t, options.tolerance, true)?;
            let (t, det) = tangent(problem, &z, &a.t).ok()?;
            let probe = probe(problem, &z, &t, det).ok()?;
            Some((z, probe))
        };
        let value_at = |theta: f64| {
            evaluate(theta)
                .map(|(_, probe)| test.value(&probe))
                .filter(|v| v.is_finite())
        };
        let Some(theta) = bracketed_zero(ds, options.location_tolerance, value_at) else {
            continue;
        };
        let Some((z, probe)) = evaluate(theta) else {
            continue;
        };
        let Some(kind) = test.kind(&probe) else {
            continue;
        };
        // Where two clusters coincide the branch joins a state of larger isotropy: that junction
        // is the other branch's transverse point, not a bifurcation of this one.
        let d = problem.model().layout().unit_dimension;
        if skip_junctions && problem.state(&z).cluster_separation(d) < JUNCTION {
            continue;
        }
        if let (Test::Hopf(_), crate::continuation::SpecialKind::Hopf { frequency }) = (test, &kind)
        {
            if *frequency <= crate::tolerance::REAL_EIGENVALUE {
                continue;
            }
        }
        located.push((
            theta,
            SpecialPoint {
                kind,
                parameter: z[z.len() - 1],
                state: problem.state(&z),
                unstable_before: a.probe.unstable(),
                unstable_after: b.probe.unstable(),
                z,
            },
        ));
    }
    located.sort_by(|x, y| x.0.total_cmp(&y.0));
    found.extend(located.into_iter().map(|(_, p)| p));
}

/// A point on the branch through `z0` that leaves along `direction` (a unit vector in z):
/// Newton from z0 + h direction on the hyperplane orthogonal to `direction`.
pub fn step_onto_branch(
    problem: &ClusterBranchProblem<'_>,
    z0: &[f64],
    direction: &[f64],
    h: f64,
    options: &Continuation,
) -> Option<Vec<f64>> {
    let predicted: Vec<f64> = z0.iter().zip(direction).map(|(z, t)| z + h * t).collect();
    correct(problem, &predicted, direction, options.tolerance, false).map(|(z, _)| z)
}
