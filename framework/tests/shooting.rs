//! Periodic orbits by multiple shooting against closed forms (the Hopf normal form) and
//! against collocation on the same problem (the Brusselator ensemble): the period and every
//! multiplier agree, with one segment or several.

use clusterfold_framework::continuation::Continuation;
use clusterfold_framework::linalg::Complex;
use clusterfold_framework::orbits::{
    continue_orbits, orbit_from_hopf, CollocationMesh, OrbitOptions, OrbitStop,
    PeriodicOrbitProblem, ShootingProblem, ShootingStop, ShotOrbit,
};
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::symmetry::Partition;
use clusterfold_framework::testing::models::{Brusselator, NormalForm, NormalFormKind};

use std::f64::consts::PI;

/// The Hopf normal form's orbit at mu: r = sqrt(mu), period 2 pi, multiplier exp(-4 pi mu).
fn assert_normal_form_orbit(orbit: &ShotOrbit, segments: usize, tolerance: f64) {
    let mu = orbit.parameter;
    assert!(
        (orbit.period - 2.0 * PI).abs() < tolerance,
        "mu {mu}: period {}",
        orbit.period
    );
    for k in 0..segments {
        let r = orbit.z[2 * k].hypot(orbit.z[2 * k + 1]);
        assert!((r - mu.sqrt()).abs() < tolerance, "mu {mu}: radius {r}");
    }
    let values = &orbit.multipliers.values;
    assert_eq!(values.len(), 1, "{values:?}");
    let exact = (-4.0 * PI * mu).exp();
    assert!(
        (values[0] - exact).norm() < tolerance * exact.max(1e-3),
        "mu {mu}: multiplier {} vs {exact}",
        values[0]
    );
    assert!(orbit.multipliers.trivial_defect() < tolerance);
}

#[test]
fn shooting_finds_and_follows_the_hopf_normal_forms_orbits_in_closed_form() {
    let model = NormalForm::new(NormalFormKind::Hopf);
    let field = ClusterField::new(&model, Partition::new(&[1]).unwrap()).unwrap();
    let (segments, steps) = (4, 400);
    let mut problem =
        ShootingProblem::new(field, 0, vec![0.0, 0.0], false, segments, steps).unwrap();
    // a guess off the orbit in radius and period, at mu = 0.25
    let mu = 0.25;
    let mut guess = Vec::new();
    for k in 0..segments {
        let angle = 2.0 * PI * k as f64 / segments as f64;
        guess.extend([0.6 * angle.cos(), 0.6 * angle.sin()]);
    }
    guess.extend([6.0, mu]);
    let orbit = problem.solve(&guess, 1e-12).unwrap();
    assert_eq!(orbit.parameter, mu);
    assert_normal_form_orbit(&orbit, segments, 1e-8);
    // the tolerance is Newton's: a loose one stops early, off the orbit
    let rough = problem.solve(&guess, 1e-2).unwrap();
    assert!((rough.period - 2.0 * PI).abs() > 1e-7, "{}", rough.period);

    // the branch by shooting on the pseudo-arclength engine, up in mu
    let mut options = Continuation::within(0.1, 0.6);
    options.step = 0.02;
    options.max_step = 0.05;
    options.tolerance = 1e-11;
    let mut direction = vec![0.0; orbit.z.len()];
    *direction.last_mut().unwrap() = 1.0;
    let (orbits, stop) = problem.follow(&orbit.z, &direction, &options).unwrap();
    assert_eq!(stop, ShootingStop::ParameterBound);
    assert!(orbits.len() > 5, "{} orbits", orbits.len());
    assert!(orbits.windows(2).all(|w| w[1].parameter > w[0].parameter));
    assert!(orbits.last().unwrap().parameter > 0.5);
    for orbit in &orbits {
        assert_normal_form_orbit(orbit, segments, 1e-8);
    }
    // RK4's error falls as h^4: with 10 steps per segment the multiplier is off by far more
    let coarse = ShootingProblem::new(
        ClusterField::new(&model, Partition::new(&[1]).unwrap()).unwrap(),
        0,
        vec![0.0, 0.0],
        false,
        segments,
        10,
    )
    .unwrap();
    let mu_coarse = coarse.orbit(&orbit.z).unwrap().multipliers.values[0];
    let exact = (-4.0 * PI * mu).exp();
    assert!((mu_coarse - exact).norm() > 1e-6, "{mu_coarse} vs {exact}");
    assert!(ShootingProblem::new(
        ClusterField::new(&model, Partition::new(&[1]).unwrap()).unwrap(),
        0,
        vec![0.0, 0.0],
        false,
        0,
        10
    )
    .is_err());
}

/// Every multiplier of `a` (trivial ones included) lies within `tolerance` of one of `b`.
fn assert_same_multipliers(a: &ShotOrbit, b: &[Complex<f64>], tolerance: f64) {
    let mut all = a.multipliers.values.clone();
    all.extend(a.multipliers.trivial.iter().copied());
    assert_eq!(all.len(), b.len());
    for mu in &all {
        let nearest = b
            .iter()
            .map(|s| (s - mu).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < tolerance * mu.norm().max(1.0),
            "{mu} not among {b:?}"
        );
    }
}

/// Two Brusselators (a = 1, kx = -0.5) past the Hopf point of their synchronized state,
/// b = 1 + a^2 = 2: the in-step orbit at b = 2.3 by collocation (40 intervals of degree 4)
/// and by shooting with 1 and 5 segments (4000 RK4 steps in all), started from the collocation
/// orbit: the same period to 1e-10 and the same four multipliers (the unstable transverse
/// pair included) to 1e-9 (seen: 6e-12 and 4e-11; both discretisations err by less).
#[test]
fn shooting_and_collocation_agree_on_the_period_and_the_multipliers_of_the_brusselators_orbit() {
    let model = Brusselator::new(2);
    let p = vec![1.0, 1.5, -0.5, 0.0];
    let (b_hopf, frequency) = Brusselator::sync_hopf(&p);
    assert!((b_hopf - 2.0).abs() < 1e-12 && (frequency - 1.0).abs() < 1e-12);
    let field = ClusterField::new(&model, Partition::new(&[1, 1]).unwrap()).unwrap();
    let mesh = CollocationMesh::uniform(40, 4).unwrap();
    let mut problem = PeriodicOrbitProblem::new(field, 1, p.clone(), mesh, false);
    let equilibrium = [1.0, b_hopf, 1.0, b_hopf];
    let (z, t) = orbit_from_hopf(&mut problem, &equilibrium, 0.0, b_hopf, 1e-3, 1e-11).unwrap();
    let mut options = OrbitOptions::within(b_hopf, 2.3);
    options.continuation.max_step = 0.05;
    let branch = continue_orbits(&problem, &z, &t, &options, |_| true);
    assert_eq!(branch.stop, OrbitStop::ParameterBound, "{:?}", branch.stop);
    // The branch ends on its bound: the collocation orbit at b = 2.3 exactly, solved there.
    let near = branch.points.last().unwrap();
    assert_eq!(near.parameter, 2.3);
    let mut collocated = Vec::new();
    collocated.extend(near.multipliers.values.iter().copied());
    collocated.extend(near.multipliers.trivial.iter().copied());
    assert!(near.multipliers.trivial_defect() < 1e-8);
    for segments in [1, 5] {
        let mut shooting = ShootingProblem::like(&problem, segments, 4000 / segments).unwrap();
        let guess = shooting.from_orbit(near, 4).unwrap();
        let orbit = shooting.solve(&guess, 1e-12).unwrap();
        assert_eq!(orbit.parameter, near.parameter);
        assert!(
            (orbit.period - near.period).abs() < 1e-10,
            "{segments} segments: period {} vs {}",
            orbit.period,
            near.period
        );
        assert_same_multipliers(&orbit, &collocated, 1e-9);
        // the transverse multipliers are there: two units in step can drift apart
        assert_eq!(orbit.multipliers.values.len(), 3);
    }
}

/// dG/dz of the shooting equations against central differences of G, every column (states,
/// period, frame frequency, parameter), at arbitrary points in the rest frame (two
/// Brusselators) and in the co-rotating frame (a ring of three Stuart-Landau units, where the
/// frame frequency is an unknown): RK4 with the variational equations is the exact derivative
/// of the discrete flow, so they agree to the differences' own error.
#[test]
fn the_shooting_jacobian_is_the_derivative_of_its_residual_in_both_frames() {
    use clusterfold_framework::linalg::DMatrix;
    use clusterfold_framework::model::VectorField;
    use clusterfold_framework::testing::models::StuartLandauRing;
    let brusselators = Brusselator::new(2);
    let ring = StuartLandauRing::new(3);
    let ring_p: Vec<f64> = ring.parameters().iter().map(|s| s.default).collect();
    let cases = [
        (
            ClusterField::new(&brusselators, Partition::new(&[1, 1]).unwrap()).unwrap(),
            1,
            vec![1.0, 2.3, -0.5, 0.0],
            false,
            vec![1.1, 2.0, 0.8, 2.4, 0.9, 1.9, 1.2, 2.2, 6.1, 2.3],
        ),
        (
            ClusterField::new(&ring, Partition::new(&[1, 1, 1]).unwrap()).unwrap(),
            0,
            ring_p,
            true,
            vec![
                0.9, -0.2, 0.1, 0.7, -0.5, 0.3, 0.8, 0.1, -0.3, 0.6, 0.4, 0.5, 1.7, -0.4, 1.3,
            ],
        ),
    ];
    for (field, parameter, base, co_rotating, z) in cases {
        let mut problem = ShootingProblem::new(field, parameter, base, co_rotating, 2, 60).unwrap();
        assert_eq!(problem.is_co_rotating(), co_rotating);
        let m = problem.equations();
        assert_eq!(z.len(), m + 1);
        let mut reference = z.clone();
        reference[0] += 0.05;
        problem.set_reference(&reference).unwrap();
        let (mut g, mut jacobian) = (vec![0.0; m], DMatrix::zeros(m, m + 1));
        problem
            .residual_and_jacobian(&z, &mut g, &mut jacobian)
            .unwrap();
        let mut plain = vec![0.0; m];
        problem.residual(&z, &mut plain).unwrap();
        assert_eq!(g, plain);
        let h = 1e-6;
        for column in 0..=m {
            let (mut up, mut down) = (z.clone(), z.clone());
            up[column] += h;
            down[column] -= h;
            let (mut g_up, mut g_down) = (vec![0.0; m], vec![0.0; m]);
            problem.residual(&up, &mut g_up).unwrap();
            problem.residual(&down, &mut g_down).unwrap();
            for row in 0..m {
                let differenced = (g_up[row] - g_down[row]) / (2.0 * h);
                assert!(
                    (jacobian[(row, column)] - differenced).abs() < 1e-6,
                    "co-rotating {co_rotating}: dG_{row}/dz_{column} = {} vs {differenced}",
                    jacobian[(row, column)]
                );
            }
        }
        // the phase rows are the conditions' values: x_0 off the reference by 0.05 in its
        // first coordinate gives -0.05 times the reference's flow direction there
        let n = problem.dimension();
        let k = problem.segments() * n;
        assert!((g[k] + 0.05 * jacobian[(k, 0)]).abs() < 1e-12, "{}", g[k]);
        if co_rotating {
            assert!(
                (g[k + 1] + 0.05 * jacobian[(k + 1, 0)]).abs() < 1e-12,
                "{}",
                g[k + 1]
            );
        }
        assert!(jacobian[(k, 0)].abs() > 1e-3);
    }
}
