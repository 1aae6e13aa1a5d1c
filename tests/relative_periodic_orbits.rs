//! The paper's relative periodic orbits (Fig. 3c: two Stuart-Landau oscillators, c2 = 1,
//! alpha = -0.25, past the Hopf point of their balanced state at beta = 1.71811) by
//! collocation and by shooting in the co-rotating frame: the same period, frame frequency and
//! multipliers (to 1e-9; seen at beta = 1.65: 8e-11, 1e-12 and 6e-12, with one segment of
//! 8000 RK4 steps or four of 2000).

use clusterfold::framework::continuation::{
    continue_branch, ClusterBranchProblem, Continuation, SpecialKind,
};
use clusterfold::framework::equilibria::{ClusterState, Newton};
use clusterfold::framework::model::VectorField;
use clusterfold::framework::orbits::{
    continue_orbits, orbit_from_hopf, CollocationMesh, OrbitOptions, PeriodicOrbitProblem,
    ShootingProblem,
};
use clusterfold::framework::reduce::ClusterField;
use clusterfold::stuart_landau::StuartLandau;

#[test]
fn collocation_and_shooting_agree_on_the_relative_periodic_orbits_of_fig_3c() {
    let model = StuartLandau::new(2);
    let names: Vec<&str> = model.parameters().iter().map(|s| s.name.as_str()).collect();
    let index = |name: &str| names.iter().position(|n| *n == name).unwrap();
    let mut p = vec![0.0; names.len()];
    p[index("c2")] = 1.0;
    p[index("alpha")] = -0.25;
    p[index("beta")] = 2.0;
    let beta = index("beta");
    let balanced = ClusterState::solve_named(&model, "balanced", &p, &Newton::default()).unwrap();
    let field = ClusterField::new(&model, balanced.partition.clone()).unwrap();
    let mut branch_problem =
        ClusterBranchProblem::new(field.clone(), beta, p.clone(), &balanced.clusters);
    let z = branch_problem.pack(&balanced, 2.0);
    let mut down = vec![0.0; z.len()];
    *down.last_mut().unwrap() = -1.0;
    let branch = continue_branch(
        &mut branch_problem,
        &z,
        &down,
        &Continuation::within(1.6, 2.0),
    );
    let hopf = branch
        .special
        .iter()
        .find(|s| matches!(s.kind, SpecialKind::Hopf { .. }))
        .expect("the balanced state's Hopf point");
    assert!(
        (hopf.parameter - 1.71811).abs() < 1e-5,
        "{}",
        hopf.parameter
    );
    let mesh = CollocationMesh::uniform(80, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, beta, p.clone(), mesh, true);
    assert!(problem.is_co_rotating());
    let (z, t) = orbit_from_hopf(
        &mut problem,
        &hopf.state.clusters,
        hopf.state.frequency.unwrap(),
        hopf.parameter,
        1e-3,
        1e-11,
    )
    .unwrap();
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
        let mut values = shot.multipliers.values.clone();
        values.extend(shot.multipliers.trivial.iter().copied());
        assert_eq!(shot.multipliers.trivial.len(), 2);
        for mu in &collocated {
            let nearest = values
                .iter()
                .map(|s| (s - mu).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9, "{mu} not among {values:?}");
        }
    }
}
