//! Cluster reduction: reduced dynamics equal the full N-unit dynamics in Fix(Sigma), on both
//! evaluation paths, and the generated polar systems agree with the paper's equations.

use clusterfold::framework::integrate::{solve, DormandPrince, Sampling, Trajectory};
use clusterfold::framework::model::{
    FieldError, Model, ModelInfo, ParameterSpec, Parameters, StateLayout, VectorField,
};
use clusterfold::framework::random::Random;
use clusterfold::framework::reduce::{ClusterField, PolarField, CLUSTER_FRACTION};
use clusterfold::framework::symmetry::{Partition, SymmetryGroup};
use clusterfold::stuart_landau::StuartLandau;

/// The Stuart-Landau model without its mean-field structure: reductions of it must take the
/// generic embed-evaluate-project path.
struct Opaque(StuartLandau);

impl VectorField for Opaque {
    fn dimension(&self) -> usize {
        self.0.dimension()
    }
    fn parameters(&self) -> &[ParameterSpec] {
        self.0.parameters()
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.0.eval(x, p, dx)
    }
}

impl Model for Opaque {
    fn info(&self) -> &ModelInfo {
        self.0.info()
    }
    fn layout(&self) -> &StateLayout {
        self.0.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        self.0.symmetry()
    }
}

fn integrate(field: &dyn VectorField, p: &[f64], x0: &[f64], t_end: f64) -> Vec<f64> {
    let mut trajectory = Trajectory::default();
    solve(
        field,
        p,
        &DormandPrince::new(1e-12, 1e-13),
        0.0,
        t_end,
        x0,
        &Sampling::Final,
        &mut trajectory,
    )
    .unwrap()
    .state
}

#[test]
fn reduced_trajectories_equal_full_trajectories_started_in_the_fixed_subspace() {
    let mut rng = Random::seeded(21);
    for sizes in [
        vec![3, 1],
        vec![11, 5],
        vec![2, 2],
        vec![5, 2, 4],
        vec![1, 1, 1, 1],
    ] {
        let partition = Partition::new(&sizes).unwrap();
        let units = partition.units();
        let model = StuartLandau::new(units);
        let opaque = Opaque(StuartLandau::new(units));
        let p = Parameters::defaults(model.parameters())
            .with("beta", -1.7)
            .unwrap();
        let y0: Vec<f64> = (0..2 * partition.clusters())
            .map(|_| rng.uniform_in(-1.2, 1.2))
            .collect();
        let weighted = ClusterField::new(&model, partition.clone()).unwrap();
        let embedded = ClusterField::new(&opaque, partition.clone()).unwrap();
        let full = integrate(&model, p.values(), &weighted.embed(&y0), 10.0);
        let mut projected = vec![0.0; y0.len()];
        weighted.fixed_subspace().project(&full, &mut projected);
        // The full trajectory never leaves Fix(Sigma) ...
        assert!(
            weighted.fixed_subspace().distance(&full) < 1e-12,
            "{sizes:?}"
        );
        // ... and both reductions follow it.
        for reduced in [&weighted, &embedded] {
            let y = integrate(reduced, p.values(), &y0, 10.0);
            let error = y
                .iter()
                .zip(&projected)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                error < 1e-10,
                "{sizes:?}: reduced and full differ by {error:e}"
            );
        }
    }
}

#[test]
fn the_paper_polar_two_cluster_system_is_generated_with_two_sign_corrections() {
    // Eqs. (2)-(4) of the paper hold for the generated polar field when their angle is read as
    // phi_1 - phi_2 (not phi_2 - phi_1 as printed) and the term beta (1 - 2 eps) of Eq. (4)
    // changes sign; see docs/paper.md.
    let model = StuartLandau::new(16);
    let field = ClusterField::new(&model, Partition::new(&[12, 4]).unwrap())
        .unwrap()
        .with_cluster_fraction()
        .unwrap();
    let polar = PolarField::new(field).unwrap();
    assert_eq!(polar.dimension(), 3);
    let mut rng = Random::seeded(8);
    for _ in 0..50 {
        let (c2, alpha, beta) = (
            rng.uniform_in(-3.0, 3.0),
            rng.uniform_in(-2.0, 2.0),
            rng.uniform_in(-3.0, 3.0),
        );
        let eps = rng.uniform_in(0.05, 0.95);
        let p = [c2, alpha, beta, eps];
        let (r1, r2, psi) = (
            rng.uniform_in(0.2, 1.5),
            rng.uniform_in(0.2, 1.5),
            rng.uniform_in(-3.0, 3.0),
        );
        let mut generated = [0.0; 3];
        polar.eval(&[r1, r2, psi], &p, &mut generated).unwrap();
        let d = -psi; // the paper's Delta phi, as its equations use it
        let paper_r1 = r1 - r1.powi(3)
            + alpha * (1.0 - eps) * (r2 * d.cos() - r1)
            + beta * (1.0 - eps) * r2 * d.sin();
        let paper_r2 =
            r2 - r2.powi(3) + alpha * eps * (r1 * d.cos() - r2) - beta * eps * r1 * d.sin();
        let printed_phase = -c2 * (r1 * r1 - r2 * r2)
            + beta * (1.0 - 2.0 * eps)
            + beta * d.cos() * ((1.0 - eps) * r2 / r1 - eps * r1 / r2)
            - alpha * d.sin() * ((1.0 - eps) * r2 / r1 + eps * r1 / r2);
        let corrected_phase = printed_phase - 2.0 * beta * (1.0 - 2.0 * eps);
        assert!((generated[0] - paper_r1).abs() < 1e-12);
        assert!((generated[1] - paper_r2).abs() < 1e-12);
        // d(Delta phi)/dt = -d(psi)/dt.
        assert!((-generated[2] - corrected_phase).abs() < 1e-12);
        if (beta * (1.0 - 2.0 * eps)).abs() > 1e-3 {
            assert!((-generated[2] - printed_phase).abs() > 1e-3);
        }
    }
    assert_eq!(polar.parameters().last().unwrap().name, CLUSTER_FRACTION);
}

#[test]
fn four_oscillators_give_the_seven_dimensional_polar_system() {
    let model = StuartLandau::new(4);
    let polar =
        PolarField::new(ClusterField::new(&model, Partition::new(&[1, 1, 1, 1]).unwrap()).unwrap())
            .unwrap();
    assert_eq!(polar.dimension(), 7);
    // Polar and Cartesian derivatives agree: R_j' = d|W_j|/dt.
    let p = Parameters::defaults(model.parameters());
    let y = [0.9, 1.1, 0.7, 1.3, 0.4, -1.0, 2.5];
    let mut dy = [0.0; 7];
    polar.eval(&y, p.values(), &mut dy).unwrap();
    let w = polar.to_cartesian(&y);
    let mut dw = [0.0; 8];
    model.eval(&w, p.values(), &mut dw).unwrap();
    for j in 0..4 {
        let r = w[2 * j].hypot(w[2 * j + 1]);
        assert!((dy[j] - (w[2 * j] * dw[2 * j] + w[2 * j + 1] * dw[2 * j + 1]) / r).abs() < 1e-13);
    }
    assert_eq!(
        polar
            .from_cartesian(&w)
            .iter()
            .map(|v| (v * 1e12).round())
            .collect::<Vec<_>>(),
        y.iter().map(|v| (v * 1e12).round()).collect::<Vec<_>>()
    );
}
