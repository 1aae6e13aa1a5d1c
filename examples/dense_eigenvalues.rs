//! Times all eigenvalues of dense matrices by nalgebra's Schur decomposition and by faer,
//! printing JSON medians per size: the measurement behind `linalg::FAER_FROM`, the size at
//! which `linalg::eigenvalues` switches from the first to the second.
//!
//! Also the LU factorization with partial pivoting by both. faer runs on rayon's pool:
//! `RAYON_NUM_THREADS=1` makes it sequential. Used by `benches/peers/dense_eigenvalues.py`,
//! which runs it both ways and times numpy.linalg.eigvals and scipy.linalg.lu_factor on the
//! same matrices in the same run:
//! `cargo run --release --example dense_eigenvalues -- REPEATS N1 N2 ...`.

use std::time::Instant;

use clusterfold::framework::linalg::{dense_eigenvalues, DenseLu};
use clusterfold::framework::nalgebra::DMatrix;

/// nalgebra's path of `linalg::eigenvalues` at any size (above `FAER_FROM` the framework
/// itself goes to faer): the real Schur decomposition with the framework's tolerance and
/// iteration limit. None when it does not converge.
fn nalgebra_eigenvalues(a: &DMatrix<f64>) -> Option<usize> {
    let n = a.nrows();
    let schur = a.clone().try_schur(1e-14, 10_000 * n.max(10))?;
    Some(schur.complex_eigenvalues().len())
}

/// nalgebra is timed up to this size: beyond it one decomposition takes seconds (and on
/// the benchmark matrix at n = 1024 it does not converge at all).
const NALGEBRA_UP_TO: usize = 512;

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
            // Not timed above NALGEBRA_UP_TO, or where its Schur iteration does not
            // converge: reported as null.
            let nalgebra = if n <= NALGEBRA_UP_TO && nalgebra_eigenvalues(&a).is_some() {
                format!(
                    "{:e}",
                    median(repeats, || {
                        let _ = nalgebra_eigenvalues(&a);
                    })
                )
            } else {
                "null".to_string()
            };
            let faer = median(repeats, || {
                dense_eigenvalues(&a).expect("converges");
            });
            // LU with partial pivoting, the factorization of Newton and continuation steps.
            let lu_nalgebra = median(repeats, || {
                std::hint::black_box(a.clone().lu());
            });
            let lu_faer = median(repeats, || {
                std::hint::black_box(DenseLu::new(&a));
            });
            format!(
                "{{\"n\": {n}, \"nalgebra\": {nalgebra}, \"faer\": {faer:e}, \
                 \"lu_nalgebra\": {lu_nalgebra:e}, \"lu_faer\": {lu_faer:e}}}"
            )
        })
        .collect();
    println!("[{}]", rows.join(", "));
}
