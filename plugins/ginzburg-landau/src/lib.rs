//! The globally coupled complex Ginzburg-Landau equation on a periodic domain [0, L)^D,
//! D = 1 or 2 (Kemeth, Haugland and Krischer 2019, last section; Battogtokh and Mikhailov
//! 1996):
//!
//! ```text
//! dW/dt = W - (1 + i c2) |W|^2 W + d Lap(W) + (alpha + i beta) (<W> - W),   d = d_re + i d_im,
//! ```
//!
//! with `<W>` the spatial mean of W. With `coupling = "integral"` the global term is the
//! paper's (alpha + i beta)(integral of W dx - W) = (alpha + i beta)(L^D `<W>` - W), which is the
//! same when the domain has measure L^D = 1.
//!
//! **Discretisation.** Pseudo-spectral on n points per axis: W is stored at the grid points,
//! the Laplacian and the global coupling act in Fourier space, where both are diagonal, and
//! the cubic term acts point by point. The linear symbol of Fourier mode k is
//!
//! ```text
//! Lambda_k = 1 - d |k|^2 - kappa            (k != 0),
//! Lambda_0 = 1 + kappa (mu - 1)             (mu = 1 for the mean, L^D for the integral),
//! ```
//!
//! kappa = alpha + i beta, so the field is semilinear, W' = F^-1 Lambda F W + N(W) with
//! N(W) = -(1 + i c2)|W|^2 W, and ETDRK4 integrates it with the stiff part exact.
//!
//! **State layout.** `x = [Re W_0, Im W_0, Re W_1, Im W_1, ...]`, one complex unit per grid
//! point, row-major (x fastest) in 2D.
//!
//! **Symmetry.** The phase rotation, the grid's translations and its reflections (with the
//! exchange of axes on the square in 2D): the discretisation keeps every one exactly.

pub mod analytic;

use clusterfold_framework::linalg::Preconditioner;
use clusterfold_framework::model::{
    ClusterGuess, Domain, FieldError, Model, ModelError, ModelInfo, ParameterSpec, SemilinearField,
    StateLayout, VectorField,
};
use clusterfold_framework::nalgebra::Complex;
use clusterfold_framework::plugin::{BuiltinModel, ModelSpec};
use clusterfold_framework::spectral::{load_pairs, store_pairs, PeriodicGrid};
use clusterfold_framework::symmetry::{GroupFactor, Lattice, Partition, SymmetryGroup};
use rayon::prelude::*;

/// Index of c2 in the parameter slice.
pub const C2: usize = 0;
/// Index of alpha in the parameter slice.
pub const ALPHA: usize = 1;
/// Index of beta in the parameter slice.
pub const BETA: usize = 2;
/// Index of d_re in the parameter slice.
pub const D_RE: usize = 3;
/// Index of d_im in the parameter slice.
pub const D_IM: usize = 4;

/// The most grid points a model may have (2^24: a 4096 x 4096 domain).
pub const MAX_POINTS: usize = 1 << 24;

/// What `clusterfold models` says about this model.
pub const DESCRIPTION: &str =
    "Globally coupled complex Ginzburg-Landau equation, pseudo-spectral on a periodic domain: \
     dW/dt = W - (1 + i c2)|W|^2 W + d Lap W + (alpha + i beta)(<W> - W), d = d_re + i d_im. \
     Options: dimension (1 or 2), points (per axis), length L, coupling (\"mean\" or \
     \"integral\"). State: (Re W, Im W) per grid point.";

const NAMED_STATES: [(&str, &str); 1] = [("uniform", "W = e^{-i c2 t} everywhere")];

/// How the global coupling is normalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GlobalCoupling {
    /// kappa (`<W>` - W), `<W>` the spatial mean (the default).
    Mean,
    /// kappa (integral of W dx - W) = kappa (L^D `<W>` - W), the paper's form.
    Integral,
}

/// The Ginzburg-Landau field on a periodic grid.
#[derive(Debug, Clone)]
pub struct GinzburgLandau {
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    grid: PeriodicGrid,
    symmetry: SymmetryGroup,
    coupling: GlobalCoupling,
}

impl GinzburgLandau {
    /// The model on `grid` with the given normalisation of the global coupling.
    pub fn new(grid: PeriodicGrid, coupling: GlobalCoupling) -> Self {
        let layout = StateLayout::complex_units(grid.len(), "W");
        let lattice = match grid.dimension() {
            1 => Lattice::ring(grid.points_per_axis()),
            _ => Lattice::torus(grid.points_per_axis(), grid.points_per_axis()),
        };
        let symmetry = SymmetryGroup::new(
            layout,
            vec![
                GroupFactor::LatticeTranslations(lattice.clone()),
                GroupFactor::LatticeReflections(lattice),
                GroupFactor::PhaseRotation,
            ],
        );
        Self {
            info: ModelInfo {
                name: "ginzburg-landau".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: DESCRIPTION.into(),
            },
            parameters: parameter_specs(),
            grid,
            symmetry,
            coupling,
        }
    }

    /// The model in `dimension` (1 or 2) on n = `points` per axis, domain length `length`,
    /// with the mean-field coupling.
    pub fn on_grid(
        dimension: usize,
        points: usize,
        length: f64,
    ) -> Result<Self, clusterfold_framework::spectral::GridError> {
        Ok(Self::new(
            PeriodicGrid::new(dimension, points, length)?,
            GlobalCoupling::Mean,
        ))
    }

    /// The grid.
    pub fn grid(&self) -> &PeriodicGrid {
        &self.grid
    }

    /// The normalisation of the global coupling.
    pub fn coupling(&self) -> GlobalCoupling {
        self.coupling
    }

    /// The linear symbol Lambda_k = local - d |k|^2 of the modes k != 0 as (local, d), and
    /// Lambda_0 (see the crate docs).
    fn symbol_parts(&self, p: &[f64]) -> (Complex<f64>, Complex<f64>, Complex<f64>) {
        let d = Complex::new(p[D_RE], p[D_IM]);
        let kappa = Complex::new(p[ALPHA], p[BETA]);
        let measure = match self.coupling {
            GlobalCoupling::Mean => 1.0,
            GlobalCoupling::Integral => self.grid.length().powi(self.grid.dimension() as i32),
        };
        let one = Complex::new(1.0, 0.0);
        (one - kappa, d, one + kappa * (measure - 1.0))
    }

    /// The linear symbol Lambda of every Fourier mode at parameters p.
    fn symbol(&self, p: &[f64], out: &mut [Complex<f64>]) {
        let (local, d, zero_mode) = self.symbol_parts(p);
        for (entry, &k2) in out.iter_mut().zip(self.grid.squared_wavenumbers()) {
            *entry = local - d * k2;
        }
        out[0] = zero_mode;
    }

    /// out = F^-1 Lambda F v: the linear part applied to v.
    fn apply_linear(&self, v: &[f64], p: &[f64], out: &mut [f64]) {
        let mut buffer = self.grid.buffer();
        load_pairs(v, &mut buffer);
        self.grid.forward(&mut buffer);
        let (local, d, zero_mode) = self.symbol_parts(p);
        buffer[0] *= zero_mode;
        for (z, &k2) in buffer
            .iter_mut()
            .zip(self.grid.squared_wavenumbers())
            .skip(1)
        {
            *z *= local - d * k2;
        }
        self.grid.inverse(&mut buffer);
        store_pairs(&buffer, out);
    }
}

/// The declared parameters, in slice order (c2, alpha, beta, d_re, d_im).
pub fn parameter_specs() -> Vec<ParameterSpec> {
    vec![
        ParameterSpec::new("c2", 2.0, "shear (nonlinear frequency shift) c2"),
        ParameterSpec::new("alpha", 1.12, "real part of the global coupling kappa"),
        ParameterSpec::new("beta", -1.6, "imaginary part of the global coupling kappa"),
        ParameterSpec::new("d_re", 1e-4, "real part of the diffusion constant d"),
        ParameterSpec::new("d_im", 0.0, "imaginary part of the diffusion constant d"),
    ]
}

/// Grids of at least this many points run their point-wise loops in parallel.
const PARALLEL_FROM: usize = 16384;

/// out = N(x) = -(1 + i c2)|W|^2 W per grid point, added to `out` when `add`.
#[inline]
fn cubic(x: &[f64], c2: f64, out: &mut [f64], add: bool) {
    let cubic_chunk = |(x, out): (&[f64], &mut [f64])| {
        for (w, o) in x.chunks_exact(2).zip(out.chunks_exact_mut(2)) {
            let (u, v) = (w[0], w[1]);
            let r2 = u * u + v * v;
            // -(1 + i c2) r2 (u + i v) = r2 (-u + c2 v) + i r2 (-v - c2 u)
            let (re, im) = (r2 * (c2 * v - u), -r2 * (v + c2 * u));
            if add {
                o[0] += re;
                o[1] += im;
            } else {
                o[0] = re;
                o[1] = im;
            }
        }
    };
    if x.len() >= 2 * PARALLEL_FROM {
        x.par_chunks(8192)
            .zip(out.par_chunks_mut(8192))
            .for_each(cubic_chunk);
    } else {
        cubic_chunk((x, out));
    }
}

impl VectorField for GinzburgLandau {
    fn dimension(&self) -> usize {
        2 * self.grid.len()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.apply_linear(x, p, dx);
        cubic(x, p[C2], dx, true);
        Ok(())
    }

    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.apply_linear(v, p, out);
        let nonlinear = Complex::new(1.0, p[C2]);
        for ((w, dw), o) in x
            .chunks_exact(2)
            .zip(v.chunks_exact(2))
            .zip(out.chunks_exact_mut(2))
        {
            let (w, dw) = (Complex::new(w[0], w[1]), Complex::new(dw[0], dw[1]));
            // d(|W|^2 W) = 2 |W|^2 dW + W^2 conj(dW)
            let term = -nonlinear * (2.0 * w.norm_sqr() * dw + w * w * dw.conj());
            o[0] += term.re;
            o[1] += term.im;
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
        // The stiff part, diffusion, with the local terms replaced by -1: (-d |k|^2 - 1 -
        // shift)^-1 on each Fourier mode, never singular for d_re >= 0 and Re shift > -1.
        let d = Complex::new(p[D_RE], p[D_IM]);
        let inverse_symbol = self
            .grid
            .squared_wavenumbers()
            .iter()
            .map(|&k2| (-d * k2 - 1.0 - shift).inv())
            .collect();
        Some(Box::new(DiffusionInverse {
            grid: &self.grid,
            inverse_symbol,
        }))
    }

    fn semilinear(&self) -> Option<&dyn SemilinearField> {
        Some(self)
    }
}

impl SemilinearField for GinzburgLandau {
    fn spectral_size(&self) -> usize {
        self.grid.len()
    }

    fn linear_diagonal(&self, p: &[f64], diagonal: &mut [Complex<f64>]) -> Result<(), FieldError> {
        self.symbol(p, diagonal);
        Ok(())
    }

    fn forward_transform(
        &self,
        x: &[f64],
        spectrum: &mut [Complex<f64>],
    ) -> Result<(), FieldError> {
        load_pairs(x, spectrum);
        self.grid.forward(spectrum);
        Ok(())
    }

    fn inverse_transform(
        &self,
        spectrum: &mut [Complex<f64>],
        x: &mut [f64],
    ) -> Result<(), FieldError> {
        self.grid.inverse(spectrum);
        store_pairs(spectrum, x);
        Ok(())
    }

    fn nonlinear(&self, x: &[f64], p: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        cubic(x, p[C2], out, false);
        Ok(())
    }

    /// The default's passes fused: the cubic acts on the complex values in place, inside the
    /// grid's fused transform pair, with the default's arithmetic, so the bits are the same.
    fn nonlinear_transform(
        &self,
        stage: &[Complex<f64>],
        p: &[f64],
        out: &mut [Complex<f64>],
        _grid: &mut [f64],
        _values: &mut [f64],
    ) -> Result<(), FieldError> {
        self.cubic_through_grid(stage, p[C2], out, None);
        Ok(())
    }

    /// Fused as `nonlinear_transform` is, keeping the grid values on the way.
    fn nonlinear_transform_keeping_state(
        &self,
        stage: &[Complex<f64>],
        p: &[f64],
        out: &mut [Complex<f64>],
        x: &mut [f64],
        _values: &mut [f64],
    ) -> Result<(), FieldError> {
        self.cubic_through_grid(stage, p[C2], out, Some(x));
        Ok(())
    }
}

impl GinzburgLandau {
    /// out = F N(F^-1 stage) for the cubic N of `cubic`, computed on the complex values in
    /// place; with `keep`, the grid values F^-1 stage are written there too.
    fn cubic_through_grid(
        &self,
        stage: &[Complex<f64>],
        c2: f64,
        out: &mut [Complex<f64>],
        keep: Option<&mut [f64]>,
    ) {
        out.copy_from_slice(stage);
        let apply = |chunk: &mut [Complex<f64>]| {
            for w in chunk {
                let (u, v) = (w.re, w.im);
                let r2 = u * u + v * v;
                *w = Complex::new(r2 * (c2 * v - u), -r2 * (v + c2 * u));
            }
        };
        // In 2D the grid hands over a few rows at a time; a long 1D grid comes whole.
        let map = |piece: &mut [Complex<f64>]| {
            if piece.len() >= PARALLEL_FROM {
                piece.par_chunks_mut(4096).for_each(apply);
            } else {
                apply(piece);
            }
        };
        match keep {
            Some(x) => self.grid.through_grid_keeping(out, x, map),
            None => self.grid.through_grid(out, map),
        }
    }
}

/// (-d |k|^2 - 1 - shift)^-1, diagonal in Fourier space.
struct DiffusionInverse<'a> {
    grid: &'a PeriodicGrid,
    inverse_symbol: Vec<Complex<f64>>,
}

impl Preconditioner for DiffusionInverse<'_> {
    fn apply(&self, r: &[f64], out: &mut [f64]) {
        let mut buffer = self.grid.buffer();
        load_pairs(r, &mut buffer);
        self.grid.forward(&mut buffer);
        for (z, s) in buffer.iter_mut().zip(&self.inverse_symbol) {
            *z *= s;
        }
        self.grid.inverse(&mut buffer);
        store_pairs(&buffer, out);
    }
}

impl Model for GinzburgLandau {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }

    fn domain(&self) -> Option<Domain> {
        Some(Domain {
            shape: self.grid.shape(),
            length: self.grid.length(),
        })
    }

    fn named_states(&self) -> Vec<(String, String)> {
        NAMED_STATES
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        match name {
            "uniform" => Ok(ClusterGuess {
                partition: Partition::synchronized(self.grid.len()),
                clusters: vec![1.0, 0.0],
                frequency: Some(-p[C2]),
            }),
            _ => Err(ModelError::UnknownState {
                name: name.to_string(),
                known: self.named_states().into_iter().map(|(n, _)| n).collect(),
            }),
        }
    }
}

/// The model a config describes: `options = { dimension, points, length, coupling }`.
pub fn from_spec(spec: &ModelSpec) -> Result<GinzburgLandau, ModelError> {
    spec.reject_options_except(&["dimension", "points", "length", "coupling"])?;
    if let Some(units) = spec.units {
        return Err(ModelError::InvalidOption {
            key: "units".into(),
            message: format!(
                "this model is a field on a grid: set `options.points` (per axis) instead of \
                 `units` (got {units})"
            ),
        });
    }
    let dimension = spec.integer_option("dimension", 1, 1, 2)?;
    let max_per_axis = if dimension == 1 { MAX_POINTS } else { 4096 };
    let default_points = if dimension == 1 { 256 } else { 64 };
    let points = spec.integer_option("points", default_points, 2, max_per_axis)?;
    let length = spec.positive_option("length", 1.0)?;
    let coupling = match spec.choice_option("coupling", &["mean", "integral"])? {
        "mean" => GlobalCoupling::Mean,
        _ => GlobalCoupling::Integral,
    };
    let grid = PeriodicGrid::new(dimension, points, length).map_err(|error| {
        ModelError::InvalidOption {
            key: "options".into(),
            message: error.to_string(),
        }
    })?;
    Ok(GinzburgLandau::new(grid, coupling))
}

/// The registry entry of this model: `[model] plugin = "ginzburg-landau"`.
pub fn factory() -> BuiltinModel {
    BuiltinModel {
        name: "ginzburg-landau",
        version: env!("CARGO_PKG_VERSION"),
        description: DESCRIPTION,
        parameters: parameter_specs,
        create: |spec| Ok(Box::new(from_spec(spec)?)),
    }
}
