//! The matrix-free continuation of relative equilibria (written for large fields) against the
//! dense cluster-branch engine on a system small enough for both: the balanced state of two
//! Stuart-Landau oscillators at c2 = 1, alpha = -0.25, followed down in beta, loses stability
//! in a Hopf bifurcation (the paper's Fig. 3(c) curve).

use clusterfold_framework::continuation::{
    continue_branch, ClusterBranchProblem, Continuation, RelativeEquilibriumContinuation,
    SpecialKind,
};
use clusterfold_framework::equilibria::{
    ClusterState, LeadingSpectrum, Newton, NewtonKrylov, RelativeEquilibriumSolution,
};
use clusterfold_framework::model::Model;
use clusterfold_framework::model::System;
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::symmetry::Generator;
use clusterfold_stuart_landau::StuartLandau;

/// The ensemble of `units` oscillators at (c2, alpha, beta) and its balanced cluster state,
/// solved densely on its reduction.
fn balanced(units: usize, c2: f64, alpha: f64, beta: f64) -> (System<StuartLandau>, ClusterState) {
    let system = StuartLandau::ensemble(units)
        .with("c2", c2)
        .unwrap()
        .with("alpha", alpha)
        .unwrap()
        .with("beta", beta)
        .unwrap();
    let p = system.parameters.values();
    let guess = system.model.named_state("balanced", p).unwrap();
    let state = ClusterState::solve(
        &system.model,
        guess.partition.clone(),
        &guess.clusters,
        guess.frequency,
        p,
        &Newton::default(),
    )
    .unwrap();
    (system, state)
}

/// The relative equilibrium of the full state `x` (frozen phase), from the dense state's
/// frequency: the matrix-free engine's start.
fn full_state(
    system: &System<StuartLandau>,
    x: &[f64],
    state: &ClusterState,
) -> RelativeEquilibriumSolution {
    NewtonKrylov::default()
        .solve_relative_equilibrium(
            &system.model,
            system.parameters.values(),
            &[Generator::PhaseRotation],
            x,
            &[state.frequency.unwrap_or(0.0)],
        )
        .unwrap()
}

#[test]
fn the_matrix_free_branch_finds_the_dense_engines_hopf_point() {
    let (system, state) = balanced(2, 1.0, -0.25, 2.0);
    let (model, p) = (&system.model, system.parameters.values());
    let beta = system.parameters.index_of("beta").unwrap();
    // The dense engine on the 1-1 reduction (which is the whole system for two units).
    let field = ClusterField::new(model, state.partition.clone()).unwrap();
    let mut problem = ClusterBranchProblem::new(field, beta, p.to_vec(), &state.clusters);
    let z = problem.pack(&state, 2.0);
    let mut down = vec![0.0; z.len()];
    down[z.len() - 1] = -1.0;
    let dense = continue_branch(&mut problem, &z, &down, &Continuation::within(1.0, 2.4));
    let dense_hopf: Vec<_> = dense
        .special
        .iter()
        .filter(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
        .collect();
    assert_eq!(dense_hopf.len(), 1, "{:?}", dense.special);
    // The matrix-free engine on the full state (the two units' cluster values in order).
    let generators = [Generator::PhaseRotation];
    let start = full_state(&system, &state.clusters, &state);
    let mut options = RelativeEquilibriumContinuation {
        continuation: Continuation::within(1.0, 2.4),
        solver: NewtonKrylov::default(),
        spectrum: Some(LeadingSpectrum {
            count: 3,
            ..LeadingSpectrum::default()
        }),
    };
    options.continuation.location_tolerance = 1e-10;
    let branch = options.follow(model, p, beta, &generators, &start, -1.0, &mut |_| true);
    let hopf: Vec<_> = branch
        .events
        .iter()
        .filter(|e| matches!(e.kind, SpecialKind::Hopf { .. }))
        .collect();
    assert_eq!(hopf.len(), 1, "{:?}", branch.events);
    let (
        SpecialKind::Hopf { frequency },
        SpecialKind::Hopf {
            frequency: dense_frequency,
        },
    ) = (&hopf[0].kind, &dense_hopf[0].kind)
    else {
        unreachable!()
    };
    assert!(
        (hopf[0].point.parameter - dense_hopf[0].parameter).abs() < 1e-8,
        "{} against {}",
        hopf[0].point.parameter,
        dense_hopf[0].parameter
    );
    assert!(
        (frequency - dense_frequency).abs() < 1e-7,
        "{frequency} vs {dense_frequency}"
    );
    assert_eq!(
        (hopf[0].unstable_before, hopf[0].unstable_after),
        (dense_hopf[0].unstable_before, dense_hopf[0].unstable_after)
    );
}

/// A genuine fold: the balanced 2-2 state of four oscillators at c2 = 2, alpha = 1.02 turns
/// back in beta at -1.0346211599 (the dense engine's LP of
/// `examples/paper/fig4_bifurcation_curves.toml`). The matrix-free branch of the full state
/// locates it as a fold, not as the tip of a pitchfork (the phase rotation moves the state at
/// full size), and goes on past it.
#[test]
fn the_matrix_free_branch_locates_a_fold_and_turns_with_it() {
    let (system, state) = balanced(4, 2.0, 1.02, -1.1);
    let (model, p) = (&system.model, system.parameters.values());
    let beta = system.parameters.index_of("beta").unwrap();
    assert_eq!(state.partition.sizes(), [2, 2]);
    // The full state: units 0, 1 in the first cluster, 2, 3 in the second.
    let (w1, w2) = (&state.clusters[..2], &state.clusters[2..]);
    let full: Vec<f64> = [w1, w1, w2, w2].concat();
    let generators = [Generator::PhaseRotation];
    let start = full_state(&system, &full, &state);
    let mut options = RelativeEquilibriumContinuation {
        continuation: Continuation::within(-1.2, -0.9),
        solver: NewtonKrylov::default(),
        spectrum: Some(LeadingSpectrum {
            count: 4,
            ..LeadingSpectrum::default()
        }),
    };
    options.continuation.step = 0.005;
    options.continuation.max_step = 0.01;
    options.continuation.max_points = 40;
    options.continuation.location_tolerance = 1e-10;
    let branch = options.follow(model, p, beta, &generators, &start, 1.0, &mut |_| true);
    assert_eq!(
        branch.points[0].parameter, -1.1,
        "the start is the first point"
    );
    let folds: Vec<_> = branch
        .events
        .iter()
        .filter(|e| e.kind == SpecialKind::Fold)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.events);
    assert!(
        (folds[0].point.parameter + 1.034_621_159_931_286_4).abs() < 1e-8,
        "fold at {}",
        folds[0].point.parameter
    );
    // Past the fold the branch comes back down in beta (towards sync, where it ends).
    let last = branch.points.last().unwrap().parameter;
    assert!(
        last < folds[0].point.parameter,
        "the branch turned: last beta {last}, stop {:?}",
        branch.stop
    );
}

/// Unusable options give an empty branch whose stop names the option; the point limit stops a
/// branch with exactly that many points.
#[test]
fn options_are_checked_and_the_point_limit_holds() {
    use clusterfold_framework::continuation::{
        ContinuationError, ContinuationOptionsError, StopReason,
    };
    let (system, state) = balanced(2, 1.0, -0.25, 2.0);
    let (model, p) = (&system.model, system.parameters.values());
    let beta = system.parameters.index_of("beta").unwrap();
    let generators = [Generator::PhaseRotation];
    let start = full_state(&system, &state.clusters, &state);
    let mut options = RelativeEquilibriumContinuation {
        continuation: Continuation::within(1.0, 2.4),
        solver: NewtonKrylov::default(),
        spectrum: None,
    };
    options.continuation.max_points = 3;
    let branch = options.follow(model, p, beta, &generators, &start, -1.0, &mut |_| true);
    assert_eq!(branch.stop, StopReason::PointLimit);
    assert_eq!(branch.points.len(), 3);
    assert!(branch
        .points
        .iter()
        .all(|p| p.leading.is_empty() && p.unstable == 0));
    options.continuation.step = 0.0;
    let branch = options.follow(model, p, beta, &generators, &start, -1.0, &mut |_| true);
    assert!(branch.points.is_empty());
    assert_eq!(
        branch.stop,
        StopReason::Failure(ContinuationError::Options(
            ContinuationOptionsError::NotPositive {
                name: "step",
                value: 0.0
            }
        ))
    );
    // An interrupt keeps the points found so far.
    options.continuation.step = 0.01;
    options.continuation.max_points = 100;
    let mut calls = 0;
    let branch = options.follow(model, p, beta, &generators, &start, -1.0, &mut |_| {
        calls += 1;
        calls < 4
    });
    assert_eq!(branch.stop, StopReason::Interrupted);
    assert_eq!(branch.points.len(), 4);
}
