//! `kind = "windows"`: the stability windows of every two-cluster state (N - x, x) along a
//! parameter, for a list of ensemble sizes, from the reduction with the cluster fraction
//! eps = x / N ([`crate::continuation::stability_windows`]): one branch per distinct fraction,
//! so an ensemble of 10^4 units costs 5000 small branches, not a 10^4-unit computation.
//!
//! Writes `windows.csv` (`units`, `x`, `eps`, `partition`, `window`, `low`, `high`,
//! `low_kind`, `high_kind`: one row per window; a state stable nowhere in the range has one row
//! with `window` = 0 and empty bounds), `windows.png` (each window as a segment at height eps,
//! one colour per N, the zeros of the named closed-form conditions marked on the axis) and
//! `record.json`.

use std::collections::HashMap;

use serde_json::json;

use super::record::{RecordBuilder, RunStatus};
use super::start::synchronized_branch_start;
use super::{AnalysisError, AnalysisReport, Context};
use crate::config::{Config, WindowsSection};
use crate::continuation::{stability_windows, Continuation, Fraction, FractionWindows};
use crate::equilibria::{ClusterState, Newton};
use crate::model::{ClusterGuess, Model, Parameters};
use crate::output::csv::{self, Cell};
use crate::output::plot::{self, DiagramBranch, DiagramMark};

/// A windows analysis ready to run.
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
    let windows = stability_windows(model, plan.parameter, &p, &sync, &fractions, &continuation)
        .map_err(|e| failed(e.to_string()))?;
    let of = |n: usize, x: usize| -> &FractionWindows { &windows[distinct[&key(n, x)]] };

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
        let found = of(n, x);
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
    let directory = &context.directory;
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
            .flat_map(|&(n, x)| {
                let found = of(n, x);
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
        plot::bifurcation(
            &directory.join("windows.png"),
            &format!(
                "{}: stability windows of (N - x, x) states in {}",
                model.info().name,
                section.parameter
            ),
            (section.parameter.as_str(), "eps = x / N"),
            &branches,
            &marks,
        )
        .map_err(write)?;
        record.file("windows.png");
    }
    let points: usize = windows.iter().map(|w| w.points).sum();
    record.details(json!({
        "parameter": section.parameter,
        "range": section.range,
        "ensembles": section.ensembles,
        "states": states.len(),
        "branches": fractions.len(),
        "points": points,
        "zeros": roots.iter().map(|(n, r)| json!({ "curve": n, "at": r })).collect::<Vec<_>>(),
    }));
    record
        .write(directory, RunStatus::Completed, None)
        .map_err(write)?;
    Ok(AnalysisReport {
        name: context.name.to_string(),
        kind: "windows",
        directory: directory.clone(),
        status: RunStatus::Completed,
        summary: format!(
            "{} states of {} ensemble sizes from {} branches ({points} points)",
            states.len(),
            section.ensembles.len(),
            fractions.len()
        ),
        final_state: None,
    })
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
