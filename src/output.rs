//! Output directories and atomic file writes.
//!
//! Every file cablespace writes goes through [`OutputDir::write_with`]: the
//! bytes go to a temporary file in the same directory, which is renamed over
//! the target only when complete. A failed or interrupted run leaves either
//! the old file or none, never a partial one.

use std::fs::File;
use std::io::{self, BufWriter, Write};

use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// Paths to remove if the process is interrupted: temporary files being
/// written, and directories this run created (removed only if empty).
static PENDING: Mutex<Pending> = Mutex::new(Pending { files: Vec::new(), dirs: Vec::new() });

struct Pending {
    files: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
}

fn pending() -> std::sync::MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Remove every pending temporary file and empty directory this process
/// created. Called on SIGINT/SIGTERM (see [`install_interrupt_cleanup`]).
pub fn cleanup_pending() {
    let mut p = pending();
    for f in p.files.drain(..) {
        let _ = std::fs::remove_file(f);
    }
    for d in p.dirs.drain(..).rev() {
        let _ = std::fs::remove_dir(d);
    }
}

/// On Ctrl-C or SIGTERM, remove partial outputs and exit with status 130.
pub fn install_interrupt_cleanup() {
    let _ = ctrlc::set_handler(|| {
        cleanup_pending();
        eprintln!("interrupted: partial outputs removed");
        std::process::exit(130);
    });
}

/// A directory that has been checked writable.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    /// Directories this run created, deepest last (removed by `abandon`).
    created: Vec<PathBuf>,
}

impl OutputDir {
    /// Create `path` (and missing parents) and prove it writable by creating
    /// and removing a probe file. Call this before long computations so an
    /// unwritable destination fails in a second, not after an hour.
    pub fn prepare(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let mut created = Vec::new();
        let mut missing = Vec::new();
        let mut p = path.as_path();
        while !p.as_os_str().is_empty() && !p.exists() {
            missing.push(p.to_path_buf());
            match p.parent() {
                Some(parent) => p = parent,
                None => break,
            }
        }
        for dir in missing.into_iter().rev() {
            if let Err(e) = std::fs::create_dir(&dir) {
                let out = OutputDir { path: path.clone(), created };
                out.abandon();
                return Err(Error::output(&dir, e));
            }
            pending().dirs.push(dir.clone());
            created.push(dir);
        }
        let out = OutputDir { path, created };
        if !out.path.is_dir() {
            let e = io::Error::new(io::ErrorKind::NotADirectory, "exists and is not a directory");
            return Err(Error::output(&out.path, e));
        }
        if let Err(e) = tempfile::Builder::new().prefix(".cablespace-probe-").tempfile_in(&out.path) {
            let p = out.path.clone();
            out.abandon();
            return Err(Error::output(p, e));
        }
        Ok(out)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write `name` atomically: `fill` writes the contents into a temporary
    /// file, which is flushed, synced and renamed onto `name`. The file gets
    /// the usual 0644 permissions (less the umask), not tempfile's 0600.
    pub fn write_with(&self, name: &str, fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<PathBuf> {
        let target = self.path.join(name);
        let fail = |e: io::Error| Error::output(&target, e);
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let tmp = builder.tempfile_in(&self.path).map_err(fail)?;
        let (file, tmp_path) = tmp.into_parts();
        let tmp_name = tmp_path.to_path_buf();
        pending().files.push(tmp_name.clone());
        let result = (|| {
            let mut w = BufWriter::new(file);
            fill(&mut w)?;
            w.flush()?;
            let file = w.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            tmp_path.persist(&target).map_err(|e| e.error)
        })();
        // Renamed into place, or removed when the TempPath dropped.
        pending().files.retain(|p| p != &tmp_name);
        result.map_err(fail)?;
        Ok(target)
    }

    /// Remove `name` if present (e.g. a completion marker about to be
    /// superseded).
    pub fn remove(&self, name: &str) -> Result<()> {
        let target = self.path.join(name);
        match std::fs::remove_file(&target) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(Error::output(target, e)),
        }
    }

    /// Write bytes atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<PathBuf> {
        self.write_with(name, |w| w.write_all(bytes))
    }

    /// Remove the directories this run created, if they are still empty
    /// (used when a run fails before writing its outputs).
    pub fn abandon(self) {
        for dir in self.created.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
        pending().dirs.retain(|d| !self.created.contains(d));
    }
}

/// Write a C-order u8 array as `.npy` (readable by `numpy.load`).
pub fn write_npy_u8(w: &mut impl Write, shape: &[u64], data: &[u8]) -> io::Result<()> {
    let mut npy = npyz::WriteOptions::new().default_dtype().shape(shape).writer(w).begin_nd()?;
    npy.extend(data.iter().copied())?;
    npy.finish()
}

/// Write a C-order f32 array as `.npy`.
pub fn write_npy_f32(w: &mut impl Write, shape: &[u64], data: &[f32]) -> io::Result<()> {
    let mut npy = npyz::WriteOptions::new().default_dtype().shape(shape).writer(w).begin_nd()?;
    npy.extend(data.iter().copied())?;
    npy.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_describes_the_array() {
        let mut buf = Vec::new();
        write_npy_u8(&mut buf, &[2, 3, 4], &[7u8; 24]).unwrap();
        assert_eq!(&buf[..6], b"\x93NUMPY");
        let header = String::from_utf8_lossy(&buf[10..buf.len() - 24]);
        assert!(header.contains("'descr': '|u1'"), "{header}");
        assert!(header.contains("'shape': (2, 3, 4"), "{header}");
        assert!(header.contains("'fortran_order': False"), "{header}");
        assert_eq!(&buf[buf.len() - 24..], &[7u8; 24]);
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputDir::prepare(dir.path().join("a/b")).unwrap();
        let r = out.write_with("x.bin", |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("disk full"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0);
        out.abandon();
        assert!(!dir.path().join("a").exists());
    }
}
