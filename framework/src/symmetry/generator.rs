//! Generators of the continuous symmetries: the tangent T x of a group orbit.
//!
//! A relative equilibrium moves along its group orbit, x(t) = exp(t sum_j omega_j T_j) x, and
//! is an equilibrium of f(x) - sum_j omega_j T_j x. Each continuous factor of a
//! [`SymmetryGroup`](super::SymmetryGroup) contributes one generator T_j and one neutral mode
//! T_j x of every relative equilibrium; a field on a periodic [`Domain`] adds one translation
//! generator per axis (see [`Generator::translations`]).

use std::sync::Arc;

use nalgebra::Complex;

use super::phase_rotation;
use super::GroupFactor;
use crate::model::{Domain, Model, StateLayout};
use crate::spectral::{GridError, PeriodicGrid};

/// One generator of a continuous symmetry.
#[derive(Debug, Clone, PartialEq)]
pub enum Generator {
    /// T W = i W on every complex coordinate: the phase rotation S^1.
    PhaseRotation,
    /// T W = -dW/dx_axis, the spectral derivative on a periodic grid: the generator of the
    /// translations W(x) -> W(x - s e_axis). A relative equilibrium with rate c along it
    /// drifts with velocity c along the axis (a travelling pattern); a standing one has c = 0.
    Translation(Translation),
}

/// The translation generator of one axis of a periodic grid (see [`Generator::Translation`]).
///
/// On a pseudo-spectral grid the discrete field commutes with the grid's shifts exactly and
/// with continuous (band-limited, Fourier-interpolated) shifts only up to aliasing of its
/// nonlinearity, so T x is a neutral mode of a resolved state to the size of its highest
/// Fourier modes. The Nyquist mode of an even grid has no derivative (its k is set to 0, so
/// T maps real fields to real fields).
#[derive(Debug, Clone)]
pub struct Translation {
    axis: usize,
    grid: Arc<PeriodicGrid>,
}

impl PartialEq for Translation {
    fn eq(&self, other: &Self) -> bool {
        self.axis == other.axis
            && self.grid.shape() == other.grid.shape()
            && self.grid.length() == other.grid.length()
    }
}

impl Translation {
    /// The axis (0 = x, 1 = y).
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// out = -d/dx_axis of every component of x, a state whose units are the grid's points
    /// (unit k is point k; components are taken in pairs as one complex field, an odd last
    /// one alone).
    fn apply(&self, layout: &StateLayout, x: &[f64], out: &mut [f64]) {
        let d = layout.unit_dimension;
        let n = self.grid.points_per_axis();
        let mut field = self.grid.buffer();
        let mut component = 0;
        while component < d {
            let paired = component + 1 < d;
            for (k, w) in field.iter_mut().enumerate() {
                let re = x[k * d + component];
                let im = if paired {
                    x[k * d + component + 1]
                } else {
                    0.0
                };
                *w = Complex::new(re, im);
            }
            self.grid.forward(&mut field);
            for (index, w) in field.iter_mut().enumerate() {
                // Spectral index of this axis: 1D j; 2D transposed storage j_x n + j_y.
                let j = match (self.grid.dimension(), self.axis) {
                    (1, _) => index,
                    (_, 0) => index / n,
                    _ => index % n,
                };
                let k = if 2 * j == n {
                    0.0
                } else {
                    self.grid.wavenumber(j)
                };
                // -d/dx multiplies mode k by -i k.
                *w *= Complex::new(0.0, -k);
            }
            self.grid.inverse(&mut field);
            for (k, w) in field.iter().enumerate() {
                out[k * d + component] = w.re;
                if paired {
                    out[k * d + component + 1] = w.im;
                }
            }
            component += if paired { 2 } else { 1 };
        }
    }
}

impl Generator {
    /// One translation generator per axis of a periodic `domain` whose grid points are the
    /// units of a state (as [`Model::domain`](crate::model::Model::domain) declares them).
    pub fn translations(domain: &Domain) -> Result<Vec<Generator>, GridError> {
        let points = domain.shape.first().copied().unwrap_or(0);
        if domain.shape.iter().any(|&n| n != points) {
            return Err(GridError::UnequalAxes(domain.shape.clone()));
        }
        let grid = Arc::new(PeriodicGrid::new(
            domain.dimension(),
            points,
            domain.length,
        )?);
        Ok((0..domain.dimension())
            .map(|axis| {
                Generator::Translation(Translation {
                    axis,
                    grid: Arc::clone(&grid),
                })
            })
            .collect())
    }

    /// Writes T x into `out` (T is linear, so this is also T applied to a direction).
    pub fn apply(&self, layout: &StateLayout, x: &[f64], out: &mut [f64]) {
        match self {
            Generator::PhaseRotation => phase_rotation::generator(layout, x, out),
            Generator::Translation(translation) => translation.apply(layout, x, out),
        }
    }

    /// The complex shift that -omega T is on the complex coordinates, when it is one: the
    /// phase rotation's co-rotating frame multiplies each W by -i omega. A preconditioner of
    /// J - omega T is then one of J - shift, see
    /// [`VectorField::preconditioner`](crate::model::VectorField::preconditioner). A
    /// translation is no such shift (it is diagonal in Fourier space, not on the grid).
    pub fn frame_shift(&self, omega: f64) -> Option<Complex<f64>> {
        match self {
            Generator::PhaseRotation => Some(Complex::new(0.0, omega)),
            Generator::Translation(_) => None,
        }
    }

    /// A short name for records and errors.
    pub fn name(&self) -> &'static str {
        match self {
            Generator::PhaseRotation => "phase rotation",
            Generator::Translation(t) if t.axis == 0 => "translation in x",
            Generator::Translation(_) => "translation in y",
        }
    }
}

/// The generators a relative equilibrium of `model` may move along: its group's continuous
/// factors ([`SymmetryGroup::generators`](super::SymmetryGroup::generators)) and, for a field
/// on a periodic [`Domain`] whose group contains the lattice translations, one
/// [`Generator::Translation`] per axis (declaring the domain says the units sample a continuum
/// whose translations the field commutes with, as a pseudo-spectral field does up to aliasing).
pub fn continuous_generators<M: Model + ?Sized>(model: &M) -> Result<Vec<Generator>, GridError> {
    let mut generators = model.symmetry().generators();
    let translates = model
        .symmetry()
        .factors()
        .iter()
        .any(|f| matches!(f, GroupFactor::LatticeTranslations(_)));
    if let (true, Some(domain)) = (translates, model.domain()) {
        generators.extend(Generator::translations(&domain)?);
    }
    Ok(generators)
}

/// Splits `generators` into those that move x (|T x| above `relative` |x|, so x has a
/// neutral mode along them) and those that fix it (x lies in their isotropy: a uniform field
/// is translation invariant, T x = 0, and freezing that generator would leave its phase
/// condition empty).
pub fn moving_generators(
    generators: Vec<Generator>,
    layout: &StateLayout,
    x: &[f64],
    relative: f64,
) -> (Vec<Generator>, Vec<Generator>) {
    let size = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut tangent = vec![0.0; x.len()];
    generators.into_iter().partition(|g| {
        g.apply(layout, x, &mut tangent);
        tangent.iter().map(|v| v * v).sum::<f64>().sqrt() > relative * size
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn layout(units: usize) -> StateLayout {
        StateLayout::complex_units(units, "W")
    }

    /// -d/dx of W = exp(i 3 2pi x / L) + 0.5 sin(2 2pi x / L) is exact on the grid.
    #[test]
    fn translation_is_the_spectral_derivative() {
        let (n, length) = (32, 2.5);
        let domain = Domain {
            shape: vec![n],
            length,
        };
        let t = Generator::translations(&domain).unwrap();
        assert_eq!(t.len(), 1);
        let q = TAU / length;
        let mut x = vec![0.0; 2 * n];
        let mut expected = vec![0.0; 2 * n];
        for k in 0..n {
            let s = k as f64 * length / n as f64;
            x[2 * k] = (3.0 * q * s).cos() + 0.5 * (2.0 * q * s).sin();
            x[2 * k + 1] = (3.0 * q * s).sin();
            expected[2 * k] = 3.0 * q * (3.0 * q * s).sin() - q * (2.0 * q * s).cos();
            expected[2 * k + 1] = -3.0 * q * (3.0 * q * s).cos();
        }
        let mut out = vec![0.0; 2 * n];
        t[0].apply(&layout(n), &x, &mut out);
        for (a, b) in out.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        assert_eq!(t[0].name(), "translation in x");
        assert_eq!(t[0].frame_shift(1.0), None);
    }

    /// Units of five real components (two pairs and one alone): each is differentiated as
    /// its own field.
    #[test]
    fn components_beyond_one_pair_are_differentiated_each() {
        let (n, length) = (16, 1.0);
        let t = Generator::translations(&Domain {
            shape: vec![n],
            length,
        })
        .unwrap();
        let q = TAU / length;
        let layout = StateLayout::real_units(n, &["a", "b", "c", "d", "e"]);
        let mut x = vec![0.0; 5 * n];
        let mut expected = vec![0.0; 5 * n];
        for k in 0..n {
            let s = k as f64 * length / n as f64;
            for c in 0..5 {
                // Component c is cos((c + 1) q s): its -d/dx is (c + 1) q sin((c + 1) q s).
                let m = (c + 1) as f64;
                x[5 * k + c] = (m * q * s).cos();
                expected[5 * k + c] = m * q * (m * q * s).sin();
            }
        }
        let mut out = vec![0.0; 5 * n];
        t[0].apply(&layout, &x, &mut out);
        for (a, b) in out.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-11, "{a} vs {b}");
        }
    }

    /// In 2D each axis differentiates along its own coordinate (x fastest on the grid), and
    /// the Nyquist mode is not differentiated.
    #[test]
    fn two_dimensional_axes_and_nyquist() {
        let (n, length) = (8, 1.0);
        let domain = Domain {
            shape: vec![n, n],
            length,
        };
        let t = Generator::translations(&domain).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[1].name(), "translation in y");
        let q = TAU / length;
        let mut x = vec![0.0; 2 * n * n];
        for iy in 0..n {
            for ix in 0..n {
                let (sx, sy) = (ix as f64 / n as f64, iy as f64 / n as f64);
                // cos(q x) sin(2 q y) + the Nyquist mode cos(pi n x / L) in the imaginary part.
                x[2 * (iy * n + ix)] = (q * sx).cos() * (2.0 * q * sy).sin();
                x[2 * (iy * n + ix) + 1] = (std::f64::consts::PI * ix as f64).cos();
            }
        }
        let mut dx = vec![0.0; x.len()];
        let mut dy = vec![0.0; x.len()];
        t[0].apply(&layout(n * n), &x, &mut dx);
        t[1].apply(&layout(n * n), &x, &mut dy);
        for iy in 0..n {
            for ix in 0..n {
                let (sx, sy) = (ix as f64 / n as f64, iy as f64 / n as f64);
                let k = 2 * (iy * n + ix);
                let want_x = q * (q * sx).sin() * (2.0 * q * sy).sin();
                let want_y = -2.0 * q * (q * sx).cos() * (2.0 * q * sy).cos();
                assert!((dx[k] - want_x).abs() < 1e-12);
                assert!((dy[k] - want_y).abs() < 1e-12);
                assert!(dx[k + 1].abs() < 1e-12 && dy[k + 1].abs() < 1e-12);
            }
        }
    }

    /// A uniform field is fixed by translations, moved by the phase rotation.
    #[test]
    fn a_uniform_field_moves_only_along_the_phase() {
        let n = 16;
        let generators = Generator::translations(&Domain {
            shape: vec![n],
            length: 1.0,
        })
        .unwrap()
        .into_iter()
        .chain([Generator::PhaseRotation])
        .collect::<Vec<_>>();
        let uniform: Vec<f64> = (0..n).flat_map(|_| [0.6, -0.2]).collect();
        let (moving, fixing) = moving_generators(generators.clone(), &layout(n), &uniform, 1e-10);
        assert_eq!(moving, vec![Generator::PhaseRotation]);
        assert_eq!(fixing.len(), 1);
        let wave: Vec<f64> = (0..n)
            .flat_map(|k| {
                let s = TAU * k as f64 / n as f64;
                [s.cos(), s.sin()]
            })
            .collect();
        let (moving, fixing) = moving_generators(generators.clone(), &layout(n), &wave, 1e-10);
        assert_eq!(moving.len(), 2);
        assert!(fixing.is_empty());
        // The threshold is relative to |x|: a field of amplitude 10 (|x| = 40) with a
        // modulation of 1e-4 has |T x| = 0.018, below 1e-3 |x| = 0.04: fixed by translations.
        let faint: Vec<f64> = (0..n)
            .flat_map(|k| {
                let s = TAU * k as f64 / n as f64;
                [10.0 * (1.0 + 1e-4 * s.cos()), 0.0]
            })
            .collect();
        let (moving, fixing) = moving_generators(generators, &layout(n), &faint, 1e-3);
        assert_eq!(moving, vec![Generator::PhaseRotation]);
        assert_eq!(fixing.len(), 1);
    }

    #[test]
    fn translations_compare_by_grid() {
        let a = Generator::translations(&Domain {
            shape: vec![16],
            length: 1.0,
        })
        .unwrap();
        let b = Generator::translations(&Domain {
            shape: vec![16],
            length: 1.0,
        })
        .unwrap();
        let c = Generator::translations(&Domain {
            shape: vec![16],
            length: 2.0,
        })
        .unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a[0], Generator::PhaseRotation);
    }
}
