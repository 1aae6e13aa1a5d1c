//! Continuation of models without S_N structure (one unit, the trivial group) through their own
//! Jacobians: simple branch points located and switched at, folds beside them, range bounds.

use clusterfold_framework::continuation::{
    continue_branch, continue_through_branch_points, Branch, BranchStops, ClusterBranchProblem,
    Continuation, Refinement, SpecialKind,
};
use clusterfold_framework::equilibria::ClusterState;
use clusterfold_framework::model::Model;
use clusterfold_framework::reduce::{ClusterField, ReducedDerivative};
use clusterfold_framework::symmetry::Partition;
use clusterfold_framework::testing::models::{Lorenz, NormalForm, NormalFormKind};

/// The branch problem of a one-unit `model` in parameter `parameter` through `state` at the
/// parameters `p`, and the point z there.
fn problem<'a>(
    model: &'a dyn Model,
    state: &[f64],
    p: &[f64],
    parameter: usize,
) -> (ClusterBranchProblem<'a>, Vec<f64>) {
    let field = ClusterField::new(model, Partition::new(&[1]).unwrap()).unwrap();
    let start = ClusterState {
        partition: Partition::new(&[1]).unwrap(),
        clusters: state.to_vec(),
        frequency: None,
        residual: 0.0,
    };
    let problem = ClusterBranchProblem::new(field, parameter, p.to_vec(), state);
    let z = problem.pack(&start, p[parameter]);
    (problem, z)
}

/// The unit vector of increasing (`sign` = 1) or decreasing parameter in z.
fn along_parameter(length: usize, sign: f64) -> Vec<f64> {
    let mut direction = vec![0.0; length];
    direction[length - 1] = sign;
    direction
}

/// The located points of one kind, as parameter values.
fn located(branch: &Branch, label: &str) -> Vec<f64> {
    branch
        .special
        .iter()
        .filter(|s| s.kind.label() == label)
        .map(|s| s.parameter)
        .collect()
}

/// sigma = 10, beta = 8/3: the origin's pitchfork at rho = 1 and the Hopf point of C+- at
/// rho = 470/19 with frequency sqrt(beta (sigma + rho)) = sqrt(1760/19), after switching at
/// the pitchfork onto C+ and C-.
#[test]
fn lorenz_pitchfork_and_hopf_by_closed_form() {
    let lorenz = Lorenz::new();
    let (sigma, beta) = (10.0, 8.0 / 3.0);
    let (mut trivial, z) = problem(&lorenz, &[0.0; 3], &[sigma, 0.5, beta], 1);
    // The model's analytic J(x)v, not differences of the field, is what continuation uses.
    assert_eq!(
        trivial.field().derivative(),
        ReducedDerivative::ModelJacobianVectorProduct
    );
    let options = Continuation::within(0.0, 30.0);
    let origin = continue_branch(&mut trivial, &z, &along_parameter(4, 1.0), &options);
    assert_eq!(located(&origin, "BP").len(), 1, "{:?}", origin.special);
    assert!((located(&origin, "BP")[0] - 1.0).abs() < 1e-10);
    assert!(located(&origin, "LP").is_empty() && located(&origin, "HB").is_empty());
    let (branches, failures) = continue_through_branch_points(
        &trivial,
        vec![origin],
        1,
        &options,
        &BranchStops::closed_branches(),
    );
    assert!(failures.is_empty(), "{failures:?}");
    assert_eq!(branches.len(), 3, "the origin, C+ and C-");
    let hopf = 470.0 / 19.0;
    let mut signs = Vec::new();
    for born in &branches[1..] {
        assert_eq!((born.parent, born.depth), (Some((0, 0)), 1));
        let branch = &born.branch;
        // C+- themselves: x = y = +-sqrt(beta (rho - 1)), z = rho - 1 at every point.
        for point in &branch.points {
            let rho = point.parameter;
            let x = &point.state.clusters;
            let root = (beta * (rho - 1.0)).sqrt();
            assert!(
                (x[0].abs() - root).abs() < 1e-9 && (x[0] - x[1]).abs() < 1e-9,
                "rho {rho}: {x:?}"
            );
            assert!((x[2] - (rho - 1.0)).abs() < 1e-9);
        }
        signs.push(branch.points.last().unwrap().state.clusters[0].signum());
        let hopfs: Vec<_> = branch
            .special
            .iter()
            .filter_map(|s| match s.kind {
                SpecialKind::Hopf { frequency } => Some((s.parameter, frequency)),
                _ => None,
            })
            .collect();
        assert_eq!(hopfs.len(), 1, "{:?}", branch.special);
        let (rho, frequency) = hopfs[0];
        assert!(
            (rho - hopf).abs() < 1e-8,
            "Hopf at {rho}, closed form {hopf}"
        );
        assert!((frequency - (1760.0_f64 / 19.0).sqrt()).abs() < 1e-8);
    }
    signs.sort_by(f64::total_cmp);
    assert_eq!(signs, [-1.0, 1.0], "one half each side");
}

/// x' = (lambda - a) x - x^2 and x' = (lambda - a) x - x^3 with a = 0.37: the branch point of
/// x = 0 at lambda = a to 1e-10, and both halves of the crossing branch, x = lambda - a and
/// x^2 = lambda - a, followed after switching.
#[test]
fn transcritical_and_pitchfork_normal_forms_switch_to_the_crossing_branch() {
    let a = 0.37;
    for (kind, on_crossing) in [
        (
            NormalFormKind::Transcritical,
            (|x: f64, lambda: f64| x - (lambda - 0.37)) as fn(f64, f64) -> f64,
        ),
        (NormalFormKind::Pitchfork, |x, lambda| {
            x * x - (lambda - 0.37)
        }),
    ] {
        let model = NormalForm::new(kind);
        let (mut trivial, z) = problem(&model, &[0.0], &[0.0, a], 0);
        assert_eq!(
            trivial.field().derivative(),
            ReducedDerivative::ModelJacobian
        );
        let options = Continuation::within(-1.0, 1.0);
        let zero = continue_branch(&mut trivial, &z, &along_parameter(2, 1.0), &options);
        let points = located(&zero, "BP");
        assert_eq!(points.len(), 1, "{kind:?}: {:?}", zero.special);
        assert!((points[0] - a).abs() < 1e-10, "{kind:?}: {}", points[0]);
        assert_eq!(zero.special[0].refinement, Refinement::Converged);
        let (branches, failures) = continue_through_branch_points(
            &trivial,
            vec![zero],
            3,
            &options,
            &BranchStops::closed_branches(),
        );
        assert!(failures.is_empty(), "{kind:?}: {failures:?}");
        // The crossing branch, in two halves; its own branch point is the one already met.
        assert_eq!(branches.len(), 3, "{kind:?}");
        let mut sides = Vec::new();
        for born in &branches[1..] {
            let branch = &born.branch;
            assert!(branch.points.len() > 10, "{kind:?}: {:?}", branch.stop);
            for point in &branch.points {
                let x = point.state.clusters[0];
                assert!(
                    on_crossing(x, point.parameter).abs() < 1e-9,
                    "{kind:?}: {x}"
                );
            }
            sides.push(branch.points[5].state.clusters[0].signum());
        }
        sides.sort_by(f64::total_cmp);
        assert_eq!(sides, [-1.0, 1.0], "{kind:?}: one half each side of x = 0");
    }
}

/// x' = (y - a) x - x^3, y' = lambda - y^2 with a = 0.01, from (0, 1) down: the branch point
/// at y = a (lambda = a^2) and the fold at y = 0 lie in one step, and both are located; with
/// the lower bound between them, only the branch point is reported.
#[test]
fn a_branch_point_and_a_fold_in_one_step() {
    let a = 0.01;
    let model = NormalForm::new(NormalFormKind::FoldBesidePitchfork);
    let (mut upper, z) = problem(&model, &[0.0, 1.0], &[1.0, a], 0);
    let options = Continuation {
        step: 0.05,
        max_points: 200,
        ..Continuation::within(-1.0, 2.0)
    };
    let branch = continue_branch(&mut upper, &z, &along_parameter(3, -1.0), &options);
    // No point of the branch between the two events: they share one step.
    assert!(
        branch
            .points
            .iter()
            .all(|p| !(0.0..=a).contains(&p.state.clusters[1])),
        "{:?}",
        branch
            .points
            .iter()
            .map(|p| p.state.clusters[1])
            .collect::<Vec<_>>()
    );
    let kinds: Vec<&str> = branch.special.iter().map(|s| s.kind.label()).collect();
    assert_eq!(kinds, ["BP", "LP"], "{:?}", branch.special);
    let y: Vec<f64> = branch.special.iter().map(|s| s.state.clusters[1]).collect();
    assert!((y[0] - a).abs() < 1e-9 && y[1].abs() < 1e-9, "{y:?}");
    assert!((branch.special[0].parameter - a * a).abs() < 1e-10);
    assert!(branch.special[1].parameter.abs() < 1e-12);

    let (mut upper, z) = problem(&model, &[0.0, 1.0], &[1.0, a], 0);
    let bounded = Continuation {
        bounds: (0.5 * a * a, 2.0),
        ..options
    };
    let branch = continue_branch(&mut upper, &z, &along_parameter(3, -1.0), &bounded);
    let kinds: Vec<&str> = branch.special.iter().map(|s| s.kind.label()).collect();
    assert_eq!(kinds, ["BP"], "{:?}", branch.special);
    assert!((branch.special[0].parameter - a * a).abs() < 1e-10);

    // The mirror: from the lower half y = -sqrt(lambda) at lambda = 1e-5 down, the fold comes
    // first and the branch point after it, on the way back up, in one step; with the upper
    // bound between them only the fold is reported (the mutation run found the upper bound's
    // test unchecked).
    let start = [0.0, -(1e-5_f64).sqrt()];
    let (mut lower, z) = problem(&model, &start, &[1e-5, a], 0);
    let below = Continuation {
        bounds: (-1.0, 0.5 * a * a),
        ..options
    };
    let branch = continue_branch(&mut lower, &z, &along_parameter(3, -1.0), &below);
    let kinds: Vec<&str> = branch.special.iter().map(|s| s.kind.label()).collect();
    assert_eq!(kinds, ["LP"], "{:?}", branch.special);
    assert!(branch.special[0].parameter.abs() < 1e-12);
    let (mut lower, z) = problem(&model, &start, &[1e-5, a], 0);
    let branch = continue_branch(&mut lower, &z, &along_parameter(3, -1.0), &options);
    let kinds: Vec<&str> = branch.special.iter().map(|s| s.kind.label()).collect();
    assert_eq!(kinds, ["LP", "BP"], "{:?}", branch.special);
}

/// Stops: where x reaches a value (at the located crossing), at the first branch point, where
/// an observable reaches a value just before x does (the earlier stop wins), and a closed branch (the circle x^2 + (lambda - a)^2 = 1) traced once, by default.
#[test]
fn branches_stop_on_a_state_value_a_special_point_count_and_closing() {
    use clusterfold_framework::continuation::{continue_branch_until, StopReason};
    // The crossing branch x = lambda - a of the transcritical form, stopped at x = 0.2.
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::Transcritical);
    let (mut crossing, z) = problem(&model, &[0.1], &[a + 0.1, a], 0);
    let stops = BranchStops {
        coordinates: vec![(0, 0.2)],
        ..BranchStops::default()
    };
    let options = Continuation::within(-1.0, 2.0);
    let branch = continue_branch_until(
        &mut crossing,
        &z,
        &along_parameter(2, 1.0),
        &options,
        &stops,
    );
    assert_eq!(
        branch.stop,
        StopReason::CoordinateValue {
            coordinate: 0,
            value: 0.2
        }
    );
    let last = branch.points.last().unwrap();
    assert!((last.state.clusters[0] - 0.2).abs() < 1e-10, "{last:?}");
    assert!((last.parameter - (a + 0.2)).abs() < 1e-10);
    // Down from x = 0.1 the same branch meets its branch point at lambda = a, then stops.
    let (mut crossing, z) = problem(&model, &[0.1], &[a + 0.1, a], 0);
    let stops = BranchStops {
        special_points: vec![("BP", 1)],
        ..BranchStops::default()
    };
    let branch = continue_branch_until(
        &mut crossing,
        &z,
        &along_parameter(2, -1.0),
        &options,
        &stops,
    );
    assert_eq!(
        branch.stop,
        StopReason::SpecialPointCount {
            kind: "BP".into(),
            count: 1
        }
    );
    assert_eq!(located(&branch, "BP").len(), 1);
    assert!(branch.points.last().unwrap().parameter < a);
    assert!(branch.points.last().unwrap().parameter > a - options.max_step);
    // Two stops in one step, on the isola x^2 + (lambda - a)^2 = 1 up from (1, a): the
    // observable |x| = 0.6001 comes just before the coordinate x = 0.6 and ends the branch.
    let model = NormalForm::new(NormalFormKind::Isola);
    let (mut circle, z) = problem(&model, &[1.0], &[a, a], 0);
    let stops = BranchStops {
        coordinates: vec![(0, 0.6)],
        observables: vec![("radius".into(), 0.6001)],
        ..BranchStops::default()
    };
    let branch = continue_branch_until(&mut circle, &z, &along_parameter(2, 1.0), &options, &stops);
    assert_eq!(
        branch.stop,
        StopReason::ObservableValue {
            observable: "radius".into(),
            value: 0.6001
        }
    );
    let last = branch.points.last().unwrap();
    assert!((last.state.clusters[0] - 0.6001).abs() < 1e-10, "{last:?}");
    assert!((last.parameter - (a + (1.0f64 - 0.6001 * 0.6001).sqrt())).abs() < 1e-10);
    // The second fold counted across steps: up from (1, a) the isola folds at a + 1, then at
    // a - 1, where `stop_after = { LP = 2 }` ends it.
    let (mut circle, z) = problem(&model, &[1.0], &[a, a], 0);
    let stops = BranchStops {
        special_points: vec![("LP", 2)],
        ..BranchStops::default()
    };
    let branch = continue_branch_until(&mut circle, &z, &along_parameter(2, 1.0), &options, &stops);
    assert_eq!(
        branch.stop,
        StopReason::SpecialPointCount {
            kind: "LP".into(),
            count: 2
        }
    );
    let folds = located(&branch, "LP");
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!((folds[1] - (a - 1.0)).abs() < 1e-10, "{folds:?}");
    // The isola, from (x, lambda) = (1, a): once round, through both folds, and no more.
    let (mut circle, z) = problem(&model, &[1.0], &[a, a], 0);
    let branch = continue_branch(&mut circle, &z, &along_parameter(2, 1.0), &options);
    assert_eq!(branch.stop, StopReason::ClosedBranch);
    let mut folds = located(&branch, "LP");
    folds.sort_by(f64::total_cmp);
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!((folds[0] - (a - 1.0)).abs() < 1e-10 && (folds[1] - (a + 1.0)).abs() < 1e-10);
    // Every point on the circle, and the last one back beside the first.
    let angle = |p: &clusterfold_framework::continuation::BranchPoint| {
        p.state.clusters[0].atan2(p.parameter - a)
    };
    for p in &branch.points {
        let radius = p.state.clusters[0].hypot(p.parameter - a);
        assert!((radius - 1.0).abs() < 1e-10);
    }
    let (first, last) = (&branch.points[0], branch.points.last().unwrap());
    let turned = branch.points.len() as f64 * options.max_step;
    assert!(
        turned < 2.0 * std::f64::consts::TAU,
        "{} points",
        branch.points.len()
    );
    assert!(
        (angle(last) - angle(first)).abs() < 2.0 * options.max_step,
        "{}",
        angle(last)
    );
}

/// Invalid options end a branch at once, saying why, with no points.
#[test]
fn a_branch_with_invalid_options_fails_before_its_first_step() {
    use clusterfold_framework::continuation::{continue_branch_until, StopReason};
    let model = NormalForm::new(NormalFormKind::Transcritical);
    let (mut trivial, z) = problem(&model, &[0.0], &[-0.5, 0.0], 0);
    let options = Continuation {
        step: -0.01,
        ..Continuation::within(-1.0, 1.0)
    };
    let branch = continue_branch_until(
        &mut trivial,
        &z,
        &along_parameter(2, 1.0),
        &options,
        &BranchStops::default(),
    );
    assert!(branch.points.is_empty());
    assert!(
        matches!(branch.stop, StopReason::Failure(_)),
        "{:?}",
        branch.stop
    );
}

/// The one-unit test models pass the conformance check: their analytic Jacobians and J(x)v
/// agree with differences of their fields (the trivial group has nothing to be equivariant
/// under).
#[test]
fn the_one_unit_test_models_pass_the_conformance_check() {
    use clusterfold_framework::testing::Conformance;
    let lorenz = Lorenz::new();
    let report = Conformance::default()
        .check(&lorenz, &[10.0, 28.0, 8.0 / 3.0])
        .unwrap();
    assert!(report.jacobian_vector_product < 1e-8, "{report:?}");
    for kind in NormalFormKind::ALL {
        let model = NormalForm::new(kind);
        let report = Conformance::default().check(&model, &[0.7, 0.2]).unwrap();
        assert!(
            report.jacobian_vector_product < 1e-8,
            "{kind:?}: {report:?}"
        );
        assert!(report.jacobian.unwrap() < 1e-8, "{kind:?}: {report:?}");
    }
}

/// Switching where it cannot: at a fold (not a branch point), and at an isolated solution
/// x^2 + 2 (lambda - a)^2 = 0, where dG/dz vanishes but the branching equation
/// x^2 + 2 lambda^2 = 0 (c11 = -2, c22 = -4, c12 = 0: discriminant -8, -1/2 relative to the
/// largest coefficient squared) has no real root.
#[test]
fn switching_names_why_it_cannot_start_a_branch() {
    use clusterfold_framework::continuation::{
        branching_direction, BranchSwitchError, SpecialPoint,
    };
    let a = 0.3;
    let model = NormalForm::new(NormalFormKind::IsolatedPoint);
    let (isolated, z) = problem(&model, &[0.0], &[a, a], 0);
    let mut point = SpecialPoint {
        kind: SpecialKind::BranchPoint,
        parameter: a,
        state: isolated.state(&z),
        unstable_before: 0,
        unstable_after: 0,
        z: z.clone(),
        tangent: vec![0.0, 1.0],
        refinement: Refinement::Converged,
    };
    match branching_direction(&isolated, &point) {
        Err(BranchSwitchError::NotTransversal { discriminant }) => {
            assert!((discriminant + 0.5).abs() < 1e-6, "{discriminant}")
        }
        other => panic!("{other:?}"),
    }
    point.kind = SpecialKind::Fold;
    assert_eq!(
        branching_direction(&isolated, &point),
        Err(BranchSwitchError::NotBranchPoint { kind: "LP" })
    );
}

/// The branching equation's root, the direction of the crossing branch, in closed form: along
/// x = 3 lambda / 2 - a for the tilted transcritical form (3/2, 1)/|.|, along x = lambda - a for
/// the transcritical form (1, 1)/sqrt 2, along x for the pitchfork (the new
/// branch is vertical), and (1, 1, 0, 0)/sqrt 2 for the Lorenz pitchfork (C+- leave along
/// x = y).
#[test]
fn the_branching_equation_gives_the_crossing_branch_tangent() {
    use clusterfold_framework::continuation::branching_direction;
    let a = 0.37;
    let half = std::f64::consts::FRAC_1_SQRT_2;
    let transcritical = NormalForm::new(NormalFormKind::Transcritical);
    let pitchfork = NormalForm::new(NormalFormKind::Pitchfork);
    let lorenz = Lorenz::new();
    let tilted = NormalForm::new(NormalFormKind::TiltedTranscritical);
    let crossing = 1.5f64.hypot(1.0);
    // (model, state, parameters, continued parameter, the expected direction)
    type Case<'a> = (&'a dyn Model, Vec<f64>, Vec<f64>, usize, Vec<f64>);
    let cases: [Case; 4] = [
        (
            &tilted,
            vec![0.0],
            vec![0.0, a],
            0,
            vec![1.5 / crossing, 1.0 / crossing],
        ),
        (&transcritical, vec![0.0], vec![0.0, a], 0, vec![half, half]),
        (&pitchfork, vec![0.0], vec![0.0, a], 0, vec![1.0, 0.0]),
        (
            &lorenz,
            vec![0.0; 3],
            vec![10.0, 0.5, 8.0 / 3.0],
            1,
            vec![half, half, 0.0, 0.0],
        ),
    ];
    for (model, state, p, parameter, expected) in cases {
        let (mut trivial, z) = problem(model, &state, &p, parameter);
        let options = Continuation::within(-1.0, 30.0);
        let branch = continue_branch(&mut trivial, &z, &along_parameter(z.len(), 1.0), &options);
        let point = &branch.special[0];
        let tau = branching_direction(&trivial, point).unwrap();
        let dot: f64 = tau.iter().zip(&expected).map(|(a, b)| a * b).sum();
        assert!(
            (dot.abs() - 1.0).abs() < 1e-6,
            "{}: {tau:?} against {expected:?}",
            model.info().name
        );
    }
}

/// Restarting from a point known only by its location: the tangent through a regular point
/// of the isola and through its fold, and all four halves through a transcritical branch point.
#[test]
fn restarts_from_a_located_point_take_its_tangent_or_every_branch_through_it() {
    use clusterfold_framework::continuation::{branches_through_branch_point, tangent_through};
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::Isola);
    // On x^2 + (lambda - a)^2 = 1 at (x, a + mu) the tangent is (-mu, x) up to sign, the sign
    // chosen so that the parameter component is positive: at (0.6, a + 0.8), (-0.8, 0.6).
    // (dG/dlambda is a central difference: 1e-9.)
    for (x, mu) in [(0.6, 0.8), (-0.6, 0.8), (0.6, -0.8), (-0.6, -0.8)] {
        let (circle, z) = problem(&model, &[x], &[a + mu, a], 0);
        let t = tangent_through(&circle, &z).unwrap();
        let sign = f64::signum(x);
        assert!(
            (t[0] + sign * mu).abs() < 1e-9 && (t[1] - sign * x).abs() < 1e-9,
            "at ({x}, a + {mu}): {t:?}"
        );
    }
    // At the fold (0, a + 1) it is vertical, where bordering with the parameter is singular.
    let (circle, z) = problem(&model, &[0.0], &[a + 1.0, a], 0);
    let t = tangent_through(&circle, &z).unwrap();
    assert!(
        (t[0].abs() - 1.0).abs() < 1e-12 && t[1].abs() < 1e-12,
        "{t:?}"
    );

    // x' = (lambda - a) x - x^2 at its branch point (0, a): x = 0 and x = lambda - a, each
    // both ways, to the bounds.
    let model = NormalForm::new(NormalFormKind::Transcritical);
    let (crossing, z) = problem(&model, &[0.0], &[a, a], 0);
    let options = Continuation::within(a - 0.5, a + 0.5);
    let branches =
        branches_through_branch_point(&crossing, &z, &options, &BranchStops::default()).unwrap();
    assert_eq!(branches.len(), 4);
    let mut ends: Vec<(i64, i64)> = branches
        .iter()
        .map(|b| {
            assert!(b.special.is_empty(), "{:?}", b.special);
            let first = &b.points[0];
            let last = b.points.last().unwrap();
            let (x, mu) = (last.state.clusters[0], last.parameter - a);
            assert!((x * (mu - x)).abs() < 1e-10, "{last:?}");
            assert!(first.state.clusters[0].abs() + (first.parameter - a).abs() < 0.02);
            ((2.0 * mu).round() as i64, (2.0 * x).round() as i64)
        })
        .collect();
    ends.sort();
    assert_eq!(ends, [(-1, -1), (-1, 0), (1, 0), (1, 1)]);
    // With the branch point on a bound, the halves that would start beyond it are left out.
    for (bounds, expected) in [
        ((a, a + 0.5), [(1, 0), (1, 1)]),
        ((a - 0.5, a), [(-1, -1), (-1, 0)]),
    ] {
        let options = Continuation {
            bounds,
            ..Continuation::within(-1.0, 1.0)
        };
        let branches =
            branches_through_branch_point(&crossing, &z, &options, &BranchStops::default())
                .unwrap();
        let mut ends: Vec<(i64, i64)> = branches
            .iter()
            .map(|b| {
                let last = b.points.last().unwrap();
                let (x, mu) = (last.state.clusters[0], last.parameter - a);
                ((2.0 * mu).round() as i64, (2.0 * x).round() as i64)
            })
            .collect();
        ends.sort();
        assert_eq!(ends, expected, "{bounds:?}");
    }
    // A regular point is no branch point: the branching equation has no two-dimensional kernel.
    let (crossing, z) = problem(&model, &[0.0], &[a + 0.3, a], 0);
    assert!(matches!(
        branches_through_branch_point(&crossing, &z, &options, &BranchStops::default()),
        Err(clusterfold_framework::continuation::BranchSwitchError::NotSingular { defect })
            if (defect - 0.3).abs() < 1e-9
    ));
}

/// x' = x (1 - x^2 - (lambda - a)^2): the trivial branch's two pitchforks at lambda = a +- 1
/// are joined by the circle of equilibria. Depth 0 switches nowhere; at depth 2 the circle,
/// switched onto at the first pitchfork, meets the second again, which was already switched
/// at from the trivial branch: it is not switched at twice.
#[test]
fn a_branch_point_met_again_is_switched_at_once() {
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::JoinedPitchforks);
    let (mut trivial, z) = problem(&model, &[0.0], &[a - 2.0, a], 0);
    let options = Continuation::within(a - 2.0, a + 2.0);
    let first = continue_branch(&mut trivial, &z, &along_parameter(2, 1.0), &options);
    let mut pitchforks = located(&first, "BP");
    pitchforks.sort_by(f64::total_cmp);
    assert_eq!(pitchforks.len(), 2, "{pitchforks:?}");
    assert!((pitchforks[0] - (a - 1.0)).abs() < 1e-10 && (pitchforks[1] - (a + 1.0)).abs() < 1e-10);
    let stops = BranchStops::closed_branches();
    let (none, _) =
        continue_through_branch_points(&trivial, vec![first.clone()], 0, &options, &stops);
    assert_eq!(none.len(), 1);
    let (all, failures) =
        continue_through_branch_points(&trivial, vec![first], 2, &options, &stops);
    assert!(failures.is_empty(), "{failures:?}");
    // The trivial branch, and both halves of the circle from each pitchfork: each half goes
    // round the whole circle (through the other pitchfork) and closes.
    assert_eq!(
        all.len(),
        5,
        "{:?}",
        all.iter()
            .map(|b| (&b.parent, b.depth, &b.branch.stop))
            .collect::<Vec<_>>()
    );
    for switched in &all[1..] {
        assert_eq!(switched.depth, 1);
        for p in &switched.branch.points {
            let radius = p.state.clusters[0].hypot(p.parameter - a);
            assert!((radius - 1.0).abs() < 1e-9, "{p:?}");
        }
    }
}

/// A model without mean-field structure reduced to its discrete partition (a ring of
/// Stuart-Landau oscillators, every unit its own cluster) is the model itself: the reduced
/// field equals it, and its Jacobian, assembled column by column from the model's analytic
/// J(x)v, agrees with central differences.
#[test]
fn the_reduction_of_a_ring_to_its_discrete_partition_is_the_ring() {
    use clusterfold_framework::model::{finite_difference, VectorField};
    use clusterfold_framework::nalgebra::DMatrix;
    use clusterfold_framework::testing::models::StuartLandauRing;
    let ring = StuartLandauRing::new(3);
    let field = ClusterField::new(&ring, Partition::new(&[1, 1, 1]).unwrap()).unwrap();
    assert_eq!(
        field.derivative(),
        ReducedDerivative::ModelJacobianVectorProduct
    );
    assert!(field.has_analytic_jacobian());
    assert_eq!(field.parameters(), ring.parameters());
    let p: Vec<f64> = ring.parameters().iter().map(|s| s.default).collect();
    let x = [0.9, -0.2, 0.1, 0.7, -0.5, 0.3];
    let (mut reduced, mut full) = ([0.0; 6], [0.0; 6]);
    field.eval(&x, &p, &mut reduced).unwrap();
    ring.eval(&x, &p, &mut full).unwrap();
    assert_eq!(reduced, full);
    let (mut assembled, mut differenced) = (DMatrix::zeros(6, 6), DMatrix::zeros(6, 6));
    field.jacobian(&x, &p, &mut assembled).unwrap();
    finite_difference::jacobian(&ring, &x, &p, &mut differenced).unwrap();
    assert!(
        (&assembled - &differenced).amax() < 1e-7,
        "{assembled} {differenced}"
    );
}

/// A branch stops at its point limit with exactly that many points, said as the reason (the
/// mutation run found `full` untested on cluster branches).
#[test]
fn a_branch_stops_at_its_point_limit_with_exactly_that_many_points() {
    let lorenz = Lorenz::new();
    let (mut trivial, z) = problem(&lorenz, &[0.0; 3], &[10.0, 0.5, 8.0 / 3.0], 1);
    for max_points in [1, 2, 7] {
        let options = Continuation {
            max_points,
            ..Continuation::within(0.0, 30.0)
        };
        let branch = continue_branch(&mut trivial, &z, &along_parameter(4, 1.0), &options);
        assert_eq!(branch.points.len(), max_points);
        assert_eq!(
            branch.stop,
            clusterfold_framework::continuation::StopReason::PointLimit
        );
    }
}

/// A branch ends on its range bound exactly, with the state solved there, never past it: on
/// the circle x^2 + (lambda - a)^2 = 1, from (0.6, a + 0.8) up to the bound a + 0.9 the last
/// point is x = sqrt(1 - 0.81) at lambda = a + 0.9, and with the upper bound beyond the fold
/// at a + 1, the branch turns there and ends at the lower bound a - 0.55 on the lower half,
/// x = -sqrt(1 - 0.55^2); a start on its bound
/// that leaves it at once is the whole branch.
#[test]
fn branches_end_exactly_on_their_range_bounds() {
    use clusterfold_framework::continuation::StopReason;
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::Isola);
    for (bounds, direction, end) in [
        ((a - 1.5, a + 0.9), 1.0, (a + 0.9, 0.19_f64.sqrt())),
        (
            (a - 0.55, a + 1.5),
            1.0,
            (a - 0.55, -(1.0 - 0.55_f64.powi(2)).sqrt()),
        ),
        // Near the lower fold the bound meets the circle at x = +-0.31: the lower half's.
        (
            (a - 0.95, a + 1.5),
            1.0,
            (a - 0.95, -(1.0 - 0.95_f64.powi(2)).sqrt()),
        ),
    ] {
        let (mut circle, z) = problem(&model, &[0.6], &[a + 0.8, a], 0);
        let options = Continuation {
            step: 0.04,
            max_points: 500,
            bounds,
            ..Continuation::within(-1.0, 1.0)
        };
        let branch = continue_branch(&mut circle, &z, &along_parameter(2, direction), &options);
        assert_eq!(branch.stop, StopReason::ParameterBound, "{bounds:?}");
        let last = branch.points.last().unwrap();
        assert_eq!(last.parameter, end.0, "{bounds:?}");
        assert!((last.state.clusters[0] - end.1).abs() < 1e-10, "{last:?}");
        assert!(
            branch
                .points
                .iter()
                .all(|p| (bounds.0..=bounds.1).contains(&p.parameter)),
            "{bounds:?}"
        );
        // No point is repeated at the end: the step before it was strictly inside.
        let before = &branch.points[branch.points.len() - 2];
        assert!(before.parameter != end.0, "{before:?}");
    }
    let (mut circle, z) = problem(&model, &[0.6], &[a + 0.8, a], 0);
    let options = Continuation {
        bounds: (a + 0.8, a + 0.9),
        ..Continuation::within(-1.0, 1.0)
    };
    let branch = continue_branch(&mut circle, &z, &along_parameter(2, -1.0), &options);
    assert_eq!(branch.stop, StopReason::ParameterBound);
    assert_eq!(branch.points.len(), 1);
}

/// A located branch point carries the direction of the branch that met it (what branch
/// switching tells the followed branch from the crossing one by): on the crossing branch
/// x = lambda - a of x' = (lambda - a) x - x^2, followed up through the branch point at
/// lambda = a, it is (1, 1) / sqrt 2, a unit vector, whatever the step (the mutation run found
/// the secant's arithmetic unchecked: on the trivial branch x = 0, (0, 1), any sum or scale of
/// two points' z points the same way).
#[test]
fn a_branch_point_carries_the_unit_direction_of_the_branch_that_met_it() {
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::Transcritical);
    for step in [0.01, 0.03] {
        let (mut crossing, z) = problem(&model, &[-0.2], &[a - 0.2, a], 0);
        let options = Continuation {
            step,
            ..Continuation::within(a - 0.3, a + 0.3)
        };
        let branch = continue_branch(&mut crossing, &z, &along_parameter(2, 1.0), &options);
        let points: Vec<_> = branch
            .special
            .iter()
            .filter(|s| s.kind.label() == "BP")
            .collect();
        assert_eq!(points.len(), 1, "{:?}", branch.special);
        assert!((points[0].parameter - a).abs() < 1e-10);
        let t = &points[0].tangent;
        let half = 0.5f64.sqrt();
        assert!(
            (t[0] - half).abs() < 1e-6 && (t[1] - half).abs() < 1e-6,
            "step {step}: {t:?}"
        );
    }
}

/// A branch that ends where its field's domain ends: x' = sqrt(lambda - a) - x, followed down
/// the half parabola lambda = a + x^2 towards its end (0, a), where every corrector past it
/// fails (no solution, or lambda < a where the field is undefined): the step halves until it
/// is below the smallest, or the branch comes so close to the end that the tangent's
/// difference in lambda steps past it, and it stops there with that reason, every point on
/// the parabola, the last next to the end (the mutation run found the halving unchecked:
/// grown instead, the step never ends).
#[test]
fn a_branch_ends_where_the_field_is_undefined() {
    use clusterfold_framework::continuation::{ContinuationError, StopReason};
    use clusterfold_framework::model::FieldError;
    let a = 0.37;
    let model = NormalForm::new(NormalFormKind::DomainEnd);
    let (mut half, z) = problem(&model, &[0.5], &[a + 0.25, a], 0);
    let options = Continuation {
        min_step: 1e-6,
        ..Continuation::within(a - 1.0, a + 1.0)
    };
    let branch = continue_branch(&mut half, &z, &along_parameter(2, -1.0), &options);
    assert!(
        matches!(
            &branch.stop,
            StopReason::StepTooSmall
                | StopReason::Failure(ContinuationError::Field(FieldError::Domain(_)))
        ),
        "{:?}",
        branch.stop
    );
    for point in &branch.points {
        let (x, mu) = (point.state.clusters[0], point.parameter - a);
        assert!(mu >= 0.0 && (x - mu.sqrt()).abs() < 1e-9, "{point:?}");
    }
    let last = branch.points.last().unwrap();
    assert!(last.state.clusters[0] < 1e-2, "{last:?}");
}

/// Three units whose (2, 1) branch is the straight line (y_1, y_2) = (alpha, -2 alpha) into
/// the synchronized state at alpha = 0 (`StraightMerger`, c = 20). One step of fixed length from
/// alpha = 0.02 lands at alpha = 1e-6, the clusters 3e-6 apart but not yet past each other: the
/// branch ends there, merged, without a step beyond. The junction is located from that end;
/// from the other (alpha = 0.02) a Newton search runs to sync's second transverse point at
/// alpha = 1 / (2 c) = 0.025. On the way the branch point alpha = 1 / (4 c) is found.
#[test]
fn a_step_landing_on_a_merger_ends_the_branch_and_its_junction_is_found_from_that_end() {
    use clusterfold_framework::continuation::StopReason;
    use clusterfold_framework::testing::models::StraightMerger;
    let model = StraightMerger::new(3);
    let (alpha, c) = (0.02, 20.0);
    let p = [alpha, 0.0, c];
    let partition = Partition::new(&[2, 1]).unwrap();
    let field = ClusterField::new(&model, partition.clone()).unwrap();
    let start = ClusterState {
        partition,
        clusters: vec![alpha, -2.0 * alpha],
        frequency: None,
        residual: 0.0,
    };
    let mut line = ClusterBranchProblem::new(field, 0, p.to_vec(), &start.clusters);
    let z = line.pack(&start, alpha);
    assert_eq!(z.len(), 3);
    let landing = 1e-6;
    let step = (alpha - landing) * 6f64.sqrt();
    let options = Continuation {
        step,
        min_step: step,
        max_step: step,
        record_junctions: true,
        ..Continuation::within(-1.0, 1.0)
    };
    let branch = continue_branch(&mut line, &z, &along_parameter(3, -1.0), &options);
    assert_eq!(branch.stop, StopReason::ClustersMerged, "{branch:?}");
    assert_eq!(branch.points.len(), 2, "{:?}", branch.points);
    let last = &branch.points[1];
    assert!((last.parameter - landing).abs() < 1e-12, "{last:?}");
    let branch_points = located(&branch, "BP");
    assert_eq!(branch_points.len(), 2, "{:?}", branch.special);
    assert!(
        (branch_points[0] - 1.0 / (4.0 * c)).abs() < 1e-9,
        "{branch_points:?}"
    );
    assert!(
        branch_points[1].abs() < 1e-10,
        "junction at {branch_points:?}"
    );
}

/// The transcritical form with a hole of half-width 1e-9 about its branch point lambda = a,
/// where the field cannot be evaluated: the branch point's search runs into the hole, so the
/// point is kept, marked unrefined with the reason, at the nearest point evaluated (one
/// cluster: no junction is near, so nothing explains the failure away).
#[test]
fn a_branch_point_inside_a_hole_of_the_domain_is_reported_unrefined_beside_it() {
    use clusterfold_framework::continuation::Unevaluable;
    use clusterfold_framework::testing::models::HOLE;
    let a = 0.3;
    let model = NormalForm::new(NormalFormKind::HoledTranscritical);
    let (mut trivial, z) = problem(&model, &[0.0], &[a - 0.4, a], 0);
    let options = Continuation::within(a - 0.5, a + 0.5);
    let branch = continue_branch(&mut trivial, &z, &along_parameter(2, 1.0), &options);
    assert!(
        branch.points.last().unwrap().parameter > a + 0.4,
        "{:?}",
        branch.stop
    );
    let points: Vec<_> = branch
        .special
        .iter()
        .filter(|s| s.kind == SpecialKind::BranchPoint)
        .collect();
    assert_eq!(points.len(), 1, "{:?}", branch.special);
    let point = points[0];
    assert!(
        matches!(
            point.refinement,
            Refinement::Unrefined {
                reason: Unevaluable::Corrector,
                ..
            }
        ),
        "{:?}",
        point.refinement
    );
    // The search stopped at its first point in the hole: the nearer end of the step that
    // holds a (linear test function: the secant's first root is a itself).
    let after = branch.points.iter().position(|q| q.parameter > a).unwrap();
    let ends = [&branch.points[after - 1], &branch.points[after]];
    let nearer = ends
        .iter()
        .min_by(|p, q| (p.parameter - a).abs().total_cmp(&(q.parameter - a).abs()))
        .unwrap();
    assert_eq!(point.parameter, nearer.parameter, "{ends:?}");
    assert!((point.parameter - a).abs() >= HOLE);
    let Refinement::Unrefined { bracket, .. } = point.refinement else {
        unreachable!()
    };
    assert!((point.parameter - a).abs() <= bracket, "bracket {bracket}");
}
