//! The fused mean-field RK4 kernel is the same method as the generic RK4.

use clusterfold_framework::integrate::{solve, Rk4, Sampling, Solution, Trajectory};
use clusterfold_framework::model::{Parameters, VectorField};
use clusterfold_framework::random::Random;
use clusterfold_stuart_landau::StuartLandau;

fn run(
    model: &StuartLandau,
    integrator: Rk4,
    x0: &[f64],
    t_end: f64,
    sampling: Sampling,
) -> (Solution, Trajectory) {
    let p = Parameters::defaults(model.parameters());
    let mut trajectory = Trajectory::default();
    let solution = solve(
        model,
        p.values(),
        &integrator,
        0.0,
        t_end,
        x0,
        &sampling,
        &mut trajectory,
    )
    .unwrap();
    (solution, trajectory)
}

fn random_state(units: usize, seed: u64) -> Vec<f64> {
    let mut rng = Random::seeded(seed);
    (0..2 * units).map(|_| rng.uniform_in(-1.0, 1.0)).collect()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn fused_and_generic_rk4_agree_for_small_and_blocked_parallel_ensembles() {
    // 9,000 units: 5 blocks swept in turn, the last partial; 70,001 units: 35 blocks swept
    // in parallel. (Below 8192 units RK4 takes the generic path.)
    for (units, steps) in [(9_000, 200), (70_001, 20)] {
        let model = StuartLandau::new(units);
        let x0 = random_state(units, 3);
        let t_end = steps as f64 * 0.005;
        let (fused, _) = run(&model, Rk4::new(0.005), &x0, t_end, Sampling::Final);
        let (generic, _) = run(&model, Rk4::generic(0.005), &x0, t_end, Sampling::Final);
        // Only the order of the mean's summation differs: rounding-level differences.
        let difference = max_difference(&fused.state, &generic.state);
        assert!(difference < 1e-12, "N = {units}: {difference:e}");
        assert_eq!(fused.counters.steps, steps);
    }
}

#[test]
fn fused_rk4_result_is_independent_of_the_thread_count() {
    let units = 80_000;
    let model = StuartLandau::new(units);
    let x0 = random_state(units, 4);
    let in_pool = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                run(&model, Rk4::new(0.01), &x0, 0.1, Sampling::Final)
                    .0
                    .state
            })
    };
    assert_eq!(in_pool(1), in_pool(2));
}

#[test]
fn fused_rk4_dense_output_and_order() {
    let units = 8_192;
    let model = StuartLandau::new(units);
    let x0 = random_state(units, 5);
    // Reference: a much finer generic run sampled at off-grid times.
    let times: Vec<f64> = (0..=13).map(|i| i as f64 * 0.37).collect();
    let (_, reference) = run(
        &model,
        Rk4::generic(1e-3),
        &x0,
        4.81,
        Sampling::Times(times.clone()),
    );
    let error = |h: f64| {
        let (solution, trajectory) = run(
            &model,
            Rk4::new(h),
            &x0,
            4.81,
            Sampling::Times(times.clone()),
        );
        let end = max_difference(&solution.state, reference.state(times.len() - 1));
        let dense = (0..times.len())
            .map(|i| max_difference(trajectory.state(i), reference.state(i)))
            .fold(0.0, f64::max);
        (end, dense)
    };
    let (coarse, fine) = (error(0.02), error(0.01));
    let order = (coarse.0 / fine.0).log2();
    assert!((order - 4.0).abs() < 0.3, "end-point order {order}");
    // The third-order continuous extension: interpolation error O(h^4) locally, below 1e-6 here.
    assert!(fine.1 < 1e-6, "dense output error {:e}", fine.1);
}
