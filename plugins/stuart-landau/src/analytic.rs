//! Closed-form facts about the Stuart-Landau ensemble from the paper, for tests and plots.
//!
//! Every formula here is checked against the generated reductions and direct numerics in the
//! test suite; where the paper's printed form needed a correction, the function documents it
//! and `docs/paper.md` records the evidence.

/// The condition of Eq. (6): the synchronised state loses transverse stability where
/// alpha^2 + beta^2 + 2 alpha + 2 beta c2 = 0 (a real integrity exponent crosses zero).
pub fn sync_transverse(c2: f64, alpha: f64, beta: f64) -> f64 {
    alpha * alpha + beta * beta + 2.0 * alpha + 2.0 * beta * c2
}

/// Trace of the sync integrity matrix over two, alpha + 1: a complex pair of integrity
/// exponents crosses the imaginary axis where it vanishes (with sync_transverse > 0).
pub fn sync_hopf(alpha: f64) -> f64 {
    alpha + 1.0
}

/// The condition of Eq. (7) for the anti-phase state:
/// alpha^2 + beta^2 - 2 (1 - alpha)(alpha + beta c2) = 0.
pub fn anti_phase_transverse(c2: f64, alpha: f64, beta: f64) -> f64 {
    alpha * alpha + beta * beta - 2.0 * (1.0 - alpha) * (alpha + beta * c2)
}

/// Amplitude of the anti-phase state, sqrt(1 - alpha) (it exists for alpha < 1).
pub fn anti_phase_amplitude(alpha: f64) -> Option<f64> {
    (alpha < 1.0).then(|| (1.0 - alpha).sqrt())
}

/// Frequency of the anti-phase state W_2 = -W_1 = -R e^{i omega t}: the mean field vanishes,
/// so omega = -c2 R^2 - beta = -c2 (1 - alpha) - beta.
pub fn anti_phase_frequency(c2: f64, alpha: f64, beta: f64) -> f64 {
    -c2 * (1.0 - alpha) - beta
}

/// The discriminant under the square root of Eq. (A13), evaluated (as the corrected formula
/// needs) at the halved coupling alpha/2, beta/2; balanced asymmetric states exist only where it
/// is non-negative.
pub fn balanced_discriminant(c2: f64, alpha: f64, beta: f64) -> f64 {
    let (alpha, beta) = (alpha / 2.0, beta / 2.0);
    let one = 1.0 - alpha;
    one * one * (1.0 + c2 * c2).powi(2) - 8.0 * beta * beta * (1.0 - c2 * c2)
        + 8.0 * alpha * c2 * (3.0 * beta - 2.0 * alpha * c2 - beta * c2 * c2)
}

/// A balanced asymmetric state of two equal clusters (Appendix A): amplitudes and the phase
/// difference theta_2 - theta_1, kept as its cosine and sine (what a Cartesian state needs;
/// the closed form gives them without an angle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalancedState {
    /// Amplitude of the first cluster (the larger one).
    pub r1: f64,
    /// Amplitude of the second cluster.
    pub r2: f64,
    /// cos(theta_2 - theta_1).
    pub phase_cos: f64,
    /// sin(theta_2 - theta_1).
    pub phase_sin: f64,
    /// gamma = R1^2 + R2^2.
    pub gamma: f64,
}

impl BalancedState {
    /// Phase of the second cluster relative to the first, theta_2 - theta_1, in (-pi, pi].
    pub fn phase_difference(&self) -> f64 {
        self.phase_sin.atan2(self.phase_cos)
    }
}

/// The balanced asymmetric states of Appendix A, from the two roots of its final equation for
/// gamma = R1^2 + R2^2 (tex label eqn:cluster_2), smallest gamma first: where only one root
/// gives a state it is the paper's u_1; where both do, the larger-gamma one is u_2 (it is born at
/// sync and dies at the anti-phase state along the cut beta = 0.4 of Fig. 2(a), as the paper
/// describes u_2). For each, the member of its group orbit with R1 > R2 (the other is
/// R1 <-> R2 with the opposite phase difference). Found states come first (no allocation: the
/// scan asks at every grid point).
///
/// Two corrections make the printed formulas exact (see docs/paper.md): (i) Appendix A's
/// two-oscillator equations drop the factor 1/2 = 1 - eps of the coupling, so Eqs. (A9-A13)
/// hold with alpha/2 and beta/2 in place of alpha and beta; (ii) their angle is
/// theta_1 - theta_2, the opposite of the stated Delta phi = phi_2 - phi_1.
pub fn balanced_states(c2: f64, alpha: f64, beta: f64) -> [Option<BalancedState>; 2] {
    let mut states = [None, None];
    let discriminant = balanced_discriminant(c2, alpha, beta);
    let (a, b) = (alpha / 2.0, beta / 2.0);
    let denominator = 2.0 * b - 4.0 * a * c2 - 2.0 * b * c2 * c2;
    if discriminant < 0.0 || a == 0.0 || b == 0.0 || b * b == c2 * a * b {
        return states;
    }
    let one = 1.0 - a;
    // gamma = (P + s b sqrt(D)) / Q for s = +1, -1, with Q the denominator. Where Q is small
    // one root cancels (0/0 on the line Q = 0, where the other root runs off to infinity), so
    // that root is taken from the product of the roots instead: gamma_1 gamma_2 = K / Q with
    // K = (P^2 - b^2 D) / Q = -4 (a c2 - b) ((1 - a)^2 + b^2), a polynomial. Without this the
    // states along that line (beta = -4 alpha / 3 at c2 = 2) were reported missing.
    let p = one * (3.0 * b - 4.0 * a * c2 - b * c2 * c2);
    let k = -4.0 * (a * c2 - b) * (one * one + b * b);
    let root = discriminant.sqrt();
    // The sign for which P and s b sqrt(D) add without cancelling.
    let adding = if (p >= 0.0) == (b >= 0.0) { 1.0 } else { -1.0 };
    let mut found = 0;
    for sign in [1.0, -1.0] {
        let gamma = if sign == adding {
            (p + sign * b * root) / denominator
        } else {
            k / (p + adding * b * root)
        };
        if !gamma.is_finite() {
            continue;
        }
        let rho2 =
            2.0 * (a * a + b * b) / (b * b - c2 * a * b) * (one - gamma) * gamma + gamma * gamma;
        if !(gamma > 0.0 && rho2 > 0.0 && rho2 < gamma * gamma) {
            continue;
        }
        let rho = rho2.sqrt();
        let product = (gamma * gamma - rho2).sqrt(); // 2 R1 R2
        let cos = (-(one - gamma) * gamma / a - (gamma * gamma - rho2) / (2.0 * a)) / product;
        let sin = -(one - gamma) * rho / b / product;
        // On the circle exactly: rounding in the quotients above moves (cos, sin) off it.
        let norm = (cos * cos + sin * sin).sqrt();
        states[found] = Some(BalancedState {
            r1: ((gamma + rho) / 2.0).sqrt(),
            r2: ((gamma - rho) / 2.0).sqrt(),
            // Eqs. (A9, A10) give theta_1 - theta_2.
            phase_cos: cos / norm,
            phase_sin: -sin / norm,
            gamma,
        });
        found += 1;
    }
    if let [Some(first), Some(second)] = states {
        if second.gamma < first.gamma {
            states = [Some(second), Some(first)];
        }
    }
    states
}

/// The saddle-node curve of the most unbalanced cluster states in the limit eps -> 0,
/// Eq. (B8): alpha^2 + beta^2 - 1 - c2^2 = 0.
pub fn unbalanced_saddle_node(c2: f64, alpha: f64, beta: f64) -> f64 {
    alpha * alpha + beta * beta - 1.0 - c2 * c2
}

/// The two cluster singularities of Eqs. (9, 10), as (alpha, beta): where the eps -> 0
/// saddle node meets the transverse bifurcation of sync. The signs go together:
/// alpha = -(1 + s sqrt(3) c2)/2, beta = (-c2 + s sqrt(3))/2, s = +1 or -1.
pub fn cluster_singularities(c2: f64) -> [(f64, f64); 2] {
    let root3 = 3f64.sqrt();
    [1.0, -1.0].map(|s| (-(1.0 + s * root3 * c2) / 2.0, (-c2 + s * root3) / 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_states_come_smallest_gamma_first_with_their_phase_on_the_circle() {
        let mut found = [0; 2];
        for i in 0..60 {
            for j in 0..60 {
                let (alpha, beta) = (-1.0 + 3.0 * i as f64 / 59.0, -3.0 + 4.0 * j as f64 / 59.0);
                let states = balanced_states(2.0, alpha, beta);
                // Found states first.
                assert!(states[0].is_some() || states[1].is_none());
                if let [Some(first), Some(second)] = states {
                    assert!(first.gamma <= second.gamma);
                }
                for (k, state) in states.iter().enumerate() {
                    let Some(state) = state else { continue };
                    found[k] += 1;
                    let radius = state.phase_cos.hypot(state.phase_sin);
                    assert!((radius - 1.0).abs() < 1e-15, "{radius}");
                    let angle = state.phase_difference();
                    assert!((angle.cos() - state.phase_cos).abs() < 1e-15);
                    assert!((angle.sin() - state.phase_sin).abs() < 1e-15);
                    assert!(state.r1 >= state.r2 && state.r2 > 0.0);
                }
            }
        }
        // The window holds both kinds of points.
        assert!(found[0] > 100 && found[1] > 10, "{found:?}");
    }

    #[test]
    fn cluster_singularity_lies_on_both_curves() {
        for c2 in [0.0, 0.5, 2.0, -1.3] {
            for (alpha, beta) in cluster_singularities(c2) {
                assert!(sync_transverse(c2, alpha, beta).abs() < 1e-12);
                assert!(unbalanced_saddle_node(c2, alpha, beta).abs() < 1e-12);
            }
        }
        // The value the issue quotes for c2 = 2.
        let (alpha, beta) = cluster_singularities(2.0)[1];
        assert!((alpha - (2.0 * 3f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
        assert!((beta + (2.0 + 3f64.sqrt()) / 2.0).abs() < 1e-15);
    }
}
