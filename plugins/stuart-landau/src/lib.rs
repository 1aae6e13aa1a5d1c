//! The mean-coupled Stuart-Landau ensemble, Eq. (1) of Kemeth, Haugland and Krischer (2019):
//!
//! ```text
//! dW_k/dt = W_k - (1 + i c2) |W_k|^2 W_k + (alpha + i beta) (<W> - W_k),   k = 1..N,
//! <W> = (1/N) sum_l W_l.
//! ```
//!
//! **State layout.** `x = [Re W_1, Im W_1, Re W_2, Im W_2, ..., Re W_N, Im W_N]`, length 2N.
//!
//! **Parameters.** `c2` (shear, default 2), `alpha` and `beta` (real and imaginary parts of the
//! coupling constant kappa, defaults 1.12 and -2, the parameter cut of the paper's Figs. 5-6).
//!
//! **Symmetry.** S_N x S^1: permuting the oscillators and rotating all phases together.
//!
//! **Observable.** `mean-field`, `|<W>|`, invariant under the whole group.
//!
//! Evaluation is O(N): the mean field is computed once, then every unit is updated.

pub mod analytic;

use std::borrow::Cow;

use clusterfold_framework::model::{
    ClusterGuess, FieldError, MeanField, Model, ModelError, ModelInfo, ParameterSpec, StateLayout,
    VectorField,
};
use clusterfold_framework::nalgebra::DMatrix;
use clusterfold_framework::symmetry::Partition;
use clusterfold_framework::symmetry::SymmetryGroup;

/// The states `named_state` knows, with their descriptions.
const NAMED_STATES: [(&str, &str); 4] = [
    ("sync", "all oscillators at W = e^{-i c2 t}"),
    ("anti-phase", "two equal clusters at W and -W, |W|^2 = 1 - alpha (N even, alpha < 1)"),
    ("balanced", "balanced asymmetric two-cluster state u_1 of Appendix A: the root of smaller R1^2 + R2^2 (N even)"),
    ("balanced-other", "the other balanced asymmetric state u_2 of Appendix A, where both roots exist (N even)"),
];

/// What `clusterfold models` says about this model.
pub const DESCRIPTION: &str =
    "Mean-coupled Stuart-Landau ensemble (Kemeth, Haugland, Krischer 2019, Eq. 1): \
     dW_k/dt = W_k - (1 + i c2)|W_k|^2 W_k + (alpha + i beta)(<W> - W_k). \
     State: (Re W_k, Im W_k) per oscillator; needs `units`.";

/// Index of c2 in the parameter slice.
pub const C2: usize = 0;
/// Index of alpha in the parameter slice.
pub const ALPHA: usize = 1;
/// Index of beta in the parameter slice.
pub const BETA: usize = 2;

/// The Stuart-Landau ensemble of N oscillators.
#[derive(Debug, Clone)]
pub struct StuartLandau {
    info: ModelInfo,
    parameters: Vec<ParameterSpec>,
    symmetry: SymmetryGroup,
    /// The partition into two equal clusters (N even), of the anti-phase and balanced states.
    halves: Option<Partition>,
}

impl StuartLandau {
    /// The ensemble of `units` oscillators (`units >= 1`).
    pub fn new(units: usize) -> Self {
        assert!(
            units >= 1,
            "a Stuart-Landau ensemble needs at least one oscillator"
        );
        Self {
            info: ModelInfo {
                name: "stuart-landau".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                description: DESCRIPTION.into(),
            },
            parameters: parameter_specs(),
            symmetry: SymmetryGroup::permutations_and_phase(StateLayout::complex_units(units, "W")),
            halves: units
                .is_multiple_of(2)
                .then(|| Partition::new(&[units / 2, units / 2]).expect("two non-empty clusters")),
        }
    }

    /// The ensemble at its default parameters, ready for `.with("c2", 2.0)?` chains.
    pub fn ensemble(units: usize) -> clusterfold_framework::model::System<Self> {
        clusterfold_framework::model::System::new(Self::new(units))
    }

    /// Number of oscillators N.
    pub fn units(&self) -> usize {
        self.symmetry.layout().units
    }
}

/// The declared parameters, in slice order (c2, alpha, beta).
pub fn parameter_specs() -> Vec<ParameterSpec> {
    vec![
        ParameterSpec::new("c2", 2.0, "shear (nonlinear frequency shift) c2"),
        ParameterSpec::new(
            "alpha",
            1.12,
            "real part of the coupling constant kappa = alpha + i beta",
        ),
        ParameterSpec::new(
            "beta",
            -2.0,
            "imaginary part of the coupling constant kappa = alpha + i beta",
        ),
    ]
}

/// sum_k W_k over the units of `x`, stored (re, im), with two interleaved partial sums so the
/// additions do not wait on each other.
#[inline]
fn sum_units(x: &[f64]) -> (f64, f64) {
    let (pairs, rest) = x.as_chunks::<4>();
    let mut s = [0.0; 4];
    for q in pairs {
        for j in 0..4 {
            s[j] += q[j];
        }
    }
    let (mut re, mut im) = (s[0] + s[2], s[1] + s[3]);
    if let [u, v] = rest {
        re += u;
        im += v;
    }
    (re, im)
}

/// dW_k for every unit, given the mean field: the portable loop, or the same loop compiled for
/// AVX2 when the processor has it. Both perform the same IEEE operations in the same order (no
/// fused multiply-add), so results are bit-identical on every x86-64 machine.
#[inline]
fn update(x: &[f64], p: &[f64], mean: (f64, f64), dx: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked just above.
            unsafe { update_avx2(x, p, mean, dx) };
            return;
        }
    }
    update_portable(x, p, mean, dx);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_avx2(x: &[f64], p: &[f64], mean: (f64, f64), dx: &mut [f64]) {
    update_portable(x, p, mean, dx);
}

/// dW = W (1 - alpha - |W|^2) - i W (beta + c2 |W|^2) + kappa <W>, in real arithmetic,
/// two units per iteration in the lane order (u0, v0, u1, v1) so the loop maps onto vector
/// registers.
#[inline(always)]
fn update_portable(x: &[f64], p: &[f64], mean: (f64, f64), dx: &mut [f64]) {
    let (c2, alpha, beta) = (p[C2], p[ALPHA], p[BETA]);
    let c = [
        alpha * mean.0 - beta * mean.1,
        beta * mean.0 + alpha * mean.1,
    ];
    let one_minus_alpha = 1.0 - alpha;
    let unit = |u: f64, v: f64| -> [f64; 2] {
        let r2 = u * u + v * v;
        let a = one_minus_alpha - r2;
        let b = beta + c2 * r2;
        [u * a + v * b + c[0], v * a - u * b + c[1]]
    };
    let (pairs, rest) = x.as_chunks::<4>();
    let (out, out_rest) = dx.as_chunks_mut::<4>();
    for (q, d) in pairs.iter().zip(out.iter_mut()) {
        // Written out without closures: inside the AVX2 copy of this loop nothing may stay an
        // out-of-line call (array `map` closures did, in the shared-library build).
        let (u0, v0, u1, v1) = (q[0], q[1], q[2], q[3]);
        let r0 = u0 * u0 + v0 * v0;
        let r1 = u1 * u1 + v1 * v1;
        let (a0, a1) = (one_minus_alpha - r0, one_minus_alpha - r1);
        let (b0, b1) = (beta + c2 * r0, beta + c2 * r1);
        *d = [
            u0 * a0 + v0 * b0 + c[0],
            v0 * a0 + -u0 * b0 + c[1],
            u1 * a1 + v1 * b1 + c[0],
            v1 * a1 + -u1 * b1 + c[1],
        ];
    }
    if let [u, v] = rest {
        out_rest.copy_from_slice(&unit(*u, *v));
    }
}

impl VectorField for StuartLandau {
    fn dimension(&self) -> usize {
        2 * self.units()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let (re, im) = sum_units(x);
        let scale = 1.0 / self.units() as f64;
        update(x, p, (re * scale, im * scale), dx);
        Ok(())
    }

    /// J = blockdiag(L(W_k) - K) + (1/N) K on every block, where K = [[alpha, -beta],
    /// [beta, alpha]] is kappa as a real 2x2 matrix and L the derivative of the local term.
    fn jacobian(
        &self,
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let n = self.units();
        let (c2, alpha, beta) = (p[C2], p[ALPHA], p[BETA]);
        let coupling = [[alpha, -beta], [beta, alpha]];
        let share = 1.0 / n as f64;
        for k in 0..n {
            for l in 0..n {
                for (i, row) in coupling.iter().enumerate() {
                    for (j, entry) in row.iter().enumerate() {
                        jacobian[(2 * k + i, 2 * l + j)] = entry * share;
                    }
                }
            }
            let (u, v) = (x[2 * k], x[2 * k + 1]);
            let local = local_jacobian(u, v, c2);
            for i in 0..2 {
                for j in 0..2 {
                    jacobian[(2 * k + i, 2 * k + j)] += local[i][j] - coupling[i][j];
                }
            }
        }
        Ok(())
    }

    fn parameter_derivative(
        &self,
        x: &[f64],
        _p: &[f64],
        k: usize,
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        let (re, im) = sum_units(x);
        let mean = (re / self.units() as f64, im / self.units() as f64);
        for (w, d) in x.chunks_exact(2).zip(out.chunks_exact_mut(2)) {
            let (u, v) = (w[0], w[1]);
            let (du, dv) = (mean.0 - u, mean.1 - v);
            let r2 = u * u + v * v;
            (d[0], d[1]) = match k {
                C2 => (v * r2, -u * r2),
                ALPHA => (du, dv),
                BETA => (-dv, du),
                _ => panic!("parameter index {k} out of range"),
            };
        }
        Ok(())
    }

    fn has_analytic_jacobian(&self) -> bool {
        true
    }

    fn mean_field(&self) -> Option<&dyn MeanField> {
        Some(self)
    }
}

/// Derivative of W - (1 + i c2)|W|^2 W with respect to (u, v), W = u + i v.
fn local_jacobian(u: f64, v: f64, c2: f64) -> [[f64; 2]; 2] {
    let r2 = u * u + v * v;
    [
        [
            1.0 - r2 - 2.0 * u * u + 2.0 * c2 * u * v,
            c2 * r2 - 2.0 * u * v + 2.0 * c2 * v * v,
        ],
        [
            -c2 * r2 - 2.0 * u * v - 2.0 * c2 * u * u,
            1.0 - r2 - 2.0 * v * v - 2.0 * c2 * u * v,
        ],
    ]
}

/// kappa = alpha + i beta as the real matrix [[alpha, -beta], [beta, alpha]].
fn coupling_matrix(p: &[f64]) -> [[f64; 2]; 2] {
    let (alpha, beta) = (p[ALPHA], p[BETA]);
    [[alpha, -beta], [beta, alpha]]
}

/// phi(W) = W: the ensemble couples through the plain mean `<W>`.
impl MeanField for StuartLandau {
    fn unit_dimension(&self) -> usize {
        2
    }

    fn coupling_dimension(&self) -> usize {
        2
    }

    #[inline]
    fn add_coupling(&self, x: &[f64], sum: &mut [f64]) -> Result<(), FieldError> {
        let (re, im) = sum_units(x);
        sum[0] += re;
        sum[1] += im;
        Ok(())
    }

    fn eval_units(
        &self,
        x: &[f64],
        mean: &[f64],
        p: &[f64],
        dx: &mut [f64],
    ) -> Result<(), FieldError> {
        update(x, p, (mean[0], mean[1]), dx);
        Ok(())
    }

    fn has_analytic_unit_derivatives(&self) -> bool {
        true
    }

    /// g(W, m) = W (1 - |W|^2) - i c2 |W|^2 W + kappa (m - W): D_W g = local - kappa and
    /// D_m g = kappa, with kappa = alpha + i beta acting as [[alpha, -beta], [beta, alpha]].
    #[inline]
    fn unit_derivatives(
        &self,
        y: &[f64],
        _mean: &[f64],
        p: &[f64],
        by_state: &mut [f64],
        by_mean: &mut [f64],
    ) -> Result<(), FieldError> {
        let coupling = coupling_matrix(p);
        let local = local_jacobian(y[0], y[1], p[C2]);
        for row in 0..2 {
            for col in 0..2 {
                by_state[col * 2 + row] = local[row][col] - coupling[row][col];
                by_mean[col * 2 + row] = coupling[row][col];
            }
        }
        Ok(())
    }

    /// The default's sums written out for phi = identity (D_m g = kappa, D phi = I): block
    /// (i, j) = delta_ij (local(W_i) - kappa) + w_j kappa, with the same operations in the same
    /// order, so the result is bit-identical to the default (which a loaded plugin uses; tested)
    /// at a fraction of its bookkeeping: a stability map asks for one per grid point.
    fn jacobian_weighted(
        &self,
        weights: &[f64],
        x: &[f64],
        p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let coupling = coupling_matrix(p);
        let n = x.len();
        let entries = jacobian.as_mut_slice();
        for (i, unit) in x.chunks_exact(2).enumerate() {
            let local = local_jacobian(unit[0], unit[1], p[C2]);
            for (j, &w) in weights.iter().enumerate() {
                // w_j D phi(W_j), scaled entry by entry as the default does.
                let derivative = [[1.0 * w, 0.0 * w], [0.0 * w, 1.0 * w]];
                for col in 0..2 {
                    for row in 0..2 {
                        let mut entry = if i == j {
                            local[row][col] - coupling[row][col]
                        } else {
                            0.0
                        };
                        for s in 0..2 {
                            entry += coupling[row][s] * derivative[col][s];
                        }
                        entries[(2 * j + col) * n + 2 * i + row] = entry;
                    }
                }
            }
        }
        Ok(())
    }

    /// phi(W) = W: the identity.
    #[inline]
    fn coupling_derivative(&self, _y: &[f64], out: &mut [f64]) -> Result<(), FieldError> {
        out.copy_from_slice(&[1.0, 0.0, 0.0, 1.0]);
        Ok(())
    }
}

impl Model for StuartLandau {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.symmetry.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }

    fn observables(&self) -> Vec<(String, String)> {
        vec![(
            "mean-field".into(),
            "|<W>|, the modulus of the mean field (0 in the anti-phase state, 1 in sync)".into(),
        )]
    }

    fn observable(&self, name: &str, x: &[f64], _p: &[f64]) -> Option<f64> {
        (name == "mean-field").then(|| {
            let n = self.units() as f64;
            let (re, im) = x
                .chunks_exact(2)
                .fold((0.0, 0.0), |(re, im), w| (re + w[0], im + w[1]));
            (re / n).hypot(im / n)
        })
    }

    fn named_states(&self) -> Vec<(String, String)> {
        NAMED_STATES
            .into_iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    fn named_state(&self, name: &str, p: &[f64]) -> Result<ClusterGuess, ModelError> {
        let n = self.units();
        let (c2, alpha, beta) = (p[C2], p[ALPHA], p[BETA]);
        // Where a state does not exist is asked at every point of a scan: no allocation for
        // the names and fixed reasons.
        let missing = |reason: Cow<'static, str>| ModelError::StateDoesNotExist {
            name: NAMED_STATES
                .iter()
                .find(|(known, _)| *known == name)
                .map_or_else(
                    || Cow::Owned(name.to_string()),
                    |(known, _)| Cow::Borrowed(*known),
                ),
            reason,
        };
        let halves = || {
            self.halves.clone().ok_or_else(|| {
                missing(format!("two equal clusters need an even number of units, N = {n}").into())
            })
        };
        match name {
            "sync" => Ok(ClusterGuess {
                partition: Partition::synchronized(n),
                clusters: vec![1.0, 0.0],
                frequency: Some(-c2),
            }),
            "anti-phase" => {
                let r = analytic::anti_phase_amplitude(alpha).ok_or_else(|| {
                    missing(format!("it needs alpha < 1, alpha = {alpha}").into())
                })?;
                Ok(ClusterGuess {
                    partition: halves()?,
                    clusters: vec![r, 0.0, -r, 0.0],
                    frequency: Some(analytic::anti_phase_frequency(c2, alpha, beta)),
                })
            }
            "balanced" | "balanced-other" => {
                // The closed form divides by alpha and beta; on those lines its value an
                // infinitesimal step away is the guess (Newton then solves at the point itself).
                let nudge = |v: f64| if v == 0.0 { 1e-6 } else { v };
                let state = analytic::balanced_states(c2, nudge(alpha), nudge(beta))
                    [usize::from(name == "balanced-other")]
                .ok_or_else(|| {
                    missing("Appendix A has no real solution at these parameters".into())
                })?;
                let partition = halves()?;
                let (c, s) = (state.phase_cos, state.phase_sin);
                let clusters = vec![state.r1, 0.0, state.r2 * c, state.r2 * s];
                // The rotation frequency of the first cluster, W_1 = R_1 real:
                // omega = Im(dW_1) / R_1 with mean field (W_1 + W_2) / 2.
                let (m_re, m_im) = (0.5 * (clusters[0] + clusters[2]), 0.5 * clusters[3]);
                let frequency = (-c2 * state.r1 * state.r1 * state.r1
                    + beta * (m_re - state.r1)
                    + alpha * m_im)
                    / state.r1;
                Ok(ClusterGuess {
                    partition,
                    clusters,
                    frequency: Some(frequency),
                })
            }
            _ => Err(ModelError::UnknownState {
                name: name.to_string(),
                known: self.named_states().into_iter().map(|(n, _)| n).collect(),
            }),
        }
    }

    fn analytic_conditions(&self) -> Vec<(String, String)> {
        [
            (
                "sync-transverse",
                "Eq. (6): alpha^2 + beta^2 + 2 alpha + 2 beta c2 = 0",
            ),
            (
                "sync-hopf",
                "alpha + 1 = 0: complex integrity exponents of sync cross",
            ),
            (
                "anti-phase-transverse",
                "Eq. (7): alpha^2 + beta^2 - 2 (1 - alpha)(alpha + beta c2) = 0",
            ),
            (
                "anti-phase-existence",
                "alpha = 1: the anti-phase amplitude vanishes",
            ),
            (
                "balanced-existence",
                "the discriminant of Eq. (A13) vanishes",
            ),
            (
                "unbalanced-saddle-node",
                "Eq. (B8): alpha^2 + beta^2 = 1 + c2^2, the eps -> 0 saddle node",
            ),
        ]
        .into_iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
    }

    fn analytic_condition(&self, name: &str, p: &[f64]) -> Option<f64> {
        let (c2, alpha, beta) = (p[C2], p[ALPHA], p[BETA]);
        Some(match name {
            "sync-transverse" => analytic::sync_transverse(c2, alpha, beta),
            "sync-hopf" => analytic::sync_hopf(alpha),
            "anti-phase-transverse" => analytic::anti_phase_transverse(c2, alpha, beta),
            "anti-phase-existence" => 1.0 - alpha,
            "balanced-existence" => analytic::balanced_discriminant(c2, alpha, beta),
            "unbalanced-saddle-node" => analytic::unbalanced_saddle_node(c2, alpha, beta),
            _ => return None,
        })
    }
}

/// The registry entry of this model: `[model] plugin = "stuart-landau"`, `units = N`.
pub fn factory() -> clusterfold_framework::plugin::BuiltinModel {
    clusterfold_framework::plugin::BuiltinModel {
        name: "stuart-landau",
        version: env!("CARGO_PKG_VERSION"),
        description: DESCRIPTION,
        parameters: parameter_specs,
        create: |spec| {
            spec.reject_options_except(&[])?;
            Ok(Box::new(StuartLandau::new(spec.required_units()?)))
        },
    }
}
