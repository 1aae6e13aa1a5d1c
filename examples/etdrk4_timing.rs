//! Times one ETDRK4 step of the Ginzburg-Landau field (2D 256 x 256 and 1D n = 4096) and
//! prints JSON medians; also checks the state against a reference the peer script compares.
//!
//! Used by `benches/peers/etdrk4_peers.py`, which times numpy and pyfftw on the same scheme in
//! the same run: `cargo run --release --example etdrk4_timing -- REPEATS`.

use std::time::Instant;

use clusterfold::framework::integrate::{Etdrk4, Integrator};
use clusterfold::framework::model::{Parameters, VectorField};
use clusterfold::ginzburg_landau::{parameter_specs, GinzburgLandau};

/// The peer's initial field: W(x, y) = 0.8 + 0.3 cos(2 pi x) + 0.2 i sin(2 pi (x + 2 y)).
fn initial(model: &GinzburgLandau) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    (0..model.grid().len())
        .flat_map(|j| {
            let (x, y) = model.grid().coordinates(j);
            [
                0.8 + 0.3 * (tau * x).cos(),
                0.2 * (tau * (x + 2.0 * y)).sin(),
            ]
        })
        .collect()
}

/// Median seconds per step over `repeats` batches of `steps` steps, and the state after one
/// batch from the initial field (the peers check it).
fn time_steps(model: &GinzburgLandau, steps: usize, repeats: usize) -> (f64, Vec<f64>) {
    let p = Parameters::defaults(&parameter_specs())
        .with("d_re", 1e-3)
        .unwrap()
        .with("d_im", 5e-4)
        .unwrap();
    let x0 = initial(model);
    let dt = 0.05;
    let mut stepper = Etdrk4::new(dt)
        .stepper(model, p.values(), 0.0, &x0)
        .unwrap();
    for _ in 0..steps {
        stepper.step(model, p.values(), f64::INFINITY).unwrap();
    }
    let check = stepper.state().to_vec();
    let mut samples: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..steps {
                stepper.step(model, p.values(), f64::INFINITY).unwrap();
            }
            start.elapsed().as_secs_f64() / steps as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    (samples[samples.len() / 2], check)
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(9);
    let plane = GinzburgLandau::on_grid(2, 256, 1.0).unwrap();
    let line = GinzburgLandau::on_grid(1, 4096, 1.0).unwrap();
    let (t2, x2) = time_steps(&plane, 20, repeats);
    let (t1, x1) = time_steps(&line, 200, repeats);
    // One forward and one inverse 2D transform, for where the step's time goes.
    let mut data: Vec<clusterfold::framework::nalgebra::Complex<f64>> = initial(&plane)
        .chunks_exact(2)
        .map(|w| clusterfold::framework::nalgebra::Complex::new(w[0], w[1]))
        .collect();
    let mut transforms: Vec<f64> = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..20 {
                plane.grid().forward(&mut data);
                plane.grid().inverse(&mut data);
            }
            start.elapsed().as_secs_f64() / 20.0
        })
        .collect();
    transforms.sort_by(f64::total_cmp);
    eprintln!(
        "2D 256 x 256: forward + inverse transform {:.3e} s",
        transforms[transforms.len() / 2]
    );
    // The nonlinear term's F N(F^-1 c) both ways, alternating in each batch: the grid's fused
    // pass against inverse, the cubic on the whole array, forward.
    let cubic = |piece: &mut [clusterfold::framework::nalgebra::Complex<f64>]| {
        for w in piece {
            *w *= -w.norm_sqr();
        }
    };
    let (mut fused, mut stepwise): (Vec<f64>, Vec<f64>) = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..20 {
                plane.grid().through_grid(&mut data, cubic);
            }
            let fused = start.elapsed().as_secs_f64() / 20.0;
            let start = Instant::now();
            for _ in 0..20 {
                plane.grid().inverse(&mut data);
                cubic(&mut data);
                plane.grid().forward(&mut data);
            }
            (fused, start.elapsed().as_secs_f64() / 20.0)
        })
        .unzip();
    fused.sort_by(f64::total_cmp);
    stepwise.sort_by(f64::total_cmp);
    eprintln!(
        "2D 256 x 256: nonlinear term fused {:.3e} s, step by step {:.3e} s",
        fused[fused.len() / 2],
        stepwise[stepwise.len() / 2]
    );
    // The first grid point after the checking batch: the peers must land on the same values.
    println!(
        "{{\"step_2d_256\": {t2:e}, \"step_1d_4096\": {t1:e}, \"check_2d\": [{}, {}], \"check_1d\": [{}, {}], \"dimension_2d\": {}, \"threads\": {}}}",
        x2[0],
        x2[1],
        x1[0],
        x1[1],
        plane.dimension(),
        rayon::current_num_threads()
    );
}
