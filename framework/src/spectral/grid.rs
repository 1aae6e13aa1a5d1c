//! The periodic grid of a pseudo-spectral discretisation and its Fourier transforms.

use std::f64::consts::TAU;
use std::sync::Arc;

use nalgebra::Complex;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};

use super::pairs::store_pairs;
use super::pool::{Buffer, BufferPool};

/// Grids of at least this many points transform their rows and columns in parallel.
const PARALLEL_FROM: usize = 128 * 128;

/// Rows per piece in the fused passes of [`PeriodicGrid::through_grid`]: 8 rows of 256 points
/// are 32 KiB, so a piece's gathered columns and the rows they become stay in a core's cache
/// between the passes.
const FUSED_ROWS: usize = 8;

/// A grid that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// Only one- and two-dimensional domains are supported.
    #[error("the domain must have dimension 1 or 2, got {0}")]
    Dimension(usize),
    /// Fewer than two points on an axis.
    #[error("a periodic grid needs at least 2 points per axis, got {0}")]
    Points(usize),
    /// The domain length is not positive and finite.
    #[error("the domain length must be positive and finite, got {0}")]
    Length(f64),
    /// The axes have different numbers of points (the grid has n on every axis).
    #[error("every axis of the grid must have the same number of points, got {0:?}")]
    UnequalAxes(Vec<usize>),
    /// More points than the address space holds.
    #[error("{points}^{dimension} grid points do not fit in memory")]
    TooLarge {
        /// Points per axis.
        points: usize,
        /// Spatial dimension.
        dimension: usize,
    },
}

/// The uniform grid on the periodic domain [0, L)^D (D = 1 or 2, n points per axis), with
/// FFT plans made once.
///
/// Points are stored row-major, x fastest: point (i_x, i_y) has index i_y n + i_x and
/// coordinates (i_x L / n, i_y L / n). In 1D the spectral index is the wavenumber index; in
/// 2D a transformed array is stored transposed, the coefficient of wavenumber indices
/// (j_x, j_y) at j_x n + j_y, which saves the two transposes per transform that restoring
/// the grid's layout would cost (the axes have the same n and L, so |k|^2 and the mean mode
/// at index 0 read the same either way). The wavenumber of index j on an axis is
/// k_j = 2 pi m / L with m = j for j < n/2 and m = j - n otherwise. [`forward`](Self::forward) is the unnormalised DFT,
/// [`inverse`](Self::inverse) its exact inverse (it divides by n^D).
#[derive(Clone)]
pub struct PeriodicGrid {
    points: usize,
    dimension: usize,
    length: f64,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    squared_wavenumbers: Vec<f64>,
    scratch: BufferPool,
    fields: BufferPool,
    /// Blocks of [`FUSED_ROWS`] rows (fewer when the grid has fewer), gathered columns.
    blocks: BufferPool,
}

impl std::fmt::Debug for PeriodicGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PeriodicGrid")
            .field("points", &self.points)
            .field("dimension", &self.dimension)
            .field("length", &self.length)
            .finish()
    }
}

impl PeriodicGrid {
    /// The grid of `points` per axis on [0, `length`)^`dimension`.
    pub fn new(dimension: usize, points: usize, length: f64) -> Result<Self, GridError> {
        if !(1..=2).contains(&dimension) {
            return Err(GridError::Dimension(dimension));
        }
        if points < 2 {
            return Err(GridError::Points(points));
        }
        if !(length.is_finite() && length > 0.0) {
            return Err(GridError::Length(length));
        }
        let total = points
            .checked_pow(dimension as u32)
            .filter(|&n| n.checked_mul(32).is_some())
            .ok_or(GridError::TooLarge { points, dimension })?;
        let mut planner = FftPlanner::new();
        let forward = planner.plan_fft_forward(points);
        let inverse = planner.plan_fft_inverse(points);
        let scratch_len = forward
            .get_inplace_scratch_len()
            .max(inverse.get_inplace_scratch_len())
            .max(forward.get_outofplace_scratch_len())
            .max(inverse.get_outofplace_scratch_len());
        let axis: Vec<f64> = (0..points)
            .map(|j| {
                let k = Self::axis_wavenumber(points, length, j);
                k * k
            })
            .collect();
        let squared_wavenumbers = match dimension {
            1 => axis,
            _ => (0..total)
                .map(|index| axis[index % points] + axis[index / points])
                .collect(),
        };
        Ok(Self {
            points,
            dimension,
            length,
            forward,
            inverse,
            squared_wavenumbers,
            scratch: BufferPool::new(scratch_len),
            fields: BufferPool::new(total),
            blocks: BufferPool::new(FUSED_ROWS.min(points) * points),
        })
    }

    fn axis_wavenumber(points: usize, length: f64, j: usize) -> f64 {
        let m = if 2 * j < points {
            j as f64
        } else {
            j as f64 - points as f64
        };
        TAU * m / length
    }

    /// Points per axis, n.
    pub fn points_per_axis(&self) -> usize {
        self.points
    }

    /// Spatial dimension D.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Domain length L (per axis).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Grid spacing L / n.
    pub fn spacing(&self) -> f64 {
        self.length / self.points as f64
    }

    /// Number of grid points, n^D.
    pub fn len(&self) -> usize {
        self.squared_wavenumbers.len()
    }

    /// Never true: a grid has at least two points.
    pub fn is_empty(&self) -> bool {
        self.squared_wavenumbers.is_empty()
    }

    /// The shape, n per axis.
    pub fn shape(&self) -> Vec<usize> {
        vec![self.points; self.dimension]
    }

    /// |k|^2 for every spectral index: the Laplacian is -|k|^2 on each Fourier mode.
    pub fn squared_wavenumbers(&self) -> &[f64] {
        &self.squared_wavenumbers
    }

    /// The wavenumber k_j = 2 pi m / L of spectral index `j` on one axis.
    pub fn wavenumber(&self, j: usize) -> f64 {
        Self::axis_wavenumber(self.points, self.length, j)
    }

    /// The coordinates of grid point `index` ((x, 0) in 1D).
    pub fn coordinates(&self, index: usize) -> (f64, f64) {
        let h = self.spacing();
        let (ix, iy) = (index % self.points, index / self.points);
        match self.dimension {
            1 => (index as f64 * h, 0.0),
            _ => (ix as f64 * h, iy as f64 * h),
        }
    }

    /// A buffer of one complex value per grid point, lent from the grid's pool: a field's
    /// evaluation uses it without allocating.
    pub fn buffer(&self) -> Buffer<'_> {
        self.fields.take()
    }

    /// data <- DFT(data), unnormalised: W_hat_k = sum_j W_j e^{-i k x_j}. In 2D the result
    /// is stored transposed (see the type's docs).
    pub fn forward(&self, data: &mut [Complex<f64>]) {
        assert_eq!(data.len(), self.len(), "array and grid differ in size");
        match self.dimension {
            1 => self
                .forward
                .process_with_scratch(data, &mut self.scratch.take()),
            _ => self.transform_2d(&self.forward, data, 1.0),
        }
    }

    /// data <- DFT^-1(data), with the factor 1 / n^D: the exact inverse of `forward`.
    pub fn inverse(&self, data: &mut [Complex<f64>]) {
        assert_eq!(data.len(), self.len(), "array and grid differ in size");
        let scale = 1.0 / data.len() as f64;
        match self.dimension {
            1 => {
                self.inverse
                    .process_with_scratch(data, &mut self.scratch.take());
                scale_all(data, scale);
            }
            _ => self.transform_2d(&self.inverse, data, scale),
        }
    }

    /// data <- F(map(F^-1 data)): the coefficients taken to the grid, the point-wise `map`
    /// applied to the grid values there, and the result transformed back. This is the
    /// pseudo-spectral evaluation of a local nonlinear term.
    ///
    /// `map` is handed the grid values in contiguous pieces (whole rows, in no set order) and
    /// must act on each value alone. The result is the same bits as `inverse`, `map` on the
    /// whole array, then `forward`. In 2D the array is crossed three times (eight when the three
    /// are done one after the other):
    /// the inverse's first row transforms; then, a few grid rows at a time while they are in
    /// cache, the columns they are gathered from (the inverse's transpose), their transforms,
    /// the scaling, `map` and the forward's first row transforms; then the forward's second
    /// row transforms, each on columns gathered the same way.
    pub fn through_grid(
        &self,
        data: &mut [Complex<f64>],
        map: impl Fn(&mut [Complex<f64>]) + Sync,
    ) {
        self.fused_through_grid(data, None, map);
    }

    /// [`through_grid`](Self::through_grid) that also keeps the grid values F^-1 data, before
    /// `map`, in `grid_values` as (re, im) pairs, 2 per point, in the grid's point order.
    pub fn through_grid_keeping(
        &self,
        data: &mut [Complex<f64>],
        grid_values: &mut [f64],
        map: impl Fn(&mut [Complex<f64>]) + Sync,
    ) {
        assert_eq!(
            grid_values.len(),
            2 * self.len(),
            "grid values and grid differ in size"
        );
        self.fused_through_grid(data, Some(grid_values), map);
    }

    fn fused_through_grid(
        &self,
        data: &mut [Complex<f64>],
        mut keep: Option<&mut [f64]>,
        map: impl Fn(&mut [Complex<f64>]) + Sync,
    ) {
        assert_eq!(data.len(), self.len(), "array and grid differ in size");
        if self.dimension == 1 {
            self.inverse(data);
            if let Some(keep) = keep.as_deref_mut() {
                store_pairs(data, keep);
            }
            map(data);
            self.forward(data);
            return;
        }
        let n = self.points;
        let scale = 1.0 / data.len() as f64;
        self.transform_rows(&self.inverse, data);
        // The grid's rows are the columns of `data` now: each piece gathers a few of them,
        // which is the transpose done while they are in cache rather than as its own pass.
        let mut grid = self.fields.take();
        let chunk = FUSED_ROWS * n;
        // One piece of the kept values per piece of rows (empty ones when nothing is kept).
        let pieces = data.len().div_ceil(chunk);
        let kept: Vec<&mut [f64]> = match keep {
            Some(keep) => keep.chunks_mut(2 * chunk).collect(),
            None => std::iter::repeat_with(|| -> &mut [f64] { &mut [] })
                .take(pieces)
                .collect(),
        };
        let spectrum: &[Complex<f64>] = data;
        let rows_on_the_grid = |work: &mut Workspace<'_>, ((piece, rows), kept): Piece<'_>| {
            let gathered = &mut work.block[..rows.len()];
            gather_columns(n, spectrum, piece * FUSED_ROWS, gathered);
            self.inverse
                .process_outofplace_with_scratch(gathered, rows, &mut work.scratch);
            rows.iter_mut().for_each(|z| *z *= scale);
            if !kept.is_empty() {
                store_pairs(rows, kept);
            }
            map(rows);
            self.forward.process_with_scratch(rows, &mut work.scratch);
        };
        let parallel = data.len() >= PARALLEL_FROM;
        if parallel {
            grid.par_chunks_mut(chunk)
                .enumerate()
                .zip(kept.into_par_iter())
                .for_each_init(|| self.workspace(), rows_on_the_grid);
        } else {
            let mut work = self.workspace();
            grid.chunks_mut(chunk)
                .enumerate()
                .zip(kept)
                .for_each(|piece| rows_on_the_grid(&mut work, piece));
        }
        // The forward transform's second pass: the grid's columns, gathered, into `data`.
        let grid: &[Complex<f64>] = &grid;
        let columns_into =
            |work: &mut Workspace<'_>, (piece, rows): (usize, &mut [Complex<f64>])| {
                let gathered = &mut work.block[..rows.len()];
                gather_columns(n, grid, piece * FUSED_ROWS, gathered);
                self.forward
                    .process_outofplace_with_scratch(gathered, rows, &mut work.scratch);
            };
        if parallel {
            data.par_chunks_mut(chunk)
                .enumerate()
                .for_each_init(|| self.workspace(), columns_into);
        } else {
            let mut work = self.workspace();
            data.chunks_mut(chunk)
                .enumerate()
                .for_each(|piece| columns_into(&mut work, piece));
        }
    }

    /// FFT scratch and a block of [`FUSED_ROWS`] rows, from the grid's pools.
    fn workspace(&self) -> Workspace<'_> {
        Workspace {
            scratch: self.scratch.take(),
            block: self.blocks.take(),
        }
    }

    /// Rows, transpose, rows, times `scale`: a 2D transform whose output is the transpose of
    /// the usual layout. Applied twice (forward, then inverse) the layouts cancel, so the
    /// transposes a standard 2D FFT needs to restore its layout are never done.
    fn transform_2d(&self, fft: &Arc<dyn Fft<f64>>, data: &mut [Complex<f64>], scale: f64) {
        self.transform_rows(fft, data);
        let mut transposed = self.fields.take();
        transpose(self.points, data, &mut transposed);
        // The second pass transforms the transposed rows straight back into `data` (no copy);
        // the forward transform's scale is 1, so it needs no pass at all.
        self.transform_rows_into(fft, &mut transposed, data);
        if scale != 1.0 {
            scale_all(data, scale);
        }
    }

    /// Transforms every row of `input` into `output` (`input` is left as scratch), in parallel
    /// on large grids.
    fn transform_rows_into(
        &self,
        fft: &Arc<dyn Fft<f64>>,
        input: &mut [Complex<f64>],
        output: &mut [Complex<f64>],
    ) {
        if input.len() >= PARALLEL_FROM {
            let rows_per_task = (input.len() / self.points / rayon::current_num_threads()).max(1);
            let chunk = rows_per_task * self.points;
            input
                .par_chunks_mut(chunk)
                .zip(output.par_chunks_mut(chunk))
                .for_each_init(
                    || self.scratch.take(),
                    |scratch, (rows, out)| fft.process_outofplace_with_scratch(rows, out, scratch),
                );
        } else {
            fft.process_outofplace_with_scratch(input, output, &mut self.scratch.take());
        }
    }

    /// Transforms every row of a 2D array (length n each), in parallel on large grids.
    fn transform_rows(&self, fft: &Arc<dyn Fft<f64>>, data: &mut [Complex<f64>]) {
        if data.len() >= PARALLEL_FROM {
            let rows_per_task = (data.len() / self.points / rayon::current_num_threads()).max(1);
            data.par_chunks_mut(rows_per_task * self.points)
                .for_each_init(
                    || self.scratch.take(),
                    |scratch, rows| fft.process_with_scratch(rows, scratch),
                );
        } else {
            fft.process_with_scratch(data, &mut self.scratch.take());
        }
    }
}

/// One piece of the fused pass: its index, the grid rows it computes, and the grid values'
/// copy (empty when none is kept).
type Piece<'a> = ((usize, &'a mut [Complex<f64>]), &'a mut [f64]);

/// What one task of the fused passes works in: FFT scratch and a block of gathered columns.
struct Workspace<'a> {
    scratch: Buffer<'a>,
    block: Buffer<'a>,
}

/// out's row r <- column `first + r` of the n x n array `data`, for as many rows as `out`
/// holds: a few rows of the transpose, read from `data` in contiguous runs of that width.
fn gather_columns(n: usize, data: &[Complex<f64>], first: usize, out: &mut [Complex<f64>]) {
    let width = out.len() / n;
    for (i, row) in data.chunks_exact(n).enumerate() {
        for (r, &z) in row[first..first + width].iter().enumerate() {
            out[r * n + i] = z;
        }
    }
}

/// data *= scale, in parallel on large arrays.
fn scale_all(data: &mut [Complex<f64>], scale: f64) {
    if data.len() >= PARALLEL_FROM {
        data.par_chunks_mut(8192)
            .for_each(|chunk| chunk.iter_mut().for_each(|z| *z *= scale));
    } else {
        data.iter_mut().for_each(|z| *z *= scale);
    }
}

/// out = transpose(data) for an n x n array, in tiles that stay in cache.
fn transpose(n: usize, data: &[Complex<f64>], out: &mut [Complex<f64>]) {
    const TILE: usize = 32;
    let tile_rows = |(block, rows): (usize, &mut [Complex<f64>])| {
        let row0 = block * TILE;
        for col0 in (0..n).step_by(TILE) {
            for (r, out_row) in rows.chunks_exact_mut(n).enumerate() {
                let i = row0 + r;
                for j in col0..(col0 + TILE).min(n) {
                    out_row[j] = data[j * n + i];
                }
            }
        }
    };
    if data.len() >= PARALLEL_FROM {
        out.par_chunks_mut(TILE * n).enumerate().for_each(tile_rows);
    } else {
        out.chunks_mut(TILE * n).enumerate().for_each(tile_rows);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(grid: &PeriodicGrid, f: impl Fn(f64, f64) -> Complex<f64>) -> Vec<Complex<f64>> {
        (0..grid.len())
            .map(|i| {
                let (x, y) = grid.coordinates(i);
                f(x, y)
            })
            .collect()
    }

    #[test]
    fn a_single_mode_transforms_to_one_coefficient_at_its_index() {
        // e^{i k x} with k = 2 pi 3 / L in x and 2 pi (-2) / L in y.
        for (dimension, points) in [(1, 16), (2, 8), (2, 256)] {
            let grid = PeriodicGrid::new(dimension, points, 2.5).unwrap();
            let (kx, ky) = (TAU * 3.0 / 2.5, TAU * -2.0 / 2.5);
            let mut data = sample(&grid, |x, y| {
                Complex::new(0.0, kx * x + if dimension == 2 { ky * y } else { 0.0 }).exp()
            });
            grid.forward(&mut data);
            // In 2D the spectrum is stored transposed: (j_x, j_y) at j_x n + j_y.
            let peak = if dimension == 1 {
                3
            } else {
                3 * points + (points - 2)
            };
            for (j, z) in data.iter().enumerate() {
                let expected = if j == peak { grid.len() as f64 } else { 0.0 };
                assert!(
                    (z - Complex::new(expected, 0.0)).norm() < 1e-9 * grid.len() as f64,
                    "{dimension}D n = {points}: coefficient {j} = {z}"
                );
            }
            assert!((grid.wavenumber(3) - kx).abs() < 1e-12);
            assert!((grid.wavenumber(points - 2) - ky).abs() < 1e-12);
            let k2 = grid.squared_wavenumbers()[peak];
            let expected = kx * kx + if dimension == 2 { ky * ky } else { 0.0 };
            assert!(
                (k2 - expected).abs() < 1e-9,
                "|k|^2 = {k2}, expected {expected}"
            );
        }
    }

    #[test]
    fn inverse_undoes_forward() {
        for (dimension, points) in [(1, 12), (2, 6), (2, 130)] {
            let grid = PeriodicGrid::new(dimension, points, 1.0).unwrap();
            let original = sample(&grid, |x, y| Complex::new((3.0 * x).sin() + y, x * y - 0.5));
            let mut data = original.clone();
            grid.forward(&mut data);
            grid.inverse(&mut data);
            for (a, b) in data.iter().zip(&original) {
                assert!((a - b).norm() < 1e-13, "{dimension}D: {a} != {b}");
            }
        }
    }

    #[test]
    fn through_the_grid_is_the_same_bits_as_inverse_map_forward_and_keeps_the_grid_values() {
        // Sizes below and above the parallel threshold, with and without a partial last piece
        // of rows (130 = 16 x 8 + 2), and a 1D grid.
        let cube = |piece: &mut [Complex<f64>]| {
            for z in piece {
                *z = *z * z.norm_sqr() - Complex::new(0.5, 0.25) * *z;
            }
        };
        for (dimension, points) in [(1, 64), (2, 6), (2, 16), (2, 130)] {
            let grid = PeriodicGrid::new(dimension, points, 1.0).unwrap();
            let mut spectrum = sample(&grid, |x, y| {
                Complex::new((TAU * x).sin() + 0.3 * (2.0 * TAU * y).cos(), x * y + 0.1)
            });
            grid.forward(&mut spectrum);
            let mut stepwise = spectrum.clone();
            grid.inverse(&mut stepwise);
            let on_the_grid: Vec<f64> = stepwise.iter().flat_map(|z| [z.re, z.im]).collect();
            cube(&mut stepwise);
            grid.forward(&mut stepwise);
            let mut fused = spectrum.clone();
            grid.through_grid(&mut fused, cube);
            let mut kept_too = spectrum.clone();
            let mut kept = vec![f64::NAN; 2 * grid.len()];
            grid.through_grid_keeping(&mut kept_too, &mut kept, cube);
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
            for (j, ((a, b), c)) in fused.iter().zip(&stepwise).zip(&kept_too).enumerate() {
                assert!(
                    same(a.re, b.re) && same(a.im, b.im) && same(c.re, b.re) && same(c.im, b.im),
                    "{dimension}D n = {points}: coefficient {j} is {a} fused, {c} fused keeping \
                     the grid values, {b} step by step"
                );
            }
            for (i, (a, b)) in kept.iter().zip(&on_the_grid).enumerate() {
                assert!(
                    same(*a, *b),
                    "{dimension}D n = {points}: kept value {i} is {a}, not {b}"
                );
            }
            // And the map did act: the result is not the spectrum it started from.
            assert!(fused
                .iter()
                .zip(&spectrum)
                .any(|(a, b)| (a - b).norm() > 1e-3));
        }
    }

    #[test]
    fn bad_grids_are_refused_by_name() {
        assert_eq!(
            PeriodicGrid::new(3, 8, 1.0).unwrap_err(),
            GridError::Dimension(3)
        );
        assert_eq!(
            PeriodicGrid::new(1, 1, 1.0).unwrap_err(),
            GridError::Points(1)
        );
        assert!(matches!(
            PeriodicGrid::new(1, 8, -1.0).unwrap_err(),
            GridError::Length(_)
        ));
        assert!(matches!(
            PeriodicGrid::new(2, usize::MAX / 2, 1.0).unwrap_err(),
            GridError::TooLarge { .. }
        ));
    }
}
