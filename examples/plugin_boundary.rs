//! Cost of the dynamic call boundary: RK4 runs of N = 100 Stuart-Landau units through the
//! statically linked model and through the same model loaded from its shared library.
//!
//! ```text
//! cargo build --release -p clusterfold-stuart-landau-library
//! cargo run --release --example plugin_boundary -- target/release/libclusterfold_stuart_landau_plugin.so
//! ```
//!
//! Prints the median time of each and their ratio; the two runs are also checked to agree bit
//! for bit.

use std::time::Instant;

use clusterfold::framework::integrate::{solve, Rk4, Sampling, Trajectory};
use clusterfold::framework::model::{Model, Parameters};
use clusterfold::framework::plugin::{DynamicPlugin, ModelFactory, ModelSpec};
use clusterfold::framework::random::Random;
use clusterfold::stuart_landau::StuartLandau;

fn run(model: &dyn Model, x0: &[f64]) -> Vec<f64> {
    let p = Parameters::defaults(model.parameters());
    solve(
        model,
        p.values(),
        &Rk4::new(1e-3),
        0.0,
        10.0,
        x0,
        &Sampling::Final,
        &mut Trajectory::default(),
    )
    .expect("integration")
    .state
}

fn median_seconds(repeats: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut samples: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("give the path of libclusterfold_stuart_landau_plugin.so");
    let repeats: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(21);
    let plugin = DynamicPlugin::load(std::path::Path::new(&path)).expect("loading the plugin");
    let dynamic = plugin
        .create(&ModelSpec {
            units: Some(100),
            options: Default::default(),
        })
        .expect("creating the model");
    let native = StuartLandau::new(100);
    let mut rng = Random::seeded(1);
    let x0: Vec<f64> = (0..200).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    assert_eq!(
        run(&native, &x0),
        run(dynamic.as_ref(), &x0),
        "static and dynamic results differ"
    );
    // Interleave the two to share the machine's noise.
    let mut static_times = Vec::new();
    let mut dynamic_times = Vec::new();
    for _ in 0..repeats {
        static_times.push(median_seconds(1, || {
            run(&native, &x0);
        }));
        dynamic_times.push(median_seconds(1, || {
            run(dynamic.as_ref(), &x0);
        }));
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (s, d) = (median(static_times), median(dynamic_times));
    println!("10,000 RK4 steps of N = 100, median of {repeats}: static {:.3} ms, dynamic {:.3} ms, ratio {:.3}", s * 1e3, d * 1e3, d / s);
}
