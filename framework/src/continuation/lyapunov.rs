//! The first Lyapunov coefficient of a Hopf point.
//!
//! On the centre manifold of a Hopf point the normal form is z' = i kappa z + c_1 z |z|^2 + ...,
//! and l_1 = Re c_1 / kappa decides the bifurcation: l_1 < 0 supercritical (a stable cycle is
//! born), l_1 > 0 subcritical. Where l_1 changes sign along a Hopf curve lies a generalized Hopf
//! (Bautin) point. For x' = g(x) at an equilibrium with A = Dg, A q = i kappa q, A^T p = -i kappa p,
//! <q, q> = 1, <p, q> = 1 (<u, v> = conj(u)^T v), Kuznetsov's formula is
//!
//! ```text
//! l_1 = Re( <p, C(q, q, conj q)> - 2 <p, B(q, A^-1 B(q, conj q))>
//!           + <p, B(conj q, (2 i kappa - A)^-1 B(q, q))> ) / (2 kappa),
//! ```
//!
//! B and C the second and third derivatives of g, here by central differences along real
//! directions combined by polarization.
//!
//! A relative equilibrium is an equilibrium of the flow on a slice through it: with T y_0 the
//! group direction, g(y) = f(y) - omega(y) T y, omega(y) = <T y_0, f(y)> / <T y_0, T y>, keeps the
//! hyperplane <T y_0, y - y_0> = 0 invariant, and its Hopf points are those of the relative
//! equilibrium (the neutral exponent of T y is gone). The coefficient is computed for g in
//! coordinates on that hyperplane.

use nalgebra::{Complex, DMatrix, DVector};

use super::ClusterBranchProblem;
use crate::model::{FieldError, Model as _, VectorField as _};
use crate::symmetry::phase_rotation;

/// A vector field in slice coordinates around the point of a branch problem.
struct SlicedField<'p, 'a> {
    problem: &'p ClusterBranchProblem<'a>,
    p: Vec<f64>,
    y0: Vec<f64>,
    /// Orthonormal basis of the slice, one column per coordinate (the identity without the
    /// phase rotation).
    basis: DMatrix<f64>,
    /// T y_0, when the problem rotates.
    group: Option<Vec<f64>>,
}

impl SlicedField<'_, '_> {
    fn dimension(&self) -> usize {
        self.basis.ncols()
    }

    fn eval(&self, u: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        let field = self.problem.field();
        let n = self.y0.len();
        let mut y = self.y0.clone();
        for (c, &value) in u.iter().enumerate() {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi += self.basis[(i, c)] * value;
            }
        }
        let mut f = vec![0.0; n];
        field.eval(&y, &self.p, &mut f)?;
        if let Some(group) = &self.group {
            let mut tangent = vec![0.0; n];
            phase_rotation::generator(field.layout(), &y, &mut tangent);
            let along = |v: &[f64]| group.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            let omega = along(&f) / along(&tangent);
            for (fi, ti) in f.iter_mut().zip(&tangent) {
                *fi -= omega * ti;
            }
        }
        for (c, o) in out.iter_mut().enumerate() {
            *o = (0..n).map(|i| self.basis[(i, c)] * f[i]).sum();
        }
        Ok(())
    }

    fn at(&self, point: &[f64], h: f64, v: &[f64]) -> Result<Vec<f64>, FieldError> {
        let shifted: Vec<f64> = point.iter().zip(v).map(|(a, b)| a + h * b).collect();
        let mut out = vec![0.0; self.dimension()];
        self.eval(&shifted, &mut out)?;
        Ok(out)
    }

    /// B(v, v) ~ (g(h v) - 2 g(0) + g(-h v)) / h^2.
    fn second(&self, v: &[f64]) -> Result<Vec<f64>, FieldError> {
        let h = SECOND_STEP;
        let zero = vec![0.0; self.dimension()];
        let (plus, centre, minus) = (
            self.at(&zero, h, v)?,
            self.at(&zero, 0.0, v)?,
            self.at(&zero, -h, v)?,
        );
        Ok((0..plus.len())
            .map(|i| (plus[i] - 2.0 * centre[i] + minus[i]) / (h * h))
            .collect())
    }

    /// B(u, v) for real u, v by polarization: (B(u + v, u + v) - B(u - v, u - v)) / 4.
    fn bilinear(&self, u: &[f64], v: &[f64]) -> Result<Vec<f64>, FieldError> {
        let sum: Vec<f64> = u.iter().zip(v).map(|(a, b)| a + b).collect();
        let difference: Vec<f64> = u.iter().zip(v).map(|(a, b)| a - b).collect();
        let (s, d) = (self.second(&sum)?, self.second(&difference)?);
        Ok(s.iter().zip(&d).map(|(a, b)| (a - b) / 4.0).collect())
    }

    /// B(u, w) for complex u, w, from the four real parts.
    fn complex_bilinear(
        &self,
        u: &[Complex<f64>],
        w: &[Complex<f64>],
    ) -> Result<Vec<Complex<f64>>, FieldError> {
        let (ur, ui): (Vec<f64>, Vec<f64>) = u.iter().map(|z| (z.re, z.im)).unzip();
        let (wr, wi): (Vec<f64>, Vec<f64>) = w.iter().map(|z| (z.re, z.im)).unzip();
        let (rr, ii) = (self.bilinear(&ur, &wr)?, self.bilinear(&ui, &wi)?);
        let (ri, ir) = (self.bilinear(&ur, &wi)?, self.bilinear(&ui, &wr)?);
        Ok((0..rr.len())
            .map(|k| Complex::new(rr[k] - ii[k], ri[k] + ir[k]))
            .collect())
    }

    /// C(v, v, v) ~ (g(2 h v) - 2 g(h v) + 2 g(-h v) - g(-2 h v)) / (2 h^3).
    fn third(&self, v: &[f64]) -> Result<Vec<f64>, FieldError> {
        let h = THIRD_STEP;
        let zero = vec![0.0; self.dimension()];
        let (a, b) = (self.at(&zero, 2.0 * h, v)?, self.at(&zero, h, v)?);
        let (c, d) = (self.at(&zero, -h, v)?, self.at(&zero, -2.0 * h, v)?);
        Ok((0..a.len())
            .map(|i| (a[i] - 2.0 * b[i] + 2.0 * c[i] - d[i]) / (2.0 * h * h * h))
            .collect())
    }
}

/// Step of the second differences (rounding eps / h^2 ~ 2e-8, truncation h^2 ~ 1e-8).
const SECOND_STEP: f64 = 1e-4;
/// Step of the third differences (rounding eps / h^3 ~ 2e-7, truncation h^2 ~ 1e-6).
const THIRD_STEP: f64 = 1e-3;

/// The first Lyapunov coefficient of the Hopf point at z of `problem` (the branch's unknowns
/// (y, omega, lambda) there), and the Hopf frequency kappa. `None` if the linearization has no
/// pair of eigenvalues off the real axis or a solve fails.
pub(super) fn first_lyapunov_coefficient(
    problem: &ClusterBranchProblem<'_>,
    z: &[f64],
) -> Option<(f64, f64)> {
    let state = problem.state(z);
    let n = state.clusters.len();
    let group = state.frequency.map(|_| {
        let mut tangent = vec![0.0; n];
        phase_rotation::generator(problem.field().layout(), &state.clusters, &mut tangent);
        tangent
    });
    // The slice basis: the columns 2..n of the Householder reflector taking T y_0 to e_1.
    let basis = match &group {
        None => DMatrix::identity(n, n),
        Some(t) => {
            let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
            let mut w = DVector::from_column_slice(t);
            w[0] += if t[0] >= 0.0 { norm } else { -norm };
            let beta = 2.0 / w.norm_squared();
            let reflector = DMatrix::identity(n, n) - &w * w.transpose() * beta;
            reflector.columns(1, n - 1).into_owned()
        }
    };
    let sliced = SlicedField {
        problem,
        p: problem.parameters_at(z),
        y0: state.clusters.clone(),
        basis,
        group,
    };
    let m = sliced.dimension();
    let zero = vec![0.0; m];
    // A = Dg at the equilibrium, by central differences.
    let mut a = DMatrix::zeros(m, m);
    for j in 0..m {
        let mut e = vec![0.0; m];
        e[j] = 1.0;
        let h = 6.055_454_452_393_339_5e-6;
        let (plus, minus) = (
            sliced.at(&zero, h, &e).ok()?,
            sliced.at(&zero, -h, &e).ok()?,
        );
        for i in 0..m {
            a[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    let kappa = crate::linalg::eigenvalues(&a)
        .ok()?
        .iter()
        .filter(|v| v.im > 1e-8)
        .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))?
        .im;
    let complex = a.map(|v| Complex::new(v, 0.0));
    let shifted = &complex - DMatrix::identity(m, m) * Complex::new(0.0, kappa);
    // q and p: the right and left singular vectors of A - i kappa of the smallest singular value.
    let svd = shifted.svd(true, true);
    let smallest =
        (0..m).min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))?;
    let q: DVector<Complex<f64>> = svd.v_t.as_ref()?.row(smallest).adjoint();
    let mut p: DVector<Complex<f64>> = svd.u.as_ref()?.column(smallest).into_owned();
    let q = &q / Complex::new(q.norm(), 0.0);
    let pq = p.dotc(&q);
    p /= pq.conj();
    let q_bar = q.map(|z| z.conj());
    let (qv, qbv): (Vec<Complex<f64>>, Vec<Complex<f64>>) =
        (q.iter().copied().collect(), q_bar.iter().copied().collect());
    // B(q, conj q) is real; A^-1 of it.
    let b_q_qbar = sliced.complex_bilinear(&qv, &qbv).ok()?;
    let real: Vec<f64> = b_q_qbar.iter().map(|z| z.re).collect();
    let w1 = a.clone().lu().solve(&DVector::from_column_slice(&real))?;
    let w1: Vec<Complex<f64>> = w1.iter().map(|&v| Complex::new(v, 0.0)).collect();
    let b_q_q = sliced.complex_bilinear(&qv, &qv).ok()?;
    let resolvent = DMatrix::identity(m, m) * Complex::new(0.0, 2.0 * kappa) - &complex;
    let w2 = resolvent.lu().solve(&DVector::from_column_slice(&b_q_q))?;
    let w2: Vec<Complex<f64>> = w2.iter().copied().collect();
    // C(q, q, conj q) = C(a,a,a) + C(a,b,b) + i (C(a,a,b) + C(b,b,b)) for q = a + i b, the mixed
    // terms from the cubes along a + b and a - b.
    let (re, im): (Vec<f64>, Vec<f64>) = qv.iter().map(|z| (z.re, z.im)).unzip();
    let sum: Vec<f64> = re.iter().zip(&im).map(|(x, y)| x + y).collect();
    let difference: Vec<f64> = re.iter().zip(&im).map(|(x, y)| x - y).collect();
    let (aaa, bbb) = (sliced.third(&re).ok()?, sliced.third(&im).ok()?);
    let (plus, minus) = (sliced.third(&sum).ok()?, sliced.third(&difference).ok()?);
    let cubic: Vec<Complex<f64>> = (0..m)
        .map(|k| {
            let aab = (plus[k] - minus[k] - 2.0 * bbb[k]) / 6.0;
            let abb = (plus[k] + minus[k] - 2.0 * aaa[k]) / 6.0;
            Complex::new(aaa[k] + abb, aab + bbb[k])
        })
        .collect();
    let b1 = sliced.complex_bilinear(&qv, &w1).ok()?;
    let b2 = sliced.complex_bilinear(&qbv, &w2).ok()?;
    let value: Complex<f64> = (0..m)
        .map(|k| p[k].conj() * (cubic[k] - b1[k] * 2.0 + b2[k]))
        .sum();
    Some((value.re / (2.0 * kappa), kappa))
}
