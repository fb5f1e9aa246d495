//! Files as a robot run needs them: errors that name the file, saves that never leave a half
//! written file behind, and appends that never glue two records together.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::error::DataError;

/// The error of an operation on `path`.
pub(crate) fn at(path: &Path) -> impl Fn(std::io::Error) -> DataError + '_ {
    move |source| DataError::File {
        path: path.to_path_buf(),
        source,
    }
}

/// The file's text.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, DataError> {
    std::fs::read(path).map_err(at(path))
}

pub(crate) fn read_to_string(path: &Path) -> Result<String, DataError> {
    std::fs::read_to_string(path).map_err(at(path))
}

/// Replaces `path` with `bytes`: written to a temporary file in the same folder, flushed to
/// disk, then renamed over `path`, so that a crash leaves either the old file or the new one.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), DataError> {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    written.map_err(at(path))
}

/// Appends one record (`line`, without its newline) to `path` (created if missing) in a single
/// write of the whole line, on a new line even if the file's last line was torn, and flushes it
/// to disk. With `O_APPEND` one write is atomic against other appending processes on a local
/// filesystem.
pub(crate) fn append_line(path: &Path, line: &str) -> Result<(), DataError> {
    let err = at(path);
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .read(true)
        .append(true)
        .open(path)
        .map_err(&err)?;
    let len = f.metadata().map_err(&err)?.len();
    let mut record = String::with_capacity(line.len() + 2);
    if len > 0 {
        let mut last = [0u8; 1];
        f.seek(SeekFrom::Start(len - 1)).map_err(&err)?;
        f.read_exact(&mut last).map_err(&err)?;
        if last[0] != b'\n' {
            record.push('\n');
        }
    }
    record.push_str(line);
    record.push('\n');
    f.write_all(record.as_bytes()).map_err(&err)?;
    f.sync_data().map_err(&err)
}
