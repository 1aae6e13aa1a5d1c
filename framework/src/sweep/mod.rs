//! Persistence sweeps: a simulated state carried along a path through parameter space.
//!
//! At each point of the path the state left by the previous point gets seeded Gaussian
//! noise of standard deviation `noise` in every component and is simulated until it has
//! settled ([`SettleMode`]); then its clusters are detected, its motion is fitted in the
//! co-moving frame (the common frequency), and the cluster state of the detected partition
//! is refined by Newton from the cluster means, with its full stability (system-orbit and
//! integrity exponents). A change of partition between consecutive points is a
//! [`Transition`], recorded with the stability of the state that was left, re-solved at the
//! new point: unstable there, still stable (left through a basin boundary), or gone (past
//! its fold).
//!
//! As a parameter moves slowly the ensemble follows one cluster state until that state
//! loses stability, then drops to a neighbouring one: the cascades and hysteresis of the
//! paper's Fig. 7. Near a loss of stability the escape is slow (the unstable exponent is
//! small), so with a fixed settle time the transition shows one or a few points late; the
//! adaptive mode goes on simulating while the refined state is unstable, and ends a point
//! as soon as the state rests on a stable one.

mod path;
mod refine;
mod settle;

pub use path::{Leg, Protocol, SweepPath};
pub use refine::{follow, refine, Refined};
pub use settle::{SettledPoint, StepEnd};

use std::ops::ControlFlow;

use crate::clusters::{
    co_moving_fit, order_parameter, ClusterDetection, DetectedClusters, Stationarity,
};
use crate::equilibria::Newton;
use crate::integrate::{IntegrationError, Integrator};
use crate::model::{first_non_finite, FieldError, Model};
use crate::random::Random;
use crate::spectral::GridError;
use crate::symmetry::{continuous_generators, Generator, Partition, PartitionError};

/// How long each point of a sweep is simulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SettleMode {
    /// For the settle time; with `early_stop`, less once the state is stationary.
    Fixed {
        /// End the point once the state is stationary.
        early_stop: bool,
    },
    /// Until the state is stationary and its refined cluster state stable, for at most
    /// `cap` time units: a point whose state is unstable goes on until the ensemble has
    /// left it and settled elsewhere.
    Adaptive {
        /// The longest simulation of one point.
        cap: f64,
    },
}

/// The options of a sweep (the algorithm; the model, path and start are the problem).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Simulated time per point in the fixed mode.
    pub settle: f64,
    /// Fixed or adaptive.
    pub mode: SettleMode,
    /// When a state counts as stationary (checked every `window` time units).
    pub stationarity: Stationarity,
    /// Standard deviation of the noise added to every component at each point.
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// How clusters are told apart.
    pub detection: ClusterDetection,
    /// Newton's options for the refined cluster states.
    pub newton: Newton,
}

impl Sweep {
    /// The paper's protocol: `settle` time units per point, noise 1e-5, seed 0, no early
    /// stop.
    pub fn fixed(settle: f64) -> Self {
        Self {
            settle,
            mode: SettleMode::Fixed { early_stop: false },
            stationarity: Stationarity::default(),
            noise: 1e-5,
            seed: 0,
            detection: ClusterDetection::default(),
            newton: Newton {
                max_iterations: 30,
                ..Newton::default()
            },
        }
    }

    /// Checks the options: positive finite times, window below the time simulated, a
    /// finite non-negative noise, a positive tolerance.
    pub fn validate(&self) -> Result<(), SweepError> {
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SweepError::Option {
                    name,
                    value,
                    reason: "must be a positive finite number",
                })
            }
        };
        positive("settle", self.settle)?;
        positive("window", self.stationarity.window)?;
        positive("tolerance", self.stationarity.tolerance)?;
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return Err(SweepError::Option {
                name: "noise",
                value: self.noise,
                reason: "must be a finite number >= 0",
            });
        }
        let simulated = match self.mode {
            SettleMode::Fixed { early_stop: false } => return Ok(()),
            SettleMode::Fixed { early_stop: true } => self.settle,
            SettleMode::Adaptive { cap } => {
                positive("cap", cap)?;
                cap
            }
        };
        if self.stationarity.window > simulated / 2.0 {
            return Err(SweepError::Option {
                name: "window",
                value: self.stationarity.window,
                reason: "must be at most half the time simulated per point, to look twice",
            });
        }
        Ok(())
    }
}

/// One point of a sweep, after its simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStep {
    /// Index of the leg in the path.
    pub leg: usize,
    /// The leg's label (`up`, `down`, ...).
    pub direction: &'static str,
    /// Index of the point within its leg.
    pub step: usize,
    /// The values of the path's parameters.
    pub values: Vec<f64>,
    /// The time simulated at this point.
    pub time: f64,
    /// How the simulation ended.
    pub end: StepEnd,
    /// The clusters of the final state (largest first).
    pub clusters: DetectedClusters,
    /// The rates of the continuous symmetries in the co-moving fit (the frequency, drifts).
    pub rates: Vec<f64>,
    /// The common frequency (the phase rotation's rate), for models with the phase rotation.
    pub frequency: Option<f64>,
    /// The relative speed off the group orbit: how far from a relative equilibrium.
    pub residual: f64,
    /// The state ended at rest: `residual` within the stationarity tolerance. A point that
    /// ends in transit between two states is not at rest, and a transition out of it is not
    /// a loss of stability of the partition detected there.
    pub resting: bool,
    /// The Kuramoto order parameter, for units with a complex coordinate.
    pub order_parameter: Option<f64>,
    /// The amplitude (Euclidean norm) of the first unit's state: the quantity of Fig. 7.
    pub unit_amplitude: f64,
    /// The cluster state of the detected partition, when Newton finds one.
    pub refined: Option<Refined>,
}

impl SweepStep {
    /// The detected partition, largest cluster first.
    pub fn partition(&self) -> Partition {
        Partition::new(&self.sizes()).expect("detected clusters are non-empty")
    }

    /// The detected cluster sizes, largest first.
    pub fn sizes(&self) -> Vec<usize> {
        self.clusters.clusters.iter().map(|c| c.size).collect()
    }
}

/// What the state that was left looked like at the point where the ensemble left it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "state", rename_all = "kebab-case")]
pub enum LeftState {
    /// It exists there and is unstable.
    Unstable {
        /// Its unstable directions.
        unstable: usize,
        /// Its largest real part.
        leading: f64,
    },
    /// It exists there and is stable: the ensemble was pushed out of its basin.
    Stable {
        /// Its largest real part.
        leading: f64,
    },
    /// Newton no longer finds it (past its fold).
    Vanished,
    /// The state left was not a refined cluster state.
    Unknown,
}

/// A change of partition from one point of the path to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// Index (among all the sweep's steps) of the first point with the new partition.
    pub index: usize,
    /// Its leg's label.
    pub direction: &'static str,
    /// Its index within the leg.
    pub step: usize,
    /// Its parameter values.
    pub values: Vec<f64>,
    /// The partition before.
    pub before: Partition,
    /// The partition after.
    pub after: Partition,
    /// The state that was left, re-solved at this point.
    pub left: LeftState,
}

/// Receives each point as it is finished, and may stop the sweep.
pub trait SweepObserver {
    /// A finished point and its final state. `Break` ends the sweep after it.
    fn step(&mut self, step: &SweepStep, state: &[f64]) -> ControlFlow<()> {
        let _ = (step, state);
        ControlFlow::Continue(())
    }

    /// A change of partition, just before the point where it was seen goes to
    /// [`step`](Self::step).
    fn transition(&mut self, transition: &Transition) {
        let _ = transition;
    }

    /// Polled during the simulations; true ends the sweep, dropping the unfinished point.
    fn stop_requested(&self) -> bool {
        false
    }

    /// The next point's simulation as an earlier, unfinished run of the same sweep ended it
    /// (from what that run's observer saw in [`settled`](Self::settled)), taken instead of
    /// simulating it again; `None` (the default) simulates. The points are asked for in path
    /// order, so a run that replays the first points of an earlier one gives its outcome bit
    /// for bit.
    fn replayed(&mut self) -> Option<SettledPoint> {
        None
    }

    /// How each point's simulation ended (replayed or simulated), before the point is
    /// recorded: what a checkpoint keeps to replay it.
    fn settled(&mut self, point: &SettledPoint) {
        let _ = point;
    }
}

/// An observer that takes everything and never stops.
impl SweepObserver for () {}

/// The result of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// The finished points in path order.
    pub steps: Vec<SweepStep>,
    /// The changes of partition.
    pub transitions: Vec<Transition>,
    /// The state at the last finished point.
    pub final_state: Vec<f64>,
    /// True when the sweep was stopped before the end of its path.
    pub interrupted: bool,
}

/// Why a sweep could not run or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A non-positive or non-finite step along the path.
    #[error("the step along the path must be a positive finite number, got {step}")]
    Step {
        /// The step given.
        step: f64,
    },
    /// An empty or non-finite range.
    #[error("the range from {from} to {to} is empty or not finite")]
    Range {
        /// Its start.
        from: f64,
        /// Its end.
        to: f64,
    },
    /// A path of more points than a sweep can run.
    #[error("the path would have {points} points; take a larger step")]
    TooManyPoints {
        /// How many.
        points: u64,
    },
    /// A polyline needs two vertices.
    #[error("a polyline needs at least 2 vertices, got {count}")]
    Vertices {
        /// How many were given.
        count: usize,
    },
    /// An option out of range.
    #[error("`{name}` = {value} {reason}")]
    Option {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// The start state does not fit the model.
    #[error("the start state has {found} components, the model {expected}")]
    StartLength {
        /// The model's dimension.
        expected: usize,
        /// The start's length.
        found: usize,
    },
    /// A start with a NaN or infinite component.
    #[error("the start state's component {component} is {value}")]
    NonFiniteStart {
        /// Which component.
        component: usize,
        /// Its value.
        value: f64,
    },
    /// The adaptive mode decides by the refined state's stability, which needs the
    /// cluster reduction (S_N).
    #[error(
        "the adaptive mode needs cluster states to refine, and model `{model}` does not \
         permute its units (no S_N); use the fixed mode"
    )]
    AdaptiveNeedsReduction {
        /// The model's name.
        model: String,
    },
    /// The continuous symmetries could not be set up.
    #[error(transparent)]
    Generators(#[from] GridError),
    /// A simulation failed.
    #[error("{direction} step {step} at {values:?}: {source}")]
    Integration {
        /// The leg.
        direction: &'static str,
        /// The point within the leg.
        step: usize,
        /// Its parameter values.
        values: Vec<f64>,
        /// What went wrong.
        source: Box<IntegrationError>,
    },
    /// The field could not be evaluated at a settled state.
    #[error("{direction} step {step} at {values:?}: {source}")]
    Field {
        /// The leg.
        direction: &'static str,
        /// The point within the leg.
        step: usize,
        /// Its parameter values.
        values: Vec<f64>,
        /// What went wrong.
        source: Box<FieldError>,
    },
    /// The clusters of a settled state could not be detected.
    #[error("detecting clusters: {0}")]
    Detection(#[from] PartitionError),
}

impl Sweep {
    /// Runs the sweep of `model` along `path` from `start`, with the other parameters at
    /// `p`, simulating each point with `integrator`. Each finished point goes to `observer`.
    pub fn run(
        &self,
        model: &dyn Model,
        p: &[f64],
        path: &SweepPath,
        start: &[f64],
        integrator: &dyn Integrator,
        observer: &mut dyn SweepObserver,
    ) -> Result<SweepOutcome, SweepError> {
        self.validate()?;
        if start.len() != model.dimension() {
            return Err(SweepError::StartLength {
                expected: model.dimension(),
                found: start.len(),
            });
        }
        if let Some((component, value)) = first_non_finite(start) {
            return Err(SweepError::NonFiniteStart { component, value });
        }
        if matches!(self.mode, SettleMode::Adaptive { .. }) && !model.symmetry().permutes_units() {
            return Err(SweepError::AdaptiveNeedsReduction {
                model: model.info().name.clone(),
            });
        }
        let generators = continuous_generators(model)?;
        let phase = generators
            .iter()
            .position(|g| matches!(g, Generator::PhaseRotation));
        let layout = model.layout();
        let d = layout.unit_dimension;
        let mut random = Random::seeded(self.seed);
        let mut q = p.to_vec();
        let mut x = start.to_vec();
        let mut outcome = SweepOutcome {
            steps: Vec::with_capacity(path.len()),
            transitions: Vec::new(),
            final_state: x.clone(),
            interrupted: false,
        };
        'legs: for (leg, points) in path.legs.iter().enumerate() {
            let direction = points.label;
            for (step, values) in points.points.iter().enumerate() {
                for (&i, &v) in path.parameters.iter().zip(values) {
                    q[i] = v;
                }
                if self.noise > 0.0 {
                    for c in x.iter_mut() {
                        *c += self.noise * random.normal();
                    }
                }
                let settled = match observer.replayed() {
                    Some(point) => settle::replay(self, model, &q, &generators, phase, point),
                    None => {
                        let stop = || observer.stop_requested();
                        settle::settle(self, model, &q, &generators, phase, integrator, &x, &stop)
                            .map_err(|source| SweepError::Integration {
                            direction,
                            step,
                            values: values.clone(),
                            source: Box::new(source),
                        })?
                    }
                };
                if settled.point.end == StepEnd::Interrupted {
                    outcome.interrupted = true;
                    break 'legs;
                }
                observer.settled(&settled.point);
                x.clone_from(&settled.point.state);
                let clusters = self.detection.detect(&x, d)?;
                let fit = co_moving_fit(model, &q, &generators, &x).map_err(|source| {
                    SweepError::Field {
                        direction,
                        step,
                        values: values.clone(),
                        source: Box::new(source),
                    }
                })?;
                let frequency = phase.map(|j| fit.rates[j]);
                let refined = settled
                    .refined
                    .or_else(|| refine(model, &q, &clusters, frequency, &self.newton));
                let current = SweepStep {
                    leg,
                    direction,
                    step,
                    values: values.clone(),
                    time: settled.point.time,
                    end: settled.point.end,
                    order_parameter: order_parameter(layout, &x),
                    unit_amplitude: x[..d].iter().map(|v| v * v).sum::<f64>().sqrt(),
                    clusters,
                    rates: fit.rates,
                    frequency,
                    resting: fit.residual <= self.stationarity.tolerance,
                    residual: fit.residual,
                    refined,
                };
                if let Some(previous) = outcome.steps.last() {
                    if previous.sizes() != current.sizes() {
                        let transition = Transition {
                            index: outcome.steps.len(),
                            direction,
                            step,
                            values: values.clone(),
                            before: previous.partition(),
                            after: current.partition(),
                            left: self.left_state(model, &q, previous),
                        };
                        observer.transition(&transition);
                        outcome.transitions.push(transition);
                    }
                }
                let flow = observer.step(&current, &x);
                outcome.steps.push(current);
                outcome.final_state.clone_from(&x);
                if flow.is_break() {
                    outcome.interrupted = true;
                    break 'legs;
                }
            }
        }
        Ok(outcome)
    }

    /// Independent sweeps along `path`, one per entry of `copies`: the other parameters'
    /// values and the start state of that copy, each with its own observer, run in
    /// parallel. Copy k's noise is seeded with `seed + k`, so each outcome is the one
    /// [`run`](Self::run) gives for it alone, whatever the number of threads.
    pub fn run_each<O: SweepObserver + Send>(
        &self,
        model: &dyn Model,
        copies: &[(Vec<f64>, Vec<f64>)],
        path: &SweepPath,
        integrator: &dyn Integrator,
        observers: &mut [O],
    ) -> Vec<Result<SweepOutcome, SweepError>> {
        use rayon::prelude::*;
        assert_eq!(copies.len(), observers.len(), "one observer per copy");
        copies
            .par_iter()
            .zip(observers.par_iter_mut())
            .enumerate()
            .map(|(k, ((p, start), observer))| {
                let copy = Self {
                    seed: self.seed.wrapping_add(k as u64),
                    ..self.clone()
                };
                copy.run(model, p, path, start, integrator, observer)
            })
            .collect()
    }

    /// The state refined at `previous`, re-solved at parameters `q`.
    fn left_state(&self, model: &dyn Model, q: &[f64], previous: &SweepStep) -> LeftState {
        let Some(refined) = &previous.refined else {
            return LeftState::Unknown;
        };
        match follow(model, q, &refined.state, &self.newton) {
            Some(there) if there.unstable() > 0 => LeftState::Unstable {
                unstable: there.unstable(),
                leading: there.leading(),
            },
            Some(there) => LeftState::Stable {
                leading: there.leading(),
            },
            None => LeftState::Vanished,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Rk4;
    use crate::testing::models::{CoupledLinear, Lorenz};

    /// The option `validate` names, or `None` where it accepts the options.
    fn refused(sweep: &Sweep) -> Option<&'static str> {
        match sweep.validate() {
            Ok(()) => None,
            Err(SweepError::Option { name, .. }) => Some(name),
            Err(other) => panic!("{other}"),
        }
    }

    #[test]
    fn options_are_checked_by_name_at_their_bounds() {
        let fixed = Sweep::fixed(100.0);
        assert_eq!(refused(&fixed), None);
        for settle in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert_eq!(
                refused(&Sweep {
                    settle,
                    ..fixed.clone()
                }),
                Some("settle")
            );
        }
        let stationarity = |window, tolerance| Sweep {
            stationarity: Stationarity { window, tolerance },
            ..fixed.clone()
        };
        assert_eq!(refused(&stationarity(0.0, 1e-7)), Some("window"));
        assert_eq!(refused(&stationarity(10.0, 0.0)), Some("tolerance"));
        assert_eq!(refused(&stationarity(10.0, f64::NAN)), Some("tolerance"));
        // No noise is allowed; negative or infinite noise is not.
        assert_eq!(
            refused(&Sweep {
                noise: 0.0,
                ..fixed.clone()
            }),
            None
        );
        for noise in [-1e-9, f64::INFINITY, f64::NAN] {
            assert_eq!(
                refused(&Sweep {
                    noise,
                    ..fixed.clone()
                }),
                Some("noise")
            );
        }
        // Without the early stop the window is never used: any positive one will do.
        assert_eq!(refused(&stationarity(1000.0, 1e-7)), None);
        // With it, the window is at most half the settle time (two looks): 50 of 100 is.
        let early = Sweep {
            mode: SettleMode::Fixed { early_stop: true },
            ..stationarity(50.0, 1e-7)
        };
        assert_eq!(refused(&early), None);
        let window = |window, mode| Sweep {
            mode,
            stationarity: Stationarity {
                window,
                tolerance: 1e-7,
            },
            ..fixed.clone()
        };
        let early_stop = SettleMode::Fixed { early_stop: true };
        assert_eq!(refused(&window(50.1, early_stop)), Some("window"));
        // The adaptive mode's cap is what it simulates at most: its window is half the cap's.
        let adaptive = |cap| SettleMode::Adaptive { cap };
        assert_eq!(refused(&window(150.0, adaptive(300.0))), None);
        assert_eq!(refused(&window(150.1, adaptive(300.0))), Some("window"));
        assert_eq!(refused(&window(10.0, adaptive(0.0))), Some("cap"));
        assert_eq!(refused(&window(10.0, adaptive(f64::NAN))), Some("cap"));
    }

    /// The linear ensemble x_k' = a x_k + b <x> from x = (1, 1, 3, 3): its mean 2 moves at the
    /// rate a + b, the deviations +-1 at the rate a. Swept in b over (0.9, 0.8) with 5 time
    /// units a point and no noise, each point carries on from the state the last one left:
    /// unit 1 is m - d with m = 2 e^{5 (a + 0.9)} e^{5 (a + 0.8)} and d = e^{10 a} at the end.
    #[test]
    fn each_point_carries_on_from_the_last_state_at_its_own_parameter_values() {
        let model = CoupledLinear::new(4);
        let a = -1.0;
        let p = [a, 0.0];
        let path = SweepPath::line(1, [0.9, 0.8], 0.1, Protocol::Up).unwrap();
        let sweep = Sweep {
            noise: 0.0,
            ..Sweep::fixed(5.0)
        };
        let outcome = sweep
            .run(
                &model,
                &p,
                &path,
                &[1.0, 1.0, 3.0, 3.0],
                &Rk4::new(0.01),
                &mut (),
            )
            .unwrap();
        assert_eq!(outcome.steps.len(), 2);
        assert!(!outcome.interrupted);
        let mut mean = 2.0;
        let mut deviation = 1.0_f64;
        for (k, (step, b)) in outcome.steps.iter().zip([0.9, 0.8]).enumerate() {
            assert_eq!((step.leg, step.step, step.direction), (0, k, "up"));
            assert_eq!(step.values, [b]);
            assert_eq!(step.time, 5.0);
            assert_eq!(step.end, StepEnd::Settled);
            mean *= (5.0 * (a + b)).exp();
            deviation *= (5.0 * a).exp();
            let expected = mean - deviation;
            assert!(
                (step.unit_amplitude - expected).abs() < 1e-9,
                "point {k}: unit 1 at {} against {expected}",
                step.unit_amplitude
            );
            // Still moving (the mean decays): not at rest, by the field's speed.
            assert!(!step.resting && step.residual > 0.01, "{}", step.residual);
            assert_eq!(step.frequency, None);
        }
        let last = &outcome.final_state;
        assert!((last[3] - (mean + deviation)).abs() < 1e-9, "{last:?}");
    }

    /// The same ensemble with a = -10 and 0.3 time units a point: the deviations shrink from
    /// 1 to e^-3 = 0.05 (two clusters of two) and then to e^-6 = 0.0025 (one cluster, within
    /// the detection's resolution), a transition at the second point. The (2, 2) state that
    /// was left refines to the origin, where its clusters merge, so how it was left is not
    /// known.
    #[test]
    fn a_change_of_partition_is_a_transition_at_the_point_it_shows() {
        let model = CoupledLinear::new(4);
        let path = SweepPath::line(1, [9.9, 9.8], 0.1, Protocol::Up).unwrap();
        let sweep = Sweep {
            noise: 0.0,
            ..Sweep::fixed(0.3)
        };
        let outcome = sweep
            .run(
                &model,
                &[-10.0, 0.0],
                &path,
                &[1.0, 1.0, 3.0, 3.0],
                &Rk4::new(0.001),
                &mut (),
            )
            .unwrap();
        let sizes: Vec<Vec<usize>> = outcome.steps.iter().map(SweepStep::sizes).collect();
        assert_eq!(sizes, [vec![2, 2], vec![4]]);
        assert!(outcome.steps[0].refined.is_none(), "merged at the origin");
        assert_eq!(outcome.transitions.len(), 1);
        let transition = &outcome.transitions[0];
        assert_eq!(
            (transition.index, transition.direction, transition.step),
            (1, "up", 1)
        );
        assert_eq!(transition.values, [9.8]);
        assert_eq!(transition.before.sizes(), [2, 2]);
        assert_eq!(transition.after.sizes(), [4]);
        assert_eq!(transition.left, LeftState::Unknown);
        let expected = 2.0 * (0.3 * (-0.1 - 0.2_f64)).exp() - (-6.0_f64).exp();
        let found = outcome.steps[1].unit_amplitude;
        assert!(
            (found - expected).abs() < 1e-9,
            "{found} against {expected}"
        );
    }

    /// The states each point ends in, as the observer is handed them.
    struct States(Vec<Vec<f64>>);

    impl SweepObserver for States {
        fn step(&mut self, _step: &SweepStep, state: &[f64]) -> ControlFlow<()> {
            self.0.push(state.to_vec());
            ControlFlow::Continue(())
        }
    }

    /// Uncoupled units (b = 0) decay as e^-t: after one time unit each ends at
    /// (x_k + noise n_k) e^-1, with n_k the seed's normal numbers, one per component in
    /// order, drawn afresh at each point.
    #[test]
    fn each_point_adds_the_seeds_noise_to_every_component() {
        let model = CoupledLinear::new(3);
        let path = SweepPath::line(1, [0.0, 0.5], 0.5, Protocol::Up).unwrap();
        let sweep = Sweep {
            noise: 0.1,
            seed: 7,
            ..Sweep::fixed(1.0)
        };
        let start = [1.0, 2.0, 3.0];
        let mut states = States(Vec::new());
        sweep
            .run(
                &model,
                &[-1.0, 0.0],
                &path,
                &start,
                &Rk4::new(0.01),
                &mut states,
            )
            .unwrap();
        let mut normals = Random::seeded(7);
        let decay = (-1.0_f64).exp();
        for (k, &x) in start.iter().enumerate() {
            let expected = (x + 0.1 * normals.normal()) * decay;
            let found = states.0[0][k];
            assert!(
                (found - expected).abs() < 1e-9,
                "unit {k}: {found} against {expected}"
            );
        }
        // The second point's noise comes after the first's in the same stream.
        let second: Vec<f64> = (0..3).map(|_| normals.normal()).collect();
        let carried: Vec<f64> = states.0[0]
            .iter()
            .zip(&second)
            .map(|(x, n)| x + 0.1 * n)
            .collect();
        let mean = carried.iter().sum::<f64>() / 3.0;
        // x_k' = -x_k + 0.5 <x>: the mean decays as e^-0.5, the deviations as e^-1.
        for (k, x) in carried.iter().enumerate() {
            let expected = mean * (-0.5_f64).exp() + (x - mean) * decay;
            let found = states.0[1][k];
            assert!(
                (found - expected).abs() < 1e-9,
                "second point, unit {k}: {found} against {expected}"
            );
        }
    }

    /// The state a transition leaves, re-solved where it was left: the linear ensemble's sync
    /// (x = 0) has the system exponent a + b and the integrity exponent a (N - 1 = 3 times).
    #[test]
    fn the_state_left_is_judged_by_its_exponents_where_it_was_left() {
        let model = CoupledLinear::new(4);
        let path = SweepPath::line(1, [0.5, 0.4], 0.1, Protocol::Up).unwrap();
        let sweep = Sweep {
            noise: 0.0,
            ..Sweep::fixed(30.0)
        };
        let outcome = sweep
            .run(
                &model,
                &[-1.0, 0.0],
                &path,
                &[0.1, 0.2, 0.3, 0.4],
                &Rk4::new(0.01),
                &mut (),
            )
            .unwrap();
        let sync = &outcome.steps[0];
        assert_eq!(sync.sizes(), [4]);
        assert!(sync.refined.is_some(), "sync refines to x = 0");
        let left = |q: [f64; 2]| sweep.left_state(&model, &q, sync);
        // Still stable: leading exponent max(a + b, a) = -0.5.
        match left([-1.0, 0.5]) {
            LeftState::Stable { leading } => assert!((leading + 0.5).abs() < 1e-9, "{leading}"),
            other => panic!("{other:?}"),
        }
        // Transversally unstable (a = 1, a + b = -1): three unstable integrity directions.
        match left([1.0, -2.0]) {
            LeftState::Unstable { unstable, leading } => {
                assert_eq!(unstable, 3);
                assert!((leading - 1.0).abs() < 1e-9, "{leading}");
            }
            other => panic!("{other:?}"),
        }
        // A step whose state was not refined leaves an unknown one.
        let unrefined = SweepStep {
            refined: None,
            ..sync.clone()
        };
        assert_eq!(
            sweep.left_state(&model, &[-1.0, 0.5], &unrefined),
            LeftState::Unknown
        );
    }

    #[test]
    fn a_start_that_does_not_fit_and_an_adaptive_sweep_without_clusters_are_refused() {
        let model = CoupledLinear::new(4);
        let p = [-1.0, 0.5];
        let path = SweepPath::line(0, [-1.0, -0.5], 0.25, Protocol::Up).unwrap();
        let sweep = Sweep::fixed(1.0);
        let run = |sweep: &Sweep, model: &dyn Model, start: &[f64]| {
            let mut observer = ();
            sweep.run(model, &p, &path, start, &Rk4::new(0.1), &mut observer)
        };
        assert!(matches!(
            run(&sweep, &model, &[0.0; 3]),
            Err(SweepError::StartLength {
                expected: 4,
                found: 3
            })
        ));
        assert!(matches!(
            run(&sweep, &model, &[0.0, 1.0, f64::NAN, 0.0]),
            Err(SweepError::NonFiniteStart { component: 2, .. })
        ));
        let adaptive = Sweep {
            mode: SettleMode::Adaptive { cap: 100.0 },
            ..sweep.clone()
        };
        assert!(matches!(
            run(&adaptive, &Lorenz::new(), &[1.0, 1.0, 1.0]),
            Err(SweepError::AdaptiveNeedsReduction { .. })
        ));
        // An invalid option is refused before anything runs.
        let noisy = Sweep {
            noise: -1.0,
            ..sweep
        };
        assert!(matches!(
            run(&noisy, &model, &[0.0; 4]),
            Err(SweepError::Option { name: "noise", .. })
        ));
    }
}
