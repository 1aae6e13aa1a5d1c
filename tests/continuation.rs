//! Continuation and the atlas against the paper's analytic results and direct simulation.

use clusterfold::framework::continuation::{
    atlas, Atlas, AtlasOptions, Continuation, SpecialKind, StopReason,
};
use clusterfold::framework::equilibria::{
    rotation_generator, ClusterState, Newton, DEFAULT_TOLERANCE,
};
use clusterfold::framework::integrate::{solve, DormandPrince, Sampling, Trajectory};
use clusterfold::framework::linalg::{eigenvalues, DMatrix};
use clusterfold::framework::model::{Model, Parameters, VectorField};
use clusterfold::framework::random::Random;
use clusterfold::framework::reduce::{ClusterField, PolarField};
use clusterfold::stuart_landau::StuartLandau;

const ALPHA: f64 = 1.12;
const C2: f64 = 2.0;

fn parameters(model: &StuartLandau, beta: f64) -> Vec<f64> {
    Parameters::defaults(model.parameters())
        .with("c2", C2)
        .and_then(|p| p.with("alpha", ALPHA))
        .and_then(|p| p.with("beta", beta))
        .unwrap()
        .values()
        .to_vec()
}

/// The atlas of `model` over beta in [low, high] at parameters `p` (beta is replaced).
fn atlas_at(model: &StuartLandau, mut p: Vec<f64>, low: f64, high: f64, clusters: usize) -> Atlas {
    p[2] = low;
    let sync = ClusterState::solve_named(model, "sync", &p, &Newton::default()).unwrap();
    let options = AtlasOptions {
        max_clusters: clusters,
        ..AtlasOptions::within(low, high)
    };
    atlas(model, 2, &p, &sync, &options)
}

fn compute(model: &StuartLandau, low: f64, high: f64, clusters: usize) -> Atlas {
    atlas_at(model, parameters(model, low), low, high, clusters)
}

/// The roots beta_1 < beta_2 of Eq. (6) at alpha = 1.12, c2 = 2.
fn sync_roots() -> (f64, f64) {
    let root = (C2 * C2 - ALPHA * ALPHA - 2.0 * ALPHA).sqrt();
    (-C2 - root, -C2 + root)
}

#[test]
fn sync_transverse_points_are_the_roots_of_equation_six() {
    let model = StuartLandau::new(16);
    let result = compute(&model, -4.0, -0.8, 2);
    let sync = &result.branches[0].branch;
    let found: Vec<f64> = sync
        .special
        .iter()
        .filter(|s| matches!(s.kind, SpecialKind::Transverse { cluster: 0, .. }))
        .map(|s| s.parameter)
        .collect();
    let (beta1, beta2) = sync_roots();
    assert_eq!(found.len(), 2, "{found:?}");
    assert!((found[0] - beta1).abs() < 1e-8, "{} vs {beta1}", found[0]);
    assert!((found[1] - beta2).abs() < 1e-8, "{} vs {beta2}", found[1]);
    // N - 1 = 15 directions become unstable at once: the equivariant branch point.
    assert_eq!(
        sync.special[0].unstable_after - sync.special[0].unstable_before,
        15
    );
}

#[test]
fn every_two_cluster_branch_comes_out_of_sync_and_returns_to_it() {
    let model = StuartLandau::new(16);
    let result = compute(&model, -4.0, -0.8, 2);
    let (beta1, beta2) = sync_roots();
    let mut partitions: Vec<String> = Vec::new();
    for branch in result.branches.iter().skip(1) {
        let first = &branch.branch.points[0];
        let last = branch.branch.points.last().unwrap();
        partitions.push(first.state.partition.label());
        assert!(
            (first.parameter - beta1).abs() < 0.01,
            "{} starts at {}",
            first.state.partition,
            first.parameter
        );
        assert_eq!(
            branch.branch.stop,
            StopReason::ClustersMerged,
            "{}",
            first.state.partition
        );
        // It ends where it meets sync again: at beta_2, within one step.
        assert!(
            (last.parameter - beta2).abs() < 0.05,
            "{} ends at {}",
            first.state.partition,
            last.parameter
        );
        let gap = last
            .state
            .clusters
            .chunks(2)
            .map(|w| (w[0].hypot(w[1]) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(
            gap < 0.02,
            "{} ends {gap} away from |W| = 1",
            first.state.partition
        );
    }
    partitions.sort();
    partitions.dedup();
    let expected: Vec<String> = (1..=8)
        .map(|x| format!("{}-{x}", 16 - x))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(partitions, expected);
}

#[test]
fn special_points_satisfy_their_defining_conditions() {
    let mut checked = [0usize; 3];
    for units in [4, 16] {
        let model = StuartLandau::new(units);
        let result = compute(&model, -4.0, -0.8, if units == 4 { 3 } else { 2 });
        for branch in &result.branches {
            for special in &branch.branch.special {
                let p = parameters(&model, special.parameter);
                let field = ClusterField::new(&model, special.state.partition.clone()).unwrap();
                // F = 0 in the co-rotating frame.
                let n = field.dimension();
                let mut f = vec![0.0; n];
                field.eval(&special.state.clusters, &p, &mut f).unwrap();
                let omega = special.state.frequency.unwrap();
                let t = rotation_generator(&field);
                let residual = (0..n)
                    .map(|i| {
                        (f[i]
                            - omega
                                * (0..n)
                                    .map(|j| t[(i, j)] * special.state.clusters[j])
                                    .sum::<f64>())
                        .abs()
                    })
                    .fold(0.0, f64::max);
                assert!(residual < 1e-9, "{:?} residual {residual:e}", special.kind);
                let stability = special
                    .state
                    .stability(&field, &p, DEFAULT_TOLERANCE)
                    .unwrap();
                match special.kind {
                    SpecialKind::Fold => {
                        // The reduced Jacobian: the polar (S^1-reduced) system, whose zero
                        // eigenvalue at a fold is simple. (In Cartesian co-rotating coordinates
                        // it sits in a Jordan block with the neutral mode.)
                        let polar = PolarField::new(
                            ClusterField::new(&model, special.state.partition.clone()).unwrap(),
                        )
                        .unwrap();
                        let y = polar.from_cartesian(&special.state.clusters);
                        let m = polar.dimension();
                        let mut jacobian = DMatrix::zeros(m, m);
                        polar.jacobian(&y, &p, &mut jacobian).unwrap();
                        let smallest = eigenvalues(&jacobian)
                            .unwrap()
                            .iter()
                            .map(|z| z.norm())
                            .fold(f64::INFINITY, f64::min);
                        assert!(
                            smallest < 1e-8,
                            "LP of {}: smallest eigenvalue {smallest:e}",
                            special.state.partition
                        );
                        checked[0] += 1;
                    }
                    SpecialKind::Hopf { frequency } => {
                        let crossing = stability
                            .system_orbit
                            .eigenvalues
                            .iter()
                            .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
                            .unwrap();
                        assert!(
                            crossing.re.abs() < 1e-8
                                && (crossing.im.abs() - frequency).abs() < 1e-6
                        );
                        checked[1] += 1;
                    }
                    SpecialKind::Transverse { cluster, .. } => {
                        let integrity = stability
                            .integrity
                            .iter()
                            .find(|c| c.cluster == cluster)
                            .unwrap();
                        let closest = integrity
                            .exponents
                            .eigenvalues
                            .iter()
                            .map(|z| z.re.abs())
                            .fold(f64::INFINITY, f64::min);
                        assert!(
                            closest < 1e-8,
                            "T of {}: integrity exponent {closest:e}",
                            special.state.partition
                        );
                        checked[2] += 1;
                    }
                    SpecialKind::BranchPoint => {}
                }
            }
        }
    }
    assert!(
        checked[0] >= 10 && checked[2] >= 20,
        "checked LP, HB, T: {checked:?}"
    );
}

#[test]
fn four_oscillators_show_the_paper_fig5_scenario() {
    let model = StuartLandau::new(4);
    let result = compute(&model, -3.2, -0.8, 3);
    let labels: Vec<String> = result
        .branches
        .iter()
        .map(|b| b.branch.points[0].state.partition.label())
        .collect();
    for expected in ["4", "3-1", "2-2", "2-1-1"] {
        assert!(
            labels.iter().any(|l| l == expected),
            "{expected} missing from {labels:?}"
        );
    }
    // The 3-1 branches fold at the ends of their stable ranges and are stabilised by transverse
    // points in between: stable for -1.6 <~ beta <~ -1.2 and -2.9 <~ beta <~ -1.7 (the paper's
    // Fig. 5(a) description).
    let folds: Vec<f64> = result
        .branches
        .iter()
        .filter(|b| b.branch.points[0].state.partition.label() == "3-1")
        .flat_map(|b| b.branch.special.iter())
        .filter(|s| s.kind == SpecialKind::Fold)
        .map(|s| s.parameter)
        .collect();
    assert!(
        folds.iter().any(|&b| (b + 2.9206).abs() < 1e-3),
        "{folds:?}"
    );
    assert!(
        folds.iter().any(|&b| (b + 1.1280).abs() < 1e-3),
        "{folds:?}"
    );
}

/// Distance between two states modulo the phase rotation.
fn distance_modulo_rotation(a: &[f64], b: &[f64]) -> f64 {
    // Rotate b so that its unit 0 has a's phase.
    let angle = a[1].atan2(a[0]) - b[1].atan2(b[0]);
    let (s, c) = angle.sin_cos();
    a.chunks(2)
        .zip(b.chunks(2))
        .map(|(x, y)| {
            ((x[0] - (c * y[0] - s * y[1])).powi(2) + (x[1] - (s * y[0] + c * y[1])).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn stable_branch_points_persist_in_direct_simulation_and_unstable_ones_leave() {
    let model = StuartLandau::new(16);
    let result = compute(&model, -4.0, -0.8, 2);
    let eight_eight = result
        .branches
        .iter()
        .find(|b| b.branch.points[0].state.partition.label() == "8-8")
        .unwrap();
    let stable = eight_eight
        .branch
        .points
        .iter()
        .find(|p| p.unstable == 0 && (p.parameter + 1.6).abs() < 0.1)
        .unwrap();
    let unstable = eight_eight
        .branch
        .points
        .iter()
        .find(|p| p.unstable > 0 && p.parameter < -2.2 && p.state.cluster_separation(2) > 0.05)
        .unwrap();
    let mut rng = Random::seeded(3);
    for (point, should_stay) in [(stable, true), (unstable, false)] {
        let p = parameters(&model, point.parameter);
        let x = point.state.full_state(2);
        let x0: Vec<f64> = x.iter().map(|v| v + 1e-8 * rng.normal()).collect();
        let mut trajectory = Trajectory::default();
        let end = solve(
            &model,
            &p,
            &DormandPrince::new(1e-11, 1e-12),
            0.0,
            300.0,
            &x0,
            &Sampling::Final,
            &mut trajectory,
        )
        .unwrap()
        .state;
        let distance = distance_modulo_rotation(&x, &end);
        if should_stay {
            assert!(
                distance < 1e-6,
                "stable point at beta = {} moved {distance:e}",
                point.parameter
            );
        } else {
            assert!(
                distance > 1e-3,
                "unstable point at beta = {} stayed within {distance:e}",
                point.parameter
            );
        }
    }
}

#[test]
fn numerically_located_cluster_singularity_agrees_with_appendix_b() {
    use clusterfold::framework::continuation::cluster_singularity;
    use clusterfold::stuart_landau::analytic;
    let model = StuartLandau::new(2);
    // c2 = 2 is the issue's case; the others check that the agreement is not a coincidence of
    // one parameter point.
    for c2 in [2.0, 1.0, 3.0] {
        let (alpha, beta) = analytic::cluster_singularities(c2)[1];
        let p = Parameters::defaults(model.parameters())
            .with("c2", c2)
            .and_then(|p| p.with("alpha", alpha - 0.01))
            .and_then(|p| p.with("beta", beta + 0.05))
            .unwrap()
            .values()
            .to_vec();
        let sync = ClusterState::solve_named(&model, "sync", &p, &Newton::default()).unwrap();
        // Newton's method in (beta, alpha) from a guess 0.01 away in alpha and 0.05 in beta.
        let found =
            cluster_singularity(&model, 2, 1, &p, &sync, (beta + 0.05, alpha - 0.01)).unwrap();
        eprintln!(
            "c2 = {c2}: alpha {} (Appendix B {alpha}), beta {} ({beta}), {} iterations",
            found.second, found.first, found.iterations
        );
        assert!(
            (found.second - alpha).abs() < 1e-6,
            "c2 = {c2}: alpha {} vs {alpha}",
            found.second
        );
        assert!(
            (found.first - beta).abs() < 1e-6,
            "c2 = {c2}: beta {} vs {beta}",
            found.first
        );
    }
}

#[test]
fn two_parameter_curves_pass_through_the_one_parameter_points() {
    use clusterfold::framework::continuation::{special_curve, ClusterBranchProblem};
    let model = StuartLandau::new(16);
    let at = |alpha: f64| {
        let mut p = parameters(&model, -4.0);
        p[1] = alpha;
        (atlas_at(&model, p.clone(), -4.0, -0.8, 2), p)
    };
    let special = |atlas: &Atlas,
                   label: &str,
                   kind: &str|
     -> Vec<clusterfold::framework::continuation::SpecialPoint> {
        atlas
            .branches
            .iter()
            .filter(|b| b.branch.points[0].state.partition.label() == label)
            .flat_map(|b| b.branch.special.iter().cloned())
            .filter(|s| s.kind.label() == kind)
            .collect()
    };
    let (here, p) = at(1.12);
    let (there, _) = at(1.10);
    for (label, kind) in [("12-4", "LP"), ("8-8", "T")] {
        let start = special(&here, label, kind)
            .into_iter()
            .min_by(|a, b| a.parameter.total_cmp(&b.parameter))
            .unwrap();
        let target = special(&there, label, kind)
            .into_iter()
            .min_by(|a, b| a.parameter.total_cmp(&b.parameter))
            .unwrap();
        let field = ClusterField::new(&model, start.state.partition.clone()).unwrap();
        let problem = ClusterBranchProblem::new(field, 2, p.clone(), &start.state.clusters);
        let curve =
            special_curve(&problem, &start, 1, [(-4.0, -0.8), (1.0, 1.2)], 0.005, 400).unwrap();
        // The curve passes through its own start ...
        assert!(curve
            .points
            .iter()
            .any(|&(b, a)| (b - start.parameter).abs() < 1e-9 && (a - 1.12).abs() < 1e-12));
        // ... and, between its points on either side of alpha = 1.10, through the one-parameter
        // point found independently there.
        let crossing = curve
            .points
            .windows(2)
            .find(|w| (w[0].1 - 1.10) * (w[1].1 - 1.10) <= 0.0)
            .unwrap();
        let s = (1.10 - crossing[0].1) / (crossing[1].1 - crossing[0].1);
        let beta = crossing[0].0 + s * (crossing[1].0 - crossing[0].0);
        assert!(
            (beta - target.parameter).abs() < 1e-4,
            "{label} {kind}: curve at alpha = 1.10 has beta {beta}, the branch {}",
            target.parameter
        );
    }
}

#[test]
fn hopf_curves_hold_the_one_parameter_hopf_points_and_end_at_bogdanov_takens() {
    use clusterfold::framework::continuation::{special_curve, ClusterBranchProblem, MeetingKind};
    use clusterfold::framework::continuation::{Continuation, SpecialKind};
    // Paper Fig. 3 (c2 = 1): the balanced state of two oscillators turns unstable through a
    // Hopf bifurcation near beta = 1.72 at alpha = -0.25.
    let model = StuartLandau::new(2);
    let base = |alpha: f64, beta: f64| {
        Parameters::defaults(model.parameters())
            .with("c2", 1.0)
            .and_then(|p| p.with("alpha", alpha))
            .and_then(|p| p.with("beta", beta))
            .unwrap()
            .values()
            .to_vec()
    };
    // The Hopf point of the branch at fixed alpha through a state near beta_start.
    let hopf = |alpha: f64, beta_start: f64, guess: &ClusterState| {
        let p = base(alpha, beta_start);
        let state = ClusterState::solve(
            &model,
            guess.partition.clone(),
            &guess.clusters,
            guess.frequency,
            &p,
            &Newton::default(),
        )
        .unwrap();
        let field = ClusterField::new(&model, state.partition.clone()).unwrap();
        let mut problem = ClusterBranchProblem::new(field, 2, p.clone(), &state.clusters);
        let z = problem.pack(&state, beta_start);
        let mut down = vec![0.0; z.len()];
        down[z.len() - 1] = -1.0;
        let options = Continuation::within(beta_start - 0.5, beta_start + 0.01);
        let branch = clusterfold::framework::continuation::continue_branch(
            &mut problem,
            &z,
            &down,
            &options,
        );
        let point = branch
            .special
            .into_iter()
            .find(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
            .expect("a Hopf point on the branch");
        (point, p)
    };
    let guess = model.named_state("balanced", &base(-0.25, 2.0)).unwrap();
    let guess = ClusterState {
        partition: guess.partition,
        clusters: guess.clusters,
        frequency: guess.frequency,
        residual: 0.0,
    };
    let (start, p) = hopf(-0.25, 2.0, &guess);
    assert!(
        (start.parameter - 1.7181).abs() < 1e-3,
        "{}",
        start.parameter
    );
    let field = ClusterField::new(&model, start.state.partition.clone()).unwrap();
    let problem = ClusterBranchProblem::new(field, 2, p, &start.state.clusters);
    let curve = special_curve(&problem, &start, 1, [(1.0, 2.4), (-1.5, 0.8)], 0.01, 400).unwrap();
    assert!(curve.points.len() > 50, "{} points", curve.points.len());
    // Independent check: at three values of alpha along the curve, one-parameter continuation
    // from the curve's state (moved 0.05 up in beta) finds a Hopf point where the curve is.
    for &i in &[
        curve.points.len() / 5,
        curve.points.len() / 2,
        4 * curve.points.len() / 5,
    ] {
        let (beta, alpha) = curve.points[i];
        let (found, _) = hopf(alpha, beta + 0.05, &curve.states[i]);
        assert!(
            (found.parameter - beta).abs() < 1e-6,
            "alpha {alpha}: the curve has beta {beta}, continuation {}",
            found.parameter
        );
    }
    // The curve ends in a Bogdanov-Takens point: a double zero of the system-orbit exponents.
    let bt = curve
        .meetings
        .iter()
        .find(|m| m.kind == MeetingKind::BogdanovTakens)
        .expect("a Bogdanov-Takens point");
    let stability = bt
        .state
        .stability(
            &ClusterField::new(&model, bt.state.partition.clone()).unwrap(),
            &base(bt.second, bt.first),
            DEFAULT_TOLERANCE,
        )
        .unwrap();
    let mut sizes: Vec<f64> = stability
        .system_orbit
        .eigenvalues
        .iter()
        .map(|z| z.norm())
        .collect();
    sizes.sort_by(f64::total_cmp);
    // A double zero moves like the square root of a perturbation: 1e-3 in the eigenvalues is
    // about 1e-6 in the parameters (the curve's test function carries a difference error of
    // about 1e-9).
    assert!(
        sizes[0] < 1e-3 && sizes[1] < 1e-3,
        "{:?}",
        stability.system_orbit
    );
    assert!(sizes[2] > 0.1, "{:?}", stability.system_orbit);
    eprintln!(
        "BT at beta {}, alpha {}; |exponents| {sizes:?}",
        bt.first, bt.second
    );
}

#[test]
fn the_atlas_of_sixty_four_units_has_every_two_cluster_partition_in_both_directions() {
    // The most unbalanced branches (63-1, 62-2) start closest to a degenerate branch point;
    // a corrector change once lost them while N = 16 still came out whole.
    let model = StuartLandau::new(64);
    let atlas = compute(&model, -4.0, -0.8, 2);
    for small in 1..=32usize {
        let label = format!("{}-{small}", 64 - small);
        let count = atlas
            .branches
            .iter()
            .filter(|b| b.branch.points[0].state.partition.label() == label)
            .count();
        let expected = if small == 32 { 1 } else { 2 };
        assert_eq!(count, expected, "branches of {label}");
    }
}

/// The branch at parameter `beta_start` of the named `state` of two oscillators (c2 = 2,
/// alpha = `alpha`), continued in beta over `range` both ways, with junctions recorded.
fn two_oscillator_branches(
    state: &str,
    alpha: f64,
    beta_start: f64,
    range: (f64, f64),
) -> (
    clusterfold::framework::continuation::ClusterBranchProblem<'static>,
    Vec<clusterfold::framework::continuation::Branch>,
) {
    use clusterfold::framework::continuation::{continue_branch, ClusterBranchProblem};
    let model: &'static StuartLandau = Box::leak(Box::new(StuartLandau::new(2)));
    let mut p = parameters(model, beta_start);
    p[1] = alpha;
    let start = ClusterState::solve_named(model, state, &p, &Newton::default()).unwrap();
    let field = ClusterField::new(model, start.partition.clone()).unwrap();
    let problem = ClusterBranchProblem::new(field, 2, p, &start.clusters);
    let options = Continuation {
        record_junctions: true,
        ..Continuation::within(range.0, range.1)
    };
    let branches = [1.0, -1.0]
        .iter()
        .map(|&sign| {
            let mut problem = problem.clone();
            let z = problem.pack(&start, beta_start);
            let mut direction = vec![0.0; z.len()];
            direction[z.len() - 1] = sign;
            continue_branch(&mut problem, &z, &direction, &options)
        })
        .collect();
    (problem, branches)
}

#[test]
fn branch_point_curves_of_the_anti_phase_state_are_the_papers_eq_7() {
    use clusterfold::framework::continuation::{special_curve, ClusterBranchProblem, MeetingKind};
    // The balanced states branch off the anti-phase state u_a = (W, -W) in pitchforks that
    // break its symmetry (swap the oscillators and turn by pi). On u_a the antisymmetric block
    // of the Jacobian is [[3 alpha - 2, -beta], [beta - 2 c2 (1 - alpha), alpha]]: its
    // determinant is the paper's Eq. (7), alpha^2 + beta^2 - 2 (1 - alpha)(alpha + beta c2),
    // and its trace 4 alpha - 2 vanishes with it at alpha = 1/2 (a double zero: BT).
    let eq7 = |alpha: f64, beta: f64| {
        alpha * alpha + beta * beta - 2.0 * (1.0 - alpha) * (alpha + beta * C2)
    };
    let alpha = 0.3;
    let (problem, branches) = two_oscillator_branches("anti-phase", alpha, 0.5, (-1.0, 3.0));
    let points: Vec<_> = branches
        .iter()
        .flat_map(|b| b.special.iter())
        .filter(|s| s.kind == SpecialKind::BranchPoint)
        .collect();
    // Eq. (7) at alpha = 0.3, c2 = 2: beta^2 - 2.8 beta - 0.33 = 0.
    let roots = [1.4 - (1.96f64 + 0.33).sqrt(), 1.4 + (1.96f64 + 0.33).sqrt()];
    assert_eq!(points.len(), 2, "{points:?}");
    for root in roots {
        assert!(
            points.iter().any(|s| (s.parameter - root).abs() < 1e-8),
            "no branch point at {root}: {:?}",
            points.iter().map(|s| s.parameter).collect::<Vec<_>>()
        );
    }
    let start = points[0];
    let problem = ClusterBranchProblem::new(
        problem.field().clone(),
        2,
        problem.parameters_at(&start.z),
        &start.state.clusters,
    );
    let curve = special_curve(&problem, start, 1, [(-1.0, 3.0), (-0.5, 0.95)], 0.02, 2000)
        .expect("the branch point is continued");
    assert!(curve.points.len() > 100, "{} points", curve.points.len());
    for ((beta, alpha), state) in curve.points.iter().zip(&curve.states) {
        assert!(
            eq7(*alpha, *beta).abs() < 1e-8,
            "Eq. (7) = {:e} at ({beta}, {alpha})",
            eq7(*alpha, *beta)
        );
        // The curve stays on the anti-phase state: W_2 = -W_1, |W|^2 = 1 - alpha.
        let w = &state.clusters;
        assert!(
            (w[2] + w[0]).abs() < 1e-9 && (w[3] + w[1]).abs() < 1e-9,
            "{w:?}"
        );
        assert!((w[0] * w[0] + w[1] * w[1] - (1.0 - alpha)).abs() < 1e-9);
    }
    // The curve passes alpha = 1/2 twice within the window, at beta = 1 -+ sqrt(5)/2.
    let bt: Vec<_> = curve
        .meetings
        .iter()
        .filter(|m| m.kind == MeetingKind::BogdanovTakens)
        .collect();
    assert_eq!(bt.len(), 2, "{:?}", curve.meetings);
    for m in bt {
        assert!((m.second - 0.5).abs() < 1e-8, "{m:?}");
        assert!(
            ((m.first - 1.0).abs() - 5f64.sqrt() / 2.0).abs() < 1e-8,
            "{m:?}"
        );
    }
}

#[test]
fn the_balanced_branch_ends_in_a_junction_with_sync_continued_along_eq_6() {
    use clusterfold::framework::continuation::{special_curve, ClusterBranchProblem};
    // At alpha = 1.12 the balanced two-oscillator state grows out of sync where sync's
    // transverse exponent vanishes, Eq. (6): alpha^2 + beta^2 + 2 alpha + 2 beta c2 = 0. The
    // branch stops where its clusters merge; the junction is located there and continued.
    let eq6 = |alpha: f64, beta: f64| alpha * alpha + beta * beta + 2.0 * alpha + 2.0 * beta * C2;
    let (problem, branches) = two_oscillator_branches("balanced", ALPHA, -1.6, (-2.6, -1.0));
    let junctions: Vec<_> = branches
        .iter()
        .filter(|b| b.stop == StopReason::ClustersMerged)
        .flat_map(|b| b.special.iter())
        .filter(|s| s.kind == SpecialKind::BranchPoint)
        .collect();
    assert_eq!(junctions.len(), 1, "{branches:?}");
    let junction = junctions[0];
    // Eq. (6) at alpha = 1.12: beta = -2 + sqrt(4 - 3.4944).
    let root = -2.0 + (4.0f64 - 3.4944).sqrt();
    assert!(
        (junction.parameter - root).abs() < 1e-8,
        "{}",
        junction.parameter
    );
    let w = &junction.state.clusters;
    assert!((w[0] - w[2]).abs() < 1e-12 && (w[1] - w[3]).abs() < 1e-12);
    let problem = ClusterBranchProblem::new(
        problem.field().clone(),
        2,
        problem.parameters_at(&junction.z),
        w,
    );
    let curve = special_curve(
        &problem,
        junction,
        1,
        [(-2.6, -1.0), (0.9, 1.5)],
        0.02,
        2000,
    )
    .expect("the junction is continued");
    assert_eq!(curve.kind, SpecialKind::BranchPoint);
    // An arc of length about 2 at steps of at most 4 x 0.02.
    assert!(curve.points.len() > 20, "{} points", curve.points.len());
    for ((beta, alpha), state) in curve.points.iter().zip(&curve.states) {
        assert!(
            eq6(*alpha, *beta).abs() < 1e-8,
            "Eq. (6) = {:e}",
            eq6(*alpha, *beta)
        );
        assert_eq!(state.partition.label(), "1-1");
    }
    // The curve crosses the whole window, through the top of the circle Eq. (6) (beta = -2).
    let top = curve.points.iter().map(|p| p.1).fold(f64::MIN, f64::max);
    assert!((top - (-1.0 + 5f64.sqrt())).abs() < 1e-3, "{top}");
}

/// The Bautin normal form with a quadratic term, one "unit" of two real coordinates:
///
/// ```text
/// x' = mu x - y + a x^2 + b x y + (nu - r^2) r^2 x,   y' = x + mu y + (nu - r^2) r^2 y.
/// ```
///
/// The origin is an equilibrium with eigenvalues mu +- i: a Hopf curve mu = 0 in the (mu, nu)
/// plane. The planar formula (Guckenheimer-Holmes) gives the cubic coefficient
/// a_GH = nu + a b / 8, and Kuznetsov's first Lyapunov coefficient with <q, q> = 1 is twice
/// that: l_1 = 2 nu + a b / 4, zero at nu = -a b / 8 (the generalized Hopf point).
struct Bautin {
    parameters: Vec<clusterfold::framework::model::ParameterSpec>,
    info: clusterfold::framework::model::ModelInfo,
    symmetry: clusterfold::framework::symmetry::SymmetryGroup,
}

const BAUTIN_A: f64 = 0.5;
const BAUTIN_B: f64 = 0.8;

impl Bautin {
    fn new() -> Self {
        use clusterfold::framework::model::{ModelInfo, ParameterSpec, StateLayout};
        use clusterfold::framework::symmetry::{GroupFactor, SymmetryGroup};
        let spec = |name: &str, default: f64| ParameterSpec {
            name: name.to_string(),
            default,
            description: String::new(),
        };
        Self {
            parameters: vec![spec("mu", -0.3), spec("nu", 0.3)],
            info: ModelInfo {
                name: "bautin".into(),
                version: "0".into(),
                description: "Bautin normal form".into(),
            },
            symmetry: SymmetryGroup::new(
                StateLayout::real_units(1, &["x", "y"]),
                vec![GroupFactor::SymmetricGroup],
            ),
        }
    }
}

impl VectorField for Bautin {
    fn dimension(&self) -> usize {
        2
    }
    fn parameters(&self) -> &[clusterfold::framework::model::ParameterSpec] {
        &self.parameters
    }
    fn eval(
        &self,
        x: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), clusterfold::framework::model::FieldError> {
        let (mu, nu) = (p[0], p[1]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let radial = (nu - r2) * r2;
        dx[0] = mu * x[0] - x[1] + BAUTIN_A * x[0] * x[0] + BAUTIN_B * x[0] * x[1] + radial * x[0];
        dx[1] = x[0] + mu * x[1] + radial * x[1];
        Ok(())
    }
}

impl Model for Bautin {
    fn info(&self) -> &clusterfold::framework::model::ModelInfo {
        &self.info
    }
    fn layout(&self) -> &clusterfold::framework::model::StateLayout {
        self.symmetry.layout()
    }
    fn symmetry(&self) -> &clusterfold::framework::symmetry::SymmetryGroup {
        &self.symmetry
    }
}

#[test]
fn hopf_curves_find_the_generalized_hopf_point_of_the_bautin_normal_form() {
    use clusterfold::framework::continuation::{
        continue_branch, special_curve, ClusterBranchProblem, MeetingKind,
    };
    use clusterfold::framework::symmetry::Partition;
    let model = Bautin::new();
    let field = ClusterField::new(&model, Partition::synchronized(1)).unwrap();
    let origin = ClusterState {
        partition: Partition::synchronized(1),
        clusters: vec![0.0, 0.0],
        frequency: None,
        residual: 0.0,
    };
    let mut problem = ClusterBranchProblem::new(field, 0, vec![-0.3, 0.3], &origin.clusters);
    let z = problem.pack(&origin, -0.3);
    let branch = continue_branch(
        &mut problem,
        &z,
        &[0.0, 0.0, 1.0],
        &Continuation::within(-0.3, 0.3),
    );
    let hopf = branch
        .special
        .iter()
        .find(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
        .expect("the Hopf point at mu = 0");
    assert!(hopf.parameter.abs() < 1e-8, "{}", hopf.parameter);
    let curve = special_curve(&problem, hopf, 1, [(-0.3, 0.3), (-1.0, 1.0)], 0.05, 200).unwrap();
    let gh: Vec<_> = curve
        .meetings
        .iter()
        .filter(|m| m.kind == MeetingKind::GeneralizedHopf)
        .collect();
    assert_eq!(gh.len(), 1, "{:?}", curve.meetings);
    // l_1 = 2 nu + a b / 4 vanishes at nu = -a b / 8 = -0.05. The coefficient comes from
    // difference quotients of third derivatives (error ~1e-6), so the zero is located to about
    // that over |d l_1 / d nu| = 2.
    let expected = -BAUTIN_A * BAUTIN_B / 8.0;
    assert!(
        (gh[0].second - expected).abs() < 1e-5,
        "GH at nu = {}",
        gh[0].second
    );
    assert!(gh[0].first.abs() < 1e-8, "GH at mu = {}", gh[0].first);
}

/// Two oscillators at c2 = 0, beta = 0.4 (Fig. 2(a)): the asymmetric branch born at sync's
/// transverse point ends on the anti-phase state's pitchfork at alpha = 0.0929632, where it
/// also folds. The branch-point search there meets the corrector sliding onto the anti-phase
/// branch; the point is reported at the end of its step on the asymmetric branch (its two
/// clusters distinct), marked unrefined for that reason, not at a state of the other branch.
#[test]
fn a_branch_point_whose_search_slides_onto_the_crossing_branch_is_reported_on_its_own() {
    use clusterfold::framework::continuation::{Refinement, Unevaluable};
    let model = StuartLandau::new(2);
    let mut p = Parameters::defaults(model.parameters())
        .with("c2", 0.0)
        .and_then(|p| p.with("beta", 0.4))
        .unwrap()
        .values()
        .to_vec();
    p[1] = -1.0;
    let sync = ClusterState::solve_named(&model, "sync", &p, &Newton::default()).unwrap();
    let options = AtlasOptions::within(-1.0, 1.0);
    let found = atlas(&model, 1, &p, &sync, &options);
    let points: Vec<_> = found
        .branches
        .iter()
        .flat_map(|b| &b.branch.special)
        .filter(|s| s.kind == SpecialKind::BranchPoint && s.state.partition.clusters() == 2)
        .collect();
    assert_eq!(points.len(), 1, "{points:?}");
    let point = points[0];
    assert!(
        (point.parameter - 0.0929632).abs() < 1e-3,
        "{}",
        point.parameter
    );
    let w = &point.state.clusters;
    assert!(
        (w[0] + w[2]).hypot(w[1] + w[3]) > 1e-2,
        "not the anti-phase state: {w:?}"
    );
    assert!(matches!(
        point.refinement,
        Refinement::Unrefined {
            reason: Unevaluable::OtherBranch,
            ..
        }
    ));
}
