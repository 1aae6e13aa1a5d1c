//! Times all eigenvalues of random dense matrices by nalgebra and by faer, printing JSON
//! medians per size: the measurement behind the size at which `linalg` should switch.
//!
//! Used by `benches/peers/dense_eigenvalues.py`, which times numpy.linalg.eigvals on the same
//! matrices in the same run:
//! `cargo run --release --example dense_eigenvalues -- REPEATS N1 N2 ...`.

use std::time::Instant;

use clusterfold::framework::linalg::{dense_eigenvalues, eigenvalues};
use clusterfold::framework::nalgebra::DMatrix;

fn median(repeats: usize, mut f: impl FnMut()) -> f64 {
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

/// The matrix the numpy peer builds too: entry (i, j) = sin(i + 2 j + 1) + 3 [i = j].
fn benchmark_matrix(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        ((i + 2 * j + 1) as f64).sin() + if i == j { 3.0 } else { 0.0 }
    })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let sizes: Vec<usize> = args.filter_map(|s| s.parse().ok()).collect();
    let sizes = if sizes.is_empty() {
        vec![16, 32, 64, 128, 256]
    } else {
        sizes
    };
    let rows: Vec<String> = sizes
        .iter()
        .map(|&n| {
            let a = benchmark_matrix(n);
            // nalgebra's Schur iteration does not always converge on large matrices (it
            // fails on this one at n = 1024): reported as null.
            let nalgebra = if eigenvalues(&a).is_ok() {
                format!(
                    "{:e}",
                    median(repeats, || {
                        let _ = eigenvalues(&a);
                    })
                )
            } else {
                "null".to_string()
            };
            let faer = median(repeats, || {
                dense_eigenvalues(&a).expect("converges");
            });
            format!("{{\"n\": {n}, \"nalgebra\": {nalgebra}, \"faer\": {faer:e}}}")
        })
        .collect();
    println!("[{}]", rows.join(", "));
}
