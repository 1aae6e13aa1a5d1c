//! Times the RK4 benchmarks and a memory-bandwidth reference, printing JSON medians.
//!
//! Used by `benches/peers/rk4_numpy.py`, which times numpy on the same work in the same run:
//! `cargo run --release --example rk4_timing -- REPEATS`.

use std::time::Instant;

use clusterfold::framework::integrate::{solve, Integrator, Rk4, Sampling, Trajectory};
use clusterfold::framework::model::{Parameters, VectorField};
use clusterfold::framework::random::Random;
use clusterfold::stuart_landau::StuartLandau;

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn time<F: FnMut()>(repeats: usize, mut f: F) -> f64 {
    f();
    median(
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    let mut rng = Random::seeded(1);

    let n = 1_000_000;
    let model = StuartLandau::new(n);
    let p = Parameters::defaults(model.parameters());
    let x0: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let mut stepper = Rk4::new(1e-4)
        .stepper(&model, p.values(), 0.0, &x0)
        .unwrap();
    let big_step = time(repeats, || {
        stepper.step(&model, p.values(), f64::INFINITY).unwrap()
    });

    // Bandwidth reference: the triad a = b + s c over arrays of the state's size, 24 bytes per
    // element moved.
    let len = 2 * n;
    let (b, c) = (vec![1.0f64; len], vec![2.0f64; len]);
    let mut a = vec![0.0f64; len];
    let triad = time(repeats, || {
        for i in 0..len {
            a[i] = b[i] + 0.5 * c[i];
        }
        std::hint::black_box(&mut a);
    });
    let bandwidth = 24.0 * len as f64 / triad;

    let small = StuartLandau::new(100);
    let ps = Parameters::defaults(small.parameters());
    let y0: Vec<f64> = (0..200).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let small_run = time(repeats, || {
        solve(
            &small,
            ps.values(),
            &Rk4::new(1e-3),
            0.0,
            10.0,
            &y0,
            &Sampling::Final,
            &mut Trajectory::default(),
        )
        .unwrap();
    });
    println!(
        "{{\"rk4_step_n1e6_s\": {big_step:e}, \"rk4_10000_steps_n100_s\": {small_run:e}, \"triad_bandwidth_bytes_per_s\": {bandwidth:e}}}"
    );
}
