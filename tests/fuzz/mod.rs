//! The config fuzzer shared by `tests/config_fuzz.rs` (a modest number of cases in the test
//! suite) and `examples/fuzz_config.rs` (the long run): mutated copies of the shipped example
//! configs and of initial-state files, each read and checked as `clusterfold check` would,
//! with a verdict on what came back.
//!
//! A case is deterministic in its seed: `case(seed)` makes the same input every time, so a
//! failure is reproduced by its seed alone.

#![allow(dead_code)] // each of the two users needs a different part

use std::path::{Path, PathBuf};

use clusterfold::framework::analysis;
use clusterfold::framework::config::Config;
use clusterfold::framework::plugin::Registry;
use clusterfold::framework::random::Random;

/// The shipped example configs: every `examples/**/*.toml` of the repository, as text.
pub fn examples() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut found = Vec::new();
    let mut directories = vec![root.clone()];
    while let Some(directory) = directories.pop() {
        for entry in std::fs::read_dir(&directory).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                directories.push(path);
            } else if path.extension().is_some_and(|e| e == "toml")
                && path.file_name().is_some_and(|n| n != "Cargo.toml")
            {
                let name = path.strip_prefix(&root).unwrap().display().to_string();
                found.push((name, std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    found.sort();
    found
}

/// Values a mutation puts in place of a key's value: wrong types, edge numbers, hostile sizes.
const VALUES: &[&str] = &[
    "\"text\"",
    "\"\"",
    "-1",
    "0",
    "1",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "9223372036854775807",
    "1000000000",
    "[]",
    "[1, 2]",
    "[[1.0, 0.0]]",
    "[\"a\", 1]",
    "{}",
    "{ kind = \"sync\" }",
    "true",
    "1979-05-27",
    "\"../../../../etc/passwd\"",
    "\"/dev/zero\"",
];

/// What a mutation did, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mutation {
    /// A line removed.
    DeleteLine,
    /// A line repeated (a duplicate key or table).
    DuplicateLine,
    /// The value of a `key = value` line replaced by one of [`VALUES`].
    ReplaceValue,
    /// A key renamed (unknown key).
    RenameKey,
    /// The text cut at a byte.
    Truncate,
    /// Random bytes inserted (possibly invalid UTF-8).
    ByteNoise,
    /// Two lines swapped (keys moved between tables).
    SwapLines,
}

impl Mutation {
    /// Every mutation.
    pub const ALL: [Mutation; 7] = [
        Mutation::DeleteLine,
        Mutation::DuplicateLine,
        Mutation::ReplaceValue,
        Mutation::RenameKey,
        Mutation::Truncate,
        Mutation::ByteNoise,
        Mutation::SwapLines,
    ];
}

/// `text` changed by one to three mutations drawn from `random`.
pub fn mutate(text: &str, random: &mut Random) -> (Vec<u8>, Vec<Mutation>) {
    let mut bytes = text.as_bytes().to_vec();
    let mut applied = Vec::new();
    for _ in 0..1 + random.below(3) {
        let mutation = Mutation::ALL[random.below(Mutation::ALL.len())];
        applied.push(mutation);
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        if lines.is_empty() {
            lines.push(String::new());
        }
        let line = random.below(lines.len());
        match mutation {
            Mutation::DeleteLine => {
                lines.remove(line);
            }
            Mutation::DuplicateLine => {
                let copy = lines[line].clone();
                lines.insert(line, copy);
            }
            Mutation::ReplaceValue => {
                // A key of the line, or of a `key = value` inside an inline table.
                let value = VALUES[random.below(VALUES.len())];
                let places: Vec<usize> = lines[line].match_indices('=').map(|(i, _)| i).collect();
                if !places.is_empty() {
                    let at = places[random.below(places.len())];
                    let rest = &lines[line][at + 1..];
                    // The value ends at the next comma or closing brace outside brackets.
                    let mut depth = 0i32;
                    let mut end = rest.len();
                    for (i, c) in rest.char_indices() {
                        match c {
                            '[' | '{' => depth += 1,
                            ']' | '}' if depth > 0 => depth -= 1,
                            ',' | '}' if depth == 0 => {
                                end = i;
                                break;
                            }
                            _ => {}
                        }
                    }
                    lines[line] = format!(
                        "{}= {value}{}",
                        &lines[line][..at],
                        &lines[line][at + 1 + end..]
                    );
                }
            }
            Mutation::RenameKey => {
                if let Some(at) = lines[line].find('=') {
                    // Right after the key's last character (a char boundary: the text may
                    // hold multi-byte replacement characters of earlier noise).
                    let key_end = lines[line][..at].trim_end().len();
                    lines[line].insert_str(key_end, "_unknown");
                }
            }
            Mutation::SwapLines => {
                let other = random.below(lines.len());
                lines.swap(line, other);
            }
            Mutation::Truncate | Mutation::ByteNoise => {}
        }
        bytes = lines.join("\n").into_bytes();
        bytes.push(b'\n');
        match mutation {
            Mutation::Truncate => {
                let at = random.below(bytes.len() + 1);
                bytes.truncate(at);
            }
            Mutation::ByteNoise => {
                let at = random.below(bytes.len() + 1);
                let noise: Vec<u8> = (0..1 + random.below(8))
                    .map(|_| random.below(256) as u8)
                    .collect();
                bytes.splice(at..at, noise);
            }
            _ => {}
        }
    }
    (bytes, applied)
}

/// How a case ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// Read and checked without complaint.
    Accepted,
    /// Refused with a message that says where.
    Refused,
    /// Refused with a message that names no place: a finding.
    Unlocated(String),
}

/// Whether an error message says where the problem is: a `file:line:col`, a key path in
/// backquotes, or the path of a file it could not use.
pub fn is_located(message: &str, file: &Path) -> bool {
    let name = file.display().to_string();
    let at_line = message.match_indices(&name).any(|(i, _)| {
        let rest = &message[i + name.len()..];
        rest.starts_with(':') && rest[1..].starts_with(|c: char| c.is_ascii_digit())
    });
    let key = [
        "`model",
        "`analysis",
        "`output",
        "`limits",
        "`[",
        "`initial",
    ]
    .iter()
    .any(|k| message.contains(k));
    at_line || key || message.starts_with(&name)
}

/// Reads the config in `file` (written by the caller) and checks it against `registry` as
/// `clusterfold check` does; the verdict, and the message when refused.
pub fn verdict(file: &Path, registry: &Registry) -> (Verdict, Option<String>) {
    let checked = Config::load(file)
        .map_err(|e| e.to_string())
        .and_then(|config| analysis::check(&config, registry).map_err(|e| e.to_string()));
    match checked {
        Ok(()) => (Verdict::Accepted, None),
        Err(message) if is_located(&message, file) => (Verdict::Refused, Some(message)),
        Err(message) => (Verdict::Unlocated(message.clone()), Some(message)),
    }
}

/// One case of the config fuzzer: example `seed % examples.len()`, mutated by a generator
/// seeded with `seed`, written to `directory/case.toml` and judged.
pub fn config_case(
    seed: u64,
    examples: &[(String, String)],
    directory: &Path,
    registry: &Registry,
) -> (String, Vec<Mutation>, Verdict, Option<String>) {
    let mut random = Random::seeded(seed);
    let (name, text) = &examples[random.below(examples.len())];
    let (bytes, mutations) = mutate(text, &mut random);
    let file = directory.join("case.toml");
    std::fs::write(&file, &bytes).unwrap();
    let (verdict, message) = verdict(&file, registry);
    (name.clone(), mutations, verdict, message)
}

/// A valid initial state for 4 Stuart-Landau units, as a `.npy` and as a `.csv` file.
fn state_files() -> [(&'static str, Vec<u8>); 2] {
    let values = [1.0, 0.0, 0.5, 0.5, -0.3, 0.8, 0.9, -0.1];
    // NPY version 1.0 by hand: magic, header length, the header padded so that the data starts
    // at byte 128, the data.
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (8,), }";
    let padded = format!("{header:<117}\n");
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend_from_slice(&(padded.len() as u16).to_le_bytes());
    npy.extend_from_slice(padded.as_bytes());
    for v in values {
        npy.extend_from_slice(&f64::to_le_bytes(v));
    }
    let mut csv = String::new();
    for pair in values.chunks(2) {
        csv.push_str(&format!("{},{}\n", pair[0], pair[1]));
    }
    [("state.npy", npy), ("state.csv", csv.into_bytes())]
}

/// One case of the state-file fuzzer: a `.npy` or `.csv` initial state with byte noise,
/// truncation or a changed header, read by a simulation's `initial = { kind = "file" }`.
pub fn state_case(seed: u64, directory: &Path, registry: &Registry) -> (String, Verdict) {
    let mut random = Random::seeded(seed);
    let files = state_files();
    let (name, valid) = &files[random.below(files.len())];
    let mut bytes = valid.clone();
    for _ in 0..1 + random.below(3) {
        match random.below(3) {
            0 => {
                let at = random.below(bytes.len() + 1);
                bytes.truncate(at);
            }
            1 => {
                if !bytes.is_empty() {
                    let at = random.below(bytes.len());
                    bytes[at] = random.below(256) as u8;
                }
            }
            _ => {
                let at = random.below(bytes.len() + 1);
                let noise: Vec<u8> = (0..1 + random.below(16))
                    .map(|_| random.below(256) as u8)
                    .collect();
                bytes.splice(at..at, noise);
            }
        }
    }
    std::fs::write(directory.join(name), &bytes).unwrap();
    let config = format!(
        "[model]\nplugin = \"stuart-landau\"\nunits = 4\n[[analysis]]\nkind = \"simulate\"\n\
         t_end = 1\ninitial = {{ kind = \"file\", path = \"{name}\" }}\n"
    );
    let file = directory.join("state-case.toml");
    std::fs::write(&file, config).unwrap();
    let (verdict, _) = verdict(&file, registry);
    (name.to_string(), verdict)
}

/// A scratch directory for a fuzzing run.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterfold-fuzz-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
