//! Convergence orders of every integrator against exact solutions.

use std::f64::consts::PI;

use clusterfold_framework::integrate::{
    solve, AdamsBashforthMoulton, DormandPrince, IntegrationError, Integrator, Rk4, Rosenbrock,
    Sampling, Trajectory,
};
use clusterfold_framework::model::{FieldError, ParameterSpec, VectorField};
use clusterfold_framework::nalgebra::DMatrix;

/// One Stuart-Landau oscillator W' = W - (1 + i c2)|W|^2 W, whose solution is known in closed
/// form: R(t) = (1 + c e^{-2t})^{-1/2}, c = 1/R0^2 - 1, and
/// phi(t) = phi0 - c2 (t + ln((1 + c e^{-2t}) / (1 + c)) / 2).
struct Oscillator {
    parameters: Vec<ParameterSpec>,
}

impl Oscillator {
    fn new() -> Self {
        Self {
            parameters: vec![ParameterSpec::new("c2", 2.0, "shear")],
        }
    }

    fn exact(x0: &[f64], c2: f64, t: f64) -> [f64; 2] {
        let r0 = x0[0].hypot(x0[1]);
        let phi0 = x0[1].atan2(x0[0]);
        let c = 1.0 / (r0 * r0) - 1.0;
        let decay = c * (-2.0 * t).exp();
        let r = 1.0 / (1.0 + decay).sqrt();
        let phi = phi0 - c2 * (t + 0.5 * ((1.0 + decay) / (1.0 + c)).ln());
        [r * phi.cos(), r * phi.sin()]
    }
}

impl VectorField for Oscillator {
    fn dimension(&self) -> usize {
        2
    }
    fn parameters(&self) -> &[ParameterSpec] {
        &self.parameters
    }
    fn eval(&self, x: &[f64], p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let (u, v, c2) = (x[0], x[1], p[0]);
        let r2 = u * u + v * v;
        dx[0] = u - (u - c2 * v) * r2;
        dx[1] = v - (v + c2 * u) * r2;
        Ok(())
    }
}

/// x' = A x with eigenvalues -1 and -stiffness: A = S diag(-1, -k) S^-1, S = [[1, 1], [1, -1]].
struct StiffLinear {
    stiffness: f64,
}

impl StiffLinear {
    fn matrix(&self) -> [[f64; 2]; 2] {
        let (a, b) = (-1.0, -self.stiffness);
        [
            [(a + b) / 2.0, (a - b) / 2.0],
            [(a - b) / 2.0, (a + b) / 2.0],
        ]
    }
    fn exact(&self, x0: &[f64], t: f64) -> [f64; 2] {
        let slow = (x0[0] + x0[1]) / 2.0 * (-t).exp();
        let fast = (x0[0] - x0[1]) / 2.0 * (-self.stiffness * t).exp();
        [slow + fast, slow - fast]
    }
}

impl VectorField for StiffLinear {
    fn dimension(&self) -> usize {
        2
    }
    fn parameters(&self) -> &[ParameterSpec] {
        &[]
    }
    fn eval(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) -> Result<(), FieldError> {
        let a = self.matrix();
        dx[0] = a[0][0] * x[0] + a[0][1] * x[1];
        dx[1] = a[1][0] * x[0] + a[1][1] * x[1];
        Ok(())
    }
    fn jacobian(
        &self,
        _x: &[f64],
        _p: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), FieldError> {
        let a = self.matrix();
        for i in 0..2 {
            for j in 0..2 {
                jacobian[(i, j)] = a[i][j];
            }
        }
        Ok(())
    }
}

const X0: [f64; 2] = [0.3, 0.1];
const C2: f64 = 2.0;
const T_END: f64 = 2.0;

fn final_error(integrator: &dyn Integrator) -> f64 {
    let field = Oscillator::new();
    let mut trajectory = Trajectory::default();
    let solution = solve(
        &field,
        &[C2],
        integrator,
        0.0,
        T_END,
        &X0,
        &Sampling::Final,
        &mut trajectory,
    )
    .unwrap();
    let exact = Oscillator::exact(&X0, C2, T_END);
    (solution.state[0] - exact[0]).hypot(solution.state[1] - exact[1])
}

/// Observed order log2(e(h) / e(h/2)) for the two finest of a halving sequence.
fn observed_orders(make: impl Fn(f64) -> Box<dyn Integrator>, steps: &[f64]) -> Vec<f64> {
    let errors: Vec<f64> = steps
        .iter()
        .map(|&h| final_error(make(h).as_ref()))
        .collect();
    errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect()
}

#[test]
fn rk4_converges_with_order_four() {
    let orders = observed_orders(|h| Box::new(Rk4::new(h)), &[0.1, 0.05, 0.025, 0.0125]);
    for order in &orders {
        assert!((order - 4.0).abs() < 0.25, "observed orders {orders:?}");
    }
}

#[test]
fn adams_bashforth_moulton_converges_with_order_four() {
    let orders = observed_orders(
        |h| Box::new(AdamsBashforthMoulton::new(h)),
        &[0.02, 0.01, 0.005, 0.0025],
    );
    for order in &orders {
        assert!((order - 4.0).abs() < 0.3, "observed orders {orders:?}");
    }
}

#[test]
fn rosenbrock_converges_with_order_two() {
    // The oscillator needs the finite-difference Jacobian, which is accurate to ~1e-10 and
    // does not limit a second-order method at these steps.
    let orders = observed_orders(|h| Box::new(Rosenbrock::new(h)), &[0.04, 0.02, 0.01, 0.005]);
    for order in &orders {
        assert!((order - 2.0).abs() < 0.2, "observed orders {orders:?}");
    }
}

#[test]
fn dormand_prince_error_tracks_tolerance() {
    let mut previous = f64::INFINITY;
    for exponent in [4, 6, 8, 10] {
        let tol = 10f64.powi(-exponent);
        let error = final_error(&DormandPrince::new(tol, tol));
        // The global error of a 5(4) pair stays within a small multiple of the tolerance
        // and falls as the tolerance falls.
        assert!(error < 10.0 * tol, "tol {tol:e}: error {error:e}");
        assert!(
            error < previous,
            "tol {tol:e}: error {error:e} did not fall"
        );
        previous = error;
    }
}

#[test]
fn dense_output_matches_the_exact_solution_between_steps() {
    let field = Oscillator::new();
    let times: Vec<f64> = (0..=97).map(|i| i as f64 * T_END / 97.0).collect();
    let cases: Vec<(Box<dyn Integrator>, f64)> = vec![
        (Box::new(DormandPrince::new(1e-9, 1e-9)), 1e-8),
        (Box::new(Rk4::new(0.01)), 1e-8),
        (Box::new(AdamsBashforthMoulton::new(0.01)), 1e-7),
    ];
    for (integrator, tolerance) in cases {
        let mut trajectory = Trajectory::default();
        solve(
            &field,
            &[C2],
            integrator.as_ref(),
            0.0,
            T_END,
            &X0,
            &Sampling::Times(times.clone()),
            &mut trajectory,
        )
        .unwrap();
        assert_eq!(trajectory.times, times);
        for (i, &t) in times.iter().enumerate() {
            let exact = Oscillator::exact(&X0, C2, t);
            let x = trajectory.state(i);
            let error = (x[0] - exact[0]).hypot(x[1] - exact[1]);
            assert!(
                error < tolerance,
                "{}: t = {t}, error {error:e}",
                integrator.name()
            );
        }
    }
}

#[test]
fn rosenbrock_is_stable_on_a_stiff_problem_where_rk4_blows_up() {
    let field = StiffLinear { stiffness: 1e4 };
    let x0 = [1.0, 0.0];
    let t_end = 3.0;
    let error = |h: f64| {
        let solution = solve(
            &field,
            &[],
            &Rosenbrock::new(h),
            0.0,
            t_end,
            &x0,
            &Sampling::Final,
            &mut Trajectory::default(),
        )
        .unwrap();
        let exact = field.exact(&x0, t_end);
        (solution.state[0] - exact[0]).hypot(solution.state[1] - exact[1])
    };
    // h * stiffness = 1000 to 250: far outside any explicit method's stability region.
    let (e1, e2, e3) = (error(0.1), error(0.05), error(0.025));
    for (coarse, fine) in [(e1, e2), (e2, e3)] {
        let order = (coarse / fine).log2();
        assert!((order - 2.0).abs() < 0.25, "errors {e1:e} {e2:e} {e3:e}");
    }
    let blown = solve(
        &field,
        &[],
        &Rk4::new(0.1),
        0.0,
        t_end,
        &x0,
        &Sampling::Final,
        &mut Trajectory::default(),
    );
    assert!(
        matches!(blown, Err(IntegrationError::NonFinite { time, .. }) if time > 0.0 && time <= t_end),
        "{blown:?}"
    );
}

#[test]
fn sampling_every_k_steps_includes_both_ends() {
    let field = Oscillator::new();
    let mut trajectory = Trajectory::default();
    solve(
        &field,
        &[C2],
        &Rk4::new(0.1),
        0.0,
        1.0,
        &X0,
        &Sampling::EverySteps(3),
        &mut trajectory,
    )
    .unwrap();
    let expected = [0.0, 0.3, 0.6, 0.9, 1.0];
    assert_eq!(
        trajectory.times.len(),
        expected.len(),
        "{:?}",
        trajectory.times
    );
    for (t, e) in trajectory.times.iter().zip(expected) {
        assert!((t - e).abs() < 1e-12, "{:?}", trajectory.times);
    }
    let _ = PI;
}

#[test]
fn invalid_options_are_rejected_with_their_name() {
    let field = Oscillator::new();
    let err = solve(
        &field,
        &[C2],
        &Rk4::new(-0.1),
        0.0,
        1.0,
        &X0,
        &Sampling::Final,
        &mut Trajectory::default(),
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid integrator option `dt` = -0.1: the step must be positive and finite"
    );
}

#[test]
fn dormand_prince_stops_on_a_stiff_problem_and_at_its_step_limit() {
    // Eigenvalues -1 and -1e4: after the fast transient the steps are held by the stability
    // region (h ~ 3.3e-4), not by accuracy; the method says so instead of creeping on.
    let field = StiffLinear { stiffness: 1e4 };
    let run = |integrator: &DormandPrince, field: &dyn VectorField, x0: &[f64]| {
        solve(
            field,
            &[],
            integrator,
            0.0,
            30.0,
            x0,
            &Sampling::Final,
            &mut Trajectory::default(),
        )
    };
    let stiff = run(&DormandPrince::new(1e-6, 1e-8), &field, &[1.0, 0.0]);
    let Err(IntegrationError::Stiff { time, step }) = stiff else {
        panic!("{stiff:?}");
    };
    assert!(time > 0.0 && time < 30.0, "{time}");
    // At the edge of the stability region: h |lambda| near 3.3.
    assert!(
        (step * 1e4 - 3.3).abs() < 0.5,
        "h |lambda| = {}",
        step * 1e4
    );
    // The same field with its stiffness removed is integrated to the end.
    let mild = StiffLinear { stiffness: 2.0 };
    assert!(run(&DormandPrince::new(1e-6, 1e-8), &mild, &[1.0, 0.0]).is_ok());
    // The step limit counts accepted and rejected steps.
    let limited = DormandPrince {
        max_steps: 40,
        ..DormandPrince::new(1e-10, 1e-12)
    };
    let stopped = run(&limited, &mild, &[1.0, 0.0]);
    assert!(
        matches!(stopped, Err(IntegrationError::StepLimit { steps: 40, time }) if time > 0.0 && time < 30.0),
        "{stopped:?}"
    );
    // Rejected steps count too: a first step far too long is rejected three times over, and
    // a limit of three stops the run where it began.
    let rejecting = DormandPrince {
        max_steps: 3,
        initial_step: Some(30.0),
        ..DormandPrince::new(1e-10, 1e-12)
    };
    let stopped = run(&rejecting, &mild, &[1.0, 0.0]);
    assert!(
        matches!(stopped, Err(IntegrationError::StepLimit { steps: 3, time }) if time == 0.0),
        "{stopped:?}"
    );
}
