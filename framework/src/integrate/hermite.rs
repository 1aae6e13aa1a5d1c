//! Cubic Hermite interpolation: the dense output of methods without a native one.
//!
//! Between (t0, x0, f0) and (t1, x1, f1), with h = t1 - t0 and s = (t - t0)/h,
//! x(t) = h00(s) x0 + h10(s) h f0 + h01(s) x1 + h11(s) h f1, with the Hermite basis
//! h00 = 2s^3 - 3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2.
//! The interpolation error is O(h^4), below the global error of the 4th-order methods here.

/// The weights (h00, h h10, h01, h h11) of x0, f0, x1, f1 at time t in [t0, t0 + h].
#[inline]
pub(crate) fn weights(t0: f64, h: f64, t: f64) -> [f64; 4] {
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    [
        2.0 * s3 - 3.0 * s2 + 1.0,
        (s3 - 2.0 * s2 + s) * h,
        -2.0 * s3 + 3.0 * s2,
        (s3 - s2) * h,
    ]
}

/// Writes the Hermite interpolant at time t into `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn interpolate(
    t0: f64,
    x0: &[f64],
    f0: &[f64],
    t1: f64,
    x1: &[f64],
    f1: &[f64],
    t: f64,
    out: &mut [f64],
) {
    let h = t1 - t0;
    if h == 0.0 {
        out.copy_from_slice(x1);
        return;
    }
    let [h00, h10, h01, h11] = weights(t0, h, t);
    for i in 0..out.len() {
        out[i] = h00 * x0[i] + h10 * f0[i] + h01 * x1[i] + h11 * f1[i];
    }
}

/// The state of a fixed-step, single-step method with Hermite dense output: the current and
/// previous time, state and derivative, and the step clock t_n = t0 + n dt. RK4 and ROS2 share
/// it; each only computes x_{n+1} and f(x_{n+1}).
#[derive(Debug, Clone)]
pub(crate) struct HermiteTrack {
    dt: f64,
    t0: f64,
    index: u64,
    /// Current time.
    pub t: f64,
    /// Time at the start of the last step.
    pub t_previous: f64,
    /// Current state.
    pub x: Vec<f64>,
    /// State at the start of the last step.
    pub x_previous: Vec<f64>,
    /// f at the current state.
    pub f: Vec<f64>,
    /// f at the start of the last step.
    pub f_previous: Vec<f64>,
}

impl HermiteTrack {
    /// A track at (t0, x0) with f(x0) = f0.
    pub(crate) fn new(dt: f64, t0: f64, x0: &[f64], f0: Vec<f64>) -> Self {
        Self {
            dt,
            t0,
            index: 0,
            t: t0,
            t_previous: t0,
            x: x0.to_vec(),
            x_previous: x0.to_vec(),
            f_previous: f0.clone(),
            f: f0,
        }
    }

    /// The end of the next step: t_{n+1}, shortened to land on `t_max`. Moves the current
    /// state and derivative into the "previous" slots, ready to be overwritten.
    pub(crate) fn begin_step(&mut self, t_max: f64) -> f64 {
        std::mem::swap(&mut self.x, &mut self.x_previous);
        std::mem::swap(&mut self.f, &mut self.f_previous);
        let regular = super::fixed_time(self.t0, self.index + 1, self.dt);
        if regular > t_max {
            t_max
        } else {
            regular
        }
    }

    /// Records that the step ended at `t_next`.
    pub(crate) fn finish_step(&mut self, t_next: f64) {
        if t_next == super::fixed_time(self.t0, self.index + 1, self.dt) {
            self.index += 1;
        }
        self.t_previous = self.t;
        self.t = t_next;
    }

    /// Dense output within the last step.
    pub(crate) fn interpolate_at(&self, t: f64, out: &mut [f64]) {
        interpolate(
            self.t_previous,
            &self.x_previous,
            &self.f_previous,
            self.t,
            &self.x,
            &self.f,
            t,
            out,
        );
    }
}
