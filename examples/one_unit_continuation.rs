//! A model without symmetry, from struct to continuation: the Brusselator
//!
//! ```text
//! x' = A - (B + 1) x + x^2 y,   y' = B x - x^2 y,
//! ```
//!
//! one unit, the trivial group, its own analytic Jacobian. Its equilibrium (A, B / A) loses
//! stability in a Hopf bifurcation at B = 1 + A^2 with frequency A; this example continues the
//! equilibrium in B, checks the Hopf point against that closed form, and prints the branch.
//! `cargo run --release --example one_unit_continuation`.

use clusterfold::framework::continuation::{
    continue_branch, ClusterBranchProblem, Continuation, SpecialKind,
};
use clusterfold::framework::equilibria::ClusterState;
use clusterfold::framework::linalg::DMatrix;
use clusterfold::framework::model::{
    FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use clusterfold::framework::reduce::ClusterField;
use clusterfold::framework::symmetry::{Partition, SymmetryGroup};

/// The Brusselator, with parameters `A` and `B`.
struct Brusselator {
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    symmetry: SymmetryGroup,
}

impl Brusselator {
    fn new() -> Self {
        Self {
            info: ModelInfo {
                name: "brusselator".into(),
                version: "0.1.0".into(),
                description: "the Brusselator reaction".into(),
            },
            parameters: vec![
                ParameterSpec::new("A", 1.0, "feed"),
                ParameterSpec::new("B", 1.5, "removal"),
            ],
            // One unit of two real coordinates, and no symmetry at all.
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, &["x", "y"])),
        }
    }
}

impl VectorField for Brusselator {
    fn dimension(&self) -> usize {
        2
    }
    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }
    fn eval(&self, u: &[f64], p: &[f64], du: &mut [f64]) -> Result<(), FieldError> {
        let (a, b) = (p[0], p[1]);
        du[0] = a - (b + 1.0) * u[0] + u[0] * u[0] * u[1];
        du[1] = b * u[0] - u[0] * u[0] * u[1];
        Ok(())
    }
    fn jacobian(&self, u: &[f64], p: &[f64], j: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let b = p[1];
        j[(0, 0)] = -(b + 1.0) + 2.0 * u[0] * u[1];
        j[(0, 1)] = u[0] * u[0];
        j[(1, 0)] = b - 2.0 * u[0] * u[1];
        j[(1, 1)] = -u[0] * u[0];
        Ok(())
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

impl Model for Brusselator {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}

fn main() {
    let model = Brusselator::new();
    let (a, b) = (1.0, 1.5);
    // The one-cluster "reduction" of a one-unit model is the model itself.
    let partition = Partition::new(&[1]).expect("one unit");
    let field = ClusterField::new(&model, partition.clone()).expect("any model has it");
    println!("derivative used: {}", field.derivative().label());
    let start = ClusterState {
        partition,
        clusters: vec![a, b / a],
        frequency: None,
        residual: 0.0,
    };
    let mut problem = ClusterBranchProblem::new(field, 1, vec![a, b], &start.clusters);
    let z = problem.pack(&start, b);
    let branch = continue_branch(
        &mut problem,
        &z,
        &[0.0, 0.0, 1.0],
        &Continuation::within(0.0, 4.0),
    );
    println!("{} points, stopped: {:?}", branch.points.len(), branch.stop);
    for special in &branch.special {
        println!("{} at B = {:.10}", special.kind.label(), special.parameter);
    }
    let hopf = branch
        .special
        .iter()
        .find_map(|s| match s.kind {
            SpecialKind::Hopf { frequency } => Some((s.parameter, frequency)),
            _ => None,
        })
        .expect("a Hopf point");
    assert!(
        (hopf.0 - (1.0 + a * a)).abs() < 1e-8,
        "Hopf at B = {}",
        hopf.0
    );
    assert!((hopf.1 - a).abs() < 1e-8, "frequency {}", hopf.1);
    println!(
        "Hopf at B = 1 + A^2 = {} with frequency A: checked",
        1.0 + a * a
    );
}
