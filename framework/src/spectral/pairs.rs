//! A complex field stored in a real state vector: grid value W_j = x_{2j} + i x_{2j+1}.

use nalgebra::Complex;
use rayon::prelude::*;

/// Arrays of at least this many points are converted in parallel chunks.
const PARALLEL_FROM: usize = 16384;

/// Points per parallel chunk.
const CHUNK: usize = 4096;

/// out_j = x_{2j} + i x_{2j+1}: (re, im) pairs into complex values (`x` has 2 values per
/// entry of `out`).
pub fn load_pairs(x: &[f64], out: &mut [Complex<f64>]) {
    let load = |(out, x): (&mut [Complex<f64>], &[f64])| {
        for (z, pair) in out.iter_mut().zip(x.chunks_exact(2)) {
            *z = Complex::new(pair[0], pair[1]);
        }
    };
    if out.len() >= PARALLEL_FROM {
        out.par_chunks_mut(CHUNK)
            .zip(x.par_chunks(2 * CHUNK))
            .for_each(load);
    } else {
        load((out, x));
    }
}

/// (out_{2j}, out_{2j+1}) = (re z_j, im z_j): complex values into (re, im) pairs.
pub fn store_pairs(z: &[Complex<f64>], out: &mut [f64]) {
    let store = |(out, z): (&mut [f64], &[Complex<f64>])| {
        for (pair, w) in out.chunks_exact_mut(2).zip(z) {
            pair[0] = w.re;
            pair[1] = w.im;
        }
    };
    if z.len() >= PARALLEL_FROM {
        out.par_chunks_mut(2 * CHUNK)
            .zip(z.par_chunks(CHUNK))
            .for_each(store);
    } else {
        store((out, z));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_and_complex_values_convert_both_ways_in_order() {
        // Below and above the parallel threshold, with a partial last chunk.
        for points in [3, PARALLEL_FROM + 5] {
            let x: Vec<f64> = (0..2 * points).map(|i| i as f64 * 0.5 - 7.0).collect();
            let mut z = vec![Complex::new(f64::NAN, f64::NAN); points];
            load_pairs(&x, &mut z);
            for (j, w) in z.iter().enumerate() {
                assert_eq!(*w, Complex::new(x[2 * j], x[2 * j + 1]), "point {j}");
            }
            let mut back = vec![f64::NAN; 2 * points];
            store_pairs(&z, &mut back);
            assert_eq!(back, x);
        }
    }
}
