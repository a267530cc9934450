//! Reading files that come from outside: every map, config, model or graph file a user names
//! goes through [`read_bytes`] or [`read_text`].
//!
//! A path may name anything — a FIFO that blocks forever, `/dev/zero` that never ends, a
//! directory, a file of many gigabytes. So before a byte is read, the path must be a regular
//! file (after following symlinks) no larger than the caller's cap, and the read itself stops
//! one byte past the cap, so a file that grows while it is read is refused too. Each caller
//! states its own cap (a YAML header needs far less than an image); the errors name the file
//! and say what was wrong.
//!
//! ```
//! use fare_protocol::input::{read_text, InputError};
//! let dir = std::env::temp_dir().join(format!("fare-input-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let p = dir.join("a.toml");
//! std::fs::write(&p, "x = 1\n")?;
//! assert_eq!(read_text(&p, 1024)?, "x = 1\n");
//! assert!(matches!(read_text(&p, 3), Err(InputError::TooLarge { .. })));
//! assert!(matches!(read_text(&dir, 1024), Err(InputError::NotAFile { .. })));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// One mebibyte, for stating caps.
pub const MIB: u64 = 1024 * 1024;

/// Why an input file was not read.
///
/// Each message is whole on its own — the file, then what was wrong, with the operating
/// system's reason where there is one — because callers show it inside their own messages
/// (`config {0}`); so the I/O error is part of the text and not also a
/// [`source`](std::error::Error::source).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// The path does not exist, or its metadata cannot be read.
    #[error("{path}: {error}")]
    Missing {
        /// The file named.
        path: PathBuf,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// The path names a directory, FIFO, socket or device, not a regular file.
    #[error("{path}: not a regular file (it is a {kind})")]
    NotAFile {
        /// The file named.
        path: PathBuf,
        /// What it is instead: `directory`, `FIFO`, `device`, …
        kind: &'static str,
    },
    /// The file is larger than the cap for this kind of input.
    #[error("{path}: {size} bytes is more than the {limit}-byte limit for this file")]
    TooLarge {
        /// The file named.
        path: PathBuf,
        /// Its size (at least this many bytes), bytes.
        size: u64,
        /// The cap, bytes.
        limit: u64,
    },
    /// Opening or reading failed midway.
    #[error("{path}: reading failed: {error}")]
    Read {
        /// The file named.
        path: PathBuf,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// A text file is not UTF-8.
    #[error("{path}: not UTF-8 text (invalid byte at offset {offset})")]
    NotText {
        /// The file named.
        path: PathBuf,
        /// Offset of the first invalid byte.
        offset: usize,
    },
}

impl InputError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            InputError::Missing { path, .. }
            | InputError::NotAFile { path, .. }
            | InputError::TooLarge { path, .. }
            | InputError::Read { path, .. }
            | InputError::NotText { path, .. } => path,
        }
    }
}

fn kind_of(ft: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "FIFO";
        }
        if ft.is_socket() {
            return "socket";
        }
        if ft.is_char_device() || ft.is_block_device() {
            return "device";
        }
    }
    if ft.is_dir() { "directory" } else { "special file" }
}

/// The bytes of the regular file at `path`, refused before reading when it is not a regular
/// file or holds more than `limit` bytes.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, InputError> {
    let owned = || path.to_path_buf();
    // Look before opening: opening a FIFO blocks until a writer appears.
    let meta =
        std::fs::metadata(path).map_err(|error| InputError::Missing { path: owned(), error })?;
    if !meta.is_file() {
        return Err(InputError::NotAFile { path: owned(), kind: kind_of(meta.file_type()) });
    }
    if meta.len() > limit {
        return Err(InputError::TooLarge { path: owned(), size: meta.len(), limit });
    }
    let file =
        std::fs::File::open(path).map_err(|error| InputError::Read { path: owned(), error })?;
    // The path may have been swapped between the look and the open: check the handle too.
    let meta = file.metadata().map_err(|error| InputError::Read { path: owned(), error })?;
    if !meta.is_file() {
        return Err(InputError::NotAFile { path: owned(), kind: kind_of(meta.file_type()) });
    }
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|error| InputError::Read { path: owned(), error })?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge { path: owned(), size: bytes.len() as u64, limit });
    }
    Ok(bytes)
}

/// The UTF-8 text of the regular file at `path`, under the same rules as [`read_bytes`].
pub fn read_text(path: &Path, limit: u64) -> Result<String, InputError> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|e| InputError::NotText {
        path: path.to_path_buf(),
        offset: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("fare-input-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_within_the_cap_is_read_whole() {
        let d = tmp("ok");
        let p = d.join("f");
        std::fs::write(&p, b"abc").unwrap();
        assert_eq!(read_bytes(&p, 3).unwrap(), b"abc");
        assert!(matches!(read_bytes(&p, 2), Err(InputError::TooLarge { size: 3, limit: 2, .. })));
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn devices_directories_and_missing_files_are_refused_without_reading() {
        let d = tmp("special");
        let e = read_bytes(&d, 10).unwrap_err();
        assert!(matches!(e, InputError::NotAFile { kind: "directory", .. }), "{e}");
        let e = read_bytes(&d.join("nope"), 10).unwrap_err();
        assert!(matches!(e, InputError::Missing { .. }) && e.to_string().contains("nope"), "{e}");
        // The OS's reason is in the text, once: not repeated as a cause.
        let os = std::fs::metadata(d.join("nope")).unwrap_err().to_string();
        assert!(e.to_string().ends_with(&os) && std::error::Error::source(&e).is_none(), "{e}");
        #[cfg(unix)]
        {
            let e = read_bytes(Path::new("/dev/zero"), 1 << 40).unwrap_err();
            assert!(e.to_string().contains("not a regular file (it is a device)"), "{e}");
        }
        std::fs::remove_dir_all(d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_instead_of_blocking() {
        let d = tmp("fifo");
        let p = d.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&p).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_text(&p, 10).unwrap_err();
            assert!(matches!(e, InputError::NotAFile { kind: "FIFO", .. }), "{e}");
        }
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn text_must_be_utf8() {
        let d = tmp("text");
        let p = d.join("t");
        std::fs::write(&p, [b'o', b'k', 0xff]).unwrap();
        let e = read_text(&p, 10).unwrap_err();
        assert!(matches!(e, InputError::NotText { offset: 2, .. }), "{e}");
        std::fs::remove_dir_all(d).unwrap();
    }
}
