//! A simulation's pictures, recorded so that `clusterfold plot` redraws them from the saved
//! trajectory: `trajectory` (amplitudes over time and the final state) from `trajectory.npy`,
//! `times.npy` and the component names in `final_state.csv`; `field` (space-time maps in 1D,
//! images in 2D) from the same arrays, the grid's shape read off the array and its length
//! kept in `record.json`; `snapshots` (chosen samples in the complex plane) from the samples
//! whose times `record.json` keeps.
//!
//! Only a run that held its trajectory in memory is recorded: a streamed run's pictures draw
//! the units and samples it kept while streaming, and those are not saved (its
//! `trajectory.npy` can be larger than memory).

use std::path::Path;

use super::record::RecordBuilder;
use super::replot::{Cells, PlotError, PlotRecord, SavedTable};
use crate::model::{Domain, StateLayout};
use crate::output::plot::{self, PlotFormat};
use crate::output::OutputError;

/// The name of a simulation's trajectory picture (`trajectory.png`).
pub(crate) const TRAJECTORY: &str = "trajectory";
/// The name of a field simulation's picture (`field.png`).
pub(crate) const FIELD: &str = "field";
/// The name of the picture of a simulation's `snapshots` (`snapshots.png`).
pub(crate) const SNAPSHOTS: &str = "snapshots";

/// A simulation's samples, as `trajectory.npy` and `times.npy` hold them.
pub(crate) struct Samples<'a> {
    /// The sample times.
    pub times: &'a [f64],
    /// The states, sample after sample.
    pub states: &'a [f64],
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
        ..PlotRecord::default()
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
        ..PlotRecord::default()
    };
    let draw = |path: &Path| plot::field(path, domain, samples.times, samples.states, title);
    write_picture(directory, FIELD, draw, Some(drawn), record)
}

/// Draws the snapshot picture `snapshots.<format>` of the samples `picked` (time, state)
/// into `directory`, points coloured by `colour`, and notes it in `record`; with how it was
/// drawn if the run holds its trajectory (`held`), so that a redraw finds the samples in
/// `trajectory.npy`.
pub(crate) fn write_snapshots(
    directory: (&Path, PlotFormat),
    (picked, held): (&[(f64, &[f64])], bool),
    (title, colour): (&str, &str),
    record: &mut RecordBuilder,
) -> Result<(), OutputError> {
    let drawn = held.then(|| PlotRecord {
        title: title.to_string(),
        x: "Re".into(),
        y: colour.to_string(),
        times: picked.iter().map(|p| p.0).collect(),
        ..PlotRecord::default()
    });
    let draw = |path: &Path| plot::snapshots(path, title, colour, picked);
    write_picture(directory, SNAPSHOTS, draw, drawn, record)
}

/// A simulation's saved samples, read once for all its pictures: `trajectory.npy` (its
/// shape and values) and `times.npy`, at least two samples, one row per time.
pub(crate) struct SavedSamples {
    shape: Vec<u64>,
    states: Vec<f64>,
    times: Vec<f64>,
}

impl SavedSamples {
    /// Reads the samples of the simulation in `directory`.
    pub(crate) fn read(directory: &Path) -> Result<Self, PlotError> {
        let read = |file: &str| {
            let at = directory.join(file);
            crate::output::npy::read(&at).map_err(|e| PlotError::Unreadable {
                path: at,
                message: e.to_string(),
            })
        };
        let (shape, states) = read("trajectory.npy")?;
        let (_, times) = read("times.npy")?;
        let samples = times.len();
        if shape.first() != Some(&(samples as u64)) || samples < 2 {
            return Err(PlotError::Malformed {
                path: directory.join("trajectory.npy"),
                line: 1,
                message: format!(
                    "an array of shape {shape:?} for the {samples} sample times of times.npy (a picture needs two or more)"
                ),
            });
        }
        Ok(Self {
            shape,
            states,
            times,
        })
    }
}

/// Whether `name` is one of a simulation's pictures.
pub(crate) fn is_simulation_picture(name: &str) -> bool {
    [TRAJECTORY, FIELD, SNAPSHOTS].contains(&name)
}

/// Redraws the simulation picture `name` (`trajectory`, `field` or `snapshots`) of
/// `directory` from its `saved` samples, drawn as `drawn` says, to `path`.
pub(crate) fn redraw(
    directory: &Path,
    saved: &SavedSamples,
    name: &str,
    drawn: &PlotRecord,
    path: &Path,
) -> Result<(), PlotError> {
    let SavedSamples {
        shape,
        states,
        times,
    } = saved;
    let malformed = |message: String| PlotError::Malformed {
        path: directory.join("trajectory.npy"),
        line: 1,
        message,
    };
    let samples = times.len();
    let per_sample = states.len() / samples;
    if name == SNAPSHOTS {
        // Each picked sample by its time, which times.npy holds bit for bit.
        let picked = drawn
            .times
            .iter()
            .map(|&t| {
                let k = times
                    .iter()
                    .position(|&s| s == t)
                    .ok_or_else(|| PlotError::Malformed {
                        path: directory.join("times.npy"),
                        line: 1,
                        message: format!(
                            "no sample at t = {t}, which record.json's plots.{SNAPSHOTS} shows"
                        ),
                    })?;
                Ok((t, &states[k * per_sample..(k + 1) * per_sample]))
            })
            .collect::<Result<Vec<_>, PlotError>>()?;
        plot::snapshots(path, &drawn.title, &drawn.y, &picked)?;
        return Ok(());
    }
    if name == FIELD {
        let length = drawn.length.ok_or_else(|| PlotError::Unreadable {
            path: directory.join("record.json"),
            message: format!("plots.{FIELD} has no `length` (the domain's length)"),
        })?;
        // A field's array is (samples, [n_y,] n_x, 2).
        let grid = match &shape[1..] {
            [grid @ .., 2] if matches!(grid.len(), 1 | 2) => grid,
            _ => {
                return Err(malformed(format!(
                    "an array of shape {shape:?}, not (samples, [n_y,] n_x, 2) of a field"
                )))
            }
        };
        let domain = Domain {
            shape: grid.iter().rev().map(|&k| k as usize).collect(),
            length,
        };
        plot::field(path, &domain, times, states, &drawn.title)?;
        return Ok(());
    }
    let final_state = directory.join("final_state.csv");
    let table = SavedTable::read(&final_state)?;
    let names: Vec<String> = table.header().iter().skip(1).cloned().collect();
    if names.is_empty() || per_sample % names.len() != 0 || table.rows() * names.len() != per_sample
    {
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
    let layout = layout_drawn(names, table.rows(), &drawn.y);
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
        redraw(dir, &SavedSamples::read(dir)?, name, drawn, path)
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
