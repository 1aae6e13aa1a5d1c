//! One point of a sweep: the carried state simulated until it has settled.

use std::ops::ControlFlow;

use super::refine::{refine, Refined};
use super::{SettleMode, Sweep};
use crate::clusters::{co_moving_fit, StationarityWatch};
use crate::integrate::{solve, IntegrationError, Integrator, Observer, Sampling, Status};
use crate::model::Model;
use crate::symmetry::Generator;

/// How the simulation of one point ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepEnd {
    /// The fixed settle time was simulated.
    Settled,
    /// Stopped early: the state was stationary (and, in the adaptive mode, its refined
    /// cluster state stable).
    Stationary,
    /// The adaptive mode reached its cap without coming to rest on a stable state.
    Cap,
    /// The caller asked to stop.
    Interrupted,
}

/// The end of one point's simulation.
pub(super) struct Settled {
    pub state: Vec<f64>,
    pub time: f64,
    pub end: StepEnd,
    /// The stable cluster state the adaptive mode stopped on.
    pub refined: Option<Refined>,
}

/// Looks at the state every `window` time units and decides when the point is done.
struct Looks<'a> {
    sweep: &'a Sweep,
    model: &'a dyn Model,
    p: &'a [f64],
    generators: &'a [Generator],
    phase: Option<usize>,
    watch: StationarityWatch,
    stop: &'a dyn Fn() -> bool,
    done: Option<StepEnd>,
    refined: Option<Refined>,
}

impl Observer for Looks<'_> {
    fn sample(&mut self, _t: f64, x: &[f64]) {
        if self.done.is_some() {
            return;
        }
        let d = self.model.layout().unit_dimension;
        let (Ok(clusters), Ok(fit)) = (
            self.sweep.detection.detect(x, d),
            co_moving_fit(self.model, self.p, self.generators, x),
        ) else {
            return;
        };
        if !self.watch.look(&clusters.membership, fit.residual) {
            return;
        }
        match self.sweep.mode {
            SettleMode::Fixed { .. } => self.done = Some(StepEnd::Stationary),
            SettleMode::Adaptive { .. } => {
                let frequency = self.phase.map(|j| fit.rates[j]);
                if let Some(state) =
                    refine(self.model, self.p, &clusters, frequency, &self.sweep.newton)
                {
                    if state.unstable() == 0 {
                        self.done = Some(StepEnd::Stationary);
                        self.refined = Some(state);
                    }
                }
            }
        }
    }

    fn step_taken(&mut self, _t: f64) -> ControlFlow<()> {
        if self.done.is_none() && (self.stop)() {
            self.done = Some(StepEnd::Interrupted);
        }
        if self.done.is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Simulates `x0` at parameters `p` under the sweep's settle rule.
#[allow(clippy::too_many_arguments)]
pub(super) fn settle(
    sweep: &Sweep,
    model: &dyn Model,
    p: &[f64],
    generators: &[Generator],
    phase: Option<usize>,
    integrator: &dyn Integrator,
    x0: &[f64],
    stop: &dyn Fn() -> bool,
) -> Result<Settled, IntegrationError> {
    let (duration, looking) = match sweep.mode {
        SettleMode::Fixed { early_stop } => (sweep.settle, early_stop),
        SettleMode::Adaptive { cap } => (cap, true),
    };
    let window = sweep.stationarity.window;
    let sampling = if looking {
        let looks = (duration / window).floor() as usize;
        Sampling::Times((1..=looks).map(|k| k as f64 * window).collect())
    } else {
        Sampling::Final
    };
    let mut looks = Looks {
        sweep,
        model,
        p,
        generators,
        phase,
        watch: StationarityWatch::new(sweep.stationarity),
        stop,
        done: None,
        refined: None,
    };
    let solution = solve(
        model, p, integrator, 0.0, duration, x0, &sampling, &mut looks,
    )?;
    let ran_out = match sweep.mode {
        SettleMode::Fixed { .. } => StepEnd::Settled,
        SettleMode::Adaptive { .. } => StepEnd::Cap,
    };
    let end = match looks.done {
        // A stop asked for during the last step leaves the point complete.
        Some(StepEnd::Interrupted) if solution.status == Status::Completed => ran_out,
        Some(end) => end,
        None => ran_out,
    };
    Ok(Settled {
        state: solution.state,
        time: solution.time,
        end,
        refined: looks.refined,
    })
}
