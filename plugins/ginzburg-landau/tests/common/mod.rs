//! Helpers shared by the Ginzburg-Landau plugin's test files.

use clusterfold_framework::integrate::{solve, Etdrk4, Sampling, Trajectory};
use clusterfold_ginzburg_landau::GinzburgLandau;

/// The state at `t_end` by ETDRK4 with step `dt` from `x0` at t = 0.
pub fn integrate(model: &GinzburgLandau, p: &[f64], x0: &[f64], dt: f64, t_end: f64) -> Vec<f64> {
    solve(
        model,
        p,
        &Etdrk4::new(dt),
        0.0,
        t_end,
        x0,
        &Sampling::Final,
        &mut Trajectory::default(),
    )
    .expect("integration")
    .state
}

/// max_i |a_i - b_i|.
pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
