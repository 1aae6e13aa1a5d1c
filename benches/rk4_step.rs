//! Criterion benchmarks of the RK4 step on the Stuart-Landau ensemble.
//!
//! `cargo bench --bench rk4_step`. The numpy comparison is `benches/peers/rk4_numpy.py`.

use clusterfold::framework::integrate::{solve, Integrator, Rk4, Sampling, Trajectory};
use clusterfold::framework::model::{Parameters, VectorField};
use clusterfold::framework::random::Random;
use clusterfold::stuart_landau::StuartLandau;
use criterion::{criterion_group, criterion_main, Criterion};

fn random_state(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Random::seeded(seed);
    (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect()
}

fn one_step_of_a_million_units(c: &mut Criterion) {
    let n = 1_000_000;
    let model = StuartLandau::new(n);
    let p = Parameters::defaults(model.parameters());
    let x0 = random_state(n, 1);
    let mut stepper = Rk4::new(1e-4)
        .stepper(&model, p.values(), 0.0, &x0)
        .unwrap();
    let mut group = c.benchmark_group("rk4");
    group.sample_size(20);
    group.bench_function("one step, N = 1e6", |b| {
        b.iter(|| stepper.step(&model, p.values(), f64::INFINITY).unwrap())
    });
    group.finish();
}

fn ten_thousand_steps_of_a_hundred_units(c: &mut Criterion) {
    let n = 100;
    let model = StuartLandau::new(n);
    let p = Parameters::defaults(model.parameters());
    let x0 = random_state(n, 2);
    let mut group = c.benchmark_group("rk4");
    group.sample_size(30);
    group.bench_function("10000 steps, N = 100", |b| {
        b.iter(|| {
            solve(
                &model,
                p.values(),
                &Rk4::new(1e-3),
                0.0,
                10.0,
                &x0,
                &Sampling::Final,
                &mut Trajectory::default(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    one_step_of_a_million_units,
    ten_thousand_steps_of_a_hundred_units
);
criterion_main!(benches);
