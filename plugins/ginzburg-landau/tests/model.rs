//! The Ginzburg-Landau plugin against mathematics: conformance (equivariance, J v, the
//! semilinear split), exact solutions (the uniform oscillator, plane waves), the growth rate
//! of a Fourier mode of the uniform state, 1D against 2D, and ETDRK4's order in dt.

mod common;

use common::{integrate, max_difference};

use clusterfold_framework::integrate::{solve, Etdrk4, Sampling, Trajectory};
use clusterfold_framework::model::VectorField;
use clusterfold_framework::nalgebra::Complex;
use clusterfold_framework::plugin::ModelSpec;
use clusterfold_framework::testing::Conformance;
use clusterfold_ginzburg_landau::{analytic, from_spec, GinzburgLandau, C2};

use std::f64::consts::TAU;

/// (c2, alpha, beta, d_re, d_im).
fn parameters(c2: f64, alpha: f64, beta: f64, d_re: f64, d_im: f64) -> Vec<f64> {
    vec![c2, alpha, beta, d_re, d_im]
}

/// The grid values of W(x, y) as the model's state.
fn sample(model: &GinzburgLandau, w: impl Fn(f64, f64) -> Complex<f64>) -> Vec<f64> {
    (0..model.grid().len())
        .flat_map(|j| {
            let (x, y) = model.grid().coordinates(j);
            let z = w(x, y);
            [z.re, z.im]
        })
        .collect()
}

#[test]
fn the_model_passes_the_conformance_harness_in_1d_and_2d() {
    let p = parameters(2.0, 1.12, -1.6, 0.02, -0.01);
    for model in [
        GinzburgLandau::on_grid(1, 24, 1.0).unwrap(),
        GinzburgLandau::on_grid(2, 8, 2.0).unwrap(),
    ] {
        let report = Conformance::default()
            .check(&model, &p)
            .expect("conformance");
        assert!(report.semilinear.expect("a semilinear field") < 1e-12);
        assert_eq!(report.named_states_solved, vec!["uniform".to_string()]);
    }
}

#[test]
fn a_uniform_field_evolves_as_one_stuart_landau_oscillator() {
    let model = GinzburgLandau::on_grid(1, 16, 1.0).unwrap();
    let p = parameters(1.7, 1.12, -1.6, 0.01, 0.004);
    let w0 = Complex::new(0.2, 0.1);
    let x0 = sample(&model, |_, _| w0);
    let t_end = 5.0;
    let x = integrate(&model, &p, &x0, 0.002, t_end);
    let exact = analytic::uniform_oscillator(w0, p[C2], t_end);
    for pair in x.chunks_exact(2) {
        let error = (Complex::new(pair[0], pair[1]) - exact).norm();
        assert!(error < 1e-10, "|W - W_exact| = {error:e}");
    }
}

#[test]
fn plane_waves_are_exact_without_global_coupling() {
    // L = 2 pi: wavenumber k = 3 is mode 3. R^2 = 1 - d_re k^2, omega = c2 R^2 + d_im k^2.
    let model = GinzburgLandau::on_grid(1, 32, TAU).unwrap();
    let p = parameters(1.3, 0.0, 0.0, 0.02, 0.01);
    let k = 3.0;
    let (r_squared, omega) = analytic::plane_wave(p[0], p[3], p[4], k).unwrap();
    let r = r_squared.sqrt();
    let x0 = sample(&model, |x, _| Complex::from_polar(r, k * x));
    let t_end = 3.0;
    // ETDRK4 treats the cubic term explicitly, so the wave is exact only up to its O(dt^4)
    // error: 1.3e-10 at dt = 0.005, under 1e-11 at dt = 0.0025.
    let x = integrate(&model, &p, &x0, 0.0025, t_end);
    let exact = sample(&model, |x, _| Complex::from_polar(r, k * x - omega * t_end));
    let error = max_difference(&x, &exact);
    assert!(error < 1e-10, "plane wave error {error:e}");
}

#[test]
fn a_single_mode_grows_at_the_analytic_rate_with_global_coupling() {
    // L = 1, mode 2: k = 4 pi. With A = alpha + d_re k^2, B = beta + d_im k^2 the rate is
    // -(1 + A) + sqrt(1 - B^2 - 2 B c2) (real and positive here).
    let model = GinzburgLandau::on_grid(1, 32, 1.0).unwrap();
    let p = parameters(2.0, 0.2, -1.6, 1e-3, 5e-4);
    let k = 2.0 * TAU;
    let rate = analytic::uniform_mode_exponents(&p, k)[0];
    assert!(
        rate.im == 0.0 && rate.re > 0.5,
        "the test wants a real growing mode: {rate}"
    );
    // The eigenvector (xi, eta) of [[a, b], [c, d]] for rate: (b, rate - a).
    let m = analytic::uniform_mode_matrix(&p, k);
    let (xi, eta) = (m[0][1], rate.re - m[0][0]);
    let epsilon = 1e-7 / (xi * xi + eta * eta).sqrt();
    let u0 = Complex::new(xi, eta) * epsilon;
    let x0 = sample(&model, |x, _| 1.0 + u0 * (k * x).cos());
    let t_end = 4.0;
    let x = integrate(&model, &p, &x0, 0.005, t_end);
    // u(T) = W(T) e^{i c2 T} - 1, projected on cos(k x).
    let frame = Complex::from_polar(1.0, p[C2] * t_end);
    let n = model.grid().len();
    let projection: Complex<f64> = (0..n)
        .map(|j| {
            let (xj, _) = model.grid().coordinates(j);
            (Complex::new(x[2 * j], x[2 * j + 1]) * frame - 1.0) * (k * xj).cos()
        })
        .sum::<Complex<f64>>()
        * (2.0 / n as f64);
    let measured = (projection.norm() / u0.norm()).ln() / t_end;
    assert!(
        (measured - rate.re).abs() < 1e-5,
        "measured growth {measured}, analytic {}",
        rate.re
    );
    // The perturbation stays on its eigenvector: u(T) is parallel to u0.
    let angle = (projection / u0).arg();
    assert!(angle.abs() < 1e-5, "the mode turned by {angle}");
}

#[test]
fn a_field_of_x_alone_evolves_the_same_in_1d_and_2d() {
    let p = parameters(2.0, 0.6, -1.2, 0.01, 0.005);
    let line = GinzburgLandau::on_grid(1, 16, 1.0).unwrap();
    let plane = GinzburgLandau::on_grid(2, 16, 1.0).unwrap();
    let w = |x: f64, _| Complex::new(0.6 + 0.3 * (TAU * x).cos(), 0.2 * (2.0 * TAU * x).sin());
    let x1 = integrate(&line, &p, &sample(&line, w), 0.01, 2.0);
    let x2 = integrate(&plane, &p, &sample(&plane, w), 0.01, 2.0);
    for row in x2.chunks_exact(x1.len()) {
        let error = max_difference(row, &x1);
        assert!(
            error < 1e-12,
            "a row of the 2D field differs from the 1D field by {error:e}"
        );
    }
    // And the field did change: the test would pass trivially on a frozen state.
    assert!(max_difference(&x1, &sample(&line, w)) > 0.1);
}

/// Errors of ETDRK4 at dt, dt/2, dt/4, dt/8 against a run at dt/80, and the observed orders.
fn observed_orders(model: &GinzburgLandau, p: &[f64], x0: &[f64], dt: f64) -> Vec<f64> {
    let t_end = 2.0;
    let reference = integrate(model, p, x0, dt / 80.0, t_end);
    let errors: Vec<f64> = (0..4)
        .map(|i| {
            let x = integrate(model, p, x0, dt / f64::from(1 << i), t_end);
            max_difference(&x, &reference)
        })
        .collect();
    errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect()
}

#[test]
fn etdrk4_is_fourth_order_in_1d_and_2d_with_real_and_complex_diffusion() {
    for (dimension, points) in [(1, 32), (2, 16)] {
        let model = GinzburgLandau::on_grid(dimension, points, TAU).unwrap();
        let x0 = sample(&model, |x, y| {
            Complex::new(
                0.7 + 0.3 * x.cos() * y.cos(),
                0.2 * (x + 2.0 * y).sin() - 0.1,
            )
        });
        for d_im in [0.0, 0.03] {
            let p = parameters(1.5, 0.3, -0.8, 0.05, d_im);
            let orders = observed_orders(&model, &p, &x0, 0.2);
            eprintln!("{dimension}D, d_im = {d_im}: observed orders {orders:?}");
            for order in &orders {
                assert!(
                    (3.7..4.4).contains(order),
                    "{dimension}D, d_im = {d_im}: orders {orders:?}"
                );
            }
        }
    }
}

#[test]
fn the_integral_coupling_scales_the_mean_by_the_domain_measure() {
    // A uniform field feels kappa (L^D - 1) W under the integral form and nothing under the
    // mean form.
    let p = parameters(2.0, 0.5, -0.7, 0.01, 0.0);
    let spec = ModelSpec {
        units: None,
        options: "length = 2.0\npoints = 8\ndimension = 2\ncoupling = \"integral\""
            .parse()
            .unwrap(),
    };
    let model = from_spec(&spec).unwrap();
    let w = Complex::new(0.4, 0.3);
    let x = sample(&model, |_, _| w);
    let mut dx = vec![0.0; x.len()];
    model.eval(&x, &p, &mut dx).unwrap();
    let kappa = Complex::new(p[1], p[2]);
    let expected = w - Complex::new(1.0, p[0]) * w.norm_sqr() * w + kappa * (4.0 - 1.0) * w;
    for pair in dx.chunks_exact(2) {
        assert!((Complex::new(pair[0], pair[1]) - expected).norm() < 1e-14);
    }
}

#[test]
fn bad_options_are_refused_by_key() {
    let refuse = |options: &str, units: Option<usize>| {
        let spec = ModelSpec {
            units,
            options: options.parse().unwrap(),
        };
        from_spec(&spec).unwrap_err().to_string()
    };
    assert!(refuse("dimension = 3", None).contains("options.dimension"));
    assert!(refuse("points = 1", None).contains("options.points"));
    assert!(refuse("length = -1.0", None).contains("options.length"));
    assert!(refuse("coupling = \"sum\"", None).contains("options.coupling"));
    assert!(refuse("spacing = 0.1", None).contains("options.spacing"));
    assert!(refuse("", Some(64)).contains("options.points"));
    assert!(refuse("dimension = 2\npoints = 100000", None).contains("options.points"));
}

#[test]
fn the_uniform_states_transverse_spectrum_is_the_dispersion_relation() {
    use clusterfold_framework::equilibria::{ClusterState, Newton};
    use clusterfold_framework::reduce::ClusterField;
    // Complex d and global coupling, an unstable band and stable modes: n = 16 on L = 1 has
    // the modes m = -8..7, so 15 nonzero wavenumbers with two exponents each.
    let model = GinzburgLandau::on_grid(1, 16, 1.0).unwrap();
    let p = parameters(2.0, 0.2, -1.6, 1e-3, 5e-4);
    let state = ClusterState::solve_named(&model, "uniform", &p, &Newton::default()).unwrap();
    let field = ClusterField::new(&model, state.partition.clone()).unwrap();
    let stability = state.stability(&field, &p, 1e-8).unwrap();
    assert_eq!(stability.integrity.len(), 1);
    let computed = &stability.integrity[0].exponents.eigenvalues;
    let mut expected: Vec<Complex<f64>> = (1..16)
        .flat_map(|j| {
            let m = if j < 8 { j as f64 } else { j as f64 - 16.0 };
            analytic::uniform_mode_exponents(&p, TAU * m)
        })
        .collect();
    expected.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    assert_eq!(computed.len(), expected.len());
    for (c, e) in computed.iter().zip(&expected) {
        assert!(
            (c - e).norm() < 1e-9,
            "computed {c}, dispersion relation {e}"
        );
    }
    // Modes m = +-1 to +-4 grow (rates 0.96, 0.83, 0.60, 0.29; m = 5 decays at -0.14), so
    // eight exponents are unstable; the reduced spectrum is -2 with the phase mode removed.
    let growing = expected.iter().filter(|e| e.re > 1e-8).count();
    assert_eq!((growing, stability.unstable_integrity), (8, 8));
    assert_eq!(stability.unstable_reduced, 0);
    assert!((stability.system_orbit.eigenvalues[0].re + 2.0).abs() < 1e-9);
}

/// Settles a two-plateau field at diffusion d and returns (the share eps of the larger-
/// amplitude plateau that the mean field implies, <W> = eps W_1 + (1 - eps) W_2, its centre
/// value W_1, the other plateau's centre value W_2), in the frame where W_1 is real and
/// positive. (Counting points would give a share biased by where the wall points are put.)
fn settled_plateaus(d: f64) -> (f64, Complex<f64>, Complex<f64>) {
    use clusterfold_framework::clusters::{ClusterDetection, ClusterOrder};
    let n = 512;
    let model = GinzburgLandau::on_grid(1, n, 1.0).unwrap();
    let p = parameters(2.0, 1.12, -1.7, d, 0.0);
    let x0 = sample(&model, |x, _| {
        if (0.3..0.7).contains(&x) {
            Complex::new(1.0, 0.0)
        } else {
            Complex::new(0.3, -0.7)
        }
    });
    let x = integrate(&model, &p, &x0, 0.05, 1500.0);
    let found = ClusterDetection {
        tolerance: 0.03,
        min_fraction: 0.05,
        order: ClusterOrder::Amplitude,
    }
    .detect(&x, 2)
    .unwrap();
    assert_eq!(found.clusters.len(), 2, "d = {d}: not a two-plateau state");
    let w = |j: usize| Complex::new(x[2 * j], x[2 * j + 1]);
    // The plateau centres: the points of largest and smallest |W|.
    let by_amplitude = |a: &usize, b: &usize| w(*a).norm().total_cmp(&w(*b).norm());
    let high = w((0..n).max_by(by_amplitude).unwrap());
    let low = w((0..n).min_by(by_amplitude).unwrap());
    let frame = high.conj() / high.norm();
    let mean = (0..n).map(w).sum::<Complex<f64>>() / n as f64;
    let difference = high - low;
    let eps = ((mean - low) * difference.conj()).re / difference.norm_sqr();
    (eps, high * frame, low * frame)
}

#[test]
fn as_diffusion_vanishes_the_plateaus_approach_the_ensembles_two_cluster_state() {
    use clusterfold_framework::equilibria::{ClusterState, Newton};
    use clusterfold_framework::reduce::ClusterField;
    use clusterfold_framework::symmetry::Partition;
    use clusterfold_stuart_landau::StuartLandau;
    // The ensemble's two-cluster state at the plateau's fraction eps (the reduction with a
    // continuous cluster fraction), started from the plateau values.
    let ensemble = StuartLandau::new(2);
    let reduced = ClusterField::new(&ensemble, Partition::new(&[1, 1]).unwrap())
        .unwrap()
        .with_cluster_fraction()
        .unwrap();
    let mismatch = |d: f64| {
        let (fraction, high, low) = settled_plateaus(d);
        let p = [2.0, 1.12, -1.7, fraction];
        let state = ClusterState::solve_reduced(
            &reduced,
            &[high.re, high.im, low.re, low.im],
            Some(-2.0),
            &p,
            &Newton::default(),
        )
        .unwrap();
        let c = &state.clusters;
        let (w1, w2) = (Complex::new(c[0], c[1]), Complex::new(c[2], c[3]));
        let ensemble_phase = (w2 / w1).arg();
        let errors = [
            (w1.norm() - high.norm()).abs(),
            (w2.norm() - low.norm()).abs(),
            (ensemble_phase - (low / high).arg()).abs(),
        ];
        errors.into_iter().fold(0.0, f64::max)
    };
    // The walls' share of the mean field shrinks as sqrt(d): each quartering of d should
    // about halve the mismatch (measured: 2.3e-2, 1.3e-2, 6.7e-3).
    let errors: Vec<f64> = [4e-4, 1e-4, 2.5e-5].into_iter().map(mismatch).collect();
    eprintln!("plateaus against the ensemble at d = 4e-4, 1e-4, 2.5e-5: {errors:?}");
    for pair in errors.windows(2) {
        assert!(
            pair[1] < 0.65 * pair[0],
            "no sqrt(d) convergence: {errors:?}"
        );
    }
    assert!(
        errors[2] < 1e-2,
        "the plateaus miss the ensemble's state: {errors:?}"
    );
}

#[test]
fn a_shortened_last_step_and_samples_between_steps_stay_on_the_exact_solution() {
    // dt = 0.003 does not divide t_end = 1, so the last step is shortened (its own
    // coefficients), and the samples at k / 7 fall inside steps (ETDRK4's dense output).
    let model = GinzburgLandau::on_grid(1, 8, 1.0).unwrap();
    let p = parameters(1.7, 1.12, -1.6, 0.01, 0.004);
    let w0 = Complex::new(0.2, 0.1);
    let x0 = sample(&model, |_, _| w0);
    let mut trajectory = Trajectory::default();
    let solution = solve(
        &model,
        &p,
        &Etdrk4::new(0.003),
        0.0,
        1.0,
        &x0,
        &Sampling::uniform(0.0, 1.0, 8),
        &mut trajectory,
    )
    .unwrap();
    assert_eq!(solution.time, 1.0);
    assert_eq!(trajectory.times.len(), 8);
    for (k, &t) in trajectory.times.iter().enumerate() {
        let exact = analytic::uniform_oscillator(w0, p[C2], t);
        let state = trajectory.state(k);
        let error = (Complex::new(state[0], state[1]) - exact).norm();
        assert!(error < 1e-9, "t = {t}: |W - W_exact| = {error:e}");
    }
}
