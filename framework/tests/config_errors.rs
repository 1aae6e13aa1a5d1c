//! Malformed configs: each is refused with a message naming file, line, column, key and value.

use std::path::Path;

use clusterfold_framework::config::{Config, ConfigError};

const MODEL: &str = "[model]\nplugin = \"stuart-landau\"\nunits = 4\n";

fn error(text: &str) -> String {
    match Config::parse(text, Path::new("bad.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn simulate(body: &str) -> String {
    format!("{MODEL}\n[[analysis]]\nkind = \"simulate\"\n{body}")
}

#[test]
fn a_valid_config_parses() {
    let text = simulate("t_end = 10\ninitial = { kind = \"sync\", value = [1.0, 0.0] }\n");
    let config = Config::parse(&text, Path::new("good.toml")).unwrap();
    assert_eq!(config.analyses.len(), 1);
    assert_eq!(config.analyses[0].name(), "simulate");
}

#[test]
fn toml_syntax_error() {
    assert_eq!(
        error("[model\nplugin = 1\n"),
        "bad.toml:1:7: unclosed table, expected `]`"
    );
}

#[test]
fn zero_units() {
    let text = "[model]\nplugin = \"stuart-landau\"\nunits = 0\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    assert_eq!(
        error(text),
        "bad.toml:3:9: `model.units` = 0: an ensemble needs units >= 1"
    );
}

#[test]
fn negative_units_is_a_type_error() {
    let text = "[model]\nplugin = \"stuart-landau\"\nunits = -3\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    let message = error(text);
    assert!(
        message.starts_with("bad.toml:3:9: in `model.units`: invalid value: integer `-3`"),
        "{message}"
    );
}

#[test]
fn non_finite_parameter() {
    let text = "[model]\nplugin = \"stuart-landau\"\nunits = 2\nparameters = { beta = inf }\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    assert_eq!(
        error(text),
        "bad.toml:4:23: `model.parameters.beta` = inf: parameters must be finite"
    );
}

#[test]
fn unknown_key_in_an_analysis() {
    let message = error(&simulate(
        "t_end = 1\ntime_step = 0.1\ninitial = { kind = \"sync\" }\n",
    ));
    assert!(
        message
            .starts_with("bad.toml:8:1: unknown field `time_step`, expected one of `kind`, `name`"),
        "{message}"
    );
}

#[test]
fn unknown_top_level_key() {
    let text = format!("{MODEL}[modle]\nx = 1\n");
    assert_eq!(
        error(&text),
        "bad.toml:4:1: `modle` = (table): unknown top-level key; expected `model`, `output`, `limits` or `analysis`"
    );
}

#[test]
fn negative_time_step() {
    assert_eq!(
        error(&simulate(
            "t_end = 1\ndt = -0.01\ninitial = { kind = \"sync\" }\n"
        )),
        "bad.toml:8:6: `analysis[0].dt` = -0.01: must be positive and finite"
    );
}

#[test]
fn end_before_start() {
    assert_eq!(
        error(&simulate(
            "t_start = 5\nt_end = 1\ninitial = { kind = \"sync\" }\n"
        )),
        "bad.toml:8:9: `analysis[0].t_end` = 1: must be finite and greater than t_start = 5"
    );
}

#[test]
fn wrong_type_for_t_end() {
    assert_eq!(
        error(&simulate(
            "t_end = \"long\"\ninitial = { kind = \"sync\" }\n"
        )),
        "bad.toml:7:9: in `analysis[0].t_end`: invalid type: string \"long\", expected f64"
    );
}

#[test]
fn unknown_analysis_kind() {
    let text = format!("{MODEL}[[analysis]]\nkind = \"simulation\"\n");
    assert_eq!(
        error(&text),
        "bad.toml:5:8: `analysis[0].kind` = \"simulation\": unknown analysis kind; expected one of: simulate, stability, scan, continuation, atlas, singularity, relative-equilibrium, sweep, exponents, windows"
    );
}

#[test]
fn unknown_integration_method() {
    let message = error(&simulate(
        "t_end = 1\nmethod = \"euler\"\ninitial = { kind = \"sync\" }\n",
    ));
    assert!(
        message.starts_with("bad.toml:8:10: in `analysis[0].method`: unknown variant `euler`, expected one of `rk4`"),
        "{message}"
    );
}

#[test]
fn tolerance_given_to_a_fixed_step_method() {
    assert_eq!(
        error(&simulate("t_end = 1\nmethod = \"rk4\"\nrtol = 1e-6\ninitial = { kind = \"sync\" }\n")),
        "bad.toml:9:8: `analysis[0].rtol` = 1e-6: tolerances apply only to method = \"dormand-prince\"; fixed-step methods use `dt`"
    );
}

#[test]
fn key_that_does_not_apply_to_the_initial_kind() {
    assert_eq!(
        error(&simulate("t_end = 1\ninitial = { kind = \"random\", sizes = [2, 2] }\n")),
        "bad.toml:8:38: `analysis[0].initial.sizes` = (set): does not apply to initial kind \"random\", which takes: amplitude, seed"
    );
}

#[test]
fn partition_with_mismatched_values() {
    assert_eq!(
        error(&simulate("t_end = 1\ninitial = { kind = \"partition\", sizes = [3, 1], values = [[1.0, 0.0]] }\n")),
        "bad.toml:8:58: `analysis[0].initial.values` = (1 entries): need one value per cluster: `sizes` has 2 clusters"
    );
}

#[test]
fn empty_cluster() {
    assert_eq!(
        error(&simulate("t_end = 1\ninitial = { kind = \"partition\", sizes = [4, 0], values = [[1.0, 0.0], [0.0, 1.0]] }\n")),
        "bad.toml:8:45: `analysis[0].initial.sizes[1]` = 0: clusters must not be empty"
    );
}

#[test]
fn duplicate_analysis_names() {
    let text = format!(
        "{MODEL}[[analysis]]\nkind = \"simulate\"\nname = \"a\"\nt_end = 1\ninitial = {{ kind = \"sync\" }}\n[[analysis]]\nkind = \"simulate\"\nname = \"a\"\nt_end = 2\ninitial = {{ kind = \"sync\" }}\n"
    );
    assert_eq!(
        error(&text),
        "bad.toml:11:8: `analysis[1].name` = \"a\": two analyses write to the same output directory; give each a distinct `name`"
    );
}

#[test]
fn both_plugin_and_path() {
    let text = "[model]\nplugin = \"stuart-landau\"\npath = \"libx.so\"\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\ninitial = { kind = \"sync\" }\n";
    assert_eq!(
        error(text),
        "bad.toml:3:8: `model.path` = (both set): give either `plugin` (a built-in model) or `path` (a plugin library), not both"
    );
}

#[test]
fn no_analysis() {
    assert_eq!(
        error(MODEL),
        "bad.toml:1:1: `analysis` = (missing): a config needs at least one [[analysis]] table"
    );
}

#[test]
fn missing_file_is_an_io_error() {
    let err = Config::load(Path::new("/nonexistent/run.toml")).unwrap_err();
    assert!(matches!(err, ConfigError::Io { .. }));
    assert!(err
        .to_string()
        .starts_with("cannot read config file /nonexistent/run.toml:"));
}

#[test]
fn a_step_limit_is_positive_and_only_for_the_adaptive_method() {
    let body = "t_end = 1\ninitial = { kind = \"sync\" }\n";
    assert_eq!(
        error(&simulate(&format!(
            "{body}method = \"dormand-prince\"\nmax_steps = 0\n"
        ))),
        "bad.toml:10:13: `analysis[0].max_steps` = 0: need at least one step"
    );
    assert!(error(&simulate(&format!("{body}max_steps = 10\n"))).starts_with(
        "bad.toml:9:13: `analysis[0].max_steps` = 10: a step limit applies only to method = \"dormand-prince\""
    ));
    let text = simulate(&format!(
        "{body}method = \"dormand-prince\"\nmax_steps = 10\n"
    ));
    assert!(Config::parse(&text, Path::new("good.toml")).is_ok());
}

#[test]
fn limits_are_positive_numbers_of_gigabytes() {
    let text = format!(
        "{MODEL}[limits]\ndisk_gb = 0\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\n\
         initial = {{ kind = \"sync\" }}\n"
    );
    assert_eq!(
        error(&text),
        "bad.toml:5:11: `limits.disk_gb` = 0: a limit must be a positive number of GB"
    );
    let text = format!(
        "{MODEL}[limits]\nswap_gb = 1\n[[analysis]]\nkind = \"simulate\"\nt_end = 1\n\
         initial = {{ kind = \"sync\" }}\n"
    );
    assert!(
        error(&text).contains("unknown field `swap_gb`"),
        "{}",
        error(&text)
    );
}

#[test]
fn a_file_too_large_for_a_config_is_refused_before_it_is_read() {
    let dir = std::env::temp_dir().join(format!("clusterfold-config-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("huge.toml");
    let valid = simulate("t_end = 1\ninitial = { kind = \"sync\" }\n");
    // Exactly at the limit: read (and found valid); one byte more: refused.
    let padding = clusterfold_framework::config::MAX_CONFIG_BYTES as usize - valid.len();
    let at_limit = format!("{valid}{}", "#".repeat(padding - 1) + "\n");
    std::fs::write(&file, &at_limit).unwrap();
    if let Err(e) = Config::load(&file) {
        panic!("at the limit: {e}");
    }
    std::fs::write(&file, format!("{at_limit}#")).unwrap();
    let message = Config::load(&file).unwrap_err().to_string();
    assert!(
        message.ends_with(
            "huge.toml: 4.0 MB is larger than a config can be (4.0 MB); put large data in an \
             .npy or .csv file and name it in the config"
        ),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
