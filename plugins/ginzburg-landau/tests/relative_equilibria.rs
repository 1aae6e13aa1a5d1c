//! Spatial cluster states of the Ginzburg-Landau field as relative equilibria: Newton-Krylov
//! from a simulated state with the phase and translation modes frozen, their leading
//! eigenvalues against the dense spectrum and a direct simulation, and branches of them in a
//! parameter, with an event located against the analytic dispersion relation.

mod common;

use common::{integrate, max_difference};

use clusterfold_framework::continuation::{
    Continuation, RelativeEquilibriumContinuation, RelativeEquilibriumPoint, SpecialKind,
    StopReason,
};
use clusterfold_framework::equilibria::{
    LeadingSpectrum, NewtonKrylov, RelativeEquilibriumSolution,
};
use clusterfold_framework::linalg::{eigenvalues, DMatrix, Preconditioner};
use clusterfold_framework::model::{
    Domain, FieldError, Model, ModelInfo, ParameterSpec, StateLayout, VectorField,
};
use clusterfold_framework::nalgebra::Complex;
use clusterfold_framework::symmetry::{
    continuous_generators, moving_generators, Generator, GroupFactor, Lattice, SymmetryGroup,
};
use clusterfold_ginzburg_landau::{analytic, GinzburgLandau};

use std::f64::consts::TAU;

/// (c2, alpha, beta, d_re, d_im) in the ensemble's multistable window, d = 1e-3.
fn parameters(beta: f64) -> Vec<f64> {
    vec![2.0, 1.12, beta, 1e-3, 0.0]
}

/// Two plateaus (W = 1 on [0.3, 0.7), W = 0.3 - 0.7 i elsewhere) on n points, L = 1.
fn two_plateaus(n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|j| {
            let x = j as f64 / n as f64;
            if (0.3..0.7).contains(&x) {
                [1.0, 0.0]
            } else {
                [0.3, -0.7]
            }
        })
        .collect()
}

/// The rotation rate <i W, f(W)> / |W|^2 of a state: the frequency guess.
fn rotation_rate(model: &GinzburgLandau, p: &[f64], x: &[f64]) -> f64 {
    let mut f = vec![0.0; x.len()];
    model.eval(x, p, &mut f).unwrap();
    let turning: f64 = x
        .chunks(2)
        .zip(f.chunks(2))
        .map(|(w, f)| w[0] * f[1] - w[1] * f[0])
        .sum();
    turning / x.iter().map(|v| v * v).sum::<f64>()
}

/// A settled two-wall state at `beta` (n = 256, T = 1500), refined by Newton-Krylov with the
/// generators that move it.
fn two_cluster_state(
    model: &GinzburgLandau,
    beta: f64,
) -> (Vec<f64>, Vec<Generator>, RelativeEquilibriumSolution) {
    let p = parameters(beta);
    let simulated = integrate(model, &p, &two_plateaus(model.grid().len()), 0.05, 1500.0);
    let (generators, fixing) = moving_generators(
        continuous_generators(model).unwrap(),
        model.layout(),
        &simulated,
        1e-8,
    );
    assert!(
        fixing.is_empty(),
        "a two-wall state is moved by phase and translation"
    );
    let omega = rotation_rate(model, &p, &simulated);
    let solution = NewtonKrylov::default()
        .solve_relative_equilibrium(model, &p, &generators, &simulated, &[omega, 0.0])
        .expect("Newton-Krylov from the simulated state");
    (simulated, generators, solution)
}

/// The co-moving Jacobian J - omega T_phase - c T_x as a dense matrix, column by column.
fn dense_co_moving_jacobian(
    model: &GinzburgLandau,
    p: &[f64],
    generators: &[Generator],
    solution: &RelativeEquilibriumSolution,
) -> DMatrix<f64> {
    let n = model.dimension();
    let mut a = DMatrix::zeros(n, n);
    let (mut e, mut column, mut tangent) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        e.fill(0.0);
        e[j] = 1.0;
        model
            .jacobian_vector_product(&solution.state, p, &e, &mut column)
            .unwrap();
        for (g, omega) in generators.iter().zip(&solution.frequencies) {
            g.apply(model.layout(), &e, &mut tangent);
            for (c, t) in column.iter_mut().zip(&tangent) {
                *c -= omega * t;
            }
        }
        for i in 0..n {
            a[(i, j)] = column[i];
        }
    }
    a
}

/// Continuation within [low, high] with four leading eigenvalues at each point.
fn following_within(low: f64, high: f64) -> RelativeEquilibriumContinuation {
    RelativeEquilibriumContinuation {
        continuation: Continuation::within(low, high),
        solver: NewtonKrylov::default(),
        spectrum: Some(LeadingSpectrum {
            count: 4,
            ..LeadingSpectrum::default()
        }),
    }
}

#[test]
fn a_simulated_two_wall_state_is_a_standing_relative_equilibrium() {
    let model = GinzburgLandau::on_grid(1, 256, 1.0).unwrap();
    let p = parameters(-1.7);
    let (simulated, _, solution) = two_cluster_state(&model, -1.7);
    assert!(
        solution.residual <= 1e-10,
        "residual {:e}",
        solution.residual
    );
    // The simulation had settled: Newton moves it little. The walls are mirror images, so the
    // pattern stands (drift 0 by the reflection symmetry).
    assert!(max_difference(&simulated, &solution.state) < 1e-4);
    let [omega, drift] = solution.frequencies[..] else {
        panic!()
    };
    assert!(drift.abs() < 1e-10, "drift {drift:e}");
    assert!(omega < -1.0, "it rotates with frequency {omega}");
    // Direct simulation from the solution: it only rotates, W(t) = exp(i omega t) W(0). The
    // distance to that rotation falls as dt^4 (ETDRK4's order) as dt halves: the limit is the
    // rotation itself, not a nearby motion.
    let tau = 3.0;
    let rotation = Complex::from_polar(1.0, omega * tau);
    let rotated: Vec<f64> = solution
        .state
        .chunks(2)
        .flat_map(|w| {
            let z = rotation * Complex::new(w[0], w[1]);
            [z.re, z.im]
        })
        .collect();
    let errors: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| max_difference(&integrate(&model, &p, &solution.state, dt, tau), &rotated))
        .collect();
    eprintln!("distance to the rotation at dt = 0.02, 0.01, 0.005: {errors:?}");
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((3.5..4.5).contains(&order), "order {order} from {errors:?}");
    }
    assert!(errors[2] < 1e-8, "{errors:?}");
    assert!(
        max_difference(&rotated, &solution.state) > 0.1,
        "it does rotate"
    );
}

#[test]
fn the_leading_eigenvalues_agree_with_the_dense_spectrum() {
    let model = GinzburgLandau::on_grid(1, 256, 1.0).unwrap();
    let p = parameters(-1.7);
    let (_, generators, solution) = two_cluster_state(&model, -1.7);
    let count = 6;
    let leading = LeadingSpectrum {
        count,
        ..LeadingSpectrum::default()
    }
    .compute(&model, &p, &generators, &solution)
    .unwrap();
    assert_eq!(leading.deflated, 2);
    let mut dense = eigenvalues(&dense_co_moving_jacobian(
        &model,
        &p,
        &generators,
        &solution,
    ))
    .unwrap();
    // The two neutral modes: the phase (0 exactly) and the translation (0 up to aliasing).
    dense.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    assert!(
        dense[0].norm() < 1e-8 && dense[1].norm() < 1e-6,
        "{:?}",
        &dense[..2]
    );
    let mut rest = dense[2..].to_vec();
    rest.sort_by(|a, b| b.re.total_cmp(&a.re));
    assert!(rest[0].re < -0.01, "the state is stable: {:?}", rest[0]);
    for (found, exact) in leading.values.iter().zip(&rest[..count]) {
        assert!(
            (found - exact).norm() < 1e-8,
            "leading {found} against dense {exact}"
        );
    }
}

/// The Ginzburg-Landau field with an advection term, W_t = F(W) - v dW/dx = F(W) + v T W
/// (T = -d/dx, the translation generator): it keeps the phase rotation and the translations
/// and loses the reflection. If W0 is a relative equilibrium of F, F(W0) = omega T_phase W0 +
/// c0 T W0, then W0 is one of the advected field with the same omega and drift rate c0 + v:
/// it travels with velocity v more.
struct Advected<'a> {
    model: &'a GinzburgLandau,
    velocity: f64,
    translation: Generator,
    info: ModelInfo,
    symmetry: SymmetryGroup,
}

impl<'a> Advected<'a> {
    fn new(model: &'a GinzburgLandau, velocity: f64) -> Self {
        let domain = model.domain().expect("a field");
        let symmetry = SymmetryGroup::new(
            model.layout().clone(),
            vec![
                GroupFactor::LatticeTranslations(Lattice::ring(domain.points())),
                GroupFactor::PhaseRotation,
            ],
        );
        Self {
            model,
            velocity,
            translation: Generator::translations(&domain).unwrap().remove(0),
            info: ModelInfo {
                name: "advected-ginzburg-landau".into(),
                version: "0".into(),
                description: "the Ginzburg-Landau field advected with velocity v".into(),
            },
            symmetry,
        }
    }

    /// out += v T x.
    fn advect(&self, x: &[f64], out: &mut [f64]) {
        let mut moved = vec![0.0; x.len()];
        self.translation.apply(self.layout(), x, &mut moved);
        for (o, m) in out.iter_mut().zip(moved) {
            *o += self.velocity * m;
        }
    }
}

impl VectorField for Advected<'_> {
    fn dimension(&self) -> usize {
        self.model.dimension()
    }

    fn parameters(&self) -> &[ParameterSpec] {
        self.model.parameters()
    }

    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        self.model.eval(x, p, dx)?;
        self.advect(x, dx);
        Ok(())
    }

    fn jacobian_vector_product(
        &self,
        x: &[f64],
        p: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), FieldError> {
        self.model.jacobian_vector_product(x, p, v, out)?;
        self.advect(v, out);
        Ok(())
    }

    fn has_analytic_jacobian_vector_product(&self) -> bool {
        true
    }

    /// The field's own: the inverse of its diffusion, without the advection (an
    /// approximation, which is all a preconditioner needs to be).
    fn preconditioner(
        &self,
        x: &[f64],
        p: &[f64],
        shift: Complex<f64>,
    ) -> Option<Box<dyn Preconditioner + '_>> {
        self.model.preconditioner(x, p, shift)
    }
}

impl Model for Advected<'_> {
    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn layout(&self) -> &StateLayout {
        self.model.layout()
    }

    fn symmetry(&self) -> &SymmetryGroup {
        &self.symmetry
    }

    fn domain(&self) -> Option<Domain> {
        self.model.domain()
    }
}

/// A travelling wave with its velocity unknown: the standing two-wall state of the advected
/// field, found by Newton-Krylov with the phase and the drift frozen from a guess that does
/// not move. The solver finds the drift rate c0 + v, the frequency and the state it started
/// from (to the solver's tolerance), and the co-moving spectrum, which the advection does not
/// change, with its two neutral modes deflated.
#[test]
fn newton_krylov_finds_a_travelling_waves_unknown_velocity() {
    let model = GinzburgLandau::on_grid(1, 256, 1.0).unwrap();
    let p = parameters(-1.7);
    let (_, generators, standing) = two_cluster_state(&model, -1.7);
    let [omega, drift] = standing.frequencies[..] else {
        panic!()
    };
    let velocity = 0.013;
    let advected = Advected::new(&model, velocity);
    let frozen = continuous_generators(&advected).unwrap();
    assert_eq!(frozen, generators, "phase and translation");
    let travelling = NewtonKrylov::default()
        .solve_relative_equilibrium(
            &advected,
            &p,
            &frozen,
            &standing.state,
            &[omega + 0.02, 0.0],
        )
        .expect("Newton-Krylov for the travelling wave");
    assert!(travelling.residual <= 1e-10, "{:e}", travelling.residual);
    let [found_omega, found_drift] = travelling.frequencies[..] else {
        panic!()
    };
    eprintln!(
        "standing: omega {omega}, drift {drift:e}; advected: omega {found_omega}, drift \
         {found_drift}, {} Newton steps",
        travelling.iterations
    );
    assert!(
        (found_drift - (drift + velocity)).abs() < 1e-9,
        "drift rate {found_drift} for velocity {velocity} (standing: {drift:e})"
    );
    assert!(
        (found_omega - omega).abs() < 1e-9,
        "frequency {found_omega} against {omega}"
    );
    let moved = max_difference(&travelling.state, &standing.state);
    assert!(moved < 1e-8, "the profile moved by {moved:e}");

    let spectrum = |field: &dyn Model, solution| {
        LeadingSpectrum {
            count: 4,
            ..LeadingSpectrum::default()
        }
        .compute(field, &p, &frozen, solution)
        .unwrap()
    };
    let (advected_spectrum, standing_spectrum) = (
        spectrum(&advected, &travelling),
        spectrum(&model, &standing),
    );
    assert_eq!(advected_spectrum.deflated, 2);
    for (a, b) in advected_spectrum
        .values
        .iter()
        .zip(&standing_spectrum.values)
    {
        assert!(
            (a - b).norm() < 1e-8,
            "co-moving eigenvalue {a} against {b}"
        );
    }
}

/// The uniform state is fixed by translations: only its phase is frozen. Followed in beta
/// from -1.2 down, it loses stability where the first Fourier mode k = 2 pi / L does,
/// 1 - beta^2 - 2 beta c2 = (1 + alpha + d_re k^2)^2, as a double real eigenvalue (the modes
/// cos kx and sin kx): a branch point, located to the analytic beta.
#[test]
fn the_uniform_branch_loses_stability_at_the_dispersion_relations_beta() {
    let model = GinzburgLandau::on_grid(1, 32, 1.0).unwrap();
    let p = parameters(-1.2);
    let uniform: Vec<f64> = (0..32).flat_map(|_| [1.0, 0.0]).collect();
    let (generators, fixing) = moving_generators(
        continuous_generators(&model).unwrap(),
        model.layout(),
        &uniform,
        1e-8,
    );
    assert_eq!(generators, vec![Generator::PhaseRotation]);
    assert_eq!(fixing.len(), 1);
    let start = NewtonKrylov::default()
        .solve_relative_equilibrium(&model, &p, &generators, &uniform, &[-1.9])
        .unwrap();
    assert!((start.frequencies[0] + 2.0).abs() < 1e-10, "omega = -c2");
    let mut options = following_within(-1.6, -1.2);
    options.continuation.step = 0.02;
    options.continuation.location_tolerance = 1e-10;
    let mut seen = 0;
    let branch = options.follow(&model, &p, 2, &generators, &start, -1.0, &mut |_| {
        seen += 1;
        true
    });
    assert_eq!(branch.stop, StopReason::ParameterBound);
    assert_eq!(seen, branch.points.len());
    let k = TAU;
    let a = 1.0 + 1.12 + 1e-3 * k * k;
    // beta^2 + 2 c2 beta + a^2 - 1 = 0, the root nearer zero.
    let expected = -2.0 + (4.0 - (a * a - 1.0)).sqrt();
    assert_eq!(branch.events.len(), 1, "{:?}", branch.events);
    let event = &branch.events[0];
    assert_eq!(event.kind, SpecialKind::BranchPoint);
    assert_eq!((event.unstable_before, event.unstable_after), (0, 2));
    assert!(
        (event.point.parameter - expected).abs() < 1e-8,
        "located at {} against {expected}",
        event.point.parameter
    );
    let at = analytic::uniform_mode_exponents(&parameters(event.point.parameter), k);
    assert!(at[0].re.abs() < 1e-7);
    // Along the branch the state stays uniform with omega = -c2, and the leading exponent is
    // the k = 2 pi mode's.
    for point in &branch.points {
        assert_eq!(point.frequencies.len(), 1, "one rate: the phase's");
        assert!((point.frequencies[0] + 2.0).abs() < 1e-9);
        let exact = analytic::uniform_mode_exponents(&parameters(point.parameter), k)[0];
        assert!(
            (point.leading[0] - exact).norm() < 1e-8,
            "{} vs {exact}",
            point.leading[0]
        );
    }
}

/// The two-wall state followed in beta: every point is a relative equilibrium at its own
/// parameter, and the branch reaches the state simulated independently at beta = -1.6.
#[test]
fn the_two_wall_branch_in_beta_reaches_the_state_simulated_there() {
    let model = GinzburgLandau::on_grid(1, 256, 1.0).unwrap();
    let (_, generators, start) = two_cluster_state(&model, -1.7);
    let mut options = following_within(-1.7, -1.58);
    options.continuation.step = 0.01;
    options.continuation.max_step = 0.02;
    let branch = options.follow(
        &model,
        &parameters(-1.7),
        2,
        &generators,
        &start,
        1.0,
        &mut |_| true,
    );
    assert_eq!(branch.stop, StopReason::ParameterBound, "{:?}", branch.stop);
    assert!(branch.events.is_empty(), "{:?}", branch.events);
    // Steps are arclength in |dz|^2 = |dx|^2 / N + |d omega|^2 + d beta^2 (N = 256 points):
    // the first secant is the first step (0.01) up to the corrector's curvature correction
    // (Pythagoras: never shorter; relatively of order (curvature x step)^2), and no secant
    // exceeds the largest step.
    let secant = |a: &RelativeEquilibriumPoint, b: &RelativeEquilibriumPoint| {
        let state: f64 = a
            .state
            .iter()
            .zip(&b.state)
            .map(|(x, y)| (x - y).powi(2))
            .sum();
        let rates: f64 = a
            .frequencies
            .iter()
            .zip(&b.frequencies)
            .map(|(x, y)| (x - y).powi(2))
            .sum();
        (state / 256.0 + rates + (a.parameter - b.parameter).powi(2)).sqrt()
    };
    let first = secant(&branch.points[0], &branch.points[1]);
    assert!(
        (0.01..0.01 * (1.0 + 1e-3)).contains(&first),
        "first secant {first}"
    );
    let state_part: f64 = branch.points[0]
        .state
        .iter()
        .zip(&branch.points[1].state)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        / 256.0;
    // The state's share of the step (measured: 0.15) is what the weight 1 / N scales.
    assert!(
        state_part.sqrt() > 0.1 * first,
        "the state moves along the branch"
    );
    for pair in branch.points.windows(2) {
        assert!(secant(&pair[0], &pair[1]) < 0.02 * 1.01);
    }
    for point in &branch.points {
        assert_eq!(point.unstable, 0, "stable along the way");
        let check = NewtonKrylov::default()
            .solve_relative_equilibrium(
                &model,
                &parameters(point.parameter),
                &generators,
                &point.state,
                &point.frequencies,
            )
            .unwrap();
        assert_eq!(
            check.iterations, 0,
            "a solution at beta = {}",
            point.parameter
        );
    }
    // From the branch point nearest -1.6, Newton at -1.6 lands on the simulated state.
    let nearest = branch
        .points
        .iter()
        .min_by(|a, b| {
            (a.parameter + 1.6)
                .abs()
                .total_cmp(&(b.parameter + 1.6).abs())
        })
        .unwrap();
    let on_branch = NewtonKrylov::default()
        .solve_relative_equilibrium(
            &model,
            &parameters(-1.6),
            &generators,
            &nearest.state,
            &nearest.frequencies,
        )
        .unwrap();
    let (_, _, simulated) = two_cluster_state(&model, -1.6);
    assert!(
        (on_branch.frequencies[0] - simulated.frequencies[0]).abs() < 1e-9,
        "{} vs {}",
        on_branch.frequencies[0],
        simulated.frequencies[0]
    );
    let amplitudes = |x: &[f64]| {
        let mut r: Vec<f64> = x.chunks(2).map(|w| w[0].hypot(w[1])).collect();
        r.sort_by(f64::total_cmp);
        r
    };
    assert!(max_difference(&amplitudes(&on_branch.state), &amplitudes(&simulated.state)) < 1e-8);
}

/// The two-wall state followed in d_re: it exists below the diffusion at which the uniform
/// state's first mode k = 2 pi / L stabilises, 1 - beta^2 - 2 beta c2 = (1 + alpha + d k^2)^2,
/// and its branch ends there, on the uniform state (the tip of the pitchfork it is born in):
/// a branch point located at the analytic d, where the pattern has vanished.
#[test]
fn the_two_wall_branch_in_diffusion_ends_on_the_uniform_state_at_its_mode_one_instability() {
    let model = GinzburgLandau::on_grid(1, 256, 1.0).unwrap();
    let (_, generators, start) = two_cluster_state(&model, -1.7);
    let mut options = following_within(1e-3, 1e-2);
    options.continuation.location_tolerance = 1e-10;
    let branch = options.follow(
        &model,
        &parameters(-1.7),
        3,
        &generators,
        &start,
        1.0,
        &mut |_| true,
    );
    assert_eq!(branch.stop, StopReason::ClustersMerged, "{:?}", branch.stop);
    assert_eq!(branch.events.len(), 1, "{:?}", branch.events);
    let event = &branch.events[0];
    assert_eq!(event.kind, SpecialKind::BranchPoint);
    let (beta, c2, alpha, k) = (-1.7f64, 2.0, 1.12, TAU);
    let expected = ((1.0 - beta * beta - 2.0 * beta * c2).sqrt() - 1.0 - alpha) / (k * k);
    assert!(
        (event.point.parameter - expected).abs() < 1e-9,
        "located at d = {} against {expected}",
        event.point.parameter
    );
    // There the field is uniform: the uniform frequency -c2, no pattern left to translate.
    assert!((event.point.frequencies[0] + c2).abs() < 1e-6);
    assert!(event.point.orbit_tangents[1] < 1e-3);
    // On the way the pattern fades continuously: the translation tangent decreases.
    let tangents: Vec<f64> = branch.points.iter().map(|p| p.orbit_tangents[1]).collect();
    assert!(tangents.windows(2).all(|w| w[1] < w[0]), "{tangents:?}");
}
