//! `kind = "atlas"`: from the synchronized state, every two-cluster branch (and optionally the
//! three-cluster branches born on them), with full stability and all special points.
//!
//! Writes `branches.csv`, `special_points.csv`, `bifurcation.png` and `record.json`; with
//! `[analysis.orbits]` also the periodic orbits born at the branches' Hopf and oscillatory
//! transverse points (`orbits.rs`). Progress counts the branches; an interrupt ends the
//! branches under way where they are and starts no new one (nor the orbits); each finished
//! branch goes to the checkpoint, so `run --resume` computes only the others.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::json;

use super::budget::{self, Budget};
use super::checkpoint::{self, SharedCheckpoint};
use super::progress::CountProgress;
use super::record::{RecordBuilder, RunStatus};
use super::start::synchronized_branch_start;
use super::{branches, orbits, AnalysisError, AnalysisReport, Context, Interrupt};
use crate::config::{AtlasSection, Config};
use crate::continuation::{
    observed_atlas, AtlasEnd, AtlasObserver, AtlasOptions, Branch, Continuation,
};
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};

/// An atlas ready to run.
pub struct Plan<'a> {
    section: &'a AtlasSection,
    parameter: usize,
    guess: ClusterGuess,
    continuation: Continuation,
}

/// Resolves the parameter and the synchronized start (at the first value of the range).
pub fn prepare<'a>(
    section: &'a AtlasSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let (parameter, guess, continuation) = synchronized_branch_start(
        (
            &section.parameter,
            section.range,
            section.start.as_ref(),
            section.step,
            section.max_step,
        ),
        key,
        model,
        parameters,
        config,
    )?;
    Ok(Plan {
        section,
        parameter,
        guess,
        continuation,
    })
}

/// Runs the atlas.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "atlas");
    let section = plan.section;
    record.continued(&[&section.parameter]);
    let model = context.model;
    let mut p = context.parameters.values().to_vec();
    p[plan.parameter] = section.range[0];
    let sync = ClusterState::solve(
        model,
        plan.guess.partition.clone(),
        &plan.guess.clusters,
        plan.guess.frequency,
        &p,
        &Newton::default(),
    )
    .map_err(|e| AnalysisError::Numerics {
        analysis: context.name.to_string(),
        message: format!(
            "no synchronized state at {} = {}: {e}",
            section.parameter, section.range[0]
        ),
    })?;
    // The branches' count grows with the units (N for two clusters, N^2 for three): all of
    // them together may hold what `[limits] memory_gb` allows.
    let max_clusters = section.clusters.unwrap_or(2);
    let budget = Budget::of(context.config);
    let state_bytes = 8.0 * (max_clusters * model.layout().unit_dimension + 1) as f64;
    let atlas_options = AtlasOptions {
        continuation: plan.continuation,
        max_clusters,
        max_total_points: budget.branch_points(state_bytes),
        ..AtlasOptions::within(section.range[0], section.range[1])
    };
    // `run --resume`: the branches an earlier, unfinished attempt finished, by start; every
    // branch this run finishes goes to its own checkpoint.
    let (identity, earlier) = checkpoint::earlier_attempt(context, "atlas");
    let progress = CountProgress::new(context.options.show_progress, context.name);
    let watch = Watch {
        interrupt: context.interrupt,
        progress: &progress,
        finished: AtomicUsize::new(0),
        known: earlier.map(|body| read_branches(&body)).unwrap_or_default(),
        taken: AtomicUsize::new(0),
        checkpoint: SharedCheckpoint::create(&context.directory, &identity)
            .map_err(|source| context.output_failure(source))?,
    };
    let result = observed_atlas(model, plan.parameter, &p, &sync, &atlas_options, &watch);
    let status = match result.end {
        AtlasEnd::Completed => RunStatus::Completed,
        AtlasEnd::Interrupted => RunStatus::Interrupted,
        AtlasEnd::PointLimit => RunStatus::Failed,
    };
    watch
        .checkpoint
        .finish(status == RunStatus::Completed)
        .map_err(|source| context.output_failure(source))?;
    progress.finish(match status {
        RunStatus::Completed => "branches: done",
        RunStatus::Interrupted => "branches: interrupted",
        _ => "branches: at the memory limit",
    });
    let refs: Vec<_> = result.branches.iter().map(|b| &b.branch).collect();
    let title = format!(
        "{} ({} units): cluster branches in {}",
        model.info().name,
        model.layout().units,
        section.parameter
    );
    let (periodic, periodic_summary) = match &section.orbits {
        Some(orbits_section) if status == RunStatus::Completed => {
            let bounds = atlas_options.continuation.bounds;
            let computed = orbits::follow(orbits_section, context, plan.parameter, &refs, bounds)?;
            let (orbits, summary) =
                orbits::write(&mut record, context, &section.parameter, &computed)?;
            (Some(orbits), Some(summary))
        }
        _ => (None, None),
    };
    let written = branches::write(
        &mut record,
        &context.directory,
        context.name,
        model,
        &section.parameter,
        &refs,
        context.options,
        &title,
        periodic.as_ref(),
    )?;
    record.details(json!({
        "parameter": section.parameter,
        "range": section.range,
        "max_clusters": atlas_options.max_clusters,
        "branches": result.branches.iter().map(|b| json!({
            "partition": b.branch.points.first().map(|p| p.state.partition.label()),
            "parent": b.parent,
            "origin": b.origin,
            "points": b.branch.points.len(),
            "special_points": b.branch.special.len(),
            "stop": b.branch.stop,
        })).collect::<Vec<_>>(),
        "orbits": periodic_summary,
        "branches_resumed": watch.taken.load(Ordering::Relaxed),
    }));
    if result.end == AtlasEnd::PointLimit {
        let message = format!(
            "the atlas's {} branches hold {} points, over the {} that `[limits] memory_gb` = \
             {} allows ({} per point): the branches not yet started are left out; lower the \
             units or `clusters`, or raise the limit",
            result.branches.len(),
            written.counts.0,
            atlas_options.max_total_points,
            budget::human(budget.memory_bytes()),
            budget::human(state_bytes + budget::BYTES_PER_BRANCH_POINT),
        );
        record
            .write(&context.directory, RunStatus::Failed, Some(message.clone()))
            .map_err(|source| context.output_failure(source))?;
        return Err(context.failure(message));
    }
    let status = match status {
        RunStatus::Completed => branches::status_after(context),
        interrupted => interrupted,
    };
    branches::complete(
        record,
        context,
        "atlas",
        status,
        format!(
            "{} branches, {} points, {} special points",
            result.branches.len(),
            written.counts.0,
            written.counts.1
        ),
    )
}

/// Takes each branch as it is finished: progress, the checkpoint line; hands out those an
/// earlier attempt finished, for `run --resume`.
struct Watch<'a> {
    interrupt: &'a Interrupt,
    progress: &'a CountProgress,
    finished: AtomicUsize,
    known: HashMap<usize, Option<Branch>>,
    /// How many of `known` were taken.
    taken: AtomicUsize,
    checkpoint: SharedCheckpoint,
}

impl AtlasObserver for Watch<'_> {
    fn known(&self, start: usize) -> Option<Option<Branch>> {
        let known = self.known.get(&start).cloned()?;
        self.taken.fetch_add(1, Ordering::Relaxed);
        Some(known)
    }

    fn found(&self, start: usize, branch: Option<&Branch>) {
        if let Some(line) = branch_line(start, branch) {
            self.checkpoint.append(&line);
        }
        let finished = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        self.progress.update(finished, || match branch {
            Some(b) => format!(
                "branches, last {}",
                b.points
                    .first()
                    .map_or_else(String::new, |p| p.state.partition.label())
            ),
            None => "branches".to_string(),
        });
    }

    fn interrupt(&self) -> Option<&Interrupt> {
        Some(self.interrupt)
    }
}

/// A finished start's checkpoint line, `start json` (the branch as JSON, `null` for a start
/// that gave none); `None` for a branch whose JSON would not read back equal (a non-finite
/// number, a failure as its stop): a resumed run computes that one again.
fn branch_line(start: usize, branch: Option<&Branch>) -> Option<Vec<u8>> {
    let json = serde_json::to_string(&branch).ok()?;
    let back: Option<Branch> = serde_json::from_str(&json).ok()?;
    (back.as_ref() == branch).then(|| format!("{start} {json}\n").into_bytes())
}

/// The branches a checkpoint's `body` holds ([`branch_line`]s), by start; reading stops at
/// the first line that does not parse.
fn read_branches(body: &[u8]) -> HashMap<usize, Option<Branch>> {
    let mut read = HashMap::new();
    for line in body.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
        let parsed = std::str::from_utf8(line).ok().and_then(|line| {
            let (start, json) = line.split_once(' ')?;
            Some((start.parse().ok()?, serde_json::from_str(json).ok()?))
        });
        let Some((start, branch)) = parsed else {
            break;
        };
        read.insert(start, branch);
    }
    read
}

#[cfg(test)]
mod checkpoint_tests {
    use super::*;
    use crate::continuation::{
        BranchPoint, ContinuationError, Refinement, SpecialKind, SpecialPoint, StopReason,
        Unevaluable,
    };
    use crate::equilibria::ClusterState;
    use crate::symmetry::Partition;

    fn state(sizes: &[usize], clusters: Vec<f64>, frequency: Option<f64>) -> ClusterState {
        ClusterState {
            partition: Partition::new(sizes).unwrap(),
            clusters,
            frequency,
            residual: 3.1e-15,
        }
    }

    /// A branch with a point of every number kind the JSON must give back: thirds, a
    /// subnormal, -0, 1e300, every special-point kind, an unrefined point.
    fn branch(stop: StopReason) -> Branch {
        let point = |parameter: f64, clusters| BranchPoint {
            parameter,
            state: state(&[3, 1], clusters, Some(1.0 / 3.0)),
            unstable_reduced: 1,
            unstable_integrity: 2,
            unstable: 3,
        };
        let special = |kind, refinement| SpecialPoint {
            kind,
            parameter: -2.0 / 3.0,
            state: state(
                &[2, 1, 1],
                vec![0.1 + 0.2, -0.0, 5e-324, 1e300, 7.0, -1.5],
                None,
            ),
            unstable_before: 0,
            unstable_after: 1,
            z: vec![0.1, std::f64::consts::PI, -2.0 / 3.0],
            tangent: vec![0.6, -0.8, 1e-17],
            refinement,
        };
        Branch {
            points: vec![
                point(-4.0, vec![0.3, -0.7, 1.1, 2.0 / 7.0]),
                point(-3.9, vec![0.31, -0.69, 1.09, 2.0 / 9.0]),
            ],
            special: vec![
                special(SpecialKind::Fold, Refinement::Converged),
                special(
                    SpecialKind::BranchPoint,
                    Refinement::Unrefined {
                        bracket: 1e-3 / 3.0,
                        reason: Unevaluable::OtherBranch,
                    },
                ),
                special(SpecialKind::Hopf { frequency: 0.7 }, Refinement::Converged),
                special(
                    SpecialKind::Transverse {
                        cluster: 1,
                        frequency: 0.0,
                    },
                    Refinement::Converged,
                ),
            ],
            stop,
        }
    }

    /// Branches read back as the same bits, each at its start, a start without a branch as
    /// such; a branch whose JSON would not read back equal gets no line; reading stops at the
    /// first line cut or not parsed.
    #[test]
    fn branch_lines_read_back_bit_for_bit_and_stop_at_the_first_bad_one() {
        let stops = [
            StopReason::ParameterBound,
            StopReason::ClustersMerged,
            StopReason::CoordinateValue {
                coordinate: 3,
                value: 0.25,
            },
            StopReason::ObservableValue {
                observable: "stock".into(),
                value: -0.25,
            },
            StopReason::SpecialPointCount {
                kind: "LP".into(),
                count: 3,
            },
            StopReason::ClosedBranch,
        ];
        let mut body = Vec::new();
        for (start, stop) in stops.iter().enumerate() {
            body.extend(branch_line(start + 1, Some(&branch(stop.clone()))).unwrap());
        }
        body.extend(branch_line(0, None).unwrap());
        // Clusters count from 1 in the JSON, as in every output: cluster 1 is written 2.
        let text = String::from_utf8(body.clone()).unwrap();
        assert!(text.contains(r#"{"kind":"T","cluster":2,"frequency":0.0}"#));
        assert!(
            read_branches(text.replace(r#""cluster":2"#, r#""cluster":0"#).as_bytes()).is_empty()
        );
        let read = read_branches(&body);
        assert_eq!(read.len(), stops.len() + 1);
        assert_eq!(read[&0], None);
        for (start, stop) in stops.iter().enumerate() {
            let back = read[&(start + 1)].as_ref().unwrap();
            assert_eq!(back, &branch(stop.clone()));
            let bits = |b: &Branch| -> Vec<u64> {
                let special = &b.special[0].state.clusters;
                special.iter().map(|v| v.to_bits()).collect()
            };
            assert_eq!(bits(back), bits(&branch(stop.clone())));
        }
        // What JSON cannot give back is not written: an error as the stop, a NaN.
        let failed = branch(StopReason::Failure(ContinuationError::Singular {
            matrix: "dG/dz",
        }));
        assert_eq!(branch_line(9, Some(&failed)), None);
        let mut nan = branch(StopReason::ParameterBound);
        nan.points[1].state.frequency = Some(f64::NAN);
        assert_eq!(branch_line(9, Some(&nan)), None);
        // A line cut by a kill ends the reading, and so does anything after it.
        let whole = branch_line(4, Some(&branch(StopReason::ClosedBranch))).unwrap();
        let mut cut = branch_line(2, None).unwrap();
        cut.extend(&whole[..whole.len() / 2]);
        cut.push(b'\n');
        cut.extend(branch_line(5, None).unwrap());
        let read = read_branches(&cut);
        assert_eq!(read.len(), 1);
        assert_eq!(read[&2], None);
        assert!(read_branches(b"x null\n").is_empty());
    }
}
