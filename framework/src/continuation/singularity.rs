//! Locating the cluster singularity: where the saddle node of the most unbalanced two-cluster
//! state, in the limit of a vanishing cluster fraction eps, meets the transverse bifurcation of
//! the synchronized state (the paper's Appendix B).
//!
//! For a value a of the second parameter, the two-cluster reduction with weights (eps, 1 - eps)
//! is continued along the synchronized state in the first parameter; its branch point b_T(a) is
//! the transverse bifurcation of sync. There the unbalanced branch is started along the
//! integrity null vector of sync and followed to its fold b_F(a). At the singularity the fold
//! passes through the branch point from one half of the unbalanced branch to the other, so the
//! fold's distance from the branch point, signed by its half, changes sign there; its zero is
//! found by the secant method.

use super::switching::null_vector;
use super::{continue_branch, step_onto_branch, ClusterBranchProblem, Continuation, SpecialKind};
use crate::equilibria::ClusterState;
use crate::model::Model;
use crate::reduce::ClusterField;
use crate::symmetry::Partition;

/// Distance of the first point of the unbalanced branch from the branch point. It bounds the
/// precision: a fold closer than this to the branch point is not seen.
const FIRST_STEP: f64 = 1e-7;

/// Folds closer than this to the branch point are artefacts of starting next to a degenerate
/// branch point, not the saddle node sought.
const SPURIOUS: f64 = 1e-6;

/// Why the singularity could not be located.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SingularityError {
    /// A step of the construction failed.
    #[error("cluster singularity: {0}")]
    Failed(String),
}

/// Where the singularity was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterSingularity {
    /// Value of the second parameter.
    pub second: f64,
    /// Value of the first (continued) parameter.
    pub first: f64,
    /// |b_F - b_T| at the returned point.
    pub gap: f64,
}

/// b_T(a) and the signed fold position b_T(a) + s |b_F(a) - b_T(a)|, s = +1 or -1 for the half
/// of the unbalanced branch (along +v or -v) that holds the fold.
#[allow(clippy::too_many_arguments)]
fn transverse_and_fold(
    model: &dyn Model,
    first: usize,
    second: usize,
    p: &[f64],
    sync: &[f64],
    frequency: Option<f64>,
    a: f64,
    window: (f64, f64),
    eps: f64,
) -> Result<(f64, f64), SingularityError> {
    let fail = |m: &str| SingularityError::Failed(m.to_string());
    let field = ClusterField::new(model, Partition::new(&[1, 1]).expect("two clusters"))
        .and_then(|f| f.with_cluster_fraction())
        .map_err(|e| SingularityError::Failed(e.to_string()))?;
    let mut base = p.to_vec();
    base.push(eps);
    base[second] = a;
    base[first] = window.0;
    let d = model.layout().unit_dimension;
    let clusters: Vec<f64> = sync.iter().chain(sync.iter()).copied().collect();
    let options = Continuation {
        max_points: 2000,
        ..Continuation::within(window.0, window.1)
    };
    // Sync in the two-cluster reduction: its branch point is the transverse bifurcation.
    let refined = ClusterState::solve_reduced(
        &field,
        &clusters,
        frequency,
        &base,
        &crate::equilibria::Newton::default(),
    )
    .map_err(|e| SingularityError::Failed(e.to_string()))?;
    let mut problem = ClusterBranchProblem::new(field, first, base.clone(), &refined.clusters);
    let z = problem.pack(&refined, window.0);
    let mut up = vec![0.0; z.len()];
    up[z.len() - 1] = 1.0;
    let sync_branch = continue_branch(&mut problem, &z, &up, &options);
    let branch_point = sync_branch
        .special
        .iter()
        .find(|s| s.kind == SpecialKind::BranchPoint)
        .ok_or_else(|| fail("no transverse bifurcation of sync in the window"))?;
    let b_t = branch_point.parameter;
    // The unbalanced branch leaves along the integrity null vector of sync, the small cluster
    // moving (1 - eps) of it and the large one -eps, which keeps the mean field.
    let mut at_point = base.clone();
    at_point[first] = b_t;
    let sync_state = ClusterState {
        partition: Partition::synchronized(model.layout().units),
        clusters: branch_point.state.clusters[..d].to_vec(),
        frequency: branch_point.state.frequency,
        residual: 0.0,
    };
    let v = null_vector(model, &sync_state, &at_point[..p.len()], 0)
        .ok_or_else(|| fail("no real null vector at the branch point"))?;
    let mut direction = vec![0.0; branch_point.z.len()];
    for c in 0..d {
        direction[c] = (1.0 - eps) * v[c];
        direction[d + c] = -eps * v[c];
    }
    let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
    direction.iter_mut().for_each(|x| *x /= norm);
    // The fold lies on one half of the unbalanced branch; which half changes at the singularity,
    // where the fold passes through the branch point. The signed distance (sign of the half)
    // therefore changes sign there, while |b_F - b_T| only touches zero.
    let mut best: Option<(f64, f64)> = None;
    for sign in [1.0, -1.0] {
        let field = ClusterField::new(model, Partition::new(&[1, 1]).expect("two clusters"))
            .and_then(|f| f.with_cluster_fraction())
            .map_err(|e| SingularityError::Failed(e.to_string()))?;
        let mut problem =
            ClusterBranchProblem::new(field, first, base.clone(), &branch_point.state.clusters);
        let signed: Vec<f64> = direction.iter().map(|x| sign * x).collect();
        let Some(start) =
            step_onto_branch(&problem, &branch_point.z, &signed, FIRST_STEP, &options)
        else {
            continue;
        };
        problem.set_reference(&start);
        let branch = continue_branch(&mut problem, &start, &signed, &options);
        for special in &branch.special {
            let distance = (special.parameter - b_t).abs();
            if special.kind == SpecialKind::Fold
                && distance > SPURIOUS
                && best.is_none_or(|(b, _)| distance < (b - b_t).abs())
            {
                best = Some((special.parameter, sign));
            }
        }
    }
    let (b_f, _) = best.ok_or_else(|| fail("the unbalanced branch has no fold in the window"))?;
    Ok((b_t, b_f))
}

/// The cluster singularity of `model` near (`second_guess`, first parameter in `window`),
/// with cluster fraction `eps` standing for the limit eps -> 0. `sync` is the unit state of the
/// synchronized state (with its frequency) and `p` the other parameters.
#[allow(clippy::too_many_arguments)]
pub fn cluster_singularity(
    model: &dyn Model,
    first: usize,
    second: usize,
    p: &[f64],
    sync: &ClusterState,
    second_guess: f64,
    window: (f64, f64),
    eps: f64,
) -> Result<ClusterSingularity, SingularityError> {
    // The fold meets the branch point tangentially: |b_F - b_T| ~ c (a - a_CS)^2. Its square root
    // is linear near the singularity, so the secant method on it converges.
    let h = |a: f64| {
        transverse_and_fold(
            model,
            first,
            second,
            p,
            &sync.clusters,
            sync.frequency,
            a,
            window,
            eps,
        )
        .map(|(t, f)| ((f - t).abs().sqrt(), t))
    };
    let (mut a0, mut a1) = (second_guess - 0.004, second_guess);
    let (mut h0, _) = h(a0)?;
    let (mut h1, mut b) = h(a1)?;
    for _ in 0..60 {
        if h1 < 1e-9 || (a1 - a0).abs() < 1e-12 || h1 == h0 {
            break;
        }
        let mut a2 = a1 - h1 * (a1 - a0) / (h1 - h0);
        // Past the singularity the fold (or the branch point itself) may be gone: shorten the
        // step until it is found again; a step below 1e-9 means converged.
        let found = loop {
            match h(a2) {
                Ok(value) => break Some(value),
                Err(_) if (a2 - a1).abs() > 1e-9 => a2 = 0.5 * (a1 + a2),
                Err(_) => break None,
            }
        };
        match found {
            Some((h2, b2)) => (a0, h0, a1, h1, b) = (a1, h1, a2, h2, b2),
            None => {
                h1 = 0.0;
                break;
            }
        }
    }
    let g1 = h1 * h1;
    Ok(ClusterSingularity {
        second: a1,
        first: b,
        gap: g1.abs(),
    })
}
