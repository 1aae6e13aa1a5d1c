//! The long run of the config fuzzer (docs/reliability.md):
//!
//!     cargo run --release --example fuzz_config -- 100000
//!
//! runs that many mutated example configs and damaged initial-state files through
//! `clusterfold check`'s validation, counts what each mutation got, and prints every refusal
//! that names no place (with its seed, which reproduces it). A panic or an abort ends the run:
//! the last seed printed is the culprit.

#[path = "../tests/fuzz/mod.rs"]
mod fuzz;

use std::collections::BTreeMap;

use fuzz::{config_case, examples, scratch, state_case, Verdict};

fn main() {
    let cases: u64 = std::env::args()
        .nth(1)
        .map(|n| n.parse().expect("the number of cases"))
        .unwrap_or(10_000);
    let examples = examples();
    let registry = clusterfold::builtin_registry();
    let directory = scratch("long");
    let mut by_mutation: BTreeMap<String, [u64; 3]> = BTreeMap::new();
    let mut unlocated = 0;
    let started = std::time::Instant::now();
    for seed in 0..cases {
        if seed % 1000 == 0 {
            eprintln!("seed {seed} ({:.0} s)", started.elapsed().as_secs_f64());
        }
        let (example, mutations, verdict, message) =
            config_case(seed, &examples, &directory, &registry);
        let slot = match &verdict {
            Verdict::Accepted => 0,
            Verdict::Refused => 1,
            Verdict::Unlocated(_) => 2,
        };
        for mutation in mutations {
            by_mutation.entry(format!("{mutation:?}")).or_default()[slot] += 1;
        }
        if slot == 2 {
            unlocated += 1;
            println!(
                "unlocated: seed {seed} ({example}): {}",
                message.unwrap_or_default()
            );
        }
        let (file, verdict) = state_case(seed, &directory, &registry);
        let slot = match verdict {
            Verdict::Accepted => 0,
            Verdict::Refused => 1,
            Verdict::Unlocated(message) => {
                unlocated += 1;
                println!("unlocated: state seed {seed} ({file}): {message}");
                2
            }
        };
        by_mutation.entry(format!("damaged {file}")).or_default()[slot] += 1;
    }
    println!(
        "{cases} config cases and {cases} state-file cases in {:.0} s; no panic, no abort",
        started.elapsed().as_secs_f64()
    );
    println!("| mutation | accepted | refused with a location | refused without |");
    println!("| --- | --- | --- | --- |");
    for (mutation, [accepted, refused, without]) in by_mutation {
        println!("| {mutation} | {accepted} | {refused} | {without} |");
    }
    println!("refusals without a location: {unlocated}");
    let _ = std::fs::remove_dir_all(&directory);
}
