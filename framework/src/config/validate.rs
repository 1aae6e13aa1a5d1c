//! Checks on values that the schema's types cannot express.

use std::collections::BTreeSet;

use super::{
    AnalysisSection, AxisSection, ClustersSection, Config, ConfigError, ExponentsSection,
    InitialKind, InitialSection, Method, RelativeEquilibriumSection, ScanSection, SimulateSection,
    StartSection, SweepSection,
};

pub(super) fn config(config: &Config) -> Result<(), ConfigError> {
    let source = &config.source;
    let model = &config.model;
    match (&model.plugin, &model.path) {
        (Some(_), Some(_)) => {
            return Err(source.invalid(
                "model.path",
                "(both set)",
                "give either `plugin` (a built-in model) or `path` (a plugin library), not both",
            ))
        }
        (None, None) => {
            return Err(source.invalid(
                "model",
                "(missing)",
                "name a model: `plugin = \"stuart-landau\"` or `path = \"libmodel.so\"`",
            ))
        }
        _ => {}
    }
    if model.units == Some(0) {
        return Err(source.invalid("model.units", 0, "an ensemble needs units >= 1"));
    }
    for (key, value) in [
        ("limits.memory_gb", config.limits.memory_gb),
        ("limits.disk_gb", config.limits.disk_gb),
    ] {
        if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(source.invalid(key, value, "a limit must be a positive number of GB"));
        }
    }
    for (name, value) in &model.parameters {
        if !value.is_finite() {
            return Err(source.invalid(
                &format!("model.parameters.{name}"),
                value,
                "parameters must be finite",
            ));
        }
    }

    /// Longest analysis name: a directory name, with room for the staging suffix within the
    /// usual 255-byte limit of a file name.
    const MAX_NAME_LENGTH: usize = 200;
    let mut names = BTreeSet::new();
    for (i, analysis) in config.analyses.iter().enumerate() {
        let path = format!("analysis[{i}]");
        if !names.insert(analysis.name().to_string()) {
            return Err(source.invalid(
                &format!("{path}.name"),
                format!("\"{}\"", analysis.name()),
                "two analyses write to the same output directory; give each a distinct `name`",
            ));
        }
        let name = analysis.name();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || name.starts_with('.')
        {
            return Err(source.invalid(
                &format!("{path}.name"),
                format!("\"{name}\""),
                "names become directory names: use letters, digits, '-', '_' and '.'",
            ));
        }
        if name.len() > MAX_NAME_LENGTH {
            return Err(source.invalid(
                &format!("{path}.name"),
                format!("\"{name}\""),
                format!(
                    "names become directory names: at most {MAX_NAME_LENGTH} characters ({} given)",
                    name.len()
                ),
            ));
        }
        if analysis.units() == Some(0) {
            return Err(source.invalid(
                &format!("{path}.units"),
                0,
                "an ensemble needs units >= 1",
            ));
        }
        for (name, value) in analysis.parameters().into_iter().flatten() {
            if !value.is_finite() {
                return Err(source.invalid(
                    &format!("{path}.parameters.{name}"),
                    value,
                    "parameters must be finite",
                ));
            }
        }
        match analysis {
            AnalysisSection::Simulate(s) => simulate(s, &path, config)?,
            AnalysisSection::Stability(s) => {
                start(&s.start, &format!("{path}.start"), config, true)?
            }
            AnalysisSection::Scan(s) => scan(s, &path, config)?,
            AnalysisSection::Continuation(s) => {
                start(&s.start, &format!("{path}.start"), config, true)?;
                match (&s.second_parameter, s.second_range) {
                    (Some(second), _) if *second == s.parameter => {
                        return Err(source.invalid(
                            &format!("{path}.second_parameter"),
                            format!("\"{second}\""),
                            "the second parameter must differ from `parameter`: curves are \
                             followed in the plane of the two",
                        ))
                    }
                    (Some(_), Some(r)) => range(r, &format!("{path}.second_range"), config)?,
                    (None, None) => {}
                    (Some(_), None) => {
                        return Err(source.invalid(
                            &format!("{path}.second_range"),
                            "(missing)",
                            "a second parameter needs its range",
                        ))
                    }
                    (None, Some(_)) => {
                        return Err(source.invalid(
                            &format!("{path}.second_parameter"),
                            "(missing)",
                            "second_range needs second_parameter",
                        ))
                    }
                }
                range(s.range, &format!("{path}.range"), config)?;
                steps(s.step, s.max_step, &path, config)?;
                direction(s.direction.as_deref(), &format!("{path}.direction"), config)?;
                continuation_stops(s, &path, config)?;
                if let Some(orbits) = &s.orbits {
                    periodic_orbits(orbits, &format!("{path}.orbits"), config)?;
                }
            }
            AnalysisSection::Atlas(s) => {
                if let Some(st) = &s.start {
                    start(st, &format!("{path}.start"), config, false)?;
                }
                range(s.range, &format!("{path}.range"), config)?;
                steps(s.step, s.max_step, &path, config)?;
                if let Some(k) = s.clusters {
                    if !(2..=3).contains(&k) {
                        return Err(source.invalid(
                            &format!("{path}.clusters"),
                            k,
                            "the atlas follows 2 or 3 clusters",
                        ));
                    }
                }
                if let Some(orbits) = &s.orbits {
                    periodic_orbits(orbits, &format!("{path}.orbits"), config)?;
                }
            }
            AnalysisSection::RelativeEquilibrium(s) => relative_equilibrium(s, &path, i, config)?,
            AnalysisSection::Sweep(s) => sweep(s, &path, i, config)?,
            AnalysisSection::Exponents(s) => exponents(s, &path, i, config)?,
            AnalysisSection::Windows(s) => {
                if let Some(st) = &s.start {
                    start(st, &format!("{path}.start"), config, false)?;
                }
                range(s.range, &format!("{path}.range"), config)?;
                steps(s.step, s.max_step, &path, config)?;
                if s.ensembles.is_empty() {
                    return Err(source.invalid(
                        &format!("{path}.ensembles"),
                        "[]",
                        "give at least one ensemble size",
                    ));
                }
                if let Some(j) = s
                    .ensembles
                    .iter()
                    .position(|&n| !(2..=MOST_UNITS).contains(&n))
                {
                    return Err(source.invalid(
                        &format!("{path}.ensembles[{j}]"),
                        s.ensembles[j],
                        format!("an ensemble of two clusters needs 2 to {MOST_UNITS} units"),
                    ));
                }
            }
            AnalysisSection::Singularity(s) => {
                if let Some(st) = &s.start {
                    start(st, &format!("{path}.start"), config, false)?;
                }
                if s.first == s.second {
                    return Err(source.invalid(
                        &format!("{path}.second"),
                        format!("\"{}\"", s.second),
                        "the two parameters must differ",
                    ));
                }
                if !s.guess.iter().all(|v| v.is_finite()) {
                    return Err(source.invalid(
                        &format!("{path}.guess"),
                        format!("{:?}", s.guess),
                        "the guess must be finite",
                    ));
                }
            }
        }
    }
    Ok(())
}

fn positive(config: &Config, key: &str, value: Option<f64>) -> Result<(), ConfigError> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(config.source.invalid(key, v, "must be positive and finite"))
        }
        _ => Ok(()),
    }
}

/// The integration keys `method`, `dt`, `rtol`, `atol` of a section that simulates for
/// `span` time units (`what` says to where, for the message).
fn integration(
    (method, dt, rtol, atol): (Option<Method>, Option<f64>, Option<f64>, Option<f64>),
    span: f64,
    what: &str,
    path: &str,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    positive(config, &key("dt"), dt)?;
    positive(config, &key("rtol"), rtol)?;
    positive(config, &key("atol"), atol)?;
    let method = method.unwrap_or(Method::AdamsBashforthMoulton);
    if method == Method::DormandPrince && dt.is_some() {
        return Err(source.invalid(
            &key("dt"),
            dt.unwrap_or_default(),
            "dormand-prince chooses its own steps; set `rtol` and `atol` instead",
        ));
    }
    if method != Method::DormandPrince {
        for (k, v) in [("rtol", rtol), ("atol", atol)] {
            if let Some(v) = v {
                return Err(source.invalid(
                    &key(k),
                    v,
                    "tolerances apply only to method = \"dormand-prince\"; fixed-step methods use `dt`",
                ));
            }
        }
        let dt = dt.unwrap_or(0.01);
        let steps = span / dt;
        if steps > 1e10 {
            return Err(source.invalid(
                &key("dt"),
                dt,
                format!("{steps:.3e} steps {what}; choose a larger dt"),
            ));
        }
    }
    Ok(())
}

fn simulate(s: &SimulateSection, path: &str, config: &Config) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    if !s.t_start.is_finite() {
        return Err(source.invalid(&key("t_start"), s.t_start, "must be finite"));
    }
    if !(s.t_end.is_finite() && s.t_end > s.t_start) {
        return Err(source.invalid(
            &key("t_end"),
            s.t_end,
            format!("must be finite and greater than t_start = {}", s.t_start),
        ));
    }
    integration(
        (s.method, s.dt, s.rtol, s.atol),
        s.t_end - s.t_start,
        "to t_end",
        path,
        config,
    )?;
    match s.max_steps {
        Some(0) => return Err(source.invalid(&key("max_steps"), 0, "need at least one step")),
        Some(limit) if s.method != Some(Method::DormandPrince) => {
            return Err(source.invalid(
                &key("max_steps"),
                limit,
                "a step limit applies only to method = \"dormand-prince\"; a fixed-step run takes (t_end - t_start) / dt steps",
            ))
        }
        _ => {}
    }
    if let (Some(_), Some(_)) = (s.samples, s.sample_every) {
        return Err(source.invalid(
            &key("sample_every"),
            s.sample_every.unwrap_or_default(),
            "give either `samples` (equally spaced) or `sample_every` (steps), not both",
        ));
    }
    if let Some(n) = s.samples {
        if n < 2 {
            return Err(source.invalid(&key("samples"), n, "need at least 2 samples (both ends)"));
        }
    }
    if s.sample_every == Some(0) {
        return Err(source.invalid(&key("sample_every"), 0, "must be at least 1"));
    }
    if let Some(times) = &s.snapshots {
        if times.is_empty() || times.len() > MOST_SNAPSHOTS {
            return Err(source.invalid(
                &key("snapshots"),
                format!("{times:?}"),
                format!("give 1 to {MOST_SNAPSHOTS} times"),
            ));
        }
        for (j, &t) in times.iter().enumerate() {
            if !(t.is_finite() && s.t_start <= t && t <= s.t_end) {
                return Err(source.invalid(
                    &format!("{}[{j}]", key("snapshots")),
                    t,
                    format!(
                        "must lie in [t_start, t_end] = [{}, {}]",
                        s.t_start, s.t_end
                    ),
                ));
            }
        }
    }
    if let Some(section) = &s.clusters {
        clusters(section, &key("clusters"), config)?;
    }
    initial(&s.initial, &key("initial"), config)
}

fn clusters(s: &ClustersSection, path: &str, config: &Config) -> Result<(), ConfigError> {
    positive(config, &format!("{path}.tolerance"), s.tolerance)?;
    if let Some(f) = s.min_fraction {
        if !(0.0..1.0).contains(&f) {
            return Err(config.source.invalid(
                &format!("{path}.min_fraction"),
                f,
                "must be at least 0 and less than 1",
            ));
        }
    }
    Ok(())
}

fn initial(i: &InitialSection, path: &str, config: &Config) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    let allowed: &[&str] = match i.kind {
        InitialKind::Sync => &["value", "noise", "seed"],
        InitialKind::Random => &["amplitude", "seed"],
        InitialKind::Partition => &["sizes", "values", "noise", "seed"],
        InitialKind::File => &["path"],
    };
    let present = [
        ("value", i.value.is_some()),
        ("sizes", i.sizes.is_some()),
        ("values", i.values.is_some()),
        ("amplitude", i.amplitude.is_some()),
        ("noise", i.noise.is_some()),
        ("seed", i.seed.is_some()),
        ("path", i.path.is_some()),
    ];
    let kind = serde_json::to_value(i.kind)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    for (name, is_present) in present {
        if is_present && !allowed.contains(&name) {
            return Err(source.invalid(
                &key(name),
                "(set)",
                format!(
                    "does not apply to initial kind \"{kind}\", which takes: {}",
                    allowed.join(", ")
                ),
            ));
        }
    }
    for (name, value) in [("noise", i.noise), ("amplitude", i.amplitude)] {
        if let Some(v) = value {
            if !(v.is_finite() && v >= 0.0) {
                return Err(source.invalid(&key(name), v, "must be finite and >= 0"));
            }
        }
    }
    let finite = |name: &str, values: &[f64]| -> Result<(), ConfigError> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(j) => {
                Err(source.invalid(&format!("{}[{j}]", key(name)), values[j], "must be finite"))
            }
            None => Ok(()),
        }
    };
    match i.kind {
        InitialKind::Sync => {
            if let Some(value) = &i.value {
                finite("value", value)?;
            }
        }
        InitialKind::Partition => {
            let sizes = i.sizes.as_ref().ok_or_else(|| {
                source.invalid(
                    &key("sizes"),
                    "(missing)",
                    "a partition needs `sizes`, e.g. [8, 8]",
                )
            })?;
            let values = i.values.as_ref().ok_or_else(|| {
                source.invalid(
                    &key("values"),
                    "(missing)",
                    "a partition needs `values`: one unit state per cluster",
                )
            })?;
            if let Some(j) = sizes.iter().position(|&n| n == 0) {
                return Err(source.invalid(
                    &format!("{}[{j}]", key("sizes")),
                    0,
                    "clusters must not be empty",
                ));
            }
            if sizes.len() != values.len() {
                return Err(source.invalid(
                    &key("values"),
                    format!("({} entries)", values.len()),
                    format!(
                        "need one value per cluster: `sizes` has {} clusters",
                        sizes.len()
                    ),
                ));
            }
            for (j, v) in values.iter().enumerate() {
                finite(&format!("values[{j}]"), v)?;
            }
        }
        InitialKind::File => {
            if i.path.is_none() {
                return Err(source.invalid(
                    &key("path"),
                    "(missing)",
                    "a file initial state needs `path`",
                ));
            }
        }
        InitialKind::Random => {}
    }
    Ok(())
}

/// A `start = { ... }`; `saved`: whether this analysis can start from a saved point
/// (`from` with `row` or `label`).
fn start(
    start: &StartSection,
    path: &str,
    config: &Config,
    saved: bool,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    let saved_keys = [
        ("from", start.from.is_some()),
        ("row", start.row.is_some()),
        ("label", start.label.is_some()),
    ];
    let first_saved_key = saved_keys.iter().find(|(_, given)| *given).map(|(k, _)| *k);
    if let (false, Some(given)) = (saved, first_saved_key) {
        return Err(source.invalid(
            &key(given),
            "(set)",
            "a saved point (`from` with `row` or `label`) starts a `continuation` or a \
             `stability` analysis",
        ));
    }
    if let Some(label) = &start.label {
        if label.trim().is_empty() {
            return Err(source.invalid(
                &key("label"),
                "\"\"",
                "a label is the kind of a special_points.csv row: `HB`, `LP`, `BP`, `T`",
            ));
        }
    }
    match (&start.from, start.row, &start.label) {
        (Some(_), row, label) if row.is_some() || label.is_some() => {
            if row == Some(0) {
                return Err(source.invalid(
                    &key("row"),
                    0,
                    "rows count from 1, the first under the header",
                ));
            }
            let others = [
                ("state", start.state.is_some()),
                ("partition", start.partition.is_some()),
                ("guess", start.guess.is_some()),
                ("frequency", start.frequency.is_some()),
            ];
            if let Some((other, _)) = others.iter().find(|(_, given)| *given) {
                return Err(source.invalid(
                    &key(other),
                    "(set)",
                    "a start `from` a saved point takes its state from the file: give `from` \
                     with `row` or `label` alone",
                ));
            }
            return Ok(());
        }
        (Some(_), _, _) => {
            return Err(source.invalid(
                &key("row"),
                "(missing)",
                "a start `from` a saved table needs the `row` to start from (1: the first \
                 under the header) or its `label` (a special point's kind: `HB`, `LP`, ...)",
            ))
        }
        (None, Some(row), _) => {
            return Err(source.invalid(
                &key("from"),
                "(missing)",
                format!("`row = {row}` needs `from`, the table it is a row of"),
            ))
        }
        (None, None, Some(label)) => {
            return Err(source.invalid(
                &key("from"),
                "(missing)",
                format!("`label = \"{label}\"` needs `from`, the table to find it in"),
            ))
        }
        (None, None, None) => {}
    }
    match (&start.state, &start.partition, &start.guess) {
        (Some(_), None, None) => {}
        (Some(_), _, _) => {
            return Err(source.invalid(
                &key("state"),
                "(set)",
                "give either `state` (a named state) or `partition` with `guess`, not both",
            ))
        }
        (None, None, _) => {
            return Err(source.invalid(
                path,
                "(missing)",
                "name a `state` (e.g. \"sync\") or give `partition` and `guess`",
            ))
        }
        (None, Some(_), None) => {
            return Err(source.invalid(
                &key("guess"),
                "(missing)",
                "a partition needs `guess`: one unit state per cluster",
            ))
        }
        (None, Some(partition), Some(guess)) => {
            if let Some(j) = partition.iter().position(|&n| n == 0) {
                return Err(source.invalid(
                    &format!("{}[{j}]", key("partition")),
                    0,
                    "clusters must not be empty",
                ));
            }
            if partition.len() != guess.len() {
                return Err(source.invalid(
                    &key("guess"),
                    format!("({} entries)", guess.len()),
                    format!(
                        "need one unit state per cluster: `partition` has {} clusters",
                        partition.len()
                    ),
                ));
            }
            for (j, g) in guess.iter().enumerate() {
                if let Some(c) = g.iter().position(|v| !v.is_finite()) {
                    return Err(source.invalid(
                        &format!("{}[{j}][{c}]", key("guess")),
                        g[c],
                        "must be finite",
                    ));
                }
            }
        }
    }
    if let Some(omega) = start.frequency {
        if !omega.is_finite() {
            return Err(source.invalid(&key("frequency"), omega, "must be finite"));
        }
    }
    Ok(())
}

fn axis(axis: &AxisSection, path: &str, config: &Config) -> Result<(), ConfigError> {
    let source = &config.source;
    let [low, high] = axis.range;
    if !(low.is_finite() && high.is_finite() && low != high) {
        return Err(source.invalid(
            &format!("{path}.range"),
            format!("[{low}, {high}]"),
            "needs two distinct finite values",
        ));
    }
    if axis.points < 2 {
        return Err(source.invalid(
            &format!("{path}.points"),
            axis.points,
            "need at least 2 points",
        ));
    }
    if axis.points > 100_000 {
        return Err(source.invalid(
            &format!("{path}.points"),
            axis.points,
            "more than 100000 points per axis",
        ));
    }
    Ok(())
}

fn scan(s: &ScanSection, path: &str, config: &Config) -> Result<(), ConfigError> {
    start(&s.start, &format!("{path}.start"), config, false)?;
    axis(&s.x, &format!("{path}.x"), config)?;
    axis(&s.y, &format!("{path}.y"), config)?;
    if s.x.parameter == s.y.parameter {
        return Err(config.source.invalid(
            &format!("{path}.y.parameter"),
            format!("\"{}\"", s.y.parameter),
            "the two axes must vary different parameters",
        ));
    }
    Ok(())
}

/// `both`, `up` or `down`.
fn direction(direction: Option<&str>, path: &str, config: &Config) -> Result<(), ConfigError> {
    match direction {
        Some(d) if !["both", "up", "down"].contains(&d) => Err(config.source.invalid(
            path,
            format!("\"{d}\""),
            "expected \"both\", \"up\" or \"down\"",
        )),
        _ => Ok(()),
    }
}

/// The most snapshots a simulation draws (panels of one figure).
const MOST_SNAPSHOTS: usize = 12;

/// The most leading eigenvalues a `relative-equilibrium` analysis computes.
const MOST_EIGENVALUES: usize = 64;

fn relative_equilibrium(
    s: &RelativeEquilibriumSection,
    path: &str,
    index: usize,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    start_state(
        (s.from.as_deref(), s.initial.as_ref(), None),
        false,
        path,
        index,
        config,
    )?;
    positive(config, &key("tolerance"), s.tolerance)?;
    if let Some(shift) = s.shift {
        if !shift.is_finite() {
            return Err(source.invalid(&key("shift"), shift, "must be finite"));
        }
    }
    if let Some(k) = s.eigenvalues {
        if k > MOST_EIGENVALUES {
            return Err(source.invalid(
                &key("eigenvalues"),
                k,
                format!("at most {MOST_EIGENVALUES} leading eigenvalues"),
            ));
        }
    }
    if let Some(branch) = &s.continuation {
        let path = key("continuation");
        range(branch.range, &format!("{path}.range"), config)?;
        steps(branch.step, branch.max_step, &path, config)?;
        direction(
            branch.direction.as_deref(),
            &format!("{path}.direction"),
            config,
        )?;
        if branch.max_points == Some(0) {
            return Err(source.invalid(
                &format!("{path}.max_points"),
                0,
                "a branch needs at least its start point",
            ));
        }
    }
    Ok(())
}

/// The largest `switch_depth`: each switch can double the branches followed.
pub const MAX_SWITCH_DEPTH: usize = 8;

/// `switch_depth`, `stop_at` values and `stop_after` labels and counts of a continuation (the
/// coordinate and observable names are checked against the model when the analysis is
/// prepared).
fn continuation_stops(
    s: &super::schema::ContinuationSection,
    path: &str,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    if let Some(depth) = s.switch_depth {
        if depth > MAX_SWITCH_DEPTH {
            return Err(source.invalid(
                &format!("{path}.switch_depth"),
                depth,
                format!("at most {MAX_SWITCH_DEPTH} switches (each can double the branches)"),
            ));
        }
    }
    for (k, stop) in s.stop_at.iter().enumerate() {
        if stop.coordinate.is_some() == stop.observable.is_some() {
            return Err(source.invalid(
                &format!("{path}.stop_at[{k}]"),
                match (&stop.coordinate, &stop.observable) {
                    (Some(c), Some(o)) => {
                        format!("{{ coordinate = \"{c}\", observable = \"{o}\" }}")
                    }
                    _ => "{ value only }".to_string(),
                },
                "a stop names either a `coordinate` or an `observable`",
            ));
        }
        if !stop.value.is_finite() {
            return Err(source.invalid(
                &format!("{path}.stop_at[{k}].value"),
                stop.value,
                "a stop value must be finite",
            ));
        }
    }
    for (label, &count) in &s.stop_after {
        if !["LP", "BP", "HB", "T"].contains(&label.as_str()) {
            return Err(source.invalid(
                &format!("{path}.stop_after.{label}"),
                count,
                "special points are LP, BP, HB or T",
            ));
        }
        if count == 0 {
            return Err(source.invalid(
                &format!("{path}.stop_after.{label}"),
                count,
                "stop after at least the first one (count >= 1)",
            ));
        }
    }
    Ok(())
}

/// The most period doublings followed in a row: the k-th doubled orbit has 2^k times the mesh.
pub const MAX_DOUBLINGS: usize = 4;

/// The largest collocation mesh: the dense collocation system has n N m + 2 rows.
pub const MAX_ORBIT_NODES: usize = 2000;

/// The mesh, amplitude, steps and limits of `[analysis.orbits]`.
fn periodic_orbits(
    s: &super::schema::OrbitsSection,
    path: &str,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let (intervals, degree) = (s.intervals.unwrap_or(40), s.degree.unwrap_or(4));
    if intervals < 2 {
        return Err(source.invalid(
            &format!("{path}.intervals"),
            intervals,
            "a periodic orbit needs at least 2 mesh intervals",
        ));
    }
    if !(1..=7).contains(&degree) {
        return Err(source.invalid(
            &format!("{path}.degree"),
            degree,
            "the collocation degree must be 1 to 7",
        ));
    }
    if intervals * degree > MAX_ORBIT_NODES {
        return Err(source.invalid(
            &format!("{path}.intervals"),
            intervals,
            format!(
                "intervals x degree = {} exceeds {MAX_ORBIT_NODES} nodes (the collocation \
                 system is solved densely)",
                intervals * degree
            ),
        ));
    }
    positive(config, &format!("{path}.amplitude"), s.amplitude)?;
    positive(config, &format!("{path}.max_period"), s.max_period)?;
    steps(s.step, s.max_step, path, config)?;
    if s.max_points == Some(0) {
        return Err(source.invalid(
            &format!("{path}.max_points"),
            0,
            "a branch needs at least its first orbit",
        ));
    }
    if let Some(depth) = s.doublings {
        if depth > MAX_DOUBLINGS {
            return Err(source.invalid(
                &format!("{path}.doublings"),
                depth,
                format!(
                    "at most {MAX_DOUBLINGS} doublings (each doubles the mesh of the orbits \
                     followed)"
                ),
            ));
        }
        let deepest = (intervals * degree) << depth;
        if deepest > MAX_ORBIT_NODES {
            return Err(source.invalid(
                &format!("{path}.doublings"),
                depth,
                format!(
                    "the orbits after {depth} doublings would have {deepest} nodes, more than \
                     {MAX_ORBIT_NODES} (lower `doublings` or `intervals`)"
                ),
            ));
        }
    }
    Ok(())
}

fn range(range: [f64; 2], path: &str, config: &Config) -> Result<(), ConfigError> {
    let [low, high] = range;
    if !(low.is_finite() && high.is_finite() && low < high) {
        return Err(config.source.invalid(
            path,
            format!("[{low}, {high}]"),
            "needs two finite values, the smaller first",
        ));
    }
    Ok(())
}

fn steps(
    step: Option<f64>,
    max_step: Option<f64>,
    path: &str,
    config: &Config,
) -> Result<(), ConfigError> {
    positive(config, &format!("{path}.step"), step)?;
    positive(config, &format!("{path}.max_step"), max_step)?;
    if let (Some(step), Some(max)) = (step, max_step) {
        if step > max {
            return Err(config.source.invalid(
                &format!("{path}.step"),
                step,
                format!("exceeds max_step = {max}"),
            ));
        }
    }
    Ok(())
}

/// `from` (the name of an earlier analysis that leaves a state: a `simulate` or a `sweep`),
/// `initial`, or for a `sweep` a cluster state `start`: exactly one of them.
fn start_state(
    (from, initial_section, cluster): (
        Option<&str>,
        Option<&InitialSection>,
        Option<&StartSection>,
    ),
    sweep: bool,
    path: &str,
    index: usize,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    let given = [from.is_some(), initial_section.is_some(), cluster.is_some()];
    let ways = if sweep {
        "`from` (an earlier simulation or sweep), `initial` or `start` (a cluster state)"
    } else {
        "`from` (an earlier simulation or sweep) or `initial`"
    };
    match given.iter().filter(|&&g| g).count() {
        0 => return Err(source.invalid(path, "(missing)", format!("give {ways}"))),
        1 => {}
        _ => {
            let first = ["from", "initial", "start"]
                .iter()
                .zip(given)
                .find(|(_, g)| *g)
                .map_or("from", |(k, _)| *k);
            return Err(source.invalid(
                &key(first),
                "(set)",
                format!("give one of {ways}, not both"),
            ));
        }
    }
    if let Some(name) = from {
        let earlier = config.analyses[..index].iter().find(|a| a.name() == name);
        return match earlier {
            Some(AnalysisSection::Simulate(_) | AnalysisSection::Sweep(_)) => Ok(()),
            Some(other) => Err(source.invalid(
                &key("from"),
                format!("\"{name}\""),
                format!(
                    "analysis `{name}` is a {}; a state comes from a `simulate` or a `sweep` \
                     analysis",
                    other.kind()
                ),
            )),
            None => Err(source.invalid(
                &key("from"),
                format!("\"{name}\""),
                "no `simulate` or `sweep` analysis of that name comes before this one",
            )),
        };
    }
    if let Some(section) = initial_section {
        return initial(section, &key("initial"), config);
    }
    match cluster {
        Some(s) => start(s, &key("start"), config, false),
        None => Ok(()),
    }
}

/// The directions a sweep's path may run in.
const LINE_DIRECTIONS: &[&str] = &["up", "down", "up-down", "down-up"];
const POLYLINE_DIRECTIONS: &[&str] = &["forward", "forward-back"];

fn sweep(s: &SweepSection, path: &str, index: usize, config: &Config) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    let directions = match (&s.parameter, s.range, &s.path) {
        (Some(_), Some(r), None) => {
            range(r, &key("range"), config)?;
            LINE_DIRECTIONS
        }
        (None, None, Some(polyline)) => {
            if polyline.parameters[0] == polyline.parameters[1] {
                return Err(source.invalid(
                    &key("path.parameters"),
                    format!("{:?}", polyline.parameters),
                    "the two parameters must differ",
                ));
            }
            if polyline.vertices.len() < 2 {
                return Err(source.invalid(
                    &key("path.vertices"),
                    format!("({} vertices)", polyline.vertices.len()),
                    "a polyline needs at least 2 vertices",
                ));
            }
            for (j, v) in polyline.vertices.iter().enumerate() {
                if !v.iter().all(|c| c.is_finite()) {
                    return Err(source.invalid(
                        &format!("{}[{j}]", key("path.vertices")),
                        format!("{v:?}"),
                        "vertices must be finite",
                    ));
                }
                if j > 0 && *v == polyline.vertices[j - 1] {
                    return Err(source.invalid(
                        &format!("{}[{j}]", key("path.vertices")),
                        format!("{v:?}"),
                        "repeats the vertex before it",
                    ));
                }
            }
            POLYLINE_DIRECTIONS
        }
        (Some(_), None, None) => {
            return Err(source.invalid(
                &key("range"),
                "(missing)",
                "a one-parameter sweep needs `range = [a, b]`",
            ))
        }
        (None, Some(_), None) => {
            return Err(source.invalid(
                &key("parameter"),
                "(missing)",
                "`range` needs the `parameter` it applies to",
            ))
        }
        (None, None, None) => {
            return Err(source.invalid(
                path,
                "(missing)",
                "give the path: `parameter` with `range`, or `path = { parameters, vertices }`",
            ))
        }
        (_, _, Some(_)) => {
            return Err(source.invalid(
                &key("path"),
                "(set)",
                "give either `parameter` with `range` or `path`, not both",
            ))
        }
    };
    if let Some(d) = &s.direction {
        if !directions.contains(&d.as_str()) {
            return Err(source.invalid(
                &key("direction"),
                format!("\"{d}\""),
                format!("expected one of: {}", directions.join(", ")),
            ));
        }
    }
    positive(config, &key("step"), Some(s.step))?;
    positive(config, &key("settle"), Some(s.settle))?;
    let adaptive = match s.mode.as_deref() {
        None | Some("fixed") => false,
        Some("adaptive") => true,
        Some(other) => {
            return Err(source.invalid(
                &key("mode"),
                format!("\"{other}\""),
                "expected \"fixed\" or \"adaptive\"",
            ))
        }
    };
    if adaptive && s.early_stop.is_some() {
        return Err(source.invalid(
            &key("early_stop"),
            "(set)",
            "applies to the fixed mode; the adaptive mode always stops once at rest",
        ));
    }
    if !adaptive && s.cap.is_some() {
        return Err(source.invalid(
            &key("cap"),
            s.cap.unwrap_or_default(),
            "applies to mode = \"adaptive\" only",
        ));
    }
    positive(config, &key("cap"), s.cap)?;
    if let Some(stationary) = &s.stationary {
        positive(config, &key("stationary.window"), stationary.window)?;
        positive(config, &key("stationary.tolerance"), stationary.tolerance)?;
    }
    if let Some(noise) = s.noise {
        if !(noise.is_finite() && noise >= 0.0) {
            return Err(source.invalid(&key("noise"), noise, "must be finite and >= 0"));
        }
    }
    let longest = if adaptive {
        s.cap.unwrap_or(DEFAULT_CAP_FACTOR * s.settle)
    } else {
        s.settle
    };
    integration(
        (s.method, s.dt, s.rtol, s.atol),
        longest,
        "per point",
        path,
        config,
    )?;
    if let Some(section) = &s.clusters {
        clusters(section, &key("clusters"), config)?;
    }
    if let Some(across) = &s.across {
        if across.values.is_empty() {
            return Err(source.invalid(&key("across.values"), "[]", "give at least one value"));
        }
        if let Some(j) = across.values.iter().position(|v| !v.is_finite()) {
            return Err(source.invalid(
                &format!("{}[{j}]", key("across.values")),
                across.values[j],
                "must be finite",
            ));
        }
        let moved = match (&s.parameter, &s.path) {
            (Some(p), _) => vec![p.as_str()],
            (_, Some(polyline)) => polyline.parameters.iter().map(String::as_str).collect(),
            _ => Vec::new(),
        };
        if moved.contains(&across.parameter.as_str()) {
            return Err(source.invalid(
                &key("across.parameter"),
                format!("\"{}\"", across.parameter),
                "is moved along the path; `across` sets a parameter the path keeps fixed",
            ));
        }
    }
    start_state(
        (s.from.as_deref(), s.initial.as_ref(), s.start.as_ref()),
        true,
        path,
        index,
        config,
    )
}

/// The adaptive mode's cap, in multiples of the settle time, when none is given.
pub const DEFAULT_CAP_FACTOR: f64 = 20.0;

fn exponents(
    s: &ExponentsSection,
    path: &str,
    index: usize,
    config: &Config,
) -> Result<(), ConfigError> {
    let source = &config.source;
    let key = |k: &str| format!("{path}.{k}");
    positive(config, &key("interval"), s.interval)?;
    positive(config, &key("duration"), s.duration)?;
    if let Some(t) = s.transient {
        if !(t.is_finite() && t >= 0.0) {
            return Err(source.invalid(&key("transient"), t, "must be finite and >= 0"));
        }
    }
    if s.count == Some(0) {
        return Err(source.invalid(&key("count"), 0, "ask for at least one exponent"));
    }
    if let Some(b) = s.batches {
        if b < 2 {
            return Err(source.invalid(&key("batches"), b, "need at least 2 batches"));
        }
    }
    let clustered = s.start.is_some()
        || s.initial
            .as_ref()
            .is_some_and(|i| i.kind == InitialKind::Partition);
    if s.integrity == Some(true) && !clustered {
        return Err(source.invalid(
            &key("integrity"),
            "true",
            "integrity exponents need a cluster state: give `start`, or an `initial` of kind \
             \"partition\"",
        ));
    }
    let span = s.transient.unwrap_or(100.0) + s.duration.unwrap_or(1000.0);
    integration(
        (s.method, s.dt, s.rtol, s.atol),
        span,
        "in all",
        path,
        config,
    )?;
    start_state(
        (s.from.as_deref(), s.initial.as_ref(), s.start.as_ref()),
        true,
        path,
        index,
        config,
    )
}

/// The largest ensemble a `windows` analysis takes (one branch per distinct fraction x / N).
const MOST_UNITS: usize = 1_000_000;
