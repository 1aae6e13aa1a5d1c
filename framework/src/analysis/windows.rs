//! `kind = "windows"`: the stability windows of every two-cluster state (N - x, x) along a
//! parameter, for a list of ensemble sizes, from the reduction with the cluster fraction
//! eps = x / N ([`crate::continuation::stability_windows`]): one branch per distinct fraction,
//! so an ensemble of 10^4 units costs 5000 small branches, not a 10^4-unit computation.
//!
//! Writes `windows.csv` (`units`, `x`, `eps`, `partition`, `window`, `low`, `high`,
//! `low_kind`, `high_kind`: one row per window; a state stable nowhere in the range has one row
//! with `window` = 0 and empty bounds), `windows.png` (each window as a segment at height eps,
//! one colour per N, the zeros of the named closed-form conditions marked on the axis) and
//! `record.json`. Progress counts the fractions; an interrupt leaves out the fractions not yet
//! started, and each finished one goes to the checkpoint `run --resume` takes them from.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::json;

use super::checkpoint::{self, SharedCheckpoint};
use super::diagram_data::{DiagramData, SavedPlot};
use super::distributed::Share;
use super::progress::RangeProgress;
use super::record::{RecordBuilder, RunStatus};
use super::start::synchronized_branch_start;
use super::{AnalysisError, AnalysisReport, Context, Interrupt};
use crate::config::{Config, WindowsSection};
use crate::continuation::{
    observed_stability_windows, Continuation, Fraction, FractionWindows, StabilityWindow,
    WindowsObserver,
};
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{DiagramBranch, DiagramMark};

/// A windows analysis ready to run.
#[derive(Clone)]
pub struct Plan<'a> {
    section: &'a WindowsSection,
    parameter: usize,
    guess: ClusterGuess,
    continuation: Continuation,
}

/// Resolves the parameter, the curves and the synchronized start.
pub fn prepare<'a>(
    section: &'a WindowsSection,
    key: &str,
    model: &dyn Model,
    parameters: &Parameters,
    config: &Config,
) -> Result<Plan<'a>, AnalysisError> {
    let source = &config.source;
    let known: Vec<String> = model
        .analytic_conditions()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    for (k, curve) in section.curves.iter().enumerate() {
        if !known.contains(curve) {
            return Err(source
                .invalid(
                    &format!("{key}.curves[{k}]"),
                    format!("\"{curve}\""),
                    format!(
                        "this model knows no such curve; it knows: {}",
                        known.join(", ")
                    ),
                )
                .into());
        }
    }
    if model.layout().units < 4 || !model.symmetry().permutes_units() {
        return Err(source
            .invalid(
                "model.units",
                model.layout().units,
                "the windows analysis reduces to two clusters of an S_N-symmetric ensemble \
                 of at least 4 units (any N is then reached through eps = x / N)",
            )
            .into());
    }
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

/// Runs the analysis.
pub fn run(plan: Plan<'_>, context: &Context<'_>) -> Result<AnalysisReport, AnalysisError> {
    let mut record = RecordBuilder::start(context, "windows");
    let section = plan.section;
    record.continued(&[&section.parameter]);
    let model = context.model;
    let failed = |message: String| context.failure(message);
    let write = |source: crate::output::OutputError| context.output_failure(source);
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
    .map_err(|e| failed(format!("no synchronized state at the range's start: {e}")))?;
    // Every (N, x), and the distinct fractions among them (x / N in lowest terms, and whether
    // x = 1), each computed once.
    let states: Vec<(usize, usize)> = section
        .ensembles
        .iter()
        .flat_map(|&n| (1..=n / 2).map(move |x| (n, x)))
        .collect();
    let key = |n: usize, x: usize| {
        let g = gcd(n, x);
        (x / g, n / g, x == 1)
    };
    let mut distinct: HashMap<(usize, usize, bool), usize> = HashMap::new();
    let mut fractions = Vec::new();
    for &(n, x) in &states {
        distinct.entry(key(n, x)).or_insert_with(|| {
            fractions.push(Fraction::of(n, x));
            fractions.len() - 1
        });
    }
    let continuation = plan.continuation;
    let directory = &context.directory;
    // `run --resume`: the fractions an earlier, unfinished attempt finished, taken as found;
    // every fraction this run finishes goes to its own checkpoint.
    let (identity, earlier) = checkpoint::earlier_attempt(context, "windows");
    let mut known = earlier
        .map(|body| read_windows(&body, &fractions))
        .unwrap_or_default();
    known.resize(fractions.len(), None);
    let progress = RangeProgress::new(
        context.options.show_progress,
        context.name,
        0.0,
        fractions.len() as f64,
    );
    let watch = Watch {
        interrupt: context.interrupt,
        progress: &progress,
        finished: AtomicUsize::new(0),
        known,
        taken: AtomicUsize::new(0),
        checkpoint: SharedCheckpoint::create(directory, &identity).map_err(write)?,
        share: context.share,
    };
    let windows = observed_stability_windows(
        model,
        plan.parameter,
        &p,
        &sync,
        &fractions,
        &continuation,
        &watch,
    )
    .map_err(|e| failed(e.to_string()))?;
    let completed = windows.iter().flatten().count();
    if context.share.is_some() {
        // A distributed run's first step: the fractions went to the share; rank 0 writes.
        progress.finish("shared");
        let summary = format!("{completed} of {} fractions", fractions.len());
        return Ok(context.shared_report("windows", summary));
    }
    let status = if completed == fractions.len() {
        RunStatus::Completed
    } else {
        RunStatus::Interrupted
    };
    watch
        .checkpoint
        .finish(status == RunStatus::Completed)
        .map_err(write)?;
    progress.finish(match status {
        RunStatus::Completed => "done",
        _ => "interrupted",
    });
    // After an interrupt, the states whose fraction was finished.
    let of =
        |n: usize, x: usize| -> Option<&FractionWindows> { windows[distinct[&key(n, x)]].as_ref() };
    let windows: Vec<FractionWindows> = windows.iter().flatten().cloned().collect();

    let header: Vec<String> = [
        "units",
        "x",
        "eps",
        "partition",
        "window",
        "low",
        "high",
        "low_kind",
        "high_kind",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    for &(n, x) in &states {
        let Some(found) = of(n, x) else {
            continue;
        };
        let lead = |w: usize| {
            vec![
                Cell::Integer(n as i64),
                Cell::Integer(x as i64),
                Cell::Number(found.fraction.eps),
                Cell::Text(format!("{}-{x}", n - x)),
                Cell::Integer(w as i64),
            ]
        };
        if found.windows.is_empty() {
            let mut row = lead(0);
            row.extend([Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty]);
            rows.push(row);
        }
        for (w, window) in found.windows.iter().enumerate() {
            let mut row = lead(w + 1);
            row.extend([
                Cell::Number(window.low),
                Cell::Number(window.high),
                Cell::Text(window.low_kind.into()),
                Cell::Text(window.high_kind.into()),
            ]);
            rows.push(row);
        }
    }
    csv::write(&directory.join("windows.csv"), &header, &rows).map_err(write)?;
    record.file("windows.csv");

    // The zeros of the named closed-form conditions along the range, by sign changes on a
    // fine grid refined by bisection.
    let roots: Vec<(String, f64)> = section
        .curves
        .iter()
        .flat_map(|name| {
            let g = |v: f64| {
                let mut q = p.clone();
                q[plan.parameter] = v;
                model.analytic_condition(name, &q).unwrap_or(f64::NAN)
            };
            zeros(g, section.range)
                .into_iter()
                .map(move |r| (name.clone(), r))
        })
        .collect();
    if context.options.plots {
        // The largest ensembles first, so that the sparser windows of small N stay visible
        // on top of the dense ones.
        let branches: Vec<DiagramBranch> = states
            .iter()
            .rev()
            .filter_map(|&(n, x)| Some((n, of(n, x)?)))
            .flat_map(|(n, found)| {
                found.windows.iter().map(move |w| DiagramBranch {
                    label: format!("N = {n}"),
                    points: vec![
                        (w.low, found.fraction.eps, true),
                        (w.high, found.fraction.eps, true),
                    ],
                })
            })
            .collect();
        let marks: Vec<DiagramMark> = roots
            .iter()
            .map(|(name, r)| DiagramMark {
                label: name.clone(),
                at: (*r, 0.0),
            })
            .collect();
        DiagramData::new(
            "windows",
            format!(
                "{}: stability windows of (N - x, x) states in {}",
                model.info().name,
                section.parameter
            ),
            (section.parameter.as_str(), "eps = x / N"),
            branches,
            marks,
        )
        .write(directory, context.options.diagram_format, &mut record)
        .map_err(write)?;
    }
    let points: usize = windows.iter().map(|w| w.points).sum();
    record.details(json!({
        "parameter": section.parameter,
        "range": section.range,
        "ensembles": section.ensembles,
        "states": states.len(),
        "branches": fractions.len(),
        "branches_completed": completed,
        "branches_resumed": watch.taken.load(Ordering::Relaxed),
        "points": points,
        "zeros": roots.iter().map(|(n, r)| json!({ "curve": n, "at": r })).collect::<Vec<_>>(),
    }));
    record.write(directory, status, None).map_err(write)?;
    let summary = if status == RunStatus::Completed {
        format!(
            "{} states of {} ensemble sizes from {} branches ({points} points)",
            states.len(),
            section.ensembles.len(),
            fractions.len()
        )
    } else {
        format!("{completed} of {} branches", fractions.len())
    };
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "windows",
        directory: directory.clone(),
        status,
        summary,
        final_state: None,
    })
}

/// Takes each fraction's windows as they are found: progress, interrupts, the checkpoint
/// line; hands out those an earlier attempt found, for `run --resume`.
struct Watch<'a> {
    interrupt: &'a Interrupt,
    progress: &'a RangeProgress,
    finished: AtomicUsize,
    known: Vec<Option<FractionWindows>>,
    /// How many of `known` were taken.
    taken: AtomicUsize,
    checkpoint: SharedCheckpoint,
    /// A distributed run's share: which fractions this rank follows, and where they go.
    share: Option<&'a Share>,
}

impl WindowsObserver for Watch<'_> {
    fn known(&self, index: usize) -> Option<FractionWindows> {
        let known = self.known.get(index).cloned().flatten()?;
        self.taken.fetch_add(1, Ordering::Relaxed);
        Some(known)
    }

    fn computes(&self, index: usize) -> bool {
        self.share.is_none_or(|s| s.computes(index))
    }

    fn found(&self, index: usize, windows: &FractionWindows) {
        let line = windows_line(index, windows);
        self.checkpoint.append(&line);
        if let Some(share) = self.share {
            share.record(index, &line);
        }
        let finished = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        self.progress.update(finished as f64, || {
            format!("eps = {:.4}", windows.fraction.eps)
        });
    }

    fn stop_requested(&self) -> bool {
        self.interrupt.is_requested()
    }
}

/// A fraction's checkpoint line: `index eps single points count`, then `low high low_kind
/// high_kind` per window; numbers in shortest round-trip exponent form.
fn windows_line(index: usize, found: &FractionWindows) -> Vec<u8> {
    use std::fmt::Write;
    let fraction = found.fraction;
    let mut line = format!(
        "{index} {:e} {} {} {}",
        fraction.eps,
        u8::from(fraction.single),
        found.points,
        found.windows.len()
    );
    for w in &found.windows {
        let _ = write!(
            line,
            " {:e} {:e} {} {}",
            w.low, w.high, w.low_kind, w.high_kind
        );
    }
    line.push('\n');
    line.into_bytes()
}

/// The fractions' windows a checkpoint's `body` holds ([`windows_line`]s), by index into
/// `fractions`; reading stops at the first line that does not parse or whose fraction is not
/// `fractions`' at its index.
fn read_windows(body: &[u8], fractions: &[Fraction]) -> Vec<Option<FractionWindows>> {
    let mut read = vec![None; fractions.len()];
    let parse = |line: &str| -> Option<(usize, FractionWindows)> {
        let tokens: Vec<&str> = line.split(' ').collect();
        let index: usize = tokens.first()?.parse().ok()?;
        let fraction = Fraction {
            eps: tokens.get(1)?.parse().ok()?,
            single: match *tokens.get(2)? {
                "0" => false,
                "1" => true,
                _ => return None,
            },
        };
        if fractions.get(index) != Some(&fraction) {
            return None;
        }
        let points: usize = tokens.get(3)?.parse().ok()?;
        let count: usize = tokens.get(4)?.parse().ok()?;
        if tokens.len() != 5 + 4 * count {
            return None;
        }
        let windows: Option<Vec<StabilityWindow>> = tokens[5..]
            .chunks_exact(4)
            .map(|w| {
                Some(StabilityWindow {
                    low: w[0].parse().ok()?,
                    high: w[1].parse().ok()?,
                    low_kind: StabilityWindow::end_kind(w[2])?,
                    high_kind: StabilityWindow::end_kind(w[3])?,
                })
            })
            .collect();
        Some((
            index,
            FractionWindows {
                fraction,
                windows: windows?,
                points,
            },
        ))
    };
    for line in body.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
        let Some((index, found)) = std::str::from_utf8(line).ok().and_then(parse) else {
            break;
        };
        read[index] = Some(found);
    }
    read
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The zeros of `g` on [a, b]: sign changes on 1000 intervals, each bisected to 1e-12.
fn zeros(g: impl Fn(f64) -> f64, [a, b]: [f64; 2]) -> Vec<f64> {
    const INTERVALS: usize = 1000;
    let at = |i: usize| a + (b - a) * i as f64 / INTERVALS as f64;
    let mut found = Vec::new();
    for i in 0..INTERVALS {
        let (mut lo, mut hi) = (at(i), at(i + 1));
        let (mut g_lo, g_hi) = (g(lo), g(hi));
        if !(g_lo.is_finite() && g_hi.is_finite()) || g_lo.signum() == g_hi.signum() {
            continue;
        }
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            let g_mid = g(mid);
            if g_mid.signum() == g_lo.signum() {
                lo = mid;
                g_lo = g_mid;
            } else {
                hi = mid;
            }
        }
        found.push(0.5 * (lo + hi));
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zeros_are_found_by_sign_change_and_bisection() {
        let found = zeros(|v| (v - 0.3) * (v + 0.55), [-1.0, 1.0]);
        assert_eq!(found.len(), 2);
        assert!((found[0] + 0.55).abs() < 1e-11 && (found[1] - 0.3).abs() < 1e-11);
        assert!(zeros(|v| v * v + 1.0, [-1.0, 1.0]).is_empty());
        assert_eq!(gcd(10000, 625), 625);
        assert_eq!(gcd(16, 3), 1);
    }
}

#[cfg(test)]
mod checkpoint_tests {
    use super::*;

    /// Windows lines read back as the same bits, each at its fraction's index; reading stops
    /// at the first line that is cut, of a kind not known, or of a fraction not at its index.
    #[test]
    fn windows_lines_read_back_bit_for_bit_and_stop_at_the_first_bad_one() {
        let fractions = [
            Fraction::of(16, 1),
            Fraction::of(16, 3),
            Fraction::of(100, 7),
        ];
        let found = |k: usize, windows: Vec<StabilityWindow>| FractionWindows {
            fraction: fractions[k],
            windows,
            points: 40 + k,
        };
        let w = |low: f64, high: f64, low_kind, high_kind| StabilityWindow {
            low,
            high,
            low_kind,
            high_kind,
        };
        let entries = [
            (2, found(2, vec![w(-2.0 / 3.0, 0.1 + 0.2, "T", "LP")])),
            (0, found(0, Vec::new())),
            (
                1,
                found(
                    1,
                    vec![w(-5.0, -4.0, "end", "HB"), w(-3.5, -1e-300, "BP", "end")],
                ),
            ),
        ];
        let body: Vec<u8> = entries
            .iter()
            .flat_map(|(k, f)| windows_line(*k, f))
            .collect();
        let read = read_windows(&body, &fractions);
        for (k, f) in &entries {
            assert_eq!(read[*k].as_ref(), Some(f), "{k}");
            for (a, b) in read[*k].as_ref().unwrap().windows.iter().zip(&f.windows) {
                assert_eq!(
                    (a.low.to_bits(), a.high.to_bits()),
                    (b.low.to_bits(), b.high.to_bits())
                );
            }
        }
        // Another list of fractions whose first entry differs: the reading stops at the first
        // line of that fraction.
        let others = [
            Fraction::of(16, 2),
            Fraction::of(16, 3),
            Fraction::of(100, 7),
        ];
        let read = read_windows(&body, &others);
        assert!(read[2].is_some() && read[0].is_none() && read[1].is_none());
        for bad in [
            "0 6.25e-2 1 40 1 -1e0 1e0 T\n",
            "0 6.25e-2 1 40 1 -1e0 1e0 T XX\n",
            "0 6.25e-2 0 40 0\n",
            "3 6.25e-2 1 40 0\n",
            "0 6.25e-2 1 forty 0\n",
        ] {
            let mut spoilt = windows_line(2, &entries[0].1);
            spoilt.extend(bad.as_bytes());
            spoilt.extend(windows_line(0, &entries[1].1));
            let read = read_windows(&spoilt, &fractions);
            assert!(read[2].is_some() && read[0].is_none(), "{bad}");
        }
    }
}
