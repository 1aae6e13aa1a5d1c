//! The collocation mesh: intervals of the rescaled period [0, 1], Gauss-Legendre collocation
//! points in each, and the Lagrange basis of the piecewise polynomials.
//!
//! On interval j = [tau_j, tau_j+1] of length h_j the orbit is the polynomial of degree m
//! through its values at the m + 1 equally spaced nodes tau_j + h_j k / m (k = 0..m); the last
//! node of one interval is the first of the next, and the last of the last interval is the
//! first of the first (the orbit is periodic), so an orbit of dimension n has n N m unknowns
//! for N intervals. The differential equation is imposed at the m Gauss-Legendre points of each
//! interval, where the method is of order 2m at the mesh points (superconvergence).

use std::fmt;

/// Why a mesh cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// Fewer than two intervals.
    #[error("a periodic orbit needs at least 2 mesh intervals, got {0}")]
    TooFewIntervals(usize),
    /// The degree is outside 1..=7.
    #[error("the collocation degree must be 1 to 7, got {0}")]
    Degree(usize),
    /// Node times that are not those of a mesh of this degree (m equally spaced nodes per
    /// interval, the first at 0).
    #[error(
        "node {index} at tau = {value} is not a node of a mesh of degree {degree} (nodes: {nodes})"
    )]
    NodeTimes {
        /// Index of the first bad node.
        index: usize,
        /// Its time.
        value: f64,
        /// The degree asked for.
        degree: usize,
        /// How many node times were given.
        nodes: usize,
    },
    /// Breakpoints that do not run strictly upwards from 0 to 1.
    #[error("mesh breakpoints must rise strictly from 0 to 1 (breakpoint {index} is {value})")]
    Breakpoints {
        /// Index of the first bad breakpoint.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// Mesh and basis of orthogonal collocation on [0, 1].
#[derive(Clone, PartialEq)]
pub struct CollocationMesh {
    /// tau_0 = 0 < tau_1 < ... < tau_N = 1.
    breakpoints: Vec<f64>,
    degree: usize,
    /// Gauss-Legendre points on [0, 1].
    points: Vec<f64>,
    /// Their quadrature weights (summing to 1).
    weights: Vec<f64>,
    /// basis[i][k] = l_k(c_i), the k-th Lagrange polynomial of the nodes k / m at point c_i.
    basis: Vec<Vec<f64>>,
    /// slope[i][k] = l_k'(c_i) on the unit interval.
    slope: Vec<Vec<f64>>,
}

impl fmt::Debug for CollocationMesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CollocationMesh")
            .field("intervals", &self.intervals())
            .field("degree", &self.degree)
            .finish()
    }
}

impl CollocationMesh {
    /// `intervals` equal intervals with collocation degree `degree`.
    pub fn uniform(intervals: usize, degree: usize) -> Result<Self, MeshError> {
        let breakpoints = (0..=intervals)
            .map(|j| j as f64 / intervals as f64)
            .collect();
        Self::new(breakpoints, degree)
    }

    /// A mesh with the given breakpoints (0 first, 1 last, rising).
    pub fn new(breakpoints: Vec<f64>, degree: usize) -> Result<Self, MeshError> {
        if breakpoints.len() < 3 {
            return Err(MeshError::TooFewIntervals(
                breakpoints.len().saturating_sub(1),
            ));
        }
        if !(1..=7).contains(&degree) {
            return Err(MeshError::Degree(degree));
        }
        let last = breakpoints.len() - 1;
        for (index, &value) in breakpoints.iter().enumerate() {
            let rises = index == 0 || value > breakpoints[index - 1];
            let ends = (index != 0 || value == 0.0) && (index != last || value == 1.0);
            if !(value.is_finite() && rises && ends) {
                return Err(MeshError::Breakpoints { index, value });
            }
        }
        let (points, weights) = gauss_legendre(degree);
        let nodes: Vec<f64> = (0..=degree).map(|k| k as f64 / degree as f64).collect();
        let basis = points
            .iter()
            .map(|&c| (0..=degree).map(|k| lagrange(&nodes, k, c)).collect())
            .collect();
        let slope = points
            .iter()
            .map(|&c| (0..=degree).map(|k| lagrange_slope(&nodes, k, c)).collect())
            .collect();
        Ok(Self {
            breakpoints,
            degree,
            points,
            weights,
            basis,
            slope,
        })
    }

    /// The mesh of degree `degree` whose N m node times are `times` (as an orbit's saved
    /// times list them): every m-th node is a breakpoint, and the others must lie equally
    /// spaced between them.
    pub fn from_node_times(times: &[f64], degree: usize) -> Result<Self, MeshError> {
        if !(1..=7).contains(&degree) {
            return Err(MeshError::Degree(degree));
        }
        let bad = |index: usize| MeshError::NodeTimes {
            index,
            value: times.get(index).copied().unwrap_or(f64::NAN),
            degree,
            nodes: times.len(),
        };
        if !times.len().is_multiple_of(degree) {
            return Err(bad(times.len() - times.len() % degree));
        }
        let mut breakpoints: Vec<f64> = times.iter().step_by(degree).copied().collect();
        breakpoints.push(1.0);
        let mesh = Self::new(breakpoints, degree)?;
        for (index, &value) in times.iter().enumerate() {
            if (mesh.node_time(index) - value).abs() > 1e-12 {
                return Err(bad(index));
            }
        }
        Ok(mesh)
    }

    /// N, the number of intervals.
    pub fn intervals(&self) -> usize {
        self.breakpoints.len() - 1
    }

    /// m, the degree of the polynomials (and the number of collocation points per interval).
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The breakpoints tau_0 = 0, ..., tau_N = 1.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    /// Length h_j of interval j.
    pub fn width(&self, interval: usize) -> f64 {
        self.breakpoints[interval + 1] - self.breakpoints[interval]
    }

    /// Number of distinct nodes, N m: an orbit of dimension n has n N m unknowns.
    pub fn nodes(&self) -> usize {
        self.intervals() * self.degree
    }

    /// Index of node k (0..=m) of interval j among the N m distinct nodes (the last node of the
    /// last interval is node 0).
    pub fn node(&self, interval: usize, k: usize) -> usize {
        (interval * self.degree + k) % self.nodes()
    }

    /// The time tau in [0, 1) of node number `node`.
    pub fn node_time(&self, node: usize) -> f64 {
        let (interval, k) = (node / self.degree, node % self.degree);
        self.breakpoints[interval] + self.width(interval) * k as f64 / self.degree as f64
    }

    /// The Gauss-Legendre points on [0, 1].
    pub fn points(&self) -> &[f64] {
        &self.points
    }

    /// Their weights (summing to 1): the integral of g over interval j is
    /// h_j sum_i w_i g(c_ij).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// l_k(c_i): the value at collocation point i of the basis polynomial of node k.
    pub fn basis(&self, point: usize, k: usize) -> f64 {
        self.basis[point][k]
    }

    /// l_k'(c_i) on the unit interval (divide by h_j for d/dtau).
    pub fn slope(&self, point: usize, k: usize) -> f64 {
        self.slope[point][k]
    }

    /// The orbit at collocation point i of interval j: sum_k l_k(c_i) x_(j,k), into `out` (n
    /// values), from the node values `profile` (n per node).
    pub fn value_at_point(&self, profile: &[f64], interval: usize, point: usize, out: &mut [f64]) {
        self.combine(profile, interval, &self.basis[point], 1.0, out);
    }

    /// d/dtau of the orbit at collocation point i of interval j.
    pub fn derivative_at_point(
        &self,
        profile: &[f64],
        interval: usize,
        point: usize,
        out: &mut [f64],
    ) {
        let scale = 1.0 / self.width(interval);
        self.combine(profile, interval, &self.slope[point], scale, out);
    }

    fn combine(
        &self,
        profile: &[f64],
        interval: usize,
        coefficients: &[f64],
        scale: f64,
        out: &mut [f64],
    ) {
        let n = out.len();
        out.fill(0.0);
        for (k, &c) in coefficients.iter().enumerate() {
            let node = self.node(interval, k);
            for (o, x) in out.iter_mut().zip(&profile[node * n..(node + 1) * n]) {
                *o += scale * c * x;
            }
        }
    }

    /// The orbit at any tau in [0, 1] (taken modulo 1), by its polynomial there.
    pub fn interpolate(&self, profile: &[f64], tau: f64, out: &mut [f64]) {
        let tau = tau.rem_euclid(1.0);
        let interval = self
            .breakpoints
            .partition_point(|&b| b <= tau)
            .saturating_sub(1)
            .min(self.intervals() - 1);
        let s = (tau - self.breakpoints[interval]) / self.width(interval);
        let nodes: Vec<f64> = (0..=self.degree)
            .map(|k| k as f64 / self.degree as f64)
            .collect();
        let coefficients: Vec<f64> = (0..=self.degree).map(|k| lagrange(&nodes, k, s)).collect();
        self.combine(profile, interval, &coefficients, 1.0, out);
    }

    /// The integral over [0, 1] of g(tau) by the collocation quadrature, g evaluated at
    /// (interval, point).
    pub fn integrate(&self, mut g: impl FnMut(usize, usize) -> f64) -> f64 {
        let mut sum = 0.0;
        for j in 0..self.intervals() {
            let mut inner = 0.0;
            for (i, w) in self.weights.iter().enumerate() {
                inner += w * g(j, i);
            }
            sum += self.width(j) * inner;
        }
        sum
    }
}

impl CollocationMesh {
    /// A mesh of as many intervals that equidistributes the collocation error of the orbit
    /// with node values `profile` (n per node), as AUTO-07p adapts its mesh.
    ///
    /// On interval j the polynomial's m-th derivative is constant, D_j = m! c_j with c_j its
    /// leading coefficient (from the m-th difference of its nodes); the error there is about
    /// h_j^(m+1) |x^(m+1)|, and x^(m+1) ~ (D_(j+1) - D_(j-1)) / (distance of the midpoints),
    /// taken round the period. The new breakpoints divide the integral of
    /// |x^(m+1)|^(1 / (m+1)) (plus a floor of 1% of its mean, so that smooth stretches keep
    /// some intervals) into equal parts; tau = 0 stays a breakpoint.
    pub fn adapted(&self, profile: &[f64], n: usize) -> Self {
        let (intervals, m) = (self.intervals(), self.degree);
        let mut binomial = vec![1.0; m + 1];
        for k in 1..=m {
            binomial[k] = binomial[k - 1] * (m + 1 - k) as f64 / k as f64;
        }
        let derivative: Vec<Vec<f64>> = (0..intervals)
            .map(|j| {
                let scale = (m as f64 / self.width(j)).powi(m as i32);
                (0..n)
                    .map(|c| {
                        let difference: f64 = (0..=m)
                            .map(|k| {
                                let sign = if (m - k) % 2 == 0 { 1.0 } else { -1.0 };
                                sign * binomial[k] * profile[self.node(j, k) * n + c]
                            })
                            .sum();
                        difference * scale
                    })
                    .collect()
            })
            .collect();
        let midpoint = |j: usize| self.breakpoints[j] + 0.5 * self.width(j);
        let density: Vec<f64> = (0..intervals)
            .map(|j| {
                let (before, after) = ((j + intervals - 1) % intervals, (j + 1) % intervals);
                let mut span = midpoint(after) - midpoint(before);
                if span <= 0.0 {
                    span += 1.0;
                }
                let change = derivative[after]
                    .iter()
                    .zip(&derivative[before])
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                (change / span).powf(1.0 / (m as f64 + 1.0))
            })
            .collect();
        let mean = (0..intervals)
            .map(|j| density[j] * self.width(j))
            .sum::<f64>();
        let floor = 0.01 * mean.max(f64::MIN_POSITIVE);
        let mass: Vec<f64> = (0..intervals)
            .map(|j| (density[j] + floor) * self.width(j))
            .collect();
        let total: f64 = mass.iter().sum();
        let mut breakpoints = vec![0.0];
        let (mut j, mut below) = (0, 0.0);
        for level in 1..intervals {
            let target = total * level as f64 / intervals as f64;
            while below + mass[j] < target && j + 1 < intervals {
                below += mass[j];
                j += 1;
            }
            let fraction = ((target - below) / mass[j]).clamp(0.0, 1.0);
            breakpoints.push(self.breakpoints[j] + fraction * self.width(j));
        }
        breakpoints.push(1.0);
        // Equal levels give strictly rising breakpoints while every mass is positive; guard
        // the degenerate case of rounding anyway.
        Self::new(breakpoints, m).unwrap_or_else(|_| self.clone())
    }

    /// The node values on `other` of the orbit with node values `profile` on this mesh.
    pub fn transfer(&self, profile: &[f64], n: usize, other: &Self) -> Vec<f64> {
        let mut out = vec![0.0; other.nodes() * n];
        for node in 0..other.nodes() {
            self.interpolate(
                profile,
                other.node_time(node),
                &mut out[node * n..(node + 1) * n],
            );
        }
        out
    }
}

/// The m Gauss-Legendre points and weights on [0, 1], by Newton's method on P_m from the
/// Chebyshev-like guesses cos(pi (i + 3/4) / (m + 1/2)), to rounding.
pub(crate) fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut points = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for i in 0..m {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(m, x);
            let dx = p / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre(m, x);
        points.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    (points, weights)
}

/// P_m(x) and P_m'(x) by the three-term recurrence.
fn legendre(m: usize, x: f64) -> (f64, f64) {
    let (mut previous, mut p) = (1.0, x);
    if m == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=m {
        let k = k as f64;
        let next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * previous) / k;
        previous = p;
        p = next;
    }
    let dp = m as f64 * (x * p - previous) / (x * x - 1.0);
    (p, dp)
}

/// The k-th Lagrange polynomial of `nodes` at s.
fn lagrange(nodes: &[f64], k: usize, s: f64) -> f64 {
    nodes
        .iter()
        .enumerate()
        .filter(|&(l, _)| l != k)
        .map(|(_, &node)| (s - node) / (nodes[k] - node))
        .product()
}

/// Its derivative at s.
fn lagrange_slope(nodes: &[f64], k: usize, s: f64) -> f64 {
    let mut sum = 0.0;
    for (l, &skip) in nodes.iter().enumerate() {
        if l == k {
            continue;
        }
        let mut term = 1.0 / (nodes[k] - skip);
        for (q, &node) in nodes.iter().enumerate() {
            if q != k && q != l {
                term *= (s - node) / (nodes[k] - node);
            }
        }
        sum += term;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A non-uniform mesh comes back from its node times; times that are not a mesh's nodes
    /// (or not a multiple of the degree in number) are refused, naming the node.
    #[test]
    fn a_mesh_is_rebuilt_from_its_node_times() {
        let mesh = CollocationMesh::new(vec![0.0, 0.1, 0.45, 0.5, 1.0], 3).unwrap();
        let times: Vec<f64> = (0..mesh.nodes()).map(|i| mesh.node_time(i)).collect();
        assert_eq!(times.len(), 12);
        let rebuilt = CollocationMesh::from_node_times(&times, 3).unwrap();
        assert_eq!(rebuilt.breakpoints(), mesh.breakpoints());
        assert_eq!(rebuilt, mesh);
        let mut moved = times.clone();
        moved[4] += 1e-6;
        match CollocationMesh::from_node_times(&moved, 3) {
            Err(MeshError::NodeTimes { index, .. }) => assert_eq!(index, 4),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            CollocationMesh::from_node_times(&times[..11], 3),
            Err(MeshError::NodeTimes { index: 9, .. })
        ));
        assert!(CollocationMesh::from_node_times(&times, 4).is_err());
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_2m_minus_1_exactly() {
        for m in 1..=7 {
            let (points, weights) = gauss_legendre(m);
            for power in 0..2 * m {
                let quadrature: f64 = points
                    .iter()
                    .zip(&weights)
                    .map(|(c, w)| w * c.powi(power as i32))
                    .sum();
                let exact = 1.0 / (power as f64 + 1.0);
                assert!(
                    (quadrature - exact).abs() < 1e-14,
                    "m = {m}, power {power}: {quadrature} vs {exact}"
                );
            }
            // and not degree 2m (error (m!)^4 / ((2m + 1) ((2m)!)^2), 5.6e-9 at m = 7): the
            // rule is exactly Gauss's
            let power = 2 * m as i32;
            let quadrature: f64 = points
                .iter()
                .zip(&weights)
                .map(|(c, w)| w * c.powi(power))
                .sum();
            assert!((quadrature - 1.0 / (power as f64 + 1.0)).abs() > 1e-9);
        }
    }

    #[test]
    fn the_basis_reproduces_polynomials_and_their_slopes() {
        let mesh = CollocationMesh::new(vec![0.0, 0.3, 0.5, 1.0], 4).unwrap();
        // g(tau) = tau^4 - 2 tau^2 + tau + 1 on the nodes (not periodic, but each interval's
        // polynomial reproduces it away from the wrap-around at the last node)
        let g = |t: f64| t.powi(4) - 2.0 * t * t + t + 1.0;
        let dg = |t: f64| 4.0 * t.powi(3) - 4.0 * t + 1.0;
        let profile: Vec<f64> = (0..mesh.nodes()).map(|k| g(mesh.node_time(k))).collect();
        for j in 0..2 {
            for i in 0..4 {
                let tau = mesh.breakpoints()[j] + mesh.width(j) * mesh.points()[i];
                let (mut value, mut slope) = ([0.0], [0.0]);
                mesh.value_at_point(&profile, j, i, &mut value);
                mesh.derivative_at_point(&profile, j, i, &mut slope);
                assert!((value[0] - g(tau)).abs() < 1e-13, "value at {tau}");
                assert!((slope[0] - dg(tau)).abs() < 1e-12, "slope at {tau}");
                let mut anywhere = [0.0];
                mesh.interpolate(&profile, tau, &mut anywhere);
                assert!((anywhere[0] - g(tau)).abs() < 1e-13);
            }
        }
        assert_eq!(mesh.node(2, 4), 0, "the last node wraps round to the first");
        assert!((mesh.integrate(|_, _| 1.0) - 1.0).abs() < 1e-15);
    }

    /// A profile sharp near tau = 0.3 (a narrow pulse) draws the adapted mesh's intervals
    /// there, and the orbit transferred to it is reproduced more accurately than on the
    /// uniform mesh.
    #[test]
    fn the_adapted_mesh_gathers_intervals_where_the_orbit_changes_fast() {
        let pulse = |t: f64| (-((t - 0.3) / 0.03).powi(2)).exp();
        let uniform = CollocationMesh::uniform(24, 4).unwrap();
        let profile: Vec<f64> = (0..uniform.nodes())
            .map(|k| pulse(uniform.node_time(k)))
            .collect();
        let adapted = uniform.adapted(&profile, 1);
        let near = |mesh: &CollocationMesh| {
            (0..mesh.intervals())
                .filter(|&j| (mesh.breakpoints()[j] - 0.3).abs() < 0.1)
                .count()
        };
        assert!(
            near(&adapted) > 2 * near(&uniform),
            "{:?}",
            adapted.breakpoints()
        );
        assert_eq!(adapted.intervals(), 24);
        assert_eq!(adapted.breakpoints()[0], 0.0);
        let error = |mesh: &CollocationMesh| {
            let values: Vec<f64> = (0..mesh.nodes())
                .map(|k| pulse(mesh.node_time(k)))
                .collect();
            (0..1000)
                .map(|i| {
                    let t = i as f64 / 1000.0;
                    let mut v = [0.0];
                    mesh.interpolate(&values, t, &mut v);
                    (v[0] - pulse(t)).abs()
                })
                .fold(0.0, f64::max)
        };
        assert!(
            error(&adapted) < 0.2 * error(&uniform),
            "{} vs {}",
            error(&adapted),
            error(&uniform)
        );
        // transfer interpolates: onto the same mesh it is the identity
        let same = uniform.transfer(&profile, 1, &uniform);
        for (a, b) in same.iter().zip(&profile) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn bad_meshes_are_refused_with_what_is_wrong() {
        assert_eq!(
            CollocationMesh::uniform(1, 4).unwrap_err(),
            MeshError::TooFewIntervals(1)
        );
        assert_eq!(
            CollocationMesh::uniform(4, 8).unwrap_err(),
            MeshError::Degree(8)
        );
        assert_eq!(
            CollocationMesh::new(vec![0.0, 0.6, 0.4, 1.0], 3).unwrap_err(),
            MeshError::Breakpoints {
                index: 2,
                value: 0.4
            }
        );
        assert_eq!(
            CollocationMesh::new(vec![0.0, 0.5, 0.9], 3).unwrap_err(),
            MeshError::Breakpoints {
                index: 2,
                value: 0.9
            }
        );
    }
}
