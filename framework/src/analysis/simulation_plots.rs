//! A simulation's pictures, recorded so that `clusterfold plot` redraws them from the saved
//! trajectory: `trajectory` (amplitudes over time and the final state) from `trajectory.npy`,
//! `times.npy` and the component names in `final_state.csv`; `field` (space-time maps in 1D,
//! images in 2D) from the same arrays, the grid's shape read off the array and its length
//! kept in `record.json`; `snapshots` (chosen samples in the complex plane) from the samples
//! whose times `record.json` keeps.
//!
//! A streamed run's pictures draw every k-th sample of at most a few hundred evenly spaced
//! units, which it keeps while streaming; `record.json` keeps both strides, and a redraw
//! reads those rows of `trajectory.npy` one at a time (the array can be larger than memory).

use std::path::{Path, PathBuf};

use super::record::RecordBuilder;
use super::replot::{Cells, PlotError, PlotRecord, SavedTable};
use crate::model::{Domain, StateLayout};
use crate::output::plot::{self, PlotFormat};
use crate::output::{npy, OutputError};

/// The name of a simulation's trajectory picture (`trajectory.png`).
pub(crate) const TRAJECTORY: &str = "trajectory";
/// The name of a field simulation's picture (`field.png`).
pub(crate) const FIELD: &str = "field";
/// The name of the picture of a simulation's `snapshots` (`snapshots.png`).
pub(crate) const SNAPSHOTS: &str = "snapshots";

/// The samples a simulation's pictures draw: all that `trajectory.npy` and `times.npy` hold,
/// or, for a streamed run, every `strides.samples`-th sample of every `strides.units`-th unit.
pub(crate) struct Samples<'a> {
    /// The sample times.
    pub times: &'a [f64],
    /// The states, sample after sample.
    pub states: &'a [f64],
    /// How the samples were thinned from the saved ones (`None`: not at all).
    pub strides: Option<Strides>,
}

/// Every `samples`-th sample and every `units`-th unit, from the first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Strides {
    /// The sample stride.
    pub samples: usize,
    /// The unit stride.
    pub units: usize,
}

impl Samples<'_> {
    /// The record of a picture drawn from these samples, before its own axes and title.
    fn drawn(&self) -> PlotRecord {
        PlotRecord {
            sample_stride: self.strides.map(|s| s.samples),
            unit_stride: self.strides.map(|s| s.units),
            ..PlotRecord::default()
        }
    }
}

/// Draws picture `name` with `draw` into `directory` as `<name>.<format>` and notes the file
/// in `record`, and, given `drawn`, how it was drawn (what a redraw needs; a streamed run's
/// pictures give none).
pub(crate) fn write_picture(
    (directory, format): (&Path, PlotFormat),
    name: &str,
    draw: impl FnOnce(&Path) -> Result<(), OutputError>,
    drawn: Option<PlotRecord>,
    record: &mut RecordBuilder,
) -> Result<(), OutputError> {
    let picture = format!("{name}.{}", format.extension());
    draw(&directory.join(&picture))?;
    record.file(&picture);
    if let Some(drawn) = drawn {
        record.plot(name, drawn);
    }
    Ok(())
}

/// Draws the trajectory picture `trajectory.<format>` into `directory` and notes it, and
/// how it was drawn, in `record`.
pub(crate) fn write_trajectory(
    directory: (&Path, PlotFormat),
    (layout, samples): (&StateLayout, &Samples<'_>),
    title: &str,
    record: &mut RecordBuilder,
) -> Result<(), OutputError> {
    let drawn = PlotRecord {
        title: title.to_string(),
        x: "t".into(),
        y: plot::amplitude_label(layout),
        ..samples.drawn()
    };
    let draw = |path: &Path| plot::trajectory(path, layout, samples.times, samples.states, title);
    write_picture(directory, TRAJECTORY, draw, Some(drawn), record)
}

/// Draws the field picture `field.<format>` of a field on `domain` into `directory` and
/// notes it, and how it was drawn, in `record`.
pub(crate) fn write_field(
    directory: (&Path, PlotFormat),
    (domain, samples): (&Domain, &Samples<'_>),
    title: &str,
    record: &mut RecordBuilder,
) -> Result<(), OutputError> {
    let drawn = PlotRecord {
        title: title.to_string(),
        x: "x".into(),
        y: if domain.dimension() == 1 { "t" } else { "y" }.into(),
        length: Some(domain.length),
        ..samples.drawn()
    };
    let draw = |path: &Path| plot::field(path, domain, samples.times, samples.states, title);
    write_picture(directory, FIELD, draw, Some(drawn), record)
}

/// Draws the snapshot picture `snapshots.<format>` of the samples `picked` (time, state)
/// into `directory`, points coloured by `colour`, and notes it, and how it was drawn, in
/// `record`: a redraw finds the samples in `trajectory.npy` by their times.
pub(crate) fn write_snapshots(
    directory: (&Path, PlotFormat),
    picked: &[(f64, &[f64])],
    (title, colour): (&str, &str),
    record: &mut RecordBuilder,
) -> Result<(), OutputError> {
    let drawn = PlotRecord {
        title: title.to_string(),
        x: "Re".into(),
        y: colour.to_string(),
        times: picked.iter().map(|p| p.0).collect(),
        ..PlotRecord::default()
    };
    let draw = |path: &Path| plot::snapshots(path, title, colour, picked);
    write_picture(directory, SNAPSHOTS, draw, Some(drawn), record)
}

/// A simulation's saved samples, opened once for all its pictures: the rows of
/// `trajectory.npy`, read where a picture asks for them, and `times.npy`, at least two
/// samples, one row per time.
pub(crate) struct SavedSamples {
    path: PathBuf,
    rows: npy::RowReader,
    times: Vec<f64>,
    /// The last thinned samples read (trajectory and 1D field draw the same ones).
    thinned: Option<Thinned>,
}

/// Samples thinned by `strides` from units of `unit_dimension` values: their times and states.
struct Thinned {
    strides: Strides,
    unit_dimension: usize,
    times: Vec<f64>,
    states: Vec<f64>,
}

impl SavedSamples {
    /// Opens the samples of the simulation in `directory`.
    pub(crate) fn read(directory: &Path) -> Result<Self, PlotError> {
        let unreadable = |path: PathBuf, e: OutputError| PlotError::Unreadable {
            path,
            message: e.to_string(),
        };
        let path = directory.join("trajectory.npy");
        let rows = npy::RowReader::open(&path).map_err(|e| unreadable(path.clone(), e))?;
        let times = directory.join("times.npy");
        let (_, times) = npy::read(&times).map_err(|e| unreadable(times, e))?;
        let samples = times.len();
        let shape = rows.shape();
        if shape[0] != samples as u64 || samples < 2 {
            return Err(PlotError::Malformed {
                path,
                line: 1,
                message: format!(
                    "an array of shape {shape:?} for the {samples} sample times of times.npy (a picture needs two or more)"
                ),
            });
        }
        Ok(Self {
            path,
            rows,
            times,
            thinned: None,
        })
    }

    /// Sample `k`'s state.
    fn row(&mut self, k: usize) -> Result<Vec<f64>, PlotError> {
        self.rows.read(k as u64).map_err(|e| PlotError::Unreadable {
            path: self.path.clone(),
            message: e.to_string(),
        })
    }

    /// The times and states of every `strides.samples`-th sample, each state cut to every
    /// `strides.units`-th unit of `unit_dimension` values.
    fn thinned(
        &mut self,
        strides: Strides,
        unit_dimension: usize,
    ) -> Result<(&[f64], &[f64]), PlotError> {
        let drawn = |t: &Thinned| t.strides == strides && t.unit_dimension == unit_dimension;
        if !self.thinned.as_ref().is_some_and(drawn) {
            let picked: Vec<usize> = (0..self.times.len()).step_by(strides.samples).collect();
            let mut states = Vec::new();
            for &k in &picked {
                let row = self.row(k)?;
                if strides.units == 1 {
                    states.extend_from_slice(&row);
                } else {
                    for unit in row.chunks(unit_dimension).step_by(strides.units) {
                        states.extend_from_slice(unit);
                    }
                }
            }
            let times = picked.iter().map(|&k| self.times[k]).collect();
            self.thinned = Some(Thinned {
                strides,
                unit_dimension,
                times,
                states,
            });
        }
        let thinned = self.thinned.as_ref().expect("just read");
        Ok((&thinned.times, &thinned.states))
    }
}

/// The strides a picture's record gives (absent: 1), each checked to be at least 1.
fn strides_drawn(directory: &Path, name: &str, drawn: &PlotRecord) -> Result<Strides, PlotError> {
    let stride = |value: Option<usize>, key: &str| match value {
        None => Ok(1),
        Some(0) => Err(PlotError::Unreadable {
            path: directory.join("record.json"),
            message: format!("plots.{name}.{key} = 0, where a stride is 1 or more"),
        }),
        Some(k) => Ok(k),
    };
    Ok(Strides {
        samples: stride(drawn.sample_stride, "sample_stride")?,
        units: stride(drawn.unit_stride, "unit_stride")?,
    })
}

/// Whether `name` is one of a simulation's pictures.
pub(crate) fn is_simulation_picture(name: &str) -> bool {
    [TRAJECTORY, FIELD, SNAPSHOTS].contains(&name)
}

/// Redraws the simulation picture `name` (`trajectory`, `field` or `snapshots`) of
/// `directory` from its `saved` samples, drawn as `drawn` says, to `path`.
pub(crate) fn redraw(
    directory: &Path,
    saved: &mut SavedSamples,
    name: &str,
    drawn: &PlotRecord,
    path: &Path,
) -> Result<(), PlotError> {
    let strides = strides_drawn(directory, name, drawn)?;
    let shape = saved.rows.shape().to_vec();
    if name == SNAPSHOTS {
        // Each picked sample by its time, which times.npy holds bit for bit.
        let mut picked = Vec::with_capacity(drawn.times.len());
        for &t in &drawn.times {
            let k =
                saved
                    .times
                    .iter()
                    .position(|&s| s == t)
                    .ok_or_else(|| PlotError::Malformed {
                        path: directory.join("times.npy"),
                        line: 1,
                        message: format!(
                            "no sample at t = {t}, which record.json's plots.{SNAPSHOTS} shows"
                        ),
                    })?;
            picked.push((t, saved.row(k)?));
        }
        let picked: Vec<(f64, &[f64])> = picked.iter().map(|(t, x)| (*t, &x[..])).collect();
        plot::snapshots(path, &drawn.title, &drawn.y, &picked)?;
        return Ok(());
    }
    if name == FIELD {
        let length = drawn.length.ok_or_else(|| PlotError::Unreadable {
            path: directory.join("record.json"),
            message: format!("plots.{FIELD} has no `length` (the domain's length)"),
        })?;
        // A field's array is (samples, [n_y,] n_x, 2).
        let grid: Vec<usize> = match &shape[1..] {
            [grid @ .., 2] if matches!(grid.len(), 1 | 2) => {
                grid.iter().rev().map(|&k| k as usize).collect()
            }
            _ => {
                return Err(PlotError::Malformed {
                    path: saved.path.clone(),
                    line: 1,
                    message: format!(
                        "an array of shape {shape:?}, not (samples, [n_y,] n_x, 2) of a field"
                    ),
                })
            }
        };
        if let [points] = grid[..] {
            // Space-time: the samples and grid points the run drew.
            let domain = Domain {
                shape: vec![points.div_ceil(strides.units)],
                length,
            };
            let (times, states) = saved.thinned(strides, 2)?;
            plot::field(path, &domain, times, states, &drawn.title)?;
        } else {
            // An image of the last sample, on the whole grid.
            let last = saved.times.len() - 1;
            let state = saved.row(last)?;
            let domain = Domain {
                shape: grid,
                length,
            };
            plot::field(path, &domain, &saved.times[last..], &state, &drawn.title)?;
        }
        return Ok(());
    }
    let final_state = directory.join("final_state.csv");
    let table = SavedTable::read(&final_state)?;
    let names: Vec<String> = table.header().iter().skip(1).cloned().collect();
    let per_sample = saved.rows.row_length();
    if names.is_empty() || table.rows() * names.len() != per_sample {
        return Err(PlotError::Malformed {
            path: final_state,
            line: 1,
            message: format!(
                "{} units of {} components, where trajectory.npy has {per_sample} values per sample",
                table.rows(),
                names.len()
            ),
        });
    }
    let units = table.rows().div_ceil(strides.units);
    let layout = layout_drawn(names, units, &drawn.y);
    let (times, states) = saved.thinned(strides, layout.unit_dimension)?;
    plot::trajectory(path, &layout, times, states, &drawn.title)?;
    Ok(())
}

/// The layout a trajectory picture was drawn with: units of the components `names`, whose
/// amplitude `|W|` (the recorded vertical axis) names the complex component the picture
/// plots; any other axis is the first component.
fn layout_drawn(names: Vec<String>, units: usize, axis: &str) -> StateLayout {
    let complex = axis
        .strip_prefix('|')
        .and_then(|a| a.strip_suffix('|'))
        .and_then(|w| {
            let re = names.iter().position(|n| *n == format!("Re {w}"));
            match re {
                Some(re) => (names.get(re + 1) == Some(&format!("Im {w}"))).then_some(re),
                // A pair not named `Re W`, `Im W` is labelled by its first component's name.
                None => names.iter().position(|n| n == w),
            }
        });
    StateLayout {
        units,
        unit_dimension: names.len(),
        complex_offsets: complex.into_iter().collect(),
        component_names: names,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::npy;

    /// A directory with three samples of two complex units and a record of each picture.
    fn saved(name: &str) -> std::path::PathBuf {
        let dir = crate::testing::scratch_directory(&format!("simulation-plots-{name}"));
        npy::write(&dir.join("times.npy"), &[3], &[0.0, 0.5, 1.0]).unwrap();
        let states: Vec<f64> = (0..12).map(|k| 0.1 * k as f64).collect();
        npy::write(&dir.join("trajectory.npy"), &[3, 4], &states).unwrap();
        std::fs::write(
            dir.join("final_state.csv"),
            "unit,Re W,Im W\n1,0,0\n2,0,0\n",
        )
        .unwrap();
        dir
    }

    /// Reads the samples and redraws one picture, as `plot` does.
    fn redraw_from(
        dir: &std::path::Path,
        name: &str,
        drawn: &PlotRecord,
        path: &std::path::Path,
    ) -> Result<(), PlotError> {
        redraw(dir, &mut SavedSamples::read(dir)?, name, drawn, path)
    }

    fn drawn(y: &str) -> PlotRecord {
        PlotRecord {
            title: "t".into(),
            y: y.into(),
            ..PlotRecord::default()
        }
    }

    #[test]
    fn saved_samples_are_redrawn_and_what_does_not_fit_is_named() {
        let dir = saved("fit");
        let picture = dir.join("trajectory.svg");
        redraw_from(&dir, TRAJECTORY, &drawn("|W|"), &picture).unwrap();
        assert!(std::fs::read_to_string(&picture).unwrap().contains("|W|"));
        let snapshots = PlotRecord {
            times: vec![0.5, 1.0],
            ..drawn("unit index")
        };
        redraw_from(&dir, SNAPSHOTS, &snapshots, &dir.join("snapshots.svg")).unwrap();
        let message = |result: Result<(), PlotError>| result.unwrap_err().to_string();

        // A time the samples do not have, a field without its length, a trajectory that is
        // not a field's.
        let missing = PlotRecord {
            times: vec![0.25],
            ..drawn("unit index")
        };
        let refused = message(redraw_from(&dir, SNAPSHOTS, &missing, &picture));
        assert!(refused.contains("no sample at t = 0.25"), "{refused}");
        let refused = message(redraw_from(&dir, FIELD, &drawn("t"), &picture));
        assert!(refused.contains("`length`"), "{refused}");
        let field = PlotRecord {
            length: Some(1.0),
            ..drawn("t")
        };
        let refused = message(redraw_from(&dir, FIELD, &field, &picture));
        assert!(
            refused.contains("[3, 4]") && refused.contains("n_x, 2"),
            "{refused}"
        );

        // Three units named where the samples hold two; fewer samples than times.
        std::fs::write(
            dir.join("final_state.csv"),
            "unit,Re W,Im W\n1,0,0\n2,0,0\n3,0,0\n",
        )
        .unwrap();
        let refused = message(redraw_from(&dir, TRAJECTORY, &drawn("|W|"), &picture));
        assert!(
            refused.contains("final_state.csv") && refused.contains("3 units of 2"),
            "{refused}"
        );
        npy::write(&dir.join("times.npy"), &[2], &[0.0, 1.0]).unwrap();
        let refused = message(redraw_from(&dir, TRAJECTORY, &drawn("|W|"), &picture));
        assert!(
            refused.contains("[3, 4]") && refused.contains("2 sample times"),
            "{refused}"
        );
        npy::write(&dir.join("times.npy"), &[1], &[0.0]).unwrap();
        npy::write(&dir.join("trajectory.npy"), &[1, 4], &[0.0; 4]).unwrap();
        let refused = message(redraw_from(&dir, TRAJECTORY, &drawn("|W|"), &picture));
        assert!(refused.contains("two or more"), "{refused}");
    }

    #[test]
    fn a_streamed_runs_strides_pick_its_samples_and_units() {
        let dir = saved("strides");
        let mut saved = SavedSamples::read(&dir).unwrap();
        // Samples 0 and 2 of 3, unit 0 of 2 (two values per unit).
        let strides = Strides {
            samples: 2,
            units: 2,
        };
        let (times, states) = saved.thinned(strides, 2).unwrap();
        assert_eq!(times, [0.0, 1.0]);
        let expected = [0.0, 0.1, 0.8, 0.9];
        assert!(states
            .iter()
            .zip(expected)
            .all(|(a, b)| (a - b).abs() < 1e-15));
        assert_eq!(states.len(), 4);
        // One value per unit: values 0 and 2 of each kept sample.
        let (_, states) = saved.thinned(strides, 1).unwrap();
        let expected = [0.0, 0.2, 0.8, 1.0];
        assert!(states
            .iter()
            .zip(expected)
            .all(|(a, b)| (a - b).abs() < 1e-15));
        // Every sample, every unit.
        let every = Strides {
            samples: 1,
            units: 1,
        };
        let (times, states) = saved.thinned(every, 2).unwrap();
        assert_eq!((times.len(), states.len()), (3, 12));

        // The strides a record gives, and one that cannot be.
        let third = PlotRecord {
            sample_stride: Some(3),
            ..drawn("|W|")
        };
        let read = strides_drawn(&dir, TRAJECTORY, &third).unwrap();
        assert_eq!((read.samples, read.units), (3, 1));
        let zero = PlotRecord {
            unit_stride: Some(0),
            ..third
        };
        let refused = redraw(&dir, &mut saved, TRAJECTORY, &zero, &dir.join("t.svg"))
            .unwrap_err()
            .to_string();
        assert!(
            refused.contains("plots.trajectory.unit_stride = 0"),
            "{refused}"
        );
        // A trajectory drawn from every 2nd unit names half the units.
        let halved = PlotRecord {
            unit_stride: Some(2),
            ..drawn("|W|")
        };
        let picture = dir.join("halved.svg");
        redraw(&dir, &mut saved, TRAJECTORY, &halved, &picture).unwrap();
        let full = dir.join("full.svg");
        redraw(&dir, &mut saved, TRAJECTORY, &drawn("|W|"), &full).unwrap();
        assert_ne!(
            std::fs::read(&picture).unwrap(),
            std::fs::read(&full).unwrap()
        );
    }

    #[test]
    fn the_plotted_amplitude_names_the_complex_component() {
        let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let layout = layout_drawn(names(&["u", "Re W", "Im W"]), 3, "|W|");
        assert_eq!(layout.complex_offsets, [1]);
        assert_eq!((layout.units, layout.unit_dimension), (3, 3));
        assert_eq!(plot::amplitude_label(&layout), "|W|");
        // A real layout plots its first component; a pair out of order is not complex.
        let layout = layout_drawn(names(&["x", "y"]), 2, "x");
        assert!(layout.complex_offsets.is_empty());
        assert_eq!(plot::amplitude_label(&layout), "x");
        let layout = layout_drawn(names(&["Im W", "Re W"]), 2, "|W|");
        assert!(layout.complex_offsets.is_empty());
        let layout = layout_drawn(names(&["a", "u1", "u2"]), 2, "|u1|");
        assert_eq!(layout.complex_offsets, [1]);
    }
}
