//! Checkpoints for `clusterfold run --resume`: an analysis that computes in pieces (a scan's
//! rows, a sweep's points, a `windows` run's fractions) appends each finished piece to a
//! hidden `.checkpoint` file in its staging directory, flushed piece by piece, so a run that is
//! killed or interrupted leaves what it finished behind. A resumed run of the *same* analysis
//! (same config text, same overrides, same name and kind: the checkpoint's first line) reads
//! the pieces back and computes only the rest. The checkpoint is removed when the analysis
//! completes; an interrupted set keeps it, and a killed run's staging directory holds it until
//! the next run.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::Context;
use crate::output::OutputError;

/// The checkpoint's file name inside an analysis' directory.
pub const FILE: &str = ".checkpoint";

/// An open checkpoint being appended to.
#[derive(Debug)]
pub struct Checkpoint {
    path: PathBuf,
    writer: BufWriter<File>,
}

/// The first line of a checkpoint: which analysis of which config it belongs to.
pub fn identity(context: &Context<'_>, kind: &str) -> String {
    serde_json::json!({
        "analysis": context.name,
        "kind": kind,
        "config": context.config.text,
        "overrides": context.config.overrides,
    })
    .to_string()
}

impl Checkpoint {
    /// Starts the checkpoint of the analysis writing into `directory`.
    pub fn create(directory: &Path, identity: &str) -> Result<Self, OutputError> {
        let path = directory.join(FILE);
        let io = |source| OutputError::Io {
            path: path.clone(),
            source,
        };
        let mut writer = BufWriter::new(File::create(&path).map_err(io)?);
        writeln!(writer, "{identity}")
            .and_then(|()| writer.flush())
            .map_err(io)?;
        Ok(Self { path, writer })
    }

    /// Appends one finished piece and hands it to the operating system, so that it survives
    /// the process being killed.
    pub fn append(&mut self, piece: &[u8]) -> std::io::Result<()> {
        self.writer.write_all(piece)?;
        self.writer.flush()
    }

    /// Removes the checkpoint: the analysis completed.
    pub fn remove(self) -> Result<(), OutputError> {
        drop(self.writer);
        std::fs::remove_file(&self.path).map_err(|source| OutputError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// The identity of the analysis of `context` of kind `kind`, and the pieces it takes instead
/// of computing them: in a distributed run's rank 0, those the ranks computed
/// (`super::distributed`); under `run --resume`, those an earlier, unfinished attempt at it
/// left ([`earlier_pieces`]).
pub fn earlier_attempt(context: &Context<'_>, kind: &str) -> (String, Option<Vec<u8>>) {
    let identity = identity(context, kind);
    let body = if let Some(gathered) = context.gathered {
        Some(gathered.to_vec())
    } else if context.options.resume {
        earlier_pieces(&context.options.output_directory, context.name, &identity)
    } else {
        None
    };
    (identity, body)
}

/// A checkpoint appended to from several threads (each piece whole): the first append that
/// fails is kept and the others skipped, to be reported by [`finish`](Self::finish) once the
/// computation is over.
#[derive(Debug)]
pub struct SharedCheckpoint {
    path: PathBuf,
    checkpoint: Mutex<Option<Checkpoint>>,
    failure: Mutex<Option<std::io::Error>>,
}

impl SharedCheckpoint {
    /// Starts the checkpoint of the analysis writing into `directory`.
    pub fn create(directory: &Path, identity: &str) -> Result<Self, OutputError> {
        Ok(Self {
            path: directory.join(FILE),
            checkpoint: Mutex::new(Some(Checkpoint::create(directory, identity)?)),
            failure: Mutex::new(None),
        })
    }

    /// Appends one finished piece (nothing after a failed append).
    pub fn append(&self, piece: &[u8]) {
        let mut failure = self.failure.lock().unwrap_or_else(|e| e.into_inner());
        if failure.is_some() {
            return;
        }
        let mut checkpoint = self.checkpoint.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(Err(e)) = checkpoint.as_mut().map(|c| c.append(piece)) {
            *failure = Some(e);
        }
    }

    /// The first failed append as an error; else, when the analysis is `complete`, removes
    /// the checkpoint.
    pub fn finish(&self, complete: bool) -> Result<(), OutputError> {
        if let Some(source) = self
            .failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            return Err(OutputError::Io {
                path: self.path.clone(),
                source,
            });
        }
        let taken = self
            .checkpoint
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        match taken {
            Some(checkpoint) if complete => checkpoint.remove(),
            _ => Ok(()),
        }
    }
}

/// The longest body (everything after the identity line, cut after its last whole line) of a
/// checkpoint an earlier attempt at analysis `name` left in `output_directory`, whose identity
/// is `identity`: in the previous set (`name/.checkpoint`, after an interrupt) or in the
/// staging directories of killed runs (`.name.staging-<pid>/.checkpoint`).
pub fn earlier_pieces(output_directory: &Path, name: &str, identity: &str) -> Option<Vec<u8>> {
    let mut candidates = vec![output_directory.join(name).join(FILE)];
    let prefix = format!(".{name}.staging-");
    if let Ok(entries) = std::fs::read_dir(output_directory) {
        for entry in entries.flatten() {
            if entry.file_name().to_string_lossy().starts_with(&prefix) {
                candidates.push(entry.path().join(FILE));
            }
        }
    }
    candidates
        .iter()
        .filter_map(|path| std::fs::read(path).ok())
        .filter_map(|bytes| {
            let newline = bytes.iter().position(|&b| b == b'\n')?;
            if &bytes[..newline] != identity.as_bytes() {
                return None;
            }
            let body = &bytes[newline + 1..];
            let whole = body.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            Some(body[..whole].to_vec())
        })
        .max_by_key(Vec::len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_matching_checkpoint_is_found_cut_after_its_last_whole_line() {
        let out =
            std::env::temp_dir().join(format!("clusterfold-checkpoint-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        for dir in [
            "scan",
            ".scan.staging-11",
            ".scan.staging-12",
            ".other.staging-13",
        ] {
            std::fs::create_dir_all(out.join(dir)).unwrap();
        }
        let write = |dir: &str, text: &str| std::fs::write(out.join(dir).join(FILE), text).unwrap();
        write("scan", "me\nrow 1\n");
        write(".scan.staging-11", "me\nrow 1\nrow 2\nrow 3, cut");
        write(
            ".scan.staging-12",
            "someone else\nrow 1\nrow 2\nrow 3\nrow 4\n",
        );
        write(".other.staging-13", "me\nrow 1\nrow 2\nrow 3\nrow 4\n");
        assert_eq!(
            earlier_pieces(&out, "scan", "me").unwrap(),
            b"row 1\nrow 2\n".to_vec()
        );
        assert_eq!(earlier_pieces(&out, "scan", "nobody"), None);
        let mut checkpoint = Checkpoint::create(&out.join("scan"), "me").unwrap();
        checkpoint.append(b"row 1\nrow 2\nrow 3\n").unwrap();
        assert_eq!(
            earlier_pieces(&out, "scan", "me").unwrap(),
            b"row 1\nrow 2\nrow 3\n".to_vec()
        );
        checkpoint.remove().unwrap();
        assert!(!out.join("scan").join(FILE).exists());
        // Shared between threads: pieces whole, kept by an unfinished analysis, removed by a
        // complete one.
        for complete in [false, true] {
            let shared = SharedCheckpoint::create(&out.join("scan"), "me").unwrap();
            std::thread::scope(|scope| {
                for k in 0..4 {
                    let shared = &shared;
                    scope.spawn(move || shared.append(format!("piece {k}\n").as_bytes()));
                }
            });
            let mut pieces: Vec<String> =
                String::from_utf8(earlier_pieces(&out, "scan", "me").unwrap())
                    .unwrap()
                    .lines()
                    .map(str::to_string)
                    .collect();
            pieces.sort();
            assert_eq!(pieces, ["piece 0", "piece 1", "piece 2", "piece 3"]);
            shared.finish(complete).unwrap();
            assert_eq!(out.join("scan").join(FILE).exists(), !complete);
        }
        std::fs::remove_dir_all(&out).unwrap();
    }
}
