//! Every output (an image, a report) is written to a temporary file in its
//! folder, flushed to disk, and renamed into place: a full disk or a crash
//! leaves what was there before, never a truncated file.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes `path` through `write`; with `overwrite` false, an existing file
/// (even one made while this ran) is left as it is and is an error.
pub fn write_file(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "write", source };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut temp = tempfile::Builder::new().prefix(".fiberpencil-").tempfile_in(folder).map_err(io)?;
    {
        let mut out = std::io::BufWriter::new(temp.as_file_mut());
        write(&mut out).map_err(io)?;
        out.flush().map_err(io)?;
    }
    temp.as_file().sync_all().map_err(io)?;
    let kept = if overwrite { temp.persist(path) } else { temp.persist_noclobber(path) };
    kept.map_err(|e| match e.error.kind() {
        std::io::ErrorKind::AlreadyExists => Error::Usage(format!(
            "{} already exists: pass --overwrite to replace it, or choose another path",
            path.display()
        )),
        _ => io(e.error),
    })?;
    Ok(())
}

/// Writes `text` to `path` as `write_file` does.
pub fn write_text(path: &Path, overwrite: bool, text: &str) -> Result<()> {
    write_file(path, overwrite, |w| w.write_all(text.as_bytes()))
}
