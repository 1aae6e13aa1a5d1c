//! Output sets: an analysis writes its files into a staging directory beside its final one,
//! and the finished set replaces the previous set in one step, so a reader (or a killed run)
//! never sees new files beside old ones. A lock keeps a second run out of a directory while one
//! writes into it, and the leftovers of killed runs are cleaned when the next run takes the lock.
//!
//! Layout inside an output directory `out/`, for an analysis `name`:
//!
//! ```text
//! out/.clusterfold.lock         the pid of the run writing into out/ (while it runs)
//! out/.name.staging-<pid>/      the set being written
//! out/name/                     the last finished set (completed, interrupted or failed)
//! ```

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::OutputError;

/// The lock file's name inside an output directory.
pub const LOCK_FILE: &str = ".clusterfold.lock";

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The exclusive right of one process to write into an output directory, released (the lock
/// file removed) when dropped.
#[derive(Debug)]
pub struct DirectoryLock {
    path: PathBuf,
}

impl DirectoryLock {
    /// Creates `directory` if needed and takes its lock. A lock held by a live process is
    /// refused with [`OutputError::Locked`]; one left by a process that no longer runs is
    /// taken over. With the lock held and `clean`, every staging directory and partial file of
    /// earlier, killed runs is removed (see [`remove_leftovers`]); a run that resumes from
    /// them removes them itself when done.
    pub fn acquire(directory: &Path, clean: bool) -> Result<Self, OutputError> {
        std::fs::create_dir_all(directory).map_err(io_error(directory))?;
        let path = directory.join(LOCK_FILE);
        let ours = std::process::id();
        loop {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut file) => {
                    writeln!(file, "{ours}").map_err(io_error(&path))?;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|text| text.trim().parse::<u32>().ok());
                    match holder {
                        Some(pid) if pid != ours && process_is_running(pid) => {
                            return Err(OutputError::Locked {
                                directory: directory.to_path_buf(),
                                pid,
                            });
                        }
                        // A stale lock (its process is gone, or the file is unreadable):
                        // remove it and try again.
                        _ => std::fs::remove_file(&path).map_err(io_error(&path))?,
                    }
                }
                Err(e) => return Err(io_error(&path)(e)),
            }
        }
        let lock = Self { path };
        if clean {
            remove_leftovers(directory)?;
        }
        Ok(lock)
    }
}

impl Drop for DirectoryLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether a process with this id runs (on Linux, from /proc: a process that is gone, or
/// killed and not yet reaped (a zombie), does not; elsewhere every process is assumed to run,
/// so a stale lock must be removed by hand, as its error says).
fn process_is_running(pid: u32) -> bool {
    if !cfg!(target_os = "linux") {
        return true;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // `pid (command) state ...`: the state follows the command's closing parenthesis.
        Ok(stat) => stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.trim_start().chars().next())
            .is_some_and(|state| !matches!(state, 'Z' | 'X')),
        Err(_) => false,
    }
}

/// Removes what killed runs leave in `directory`: staging directories (`.name.staging-<pid>`)
/// and half-written files (`.file.partial-<pid>`) in it and in its analysis directories.
/// Only to be called with the directory's lock held. Returns how many entries went.
pub fn remove_leftovers(directory: &Path) -> Result<usize, OutputError> {
    let mut removed = 0;
    for entry in std::fs::read_dir(directory).map_err(io_error(directory))? {
        let entry = entry.map_err(io_error(directory))?;
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().map_err(io_error(&path))?.is_dir();
        if is_leftover(&name, ".staging-") {
            std::fs::remove_dir_all(&path).map_err(io_error(&path))?;
            removed += 1;
        } else if is_leftover(&name, ".partial-") && !is_dir {
            std::fs::remove_file(&path).map_err(io_error(&path))?;
            removed += 1;
        } else if is_dir && !name.starts_with('.') {
            for inner in std::fs::read_dir(&path).map_err(io_error(&path))? {
                let inner = inner.map_err(io_error(&path))?;
                let name = inner.file_name().to_string_lossy().into_owned();
                if is_leftover(&name, ".partial-") {
                    std::fs::remove_file(inner.path()).map_err(io_error(&inner.path()))?;
                    removed += 1;
                }
            }
        }
    }
    Ok(removed)
}

/// `.something<marker><pid>...`: a name this module or [`super::atomic`] makes.
fn is_leftover(name: &str, marker: &str) -> bool {
    name.starts_with('.')
        && name
            .rsplit_once(marker)
            .is_some_and(|(_, pid)| pid.bytes().next().is_some_and(|b| b.is_ascii_digit()))
}

/// Refuses a path that exists and is not a directory: an output directory, or the place of
/// an analysis' set, that a file (or a device) already takes.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    if path.exists() && !path.is_dir() {
        return Err(OutputError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other("exists and is not a directory"),
        });
    }
    Ok(())
}

/// One analysis' files being written: a staging directory that becomes `target` on
/// [`Staging::commit`], or disappears when dropped uncommitted (the previous set stays).
#[derive(Debug)]
pub struct Staging {
    staging: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staging {
    /// A fresh staging directory for the set `parent/name`. `parent/name`, when it exists,
    /// must be a directory (the previous set).
    pub fn begin(parent: &Path, name: &str) -> Result<Self, OutputError> {
        let target = parent.join(name);
        check_writable(&target)?;
        let staging = parent.join(format!(".{name}.staging-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(io_error(&staging))?;
        }
        std::fs::create_dir_all(&staging).map_err(io_error(&staging))?;
        Ok(Self {
            staging,
            target,
            committed: false,
        })
    }

    /// Where the analysis writes.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Where the set ends up.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Puts the staged set in place of the previous one and removes the previous one. On
    /// Linux the two directories are exchanged by one `renameat2(RENAME_EXCHANGE)`, so the
    /// name always holds a whole set; elsewhere (or on a file system without the exchange)
    /// the previous set is renamed aside first, leaving the name absent for the moment
    /// between two renames.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let error = io_error(&self.target);
        if self.target.exists() {
            if !exchange(&self.staging, &self.target) {
                let mut aside = self.staging.clone().into_os_string();
                aside.push("-previous");
                let aside = PathBuf::from(aside);
                std::fs::rename(&self.target, &aside).map_err(io_error(&self.target))?;
                std::fs::rename(&self.staging, &self.target).map_err(error)?;
                std::fs::rename(&aside, &self.staging).map_err(io_error(&aside))?;
            }
            // The staging name now holds the previous set.
            std::fs::remove_dir_all(&self.staging).map_err(io_error(&self.staging))?;
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(error)?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Exchanges two directories atomically; false where the system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> bool {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let (Ok(a), Ok(b)) = (
        CString::new(a.as_os_str().as_bytes()),
        CString::new(b.as_os_str().as_bytes()),
    ) else {
        return false;
    };
    // SAFETY: both paths are valid NUL-terminated strings that outlive the call; the call
    // reads them and touches no memory of ours.
    let code = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    code == 0
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        crate::testing::scratch_directory(&format!("set-{tag}"))
    }

    #[test]
    fn a_committed_set_replaces_the_previous_one_whole() {
        let out = scratch("commit");
        let first = Staging::begin(&out, "scan").unwrap();
        std::fs::write(first.path().join("grid.csv"), "old").unwrap();
        std::fs::write(first.path().join("map.png"), "old plot").unwrap();
        assert_eq!(first.commit().unwrap(), out.join("scan"));
        let second = Staging::begin(&out, "scan").unwrap();
        std::fs::write(second.path().join("grid.csv"), "new").unwrap();
        // Before the commit the previous set is untouched.
        assert_eq!(
            std::fs::read_to_string(out.join("scan/grid.csv")).unwrap(),
            "old"
        );
        second.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("scan/grid.csv")).unwrap(),
            "new"
        );
        // The old plot went with its set.
        assert!(!out.join("scan/map.png").exists());
        let names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["scan"]);
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn an_uncommitted_set_leaves_the_previous_one() {
        let out = scratch("drop");
        let first = Staging::begin(&out, "a").unwrap();
        std::fs::write(first.path().join("x"), "kept").unwrap();
        first.commit().unwrap();
        let second = Staging::begin(&out, "a").unwrap();
        std::fs::write(second.path().join("x"), "lost").unwrap();
        let staging = second.path().to_path_buf();
        drop(second);
        assert!(!staging.exists());
        assert_eq!(std::fs::read_to_string(out.join("a/x")).unwrap(), "kept");
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn a_live_lock_is_refused_and_a_stale_one_taken_over_with_the_leftovers() {
        let out = scratch("lock");
        // A lock of a process that runs: pid 1.
        std::fs::write(out.join(LOCK_FILE), "1\n").unwrap();
        match DirectoryLock::acquire(&out, true) {
            Err(OutputError::Locked { pid: 1, directory }) => assert_eq!(directory, out),
            other => panic!("expected a refusal, got {other:?}"),
        }
        // A stale lock (no process has this id: above the kernel's pid limit) and what its
        // killed run left.
        std::fs::write(out.join(LOCK_FILE), "4294967295\n").unwrap();
        std::fs::create_dir_all(out.join(".scan.staging-123/deep")).unwrap();
        std::fs::create_dir_all(out.join("scan")).unwrap();
        std::fs::write(out.join("scan/.grid.csv.partial-123"), "half").unwrap();
        std::fs::write(out.join("scan/grid.csv"), "whole").unwrap();
        std::fs::write(out.join(".notes.partial-x"), "not ours").unwrap();
        let lock = DirectoryLock::acquire(&out, true).unwrap();
        let held = std::fs::read_to_string(out.join(LOCK_FILE)).unwrap();
        assert_eq!(held.trim(), std::process::id().to_string());
        assert!(!out.join(".scan.staging-123").exists());
        assert!(!out.join("scan/.grid.csv.partial-123").exists());
        assert!(out.join("scan/grid.csv").exists());
        assert!(out.join(".notes.partial-x").exists());
        drop(lock);
        assert!(!out.join(LOCK_FILE).exists());
        std::fs::remove_dir_all(&out).unwrap();
    }
}
