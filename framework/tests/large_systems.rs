//! Matrix-free numerics against exact answers: GMRES and Krylov-Schur against dense
//! factorizations, Newton-Krylov and the leading spectrum of a ring of 10^4 oscillators
//! against its plane waves and dispersion relation, and the lattice symmetries.

use std::f64::consts::TAU;

use clusterfold_framework::equilibria::{
    LeadingSpectrum, NewtonKrylov, RelativeEquilibriumSolution,
};
#[cfg(feature = "faer")]
use clusterfold_framework::linalg::{dense_eigenvalues, DenseLu};
use clusterfold_framework::linalg::{
    eigenvalues, Gmres, Identity, JacobianOperator, KrylovSchur, LinearOperator, LuFactorization,
    Target,
};
use clusterfold_framework::model::{
    finite_difference, FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use clusterfold_framework::nalgebra::{Complex, DMatrix};
use clusterfold_framework::random::Random;
use clusterfold_framework::symmetry::{
    check_equivariance, Generator, GroupFactor, Lattice, SymmetryGroup,
};
use clusterfold_framework::testing::models::StuartLandauRing;
use clusterfold_framework::testing::{Conformance, ConformanceFailure};

/// A well-conditioned nonsymmetric matrix: identity-dominated with a random part.
/// The distance from z to the nearest of `values`.
fn distance_to_nearest(values: &[Complex<f64>], z: &Complex<f64>) -> f64 {
    values
        .iter()
        .map(|v| (v - z).norm())
        .fold(f64::INFINITY, f64::min)
}

fn random_matrix(n: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = Random::seeded(seed);
    DMatrix::from_fn(n, n, |i, j| {
        rng.uniform_in(-1.0, 1.0) / (n as f64).sqrt() + if i == j { 3.0 } else { 0.0 }
    })
}

#[test]
fn gmres_solves_what_lu_solves_with_and_without_restarts() {
    let n = 120;
    let a = random_matrix(n, 1);
    let mut rng = Random::seeded(2);
    let b: Vec<f64> = (0..n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let mut exact = b.clone();
    let mut lu = LuFactorization::new(n);
    lu.matrix_mut().copy_from(&a);
    lu.factor().expect("regular");
    lu.solve_in_place(&mut exact);
    for restart in [5, 200] {
        let mut x = vec![0.0; n];
        let solution = Gmres::new(restart, 10_000, 1e-12)
            .unwrap()
            .solve(&a, &Identity, &b, &mut x)
            .unwrap();
        let error = x
            .iter()
            .zip(&exact)
            .map(|(x, e)| (x - e).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-11, "GMRES({restart}): error {error:e}");
        assert!(solution.residual <= 1e-12);
    }
    // A tolerance out of range is an error naming the option.
    let error = Gmres::default()
        .with_tolerance(0.0)
        .unwrap_err()
        .to_string();
    assert!(error.contains("tolerance"), "{error}");
}

#[test]
fn gmres_reports_a_solve_it_cannot_finish() {
    // A rotation by a small angle: GMRES(1) stagnates on it.
    let n = 50;
    let a = DMatrix::from_fn(n, n, |i, j| if (i + 1) % n == j { 1.0 } else { 0.0 });
    let b: Vec<f64> = (0..n).map(|i| if i == 0 { 1.0 } else { 0.0 }).collect();
    let mut x = vec![0.0; n];
    let error = Gmres::new(1, 200, 1e-10)
        .unwrap()
        .solve(&a, &Identity, &b, &mut x)
        .unwrap_err();
    assert!(error.to_string().contains("did not converge"), "{error}");
}

#[test]
fn krylov_schur_finds_the_dominant_eigenvalues_of_a_dense_matrix() {
    let n = 300;
    let mut rng = Random::seeded(7);
    // Random matrix with a few eigenvalues pushed out: spectrum radius ~1 plus outliers.
    let mut a = DMatrix::from_fn(n, n, |_, _| rng.uniform_in(-1.0, 1.0) / (n as f64).sqrt());
    for (i, shift) in [4.0, -3.5, 3.0, 2.5].iter().enumerate() {
        a[(i, i)] += shift;
    }
    let dense = eigenvalues(&a).unwrap();
    let mut by_magnitude = dense.clone();
    by_magnitude.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    // The four outliers; the bulk's eigenvalues have nearly equal magnitudes, and which of
    // them a Krylov method meets first is not defined.
    let found = KrylovSchur::new(4, Target::LargestMagnitude)
        .unwrap()
        .eigenvalues(&a)
        .unwrap();
    for (k, value) in found.values.iter().enumerate() {
        let nearest = distance_to_nearest(&dense, value);
        assert!(
            nearest < 1e-10,
            "{k}: {value} is no eigenvalue ({nearest:e})"
        );
        assert!(
            (value.norm() - by_magnitude[k].norm()).abs() < 1e-10,
            "{k}: |{value}| vs |{}|",
            by_magnitude[k]
        );
    }
    let rightmost = KrylovSchur::new(3, Target::LargestRealPart)
        .unwrap()
        .eigenvalues(&a)
        .unwrap();
    for (k, value) in rightmost.values.iter().enumerate() {
        assert!(
            (value - dense[k]).norm() < 1e-10,
            "{k}: {value} vs {}",
            dense[k]
        );
    }
}

/// The ring of the tests: n units on a domain of length 2 pi, so the lattice coupling is
/// D (n / 2 pi)^2 with D = 0.5 + 0.4 i: a stiff operator whose leading modes are O(1) apart.
fn ring_parameters(n: usize) -> Vec<f64> {
    let scale = (n as f64 / TAU).powi(2);
    vec![1.0, 0.5 * scale, 0.4 * scale]
}

#[test]
fn ring_derivatives_and_symmetry() {
    let n = 40;
    let ring = StuartLandauRing::new(n);
    let p = ring_parameters(n);
    let mut rng = Random::seeded(5);
    let x: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let v: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let (mut analytic, mut fd) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    ring.jacobian_vector_product(&x, &p, &v, &mut analytic)
        .unwrap();
    finite_difference::jacobian_vector_product(&ring, &x, &p, &v, &mut fd).unwrap();
    let scale = analytic.iter().fold(1.0_f64, |m, a| m.max(a.abs()));
    let mismatch = analytic
        .iter()
        .zip(&fd)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / scale;
    assert!(
        mismatch < 1e-7,
        "J v analytic vs central difference: {mismatch:e}"
    );
    let violation = check_equivariance(&ring, &p, 20, 1.0, &mut rng).unwrap();
    assert!(violation.relative_error < 1e-13, "{violation:?}");
}

/// The ring with one deliberate change.
struct Altered {
    ring: StuartLandauRing,
    symmetry: SymmetryGroup,
    alteration: Alteration,
}

#[derive(Clone, Copy, PartialEq)]
enum Alteration {
    /// A site-dependent frequency: no translation symmetry.
    Inhomogeneous,
    /// An advection term W_{k+1} - W_{k-1}: translations stay, the reflection goes.
    Chiral,
    /// The analytic J(x)v with the sign of its conjugate cubic term flipped.
    WrongDerivative,
    /// The field alone: J(x)v by the framework's finite-difference default.
    NoAnalyticProduct,
}

impl Altered {
    fn new(n: usize, alteration: Alteration) -> Self {
        let ring = StuartLandauRing::new(n);
        let symmetry = ring.symmetry().clone();
        Self {
            ring,
            symmetry,
            alteration,
        }
    }

    /// The same field declaring only `factors`.
    fn declaring(mut self, factors: Vec<GroupFactor>) -> Self {
        self.symmetry = SymmetryGroup::new(self.ring.layout().clone(), factors);
        self
    }
}

impl VectorField for Altered {
    fn dimension(&self) -> usize {
        self.ring.dimension()
    }
    fn parameters(&self) -> &[ParameterSpec] {
        self.ring.parameters()
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.ring.eval(x, p, dx)?;
        let n = x.len() / 2;
        for k in 0..n {
            match self.alteration {
                Alteration::Inhomogeneous => {
                    let w = 0.1 * k as f64;
                    dx[2 * k] -= w * x[2 * k + 1];
                    dx[2 * k + 1] += w * x[2 * k];
                }
                Alteration::Chiral => {
                    let (next, previous) = ((k + 1) % n, (k + n - 1) % n);
                    dx[2 * k] += 0.3 * (x[2 * next] - x[2 * previous]);
                    dx[2 * k + 1] += 0.3 * (x[2 * next + 1] - x[2 * previous + 1]);
                }
                Alteration::WrongDerivative | Alteration::NoAnalyticProduct => {}
            }
        }
        Ok(())
    }
    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        if self.alteration != Alteration::WrongDerivative {
            return finite_difference::jacobian_vector_product(self, x, p, v, out);
        }
        self.ring.jacobian_vector_product(x, p, v, out)?;
        for (k, w) in out.chunks_exact_mut(2).enumerate() {
            // add 2 (1 + i c2) W^2 conj(dW): the conjugate term with the wrong sign
            let (a, b) = (x[2 * k], x[2 * k + 1]);
            let (c, d) = (v[2 * k], -v[2 * k + 1]);
            let (re, im) = (a * a - b * b, 2.0 * a * b);
            let (pr, pi) = (re * c - im * d, re * d + im * c);
            w[0] += 2.0 * (pr - p[0] * pi);
            w[1] += 2.0 * (pi + p[0] * pr);
        }
        Ok(())
    }
    fn has_analytic_jacobian_vector_product(&self) -> bool {
        self.alteration == Alteration::WrongDerivative
    }
}

impl Model for Altered {
    fn info(&self) -> &ModelInfo {
        self.ring.info()
    }
    fn layout(&self) -> &StateLayout {
        self.ring.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}

#[test]
fn equivariance_check_fails_for_a_field_that_breaks_each_lattice_symmetry() {
    let n = 12;
    let p = [1.0, 1.0, 0.5];
    let lattice = Lattice::ring(n);
    let cases = [
        (
            Alteration::Inhomogeneous,
            GroupFactor::LatticeTranslations(lattice.clone()),
            true,
        ),
        (
            Alteration::Chiral,
            GroupFactor::LatticeTranslations(lattice.clone()),
            false,
        ),
        (
            Alteration::Chiral,
            GroupFactor::LatticeReflections(lattice.clone()),
            true,
        ),
    ];
    for (alteration, factor, breaks) in cases {
        let model = Altered::new(n, alteration).declaring(vec![factor.clone()]);
        let violation = check_equivariance(&model, &p, 30, 1.0, &mut Random::seeded(9)).unwrap();
        if breaks {
            assert!(violation.relative_error > 1e-3, "{factor:?}: {violation:?}");
        } else {
            assert!(
                violation.relative_error < 1e-13,
                "{factor:?}: {violation:?}"
            );
        }
    }
    // The square torus's axis exchange: a field coupling only along the first axis breaks it.
    let torus = Lattice::torus(4, 4);
    let exchange = torus.reflection(&[false, false], true);
    assert_eq!(exchange.image(1), 4);
}

/// Newton-Krylov for the stiff ring: its coupling d ~ 1.6e6 cancels in the Laplacian, so f is
/// evaluated with a rounding error of about 4 d eps ~ 1e-9; the residual cannot go far below.
fn stiff_newton() -> NewtonKrylov {
    let mut solver = NewtonKrylov::default();
    solver.newton.tolerance = 3e-9;
    solver
}

#[test]
fn newton_krylov_finds_the_uniform_state_and_a_plane_wave_of_a_ring_of_ten_thousand() {
    let n = 10_000;
    let ring = StuartLandauRing::new(n);
    let p = ring_parameters(n);
    let generators = ring.symmetry().generators();
    assert_eq!(generators, [Generator::PhaseRotation]);
    let mut rng = Random::seeded(3);
    for q in [0, 1] {
        let (exact, omega) = ring.plane_wave(q, &p);
        // Perturb every unit by a smooth long-wave disturbance of size 1e-2, plus noise.
        let guess: Vec<f64> = exact
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x * (1.0 + 0.01 * (TAU * (i / 2) as f64 / n as f64 * 2.0).cos())
                    + 1e-3 * rng.uniform_in(-1.0, 1.0)
            })
            .collect();
        let solution = stiff_newton()
            .solve_relative_equilibrium(&ring, &p, &generators, &guess, &[omega + 0.05])
            .unwrap();
        assert!(
            (solution.frequencies[0] - omega).abs() < 1e-9,
            "q = {q}: omega {} vs {omega}",
            solution.frequencies[0]
        );
        let amplitude = (1.0 + p[1] * ring.laplacian_eigenvalue(q)).sqrt();
        let worst = solution
            .state
            .chunks_exact(2)
            .map(|w| (w[0].hypot(w[1]) - amplitude).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "q = {q}: |W| off by {worst:e}");
        assert!(
            (1..=12).contains(&solution.iterations),
            "q = {q}: {} iterations",
            solution.iterations
        );
        // Every Newton step costs at least one product in its inner solve.
        assert!(
            solution.products >= solution.iterations,
            "q = {q}: {} products in {} iterations",
            solution.products,
            solution.iterations
        );
    }
}

/// The ring of `n` units, its parameters and generators, and its uniform state solved.
fn uniform_ring(
    n: usize,
) -> (
    StuartLandauRing,
    Vec<f64>,
    Vec<Generator>,
    RelativeEquilibriumSolution,
) {
    let ring = StuartLandauRing::new(n);
    let p = ring_parameters(n);
    let generators = ring.symmetry().generators();
    let (x, omega) = ring.plane_wave(0, &p);
    let solution = stiff_newton()
        .solve_relative_equilibrium(&ring, &p, &generators, &x, &[omega])
        .unwrap();
    (ring, p, generators, solution)
}

#[test]
fn leading_eigenvalues_of_the_uniform_ring_match_the_dispersion_relation() {
    let (ring, p, generators, solution) = uniform_ring(10_000);
    let found = LeadingSpectrum {
        count: 6,
        ..LeadingSpectrum::default()
    }
    .compute(&ring, &p, &generators, &solution)
    .unwrap();
    assert_eq!(found.deflated, 1);
    // The analytic spectrum without the neutral mode (q = 0, eigenvalue 0), rightmost first.
    let mut analytic = ring.uniform_state_spectrum(&p);
    let neutral = analytic
        .iter()
        .position(|z| z.norm() < 1e-12)
        .expect("the phase mode");
    analytic.remove(neutral);
    analytic.sort_by(|a, b| b.re.total_cmp(&a.re));
    // Modes q and n - q share their eigenvalues: a single-vector Krylov method meets a double
    // eigenvalue once. Every eigenvalue found is an analytic one to 1e-8, and the distinct
    // values found are the leading distinct analytic ones.
    let mut distinct: Vec<Complex<f64>> = Vec::new();
    for z in &analytic {
        if distinct.iter().all(|d| (d - z).norm() > 1e-6) {
            distinct.push(*z);
        }
    }
    let mut found_distinct: Vec<Complex<f64>> = Vec::new();
    for z in &found.values {
        let error = distance_to_nearest(&analytic, z);
        assert!(
            error < 1e-8,
            "{z} is off the dispersion relation by {error:e}"
        );
        if found_distinct.iter().all(|d| (d - z).norm() > 1e-6) {
            found_distinct.push(*z);
        }
    }
    assert!(found_distinct.len() >= 3, "{:?}", found.values);
    for (k, z) in found_distinct.iter().enumerate() {
        assert!(
            (z - distinct[k]).norm() < 1e-8,
            "distinct eigenvalue {k}: {z} vs {}",
            distinct[k]
        );
    }
}

#[test]
fn a_neutral_mode_moved_only_a_little_way_is_found_where_it_was_moved() {
    // Deflated by 0.05 past -sigma, the phase mode lands at -(sigma + 0.05) = -0.55, nearer
    // sigma = 0.5 than any eigenvalue of the ring's uniform state (all at or left of -1), so
    // the shift-invert eigensolver finds it first, there and nowhere else.
    let (ring, p, generators, solution) = uniform_ring(1_000);
    let spectrum = LeadingSpectrum {
        count: 3,
        neutral_offset: 0.05,
        ..LeadingSpectrum::default()
    };
    let found = spectrum.compute(&ring, &p, &generators, &solution).unwrap();
    assert_eq!(found.deflated, 1);
    let moved = Complex::new(-(spectrum.shift + spectrum.neutral_offset), 0.0);
    assert!(
        (found.values[0] - moved).norm() < 1e-8,
        "the moved mode: {:?}",
        found.values
    );
    let analytic = ring.uniform_state_spectrum(&p);
    for z in &found.values[1..] {
        let error = distance_to_nearest(&analytic, z);
        assert!(
            error < 1e-8,
            "{z} is off the dispersion relation by {error:e}"
        );
    }
}

#[test]
fn the_jacobian_operator_differences_fields_without_an_analytic_product() {
    // The ring through a wrapper that hides its analytic J v.
    let n = 30;
    let ring = StuartLandauRing::new(n);
    let p = [2.0, 1.0, 0.5];
    let mut rng = Random::seeded(4);
    let x: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let v: Vec<f64> = (0..2 * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    let plain = Altered::new(n, Alteration::NoAnalyticProduct);
    let (mut exact, mut forward) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    JacobianOperator::new(&ring, &x, &p)
        .unwrap()
        .apply(&v, &mut exact)
        .unwrap();
    let operator = JacobianOperator::new(&plain, &x, &p).unwrap();
    assert!(operator.value().is_some());
    operator.apply(&v, &mut forward).unwrap();
    let error = exact
        .iter()
        .zip(&forward)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Forward difference: O(sqrt(eps)) relative to |x| |J| |v| ~ 10.
    assert!(
        error < 1e-5 && error > 0.0,
        "forward difference error {error:e}"
    );
}

#[cfg(feature = "faer")]
#[test]
fn faer_and_nalgebra_eigenvalues_agree_and_krylov_schur_matches_faer_at_512() {
    let a = random_matrix(64, 21);
    let faer = dense_eigenvalues(&a).unwrap();
    let nalgebra = eigenvalues(&a).unwrap();
    assert_eq!(faer.len(), 64);
    for z in &faer {
        let nearest = distance_to_nearest(&nalgebra, z);
        assert!(
            nearest < 1e-10,
            "{z}: nearest nalgebra eigenvalue {nearest:e} away"
        );
    }
    // n = 512 with six outliers on both sides of the bulk (radius ~1).
    let n = 512;
    let mut rng = Random::seeded(22);
    let mut b = DMatrix::from_fn(n, n, |_, _| rng.uniform_in(-1.0, 1.0) / (n as f64).sqrt());
    for (i, shift) in [5.0, -4.5, 4.0, 3.5, -3.0, 2.5].iter().enumerate() {
        b[(i, i)] += shift;
    }
    // Above FAER_FROM the general entry point is faer's solver, bit for bit; the eigenvalues
    // sum to the trace.
    let all = eigenvalues(&b).unwrap();
    assert!(n > clusterfold_framework::linalg::FAER_FROM);
    assert_eq!(all, dense_eigenvalues(&b).unwrap());
    let sum: Complex<f64> = all.iter().sum();
    assert!(
        (sum.re - b.trace()).abs() < 1e-10 && sum.im.abs() < 1e-10,
        "{sum}"
    );
    let mut dense = all;
    dense.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    let found = KrylovSchur::new(6, Target::LargestMagnitude)
        .unwrap()
        .eigenvalues(&b)
        .unwrap();
    for (k, z) in found.values.iter().enumerate() {
        assert!(
            (z - dense[k]).norm() < 1e-10,
            "{k}: {z} vs faer {}",
            dense[k]
        );
    }
}

#[cfg(feature = "faer")]
#[test]
fn a_dense_lu_preconditioner_makes_gmres_a_direct_solve() {
    let n = 200;
    let a = random_matrix(n, 31);
    let lu = DenseLu::new(&a);
    let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    let mut x = vec![0.0; n];
    let solution = Gmres::default().solve(&a, &lu, &b, &mut x).unwrap();
    // One product for the initial residual, one Krylov step, one for the restart check.
    assert!(solution.iterations <= 3, "{solution:?}");
    let mut ax = vec![0.0; n];
    a.apply(&x, &mut ax).unwrap();
    let error = ax
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(error < 1e-12, "{error:e}");
}

#[test]
fn the_conformance_check_passes_the_ring_and_names_what_a_broken_model_gets_wrong() {
    let n = 24;
    let p = [1.5, 2.0, 0.7];
    let report = Conformance::default()
        .check(&StuartLandauRing::new(n), &p)
        .unwrap();
    assert!(report.equivariance < 1e-13, "{report:?}");
    assert!(report.jacobian_vector_product < 1e-8, "{report:?}");
    let wrong = Conformance::default()
        .check(&Altered::new(n, Alteration::WrongDerivative), &p)
        .unwrap_err();
    assert!(
        matches!(wrong, ConformanceFailure::Derivative { error, .. } if error > 0.1),
        "{wrong}"
    );
    let broken = Altered::new(n, Alteration::Inhomogeneous)
        .declaring(vec![GroupFactor::LatticeTranslations(Lattice::ring(n))]);
    let failure = Conformance::default().check(&broken, &p).unwrap_err();
    assert!(
        matches!(failure, ConformanceFailure::Equivariance { .. }),
        "{failure}"
    );
    // Bit-identity: the ring against itself holds; against its finite-difference J v it fails.
    let conformance = Conformance::default();
    conformance
        .check_bit_identical(&StuartLandauRing::new(n), &StuartLandauRing::new(n), &p)
        .unwrap();
    let differs = conformance
        .check_bit_identical(
            &StuartLandauRing::new(n),
            &Altered::new(n, Alteration::WrongDerivative),
            &p,
        )
        .unwrap_err();
    assert!(
        matches!(differs, ConformanceFailure::NotBitIdentical { .. }),
        "{differs}"
    );
}

#[test]
fn the_conformance_check_compares_weighted_and_full_evaluation_of_a_mean_field_model() {
    use clusterfold_framework::testing::models::CoupledLinear;
    let p = [-1000.0, 999.0];
    let model = CoupledLinear::new(7);
    let report = Conformance::default().check(&model, &p).unwrap();
    let (field, jacobian) = report.mean_field.expect("a mean-field model");
    // Values of order 1e3: the weighted field differs by rounding; the weighted Jacobian comes
    // from central differences of the unit (error ~ 1e3 eps / h ~ 1e-11 relative).
    assert!(field < 1e-13, "{report:?}");
    assert!(jacobian.expect("n <= dense limit") < 1e-9, "{report:?}");
    assert!(report.named_states_solved.is_empty());
    // The exact solution: the transverse part decays at a, the mean at a + b.
    let x0 = [1.0, -2.0, 0.5, 0.0, 3.0, -1.0, 0.25];
    let mean = x0.iter().sum::<f64>() / 7.0;
    let x = model.solution(&x0, &p, 1e-3);
    for (x, x0) in x.iter().zip(&x0) {
        let expected = (-1.0f64).exp() * (x0 - mean) + (-1e-3f64).exp() * mean;
        assert!((x - expected).abs() < 1e-15, "{x} vs {expected}");
    }
    // A weighted evaluation off by 1e-9 of a field of size ~3e3 is caught.
    let mut broken = CoupledLinear::new(7);
    broken.weighted_error = 1e-9;
    let failure = Conformance::default().check(&broken, &p).unwrap_err();
    assert!(
        matches!(failure, ConformanceFailure::MeanField { what: "field", error, .. } if error > 1e-13),
        "{failure}"
    );
}

#[test]
fn a_grid_point_without_its_state_says_why() {
    use clusterfold_framework::equilibria::{Absence, GridPointSolver, Newton, StartGuess};
    use clusterfold_framework::model::ClusterGuess;
    use clusterfold_framework::symmetry::Partition;
    use clusterfold_framework::testing::models::CoupledLinear;
    let model = CoupledLinear::new(7);
    let p = [-1000.0, 999.0];
    let solver = |start| GridPointSolver {
        model: &model,
        start,
        newton: Newton::default(),
        multistart: 3,
    };
    let mut rng = Random::seeded(1);
    // The model knows no named states.
    let named = solver(StartGuess::Named {
        name: "sync".into(),
        frequency: None,
    });
    assert_eq!(
        named.solve(&p, None, &mut rng, &mut None),
        Err(Absence::NoGuess)
    );
    // Its only equilibrium is x = 0, where every two clusters coincide: never the 3-4 state,
    // from the guess or from random guesses.
    let explicit = solver(StartGuess::Explicit(ClusterGuess {
        partition: Partition::new(&[3, 4]).unwrap(),
        clusters: vec![0.5, -0.5],
        frequency: None,
    }));
    assert_eq!(
        explicit.solve(&p, None, &mut rng, &mut None),
        Err(Absence::NotFound)
    );
    // A partition of 5 units does not reduce a model of 7.
    let wrong = solver(StartGuess::Explicit(ClusterGuess {
        partition: Partition::new(&[3, 2]).unwrap(),
        clusters: vec![0.5, -0.5],
        frequency: None,
    }));
    assert!(matches!(
        wrong.solve(&p, None, &mut rng, &mut None),
        Err(Absence::Reduction(_))
    ));
}
