//! The solve loop shared by every integrator.

use std::ops::ControlFlow;

use super::{Counters, IntegrationError, Integrator};
use crate::model::{first_non_finite, VectorField};

/// When the observer receives samples.
#[derive(Debug, Clone, PartialEq)]
pub enum Sampling {
    /// At these times (sorted, within [t_start, t_end]), through the method's dense output.
    Times(Vec<f64>),
    /// At t_start, after every k-th step, and at t_end.
    EverySteps(usize),
    /// Only the final state.
    Final,
}

impl Sampling {
    /// `count` equally spaced times from t_start to t_end inclusive (count >= 2).
    pub fn uniform(t_start: f64, t_end: f64, count: usize) -> Self {
        let count = count.max(2);
        let span = t_end - t_start;
        Self::Times(
            (0..count)
                .map(|i| {
                    if i + 1 == count {
                        t_end
                    } else {
                        t_start + span * i as f64 / (count - 1) as f64
                    }
                })
                .collect(),
        )
    }
}

/// Receives the trajectory as it is computed.
pub trait Observer {
    /// One sample (t, x(t)).
    fn sample(&mut self, t: f64, x: &[f64]);

    /// Called after every accepted step. `Break` ends the integration cleanly, with
    /// [`Status::Interrupted`] and everything sampled so far intact.
    fn step_taken(&mut self, t: f64) -> ControlFlow<()> {
        let _ = t;
        ControlFlow::Continue(())
    }
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Reached t_end.
    Completed,
    /// Stopped early by the observer (for example on Ctrl-C).
    Interrupted,
}

/// The end of an integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Completed or interrupted.
    pub status: Status,
    /// The time reached (t_end when completed).
    pub time: f64,
    /// The state at `time`.
    pub state: Vec<f64>,
    /// Work done.
    pub counters: Counters,
}

/// An observer that stores every sample: times and a row-major samples x dimension matrix.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Sample times.
    pub times: Vec<f64>,
    /// Samples, one state per row, flattened.
    pub states: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory with room for `samples` states of dimension `n`.
    pub fn with_capacity(samples: usize, n: usize) -> Self {
        Self {
            times: Vec::with_capacity(samples),
            states: Vec::with_capacity(samples * n),
        }
    }

    /// The i-th sampled state.
    pub fn state(&self, i: usize) -> &[f64] {
        let n = self.states.len() / self.times.len().max(1);
        &self.states[i * n..(i + 1) * n]
    }
}

/// An observer that ignores every sample: for a caller that wants only the end state.
impl Observer for () {
    fn sample(&mut self, _t: f64, _x: &[f64]) {}
}

impl Observer for Trajectory {
    fn sample(&mut self, t: f64, x: &[f64]) {
        self.times.push(t);
        self.states.extend_from_slice(x);
    }
}

/// Integrates x' = f(x; p) from (t_start, x0) to t_end with `integrator`, feeding `observer`.
///
/// Errors name the time (and for a non-finite state the component) where the integration
/// failed; samples delivered before the failure stay with the observer.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    field: &dyn VectorField,
    p: &[f64],
    integrator: &dyn Integrator,
    t_start: f64,
    t_end: f64,
    x0: &[f64],
    sampling: &Sampling,
    observer: &mut dyn Observer,
) -> Result<Solution, IntegrationError> {
    if t_end.partial_cmp(&t_start) != Some(std::cmp::Ordering::Greater) {
        return Err(IntegrationError::InvalidOption {
            option: "t_end",
            value: t_end,
            reason: "t_end must be greater than t_start",
        });
    }
    if let Some((component, value)) = first_non_finite(x0) {
        return Err(IntegrationError::NonFinite {
            time: t_start,
            component,
            value,
        });
    }
    let mut stepper = integrator.stepper(field, p, t_start, x0)?;
    let mut buffer = vec![0.0; x0.len()];
    let tolerance = 1e-12 * t_end.abs().max(t_end - t_start).max(1.0);

    let (times, every) = match sampling {
        Sampling::Times(times) => (times.as_slice(), None),
        Sampling::EverySteps(k) => (&[][..], Some((*k).max(1) as u64)),
        Sampling::Final => (&[][..], None),
    };
    let mut next_sample = 0;
    while next_sample < times.len() && times[next_sample] <= t_start + tolerance {
        observer.sample(times[next_sample], x0);
        next_sample += 1;
    }
    if every.is_some() {
        observer.sample(t_start, x0);
    }

    let mut status = Status::Completed;
    let mut steps: u64 = 0;
    while stepper.time() < t_end - tolerance {
        stepper.step(field, p, t_end)?;
        steps += 1;
        let t = stepper.time();
        let scan = if stepper.known_finite() {
            None
        } else {
            first_non_finite(stepper.state())
        };
        if let Some((component, value)) = scan {
            stepper.attribute_failure(field, p)?;
            return Err(IntegrationError::NonFinite {
                time: t,
                component,
                value,
            });
        }
        while next_sample < times.len() && times[next_sample] <= t + tolerance {
            let ts = times[next_sample].min(t);
            if ts >= t - tolerance {
                observer.sample(times[next_sample], stepper.state());
            } else {
                stepper.interpolate(field, p, ts, &mut buffer)?;
                if let Some((component, value)) = first_non_finite(&buffer) {
                    stepper.attribute_failure(field, p)?;
                    return Err(IntegrationError::NonFinite {
                        time: ts,
                        component,
                        value,
                    });
                }
                observer.sample(times[next_sample], &buffer);
            }
            next_sample += 1;
        }
        if let Some(k) = every {
            if steps.is_multiple_of(k) && t < t_end - tolerance {
                observer.sample(t, stepper.state());
            }
        }
        // A stop requested during the final step does not undo the completed run.
        if observer.step_taken(t).is_break() && t < t_end - tolerance {
            status = Status::Interrupted;
            break;
        }
    }

    let (time, state) = match status {
        Status::Interrupted => (stepper.time(), stepper.state().to_vec()),
        Status::Completed if stepper.time() > t_end + tolerance => {
            // A multistep method passed t_end: report the dense output at t_end.
            stepper.interpolate(field, p, t_end, &mut buffer)?;
            (t_end, buffer.clone())
        }
        Status::Completed => (t_end, stepper.state().to_vec()),
    };
    if every.is_some() && status == Status::Completed {
        observer.sample(time, &state);
    }
    Ok(Solution {
        status,
        time,
        state,
        counters: stepper.counters(),
    })
}
