//! Claiming an output directory before any work: it exists or can be made, is writable, is
//! not in use by another oosim process (an advisory lock), and none of the names the command
//! will write is taken by something of the wrong kind (a directory where a file goes, a file
//! where a directory goes). Every command that writes into a directory (`run`, `sweep`,
//! `merge`, `paper`, `compare`) claims it first, so two of them never write into one
//! directory at once and an unusable name is reported before anything is simulated.
//!
//! The lock is `flock(2)` (Unix) / `LockFileEx` (Windows) on `DIR/.oosim.lock`, through
//! [`File::try_lock`]: the kernel releases it when the process ends in any way, `SIGKILL`
//! included, so a lock file left behind by a killed process never blocks a later command.
//! The holder writes its process id into the file, for the message of the refused one, and
//! removes the file when it is done.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// The name of the lock file inside a claimed directory.
pub const LOCK_FILE: &str = ".oosim.lock";

/// Why an output directory cannot be used. Nothing has been written into it (beyond a
/// directory created on the way) when this is returned.
#[derive(Debug, thiserror::Error)]
#[error("output directory `{}` {problem}: {source}", path.display())]
pub struct OutputDirError {
    /// The directory.
    pub path: PathBuf,
    /// What is wrong with it, e.g. `is not a directory`, `is in use by another oosim process`.
    pub problem: &'static str,
    /// What the operating system said, or what is in the way.
    pub source: io::Error,
}

/// What a command will write into its directory: file names (temporary names included) that
/// must not be directories, and subdirectory names that must not be files.
#[derive(Debug, Clone, Copy, Default)]
pub struct Layout<'a> {
    /// Files written (or renamed into place) directly inside the directory.
    pub files: &'a [&'a str],
    /// Subdirectories created inside it.
    pub dirs: &'a [&'a str],
}

/// The files of `oosim run`: the outputs, their partial names and their temporary names.
pub const RUN_FILES: &[&str] = &[
    "events.csv",
    "trajectory.csv",
    "summary.json",
    "scenario.toml",
    "events.partial.csv",
    "trajectory.partial.csv",
    ".events.csv.tmp",
    ".trajectory.csv.tmp",
    ".summary.json.tmp",
    ".scenario.toml.tmp",
];

/// A claimed output directory: the lock is held until this is dropped, and the lock file is
/// removed then.
#[derive(Debug)]
pub struct DirLock {
    dir: PathBuf,
    lock_path: PathBuf,
    _file: File,
}

impl DirLock {
    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked; a process that opened the old file meanwhile finds
        // it unlinked after locking it and retries (see `lock`).
        let _ = fs::remove_file(&self.lock_path);
    }
}

/// Claims `dir` for a command writing `layout`: creates it if needed, checks it is writable,
/// takes its lock, and checks that no name of `layout` is taken by the wrong kind of entry.
pub fn claim(dir: &Path, layout: Layout<'_>) -> Result<DirLock, OutputDirError> {
    let err = |problem, source| OutputDirError {
        path: dir.to_path_buf(),
        problem,
        source,
    };
    if dir.exists() && !dir.is_dir() {
        let source = io::Error::new(io::ErrorKind::AlreadyExists, "a file of that name exists");
        return Err(err("is not a directory", source));
    }
    fs::create_dir_all(dir).map_err(|e| {
        let problem = if e.kind() == io::ErrorKind::NotADirectory {
            "cannot be created: a component of its path is a file, not a directory"
        } else {
            "cannot be created"
        };
        err(problem, e)
    })?;
    probe_writable(dir).map_err(|e| err("is not writable", e))?;
    let lock = lock(dir)?;
    check_layout(dir, layout).map_err(|e| err("cannot hold its outputs", e))?;
    Ok(lock)
}

/// Takes the lock of an existing directory that is only read (a shard being merged): refuses
/// a directory another oosim process holds. Where no lock file can be created (a read-only
/// copy), nobody can be writing through oosim either, and `Ok(None)` is returned.
pub fn lock_input(dir: &Path) -> Result<Option<DirLock>, OutputDirError> {
    match lock(dir) {
        Ok(l) => Ok(Some(l)),
        Err(e) if e.problem == "cannot be locked" => Ok(None),
        Err(e) => Err(e),
    }
}

/// A file of a name no other process uses, created and removed.
fn probe_writable(dir: &Path) -> io::Result<()> {
    let probe = dir.join(format!(".oosim-write-probe-{}", std::process::id()));
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)?;
    fs::remove_file(&probe)
}

fn lock(dir: &Path) -> Result<DirLock, OutputDirError> {
    let lock_path = dir.join(LOCK_FILE);
    let err = |problem, source| OutputDirError {
        path: dir.to_path_buf(),
        problem,
        source,
    };
    // A holder removes the file before unlocking; whoever locked the unlinked file retries.
    for _ in 0..100 {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(|e| err("cannot be locked", e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let who = if holder.is_empty() {
                    "another process".to_owned()
                } else {
                    format!("process {holder}")
                };
                let source = io::Error::new(
                    io::ErrorKind::WouldBlock,
                    format!(
                        "{who} holds the lock on `{}`; wait for it to finish or choose another output directory",
                        lock_path.display()
                    ),
                );
                return Err(err("is in use by another oosim process", source));
            }
            Err(TryLockError::Error(e)) => return Err(err("cannot be locked", e)),
        }
        if !same_file(&file, &lock_path) {
            continue;
        }
        let id = format!("{}\n", std::process::id());
        file.set_len(0)
            .and_then(|()| file.write_all(id.as_bytes()))
            .map_err(|e| err("cannot be locked", e))?;
        return Ok(DirLock {
            dir: dir.to_path_buf(),
            lock_path,
            _file: file,
        });
    }
    Err(err(
        "cannot be locked",
        io::Error::other("the lock file keeps being replaced"),
    ))
}

/// Whether `path` still names the open `file` (not unlinked or replaced meanwhile).
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        path.exists()
    }
}

fn check_layout(dir: &Path, layout: Layout<'_>) -> io::Result<()> {
    for name in layout.files {
        if fs::symlink_metadata(dir.join(name)).is_ok_and(|m| m.is_dir()) {
            return Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                format!("`{name}` is a directory, where the file `{name}` is to be written"),
            ));
        }
    }
    for name in layout.dirs {
        if fs::metadata(dir.join(name)).is_ok_and(|m| !m.is_dir()) {
            return Err(io::Error::new(
                io::ErrorKind::NotADirectory,
                format!("`{name}` is a file, where the directory `{name}` is to be created"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("oosim-outdir-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_claimed_directory_is_refused_until_released() {
        let d = dir("lock");
        let first = claim(&d, Layout::default()).unwrap();
        let e = claim(&d, Layout::default()).unwrap_err();
        assert_eq!(e.problem, "is in use by another oosim process");
        assert!(
            e.to_string()
                .contains(&format!("process {} holds the lock", std::process::id())),
            "{e}"
        );
        drop(first);
        assert!(!d.join(LOCK_FILE).exists(), "the lock file is removed");
        let again = claim(&d, Layout::default()).unwrap();
        drop(again);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_stale_lock_file_does_not_block() {
        // What a killed process leaves: the file with its id, but no lock.
        let d = dir("stale");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join(LOCK_FILE), "999999\n").unwrap();
        let l = claim(&d, Layout::default()).unwrap();
        assert_eq!(
            fs::read_to_string(d.join(LOCK_FILE)).unwrap(),
            format!("{}\n", std::process::id())
        );
        drop(l);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn names_of_the_wrong_kind_are_refused_before_any_work() {
        let d = dir("layout");
        fs::create_dir_all(d.join("summary.json")).unwrap();
        let layout = Layout {
            files: RUN_FILES,
            dirs: &[],
        };
        let e = claim(&d, layout).unwrap_err();
        assert_eq!(e.problem, "cannot hold its outputs");
        assert!(
            e.to_string().contains("`summary.json` is a directory"),
            "{e}"
        );
        fs::remove_dir_all(d.join("summary.json")).unwrap();
        fs::write(d.join("plots"), "").unwrap();
        let e = claim(
            &d,
            Layout {
                files: &[],
                dirs: &["plots"],
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("`plots` is a file"), "{e}");
        assert!(
            !d.join(LOCK_FILE).exists(),
            "a refused claim releases the lock"
        );
        fs::remove_dir_all(&d).unwrap();
    }
}
