//! One rule for every output (an image, a report, a screenshot), from the
//! command line, the viewer and Python alike:
//!
//! - before any work, `check` refuses an output that is one of the run's
//!   inputs (the same file through any path or link), two outputs that
//!   name the same file, a folder, a socket, and without `overwrite` an
//!   existing file;
//! - a regular file is written to a temporary file in its folder, synced
//!   and renamed into place, so that a full disk, a crash or Ctrl-C leaves
//!   what was there before, never a truncated file (and no temporary: the
//!   command line removes the ones being written when interrupted,
//!   `remove_temporaries`); a new file follows the umask, a replaced one
//!   keeps its mode, and one with other hard links is copied into once
//!   complete, so that they all see it;
//! - a device or a FIFO (`/dev/null`, a pipe) is written to as it is.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// The temporaries being written now, removed if the command line is
/// interrupted.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes the temporaries being written (the command line's Ctrl-C).
pub fn remove_temporaries() {
    let list = TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner());
    for path in list.iter() {
        let _ = std::fs::remove_file(path);
    }
}

/// A temporary file made elsewhere (ffmpeg's video before it is copied
/// into place), removed like the rule's own if the command line is
/// interrupted while this lives.
pub struct Tracked(PathBuf);

impl Tracked {
    pub fn new(path: &Path) -> Tracked {
        TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).push(path.to_path_buf());
        Tracked(path.to_path_buf())
    }
}

impl Drop for Tracked {
    fn drop(&mut self) {
        TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| *p != self.0);
    }
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// What names the same file as `path` does: the file itself where it
/// exists (through links), else its folder's real path and its name.
fn identity(path: &Path) -> Option<PathBuf> {
    match path.canonicalize() {
        Ok(real) => Some(real),
        Err(_) => Some(folder_of(path).canonicalize().ok()?.join(path.file_name()?)),
    }
}

/// Whether `a` and `b` are one file (also as hard links).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => (x.dev(), x.ino()) == (y.dev(), y.ino()),
        _ => identity(a).is_some_and(|i| Some(i) == identity(b)),
    }
}

/// Refuses, before any work, what the rule above refuses of `outputs`
/// (each with the flag that names it, for the sentence) given `inputs`.
pub fn check(outputs: &[(&Path, &str)], inputs: &[&Path], overwrite: bool) -> Result<()> {
    for (i, &(path, flag)) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
            let which = if path == *input { String::new() } else { format!("the same file as {}, ", input.display()) };
            return Err(Error::Usage(format!(
                "{flag} {} is {which}an input of this run: choose another path for the output",
                path.display()
            )));
        }
        if let Some(&(other, other_flag)) = outputs[..i].iter().find(|(o, _)| same_file(path, o)) {
            return Err(Error::Usage(format!(
                "{other_flag} {} and {flag} {} name the same file: give each output its own",
                other.display(),
                path.display()
            )));
        }
        check_one(path, overwrite)?;
    }
    Ok(())
}

fn check_one(path: &Path, overwrite: bool) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(Error::Usage(format!("{} is a folder: give a file's path", path.display()))),
        Ok(m) if m.file_type().is_socket() => {
            Err(Error::Usage(format!("{} is a socket: give a file's path", path.display())))
        }
        Ok(m) if m.is_file() && !overwrite => Err(Error::Usage(format!(
            "{} already exists: pass --overwrite to replace it, or choose another path",
            path.display()
        ))),
        Ok(_) => Ok(()),
        Err(_) if !folder_of(path).is_dir() => Err(Error::Usage(format!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            folder_of(path).display()
        ))),
        Err(_) => Ok(()),
    }
}

/// Writes `path` through `write` by the rule above; with `overwrite`
/// false, an existing file (even one made while this ran) is left as it is
/// and is an error.
pub fn write_file(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "write", source };
    check_one(path, overwrite)?;
    let existing = std::fs::metadata(path).ok();
    if existing.as_ref().is_some_and(|m| !m.is_file()) {
        // A device or a FIFO: written to as it is.
        let mut out = std::io::BufWriter::new(OpenOptions::new().write(true).open(path).map_err(io)?);
        return write(&mut out).and_then(|()| out.flush()).map_err(io);
    }
    let mut temp = tempfile::Builder::new()
        .prefix(".fiberpencil-")
        .permissions(std::fs::Permissions::from_mode(0o666))
        .tempfile_in(folder_of(path))
        .map_err(io)?;
    let temp_path = temp.path().to_path_buf();
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).push(temp_path.clone());
    let result = (|| {
        {
            let mut out = std::io::BufWriter::new(temp.as_file_mut());
            write(&mut out).map_err(io)?;
            out.flush().map_err(io)?;
        }
        temp.as_file().sync_all().map_err(io)?;
        match existing.filter(|_| overwrite) {
            Some(m) if m.nlink() > 1 => copy_into(temp.as_file_mut(), path).map_err(io),
            Some(m) => {
                temp.as_file().set_permissions(m.permissions()).map_err(io)?;
                persist(temp, path, true)
            }
            None => persist(temp, path, overwrite),
        }
    })();
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| *p != temp_path);
    result
}

fn persist(temp: tempfile::NamedTempFile, path: &Path, overwrite: bool) -> Result<()> {
    let kept = if overwrite { temp.persist(path) } else { temp.persist_noclobber(path) };
    kept.map(drop).map_err(|e| match e.error.kind() {
        std::io::ErrorKind::AlreadyExists => Error::Usage(format!(
            "{} already exists: pass --overwrite to replace it, or choose another path",
            path.display()
        )),
        _ => Error::Io { path: path.to_path_buf(), action: "write", source: e.error },
    })
}

/// Copies the complete `temp` into `path`, a file with other hard links,
/// in place (its mode and links kept).
fn copy_into(temp: &mut File, path: &Path) -> std::io::Result<()> {
    use std::io::Seek;
    temp.rewind()?;
    let mut out = OpenOptions::new().write(true).truncate(true).open(path)?;
    std::io::copy(temp, &mut out)?;
    out.sync_all()
}

/// Writes `text` to `path` as `write_file` does.
pub fn write_text(path: &Path, overwrite: bool, text: &str) -> Result<()> {
    write_file(path, overwrite, |w| w.write_all(text.as_bytes()))
}
