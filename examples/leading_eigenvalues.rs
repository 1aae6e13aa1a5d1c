//! Times the leading eigenvalues of the Stuart-Landau ring's uniform state, matrix-free,
//! printing JSON: the median time, the eigenvalues, the inner solves and the peak memory.
//!
//! Used by `benches/peers/eigs_arpack.py`, which runs scipy's ARPACK on the same operator in
//! the same run: `cargo run --release --example leading_eigenvalues -- UNITS COUNT REPEATS
//! [TOLERANCE INNER_TOLERANCE]` (the eigensolver's and its inner GMRES(60)'s relative
//! tolerances; the `LeadingSpectrum` defaults, 1e-12 and 1e-13, otherwise).

use std::f64::consts::TAU;
use std::time::Instant;

use clusterfold::framework::equilibria::{LeadingSpectrum, RelativeEquilibriumSolution};
use clusterfold::framework::linalg::Gmres;
use clusterfold::framework::model::Model;
use clusterfold::framework::testing::models::StuartLandauRing;

fn argument<T: std::str::FromStr>(k: usize, default: T) -> T {
    std::env::args()
        .nth(k)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Peak resident memory of this process in bytes (VmHWM), where /proc has it.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kilobytes: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kilobytes * 1024)
}

fn main() {
    let (units, count, repeats) = (argument(1, 65_536), argument(2, 10), argument(3, 5));
    // The eigensolver's and the inner GMRES's relative tolerances (the defaults otherwise).
    let defaults = LeadingSpectrum::default();
    let tolerance = argument(4, defaults.tolerance);
    let inner_tolerance = argument(5, defaults.inner.tolerance());
    let ring = StuartLandauRing::new(units);
    // The ring of the tests: length 2 pi, D = 0.5 + 0.4 i, c2 = 1.
    let scale = (units as f64 / TAU).powi(2);
    let p = [1.0, 0.5 * scale, 0.4 * scale];
    let (state, omega) = ring.plane_wave(0, &p);
    let solution = RelativeEquilibriumSolution {
        state,
        frequencies: vec![omega],
        residual: 0.0,
        iterations: 0,
        products: 0,
    };
    let generators = ring.symmetry().generators();
    let options = LeadingSpectrum {
        count,
        tolerance,
        inner: Gmres::new(60, 5000, inner_tolerance).expect("an inner tolerance in (0, 1)"),
        ..defaults
    };
    let mut samples = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let found = options
            .compute(&ring, &p, &generators, &solution)
            .expect("the leading spectrum converges");
        samples.push(start.elapsed().as_secs_f64());
        last = Some(found);
    }
    samples.sort_by(f64::total_cmp);
    let found = last.expect("at least one run");
    let values: Vec<String> = found
        .values
        .iter()
        .map(|z| format!("[{:e}, {:e}]", z.re, z.im))
        .collect();
    println!(
        "{{\"seconds\": [{}], \"median\": {:e}, \"solves\": {}, \"deflated\": {}, \
         \"peak_bytes\": {}, \"values\": [{}]}}",
        samples
            .iter()
            .map(|s| format!("{s:e}"))
            .collect::<Vec<_>>()
            .join(", "),
        samples[samples.len() / 2],
        found.solves,
        found.deflated,
        peak_memory().unwrap_or(0),
        values.join(", ")
    );
}
