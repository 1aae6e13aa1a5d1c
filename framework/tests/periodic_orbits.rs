//! Periodic orbits by collocation against closed forms: the Hopf normal forms, whose orbits are
//! circles of known radius, period and Floquet multiplier, and whose subcritical form turns in
//! a fold of cycles at a known point.

use clusterfold_framework::continuation::Refinement;
use clusterfold_framework::model::Model;
use clusterfold_framework::orbits::{
    continue_orbits, orbit_from_hopf, CollocationMesh, OrbitBranch, OrbitOptions, OrbitSpecialKind,
    OrbitStop, PeriodicOrbitProblem,
};
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::symmetry::Partition;
use clusterfold_framework::testing::models::{NormalForm, NormalFormKind};

use std::f64::consts::PI;

/// The branch of orbits of a Hopf normal form born at its Hopf point lambda = a = 0, followed
/// within `bounds`, on a mesh of `intervals` intervals of degree 4.
fn hopf_branch(model: &dyn Model, bounds: (f64, f64), intervals: usize) -> OrbitBranch {
    let field = ClusterField::new(model, Partition::new(&[1]).unwrap()).unwrap();
    let mesh = CollocationMesh::uniform(intervals, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 0, vec![0.0, 0.0], mesh, false);
    let (start, tangent) = orbit_from_hopf(&mut problem, &[0.0, 0.0], 0.0, 0.0, 0.02, 1e-11)
        .expect("an orbit starts at the Hopf point");
    let mut options = OrbitOptions::within(bounds.0, bounds.1);
    options.continuation.max_points = 400;
    continue_orbits(&problem, &start, &tangent, &options, |_| true)
}

/// Radius of every node of an orbit of the plane: max |r - r_mean| and the mean.
fn radius(profile: &[f64]) -> (f64, f64) {
    let radii: Vec<f64> = profile.chunks_exact(2).map(|x| x[0].hypot(x[1])).collect();
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let spread = radii.iter().map(|r| (r - mean).abs()).fold(0.0, f64::max);
    (mean, spread)
}

#[test]
fn supercritical_hopf_orbits_have_radius_sqrt_mu_period_2_pi_and_multiplier_exp_minus_4_pi_mu() {
    let model = NormalForm::new(NormalFormKind::Hopf);
    let branch = hopf_branch(&model, (-0.5, 1.0), 20);
    assert_eq!(branch.stop, OrbitStop::ParameterBound, "{:?}", branch.stop);
    assert!(branch.points.len() > 10);
    assert!(branch.special.is_empty(), "{:?}", branch.special);
    for point in &branch.points {
        let mu = point.parameter;
        assert!(mu > 0.0, "the supercritical orbits lie at mu > 0, got {mu}");
        let (r, spread) = radius(&point.profile);
        assert!((r - mu.sqrt()).abs() < 1e-8, "mu {mu}: radius {r}");
        assert!(spread < 1e-8, "mu {mu}: not a circle ({spread})");
        assert!(
            (point.period - 2.0 * PI).abs() < 1e-8,
            "period {}",
            point.period
        );
        let values = &point.multipliers.values;
        assert_eq!(values.len(), 1);
        let exact = (-4.0 * PI * mu).exp();
        assert!(
            (values[0].re - exact).abs() < 1e-8 * exact.max(1e-3) && values[0].im.abs() < 1e-10,
            "mu {mu}: multiplier {} vs {exact}",
            values[0]
        );
        assert!(point.multipliers.trivial_defect() < 1e-8);
        assert_eq!(point.unstable, 0);
    }
    let last = branch.points.last().unwrap();
    assert!(
        last.parameter > 1.0,
        "ended past the bound at {}",
        last.parameter
    );
}

#[test]
fn the_subcritical_hopf_branch_turns_in_a_fold_of_cycles_at_mu_minus_a_quarter() {
    let model = NormalForm::new(NormalFormKind::SubcriticalHopf);
    let branch = hopf_branch(&model, (-1.0, 0.5), 40);
    let folds: Vec<_> = branch
        .special
        .iter()
        .filter(|s| s.kind == OrbitSpecialKind::FoldOfCycles)
        .collect();
    assert_eq!(folds.len(), 1, "{:?}", branch.special);
    assert_eq!(
        branch.special.len(),
        1,
        "only the fold: {:?}",
        branch.special
    );
    let fold = folds[0];
    assert_eq!(fold.refinement, Refinement::Converged);
    assert!(
        (fold.point.parameter + 0.25).abs() < 1e-8,
        "fold at {}",
        fold.point.parameter
    );
    let (r, _) = radius(&fold.point.profile);
    assert!((r * r - 0.5).abs() < 1e-4, "r^2 = {} at the fold", r * r);
    // the small orbits are unstable (one multiplier outside), the large ones stable
    assert_eq!(fold.unstable, (1, 0));
    for point in &branch.points {
        let mu = point.parameter;
        let (r, _) = radius(&point.profile);
        let r2 = r * r;
        // on the branch mu = r^4 - r^2, whichever side of the fold
        assert!((mu - (r2 * r2 - r2)).abs() < 1e-8, "mu {mu}, r^2 {r2}");
        let exact = (2.0 * PI * (2.0 * r2 - 4.0 * r2 * r2)).exp();
        let found = point.multipliers.values[0].re;
        assert!(
            (found - exact).abs() < 1e-7 * exact.max(1.0),
            "r^2 {r2}: multiplier {found} vs {exact}"
        );
        assert_eq!(point.unstable, usize::from(r2 < 0.5));
    }
}

#[test]
fn orbits_converge_at_the_collocation_order() {
    // Radius error at mu = 0.5 of the supercritical form on coarse meshes of degree 4:
    // superconvergence at the nodes makes it O(h^8); halving h divides it by ~256.
    let model = NormalForm::new(NormalFormKind::Hopf);
    let error = |intervals: usize| {
        let branch = hopf_branch(&model, (-0.1, 0.5), intervals);
        let point = branch.points.last().unwrap();
        let (r, _) = radius(&point.profile);
        (r - point.parameter.sqrt()).abs()
    };
    let (coarse, fine) = (error(3), error(6));
    assert!(fine < coarse, "{coarse} then {fine}");
    assert!(coarse / fine > 50.0, "ratio {}", coarse / fine);
}
