//! Normal forms of the simple branch points, a fold beside a pitchfork and a closed branch:
//! one-unit models with the trivial group whose special points are known exactly.

use nalgebra::DMatrix;

use crate::model::{FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField};
use crate::symmetry::SymmetryGroup;

/// w of [`NormalFormKind::Torus`], the driven oscillator's frequency.
const TORUS_FREQUENCY: f64 = 0.3;

/// Which normal form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalFormKind {
    /// x' = (lambda - a) x - x^2: the branches x = 0 and x = lambda - a exchange stability
    /// at the transcritical branch point lambda = a.
    Transcritical,
    /// x' = (lambda - a) x - x^3: x = 0 loses stability at the pitchfork lambda = a, where
    /// x = +-sqrt(lambda - a) is born.
    Pitchfork,
    /// x' = (y - a) x - x^3, y' = lambda - y^2: the branch (0, +-sqrt(lambda)) turns in a fold
    /// at lambda = 0 (y = 0) and, on its upper half, meets the pitchfork branches
    /// x^2 = y - a at y = a (lambda = a^2), so a small a puts a branch point and a fold
    /// within one step.
    FoldBesidePitchfork,
    /// x' = 1 - x^2 - (lambda - a)^2: a closed branch, the unit circle about (0, a) in the
    /// (lambda, x) plane, with folds at lambda = a +- 1.
    Isola,
    /// x' = -(x^2 + 2 (lambda - a)^2): a single solution (0, a) where dG/dz vanishes but no
    /// branch passes (the branching equation has no real root).
    IsolatedPoint,
    /// x' = (lambda - a) u - u^2 with u = x - lambda / 2: the transcritical form on a tilted
    /// trivial branch x = lambda / 2, crossed by x = 3 lambda / 2 - a at lambda = a; neither
    /// coordinate direction is a branch, so the branching equation has all three
    /// coefficients non-zero.
    TiltedTranscritical,
    /// x' = x (1 - x^2 - (lambda - a)^2): the trivial branch x = 0 has pitchforks at
    /// lambda = a +- 1, joined by the circle x^2 + (lambda - a)^2 = 1 of equilibria, which
    /// meets the second branch point again after the switch at the first.
    JoinedPitchforks,
    /// The supercritical Hopf normal form in polar form r' = r (mu - r^2), theta' = 1 with
    /// mu = lambda - a (x = r cos theta, y = r sin theta): the origin loses stability at
    /// mu = 0, where the orbits r = sqrt(mu) of period 2 pi are born, with the non-trivial
    /// Floquet multiplier exp(-4 pi mu).
    Hopf,
    /// A subcritical Hopf point turned back by a quintic term, r' = r (mu + r^2 - r^4),
    /// theta' = 1: the orbits r^2 = (1 +- sqrt(1 + 4 mu)) / 2 (period 2 pi) meet in a fold of
    /// cycles at mu = -1/4, r^2 = 1/2; the multiplier of the orbit of radius r is
    /// exp(2 pi (2 r^2 - 4 r^4)).
    SubcriticalHopf,
    /// The supercritical Hopf form in (x, y) driving a second oscillator (u, v) that grows
    /// with the orbit's radius: u' = s u - w v, v' = w u + s v, s = r^2 - 1/2 - (u^2 + v^2),
    /// w = 0.3. On the orbits r^2 = mu, u = v = 0 (period 2 pi) the (u, v) multipliers are
    /// exp(2 pi (mu - 1/2) +- 0.6 pi i): a Neimark-Sacker point at mu = 1/2, angle 0.6 pi.
    Torus,
    /// The supercritical Hopf form in (x, y) with a third coordinate that it destabilises,
    /// z' = (r^2 - 1/2) z - z^3: on the orbits r^2 = mu, z = 0 (period 2 pi) the z multiplier
    /// exp(2 pi (mu - 1/2)) passes through +1 at mu = 1/2, a branch point of cycles (a
    /// pitchfork: the orbits with z^2 = mu - 1/2 are born there), not a fold.
    CycleBranchPoint,
    /// x' = sqrt(lambda - a) - x, defined for lambda >= a only (a domain error below): the
    /// branch x = sqrt(lambda - a), the half parabola lambda = a + x^2, ends at (0, a), where
    /// no corrector can go on and the step shrinks below its smallest.
    DomainEnd,
    /// x' = (lambda - a) x - x^2 as [`NormalFormKind::Transcritical`], but undefined (a domain
    /// error) within [`HOLE`] of lambda = a: the branch point's search meets points it cannot
    /// evaluate, so the point can only be reported unrefined, next to the hole.
    HoledTranscritical,
}

/// Half the width of [`NormalFormKind::HoledTranscritical`]'s hole about lambda = a.
pub const HOLE: f64 = 1e-9;

/// The domain error of [`NormalFormKind::HoledTranscritical`] inside its hole.
fn outside_hole(lambda: f64, a: f64) -> Result<(), FieldError> {
    if (lambda - a).abs() < HOLE {
        return Err(FieldError::Domain(format!(
            "undefined within {HOLE:e} of lambda = a, got lambda - a = {:e}",
            lambda - a
        )));
    }
    Ok(())
}

impl NormalFormKind {
    /// Every kind, in the order of [`NormalFormKind::name`]s a plugin option lists.
    pub const ALL: [Self; 13] = [
        Self::Transcritical,
        Self::Pitchfork,
        Self::FoldBesidePitchfork,
        Self::Isola,
        Self::IsolatedPoint,
        Self::TiltedTranscritical,
        Self::JoinedPitchforks,
        Self::Hopf,
        Self::SubcriticalHopf,
        Self::Torus,
        Self::CycleBranchPoint,
        Self::DomainEnd,
        Self::HoledTranscritical,
    ];

    /// The kind's name in kebab case (`fold-beside-pitchfork`), as a plugin option spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Transcritical => "transcritical",
            Self::Pitchfork => "pitchfork",
            Self::FoldBesidePitchfork => "fold-beside-pitchfork",
            Self::Isola => "isola",
            Self::IsolatedPoint => "isolated-point",
            Self::TiltedTranscritical => "tilted-transcritical",
            Self::JoinedPitchforks => "joined-pitchforks",
            Self::Hopf => "hopf",
            Self::SubcriticalHopf => "subcritical-hopf",
            Self::Torus => "torus",
            Self::CycleBranchPoint => "cycle-branch-point",
            Self::DomainEnd => "domain-end",
            Self::HoledTranscritical => "holed-transcritical",
        }
    }
}

/// A normal form of [`NormalFormKind`], with parameters `lambda` (default 1) and `a` (default
/// 0), its analytic Jacobian and one observable, `radius` = |x|; [`NormalForm::imperfect`]
/// adds a third parameter, `epsilon`.
#[derive(Debug, Clone)]
pub struct NormalForm {
    kind: NormalFormKind,
    imperfect: bool,
    parameters: Vec<ParameterSpec>,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl NormalForm {
    /// The normal form of `kind`.
    pub fn new(kind: NormalFormKind) -> Self {
        let names: &[&str] = match kind {
            NormalFormKind::FoldBesidePitchfork
            | NormalFormKind::Hopf
            | NormalFormKind::SubcriticalHopf => &["x", "y"],
            NormalFormKind::Torus => &["x", "y", "u", "v"],
            NormalFormKind::CycleBranchPoint => &["x", "y", "z"],
            _ => &["x"],
        };
        Self {
            kind,
            imperfect: false,
            parameters: vec![
                ParameterSpec::new("lambda", 1.0, "the continued parameter"),
                ParameterSpec::new("a", 0.0, "where the branch point lies"),
            ],
            info: ModelInfo {
                name: format!("{kind:?}").to_lowercase(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "a normal form of a simple branch point (a test model)".into(),
            },
            symmetry: SymmetryGroup::trivial(StateLayout::real_units(1, names)),
        }
    }
}

impl NormalForm {
    /// The form unfolded by an imperfection: a third parameter `epsilon` (default 0) added to
    /// the first component, x' = ... + epsilon. For epsilon != 0 the branch point of the
    /// transcritical and pitchfork forms breaks up into separate branches with folds; for
    /// the pitchfork x' = mu x - x^3 + epsilon (mu = lambda - a) the fold lies at
    /// mu = 3 (|epsilon| / 2)^(2/3), x = -sign(epsilon) sqrt(mu / 3).
    pub fn imperfect(kind: NormalFormKind) -> Self {
        let mut form = Self::new(kind);
        form.imperfect = true;
        form.parameters.push(ParameterSpec::new(
            "epsilon",
            0.0,
            "the imperfection added to the first component",
        ));
        form
    }
}

impl NormalForm {
    /// g(r^2) of the Hopf forms, r' = r g(r^2): mu - r^2, or mu + r^2 - r^4.
    fn radial_growth(&self, mu: f64, r2: f64) -> f64 {
        match self.kind {
            NormalFormKind::Hopf => mu - r2,
            _ => mu + r2 - r2 * r2,
        }
    }
}

impl VectorField for NormalForm {
    fn dimension(&self) -> usize {
        self.symmetry.layout().dimension()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let (lambda, a) = (p[0], p[1]);
        match self.kind {
            NormalFormKind::Transcritical => dx[0] = (lambda - a) * x[0] - x[0] * x[0],
            NormalFormKind::HoledTranscritical => {
                outside_hole(lambda, a)?;
                dx[0] = (lambda - a) * x[0] - x[0] * x[0];
            }
            NormalFormKind::Pitchfork => dx[0] = (lambda - a) * x[0] - x[0].powi(3),
            NormalFormKind::FoldBesidePitchfork => {
                dx[0] = (x[1] - a) * x[0] - x[0].powi(3);
                dx[1] = lambda - x[1] * x[1];
            }
            NormalFormKind::Isola => dx[0] = 1.0 - x[0] * x[0] - (lambda - a).powi(2),
            NormalFormKind::IsolatedPoint => dx[0] = -(x[0] * x[0] + 2.0 * (lambda - a).powi(2)),
            NormalFormKind::DomainEnd => {
                if lambda < a {
                    return Err(FieldError::Domain(format!(
                        "sqrt(lambda - a) needs lambda >= a, got lambda - a = {:e}",
                        lambda - a
                    )));
                }
                dx[0] = (lambda - a).sqrt() - x[0];
            }
            NormalFormKind::TiltedTranscritical => {
                let u = x[0] - 0.5 * lambda;
                dx[0] = (lambda - a) * u - u * u;
            }
            NormalFormKind::JoinedPitchforks => {
                dx[0] = x[0] * (1.0 - x[0] * x[0] - (lambda - a).powi(2));
            }
            NormalFormKind::Hopf | NormalFormKind::SubcriticalHopf => {
                let growth = self.radial_growth(lambda - a, x[0] * x[0] + x[1] * x[1]);
                dx[0] = growth * x[0] - x[1];
                dx[1] = x[0] + growth * x[1];
            }
            NormalFormKind::Torus => {
                let r2 = x[0] * x[0] + x[1] * x[1];
                let growth = lambda - a - r2;
                let driven = r2 - 0.5 - (x[2] * x[2] + x[3] * x[3]);
                dx[0] = growth * x[0] - x[1];
                dx[1] = x[0] + growth * x[1];
                dx[2] = driven * x[2] - TORUS_FREQUENCY * x[3];
                dx[3] = TORUS_FREQUENCY * x[2] + driven * x[3];
            }
            NormalFormKind::CycleBranchPoint => {
                let r2 = x[0] * x[0] + x[1] * x[1];
                let growth = lambda - a - r2;
                dx[0] = growth * x[0] - x[1];
                dx[1] = x[0] + growth * x[1];
                dx[2] = (r2 - 0.5) * x[2] - x[2].powi(3);
            }
        }
        if self.imperfect {
            dx[0] += p[2];
        }
        Ok(())
    }

    fn jacobian(&self, x: &[f64], p: &[f64], out: &mut DMatrix<f64>) -> Result<(), FieldError> {
        let (lambda, a) = (p[0], p[1]);
        match self.kind {
            NormalFormKind::DomainEnd => out[(0, 0)] = -1.0,
            NormalFormKind::Transcritical => out[(0, 0)] = lambda - a - 2.0 * x[0],
            NormalFormKind::HoledTranscritical => {
                outside_hole(lambda, a)?;
                out[(0, 0)] = lambda - a - 2.0 * x[0];
            }
            NormalFormKind::Pitchfork => out[(0, 0)] = lambda - a - 3.0 * x[0] * x[0],
            NormalFormKind::FoldBesidePitchfork => {
                out.fill(0.0);
                out[(0, 0)] = x[1] - a - 3.0 * x[0] * x[0];
                out[(0, 1)] = x[0];
                out[(1, 1)] = -2.0 * x[1];
            }
            NormalFormKind::Isola | NormalFormKind::IsolatedPoint => out[(0, 0)] = -2.0 * x[0],
            NormalFormKind::TiltedTranscritical => {
                out[(0, 0)] = lambda - a - 2.0 * (x[0] - 0.5 * lambda);
            }
            NormalFormKind::JoinedPitchforks => {
                out[(0, 0)] = 1.0 - 3.0 * x[0] * x[0] - (lambda - a).powi(2);
            }
            NormalFormKind::Hopf | NormalFormKind::SubcriticalHopf => {
                // (g(r^2) x - y, x + g(r^2) y): d/dx_j of g is g'(r^2) 2 x_j.
                let r2 = x[0] * x[0] + x[1] * x[1];
                let growth = self.radial_growth(lambda - a, r2);
                let slope = match self.kind {
                    NormalFormKind::Hopf => -1.0,
                    _ => 1.0 - 2.0 * r2,
                };
                out[(0, 0)] = growth + 2.0 * slope * x[0] * x[0];
                out[(0, 1)] = 2.0 * slope * x[0] * x[1] - 1.0;
                out[(1, 0)] = 2.0 * slope * x[0] * x[1] + 1.0;
                out[(1, 1)] = growth + 2.0 * slope * x[1] * x[1];
            }
            NormalFormKind::Torus => {
                let (px, py, u, v) = (x[0], x[1], x[2], x[3]);
                let r2 = px * px + py * py;
                let growth = lambda - a - r2;
                let driven = r2 - 0.5 - (u * u + v * v);
                let w = TORUS_FREQUENCY;
                let rows = [
                    [growth - 2.0 * px * px, -2.0 * px * py - 1.0, 0.0, 0.0],
                    [1.0 - 2.0 * px * py, growth - 2.0 * py * py, 0.0, 0.0],
                    [
                        2.0 * px * u,
                        2.0 * py * u,
                        driven - 2.0 * u * u,
                        -2.0 * u * v - w,
                    ],
                    [
                        2.0 * px * v,
                        2.0 * py * v,
                        w - 2.0 * u * v,
                        driven - 2.0 * v * v,
                    ],
                ];
                for (i, row) in rows.iter().enumerate() {
                    for (j, entry) in row.iter().enumerate() {
                        out[(i, j)] = *entry;
                    }
                }
            }
            NormalFormKind::CycleBranchPoint => {
                let (px, py, z) = (x[0], x[1], x[2]);
                let r2 = px * px + py * py;
                let growth = lambda - a - r2;
                let rows = [
                    [growth - 2.0 * px * px, -2.0 * px * py - 1.0, 0.0],
                    [1.0 - 2.0 * px * py, growth - 2.0 * py * py, 0.0],
                    [2.0 * px * z, 2.0 * py * z, r2 - 0.5 - 3.0 * z * z],
                ];
                for (i, row) in rows.iter().enumerate() {
                    for (j, entry) in row.iter().enumerate() {
                        out[(i, j)] = *entry;
                    }
                }
            }
        }
        Ok(())
    }

    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

impl Model for NormalForm {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
    fn observables(&self) -> Vec<(String, String)> {
        vec![(
            "radius".into(),
            "the distance |x| of the state from the origin".into(),
        )]
    }
    fn observable(&self, name: &str, x: &[f64], _p: &[f64]) -> Option<f64> {
        (name == "radius").then(|| x.iter().map(|v| v * v).sum::<f64>().sqrt())
    }
}
