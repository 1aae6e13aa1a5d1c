//! Whether a simulated state is a relative equilibrium: how fast it moves off its group orbit,
//! and whether its grouping holds from one look to the next.

use crate::linalg::{axpy, dot, norm};
use crate::model::{FieldError, Model};
use crate::symmetry::{Generator, Membership};

/// The motion of a state split into its part along the group orbit and the rest.
///
/// With T_1 .. T_k the generators of the continuous symmetries, the rates are the least
/// squares solution of f(x) ~ sum_j omega_j T_j x, and
///
/// ```text
/// residual = |f(x) - sum_j omega_j T_j x| / |x|
/// ```
///
/// is the speed of the state relative to its size in the frame that moves with it: zero
/// exactly at a relative equilibrium, whose rates are its frequency (and drift). A generator
/// that fixes the state (T_j x = 0, a translation of a uniform field) or whose tangent is
/// parallel to earlier ones (a translation of a plane wave, which acts as a phase shift) gets
/// rate 0: the earlier generators carry that motion.
#[derive(Debug, Clone, PartialEq)]
pub struct CoMovingFit {
    /// One rate per generator.
    pub rates: Vec<f64>,
    /// The relative speed off the group orbit.
    pub residual: f64,
}

/// A tangent whose part independent of the earlier ones is below this fraction of its norm
/// is taken as dependent on them.
const DEPENDENT: f64 = 1e-8;

/// The [`CoMovingFit`] of the state `x` of `model` at parameters `p`: least squares by
/// modified Gram-Schmidt on the tangents T_j x, in the generators' order.
pub fn co_moving_fit(
    model: &dyn Model,
    p: &[f64],
    generators: &[Generator],
    x: &[f64],
) -> Result<CoMovingFit, FieldError> {
    let n = x.len();
    let mut f = vec![0.0; n];
    model.eval(x, p, &mut f)?;
    // The orthonormal basis q_i of the kept tangents, with R (column j: the coefficients of
    // T_j x on q_1 .. q_i) and the generator each column belongs to.
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut columns: Vec<(usize, Vec<f64>)> = Vec::new();
    for (j, g) in generators.iter().enumerate() {
        let mut t = vec![0.0; n];
        g.apply(model.layout(), x, &mut t);
        let size = norm(&t);
        let mut coefficients = Vec::with_capacity(basis.len() + 1);
        for q in &basis {
            let c = dot(q, &t);
            axpy(-c, q, &mut t);
            coefficients.push(c);
        }
        let rest = norm(&t);
        if size == 0.0 || rest <= DEPENDENT * size {
            continue;
        }
        t.iter_mut().for_each(|v| *v /= rest);
        coefficients.push(rest);
        basis.push(t);
        columns.push((j, coefficients));
    }
    // f's coordinates on the basis; R omega = b by back substitution.
    let b: Vec<f64> = basis.iter().map(|q| dot(q, &f)).collect();
    for (q, &c) in basis.iter().zip(&b) {
        axpy(-c, q, &mut f);
    }
    let mut omega = b.clone();
    for i in (0..columns.len()).rev() {
        for k in i + 1..columns.len() {
            omega[i] -= columns[k].1[i] * omega[k];
        }
        omega[i] /= columns[i].1[i];
    }
    let mut rates = vec![0.0; generators.len()];
    for ((j, _), w) in columns.iter().zip(omega) {
        rates[*j] = w;
    }
    let size = norm(x);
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

    /// With two generators whose tangents are independent (the phase and a translation on a
    /// state of two Fourier modes) the fit is the least squares one: what it leaves is
    /// orthogonal to both tangents. On a plane wave the translation's tangent is parallel to
    /// the phase's: the phase carries the whole rotation and the translation gets rate 0.
    #[test]
    fn two_generators_are_fitted_jointly_and_a_dependent_one_gets_no_rate() {
        let ring = StuartLandauRing::new(8);
        let p = [1.3, 0.02, 0.05];
        let domain = crate::model::Domain {
            shape: vec![8],
            length: 1.0,
        };
        let mut generators = ring.symmetry().generators();
        generators.extend(Generator::translations(&domain).unwrap());
        let theta = std::f64::consts::TAU / 8.0;
        let x: Vec<f64> = (0..8)
            .flat_map(|k| {
                let (a, b) = (theta * k as f64, 2.0 * theta * k as f64);
                [a.cos() + 0.3 * b.cos(), a.sin() + 0.3 * b.sin() + 0.1]
            })
            .collect();
        let fit = co_moving_fit(&ring, &p, &generators, &x).unwrap();
        let mut left = vec![0.0; 16];
        ring.eval(&x, &p, &mut left).unwrap();
        let mut tangents = Vec::new();
        for (g, w) in generators.iter().zip(&fit.rates) {
            let mut t = vec![0.0; 16];
            g.apply(ring.layout(), &x, &mut t);
            axpy(-w, &t, &mut left);
            tangents.push(t);
        }
        for t in &tangents {
            assert!(dot(t, &left).abs() < 1e-12 * norm(t) * norm(&left).max(1.0));
        }
        assert!((fit.residual - norm(&left) / norm(&x)).abs() < 1e-14);
        assert!(fit.rates.iter().all(|w| w.abs() > 1e-3), "{:?}", fit.rates);
        // Better than the phase alone.
        let phase_only = co_moving_fit(&ring, &p, &generators[..1], &x).unwrap();
        assert!(fit.residual < phase_only.residual);

        let (wave, omega) = ring.plane_wave(1, &p);
        let fit = co_moving_fit(&ring, &p, &generators, &wave).unwrap();
        assert!((fit.rates[0] - omega).abs() < 1e-12, "{:?}", fit.rates);
        assert_eq!(fit.rates[1], 0.0);
        assert!(fit.residual < 1e-12);
    }

    /// The origin is fixed by the rotation (T 0 = 0): no rate, and the residual is |f(0)| = 0.
    /// A tiny plane wave still rotates, at the linear frequency d_im kappa_1 (the cubic term
    /// is 1e-14 of it): the threshold for a fixing generator is relative to the state.
    #[test]
    fn the_origin_has_no_rate_and_a_tiny_state_still_has_one() {
        let ring = StuartLandauRing::new(8);
        let p = [1.3, 0.02, 0.05];
        let generators = ring.symmetry().generators();
        let fit = co_moving_fit(&ring, &p, &generators, &[0.0; 16]).unwrap();
        assert_eq!(fit.rates, vec![0.0]);
        assert_eq!(fit.residual, 0.0);
        let (wave, _) = ring.plane_wave(1, &p);
        let tiny: Vec<f64> = wave.iter().map(|v| 1e-7 * v).collect();
        let fit = co_moving_fit(&ring, &p, &generators, &tiny).unwrap();
        let linear = 0.05 * ring.laplacian_eigenvalue(1);
        assert!(
            (fit.rates[0] - linear).abs() < 1e-9,
            "{:?} {linear}",
            fit.rates
        );
    }
}
