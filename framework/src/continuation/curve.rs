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
//!   cluster (d x d); complex transverse point: the bialternate sum of that matrix.
//!
//! Along every curve the full stability is computed at each point, with the eigenvalue that
//! defines the curve set aside. When another exponent crosses, two codimension-one conditions
//! hold at once: a codimension-two point, located by the same bracketed zero search as the
//! special points of branches. A fold curve also carries its quadratic coefficient
//! q = <w, G_zz(v, v)>, whose zero is a cusp (CP). What crosses names the rest: on a fold
//! curve a second real system-orbit exponent (Bogdanov-Takens, BT) or a complex pair
//! (zero-Hopf, ZH); on a Hopf
//! curve a real exponent (ZH), a second pair (double Hopf, HH), or its own pair turning real
//! (BT: the Hopf curve ends there); an integrity exponent on a fold or Hopf curve (LP+T, HB+T),
//! and on a transverse curve a system-orbit exponent (LP+T, HB+T) or a second integrity
//! exponent (T+T).

use serde::Serialize;

use super::arclength::{correct, tangent, CurveEquations};
use super::detection::{bracketed_zero, events, Probe, Test};
use super::{ClusterBranchProblem, SpecialKind, SpecialPoint};
use crate::equilibria::{ClusterStability, ClusterState};
use crate::exponents::integrity_matrix;
use crate::linalg::{
    bialternate_sum, null_vectors, quotient_by_null_direction, DMatrix, LuFactorization,
};
use crate::model::{finite_difference, FieldError, Model as _};
use crate::symmetry::phase_rotation;

/// Relative difference step of the system-orbit Jacobian in the Hopf test function.
const HOPF_JACOBIAN_STEP: f64 = 1e-4;

/// Imaginary parts below this count as real eigenvalues (as along branches).
const REAL: f64 = 1e-6;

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
}

impl MeetingKind {
    /// The short label used in outputs.
    pub fn label(&self) -> &'static str {
        match self {
            Self::BogdanovTakens => "BT",
            Self::Cusp => "CP",
            Self::ZeroHopf => "ZH",
            Self::DoubleHopf => "HH",
            Self::FoldTransverse => "LP+T",
            Self::HopfTransverse => "HB+T",
            Self::DoubleTransverse => "T+T",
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

    fn residual(&self, big: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let m = self.problem.unknowns();
        let (problem, z) = self.at(big);
        problem.residual(z, &mut out[..m])?;
        out[m] = self.test(&problem, z)?;
        Ok(())
    }

    /// The co-rotating integrity matrix of `cluster` at z.
    fn integrity(
        problem: &ClusterBranchProblem<'_>,
        z: &[f64],
        cluster: usize,
    ) -> Result<DMatrix<f64>, FieldError> {
        let state = problem.state(z);
        let model = problem.model();
        let p = problem.parameters_at(z);
        let q = problem.field().model_parameters(&p);
        let weights = problem.field().weights(&p);
        let (mut a, _) = integrity_matrix(
            model,
            &state.partition,
            &weights,
            &state.clusters,
            q,
            cluster,
        )?;
        if let Some(omega) = state.frequency {
            phase_rotation::co_rotate(model.layout(), omega, &mut a);
        }
        Ok(a)
    }

    fn test(&self, problem: &ClusterBranchProblem<'_>, z: &[f64]) -> Result<f64, FieldError> {
        let m = problem.unknowns();
        match &self.kind {
            SpecialKind::Transverse { cluster, frequency } => {
                let a = Self::integrity(problem, z, *cluster)?;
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
                let mut jacobian = DMatrix::zeros(n, n);
                // The test is differentiated again by the curve's Newton iteration: a larger
                // difference step keeps its rounding noise below the iteration's tolerance.
                finite_difference::jacobian_with_step(
                    field,
                    &state.clusters,
                    &problem.parameters_at(z),
                    HOPF_JACOBIAN_STEP,
                    &mut jacobian,
                )?;
                if let Some(omega) = state.frequency {
                    phase_rotation::co_rotate(field.layout(), omega, &mut jacobian);
                }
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
            SpecialKind::Fold | SpecialKind::BranchPoint => {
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
    ) -> Result<LuFactorization, FieldError> {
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
        lu.factor().map_err(|e| FieldError::Domain(e.to_string()))?;
        Ok(lu)
    }

    /// The quadratic coefficient q = <w, G_zz(v, v)> of a fold at Z, with v and w the right
    /// and left null vectors of the bordered systems (normalised by c^T v = 1, b^T w = 1, so
    /// that q varies smoothly along the curve and its sign means something): a cusp where it
    /// vanishes.
    fn quadratic_coefficient(&self, big: &[f64]) -> Result<f64, FieldError> {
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

    fn jacobian(&self, big: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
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
    /// detectors, and the curve's degeneracy test: for a Hopf curve the product of its own
    /// pair (kappa^2 > 0 for an imaginary pair +- i kappa, -mu^2 < 0 for a real pair +- mu
    /// past a Bogdanov-Takens point), for a fold curve its quadratic coefficient (zero at a
    /// cusp), 1 otherwise.
    fn probe(&self, big: &[f64]) -> Option<(Probe, f64)> {
        let (problem, z) = self.at(big);
        let mut stability = problem.stability(z).ok()?;
        let own_product = set_aside(&self.kind, &mut stability);
        let degeneracy = match self.kind {
            SpecialKind::Fold => self.quadratic_coefficient(big).ok()?,
            _ => own_product,
        };
        Some((Probe::new(1.0, 1.0, &stability), degeneracy))
    }
}

impl CurveEquations for Extended<'_, '_> {
    fn equations(&self) -> usize {
        self.problem.unknowns() + 1
    }
    fn residual(&self, z: &[f64], g: &mut [f64]) -> Result<(), FieldError> {
        Extended::residual(self, z, g)
    }
    fn jacobian(&self, z: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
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
        (_, true) => MeetingKind::BogdanovTakens,
        (_, false) => MeetingKind::ZeroHopf,
    };
    match test {
        Test::RealSystemOrbit(_) | Test::Fold | Test::BranchPoint => system(true),
        Test::Hopf(_) => system(false),
        Test::Transverse { .. } => match kind {
            SpecialKind::Hopf { .. } => MeetingKind::HopfTransverse,
            SpecialKind::Transverse { .. } => MeetingKind::DoubleTransverse,
            _ => MeetingKind::FoldTransverse,
        },
    }
}

/// One computed point of a curve.
struct CurvePoint {
    z: Vec<f64>,
    t: Vec<f64>,
    probe: Option<(Probe, f64)>,
}

/// The codimension-two points between two consecutive curve points, located along the secant
/// from `a`; for a Hopf curve also whether its own pair turned real (the curve ends).
fn meetings_between(
    system: &Extended<'_, '_>,
    a: &CurvePoint,
    b: &CurvePoint,
    ds: f64,
    found: &mut Vec<CurveMeeting>,
) -> bool {
    let (Some((probe_a, own_a)), Some((probe_b, own_b))) = (&a.probe, &b.probe) else {
        return false;
    };
    let evaluate = |theta: f64| -> Option<(Vec<f64>, (Probe, f64))> {
        if theta == 0.0 {
            return Some((a.z.clone(), (probe_a.clone(), *own_a)));
        }
        if theta == ds {
            return Some((b.z.clone(), (probe_b.clone(), *own_b)));
        }
        let predicted: Vec<f64> = a.z.iter().zip(&a.t).map(|(z, t)| z + theta * t).collect();
        let (z, _) = correct(system, &predicted, &a.t, CURVE_TOLERANCE, false)?;
        let probe = system.probe(&z)?;
        Some((z, probe))
    };
    let mut record = |kind: MeetingKind, value: &dyn Fn(&(Probe, f64)) -> f64| {
        let theta = bracketed_zero(ds, 1e-10, |theta| {
            evaluate(theta)
                .map(|(_, probe)| value(&probe))
                .filter(|v| v.is_finite())
        })?;
        let (z, _) = evaluate(theta)?;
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
    let degenerate = own_a.signum() != own_b.signum();
    match system.kind {
        SpecialKind::Hopf { .. } if degenerate => {
            let _ = record(MeetingKind::BogdanovTakens, &|(_, own)| *own);
            true
        }
        SpecialKind::Fold if degenerate => {
            let _ = record(MeetingKind::Cusp, &|(_, own)| *own);
            false
        }
        _ => false,
    }
}

/// Follows the curve through the solution `start` of the extended system, leaving towards
/// increasing (`sign` = 1) or decreasing (-1) second parameter; returns its points and the
/// codimension-two points on the way.
fn follow(
    system: &Extended<'_, '_>,
    start: &[f64],
    sign: f64,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> (Vec<Vec<f64>>, Vec<CurveMeeting>) {
    let n = start.len();
    let first = n - 2;
    let mut points = vec![start.to_vec()];
    let mut meetings = Vec::new();
    let mut hint = vec![0.0; n];
    hint[n - 1] = sign;
    let Ok((t, _)) = tangent(system, start, &hint) else {
        return (points, meetings);
    };
    let mut current = CurvePoint {
        z: start.to_vec(),
        t,
        probe: system.probe(start),
    };
    let mut ds = step;
    while points.len() < max_points {
        let predicted: Vec<f64> = current
            .z
            .iter()
            .zip(&current.t)
            .map(|(a, b)| a + ds * b)
            .collect();
        let Some((w, iterations)) = correct(system, &predicted, &current.t, CURVE_TOLERANCE, false)
        else {
            ds *= 0.5;
            if ds < 1e-6 {
                break;
            }
            continue;
        };
        let Ok((next_t, _)) = tangent(system, &w, &current.t) else {
            break;
        };
        let next = CurvePoint {
            probe: system.probe(&w),
            z: w,
            t: next_t,
        };
        let ended = meetings_between(system, &current, &next, ds, &mut meetings);
        let inside = (bounds[0].0..=bounds[0].1).contains(&next.z[first])
            && (bounds[1].0..=bounds[1].1).contains(&next.z[n - 1]);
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
            break;
        }
        points.push(next.z.clone());
        if !inside {
            break;
        }
        current = next;
        ds = if iterations <= 3 {
            (ds * 1.3).min(4.0 * step)
        } else {
            ds
        };
    }
    (points, meetings)
}

/// The curve through the special point `point` of a branch of `problem` (an LP, HB or T), in
/// the plane of the branch's parameter and parameter number `second`, both directions,
/// within `bounds` (first, second). `None` for a branch point, which is not continued.
pub fn special_curve(
    problem: &ClusterBranchProblem<'_>,
    point: &SpecialPoint,
    second: usize,
    bounds: [(f64, f64); 2],
    step: f64,
    max_points: usize,
) -> Option<SpecialCurve> {
    let m = problem.unknowns();
    let border = match point.kind {
        SpecialKind::Fold => {
            let mut jacobian = DMatrix::zeros(m, m + 1);
            problem.jacobian(&point.z, &mut jacobian).ok()?;
            let a = jacobian.columns(0, m).into_owned();
            let (c, b) = null_vectors(&a)?;
            Some((b, c))
        }
        SpecialKind::Transverse { .. } | SpecialKind::Hopf { .. } => None,
        SpecialKind::BranchPoint => return None,
    };
    let system = Extended {
        problem,
        second,
        kind: point.kind.clone(),
        border,
    };
    let mut start = point.z.clone();
    start.push(problem.parameters_at(&point.z)[second]);
    let (up, mut meetings) = follow(&system, &start, 1.0, bounds, step, max_points);
    let (down, down_meetings) = follow(&system, &start, -1.0, bounds, step, max_points);
    let first = start.len() - 2;
    let ordered: Vec<&Vec<f64>> = down.iter().rev().chain(up.iter().skip(1)).collect();
    let points = ordered.iter().map(|z| (z[first], z[z.len() - 1])).collect();
    let states = ordered
        .iter()
        .map(|z| problem.state(&z[..z.len() - 1]))
        .collect();
    let mut all: Vec<CurveMeeting> = down_meetings.into_iter().rev().collect();
    all.append(&mut meetings);
    Some(SpecialCurve {
        kind: point.kind.clone(),
        points,
        states,
        meetings: all,
    })
}
