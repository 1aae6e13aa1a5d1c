//! Whether a simulated state is a relative equilibrium: how fast it moves off its group orbit,
//! and whether its grouping holds from one look to the next.

use crate::linalg::{axpy, dot, norm, DMatrix};
use crate::model::{FieldError, Model};
use crate::symmetry::{Generator, Membership};

/// The motion of a state split into its part along the group orbit and the rest.
///
/// With T_1 .. T_k the generators of the continuous symmetries, the rates are the least
/// squares solution of f(x) ~ sum_j omega_j T_j x (the normal equations of the k x k Gram
/// matrix <T_i x, T_j x>), and
///
///     residual = |f(x) - sum_j omega_j T_j x| / |x|
///
/// is the speed of the state relative to its size in the frame that moves with it: zero
/// exactly at a relative equilibrium, whose rates are its frequency (and drift).
#[derive(Debug, Clone, PartialEq)]
pub struct CoMovingFit {
    /// One rate per generator (0 for a generator that fixes the state, T_j x = 0).
    pub rates: Vec<f64>,
    /// The relative speed off the group orbit.
    pub residual: f64,
}

/// The [`CoMovingFit`] of the state `x` of `model` at parameters `p`.
pub fn co_moving_fit(
    model: &dyn Model,
    p: &[f64],
    generators: &[Generator],
    x: &[f64],
) -> Result<CoMovingFit, FieldError> {
    let n = x.len();
    let mut f = vec![0.0; n];
    model.eval(x, p, &mut f)?;
    let size = norm(x);
    // The tangents of the generators that move x; the others fix it and get rate 0.
    let mut tangents = Vec::with_capacity(generators.len());
    let mut moving = Vec::with_capacity(generators.len());
    for (j, g) in generators.iter().enumerate() {
        let mut t = vec![0.0; n];
        g.apply(model.layout(), x, &mut t);
        if norm(&t) > 1e-12 * size {
            tangents.push(t);
            moving.push(j);
        }
    }
    let k = tangents.len();
    let mut rates = vec![0.0; generators.len()];
    if k > 0 {
        let gram = DMatrix::from_fn(k, k, |i, j| dot(&tangents[i], &tangents[j]));
        let rhs = nalgebra::DVector::from_fn(k, |i, _| dot(&tangents[i], &f));
        // Tangents of distinct generators at a generic state are independent; if two are
        // parallel (a state on which a translation acts as a phase shift, a plane wave), the
        // Gram matrix is singular and the first of them carries the motion.
        let solved = gram.clone().lu().solve(&rhs);
        match solved {
            Some(omega) if omega.iter().all(|w| w.is_finite()) => {
                for (i, &j) in moving.iter().enumerate() {
                    rates[j] = omega[i];
                }
            }
            _ => rates[moving[0]] = rhs[0] / gram[(0, 0)],
        }
        for (t, &j) in tangents.iter().zip(&moving) {
            axpy(-rates[j], t, &mut f);
        }
    }
    let residual = if size > 0.0 {
        norm(&f) / size
    } else {
        norm(&f)
    };
    Ok(CoMovingFit { rates, residual })
}

/// When a state counts as stationary: a relative equilibrium to within `tolerance`
/// (its [`CoMovingFit::residual`]) whose grouping into clusters is the same as at the look
/// `window` time units earlier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stationarity {
    /// Time between two looks at the state.
    pub window: f64,
    /// Largest relative speed off the group orbit.
    pub tolerance: f64,
}

impl Default for Stationarity {
    /// window 10, tolerance 1e-7.
    fn default() -> Self {
        Self {
            window: 10.0,
            tolerance: 1e-7,
        }
    }
}

/// The looks at one trajectory under a [`Stationarity`] criterion.
#[derive(Debug, Clone)]
pub struct StationarityWatch {
    criterion: Stationarity,
    previous: Option<Membership>,
}

impl StationarityWatch {
    /// A watch that has not looked yet.
    pub fn new(criterion: Stationarity) -> Self {
        Self {
            criterion,
            previous: None,
        }
    }

    /// The criterion it applies.
    pub fn criterion(&self) -> &Stationarity {
        &self.criterion
    }

    /// One look: the grouping `membership` and the co-moving `residual` now. True when the
    /// residual is within tolerance and the grouping equals the one at the previous look.
    pub fn look(&mut self, membership: &Membership, residual: f64) -> bool {
        let same = self
            .previous
            .as_ref()
            .is_some_and(|previous| same_grouping(previous, membership));
        self.previous = Some(membership.clone());
        same && residual <= self.criterion.tolerance
    }
}

/// True when `a` and `b` put the same units together, whatever the clusters' numbers.
pub fn same_grouping(a: &Membership, b: &Membership) -> bool {
    let units = a.partition().units();
    if units != b.partition().units() || a.partition().clusters() != b.partition().clusters() {
        return false;
    }
    // A grouping is a map of cluster numbers: a's number k must always meet b's number m(k).
    let mut map = vec![usize::MAX; a.partition().clusters()];
    (0..units).all(|u| {
        let (ka, kb) = (a.cluster_of(u), b.cluster_of(u));
        if map[ka] == usize::MAX {
            map[ka] = kb;
        }
        map[ka] == kb
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VectorField;
    use crate::testing::models::{CoupledLinear, StuartLandauRing};

    fn membership(labels: &[usize]) -> Membership {
        Membership::new(labels.to_vec()).unwrap()
    }

    #[test]
    fn groupings_compare_by_who_is_with_whom() {
        let a = membership(&[0, 0, 1, 1, 2]);
        assert!(same_grouping(&a, &membership(&[1, 1, 0, 0, 2])));
        assert!(same_grouping(&a, &membership(&[2, 2, 0, 0, 1])));
        assert!(!same_grouping(&a, &membership(&[0, 0, 1, 2, 2])));
        assert!(!same_grouping(&a, &membership(&[0, 1, 1, 0, 2])));
        // The same sizes, but unit 4 swapped with unit 1.
        assert!(!same_grouping(&a, &membership(&[0, 2, 1, 1, 0])));
        // Fewer clusters, or another number of units.
        assert!(!same_grouping(&a, &membership(&[0, 0, 1, 1, 1])));
        assert!(!same_grouping(&a, &membership(&[0, 0, 1, 1, 2, 2])));
    }

    #[test]
    fn a_watch_needs_two_equal_looks_and_a_small_residual() {
        let mut watch = StationarityWatch::new(Stationarity {
            window: 1.0,
            tolerance: 1e-6,
        });
        let a = membership(&[0, 0, 1]);
        assert!(
            !watch.look(&a, 0.0),
            "the first look has nothing to compare"
        );
        assert!(watch.look(&a, 1e-6));
        assert!(!watch.look(&a, 2e-6), "residual above tolerance");
        assert!(
            !watch.look(&membership(&[0, 1, 1]), 0.0),
            "grouping changed"
        );
        assert!(watch.look(&membership(&[1, 0, 0]), 0.0));
    }

    /// Plane waves of the Stuart-Landau ring rotate rigidly at a known frequency; a uniform
    /// state off the limit cycle also shrinks, at a known speed.
    #[test]
    fn the_fit_recovers_the_rotation_and_the_speed_off_the_orbit() {
        let ring = StuartLandauRing::new(8);
        let p = [1.3, 0.02, 0.05];
        let generators = ring.symmetry().generators();
        let (wave, omega) = ring.plane_wave(1, &p);
        let fit = co_moving_fit(&ring, &p, &generators, &wave).unwrap();
        assert!(
            (fit.rates[0] - omega).abs() < 1e-13,
            "{:?} {omega}",
            fit.rates
        );
        assert!(fit.residual < 1e-13, "{}", fit.residual);
        // W = 2 everywhere: f = 2 - 8 (1 + i c2), so the rate is -4 c2 and the speed off the
        // orbit |2 - 8| per unit, 3 relative to |W| = 2.
        let uniform: Vec<f64> = (0..8).flat_map(|_| [2.0, 0.0]).collect();
        let fit = co_moving_fit(&ring, &p, &generators, &uniform).unwrap();
        assert!((fit.rates[0] + 4.0 * 1.3).abs() < 1e-13, "{:?}", fit.rates);
        assert!((fit.residual - 3.0).abs() < 1e-13, "{}", fit.residual);
        // A model without continuous symmetry: the residual is |f| / |x|.
        let linear = CoupledLinear::new(2);
        let (q, z) = ([-3.0, 1.0], [1.0, 2.0]);
        let fit = co_moving_fit(&linear, &q, &[], &z).unwrap();
        let mut f = [0.0; 2];
        linear.eval(&z, &q, &mut f).unwrap();
        assert!(fit.rates.is_empty());
        assert!((fit.residual - norm(&f) / norm(&z)).abs() < 1e-15);
        assert!(fit.residual > 0.5);
    }
}
