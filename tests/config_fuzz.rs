//! The config fuzzer, a modest number of cases (the long run: `cargo run --release --example
//! fuzz_config -- 100000`, counts in docs/reliability.md): mutated example configs and
//! initial-state files never panic or abort `check`, and every refusal says where.

mod fuzz;

use fuzz::{config_case, examples, scratch, state_case, Verdict};

/// Cases per run of the test suite; the seeds are fixed, so a run is reproducible and a
/// failure names its seed.
const CONFIG_CASES: u64 = 300;
const STATE_CASES: u64 = 200;

#[test]
fn mutated_example_configs_are_refused_with_a_location_or_accepted() {
    let examples = examples();
    assert!(examples.len() >= 20, "{} example configs", examples.len());
    let directory = scratch("configs");
    let registry = clusterfold::builtin_registry();
    let (mut accepted, mut refused) = (0, 0);
    let mut unlocated = Vec::new();
    for seed in 0..CONFIG_CASES {
        let (example, mutations, verdict, message) =
            config_case(seed, &examples, &directory, &registry);
        match verdict {
            Verdict::Accepted => accepted += 1,
            Verdict::Refused => refused += 1,
            Verdict::Unlocated(_) => unlocated.push(format!(
                "seed {seed} ({example}, {mutations:?}): {}",
                message.unwrap_or_default()
            )),
        }
    }
    assert!(
        unlocated.is_empty(),
        "refusals that name no place:\n{}",
        unlocated.join("\n")
    );
    // The mutations must bite: most cases are refused, and some pass (a deleted comment line,
    // a value replaced by a valid one).
    assert!(
        refused > CONFIG_CASES / 2,
        "{refused} refused, {accepted} accepted"
    );
    assert!(accepted > 0, "{refused} refused, {accepted} accepted");
    std::fs::remove_dir_all(&directory).unwrap();
}

#[test]
fn damaged_initial_state_files_are_refused_at_their_path_key() {
    let directory = scratch("states");
    let registry = clusterfold::builtin_registry();
    let mut counts = std::collections::BTreeMap::new();
    let mut unlocated = Vec::new();
    for seed in 0..STATE_CASES {
        let (file, verdict) = state_case(seed, &directory, &registry);
        *counts
            .entry((
                file.clone(),
                format!("{verdict:?}").chars().take(8).collect::<String>(),
            ))
            .or_insert(0) += 1;
        if let Verdict::Unlocated(message) = verdict {
            unlocated.push(format!("seed {seed} ({file}): {message}"));
        }
    }
    assert!(
        unlocated.is_empty(),
        "refusals that name no place:\n{}",
        unlocated.join("\n")
    );
    let refused: usize = counts
        .iter()
        .filter(|((_, v), _)| v.starts_with("Refused"))
        .map(|(_, n)| n)
        .sum();
    assert!(refused as u64 > STATE_CASES / 2, "{counts:?}");
    std::fs::remove_dir_all(&directory).unwrap();
}
