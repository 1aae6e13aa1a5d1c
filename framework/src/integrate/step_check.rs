//! A look at a fixed step before a long run: one step of dt against two of dt / 2 from the
//! initial state. Where the method holds the step, the two agree to its local error (of order
//! dt^(p+1) for a method of order p, about 1e-10 for RK4 at dt = 0.01 on an oscillator of unit
//! frequency); a step outside the method's stability region, or far too coarse for the
//! dynamics, makes them differ at the size of the state. A heuristic at one state: it says
//! nothing of stiffness the trajectory meets later.

use super::{IntegrationError, Integrator};
use crate::model::VectorField;

/// Relative defects above this are warned about: the step is then far from the method's
/// asymptotic regime (a defect of 1e-2 in one step leaves no accuracy after a hundred).
pub const DEFECT_WARNING: f64 = 1e-2;

/// max_i |x_dt - x_dt/2|_i / max(1, max_i |x_dt/2|_i): the state after one step of `full`
/// (step `dt`) against the state after two steps of `half` (step dt / 2), both from `x0` at
/// `t0`; `None` where a method did not land on t0 + dt (a multistep method's start-up).
pub fn step_doubling_defect(
    (full, half): (&dyn Integrator, &dyn Integrator),
    field: &dyn VectorField,
    p: &[f64],
    (t0, dt): (f64, f64),
    x0: &[f64],
) -> Result<Option<f64>, IntegrationError> {
    let end = t0 + dt;
    let mut one = full.stepper(field, p, t0, x0)?;
    one.step(field, p, end)?;
    let mut two = half.stepper(field, p, t0, x0)?;
    two.step(field, p, t0 + 0.5 * dt)?;
    two.step(field, p, end)?;
    let landed = |t: f64| (t - end).abs() <= 1e-12 * dt.abs().max(end.abs());
    if !(landed(one.time()) && landed(two.time())) {
        return Ok(None);
    }
    let size = two.state().iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    let difference = one
        .state()
        .iter()
        .zip(two.state())
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    Ok(Some(difference / size))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Rk4, Rosenbrock};
    use crate::testing::models::CoupledLinear;

    #[test]
    fn the_defect_is_the_local_error_for_a_held_step_and_large_for_a_coarse_one() {
        // x' = -x (one unit, a = -1, b = 0): RK4's one step is the degree-4 Taylor
        // polynomial T of e^-dt, so the defect is |T(dt) - T(dt/2)^2| / max(1, |x|).
        let field = CoupledLinear::new(1);
        let p = [-1.0, 0.0];
        let defect = |full: &dyn Integrator, half: &dyn Integrator, dt: f64, x0: f64| {
            step_doubling_defect((full, half), &field, &p, (0.0, dt), &[x0])
                .unwrap()
                .unwrap()
        };
        let taylor = |h: f64| 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        for dt in [0.01, 0.1] {
            let (full, half) = (Rk4::new(dt), Rk4::new(dt / 2.0));
            let difference = (taylor(dt) - taylor(dt / 2.0).powi(2)).abs();
            let unit = defect(&full, &half, dt, 1.0);
            assert!(
                (unit - difference).abs() <= 1e-15,
                "{dt}: {unit} vs {difference}"
            );
            assert!(unit < DEFECT_WARNING);
            // Relative to the state's size once it exceeds 1.
            let large = defect(&full, &half, dt, 10.0);
            let relative = difference / taylor(dt / 2.0).powi(2);
            assert!(
                (large - relative).abs() <= 2e-15,
                "{dt}: {large} vs {relative}"
            );
        }
        // dt = 3 is outside RK4's stability interval (-2.785, 0) for x' = -x; Rosenbrock is
        // stable there but inaccurate: both warned about.
        let coarse = defect(&Rk4::new(3.0), &Rk4::new(1.5), 3.0, 1.0);
        assert!(coarse > DEFECT_WARNING, "{coarse}");
        let rosenbrock = defect(&Rosenbrock::new(3.0), &Rosenbrock::new(1.5), 3.0, 1.0);
        assert!(rosenbrock > DEFECT_WARNING, "{rosenbrock}");
    }
}
