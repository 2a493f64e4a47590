//! Writing output files so that nothing is lost: every file is written whole or not at
//! all, new files respect the umask, and nothing but the named file is touched.
//!
//! [`write`] follows these rules (docs/files.md, "Output files"):
//! * a regular file (or a new name) is written to a temporary file beside it and renamed
//!   over the name: a reader never sees half a file, a failure or a kill leaves the old
//!   file as it was; with [`set_flush_to_disk`] (`phsv --fsync`) the temporary file is
//!   also flushed to disk before the rename, so that a power cut does too;
//! * a symbolic link is followed: the file it points to is replaced, the link stays;
//! * a character or block device (`/dev/null`) is written directly;
//! * a folder, a FIFO or a socket is refused;
//! * new files are created with mode `0o666` less the process umask (the kernel applies
//!   it), like any shell redirection.
//!
//! Temporary files are named `.NAME.PID.phsv-tmp`; one left behind by a killed process
//! (its PID no longer running) is removed by the next write of the same name.

use crate::IoError;
use std::fs::{self, OpenOptions};
use std::io::Write as _;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether [`write`] flushes each file to disk before renaming it over its name.
static FLUSH_TO_DISK: AtomicBool = AtomicBool::new(false);

/// Make every later [`write`] of this process flush the file to disk (`fsync`) before it
/// renames it over the name, or stop doing so (the default).
///
/// Without it a kill still leaves the old file or the new one, never half of one (the
/// rename is atomic), and the kernel writes the file out within its writeback delay
/// (ext4 and btrfs start writing a file renamed over another at the rename, and commit
/// its data before the rename); what the flush adds is the same guarantee after a power
/// cut or a kernel crash on any file system. Not flushing is the choice of the tools an
/// engineer's outputs usually come from (HDF5, NumPy, Matplotlib); editors and databases
/// flush. The price of flushing on this project's machine: 0.2–0.4 ms a file, waited
/// for one after another by the disk (issue 18: 0.3 ms of a 5 ms `phsv simulate` on a
/// quiet machine, 0.9 ms on a busy one).
pub fn set_flush_to_disk(on: bool) {
    FLUSH_TO_DISK.store(on, Ordering::Relaxed);
}

/// Whether [`write`] flushes files to disk ([`set_flush_to_disk`]).
pub fn flush_to_disk() -> bool {
    FLUSH_TO_DISK.load(Ordering::Relaxed)
}

fn err(path: &Path, what: &str, cause: std::io::Error) -> IoError {
    IoError::File {
        path: path.display().to_string(),
        cause: std::io::Error::new(cause.kind(), format!("{what}: {cause}")),
    }
}

/// Where a write to `path` lands: the path itself, or the end of its symlink chain.
fn resolve(path: &Path) -> Result<PathBuf, IoError> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            // Follow the chain to its end (which may not exist yet).
            let mut target = path.to_path_buf();
            for _ in 0..40 {
                match fs::symlink_metadata(&target) {
                    Ok(m) if m.file_type().is_symlink() => {
                        let next = fs::read_link(&target)
                            .map_err(|e| err(&target, "reading the link", e))?;
                        target = match target.parent() {
                            Some(dir) if next.is_relative() => dir.join(next),
                            _ => next,
                        };
                    }
                    _ => return Ok(target),
                }
            }
            Err(IoError::File {
                path: path.display().to_string(),
                cause: std::io::Error::other("too many levels of symbolic links"),
            })
        }
        _ => Ok(path.to_path_buf()),
    }
}

/// Whether a process with this id is running (Linux `/proc`; elsewhere: assume so).
fn running(pid: u32) -> bool {
    !Path::new("/proc/self").exists() || Path::new(&format!("/proc/{pid}")).exists()
}

/// Remove temporaries of `name` in `dir` left by processes that no longer run.
fn clean_stale(dir: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(f) = file.to_str() else { continue };
        let Some(pid) = f
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".phsv-tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !running(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Write `bytes` to `path` by the rules of this module; the folder is created if needed.
/// The file is flushed to disk first if [`set_flush_to_disk`] asked for it.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_with(path, bytes, flush_to_disk())
}

/// [`write`], always flushing the file to disk before the rename: for what a later run
/// relies on after a crash, such as a grid's checkpoint.
pub fn write_durable(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_with(path, bytes, true)
}

fn write_with(path: &Path, bytes: &[u8], flush: bool) -> Result<(), IoError> {
    let target = resolve(path)?;
    match fs::metadata(&target) {
        Ok(m) if m.is_dir() => {
            return Err(IoError::File {
                path: target.display().to_string(),
                cause: std::io::Error::other("is a folder, not a file"),
            });
        }
        Ok(m) if m.file_type().is_char_device() || m.file_type().is_block_device() => {
            let mut f = OpenOptions::new()
                .write(true)
                .open(&target)
                .map_err(|e| err(&target, "opening the device", e))?;
            return f
                .write_all(bytes)
                .and_then(|()| f.flush())
                .map_err(|e| err(&target, "writing", e));
        }
        Ok(m) if m.file_type().is_fifo() || m.file_type().is_socket() => {
            return Err(IoError::File {
                path: target.display().to_string(),
                cause: std::io::Error::other(
                    "is a FIFO or socket; phsv writes regular files or devices only",
                ),
            });
        }
        _ => {}
    }
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = target
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| IoError::File {
            path: target.display().to_string(),
            cause: std::io::Error::other("has no file name"),
        })?;
    fs::create_dir_all(dir).map_err(|e| err(dir, "creating the folder", e))?;
    clean_stale(dir, name);
    let tmp = dir.join(format!(".{name}.{}.phsv-tmp", std::process::id()));
    let result = (|| {
        let mut f = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .mode(0o666)
            .open(&tmp)
            .map_err(|e| err(&tmp, "creating a temporary file", e))?;
        f.write_all(bytes)
            .and_then(|()| if flush { f.sync_all() } else { Ok(()) })
            .map_err(|e| err(&target, "writing", e))?;
        fs::rename(&tmp, &target).map_err(|e| err(&target, "moving the finished file in", e))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// What makes the bytes of one file for [`write_each`].
pub type MakeFile<'a, E> = dyn Fn() -> Result<Vec<u8>, E> + Sync + 'a;

/// Make and write several files, each by the rules of [`write`]. Every file is attempted,
/// whatever happens to the others; the first error in the order given is returned.
///
/// When files are flushed to disk ([`set_flush_to_disk`]) each is made and written on a
/// thread of its own, so that one file's flush (0.2–0.4 ms on this machine) overlaps the
/// making of another; otherwise they are made one after the other, which takes as long
/// and half the CPU time (issue 18).
pub fn write_each<E: From<IoError> + Send>(files: &[(&Path, &MakeFile<'_, E>)]) -> Result<(), E> {
    write_each_with(files, flush_to_disk())
}

fn write_each_with<E: From<IoError> + Send>(
    files: &[(&Path, &MakeFile<'_, E>)],
    flush: bool,
) -> Result<(), E> {
    let one = |path: &Path, make: &MakeFile<'_, E>| -> Result<(), E> {
        Ok(write_with(path, &make()?, flush)?)
    };
    if !flush {
        // `and` keeps the first error; every file is still made and written.
        return files
            .iter()
            .map(|&(path, make)| one(path, make))
            .fold(Ok(()), Result::and);
    }
    let Some(((first, make_first), rest)) = files.split_first() else {
        return Ok(());
    };
    std::thread::scope(|s| {
        let others: Vec<_> = rest
            .iter()
            .map(|&(path, make)| s.spawn(move || one(path, make)))
            .collect();
        let mut result = one(first, make_first);
        for (h, (path, _)) in others.into_iter().zip(rest) {
            let r = h.join().unwrap_or_else(|_| {
                Err(IoError::File {
                    path: path.display().to_string(),
                    cause: std::io::Error::other("the thread making it panicked"),
                }
                .into())
            });
            if result.is_ok() {
                result = r;
            }
        }
        result
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn flushed_and_durable_writes_follow_the_same_rules() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("out.h5");
        write_with(&p, b"one", true).unwrap();
        write_durable(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(
            fs::read_dir(d.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        assert!(
            write_durable(d.path(), b"x").is_err(),
            "a folder is refused"
        );
    }

    #[test]
    fn new_files_respect_the_umask_and_replace_whole() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sub/out.txt");
        write(&p, b"one").unwrap();
        write(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let mode = fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        // The test process's umask is usually 022; whatever it is, the group/other read
        // bits of 0o666 survive unless the umask removes them, and no execute bit appears.
        assert_eq!(mode & 0o111, 0);
        assert_ne!(
            mode, 0o600,
            "mode {mode:o}: the umask, not a private temp mode"
        );
        assert_eq!(fs::read_dir(d.path().join("sub")).unwrap().count(), 1);
    }

    /// Every file is attempted: a folder in the way of one and a failure to make another
    /// are reported (the first in order), and the rest are written, with no temporary
    /// left behind.
    #[test]
    fn write_each_writes_every_file_and_reports_the_first_failure() {
        // Both ways: one after the other (not flushing), and threads (flushing).
        for flush in [false, true] {
            write_each_reports(flush);
        }
    }

    fn write_each_reports(flush: bool) {
        let d = tempfile::tempdir().unwrap();
        let (a, b, c, e) = (
            d.path().join("a.csv"),
            d.path().join("b"),
            d.path().join("c.svg"),
            d.path().join("e.h5"),
        );
        fs::create_dir(&b).unwrap();
        let one = || Ok::<_, IoError>(b"1".to_vec());
        let three = || Ok::<_, IoError>(b"3".to_vec());
        let fails = || {
            Err(IoError::File {
                path: "e.h5".into(),
                cause: std::io::Error::other("could not be made"),
            })
        };
        let files: [(&Path, &MakeFile<'_, IoError>); 4] =
            [(&a, &one), (&b, &one), (&c, &three), (&e, &fails)];
        let err = write_each_with(&files, flush).unwrap_err().to_string();
        assert!(
            err.contains("is a folder") && err.contains(&b.display().to_string()),
            "{err}"
        );
        assert_eq!(fs::read(&a).unwrap(), b"1");
        assert_eq!(fs::read(&c).unwrap(), b"3");
        assert!(!e.exists());
        assert_eq!(
            fs::read_dir(d.path()).unwrap().count(),
            3,
            "a.csv, b/, c.svg only"
        );
        let err = write_each_with(&[(&a, &one), (&e, &fails)], flush)
            .unwrap_err()
            .to_string();
        assert!(err.contains("could not be made"), "{err}");
        let none: [(&Path, &MakeFile<'_, IoError>); 0] = [];
        assert!(write_each_with(&none, flush).is_ok());
    }

    #[test]
    fn links_are_followed_and_devices_written_directly() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.txt");
        fs::write(&real, b"old").unwrap();
        let link = d.path().join("link.txt");
        std::os::unix::fs::symlink("real.txt", &link).unwrap();
        write(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&real).unwrap(), b"new");
        write(Path::new("/dev/null"), b"discarded").unwrap();
        assert!(
            fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }

    #[test]
    fn folders_are_refused_and_full_devices_named() {
        let d = tempfile::tempdir().unwrap();
        let e = write(d.path(), b"x").unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        if Path::new("/dev/full").exists() {
            let e = write(Path::new("/dev/full"), b"x").unwrap_err().to_string();
            assert!(e.contains("/dev/full"), "{e}");
        }
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let d = tempfile::tempdir().unwrap();
        // PID 4194304 is above Linux's pid_max limit, so it never runs.
        let stale = d.path().join(".out.h5.4194304.phsv-tmp");
        fs::write(&stale, b"").unwrap();
        let foreign = d.path().join(".out.h5.notes");
        fs::write(&foreign, b"keep").unwrap();
        write(&d.path().join("out.h5"), b"data").unwrap();
        assert!(!stale.exists());
        assert!(foreign.exists());
    }
}
