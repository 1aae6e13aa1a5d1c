//! ETDRK4: the fourth-order exponential time-differencing Runge-Kutta method of Cox and
//! Matthews (2002), with the coefficients evaluated by contour integrals as Kassam and
//! Trefethen (2005) propose.
//!
//! For a semilinear field written in spectral coefficients, v' = Lambda v + N_hat(v) with
//! Lambda diagonal ([`SemilinearField`]), one step of size h is, entry by entry,
//!
//! ```text
//! a = E2 v + Q N(v)
//! b = E2 v + Q N(a)
//! c = E2 a + Q (2 N(b) - N(v))
//! v <- E v + f1 N(v) + 2 f2 (N(a) + N(b)) + f3 N(c)
//! ```
//!
//! with z = h Lambda, E = e^z, E2 = e^{z/2}, Q = h (e^{z/2} - 1) / z and
//!
//! ```text
//! f1 = h (-4 - z + e^z (4 - 3 z + z^2)) / z^3
//! f2 = h ( 2 + z + e^z (z - 2)) / z^3
//! f3 = h (-4 - 3 z - z^2 + e^z (4 - z)) / z^3.
//! ```
//!
//! These quotients lose every digit to cancellation as z -> 0. Each is analytic, so its value
//! at z is the mean of its values on a circle around z (the mean value property); the circle
//! of radius 1 keeps every evaluation point at distance 1 from the cancellation at 0. Kassam
//! and Trefethen use half a circle and take real parts, which is right only for real Lambda;
//! here Lambda is complex (dispersion, the imaginary part of the coupling), so the whole
//! circle is used, with [`CONTOUR_POINTS`] points (the trapezoidal rule on a circle converges
//! geometrically for these entire functions).
//!
//! The linear part is exact, so the step is limited by the nonlinearity's time scale, not by
//! the stiffness of diffusion. Dense output is the cubic Hermite interpolant in spectral
//! space, from the values and derivatives Lambda v + N(v) at both ends of the step, which
//! the method has computed anyway.

use std::collections::HashMap;
use std::sync::Mutex;

use nalgebra::Complex;
use rayon::prelude::*;

use super::{check_dimension, check_step, Counters, IntegrationError, Integrator, Stepper};
use crate::model::{SemilinearField, VectorField};

/// Points on the contour around each z = h Lambda_k.
pub const CONTOUR_POINTS: usize = 64;

/// Spectral sizes from which the coefficients are computed in parallel.
const PARALLEL_FROM: usize = 4096;

/// ETDRK4 with fixed step `dt`, for fields that declare a [`SemilinearField`] split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Etdrk4 {
    /// Step size.
    pub dt: f64,
}

impl Etdrk4 {
    /// ETDRK4 with step `dt`.
    pub fn new(dt: f64) -> Self {
        Self { dt }
    }
}

/// The coefficients E, E2, Q, f1, f2, f3 of one step size, one entry per spectral mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficients {
    /// e^{h Lambda}.
    pub e: Vec<Complex<f64>>,
    /// e^{h Lambda / 2}.
    pub e_half: Vec<Complex<f64>>,
    /// h (e^{z/2} - 1) / z.
    pub q: Vec<Complex<f64>>,
    /// h (-4 - z + e^z (4 - 3 z + z^2)) / z^3.
    pub f1: Vec<Complex<f64>>,
    /// h (2 + z + e^z (z - 2)) / z^3.
    pub f2: Vec<Complex<f64>>,
    /// h (-4 - 3 z - z^2 + e^z (4 - z)) / z^3.
    pub f3: Vec<Complex<f64>>,
}

impl Coefficients {
    /// The coefficients of step `h` for the diagonal `lambda`.
    ///
    /// Modes with the same lambda share their coefficients (wavenumbers k and -k, and in 2D
    /// every mode of the same |k|^2), so each distinct value is computed once: the same bits
    /// as computing every mode, for about an eighth of the contour sums on a square grid.
    pub fn new(lambda: &[Complex<f64>], h: f64) -> Self {
        let mut distinct: Vec<Complex<f64>> = Vec::new();
        let mut index_of: HashMap<(u64, u64), usize> = HashMap::new();
        let slots: Vec<usize> = lambda
            .iter()
            .map(|l| {
                *index_of
                    .entry((l.re.to_bits(), l.im.to_bits()))
                    .or_insert_with(|| {
                        distinct.push(*l);
                        distinct.len() - 1
                    })
            })
            .collect();
        let nodes = contour_nodes();
        let entry = |&l: &Complex<f64>| mode_coefficients(h * l, h, &nodes);
        let entries: Vec<[Complex<f64>; 6]> = if distinct.len() >= PARALLEL_FROM {
            distinct.par_iter().map(entry).collect()
        } else {
            distinct.iter().map(entry).collect()
        };
        let column = |i: usize| slots.iter().map(|&s| entries[s][i]).collect();
        Self {
            e: column(0),
            e_half: column(1),
            q: column(2),
            f1: column(3),
            f2: column(4),
            f3: column(5),
        }
    }
}

/// The contour's points on the unit circle, e^{i 2 pi (j + 1/2) / M}, j = 0..M.
fn contour_nodes() -> [Complex<f64>; CONTOUR_POINTS] {
    std::array::from_fn(|j| {
        let angle = std::f64::consts::TAU * (j as f64 + 0.5) / CONTOUR_POINTS as f64;
        Complex::from_polar(1.0, angle)
    })
}

/// [E, E2, Q, f1, f2, f3] at z = h lambda, the quotients by the contour mean over `nodes`
/// (from [`contour_nodes`]).
fn mode_coefficients(
    z: Complex<f64>,
    h: f64,
    nodes: &[Complex<f64>; CONTOUR_POINTS],
) -> [Complex<f64>; 6] {
    let zero = Complex::new(0.0, 0.0);
    let (mut q, mut f1, mut f2, mut f3) = (zero, zero, zero, zero);
    for node in nodes {
        let w = z + node;
        let (ew, ew_half) = (w.exp(), (w * 0.5).exp());
        let w3 = w * w * w;
        q += (ew_half - 1.0) / w;
        f1 += (-4.0 - w + ew * (4.0 - 3.0 * w + w * w)) / w3;
        f2 += (2.0 + w + ew * (w - 2.0)) / w3;
        f3 += (-4.0 - 3.0 * w - w * w + ew * (4.0 - w)) / w3;
    }
    let scale = h / CONTOUR_POINTS as f64;
    [
        z.exp(),
        (z * 0.5).exp(),
        q * scale,
        f1 * scale,
        f2 * scale,
        f3 * scale,
    ]
}

impl Integrator for Etdrk4 {
    fn name(&self) -> &'static str {
        "etdrk4"
    }

    fn stepper(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t0: f64,
        x0: &[f64],
    ) -> Result<Box<dyn Stepper>, IntegrationError> {
        check_step(self.dt)?;
        check_dimension(field, x0)?;
        let split = split_of(field)?;
        let m = split.spectral_size();
        if 2 * m != x0.len() {
            return Err(IntegrationError::DimensionMismatch {
                expected: 2 * m,
                found: x0.len(),
            });
        }
        let zero = Complex::new(0.0, 0.0);
        let mut diagonal = vec![zero; m];
        let at_start = |source| IntegrationError::Field { time: t0, source };
        split.linear_diagonal(p, &mut diagonal).map_err(at_start)?;
        let coefficients = Coefficients::new(&diagonal, self.dt);
        let mut stepper = Etdrk4Stepper {
            dt: self.dt,
            t0,
            index: 0,
            t: t0,
            t_previous: t0,
            p: p.to_vec(),
            diagonal,
            coefficients,
            v: vec![zero; m],
            v_previous: vec![zero; m],
            nv: vec![zero; m],
            nv_previous: vec![zero; m],
            stages: Stages::new(m),
            x: x0.to_vec(),
            interpolant: Mutex::new(vec![zero; m]),
            counters: Counters::default(),
        };
        split
            .forward_transform(x0, &mut stepper.v)
            .map_err(at_start)?;
        stepper.nonlinear_at_state(split, t0)?;
        stepper.v_previous.copy_from_slice(&stepper.v);
        stepper.nv_previous.copy_from_slice(&stepper.nv);
        Ok(Box::new(stepper))
    }
}

/// The stage buffers of one step: spectral stages and their nonlinear terms, and grid values.
struct Stages {
    a: Vec<Complex<f64>>,
    b: Vec<Complex<f64>>,
    c: Vec<Complex<f64>>,
    na: Vec<Complex<f64>>,
    nb: Vec<Complex<f64>>,
    nc: Vec<Complex<f64>>,
    grid: Vec<f64>,
    nonlinear: Vec<f64>,
}

impl Stages {
    fn new(m: usize) -> Self {
        let zero = vec![Complex::new(0.0, 0.0); m];
        Self {
            a: zero.clone(),
            b: zero.clone(),
            c: zero.clone(),
            na: zero.clone(),
            nb: zero.clone(),
            nc: zero,
            grid: vec![0.0; 2 * m],
            nonlinear: vec![0.0; 2 * m],
        }
    }
}

/// The field's semilinear split, or the error naming the methods that need none.
fn split_of(field: &dyn VectorField) -> Result<&dyn SemilinearField, IntegrationError> {
    field.semilinear().ok_or(IntegrationError::Unsupported {
        method: "etdrk4",
        reason: "the field declares no semilinear split x' = L x + N(x) with L diagonal \
                 in a spectral basis; use rk4, adams-bashforth-moulton or rosenbrock",
    })
}

/// Spectra of at least this many modes run their stage combinations in parallel.
const PARALLEL_STAGES_FROM: usize = 16384;

/// out[j] = value(j) for every mode j, in parallel chunks on large spectra (each entry is
/// computed the same way either way, so the result does not depend on the thread count).
fn fill(out: &mut [Complex<f64>], value: impl Fn(usize) -> Complex<f64> + Sync) {
    const CHUNK: usize = 4096;
    if out.len() >= PARALLEL_STAGES_FROM {
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                for (i, o) in chunk.iter_mut().enumerate() {
                    *o = value(c * CHUNK + i);
                }
            });
    } else {
        for (j, o) in out.iter_mut().enumerate() {
            *o = value(j);
        }
    }
}

/// out = N_hat(stage) = F N(F^-1 stage), through the grid buffers.
fn nonlinear_hat(
    split: &dyn SemilinearField,
    p: &[f64],
    t: f64,
    stage: &[Complex<f64>],
    buffers: (&mut [f64], &mut [f64]),
    out: &mut [Complex<f64>],
) -> Result<(), IntegrationError> {
    let (grid, values) = buffers;
    split
        .nonlinear_transform(stage, p, out, grid, values)
        .map_err(|source| IntegrationError::Field { time: t, source })
}

struct Etdrk4Stepper {
    dt: f64,
    t0: f64,
    index: u64,
    t: f64,
    t_previous: f64,
    /// The parameters `diagonal` and `coefficients` were computed for.
    p: Vec<f64>,
    diagonal: Vec<Complex<f64>>,
    coefficients: Coefficients,
    /// Spectral state at t and at the start of the last step.
    v: Vec<Complex<f64>>,
    v_previous: Vec<Complex<f64>>,
    /// N_hat(v) at t and at the start of the last step.
    nv: Vec<Complex<f64>>,
    nv_previous: Vec<Complex<f64>>,
    stages: Stages,
    /// Grid values of v.
    x: Vec<f64>,
    /// The spectral buffer of dense output (`interpolate` takes `&self`).
    interpolant: Mutex<Vec<Complex<f64>>>,
    counters: Counters,
}

impl Etdrk4Stepper {
    /// x <- F^-1 v and nv <- F N(x).
    fn nonlinear_at_state(
        &mut self,
        split: &dyn SemilinearField,
        t: f64,
    ) -> Result<(), IntegrationError> {
        split
            .nonlinear_transform_keeping_state(
                &self.v,
                &self.p,
                &mut self.nv,
                &mut self.x,
                &mut self.stages.nonlinear,
            )
            .map_err(|source| IntegrationError::Field { time: t, source })?;
        self.counters.evaluations += 1;
        Ok(())
    }
}

impl Stepper for Etdrk4Stepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError> {
        let split = split_of(field)?;
        if p != self.p.as_slice() {
            self.p.copy_from_slice(p);
            split
                .linear_diagonal(p, &mut self.diagonal)
                .map_err(|source| IntegrationError::Field {
                    time: self.t,
                    source,
                })?;
            self.coefficients = Coefficients::new(&self.diagonal, self.dt);
            // N(v) of the new parameters.
            self.nonlinear_at_state(split, self.t)?;
        }
        let regular = super::fixed_time(self.t0, self.index + 1, self.dt);
        let t_next = regular.min(t_max);
        let shortened;
        let k = if t_next == regular {
            &self.coefficients
        } else {
            shortened = Coefficients::new(&self.diagonal, t_next - self.t);
            &shortened
        };
        let t = self.t;
        let Stages {
            a,
            b,
            c,
            na,
            nb,
            nc,
            grid,
            nonlinear,
        } = &mut self.stages;
        let mut n_hat = |stage: &[Complex<f64>], out: &mut [Complex<f64>]| {
            nonlinear_hat(split, p, t, stage, (grid, nonlinear), out)
        };
        let (v, nv) = (&self.v, &self.nv);
        fill(a, |j| k.e_half[j] * v[j] + k.q[j] * nv[j]);
        n_hat(a, na)?;
        fill(b, |j| k.e_half[j] * v[j] + k.q[j] * na[j]);
        n_hat(b, nb)?;
        fill(c, |j| k.e_half[j] * a[j] + k.q[j] * (2.0 * nb[j] - nv[j]));
        n_hat(c, nc)?;
        std::mem::swap(&mut self.v, &mut self.v_previous);
        std::mem::swap(&mut self.nv, &mut self.nv_previous);
        let (v0, nv0) = (&self.v_previous, &self.nv_previous);
        let (na, nb, nc) = (&*na, &*nb, &*nc);
        fill(&mut self.v, |j| {
            k.e[j] * v0[j] + k.f1[j] * nv0[j] + 2.0 * k.f2[j] * (na[j] + nb[j]) + k.f3[j] * nc[j]
        });
        self.counters.evaluations += 3;
        self.nonlinear_at_state(split, t_next)?;
        if t_next == regular {
            self.index += 1;
        }
        self.t_previous = self.t;
        self.t = t_next;
        self.counters.steps += 1;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn previous_time(&self) -> f64 {
        self.t_previous
    }

    fn interpolate(
        &self,
        field: &dyn VectorField,
        _p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        let h = self.t - self.t_previous;
        if h == 0.0 || t == self.t {
            out.copy_from_slice(&self.x);
            return Ok(());
        }
        let split = split_of(field)?;
        // The Hermite basis of hermite.rs, applied to coefficients: v' = Lambda v + N_hat(v).
        let [h00, h10, h01, h11] = super::hermite::weights(self.t_previous, h, t);
        let mut c = self
            .interpolant
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        for j in 0..c.len() {
            let (v0, v1) = (self.v_previous[j], self.v[j]);
            let derivative0 = self.diagonal[j] * v0 + self.nv_previous[j];
            let derivative1 = self.diagonal[j] * v1 + self.nv[j];
            c[j] = h00 * v0 + h10 * derivative0 + h01 * v1 + h11 * derivative1;
        }
        split
            .inverse_transform(&mut c, out)
            .map_err(|source| IntegrationError::Field { time: t, source })
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quotients evaluated directly, where |z| is large enough for no cancellation.
    fn direct(z: Complex<f64>, h: f64) -> [Complex<f64>; 6] {
        let (e, z3) = (z.exp(), z * z * z);
        [
            e,
            (z * 0.5).exp(),
            h * ((z * 0.5).exp() - 1.0) / z,
            h * (-4.0 - z + e * (4.0 - 3.0 * z + z * z)) / z3,
            h * (2.0 + z + e * (z - 2.0)) / z3,
            h * (-4.0 - 3.0 * z - z * z + e * (4.0 - z)) / z3,
        ]
    }

    #[test]
    fn contour_coefficients_match_the_closed_forms_away_from_zero() {
        for z in [
            Complex::new(-3.0, 0.0),
            Complex::new(-2.5, 4.0),
            Complex::new(0.7, -1.9),
            Complex::new(-40.0, 15.0),
        ] {
            let (contour, exact) = (mode_coefficients(z, 0.1, &contour_nodes()), direct(z, 0.1));
            for (i, (a, b)) in contour.iter().zip(&exact).enumerate() {
                assert!(
                    (a - b).norm() <= 1e-13 * b.norm().max(1e-3),
                    "coefficient {i} at z = {z}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn modes_of_equal_lambda_share_coefficients_computed_as_for_each_alone() {
        let (a, b, c) = (
            Complex::new(-3.0, 1.0),
            Complex::new(-0.5, -2.0),
            Complex::new(0.0, 0.0),
        );
        let lambda = [a, b, a, c, b, a, Complex::new(-0.0, 0.0)];
        let h = 0.05;
        let all = Coefficients::new(&lambda, h);
        let columns = [&all.e, &all.e_half, &all.q, &all.f1, &all.f2, &all.f3];
        let same = |x: Complex<f64>, y: Complex<f64>| {
            x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits()
        };
        for (j, l) in lambda.iter().enumerate() {
            let alone = mode_coefficients(h * l, h, &contour_nodes());
            for (i, column) in columns.iter().enumerate() {
                assert_eq!(column.len(), lambda.len());
                assert!(
                    same(column[j], alone[i]),
                    "mode {j}, coefficient {i}: {} vs {}",
                    column[j],
                    alone[i]
                );
            }
        }
        // Different lambdas got different coefficients.
        assert!(!same(all.q[0], all.q[1]) && !same(all.q[1], all.q[3]));
    }

    #[test]
    fn at_zero_the_coefficients_are_the_rk4_weights() {
        // z -> 0: Q -> h/2, f1 -> h/6, f2 -> h/6, f3 -> h/6 (the classical RK4 weights).
        let [e, e_half, q, f1, f2, f3] =
            mode_coefficients(Complex::new(0.0, 0.0), 0.3, &contour_nodes());
        assert_eq!(
            (e, e_half),
            (Complex::new(1.0, 0.0), Complex::new(1.0, 0.0))
        );
        for (value, expected) in [(q, 0.15), (f1, 0.05), (f2, 0.05), (f3, 0.05)] {
            assert!(
                (value - Complex::new(expected, 0.0)).norm() < 1e-15,
                "{value} vs {expected}"
            );
        }
    }
}
