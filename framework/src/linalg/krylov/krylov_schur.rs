//! The Krylov-Schur method for a few eigenvalues of a large operator (Stewart 2001).
//!
//! An Arnoldi expansion A V_m = V_m H + f e_m^T is brought to Schur form H = Q T Q^*; the
//! Schur vectors of the wanted Ritz values are moved to the front, the basis is cut to them
//! (A V_p = V_p S + f b^T, still a Krylov relation) and expanded again. Everything here is in
//! real arithmetic: the kept subspace is closed under complex conjugation, so a real
//! orthonormal basis of it exists and is taken. A Ritz value theta_i has converged when the
//! coupling |(b^T Q)_i| of its Schur vector to the residual is below tolerance * |theta_i|.

use nalgebra::{Complex, DMatrix};

use super::{check_count, check_option, check_tolerance, KrylovError};
use crate::linalg::LinearOperator;
use crate::linalg::{axpy, dot, norm};
use crate::random::Random;

/// Which end of the spectrum is wanted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Largest |lambda|: the natural target of a spectral transform (shift-invert).
    LargestMagnitude,
    /// Largest Re(lambda): stability, for operators whose rightmost eigenvalues are also
    /// well separated in magnitude (not stiff ones: transform those first).
    LargestRealPart,
}

impl Target {
    fn key(self, z: Complex<f64>) -> f64 {
        match self {
            Target::LargestMagnitude => z.norm(),
            Target::LargestRealPart => z.re,
        }
    }
}

/// Options of the Krylov-Schur eigensolver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovSchur {
    count: usize,
    subspace: usize,
    tolerance: f64,
    max_restarts: usize,
    target: Target,
    seed: u64,
}

/// Converged eigenvalues, best first by the [`Target`].
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpairs {
    /// The eigenvalues.
    pub values: Vec<Complex<f64>>,
    /// |A x - theta x| / |theta| bound of each (the Schur vector's coupling to the residual).
    pub residuals: Vec<f64>,
    /// Restarts used.
    pub restarts: usize,
    /// Operator applications used.
    pub products: usize,
}

impl KrylovSchur {
    /// `count` eigenvalues at the `target` end, with a default subspace of
    /// max(2 count + 10, 20) vectors, relative tolerance 1e-12 and 500 restarts.
    pub fn new(count: usize, target: Target) -> Result<Self, KrylovError> {
        check_count("count", count)?;
        Ok(Self {
            count,
            subspace: (2 * count + 10).max(20),
            tolerance: 1e-12,
            max_restarts: 500,
            target,
            seed: 0x5eed,
        })
    }

    /// The number of basis vectors kept between restarts; more than count + 2.
    pub fn with_subspace(mut self, subspace: usize) -> Result<Self, KrylovError> {
        check_option(
            "subspace",
            subspace as f64,
            subspace >= self.count + 3,
            "must exceed the eigenvalue count by at least 3",
        )?;
        self.subspace = subspace;
        Ok(self)
    }

    /// The relative residual of a converged Ritz pair, in (0, 1).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self, KrylovError> {
        check_tolerance("tolerance", tolerance)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// The restart limit, at least 1.
    pub fn with_max_restarts(mut self, max_restarts: usize) -> Result<Self, KrylovError> {
        check_count("max_restarts", max_restarts)?;
        self.max_restarts = max_restarts;
        Ok(self)
    }

    /// The seed of the random start vector (the run is deterministic for a given seed).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The `count` eigenvalues of `operator` at the target end.
    pub fn eigenvalues<A: LinearOperator + ?Sized>(
        &self,
        operator: &A,
    ) -> Result<Eigenpairs, KrylovError> {
        let n = operator.dimension();
        let m = self.subspace.min(n);
        let k = self.count.min(n);
        let mut rng = Random::seeded(self.seed);
        let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
        basis.push(random_unit(n, &mut rng));
        // A V_m = V_{m+1} B: B is (m + 1) x m, column-major.
        let mut projected = DMatrix::<f64>::zeros(m + 1, m);
        let mut kept = 0;
        let mut products = 0;
        let mut w = vec![0.0; n];
        for restart in 0..=self.max_restarts {
            for j in kept..m {
                operator.apply(&basis[j], &mut w)?;
                products += 1;
                let next = orthogonalize(&basis, &mut w, |i, c| projected[(i, j)] += c);
                projected[(j + 1, j)] = next;
                let v = if next > f64::EPSILON * 1e3 * projected.column(j).norm().max(1.0) {
                    w.iter().map(|w| w / next).collect()
                } else {
                    // An invariant subspace: go on with a fresh direction.
                    projected[(j + 1, j)] = 0.0;
                    let mut fresh = random_unit(n, &mut rng);
                    let length = orthogonalize(&basis, &mut fresh, |_, _| ());
                    fresh.iter_mut().for_each(|f| *f /= length);
                    fresh
                };
                // The basis holds v_0 .. v_j here: the first pass starts from one vector, a
                // restart from the p kept ones and the residual, with j = p.
                debug_assert_eq!(basis.len(), j + 1);
                basis.push(v);
            }
            let h = projected.rows(0, m).into_owned();
            let coupling_row: Vec<f64> = (0..m).map(|i| projected[(m, i)]).collect();
            let schur = h
                .map(|v| Complex::new(v, 0.0))
                .try_schur(1e-15, 10_000 * m.max(10))
                .ok_or(KrylovError::ProjectedProblem { dimension: m })?;
            let (mut q, mut t) = schur.unpack();
            // Rank the Ritz values, keep the wanted count (closed under conjugation).
            let mut ranked: Vec<usize> = (0..m).collect();
            ranked.sort_by(|&a, &b| {
                self.target
                    .key(t[(b, b)])
                    .total_cmp(&self.target.key(t[(a, a)]))
            });
            let keep = (k + (m - k) / 2).min(m - 1).max(k);
            let selected = conjugation_closed(&t, &ranked, keep);
            reorder(&mut t, &mut q, &selected);
            let couplings: Vec<f64> = (0..m)
                .map(|i| {
                    (0..m)
                        .map(|r| q[(r, i)] * coupling_row[r])
                        .sum::<Complex<f64>>()
                        .norm()
                })
                .collect();
            let relative = |i: usize| couplings[i] / t[(i, i)].norm().max(f64::MIN_POSITIVE.sqrt());
            // The wanted ones are the first k of the selection, in ranked order.
            let worst = (0..k).map(relative).fold(0.0, f64::max);
            if worst <= self.tolerance {
                let mut values: Vec<(Complex<f64>, f64)> =
                    (0..k).map(|i| (t[(i, i)], relative(i))).collect();
                values.sort_by(|a, b| self.target.key(b.0).total_cmp(&self.target.key(a.0)));
                return Ok(Eigenpairs {
                    values: values.iter().map(|v| v.0).collect(),
                    residuals: values.iter().map(|v| v.1).collect(),
                    restarts: restart,
                    products,
                });
            }
            if restart == self.max_restarts {
                return Err(KrylovError::EigenvaluesNotConverged {
                    converged: (0..k).filter(|&i| relative(i) <= self.tolerance).count(),
                    wanted: k,
                    restarts: restart,
                    residual: worst,
                });
            }
            // Cut to a real orthonormal basis U of the kept Schur vectors' span.
            let p = selected.len();
            let u = real_basis(&q, p);
            let mut new_basis: Vec<Vec<f64>> = (0..p).map(|_| vec![0.0; n]).collect();
            for (c, target) in new_basis.iter_mut().enumerate() {
                for r in 0..m {
                    axpy(u[(r, c)], &basis[r], target);
                }
            }
            let residual_vector = std::mem::take(&mut basis[m]);
            let s = u.transpose() * &h * &u;
            let b = nalgebra::RowDVector::from_vec(coupling_row.clone()) * &u;
            projected.fill(0.0);
            projected.view_mut((0, 0), (p, p)).copy_from(&s);
            for c in 0..p {
                projected[(p, c)] = b[c];
            }
            basis.truncate(0);
            basis.extend(new_basis);
            basis.push(residual_vector);
            kept = p;
        }
        unreachable!("the loop returns at its last restart")
    }
}

/// Orthogonalises `w` against `basis` by classical Gram-Schmidt applied twice (CGS2), calling
/// `record(i, c)` with each coefficient; returns the remaining length.
fn orthogonalize(basis: &[Vec<f64>], w: &mut [f64], mut record: impl FnMut(usize, f64)) -> f64 {
    for _ in 0..2 {
        let coefficients: Vec<f64> = basis.iter().map(|v| dot(v, w)).collect();
        for (i, (c, v)) in coefficients.iter().zip(basis).enumerate() {
            axpy(-c, v, w);
            record(i, *c);
        }
    }
    norm(w)
}

fn random_unit(n: usize, rng: &mut Random) -> Vec<f64> {
    let mut v: Vec<f64> = (0..n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let length = norm(&v);
    v.iter_mut().for_each(|x| *x /= length);
    v
}

/// The first `keep` indices of `ranked`, plus the conjugate partner of any complex Ritz value
/// among them whose partner is left out.
fn conjugation_closed(t: &DMatrix<Complex<f64>>, ranked: &[usize], keep: usize) -> Vec<usize> {
    let mut selected: Vec<usize> = ranked[..keep].to_vec();
    let scale = (0..t.nrows()).map(|i| t[(i, i)].norm()).fold(0.0, f64::max);
    let real_threshold = 1e-10 * scale.max(f64::MIN_POSITIVE);
    let mut i = 0;
    while i < selected.len() {
        let z = t[(selected[i], selected[i])];
        if z.im.abs() > real_threshold {
            let partner = ranked
                .iter()
                .copied()
                .filter(|&j| j != selected[i])
                .min_by(|&a, &b| {
                    (t[(a, a)] - z.conj())
                        .norm()
                        .total_cmp(&(t[(b, b)] - z.conj()).norm())
                })
                .expect("a complex Ritz value has a partner");
            if !selected.contains(&partner) {
                selected.push(partner);
            }
        }
        i += 1;
    }
    selected
}

/// Reorders the triangular Schur form T = Q^* H Q so that the diagonal entries at the
/// original positions `selected` come first, in that order, by swaps of neighbours.
fn reorder(t: &mut DMatrix<Complex<f64>>, q: &mut DMatrix<Complex<f64>>, selected: &[usize]) {
    let m = t.nrows();
    // position -> original index
    let mut order: Vec<usize> = (0..m).collect();
    for (target, &original) in selected.iter().enumerate() {
        let mut at = order.iter().position(|&o| o == original).expect("index");
        while at > target {
            swap_neighbours(t, q, at - 1);
            order.swap(at - 1, at);
            at -= 1;
        }
    }
}

/// Exchanges the diagonal entries i and i + 1 of the upper triangular T by a unitary rotation
/// G: T <- G^* T G, Q <- Q G, with G's first column the eigenvector (c, b - a) of the 2 x 2
/// block [[a, c], [0, b]] for b.
fn swap_neighbours(t: &mut DMatrix<Complex<f64>>, q: &mut DMatrix<Complex<f64>>, i: usize) {
    let (a, b, c) = (t[(i, i)], t[(i + 1, i + 1)], t[(i, i + 1)]);
    let x = (c, b - a);
    let r = (x.0.norm_sqr() + x.1.norm_sqr()).sqrt();
    if r == 0.0 {
        return;
    }
    let (g1, g2) = (x.0 / r, x.1 / r);
    let m = t.nrows();
    for col in 0..m {
        let (ti, tj) = (t[(i, col)], t[(i + 1, col)]);
        t[(i, col)] = g1.conj() * ti + g2.conj() * tj;
        t[(i + 1, col)] = -g2 * ti + g1 * tj;
    }
    for matrix in [&mut *t, &mut *q] {
        for row in 0..m {
            let (mi, mj) = (matrix[(row, i)], matrix[(row, i + 1)]);
            matrix[(row, i)] = mi * g1 + mj * g2;
            matrix[(row, i + 1)] = -mi * g2.conj() + mj * g1.conj();
        }
    }
    t[(i + 1, i)] = Complex::new(0.0, 0.0);
}

/// A real orthonormal basis (m x p) of the span of the first p columns of the unitary Q,
/// which is closed under conjugation: the p leading left singular vectors of [Re Q_p, Im Q_p].
fn real_basis(q: &DMatrix<Complex<f64>>, p: usize) -> DMatrix<f64> {
    let m = q.nrows();
    let mut stacked = DMatrix::<f64>::zeros(m, 2 * p);
    for c in 0..p {
        for r in 0..m {
            stacked[(r, c)] = q[(r, c)].re;
            stacked[(r, p + c)] = q[(r, c)].im;
        }
    }
    let svd = stacked.svd(true, false);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let u = svd.u.expect("requested");
    DMatrix::from_fn(m, p, |r, c| u[(r, order[c])])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_checked_where_they_are_set_and_named() {
        let refused = |result: Result<KrylovSchur, KrylovError>| match result {
            Err(KrylovError::InvalidOption { option, value, .. }) => (option, value),
            Ok(solver) => panic!("accepted: {solver:?}"),
            Err(other) => panic!("{other}"),
        };
        let solver = || KrylovSchur::new(4, Target::LargestMagnitude).unwrap();
        assert_eq!(solver().subspace, 20);
        assert_eq!(
            KrylovSchur::new(7, Target::LargestMagnitude)
                .unwrap()
                .subspace,
            24
        );
        assert_eq!(
            refused(KrylovSchur::new(0, Target::LargestMagnitude)),
            ("count", 0.0)
        );
        // The subspace must exceed the count by 3: 7 is the smallest for 4 eigenvalues.
        assert_eq!(solver().with_subspace(7).unwrap().subspace, 7);
        assert_eq!(refused(solver().with_subspace(6)), ("subspace", 6.0));
        assert_eq!(refused(solver().with_tolerance(0.0)), ("tolerance", 0.0));
        assert_eq!(refused(solver().with_tolerance(1.0)), ("tolerance", 1.0));
        assert_eq!(solver().with_tolerance(0.5).unwrap().tolerance, 0.5);
        assert_eq!(
            refused(solver().with_max_restarts(0)),
            ("max_restarts", 0.0)
        );
        assert_eq!(solver().with_max_restarts(1).unwrap().max_restarts, 1);
    }

    #[test]
    fn a_subspace_as_large_as_the_operator_finds_its_eigenvalues_without_a_restart() {
        // diag(1, ..., 10) in a subspace of all 10 dimensions: the Krylov space of a random
        // start is the whole space after 10 products, and the Ritz values are exact.
        let a = DMatrix::from_fn(10, 10, |i, j| if i == j { (i + 1) as f64 } else { 0.0 });
        let found = KrylovSchur::new(3, Target::LargestMagnitude)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        for (z, expected) in found.values.iter().zip([10.0, 9.0, 8.0]) {
            assert!(
                (z - Complex::new(expected, 0.0)).norm() < 1e-12,
                "{z} vs {expected}"
            );
        }
        assert_eq!(found.values.len(), 3);
        assert_eq!((found.products, found.restarts), (10, 0));
    }

    /// A real 60 x 60 block diagonal matrix with 20 complex pairs -0.1 k +- 0.3 k i and 20
    /// real eigenvalues -3 - 0.1 k (k = 1..20), and those eigenvalues. The pairs nearest the
    /// origin are vertices of the spectrum's hull, where Krylov methods converge: a real
    /// eigenvalue inside the hull, even if rightmost, is not found reliably (the
    /// `Target::LargestRealPart` caveat).
    fn pairs_and_reals() -> (DMatrix<f64>, Vec<Complex<f64>>) {
        let mut a = DMatrix::zeros(60, 60);
        let mut values = Vec::new();
        for k in 1..=20 {
            let (re, im) = (-0.1 * k as f64, 0.3 * k as f64);
            let i = 2 * (k - 1);
            a[(i, i)] = re;
            a[(i + 1, i + 1)] = re;
            a[(i, i + 1)] = im;
            a[(i + 1, i)] = -im;
            a[(39 + k, 39 + k)] = -3.0 - 0.1 * k as f64;
            values.extend([Complex::new(re, im), Complex::new(re, -im)]);
            values.push(Complex::new(-3.0 - 0.1 * k as f64, 0.0));
        }
        (a, values)
    }

    #[test]
    fn restarted_runs_find_complex_pairs_at_either_end() {
        let (a, _) = pairs_and_reals();
        // Rightmost: the pairs -0.1 +- 0.3i and -0.2 +- 0.6i, found with restarts in the
        // default 20 vectors. (In 12 the run stagnates: 0 of 4 converged in 500 restarts.
        // ARPACK, scipy.sparse.linalg.eigs(which = "LR", ncv = 12, tol = 1e-10), stops
        // unconverged on this matrix too: 0 or 2 of 4 after 500 iterations from four start
        // vectors; with 20 it converges.)
        let rightmost = KrylovSchur::new(4, Target::LargestRealPart)
            .unwrap()
            .with_tolerance(1e-10)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        assert_eq!(rightmost.values.len(), 4);
        let expected = [
            Complex::new(-0.1, 0.3),
            Complex::new(-0.1, -0.3),
            Complex::new(-0.2, 0.6),
            Complex::new(-0.2, -0.6),
        ];
        for want in expected {
            let nearest = rightmost
                .values
                .iter()
                .map(|z| (z - want).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-8, "{want} not among {:?}", rightmost.values);
        }
        let real_parts: Vec<f64> = rightmost.values.iter().map(|z| z.re).collect();
        assert!(real_parts[1] > real_parts[2], "best first: {real_parts:?}");
        assert!(rightmost.restarts > 0, "{rightmost:?}");
        assert!(
            rightmost.residuals.iter().all(|r| *r <= 1e-10),
            "{:?}",
            rightmost.residuals
        );
        assert!(rightmost.products > 20, "{}", rightmost.products);
        // Largest magnitude: the pair -2 +- 6i (|.| = 6.32), ahead of -1.9 +- 5.7i (6.01).
        let largest = KrylovSchur::new(2, Target::LargestMagnitude)
            .unwrap()
            .with_subspace(12)
            .unwrap()
            .with_tolerance(1e-10)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        assert_eq!(largest.values.len(), 2);
        for z in &largest.values {
            assert!(
                (z.re + 2.0).abs() < 1e-8 && (z.im.abs() - 6.0).abs() < 1e-8,
                "{z}"
            );
        }
        assert!((largest.values[0].im + largest.values[1].im).abs() < 1e-8);
        // Too few restarts to converge is an error that says so.
        let short = KrylovSchur::new(4, Target::LargestRealPart)
            .unwrap()
            .with_subspace(7)
            .unwrap()
            .with_max_restarts(1)
            .unwrap()
            .eigenvalues(&a);
        match short {
            Err(KrylovError::EigenvaluesNotConverged {
                converged,
                wanted,
                restarts,
                residual,
            }) => {
                // One restart of 7 vectors converges none of the 4 to 1e-12.
                assert_eq!((converged, wanted, restarts), (0, 4, 1));
                assert!(residual > 1e-12, "{residual}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn scaling_the_operator_by_a_power_of_two_scales_the_eigenvalues_and_nothing_else() {
        // The convergence test is relative (|coupling| <= tolerance |theta|): A and 2^s A take
        // the same restarts, and their eigenvalues differ by the factor 2^s (to 1e-12 here).
        let (a, _) = pairs_and_reals();
        let solver = KrylovSchur::new(4, Target::LargestRealPart)
            .unwrap()
            .with_tolerance(1e-10)
            .unwrap();
        let unscaled = solver.eigenvalues(&a).unwrap();
        for scale in [2f64.powi(20), 2f64.powi(-20)] {
            let scaled = solver.eigenvalues(&(&a * scale)).unwrap();
            assert_eq!(
                (scaled.restarts, scaled.products),
                (unscaled.restarts, unscaled.products),
                "scale {scale}"
            );
            for (z, w) in scaled.values.iter().zip(&unscaled.values) {
                assert!((z / scale - w).norm() <= 1e-12 * w.norm(), "{z} vs {w}");
            }
        }
    }

    #[test]
    fn a_restart_keeps_the_count_and_half_the_rest() {
        // A real spectrum (no conjugate partner is added): the first pass spends m products,
        // each restart m - keep with keep = k + (m - k)/2, here 12 - 7 = 5.
        let a = DMatrix::from_fn(
            100,
            100,
            |i, j| {
                if i == j {
                    1.05f64.powi(i as i32)
                } else {
                    0.0
                }
            },
        );
        let found = KrylovSchur::new(3, Target::LargestMagnitude)
            .unwrap()
            .with_subspace(12)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        assert!(found.restarts > 1, "{found:?}");
        assert_eq!(found.products, 12 + 5 * found.restarts);
        for (z, i) in found.values.iter().zip([99, 98, 97]) {
            let expected = 1.05f64.powi(i);
            assert!(
                (z.re - expected).abs() < 1e-10 * expected && z.im == 0.0,
                "{z}"
            );
        }
    }

    #[test]
    fn the_random_start_reaches_an_eigenvector_orthogonal_to_the_constant_vector() {
        // I + 4 u u^T with u = (e_0 - e_1)/sqrt 2: eigenvalue 5 on u, 1 elsewhere. A start
        // vector with equal entries has no component along u and would find only 1.
        let a = DMatrix::from_fn(20, 20, |i, j| {
            let u = |k: usize| match k {
                0 => 1.0 / 2f64.sqrt(),
                1 => -1.0 / 2f64.sqrt(),
                _ => 0.0,
            };
            f64::from(u8::from(i == j)) + 4.0 * u(i) * u(j)
        });
        let found = KrylovSchur::new(1, Target::LargestMagnitude)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        assert!(
            (found.values[0] - Complex::new(5.0, 0.0)).norm() < 1e-12,
            "{found:?}"
        );
    }

    #[test]
    fn an_exhausted_krylov_space_goes_on_with_a_fresh_direction() {
        // Three distinct eigenvalues, ten times each: a start vector's Krylov space has
        // dimension 3, and only fresh directions after each breakdown reach the other copies
        // of the eigenvalue 3 (which must come out to the tolerance, twice).
        let a = DMatrix::from_fn(30, 30, |i, j| if i == j { (1 + i % 3) as f64 } else { 0.0 });
        let found = KrylovSchur::new(2, Target::LargestMagnitude)
            .unwrap()
            .with_subspace(12)
            .unwrap()
            .eigenvalues(&a)
            .unwrap();
        for z in &found.values {
            assert!((z - Complex::new(3.0, 0.0)).norm() < 1e-12, "{z}");
        }
        assert_eq!(found.values.len(), 2);
        assert!(found.residuals.iter().all(|r| *r <= 1e-12));
    }

    #[test]
    fn reordering_keeps_the_schur_relation() {
        let mut rng = Random::seeded(11);
        let h = DMatrix::from_fn(8, 8, |_, _| Complex::new(rng.uniform_in(-1.0, 1.0), 0.0));
        let (mut q, mut t) = h.clone().schur().unpack();
        let moved = [t[(5, 5)], t[(2, 2)], t[(7, 7)]];
        reorder(&mut t, &mut q, &[5, 2, 7]);
        for (i, z) in moved.iter().enumerate() {
            assert!((t[(i, i)] - z).norm() < 1e-12, "{i}: {} vs {z}", t[(i, i)]);
        }
        let back = &q * &t * q.adjoint();
        assert!((back - &h).norm() < 1e-12);
        for r in 1..8 {
            for c in 0..r {
                assert!(t[(r, c)].norm() < 1e-12, "T[{r},{c}] = {}", t[(r, c)]);
            }
        }
    }
}
