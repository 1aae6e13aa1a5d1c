//! Periodic orbits of the Stuart-Landau ensemble: the synchronized state seen as a periodic
//! orbit in the rest frame (closed-form period and amplitude; multipliers exp(T lambda) of its
//! exponents, integrity multipliers included), and the relative periodic orbits born at the Hopf
//! point of the balanced two-cluster state (paper Fig. 3), checked against a direct simulation.

use std::f64::consts::PI;

use clusterfold::framework::continuation::{
    continue_branch, ClusterBranchProblem, Continuation, SpecialKind, SpecialPoint,
};
use clusterfold::framework::equilibria::{ClusterState, Newton};
use clusterfold::framework::integrate::{solve, DormandPrince, Sampling, Trajectory};
use clusterfold::framework::linalg::{eigenvalues, Complex, DMatrix};
use clusterfold::framework::model::{Model, Parameters, VectorField};
use clusterfold::framework::orbits::{
    continue_orbits, orbit_from_hopf, solve_orbit, CollocationMesh, OrbitOptions, OrbitPoint,
    OrbitStop, PeriodicOrbitProblem, ShootingProblem,
};
use clusterfold::framework::reduce::ClusterField;
use clusterfold::framework::symmetry::{phase_rotation, Partition};
use clusterfold::stuart_landau::StuartLandau;

fn parameters(model: &StuartLandau, c2: f64, alpha: f64, beta: f64) -> Vec<f64> {
    Parameters::defaults(model.parameters())
        .with("c2", c2)
        .and_then(|p| p.with("alpha", alpha))
        .and_then(|p| p.with("beta", beta))
        .unwrap()
        .values()
        .to_vec()
}

/// The synchronized orbit W_k = e^{-i c2 t} of `partition` in the rest frame, solved on a mesh
/// of 30 intervals of degree 4 from its exact form slightly perturbed.
fn sync_orbit<'a>(
    model: &'a StuartLandau,
    partition: Partition,
    p: &[f64],
) -> (PeriodicOrbitProblem<'a>, Vec<f64>) {
    let field = ClusterField::new(model, partition).unwrap();
    let clusters = field.partition().clusters();
    let mesh = CollocationMesh::uniform(30, 4).unwrap();
    let c2 = p[0];
    let mut profile = Vec::new();
    for node in 0..mesh.nodes() {
        let phase = -2.0 * PI * mesh.node_time(node);
        for c in 0..clusters {
            // 1% off the circle, different per cluster: Newton must find the orbit
            let r = 1.0 + 0.01 * (c as f64 + 1.0) * (2.0 * PI * mesh.node_time(node)).cos();
            profile.extend([r * phase.cos(), r * phase.sin()]);
        }
    }
    let mut problem = PeriodicOrbitProblem::new(field, 0, p.to_vec(), mesh, false);
    let guess = problem.pack(&profile, 2.0 * PI / c2 * 1.01, 0.0, c2);
    let z = solve_orbit(&mut problem, &guess, 1e-11).expect("the sync orbit is found");
    (problem, z)
}

/// The eigenvalues of the co-rotating Jacobian of the sync state of `model` (the exponents of
/// the relative equilibrium), the neutral phase direction left out.
fn sync_exponents(model: &StuartLandau, p: &[f64]) -> Vec<Complex<f64>> {
    let n = model.dimension();
    let x: Vec<f64> = (0..model.units()).flat_map(|_| [1.0, 0.0]).collect();
    let mut jacobian = DMatrix::zeros(n, n);
    model.jacobian(&x, p, &mut jacobian).unwrap();
    phase_rotation::co_rotate(model.layout(), -p[0], &mut jacobian);
    let mut values = eigenvalues(&jacobian).unwrap();
    let neutral = values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .unwrap()
        .0;
    values.remove(neutral);
    values
}

/// Every value of `expected` matched by one of `found`, to `tolerance`.
fn same_values(found: &[Complex<f64>], expected: &[Complex<f64>], tolerance: f64) {
    assert_eq!(found.len(), expected.len(), "{found:?} vs {expected:?}");
    let mut left = found.to_vec();
    for e in expected {
        let nearest = left
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - e).norm().total_cmp(&(b.1 - e).norm()))
            .unwrap()
            .0;
        let f = left.remove(nearest);
        assert!((f - e).norm() < tolerance, "{f} vs {e} (all: {found:?})");
    }
}

#[test]
fn the_sync_state_is_an_orbit_of_period_2_pi_over_c2_and_amplitude_one_along_c2() {
    let model = StuartLandau::new(2);
    let p = parameters(&model, 1.0, 1.12, -2.0);
    let (problem, z) = sync_orbit(&model, Partition::of(2, &[2]).unwrap(), &p);
    // follow it in c2 from 1 to 3: the period is 2 pi / c2 and |W| = 1 all along
    let mut options = OrbitOptions::within(1.0, 3.0);
    options.continuation.max_points = 200;
    let mut direction = vec![0.0; z.len()];
    direction[z.len() - 1] = 1.0;
    let branch = continue_orbits(&problem, &z, &direction, &options, |_| true);
    assert_eq!(branch.stop, OrbitStop::ParameterBound);
    assert!(branch.points.len() > 5);
    for point in &branch.points {
        let c2 = point.parameter;
        assert!(
            (point.period - 2.0 * PI / c2).abs() < 1e-8,
            "c2 {c2}: period {}",
            point.period
        );
        for w in point.profile.chunks_exact(2) {
            assert!(
                (w[0].hypot(w[1]) - 1.0).abs() < 1e-8,
                "c2 {c2}: |W| {}",
                w[0].hypot(w[1])
            );
        }
    }
}

#[test]
fn multipliers_of_the_sync_orbit_are_exp_t_lambda_of_its_exponents() {
    let model = StuartLandau::new(2);
    let p = parameters(&model, 2.0, -1.3, 0.8);
    let exponents = sync_exponents(&model, &p);
    let period = 2.0 * PI / p[0];
    let expected: Vec<Complex<f64>> = exponents.iter().map(|l| (l * period).exp()).collect();
    // The full system (the discrete partition): all three non-trivial multipliers.
    let (problem, z) = sync_orbit(&model, Partition::of(2, &[1, 1]).unwrap(), &p);
    let orbit = OrbitPoint::at(&problem, &z).unwrap();
    assert!((orbit.period - period).abs() < 1e-9);
    assert!(orbit.multipliers.trivial_defect() < 1e-8);
    same_values(&orbit.multipliers.values, &expected, 1e-8);
    // The sync reduction: its one non-trivial multiplier (the amplitude's, exp(-2 T)) and,
    // as integrity multipliers, the other two.
    let (problem, z) = sync_orbit(&model, Partition::of(2, &[2]).unwrap(), &p);
    let orbit = OrbitPoint::at(&problem, &z).unwrap();
    same_values(
        &orbit.multipliers.values,
        &[Complex::new((-2.0 * period).exp(), 0.0)],
        1e-8,
    );
    let transverse: Vec<Complex<f64>> = expected
        .iter()
        .copied()
        .filter(|mu| (mu - (-2.0 * period).exp()).norm() > 1e-6)
        .collect();
    same_values(&orbit.integrity[0], &transverse, 1e-8);
    // with alpha + 1 < 0 a complex pair of integrity exponents is unstable (Eq. 6 holds
    // positive): outside the unit circle, counted once per unit that can leave the cluster
    let outside = transverse.iter().filter(|mu| mu.norm() > 1.0).count();
    assert!(outside > 0);
    assert_eq!(orbit.unstable, outside);
    // at alpha = -0.3 the pair is stable: integrity multipliers inside, nothing unstable
    let stable = parameters(&model, 2.0, -0.3, 0.8);
    let (problem, z) = sync_orbit(&model, Partition::of(2, &[2]).unwrap(), &stable);
    let orbit = OrbitPoint::at(&problem, &z).unwrap();
    assert!(
        orbit.integrity[0].iter().all(|mu| mu.norm() < 0.5),
        "{:?}",
        orbit.integrity
    );
    assert_eq!(orbit.unstable, 0);
}

/// The balanced two-cluster state of two oscillators at c2 = 1, alpha = -0.25 (paper Fig. 3c)
/// continued down from beta = 2: its reduction and the Hopf point of the branch.
fn balanced_hopf<'a>(model: &'a StuartLandau, p: &[f64]) -> (ClusterField<'a>, SpecialPoint) {
    let start = ClusterState::solve_named(model, "balanced", p, &Newton::default()).unwrap();
    let field = ClusterField::new(model, start.partition.clone()).unwrap();
    let mut branch_problem =
        ClusterBranchProblem::new(field.clone(), 2, p.to_vec(), &start.clusters);
    let z = branch_problem.pack(&start, 2.0);
    let mut down = vec![0.0; z.len()];
    down[z.len() - 1] = -1.0;
    let branch = continue_branch(
        &mut branch_problem,
        &z,
        &down,
        &Continuation::within(1.0, 2.4),
    );
    let hopf = branch
        .special
        .into_iter()
        .find(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
        .expect("the balanced branch has its Hopf point");
    (field, hopf)
}

/// The balanced two-cluster state of two oscillators at c2 = 1, alpha = -0.25 loses stability
/// in a supercritical Hopf bifurcation at beta = 1.71811 (paper Fig. 3c): the relative periodic
/// orbits born there start with the period 2 pi / omega_HB, are stable, and each closes on
/// itself in a direct simulation in the co-rotating frame.
/// The first orbit of amplitude `amplitude` off the Hopf point `hopf`, with its tangent.
fn orbit_from_hopf_point(
    problem: &mut PeriodicOrbitProblem<'_>,
    hopf: &SpecialPoint,
    amplitude: f64,
) -> (Vec<f64>, Vec<f64>) {
    orbit_from_hopf(
        problem,
        &hopf.state.clusters,
        hopf.state.frequency.unwrap(),
        hopf.parameter,
        amplitude,
        1e-11,
    )
    .unwrap()
}

#[test]
fn orbits_born_at_the_balanced_states_hopf_point_match_onset_and_a_direct_simulation() {
    let model = StuartLandau::new(2);
    let p = parameters(&model, 1.0, -0.25, 2.0);
    let (field, hopf) = balanced_hopf(&model, &p);
    let SpecialKind::Hopf { frequency } = hopf.kind else {
        unreachable!()
    };
    assert!(
        (hopf.parameter - 1.718112).abs() < 1e-5,
        "HB at {}",
        hopf.parameter
    );
    let mesh = CollocationMesh::uniform(40, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 2, p.clone(), mesh, true);
    let (z, tangent) = orbit_from_hopf_point(&mut problem, &hopf, 1e-4);
    let onset = OrbitPoint::at(&problem, &z).unwrap();
    assert!(
        (onset.period - 2.0 * PI / frequency).abs() < 1e-6,
        "period {} at onset, 2 pi / omega = {}",
        onset.period,
        2.0 * PI / frequency
    );
    // supercritical: the amplitude-1e-4 orbit lies O(1e-8) below the Hopf point
    assert!(onset.parameter < hopf.parameter && hopf.parameter - onset.parameter < 1e-6);
    let mut options = OrbitOptions::within(1.6, 2.4);
    options.continuation.max_points = 40;
    let orbits = continue_orbits(&problem, &z, &tangent, &options, |_| true);
    assert!(orbits.points.len() >= 30, "{:?}", orbits.stop);
    let far = orbits.points.last().unwrap();
    assert!(far.parameter < 1.7 && far.amplitude() > 0.1);
    for point in &orbits.points {
        assert_eq!(
            point.unstable, 0,
            "stable orbits at beta = {}",
            point.parameter
        );
        assert!(point.multipliers.trivial_defect() < 1e-7);
    }
    // Direct simulation of the reduced field in the rest frame for one period T; back in the
    // co-rotating frame (rotated by -omega T) the state returns to where it started.
    let n = problem.dimension();
    let y0 = far.profile[..n].to_vec();
    let mut q = p.clone();
    q[2] = far.parameter;
    let omega = far.frequency.unwrap();
    let mut trajectory = Trajectory::default();
    let end = solve(
        problem.field(),
        &q,
        &DormandPrince::new(1e-12, 1e-13),
        0.0,
        far.period,
        &y0,
        &Sampling::Final,
        &mut trajectory,
    )
    .unwrap();
    let mut back = end.state.clone();
    phase_rotation::rotate(problem.field().layout(), -omega * far.period, &mut back);
    let distance = back
        .iter()
        .zip(&y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(distance < 1e-7, "the orbit does not close: {distance:e}");
    // and it is not an equilibrium: half a period later it is elsewhere
    let half = solve(
        problem.field(),
        &q,
        &DormandPrince::new(1e-12, 1e-13),
        0.0,
        0.5 * far.period,
        &y0,
        &Sampling::Final,
        &mut Trajectory::default(),
    )
    .unwrap();
    let mut moved = half.state.clone();
    phase_rotation::rotate(
        problem.field().layout(),
        -omega * 0.5 * far.period,
        &mut moved,
    );
    let apart = moved
        .iter()
        .zip(&y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(apart > 0.05, "{apart}");
}

/// Towards the homoclinic end of the Fig. 3c branch (beta near 1.5651) the orbits sharpen; the
/// mesh adapted every 3 steps keeps the trivial multipliers at 1 far better than the uniform
/// mesh it started from (measured at period 20 on 40 intervals: 1.6e-7 against 5.6e-5).
#[test]
fn an_adapted_mesh_keeps_the_orbits_accurate_towards_the_homoclinic_end() {
    let model = StuartLandau::new(2);
    let p = parameters(&model, 1.0, -0.25, 2.0);
    let (field, hopf) = balanced_hopf(&model, &p);
    let defect_at_period_20 = |adapt_every: usize| {
        let mesh = CollocationMesh::uniform(40, 4).unwrap();
        let mut problem = PeriodicOrbitProblem::new(field.clone(), 2, p.clone(), mesh, true);
        let (z, t) = orbit_from_hopf_point(&mut problem, &hopf, 1e-3);
        let mut options = OrbitOptions::within(1.0, 2.4);
        options.continuation.max_step = 0.5;
        options.max_period = 20.0;
        options.adapt_every = adapt_every;
        let orbits = continue_orbits(&problem, &z, &t, &options, |_| true);
        assert_eq!(
            orbits.stop,
            OrbitStop::PeriodBound,
            "adapt every {adapt_every}"
        );
        orbits.points.last().unwrap().multipliers.trivial_defect()
    };
    let (uniform, adapted) = (defect_at_period_20(0), defect_at_period_20(3));
    assert!(adapted < 1e-6, "adapted mesh: {adapted:e}");
    assert!(
        adapted < 1e-2 * uniform,
        "uniform {uniform:e}, adapted {adapted:e}"
    );
}

/// The paper's relative periodic orbits (Fig. 3c) by collocation and by shooting in the
/// co-rotating frame at beta = 1.65: the same period, frame frequency and multipliers (to 1e-9;
/// seen: 8e-11, 1e-12 and 6e-12, with one segment of 8000 RK4 steps or four of 2000).
#[test]
fn collocation_and_shooting_agree_on_the_relative_periodic_orbits_of_fig_3c() {
    let model = StuartLandau::new(2);
    let p = parameters(&model, 1.0, -0.25, 2.0);
    let (field, hopf) = balanced_hopf(&model, &p);
    let mesh = CollocationMesh::uniform(80, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 2, p.clone(), mesh, true);
    assert!(problem.is_co_rotating());
    let (z, t) = orbit_from_hopf_point(&mut problem, &hopf, 1e-3);
    let mut options = OrbitOptions::within(1.65, 1.8);
    options.continuation.max_step = 0.05;
    let orbits = continue_orbits(&problem, &z, &t, &options, |_| true);
    let orbit = orbits
        .points
        .iter()
        .rev()
        .find(|o| o.parameter >= 1.65)
        .unwrap();
    assert!(orbit.parameter < 1.68, "{}", orbit.parameter);
    let mut collocated = orbit.multipliers.values.clone();
    collocated.extend(orbit.multipliers.trivial.iter().copied());
    assert_eq!(collocated.len(), 4);
    for segments in [1, 4] {
        let mut shooting = ShootingProblem::like(&problem, segments, 8000 / segments).unwrap();
        assert!(shooting.is_co_rotating());
        let guess = shooting.from_orbit(orbit, 4).unwrap();
        let shot = shooting.solve(&guess, 1e-12).unwrap();
        assert!(
            (shot.period - orbit.period).abs() < 1e-9,
            "{segments} segments: period {} vs {}",
            shot.period,
            orbit.period
        );
        let frequency = shot.frequency.unwrap();
        assert!(
            (frequency - orbit.frequency.unwrap()).abs() < 1e-9,
            "frame frequency {frequency} vs {:?}",
            orbit.frequency
        );
        assert_eq!(shot.multipliers.trivial.len(), 2);
        let mut values = shot.multipliers.values.clone();
        values.extend(shot.multipliers.trivial.iter().copied());
        same_values(&values, &collocated, 1e-9);
    }
}
