//! The paper's analytic results against the framework's generic numerics.

use clusterfold::framework::equilibria::{
    ClusterState, Newton, RelativeEquilibrium, DEFAULT_TOLERANCE,
};
use clusterfold::framework::exponents::{integrity_matrix, IntegrityRoute};
use clusterfold::framework::linalg::Complex;
use clusterfold::framework::linalg::DMatrix;
use clusterfold::framework::model::{
    FieldError, MeanField, Model, ModelInfo, ParameterSpec, Parameters, StateLayout, VectorField,
};
use clusterfold::framework::random::Random;
use clusterfold::framework::reduce::ClusterField;
use clusterfold::framework::symmetry::Partition;
use clusterfold::framework::symmetry::SymmetryGroup;
use clusterfold::stuart_landau::{analytic, StuartLandau};

fn point(model: &StuartLandau, c2: f64, alpha: f64, beta: f64) -> Vec<f64> {
    Parameters::defaults(model.parameters())
        .with("c2", c2)
        .and_then(|p| p.with("alpha", alpha))
        .and_then(|p| p.with("beta", beta))
        .unwrap()
        .values()
        .to_vec()
}

/// A genuine cluster state of `sizes` (no two clusters equal) by Newton from random guesses.
fn find_cluster_state(model: &StuartLandau, sizes: &[usize], p: &[f64], seed: u64) -> ClusterState {
    let partition = Partition::new(sizes).unwrap();
    let mut rng = Random::seeded(seed);
    for _ in 0..2000 {
        let guess: Vec<f64> = (0..2 * sizes.len())
            .map(|_| rng.uniform_in(-1.4, 1.4))
            .collect();
        if let Ok(state) = ClusterState::solve(
            model,
            partition.clone(),
            &guess,
            None,
            p,
            &Newton::default(),
        ) {
            let amplitudes_positive = state.clusters.chunks(2).all(|w| w[0].hypot(w[1]) > 1e-3);
            if state.cluster_separation(2) > 1e-3 && amplitudes_positive {
                return state;
            }
        }
    }
    panic!("no {sizes:?} cluster state found at {p:?}");
}

/// Matches two multisets of eigenvalues; returns the largest distance of a matched pair.
fn multiset_distance(mut a: Vec<Complex<f64>>, b: &[Complex<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst: f64 = 0.0;
    for z in b {
        let (index, distance) = a
            .iter()
            .enumerate()
            .map(|(i, w)| (i, (w - z).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        worst = worst.max(distance);
        a.remove(index);
    }
    worst
}

/// The Stuart-Landau ensemble with its structure hidden, so the integrity matrix takes another
/// route: without the mean field it is read off the analytic Jacobian, without that too it comes
/// from finite differences of the full field.
struct Masked {
    inner: StuartLandau,
    analytic_jacobian: bool,
}

impl VectorField for Masked {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn parameters(&self) -> &[ParameterSpec] {
        self.inner.parameters()
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.inner.eval(x, p, dx)
    }
    fn jacobian(&self, x: &[f64], p: &[f64], j: &mut DMatrix<f64>) -> Result<(), FieldError> {
        if self.analytic_jacobian {
            self.inner.jacobian(x, p, j)
        } else {
            clusterfold::framework::model::finite_difference::jacobian(self, x, p, j)
        }
    }
    fn has_analytic_jacobian(&self) -> bool {
        self.analytic_jacobian
    }
    fn mean_field(&self) -> Option<&dyn MeanField> {
        None
    }
}

impl Model for Masked {
    fn info(&self) -> &ModelInfo {
        self.inner.info()
    }
    fn layout(&self) -> &StateLayout {
        self.inner.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        self.inner.symmetry()
    }
}

/// The three routes to A_j give the closed form at fixed mean field,
/// A_j = Dg(W_j) - kappa, with Dg of W - (1 + i c2)|W|^2 W in (Re, Im) coordinates.
#[test]
fn integrity_matrix_routes_agree_with_the_closed_form() {
    let (c2, alpha, beta) = (2.0, 1.12, -1.9);
    let sizes = [5, 2, 4];
    let model = StuartLandau::new(11);
    let p = point(&model, c2, alpha, beta);
    let state = find_cluster_state(&model, &sizes, &p, 3);
    let weights: Vec<f64> = sizes.iter().map(|&n| n as f64 / 11.0).collect();
    let analytic = Masked {
        inner: StuartLandau::new(11),
        analytic_jacobian: true,
    };
    let differenced = Masked {
        inner: StuartLandau::new(11),
        analytic_jacobian: false,
    };
    let routes: [(&dyn Model, IntegrityRoute, f64); 3] = [
        (&model, IntegrityRoute::MeanField, 1e-12),
        (&analytic, IntegrityRoute::JacobianBlocks, 1e-12),
        // Central differences with h ~ 6e-6 on a cubic: error ~ h^2 |W|, well below 1e-8.
        (&differenced, IntegrityRoute::Directional, 1e-8),
    ];
    for cluster in 0..sizes.len() {
        let (u, v) = (state.clusters[2 * cluster], state.clusters[2 * cluster + 1]);
        let r2 = u * u + v * v;
        let expected = [
            [
                1.0 - 3.0 * u * u - v * v + 2.0 * c2 * u * v - alpha,
                c2 * (u * u + 3.0 * v * v) - 2.0 * u * v + beta,
            ],
            [
                -c2 * (3.0 * u * u + v * v) - 2.0 * u * v - beta,
                1.0 - u * u - 3.0 * v * v - 2.0 * c2 * u * v - alpha,
            ],
        ];
        assert!(
            r2 > 1e-2,
            "cluster {cluster} at the origin: the test would not see the cubic"
        );
        for (m, route, tolerance) in routes {
            let (a, taken) =
                integrity_matrix(m, &state.partition, &weights, &state.clusters, &p, cluster)
                    .unwrap();
            assert_eq!(taken, route);
            for (row, expected_row) in expected.iter().enumerate() {
                for (col, e) in expected_row.iter().enumerate() {
                    let error = (a[(row, col)] - e).abs();
                    assert!(
                        error < tolerance,
                        "{route:?}, cluster {cluster}: A[{row}][{col}] = {} against {e}",
                        a[(row, col)]
                    );
                }
            }
        }
    }
}

#[test]
fn full_spectrum_is_neutral_plus_system_orbit_plus_repeated_integrity_exponents() {
    for (sizes, beta) in [
        (vec![3, 1], -1.4),
        (vec![12, 4], -2.0),
        (vec![2, 2], -1.5),
        (vec![5, 2, 4], -1.9),
    ] {
        let units: usize = sizes.iter().sum();
        let model = StuartLandau::new(units);
        let p = point(&model, 2.0, 1.12, beta);
        let state = find_cluster_state(&model, &sizes, &p, 3);
        let field = ClusterField::new(&model, state.partition.clone()).unwrap();
        let stability = state.stability(&field, &p, DEFAULT_TOLERANCE).unwrap();
        let mut predicted: Vec<Complex<f64>> = stability.neutral.eigenvalues.clone();
        predicted.extend(&stability.system_orbit.eigenvalues);
        for cluster in &stability.integrity {
            for _ in 0..cluster.multiplicity {
                predicted.extend(&cluster.exponents.eigenvalues);
            }
        }
        let full = RelativeEquilibrium {
            state: state.full_state(2),
            frequency: state.frequency.unwrap(),
            residual: 0.0,
        }
        .spectrum(&model, &p)
        .unwrap();
        assert_eq!(predicted.len(), 2 * units);
        // Finite-difference reduced Jacobians against the analytic full one: ~1e-9.
        let distance = multiset_distance(predicted, &full.eigenvalues);
        assert!(distance < 1e-6, "{sizes:?}: spectra differ by {distance:e}");
        assert!(stability.neutral.eigenvalues[0].norm() < 1e-7);
        assert_eq!(stability.orbit_size, state.partition.orbit_size());
    }
}

/// The largest real part of the sync state's integrity exponents at beta.
fn sync_integrity(model: &StuartLandau, alpha: f64, c2: f64, beta: f64) -> f64 {
    let p = point(model, c2, alpha, beta);
    let state = ClusterState::solve_named(model, "sync", &p, &Newton::default()).unwrap();
    let field = ClusterField::new(model, state.partition.clone()).unwrap();
    state
        .stability(&field, &p, DEFAULT_TOLERANCE)
        .unwrap()
        .integrity[0]
        .exponents
        .leading_real_part()
}

fn bisect(mut low: f64, mut high: f64, f: impl Fn(f64) -> f64) -> f64 {
    let f_low = f(low);
    assert!(f_low * f(high) < 0.0, "no sign change in [{low}, {high}]");
    for _ in 0..60 {
        let middle = 0.5 * (low + high);
        if (f(middle) > 0.0) == (f_low > 0.0) {
            low = middle;
        } else {
            high = middle;
        }
    }
    0.5 * (low + high)
}

#[test]
fn sync_stability_boundary_is_equation_six() {
    let model = StuartLandau::new(8);
    let (alpha, c2): (f64, f64) = (1.12, 2.0);
    // alpha^2 + beta^2 + 2 alpha + 2 beta c2 = 0  =>  beta = -c2 -+ sqrt(c2^2 - alpha^2 - 2 alpha).
    let root = (c2 * c2 - alpha * alpha - 2.0 * alpha).sqrt();
    for (expected, bracket) in [(-c2 - root, (-3.2, -2.3)), (-c2 + root, (-1.6, -0.9))] {
        let found = bisect(bracket.0, bracket.1, |beta| {
            sync_integrity(&model, alpha, c2, beta)
        });
        assert!(
            (found - expected).abs() < 1e-9,
            "found {found}, expected {expected}"
        );
    }
    // Sync is stable outside [beta_1, beta_2] and the frequency is -c2.
    assert!(sync_integrity(&model, alpha, c2, -3.5) < 0.0);
    assert!(sync_integrity(&model, alpha, c2, -2.0) > 0.0);
}

#[test]
fn corrected_closed_forms_of_appendix_a_and_the_anti_phase_state_are_exact() {
    let model = StuartLandau::new(2);
    let newton = Newton::default();
    let mut checked = 0;
    for (c2, alpha, beta) in [
        (2.0, 1.12, -1.5),
        (2.0, 1.12, -2.6),
        (2.0, 1.2, -1.7),
        (0.0, -0.1, 0.5),
        (0.0, 0.3, 0.4),
        (1.0, 0.8, -1.2),
        // On the line where the quadratic for R1^2 + R2^2 degenerates (its leading coefficient
        // beta (1 - c2^2) - 2 alpha c2 vanishes: beta = -4 alpha / 3 at c2 = 2), exactly and
        // to rounding; u_1 exists there (the Fig. 4 maps cross it).
        (2.0, 0.75, -1.0),
        (2.0, 0.9, -1.2000000000000002),
        (2.0, 1.05, -1.4),
        // Where both roots give a state (u_1 and u_2).
        (0.5, -0.2, 0.4),
        (2.0, 0.4, -0.2),
        (1.0, 0.15, -0.133),
    ] {
        let p = point(&model, c2, alpha, beta);
        let degenerate = beta * (1.0 - c2 * c2) - 2.0 * alpha * c2;
        if degenerate.abs() < 1e-12 {
            assert!(
                model.named_state("balanced", &p).is_ok(),
                "u_1 is missing at {p:?}"
            );
        }
        if [(0.5, -0.2), (2.0, 0.4), (1.0, 0.15)].contains(&(c2, alpha)) {
            let u1 = model.named_state("balanced", &p).expect("u_1 exists here");
            let u2 = model
                .named_state("balanced-other", &p)
                .expect("u_2 exists here");
            let apart = u1
                .clusters
                .iter()
                .zip(&u2.clusters)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(apart > 1e-3, "u_1 and u_2 coincide at {p:?}");
        }
        for name in ["balanced", "balanced-other", "anti-phase"] {
            let Ok(guess) = model.named_state(name, &p) else {
                continue;
            };
            let state = ClusterState::solve(
                &model,
                guess.partition.clone(),
                &guess.clusters,
                guess.frequency,
                &p,
                &newton,
            )
            .unwrap();
            let moved = state
                .clusters
                .iter()
                .zip(&guess.clusters)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                moved < 1e-10,
                "{name} at {p:?}: Newton moved the closed form by {moved:e}"
            );
            if let Some(omega) = guess.frequency {
                assert!((state.frequency.unwrap() - omega).abs() < 1e-10);
            }
            checked += 1;
        }
    }
    assert!(checked >= 17, "only {checked} closed forms existed");
}

#[test]
fn anti_phase_stability_boundary_is_equation_seven() {
    // Two oscillators, c2 = 0: the anti-phase state changes stability in the reduced system where
    // alpha^2 + beta^2 - 2 (1 - alpha)(alpha + beta c2) = 0, i.e. beta^2 = alpha (2 - 3 alpha).
    let model = StuartLandau::new(2);
    let leading = |alpha: f64, beta: f64| {
        let p = point(&model, 0.0, alpha, beta);
        let state =
            ClusterState::solve_named(&model, "anti-phase", &p, &Newton::default()).unwrap();
        let field = ClusterField::new(&model, state.partition.clone()).unwrap();
        state
            .stability(&field, &p, DEFAULT_TOLERANCE)
            .unwrap()
            .system_orbit
            .leading_real_part()
    };
    for alpha in [0.1f64, 0.3, 0.5] {
        let expected = (alpha * (2.0 - 3.0 * alpha)).sqrt();
        assert!(analytic::anti_phase_transverse(0.0, alpha, expected).abs() < 1e-12);
        let found = bisect(
            0.5 * expected,
            (1.5 * expected).min(expected + 0.4),
            |beta| leading(alpha, beta),
        );
        assert!(
            (found - expected).abs() < 1e-8,
            "alpha = {alpha}: found {found}, Eq. (7) gives {expected}"
        );
    }
}

#[test]
fn at_the_cluster_singularity_the_balanced_state_meets_sync() {
    let c2 = 2.0;
    let (alpha, beta) = analytic::cluster_singularities(c2)[1];
    assert!((alpha - (2.0 * 3f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
    assert!((beta + (2.0 + 3f64.sqrt()) / 2.0).abs() < 1e-15);
    let model = StuartLandau::new(2);
    // Approaching the singularity along beta from inside the existence region (which ends in a
    // fold about 0.25 below), the balanced state found by Newton approaches the synchronized
    // state (R1 = R2 = 1, equal phases).
    let mut previous = f64::INFINITY;
    for distance in [0.05, 0.02, 0.01, 0.002] {
        let p = point(&model, c2, alpha, beta - distance);
        let guess = model.named_state("balanced", &p).unwrap();
        let state = ClusterState::solve(
            &model,
            guess.partition,
            &guess.clusters,
            None,
            &p,
            &Newton::default(),
        )
        .unwrap();
        let separation = state.cluster_separation(2);
        assert!(
            separation < previous,
            "separation {separation} did not shrink at distance {distance}"
        );
        previous = separation;
        let gap: f64 = state
            .clusters
            .chunks(2)
            .map(|w| (w[0].hypot(w[1]) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(
            gap < 2.0 * distance.sqrt(),
            "amplitudes {gap} from 1 at distance {distance}"
        );
    }
    assert!(
        previous < 0.02,
        "separation {previous} near the singularity"
    );
    // And the singularity lies on the sync boundary: a zero integrity exponent there.
    let eight = StuartLandau::new(8);
    assert!(sync_integrity(&eight, alpha, c2, beta).abs() < 1e-9);
}
