//! The bordered collocation system of a periodic orbit, solved by condensation of parameters.
//!
//! The Jacobian of the collocation equations is sparse in a fixed pattern: the m n equations
//! of interval j involve only its m + 1 nodes (the last shared with interval j + 1, cyclically)
//! and the q scalar unknowns (period, frame frequency, parameter); only the q border rows
//! (phase conditions and the arclength row) are dense. Dense LU of the whole matrix costs
//! (N m n)^3. Here each interval first eliminates its (m - 1) n interior node values by
//! Gaussian elimination with partial pivoting over its own rows (AUTO-07p's condensation of
//! parameters); the mesh nodes 1..N-1 are then eliminated one after another along the cycle
//! of intervals, and the border rows are reduced through the same eliminations. What remains
//! is a dense system in mesh node 0 and the q scalars, n + q unknowns. Solving runs the
//! eliminations on the right-hand side, solves that small system and recovers the mesh nodes
//! and then the interior values. The cost falls from O((N m n)^3) to O(N (m n)^3).
//!
//! The eliminated blocks ([`CondensedBlocks`]) also give the monodromy matrix of the orbit
//! (each interval's condensed rows map its left mesh node to its right one).

use std::sync::Arc;

use crate::linalg::{DMatrix, LuFactorization};

/// dG/dz of a periodic-orbit problem in its block form.
#[derive(Debug, Clone)]
pub(crate) struct CollocationJacobian {
    /// N, the mesh intervals.
    pub intervals: usize,
    /// m, the collocation points per interval.
    pub degree: usize,
    /// n, the state dimension.
    pub dimension: usize,
    /// q, the scalar unknowns after the profile (period, [frequency,] parameter).
    pub scalars: usize,
    /// Per interval, its m n rows: the m + 1 nodes' n columns each (node k of the interval
    /// at columns k n .. (k + 1) n), then the q scalar columns.
    pub blocks: Vec<DMatrix<f64>>,
    /// The phase-condition rows over all N m n + q unknowns.
    pub border: Vec<Vec<f64>>,
}

impl CollocationJacobian {
    /// Zero blocks for `intervals` intervals of `degree` in `dimension`, with `scalars` scalar
    /// unknowns and `phase_rows` phase conditions.
    pub fn zeros(
        intervals: usize,
        degree: usize,
        dimension: usize,
        scalars: usize,
        phase_rows: usize,
    ) -> Self {
        let (rows, columns) = (degree * dimension, (degree + 1) * dimension + scalars);
        Self {
            intervals,
            degree,
            dimension,
            scalars,
            blocks: vec![DMatrix::zeros(rows, columns); intervals],
            border: vec![vec![0.0; intervals * degree * dimension + scalars]; phase_rows],
        }
    }

    /// N m n + q, the unknowns.
    #[cfg(test)]
    pub fn unknowns(&self) -> usize {
        self.profile_length() + self.scalars
    }

    fn profile_length(&self) -> usize {
        self.intervals * self.degree * self.dimension
    }

    /// The index in z of component `c` of node `k` of interval `j` (the last node of the last
    /// interval is the first of the first: the orbit is periodic).
    fn node_index(&self, j: usize, k: usize, c: usize) -> usize {
        let nodes = self.intervals * self.degree;
        ((j * self.degree + k) % nodes) * self.dimension + c
    }

    /// The dense m x (m + 1) matrix with these blocks and border rows (m = N m n + phase rows).
    pub fn to_dense(&self, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        let (m, n, q) = (self.degree, self.dimension, self.scalars);
        let profile = self.profile_length();
        for (j, block) in self.blocks.iter().enumerate() {
            for row in 0..m * n {
                let at = j * m * n + row;
                for k in 0..=m {
                    for c in 0..n {
                        out[(at, self.node_index(j, k, c))] += block[(row, k * n + c)];
                    }
                }
                for s in 0..q {
                    out[(at, profile + s)] = block[(row, (m + 1) * n + s)];
                }
            }
        }
        for (r, row) in self.border.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                out[(profile + r, c)] = *value;
            }
        }
    }
}

/// Rows after Gaussian elimination with partial pivoting of their first `count` columns:
/// whole rows interchanged, L's multipliers below the diagonal and U on and above it in those
/// columns, the remaining coefficients F beside U and, in the rows below the pivots, the
/// eliminated (Schur complement) coefficients.
#[derive(Debug, Clone)]
struct Elimination {
    rows: DMatrix<f64>,
    count: usize,
    /// The row interchanged with row k at step k.
    pivots: Vec<usize>,
}

impl Elimination {
    /// Eliminates the first `count` columns of `rows`.
    fn new(mut rows: DMatrix<f64>, count: usize) -> Result<Self, Singular> {
        let (height, width) = rows.shape();
        let mut pivots = vec![0; count];
        // Column-major: entry (r, c) at c height + r.
        let a = rows.as_mut_slice();
        for k in 0..count {
            let column = &a[k * height..(k + 1) * height];
            let (mut pivot_row, mut pivot_abs) = (k, column[k].abs());
            for (r, value) in column.iter().enumerate().skip(k + 1) {
                if value.abs() > pivot_abs {
                    (pivot_row, pivot_abs) = (r, value.abs());
                }
            }
            if pivot_abs == 0.0 || !pivot_abs.is_finite() {
                return Err(Singular);
            }
            pivots[k] = pivot_row;
            if pivot_row != k {
                for c in 0..width {
                    a.swap(c * height + k, c * height + pivot_row);
                }
            }
            let (left, right) = a.split_at_mut((k + 1) * height);
            let inverse = 1.0 / left[k * height + k];
            left[k * height + k + 1..(k + 1) * height]
                .iter_mut()
                .for_each(|l| *l *= inverse);
            let multipliers = &left[k * height + k + 1..(k + 1) * height];
            for column in right.chunks_exact_mut(height) {
                let ukc = column[k];
                if ukc != 0.0 {
                    for (value, l) in column[k + 1..].iter_mut().zip(multipliers) {
                        *value -= l * ukc;
                    }
                }
            }
        }
        Ok(Self {
            rows,
            count,
            pivots,
        })
    }

    /// The eliminated rows' coefficient on remaining column `c` (0: the first after the
    /// eliminated ones).
    fn remaining(&self, row: usize, c: usize) -> f64 {
        self.rows[(self.count + row, self.count + c)]
    }

    /// Takes a border row's coefficients on the eliminated unknowns (`eliminated`) out of it:
    /// `rest[c]` (its coefficient on remaining column c) loses gamma F, with gamma U =
    /// eliminated; gamma is written to `gamma` (the row's right-hand side loses gamma y_pivot).
    fn reduce_border(&self, eliminated: &[f64], rest: &mut [f64], gamma: &mut [f64]) {
        let (k, height) = (self.count, self.rows.nrows());
        let a = self.rows.as_slice();
        gamma.copy_from_slice(eliminated);
        for i in 0..k {
            let column = &a[i * height..i * height + i];
            let value = gamma[i]
                - column
                    .iter()
                    .zip(&gamma[..i])
                    .map(|(u, g)| u * g)
                    .sum::<f64>();
            gamma[i] = value / a[i * height + i];
        }
        // rest[c] -= sum_i F[i, c] gamma[i], four columns side by side: four independent
        // chains of additions instead of one, each summed in the order (and from the start
        // value) of `Iterator::sum`, so the bits are those of one dot product at a time.
        let start: f64 = std::iter::empty::<f64>().sum();
        for (group, rests) in rest.chunks_mut(4).enumerate() {
            let first = (k + 4 * group) * height;
            let mut sums = [start; 4];
            for (i, g) in gamma.iter().enumerate() {
                for (t, sum) in sums.iter_mut().enumerate().take(rests.len()) {
                    *sum += a[first + t * height + i] * g;
                }
            }
            for (r, sum) in rests.iter_mut().zip(sums) {
                *r -= sum;
            }
        }
    }

    /// Runs the elimination on a right-hand side `y` (one value per row): afterwards its first
    /// `count` values are those of the pivot rows and the rest those of the eliminated rows;
    /// `border` (the border rows' right-hand sides) loses gamma y_pivot, with each row's gamma
    /// of this elimination from `gammas`.
    fn forward<'g>(
        &self,
        y: &mut [f64],
        border: &mut [f64],
        gammas: impl Iterator<Item = &'g [f64]>,
    ) {
        let height = self.rows.nrows();
        let a = self.rows.as_slice();
        for k in 0..self.count {
            y.swap(k, self.pivots[k]);
        }
        for k in 0..self.count {
            let yk = y[k];
            if yk != 0.0 {
                let multipliers = &a[k * height + k + 1..(k + 1) * height];
                for (value, l) in y[k + 1..].iter_mut().zip(multipliers) {
                    *value -= l * yk;
                }
            }
        }
        for (b, gamma) in border.iter_mut().zip(gammas) {
            *b -= gamma
                .iter()
                .zip(&y[..self.count])
                .map(|(g, v)| g * v)
                .sum::<f64>();
        }
    }

    /// The eliminated unknowns from the pivot rows' right-hand sides `y` (after
    /// [`forward`](Self::forward)) and the remaining unknowns `rest`: U x = y - F rest.
    fn back(&self, y: &[f64], rest: &[f64], x: &mut [f64]) {
        let (k, height) = (self.count, self.rows.nrows());
        let a = self.rows.as_slice();
        x.copy_from_slice(&y[..k]);
        for (c, v) in rest.iter().enumerate() {
            if *v != 0.0 {
                let column = &a[(k + c) * height..(k + c) * height + k];
                for (value, f) in x.iter_mut().zip(column) {
                    *value -= f * v;
                }
            }
        }
        for i in (0..k).rev() {
            x[i] /= a[i * height + i];
            let xi = x[i];
            let column = &a[i * height..i * height + i];
            for (value, u) in x[..i].iter_mut().zip(column) {
                *value -= u * xi;
            }
        }
    }
}

/// The collocation blocks of dG/dz eliminated, in two levels:
///
/// 1. each interval's (m - 1) n interior node values, from its own m n rows, leaving n rows in
///    its two mesh nodes and the scalars;
/// 2. the mesh nodes 1, 2, ..., N - 1 in turn, from the rows left over so far (in mesh node 0,
///    the next node and the scalars) and the next interval's, leaving n rows in mesh node 0
///    and the scalars.
///
/// Every elimination pivots within the rows it works on, as banded Gaussian elimination with
/// partial pivoting does: O(N (m n)^3) work, no N n x N n matrix. The border rows (phase
/// conditions, arclength) are not part of it: [`CondensedFactorization::bordered`] reduces
/// them through these eliminations, and the blocks alone give the monodromy
/// ([`monodromy`](Self::monodromy)).
#[derive(Debug, Clone)]
pub(crate) struct CondensedBlocks {
    intervals: usize,
    degree: usize,
    dimension: usize,
    scalars: usize,
    /// Level 1, per interval: columns (interior nodes, left node, right node, scalars).
    interiors: Vec<Elimination>,
    /// Level 2, per mesh node 1..N - 1: columns (that node, node 0, the next node, scalars).
    chain: Vec<Elimination>,
    /// The n rows left at the end, in (node 0, unused, scalars).
    carried: DMatrix<f64>,
}

impl CondensedBlocks {
    /// Eliminates the blocks of `jacobian`.
    pub fn new(jacobian: &CollocationJacobian) -> Result<Self, Singular> {
        let (big_n, m, n, q) = (
            jacobian.intervals,
            jacobian.degree,
            jacobian.dimension,
            jacobian.scalars,
        );
        let interior = (m - 1) * n;
        // Level 1: the interior nodes of each interval. The block's columns are reordered
        // to (interior nodes, left node, right node, scalars): three runs of whole columns,
        // contiguous in column-major storage.
        let height = m * n;
        let runs = [
            (n * height..m * n * height, 0),
            (0..n * height, interior * height),
            (m * n * height..((m + 1) * n + q) * height, m * n * height),
        ];
        let mut interiors = Vec::with_capacity(big_n);
        for block in &jacobian.blocks {
            let mut rows = DMatrix::zeros(height, (m + 1) * n + q);
            let (from, to) = (block.as_slice(), rows.as_mut_slice());
            for (source, start) in runs.iter().cloned() {
                to[start..start + source.len()].copy_from_slice(&from[source]);
            }
            interiors.push(Elimination::new(rows, interior)?);
        }
        // Level 2: mesh nodes 1..N-1. `carried` holds n rows in (node 0, node j, scalars).
        let mut carried = DMatrix::zeros(n, 2 * n + q);
        for r in 0..n {
            for c in 0..2 * n + q {
                // interval 0 is (node 0, node 1, scalars); with one interval node 1 is node 0
                let value = interiors[0].remaining(r, c);
                let column = if big_n == 1 && (n..2 * n).contains(&c) {
                    c - n
                } else {
                    c
                };
                carried[(r, column)] += value;
            }
        }
        if big_n == 1 {
            carried.columns_mut(n, n).fill(0.0);
        }
        let mut chain = Vec::with_capacity(big_n.saturating_sub(1));
        for (j, interval) in interiors.iter().enumerate().skip(1) {
            // columns: node j, node 0, node j + 1 (node 0 again for the last), scalars
            let wraps = j + 1 == big_n;
            let mut rows = DMatrix::zeros(2 * n, 3 * n + q);
            for r in 0..n {
                for c in 0..n {
                    rows[(r, c)] = carried[(r, n + c)];
                    rows[(r, n + c)] = carried[(r, c)];
                    rows[(n + r, c)] = interval.remaining(r, c);
                    let right = if wraps { n + c } else { 2 * n + c };
                    rows[(n + r, right)] += interval.remaining(r, n + c);
                }
                for s in 0..q {
                    rows[(r, 3 * n + s)] = carried[(r, 2 * n + s)];
                    rows[(n + r, 3 * n + s)] = interval.remaining(r, 2 * n + s);
                }
            }
            let elimination = Elimination::new(rows, n)?;
            carried = DMatrix::from_fn(n, 2 * n + q, |r, c| elimination.remaining(r, c));
            chain.push(elimination);
        }
        Ok(Self {
            intervals: big_n,
            degree: m,
            dimension: n,
            scalars: q,
            interiors,
            chain,
            carried,
        })
    }

    /// The index in z of component c of mesh node j (node N is node 0).
    fn node(&self, j: usize, c: usize) -> usize {
        (j % self.intervals) * self.degree * self.dimension + c
    }

    /// Where elimination `index`'s gamma lies in a border row's gammas (level 1 by interval,
    /// (m - 1) n values each, then the chain, n each).
    fn gamma_range(&self, index: usize) -> std::ops::Range<usize> {
        let (interior, n) = ((self.degree - 1) * self.dimension, self.dimension);
        if index < self.intervals {
            index * interior..(index + 1) * interior
        } else {
            let start = self.intervals * interior + (index - self.intervals) * n;
            start..start + n
        }
    }

    /// Takes the coefficients of every eliminated unknown out of the border row `row` (over
    /// all of z), in the order of the eliminations; returns the gammas of all, one after
    /// another ([`gamma_range`](Self::gamma_range)).
    fn reduce(&self, row: &mut [f64]) -> Vec<f64> {
        let (big_n, m, n, q) = (self.intervals, self.degree, self.dimension, self.scalars);
        let interior = (m - 1) * n;
        let profile = big_n * m * n;
        let eliminations = self.interiors.len() + self.chain.len();
        let mut gammas = vec![0.0; self.gamma_range(eliminations).start];
        let mut rest = vec![0.0; 2 * n + q];
        // With one interval its right node is its left: the row's coefficient counts once,
        // and both nodes' updates go into it. The chain's last node is node 0 likewise.
        let mut reduce_one = |index: usize,
                              elimination: &Elimination,
                              eliminated: usize,
                              left: usize,
                              right: usize,
                              row: &mut [f64]| {
            let same = left == right;
            for c in 0..n {
                rest[c] = row[left + c];
                rest[n + c] = if same { 0.0 } else { row[right + c] };
            }
            rest[2 * n..].copy_from_slice(&row[profile..]);
            let gamma = &mut gammas[self.gamma_range(index)];
            let count = elimination.count;
            elimination.reduce_border(&row[eliminated..eliminated + count], &mut rest, gamma);
            for c in 0..n {
                if same {
                    row[left + c] = rest[c] + rest[n + c];
                } else {
                    row[left + c] = rest[c];
                    row[right + c] = rest[n + c];
                }
            }
            row[profile..].copy_from_slice(&rest[2 * n..]);
        };
        for (j, elimination) in self.interiors.iter().enumerate() {
            let first_interior = self.node(j, 0) + n;
            debug_assert_eq!(elimination.count, interior);
            reduce_one(
                j,
                elimination,
                first_interior,
                self.node(j, 0),
                self.node(j + 1, 0),
                row,
            );
        }
        for (index, elimination) in self.chain.iter().enumerate() {
            let j = index + 1;
            reduce_one(
                big_n + index,
                elimination,
                self.node(j, 0),
                self.node(0, 0),
                self.node(j + 1, 0),
                row,
            );
        }
        gammas
    }

    /// The monodromy of the variational equation the collocation blocks discretise (the
    /// field's Jacobian along the orbit, times T, in the frame of the problem): interval j's
    /// n condensed rows S_L x_left + S_R x_right = 0 (the scalars held) give
    /// x_right = -S_R^-1 S_L x_left, and M is the product of these over the period, the same
    /// matrix as [`monodromy`](super::monodromy) from the variational matrices.
    pub fn monodromy(&self) -> Result<DMatrix<f64>, Singular> {
        let n = self.dimension;
        let mut product = DMatrix::<f64>::identity(n, n);
        let mut right = LuFactorization::new(n);
        let mut column = vec![0.0; n];
        for interval in &self.interiors {
            let a = right.matrix_mut();
            for r in 0..n {
                for c in 0..n {
                    a[(r, c)] = interval.remaining(r, n + c);
                }
            }
            right.factor().map_err(|_| Singular)?;
            let mut step = DMatrix::zeros(n, n);
            for c in 0..n {
                for (r, value) in column.iter_mut().enumerate() {
                    *value = -interval.remaining(r, c);
                }
                right.solve_in_place(&mut column);
                step.set_column(c, &nalgebra::DVector::from_column_slice(&column));
            }
            product = step * product;
        }
        Ok(product)
    }
}

/// The factorization of the bordered collocation matrix [dG; a^T] (a the arclength row):
/// eliminated blocks, the border rows reduced through them, and the dense (n + q) system in
/// mesh node 0 and the scalars that is left.
#[derive(Debug, Clone)]
pub(crate) struct CondensedFactorization {
    blocks: Arc<CondensedBlocks>,
    /// Per border row, its gamma at each elimination (level 1 by interval, then the chain).
    gammas: Vec<Vec<f64>>,
    last: LuFactorization,
}

/// A zero pivot: the matrix is singular to working precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Singular;

impl CondensedFactorization {
    /// Factors [jacobian; arclength^T], the phase rows of `jacobian` and then `arclength` as
    /// the border (q rows in all: the matrix is square).
    pub fn new(jacobian: &CollocationJacobian, arclength: &[f64]) -> Result<Self, Singular> {
        let blocks = Arc::new(CondensedBlocks::new(jacobian)?);
        Self::bordered(blocks, &jacobian.border, arclength)
    }

    /// The factorization of eliminated `blocks` bordered by `phase_rows` and `arclength` (each
    /// over all of z; q rows in all).
    pub fn bordered(
        blocks: Arc<CondensedBlocks>,
        phase_rows: &[Vec<f64>],
        arclength: &[f64],
    ) -> Result<Self, Singular> {
        let (n, q) = (blocks.dimension, blocks.scalars);
        debug_assert_eq!(phase_rows.len() + 1, q, "the bordered matrix is square");
        let profile = blocks.intervals * blocks.degree * n;
        debug_assert_eq!(arclength.len(), profile + q);
        let mut last = LuFactorization::new(n + q);
        let a = last.matrix_mut();
        for r in 0..n {
            for c in 0..n {
                a[(r, c)] = blocks.carried[(r, c)];
            }
            for s in 0..q {
                a[(r, n + s)] = blocks.carried[(r, 2 * n + s)];
            }
        }
        let mut gammas = Vec::with_capacity(q);
        for (r, border) in phase_rows
            .iter()
            .map(Vec::as_slice)
            .chain(std::iter::once(arclength))
            .enumerate()
        {
            let mut row = border.to_vec();
            gammas.push(blocks.reduce(&mut row));
            for c in 0..n {
                a[(n + r, c)] = row[blocks.node(0, c)];
            }
            for s in 0..q {
                a[(n + r, n + s)] = row[profile + s];
            }
        }
        last.factor().map_err(|_| Singular)?;
        Ok(Self {
            blocks,
            gammas,
            last,
        })
    }

    /// The eliminated blocks (for the monodromy at the same point).
    pub fn blocks(&self) -> &Arc<CondensedBlocks> {
        &self.blocks
    }

    /// Overwrites `b` (N m n collocation rows, then the q border rows) with the solution x of
    /// [dG; a^T] x = b.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let blocks = &*self.blocks;
        let (big_n, m, n, q) = (
            blocks.intervals,
            blocks.degree,
            blocks.dimension,
            blocks.scalars,
        );
        let interior = (m - 1) * n;
        let profile = big_n * m * n;
        let mut border = b[profile..].to_vec();
        let step = |index: usize| {
            let range = blocks.gamma_range(index);
            self.gammas.iter().map(move |g| &g[range.clone()])
        };
        // Level 1 forward: each interval's rows.
        let mut eliminated = b[..profile].to_vec();
        for (j, elimination) in blocks.interiors.iter().enumerate() {
            elimination.forward(
                &mut eliminated[j * m * n..(j + 1) * m * n],
                &mut border,
                step(j),
            );
        }
        let condensed = |j: usize| &eliminated[j * m * n + interior..(j + 1) * m * n];
        // Level 2 forward: the chain of mesh nodes.
        // y: the n rows carried so far, then the next interval's n condensed rows.
        let mut y = vec![0.0; 2 * n];
        y[..n].copy_from_slice(condensed(0));
        let mut pivots = vec![0.0; blocks.chain.len() * n];
        for (index, elimination) in blocks.chain.iter().enumerate() {
            y[n..].copy_from_slice(condensed(index + 1));
            elimination.forward(&mut y, &mut border, step(big_n + index));
            pivots[index * n..(index + 1) * n].copy_from_slice(&y[..n]);
            y.copy_within(n.., 0);
        }
        let mut last = y;
        last.truncate(n);
        last.extend_from_slice(&border);
        self.last.solve_in_place(&mut last);
        let (first, scalars) = last.split_at(n);
        // Level 2 back: mesh nodes N - 1, ..., 1.
        let mut mesh = vec![0.0; big_n * n];
        mesh[..n].copy_from_slice(first);
        let mut rest = vec![0.0; 2 * n + q];
        for (index, elimination) in blocks.chain.iter().enumerate().rev() {
            let j = index + 1;
            let next = ((j + 1) % big_n) * n;
            rest[..n].copy_from_slice(first);
            rest[n..2 * n].copy_from_slice(&mesh[next..next + n]);
            rest[2 * n..].copy_from_slice(scalars);
            let pivot = &pivots[index * n..(index + 1) * n];
            elimination.back(pivot, &rest, &mut mesh[j * n..(j + 1) * n]);
        }
        // Level 1 back: the interior nodes.
        let nodes = big_n * m;
        let mut x = vec![0.0; interior];
        for (j, elimination) in blocks.interiors.iter().enumerate() {
            let right = ((j + 1) % big_n) * n;
            rest[..n].copy_from_slice(&mesh[j * n..(j + 1) * n]);
            rest[n..2 * n].copy_from_slice(&mesh[right..right + n]);
            rest[2 * n..].copy_from_slice(scalars);
            elimination.back(&eliminated[j * m * n..j * m * n + interior], &rest, &mut x);
            for (k, value) in x.iter().enumerate() {
                let node = (j * m + 1 + k / n) % nodes;
                b[node * n + k % n] = *value;
            }
            b[j * m * n..j * m * n + n].copy_from_slice(&mesh[j * n..(j + 1) * n]);
        }
        b[profile..].copy_from_slice(scalars);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Random;

    /// A random block matrix of the collocation pattern, with a strong diagonal so it is
    /// comfortably invertible, and a random arclength row.
    fn random_system(
        intervals: usize,
        degree: usize,
        dimension: usize,
        scalars: usize,
        rng: &mut Random,
    ) -> (CollocationJacobian, Vec<f64>) {
        let mut jacobian =
            CollocationJacobian::zeros(intervals, degree, dimension, scalars, scalars - 1);
        // one block per interval: m n rows, the m + 1 nodes' and the scalars' columns
        assert_eq!(jacobian.blocks.len(), intervals);
        for block in &jacobian.blocks {
            assert_eq!(
                block.shape(),
                (degree * dimension, (degree + 1) * dimension + scalars)
            );
        }
        for block in &mut jacobian.blocks {
            for v in block.iter_mut() {
                *v = rng.uniform_in(-1.0, 1.0);
            }
            for r in 0..degree * dimension {
                block[(r, r + dimension)] += 4.0;
            }
        }
        for row in &mut jacobian.border {
            row.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
        }
        let arclength = (0..jacobian.unknowns())
            .map(|_| rng.uniform_in(-1.0, 1.0))
            .collect();
        (jacobian, arclength)
    }

    #[test]
    fn the_condensed_solve_is_the_dense_solve() {
        let mut rng = Random::seeded(3);
        for (intervals, degree, dimension, scalars) in [
            (1, 1, 1, 2),
            (1, 3, 2, 3),
            (2, 1, 3, 2),
            (5, 4, 2, 3),
            (7, 3, 3, 2),
        ] {
            let (jacobian, arclength) =
                random_system(intervals, degree, dimension, scalars, &mut rng);
            let size = jacobian.unknowns();
            let mut dense = DMatrix::zeros(size - 1, size);
            jacobian.to_dense(&mut dense);
            let mut lu = LuFactorization::new(size);
            for j in 0..size {
                for i in 0..size - 1 {
                    lu.matrix_mut()[(i, j)] = dense[(i, j)];
                }
                lu.matrix_mut()[(size - 1, j)] = arclength[j];
            }
            lu.factor().unwrap();
            let b: Vec<f64> = (0..size).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let mut expected = b.clone();
            lu.solve_in_place(&mut expected);
            let condensed = CondensedFactorization::new(&jacobian, &arclength).unwrap();
            let mut x = b.clone();
            condensed.solve_in_place(&mut x);
            let error = x
                .iter()
                .zip(&expected)
                .map(|(a, e)| (a - e).abs())
                .fold(0.0, f64::max);
            let scale = expected.iter().map(|e| e.abs()).fold(1.0, f64::max);
            assert!(
                error < 1e-11 * scale,
                "N {intervals}, m {degree}, n {dimension}, q {scalars}: error {error:e}"
            );
        }
    }

    #[test]
    fn a_singular_interval_is_reported() {
        let mut rng = Random::seeded(4);
        let (mut jacobian, arclength) = random_system(3, 3, 2, 2, &mut rng);
        jacobian.blocks[1].fill(0.0);
        assert!(CondensedFactorization::new(&jacobian, &arclength).is_err());
    }
}
