//! A ring of diffusively coupled Stuart-Landau oscillators: the shared large test model.
//!
//! ```text
//! W_k' = W_k - (1 + i c2) |W_k|^2 W_k + (d_re + i d_im) (W_{k+1} - 2 W_k + W_{k-1})
//! ```
//!
//! on n units with periodic neighbours. It is a finite-difference complex Ginzburg-Landau
//! equation, symmetric under the ring's translations Z_n, its reflection (with them D_n) and
//! the phase rotation, and it has exact solutions to test against:
//!
//! - plane waves W_k = A e^{i q theta k}, theta = 2 pi / n, with A^2 = 1 + d_re kappa_q and
//!   frequency omega = -c2 A^2 + d_im kappa_q, where kappa_q = -4 sin^2(pi q / n) is the
//!   eigenvalue of the discrete Laplacian on mode q; q = 0 is the uniform state;
//! - the spectrum of the uniform state W = 1 in its co-rotating frame (omega = -c2): for each
//!   mode q the eigenvalues of [[-2 + kappa_q d_re, -kappa_q d_im], [-2 c2 + kappa_q d_im,
//!   kappa_q d_re]] (see [`StuartLandauRing::uniform_state_spectrum`]).
//!
//! Its J(x)v is analytic, and its preconditioner inverts the diffusion operator by FFT:
//! P = (D Laplacian - shift - 1)^-1, the linear part with the local terms replaced by -1.

use std::sync::Arc;

use nalgebra::Complex;
use rustfft::{Fft, FftPlanner};

use crate::linalg::Preconditioner;
use crate::model::{FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField};
use crate::symmetry::{GroupFactor, Lattice, SymmetryGroup};

/// The diffusively coupled Stuart-Landau ring; parameters `c2`, `d_re`, `d_im`.
pub struct StuartLandauRing {
    units: usize,
    info: ModelInfo,
    layout: StateLayout,
    symmetry: SymmetryGroup,
    parameters: Vec<ParameterSpec>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl StuartLandauRing {
    /// A ring of `units` oscillators (at least 3).
    pub fn new(units: usize) -> Self {
        assert!(units >= 3, "a ring needs at least 3 units");
        let layout = StateLayout::complex_units(units, "W");
        let lattice = Lattice::ring(units);
        let symmetry = SymmetryGroup::new(
            layout.clone(),
            vec![
                GroupFactor::LatticeTranslations(lattice.clone()),
                GroupFactor::LatticeReflections(lattice),
                GroupFactor::PhaseRotation,
            ],
        );
        let mut planner = FftPlanner::new();
        Self {
            units,
            info: ModelInfo {
                name: "stuart-landau-ring".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: "Stuart-Landau oscillators on a ring with nearest-neighbour \
                              diffusive coupling (a test model)"
                    .into(),
            },
            layout,
            symmetry,
            parameters: vec![
                ParameterSpec::new("c2", 1.0, "nonlinear frequency shift"),
                ParameterSpec::new("d_re", 1.0, "real part of the diffusive coupling"),
                ParameterSpec::new("d_im", 0.0, "imaginary part of the diffusive coupling"),
            ],
            forward: planner.plan_fft_forward(units),
            inverse: planner.plan_fft_inverse(units),
        }
    }

    /// kappa_q = -4 sin^2(pi q / n), the discrete Laplacian's eigenvalue on mode q.
    pub fn laplacian_eigenvalue(&self, q: usize) -> f64 {
        let s = (std::f64::consts::PI * q as f64 / self.units as f64).sin();
        -4.0 * s * s
    }

    /// The plane wave of wavenumber index q at parameters p (A^2 = 1 + d_re kappa_q must be
    /// positive), with its rotation frequency.
    pub fn plane_wave(&self, q: usize, p: &[f64]) -> (Vec<f64>, f64) {
        let (c2, d_re, d_im) = (p[0], p[1], p[2]);
        let kappa = self.laplacian_eigenvalue(q);
        let amplitude_squared = 1.0 + d_re * kappa;
        assert!(amplitude_squared > 0.0, "no plane wave of index {q} here");
        let a = amplitude_squared.sqrt();
        let theta = std::f64::consts::TAU * q as f64 / self.units as f64;
        let x = (0..self.units)
            .flat_map(|k| {
                let (s, c) = (theta * k as f64).sin_cos();
                [a * c, a * s]
            })
            .collect();
        (x, -c2 * amplitude_squared + d_im * kappa)
    }

    /// Every eigenvalue of the uniform state W = 1 in its co-rotating frame, two per mode q.
    pub fn uniform_state_spectrum(&self, p: &[f64]) -> Vec<Complex<f64>> {
        let (c2, d_re, d_im) = (p[0], p[1], p[2]);
        (0..self.units)
            .flat_map(|q| {
                let kappa = self.laplacian_eigenvalue(q);
                let (a, b) = (-2.0 + kappa * d_re, -kappa * d_im);
                let (c, d) = (-2.0 * c2 + kappa * d_im, kappa * d_re);
                let half_trace = Complex::new((a + d) / 2.0, 0.0);
                let root = (half_trace * half_trace - Complex::new(a * d - b * c, 0.0)).sqrt();
                [half_trace + root, half_trace - root]
            })
            .collect()
    }

    fn coupling(&self, p: &[f64]) -> Complex<f64> {
        Complex::new(p[1], p[2])
    }
}

fn complex(x: &[f64], k: usize) -> Complex<f64> {
    Complex::new(x[2 * k], x[2 * k + 1])
}

fn store(out: &mut [f64], k: usize, z: Complex<f64>) {
    out[2 * k] = z.re;
    out[2 * k + 1] = z.im;
}

impl VectorField for StuartLandauRing {
    fn dimension(&self) -> usize {
        2 * self.units
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let n = self.units;
        let nonlinear = Complex::new(1.0, p[0]);
        let d = self.coupling(p);
        for k in 0..n {
            let w = complex(x, k);
            let laplacian = complex(x, (k + 1) % n) - 2.0 * w + complex(x, (k + n - 1) % n);
            store(dx, k, w - nonlinear * w.norm_sqr() * w + d * laplacian);
        }
        Ok(())
    }

    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        let n = self.units;
        let nonlinear = Complex::new(1.0, p[0]);
        let d = self.coupling(p);
        for k in 0..n {
            let (w, dw) = (complex(x, k), complex(v, k));
            // d(|W|^2 W) = 2 |W|^2 dW + W^2 conj(dW)
            let cubic = 2.0 * w.norm_sqr() * dw + w * w * dw.conj();
            let laplacian = complex(v, (k + 1) % n) - 2.0 * dw + complex(v, (k + n - 1) % n);
            store(out, k, dw - nonlinear * cubic + d * laplacian);
        }
        Ok(())
    }

    fn has_analytic_jacobian_vector_product(&self) -> bool {
        true
    }

    fn preconditioner(
        &self,
        _x: &[f64],
        p: &[f64],
        shift: Complex<f64>,
    ) -> Option<Box<dyn Preconditioner + '_>> {
        let d = self.coupling(p);
        let inverse_symbol = (0..self.units)
            .map(|q| (d * self.laplacian_eigenvalue(q) - shift - 1.0).inv())
            .collect();
        Some(Box::new(DiffusionInverse {
            ring: self,
            inverse_symbol,
        }))
    }
}

/// (D Laplacian - shift - 1)^-1 by FFT: diagonal on the ring's Fourier modes.
struct DiffusionInverse<'a> {
    ring: &'a StuartLandauRing,
    inverse_symbol: Vec<Complex<f64>>,
}

impl Preconditioner for DiffusionInverse<'_> {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        let n = self.ring.units;
        let mut buffer: Vec<Complex<f64>> = (0..n).map(|k| complex(r, k)).collect();
        self.ring.forward.process(&mut buffer);
        for (b, s) in buffer.iter_mut().zip(&self.inverse_symbol) {
            *b *= s / n as f64;
        }
        self.ring.inverse.process(&mut buffer);
        for (k, z) in buffer.into_iter().enumerate() {
            store(out, k, z);
        }
    }
}

impl Model for StuartLandauRing {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn layout(&self) -> &StateLayout {
        &self.layout
    }
    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }
}
