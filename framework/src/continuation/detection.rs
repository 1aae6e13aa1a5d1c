//! Test functions along a branch, and locating their zeros.

use super::SpecialKind;
use crate::equilibria::{ClusterStability, DEFAULT_TOLERANCE};
use crate::linalg::Complex;

/// Imaginary parts below this count as real eigenvalues.
const REAL: f64 = 1e-6;

/// What the detectors need to know about one point.
#[derive(Debug, Clone)]
pub(super) struct Probe {
    /// d lambda / ds.
    pub fold: f64,
    /// Determinant of the bordered Jacobian [dG; t^T].
    pub bordered: f64,
    /// Unstable system-orbit directions (neutral removed).
    pub unstable_reduced: usize,
    /// Unstable transverse directions, with multiplicity.
    pub unstable_integrity: usize,
    /// System-orbit exponents.
    pub system_orbit: Vec<Complex<f64>>,
    /// Integrity exponents per cluster (cluster index, exponents).
    pub integrity: Vec<(usize, Vec<Complex<f64>>)>,
}

impl Probe {
    pub(super) fn new(fold: f64, bordered: f64, stability: &ClusterStability) -> Self {
        Self {
            fold,
            bordered,
            unstable_reduced: stability.unstable_reduced,
            unstable_integrity: stability.unstable_integrity,
            system_orbit: stability.system_orbit.eigenvalues.clone(),
            integrity: stability
                .integrity
                .iter()
                .map(|c| (c.cluster, c.exponents.eigenvalues.clone()))
                .collect(),
        }
    }

    pub(super) fn unstable(&self) -> usize {
        self.unstable_reduced + self.unstable_integrity
    }
}

/// Real parts of the real (or, with `complex`, of one of each pair of complex) eigenvalues,
/// descending.
fn real_parts(values: &[Complex<f64>], complex: bool) -> Vec<f64> {
    let mut parts: Vec<f64> = values
        .iter()
        .filter(|z| {
            if complex {
                z.im > REAL
            } else {
                z.im.abs() <= REAL
            }
        })
        .map(|z| z.re)
        .collect();
    parts.sort_by(|a, b| b.total_cmp(a));
    parts
}

fn unstable(parts: &[f64]) -> usize {
    parts.iter().filter(|&&r| r > DEFAULT_TOLERANCE).count()
}

/// A test function whose sign change brackets one event, and the kind of event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Test {
    /// d lambda / ds.
    Fold,
    /// The bordered determinant.
    BranchPoint,
    /// Real part of the k-th complex pair of system-orbit exponents.
    Hopf(usize),
    /// Real part of the k-th real (or complex) integrity exponent of a cluster.
    Transverse {
        cluster: usize,
        index: usize,
        complex: bool,
    },
}

impl Test {
    /// The value of this test function at a probe.
    pub(super) fn value(&self, probe: &Probe) -> f64 {
        match *self {
            Test::Fold => probe.fold,
            Test::BranchPoint => probe.bordered,
            Test::Hopf(k) => real_parts(&probe.system_orbit, true)
                .get(k)
                .copied()
                .unwrap_or(f64::NAN),
            Test::Transverse {
                cluster,
                index,
                complex,
            } => probe
                .integrity
                .iter()
                .find(|(c, _)| *c == cluster)
                .and_then(|(_, values)| real_parts(values, complex).get(index).copied())
                .unwrap_or(f64::NAN),
        }
    }

    /// The special point this test's zero is, given the probe there.
    pub(super) fn kind(&self, probe: &Probe) -> Option<SpecialKind> {
        match *self {
            Test::Fold => Some(SpecialKind::Fold),
            Test::BranchPoint => Some(SpecialKind::BranchPoint),
            Test::Hopf(k) => {
                // The crossing pair must still be complex where it crosses: a pair that turned
                // into two real eigenvalues near zero is a Bogdanov-Takens situation, not Hopf.
                let pair = probe
                    .system_orbit
                    .iter()
                    .filter(|z| z.im > REAL)
                    .map(|z| (z.re, z.im))
                    .collect::<Vec<_>>();
                let mut pair = pair;
                pair.sort_by(|a, b| b.0.total_cmp(&a.0));
                pair.get(k)
                    .map(|&(_, im)| SpecialKind::Hopf { frequency: im })
            }
            Test::Transverse {
                cluster,
                index,
                complex,
            } => {
                let frequency = if complex {
                    probe
                        .integrity
                        .iter()
                        .find(|(c, _)| *c == cluster)
                        .and_then(|(_, values)| {
                            let mut pairs: Vec<(f64, f64)> = values
                                .iter()
                                .filter(|z| z.im > REAL)
                                .map(|z| (z.re, z.im))
                                .collect();
                            pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
                            pairs.get(index).map(|p| p.1)
                        })
                        .unwrap_or(0.0)
                } else {
                    0.0
                };
                Some(SpecialKind::Transverse { cluster, frequency })
            }
        }
    }
}

/// The tests whose sign changes between two consecutive probes.
pub(super) fn events(a: &Probe, b: &Probe) -> Vec<Test> {
    let mut tests = Vec::new();
    let fold = a.fold.signum() != b.fold.signum();
    if fold {
        tests.push(Test::Fold);
    } else if a.bordered.signum() != b.bordered.signum() && a.bordered != 0.0 && b.bordered != 0.0 {
        tests.push(Test::BranchPoint);
    }
    let (ca, cb) = (
        unstable(&real_parts(&a.system_orbit, true)),
        unstable(&real_parts(&b.system_orbit, true)),
    );
    for k in ca.min(cb)..ca.max(cb) {
        tests.push(Test::Hopf(k));
    }
    for (cluster, values_a) in &a.integrity {
        let Some((_, values_b)) = b.integrity.iter().find(|(c, _)| c == cluster) else {
            continue;
        };
        for complex in [false, true] {
            let (ua, ub) = (
                unstable(&real_parts(values_a, complex)),
                unstable(&real_parts(values_b, complex)),
            );
            for index in ua.min(ub)..ua.max(ub) {
                tests.push(Test::Transverse {
                    cluster: *cluster,
                    index,
                    complex,
                });
            }
        }
    }
    tests
}

/// Bisection for a sign change of `f` on (0, width), to `tolerance`; `None` when `f` cannot
/// be evaluated somewhere on the way.
pub(super) fn bisect(
    width: f64,
    tolerance: f64,
    mut f: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let (mut low, mut high) = (0.0, width);
    let sign_low = f(low)?.signum();
    for _ in 0..200 {
        if high - low <= tolerance {
            break;
        }
        let middle = 0.5 * (low + high);
        let value = f(middle)?;
        if value.signum() == sign_low {
            low = middle;
        } else {
            high = middle;
        }
    }
    Some(0.5 * (low + high))
}
