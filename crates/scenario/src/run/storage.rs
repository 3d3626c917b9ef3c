//! Where output bytes go: the disk, or the disk with an injected "disk full" after a given
//! number of bytes, so that the behaviour under `ENOSPC` at every write can be tested on any
//! machine through the same code path as real runs.
//!
//! Every file a run or a sweep writes is created through a [`Storage`]; its writers count
//! the bytes they hand to the operating system against the storage's budget, shared by all
//! files. When the budget is spent a write fails with `ErrorKind::StorageFull` ("No space
//! left on device"), after writing what still fits, as a real filesystem does.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The disk, optionally with a byte budget after which writes fail as on a full disk.
#[derive(Debug, Clone, Default)]
pub struct Storage {
    budget: Option<Arc<AtomicU64>>,
}

impl Storage {
    /// The real disk: writes fail only when the operating system says so.
    pub fn disk() -> Self {
        Self::default()
    }

    /// The real disk, but "full" after `bytes` more bytes (shared by every file created
    /// through this storage and its clones). For tests of the disk-full path.
    pub fn full_after(bytes: u64) -> Self {
        Self {
            budget: Some(Arc::new(AtomicU64::new(bytes))),
        }
    }

    /// Creates (truncates) `path` for writing.
    pub fn create(&self, path: &Path) -> io::Result<StorageFile> {
        Ok(StorageFile {
            file: File::create(path)?,
            budget: self.budget.clone(),
        })
    }

    /// Opens `path` for appending (it must exist).
    pub fn append(&self, path: &Path) -> io::Result<StorageFile> {
        Ok(StorageFile {
            file: OpenOptions::new().append(true).open(path)?,
            budget: self.budget.clone(),
        })
    }

    /// Writes `bytes` to `path` through the temporary name `.NAME.tmp` in the same directory,
    /// synced, then renamed over `path`: a reader sees the old file or the whole new one. On
    /// any failure the temporary file is removed and `path` is left as it was.
    pub fn write_atomic(&self, path: &Path, bytes: &[u8]) -> io::Result<()> {
        let tmp = tmp_name(path);
        let result = self.create(&tmp).and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        });
        let result = result.and_then(|()| fs::rename(&tmp, path));
        if result.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        result
    }

    /// Takes `n` bytes from the budget; how many may be written (all without a budget).
    fn take(budget: Option<&AtomicU64>, n: usize) -> usize {
        let Some(b) = budget else { return n };
        let mut granted = 0;
        let _ = b.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |left| {
            granted = left.min(n as u64);
            Some(left - granted)
        });
        granted as usize
    }
}

/// `.NAME.tmp` beside `path`: the temporary name every atomic write of oosim uses.
pub fn tmp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp"))
}

/// A file created through a [`Storage`].
#[derive(Debug)]
pub struct StorageFile {
    file: File,
    budget: Option<Arc<AtomicU64>>,
}

impl StorageFile {
    /// Flushes the operating system's buffers to the device.
    pub fn sync_all(&self) -> io::Result<()> {
        self.file.sync_all()
    }

    /// Truncates or extends the file to `len` bytes (extending takes from the budget).
    pub fn set_len(&self, len: u64) -> io::Result<()> {
        let now = self.file.metadata()?.len();
        if len > now {
            let want = usize::try_from(len - now).unwrap_or(usize::MAX);
            if Storage::take(self.budget.as_deref(), want) < want {
                return Err(disk_full());
            }
        }
        self.file.set_len(len)
    }

    /// Writes `bytes` at the start of the file without taking from the budget for the bytes
    /// that overwrite ones already in the file (they need no new space).
    pub fn overwrite(&mut self, bytes: &[u8]) -> io::Result<()> {
        use std::io::Seek;
        let allocated = usize::try_from(self.file.metadata()?.len()).unwrap_or(usize::MAX);
        let (head, tail) = bytes.split_at(bytes.len().min(allocated));
        self.file.seek(io::SeekFrom::Start(0))?;
        self.file.write_all(head)?;
        self.write_all(tail)?;
        self.file.set_len(bytes.len() as u64)
    }
}

fn disk_full() -> io::Error {
    io::Error::new(
        io::ErrorKind::StorageFull,
        "No space left on device (injected: the storage's byte budget is spent)",
    )
}

impl Write for StorageFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        let n = Storage::take(self.budget.as_deref(), buf.len());
        if n == 0 {
            return Err(disk_full());
        }
        let written = self.file.write(&buf[..n])?;
        if written < n {
            // Give back what the operating system did not take.
            if let Some(b) = &self.budget {
                b.fetch_add((n - written) as u64, Ordering::SeqCst);
            }
        }
        Ok(written)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("oosim-storage-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_budget_writes_what_fits_then_fails_as_a_full_disk() {
        let d = dir("budget");
        let s = Storage::full_after(10);
        let mut a = s.create(&d.join("a")).unwrap();
        let mut b = s.clone().create(&d.join("b")).unwrap();
        a.write_all(b"0123456").unwrap();
        let e = b.write_all(b"abcdef").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        drop((a, b));
        assert_eq!(fs::read(d.join("a")).unwrap(), b"0123456");
        assert_eq!(fs::read(d.join("b")).unwrap(), b"abc", "the part that fit");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_atomic_write_leaves_the_old_file_and_no_temporary() {
        let d = dir("atomic");
        let p = d.join("summary.json");
        fs::write(&p, "old").unwrap();
        let e = Storage::full_after(3)
            .write_atomic(&p, b"new and longer")
            .unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        assert_eq!(fs::read_to_string(&p).unwrap(), "old");
        assert!(!tmp_name(&p).exists());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn overwriting_reserved_bytes_needs_no_budget() {
        let d = dir("overwrite");
        let s = Storage::full_after(8);
        let mut f = s.create(&d.join("r")).unwrap();
        f.write_all(&[b' '; 8]).unwrap();
        f.overwrite(b"{}\n").unwrap();
        drop(f);
        assert_eq!(fs::read(d.join("r")).unwrap(), b"{}\n");
        fs::remove_dir_all(&d).unwrap();
    }
}
