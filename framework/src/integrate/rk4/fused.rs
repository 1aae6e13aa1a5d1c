//! RK4 for large mean-coupled ensembles: fused, cache-blocked, recomputing instead of storing.
//!
//! For x_k' = g(x_k, m), m = (1/N) sum_l phi(x_l) (see [`MeanField`]), an RK4 stage needs only
//! one thing from the whole ensemble: the mean m_s of its input. Given m_1..m_s, the stages
//! k_1..k_s of any block of units follow from that block's x alone. So a step is four sweeps
//! over blocks of units; sweep s recomputes k_1..k_s for its block in cache-resident buffers and
//! accumulates phi of the next stage input, which yields m_{s+1}; the last sweep also forms the
//! new state. The state is read four times and written once, instead of about 27 array passes
//! of a generic RK4 step, at the price of 10 instead of 4 unit evaluations: a good trade for
//! cheap units, whose generic step is bound by memory bandwidth. Blocks are swept in parallel
//! and their partial sums combined in block order, so the result is independent of the number
//! of threads.
//!
//! Dense output uses the continuous extension of RK4 (third order), recomputing the stages
//! from the previous state and the stored stage means:
//! x(t_n + s h) = x_n + h (b1(s) k1 + b2(s) (k2 + k3) + b4(s) k4) with
//! b1 = s - 3s^2/2 + 2s^3/3, b2 = s^2 - 2s^3/3, b4 = -s^2/2 + 2s^3/3.

use std::sync::Mutex;

use rayon::prelude::*;

use super::super::{fixed_time, Counters, IntegrationError, Stepper};
use crate::model::{FieldError, MeanField, VectorField};

/// Units per block: the block buffers (five arrays) stay within the L2 cache.
const BLOCK_UNITS: usize = 1024;
/// Smaller ensembles live in cache anyway and take the generic RK4 path, which measured
/// faster there (0.8 us against 1.3 us per step for N = 100).
pub(super) const MIN_UNITS: usize = 8192;
/// Ensembles at least this large sweep their blocks in parallel.
const PARALLEL_UNITS: usize = 1 << 15;

/// Per-thread buffers for one block: the four stages and a stage input.
struct BlockBuffers {
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
}

impl BlockBuffers {
    fn new(len: usize) -> Self {
        Self {
            k: [
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
            ],
            stage: vec![0.0; len],
        }
    }
}

pub(super) struct FusedRk4Stepper {
    dt: f64,
    t0: f64,
    step_index: u64,
    t: f64,
    t_previous: f64,
    units: usize,
    block_len: usize,
    x: Vec<f64>,
    x_previous: Vec<f64>,
    /// Stage means m_1..m_4 of the last step (m_1 = mean of its initial state).
    means: [Vec<f64>; 4],
    /// Mean of the current state: m_1 of the next step.
    next_mean: Vec<f64>,
    /// Per block: the partial sums of phi, then a non-finite flag.
    partials: Vec<f64>,
    /// Block buffers, one per worker thread plus one for the calling thread.
    scratch: Vec<Mutex<BlockBuffers>>,
    finite: bool,
    counters: Counters,
}

impl FusedRk4Stepper {
    pub(super) fn new(
        dt: f64,
        mean_field: &dyn MeanField,
        units: usize,
        t0: f64,
        x0: &[f64],
    ) -> Result<Self, FieldError> {
        let block_len = BLOCK_UNITS * (x0.len() / units);
        let c = mean_field.coupling_dimension();
        let blocks = units.div_ceil(BLOCK_UNITS);
        let workers = rayon::current_num_threads() + 1;
        let mut m1 = vec![0.0; c];
        mean_field.add_coupling(x0, &mut m1)?;
        m1.iter_mut().for_each(|m| *m /= units as f64);
        Ok(Self {
            dt,
            t0,
            step_index: 0,
            t: t0,
            t_previous: t0,
            units,
            block_len,
            x: x0.to_vec(),
            x_previous: x0.to_vec(),
            means: [m1.clone(), vec![0.0; c], vec![0.0; c], vec![0.0; c]],
            next_mean: m1,
            partials: vec![0.0; blocks * (c + 1)],
            scratch: (0..workers)
                .map(|_| Mutex::new(BlockBuffers::new(block_len)))
                .collect(),
            finite: true,
            counters: Counters::default(),
        })
    }

    /// Sweep `s` (1..=4) of a step of size h from `x_previous`; stores m_{s+1} (or, after the
    /// last sweep, the new state and its mean as m_1).
    fn sweep(
        &mut self,
        mean_field: &dyn MeanField,
        p: &[f64],
        h: f64,
        s: usize,
    ) -> Result<(), FieldError> {
        let c = mean_field.coupling_dimension();
        let stride = c + 1;
        let block_len = self.block_len;
        let Self {
            x,
            x_previous,
            means,
            partials,
            scratch,
            units,
            ..
        } = self;
        let known: [&[f64]; 4] = [&means[0], &means[1], &means[2], &means[3]];
        let block =
            |buffers: &mut BlockBuffers, old: &[f64], new: &mut [f64], partial: &mut [f64]| {
                let (sums, flag) = partial.split_at_mut(c);
                sums.fill(0.0);
                flag[0] = 0.0;
                stages(mean_field, p, h, old, &known, s, buffers)?;
                let n = old.len();
                if s < 4 {
                    return mean_field.add_coupling(&buffers.stage[..n], sums);
                }
                let [k1, k2, k3, k4] = &buffers.k;
                let sixth = h / 6.0;
                let mut non_finite = false;
                for i in 0..n {
                    new[i] = old[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                    non_finite |= !new[i].is_finite();
                }
                flag[0] = f64::from(u8::from(non_finite));
                mean_field.add_coupling(new, sums)
            };
        if *units >= PARALLEL_UNITS {
            x_previous
                .par_chunks(block_len)
                .zip(x.par_chunks_mut(block_len))
                .zip(partials.par_chunks_mut(stride))
                .try_for_each(|((old, new), partial)| {
                    let slot =
                        rayon::current_thread_index().map_or(0, |i| (i + 1).min(scratch.len() - 1));
                    let mut buffers = scratch[slot].lock().unwrap_or_else(|e| e.into_inner());
                    block(&mut buffers, old, new, partial)
                })?;
        } else {
            let mut buffers = scratch[0].lock().unwrap_or_else(|e| e.into_inner());
            for ((old, new), partial) in x_previous
                .chunks(block_len)
                .zip(x.chunks_mut(block_len))
                .zip(partials.chunks_mut(stride))
            {
                block(&mut buffers, old, new, partial)?;
            }
        }
        // Combine in block order: the same sums for any number of threads.
        let mean = if s < 4 {
            &mut self.means[s]
        } else {
            &mut self.next_mean
        };
        mean.fill(0.0);
        let mut non_finite = 0.0;
        for partial in self.partials.chunks(stride) {
            for (m, v) in mean.iter_mut().zip(partial) {
                *m += v;
            }
            non_finite += partial[c];
        }
        let scale = 1.0 / self.units as f64;
        mean.iter_mut().for_each(|m| *m *= scale);
        if s == 4 {
            self.finite = non_finite == 0.0;
        }
        Ok(())
    }
}

/// Computes k_1..k_s of one block `x` from the stage means; afterwards `stage` holds the input
/// of stage s + 1 (for s < 4).
fn stages(
    mean_field: &dyn MeanField,
    p: &[f64],
    h: f64,
    x: &[f64],
    means: &[&[f64]; 4],
    s: usize,
    buffers: &mut BlockBuffers,
) -> Result<(), FieldError> {
    const NEXT: [f64; 3] = [0.5, 0.5, 1.0];
    let n = x.len();
    let BlockBuffers { k, stage } = buffers;
    let stage = &mut stage[..n];
    for j in 0..s {
        let kj = &mut k[j][..n];
        if j == 0 {
            mean_field.eval_units(x, means[0], p, kj)?;
        } else {
            mean_field.eval_units(stage, means[j], p, kj)?;
        }
        if j < 3 {
            let a = NEXT[j] * h;
            for i in 0..n {
                stage[i] = x[i] + a * kj[i];
            }
        }
    }
    Ok(())
}

impl Stepper for FusedRk4Stepper {
    fn step(
        &mut self,
        field: &dyn VectorField,
        p: &[f64],
        t_max: f64,
    ) -> Result<(), IntegrationError> {
        let mean_field = mean_field_of(field);
        let regular = fixed_time(self.t0, self.step_index + 1, self.dt);
        let t_next = if regular > t_max { t_max } else { regular };
        let h = t_next - self.t;
        std::mem::swap(&mut self.x, &mut self.x_previous);
        self.means[0].copy_from_slice(&self.next_mean);
        let t = self.t;
        for s in 1..=4 {
            self.sweep(mean_field, p, h, s)
                .map_err(|source| IntegrationError::Field { time: t, source })?;
        }
        self.t_previous = self.t;
        self.t = t_next;
        if t_next == regular {
            self.step_index += 1;
        }
        self.counters.steps += 1;
        self.counters.evaluations += 4;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64] {
        &self.x
    }

    fn previous_time(&self) -> f64 {
        self.t_previous
    }

    fn interpolate(
        &self,
        field: &dyn VectorField,
        p: &[f64],
        t: f64,
        out: &mut [f64],
    ) -> Result<(), IntegrationError> {
        let h = self.t - self.t_previous;
        if h == 0.0 {
            out.copy_from_slice(&self.x);
            return Ok(());
        }
        let mean_field = mean_field_of(field);
        let s = (t - self.t_previous) / h;
        let (s2, s3) = (s * s, s * s * s);
        let b1 = h * (s - 1.5 * s2 + 2.0 * s3 / 3.0);
        let b2 = h * (s2 - 2.0 * s3 / 3.0);
        let b4 = h * (-0.5 * s2 + 2.0 * s3 / 3.0);
        let known: [&[f64]; 4] = [
            &self.means[0],
            &self.means[1],
            &self.means[2],
            &self.means[3],
        ];
        let mut buffers = self.scratch[0].lock().unwrap_or_else(|e| e.into_inner());
        for (old, out) in self
            .x_previous
            .chunks(self.block_len)
            .zip(out.chunks_mut(self.block_len))
        {
            stages(mean_field, p, h, old, &known, 4, &mut buffers)
                .map_err(|source| IntegrationError::Field { time: t, source })?;
            let [k1, k2, k3, k4] = &buffers.k;
            for i in 0..old.len() {
                out[i] = old[i] + b1 * k1[i] + b2 * (k2[i] + k3[i]) + b4 * k4[i];
            }
        }
        Ok(())
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    fn known_finite(&self) -> bool {
        self.finite
    }
}

fn mean_field_of(field: &dyn VectorField) -> &dyn MeanField {
    field
        .mean_field()
        .expect("the fused RK4 stepper is created only for mean-coupled fields")
}
