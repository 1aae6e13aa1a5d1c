//! Two-parameter continuation: curves of folds, Hopf points and transverse points in a
//! parameter plane, and the codimension-two points on them.
//!
//! A codimension-one point of a cluster branch is continued in two parameters by adding one
//! scalar test function to the branch equations: with Z = (y, omega, lambda_1, lambda_2),
//!
//! ```text
//! G(y, omega; lambda_1, lambda_2) = 0,   tau(Z) = 0,
//! ```
//!
//! m + 1 equations in m + 2 unknowns, followed by pseudo-arclength continuation. The test
//! functions:
//!
//! - fold (LP): the minimally augmented test function g of Govaerts: with A = dG/d(y, omega)
//!   and bordering vectors b, c (the left and right null vectors of A at the starting fold),
//!   [[A, b], [c^T, 0]] [v; g] = [0; 1]; g vanishes exactly where A is singular;
//! - Hopf (HB): det(2 M (.) I), the bialternate sum of the co-rotating system-orbit Jacobian
//!   M = D_y f - omega T, which vanishes where two eigenvalues of M sum to zero;
//! - real transverse point (T): det(A_j - omega T), the co-rotating integrity matrix of the
//!   cluster (d x d); complex transverse point: the bialternate sum of that matrix;
//! - branch point (BP): the branch points of cluster branches are junctions with a state of
//!   larger symmetry, where the branch equations themselves are singular (the minimally
//!   augmented fold system degenerates there). The curve follows the symmetric state with its
//!   symmetry imposed instead. When two clusters coincide there, it is the transverse point of
//!   the merged cluster in the coarser reduction (its states are written back in the branch's
//!   own clusters); when two clusters of equal size are half a turn apart (a [`TwistedPair`],
//!   the anti-phase state of two clusters), the equations are restricted to y_j = R_pi y_i and
//!   the test is det(A_-), the co-rotating Jacobian on the antisymmetric eigenspace.
//!
//! Along every curve the full stability is computed at each point, with the eigenvalue that
//! defines the curve set aside. When another exponent crosses, two codimension-one conditions
//! hold at once: a codimension-two point, located by the same bracketed zero search as the
//! special points of branches. A fold curve also carries its quadratic coefficient
//! q = <w, G_zz(v, v)>, whose zero is a cusp (CP), and a Hopf curve its first Lyapunov
//! coefficient (`lyapunov.rs`), whose zero is a generalized Hopf point (GH). What crosses names
//! the rest: on a fold
//! curve a second real system-orbit exponent (Bogdanov-Takens, BT) or a complex pair
//! (zero-Hopf, ZH); on a Hopf
//! curve a real exponent (ZH), a second pair (double Hopf, HH), or its own pair turning real
//! (BT: the Hopf curve ends there); an integrity exponent on a fold or Hopf curve (LP+T, HB+T),
//! and on a transverse curve a system-orbit exponent (LP+T, HB+T) or a second integrity
//! exponent (T+T).

use serde::Serialize;

use super::arclength::{
    along_secant, correct, locate_zero, march, CurveEquations, CurveKind, DenseCurve, Flow, Node,
    StepControl,
};
use super::detection::{events, Probe, Test};
use super::junction::{closest_pair, co_rotating_integrity, Junction, JUNCTION};
use super::lyapunov::first_lyapunov_coefficient;
use super::ContinuationError;
use super::{ClusterBranchProblem, SpecialKind, SpecialPoint};
use crate::equilibria::{ClusterStability, ClusterState};
use crate::linalg::{
    bialternate_sum, eigenvalues, null_vectors, quotient_by_null_direction, DMatrix,
    LuFactorization,
};
use crate::model::{finite_difference, FieldError, Model as _, VectorField as _};
use crate::symmetry::{phase_rotation, TwistedPair};

/// Relative difference step of the system-orbit Jacobian in the Hopf test function.
const HOPF_JACOBIAN_STEP: f64 = 1e-4;

use crate::tolerance::{MEETING_RESIDUAL, REAL_EIGENVALUE as REAL};

/// A curve of special points in the plane of two parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialCurve {
    /// What kind of point is continued.
    pub kind: SpecialKind,
    /// The points as (first parameter, second parameter).
    pub points: Vec<(f64, f64)>,
    /// The cluster state at each point.
    pub states: Vec<ClusterState>,
    /// Codimension-two points found on the curve, in the order of the points.
    pub meetings: Vec<CurveMeeting>,
}

impl SpecialCurve {
    /// Whether the polyline of the curve passes within `tolerance` of the point (a, b) of the
    /// parameter plane (distances relative to 1 + |coordinate|).
    pub fn passes_through(&self, (a, b): (f64, f64), tolerance: f64) -> bool {
        let scale = (1.0 + a.abs(), 1.0 + b.abs());
        self.points.windows(2).any(|segment| {
            let ((a0, b0), (a1, b1)) = (segment[0], segment[1]);
            let (u0, v0) = ((a0 - a) / scale.0, (b0 - b) / scale.1);
            let (du, dv) = ((a1 - a0) / scale.0, (b1 - b0) / scale.1);
            let length = du * du + dv * dv;
            let t = if length > 0.0 {
                (-(u0 * du + v0 * dv) / length).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (u0 + t * du).hypot(v0 + t * dv) <= tolerance
        })
    }
}

/// What two conditions hold at a codimension-two point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MeetingKind {
    /// Bogdanov-Takens: a double zero system-orbit exponent (a fold curve meets the end of a
    /// Hopf curve).
    #[serde(rename = "BT")]
    BogdanovTakens,
    /// Cusp: the quadratic coefficient of a fold vanishes (two fold curves meet in a cusp).
    #[serde(rename = "CP")]
    Cusp,
    /// Generalized Hopf (Bautin): the first Lyapunov coefficient of a Hopf point vanishes, the
    /// Hopf bifurcation turns from super- to subcritical (a fold curve of cycles starts there).
    #[serde(rename = "GH")]
    GeneralizedHopf,
    /// Zero-Hopf: a zero exponent and an imaginary pair (fold and Hopf curves cross).
    #[serde(rename = "ZH")]
    ZeroHopf,
    /// Double Hopf: two imaginary pairs.
    #[serde(rename = "HH")]
    DoubleHopf,
    /// A fold of the system orbit where an integrity exponent vanishes.
    #[serde(rename = "LP+T")]
    FoldTransverse,
    /// A Hopf point of the system orbit where an integrity exponent vanishes.
    #[serde(rename = "HB+T")]
    HopfTransverse,
    /// Two integrity exponents vanish (of one cluster, or of two).
    #[serde(rename = "T+T")]
    DoubleTransverse,
    /// On a branch-point curve, a second real system-orbit exponent vanishes: a fold of the
    /// symmetric state, or a second branch point.
    #[serde(rename = "BP+LP")]
    BranchPointFold,
    /// On a branch-point curve, a pair of system-orbit exponents crosses the imaginary axis.
    #[serde(rename = "BP+HB")]
    BranchPointHopf,
    /// On a branch-point curve, an integrity exponent vanishes.
    #[serde(rename = "BP+T")]
    BranchPointTransverse,
}

impl MeetingKind {
    /// The short label used in outputs.
    pub fn label(&self) -> &'static str {
        match self {
            Self::BogdanovTakens => "BT",
            Self::Cusp => "CP",
            Self::GeneralizedHopf => "GH",
            Self::ZeroHopf => "ZH",
            Self::DoubleHopf => "HH",
            Self::FoldTransverse => "LP+T",
            Self::HopfTransverse => "HB+T",
            Self::DoubleTransverse => "T+T",
            Self::BranchPointFold => "BP+LP",
            Self::BranchPointHopf => "BP+HB",
            Self::BranchPointTransverse => "BP+T",
        }
    }
}

/// A located codimension-two point of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveMeeting {
    /// What meets there.
    pub kind: MeetingKind,
    /// The first parameter.
    pub first: f64,
    /// The second parameter.
    pub second: f64,
    /// The cluster state there.
    pub state: ClusterState,
}

/// The extended system of one curve.
struct Extended<'p, 'a> {
    problem: &'p ClusterBranchProblem<'a>,
    second: usize,
    kind: SpecialKind,
    /// Bordering vectors of the fold test function.
    border: Option<(Vec<f64>, Vec<f64>)>,
    /// For a branch point at a twisted pair: the symmetry imposed on the curve.
    twist: Option<TwistedPair>,
}

/// tr adj(A), the sum of the principal minors of order d - 1: where det A = 0 it is the
/// product of the other d - 1 eigenvalues, so its zero is a second zero eigenvalue. A smooth
/// function of A, unlike the eigenvalues near that double zero (which split into a complex
/// pair at the square root of the rounding).
fn adjugate_trace(a: &DMatrix<f64>) -> f64 {
    let d = a.nrows();
    if d < 2 {
        return 1.0;
    }
    (0..d)
        .map(|k| a.clone().remove_row(k).remove_column(k).determinant())
        .sum()
}

/// det(2 M (.) I), the Hopf test function of a matrix (1 x 1 matrices have no pairs: their
/// test is the entry itself).
fn pair_sum_determinant(matrix: &DMatrix<f64>) -> f64 {
    if matrix.nrows() < 2 {
        return matrix[(0, 0)];
    }
    bialternate_sum(matrix).determinant()
}

impl Extended<'_, '_> {
    /// The branch unknowns z = (y, omega, lambda_1) and the second parameter at Z.
    fn split<'z>(&self, z: &'z [f64]) -> (&'z [f64], f64) {
        (&z[..z.len() - 1], z[z.len() - 1])
    }

    /// The branch problem at the second parameter of Z, and z.
    fn at<'z>(&self, big: &'z [f64]) -> (ClusterBranchProblem<'_>, &'z [f64]) {
        let (z, second) = self.split(big);
        (self.problem.with_parameter(self.second, second), z)
    }

    fn residual(&self, big: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let m = self.problem.unknowns();
        let (problem, z) = self.at(big);
        problem.residual(z, &mut out[..m])?;
        if let Some(twist) = &self.twist {
            let n = problem.field().dimension();
            twist.restrict_equations(&z[..n], &mut out[..n]);
        }
        out[m] = self.test(&problem, z)?;
        Ok(())
    }

    /// The co-rotating system-orbit Jacobian M = D_y f - omega T at z: analytic when the
    /// reduction's Jacobian is; otherwise central differences with a larger step, since a test
    /// function built from M is differentiated again by the curve's Newton iteration and its
    /// rounding noise must stay below the iteration's tolerance.
    fn system_orbit_jacobian(
        problem: &ClusterBranchProblem<'_>,
        z: &[f64],
    ) -> Result<DMatrix<f64>, FieldError> {
        let state = problem.state(z);
        let field = problem.field();
        let n = state.clusters.len();
        let p = problem.parameters_at(z);
        let mut jacobian = DMatrix::zeros(n, n);
        if field.has_analytic_jacobian() {
            field.jacobian(&state.clusters, &p, &mut jacobian)?;
        } else {
            finite_difference::jacobian_with_step(
                field,
                &state.clusters,
                &p,
                HOPF_JACOBIAN_STEP,
                &mut jacobian,
            )?;
        }
        if let Some(omega) = state.frequency {
            phase_rotation::co_rotate(field.layout(), omega, &mut jacobian);
        }
        Ok(jacobian)
    }

    fn test(
        &self,
        problem: &ClusterBranchProblem<'_>,
        z: &[f64],
    ) -> Result<f64, ContinuationError> {
        let m = problem.unknowns();
        match &self.kind {
            SpecialKind::Transverse { cluster, frequency } => {
                let a = co_rotating_integrity(problem, z, *cluster)?;
                Ok(if *frequency == 0.0 {
                    a.determinant()
                } else {
                    pair_sum_determinant(&a)
                })
            }
            SpecialKind::Hopf { .. } => {
                let state = problem.state(z);
                let field = problem.field();
                let n = state.clusters.len();
                let mut jacobian = Self::system_orbit_jacobian(problem, z)?;
                // With the phase rotation M has the neutral zero eigenvalue of T y, and the pair
                // sums lambda_0 + lambda_j = lambda_j would put the product of all other
                // eigenvalues into det(2 M (.) I): near a Bogdanov-Takens point it vanishes with
                // the Hopf pair and the curve's equations degenerate. The quotient by T y
                // removes that eigenvalue exactly.
                if state.frequency.is_some() {
                    let mut tangent = vec![0.0; n];
                    phase_rotation::generator(field.layout(), &state.clusters, &mut tangent);
                    jacobian = quotient_by_null_direction(&jacobian, &tangent);
                }
                Ok(pair_sum_determinant(&jacobian))
            }
            SpecialKind::BranchPoint => {
                let twist = self
                    .twist
                    .as_ref()
                    .expect("branch-point curves are continued at twisted pairs");
                let jacobian = Self::system_orbit_jacobian(problem, z)?;
                Ok(twist.antisymmetric_block(&jacobian).determinant())
            }
            SpecialKind::Fold => {
                let lu = self.fold_bordered(problem, z, false)?;
                let mut rhs = vec![0.0; m + 1];
                rhs[m] = 1.0;
                lu.solve_in_place(&mut rhs);
                Ok(rhs[m])
            }
        }
    }

    /// The factored bordered matrix B = [[A, b], [c^T, 0]] of the fold test at z, or with
    /// `transposed` its transpose B^T (whose solve gives the left null vector of A).
    fn fold_bordered(
        &self,
        problem: &ClusterBranchProblem<'_>,
        z: &[f64],
        transposed: bool,
    ) -> Result<LuFactorization, ContinuationError> {
        let m = problem.unknowns();
        let (b, c) = self.border.as_ref().expect("folds carry bordering vectors");
        let mut jacobian = DMatrix::zeros(m, m + 1);
        problem.jacobian(z, &mut jacobian)?;
        let mut lu = LuFactorization::new(m + 1);
        {
            let a = lu.matrix_mut();
            for j in 0..m {
                for i in 0..m {
                    a[(i, j)] = jacobian[(i, j)];
                }
                a[(m, j)] = c[j];
                a[(j, m)] = b[j];
            }
            a[(m, m)] = 0.0;
            if transposed {
                a.transpose_mut();
            }
        }
        lu.factor().map_err(|_| ContinuationError::Singular {
            matrix: "bordered matrix of the fold test",
        })?;
        Ok(lu)
    }

    /// The quadratic coefficient q = <w, G_zz(v, v)> of a fold at Z, with v and w the right
    /// and left null vectors of the bordered systems (normalised by c^T v = 1, b^T w = 1, so
    /// that q varies smoothly along the curve and its sign means something): a cusp where it
    /// vanishes.
    fn quadratic_coefficient(&self, big: &[f64]) -> Result<f64, ContinuationError> {
        let (problem, z) = self.at(big);
        let m = problem.unknowns();
        let (lu, transposed) = (
            self.fold_bordered(&problem, z, false)?,
            self.fold_bordered(&problem, z, true)?,
        );
        let unit = |lu: &LuFactorization| {
            let mut x = vec![0.0; m + 1];
            x[m] = 1.0;
            lu.solve_in_place(&mut x);
            x.truncate(m);
            x
        };
        let (v, w) = (unit(&lu), unit(&transposed));
        let quadratic = problem.second_difference(z, &v)?;
        Ok(w.iter().zip(&quadratic).map(|(a, b)| a * b).sum())
    }

    fn jacobian(&self, big: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError> {
        let rows = self.problem.unknowns() + 1;
        let mut shifted = big.to_vec();
        let (mut plus, mut minus) = (vec![0.0; rows], vec![0.0; rows]);
        for j in 0..big.len() {
            let h = 6.055_454_452_393_339_5e-6 * big[j].abs().max(1.0);
            shifted[j] = big[j] + h;
            self.residual(&shifted, &mut plus)?;
            shifted[j] = big[j] - h;
            self.residual(&shifted, &mut minus)?;
            shifted[j] = big[j];
            for i in 0..rows {
                out[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(())
    }

    /// The stability at Z with the curve's own exponent set aside, as a probe for the
    /// detectors, and the curve's degeneracy tests: for a Hopf curve the product of its own
    /// pair (kappa^2 > 0 for an imaginary pair +- i kappa, -mu^2 < 0 for a real pair +- mu
    /// past a Bogdanov-Takens point) and its first Lyapunov coefficient (zero at a generalized
    /// Hopf point), for a fold curve its quadratic coefficient (zero at a cusp), for a
    /// branch-point curve at a twisted pair tr adj of the antisymmetric block (zero at BT).
    fn probe(&self, big: &[f64]) -> Option<(Probe, Degeneracy)> {
        let (problem, z) = self.at(big);
        let mut stability = problem.stability(z).ok()?;
        let mut criticality = 1.0;
        let own = match (&self.kind, &self.twist) {
            (SpecialKind::Fold, _) => {
                set_aside(&self.kind, &mut stability);
                self.quadratic_coefficient(big).ok()?
            }
            (SpecialKind::BranchPoint, Some(twist)) => {
                // The whole antisymmetric block is set aside (its exponents are tracked by the
                // block itself): what remains are the exponents along Fix(s), whose crossings
                // are folds and Hopf points of the symmetric state.
                let jacobian = Self::system_orbit_jacobian(&problem, z).ok()?;
                let block = twist.antisymmetric_block(&jacobian);
                for value in eigenvalues(&block).ok()? {
                    let values = &mut stability.system_orbit.eigenvalues;
                    if let Some((i, _)) = values
                        .iter()
                        .enumerate()
                        .min_by(|a, b| (a.1 - value).norm().total_cmp(&(b.1 - value).norm()))
                    {
                        values.remove(i);
                    }
                }
                adjugate_trace(&block)
            }
            (SpecialKind::Hopf { .. }, _) => {
                let own = set_aside(&self.kind, &mut stability);
                // Past a Bogdanov-Takens point the pair is real and has no Lyapunov coefficient.
                if own > 0.0 {
                    criticality = first_lyapunov_coefficient(&problem, z).map_or(f64::NAN, |c| c.0);
                }
                own
            }
            _ => set_aside(&self.kind, &mut stability),
        };
        Some((
            Probe::new(1.0, 1.0, &stability),
            Degeneracy { own, criticality },
        ))
    }
}

impl DenseCurve for Extended<'_, '_> {
    fn equations(&self) -> usize {
        self.problem.unknowns() + 1
    }
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), ContinuationError> {
        Extended::residual(self, z, g)
    }
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), ContinuationError> {
        Extended::jacobian(self, z, out)
    }
}

/// Newton tolerance of points on a curve.
const CURVE_TOLERANCE: f64 = 1e-10;

/// Removes the exponent (or pair) that defines a curve of `kind` from `stability`; returns the
/// product of a Hopf curve's own pair (1 for other curves).
fn set_aside(kind: &SpecialKind, stability: &mut ClusterStability) -> f64 {
    let closest_real = |values: &mut Vec<crate::linalg::Complex<f64>>| {
        if let Some((i, _)) = values
            .iter()
            .enumerate()
            .filter(|(_, z)| z.im.abs() <= REAL)
            .min_by(|a, b| a.1.re.abs().total_cmp(&b.1.re.abs()))
        {
            values.remove(i);
        }
    };
    // The pair (i, j) whose sum is closest to zero: an imaginary pair, or a real pair +- mu.
    let closest_pair = |values: &mut Vec<crate::linalg::Complex<f64>>| -> f64 {
        let mut best: Option<(usize, usize, f64)> = None;
        for i in 0..values.len() {
            for j in i + 1..values.len() {
                let sum = (values[i] + values[j]).norm();
                if best.is_none_or(|(_, _, s)| sum < s) {
                    best = Some((i, j, sum));
                }
            }
        }
        match best {
            Some((i, j, _)) => {
                let product = (values[i] * values[j]).re;
                values.remove(j);
                values.remove(i);
                product
            }
            None => 1.0,
        }
    };
    match kind {
        SpecialKind::Fold | SpecialKind::BranchPoint => {
            closest_real(&mut stability.system_orbit.eigenvalues);
            1.0
        }
        SpecialKind::Hopf { .. } => closest_pair(&mut stability.system_orbit.eigenvalues),
        SpecialKind::Transverse { cluster, frequency } => {
            if let Some(integrity) = stability
                .integrity
                .iter_mut()
                .find(|c| c.cluster == *cluster)
            {
                if *frequency == 0.0 {
                    closest_real(&mut integrity.exponents.eigenvalues);
                } else {
                    closest_pair(&mut integrity.exponents.eigenvalues);
                }
            }
            1.0
        }
    }
}

/// What a crossing of `test` on a curve of `kind` means.
fn meeting_kind(kind: &SpecialKind, test: &Test) -> MeetingKind {
    let system = |real: bool| match (kind, real) {
        (SpecialKind::Hopf { .. }, true) => MeetingKind::ZeroHopf,
        (SpecialKind::Hopf { .. }, false) => MeetingKind::DoubleHopf,
        (SpecialKind::Transverse { .. }, true) => MeetingKind::FoldTransverse,
        (SpecialKind::Transverse { .. }, false) => MeetingKind::HopfTransverse,
        (SpecialKind::BranchPoint, true) => MeetingKind::BranchPointFold,
        (SpecialKind::BranchPoint, false) => MeetingKind::BranchPointHopf,
        (_, true) => MeetingKind::BogdanovTakens,
        (_, false) => MeetingKind::ZeroHopf,
    };
    match test {
        Test::RealSystemOrbit(_) | Test::Fold | Test::BranchPoint => system(true),
        Test::Hopf(_) => system(false),
        Test::Transverse { .. } => match kind {
            SpecialKind::Hopf { .. } => MeetingKind::HopfTransverse,
            SpecialKind::Transverse { .. } => MeetingKind::DoubleTransverse,
            SpecialKind::BranchPoint => MeetingKind::BranchPointTransverse,
            _ => MeetingKind::FoldTransverse,
        },
    }
}

/// One computed point of a curve.
type CurvePoint = Node<Option<(Probe, Degeneracy)>>;

/// The codimension-two points between two consecutive curve points, located along the secant
/// from `a`; for a Hopf curve also whether its own pair turned real (the curve ends).
fn meetings_between(
    system: &Extended<'_, '_>,
    a: &CurvePoint,
    b: &CurvePoint,
    ds: f64,
    found: &mut Vec<CurveMeeting>,
) -> bool {
    let (Some((probe_a, degeneracy_a)), Some((probe_b, degeneracy_b))) = (&a.data, &b.data) else {
        return false;
    };
    // Both ends have probes: along the secant, a point without one is a failed evaluation.
    let evaluate = |theta: f64| {
        along_secant(system, (a, b), (theta, ds), (CURVE_TOLERANCE, false), |z| {
            system.probe(z).map(Some)
        })
        .and_then(|(z, probe)| {
            probe
                .map(|probe| (z, probe))
                .ok_or(super::Unevaluable::TestFunctions)
        })
    };
    let mut record = |kind: MeetingKind, value: &dyn Fn(&(Probe, Degeneracy)) -> f64| {
        let (_, z, probe) = locate_zero(ds, 1e-10, evaluate, value)?;
        // A sign change without a zero (the exponents of the test exchanged order, as at a
        // start that is itself degenerate) is not a meeting.
        if value(&probe).abs() > MEETING_RESIDUAL {
            return None;
        }
        let (problem, inner) = system.at(&z);
        found.push(CurveMeeting {
            kind,
            first: inner[inner.len() - 1],
            second: z[z.len() - 1],
            state: problem.state(inner),
        });
        Some(())
    };
    for test in events(probe_a, probe_b, true) {
        let _ = record(meeting_kind(&system.kind, &test), &|(probe, _)| {
            test.value(probe)
        });
    }
    let degenerate = degeneracy_a.own.signum() != degeneracy_b.own.signum();
    let own = |(_, d): &(Probe, Degeneracy)| d.own;
    match system.kind {
        SpecialKind::Hopf { .. } if degenerate => {
            let _ = record(MeetingKind::BogdanovTakens, &own);
            true
        }
        SpecialKind::Hopf { .. } => {
            let (ca, cb) = (degeneracy_a.criticality, degeneracy_b.criticality);
            if ca.is_finite() && cb.is_finite() && ca.signum() != cb.signum() {
                let _ = record(MeetingKind::GeneralizedHopf, &|(_, d)| d.criticality);
            }
            false
        }
        SpecialKind::Fold if degenerate => {
            let _ = record(MeetingKind::Cusp, &own);
            false
        }
        SpecialKind::BranchPoint if degenerate => {
            let _ = record(MeetingKind::BogdanovTakens, &own);
            false
        }
        _ => false,
    }
}

/// The degeneracy tests of a curve point (see `Extended::probe`): `own` for BT and cusps,
/// `criticality` the first Lyapunov coefficient of a Hopf point (1 on other curves, NaN where
/// it could not be computed).
#[derive(Debug, Clone, Copy)]
struct Degeneracy {
    own: f64,
    criticality: f64,
}

/// A followed curve: its points, the codimension-two points on the way, and whether it
/// closed (came back to its start).
struct Followed {
    points: Vec<Vec<f64>>,
    meetings: Vec<CurveMeeting>,
    closed: bool,
}

/// The step control of curves of special points: the full Newton corrector (the extended
/// system's Jacobian changes fast near codimension-two points), steps growing by 1.3 after
/// three iterations or fewer up to four times the first, never shrinking but halving after a
/// failed correction, down to 1e-6.
fn step_control(step: f64) -> StepControl {
    StepControl {
        step,
        min_step: 1e-6,
        max_step: 4.0 * step,
        tolerance: CURVE_TOLERANCE,
        chord: false,
        easy: 3,
        grow: 1.3,
        hard: usize::MAX,
        shrink: 1.0,
    }
}

/// A curve of special points as a curve kind of the arclength engine.
struct Tracing<'s, 'p, 'a> {
    system: &'s Extended<'p, 'a>,
    start: &'s [f64],
    bounds: [(f64, f64); 2],
    max_points: usize,
    followed: Followed,
}

impl CurveKind for Tracing<'_, '_, '_> {
    type Data = Option<(Probe, Degeneracy)>;
    type Stop = ();

    fn equations(&self) -> &dyn CurveEquations {
        self.system
    }

    fn data(&mut self, z: &[f64], _t: &[f64], _determinant: f64) -> Result<Self::Data, ()> {
        Ok(self.system.probe(z))
    }

    fn begin(&mut self, _first: &CurvePoint) {}

    fn advance(&mut self, current: &CurvePoint, next: &CurvePoint, ds: f64) -> Flow<()> {
        let (start, points) = (self.start, &mut self.followed.points);
        let n = start.len();
        let first = n - 2;
        let ended = meetings_between(self.system, current, next, ds, &mut self.followed.meetings);
        // A curve that turns back on itself in the parameter plane has passed through a state
        // of larger symmetry (a balanced state meeting the symmetric state it bifurcates
        // from) and continues as the mirror image of what it traced: stop there.
        let step_in_plane = |a: &[f64], b: &[f64]| (b[first] - a[first], b[n - 1] - a[n - 1]);
        let retraced = points.len() >= 2 && {
            let previous = step_in_plane(&points[points.len() - 2], &current.z);
            let this = step_in_plane(&current.z, &next.z);
            let dot = previous.0 * this.0 + previous.1 * this.1;
            dot < -0.5 * previous.0.hypot(previous.1) * this.0.hypot(this.1)
        };
        // Past a Bogdanov-Takens point the test function holds on a neutral-saddle curve, not
        // a Hopf curve: end at the last Hopf point.
        if retraced || ended {
            return Flow::Stop(());
        }
        // A closed curve (the pitchfork ellipse of the anti-phase state) comes back to its
        // start: close it there instead of going round again. The start must lie within this
        // step's reach, ahead of the current point (not behind it).
        let back_home = points.len() > 4 && {
            let to_start: Vec<f64> = start.iter().zip(&current.z).map(|(a, b)| a - b).collect();
            let distance = to_start.iter().map(|v| v * v).sum::<f64>().sqrt();
            let ahead: f64 = to_start.iter().zip(&current.t).map(|(a, b)| a * b).sum();
            distance <= 1.5 * ds && ahead > 0.0
        };
        if back_home {
            points.push(start.to_vec());
            self.followed.closed = true;
            return Flow::Stop(());
        }
        points.push(next.z.clone());
        Flow::Continue
    }

    fn full(&self) -> bool {
        self.followed.points.len() >= self.max_points
    }

    fn no_tangent(&mut self, _error: ContinuationError) {}

    fn step_too_small(&mut self) {}

    fn point_limit(&mut self) {}

    fn bounds(&self, length: usize) -> Vec<(usize, (f64, f64))> {
        vec![(length - 2, self.bounds[0]), (length - 1, self.bounds[1])]
    }

    fn parameter_bound(&mut self) {}
}

/// Follows the curve through the solution `start` of the extended system, leaving towards
/// increasing (`sign` = 1) or decreasing (-1) second parameter.
fn follow(
    system: &Extended<'_, '_>,
    start: &[f64],
    sign: f64,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Followed {
    let mut hint = vec![0.0; start.len()];
    hint[start.len() - 1] = sign;
    let mut tracing = Tracing {
        system,
        start,
        bounds,
        max_points,
        followed: Followed {
            points: vec![start.to_vec()],
            meetings: Vec::new(),
            closed: false,
        },
    };
    march(&mut tracing, start, &hint, &step_control(step));
    tracing.followed
}

/// The curve through the special point `point` of a branch of `problem`, in the plane of the
/// branch's parameter and parameter number `second`, both directions, within `bounds`
/// (first, second). `None` when the curve cannot be started: a branch point that is not at a
/// merged or twisted pair of clusters (or is at a merged pair of a reduction with the cluster
/// fraction as a parameter), or a start whose extended system is singular.
pub fn special_curve(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
    second: usize,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Option<SpecialCurve> {
    let m = problem.unknowns();
    let mut start = point.z.clone();
    start.push(problem.parameters_at(&point.z)[second]);
    let (border, twist) = match point.kind {
        SpecialKind::Fold => {
            let mut jacobian = DMatrix::zeros(m, m + 1);
            problem.jacobian(&point.z, &mut jacobian).ok()?;
            let a = jacobian.columns(0, m).into_owned();
            let (c, b) = null_vectors(&a)?;
            (Some((b, c)), None)
        }
        SpecialKind::Transverse { .. } | SpecialKind::Hopf { .. } => (None, None),
        SpecialKind::BranchPoint => {
            let state = &point.state;
            let layout = problem.field().layout();
            let sizes = state.partition.sizes();
            // A branch point is located to 1e-8 in the parameter; on the asymmetric branch of
            // a pitchfork the state there is still ~1e-4 from the symmetric one.
            if let Some(twist) = TwistedPair::find(layout, sizes, &state.clusters, JUNCTION) {
                let n = problem.field().dimension();
                twist.symmetrize(&mut start[..n]);
                (None, Some(twist))
            } else {
                let (first, other, distance) =
                    closest_pair(layout.unit_dimension, &state.clusters)?;
                if distance > JUNCTION {
                    return None;
                }
                return merged_branch_point_curve(
                    problem, point, first, other, second, bounds, step, max_points,
                );
            }
        }
    };
    let system = Extended {
        problem,
        second,
        kind: point.kind.clone(),
        border,
        twist,
    };
    if system.twist.is_some() {
        // The symmetrised start solves the restricted equations only to the accuracy of the
        // located point: correct it at fixed second parameter.
        let mut along_second = vec![0.0; start.len()];
        along_second[start.len() - 1] = 1.0;
        start = correct(&system, &start, &along_second, CURVE_TOLERANCE, false)?.0;
    }
    Some(trace(&system, &start, bounds, step, max_points, &|z| {
        problem.state(z)
    }))
}

/// Follows the curve through `start` (a solution of `system`) both ways and assembles it;
/// `state` turns a point's branch unknowns into the cluster state reported.
fn trace(
    system: &Extended<'_, '_>,
    start: &[f64],
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
    state: &dyn Fn(&[f64]) -> ClusterState,
) -> SpecialCurve {
    let up = follow(system, start, 1.0, bounds, step, max_points);
    // A closed curve is complete after one way round.
    let down = if up.closed {
        Followed {
            points: vec![start.to_vec()],
            meetings: Vec::new(),
            closed: true,
        }
    } else {
        follow(system, start, -1.0, bounds, step, max_points)
    };
    let first = start.len() - 2;
    let ordered: Vec<&Vec<f64>> = down
        .points
        .iter()
        .rev()
        .chain(up.points.iter().skip(1))
        .collect();
    let points = ordered.iter().map(|z| (z[first], z[z.len() - 1])).collect();
    let states = ordered.iter().map(|z| state(&z[..z.len() - 1])).collect();
    let mut all: Vec<CurveMeeting> = down.meetings.into_iter().rev().collect();
    all.extend(up.meetings);
    SpecialCurve {
        kind: system.kind.clone(),
        points,
        states,
        meetings: all,
    }
}

/// The curve of a branch point where clusters `first` and `other` of the branch merge: the
/// transverse point of the merged cluster, continued in the coarser reduction, with every state
/// written back in the branch's clusters (the merged cluster's state in both places).
#[allow(clippy::too_many_arguments)]
fn merged_branch_point_curve(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
    first: usize,
    other: usize,
    second: usize,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Option<SpecialCurve> {
    let (junction, mut start) = Junction::near(problem, &point.z, first, other)?;
    start.push(problem.parameters_at(&point.z)[second]);
    let system = Extended {
        problem: &junction.problem,
        second,
        kind: junction.transverse_kind(),
        border: None,
        twist: None,
    };
    let mut along_second = vec![0.0; start.len()];
    along_second[start.len() - 1] = 1.0;
    let start = correct(&system, &start, &along_second, CURVE_TOLERANCE, false)?.0;
    let mut curve = trace(&system, &start, bounds, step, max_points, &|z| {
        junction.split(junction.problem.state(z))
    });
    for meeting in &mut curve.meetings {
        meeting.state = junction.split(meeting.state.clone());
    }
    curve.kind = SpecialKind::BranchPoint;
    Some(curve)
}
