//! `snapshots = [t, ...]` of a simulation: the samples nearest chosen times, kept as they
//! stream past (a streamed run never holds its trajectory) and drawn in the complex plane.

/// The sample nearest each wanted time, among those offered so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshots {
    wanted: Vec<f64>,
    picked: Vec<Option<(f64, Vec<f64>)>>,
}

impl Snapshots {
    /// Nothing picked yet for the times `wanted`.
    pub fn new(wanted: &[f64]) -> Self {
        Self {
            wanted: wanted.to_vec(),
            picked: vec![None; wanted.len()],
        }
    }

    /// Offers the sample x at time t: it replaces the pick of every wanted time it is
    /// strictly nearer to (so of two equally near samples the earlier stays).
    pub fn offer(&mut self, t: f64, x: &[f64]) {
        for (&w, pick) in self.wanted.iter().zip(&mut self.picked) {
            let nearer = match pick {
                Some((s, _)) => (t - w).abs() < (*s - w).abs(),
                None => true,
            };
            if nearer {
                *pick = Some((t, x.to_vec()));
            }
        }
    }

    /// (time of the sample, the sample) per wanted time that has one, in the order given.
    pub fn picked(&self) -> Vec<(f64, &[f64])> {
        self.picked
            .iter()
            .flatten()
            .map(|(t, x)| (*t, &x[..]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::Snapshots;

    #[test]
    fn each_time_keeps_its_nearest_sample() {
        let mut snapshots = Snapshots::new(&[0.26, 1.0, 0.75]);
        assert!(snapshots.picked().is_empty());
        for k in 0..=4 {
            let t = 0.25 * k as f64;
            snapshots.offer(t, &[t, -t]);
        }
        let picked = snapshots.picked();
        let times: Vec<f64> = picked.iter().map(|p| p.0).collect();
        assert_eq!(times, [0.25, 1.0, 0.75]);
        assert_eq!(picked[0].1, [0.25, -0.25]);
        // A tie keeps the earlier sample.
        let mut tie = Snapshots::new(&[0.5]);
        tie.offer(0.25, &[1.0]);
        tie.offer(0.75, &[2.0]);
        assert_eq!(tie.picked(), vec![(0.25, &[1.0][..])]);
    }
}
