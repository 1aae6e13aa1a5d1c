//! Test functions along a branch, and locating their zeros.

use super::SpecialKind;
use crate::equilibria::{ClusterStability, DEFAULT_TOLERANCE};
use crate::linalg::Complex;
use crate::tolerance::REAL_EIGENVALUE as REAL;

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

/// The imaginary part (positive) of the k-th complex pair of `values`, pairs ordered by real
/// part, descending: the order in which [`real_parts`] numbers them.
fn pair_frequency(values: &[Complex<f64>], k: usize) -> Option<f64> {
    let mut pairs: Vec<(f64, f64)> = values
        .iter()
        .filter(|z| z.im > REAL)
        .map(|z| (z.re, z.im))
        .collect();
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    pairs.get(k).map(|&(_, im)| im)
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
    /// The k-th real system-orbit exponent. Along branches folds and branch points are told
    /// by the tangent instead; curves of special points use it.
    RealSystemOrbit(usize),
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
            Test::RealSystemOrbit(k) => real_parts(&probe.system_orbit, false)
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
            Test::Fold | Test::RealSystemOrbit(_) => Some(SpecialKind::Fold),
            Test::BranchPoint => Some(SpecialKind::BranchPoint),
            // The crossing pair must still be complex where it crosses: a pair that turned
            // into two real eigenvalues near zero is a Bogdanov-Takens situation, not Hopf.
            Test::Hopf(k) => pair_frequency(&probe.system_orbit, k)
                .map(|frequency| SpecialKind::Hopf { frequency }),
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
                        .and_then(|(_, values)| pair_frequency(values, index))
                        .unwrap_or(0.0)
                } else {
                    0.0
                };
                Some(SpecialKind::Transverse { cluster, frequency })
            }
        }
    }
}

/// The tests whose sign changes between two consecutive probes; with `real_system_orbit`
/// also crossings of real system-orbit exponents.
pub(super) fn events(a: &Probe, b: &Probe, real_system_orbit: bool) -> Vec<Test> {
    let mut tests = Vec::new();
    if real_system_orbit {
        let (ra, rb) = (
            unstable(&real_parts(&a.system_orbit, false)),
            unstable(&real_parts(&b.system_orbit, false)),
        );
        tests.extend((ra.min(rb)..ra.max(rb)).map(Test::RealSystemOrbit));
    }
    // A fold and a branch point may both lie in one step: each is tested on its own (the
    // bordered determinant keeps its sign through a fold, the tangent's orientation is kept).
    if a.fold.signum() != b.fold.signum() {
        tests.push(Test::Fold);
    }
    if a.bordered.signum() != b.bordered.signum() && a.bordered != 0.0 && b.bordered != 0.0 {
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

/// How a zero search along a step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ZeroSearch {
    /// The zero, to the tolerance in the argument.
    Found(f64),
    /// `f` could not be evaluated inside the bracket (a point where the corrector fails or a
    /// test function's matrix is singular): `nearest` is the end of the last bracket with the
    /// smaller |f|, a point where `f` was evaluated, `other` the bracket's other end and
    /// `bracket` the width still enclosing the zero.
    Stopped {
        nearest: f64,
        other: f64,
        bracket: f64,
    },
}

/// A zero of `f` on (0, width), where f(0) and f(width) differ in sign, to `tolerance` in the
/// argument; `None` when `f` cannot be evaluated at the ends, [`ZeroSearch::Stopped`] when it
/// cannot be evaluated somewhere on the way.
///
/// The Illinois variant of false position: each step takes the secant root of the bracket, and
/// when the same end survives twice its stored value is halved, which keeps the convergence
/// superlinear (order about 1.44) where plain false position would stall on one side. Every
/// evaluation here is a Newton correction plus a stability computation, so the 35 or so steps
/// of bisection from a step of 0.05 to 1e-11 become 4 to 27, median 9, in the N = 16 atlas.
/// A step that fails to halve the bracket twice in a row is followed by a bisection step, which
/// bounds the worst case.
pub(super) fn bracketed_zero(
    width: f64,
    tolerance: f64,
    mut f: impl FnMut(f64) -> Option<f64>,
) -> Option<ZeroSearch> {
    let (mut low, mut high) = (0.0, width);
    let (mut f_low, mut f_high) = (f(low)?, f(high)?);
    if f_low == 0.0 {
        return Some(ZeroSearch::Found(low));
    }
    if f_high == 0.0 {
        return Some(ZeroSearch::Found(high));
    }
    let nearest = |low: f64, high: f64, f_low: f64, f_high: f64| {
        if f_low.abs() < f_high.abs() {
            low
        } else {
            high
        }
    };
    // The end kept by the previous step (-1 low, +1 high), and how many slow steps in a row.
    let mut kept = 0i8;
    let mut slow = 0;
    // The values at the ends as evaluated: the Illinois halving scales the stored ones.
    let (mut true_low, mut true_high) = (f_low, f_high);
    for _ in 0..200 {
        let bracket = high - low;
        if bracket <= tolerance {
            break;
        }
        let secant = (low * f_high - high * f_low) / (f_high - f_low);
        let x = if slow >= 2 || !(secant > low && secant < high) {
            slow = 0;
            0.5 * (low + high)
        } else {
            secant
        };
        let Some(value) = f(x) else {
            let nearest = nearest(low, high, true_low, true_high);
            return Some(ZeroSearch::Stopped {
                nearest,
                other: if nearest == low { high } else { low },
                bracket,
            });
        };
        if value == 0.0 {
            return Some(ZeroSearch::Found(x));
        }
        if value.signum() == f_low.signum() {
            low = x;
            f_low = value;
            true_low = value;
            if kept == 1 {
                f_high *= 0.5;
            }
            kept = 1;
        } else {
            high = x;
            f_high = value;
            true_high = value;
            if kept == -1 {
                f_low *= 0.5;
            }
            kept = -1;
        }
        slow = if high - low > 0.5 * bracket {
            slow + 1
        } else {
            0
        };
    }
    Some(ZeroSearch::Found(nearest(low, high, f_low, f_high)))
}

#[cfg(test)]
mod tests {
    use super::{bracketed_zero, events, Probe, Test, ZeroSearch};
    use crate::continuation::SpecialKind;
    use crate::linalg::Complex;

    /// Conjugate pairs re +- i im and real values, in scrambled order.
    fn spectrum(pairs: &[(f64, f64)], reals: &[f64]) -> Vec<Complex<f64>> {
        let mut values: Vec<Complex<f64>> = reals.iter().map(|&r| Complex::new(r, 0.0)).collect();
        for &(re, im) in pairs.iter().rev() {
            values.push(Complex::new(re, -im));
            values.insert(0, Complex::new(re, im));
        }
        values
    }

    fn probe(system_orbit: Vec<Complex<f64>>, integrity: Vec<(usize, Vec<Complex<f64>>)>) -> Probe {
        Probe {
            fold: 1.0,
            bordered: 1.0,
            unstable_reduced: 0,
            unstable_integrity: 0,
            system_orbit,
            integrity,
        }
    }

    #[test]
    fn special_points_report_the_frequency_of_the_crossing_pair() {
        let at = probe(
            spectrum(&[(-0.5, 3.0), (1e-12, 2.0)], &[-1.0, 0.3]),
            vec![
                (0, spectrum(&[(0.2, 7.0)], &[-2.0])),
                (2, spectrum(&[(-0.1, 5.0), (1e-13, 4.0)], &[0.4])),
            ],
        );
        // The pairs are numbered by real part, descending: pair 0 of cluster 2 is 4i.
        assert_eq!(
            Test::Hopf(0).kind(&at),
            Some(SpecialKind::Hopf { frequency: 2.0 })
        );
        assert_eq!(
            Test::Hopf(1).kind(&at),
            Some(SpecialKind::Hopf { frequency: 3.0 })
        );
        assert_eq!(Test::Hopf(2).kind(&at), None);
        let transverse = |cluster, index, complex| {
            Test::Transverse {
                cluster,
                index,
                complex,
            }
            .kind(&at)
        };
        for (cluster, index, complex, frequency) in [
            (2, 0, true, 4.0),
            (2, 1, true, 5.0),
            (0, 0, true, 7.0),
            (2, 0, false, 0.0),
            (1, 0, true, 0.0),
        ] {
            assert_eq!(
                transverse(cluster, index, complex),
                Some(SpecialKind::Transverse { cluster, frequency }),
                "cluster {cluster}, index {index}, complex {complex}"
            );
        }
        assert_eq!(
            Test::Transverse {
                cluster: 2,
                index: 0,
                complex: false
            }
            .value(&at),
            0.4
        );
        assert_eq!(
            Test::Transverse {
                cluster: 2,
                index: 1,
                complex: true
            }
            .value(&at),
            -0.1
        );
        assert!(Test::Transverse {
            cluster: 1,
            index: 0,
            complex: true
        }
        .value(&at)
        .is_nan());
    }

    #[test]
    fn thresholds_are_strict_and_indices_count_the_pairs_already_unstable() {
        use crate::equilibria::DEFAULT_TOLERANCE;
        use crate::tolerance::REAL_EIGENVALUE;
        let mut at = probe(
            // An imaginary part of exactly REAL_EIGENVALUE is real.
            vec![
                Complex::new(0.3, REAL_EIGENVALUE),
                Complex::new(0.3, -REAL_EIGENVALUE),
            ],
            vec![],
        );
        at.unstable_reduced = 2;
        at.unstable_integrity = 3;
        assert_eq!(at.unstable(), 5);
        assert_eq!(Test::RealSystemOrbit(1).value(&at), 0.3);
        assert!(Test::Hopf(0).value(&at).is_nan());
        assert_eq!(Test::Hopf(0).kind(&at), None);
        // A real part of exactly the tolerance is stable: crossing from there to 0.5 is an event.
        let a = probe(spectrum(&[(DEFAULT_TOLERANCE, 2.0)], &[]), vec![]);
        let b = probe(spectrum(&[(0.5, 2.0)], &[]), vec![]);
        assert_eq!(events(&a, &b, false), vec![Test::Hopf(0)]);
        // A second pair crossing while the first is unstable is pair 1.
        let a = probe(spectrum(&[(0.2, 1.0), (-0.5, 3.0)], &[]), vec![]);
        let b = probe(spectrum(&[(0.2, 1.0), (0.5, 3.0)], &[]), vec![]);
        assert_eq!(events(&a, &b, false), vec![Test::Hopf(1)]);
    }

    #[test]
    fn events_name_each_crossing_once() {
        let a = probe(
            spectrum(&[(-0.5, 3.0)], &[-1.0]),
            vec![(1, spectrum(&[(-0.2, 7.0)], &[-2.0, 0.5]))],
        );
        let b = probe(
            spectrum(&[(0.5, 3.0)], &[-1.0]),
            vec![(1, spectrum(&[(0.2, 7.0)], &[-2.0, 0.5]))],
        );
        assert_eq!(
            events(&a, &b, true),
            vec![
                Test::Hopf(0),
                Test::Transverse {
                    cluster: 1,
                    index: 0,
                    complex: true
                }
            ]
        );
        let mut folded = b.clone();
        folded.fold = -1.0;
        assert_eq!(events(&b, &folded, false), vec![Test::Fold]);
        folded.bordered = -1.0;
        assert_eq!(
            events(&b, &folded, false),
            vec![Test::Fold, Test::BranchPoint]
        );
        folded.fold = 1.0;
        assert_eq!(events(&b, &folded, false), vec![Test::BranchPoint]);
        let mut real_crossing = b.clone();
        real_crossing.system_orbit = spectrum(&[(0.5, 3.0)], &[1.0]);
        assert_eq!(
            events(&b, &real_crossing, true),
            vec![Test::RealSystemOrbit(0)]
        );
        assert_eq!(events(&b, &real_crossing, false), vec![]);
    }

    #[test]
    fn finds_simple_zeros_to_the_tolerance_in_few_evaluations() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (&|x| x - 0.0123, 0.0123),
            (&|x| (x - 0.03).powi(3) + 1e-3 * (x - 0.03), 0.03),
            (&|x| (40.0 * (x - 0.049)).tanh(), 0.049),
            (&|x| (x / 0.02).exp() - 2.0, 0.02 * std::f64::consts::LN_2),
        ];
        for (k, (f, root)) in cases.iter().enumerate() {
            let mut count = 0;
            let Some(ZeroSearch::Found(x)) = bracketed_zero(0.05, 1e-12, |x| {
                count += 1;
                Some(f(x))
            }) else {
                panic!("case {k}: no zero");
            };
            assert!((x - root).abs() < 2e-12, "case {k}: {x} vs {root}");
            assert!(count <= 30, "case {k}: {count} evaluations");
        }
    }

    #[test]
    fn a_failing_evaluation_stops_at_the_nearest_evaluated_end() {
        // Failing on (0.7, 0.95), the zero at 0.8: the first secant step lands there, and the
        // search ends at the end with the smaller |f| (f(1) = 0.2 against f(0) = -0.8), with
        // the whole bracket.
        assert_eq!(
            bracketed_zero(1.0, 1e-9, |x| (!(0.7..0.95).contains(&x))
                .then_some(x - 0.8)),
            Some(ZeroSearch::Stopped {
                nearest: 1.0,
                other: 0.0,
                bracket: 1.0
            })
        );
        // The mirror image: the zero at 0.2, failing on (0.05, 0.3): the nearer end is 0.
        assert_eq!(
            bracketed_zero(1.0, 1e-9, |x| (!(0.05..0.3).contains(&x))
                .then_some(x - 0.2)),
            Some(ZeroSearch::Stopped {
                nearest: 0.0,
                other: 1.0,
                bracket: 1.0
            })
        );
        // Failing at the ends: nothing to report.
        assert_eq!(
            bracketed_zero(1.0, 1e-9, |x| (x < 0.9).then_some(x - 0.8)),
            None
        );
        // The nearer end by |f| of the last bracket: failing inside (0.79, 0.81) only.
        let Some(ZeroSearch::Stopped {
            nearest,
            other,
            bracket,
        }) = bracketed_zero(1.0, 1e-12, |x| {
            (!(0.79..0.81).contains(&x)).then_some((x - 0.8).powi(3) + 1e-4 * (x - 0.8))
        })
        else {
            panic!("the search should stop");
        };
        // An evaluated point next to the failing interval, its bracket reaching over the zero.
        assert!(!(0.79..0.81).contains(&nearest) && (nearest - 0.8).abs() < 0.02);
        assert!(
            (nearest - 0.8).abs() <= bracket && bracket < 0.05,
            "{nearest} {bracket}"
        );
        assert_eq!((other - nearest).abs(), bracket);
        assert!(
            (other - 0.8) * (nearest - 0.8) < 0.0,
            "the zero lies between them"
        );
    }
}
