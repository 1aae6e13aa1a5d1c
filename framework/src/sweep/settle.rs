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

impl StepEnd {
    /// The name the tables and checkpoints write.
    pub fn label(self) -> &'static str {
        match self {
            Self::Settled => "settled",
            Self::Stationary => "stationary",
            Self::Cap => "cap",
            Self::Interrupted => "interrupted",
        }
    }

    /// The end named `label` ([`label`](Self::label)'s inverse).
    pub fn from_label(label: &str) -> Option<Self> {
        [
            Self::Settled,
            Self::Stationary,
            Self::Cap,
            Self::Interrupted,
        ]
        .into_iter()
        .find(|end| end.label() == label)
    }
}

/// What one point's simulation ended with: enough to replay the point without simulating it
/// again (`clusterfold run --resume`), since everything else a point records is computed from
/// it.
#[derive(Debug, Clone, PartialEq)]
pub struct SettledPoint {
    /// The state at the end.
    pub state: Vec<f64>,
    /// The time simulated.
    pub time: f64,
    /// How the simulation ended.
    pub end: StepEnd,
    /// In the adaptive mode, the sampled state whose refined cluster state, stable, stopped
    /// the simulation (`state` is the state at the end of that integration step).
    pub refined_from: Option<Vec<f64>>,
}

/// The end of one point's simulation.
pub(super) struct Settled {
    pub point: SettledPoint,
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
    refined: Option<(Refined, Vec<f64>)>,
}

/// In the adaptive mode, the refined cluster state near the sampled state `x` (of `clusters`,
/// fitted by `fit`) when it is stable: what ends the point's simulation.
fn stable_refinement(
    sweep: &Sweep,
    model: &dyn Model,
    p: &[f64],
    phase: Option<usize>,
    clusters: &crate::clusters::DetectedClusters,
    fit: &crate::clusters::CoMovingFit,
) -> Option<Refined> {
    let frequency = phase.map(|j| fit.rates[j]);
    refine(model, p, clusters, frequency, &sweep.newton).filter(|state| state.unstable() == 0)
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
                let (sweep, model, p, phase) = (self.sweep, self.model, self.p, self.phase);
                if let Some(state) = stable_refinement(sweep, model, p, phase, &clusters, &fit) {
                    self.done = Some(StepEnd::Stationary);
                    self.refined = Some((state, x.to_vec()));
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
    let (refined, refined_from) = looks.refined.unzip();
    Ok(Settled {
        point: SettledPoint {
            state: solution.state,
            time: solution.time,
            end,
            refined_from,
        },
        refined,
    })
}

/// A point an earlier run simulated, taken as it ended: its refined cluster state, if the
/// adaptive mode stopped on one, computed again from the state it was found at (the same
/// computation on the same numbers as when the point was simulated).
pub(super) fn replay(
    sweep: &Sweep,
    model: &dyn Model,
    p: &[f64],
    generators: &[Generator],
    phase: Option<usize>,
    point: SettledPoint,
) -> Settled {
    let d = model.layout().unit_dimension;
    let refined = point.refined_from.as_ref().and_then(|x| {
        let clusters = sweep.detection.detect(x, d).ok()?;
        let fit = co_moving_fit(model, p, generators, x).ok()?;
        stable_refinement(sweep, model, p, phase, &clusters, &fit)
    });
    Settled { point, refined }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::clusters::Stationarity;
    use crate::integrate::Rk4;
    use crate::testing::models::CoupledLinear;

    /// x_k' = a (x_k - <x>) with a = -1 (b = -a): the mean stays, the differences decay as
    /// e^{-t}, so the state comes to rest at its mean.
    const P: [f64; 2] = [-1.0, 1.0];
    const X0: [f64; 3] = [1.0, 2.0, 3.0];

    fn settled(sweep: &Sweep, stop: &dyn Fn() -> bool) -> SettledPoint {
        let model = CoupledLinear::new(3);
        let rk4 = Rk4::new(0.5);
        settle(sweep, &model, &P, &[], None, &rk4, &X0, stop)
            .unwrap()
            .point
    }

    #[test]
    fn a_stop_ends_a_step_as_interrupted_unless_it_came_with_the_last_step() {
        // Eight steps of 0.5 over 4 time units.
        let sweep = Sweep::fixed(4.0);
        let point = settled(&sweep, &|| true);
        assert_eq!((point.end, point.time), (StepEnd::Interrupted, 0.5));
        let calls = Cell::new(0);
        let at_the_last_step = || {
            calls.set(calls.get() + 1);
            calls.get() == 8
        };
        let point = settled(&sweep, &at_the_last_step);
        assert_eq!((point.end, point.time), (StepEnd::Settled, 4.0));
        let point = settled(&sweep, &|| false);
        assert_eq!((point.end, point.time), (StepEnd::Settled, 4.0));
    }

    #[test]
    fn an_early_stop_looks_every_window_until_the_state_is_at_rest() {
        // The relative speed |a| |x - <x>| / |x| = e^{-t} sqrt(2 / 12) falls below 1e-7 at
        // t = 15.2: the look after it, every 0.5 time units, stops the step.
        let sweep = Sweep {
            mode: SettleMode::Fixed { early_stop: true },
            stationarity: Stationarity {
                window: 0.5,
                ..Stationarity::default()
            },
            ..Sweep::fixed(40.0)
        };
        let point = settled(&sweep, &|| false);
        assert_eq!(point.end, StepEnd::Stationary);
        assert!((15.0..=16.5).contains(&point.time), "{}", point.time);
    }
}
