//! Output directories and atomic file writes.
//!
//! An [`OutputDir`] is a transaction: every file is first written in full to
//! a temporary file beside its target ([`OutputDir::write_with`]), and only
//! [`OutputDir::commit`] renames them all into place (the completion marker,
//! e.g. `summary.json`, last). A run that fails or is interrupted before the
//! commit leaves the directory as it was: the old files, or nothing.
//! A command that writes several directories as one result (`compare`,
//! with the runs it makes) stages each in an [`OutputDir::subdir`] and
//! [`OutputDir::absorb`]s it, so that one commit places them all.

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

fn cleanup(p: &mut Pending) {
    for f in p.files.drain(..) {
        let _ = std::fs::remove_file(f);
    }
    for d in p.dirs.drain(..).rev() {
        let _ = std::fs::remove_dir(d);
    }
}

/// Set by the interrupt handler before it removes anything: an error the
/// main thread meets after that (a directory it just made is gone) is the
/// interrupt's doing, and the process must end with the handler's 130.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether an interrupt is being handled: the handler is removing partial
/// outputs and about to end the process with status 130.
pub fn interrupted() -> bool {
    INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
}

/// On Ctrl-C or SIGTERM, remove partial outputs and exit with status 130.
///
/// The handler runs on its own thread (ctrlc's), never in signal context.
/// It takes the lock under which temporary files and directories are
/// created and registered, and under which [`OutputDir::commit`] swaps a
/// whole directory, so it sees no half-made file and no half-committed
/// directory; then it ends the process with `_exit`. Not
/// `std::process::exit`: that runs the C and C++ exit handlers of the
/// loaded libraries (Mesa, LLVM, the Vulkan and EGL loaders) while the main
/// thread may be inside those same libraries, probing an adapter, and an
/// interrupt there ended in heap corruption (SIGABRT) or a segfault.
/// `_exit` runs no code of any library: the kernel ends the process.
pub fn install_interrupt_cleanup() {
    let _ = ctrlc::set_handler(|| {
        INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst);
        let mut p = pending();
        cleanup(&mut p);
        // One write(2) of a short message: no buffering to flush later.
        let msg = b"interrupted: partial outputs removed\n";
        // SAFETY: write(2) and _exit(2) are plain system calls; the buffer
        // outlives the call.
        unsafe {
            libc::write(2, msg.as_ptr().cast(), msg.len());
            libc::_exit(130);
        }
    });
}

/// Where [`OutputDir::commit`] keeps an old file while it swaps in the new
/// ones (a temporary name, so a commit killed outright leaves only what
/// [`OutputDir::remove_stale_temporaries`] deletes).
fn aside_name(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    path.with_file_name(format!(".{name}.old-{}.tmp", std::process::id()))
}

/// The state of a commit in progress: old files moved aside (temporary,
/// original) and new files placed.
struct Swap {
    aside: Vec<(PathBuf, PathBuf)>,
    placed: Vec<PathBuf>,
}

/// A directory that has been checked writable, and the files staged for it.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    /// Directories this run created, deepest last (removed by `abandon`).
    created: Vec<PathBuf>,
    /// Complete files waiting for `commit`, in the order they were written.
    staged: std::cell::RefCell<Vec<(tempfile::TempPath, PathBuf)>>,
    /// Files to delete at `commit` (superseded outputs).
    removals: std::cell::RefCell<Vec<PathBuf>>,
    /// The completion markers of subdirectories absorbed into this commit
    /// ([`Self::absorb`]): moved aside first and placed after every other
    /// file, before this directory's own marker.
    inner_markers: Vec<PathBuf>,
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
            let mut p = pending();
            match std::fs::create_dir(&dir) {
                Ok(()) => {
                    p.dirs.push(dir.clone());
                    created.push(dir);
                }
                // Another process (a parallel shard) made it first: fine.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && dir.is_dir() => {}
                Err(e) => {
                    drop(p);
                    let out = OutputDir::new(path.clone(), created);
                    out.abandon();
                    return Err(Error::output(&dir, e));
                }
            }
        }
        let out = OutputDir::new(path, created);
        if !out.path.is_dir() {
            let e = io::Error::new(io::ErrorKind::NotADirectory, "exists and is not a directory");
            return Err(Error::output(&out.path, e));
        }
        // (Under the lock, so an interruption cannot strand the probe.)
        let probe = {
            let _p = pending();
            tempfile::Builder::new().prefix(".cablespace-probe-").tempfile_in(&out.path).map(drop)
        };
        if let Err(e) = probe {
            let p = out.path.clone();
            out.abandon();
            return Err(Error::output(p, e));
        }
        Ok(out)
    }

    /// The directory of an output *file* `path` (its parent, or `.`),
    /// prepared, and the file's name: for flags that name one file
    /// (`import -o robot.toml`, `bench --json FILE`). A path that is a
    /// directory, or has no file name, is an error.
    pub fn for_file(path: &Path) -> Result<(Self, String)> {
        // A link is written through (the file it names is replaced, not the
        // link); a pipe or device cannot be replaced whole and is refused.
        let resolved;
        let path = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                resolved = std::fs::canonicalize(path).map_err(|e| Error::output(path, e))?;
                resolved.as_path()
            }
            _ => path,
        };
        if let Ok(m) = std::fs::metadata(path)
            && !m.is_file()
            && !m.is_dir()
        {
            let e = io::Error::other("is not a regular file (a pipe or a device): cablespace writes a file whole, renaming a finished one into place");
            return Err(Error::output(path, e));
        }
        let Some(name) = path.file_name().map(|n| n.to_string_lossy().to_string()).filter(|_| !path.is_dir()) else {
            let e = io::Error::new(io::ErrorKind::IsADirectory, "needs a file name, not a directory");
            return Err(Error::output(path, e));
        };
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Ok((OutputDir::prepare(dir)?, name))
    }

    fn new(path: PathBuf, created: Vec<PathBuf>) -> Self {
        OutputDir { path, created, staged: Default::default(), removals: Default::default(), inner_markers: Vec::new() }
    }

    /// The subdirectory `name`, prepared (created if missing, checked
    /// writable), for files that are to commit with this directory's: stage
    /// into it, then hand it to [`Self::absorb`]. Until this directory's
    /// commit nothing in the subdirectory changes.
    pub fn subdir(&self, name: &str) -> Result<OutputDir> {
        OutputDir::prepare(self.path.join(name))
    }

    /// Take over everything `child` (a [`Self::subdir`]) has staged, the
    /// files it removes and the directories it created: this directory's
    /// [`Self::commit`] places them all, or none. The child's `marker` goes
    /// in after every other file and before this directory's own marker.
    pub fn absorb(&mut self, mut child: OutputDir, marker: Option<&str>) {
        let marker = marker.map(|m| child.path.join(m));
        self.staged.get_mut().extend(child.staged.take());
        self.removals.get_mut().extend(child.removals.take());
        self.inner_markers.extend(std::mem::take(&mut child.inner_markers));
        self.inner_markers.extend(marker);
        self.created.append(&mut child.created);
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Delete temporary files an earlier run of cablespace left here when it
    /// was killed outright (SIGKILL, power loss); returns how many. Only for
    /// directories no other cablespace process is writing (not a batch
    /// directory shared by shards).
    pub fn remove_stale_temporaries(&self) -> usize {
        let Ok(entries) = std::fs::read_dir(&self.path) else { return 0 };
        entries
            .filter_map(|e| e.ok())
            .filter(|e| {
                let n = e.file_name().to_string_lossy().to_string();
                let ours = (n.starts_with('.') && n.ends_with(".tmp")) || n.starts_with(".cablespace-probe-");
                ours && e.path().is_file()
            })
            .filter(|e| std::fs::remove_file(e.path()).is_ok())
            .count()
    }

    /// Stage `name`: `fill` writes the contents into a temporary file beside
    /// it, which is flushed and synced; [`Self::commit`] renames it into
    /// place. The file gets the usual 0644 permissions (less the umask), not
    /// tempfile's 0600. Returns the path the file will have.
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
        // Create and register under the lock the interrupt handler takes.
        let (file, tmp_path) = {
            let mut p = pending();
            let (file, tmp_path) = builder.tempfile_in(&self.path).map_err(fail)?.into_parts();
            p.files.push(tmp_path.to_path_buf());
            (file, tmp_path)
        };
        let written = (|| {
            let mut w = BufWriter::new(file);
            fill(&mut w)?;
            w.flush()?;
            let file = w.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()
        })();
        if let Err(e) = written {
            let name = tmp_path.to_path_buf();
            drop(tmp_path); // deletes the temporary file
            pending().files.retain(|p| p != &name);
            return Err(fail(e));
        }
        let mut staged = self.staged.borrow_mut();
        // A second write of the same name replaces the first.
        staged.retain(|(_, t)| t != &target);
        staged.push((tmp_path, target.clone()));
        Ok(target)
    }

    /// Delete `name` at commit, if present (an output this run supersedes
    /// without rewriting, e.g. a margin volume from an earlier run).
    pub fn remove(&self, name: &str) {
        self.removals.borrow_mut().push(self.path.join(name));
    }

    /// Put every staged file in place, all or nothing: `marker` (e.g.
    /// `summary.json`) goes in last, so its presence means everything
    /// beside it is complete.
    ///
    /// First every target is checked (a directory in the way fails here,
    /// before anything changes); then the old files this commit replaces or
    /// removes are moved aside (the old marker first, so it never vouches
    /// for new files), the new files renamed into place, and only then the
    /// old ones deleted. If a step fails, the new files are taken out and
    /// the old ones put back: the directory is as it was. The interrupt
    /// handler waits for the whole swap (it takes the same lock).
    pub fn commit(self, marker: Option<&str>) -> Result<Vec<PathBuf>> {
        let marker = marker.map(|m| self.path.join(m));
        let mut staged = self.staged.take();
        // Order: every other file, the absorbed subdirectories' markers,
        // this directory's marker.
        let (inner, rest): (Vec<_>, Vec<_>) = staged.into_iter().partition(|(_, t)| self.inner_markers.contains(t));
        let (last, mut rest): (Vec<_>, Vec<_>) = rest.into_iter().partition(|(_, t)| marker.as_ref() == Some(t));
        rest.extend(inner);
        rest.extend(last);
        staged = rest;
        // Old files to move aside: the markers first (so an old one never
        // vouches for new files), then the removals and the targets of the
        // new files.
        let mut old: Vec<PathBuf> = marker.iter().cloned().collect();
        for m in &self.inner_markers {
            if !old.contains(m) {
                old.push(m.clone());
            }
        }
        for path in self.removals.take().into_iter().chain(staged.iter().map(|(_, t)| t.clone())) {
            if !old.contains(&path) {
                old.push(path);
            }
        }
        let mut guard = pending();
        for path in &old {
            if let Ok(meta) = std::fs::symlink_metadata(path)
                && meta.is_dir()
            {
                let e = io::Error::new(io::ErrorKind::IsADirectory, "a directory is in the way");
                drop(guard);
                self.abandon_staged(staged);
                return Err(Error::output(path, e));
            }
        }
        let mut swap = Swap { aside: Vec::new(), placed: Vec::new() };
        let result = (|| -> Result<()> {
            for path in &old {
                let backup = aside_name(path);
                match std::fs::rename(path, &backup) {
                    Ok(()) => swap.aside.push((backup, path.clone())),
                    Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                    Err(e) => return Err(Error::output(path, e)),
                }
            }
            while !staged.is_empty() {
                let (tmp, target) = staged.remove(0);
                let name = tmp.to_path_buf();
                match tmp.persist(&target) {
                    Ok(()) => {
                        guard.files.retain(|f| f != &name);
                        swap.placed.push(target);
                    }
                    Err(e) => {
                        staged.insert(0, (e.path, target.clone()));
                        return Err(Error::output(&target, e.error));
                    }
                }
            }
            Ok(())
        })();
        match result {
            Ok(()) => {
                for (backup, _) in &swap.aside {
                    let _ = std::fs::remove_file(backup);
                }
                guard.dirs.retain(|d| !self.created.contains(d));
                Ok(swap.placed)
            }
            Err(e) => {
                for path in swap.placed.iter().rev() {
                    let _ = std::fs::remove_file(path);
                }
                for (backup, path) in swap.aside.iter().rev() {
                    let _ = std::fs::rename(backup, path);
                }
                drop(guard);
                self.abandon_staged(staged);
                Err(e)
            }
        }
    }

    /// Delete staged temporary files (after a failed commit).
    fn abandon_staged(self, staged: Vec<(tempfile::TempPath, PathBuf)>) {
        self.staged.replace(staged);
        self.abandon();
    }

    /// The paths of the files staged so far.
    pub fn staged_paths(&self) -> Vec<PathBuf> {
        self.staged.borrow().iter().map(|(_, t)| t.clone()).collect()
    }

    /// The contents of a file staged under `name`, if any (read back from
    /// its temporary file: what a commit would put in place).
    pub fn staged_bytes(&self, name: &str) -> Option<Vec<u8>> {
        let target = self.path.join(name);
        let staged = self.staged.borrow();
        let (tmp, _) = staged.iter().find(|(_, t)| *t == target)?;
        std::fs::read(tmp).ok()
    }

    /// Stage bytes.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<PathBuf> {
        self.write_with(name, |w| w.write_all(bytes))
    }

    /// Stage `value` as pretty-printed JSON with a final newline.
    pub fn write_json<T: serde::Serialize + ?Sized>(&self, name: &str, value: &T) -> Result<PathBuf> {
        self.write(name, (serde_json::to_string_pretty(value).unwrap_or_default() + "\n").as_bytes())
    }

    /// Give up: staged files are deleted, and the directories this run
    /// created are removed if empty.
    pub fn abandon(self) {
        for (tmp, _) in self.staged.take() {
            let name = tmp.to_path_buf();
            drop(tmp);
            pending().files.retain(|p| p != &name);
        }
        for dir in self.created.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
        pending().dirs.retain(|d| !self.created.contains(d));
    }
}

/// The files of one computation's results, read by name: a committed
/// output directory, or what a run has staged so far (so a page built
/// while a run commits shows exactly the files it commits).
pub trait ResultFiles {
    /// The file's bytes; `None` when there is no such file.
    fn read(&self, name: &str) -> Option<Vec<u8>>;
    /// Where the files are (for messages).
    fn location(&self) -> &Path;
}

impl ResultFiles for OutputDir {
    fn read(&self, name: &str) -> Option<Vec<u8>> {
        self.staged_bytes(name)
    }
    fn location(&self) -> &Path {
        self.path()
    }
}

impl ResultFiles for Path {
    fn read(&self, name: &str) -> Option<Vec<u8>> {
        std::fs::read(self.join(name)).ok()
    }
    fn location(&self) -> &Path {
        self
    }
}

impl ResultFiles for PathBuf {
    fn read(&self, name: &str) -> Option<Vec<u8>> {
        self.as_path().read(name)
    }
    fn location(&self) -> &Path {
        self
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

    /// A named output file that is a link is written through it (the link
    /// stays, its target gets the new bytes); a pipe or a device is refused
    /// (`import -o /dev/stdout` once replaced the system's link as root).
    #[test]
    fn an_output_file_through_a_link_is_written_to_its_target_and_devices_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        std::fs::create_dir(&real).unwrap();
        std::fs::write(real.join("rig.toml"), "old").unwrap();
        let link = dir.path().join("link.toml");
        std::os::unix::fs::symlink(real.join("rig.toml"), &link).unwrap();
        let (out, name) = OutputDir::for_file(&link).unwrap();
        assert_eq!(name, "rig.toml");
        out.write(&name, b"new").unwrap();
        out.commit(None).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(real.join("rig.toml")).unwrap(), "new");
        let e = OutputDir::for_file(Path::new("/dev/null")).unwrap_err();
        let cause = std::error::Error::source(&e).map(|c| c.to_string()).unwrap_or_default();
        assert!(e.to_string().contains("/dev/null") && cause.contains("not a regular file"), "{e}: {cause}");
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputDir::prepare(dir.path().join("a/b")).unwrap();
        out.write("good.txt", b"complete").unwrap();
        let r = out.write_with("x.bin", |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("disk full"))
        });
        assert!(r.is_err());
        // Nothing is in place before the commit; abandoning cleans up.
        let names: Vec<_> = std::fs::read_dir(out.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(!names.is_empty() && names.iter().all(|n| n.to_string_lossy().ends_with(".tmp")), "{names:?}");
        out.abandon();
        assert!(!dir.path().join("a").exists());
    }

    /// Names and contents of the files in `dir`, sorted.
    fn contents(dir: &Path) -> Vec<(String, String)> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.path().is_file())
            .map(|e| (e.file_name().into_string().unwrap(), std::fs::read_to_string(e.path()).unwrap()))
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_directory_in_the_way_fails_the_commit_before_anything_changes() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("summary.json"), "old summary").unwrap();
        std::fs::write(dir.path().join("margin.npy"), "old margin").unwrap();
        std::fs::create_dir_all(dir.path().join("workspace.vti/blocker")).unwrap();
        let before = contents(dir.path());
        let out = OutputDir::prepare(dir.path()).unwrap();
        out.write("workspace.npy", b"new volume").unwrap();
        out.write("workspace.vti", b"new vti").unwrap();
        out.write("summary.json", b"new summary").unwrap();
        out.remove("margin.npy");
        let e = out.commit(Some("summary.json")).unwrap_err();
        assert!(e.to_string().contains("workspace.vti"), "{e}");
        assert_eq!(contents(dir.path()), before);
    }

    #[test]
    fn a_failure_half_way_through_the_swap_puts_the_old_files_back() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("summary.json"), "old summary").unwrap();
        std::fs::write(dir.path().join("a.npy"), "old a").unwrap();
        std::fs::write(dir.path().join("stale.npy"), "old stale").unwrap();
        let before = contents(dir.path());
        let out = OutputDir::prepare(dir.path()).unwrap();
        out.write("a.npy", b"new a").unwrap();
        let b = out.write("b.npy", b"new b").unwrap();
        out.write("summary.json", b"new summary").unwrap();
        out.remove("stale.npy");
        // Take b's staged temporary away: its rename fails after a.npy is
        // already in place and the old files are moved aside.
        let tmp = out.staged.borrow().iter().find(|(_, t)| t == &b).map(|(p, _)| p.to_path_buf()).unwrap();
        std::fs::remove_file(tmp).unwrap();
        assert!(out.commit(Some("summary.json")).is_err());
        assert_eq!(contents(dir.path()), before);
        assert!(pending().files.is_empty());
    }

    #[test]
    fn commit_puts_the_marker_last_and_replaces_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("summary.json"), "old").unwrap();
        std::fs::write(dir.path().join("stale.npy"), "old").unwrap();
        let out = OutputDir::prepare(dir.path()).unwrap();
        out.write("summary.json", b"new").unwrap();
        out.write("data.npy", b"data").unwrap();
        out.remove("stale.npy");
        // Before the commit the old files are untouched.
        assert_eq!(std::fs::read_to_string(dir.path().join("summary.json")).unwrap(), "old");
        let done = out.commit(Some("summary.json")).unwrap();
        assert_eq!(done.last().unwrap().file_name().unwrap(), "summary.json");
        assert_eq!(std::fs::read_to_string(dir.path().join("summary.json")).unwrap(), "new");
        assert!(!dir.path().join("stale.npy").exists());
        let mut names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        names.sort();
        assert_eq!(names, ["data.npy", "summary.json"]);
    }
}
