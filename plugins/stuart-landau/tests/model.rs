//! The Stuart-Landau ensemble against exact solutions, its own derivatives and its symmetry.

use clusterfold_framework::integrate::{solve, DormandPrince, Rk4, Sampling, Trajectory};
use clusterfold_framework::model::{finite_difference, MeanField, Model, Parameters, VectorField};
use clusterfold_framework::random::Random;
use clusterfold_framework::reduce::ClusterField;
use clusterfold_framework::symmetry::check_equivariance;
use clusterfold_framework::symmetry::Partition;
use clusterfold_stuart_landau::StuartLandau;
use proptest::prelude::*;

fn parameters(model: &StuartLandau, c2: f64, alpha: f64, beta: f64) -> Parameters {
    Parameters::defaults(model.parameters())
        .with("c2", c2)
        .and_then(|p| p.with("alpha", alpha))
        .and_then(|p| p.with("beta", beta))
        .unwrap()
}

fn integrate(model: &StuartLandau, p: &Parameters, x0: &[f64], times: Vec<f64>) -> Trajectory {
    let t_end = *times.last().unwrap();
    let mut trajectory = Trajectory::default();
    solve(
        model,
        p.values(),
        &DormandPrince::new(1e-11, 1e-12),
        0.0,
        t_end,
        x0,
        &Sampling::Times(times),
        &mut trajectory,
    )
    .unwrap();
    trajectory
}

#[test]
fn single_oscillator_relaxes_to_the_unit_circle_rotating_at_minus_c2() {
    let model = StuartLandau::new(1);
    let c2 = 1.7;
    let p = parameters(&model, c2, 0.3, -0.4);
    let trajectory = integrate(&model, &p, &[0.2, 0.05], vec![0.0, 40.0, 45.0]);
    let (a, b) = (trajectory.state(1), trajectory.state(2));
    // Amplitude: 1 - |W| decays like e^{-2t}; at t = 40 it is far below the tolerance.
    assert!((a[0].hypot(a[1]) - 1.0).abs() < 1e-9, "{a:?}");
    // Frequency: W(45) / W(40) = exp(-i c2 * 5) on the limit cycle.
    let ratio_re = (b[0] * a[0] + b[1] * a[1]) / (a[0] * a[0] + a[1] * a[1]);
    let ratio_im = (b[1] * a[0] - b[0] * a[1]) / (a[0] * a[0] + a[1] * a[1]);
    let (expected_im, expected_re) = (-c2 * 5.0).sin_cos();
    assert!((ratio_re - expected_re).abs() < 1e-8 && (ratio_im - expected_im).abs() < 1e-8);
}

#[test]
fn synchronized_ensemble_stays_synchronized_on_the_single_oscillator_orbit() {
    let n = 8;
    let model = StuartLandau::new(n);
    let single = StuartLandau::new(1);
    let p = parameters(&model, 2.0, 1.12, -2.0);
    let w0 = [0.5, 0.1];
    let x0: Vec<f64> = w0.iter().copied().cycle().take(2 * n).collect();
    let times = vec![0.0, 3.0, 7.0, 15.0];
    let ensemble = integrate(&model, &p, &x0, times.clone());
    let reference = integrate(&single, &p, &w0, times);
    for s in 0..4 {
        let x = ensemble.state(s);
        for k in 1..n {
            assert_eq!(
                &x[2 * k..2 * k + 2],
                &x[..2],
                "unit {k} left sync at sample {s}"
            );
        }
        let w = reference.state(s);
        assert!((x[0] - w[0]).abs() < 1e-12 && (x[1] - w[1]).abs() < 1e-12);
    }
    // Sync is unstable at this beta, yet exact symmetry keeps the units together: the
    // coupling vanishes identically on the synchronized manifold.
    let last = ensemble.state(3);
    assert!((last[0].hypot(last[1]) - 1.0).abs() < 1e-6);
}

#[test]
fn analytic_jacobian_and_parameter_derivatives_match_finite_differences() {
    let mut rng = Random::seeded(11);
    for n in [1, 2, 5, 12] {
        let model = StuartLandau::new(n);
        for _ in 0..5 {
            let p = parameters(
                &model,
                rng.uniform_in(-3.0, 3.0),
                rng.uniform_in(-2.0, 2.0),
                rng.uniform_in(-3.0, 3.0),
            );
            let x: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.5, 1.5)).collect();
            let mismatch = finite_difference::jacobian_mismatch(&model, &x, p.values()).unwrap();
            // Central differences at h ~ 6e-6 have truncation error ~ h^2 |f'''| ~ 1e-10.
            assert!(mismatch < 1e-8, "N = {n}: Jacobian mismatch {mismatch:e}");
            for k in 0..3 {
                let (mut analytic, mut numeric) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
                model
                    .parameter_derivative(&x, p.values(), k, &mut analytic)
                    .unwrap();
                finite_difference::parameter_derivative(&model, &x, p.values(), k, &mut numeric)
                    .unwrap();
                for (a, b) in analytic.iter().zip(&numeric) {
                    assert!((a - b).abs() < 1e-8, "N = {n}, parameter {k}: {a} vs {b}");
                }
            }
        }
    }
}

#[test]
fn weighted_units_reproduce_the_full_field_on_a_cluster_state() {
    // Clusters of 5, 2 and 4 units: the full field at the clustered state, read at one unit per
    // cluster, equals the weighted-unit field with weights 5/11, 2/11, 4/11.
    let sizes = [5usize, 2, 4];
    let n: usize = sizes.iter().sum();
    let model = StuartLandau::new(n);
    let p = parameters(&model, 0.7, 0.4, -1.3);
    let clusters = [[0.9, -0.2], [-0.3, 1.1], [0.2, 0.6]];
    let mut x = Vec::new();
    for (size, w) in sizes.iter().zip(&clusters) {
        for _ in 0..*size {
            x.extend_from_slice(w);
        }
    }
    let mut full = vec![0.0; 2 * n];
    model.eval(&x, p.values(), &mut full).unwrap();
    let weights: Vec<f64> = sizes.iter().map(|&s| s as f64 / n as f64).collect();
    let reduced_x: Vec<f64> = clusters.iter().flatten().copied().collect();
    let mut reduced = vec![0.0; 6];
    model
        .eval_weighted(&weights, &reduced_x, p.values(), &mut reduced)
        .unwrap();
    let mut first = 0;
    for (j, size) in sizes.iter().enumerate() {
        for c in 0..2 {
            assert!((full[2 * first + c] - reduced[2 * j + c]).abs() < 1e-14);
        }
        first += size;
    }
}

#[test]
fn analytic_unit_derivatives_match_central_differences() {
    let model = StuartLandau::new(4);
    let mut rng = Random::seeded(11);
    for _ in 0..20 {
        let p = parameters(
            &model,
            rng.uniform_in(-3.0, 3.0),
            rng.uniform_in(-2.0, 2.0),
            rng.uniform_in(-3.0, 3.0),
        );
        let y = [rng.uniform_in(-1.5, 1.5), rng.uniform_in(-1.5, 1.5)];
        let mean = [rng.uniform_in(-1.0, 1.0), rng.uniform_in(-1.0, 1.0)];
        let (mut by_state, mut by_mean) = ([0.0; 4], [0.0; 4]);
        model
            .unit_derivatives(&y, &mean, p.values(), &mut by_state, &mut by_mean)
            .unwrap();
        let (mut fd_state, mut fd_mean) = ([0.0; 4], [0.0; 4]);
        finite_difference::unit_derivatives(
            &model,
            &y,
            &mean,
            p.values(),
            &mut fd_state,
            &mut fd_mean,
        )
        .unwrap();
        let (mut coupling, mut fd_coupling) = ([0.0; 4], [0.0; 4]);
        model.coupling_derivative(&y, &mut coupling).unwrap();
        finite_difference::coupling_derivative(&model, &y, &mut fd_coupling).unwrap();
        // Central differences with h ~ 6e-6: truncation h^2 |g'''| / 6 ~ 1e-10 for |y| < 1.5.
        for (a, b) in by_state
            .iter()
            .chain(&by_mean)
            .chain(&coupling)
            .zip(fd_state.iter().chain(&fd_mean).chain(&fd_coupling))
        {
            assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        }
    }
}

#[test]
fn reduced_jacobians_are_analytic_and_match_differences_of_the_reduced_field() {
    // Uneven clusters 3-1-2 (weights 1/2, 1/6, 1/3), and a two-cluster reduction whose cluster
    // fraction is a parameter: D (eval_weighted) from the unit derivatives against central
    // differences of the reduced field itself.
    let model = StuartLandau::new(6);
    let mut rng = Random::seeded(12);
    let three = ClusterField::new(&model, Partition::new(&[3, 1, 2]).unwrap()).unwrap();
    let fraction = ClusterField::new(&model, Partition::new(&[4, 2]).unwrap())
        .unwrap()
        .with_cluster_fraction()
        .unwrap();
    assert!(three.has_analytic_jacobian() && fraction.has_analytic_jacobian());
    for _ in 0..10 {
        let p = parameters(
            &model,
            2.0,
            rng.uniform_in(-2.0, 2.0),
            rng.uniform_in(-3.0, 3.0),
        );
        let y: Vec<f64> = (0..6).map(|_| rng.uniform_in(-1.5, 1.5)).collect();
        let mismatch = finite_difference::jacobian_mismatch(&three, &y, p.values()).unwrap();
        assert!(mismatch < 1e-8, "3-1-2: Jacobian mismatch {mismatch:e}");
        let mut q = p.values().to_vec();
        q.push(rng.uniform_in(0.05, 0.95));
        let mismatch = finite_difference::jacobian_mismatch(&fraction, &y[..4], &q).unwrap();
        assert!(
            mismatch < 1e-8,
            "eps = {}: Jacobian mismatch {mismatch:e}",
            q[3]
        );
    }
}

#[test]
fn rk4_and_dormand_prince_agree_on_a_random_ensemble() {
    let model = StuartLandau::new(6);
    let p = parameters(&model, 2.0, 1.12, -2.0);
    let mut rng = Random::seeded(5);
    let x0: Vec<f64> = (0..12).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let reference = integrate(&model, &p, &x0, vec![0.0, 5.0]);
    let mut trajectory = Trajectory::default();
    let rk4 = solve(
        &model,
        p.values(),
        &Rk4::new(0.001),
        0.0,
        5.0,
        &x0,
        &Sampling::Final,
        &mut trajectory,
    )
    .unwrap();
    for (a, b) in rk4.state.iter().zip(reference.state(1)) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn field_is_equivariant_under_permutations_and_phase_rotations(
        seed in any::<u64>(),
        n in 1usize..24,
        c2 in -3.0..3.0f64,
        alpha in -2.0..2.0f64,
        beta in -3.0..3.0f64,
    ) {
        let model = StuartLandau::new(n);
        let p = parameters(&model, c2, alpha, beta);
        let mut rng = Random::seeded(seed);
        let worst = check_equivariance(&model, p.values(), 8, 1.5, &mut rng).unwrap();
        prop_assert!(worst.relative_error < 1e-13, "relative error {:e}", worst.relative_error);
    }
}

#[test]
fn equivariance_check_detects_a_broken_symmetry() {
    // A field that singles out unit 0 must fail the same check the model passes.
    struct Pinned(StuartLandau);
    impl VectorField for Pinned {
        fn dimension(&self) -> usize {
            self.0.dimension()
        }
        fn parameters(&self) -> &[clusterfold_framework::model::ParameterSpec] {
            self.0.parameters()
        }
        fn eval(
            &self,
            x: &[f64],
            p: &[f64],
            dx: &mut [f64],
        ) -> Result<(), clusterfold_framework::model::FieldError> {
            self.0.eval(x, p, dx)?;
            dx[0] += 0.1;
            Ok(())
        }
    }
    impl Model for Pinned {
        fn info(&self) -> &clusterfold_framework::model::ModelInfo {
            self.0.info()
        }
        fn layout(&self) -> &clusterfold_framework::model::StateLayout {
            self.0.layout()
        }
        fn symmetry(&self) -> &clusterfold_framework::symmetry::SymmetryGroup {
            self.0.symmetry()
        }
    }
    let model = Pinned(StuartLandau::new(4));
    let p = Parameters::defaults(model.parameters());
    let worst = check_equivariance(&model, p.values(), 16, 1.0, &mut Random::seeded(2)).unwrap();
    assert!(worst.relative_error > 1e-3, "{worst:?}");
}

#[test]
fn the_model_passes_the_framework_conformance_check() {
    use clusterfold_framework::testing::Conformance;
    for n in [1, 2, 7] {
        let model = StuartLandau::new(n);
        let p = parameters(&model, 2.0, 1.12, -2.0);
        let report = Conformance::default()
            .check(&model, p.values())
            .unwrap_or_else(|failure| panic!("N = {n}: {failure}"));
        assert!(report.equivariance < 1e-13, "N = {n}: {report:?}");
        // The analytic Jacobian is compared: the model declares one.
        let jacobian = report.jacobian.expect("an analytic Jacobian");
        assert!(jacobian < 1e-7, "N = {n}: {report:?}");
        // Weighted evaluation against the full field: rounding only; analytic Jacobians both.
        let (field, weighted_jacobian) = report.mean_field.expect("a mean-field model");
        assert!(field < 1e-14, "N = {n}: {report:?}");
        assert!(
            weighted_jacobian.expect("N <= dense limit") < 1e-14,
            "N = {n}: {report:?}"
        );
        // alpha = 1.12 > 1: no anti-phase state; sync always.
        assert!(report.named_states_solved.contains(&"sync".to_string()));
        assert!(!report
            .named_states_solved
            .contains(&"anti-phase".to_string()));
    }
    // Where the anti-phase state exists (alpha < 1, N even) it solves too.
    let model = StuartLandau::new(4);
    let p = parameters(&model, 2.0, 0.5, -2.0);
    let report = Conformance::default().check(&model, p.values()).unwrap();
    assert!(
        report
            .named_states_solved
            .contains(&"anti-phase".to_string()),
        "{report:?}"
    );
}

#[test]
fn a_state_with_scattered_membership_is_the_short_form_permuted() {
    use clusterfold_framework::symmetry::{FixedSubspace, Membership};
    // Five oscillators in clusters {1, 3}, {0, 2, 4}: sigma moves them to [2, 3] contiguous,
    // and f(sigma x) = sigma f(x) because the field is S_N-equivariant.
    let model = StuartLandau::new(5);
    let p = parameters(&model, 2.0, 1.12, -2.0);
    let membership = Membership::new(vec![1, 0, 1, 0, 1]).unwrap();
    let clusters = [0.3, -0.7, 1.1, 0.4];
    let mut x = vec![0.0; 10];
    membership.embed(&clusters, 2, &mut x);
    let sigma = membership.to_contiguous();
    let mut short = vec![0.0; 10];
    FixedSubspace::new(membership.partition().clone(), 2).embed(&clusters, &mut short);
    let mut sorted = vec![0.0; 10];
    sigma.act_on_blocks(2, &x, &mut sorted);
    assert_eq!(sorted, short);
    let (mut fx, mut f_short, mut sigma_fx) = (vec![0.0; 10], vec![0.0; 10], vec![0.0; 10]);
    model.eval(&x, p.values(), &mut fx).unwrap();
    model.eval(&short, p.values(), &mut f_short).unwrap();
    sigma.act_on_blocks(2, &fx, &mut sigma_fx);
    let error = sigma_fx
        .iter()
        .zip(&f_short)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(error < 1e-15, "{error:e}");
    // The field keeps the membership's clusters synchronized: f(x) has it too.
    let mut means = [0.0; 4];
    membership.project(&fx, 2, &mut means);
    let mut again = vec![0.0; 10];
    membership.embed(&means, 2, &mut again);
    let spread = again
        .iter()
        .zip(&fx)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(spread < 1e-14, "{spread:e}");
}
